//! Second-order vector dual numbers: value, gradient and the packed upper triangle of the
//! Hessian over N seeded variables.

use super::{dual_ops, scalar_methods, Scalar};

/// Value, gradient and Hessian over N seeded variables. `h` holds the upper triangle column by
/// column: entry (i, j), i <= j, at `j (j + 1) / 2 + i`; H must be N (N + 1) / 2 (checked at
/// compile time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual2<const N: usize, const H: usize> {
    pub re: f64,
    pub g: [f64; N],
    pub h: [f64; H],
}

impl<const N: usize, const H: usize> Dual2<N, H> {
    const PACKED: () = assert!(H == N * (N + 1) / 2, "Dual2<N, H> needs H = N (N + 1) / 2");

    /// A constant: no derivatives.
    #[inline(always)]
    pub fn constant(re: f64) -> Self {
        let () = Self::PACKED;
        Self { re, g: [0.0; N], h: [0.0; H] }
    }

    /// The `i`-th seeded variable at value `re`.
    #[inline(always)]
    pub fn variable(re: f64, i: usize) -> Self {
        let mut d = Self::constant(re);
        d.g[i] = 1.0;
        d
    }

    /// Hessian entry (i, j), either order.
    #[inline(always)]
    pub fn hess(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        self.h[j * (j + 1) / 2 + i]
    }

    #[inline(always)]
    fn scale(self, f: f64) -> Self {
        let mut out = self;
        out.re *= f;
        for v in &mut out.g {
            *v *= f;
        }
        for v in &mut out.h {
            *v *= f;
        }
        out
    }

    #[inline(always)]
    fn divide(self, f: f64) -> Self {
        let mut out = self;
        out.re /= f;
        for v in &mut out.g {
            *v /= f;
        }
        for v in &mut out.h {
            *v /= f;
        }
        out
    }

    #[inline(always)]
    fn shift(mut self, f: f64) -> Self {
        self.re += f;
        self
    }

    /// self + sign * o.
    #[inline(always)]
    fn add_dual(mut self, o: &Self, sign: f64) -> Self {
        self.re += sign * o.re;
        for i in 0..N {
            self.g[i] += sign * o.g[i];
        }
        for k in 0..H {
            self.h[k] += sign * o.h[k];
        }
        self
    }

    /// Product rule: h(ab) = a h(b) + b h(a) + g(a) g(b)^T + g(b) g(a)^T.
    #[inline(always)]
    fn mul_dual(&self, o: &Self) -> Self {
        let (a, b) = (self, o);
        let mut out = Self::constant(a.re * b.re);
        for i in 0..N {
            out.g[i] = a.g[i] * b.re + b.g[i] * a.re;
        }
        let mut k = 0;
        for j in 0..N {
            for i in 0..=j {
                out.h[k] = a.h[k] * b.re + b.h[k] * a.re + a.g[i] * b.g[j] + a.g[j] * b.g[i];
                k += 1;
            }
        }
        out
    }

    /// f(self) from (f, f', f'') at self.re: h = f' h(a) + f'' g(a) g(a)^T.
    #[inline(always)]
    fn chain(&self, (f0, f1, f2): (f64, f64, f64)) -> Self {
        let mut out = Self::constant(f0);
        for i in 0..N {
            out.g[i] = f1 * self.g[i];
        }
        let mut k = 0;
        for j in 0..N {
            let gj = f2 * self.g[j];
            for i in 0..=j {
                out.h[k] = f1 * self.h[k] + gj * self.g[i];
                k += 1;
            }
        }
        out
    }

    /// f(self, x) from (f, f_a, f_x, f_aa, f_ax, f_xx) at (self.re, x.re), a = self.
    #[inline(always)]
    fn binary(&self, x: &Self, (f0, fa, fx, faa, fax, fxx): (f64, f64, f64, f64, f64, f64)) -> Self {
        let a = self;
        let mut out = Self::constant(f0);
        for i in 0..N {
            out.g[i] = fa * a.g[i] + fx * x.g[i];
        }
        let mut k = 0;
        for j in 0..N {
            for i in 0..=j {
                out.h[k] = fa * a.h[k]
                    + fx * x.h[k]
                    + faa * a.g[i] * a.g[j]
                    + fxx * x.g[i] * x.g[j]
                    + fax * (a.g[i] * x.g[j] + x.g[i] * a.g[j]);
                k += 1;
            }
        }
        out
    }
}

dual_ops!(Dual2<const N: usize, const H: usize>);

impl<const N: usize, const H: usize> Scalar for Dual2<N, H> {
    scalar_methods!();

    #[inline(always)]
    fn elemental2<E: super::Elemental2>(&self, x: Self, e: &E) -> Self {
        self.binary(&x, super::elemental2_parts(e, self.re, x.re))
    }
}

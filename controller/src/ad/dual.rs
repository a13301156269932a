//! First-order vector dual numbers: a value and its gradient over N seeded variables.

use super::{dual_ops, scalar_methods, Scalar};

/// `re + g^T eps`: the value and its gradient with respect to N seeded variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    pub re: f64,
    pub g: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// A constant: no derivative.
    #[inline(always)]
    pub fn constant(re: f64) -> Self {
        Self { re, g: [0.0; N] }
    }

    /// The `i`-th seeded variable at value `re`.
    #[inline(always)]
    pub fn variable(re: f64, i: usize) -> Self {
        let mut d = Self::constant(re);
        d.g[i] = 1.0;
        d
    }

    #[inline(always)]
    fn scale(self, f: f64) -> Self {
        let mut g = self.g;
        for v in &mut g {
            *v *= f;
        }
        Self { re: self.re * f, g }
    }

    #[inline(always)]
    fn divide(self, f: f64) -> Self {
        let mut g = self.g;
        for v in &mut g {
            *v /= f;
        }
        Self { re: self.re / f, g }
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
        self
    }

    #[inline(always)]
    fn mul_dual(&self, o: &Self) -> Self {
        let mut g = [0.0; N];
        for i in 0..N {
            g[i] = self.g[i] * o.re + o.g[i] * self.re;
        }
        Self { re: self.re * o.re, g }
    }

    /// f(self) from (f, f', f'') at self.re.
    #[inline(always)]
    fn chain(&self, (f0, f1, _): (f64, f64, f64)) -> Self {
        let mut g = self.g;
        for v in &mut g {
            *v *= f1;
        }
        Self { re: f0, g }
    }

    /// f(self, x) from (f, f_self, f_x, ...) at (self.re, x.re).
    #[inline(always)]
    fn binary(&self, x: &Self, (f0, fa, fb, _, _, _): (f64, f64, f64, f64, f64, f64)) -> Self {
        let mut g = [0.0; N];
        for i in 0..N {
            g[i] = fa * self.g[i] + fb * x.g[i];
        }
        Self { re: f0, g }
    }
}

dual_ops!(Dual<const N: usize>);

impl<const N: usize> Scalar for Dual<N> {
    scalar_methods!();

    #[inline(always)]
    fn elemental2<E: super::Elemental2>(&self, x: Self, e: &E) -> Self {
        self.binary(&x, super::elemental2_first(e, self.re, x.re))
    }
}

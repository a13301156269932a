//! Forward-mode automatic differentiation for the model code.
//!
//! Every model function (dynamics, path constraints, costs) is written once, generic over
//! [`Scalar`]. Evaluated with `f64` it gives values; with [`Dual`] it gives exact gradients;
//! with [`Dual2`] exact gradients and Hessians. Both dual types carry their derivative parts
//! in fixed-size arrays (no heap, no `Option`), and [`Dual2`] stores only the upper triangle
//! of its symmetric Hessian, packed: the second-order arithmetic costs about half the flops of
//! a full N x N matrix and the values stay small enough to live on the stack. This is the cost
//! the OCP solvers pay at every node of every iteration (see `ocp::derivs`).
//!
//! The rules are the textbook ones (Griewank & Walther, *Evaluating Derivatives*, 2008,
//! ch. 13): for a unary f, `h(f(a)) = f'(a) h(a) + f''(a) g(a) g(a)^T`; for a product,
//! `h(ab) = a h(b) + b h(a) + g(a) g(b)^T + g(b) g(a)^T`. The tests check every elementary
//! function against num-dual's `Dual2SVec64` (an independent implementation) and the models'
//! Hessians against it end to end.

mod dual;
mod dual2;

pub use dual::Dual;
pub use dual2::Dual2;

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// The scalar every model function is written for: `f64`, [`Dual`] or [`Dual2`].
///
/// Only what the models need: the field operations (also with an `f64` on the right), the
/// elementary functions, and the real part.
pub trait Scalar:
    Copy
    + Debug
    + PartialEq
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + AddAssign<f64>
    + SubAssign<f64>
    + MulAssign<f64>
    + DivAssign<f64>
    + 'static
{
    /// The value (real part).
    fn re(&self) -> f64;
    fn recip(&self) -> Self;
    fn powi(&self, n: i32) -> Self;
    fn sqrt(&self) -> Self;
    fn exp(&self) -> Self;
    fn ln(&self) -> Self;
    fn sin(&self) -> Self;
    fn cos(&self) -> Self;
    fn sin_cos(&self) -> (Self, Self);
    fn tan(&self) -> Self;
    fn atan(&self) -> Self;
    /// Four-quadrant arctangent of `self / x`.
    fn atan2(&self, x: Self) -> Self;
    fn tanh(&self) -> Self;
    fn abs(&self) -> Self;
    /// e(self, x) for a function of two arguments written once, generic ([`Elemental2`]).
    /// `f64` evaluates it directly; the dual types evaluate it in duals of the two arguments
    /// alone and apply the chain rule to their own derivative parts (preaccumulation, Griewank
    /// & Walther 2008, ch. 10): an operation inside then costs about 12 flops instead of one on
    /// all N variables' gradient and Hessian.
    #[inline(always)]
    fn elemental2<E: Elemental2>(&self, x: Self, e: &E) -> Self {
        e.eval(*self, x)
    }
}

/// A scalar function of two arguments, written once for every [`Scalar`]; called through
/// [`Scalar::elemental2`] where its derivatives should be preaccumulated.
pub trait Elemental2 {
    fn eval<S: Scalar>(&self, a: S, x: S) -> S;
}

/// Value, first and second derivatives (f, f_a, f_x, f_aa, f_ax, f_xx) of `e` at (a, x), from
/// one evaluation in second-order duals of the two arguments.
#[inline(always)]
pub(crate) fn elemental2_parts<E: Elemental2>(e: &E, a: f64, x: f64) -> (f64, f64, f64, f64, f64, f64) {
    let v = e.eval(Dual2::<2, 3>::variable(a, 0), Dual2::<2, 3>::variable(x, 1));
    // Packed upper triangle of the 2 x 2 Hessian: (0, 0), (0, 1), (1, 1).
    (v.re, v.g[0], v.g[1], v.h[0], v.h[1], v.h[2])
}

/// As [`elemental2_parts`], first derivatives only (the second ones zero), from first-order
/// duals.
#[inline(always)]
pub(crate) fn elemental2_first<E: Elemental2>(e: &E, a: f64, x: f64) -> (f64, f64, f64, f64, f64, f64) {
    let v = e.eval(Dual::<2>::variable(a, 0), Dual::<2>::variable(x, 1));
    (v.re, v.g[0], v.g[1], 0.0, 0.0, 0.0)
}

impl Scalar for f64 {
    #[inline(always)]
    fn re(&self) -> f64 {
        *self
    }
    #[inline(always)]
    fn recip(&self) -> Self {
        f64::recip(*self)
    }
    #[inline(always)]
    fn powi(&self, n: i32) -> Self {
        f64::powi(*self, n)
    }
    #[inline(always)]
    fn sqrt(&self) -> Self {
        f64::sqrt(*self)
    }
    #[inline(always)]
    fn exp(&self) -> Self {
        f64::exp(*self)
    }
    #[inline(always)]
    fn ln(&self) -> Self {
        f64::ln(*self)
    }
    #[inline(always)]
    fn sin(&self) -> Self {
        f64::sin(*self)
    }
    #[inline(always)]
    fn cos(&self) -> Self {
        f64::cos(*self)
    }
    #[inline(always)]
    fn sin_cos(&self) -> (Self, Self) {
        f64::sin_cos(*self)
    }
    #[inline(always)]
    fn tan(&self) -> Self {
        f64::tan(*self)
    }
    #[inline(always)]
    fn atan(&self) -> Self {
        f64::atan(*self)
    }
    #[inline(always)]
    fn atan2(&self, x: Self) -> Self {
        f64::atan2(*self, x)
    }
    #[inline(always)]
    fn tanh(&self) -> Self {
        f64::tanh(*self)
    }
    #[inline(always)]
    fn abs(&self) -> Self {
        f64::abs(*self)
    }
}

/// Value, first and second derivative of each elementary function at `x`: the one table both
/// dual types apply their chain rule to.
#[inline(always)]
pub(crate) fn unary(op: Unary, x: f64) -> (f64, f64, f64) {
    match op {
        Unary::Recip => {
            let r = 1.0 / x;
            (r, -r * r, 2.0 * r * r * r)
        }
        Unary::Sqrt => {
            let s = x.sqrt();
            (s, 0.5 / s, -0.25 / (s * x))
        }
        Unary::Exp => {
            let e = x.exp();
            (e, e, e)
        }
        Unary::Ln => (x.ln(), 1.0 / x, -1.0 / (x * x)),
        Unary::Sin => {
            let (s, c) = x.sin_cos();
            (s, c, -s)
        }
        Unary::Cos => {
            let (s, c) = x.sin_cos();
            (c, -s, -c)
        }
        Unary::Tan => {
            let t = x.tan();
            let d = 1.0 + t * t;
            (t, d, 2.0 * t * d)
        }
        Unary::Atan => {
            let d = 1.0 / (1.0 + x * x);
            (x.atan(), d, -2.0 * x * d * d)
        }
        Unary::Tanh => {
            let t = x.tanh();
            let d = 1.0 - t * t;
            (t, d, -2.0 * t * d)
        }
        Unary::Abs => (x.abs(), if x >= 0.0 { 1.0 } else { -1.0 }, 0.0),
    }
}

/// Value and derivatives of x^n: (x^n, n x^(n-1), n (n-1) x^(n-2)).
#[inline(always)]
pub(crate) fn powi_parts(x: f64, n: i32) -> (f64, f64, f64) {
    match n {
        0 => (1.0, 0.0, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (x * x, 2.0 * x, 2.0),
        _ => {
            let p2 = x.powi(n - 2);
            let nf = n as f64;
            (p2 * x * x, nf * p2 * x, nf * (nf - 1.0) * p2)
        }
    }
}

/// atan2(y, x) and its partial derivatives: (value, d/dy, d/dx, d2/dy2, d2/dydx, d2/dx2).
#[inline(always)]
pub(crate) fn atan2_parts(y: f64, x: f64) -> (f64, f64, f64, f64, f64, f64) {
    let r2 = x * x + y * y;
    let q = 1.0 / (r2 * r2);
    (y.atan2(x), x / r2, -y / r2, -2.0 * x * y * q, (y * y - x * x) * q, 2.0 * x * y * q)
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum Unary {
    Recip,
    Sqrt,
    Exp,
    Ln,
    Sin,
    Cos,
    Tan,
    Atan,
    Tanh,
    Abs,
}

/// The `Scalar` methods of a dual type, written once over its `chain`, `powi_` and `atan2_`.
macro_rules! scalar_methods {
    () => {
        #[inline(always)]
        fn re(&self) -> f64 {
            self.re
        }
        #[inline(always)]
        fn recip(&self) -> Self {
            self.chain(crate::ad::unary(crate::ad::Unary::Recip, self.re))
        }
        #[inline(always)]
        fn powi(&self, n: i32) -> Self {
            self.chain(crate::ad::powi_parts(self.re, n))
        }
        #[inline(always)]
        fn sqrt(&self) -> Self {
            self.chain(crate::ad::unary(crate::ad::Unary::Sqrt, self.re))
        }
        #[inline(always)]
        fn exp(&self) -> Self {
            self.chain(crate::ad::unary(crate::ad::Unary::Exp, self.re))
        }
        #[inline(always)]
        fn ln(&self) -> Self {
            self.chain(crate::ad::unary(crate::ad::Unary::Ln, self.re))
        }
        #[inline(always)]
        fn sin(&self) -> Self {
            self.chain(crate::ad::unary(crate::ad::Unary::Sin, self.re))
        }
        #[inline(always)]
        fn cos(&self) -> Self {
            self.chain(crate::ad::unary(crate::ad::Unary::Cos, self.re))
        }
        #[inline(always)]
        fn sin_cos(&self) -> (Self, Self) {
            let (s, c) = self.re.sin_cos();
            (self.chain((s, c, -s)), self.chain((c, -s, -c)))
        }
        #[inline(always)]
        fn tan(&self) -> Self {
            self.chain(crate::ad::unary(crate::ad::Unary::Tan, self.re))
        }
        #[inline(always)]
        fn atan(&self) -> Self {
            self.chain(crate::ad::unary(crate::ad::Unary::Atan, self.re))
        }
        #[inline(always)]
        fn atan2(&self, x: Self) -> Self {
            self.binary(&x, crate::ad::atan2_parts(self.re, x.re))
        }
        #[inline(always)]
        fn tanh(&self) -> Self {
            self.chain(crate::ad::unary(crate::ad::Unary::Tanh, self.re))
        }
        #[inline(always)]
        fn abs(&self) -> Self {
            self.chain(crate::ad::unary(crate::ad::Unary::Abs, self.re))
        }
    };
}
pub(crate) use scalar_methods;

/// The operator impls of a dual type (`$t` with const parameters `$($c),*`), written once over
/// its `constant`, `mul_dual`, `add_dual`, `scale`, `divide` and `shift` methods.
macro_rules! dual_ops {
    ($t:ident < $(const $c:ident : usize),* >) => {
        impl<$(const $c: usize),*> From<f64> for $t<$($c),*> {
            #[inline(always)]
            fn from(v: f64) -> Self {
                Self::constant(v)
            }
        }
        impl<$(const $c: usize),*> std::ops::Add for $t<$($c),*> {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                self.add_dual(&o, 1.0)
            }
        }
        impl<$(const $c: usize),*> std::ops::Sub for $t<$($c),*> {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                self.add_dual(&o, -1.0)
            }
        }
        impl<$(const $c: usize),*> std::ops::Mul for $t<$($c),*> {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: Self) -> Self {
                self.mul_dual(&o)
            }
        }
        impl<$(const $c: usize),*> std::ops::Div for $t<$($c),*> {
            type Output = Self;
            #[inline(always)]
            fn div(self, o: Self) -> Self {
                // The value as an exact quotient (as f64 gives it), the derivatives via 1/o.
                let mut q = self.mul_dual(&crate::ad::Scalar::recip(&o));
                q.re = self.re / o.re;
                q
            }
        }
        impl<$(const $c: usize),*> std::ops::Neg for $t<$($c),*> {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                self.scale(-1.0)
            }
        }
        impl<$(const $c: usize),*> std::ops::Add<f64> for $t<$($c),*> {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: f64) -> Self {
                self.shift(o)
            }
        }
        impl<$(const $c: usize),*> std::ops::Sub<f64> for $t<$($c),*> {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: f64) -> Self {
                self.shift(-o)
            }
        }
        impl<$(const $c: usize),*> std::ops::Mul<f64> for $t<$($c),*> {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: f64) -> Self {
                self.scale(o)
            }
        }
        impl<$(const $c: usize),*> std::ops::Div<f64> for $t<$($c),*> {
            type Output = Self;
            #[inline(always)]
            fn div(self, o: f64) -> Self {
                self.divide(o)
            }
        }
        impl<$(const $c: usize),*> std::ops::AddAssign for $t<$($c),*> {
            #[inline(always)]
            fn add_assign(&mut self, o: Self) {
                *self = *self + o;
            }
        }
        impl<$(const $c: usize),*> std::ops::SubAssign for $t<$($c),*> {
            #[inline(always)]
            fn sub_assign(&mut self, o: Self) {
                *self = *self - o;
            }
        }
        impl<$(const $c: usize),*> std::ops::MulAssign for $t<$($c),*> {
            #[inline(always)]
            fn mul_assign(&mut self, o: Self) {
                *self = *self * o;
            }
        }
        impl<$(const $c: usize),*> std::ops::DivAssign for $t<$($c),*> {
            #[inline(always)]
            fn div_assign(&mut self, o: Self) {
                *self = *self / o;
            }
        }
        impl<$(const $c: usize),*> std::ops::AddAssign<f64> for $t<$($c),*> {
            #[inline(always)]
            fn add_assign(&mut self, o: f64) {
                self.re += o;
            }
        }
        impl<$(const $c: usize),*> std::ops::SubAssign<f64> for $t<$($c),*> {
            #[inline(always)]
            fn sub_assign(&mut self, o: f64) {
                self.re -= o;
            }
        }
        impl<$(const $c: usize),*> std::ops::MulAssign<f64> for $t<$($c),*> {
            #[inline(always)]
            fn mul_assign(&mut self, o: f64) {
                *self = self.scale(o);
            }
        }
        impl<$(const $c: usize),*> std::ops::DivAssign<f64> for $t<$($c),*> {
            #[inline(always)]
            fn div_assign(&mut self, o: f64) {
                *self = self.divide(o);
            }
        }
    };
}
pub(crate) use dual_ops;

#[cfg(any(test, feature = "num-dual-reference"))]
mod num_dual_ref;
#[cfg(test)]
mod tests;

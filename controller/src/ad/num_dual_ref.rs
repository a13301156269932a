//! num-dual's `Dual2SVec64` as a [`Scalar`]: the independent implementation our dual numbers
//! are tested against (`ad/tests.rs`) and benchmarked beside (`benches/ad.rs`, with the
//! `num-dual-reference` feature). Not used by the solvers.

use super::Scalar;
use num_dual::{Dual2SVec64, DualNum};

/// num-dual's second-order vector dual number as a [`Scalar`].
impl<const N: usize> Scalar for Dual2SVec64<N> {
    fn re(&self) -> f64 {
        self.re
    }
    fn recip(&self) -> Self {
        DualNum::recip(self)
    }
    fn powi(&self, n: i32) -> Self {
        DualNum::powi(self, n)
    }
    fn sqrt(&self) -> Self {
        DualNum::sqrt(self)
    }
    fn exp(&self) -> Self {
        DualNum::exp(self)
    }
    fn ln(&self) -> Self {
        DualNum::ln(self)
    }
    fn sin(&self) -> Self {
        DualNum::sin(self)
    }
    fn cos(&self) -> Self {
        DualNum::cos(self)
    }
    fn sin_cos(&self) -> (Self, Self) {
        DualNum::sin_cos(self)
    }
    fn tan(&self) -> Self {
        DualNum::tan(self)
    }
    fn atan(&self) -> Self {
        DualNum::atan(self)
    }
    fn atan2(&self, x: Self) -> Self {
        DualNum::atan2(self, x)
    }
    fn tanh(&self) -> Self {
        DualNum::tanh(self)
    }
    fn abs(&self) -> Self {
        num_traits_abs(self)
    }
}

fn num_traits_abs<const N: usize>(x: &Dual2SVec64<N>) -> Dual2SVec64<N> {
    if x.re >= 0.0 {
        *x
    } else {
        -*x
    }
}

//! Vehicle models for the optimal-control problems, written once and generic over the scalar type.
//!
//! Every function takes a [`Scalar`]: `f64` for plain evaluation, or a num-dual number
//! (first- or second-order, vector-valued) for exact Jacobians and Hessians.

pub mod bicycle;
pub mod params;
pub mod tire;

pub use bicycle::{ConstantSpeed2Dof, VariableSpeed3Dof};
pub use params::VehicleParams;
pub use tire::{LateralTire, PacejkaLateral};

use num_dual::DualNum;

/// The scalar every model function is written for: `f64` or a num-dual number over `f64`.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// Constant lift: `c::<S>(2.0)`.
#[inline(always)]
pub fn c<S: Scalar>(v: f64) -> S {
    S::from(v)
}

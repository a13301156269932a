//! Vehicle models for the optimal-control problems, written once and generic over the scalar type.
//!
//! Every function takes a [`Scalar`]: `f64` for plain evaluation, or a dual number of
//! [`crate::ad`] (first- or second-order, vector-valued) for exact Jacobians and Hessians.

pub mod bicycle;
pub mod params;
pub mod tire;

pub use bicycle::{ConstantSpeed2Dof, VariableSpeed3Dof};
pub use params::VehicleParams;
pub use tire::{LateralTire, PacejkaLateral};

pub use crate::ad::Scalar;

/// Constant lift: `c::<S>(2.0)`.
#[inline(always)]
pub fn c<S: Scalar>(v: f64) -> S {
    S::from(v)
}

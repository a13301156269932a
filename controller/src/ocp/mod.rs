//! Multi-phase optimal control problems (Ch. 5.2, 6.2) and their Legendre-Gauss-Radau
//! transcription into a sparse NLP for the SQP solver in [`crate::nlp`].
//!
//! Build an [`Ocp`] from a model implementing [`OcpModel`] and one [`Phase`] per region of the
//! sequence, transcribe it with [`Transcription::new`], pick an initial point with a [`Guess`],
//! solve with [`crate::nlp::SqpSolver`] or [`crate::nlp::IpmSolver`], and read the result with
//! [`Transcription::plan`].
//!
//! ```text
//! let model = VariableSpeedOcp::new(target, (x0[0], x0[1]));          // or ConstantSpeedOcp
//! let (xl, xh) = model.state_bounds();                                // (ConstantSpeedOcp: state_bounds(delta_max))
//! let (ul, uh) = model.control_bounds();
//! let phases = regions.iter().map(|poly| Phase::new(8, 2, 8)          // nx, nu, LGR points
//!         .mesh(1, 8)                                                  // intervals, points
//!         .params(region_rows(poly))                                   // A x + B y <= C (4.2)
//!         .state_bounds(xl.clone(), xh.clone())
//!         .control_bounds(ul.clone(), uh.clone())
//!         .duration(0.05, 20.0)).collect();
//! let ocp = Ocp::new(model, phases).initial_state(&x0).horizon(tp_min, tp_max);
//! let tr = Transcription::new(ocp)?;
//! let guess = tr.model().polyline_guess(&x0, &waypoints, durations); // or Guess::Rollout / previous plan.shifted_guess(te)
//! let solver = SqpSolver::new(SqpSettings::default());
//! let res = solver.solve(&tr, &WarmStart { x: tr.initial_point(&guess)?, ..Default::default() });
//! match res.status { Status::Converged | Status::Acceptable => {}, _ => { /* fail-safe */ } }
//! let plan = tr.plan(&res.x);                                          // plan.sample(t), plan.horizon()
//! let next = solver.solve(&tr_next, &res.warm_start());               // same structure: primal + duals
//! ```

pub mod catalog;
mod derivs;
pub mod formulations;
pub mod guess;
pub mod lgr;
pub mod robust;
pub mod transcription;

pub use guess::Guess;
pub use transcription::{PhasePlan, Plan, Transcription};

use crate::models::Scalar;
use serde::{Deserialize, Serialize};

/// What a formulation (constant speed, variable speed, robust, test problems) provides.
///
/// All functions are written once for any [`Scalar`], so the transcription gets exact first
/// and second derivatives from dual numbers. `p` is the phase parameter vector of
/// [`Phase::params`] (for the vehicle formulations: the region's half-plane rows).
///
/// Which variables a node's Hessian depends on is probed once per phase, at three
/// pseudo-random points: a function may branch on values (`if`, `max`), but the set of
/// variables that enter it nonlinearly must not depend on the branch taken.
pub trait OcpModel {
    /// State dimension.
    fn nx(&self) -> usize;
    /// Control dimension.
    fn nu(&self) -> usize;
    /// Number of path constraints in a phase with parameters `p`.
    fn n_path(&self, _p: &[f64]) -> usize {
        0
    }
    /// Number of event (boundary) constraints on (x(0), x(T_p), T_p).
    fn n_event(&self) -> usize {
        0
    }
    /// x' = f(x, u, p).
    fn dynamics<S: Scalar>(&self, x: &[S], u: &[S], p: &[f64], dx: &mut [S]);
    /// Path constraints g(x, u, p), bounded by [`OcpModel::path_bounds`].
    fn path<S: Scalar>(&self, _x: &[S], _u: &[S], _p: &[f64], _g: &mut [S]) {}
    /// Bounds of the path constraints (default: g <= 0).
    fn path_bounds(&self, _p: &[f64], lo: &mut [f64], hi: &mut [f64]) {
        lo.fill(f64::NEG_INFINITY);
        hi.fill(0.0);
    }
    /// Lagrange integrand.
    fn lagrange<S: Scalar>(&self, _x: &[S], _u: &[S], _p: &[f64]) -> S {
        S::from(0.0)
    }
    /// Dynamics (into `dx`), path constraints (into `g`) and the Lagrange integrand (returned)
    /// at one node in one call. Models whose three functions share intermediate quantities
    /// (tire forces) override it to compute them once; it must equal the three methods.
    fn node<S: Scalar>(&self, x: &[S], u: &[S], p: &[f64], dx: &mut [S], g: &mut [S]) -> S {
        self.dynamics(x, u, p, dx);
        self.path(x, u, p, g);
        self.lagrange(x, u, p)
    }
    /// Mayer term of (x(0), x(T_p), T_p).
    fn mayer<S: Scalar>(&self, _x0: &[S], _xf: &[S], _tp: S) -> S {
        S::from(0.0)
    }
    /// Event constraints e(x(0), x(T_p), T_p).
    fn events<S: Scalar>(&self, _x0: &[S], _xf: &[S], _tp: S, _e: &mut [S]) {}
    /// Bounds of the event constraints (default: e = 0).
    fn event_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        lo.fill(0.0);
        hi.fill(0.0);
    }
}

/// One phase: its mesh, parameters and bounds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Phase {
    /// Phase parameters passed to every model function (e.g. half-plane rows A, B, C).
    pub params: Vec<f64>,
    /// Number of LGR points of each mesh interval (the p of hp); intervals split the phase equally.
    pub mesh: Vec<usize>,
    pub x_lo: Vec<f64>,
    pub x_hi: Vec<f64>,
    pub u_lo: Vec<f64>,
    pub u_hi: Vec<f64>,
    /// Bounds of the duration T^i; the lower bound is raised to at least 1e-6 (a zero-length
    /// phase makes the time scaling singular).
    pub duration: (f64, f64),
    /// Also impose the path constraints at the phase's end point (with the last control), so
    /// the point where the vehicle changes region lies in both regions.
    pub constrain_end: bool,
}

impl Phase {
    /// A phase with one interval of `degree` LGR points and unbounded states and controls.
    pub fn new(nx: usize, nu: usize, degree: usize) -> Self {
        Self {
            params: Vec::new(),
            mesh: vec![degree],
            x_lo: vec![f64::NEG_INFINITY; nx],
            x_hi: vec![f64::INFINITY; nx],
            u_lo: vec![f64::NEG_INFINITY; nu],
            u_hi: vec![f64::INFINITY; nu],
            duration: (1e-3, f64::INFINITY),
            constrain_end: true,
        }
    }
    /// Split into `intervals` equal intervals of `degree` points each.
    pub fn mesh(mut self, intervals: usize, degree: usize) -> Self {
        self.mesh = vec![degree.max(1); intervals.max(1)];
        self
    }
    pub fn params(mut self, p: Vec<f64>) -> Self {
        self.params = p;
        self
    }
    pub fn state_bounds(mut self, lo: Vec<f64>, hi: Vec<f64>) -> Self {
        self.x_lo = lo;
        self.x_hi = hi;
        self
    }
    pub fn control_bounds(mut self, lo: Vec<f64>, hi: Vec<f64>) -> Self {
        self.u_lo = lo;
        self.u_hi = hi;
        self
    }
    pub fn duration(mut self, lo: f64, hi: f64) -> Self {
        self.duration = (lo, hi);
        self
    }
    pub fn constrain_end(mut self, yes: bool) -> Self {
        self.constrain_end = yes;
        self
    }
}

/// A multi-phase OCP, eqs. (5.1)-(5.8) and (6.1)-(6.10).
#[derive(Clone, Debug)]
pub struct Ocp<M> {
    pub model: M,
    pub phases: Vec<Phase>,
    /// Fixed initial state components xi(T^0) = xi^0 (5.7)/(6.30); `None` leaves one free.
    pub initial_state: Vec<Option<f64>>,
    /// T_p,min <= sum_i T^i <= T_p,max (5.8)/(6.10).
    pub horizon: (f64, f64),
}

impl<M: OcpModel> Ocp<M> {
    pub fn new(model: M, phases: Vec<Phase>) -> Self {
        let nx = model.nx();
        Self { model, phases, initial_state: vec![None; nx], horizon: (0.0, f64::INFINITY) }
    }
    pub fn initial_state(mut self, x0: &[f64]) -> Self {
        self.initial_state = x0.iter().map(|&v| Some(v)).collect();
        self
    }
    pub fn horizon(mut self, lo: f64, hi: f64) -> Self {
        self.horizon = (lo, hi);
        self
    }
}

/// Why an OCP could not be transcribed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OcpError {
    #[error("the OCP has no phases")]
    NoPhases,
    #[error("phase {phase}: {what} has length {got}, expected {expected}")]
    Dimension { phase: usize, what: &'static str, got: usize, expected: usize },
    #[error("phase {phase}: empty mesh or a mesh interval without points")]
    Mesh { phase: usize },
    #[error("{0} variables in one derivative block; at most 32 are supported")]
    BlockTooLarge(usize),
    #[error("initial-state length {got}, expected {expected}")]
    InitialState { got: usize, expected: usize },
    #[error("inconsistent bounds: {0}")]
    Bounds(String),
    #[error("initial guess: {0}")]
    Guess(String),
}

#[cfg(test)]
mod tests;

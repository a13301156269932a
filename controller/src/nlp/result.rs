//! What a solve returns, whichever solver made it: the [`Status`], the [`NlpResult`] with its
//! [`NlpStats`], and the [`WarmStart`] a solve starts from.

use serde::{Deserialize, Serialize};

/// Outcome of a solve. Outcomes are statuses, not errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Status {
    /// KKT conditions met to the tolerances.
    Converged,
    /// Met the looser acceptable tolerances for `acceptable_iter` iterations, or could make no
    /// more progress while acceptable.
    Acceptable,
    /// Converged to a stationary point of the constraint violation that is not feasible.
    Infeasible,
    IterationLimit,
    TimeLimit,
    /// NaN/inf from a model evaluation, or the QP solver failed.
    NumericalFailure,
}

impl Status {
    /// A point that may be used (`Converged` or `Acceptable`).
    pub fn ok(&self) -> bool {
        matches!(self, Self::Converged | Self::Acceptable)
    }
}

/// Primal and dual starting point (e.g. the previous MPC solution).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WarmStart {
    pub x: Vec<f64>,
    /// Constraint multipliers (length m), empty for none.
    pub lambda: Vec<f64>,
    /// Bound multipliers (length n), empty for none.
    pub z_bounds: Vec<f64>,
}

/// KKT residuals of an iterate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Residuals {
    /// Unscaled infinity norm of grad f + J^T lambda + z.
    pub stationarity: f64,
    /// Infinity norm of the constraint violation.
    pub feasibility: f64,
    pub complementarity: f64,
    /// IPOPT-style dual scaling s_d >= 1.
    pub dual_scale: f64,
}

/// Counters of a solve. Fields that belong to one solver stay 0 in the other's results.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NlpStats {
    /// Outer iterations (SQP steps or interior-point iterations).
    pub iterations: usize,
    /// SQP: Clarabel iterations, summed over the QP subproblems.
    pub qp_iterations: u64,
    /// Interior point: LDL^T factorisations of the KKT matrix, inertia corrections included.
    #[serde(default)]
    pub kkt_factorizations: u64,
    /// SQP: iterations whose linearisation was inconsistent (elastic QPs).
    pub elastic_iterations: usize,
    /// Accepted second-order-correction steps.
    pub soc_steps: usize,
    /// Interior point: steps of the feasibility restoration phase.
    #[serde(default)]
    pub restoration_iterations: usize,
    pub solve_time: f64,
    /// Time in function and Jacobian evaluations (incl. line search) [s].
    pub time_eval: f64,
    /// Time in Hessian evaluation (and the SQP's PSD clipping) [s].
    pub time_hess: f64,
    /// Time computing the steps [s]: the QP solver (SQP, setup and solve) or the KKT
    /// factorisations and solves (interior point).
    pub time_step: f64,
    pub residuals: Residuals,
}

/// Result of a solve, by either solver.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NlpResult {
    pub status: Status,
    pub x: Vec<f64>,
    pub objective: f64,
    pub lambda: Vec<f64>,
    pub z_bounds: Vec<f64>,
    pub stats: NlpStats,
}

impl NlpResult {
    /// The primal-dual point to warm start the next solve of the same structure.
    pub fn warm_start(&self) -> WarmStart {
        WarmStart { x: self.x.clone(), lambda: self.lambda.clone(), z_bounds: self.z_bounds.clone() }
    }
}

//! The NLMPC: at every execution horizon, the safe region's region sequences become one
//! multi-phase OCP each (solved in parallel), the lowest-cost plan wins, and its commands
//! over the execution horizon go to the plant.
//!
//! A controller is built from two parts that plug together (as acados builds one from a
//! formulation, a transcription and a solver):
//! - a [`Formulation`] ([`formulation`]): the OCPs of a step (one per region sequence, or one
//!   per sequence and opening arc of its terminal region, as Ch. 5 does), each with its initial
//!   guess, and the commands of a solved plan; [`constant_speed`] is the Ch. 5 one;
//! - the [`driver`]: perception of the scan, the sequences solved in parallel through one NLP
//!   dispatch, the fail-safes (polar partition, reduced margins, least violation, the rest of
//!   the previous plan), the aggregation over sequences and the OCP dump, written once.

pub mod constant_speed;
pub mod driver;
pub mod formulation;
pub mod robust;

pub use driver::{Aggregation, DriverSettings, Nlmpc};
pub mod variable_speed;
pub mod warm;

pub use formulation::{Formulation, Job, PlanOutputs, StepContext};

use crate::nlp::Status;
use serde::{Serialize, Serializer};
use std::fmt;

/// How one OCP ended: the solver's status, or the reason it was never handed to a solver.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveStatus {
    Solved(Status),
    /// The OCP could not be transcribed or its guess not placed (the message says why).
    NotSolved(String),
    /// Not solved: a lower bound of its objective was no better than the best objective
    /// already solved at the step ([`Formulation::objective_lower_bound`]).
    Skipped {
        bound: f64,
        best: f64,
    },
}

impl SolveStatus {
    /// A plan that may be executed (`Converged` or `Acceptable`).
    pub fn ok(&self) -> bool {
        matches!(self, Self::Solved(Status::Converged | Status::Acceptable))
    }
}

impl fmt::Display for SolveStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Solved(s) => write!(f, "{s:?}"),
            Self::NotSolved(why) => f.write_str(why),
            Self::Skipped { bound, best } => write!(f, "Skipped (bound {bound:.5} >= best {best:.5})"),
        }
    }
}

impl Serialize for SolveStatus {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// Where an OCP's solve started.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveStart {
    /// From the formulation's guess.
    #[default]
    Cold,
    /// From a plan of the previous step, shifted and mapped onto the sequence ([`warm`]).
    Warm,
    /// The warm solve failed and the OCP was solved again from the formulation's guess (the
    /// record's iterations and time are both solves').
    WarmThenCold,
    /// The SQP's solve, from the interior point's start, of an OCP the interior point left
    /// without a plan on a step where no OCP gave one ([`driver::DriverSettings::sqp_rescue`]).
    SqpRescue,
}

/// What one OCP solve did (recorded for every OCP of every step).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveRecord {
    /// Time of the MPC step [s].
    pub t: f64,
    /// Terminal region of the sequence and its length.
    pub terminal: usize,
    pub regions: usize,
    pub status: SolveStatus,
    pub objective: f64,
    pub iterations: usize,
    /// Wall time of the solve [ms].
    pub solve_ms: f64,
    /// Where the solve started.
    pub start: SolveStart,
}

/// The plan chosen at one MPC step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepPlan {
    /// Time of the step [s].
    pub t: f64,
    /// Predicted front-centre path (x, y) [m].
    pub path: Vec<(f64, f64)>,
    /// Steering angle commands at the command sample, from the step's time [rad].
    pub steering: Vec<f64>,
    /// Reference speed at the command sample, from the step's time [m/s] (variable-speed
    /// formulations; empty otherwise).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub speed: Vec<f64>,
    /// Planned longitudinal acceleration a_x at the command sample [m/s^2] (formulations
    /// that plan it; empty otherwise).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub acceleration: Vec<f64>,
    /// Predicted rear wheel loads (left, right) at the command sample [N] (formulations that
    /// predict them; empty otherwise).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub rear_loads: Vec<[f64; 2]>,
    /// The formulation's state at the end of the execution horizon the next step starts
    /// from ([`PlanOutputs::handover`]; empty for a fall-back plan).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub handover: Vec<f64>,
    /// Prediction horizon of the plan [s].
    pub horizon: f64,
    /// Why the step fell back to the previous plan, if it did.
    pub failsafe: Option<String>,
}

impl StepPlan {
    /// The plan's commands at the command sample `sample` [s] (speed and acceleration where
    /// the formulation chooses them).
    pub fn commands(&self, sample: f64) -> crate::control::Commands {
        let some = |v: &Vec<f64>| (!v.is_empty()).then(|| v.clone());
        crate::control::Commands {
            sample,
            steering: self.steering.clone(),
            speed: some(&self.speed),
            acceleration: some(&self.acceleration),
        }
    }
}

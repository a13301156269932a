//! What an NLMPC formulation provides to the [`super::driver`]: the OCP of one region sequence
//! with its initial guess, and the commands of a solved plan. The transcription, the solver
//! and the fail-safes never know which formulation they serve.

use super::StepPlan;
use crate::control::VehicleState;
use crate::ocp::{Guess, Ocp, OcpModel, Plan};
use crate::perception::{PerceptionParams, Pose, Region, RegionGraph, RegionSequence, SafeRegion, TerminalMode};

/// The instant an OCP is built for.
#[derive(Clone, Copy, Debug)]
pub struct StepContext<'a> {
    /// Time of the MPC step [s].
    pub t: f64,
    /// The measured state the plan starts from.
    pub state: &'a VehicleState,
    /// The plan of the previous step, if any (its [`StepPlan::handover`] gives the initial
    /// values a formulation carries over from plan to plan, (6.30)).
    pub previous: Option<&'a StepPlan>,
}

/// What a solved plan hands the driver, sampled at the command sample from the plan's start.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanOutputs {
    /// Steering angles [rad].
    pub steering: Vec<f64>,
    /// Reference speeds [m/s] (formulations that choose the speed; empty otherwise).
    pub speed: Vec<f64>,
    /// Planned longitudinal accelerations a_x [m/s^2] (formulations that plan a_x; empty
    /// otherwise).
    pub acceleration: Vec<f64>,
    /// Predicted rear wheel loads (left, right) [N] (formulations that predict them).
    pub rear_loads: Vec<[f64; 2]>,
    /// The formulation's state at the end of the execution horizon that the next step
    /// starts from instead of the measurement (empty: none).
    pub handover: Vec<f64>,
}

/// One OCP to solve at a step: a region sequence and the formulation's variant of the OCP
/// over it (for example which opening the plan leaves through).
#[derive(Clone, Debug)]
pub struct Job<V> {
    pub sequence: RegionSequence,
    pub variant: V,
}

/// An NLMPC formulation (Ch. 5 constant speed, Ch. 6 variable speed, Ch. 7 robust).
pub trait Formulation: Sync {
    type Model: OcpModel + Sync;
    /// What distinguishes the OCPs of one sequence (`()` when there is one OCP per sequence).
    type Variant: Clone + Send + Sync + std::fmt::Debug + Default;

    /// A short name, recorded in the run's summary.
    fn name(&self) -> &'static str;

    /// The settings of the formulation, recorded in the run's summary.
    fn settings(&self) -> serde_json::Value;

    /// The steering bound of the OCPs [rad].
    fn steering_limit(&self) -> f64;

    /// Which openings are terminal regions for this formulation (Sec. 4.5: reachable by the
    /// extreme trajectories at constant speed; every opening at variable speed).
    fn terminal_mode(&self, params: &PerceptionParams, pose: Pose, range: f64) -> TerminalMode;

    /// The OCPs of a step over the safe region `sr` and its region graph (one per sequence,
    /// or more than one where the formulation has variants).
    fn jobs(&self, ctx: &StepContext, sr: &SafeRegion, graph: &RegionGraph) -> Vec<Job<Self::Variant>>;

    /// The multi-phase OCP over `regions` (the sequence in order, the start region first,
    /// the terminal region last) in its `variant`, from the step's state, and its initial guess.
    fn ocp(&self, ctx: &StepContext, regions: &[&Region], variant: &Self::Variant) -> (Ocp<Self::Model>, Guess);

    /// A short label of a variant for the OCP dump's file names ("" by default).
    fn variant_label(&self, _variant: &Self::Variant) -> String {
        String::new()
    }

    /// A lower bound of the objective of every feasible point of the OCP over `regions` in
    /// `variant`: a sequence whose bound is no better than the best objective already solved
    /// at the step cannot win and is not solved. Default: none (-inf).
    fn objective_lower_bound(&self, _ctx: &StepContext, _regions: &[&Region], _variant: &Self::Variant) -> f64 {
        f64::NEG_INFINITY
    }

    /// The vehicle state of the model state `x` (the inverse of the OCP's initial state), for
    /// the prediction over a latency; components the model lacks come from `measured`. `None`
    /// (the default): the formulation cannot say, and the driver plans from the measurement.
    fn vehicle_state(&self, _x: &[f64], _measured: &VehicleState) -> Option<VehicleState> {
        None
    }

    /// The deceleration [m/s^2, > 0] at which the fall-back brakes from the measured `state`
    /// when no OCP solves and the rest of the previous plan is no longer safe, for
    /// formulations that command the speed; `None` (the default): the fall-back keeps the
    /// speed (Ch. 5).
    fn failsafe_deceleration(&self, _state: &VehicleState) -> Option<f64> {
        None
    }

    /// The least reduced safety margin [m] a fall-back plan may use at the measured `state`
    /// (the driver's `reduced_margins` below it are skipped); 0 (the default): all of them.
    fn least_fallback_margin(&self, _state: &VehicleState) -> f64 {
        0.0
    }

    /// The commands and predictions of a solved plan at the command sample `sample`, from
    /// the plan's start to its horizon, and its handover at the execution horizon `execution`.
    fn outputs(&self, plan: &Plan, sample: f64, execution: f64) -> PlanOutputs;
}

/// The region of `sr` that holds the target when the target is within the LIDAR range
/// `r_lidar` of the vehicle at `st` and in the safe region the scan shows: then the box (5.21)
/// replaces the terminal terms (Sec. 5.2.4, 6.2.7). A target within range but in an
/// obstacle's shadow (or in the safety margin) is not detected: its box is outside every
/// region, so an OCP asked to end in it is infeasible whatever the sequence; such a target
/// keeps the terminal terms, as one beyond the range does.
pub fn target_region(target: (f64, f64), r_lidar: f64, st: &VehicleState, sr: &SafeRegion) -> Option<usize> {
    if (target.0 - st.x).hypot(target.1 - st.y) > r_lidar {
        return None;
    }
    let p = crate::perception::P2::new(target.0, target.1);
    sr.regions.iter().find(|r| r.violation(p) <= 0.0).map(|r| r.index)
}

/// The graph's region sequences, with the one to the target's region added when the target
/// region is not already a terminal region (the box is reachable only through it).
pub fn sequences_with_target(
    sr: &SafeRegion,
    graph: &RegionGraph,
    target_region: Option<usize>,
) -> Vec<RegionSequence> {
    let mut sequences = graph.sequences.clone();
    if let (Some(tr), Some(start)) = (target_region, graph.start_region) {
        if !sequences.iter().any(|q| q.terminal == tr) {
            sequences.extend(crate::perception::graph::sequence_to(sr, start, tr));
        }
    }
    sequences
}

/// The half-plane rows (4.2) of `region` as a phase's parameters [A_1, B_1, C_1, ...]. The
/// vehicle starts on the boundary of its start region (the LIDAR is a vertex of the scan
/// polygon): in the start region (`start`) a row the state `st` violates is relaxed by the
/// violation plus 1 cm, so the initial node is feasible.
pub fn phase_rows(region: &Region, st: &VehicleState, start: bool) -> Vec<f64> {
    let mut rows = Vec::with_capacity(3 * region.halfplanes.len());
    for h in &region.halfplanes {
        let viol = h.a * st.x + h.b * st.y - h.c;
        let c = if start && viol > -0.01 { h.c + viol.max(0.0) + 0.01 } else { h.c };
        rows.extend([h.a, h.b, c]);
    }
    rows
}

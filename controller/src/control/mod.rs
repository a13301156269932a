//! The controller side of the FMU boundary: the [`Controller`] seam that the closed loop runs
//! (every obstacle-avoidance controller implements it), and the low-level PI speed hold
//! ([`speed_hold`]) that turns a reference speed into wheel torque or pedals.

pub mod speed_hold;

use crate::perception::Scan;
use serde::{Deserialize, Serialize};

/// The obstacle-avoidance controllers of the thesis, by the chapter that defines them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The constant-speed NLMPC (Ch. 5).
    ConstantSpeed,
    /// The variable-speed NLMPC (Ch. 6).
    VariableSpeed,
    /// The exhaustive-search MPC of the model-fidelity study (Ch. 3, Appendix B).
    ExhaustiveSearch,
    /// The variable-speed NLMPC with the steering acceleration as the control and the
    /// worst-case parameter sets of the robustness study (Ch. 7: MPC0-MPC4, `--formulation`).
    Robust,
}

impl ControllerKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::ConstantSpeed => "constant-speed",
            Self::VariableSpeed => "variable-speed",
            Self::ExhaustiveSearch => "exhaustive-search",
            Self::Robust => "robust",
        }
    }
}

/// The measured vehicle state a controller starts from: the plant's outputs at the step, and
/// the steering angle being commanded (the plant's road-wheel angle is the command).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct VehicleState {
    /// Front-centre position [m] (the point of eqs 2.31-2.32) and yaw [rad].
    pub x: f64,
    pub y: f64,
    pub psi: f64,
    /// Body-frame longitudinal and lateral velocity [m/s], yaw rate [rad/s].
    pub u: f64,
    pub v: f64,
    pub r: f64,
    /// Road-wheel steering angle being commanded [rad].
    pub delta: f64,
    /// Longitudinal acceleration of the CoG [m/s^2].
    pub a_x: f64,
}

/// What a controller sees at one of its steps.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// Time [s].
    pub t: f64,
    pub state: VehicleState,
    /// The LIDAR scan taken at the vehicle's pose at `t`.
    pub scan: &'a Scan,
}

/// Commands for the next execution horizon, sampled every `sample` seconds from the step's
/// time; past the last sample the last one holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Commands {
    /// Command sample [s].
    pub sample: f64,
    /// Road-wheel steering angle [rad].
    pub steering: Vec<f64>,
    /// Reference speed for the speed hold [m/s]; `None`: the run's set speed (constant-speed
    /// controllers).
    pub speed: Option<Vec<f64>>,
    /// Planned longitudinal acceleration [m/s^2] at each sample (controllers that plan it),
    /// which the pedal feed-forward can use instead of the reference speed's slope
    /// (`closed_loop::FeedForwardSource`).
    pub acceleration: Option<Vec<f64>>,
}

impl Commands {
    /// The planned acceleration [m/s^2] over the sample holding `dt`: the controller's a_x
    /// where it gives one, else [`Self::speed_slope`]; `None` without either (or past the
    /// plan's end).
    pub fn planned_acceleration(&self, dt: f64) -> Option<f64> {
        match self.acceleration.as_deref() {
            Some(a) => a.get(self.index(dt)).copied(),
            None => self.speed_slope(dt),
        }
    }

    /// The slope of the reference speed over the sample holding `dt` [m/s^2], if there is a
    /// reference speed and a next sample.
    pub fn speed_slope(&self, dt: f64) -> Option<f64> {
        let k = self.index(dt);
        let v = self.speed.as_deref()?;
        let (a, b) = (v.get(k)?, v.get(k + 1)?);
        Some((b - a) / self.sample)
    }

    /// The sample holding `dt`.
    fn index(&self, dt: f64) -> usize {
        ((dt / self.sample) + 1e-9).floor().max(0.0) as usize
    }

    /// The commands at `dt` seconds after the step: (steering, reference speed if any).
    pub fn at(&self, dt: f64) -> (Option<f64>, Option<f64>) {
        let k = self.index(dt);
        let pick = |v: &[f64]| v.get(k.min(v.len().saturating_sub(1))).copied();
        (pick(&self.steering), self.speed.as_deref().and_then(pick))
    }
}

/// What a controller's step hands back: the commands, when it wants to be called next, and
/// what the run records about the step (plans and OCP solves; empty for controllers without).
#[derive(Clone, Debug)]
pub struct Step {
    pub commands: Commands,
    /// Time of the next step [s] (the step's time plus the execution horizon).
    pub next: f64,
    pub plan: Option<crate::mpc::StepPlan>,
    pub solves: Vec<crate::mpc::SolveRecord>,
}

/// The time a controller's step takes in the closed loop (`agv run --latency`): the plant
/// keeps running the commands in force meanwhile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Latency {
    /// A fixed latency [s] charged for every step (deterministic).
    Fixed(f64),
    /// Each step's own wall time (not deterministic).
    Measured,
}

/// A step taken with a [`Latency`]: the step, whose commands start at `origin` [s] and take
/// effect `latency` after the measurement, unless the step missed its deadline (the next
/// step's time): then the commands in force stay and the step's plan is the fall-back.
#[derive(Clone, Debug)]
pub struct DelayedStep {
    pub step: Step,
    pub origin: f64,
    /// The latency charged [s].
    pub latency: f64,
    pub missed_deadline: bool,
}

/// A controller the closed loop can run ([`crate::sim::closed_loop::run`]).
pub trait Controller {
    /// A short name (`constant-speed`, `variable-speed`, ...), recorded in the summary.
    fn name(&self) -> &str;
    /// The settings the controller runs with, recorded in `summary.json`.
    fn settings(&self) -> serde_json::Value;
    /// The steering bound the controller plans within [rad], drawn in the run's figure.
    fn steering_limit(&self) -> Option<f64> {
        None
    }
    /// Whether the controller predicts with the plant FMU itself and needs the plant's state
    /// at each step; the closed loop then calls [`Controller::plant_state`] before `step`.
    fn wants_plant_state(&self) -> bool {
        false
    }
    /// The plant's serialised state at the coming step's time (only when
    /// [`Controller::wants_plant_state`]).
    fn plant_state(&mut self, _state: crate::sim::plant::PlantState) {}
    /// One step from the observation.
    fn step(&mut self, obs: &Observation) -> Step;
    /// One step whose commands take effect a latency after the observation. By default the
    /// controller plans from the observation as in [`Controller::step`] (it does not
    /// predict), and its commands are read from the observation's time.
    fn step_delayed(&mut self, obs: &Observation, latency: Latency) -> DelayedStep {
        let started = std::time::Instant::now();
        let step = self.step(obs);
        let latency = match latency {
            Latency::Fixed(l) => l,
            Latency::Measured => started.elapsed().as_secs_f64(),
        };
        let missed_deadline = obs.t + latency > step.next + 1e-9;
        DelayedStep { origin: obs.t, latency, missed_deadline, step }
    }
}

#[cfg(test)]
mod tests {
    use super::Commands;

    #[test]
    fn the_planned_acceleration_is_the_plans_a_x_or_else_the_reference_slope() {
        // A plan braking from a_x = -1 m/s^2 at the jerk bound: its speed chord to the next
        // sample averages -1.125 m/s^2, its a_x starts at -1.
        let speed = vec![10.0, 9.94375, 9.875];
        let mut c = Commands { sample: 0.05, steering: vec![0.0; 3], speed: Some(speed), acceleration: None };
        assert!((c.planned_acceleration(0.01).unwrap() + 1.125).abs() < 1e-9);
        assert_eq!(c.planned_acceleration(0.12), None, "no slope past the last sample");
        c.acceleration = Some(vec![-1.0, -1.25, -1.5]);
        assert_eq!(c.planned_acceleration(0.01), Some(-1.0));
        assert!((c.speed_slope(0.01).unwrap() + 1.125).abs() < 1e-9);
        assert_eq!(c.planned_acceleration(0.05), Some(-1.25));
        assert_eq!(c.planned_acceleration(0.2), None, "past the plan's end the speed holds");
        assert_eq!(c.at(0.07), (Some(0.0), Some(9.94375)));
    }
}

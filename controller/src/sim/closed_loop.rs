//! The closed loop of Fig. 1.7 with the plant FMU: plant outputs -> LIDAR scan from the
//! plant's pose -> any [`Controller`] -> steering (and reference speed) commands at the
//! command sample -> the low-level speed hold at the communication step, in torque mode
//! (wheel torque) or pedal mode (throttle and brake into the plant's powertrain) -> plant
//! inputs. The run ends at the target (within sigma), on collision, wheel lift-off, when the
//! target is passed outside its box, or at the time-out.

use super::geometry;
use super::plant::{PlantConfig, PlantFmu, PlantInputs, PlantOutputs};
use crate::characterize::Limits;
use crate::control::speed_hold::SpeedHold;
use crate::control::{Commands, Controller, Latency, Observation, VehicleState};
use crate::fmu::Fmu;
use crate::mpc::{SolveRecord, SolveStart, SolveStatus, StepPlan};
use crate::scenario::Scenario;
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::time::Instant;

/// How the plant's longitudinal inputs are made from the reference speed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum LowLevel {
    /// Total wheel torque from the wheel-torque speed hold (`use_powertrain = false`; Ch. 3, 5).
    #[default]
    Torque,
    /// Throttle or brake from the PI speed controller into the plant's powertrain and brake
    /// (`use_powertrain = true`; Ch. 6-7).
    Pedal,
}

/// A closed-loop run to do: the world (scenario, LIDAR range), the plant's low-level mode,
/// and when a run ends and how it is judged. The controller is given separately.
#[derive(Clone, Debug)]
pub struct RunConfig {
    pub scenario: Scenario,
    /// Initial speed, and the set speed of the speed hold for controllers that give no
    /// reference speed [m/s].
    pub speed: f64,
    /// LIDAR range R_LIDAR [m].
    pub lidar_range: f64,
    pub low_level: LowLevel,
    /// Communication step of the plant and the speed hold [s].
    pub dt: f64,
    /// Time-out [s].
    pub time_limit: f64,
    /// Half-width of the acceptance box around the target [m] (sigma of (5.21), Table 5.2).
    pub sigma: f64,
    /// Tire load below which a run is a soft lift-off [N].
    pub soft_load: f64,
    /// Clearance of the body below which a run that touched nothing is a soft collision [m]
    /// (Ch. 7.6: inside the safety margin). The MPC keeps the front-centre point l_SM from
    /// the obstacles, and the body's side passes half the width nearer, so a body on plan
    /// keeps l_SM - W/2; the default 0.8 l_SM - W/2 leaves 20 % of l_SM for LIDAR noise,
    /// simplification and corner cutting between the nodes. A collision is contact: the body
    /// touching an obstacle, where the run stops.
    pub soft_distance: f64,
    /// Heading error at the target that makes the task incomplete [deg].
    pub heading_tolerance_deg: f64,
    /// Pedal mode: feed the planned acceleration forward into the PI's output through the
    /// plant's acceleration limits ([`PedalFeedForward`]); `None` is the thesis's PI alone.
    /// Default on: the PI alone lags a braking reference by 1.5-2 m/s on this plant, so the
    /// truck runs faster than its plan, turns harder than predicted and lifts a rear wheel
    /// (Ch. 6 test case 2: 5 of 5 seeds without, docs/results/ch6-results.md).
    pub pedal_feed_forward: Option<PedalFeedForward>,
    /// The time a controller step takes in the run ([`Controller::step_delayed`]): the plant
    /// keeps running the commands in force while the controller plans, and the new commands
    /// take effect that long after the measurement. `None` (the default): the plant pauses
    /// while the controller plans, and the commands take effect at the measurement.
    pub latency: Option<Latency>,
    /// Wall-time budget of the whole run [s]: past it, the run stops with the error
    /// [`OverWallBudget`] instead of going on (batch studies: a run is bounded, never a hang).
    /// `None` (the default): unbounded.
    pub wall_budget: Option<f64>,
    /// The plant's parameters that differ from the FMU's defaults, by FMI name (an uncertain
    /// plant of the robustness study, [`crate::robust::ParamSet::fmi_params`]); recorded in
    /// the summary.
    pub plant_params: Vec<(String, f64)>,
    /// State-measurement noise (Sec. 7.3): at each controller step the measured x, y and psi
    /// get independent uniform errors; `None` (the default): exact measurements.
    pub state_noise: Option<StateNoise>,
}

/// Uniform errors on the measured pose at each controller step (Sec. 7.3: +-2.5 m in x and
/// y, +-3 deg in psi). The LIDAR scans from the true pose, and the controller places the scan
/// at the pose it believes, so its safe region agrees with its belief.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateNoise {
    /// Half-width of the error in x and in y [m].
    pub position: f64,
    /// Half-width of the error in psi [rad].
    pub heading: f64,
    /// Seed of the errors (step k uses the k-th draw of this seed's stream).
    pub seed: u64,
}

impl StateNoise {
    /// Sec. 7.3's bounds with `seed`.
    pub fn thesis(seed: u64) -> Self {
        Self { position: 2.5, heading: 3f64.to_radians(), seed }
    }
}

/// The error of a run stopped by its wall-time budget ([`RunConfig::wall_budget`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the run exceeded its wall-time budget of {budget} s at simulated time {sim_time:.2} s")]
pub struct OverWallBudget {
    /// The budget [s].
    pub budget: f64,
    /// Simulated time reached [s].
    pub sim_time: f64,
}

/// The inverse pedal map of the feed-forward: at speed U, throttle t gives about
/// t (a_max(U) + r(U)) - r(U) and brake b about -b (|a_min(U)| - r(U)) - r(U), with a_max and
/// a_min the full-throttle and full-brake limits of the characterisation (6.17)-(6.18) and
/// r(U) the resistance (drag and rolling) per unit mass.
#[derive(Clone, Debug, PartialEq)]
pub struct PedalFeedForward {
    /// The truck's parameters with the characterisation's acceleration limits.
    vehicle: crate::models::VehicleParams,
    /// Which acceleration of the plan is fed forward.
    pub source: FeedForwardSource,
}

/// The planned acceleration the pedal feed-forward uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum FeedForwardSource {
    /// The slope of the reference speed over each command sample. Between a plan's points
    /// (up to a second apart) that is the chord's average acceleration from the first
    /// sample on, a step where the plan ramps a_x at its jerk bound.
    #[default]
    Slope,
    /// The plan's a_x state at each command sample (formulations that plan it; the slope
    /// otherwise): the jerk-bounded ramp the prediction model assumed.
    Acceleration,
}

impl PedalFeedForward {
    pub fn from_limits(limits: &Limits) -> Self {
        let a = &limits.acceleration;
        Self {
            vehicle: crate::models::VehicleParams {
                ax_max_poly: a.a_max_coeffs,
                ax_min_poly: a.a_min_coeffs,
                ..Default::default()
            },
            source: FeedForwardSource::default(),
        }
    }

    /// The pedal command in [-1, 1] that gives acceleration `a` [m/s^2] at speed `u` [m/s].
    pub fn command(&self, a: f64, u: f64) -> f64 {
        let p = &self.vehicle;
        let r = p.resistance(u) / p.mass;
        let (amax, amin) = (p.ax_max(u), p.ax_min(u));
        if a >= -r {
            ((a + r) / (amax + r).max(0.1)).clamp(0.0, 1.0)
        } else {
            -((-a - r) / (-amin - r).max(0.1)).clamp(0.0, 1.0)
        }
    }
}

impl RunConfig {
    /// Defaults: the scenario's speed and range (or the given ones), torque mode, the soft
    /// lift-off load of `limits`.
    pub fn new(scenario: Scenario, speed: Option<f64>, lidar_range: Option<f64>, limits: &Limits) -> Self {
        let speed = speed.unwrap_or(scenario.start.speed);
        let lidar_range = lidar_range.unwrap_or(scenario.lidar.range);
        let dist =
            ((scenario.target.x - scenario.start.x).powi(2) + (scenario.target.y - scenario.start.y).powi(2)).sqrt();
        Self {
            time_limit: 3.0 * dist / speed + 20.0,
            soft_distance: (0.8 * scenario.params.safety_margin - 0.5 * geometry::WIDTH).max(0.0),
            scenario,
            speed,
            lidar_range,
            low_level: LowLevel::Torque,
            dt: 0.01,
            sigma: 5.0,
            soft_load: limits.steering_limit.min_tire_load,
            heading_tolerance_deg: 10.0,
            pedal_feed_forward: Some(PedalFeedForward::from_limits(limits)),
            latency: None,
            wall_budget: None,
            plant_params: Vec::new(),
            state_noise: None,
        }
    }
}

impl RunConfig {
    /// What ends the run at sample `s`, if anything, with the target at `target`: the body
    /// touching an obstacle (collision), a tire load at zero (wheel lift-off, 1 N for
    /// round-off), the front centre inside the acceptance box, the target passed outside its
    /// box (the task cannot be completed any more: a constant-speed truck would circle back),
    /// or the time-out.
    pub fn end_reason(&self, s: &Sample, target: (f64, f64)) -> Option<EndReason> {
        let o = &s.out;
        let (dx, dy) = (target.0 - o.x, target.1 - o.y);
        if s.footprint_clearance <= 0.0 {
            Some(EndReason::Collision)
        } else if o.fz.iter().any(|&f| f <= 1.0) {
            Some(EndReason::WheelLiftOff)
        } else if dx.abs() <= self.sigma && dy.abs() <= self.sigma {
            Some(EndReason::TargetReached)
        } else if dx * o.psi.cos() + dy * o.psi.sin() < 0.0 && dx.hypot(dy) < 4.0 * self.sigma + geometry::LENGTH {
            Some(EndReason::TargetMissed)
        } else if s.t >= self.time_limit {
            Some(EndReason::TimeOut)
        } else {
            None
        }
    }

    /// The outcome class (Ch. 7.6) of a run that ended by `end`, from the body's least
    /// clearance [m], the least tire load [N] and the heading error at the target [deg].
    pub fn outcome(&self, end: EndReason, min_clearance: f64, min_load: f64, heading_error: Option<f64>) -> Outcome {
        match end {
            EndReason::Collision => Outcome::Collision,
            EndReason::WheelLiftOff => Outcome::WheelLiftOff,
            EndReason::TimeOut => Outcome::Timeout,
            EndReason::TargetMissed => Outcome::TaskIncomplete,
            EndReason::TargetReached if heading_error.is_some_and(|e| e >= self.heading_tolerance_deg) => {
                Outcome::TaskIncomplete
            }
            EndReason::TargetReached if min_clearance < self.soft_distance => Outcome::SoftCollision,
            EndReason::TargetReached if min_load < self.soft_load => Outcome::SoftLiftOff,
            EndReason::TargetReached => Outcome::Success,
        }
    }

    /// Refuse settings outside their valid range (`scenario::checks`: the same checks as the
    /// scenario file's keys and the CLI's flags) before anything runs.
    pub fn validate(&self) -> Result<()> {
        use crate::scenario::checks;
        checks::speed(self.speed, "speed U_0")?;
        checks::lidar_range(self.lidar_range, "LIDAR range R_LIDAR")?;
        checks::time_limit(self.time_limit, "time limit")?;
        checks::safety_margin(self.scenario.params.safety_margin, self.lidar_range, "l_SM")?;
        if let Some(Latency::Fixed(l)) = self.latency {
            anyhow::ensure!(
                l.is_finite() && (0.0..=10.0).contains(&l),
                "latency {l} s: a fixed latency must be in [0, 10] s"
            );
        }
        Ok(())
    }
}

/// One communication step of the run.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub t: f64,
    pub out: PlantOutputs,
    pub steering: f64,
    /// The speed hold's reference [m/s].
    pub speed_ref: f64,
    /// Total wheel torque (torque mode) [N m].
    pub drive_torque: f64,
    /// Throttle and brake [0, 1] (pedal mode).
    pub throttle: f64,
    pub brake: f64,
    /// Clearance of the front-centre point to the nearest obstacle [m].
    pub clearance: f64,
    /// Clearance of the body ([`geometry::footprint`]) to the nearest obstacle [m] (0: contact).
    pub footprint_clearance: f64,
}

/// Outcome classes (Ch. 7.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Success,
    Collision,
    WheelLiftOff,
    SoftCollision,
    SoftLiftOff,
    TaskIncomplete,
    Timeout,
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndReason {
    TargetReached,
    Collision,
    WheelLiftOff,
    /// Passed the target outside its box.
    TargetMissed,
    TimeOut,
}

impl fmt::Display for EndReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::TargetReached => "target reached",
            Self::Collision => "collision",
            Self::WheelLiftOff => "wheel lift-off",
            Self::TargetMissed => "target missed",
            Self::TimeOut => "time-out",
        })
    }
}

impl Serialize for EndReason {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// The metrics of a run (Ch. 3.3.1, 7.6), the controller with its settings, and its solver
/// statistics.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub outcome: Outcome,
    /// Why the run ended.
    pub ended_by: EndReason,
    /// The controller (`constant-speed`, ...) and the settings it ran with.
    pub controller: String,
    pub controller_settings: serde_json::Value,
    pub low_level: LowLevel,
    pub speed: f64,
    pub lidar_range: f64,
    /// T_total [s] (None if the target was not reached).
    pub time_to_target: Option<f64>,
    /// E_control = integral of |delta_f| dt [rad s] (eq. 3.1).
    pub control_effort: f64,
    /// Integral of |a_x| of the plant over the run [m/s] (Table 7.7's acceleration effort).
    pub acceleration_effort: f64,
    /// The plant's parameters that differ from the FMU's defaults ([`RunConfig::plant_params`]).
    pub plant_params: Vec<(String, f64)>,
    /// I_curvature = integral of |kappa| dt with kappa = omega_z / U [s/m] (eq. 3.2).
    pub curvature_integral: f64,
    pub average_speed: f64,
    pub min_tire_load: f64,
    /// Lowest plant rear tire load [N] (the loads (6.27) constrains).
    pub min_rear_tire_load: f64,
    /// Lowest predicted rear wheel load over the executed part of every plan [N]
    /// (controllers that predict it), beside [`Self::min_rear_tire_load`].
    pub min_predicted_rear_load: Option<f64>,
    /// Highest and lowest longitudinal speed [m/s].
    pub max_speed: f64,
    pub min_speed: f64,
    /// Shortest and longest prediction horizon T_p of the steps' plans [s].
    pub min_horizon: Option<f64>,
    pub max_horizon: Option<f64>,
    /// Minimum clearance of the body [m] (0: the body touched an obstacle).
    pub min_clearance: f64,
    /// Minimum clearance of the front-centre point, the point the MPC plans for [m].
    pub min_front_clearance: f64,
    pub heading_error_deg: Option<f64>,
    pub max_abs_steering_deg: f64,
    pub mpc_steps: usize,
    /// OCPs solved, and those skipped by their objective's lower bound.
    pub ocp_count: usize,
    pub skipped_ocps: usize,
    pub median_solve_ms: f64,
    pub p95_solve_ms: f64,
    pub max_solve_ms: f64,
    /// Solver iterations summed over every OCP, and the wall time of every solve summed [ms].
    pub ocp_iterations: usize,
    pub total_solve_ms: f64,
    /// OCPs started from the previous step's plan, and of those the ones solved again cold.
    pub warm_starts: usize,
    pub warm_then_cold: usize,
    /// OCPs the SQP solved again after the interior point left their step without a plan.
    #[serde(default)]
    pub sqp_rescues: usize,
    pub failsafe_count: usize,
    /// The latency mode of the run (`None`: the plant paused while the controller planned).
    pub latency: Option<Latency>,
    /// The latencies charged [s] (mean and largest over the steps) and the steps that missed
    /// their deadline (with a latency).
    pub mean_latency: Option<f64>,
    pub max_latency: Option<f64>,
    pub missed_deadlines: usize,
    pub sim_time: f64,
    pub wall_time: f64,
    /// Simulated time over wall time (> 1: faster than real time).
    pub real_time_factor: f64,
}

/// Everything a run produced.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub samples: Vec<Sample>,
    pub plans: Vec<StepPlan>,
    pub solves: Vec<SolveRecord>,
    /// The controller's steering bound [rad], if it has one (drawn in the figure).
    pub steering_limit: Option<f64>,
    pub summary: Summary,
}

fn wrap(a: f64) -> f64 {
    a.sin().atan2(a.cos())
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[k]
}

/// Below this speed [m/s] a reference of 0 holds the full brake (pedal mode).
const STANDSTILL: f64 = 0.5;

/// The speed hold of a low-level mode and what it makes of a reference speed.
struct LowLevelLoop {
    mode: LowLevel,
    hold: SpeedHold,
}

impl LowLevelLoop {
    fn new(mode: LowLevel, set_speed: f64) -> Self {
        let hold = match mode {
            LowLevel::Torque => SpeedHold::torque_mode(set_speed),
            LowLevel::Pedal => SpeedHold::pedal_mode(),
        };
        Self { mode, hold }
    }

    /// (drive torque, throttle, brake) for the reference speed `set` from the outputs `o`, with
    /// the pedal command `ff` fed forward (pedal mode).
    fn inputs(&mut self, set: f64, ff: f64, o: &PlantOutputs, dt: f64) -> (f64, f64, f64) {
        match self.mode {
            // The speed hold with the turn's drag fed forward: the thesis's controller ignored
            // the steering and drifted 0.3 m/s; ours overshot 0.5 m/s at 30 m/s after long
            // turns, enough to lift a wheel at delta_max.
            LowLevel::Torque => (self.hold.update_cornering(set, o.u, o.v, o.yaw_rate, dt), 0.0, 0.0),
            // Told to stop and (nearly) stopped: hold the brake, as a driver would; the PI's
            // small error at a crawl let the idling powertrain creep the truck on.
            LowLevel::Pedal if set <= 0.0 && o.u < STANDSTILL => (0.0, 0.0, 1.0),
            LowLevel::Pedal => {
                self.hold.feed_forward = ff;
                let (throttle, brake) = SpeedHold::pedals(self.hold.update(set, o.u, dt));
                (0.0, throttle, brake)
            }
        }
    }
}

/// The predicted rear wheel loads (left, right) [N] of the part of each plan that was
/// executed (from its step to the next, or to the run's end `t_end`), with their times [s],
/// assuming the plans' 0.05 s command sample.
pub fn executed_rear_loads(plans: &[StepPlan], t_end: f64) -> Vec<(f64, [f64; 2])> {
    const SAMPLE: f64 = 0.05;
    let mut out = Vec::new();
    for (k, p) in plans.iter().enumerate() {
        let until = plans.get(k + 1).map_or(t_end, |q| q.t);
        let n = (((until - p.t) / SAMPLE).ceil() as usize + 1).min(p.rear_loads.len());
        out.extend(p.rear_loads[..n].iter().enumerate().map(|(i, l)| (p.t + SAMPLE * i as f64, *l)));
    }
    out
}

/// Run `controller` in closed loop with the plant `fmu`.
pub fn run(fmu: &Fmu, cfg: &RunConfig, controller: &mut dyn Controller) -> Result<RunResult> {
    cfg.validate()?;
    let started = Instant::now();
    let sc = &cfg.scenario;
    let start = sc.start_pose();
    let mut plant = PlantFmu::start(
        fmu,
        "closed-loop",
        &PlantConfig {
            use_powertrain: cfg.low_level == LowLevel::Pedal,
            initial_speed: cfg.speed,
            initial_x: start.x,
            initial_y: start.y,
            initial_yaw: start.psi,
            params: cfg.plant_params.clone(),
        },
    )?;
    let mut low = LowLevelLoop::new(cfg.low_level, cfg.speed);
    let target = sc.target_point();
    let field = sc.field();
    let obstacles: Vec<Vec<(f64, f64)>> =
        sc.obstacle_polygons().iter().map(|p| p.iter().map(|q| (q.x, q.y)).collect()).collect();
    let mut lidar = sc.lidar_config();
    lidar.range = cfg.lidar_range;
    let (mut samples, mut plans, mut solves) = (Vec::new(), Vec::new(), Vec::new());
    let mut commands = Commands { sample: 1.0, steering: Vec::new(), speed: None, acceleration: None };
    let (mut cmd_t0, mut next_step, mut steer) = (0.0, 0.0, 0.0);
    let ended_by;
    let mut reached = None;
    let mut step_index = 0u64;
    // Commands computed but not yet in force: (time they take effect, their origin, commands).
    let mut pending: Option<(f64, f64, Commands)> = None;
    let (mut latencies, mut missed) = (Vec::new(), 0usize);
    loop {
        let t = plant.time();
        let o = *plant.outputs();
        if let Some(budget) = cfg.wall_budget {
            if started.elapsed().as_secs_f64() > budget {
                return Err(OverWallBudget { budget, sim_time: t }.into());
            }
        }
        if t >= next_step - 1e-9 {
            lidar.seed = sc.lidar.seed.wrapping_add(step_index);
            step_index += 1;
            let mut scan = field.scan(crate::perception::P2::new(o.x, o.y), o.psi, &lidar);
            let mut state =
                VehicleState { x: o.x, y: o.y, psi: o.psi, u: o.u, v: o.v, r: o.yaw_rate, delta: steer, a_x: o.a_x };
            if let Some(n) = &cfg.state_noise {
                use rand::{RngExt, SeedableRng};
                let mut rng =
                    rand_chacha::ChaCha8Rng::seed_from_u64(n.seed.wrapping_mul(1_000_003).wrapping_add(step_index));
                let mut err = |h: f64| if h > 0.0 { rng.random_range(-h..=h) } else { 0.0 };
                (state.x, state.y, state.psi) = (o.x + err(n.position), o.y + err(n.position), o.psi + err(n.heading));
                scan.origin = crate::perception::P2::new(state.x, state.y);
                scan.heading = state.psi;
            }
            if controller.wants_plant_state() {
                controller.plant_state(plant.serialize().with_context(|| format!("plant state at t = {t:.2} s"))?);
            }
            let obs = Observation { t, state, scan: &scan };
            let step = match cfg.latency {
                None => {
                    let step = controller.step(&obs);
                    pending = Some((t, t, step.commands.clone()));
                    step
                }
                Some(latency) => {
                    let d = controller.step_delayed(&obs, latency);
                    latencies.push(d.latency);
                    if d.missed_deadline {
                        missed += 1;
                    } else {
                        pending = Some((t + d.latency, d.origin, d.step.commands.clone()));
                    }
                    d.step
                }
            };
            next_step = step.next;
            plans.extend(step.plan);
            solves.extend(step.solves);
        }
        if pending.as_ref().is_some_and(|p| t >= p.0 - 1e-9) {
            if let Some((_, origin, c)) = pending.take() {
                (commands, cmd_t0) = (c, origin);
            }
        }
        let (s, u_ref) = commands.at(t - cmd_t0);
        steer = s.unwrap_or(steer);
        let speed_ref = u_ref.unwrap_or(cfg.speed);
        let ff = cfg.pedal_feed_forward.as_ref().map_or(0.0, |m| {
            let a = match m.source {
                FeedForwardSource::Slope => commands.speed_slope(t - cmd_t0),
                FeedForwardSource::Acceleration => commands.planned_acceleration(t - cmd_t0),
            };
            a.map_or(0.0, |a| m.command(a, o.u))
        });
        let (torque, throttle, brake) = low.inputs(speed_ref, ff, &o, cfg.dt);
        let inputs = PlantInputs { steering_angle: steer, drive_torque: torque, throttle, brake };
        let o = *plant.step(&inputs, cfg.dt).with_context(|| format!("plant step at t = {t:.2} s"))?;
        let clearance = geometry::point_clearance(&obstacles, (o.x, o.y));
        let footprint_clearance = geometry::clearance(&obstacles, o.x, o.y, o.psi);
        samples.push(Sample {
            t: plant.time(),
            out: o,
            steering: steer,
            speed_ref,
            drive_torque: torque,
            throttle,
            brake,
            clearance,
            footprint_clearance,
        });
        if let Some(end) = cfg.end_reason(samples.last().expect("just pushed"), (target.0, target.1)) {
            if end == EndReason::TargetReached {
                reached = Some(plant.time());
            }
            ended_by = end;
            break;
        }
    }
    let wall = started.elapsed().as_secs_f64();
    let dt = cfg.dt;
    let min_load = samples.iter().flat_map(|s| s.out.fz).fold(f64::INFINITY, f64::min);
    let min_clear = samples.iter().map(|s| s.footprint_clearance).fold(f64::INFINITY, f64::min);
    let last = samples.last().map(|s| s.out).unwrap_or_default();
    let heading_error_deg = target.2.filter(|_| reached.is_some()).map(|h| wrap(last.psi - h).abs().to_degrees());
    let outcome = cfg.outcome(ended_by, min_clear, min_load, heading_error_deg);
    // OCPs skipped by their bound are counted apart, not as solves.
    let skipped = solves.iter().filter(|s| matches!(s.status, SolveStatus::Skipped { .. })).count();
    let mut times: Vec<f64> =
        solves.iter().filter(|s| !matches!(s.status, SolveStatus::Skipped { .. })).map(|s| s.solve_ms).collect();
    times.sort_by(f64::total_cmp);
    let sim_time = samples.last().map(|s| s.t).unwrap_or(0.0);
    let summary = Summary {
        scenario: sc.name.clone(),
        outcome,
        ended_by,
        controller: controller.name().to_string(),
        controller_settings: controller.settings(),
        low_level: cfg.low_level,
        speed: cfg.speed,
        lidar_range: cfg.lidar_range,
        time_to_target: reached,
        control_effort: samples.iter().map(|s| s.steering.abs() * dt).sum(),
        acceleration_effort: samples.iter().map(|s| s.out.a_x.abs() * dt).sum(),
        plant_params: cfg.plant_params.clone(),
        curvature_integral: samples.iter().map(|s| (s.out.yaw_rate / s.out.u.max(0.1)).abs() * dt).sum(),
        average_speed: samples.iter().map(|s| s.out.u).sum::<f64>() / samples.len().max(1) as f64,
        min_tire_load: min_load,
        min_rear_tire_load: samples.iter().flat_map(|s| [s.out.fz[2], s.out.fz[3]]).fold(f64::INFINITY, f64::min),
        min_predicted_rear_load: executed_rear_loads(&plans, sim_time)
            .iter()
            .map(|(_, l)| l[0].min(l[1]))
            .reduce(f64::min),
        max_speed: samples.iter().map(|s| s.out.u).fold(f64::NEG_INFINITY, f64::max),
        min_speed: samples.iter().map(|s| s.out.u).fold(f64::INFINITY, f64::min),
        min_horizon: plans.iter().filter(|p| p.failsafe.is_none()).map(|p| p.horizon).reduce(f64::min),
        max_horizon: plans.iter().filter(|p| p.failsafe.is_none()).map(|p| p.horizon).reduce(f64::max),
        min_clearance: min_clear,
        min_front_clearance: samples.iter().map(|s| s.clearance).fold(f64::INFINITY, f64::min),
        heading_error_deg,
        max_abs_steering_deg: samples.iter().map(|s| s.steering.abs()).fold(0.0, f64::max).to_degrees(),
        mpc_steps: plans.len(),
        ocp_count: solves.len() - skipped,
        skipped_ocps: skipped,
        median_solve_ms: percentile(&times, 0.5),
        p95_solve_ms: percentile(&times, 0.95),
        max_solve_ms: times.last().copied().unwrap_or(0.0),
        ocp_iterations: solves.iter().map(|s| s.iterations).sum(),
        total_solve_ms: times.iter().sum(),
        warm_starts: solves.iter().filter(|s| matches!(s.start, SolveStart::Warm | SolveStart::WarmThenCold)).count(),
        sqp_rescues: solves.iter().filter(|s| s.start == SolveStart::SqpRescue).count(),
        warm_then_cold: solves.iter().filter(|s| s.start == SolveStart::WarmThenCold).count(),
        failsafe_count: plans.iter().filter(|p| p.failsafe.is_some()).count(),
        latency: cfg.latency,
        mean_latency: (!latencies.is_empty()).then(|| latencies.iter().sum::<f64>() / latencies.len() as f64),
        max_latency: latencies.iter().copied().reduce(f64::max),
        missed_deadlines: missed,
        sim_time,
        wall_time: wall,
        real_time_factor: sim_time / wall.max(1e-9),
    };
    Ok(RunResult { samples, plans, solves, steering_limit: controller.steering_limit(), summary })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In pedal mode a reference of 0 holds the full brake once the truck crawls; above
    /// the standstill speed, and for any other reference, the PI decides.
    #[test]
    fn a_stop_reference_holds_the_brake_at_a_crawl() {
        let mut low = LowLevelLoop::new(LowLevel::Pedal, 15.0);
        let crawl = PlantOutputs { u: 0.2, ..Default::default() };
        assert_eq!(low.inputs(0.0, 0.0, &crawl, 0.01), (0.0, 0.0, 1.0));
        let rolling = PlantOutputs { u: 1.0, ..Default::default() };
        let (_, throttle, brake) = low.inputs(0.0, 0.0, &rolling, 0.01);
        assert!(throttle == 0.0 && brake > 0.0 && brake < 1.0, "{throttle} {brake}");
        let (_, throttle, _) = low.inputs(2.0, 0.0, &crawl, 0.01);
        assert!(throttle > 0.0);
    }

    /// Test case 1's field and target (soft distance 0.8 x 3 - 1.08 = 1.32 m), soft lift-off
    /// below 500 N, plus a block behind the start.
    fn config() -> (RunConfig, Vec<Vec<(f64, f64)>>) {
        let mut sc = Scenario::load("ch5-tc1").unwrap();
        sc.obstacles.push(crate::scenario::Obstacle { rect: Some([-3.0, -4.0, 3.0, -1.0]), ..Default::default() });
        let mut cfg = RunConfig::new(sc, Some(20.0), Some(100.0), &Limits::default_hmmwv());
        cfg.soft_load = 500.0;
        let obstacles =
            cfg.scenario.obstacle_polygons().iter().map(|p| p.iter().map(|q| (q.x, q.y)).collect()).collect();
        (cfg, obstacles)
    }

    /// The verdict of the closed loop on a constructed trajectory of front-centre poses
    /// (x, y, psi) with the tire loads `fz`, 0.01 s apart: the run stops at the first sample
    /// that ends it, as `run` does.
    fn judge(poses: &[(f64, f64, f64)], fz: impl Fn(usize) -> [f64; 4]) -> (Option<EndReason>, Outcome, f64) {
        let (cfg, obstacles) = config();
        let target = (cfg.scenario.target.x, cfg.scenario.target.y);
        let mut samples = Vec::new();
        let mut end = None;
        for (k, &(x, y, psi)) in poses.iter().enumerate() {
            let out = PlantOutputs { x, y, psi, u: 20.0, fz: fz(k), ..Default::default() };
            let s = Sample {
                t: 0.01 * (k + 1) as f64,
                out,
                steering: 0.0,
                speed_ref: 20.0,
                drive_torque: 0.0,
                throttle: 0.0,
                brake: 0.0,
                clearance: geometry::point_clearance(&obstacles, (x, y)),
                footprint_clearance: geometry::clearance(&obstacles, x, y, psi),
            };
            samples.push(s);
            end = cfg.end_reason(&s, target);
            if end.is_some() {
                break;
            }
        }
        let min_clear = samples.iter().map(|s| s.footprint_clearance).fold(f64::INFINITY, f64::min);
        let min_load = samples.iter().flat_map(|s| s.out.fz).fold(f64::INFINITY, f64::min);
        let outcome = cfg.outcome(end.unwrap_or(EndReason::TimeOut), min_clear, min_load, Some(0.0));
        (end, outcome, min_clear)
    }

    fn straight(x: f64, y0: f64, y1: f64) -> Vec<(f64, f64, f64)> {
        let n = ((y1 - y0) / 0.2).round() as usize;
        (0..=n).map(|k| (x, y0 + 0.2 * k as f64, std::f64::consts::FRAC_PI_2)).collect()
    }

    const LOADS: [f64; 4] = [6000.0; 4];

    #[test]
    fn the_body_touching_an_obstacle_behind_the_front_centre_is_a_collision() {
        // Front centre 1.0 m ahead of the block's edge: the body reaches 3.9 m behind it.
        let (end, outcome, clear) = judge(&straight(0.0, 0.0, 10.0), |_| LOADS);
        assert_eq!((end, outcome, clear), (Some(EndReason::Collision), Outcome::Collision, 0.0));
    }

    /// Right of the first block (x in [-40, 8], y in [100, 120]) with the body's side `gap`
    /// from its face, left of the second (x in [-8, 38], y in [220, 240]) 3 m clear, then
    /// into the target's box.
    fn around(gap: f64) -> Vec<(f64, f64, f64)> {
        let mut poses = straight(8.0 + gap + 0.5 * geometry::WIDTH, 10.0, 200.0);
        poses.extend(straight(-8.0 - 3.0 - 0.5 * geometry::WIDTH, 200.0, 440.0));
        poses.extend(straight(0.0, 446.0, 450.0));
        poses
    }

    #[test]
    fn a_body_within_the_soft_distance_is_a_soft_collision_and_the_run_goes_on() {
        let (end, outcome, clear) = judge(&around(0.9), |_| LOADS);
        assert_eq!((end, outcome), (Some(EndReason::TargetReached), Outcome::SoftCollision));
        assert!((clear - 0.9).abs() < 1e-9, "{clear}");
        // 2 m clear is no soft collision.
        assert_eq!(judge(&around(2.0), |_| LOADS).1, Outcome::Success);
    }

    #[test]
    fn a_tire_load_at_zero_is_a_lift_off_and_a_low_one_a_soft_lift_off() {
        let lifted = |k: usize| if k == 100 { [6000.0, 0.5, 6000.0, 6000.0] } else { LOADS };
        let (end, outcome, _) = judge(&around(2.0), lifted);
        assert_eq!((end, outcome), (Some(EndReason::WheelLiftOff), Outcome::WheelLiftOff));
        let low = |k: usize| if k == 100 { [6000.0, 300.0, 6000.0, 6000.0] } else { LOADS };
        let (end, outcome, _) = judge(&around(2.0), low);
        assert_eq!((end, outcome), (Some(EndReason::TargetReached), Outcome::SoftLiftOff));
    }
}

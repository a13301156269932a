//! The variable-speed NLMPC of Ch. 6 as a [`Formulation`]: OCP (6.1)-(6.10) with the 3-DoF
//! model (6.11) (states [x, y, psi, U, V, omega_z, delta_f, a_x], controls [gamma_f, J_x]),
//! the bounds of Table 6.1, the acceleration limits a_x,min(U) <= a_x <= a_x,max(U) (6.15)
//! and the rear wheel loads >= F_z,threshold (6.27) as path constraints, the initial U, a_x
//! and delta_f from the previous plan (6.30), U(T_p) <= U_threshold (6.31), the end of the
//! plan within [R_LIDAR - R_sigma, R_LIDAR] of its start while the target is out of range
//! (6.32; with the terminal region's depth for R_LIDAR where obstacles hide the range arc,
//! [`VariableSpeed::view_depth`]) or the target's box (5.21) once it is in range and in
//! view, a free horizon T_p (6.10), every opening a terminal region (Sec. 4.5), and the cost
//! (6.33)-(6.34).
//!
//! The commands are the plan's steering angle and its speed U(t) as the reference speed of
//! the plant's PI speed controller (Fig. 6.8).

use super::driver::{DriverSettings, Nlmpc};
use super::formulation::{
    phase_rows, sequences_with_target, target_region, Formulation, Job, PlanOutputs, StepContext,
};
use crate::characterize::Limits;
use crate::models::VariableSpeed3Dof;
use crate::ocp::formulations::{vertex_mean, Target, VariableSpeedOcp};
use crate::ocp::{Guess, Ocp, Phase, Plan};
use crate::perception::{EdgeKind, PerceptionParams, Pose, Region, RegionGraph, SafeRegion, TerminalMode};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// Where the acceleration limits (6.17)-(6.18) come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum AccelLimits {
    /// The cubic fits of this plant's full-throttle / full-brake run (the limits file).
    #[default]
    Plant,
    /// The thesis's c1..c8 (Table 6.1), for comparison.
    Thesis,
}

/// Where the initial longitudinal speed of a plan comes from (6.30).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum InitialSpeed {
    /// The previous plan's U at T_e (6.30): a smooth reference, but a plan that starts from
    /// the speed the truck should have, not the one it has when the PI lags.
    #[default]
    Plan,
    /// The measured U (not the thesis's): the plan's loads are those of the actual speed.
    Measured,
}

/// The least start speed an OCP plans from [m/s]: the prediction model's slip angles need a
/// rolling truck, so a truck at rest plans as if rolling at 1 m/s.
pub const CREEP_SPEED: f64 = 1.0;

/// Settings of the variable-speed formulation (Table 6.1, with the plant's characterisation
/// for the acceleration limits and the load-transfer coefficients).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Speed bounds U_min, U_max [m/s] (6.14), Table 6.1: 5, 29.
    pub u_min: f64,
    pub u_max: f64,
    /// Steering bound [rad] (6.12), Table 6.1: 30 deg. Dynamical safety is the wheel-load
    /// constraint's job here, not a speed-dependent steering limit's.
    pub delta_max: f64,
    /// Steering-rate bound [rad/s] (6.13), Table 6.1: 5 deg/s.
    pub rate_max: f64,
    /// Jerk bound [m/s^3] (6.16), Table 6.1: 5.
    pub jerk_max: f64,
    pub accel_limits: AccelLimits,
    /// a_x,max(U) = c1 U^3 + .. + c4 and a_x,min(U) = c5 U^3 + .. + c8 [m/s^2] (6.17)-(6.18).
    pub ax_max_poly: [f64; 4],
    pub ax_min_poly: [f64; 4],
    /// Load-transfer coefficients K_zx, K_zyf, K_zyr [N/(m/s^2)] (6.24)-(6.26), from the
    /// plant's characterisation (Table 6.1 has 806, 675, 1076 for the thesis's plant).
    pub k_zx: f64,
    pub k_zyf: f64,
    pub k_zyr: f64,
    /// F_z,threshold [N] (6.27), Table 6.1: 1000: the plant's rear loads must stay above it.
    pub fz_threshold: f64,
    /// Prediction margin [N] added to F_z,threshold in the OCP's load constraint (6.27) and
    /// soft term (6.34). Not in the thesis: on this plant the rear loads in a braking turn
    /// fall up to about 500 N below the 3-DoF prediction (docs/results/ch6-results.md), so a
    /// plan at F_z,threshold leaves the plant below it. 0 is the thesis's constraint.
    #[serde(default)]
    pub fz_margin: f64,
    /// F_z,off [N] of (6.34): F_z,a = F_z,threshold + 3 F_z,off, F_z,b = F_z,off (Table 6.1:
    /// 1300, 100).
    pub fz_off: f64,
    /// U_threshold [m/s] of (6.31). The thesis gives no value; the task's desired final speed
    /// (the scenario's start speed: "decreases back towards 20 m/s", Sec. 6.3.1).
    pub u_threshold: f64,
    /// R_sigma [m] of (6.32), Table 6.1: 5.
    pub r_sigma: f64,
    /// Horizon bounds T_p,min, T_p,max [s] (6.10), "related to U_max and U_min": (R_LIDAR -
    /// R_sigma) / U_max and R_LIDAR / U_min.
    pub horizon_min: f64,
    pub horizon_max: f64,
    /// T_p,min with the target's box as the terminal condition [s] (the box may be near).
    pub horizon_min_in_box: f64,
    /// Weights of (6.33), Table 6.1.
    pub w_psi: f64,
    pub w_t: f64,
    pub w_dt: f64,
    pub w_fz: f64,
    pub w_cf: f64,
    pub w_delta: f64,
    pub w_gamma: f64,
    pub w_j: f64,
    /// Half-width of the acceptance box around the target [m] (sigma of (5.21)).
    pub sigma: f64,
    /// Half-width of the terminal box the OCP plans into [m], inside `sigma` (as in Ch. 5).
    pub sigma_plan: f64,
    /// Weight of the terminal heading term while the target's box is the terminal
    /// condition ([`VariableSpeedOcp::w_heading_box`]; 0 is the thesis). Default 1, as in
    /// Ch. 5: without it the plan reaches the box from whatever side is quickest (test case 2
    /// arrived 95 deg off the target's heading).
    pub w_heading_box: f64,
    /// LGR points per mesh interval.
    pub degree: usize,
    /// Path length R_LIDAR [m] per mesh interval of a phase (as in Ch. 5).
    pub mesh_length: f64,
    /// The drag's load transfer in the prediction model's axle and wheel loads
    /// ([`crate::models::VehicleParams::aero_transfer`]), as in Ch. 5; off is (6.24) exactly.
    pub drag_load_transfer: bool,
    /// Where the initial U of (6.30) comes from: the previous plan (the thesis) or the
    /// measurement.
    pub initial_speed: InitialSpeed,
    /// The friction ellipse on the prediction model's axle forces
    /// ([`VariableSpeed3Dof::combined_slip`]); off is the thesis's pure-slip model.
    pub combined_slip: bool,
}

impl Settings {
    /// The lower speed bound of an OCP that starts at `u0` [m/s]: U_min of (6.14), but never
    /// above the start speed (at least [`CREEP_SPEED`]). The thesis's trucks never fall below
    /// U_min; ours brake to a stop where no plan is safe, and from rest an OCP held at
    /// U >= 5 m/s from its first node could never plan the slow way out, so the truck stood
    /// until the time-out (random fields, docs/results/random-fields.md).
    pub fn speed_floor(&self, u0: f64) -> f64 {
        self.u_min.min(u0.max(CREEP_SPEED))
    }

    /// Table 6.1 with R_LIDAR `r_lidar`, U_threshold `u_threshold`, and the acceleration limits
    /// and load-transfer coefficients of `limits`.
    pub fn thesis(r_lidar: f64, u_threshold: f64, limits: &Limits) -> Self {
        let (u_min, u_max, r_sigma) = (5.0, 29.0, 5.0);
        let a = &limits.acceleration;
        let lt = &limits.load_transfer;
        Self {
            u_min,
            u_max,
            delta_max: 30f64.to_radians(),
            rate_max: 5f64.to_radians(),
            jerk_max: 5.0,
            accel_limits: AccelLimits::Plant,
            ax_max_poly: a.a_max_coeffs,
            ax_min_poly: a.a_min_coeffs,
            k_zx: lt.k_zx,
            k_zyf: lt.k_zyf,
            k_zyr: lt.k_zyr,
            fz_threshold: 1000.0,
            fz_margin: 500.0,
            fz_off: 100.0,
            u_threshold,
            r_sigma,
            horizon_min: (r_lidar - r_sigma) / u_max,
            horizon_max: r_lidar / u_min,
            horizon_min_in_box: 0.2,
            w_psi: 0.01,
            w_t: 0.05,
            w_dt: 1e-5,
            w_fz: 0.5,
            w_cf: 1.0,
            w_delta: 0.1,
            w_gamma: 1.0,
            w_j: 0.01,
            sigma: 5.0,
            sigma_plan: 2.5,
            w_heading_box: 1.0,
            degree: 5,
            mesh_length: 150.0,
            drag_load_transfer: true,
            combined_slip: true,
            initial_speed: InitialSpeed::Plan,
        }
    }

    /// Switch the acceleration limits between the plant's fits and the thesis's c1..c8.
    pub fn set_accel_limits(&mut self, which: AccelLimits, limits: &Limits) {
        self.accel_limits = which;
        match which {
            AccelLimits::Plant => {
                self.ax_max_poly = limits.acceleration.a_max_coeffs;
                self.ax_min_poly = limits.acceleration.a_min_coeffs;
            }
            AccelLimits::Thesis => {
                let p = crate::models::VehicleParams::default();
                self.ax_max_poly = p.ax_max_poly;
                self.ax_min_poly = p.ax_min_poly;
            }
        }
    }

    /// The prediction model (6.11) with these settings' coefficients.
    pub fn vehicle(&self) -> VariableSpeed3Dof {
        let mut v = VariableSpeed3Dof {
            aero_load_transfer: self.drag_load_transfer,
            combined_slip: self.combined_slip,
            ..Default::default()
        };
        let p = &mut v.params;
        (p.k_zx, p.k_zyf, p.k_zyr) = (self.k_zx, self.k_zyf, self.k_zyr);
        (p.ax_max_poly, p.ax_min_poly) = (self.ax_max_poly, self.ax_min_poly);
        v
    }

    /// The rear-load floor the OCP plans to [N]: F_z,threshold plus the prediction margin.
    pub fn fz_plan(&self) -> f64 {
        self.fz_threshold + self.fz_margin
    }

    fn target_box(&self) -> f64 {
        self.sigma_plan.min(self.sigma)
    }
}

/// The variable-speed NLMPC's configuration: the formulation's settings and the driver's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    pub ocp: Settings,
    pub driver: DriverSettings,
}

impl Config {
    /// Table 6.1 and Sec. 6.3: T_e = 0.5 s, commands every 0.05 s; the NLP settings of
    /// [`super::driver::mpc_nlp_settings`]; OCPs warm started from the previous step's plans
    /// (over Ch. 6 test cases 1-3, seeds 1-5: the same 15 successes, test cases 1 and 2 1.5x
    /// faster, test case 3 0.9x; docs/results/realtime.md, section 0).
    pub fn thesis(r_lidar: f64, u_threshold: f64, limits: &Limits) -> Self {
        let nlp = super::driver::mpc_nlp_settings();
        Self {
            ocp: Settings::thesis(r_lidar, u_threshold, limits),
            driver: DriverSettings { execution: 0.5, sample: 0.05, nlp, warm_start: true, ..DriverSettings::default() },
        }
    }

    /// [`Self::thesis`] for a scenario: U_threshold is its start speed (the task's desired
    /// speed), T_e its `params.execution` if it sets one.
    pub fn for_scenario(scenario: &Scenario, r_lidar: f64, limits: &Limits) -> Self {
        let mut c = Self::thesis(r_lidar, scenario.start.speed, limits);
        if let Some(te) = scenario.params.execution {
            c.driver.execution = te;
        }
        c
    }

    /// Refuse settings outside their valid range.
    pub fn validate(&self) -> anyhow::Result<()> {
        use crate::scenario::checks;
        let s = &self.ocp;
        checks::variable_speed(s.u_threshold, "U_threshold")?;
        anyhow::ensure!(
            s.u_min > 0.0 && s.u_min < s.u_max,
            "speed bounds [{}, {}] m/s: need 0 < U_min < U_max",
            s.u_min,
            s.u_max
        );
        checks::horizon_max(s.horizon_max, "T_p,max")?;
        checks::horizon_min(s.horizon_min, s.horizon_max, "T_p,min")?;
        checks::execution(self.driver.execution, s.horizon_max, "T_e")?;
        checks::target_box(s.sigma_plan, s.sigma, "target box")?;
        Ok(())
    }

    /// The controller for `scenario` (its target and perception parameters) with LIDAR range
    /// `r_lidar`.
    pub fn controller(&self, scenario: &Scenario, r_lidar: f64) -> Nlmpc<VariableSpeed> {
        let target = scenario.target_point();
        let formulation = VariableSpeed { settings: self.ocp.clone(), target, r_lidar };
        Nlmpc::new(formulation, self.driver.clone(), scenario.perception_params())
    }
}

/// The Ch. 6 formulation: where the truck goes and what it sees, with its settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariableSpeed {
    pub settings: Settings,
    /// Target position [m] and passing direction [rad], if any.
    pub target: (f64, f64, Option<f64>),
    /// LIDAR range R_LIDAR [m].
    pub r_lidar: f64,
}

/// What distinguishes the Ch. 6 OCPs of one region sequence: the target's box (5.21) as the
/// terminal condition, or the range condition (6.32).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Terminal {
    pub in_box: bool,
}

/// Components of the handover [`PlanOutputs::handover`]: U, a_x, delta_f at T_e (6.30).
const HANDOVER: [usize; 3] = [3, 7, 6];

impl VariableSpeed {
    /// The initial state (6.30): x, y, psi, V and omega_z measured; U, a_x and delta_f from
    /// the previous plan at the end of its execution horizon; without one (the first step,
    /// or after a fall-back step) the measured U and delta_f and, on the first step,
    /// a_x = 0, else the measured a_x, held within the bounds so that the OCP starts feasible.
    fn initial_state(&self, ctx: &StepContext) -> [f64; 8] {
        let s = &self.settings;
        let st = ctx.state;
        let (mut u, mut ax, mut delta) = (st.u, if ctx.previous.is_some() { st.a_x } else { 0.0 }, st.delta);
        if let Some(h) = ctx.previous.map(|p| &p.handover).filter(|h| h.len() >= HANDOVER.len()) {
            (ax, delta) = (h[1], h[2]);
            if s.initial_speed == InitialSpeed::Plan {
                u = h[0];
            }
        }
        let u = u.clamp(s.speed_floor(st.u), s.u_max);
        let v = s.vehicle();
        let ax = ax.clamp(v.params.ax_min(u), v.params.ax_max(u).max(v.params.ax_min(u)));
        [st.x, st.y, st.psi, u, st.v, st.r, delta.clamp(-s.delta_max, s.delta_max), ax]
    }

    /// R_LIDAR of the range condition (6.32) for a sequence: the range itself when the
    /// terminal region's openings reach R_LIDAR - R_sigma from the start (the thesis's
    /// fields), else the farthest point of its openings (its farthest vertex without one).
    /// Where obstacles hide everything beyond R_LIDAR - R_sigma no plan can meet the printed
    /// (6.32); the end must then lie within R_sigma of the deepest way on that is seen.
    fn view_depth(&self, st: &crate::control::VehicleState, seq: &[&Region]) -> f64 {
        let Some(last) = seq.last() else { return self.r_lidar };
        let dist = |p: &crate::perception::P2| (p.x - st.x).hypot(p.y - st.y);
        let opening = |k: EdgeKind| matches!(k, EdgeKind::Opening | EdgeKind::HypotheticalOpening);
        let openings = last.halfplanes.iter().filter(|h| opening(h.edge));
        let far = openings.flat_map(|h| [dist(&h.start), dist(&h.end)]).fold(0.0, f64::max);
        let far = if far > 0.0 { far } else { last.vertices.iter().map(dist).fold(0.0, f64::max) };
        if far >= self.r_lidar - self.settings.r_sigma {
            self.r_lidar
        } else {
            far
        }
    }

    /// Way points of the guess through the sequence: the centroids of the regions after the
    /// start region, and the end: the target (box) or the middle of the terminal region's
    /// widest opening, which lies near the range arc (6.32). Only points ahead of the start
    /// (`pose`: x, y, psi) are kept; where none is, the guess runs straight ahead in the
    /// terminal region ([`ahead_in`]). (With a latency the plan starts from a predicted state
    /// metres past the scan's pose, beyond the centroid of a lone start region: a guess back
    /// to it made every OCP of such a step end `Infeasible`.)
    fn way_points(&self, seq: &[&Region], in_box: bool, pose: (f64, f64, f64)) -> Vec<(f64, f64)> {
        let centroid = |r: &Region| vertex_mean(&r.vertices.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>());
        let mut way: Vec<(f64, f64)> = seq.iter().skip(1).map(|r| centroid(r)).collect();
        let last = seq[seq.len() - 1];
        let end = if in_box {
            Some((self.target.0, self.target.1))
        } else {
            last.edge_chains(EdgeKind::Opening)
                .into_iter()
                .chain(last.edge_chains(EdgeKind::HypotheticalOpening))
                .max_by(|a, b| a.0.dist(a.1).total_cmp(&b.0.dist(b.1)))
                .map(|(a, b)| {
                    // Slightly inside the region: the chord's midpoint pulled to the centroid.
                    let (cx, cy) = centroid(last);
                    let (mx, my) = (0.5 * (a.x + b.x), 0.5 * (a.y + b.y));
                    (mx + 0.05 * (cx - mx), my + 0.05 * (cy - my))
                })
        };
        if let Some(e) = end {
            if way.last().is_some_and(|w| (w.0 - e.0).hypot(w.1 - e.1) < 1.0) {
                way.pop();
            }
            way.push(e);
        }
        let (px, py, psi) = pose;
        let ahead = |w: &(f64, f64)| (w.0 - px) * psi.cos() + (w.1 - py) * psi.sin() >= AHEAD_MIN;
        way.retain(ahead);
        if way.is_empty() {
            let c = centroid(last);
            way.push(if ahead(&c) { c } else { ahead_in(last, pose) });
        }
        way
    }
}

/// Smallest distance ahead of the start [m], along its heading, of a way point of the guess.
const AHEAD_MIN: f64 = 1.0;

/// A point straight ahead of `pose` in the convex `region`: 90 % of the way to where the
/// heading's ray leaves it, at least [`AHEAD_MIN`] ahead.
fn ahead_in(region: &Region, (px, py, psi): (f64, f64, f64)) -> (f64, f64) {
    let (hx, hy) = (psi.cos(), psi.sin());
    let exit = region
        .halfplanes
        .iter()
        .filter_map(|h| {
            let rate = h.a * hx + h.b * hy;
            (rate > 1e-9).then(|| (h.c - h.a * px - h.b * py) / rate)
        })
        .fold(f64::INFINITY, f64::min);
    let d = if exit.is_finite() { (0.9 * exit).max(AHEAD_MIN) } else { AHEAD_MIN };
    (px + d * hx, py + d * hy)
}

/// The least fall-back margin below U_min [m] ([`Formulation::least_fallback_margin`]).
pub const LOW_SPEED_LEAST_MARGIN: f64 = 2.0;

impl Formulation for VariableSpeed {
    type Model = VariableSpeedOcp;
    type Variant = Terminal;

    fn name(&self) -> &'static str {
        "variable-speed"
    }

    fn settings(&self) -> serde_json::Value {
        serde_json::to_value(&self.settings).unwrap_or_default()
    }

    fn steering_limit(&self) -> f64 {
        self.settings.delta_max
    }

    /// Every opening is a terminal region (Sec. 4.5: the speed is free, so no constant-speed
    /// extreme trajectory bounds what is reachable).
    fn terminal_mode(&self, _params: &PerceptionParams, _pose: Pose, _range: f64) -> TerminalMode {
        TerminalMode::VariableSpeed
    }

    fn jobs(&self, ctx: &StepContext, sr: &SafeRegion, graph: &RegionGraph) -> Vec<Job<Terminal>> {
        let tr = target_region((self.target.0, self.target.1), self.r_lidar, ctx.state, sr);
        let in_box = tr.is_some();
        sequences_with_target(sr, graph, tr)
            .into_iter()
            .filter(|q| !in_box || Some(q.terminal) == tr)
            .map(|sequence| Job { sequence, variant: Terminal { in_box } })
            .collect()
    }

    fn variant_label(&self, v: &Terminal) -> String {
        if v.in_box {
            "_box".into()
        } else {
            String::new()
        }
    }

    fn ocp(&self, ctx: &StepContext, seq: &[&Region], variant: &Terminal) -> (Ocp<VariableSpeedOcp>, Guess) {
        let s = &self.settings;
        let st = ctx.state;
        let (tx, ty, heading) = self.target;
        let target = Target { x: tx, y: ty, heading, in_range: variant.in_box, sigma: s.target_box() };
        let mut model = VariableSpeedOcp::new(target, (st.x, st.y));
        model.vehicle = s.vehicle();
        (model.w_psi, model.w_t, model.w_dt, model.w_fz) = (s.w_psi, s.w_t, s.w_dt, s.w_fz);
        (model.w_cf, model.w_delta, model.w_gamma, model.w_j) = (s.w_cf, s.w_delta, s.w_gamma, s.w_j);
        let fz_plan = s.fz_plan();
        model.fz_threshold = fz_plan;
        (model.fz_a, model.fz_b) = (fz_plan + 3.0 * s.fz_off, s.fz_off); // (6.34)
                                                                         // (6.31) with a shallow view: the same braking distance per metre seen as U_threshold
                                                                         // at R_LIDAR - R_sigma, so U scales with the square root of the depth.
        let depth = self.view_depth(st, seq);
        let seen = ((depth - s.r_sigma) / (self.r_lidar - s.r_sigma)).clamp(0.0, 1.0);
        let u_end = if variant.in_box { s.u_threshold } else { (s.u_threshold * seen.sqrt()).max(s.u_min) };
        model.u_threshold = u_end;
        model.w_heading_box = s.w_heading_box;
        model.lidar_range = (!variant.in_box).then_some((depth, s.r_sigma));
        let inf = f64::INFINITY;
        let (dm, ax_lo, ax_hi) = (s.delta_max, -15.0, 15.0);
        let xl = vec![-inf, -inf, -inf, s.speed_floor(st.u), -inf, -inf, -dm, ax_lo];
        let xh = vec![inf, inf, inf, s.u_max, inf, inf, dm, ax_hi];
        let (ul, uh) = (vec![-s.rate_max, -s.jerk_max], vec![s.rate_max, s.jerk_max]);
        let x0 = self.initial_state(ctx);
        let intervals = (self.r_lidar / s.mesh_length).ceil().clamp(1.0, 16.0) as usize;
        // The rear-load floor (6.27): F_z,threshold, but in the first phase at most the
        // predicted load of the measured start less 100 N. A start below the threshold
        // (the plant turning harder than predicted) would make every OCP infeasible at its
        // initial node and leave the truck on the open-loop rest of the previous plan; with
        // the floor lowered the plan climbs back above the threshold as fast as the soft term
        // (6.33) and the rates allow.
        let l0 = model.vehicle.rear_loads(&x0);
        let first_floor = fz_plan.min(l0.rl.min(l0.rr) - 100.0);
        let mut phases = Vec::with_capacity(seq.len());
        for (k, region) in seq.iter().enumerate() {
            let rows = phase_rows(region, st, k == 0);
            phases.push(
                Phase::new(8, 2, s.degree)
                    .mesh(intervals, s.degree)
                    .params(VariableSpeedOcp::phase_params(if k == 0 { first_floor } else { fz_plan }, &rows))
                    .state_bounds(xl.clone(), xh.clone())
                    .control_bounds(ul.clone(), uh.clone())
                    .duration(0.05, s.horizon_max)
                    .constrain_end(true),
            );
        }
        let tmin = if variant.in_box { s.horizon_min_in_box } else { s.horizon_min };
        let ocp = Ocp::new(model, phases).initial_state(&x0).horizon(tmin, s.horizon_max);
        let way = self.way_points(seq, variant.in_box, (st.x, st.y, st.psi));
        let length: f64 = std::iter::once((st.x, st.y))
            .chain(way.iter().copied())
            .collect::<Vec<_>>()
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .sum();
        // At the start speed, at most U_threshold (6.31) where the plan must end.
        let u_guess = x0[3].min(u_end.max(s.u_min));
        let mut gx0 = x0;
        gx0[3] = u_guess;
        let t_guess = (length / u_guess).clamp(tmin, s.horizon_max);
        let n = seq.len();
        let guess = ocp.model.polyline_guess(&gx0, &way, vec![t_guess / n as f64; n]);
        let guess = match guess {
            // The start node keeps the actual initial state.
            Guess::Trajectory { t, mut x, u, durations } => {
                if let Some(first) = x.first_mut() {
                    first.copy_from_slice(&x0);
                }
                Guess::Trajectory { t, x, u, durations }
            }
            g => g,
        };
        (ocp, guess)
    }

    /// Up to the plant's full-brake deceleration a_x,min(U) (6.18), as much as keeps the
    /// predicted rear loads (6.27) at the measured lateral state above the plans' floor:
    /// braking in a turn unloads the inner rear wheel. The loads are those at the truck's
    /// speed, at least the creep speed the OCPs plan from (`Settings::speed_floor`): at U_min
    /// a creeping truck steering 21 deg looked like one cornering hard, and its "braking"
    /// fall-back slowed it by 0.16 m/s^2 into an obstacle (random field 4).
    fn failsafe_deceleration(&self, st: &crate::control::VehicleState) -> Option<f64> {
        braking_limit(&self.settings, &self.settings.vehicle(), st)
    }

    /// Below U_min the truck can stop within a few metres, so it waits rather than squeeze
    /// past on the thinnest rungs: none below 2.0 m. A plan with margin m keeps a body parallel
    /// to its path m - W/2 clear (1.2 m: 0.12 m), and a slow truck steers 15-30 deg, where
    /// its rear axle alone tracks L^2 / 2R = 0.5 m inside the front (16 deg); restarted
    /// trucks on 1.2 m plans touched obstacles at 4 m/s (docs/results/random-fields.md).
    fn least_fallback_margin(&self, st: &crate::control::VehicleState) -> f64 {
        if st.u < self.settings.u_min {
            LOW_SPEED_LEAST_MARGIN
        } else {
            0.0
        }
    }

    /// [x, y, psi, U, V, omega_z, delta_f, a_x] (6.11).
    fn vehicle_state(&self, x: &[f64], _m: &crate::control::VehicleState) -> Option<crate::control::VehicleState> {
        let &[x, y, psi, u, v, r, delta, a_x] = x else { return None };
        Some(crate::control::VehicleState { x, y, psi, u, v, r, delta, a_x })
    }

    fn outputs(&self, plan: &Plan, sample: f64, execution: f64) -> PlanOutputs {
        let v = self.settings.vehicle();
        let nsteps = (plan.horizon() / sample).floor() as usize;
        let mut out = PlanOutputs::default();
        for k in 0..=nsteps {
            let x = plan.sample(k as f64 * sample).0;
            out.steering.push(x[6]);
            out.speed.push(x[3]);
            out.acceleration.push(x[7]);
            let l = v.rear_loads(&x);
            out.rear_loads.push([l.rl, l.rr]);
        }
        let x = plan.sample(execution).0;
        out.handover = HANDOVER.iter().map(|&i| x[i]).collect();
        out
    }
}

/// The fall-back's braking deceleration [m/s^2, > 0] from `st` (`Formulation::failsafe_deceleration`)
/// with the prediction vehicle `v` whose rear loads (6.27) bound it (the robust formulations
/// pass the set their load constraints see).
pub(crate) fn braking_limit(s: &Settings, v: &VariableSpeed3Dof, st: &crate::control::VehicleState) -> Option<f64> {
    let full = -v.params.ax_min(st.u.max(s.u_min));
    let floor = s.fz_plan();
    let u = st.u.max(CREEP_SPEED);
    let rear = |a: f64| {
        let l = v.rear_loads(&[st.x, st.y, st.psi, u, st.v, st.r, st.delta, -a]);
        l.rl.min(l.rr)
    };
    if full <= 0.0 || rear(0.0) < floor {
        return None;
    }
    if rear(full) >= floor {
        return Some(full);
    }
    let (mut lo, mut hi) = (0.0, full);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if rear(mid) >= floor {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo > 0.0).then_some(lo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::VehicleState;
    use crate::mpc::formulation::StepContext;
    use crate::perception::P2;

    fn formulation() -> VariableSpeed {
        let settings = Settings::thesis(100.0, 15.0, Limits::hmmwv());
        VariableSpeed { settings, target: (0.0, 500.0, None), r_lidar: 100.0 }
    }

    /// A region ahead of the truck, 10 m wide, whose far edge at `depth` is an opening.
    fn region(depth: f64) -> Region {
        let v = vec![P2::new(-5.0, 0.0), P2::new(5.0, 0.0), P2::new(5.0, depth), P2::new(-5.0, depth)];
        let k = vec![EdgeKind::Base, EdgeKind::Obstacle, EdgeKind::Opening, EdgeKind::Obstacle];
        Region::new(0, v, k, None)
    }

    /// (6.31), (6.32) and T_p,min as printed where the terminal region reaches the range arc;
    /// where obstacles hide the arc, (6.32) at the deepest opening and U_threshold scaled
    /// with it, T_p,min as printed.
    #[test]
    fn a_shallow_view_moves_the_range_condition_to_what_is_seen() {
        let f = formulation();
        let s = &f.settings;
        let st = VehicleState { psi: std::f64::consts::FRAC_PI_2, u: 15.0, ..Default::default() };
        let ctx = StepContext { t: 0.0, state: &st, previous: None };
        let far = region(98.0);
        assert_eq!(f.view_depth(&st, &[&far]), 100.0);
        let (ocp, _) = f.ocp(&ctx, &[&far], &Terminal { in_box: false });
        assert_eq!(ocp.model.lidar_range, Some((100.0, s.r_sigma)));
        assert_eq!(ocp.model.u_threshold, s.u_threshold);
        assert_eq!(ocp.horizon.0, s.horizon_min);

        let near = region(50.0);
        let d = 5f64.hypot(50.0);
        assert!((f.view_depth(&st, &[&near]) - d).abs() < 1e-12);
        let (ocp, _) = f.ocp(&ctx, &[&near], &Terminal { in_box: false });
        let seen = (d - s.r_sigma) / (100.0 - s.r_sigma);
        assert_eq!(ocp.model.lidar_range, Some((d, s.r_sigma)));
        assert!((ocp.model.u_threshold - (s.u_threshold * seen.sqrt()).max(s.u_min)).abs() < 1e-12);
        // T_p,min stays: a plan must last it, so a dead end nearer than U_min T_p,min is
        // no terminal region.
        assert_eq!(ocp.horizon.0, s.horizon_min);
        // The target's box keeps the printed end speed.
        let (ocp, _) = f.ocp(&ctx, &[&near], &Terminal { in_box: true });
        assert_eq!((ocp.model.lidar_range, ocp.model.u_threshold), (None, s.u_threshold));
    }

    /// A lone region closed by an obstacle face (no opening), the truck past its centroid (a
    /// plan from a state predicted over a latency): the guess runs ahead, never back to the
    /// centroid.
    #[test]
    fn the_guess_runs_ahead_of_the_start_where_the_region_centroid_is_behind() {
        let f = formulation();
        let v = vec![P2::new(-5.0, 0.0), P2::new(5.0, 0.0), P2::new(5.0, 30.0), P2::new(-5.0, 30.0)];
        let k = vec![EdgeKind::Base, EdgeKind::Obstacle, EdgeKind::Obstacle, EdgeKind::Obstacle];
        let closed = Region::new(0, v, k, None);
        let north = std::f64::consts::FRAC_PI_2;
        // Before the centroid (0, 15): the centroid.
        assert_eq!(f.way_points(&[&closed], false, (0.0, 5.0, north)), vec![(0.0, 15.0)]);
        // Past it: 90 % of the way to the face at y = 30, straight ahead.
        let way = f.way_points(&[&closed], false, (0.0, 20.0, north));
        assert_eq!(way.len(), 1);
        assert!(way[0].0.abs() < 1e-9 && (way[0].1 - 29.0).abs() < 1e-9, "{way:?}");
        // So the guess's path never goes back.
        let st = VehicleState { y: 20.0, psi: north, u: 15.0, ..Default::default() };
        let ctx = StepContext { t: 0.0, state: &st, previous: None };
        let (_, guess) = f.ocp(&ctx, &[&closed], &Terminal { in_box: false });
        let Guess::Trajectory { x, .. } = guess else { panic!("a trajectory guess") };
        assert!(x.windows(2).all(|w| w[1][1] >= w[0][1] - 1e-9), "the guess turns back");
    }

    /// From rest the OCP plans from the creep speed, not from U_min: its initial node and
    /// speed bound start at 1 m/s; at speed the bound is (6.14)'s U_min.
    #[test]
    fn a_truck_at_rest_plans_from_the_creep_speed() {
        let f = formulation();
        let s = &f.settings;
        assert_eq!(s.speed_floor(0.0), CREEP_SPEED);
        assert_eq!(s.speed_floor(3.0), 3.0);
        assert_eq!(s.speed_floor(15.0), s.u_min);
        let st = VehicleState { psi: std::f64::consts::FRAC_PI_2, u: 0.0, ..Default::default() };
        let ctx = StepContext { t: 0.0, state: &st, previous: None };
        let (ocp, _) = f.ocp(&ctx, &[&region(98.0)], &Terminal { in_box: false });
        assert_eq!(ocp.initial_state[3], Some(CREEP_SPEED));
        assert!(ocp.phases.iter().all(|p| p.x_lo[3] == CREEP_SPEED));
    }
}

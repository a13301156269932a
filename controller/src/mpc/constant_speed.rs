//! The constant-speed NLMPC of Ch. 5 as a [`Formulation`]: OCP (5.1)-(5.8) with the 2-DoF
//! Pacejka model and longitudinal load transfer (5.9), cost (5.12) or (5.18), the terminal box
//! (5.21) when the target is in range and in the scanned safe region, else the plan leaving
//! its terminal region through an opening (one OCP per opening arc), the steering bound
//! delta_max(U_0) (5.11) from the vehicle limits and the steering-rate bound;
//! T_p,max = R_LIDAR / U_0 (5.27) and T_e = T_p,max / 15 (Table 5.2).

use super::driver::{DriverSettings, Nlmpc};
use super::formulation::{
    phase_rows, sequences_with_target, target_region, Formulation, Job, PlanOutputs, StepContext,
};
use crate::characterize::Limits;
use crate::ocp::formulations::{vertex_mean, ConstantSpeedOcp, Target};
use crate::ocp::{Guess, Ocp, Phase, Plan};
use crate::perception::{PerceptionParams, Pose, Region, RegionGraph, SafeRegion, TerminalMode};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// Settings of the constant-speed formulation (defaults of Table 5.2 for a given speed and
/// range).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Constant reference speed U_0 [m/s].
    pub speed: f64,
    /// Maximum prediction horizon T_p,max [s] (5.27).
    pub horizon_max: f64,
    /// Minimum prediction horizon T_p,min [s] (5.8); with the target in range the MPC lowers it
    /// to the time to the box. Default [`HORIZON_MIN_FRACTION`] T_p,max.
    pub horizon_min: f64,
    /// Steering bound delta_max(U_0) [rad] (5.11).
    pub delta_max: f64,
    /// Steering-rate bound [rad/s] (Table 5.2: 10 deg/s).
    pub rate_max: f64,
    /// Weights of Table 5.1.
    pub w_psi: f64,
    pub w_cf: f64,
    pub w_delta: f64,
    pub w_dt: f64,
    /// Half-width of the acceptance box around the target [m] (sigma of (5.21)).
    pub sigma: f64,
    /// Half-width of the terminal box (5.21) the OCP plans into [m], inside the acceptance
    /// box `sigma`: the margin between the two absorbs the plant's deviation from the plan on
    /// the final approach, as l_SM does at the obstacles (with the plan's end on the edge of
    /// the acceptance box itself, the truck passed 2 m outside it at 25 m/s). Default sigma / 2.
    pub sigma_plan: f64,
    /// LGR points per phase (5: Ch. 5 test case 1 at 20 m/s runs about 14x faster than
    /// real time on 2 cores, against 8x with 6 points).
    pub degree: usize,
    /// Path length U_0 T_p,max [m] per mesh interval of a phase: a phase gets
    /// ceil(U_0 T_p,max / mesh_length) intervals of `degree` points. The region rows hold at
    /// the collocation points only, and one interval over the horizon of a long LIDAR range
    /// spaces them so far apart that the path between them cuts region corners (test case 1
    /// at 20 m/s with 400 m: 0.54 m footprint clearance with one interval). Default 150 m:
    /// every Ch. 5 case (R_LIDAR <= 140 m) keeps one interval per phase.
    pub mesh_length: f64,
    /// The drag's load transfer in the prediction model's axle loads
    /// ([`crate::models::VehicleParams::aero_transfer`]; default on, off is the thesis's
    /// model (2.47)-(2.48) exactly).
    pub drag_load_transfer: bool,
    /// The prediction model's lateral tire (Sec. 2.3.3): the thesis's Ch. 5 model is
    /// [`crate::models::LateralTire::Pacejka`] (default); `Linear` is the Ch. 3 variant.
    pub tire: crate::models::LateralTire,
    /// Longitudinal load transfer in the prediction model's axle loads (2.47)-(2.48)
    /// (default, the Ch. 5 model); off: the static loads (2.43)-(2.44), the Ch. 3 variant.
    pub load_transfer: bool,
    /// Weight of the terminal heading term (psi(T_p) - psi_t)^2 while the target box (5.21)
    /// is active and the target has a heading (`ConstantSpeedOcp::w_heading_box`); 0 is the
    /// thesis's formulation. Default 1 (= w_psi).
    pub w_heading_box: f64,
}

/// Default T_p,min / T_p,max. The thesis gives T_p,max only (Table 5.2). A low T_p,min lets a
/// plan end anywhere in its terminal region, also right in front of an obstacle face nearest
/// the target: a dead end the next steps cannot leave at speed (test case 1 with the target
/// 500 m ahead drives into the first block at 15 m/s with 0.3 and passes with 0.6). With 0.6,
/// at 30 m/s with 100 m one LIDAR seed of five avoids the collision the thesis reports, so
/// 0.3 stays the default; `agv run --horizon-min` sets it (docs/results/ch5-results.md).
pub const HORIZON_MIN_FRACTION: f64 = 0.3;

impl Settings {
    /// Half-width of the terminal box the OCPs plan into [m]: sigma_plan, at most sigma.
    pub fn target_box(&self) -> f64 {
        self.sigma_plan.min(self.sigma)
    }

    /// Table 5.1/5.2 settings at speed `u0` with LIDAR range `r_lidar`, the steering limit
    /// from `limits`.
    pub fn thesis(u0: f64, r_lidar: f64, limits: &Limits) -> Self {
        let tp = r_lidar / u0;
        Self {
            speed: u0,
            horizon_max: tp,
            horizon_min: HORIZON_MIN_FRACTION * tp,
            delta_max: limits.delta_max(u0),
            rate_max: 10f64.to_radians(),
            w_psi: 1.0,
            w_cf: 10.0,
            w_delta: 0.1,
            w_dt: 1e-4,
            sigma: 5.0,
            sigma_plan: 2.5,
            degree: 5,
            mesh_length: 150.0,
            drag_load_transfer: true,
            tire: crate::models::LateralTire::Pacejka,
            load_transfer: true,
            w_heading_box: 1.0,
        }
    }
}

impl Default for Settings {
    /// [`Settings::thesis`] at 20 m/s with R_LIDAR 100 m and the committed vehicle limits.
    fn default() -> Self {
        Self::thesis(20.0, 100.0, Limits::hmmwv())
    }
}

/// The constant-speed NLMPC's configuration: the formulation's settings and the driver's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    pub ocp: Settings,
    pub driver: DriverSettings,
}

impl Default for Config {
    /// [`Config::thesis`] at 20 m/s with R_LIDAR 100 m and the committed vehicle limits.
    fn default() -> Self {
        Self::thesis(20.0, 100.0, Limits::hmmwv())
    }
}

impl Config {
    /// Table 5.1/5.2 settings at speed `u0` with LIDAR range `r_lidar`, the steering limit
    /// from `limits`; the driver's NLP settings are [`super::driver::mpc_nlp_settings`]. Seen
    /// openings come before hypothetical ones ([`DriverSettings::seen_openings_first`]): a
    /// truck that keeps its speed cannot leave a pocket a hypothetical opening led it into.
    pub fn thesis(u0: f64, r_lidar: f64, limits: &Limits) -> Self {
        let nlp = super::driver::mpc_nlp_settings();
        let mut c = Self {
            ocp: Settings::thesis(u0, r_lidar, limits),
            driver: DriverSettings { nlp, seen_openings_first: true, ..DriverSettings::default() },
        };
        c.set_horizon_max(r_lidar / u0);
        c
    }

    /// [`Self::thesis`] for a scenario: a steering limit the scenario states (`[params]
    /// delta_max_deg`) replaces the characterisation's delta_max(U_0), and its `execution`
    /// replaces T_e = T_p,max / 15 (Sec. 6.3 runs this controller with 0.5 s).
    pub fn for_scenario(scenario: &Scenario, u0: f64, r_lidar: f64, limits: &Limits) -> Self {
        let mut c = Self::thesis(u0, r_lidar, limits);
        if let Some(d) = scenario.params.delta_max_deg {
            c.ocp.delta_max = d.to_radians();
        }
        if let Some(te) = scenario.params.execution {
            c.driver.execution = (te / 0.01).round().max(1.0) * 0.01;
        }
        c
    }

    /// Set T_p,max, and with it T_p,min = [`HORIZON_MIN_FRACTION`] T_p,max and T_e = T_p,max / 15
    /// (Table 5.2) rounded to the plant's 0.01 s step.
    pub fn set_horizon_max(&mut self, tp: f64) {
        self.ocp.horizon_max = tp;
        self.ocp.horizon_min = HORIZON_MIN_FRACTION * tp;
        self.driver.execution = (tp / 15.0 / 0.01).round().max(1.0) * 0.01;
    }

    /// Refuse settings outside their valid range (`scenario::checks`, the same checks as the
    /// CLI's flags).
    pub fn validate(&self) -> anyhow::Result<()> {
        use crate::scenario::checks;
        checks::horizon_max(self.ocp.horizon_max, "T_p,max")?;
        checks::horizon_min(self.ocp.horizon_min, self.ocp.horizon_max, "T_p,min")?;
        checks::execution(self.driver.execution, self.ocp.horizon_max, "T_e")?;
        checks::target_box(self.ocp.sigma_plan, self.ocp.sigma, "target box")?;
        Ok(())
    }

    /// The controller for `scenario` (its target and perception parameters) with LIDAR range
    /// `r_lidar`.
    pub fn controller(&self, scenario: &Scenario, r_lidar: f64) -> Nlmpc<ConstantSpeed> {
        let target = scenario.target_point();
        let formulation = ConstantSpeed { settings: self.ocp.clone(), target, r_lidar };
        Nlmpc::new(formulation, self.driver.clone(), scenario.perception_params())
    }
}

/// The Ch. 5 formulation: where the truck goes and what it sees, with its settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConstantSpeed {
    pub settings: Settings,
    /// Target position [m] and passing direction [rad], if any.
    pub target: (f64, f64, Option<f64>),
    /// LIDAR range R_LIDAR [m]: the target is in range within it.
    pub r_lidar: f64,
}

/// What distinguishes the Ch. 5 OCPs of one region sequence.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Terminal {
    /// The box (5.21) around the target is the terminal condition (the target is in range and
    /// in the scanned safe region).
    pub in_box: bool,
    /// Without the box: the opening arc of the terminal region the plan leaves through, as the
    /// first and last vertex (A, B) of the arc ([`ConstantSpeedOcp::exit`]).
    pub exit: Option<[f64; 4]>,
}

impl ConstantSpeed {
    /// T_p,min of (5.8) for an OCP whose target is `dist` away: the setting, but with the
    /// box (5.21) as the terminal condition (`in_box`) at most the time to the near side of
    /// the box, so that the last steps before the target do not ask for a plan longer than
    /// the way to it.
    fn horizon_min_for(&self, dist: f64, in_box: bool) -> f64 {
        let s = &self.settings;
        let mut tmin = s.horizon_min.min(s.horizon_max);
        if in_box {
            tmin = tmin.min((dist - 2.0 * s.target_box()).max(0.0) / s.speed);
        }
        tmin
    }
}

impl Formulation for ConstantSpeed {
    type Model = ConstantSpeedOcp;
    type Variant = Terminal;

    fn name(&self) -> &'static str {
        "constant-speed"
    }

    fn settings(&self) -> serde_json::Value {
        serde_json::to_value(&self.settings).unwrap_or_default()
    }

    fn steering_limit(&self) -> f64 {
        self.settings.delta_max
    }

    fn terminal_mode(&self, params: &PerceptionParams, pose: Pose, range: f64) -> TerminalMode {
        // The extreme trajectories at the OCP's own steering limit, whatever the scenario's
        // speed mode (a Ch. 6 field run with this controller for comparison).
        let params = PerceptionParams {
            delta_max: Some(self.settings.delta_max),
            speed_mode: crate::perception::SpeedMode::Constant,
            ..params.clone()
        };
        params.terminal_mode(pose, self.settings.speed, range)
    }

    /// With the target's box: the graph's sequences and the one to the region holding the
    /// target (the box is reachable only through it). Without: one OCP per opening arc of
    /// each sequence's terminal region, the plan to leave through it (a region with arcs on
    /// two sides, the start region beside a block straight ahead, gets one OCP per side).
    fn jobs(&self, ctx: &StepContext, sr: &SafeRegion, graph: &RegionGraph) -> Vec<Job<Terminal>> {
        let (tx, ty, _) = self.target;
        let target_region = target_region((tx, ty), self.r_lidar, ctx.state, sr);
        let sequences = sequences_with_target(sr, graph, target_region);
        let in_box = target_region.is_some();
        let kind = match graph.basis {
            crate::perception::TerminalBasis::HypotheticalOpenings => crate::perception::EdgeKind::HypotheticalOpening,
            _ => crate::perception::EdgeKind::Opening,
        };
        let mut jobs = Vec::new();
        for q in sequences {
            let chains = if in_box { Vec::new() } else { sr.regions[q.terminal].edge_chains(kind) };
            if chains.is_empty() {
                jobs.push(Job { sequence: q, variant: Terminal { in_box, exit: None } });
            } else {
                for (a, b) in chains {
                    let exit = Some([a.x, a.y, b.x, b.y]);
                    jobs.push(Job { sequence: q.clone(), variant: Terminal { in_box, exit } });
                }
            }
        }
        jobs
    }

    fn variant_label(&self, v: &Terminal) -> String {
        v.exit.map(|e| format!("_exit{:.0}_{:.0}", e[0], e[1])).unwrap_or_default()
    }

    fn ocp(&self, ctx: &StepContext, seq: &[&Region], variant: &Terminal) -> (Ocp<ConstantSpeedOcp>, Guess) {
        let s = &self.settings;
        let st = ctx.state;
        let (tx, ty, heading) = self.target;
        let dist = ((tx - st.x).powi(2) + (ty - st.y).powi(2)).sqrt();
        let target = Target { x: tx, y: ty, heading, in_range: variant.in_box, sigma: s.target_box() };
        let mut model = ConstantSpeedOcp::new(s.speed, target, (st.x, st.y));
        (model.w_psi, model.w_cf, model.w_delta, model.w_dt) = (s.w_psi, s.w_cf, s.w_delta, s.w_dt);
        model.vehicle.tire = s.tire;
        model.vehicle.load_transfer = s.load_transfer;
        model.vehicle.aero_load_transfer = s.drag_load_transfer;
        model.w_heading_box = s.w_heading_box;
        model.exit = variant.exit;
        let (xl, xh) = model.state_bounds(s.delta_max);
        let x0 = [st.x, st.y, st.psi, st.v, st.r, st.delta.clamp(-s.delta_max, s.delta_max)];
        let n = seq.len();
        let intervals = (s.speed * s.horizon_max / s.mesh_length).ceil().clamp(1.0, 16.0) as usize;
        let mut phases = Vec::with_capacity(n);
        for (k, region) in seq.iter().enumerate() {
            let rows = phase_rows(region, st, k == 0);
            phases.push(
                Phase::new(6, 1, s.degree)
                    .mesh(intervals, s.degree)
                    .params(rows)
                    .state_bounds(xl.clone(), xh.clone())
                    .control_bounds(vec![-s.rate_max], vec![s.rate_max])
                    .duration(0.05, s.horizon_max)
                    .constrain_end(true),
            );
        }
        let tmin = self.horizon_min_for(dist, variant.in_box);
        let ocp = Ocp::new(model, phases).initial_state(&x0).horizon(tmin, s.horizon_max);
        // Guess: the straight line through the centroids of the later regions, at U_0, with
        // the end point the terminal region's centroid pushed to the horizon's length.
        let centroid = |r: &Region| vertex_mean(&r.vertices.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>());
        let mut way: Vec<(f64, f64)> = seq.iter().skip(1).map(|r| centroid(r)).collect();
        if way.is_empty() {
            way.push(centroid(seq[0]));
        }
        let length: f64 = std::iter::once((st.x, st.y))
            .chain(way.iter().copied())
            .collect::<Vec<_>>()
            .windows(2)
            .map(|w| ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt())
            .sum();
        let t_guess = (length / s.speed).clamp(tmin, s.horizon_max);
        let guess = ocp.model.polyline_guess(&x0, &way, vec![t_guess / n as f64; n]);
        (ocp, guess)
    }

    /// Without the target's box the cost (5.12)/(5.18) is s_f / s_0 plus terms that are never
    /// negative (squares with weights >= 0), and the plan ends in the terminal region (its rows
    /// hold at the end point), so J >= d / s_0 with d the target's distance from the terminal
    /// region (s_f >= d, (5.14)). Less 0.1 m for the rows' tolerance (an `Acceptable` end); none for a
    /// one-region sequence, whose rows the start state relaxes (`phase_rows`), or with the box.
    fn objective_lower_bound(&self, ctx: &StepContext, seq: &[&Region], variant: &Terminal) -> f64 {
        use crate::perception::geom::point_segment_distance;
        let (tx, ty, _) = self.target;
        if variant.in_box || seq.len() < 2 {
            return f64::NEG_INFINITY;
        }
        let last = seq[seq.len() - 1];
        let p = crate::perception::P2::new(tx, ty);
        let n = last.vertices.len();
        let d = if last.violation(p) <= 0.0 {
            0.0
        } else {
            (0..n)
                .map(|j| point_segment_distance(p, last.vertices[j], last.vertices[(j + 1) % n]))
                .fold(f64::INFINITY, f64::min)
        };
        // s_0 as ConstantSpeedOcp::new computes it (5.13).
        let s0 = (tx - ctx.state.x).hypot(ty - ctx.state.y).max(1e-3);
        (d - 0.1).max(0.0) / s0
    }

    /// [x, y, psi, V, omega_z, delta_f] (5.1); the speed is U_0's, the measured one kept.
    fn vehicle_state(&self, x: &[f64], m: &crate::control::VehicleState) -> Option<crate::control::VehicleState> {
        let &[x, y, psi, v, r, delta] = x else { return None };
        Some(crate::control::VehicleState { x, y, psi, v, r, delta, ..*m })
    }

    fn outputs(&self, plan: &Plan, sample: f64, _execution: f64) -> PlanOutputs {
        let nsteps = (plan.horizon() / sample).floor() as usize;
        let steering = (0..=nsteps).map(|k| plan.sample(k as f64 * sample).0[5]).collect();
        PlanOutputs { steering, ..Default::default() }
    }
}

/// The Ch. 5 OCP exactly as the MPC builds it (this formulation, Table 5.1/5.2 settings at
/// 20 m/s with R_LIDAR 100 m), over the three-region test corridor of
/// [`crate::ocp::catalog::ch5_regions`], from rest at the origin heading +x with the target
/// (150, 8) out of range: the Ch. 5 problem of the OCP benchmark and the solver cross-check.
pub fn corridor_problem() -> crate::ocp::catalog::Problem<ConstantSpeedOcp> {
    use crate::perception::{EdgeKind, P2};
    let formulation = ConstantSpeed {
        settings: Settings::thesis(20.0, 100.0, Limits::hmmwv()),
        target: (150.0, 8.0, None),
        r_lidar: 100.0,
    };
    let regions: Vec<Region> = crate::ocp::catalog::ch5_regions()
        .iter()
        .enumerate()
        .map(|(i, v)| {
            Region::new(i, v.iter().map(|&(x, y)| P2::new(x, y)).collect(), vec![EdgeKind::Obstacle; v.len()], None)
        })
        .collect();
    let state = crate::control::VehicleState { u: 20.0, ..Default::default() };
    let (ocp, guess) = formulation.ocp(
        &StepContext { t: 0.0, state: &state, previous: None },
        &regions.iter().collect::<Vec<_>>(),
        &Terminal::default(),
    );
    crate::ocp::catalog::Problem { name: "ch5_mpc_3region".into(), ocp, guess, objective: None }
}

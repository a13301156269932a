//! The Ch. 7 formulations MPC0-MPC4 as a [`Formulation`]: the variable-speed NLMPC of Ch. 6
//! ([`VariableSpeed`]: its perception, region sequences, terminal conditions, weights and
//! guesses) with the steering acceleration as the control (7.1)-(7.4) and the prediction
//! model's parameters from the worst-case scenarios ([`crate::ocp::robust::RobustOcp`]).
//!
//! MPC0 predicts with the nominal set, MPC1 with the trajectory set (S1), MPC2 with the load
//! set (S2); MPC3 and MPC4 predict with both (Sec. 7.5.2).

use super::driver::Nlmpc;
use super::formulation::{Formulation, Job, PlanOutputs, StepContext};
use super::variable_speed::{self, Terminal, VariableSpeed};
use crate::models::VariableSpeed3Dof;
use crate::ocp::robust::{RobustKind, RobustOcp};
use crate::ocp::{Guess, Ocp, Plan};
use crate::perception::{PerceptionParams, Pose, Region, RegionGraph, SafeRegion, TerminalMode};
use crate::robust::ParamSet;
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// What the Ch. 7 formulations add to the Ch. 6 settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobustSettings {
    pub kind: RobustKind,
    /// p_traj: the most likely "stiffest"-trajectory scenario (Table 7.3's S1).
    pub traj_set: ParamSet,
    /// p_load: the most likely smallest-load scenario (Table 7.3's S2).
    pub load_set: ParamSet,
    /// Steering-acceleration bound eta_max [rad/s^2]. The thesis gives none; 20 deg/s^2 lets the
    /// steering rate reach its 5 deg/s bound (6.13) in 0.25 s, half a T_e.
    pub eta_max: f64,
    /// Weight of eta_f^2 in the w_cf bracket of (6.33) [1/(rad/s^2)^2]; the thesis gives none.
    /// 0.01: next to w_gamma = 1 on gamma^2 it is a light smoothing of the rate.
    pub w_eta: f64,
}

impl RobustSettings {
    /// The thesis's scenarios for `kind`: S1 and S2 of Table 7.3.
    pub fn thesis(kind: RobustKind) -> Self {
        let s = |n| crate::robust::thesis_worst_case(n).unwrap_or_default();
        Self { kind, traj_set: s("S1"), load_set: s("S2"), eta_max: 20f64.to_radians(), w_eta: 0.01 }
    }

    /// The parameter set of the single-set formulations' model, and of MPC3/MPC4's trajectory
    /// set.
    pub fn prediction_set(&self) -> ParamSet {
        match self.kind {
            RobustKind::Mpc0 => ParamSet::NOMINAL,
            RobustKind::Mpc2 => self.load_set,
            RobustKind::Mpc1 | RobustKind::Mpc3 | RobustKind::Mpc4 => self.traj_set,
        }
    }
}

/// The robust controller's NLP solver: the interior point, then the SQP from the same guess on
/// every OCP it leaves unsolved (MPC3 and MPC4 clear the 50 LHD plants only so,
/// docs/results/robustness.md).
pub const NLP_SOLVER: crate::nlp::NlpSolverKind = crate::nlp::NlpSolverKind::IpmSqp;

/// A Ch. 7 NLMPC's configuration: the Ch. 6 configuration and what Ch. 7 adds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    pub base: variable_speed::Config,
    pub robust: RobustSettings,
}

impl Config {
    /// The Ch. 6 configuration for `scenario` with what the robust formulations change:
    /// - no prediction margin on F_z,threshold: the worst-case sets take its place, the
    ///   thesis's (7.16)-(7.17) (with the 500 N margin MPC4 failed 2 of the 50 LHD plants);
    /// - every OCP the interior point leaves unsolved goes to the SQP from the same guess
    ///   ([`NLP_SOLVER`]; with `--nlp-solver ipm` the SQP solves again
    ///   only where the interior point leaves a whole step without a plan,
    ///   [`super::driver::DriverSettings::sqp_rescue`]);
    /// - fall-back margins from 0.9 and 0.8 l_SM ([`super::driver::graded_margins`]).
    ///
    /// (docs/results/robustness.md for each.)
    pub fn base_for_scenario(
        scenario: &Scenario,
        r_lidar: f64,
        limits: &crate::characterize::Limits,
    ) -> variable_speed::Config {
        let mut base = variable_speed::Config::for_scenario(scenario, r_lidar, limits);
        base.ocp.fz_margin = 0.0;
        base.driver.nlp.solver = NLP_SOLVER;
        base.driver.sqp_rescue = true;
        // Cold starts: with the variable-speed warm start the worst-case table (S0-S6) lost
        // MPC4's clean sheet (a soft lift-off on S2) and turned two MPC0 failures into wheel
        // lift-offs (docs/results/realtime.md, section 0).
        base.driver.warm_start = false;
        let lsm = scenario.params.safety_margin;
        base.driver.reduced_margins = super::driver::graded_margins(lsm, &base.driver.reduced_margins);
        base
    }

    /// The controller for `scenario` with LIDAR range `r_lidar`.
    pub fn controller(&self, scenario: &Scenario, r_lidar: f64) -> Nlmpc<Robust> {
        let base = VariableSpeed { settings: self.base.ocp.clone(), target: scenario.target_point(), r_lidar };
        Nlmpc::new(
            Robust { base, settings: self.robust.clone() },
            self.base.driver.clone(),
            scenario.perception_params(),
        )
    }

    pub fn validate(&self) -> anyhow::Result<()> {
        self.base.validate()?;
        let r = &self.robust;
        anyhow::ensure!(r.eta_max.is_finite() && r.eta_max > 0.0, "eta_max {} must be positive", r.eta_max);
        anyhow::ensure!(r.w_eta.is_finite() && r.w_eta >= 0.0, "w_eta {} must be >= 0", r.w_eta);
        Ok(())
    }
}

/// The Ch. 7 formulation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Robust {
    pub base: VariableSpeed,
    pub settings: RobustSettings,
}

/// The handover's steering rate (after the Ch. 6 handover's U, a_x, delta_f), and the load
/// set's V, omega_z (MPC3, MPC4).
const GAMMA_HANDOVER: usize = 3;
const LOAD_HANDOVER: usize = 4;

impl Robust {
    /// The prediction model with the parameter set `set`.
    fn vehicle(&self, set: &ParamSet) -> VariableSpeed3Dof {
        let mut v = self.base.settings.vehicle();
        v.params = set.prediction_params(&v.params);
        v
    }

    /// The set whose rear loads the wheel-load constraints bound: the load set for MPC3 and
    /// MPC4, the single prediction set otherwise.
    fn load_constrained_set(&self) -> ParamSet {
        let s = &self.settings;
        if s.kind.double() {
            s.load_set
        } else {
            s.prediction_set()
        }
    }

    /// The OCP model of a step, from the Ch. 6 model `base` (target, weights, events).
    fn model(&self, mut base: crate::ocp::formulations::VariableSpeedOcp) -> RobustOcp {
        let s = &self.settings;
        base.vehicle = self.vehicle(&s.prediction_set());
        let load = s.kind.double().then(|| self.vehicle(&s.load_set));
        RobustOcp { base, kind: s.kind, load, w_eta: s.w_eta }
    }
}

impl Formulation for Robust {
    type Model = RobustOcp;
    type Variant = Terminal;

    fn name(&self) -> &'static str {
        self.settings.kind.name()
    }

    fn settings(&self) -> serde_json::Value {
        serde_json::json!({ "variable_speed": self.base.settings, "robust": self.settings })
    }

    fn steering_limit(&self) -> f64 {
        self.base.steering_limit()
    }

    fn terminal_mode(&self, params: &PerceptionParams, pose: Pose, range: f64) -> TerminalMode {
        self.base.terminal_mode(params, pose, range)
    }

    fn jobs(&self, ctx: &StepContext, sr: &SafeRegion, graph: &RegionGraph) -> Vec<Job<Terminal>> {
        self.base.jobs(ctx, sr, graph)
    }

    fn variant_label(&self, v: &Terminal) -> String {
        self.base.variant_label(v)
    }

    /// The Ch. 6 OCP of the sequence, with gamma_f a state bounded by (6.13), eta_f and J_x the
    /// controls, the second set's states for MPC3/MPC4, and the first phase's load floor at the
    /// constrained set's prediction of the start.
    fn ocp(&self, ctx: &StepContext, seq: &[&Region], variant: &Terminal) -> (Ocp<RobustOcp>, Guess) {
        let (ocp, guess) = self.base.ocp(ctx, seq, variant);
        let vs = &self.base.settings;
        let s = &self.settings;
        let model = self.model(ocp.model);
        let double = s.kind.double();
        let x8: Vec<f64> = ocp.initial_state.iter().map(|v| v.unwrap_or(0.0)).collect();
        let gamma0 = ctx
            .previous
            .and_then(|p| p.handover.get(GAMMA_HANDOVER).copied())
            .unwrap_or(0.0)
            .clamp(-vs.rate_max, vs.rate_max);
        let extend = |x: &[f64], gamma: f64| {
            let mut v = x.to_vec();
            v.push(gamma);
            if double {
                v.extend([x[4], x[5]]);
            }
            v
        };
        let mut x0 = extend(&x8, gamma0);
        // The load set's lateral states (MPC3, MPC4) continue its own prediction: they are
        // those of a truck with p_load driven by the same commands, and the measured V,
        // omega_z of a plant with other tires put that model far from its own force balance
        // (docs/robustness.md). The first step starts from the measurement.
        if let Some(h) = ctx.previous.map(|p| &p.handover).filter(|h| double && h.len() == LOAD_HANDOVER + 2) {
            x0[9] = h[LOAD_HANDOVER];
            x0[10] = h[LOAD_HANDOVER + 1];
        }
        // The floors of (7.16)-(7.17) and (7.22)-(7.23) in the first phase: as in Ch. 6, at most
        // the predicted load of the start less 100 N, each set's own.
        let (traj0, load0) = model.start_loads(&x0);
        let fz_plan = vs.fz_plan();
        let first_load = fz_plan.min(load0 - 100.0);
        let first_traj = fz_plan.min(traj0 - 100.0);
        let mut phases = ocp.phases;
        for (k, ph) in phases.iter_mut().enumerate() {
            ph.x_lo.push(-vs.rate_max);
            ph.x_hi.push(vs.rate_max);
            if double {
                ph.x_lo.extend([f64::NEG_INFINITY; 2]);
                ph.x_hi.extend([f64::INFINITY; 2]);
            }
            ph.u_lo = vec![-s.eta_max, -vs.jerk_max];
            ph.u_hi = vec![s.eta_max, vs.jerk_max];
            let (fl, ft) = if k == 0 { (first_load, first_traj) } else { (fz_plan, fz_plan) };
            // The Ch. 6 parameters are [floor, rows...].
            ph.params = RobustOcp::phase_params(fl, ft, ph.params.get(1..).unwrap_or(&[]));
        }
        let (tmin, tmax) = ocp.horizon;
        let guess = match guess {
            // The Ch. 6 guess's steering rate becomes the state gamma_f, eta_f = 0.
            Guess::Trajectory { t, x, u, durations } => {
                let mut x: Vec<Vec<f64>> = x.iter().zip(&u).map(|(x, u)| extend(x, u[0])).collect();
                if let Some(first) = x.first_mut() {
                    first.copy_from_slice(&x0);
                }
                let u = u.iter().map(|u| vec![0.0, u[1]]).collect();
                Guess::Trajectory { t, x, u, durations }
            }
            Guess::StraightLine { to, u, durations, .. } => {
                Guess::StraightLine { from: x0.clone(), to: extend(&to, u[0]), u: vec![0.0, u[1]], durations }
            }
            Guess::Rollout { x0: _, dt, u, durations } => {
                Guess::Rollout { x0: x0.clone(), dt, u: u.iter().map(|u| vec![0.0, u[1]]).collect(), durations }
            }
        };
        let ocp = Ocp::new(model, phases).initial_state(&x0).horizon(tmin, tmax);
        (ocp, guess)
    }

    fn vehicle_state(&self, x: &[f64], m: &crate::control::VehicleState) -> Option<crate::control::VehicleState> {
        self.base.vehicle_state(x.get(..8)?, m)
    }

    /// The Ch. 6 braking fall-back, its rear loads predicted by the set the load constraints
    /// see (S2 for MPC2-MPC4, the nominal set for MPC0, S1 for MPC1).
    fn failsafe_deceleration(&self, st: &crate::control::VehicleState) -> Option<f64> {
        variable_speed::braking_limit(&self.base.settings, &self.vehicle(&self.load_constrained_set()), st)
    }

    fn least_fallback_margin(&self, st: &crate::control::VehicleState) -> f64 {
        self.base.least_fallback_margin(st)
    }

    /// The Ch. 6 outputs, with the rear loads of the set the constraints see and the steering
    /// rate at T_e added to the handover.
    fn outputs(&self, plan: &Plan, sample: f64, execution: f64) -> PlanOutputs {
        let mut out = self.base.outputs(plan, sample, execution);
        let s = &self.settings;
        let v = self.vehicle(&self.load_constrained_set());
        for (k, l) in out.rear_loads.iter_mut().enumerate() {
            let x = plan.sample(k as f64 * sample).0;
            let xs: [f64; 8] = if s.kind.double() {
                [x[0], x[1], x[2], x[3], x[9], x[10], x[6], x[7]]
            } else {
                [x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]]
            };
            let r = v.rear_loads(&xs);
            *l = [r.rl, r.rr];
        }
        let xe = plan.sample(execution).0;
        out.handover.push(xe[8]);
        if s.kind.double() {
            out.handover.extend([xe[9], xe[10]]);
        }
        out
    }
}

//! The exhaustive-search MPC as a [`Controller`]: at each step the safe polygon of the scan,
//! the tree search with the chosen prediction model, and the first T_e of the least-cost
//! leaf; re-planned from the measured state (and, for the 14-DoF model, the plant's own
//! state) at the next step.

use super::config::SearchConfig;
use super::fmu_predictor::FmuRollout;
use super::predictor::{ModelKind, Rollout, TwoDofRollout};
use super::safe::SafePolygon;
use super::tree::{self, Branch, Problem};
use crate::control::{Commands, Controller, Observation, Step};
use crate::fmu::Fmu;
use crate::mpc::{SolveRecord, SolveStatus, StepPlan};
use crate::nlp::Status;
use crate::perception::PerceptionParams;
use crate::scenario::Scenario;
use crate::sim::plant::PlantState;
use anyhow::Result;
use std::time::Instant;

/// Steering commands [rad] and the predicted front-centre path [m], one entry per step.
type Plan = (Vec<f64>, Vec<(f64, f64)>);

/// The controller of Ch. 3.
pub struct ExhaustiveSearch {
    cfg: SearchConfig,
    model: ModelKind,
    perception: PerceptionParams,
    target: (f64, f64),
    workers: Vec<Box<dyn Rollout>>,
    plant: Option<PlantState>,
    /// The last executed plan and its step's time.
    previous: Option<(f64, Plan)>,
    /// The pool indices of the last step's best leaf (the next search visits them first).
    previous_levels: Option<Vec<usize>>,
    totals: Totals,
}

/// The searches' work over a run, recorded with the settings.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Totals {
    /// Intervals simulated.
    pub intervals: usize,
    /// Subtrees skipped by the bound.
    pub pruned: usize,
    /// Searches run again without pruning (a predicted step broke the bound's assumption).
    pub reruns_unpruned: usize,
    /// The longest predicted front-centre step of any search, over U_0 dt (the bound
    /// assumes at most `reach_factor`).
    pub max_step_ratio: f64,
    /// Searches stopped by the budget ([`SearchConfig::budget`]).
    pub over_budget: usize,
}

impl ExhaustiveSearch {
    /// The controller for `scenario` with prediction model `model`; `fmu` is the plant FMU,
    /// needed by the 14-DoF model (its predictor instances). `drag_load_transfer`: see
    /// [`ModelKind::two_dof`].
    pub fn new(
        cfg: SearchConfig,
        model: ModelKind,
        scenario: &Scenario,
        fmu: Option<&Fmu>,
        drag_load_transfer: bool,
    ) -> Result<Self> {
        cfg.validate()?;
        let threads = match cfg.threads {
            0 => std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            n => n,
        }
        .clamp(1, 64);
        let mut workers: Vec<Box<dyn Rollout>> = Vec::with_capacity(threads);
        for k in 0..threads {
            workers.push(match model.two_dof(cfg.speed, drag_load_transfer) {
                Some(m) => Box::new(TwoDofRollout::new(m)),
                None => {
                    let fmu = fmu.ok_or_else(|| anyhow::anyhow!("the 14-DoF prediction model needs the plant FMU"))?;
                    Box::new(FmuRollout::new(fmu, &format!("predictor-{k}"), cfg.speed)?)
                }
            });
        }
        let mut perception = scenario.perception_params();
        perception.safety_margin = cfg.safety_margin;
        Ok(Self {
            cfg,
            model,
            perception,
            target: (scenario.target.x, scenario.target.y),
            workers,
            plant: None,
            previous: None,
            previous_levels: None,
            totals: Totals::default(),
        })
    }

    pub fn config(&self) -> &SearchConfig {
        &self.cfg
    }

    pub fn model(&self) -> ModelKind {
        self.model
    }

    /// The searches' work so far.
    pub fn totals(&self) -> Totals {
        self.totals
    }

    /// The steering of the previous plan from time `t` on, if it reaches past `t`.
    fn previous_from(&self, t: f64) -> Option<Plan> {
        let (t0, (steer, path)) = self.previous.as_ref()?;
        let k = ((t - t0) / self.cfg.dt).round() as usize;
        (k + 1 < steer.len()).then(|| (steer[k..].to_vec(), path[k.min(path.len())..].to_vec()))
    }
}

impl Controller for ExhaustiveSearch {
    fn name(&self) -> &str {
        "exhaustive-search"
    }

    fn settings(&self) -> serde_json::Value {
        serde_json::json!({
            "prediction_model": self.model.name(),
            "search": self.cfg,
            "perception": self.perception,
            "search_totals": self.totals,
        })
    }

    fn steering_limit(&self) -> Option<f64> {
        Some(self.cfg.delta_max)
    }

    fn wants_plant_state(&self) -> bool {
        self.model == ModelKind::FourteenDof
    }

    fn plant_state(&mut self, state: PlantState) {
        self.plant = Some(state);
    }

    fn step(&mut self, obs: &Observation) -> Step {
        let started = Instant::now();
        let safe = SafePolygon::from_scan(obs.scan, &self.perception, self.cfg.range_slack);
        let pool = self.cfg.pool();
        let problem = Problem {
            cfg: &self.cfg,
            pool,
            target: self.target,
            start: obs.state,
            plant: self.plant.as_ref(),
            hint: self.previous_levels.take(),
        };
        let found = tree::search(&problem, &mut self.workers, &|x, y| safe.contains(x, y));
        let solve_ms = started.elapsed().as_secs_f64() * 1e3;
        let (best, deepest, leaves, nodes, out_of_time, why) = match found {
            Ok(r) => {
                let t = &mut self.totals;
                t.intervals += r.nodes;
                t.pruned += r.pruned;
                t.reruns_unpruned += usize::from(r.rerun_unpruned);
                t.max_step_ratio = t.max_step_ratio.max(r.max_step_ratio);
                t.over_budget += usize::from(r.out_of_time);
                log::debug!(
                    "t = {:.2} s: {} leaves, {} intervals, {} pruned, longest step {:.5} U_0 dt{}",
                    obs.t,
                    r.leaves,
                    r.nodes,
                    r.pruned,
                    r.max_step_ratio,
                    if r.out_of_time { ", stopped by the budget" } else { "" }
                );
                let why = if r.out_of_time { "the budget ran out before a leaf" } else { "no leaf survived" };
                (r.best, r.deepest, r.leaves, r.nodes, r.out_of_time, why.to_string())
            }
            Err(e) => {
                log::warn!("t = {:.2} s: the search failed: {e:#}", obs.t);
                (None, None, 0, 0, false, format!("the search failed: {e}"))
            }
        };
        self.previous_levels = best.as_ref().map(|b| b.levels.clone());
        // A search the budget stopped is recorded as TimeLimit, with the leaf it used.
        let (status, objective) = match &best {
            Some(b) if out_of_time => (SolveStatus::Solved(Status::TimeLimit), b.cost),
            Some(b) => (SolveStatus::Solved(Status::Converged), b.cost),
            None => (SolveStatus::NotSolved(why.clone()), f64::NAN),
        };
        // No surviving leaf: the longer of the two known-safe continuations, the previous
        // plan's remainder (safe in the previous scan) and the deepest feasible branch (safe
        // in this one), the latter on a tie.
        let remainder = self.previous_from(obs.t);
        let deepest = deepest.filter(|b| !b.steering.is_empty());
        let (steering, path, failsafe) = match (best, remainder, deepest) {
            (Some(b), _, _) => (b.steering, b.path, None),
            (None, Some((s, p)), d) if d.as_ref().is_none_or(|d| s.len() > d.steering.len()) => {
                (s, p, Some(format!("{why}: the previous plan's remainder")))
            }
            (None, _, Some(Branch { steering, path, levels, .. })) => {
                let n = levels.len();
                (steering, path, Some(format!("{why}: the deepest feasible branch ({n} of {} intervals)", self.cfg.np)))
            }
            (None, _, None) => {
                (vec![obs.state.delta], Vec::new(), Some(format!("{why}: no feasible interval, steering held")))
            }
        };
        if let Some(f) = &failsafe {
            log::info!("t = {:.2} s: {f}", obs.t);
        }
        self.previous = Some((obs.t, (steering.clone(), path.clone())));
        let solve = SolveRecord {
            t: obs.t,
            terminal: 0,
            regions: leaves,
            status,
            objective,
            iterations: nodes,
            solve_ms,
            start: Default::default(),
        };
        let plan = StepPlan {
            t: obs.t,
            path,
            steering: steering.clone(),
            speed: Vec::new(),
            acceleration: Vec::new(),
            rear_loads: Vec::new(),
            handover: Vec::new(),
            horizon: self.cfg.tp,
            failsafe,
        };
        Step {
            commands: Commands { sample: self.cfg.dt, steering, speed: None, acceleration: None },
            next: obs.t + self.cfg.te,
            plan: Some(plan),
            solves: vec![solve],
        }
    }
}

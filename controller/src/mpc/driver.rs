//! The generic NLMPC driver: one step perceives the scan, solves one OCP per region sequence
//! (in parallel) through the formulation and the NLP dispatch, aggregates the solved plans,
//! and falls back where none solved: the polar partition (Sec. 4.4), then reduced safety
//! margins, then (optionally) the least-violation plan, then the rest of the previous plan.

use super::formulation::{Formulation, Job, PlanOutputs, StepContext};
use super::{SolveRecord, SolveStatus, StepPlan};
use crate::control::{Commands, Controller, Observation, Step, VehicleState};
use crate::nlp::{KktCache, NlpSettings, Status, WarmStart};
use crate::ocp::Transcription;
use crate::perception::{
    perceive_scan_for_planning, PartitionKind, Perception, PerceptionParams, Pose, RegionGraph, SafeRegion, Scan,
};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// How the plans of one step's sequences become the step's plan.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aggregation {
    /// The solved plan of lowest objective (Ch. 5-6).
    #[default]
    LowestCost,
}

/// Settings of the driver, common to every formulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriverSettings {
    /// Execution horizon T_e [s] (a multiple of the plant's 0.01 s communication step).
    pub execution: f64,
    /// Command sample [s].
    pub sample: f64,
    /// Solve the sequences on this many threads (0: available cores).
    pub threads: usize,
    /// The NLP solver of every OCP and its settings.
    pub nlp: NlpSettings,
    pub aggregation: Aggregation,
    /// When no OCP of either partition solves and the rest of the previous plan leaves the
    /// present safe region, execute a plan of an OCP that came back `Infeasible` if its
    /// constraint violation (infinity norm; the region rows are in metres) is at most this
    /// [m], eating into the safety margin l_SM. Default 0 (off): measured on Ch. 5 with
    /// 1.0 m, it did not save test case 1 at 25 m/s (the plant then turns about 5 % less than
    /// the prediction model at the steering limit and still clips the corner) and it turned
    /// test case 3 from success into a collision. Kept for the robustness studies.
    pub least_violation_max: f64,
    /// Smaller safety margins [m] to plan with, in order, when no OCP of either partition is
    /// feasible with the scenario's l_SM: the margin is a buffer for the plant's deviation
    /// from the prediction, and a plan that re-optimises from the measured state inside a
    /// thinner buffer beats replaying the previous plan open loop (which is what let the
    /// truck drift into the obstacles it had planned around). Default [2.0, 1.4, 1.2] (those
    /// below the scenario's l_SM; the last 0.12 m above the half-width 1.08 m of the body);
    /// empty turns it off. Such a step counts as a fail-safe step and says why. Measured on
    /// test case 3 (l_SM = 1.6 m) over LIDAR seeds 1-6: 6 of 6 collision free with
    /// [1.4, 1.2], 5 of 6 with [1.5] (one soft collision).
    pub reduced_margins: Vec<f64>,
    /// Write every OCP solved as JSON into this directory (state, regions, guess, result,
    /// status and residuals), for debugging a run (`agv run --dump-ocp DIR`).
    pub dump_ocp: Option<PathBuf>,
}

impl Default for DriverSettings {
    fn default() -> Self {
        Self {
            execution: 0.5,
            sample: 0.05,
            threads: 0,
            nlp: NlpSettings::default(),
            aggregation: Aggregation::LowestCost,
            least_violation_max: 0.0,
            reduced_margins: vec![2.0, 1.4, 1.2],
            dump_ocp: None,
        }
    }
}

/// The NLP settings of the MPC's OCPs, for every formulation: the MPC tolerances (1e-4
/// stationarity, 1e-6 feasibility), at most 100 iterations and 1 s per solve (an over-budget
/// solve falls back to the previous plan); the SQP by default. The interior point uses
/// IPOPT's adaptive barrier update (every OCP starts cold from its guess): over LIDAR seeds
/// 1-5 of the Ch. 5 cases it gave 63 of the 65 thesis outcomes against the monotone update's
/// 60 (docs/results/ch5-results.md).
pub fn mpc_nlp_settings() -> NlpSettings {
    use crate::nlp::{IpmSettings, MuStrategy, NlpSolverKind, SqpSettings};
    NlpSettings {
        solver: NlpSolverKind::Sqp,
        sqp: SqpSettings { time_limit: 1.0, max_iter: 100, ..SqpSettings::mpc() },
        ipm: IpmSettings {
            time_limit: 1.0,
            max_iter: 100,
            mu_strategy: MuStrategy::Adaptive,
            // Without the restoration phase: in closed loop (Ch. 5, test cases 1-3) it
            // changed no outcome, and the OCPs it restored were mostly out of reach and ran on
            // to the iteration limit instead of ending `Infeasible` quickly: 0.5-13 % more
            // interior-point iterations per run (docs/results/ocp-solvers.md).
            restoration: false,
            ..IpmSettings::mpc()
        },
    }
}

/// The result of one OCP.
struct Solved {
    record: SolveRecord,
    /// Constraint violation (infinity norm) of a solve that ended `Infeasible`.
    infeasible_violation: Option<f64>,
    path: Vec<(f64, f64)>,
    outputs: PlanOutputs,
    horizon: f64,
}

impl Solved {
    fn ok(&self) -> bool {
        self.record.status.ok()
    }
}

/// An NLMPC: a formulation under the driver, with its memory (the previous plan for the
/// fail-safe) and the perception of each scan.
pub struct Nlmpc<F: Formulation> {
    pub formulation: F,
    pub settings: DriverSettings,
    pub perception: PerceptionParams,
    previous: Option<StepPlan>,
    /// The interior point's KKT analyses, kept over the steps and shared by the threads.
    kkt_cache: Arc<KktCache>,
}

impl<F: Formulation> Nlmpc<F> {
    pub fn new(formulation: F, settings: DriverSettings, perception: PerceptionParams) -> Self {
        Self { formulation, settings, perception, previous: None, kkt_cache: Arc::new(KktCache::default()) }
    }

    /// The perception of a scan taken at `pose`, with the formulation's terminal regions
    /// (and the fall-back of [`perceive_scan_for_planning`] when they give no sequence).
    pub fn perceive(&self, scan: &Scan, pose: Pose) -> Perception {
        let mode = self.formulation.terminal_mode(&self.perception, pose, scan.range);
        perceive_scan_for_planning(scan, pose, &self.perception, mode)
    }

    /// One MPC step at time `t` from `state` with the `perception` of that instant: the plan
    /// and the records of every OCP solved.
    pub fn plan(&mut self, t: f64, state: &VehicleState, perception: &Perception) -> (StepPlan, Vec<SolveRecord>) {
        let mut records = Vec::new();
        let (mut best, mut least) =
            self.solve_sequences(t, state, &perception.safe_region, &perception.graph, &mut records);
        if best.is_none() {
            // Fail-safe partition: the polar one (Sec. 4.4).
            let (sr, g) = perception.repartition(PartitionKind::Polar);
            let (b2, l2) = self.solve_sequences(t, state, &sr, &g, &mut records);
            best = b2;
            least.extend(l2);
        }
        let mut reduced = None;
        if best.is_none() {
            for &m in self.settings.reduced_margins.iter().filter(|&&m| m < perception.safety_margin) {
                let thin = perception.with_margin(m);
                let (mut b, _) = self.solve_sequences(t, state, &thin.safe_region, &thin.graph, &mut records);
                if b.is_none() {
                    let (sr, g) = thin.repartition(PartitionKind::Polar);
                    b = self.solve_sequences(t, state, &sr, &g, &mut records).0;
                }
                if b.is_some() {
                    best = b;
                    reduced = Some(m);
                    break;
                }
            }
        }
        let plan = match best {
            Some(s) => StepPlan {
                t,
                path: s.path,
                steering: s.outputs.steering,
                speed: s.outputs.speed,
                rear_loads: s.outputs.rear_loads,
                handover: s.outputs.handover,
                horizon: s.horizon,
                failsafe: reduced.map(|m| {
                    format!(
                        "every OCP infeasible with l_SM = {:.2} m: plan with l_SM = {m:.2} m",
                        perception.safety_margin
                    )
                }),
            },
            None => match self.least_violation(t, state, perception, least) {
                Some(l) => StepPlan {
                    t,
                    failsafe: Some(format!(
                        "every OCP infeasible: least-violation plan ({:.3} m over the region bounds)",
                        l.infeasible_violation.unwrap_or(0.0)
                    )),
                    path: l.path,
                    steering: l.outputs.steering,
                    speed: l.outputs.speed,
                    rear_loads: l.outputs.rear_loads,
                    handover: l.outputs.handover,
                    horizon: l.horizon,
                },
                None => {
                    let reason =
                        if perception.graph.sequences.is_empty() { "no region sequence" } else { "no OCP solved" };
                    self.fallback(t, state, reason)
                }
            },
        };
        self.previous = Some(plan.clone());
        (plan, records)
    }

    /// The infeasible plan to execute when no OCP solved, if any (off unless
    /// `least_violation_max` > 0). The rest of the previous plan stays the fallback while it
    /// lies inside the present safe region. When it does not (an obstacle has come into view
    /// across it), the infeasible plan within the violation bound that ends nearest the
    /// previous plan's end: the choice between two openings must not flip from step to step
    /// while neither is reachable (it steered left and right in turn at 25 m/s); without a
    /// previous plan, the smallest violation.
    fn least_violation(
        &self,
        t: f64,
        state: &VehicleState,
        perception: &Perception,
        infeasible: Vec<Solved>,
    ) -> Option<Solved> {
        let max = self.settings.least_violation_max;
        if max <= 0.0 || infeasible.is_empty() {
            return None;
        }
        let previous_safe = self.previous.as_ref().is_some_and(|p| {
            let (h0, h1) = (state.psi.cos(), state.psi.sin());
            p.horizon - (t - p.t) >= self.settings.execution
                && p.path
                    .iter()
                    .filter(|q| (q.0 - state.x) * h0 + (q.1 - state.y) * h1 > 0.0)
                    .all(|q| perception.safe_region.contains(q.0, q.1, 0.05))
        });
        if previous_safe {
            return None;
        }
        let prev_end = self.previous.as_ref().and_then(|p| p.path.last().copied());
        let violation = |l: &Solved| l.infeasible_violation.unwrap_or(f64::INFINITY);
        let rank = |l: &Solved| match (prev_end, l.path.last()) {
            (Some(a), Some(b)) => ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt(),
            _ => violation(l),
        };
        infeasible.into_iter().filter(|l| violation(l) <= max).min_by(|a, b| rank(a).total_cmp(&rank(b)))
    }

    /// The rest of the previous plan (or the present steering held) when no OCP solved.
    fn fallback(&self, t: f64, state: &VehicleState, reason: &str) -> StepPlan {
        let s = &self.settings;
        let n = (s.execution / s.sample).round() as usize;
        match &self.previous {
            Some(p) => {
                let skip = ((t - p.t) / s.sample).round() as usize;
                let rest = |v: &[f64], held: f64| {
                    let mut v: Vec<f64> = v.iter().skip(skip).copied().collect();
                    let last = v.last().copied().unwrap_or(held);
                    v.resize(n.max(v.len()), last);
                    v
                };
                let speed = if p.speed.is_empty() { Vec::new() } else { rest(&p.speed, state.u) };
                let skip_loads = skip.min(p.rear_loads.len());
                StepPlan {
                    t,
                    path: p.path.clone(),
                    steering: rest(&p.steering, state.delta),
                    speed,
                    rear_loads: p.rear_loads[skip_loads..].to_vec(),
                    handover: Vec::new(),
                    horizon: (p.horizon - (t - p.t)).max(0.0),
                    failsafe: Some(format!("{reason}: rest of the previous plan")),
                }
            }
            None => StepPlan {
                t,
                path: vec![(state.x, state.y)],
                steering: vec![state.delta; n],
                speed: Vec::new(),
                rear_loads: Vec::new(),
                handover: Vec::new(),
                horizon: 0.0,
                failsafe: Some(format!("{reason}: steering held")),
            },
        }
    }

    /// Every sequence of `graph` solved on the driver's threads: the aggregated plan, and
    /// the `Infeasible` ones with their violations (for the least-violation fall-back).
    fn solve_sequences(
        &self,
        t: f64,
        state: &VehicleState,
        sr: &SafeRegion,
        graph: &RegionGraph,
        records: &mut Vec<SolveRecord>,
    ) -> (Option<Solved>, Vec<Solved>) {
        let ctx = StepContext { t, state, previous: self.previous.as_ref() };
        let jobs = self.formulation.jobs(&ctx, sr, graph);
        if jobs.is_empty() {
            return (None, Vec::new());
        }
        let threads = if self.settings.threads == 0 {
            std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
        } else {
            self.settings.threads
        };
        let next = AtomicUsize::new(0);
        let results: Vec<Mutex<Option<Solved>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
        std::thread::scope(|s| {
            for _ in 0..threads.min(jobs.len()).max(1) {
                s.spawn(|| loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= jobs.len() {
                        break;
                    }
                    let r = self.solve_one(t, state, sr, &jobs[i]);
                    *results[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                });
            }
        });
        let mut best: Option<Solved> = None;
        let mut infeasible = Vec::new();
        for r in results.into_iter().filter_map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner())) {
            records.push(r.record.clone());
            if r.ok() {
                match self.settings.aggregation {
                    Aggregation::LowestCost => {
                        if best.as_ref().is_none_or(|b| r.record.objective < b.record.objective) {
                            best = Some(r);
                        }
                    }
                }
            } else if r.infeasible_violation.is_some() {
                infeasible.push(r);
            }
        }
        (best, infeasible)
    }

    fn solve_one(&self, t: f64, st: &VehicleState, sr: &SafeRegion, job: &Job<F::Variant>) -> Solved {
        let started = Instant::now();
        let (seq, terminal) = (&job.sequence.regions[..], job.sequence.terminal);
        let regions: Vec<_> = seq.iter().map(|&ri| &sr.regions[ri]).collect();
        let ctx = StepContext { t, state: st, previous: self.previous.as_ref() };
        let (ocp, guess) = self.formulation.ocp(&ctx, &regions, &job.variant);
        let n = seq.len();
        let record = |status: SolveStatus, objective: f64, iterations: usize| SolveRecord {
            t,
            terminal,
            regions: n,
            status,
            objective,
            iterations,
            solve_ms: started.elapsed().as_secs_f64() * 1e3,
        };
        let fail = |why: String| Solved {
            record: record(SolveStatus::NotSolved(why), f64::INFINITY, 0),
            infeasible_violation: None,
            path: Vec::new(),
            outputs: PlanOutputs::default(),
            horizon: 0.0,
        };
        let tr = match Transcription::new(ocp) {
            Ok(tr) => tr,
            Err(e) => return fail(format!("transcription: {e}")),
        };
        let xinit = match tr.initial_point(&guess) {
            Ok(x) => x,
            Err(e) => return fail(format!("guess: {e}")),
        };
        let warm = WarmStart { x: xinit, ..Default::default() };
        let res = self.settings.nlp.solve(&tr, &warm, &self.kkt_cache);
        let plan = tr.plan(&res.x);
        if let Some(dir) = &self.settings.dump_ocp {
            let label = self.formulation.variant_label(&job.variant);
            dump(dir, t, st, &regions, (seq, terminal, &label), &tr.plan(&warm.x).xy(), &plan.xy(), &res);
        }
        let outputs = self.formulation.outputs(&plan, self.settings.sample, self.settings.execution);
        Solved {
            record: record(SolveStatus::Solved(res.status), res.objective, res.stats.iterations),
            infeasible_violation: (res.status == Status::Infeasible).then_some(res.stats.residuals.feasibility),
            path: plan.xy(),
            outputs,
            horizon: plan.horizon(),
        }
    }
}

/// One OCP of the run as JSON (state, regions, guess, result, status, residuals) in `dir`.
#[allow(clippy::too_many_arguments)]
fn dump(
    dir: &std::path::Path,
    t: f64,
    st: &VehicleState,
    regions: &[&crate::perception::Region],
    (seq, terminal, label): (&[usize], usize, &str),
    guess: &[(f64, f64)],
    result: &[(f64, f64)],
    res: &crate::nlp::NlpResult,
) {
    let dump = serde_json::json!({
        "t": t, "terminal": terminal, "variant": label, "state": [st.x, st.y, st.psi, st.v, st.r, st.delta],
        "regions": regions.iter().map(|r| r.vertices.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "guess": guess, "result": result, "status": format!("{:?}", res.status),
        "objective": res.objective, "iterations": res.stats.iterations, "residuals": res.stats.residuals,
    });
    let path = dir.join(format!(
        "t{t:07.2}_seq{}_r{terminal}{label}.json",
        seq.iter().map(|r| r.to_string()).collect::<Vec<_>>().join("-")
    ));
    if let Err(e) = std::fs::create_dir_all(dir).and_then(|_| std::fs::write(&path, dump.to_string())) {
        log::warn!("--dump-ocp: {}: {e}", path.display());
    }
}

impl<F: Formulation> Controller for Nlmpc<F> {
    fn name(&self) -> &str {
        self.formulation.name()
    }

    fn settings(&self) -> serde_json::Value {
        serde_json::json!({
            "formulation": self.formulation.settings(),
            "driver": self.settings,
            "perception": self.perception,
        })
    }

    fn steering_limit(&self) -> Option<f64> {
        Some(self.formulation.steering_limit())
    }

    fn step(&mut self, obs: &Observation) -> Step {
        let st = &obs.state;
        let perception = self.perceive(obs.scan, Pose::new(st.x, st.y, st.psi));
        let (plan, solves) = self.plan(obs.t, st, &perception);
        let speed = (!plan.speed.is_empty()).then(|| plan.speed.clone());
        Step {
            commands: Commands { sample: self.settings.sample, steering: plan.steering.clone(), speed },
            next: obs.t + self.settings.execution,
            plan: Some(plan),
            solves,
        }
    }
}

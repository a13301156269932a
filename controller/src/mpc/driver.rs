//! The generic NLMPC driver: one step perceives the scan, solves one OCP per region sequence
//! (in parallel) through the formulation and the NLP dispatch, aggregates the solved plans,
//! and falls back where none solved: the polar partition (Sec. 4.4), then reduced safety
//! margins, then (optionally) the least-violation plan, then the rest of the previous plan.
//! With `seen_openings_first` a step that sees only hypothetical openings with l_SM first
//! tries a reduced margin that opens an opening the scan sees.

use super::formulation::{Formulation, Job, PlanOutputs, StepContext};
use super::{SolveRecord, SolveStart, SolveStatus, StepPlan};
use crate::control::{Controller, DelayedStep, Latency, Observation, Step, VehicleState};
use crate::nlp::{KktCache, Nlp, NlpSettings, Status, WarmStart};
use crate::ocp::{Plan, Transcription};
use crate::perception::{
    perceive_scan_for_planning, PartitionKind, Perception, PerceptionParams, Pose, RegionGraph, SafeRegion, Scan,
    TerminalBasis,
};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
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
    /// [1.4, 1.2], 5 of 6 with [1.5] (one soft collision). A formulation may skip the thinnest
    /// rungs ([`Formulation::least_fallback_margin`]: the variable-speed one below U_min).
    pub reduced_margins: Vec<f64>,
    /// When the margin polygon with l_SM has no opening (its terminal regions come from
    /// hypothetical openings, Fig. 5.11) but the scan does, plan first with the largest of
    /// `reduced_margins` that opens a seen opening, and fall back to the hypothetical openings
    /// with l_SM only if no such OCP solves. A hypothetical opening is a guess about what the
    /// obstacles hide; at constant speed a wrong guess is a pocket the truck cannot leave, and
    /// in the random fields that was how most collisions began (docs/results/random-fields.md).
    /// Such a step counts as a reduced-margin step and says why. Default off here; on in the
    /// constant-speed controller ([`super::constant_speed::Config::thesis`]).
    #[serde(default)]
    pub seen_openings_first: bool,
    /// Write every OCP solved as JSON into this directory (state, regions, guess, result,
    /// status and residuals), for debugging a run (`agv run --dump-ocp DIR`).
    pub dump_ocp: Option<PathBuf>,
    /// Start every OCP from a plan of the previous step shifted by the time since then and
    /// mapped onto its sequence's phases ([`super::warm`]): of the previous step's solved plans
    /// the one whose mapping is nearest feasibility. A warm solve that fails is solved again
    /// from the formulation's guess (recorded as [`SolveStart::WarmThenCold`]). Default off;
    /// on in the variable-speed controller (`variable_speed::Config::thesis`).
    #[serde(default)]
    pub warm_start: bool,
    /// Solve a warm start that ended `Infeasible` again cold too (default off: other failures
    /// only).
    #[serde(default)]
    pub warm_retry_infeasible: bool,
    /// Solve a step's OCPs in the order of their objective's lower bound
    /// ([`Formulation::objective_lower_bound`]) and skip those whose bound is no better than
    /// the best objective solved so far: they cannot be the step's plan (default on).
    #[serde(default = "yes")]
    pub skip_bounded: bool,
    /// Where every OCP of a sequence set ends without a plan under the interior point, solve
    /// the set again with the SQP (from the same starts) before the step falls back to a
    /// smaller margin or the fail-safe. The interior point can stall far from feasibility,
    /// its steps cut short by the fraction to the boundary, and call an OCP infeasible that
    /// the SQP's elastic mode solves; this costs SQP solves only on the steps that would
    /// otherwise have no plan. Default off; on in the robust controller (Ch. 7), where it
    /// took MPC3 and MPC4 to no failure on the 50 LHD plants (docs/results/robustness.md).
    #[serde(default)]
    pub sqp_rescue: bool,
}

fn yes() -> bool {
    true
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
            seen_openings_first: false,
            dump_ocp: None,
            warm_start: false,
            warm_retry_infeasible: false,
            skip_bounded: true,
            sqp_rescue: false,
        }
    }
}

/// A fall-back ladder that first keeps most of the margin: 0.9 l_SM and 0.8 l_SM (to the cm; the soft
/// distance's share of l_SM, Sec. 7.2), then the margins of `base` below those. With the
/// worst-case sets of Ch. 7 the plant turns more or less than the prediction, so the full
/// margin is lost by a few decimetres, not metres; jumping to 2.0 m of a 3 m margin let
/// MPC3's plans take the body within the soft distance (docs/results/robustness.md).
pub fn graded_margins(l_sm: f64, base: &[f64]) -> Vec<f64> {
    let cm = |m: f64| (m * 100.0).round() / 100.0;
    let top = [cm(0.9 * l_sm), cm(0.8 * l_sm)];
    let floor = top[1];
    top.into_iter().chain(base.iter().copied().filter(|&m| m < floor - 1e-9)).collect()
}

/// Brake the fall-back `plan` from speed `u` at deceleration `a` (its speed reference falls
/// to 0 over the execution horizon and stays there); a braking plan in force keeps braking
/// at the next fall-back, which takes the rest of it.
fn brake(plan: &mut StepPlan, u: f64, a: f64, sample: f64) {
    let n = plan.steering.len().max(1);
    plan.speed = (1..=n).map(|k| (u - a * sample * k as f64).max(0.0)).collect();
    plan.acceleration = plan.speed.iter().map(|&v| if v > 0.0 { -a } else { 0.0 }).collect();
    plan.failsafe = plan.failsafe.take().map(|f| format!("{f}, braking"));
}

/// The NLP settings of the MPC's OCPs, for every formulation: the MPC tolerances (1e-4
/// stationarity, 1e-6 feasibility), at most 100 iterations and 1 s per solve (an over-budget
/// solve falls back to the previous plan). The interior point by default: on LIDAR seeds 1-5
/// of the Ch. 5 and Ch. 6 cases it keeps more thesis outcomes than the SQP and runs 3-7x
/// faster (docs/results/realtime.md, "The default solver"); the SQP stays selectable. The
/// interior point uses IPOPT's adaptive barrier update (every OCP starts cold from its
/// guess): over LIDAR seeds 1-5 of the Ch. 5 cases it gave 63 of the 65 thesis outcomes
/// against the monotone update's 60 (docs/results/ch5-results.md).
pub fn mpc_nlp_settings() -> NlpSettings {
    use crate::nlp::{IpmSettings, MuStrategy, NlpSolverKind, SqpSettings};
    NlpSettings {
        solver: NlpSolverKind::Ipm,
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
            // Eight stalled iterations, not 15, end an OCP `Infeasible`: over the 30 runs of
            // Ch. 5 and 6 (seeds 1-5) the same outcomes and fail-safe steps, test case 3
            // 1.6x faster; six cost a Ch. 6 outcome (docs/results/realtime.md, section 0).
            infeasible_iter: 8,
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
    /// The solved trajectory (for the next step's warm start).
    plan: Option<Plan>,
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
    /// The solved plans of the last step that solved any, with its time: the warm starts.
    warm_plans: (f64, Vec<Plan>),
    /// The trajectory of the plan whose commands are in force, with its start time (for the
    /// prediction over a latency).
    in_force: Option<(f64, Plan)>,
    /// The wall time of the last step [s] (the prediction's lead with a measured latency).
    last_wall: f64,
    /// The interior point's KKT analyses, kept over the steps and shared by the threads.
    kkt_cache: Arc<KktCache>,
}

impl<F: Formulation> Nlmpc<F> {
    pub fn new(formulation: F, settings: DriverSettings, perception: PerceptionParams) -> Self {
        Self {
            formulation,
            settings,
            perception,
            previous: None,
            warm_plans: (0.0, Vec::new()),
            in_force: None,
            last_wall: 0.0,
            kkt_cache: Arc::new(KktCache::default()),
        }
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
        let mut log = StepLog::default();
        let lsm = perception.safety_margin;
        // A plan with a reduced margin, and why the full one was not kept.
        let mut reduced = None;
        let (seen, exhausted) = self.seen_opening(t, state, perception, &mut log);
        let (mut best, mut least) = match seen {
            Some((b, m)) => {
                reduced = Some((m, format!("no opening with l_SM = {lsm:.2} m, only hypothetical ones")));
                (Some(b), Vec::new())
            }
            None => self.solve_sequences(t, state, &perception.safe_region, &perception.graph, &mut log),
        };
        if best.is_none() {
            // Fail-safe partition: the polar one (Sec. 4.4).
            let (sr, g) = perception.repartition(PartitionKind::Polar);
            let (b2, l2) = self.solve_sequences(t, state, &sr, &g, &mut log);
            best = b2;
            least.extend(l2);
        }
        if best.is_none() {
            // The margins the seen-opening step solved in both partitions already failed.
            for m in self.rungs(state, lsm).filter(|m| !exhausted.contains(m)) {
                if let (Some(b), _) = self.solve_with_margin(t, state, &perception.with_margin(m), None, &mut log) {
                    best = Some(b);
                    reduced = Some((m, format!("every OCP infeasible with l_SM = {lsm:.2} m")));
                    break;
                }
            }
        }
        let chosen = best.as_ref().and_then(|s| s.plan.clone());
        let plan = match best {
            Some(s) => StepPlan {
                t,
                path: s.path,
                steering: s.outputs.steering,
                speed: s.outputs.speed,
                acceleration: s.outputs.acceleration,
                rear_loads: s.outputs.rear_loads,
                handover: s.outputs.handover,
                horizon: s.horizon,
                failsafe: reduced.map(|(m, why)| format!("{why}: plan with l_SM = {m:.2} m")),
            },
            None => match self.least_violation(t, state, perception, least) {
                Some(l) => {
                    if let Some(p) = &l.plan {
                        self.in_force = Some((t, p.clone()));
                    }
                    StepPlan {
                        t,
                        failsafe: Some(format!(
                            "every OCP infeasible: least-violation plan ({:.3} m over the region bounds)",
                            l.infeasible_violation.unwrap_or(0.0)
                        )),
                        path: l.path,
                        steering: l.outputs.steering,
                        speed: l.outputs.speed,
                        acceleration: l.outputs.acceleration,
                        rear_loads: l.outputs.rear_loads,
                        handover: l.outputs.handover,
                        horizon: l.horizon,
                    }
                }
                None => {
                    let reason =
                        if perception.graph.sequences.is_empty() { "no region sequence" } else { "no OCP solved" };
                    let mut plan = self.fallback(t, state, reason);
                    // Formulations that keep their speed (Ch. 5) skip the safety check.
                    let brakes = self.formulation.failsafe_deceleration(state);
                    if let Some(a) = brakes.filter(|_| !self.previous_safe(t, state, perception)) {
                        brake(&mut plan, state.u, a, self.settings.sample);
                    }
                    plan
                }
            },
        };
        if let Some(p) = chosen {
            self.in_force = Some((t, p));
        }
        self.previous = Some(plan.clone());
        if !log.plans.is_empty() {
            self.warm_plans = (t, log.plans);
        }
        (plan, log.records)
    }

    /// The fall-back ladder's margins below `l_sm`, in order, without those the formulation
    /// rules out at `state` ([`Formulation::least_fallback_margin`]).
    fn rungs(&self, state: &VehicleState, l_sm: f64) -> impl Iterator<Item = f64> + '_ {
        let floor = self.formulation.least_fallback_margin(state) - 1e-9;
        self.settings.reduced_margins.iter().copied().filter(move |&m| m < l_sm && m >= floor)
    }

    /// With [`DriverSettings::seen_openings_first`], where the full margin leaves only
    /// hypothetical openings but a reduced margin opens one the scan sees: the best plan over
    /// the sequences of the largest such margin (either partition) with that margin, and the
    /// margins whose OCPs were all solved in both partitions without a plan.
    fn seen_opening(
        &self,
        t: f64,
        state: &VehicleState,
        perception: &Perception,
        log: &mut StepLog,
    ) -> (Option<(Solved, f64)>, Vec<f64>) {
        let mut exhausted = Vec::new();
        if !self.settings.seen_openings_first || perception.graph.basis != TerminalBasis::HypotheticalOpenings {
            return (None, exhausted);
        }
        for m in self.rungs(state, perception.safety_margin) {
            let thin = perception.with_margin(m);
            if thin.graph.basis != TerminalBasis::Openings {
                continue;
            }
            match self.solve_with_margin(t, state, &thin, Some(TerminalBasis::Openings), log) {
                (Some(b), _) => return (Some((b, m)), exhausted),
                (None, true) => exhausted.push(m),
                (None, false) => {}
            }
        }
        (None, exhausted)
    }

    /// The best plan over the sequences of `thin` (a perception with a reduced margin), in
    /// its partition and then in the polar one; with `basis`, only a partition whose terminal
    /// regions come from it. Also whether both partitions were solved.
    fn solve_with_margin(
        &self,
        t: f64,
        state: &VehicleState,
        thin: &Perception,
        basis: Option<TerminalBasis>,
        log: &mut StepLog,
    ) -> (Option<Solved>, bool) {
        let wanted = |g: &RegionGraph| basis.is_none_or(|b| g.basis == b);
        let first = wanted(&thin.graph);
        if first {
            if let b @ Some(_) = self.solve_sequences(t, state, &thin.safe_region, &thin.graph, log).0 {
                return (b, false);
            }
        }
        let (sr, g) = thin.repartition(PartitionKind::Polar);
        if !wanted(&g) {
            return (None, false);
        }
        (self.solve_sequences(t, state, &sr, &g, log).0, first)
    }

    /// Whether the rest of the previous plan can still be driven: it lasts the execution
    /// horizon and its path ahead of the truck lies in the present safe region.
    fn previous_safe(&self, t: f64, state: &VehicleState, perception: &Perception) -> bool {
        self.previous.as_ref().is_some_and(|p| {
            let (h0, h1) = (state.psi.cos(), state.psi.sin());
            p.horizon - (t - p.t) >= self.settings.execution
                && p.path
                    .iter()
                    .filter(|q| (q.0 - state.x) * h0 + (q.1 - state.y) * h1 > 0.0)
                    .all(|q| perception.safe_region.contains(q.0, q.1, 0.05))
        })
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
        if self.previous_safe(t, state, perception) {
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
                // Past the previous plan's end its speed holds: no acceleration.
                let mut acceleration: Vec<f64> = p.acceleration.iter().skip(skip).copied().collect();
                if !p.acceleration.is_empty() {
                    acceleration.resize(n.max(acceleration.len()), 0.0);
                }
                let skip_loads = skip.min(p.rear_loads.len());
                StepPlan {
                    t,
                    path: p.path.clone(),
                    steering: rest(&p.steering, state.delta),
                    speed,
                    acceleration,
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
                acceleration: Vec::new(),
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
        log: &mut StepLog,
    ) -> (Option<Solved>, Vec<Solved>) {
        let ctx = StepContext { t, state, previous: self.previous.as_ref() };
        let jobs = self.formulation.jobs(&ctx, sr, graph);
        if jobs.is_empty() {
            return (None, Vec::new());
        }
        let nlp = &self.settings.nlp;
        let (best, infeasible) = self.solve_jobs(&ctx, sr, &jobs, nlp, false, log);
        if best.is_some() || !self.settings.sqp_rescue || nlp.solver != crate::nlp::NlpSolverKind::Ipm {
            return (best, infeasible);
        }
        let sqp = NlpSettings { solver: crate::nlp::NlpSolverKind::Sqp, ..nlp.clone() };
        let (best, more) = self.solve_jobs(&ctx, sr, &jobs, &sqp, true, log);
        (best, infeasible.into_iter().chain(more).collect())
    }

    /// [`Self::solve_sequences`]'s solves of `jobs` with the solver of `nlp` (recorded as
    /// [`SolveStart::SqpRescue`] with `rescue`).
    fn solve_jobs(
        &self,
        ctx: &StepContext,
        sr: &SafeRegion,
        jobs: &[Job<F::Variant>],
        nlp: &NlpSettings,
        rescue: bool,
        log: &mut StepLog,
    ) -> (Option<Solved>, Vec<Solved>) {
        let (t, state) = (ctx.t, ctx.state);
        let threads = if self.settings.threads == 0 {
            std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
        } else {
            self.settings.threads
        };
        let bounds: Vec<f64> = jobs
            .iter()
            .map(|j| {
                if !self.settings.skip_bounded {
                    return f64::NEG_INFINITY;
                }
                let regions: Vec<_> = j.sequence.regions.iter().map(|&ri| &sr.regions[ri]).collect();
                self.formulation.objective_lower_bound(ctx, &regions, &j.variant)
            })
            .collect();
        let mut order: Vec<usize> = (0..jobs.len()).collect();
        order.sort_by(|&a, &b| bounds[a].total_cmp(&bounds[b]));
        let best_objective = AtomicU64::new(f64::INFINITY.to_bits());
        let next = AtomicUsize::new(0);
        let results: Vec<Mutex<Option<Solved>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
        std::thread::scope(|s| {
            for _ in 0..threads.min(jobs.len()).max(1) {
                s.spawn(|| loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&i) = order.get(k) else { break };
                    let best = f64::from_bits(best_objective.load(Ordering::Acquire));
                    let r = if bounds[i] >= best {
                        self.skipped(t, &jobs[i], bounds[i], best)
                    } else {
                        // A solver that panics (a bug) loses its OCP, not the run.
                        let solve = std::panic::AssertUnwindSafe(|| self.solve_one(t, state, sr, &jobs[i], nlp));
                        let mut r = std::panic::catch_unwind(solve).unwrap_or_else(|p| {
                            let why = p
                                .downcast_ref::<&str>()
                                .map(|s| s.to_string())
                                .or_else(|| p.downcast_ref::<String>().cloned())
                                .unwrap_or_default();
                            log::error!("t = {t:.2} s: the OCP's solver panicked: {why}");
                            self.not_solved(t, &jobs[i], format!("the solver panicked: {why}"))
                        });
                        if rescue {
                            r.record.start = SolveStart::SqpRescue;
                        }
                        if r.ok() {
                            let _ = best_objective.fetch_update(Ordering::AcqRel, Ordering::Acquire, |b| {
                                (r.record.objective < f64::from_bits(b)).then_some(r.record.objective.to_bits())
                            });
                        }
                        r
                    };
                    *results[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                });
            }
        });
        let mut best: Option<Solved> = None;
        let mut infeasible = Vec::new();
        for r in results.into_iter().filter_map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner())) {
            log.records.push(r.record.clone());
            if r.ok() {
                log.plans.extend(r.plan.clone());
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

    /// The record of a job whose solve ended without a result (`why`).
    fn not_solved(&self, t: f64, job: &Job<F::Variant>, why: String) -> Solved {
        let mut s = self.skipped(t, job, 0.0, 0.0);
        s.record.status = SolveStatus::NotSolved(why);
        s
    }

    /// The record of a job not solved because its bound cannot beat `best`.
    fn skipped(&self, t: f64, job: &Job<F::Variant>, bound: f64, best: f64) -> Solved {
        Solved {
            record: SolveRecord {
                t,
                terminal: job.sequence.terminal,
                regions: job.sequence.regions.len(),
                status: SolveStatus::Skipped { bound, best },
                objective: f64::INFINITY,
                iterations: 0,
                solve_ms: 0.0,
                start: SolveStart::Cold,
            },
            infeasible_violation: None,
            path: Vec::new(),
            outputs: PlanOutputs::default(),
            horizon: 0.0,
            plan: None,
        }
    }

    fn solve_one(
        &self,
        t: f64,
        st: &VehicleState,
        sr: &SafeRegion,
        job: &Job<F::Variant>,
        nlp: &NlpSettings,
    ) -> Solved {
        let started = Instant::now();
        let (seq, terminal) = (&job.sequence.regions[..], job.sequence.terminal);
        let regions: Vec<_> = seq.iter().map(|&ri| &sr.regions[ri]).collect();
        let ctx = StepContext { t, state: st, previous: self.previous.as_ref() };
        let (ocp, guess) = self.formulation.ocp(&ctx, &regions, &job.variant);
        let n = seq.len();
        let record = |status: SolveStatus, objective: f64, iterations: usize, start: SolveStart| SolveRecord {
            t,
            terminal,
            regions: n,
            status,
            objective,
            iterations,
            solve_ms: started.elapsed().as_secs_f64() * 1e3,
            start,
        };
        let fail = |why: String| Solved {
            record: record(SolveStatus::NotSolved(why), f64::INFINITY, 0, SolveStart::Cold),
            infeasible_violation: None,
            path: Vec::new(),
            outputs: PlanOutputs::default(),
            horizon: 0.0,
            plan: None,
        };
        let tr = match Transcription::new(ocp) {
            Ok(tr) => tr,
            Err(e) => return fail(format!("transcription: {e}")),
        };
        let xinit = match tr.initial_point(&guess) {
            Ok(x) => x,
            Err(e) => return fail(format!("guess: {e}")),
        };
        let cold = WarmStart { x: xinit, ..Default::default() };
        let (res, start, from) = match self.warm_point(&tr, t, &regions) {
            Some(warm) => {
                let r = nlp.solve(&tr, &warm, &self.kkt_cache);
                // An infeasibility verdict stands unless asked otherwise: a cold re-solve of an
                // infeasible sequence doubles its cost (docs/results/realtime.md).
                if r.status.ok() || (r.status == Status::Infeasible && !self.settings.warm_retry_infeasible) {
                    (r, SolveStart::Warm, warm)
                } else {
                    let mut r2 = nlp.solve(&tr, &cold, &self.kkt_cache);
                    r2.stats.iterations += r.stats.iterations;
                    (r2, SolveStart::WarmThenCold, cold)
                }
            }
            None => (nlp.solve(&tr, &cold, &self.kkt_cache), SolveStart::Cold, cold),
        };
        let plan = tr.plan(&res.x);
        if let Some(dir) = &self.settings.dump_ocp {
            let label = self.formulation.variant_label(&job.variant);
            dump(dir, t, st, &regions, (seq, terminal, &label), &tr.plan(&from.x).xy(), &plan.xy(), &res);
        }
        let outputs = self.formulation.outputs(&plan, self.settings.sample, self.settings.execution);
        Solved {
            record: record(SolveStatus::Solved(res.status), res.objective, res.stats.iterations, start),
            infeasible_violation: (res.status == Status::Infeasible).then_some(res.stats.residuals.feasibility),
            path: plan.xy(),
            outputs,
            horizon: plan.horizon(),
            plan: Some(plan),
        }
    }

    /// The warm start of the OCP `tr` over `regions` at time `t` (with the warm start on and a
    /// previous step's plan to start from): of the previous step's solved plans mapped onto
    /// the sequence, the one of least constraint violation (infinity norm) at its initial point.
    fn warm_point<M: crate::ocp::OcpModel>(
        &self,
        tr: &Transcription<M>,
        t: f64,
        regions: &[&crate::perception::Region],
    ) -> Option<WarmStart> {
        let (t_prev, plans) = &self.warm_plans;
        if !self.settings.warm_start || plans.is_empty() {
            return None;
        }
        let ocp = tr.ocp();
        let x0: Vec<f64> = ocp.initial_state.iter().map(|v| v.unwrap_or(0.0)).collect();
        let min_phase = ocp.phases.iter().map(|p| p.duration.0).fold(0.0, f64::max) + 0.01;
        let (mut lo, mut hi) = (vec![0.0; tr.m()], vec![0.0; tr.m()]);
        tr.con_bounds(&mut lo, &mut hi);
        let mut c = vec![0.0; tr.m()];
        let mut best: Option<(f64, Vec<f64>)> = None;
        for plan in plans {
            let Some(m) = super::warm::map_plan(plan, t - t_prev, &x0, regions, ocp.horizon, min_phase) else {
                continue;
            };
            let Ok(x) = tr.initial_point(&m.guess) else { continue };
            if tr.eval(&x, &mut c).is_err() {
                continue;
            }
            let viol =
                c.iter().zip(lo.iter().zip(&hi)).map(|(v, (l, h))| (l - v).max(v - h).max(0.0)).fold(0.0, f64::max);
            if best.as_ref().is_none_or(|b| viol < b.0) {
                best = Some((viol, x));
            }
        }
        best.map(|(_, x)| WarmStart { x, ..Default::default() })
    }
}

impl<F: Formulation> Nlmpc<F> {
    /// The state `lead` seconds after the measurement `st` at `t`: the formulation's model
    /// (its OCP's dynamics and initial state from the measurement) integrated by RK4 in
    /// 0.01 s steps under the controls of the plan in force (held at zero past its horizon).
    pub fn predict(&self, t: f64, st: &VehicleState, lead: f64) -> VehicleState {
        use crate::ocp::OcpModel;
        use crate::perception::{EdgeKind, Region, P2};
        if lead <= 0.0 {
            return *st;
        }
        // Any region: the dynamics do not depend on the region rows.
        let (x, y) = (st.x, st.y);
        let square = vec![
            P2::new(x - 1e3, y - 1e3),
            P2::new(x + 1e3, y - 1e3),
            P2::new(x + 1e3, y + 1e3),
            P2::new(x - 1e3, y + 1e3),
        ];
        let region = Region::new(0, square, vec![EdgeKind::Obstacle; 4], None);
        let ctx = StepContext { t, state: st, previous: None };
        let (ocp, _) = self.formulation.ocp(&ctx, &[&region], &F::Variant::default());
        let (nx, nu) = (ocp.model.nx(), ocp.model.nu());
        let mut xs: Vec<f64> = ocp.initial_state.iter().map(|v| v.unwrap_or(0.0)).collect();
        let p = &ocp.phases[0].params;
        let control = |s: f64| match &self.in_force {
            Some((t0, plan)) if s - t0 <= plan.horizon() => plan.sample((s - t0).max(0.0)).1,
            _ => vec![0.0; nu],
        };
        let f = |x: &[f64], u: &[f64]| {
            let mut dx = vec![0.0; nx];
            ocp.model.dynamics(x, u, p, &mut dx);
            dx
        };
        let steps = (lead / 0.01).ceil().max(1.0) as usize;
        let h = lead / steps as f64;
        let add = |a: &[f64], b: &[f64], s: f64| a.iter().zip(b).map(|(p, q)| p + s * q).collect::<Vec<_>>();
        for k in 0..steps {
            let s = t + k as f64 * h;
            let (u0, um, u1) = (control(s), control(s + 0.5 * h), control(s + h));
            let k1 = f(&xs, &u0);
            let k2 = f(&add(&xs, &k1, 0.5 * h), &um);
            let k3 = f(&add(&xs, &k2, 0.5 * h), &um);
            let k4 = f(&add(&xs, &k3, h), &u1);
            for i in 0..nx {
                xs[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        if xs.iter().any(|v| !v.is_finite()) {
            return *st;
        }
        self.formulation.vehicle_state(&xs, st).unwrap_or(*st)
    }
}

/// What the OCPs of one step left: their records, and the plans that solved.
#[derive(Default)]
struct StepLog {
    records: Vec<SolveRecord>,
    plans: Vec<Plan>,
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

    /// Perceive the scan at the measured pose, predict the state at the time the plan takes
    /// effect (the fixed latency, or with a measured one the last step's wall time), plan
    /// from there; a step whose charged latency exceeds the execution horizon missed its
    /// deadline: its plan is dropped and the rest of the plan in force is the step's plan.
    fn step_delayed(&mut self, obs: &Observation, latency: Latency) -> DelayedStep {
        let started = Instant::now();
        let te = self.settings.execution;
        let st = &obs.state;
        let perception = self.perceive(obs.scan, Pose::new(st.x, st.y, st.psi));
        let lead = match latency {
            Latency::Fixed(l) => l,
            Latency::Measured => self.last_wall.min(te),
        };
        let predicted = self.predict(obs.t, st, lead);
        let origin = obs.t + lead;
        let kept = (self.previous.clone(), self.in_force.clone());
        let (mut plan, solves) = self.plan(origin, &predicted, &perception);
        let wall = started.elapsed().as_secs_f64();
        self.last_wall = wall;
        let charged = match latency {
            Latency::Fixed(l) => l,
            Latency::Measured => wall,
        };
        let missed = charged > te + 1e-9;
        if missed {
            (self.previous, self.in_force) = kept;
            plan = self.fallback(origin, &predicted, &format!("deadline missed ({charged:.3} s > T_e = {te:.2} s)"));
            self.previous = Some(plan.clone());
        }
        let step = Step { commands: plan.commands(self.settings.sample), next: obs.t + te, plan: Some(plan), solves };
        DelayedStep { step, origin, latency: charged, missed_deadline: missed }
    }

    fn step(&mut self, obs: &Observation) -> Step {
        let st = &obs.state;
        let perception = self.perceive(obs.scan, Pose::new(st.x, st.y, st.psi));
        let (plan, solves) = self.plan(obs.t, st, &perception);
        Step {
            commands: plan.commands(self.settings.sample),
            next: obs.t + self.settings.execution,
            plan: Some(plan),
            solves,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::characterize::Limits;
    use crate::control::VehicleState;
    use crate::mpc::constant_speed;
    use crate::scenario::Scenario;

    /// Without a plan in force the controls are zero: the Ch. 5 model from a straight,
    /// unsteered state runs on at U_0 along its heading, 4 m in 0.2 s at 20 m/s.
    #[test]
    fn the_prediction_over_a_latency_runs_the_model_on_without_a_plan() {
        let sc = Scenario::load("ch5-tc1").unwrap();
        let mpc = constant_speed::Config::for_scenario(&sc, 20.0, 100.0, Limits::hmmwv()).controller(&sc, 100.0);
        let st = VehicleState { x: 1.0, y: 2.0, psi: 0.3, u: 20.0, a_x: 0.5, ..Default::default() };
        let p = mpc.predict(0.0, &st, 0.2);
        assert!((p.x - (1.0 + 4.0 * 0.3f64.cos())).abs() < 1e-9, "{p:?}");
        assert!((p.y - (2.0 + 4.0 * 0.3f64.sin())).abs() < 1e-9, "{p:?}");
        assert_eq!((p.psi, p.v, p.r, p.delta), (0.3, 0.0, 0.0, 0.0));
        // The speed and acceleration the model does not have are the measured ones.
        assert_eq!((p.u, p.a_x), (20.0, 0.5));
        assert_eq!(mpc.predict(0.0, &st, 0.0), st);
    }

    /// The graded ladder keeps 0.9 and 0.8 l_SM first, then the base margins below 0.8 l_SM.
    #[test]
    fn graded_margins_start_near_l_sm() {
        let g = super::graded_margins(3.0, &[2.0, 1.4, 1.2]);
        let want = [2.7, 2.4, 2.0, 1.4, 1.2];
        assert_eq!(g.len(), want.len());
        assert!(g.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12), "{g:?}");
        // A base margin above 0.8 l_SM is dropped: the graded steps cover it.
        let g = super::graded_margins(2.0, &[2.0, 1.4, 1.2]);
        let want = [1.8, 1.6, 1.4, 1.2];
        assert!(g.len() == 4 && g.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12), "{g:?}");
    }

    /// The fall-back brakes where the formulation commands the speed (Ch. 6, at the plant's
    /// full-brake a_x,min(U)), not at constant speed (Ch. 5); the braking plan keeps the rest of
    /// the previous plan's steering and its speed reference falls to 0.
    #[test]
    fn the_fail_safe_brakes_only_where_the_formulation_commands_the_speed() {
        use crate::mpc::formulation::Formulation;
        let sc = Scenario::load("ch6-tc1").unwrap();
        let lim = Limits::hmmwv();
        let cs = constant_speed::Config::for_scenario(&sc, 20.0, 100.0, lim).controller(&sc, 100.0);
        let straight = VehicleState { u: 15.0, ..Default::default() };
        assert_eq!(cs.formulation.failsafe_deceleration(&straight), None);
        let vs = crate::mpc::variable_speed::Config::for_scenario(&sc, 100.0, lim).controller(&sc, 100.0);
        let a = vs.formulation.failsafe_deceleration(&straight).unwrap();
        assert!((a + lim.a_min(15.0)).abs() < 1e-9 && a > 3.0, "{a}");
        // In a turn only as much as keeps the predicted rear loads (6.27) on the floor, and
        // none where they are below it already (the model: about 3.9 kN on the inner rear
        // wheel at 20 m/s and 0.07 rad, 2.6 kN with full braking).
        let mut vs = vs;
        let turn = VehicleState { u: 20.0, r: 20.0 * 0.07 / 3.3, delta: 0.07, ..Default::default() };
        vs.formulation.settings.fz_margin = 2500.0; // floor 3.5 kN
        let bounded = vs.formulation.failsafe_deceleration(&turn).unwrap();
        assert!(bounded > 0.5 && bounded < -lim.a_min(20.0) - 0.5, "{bounded}");
        vs.formulation.settings.fz_margin = 3000.0; // floor 4 kN
        assert_eq!(vs.formulation.failsafe_deceleration(&turn), None);

        let mut plan = super::StepPlan {
            t: 1.0,
            path: vec![(0.0, 0.0)],
            steering: vec![0.02; 10],
            speed: vec![15.0; 10],
            acceleration: Vec::new(),
            rear_loads: Vec::new(),
            handover: Vec::new(),
            horizon: 0.2,
            failsafe: Some("no OCP solved: rest of the previous plan".into()),
        };
        super::brake(&mut plan, 1.0, 4.0, 0.05);
        assert_eq!(plan.steering, vec![0.02; 10]);
        let want: Vec<f64> = (1..=10).map(|k| (1.0 - 0.2 * k as f64).max(0.0)).collect();
        assert_eq!(plan.speed, want);
        // The planned deceleration, fed forward, holds until the reference reaches 0 (k = 5).
        let accel: Vec<f64> = want.iter().map(|&v| if v > 0.0 { -4.0 } else { 0.0 }).collect();
        assert_eq!(plan.acceleration, accel);
        assert_eq!(plan.failsafe.as_deref(), Some("no OCP solved: rest of the previous plan, braking"));
    }

    /// Below U_min the variable-speed fall-back keeps at least 2.0 m of margin (a slow truck
    /// can stop instead); above it, and at constant speed, every rung of the ladder is open.
    #[test]
    fn a_slow_truck_does_not_plan_on_the_thinnest_margins() {
        use crate::mpc::formulation::Formulation;
        let sc = Scenario::load("ch6-tc1").unwrap();
        let lim = Limits::hmmwv();
        let vs = crate::mpc::variable_speed::Config::for_scenario(&sc, 100.0, lim).controller(&sc, 100.0);
        let u_min = vs.formulation.settings.u_min;
        let at = |u: f64| VehicleState { u, ..Default::default() };
        assert_eq!(vs.formulation.least_fallback_margin(&at(0.0)), 2.0);
        assert_eq!(vs.formulation.least_fallback_margin(&at(u_min - 0.1)), 2.0);
        assert_eq!(vs.formulation.least_fallback_margin(&at(u_min)), 0.0);
        let cs = constant_speed::Config::for_scenario(&sc, 20.0, 100.0, lim).controller(&sc, 100.0);
        assert_eq!(cs.formulation.least_fallback_margin(&at(0.0)), 0.0);
        let ladder = &vs.settings.reduced_margins;
        assert!(ladder.iter().any(|&m| m < 2.0) && ladder.contains(&2.0), "{ladder:?}");
    }
}

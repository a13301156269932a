//! The dynamic optimizer of Appendix B.2: the depth-first exhaustive search over the steering
//! sequences. Each of the n_p intervals holds one level of the pool (B.14), reached from the
//! angle at the interval's start by a ramp at gamma_max (B.6); a branch whose predicted
//! front centre leaves the safe region (B.12) or whose predicted tire load drops below the
//! limit is cut there; every complete leaf costs J = s_f + w_cf d (B.8, B.9, B.15), s_f
//! the end point's distance to the target unless the path reaches the target on the way.
//! The subtrees below the first two levels are shared out to the workers.
//!
//! Branch-and-bound (`SearchConfig::prune`): a subtree is skipped, before or while its first
//! interval is simulated, when a lower bound on the J of every leaf below it is above the
//! least J of the complete leaves found so far by any worker. The bound: d (B.15) only grows
//! with the remaining intervals, and the leaf's s_f (B.9) is at least the present point's
//! distance to the target less the distance the front centre can still travel (at most
//! `reach_factor` U_0 per unit time), or the least distance met so far when that is within
//! the target radius already. Ties are never pruned, so the tie rules choose the same leaf.

use super::config::SearchConfig;
use super::predictor::Rollout;
use crate::control::VehicleState;
use crate::sim::plant::PlantState;
use anyhow::{anyhow, Result};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// A branch of the tree: its levels, cost terms and predicted path.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    /// Pool indices of the intervals, first interval first.
    pub levels: Vec<usize>,
    /// J = s_f + w_cf d (B.8).
    pub cost: f64,
    /// Distance of the branch's end point to the target [m] (B.9); the least distance along
    /// the branch if that is within the target radius (a prediction that reaches the target).
    pub s_f: f64,
    /// Steering variation d = sum |delta_i - delta_(i-1)| [deg] (B.15), delta_0 the angle
    /// at the step.
    pub d_deg: f64,
    /// Predicted front-centre points, one per prediction step.
    pub path: Vec<(f64, f64)>,
    /// Steering angle over each prediction step [rad].
    pub steering: Vec<f64>,
}

impl Branch {
    /// The search's order: least cost, then least steering variation, then the lower levels
    /// (so that the result does not depend on the order the workers finish in).
    fn better_than(&self, o: &Branch) -> bool {
        (self.cost, self.d_deg, &self.levels) < (o.cost, o.d_deg, &o.levels)
    }
}

/// What one search found.
#[derive(Clone, Debug, Default)]
pub struct SearchResult {
    /// The least-cost complete leaf, if any survived.
    pub best: Option<Branch>,
    /// The least-cost branch among the deepest that stayed feasible (the fall-back when no
    /// leaf survives); equal to `best` when one did.
    pub deepest: Option<Branch>,
    /// Complete feasible leaves evaluated (all of them without pruning).
    pub leaves: usize,
    /// Intervals simulated, whole or in part (tree nodes, those shared by two workers
    /// counted twice).
    pub nodes: usize,
    /// Intervals cut by a constraint.
    pub dropped: usize,
    /// Subtrees skipped by the bound (before or during their first interval).
    pub pruned: usize,
    /// The longest predicted front-centre step seen, over U_0 dt.
    pub max_step_ratio: f64,
    /// The search was run again without pruning because a predicted step was longer than
    /// the bound assumes.
    pub rerun_unpruned: bool,
    /// The budget ran out before the search ended (`best` is the best leaf found by then).
    pub out_of_time: bool,
}

impl SearchResult {
    fn merge(&mut self, o: SearchResult) {
        self.leaves += o.leaves;
        self.nodes += o.nodes;
        self.dropped += o.dropped;
        self.pruned += o.pruned;
        self.max_step_ratio = self.max_step_ratio.max(o.max_step_ratio);
        self.out_of_time |= o.out_of_time;
        if let Some(b) = o.best {
            self.consider_leaf(b);
        }
        if let Some(b) = o.deepest {
            self.consider_partial(b);
        }
    }

    fn consider_leaf(&mut self, b: Branch) {
        if self.best.as_ref().is_none_or(|x| b.better_than(x)) {
            self.best = Some(b.clone());
        }
        self.consider_partial(b);
    }

    fn consider_partial(&mut self, b: Branch) {
        let replace = match &self.deepest {
            None => true,
            Some(x) => b.levels.len() > x.levels.len() || (b.levels.len() == x.levels.len() && b.better_than(x)),
        };
        if replace {
            self.deepest = Some(b);
        }
    }
}

/// One search problem: the settings, the target and the steering angle at the step.
pub struct Problem<'a> {
    pub cfg: &'a SearchConfig,
    pub pool: Vec<f64>,
    pub target: (f64, f64),
    pub start: VehicleState,
    pub plant: Option<&'a PlantState>,
    /// Pool indices to visit first (the previous step's best leaf), so that a good bound
    /// arrives early; any order gives the same result.
    pub hint: Option<Vec<usize>>,
}

/// Move `from` towards `to` by at most `step`.
fn approach(from: f64, to: f64, step: f64) -> f64 {
    from + (to - from).clamp(-step, step)
}

/// The least J of the complete leaves found so far, shared by the workers: the bits of a
/// non-negative f64 (J >= 0), whose order as integers is the order of the numbers.
struct Incumbent(AtomicU64);

impl Incumbent {
    fn new() -> Self {
        Self(AtomicU64::new(f64::INFINITY.to_bits()))
    }

    fn get(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Relaxed))
    }

    fn offer(&self, cost: f64) {
        if cost >= 0.0 {
            self.0.fetch_min(cost.to_bits(), Ordering::Relaxed);
        }
    }

    /// Is a lower bound `lb` above the incumbent (with a hair for rounding, so that equal
    /// costs are never pruned)?
    fn beats(&self, lb: f64) -> bool {
        let best = self.get();
        best.is_finite() && lb > best + 1e-9 * best.max(1.0)
    }
}

/// How an interval ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum End {
    Done,
    /// A constraint cut it.
    Cut,
    /// The bound showed that no leaf below it can beat the incumbent.
    Pruned,
    /// The search's budget ran out.
    OutOfTime,
}

/// The search's budget: a deadline, and a flag that tells every worker it has passed.
struct Clock {
    deadline: Option<Instant>,
    over: AtomicBool,
}

impl Clock {
    fn new(budget: Option<f64>) -> Self {
        let deadline = budget.and_then(|b| Instant::now().checked_add(std::time::Duration::from_secs_f64(b)));
        Self { deadline, over: AtomicBool::new(false) }
    }

    /// Has the budget run out (by this worker's check or another's)?
    fn over(&self) -> bool {
        if self.over.load(Ordering::Relaxed) {
            return true;
        }
        let over = self.deadline.is_some_and(|d| Instant::now() >= d);
        if over {
            self.over.store(true, Ordering::Relaxed);
        }
        over
    }
}

/// The search state of one worker along its current branch.
struct Walk<'p, 'a, F> {
    p: &'p Problem<'a>,
    safe: &'p F,
    incumbent: &'p Incumbent,
    clock: &'p Clock,
    prune: bool,
    levels: Vec<usize>,
    path: Vec<(f64, f64)>,
    steering: Vec<f64>,
    /// The least distance to the target along `path` up to each point.
    nearest: Vec<f64>,
    /// d (B.15) [rad] after each depth of `levels` (entry 0: none), summed in the order
    /// [`Walk::branch`] sums it.
    d_rad: Vec<f64>,
    /// The first intervals simulated so far, by level.
    first: Vec<First>,
    out: SearchResult,
}

impl<F: Fn(f64, f64) -> bool + Sync> Walk<'_, '_, F> {
    fn dist(&self, (x, y): (f64, f64)) -> f64 {
        let (tx, ty) = self.p.target;
        (tx - x).hypot(ty - y)
    }

    /// The present point: the path's end, or the start.
    fn point(&self) -> (f64, f64) {
        self.path.last().copied().unwrap_or((self.p.start.x, self.p.start.y))
    }

    /// A lower bound on s_f (B.9) of every leaf below the present point, `remaining` [s] of
    /// prediction left: the end point is at most the reach away from here, and a leaf
    /// that meets the target radius costs its least distance, which is at least the least
    /// so far or the least still reachable.
    fn s_f_bound(&self, remaining: f64) -> f64 {
        let cfg = self.p.cfg;
        let reach = cfg.reach_factor * cfg.speed * remaining;
        let ahead = (self.dist(self.point()) - reach).max(0.0);
        match self.nearest.last() {
            Some(&n) if n <= cfg.target_radius => n.min(ahead),
            _ => ahead,
        }
    }

    /// Would every leaf below the present point, with d at least `d_rad` [rad], cost more
    /// than the incumbent?
    fn prunable(&self, d_rad: f64, remaining: f64) -> bool {
        self.prune && self.incumbent.beats(self.s_f_bound(remaining) + self.p.cfg.w_cf * d_rad.to_degrees())
    }

    /// Simulate one interval from the angle `delta` towards pool level `level`, with d
    /// `d_rad` once this level is taken and `after` prediction steps below this interval.
    fn interval(&mut self, r: &mut dyn Rollout, delta: f64, level: f64, d_rad: f64, after: usize) -> Result<End> {
        let cfg = self.p.cfg;
        let step = cfg.gamma_max * cfg.dt;
        let n = cfg.steps_per_interval();
        let mut delta = delta;
        self.out.nodes += 1;
        for k in 0..n {
            if self.clock.over() {
                self.out.out_of_time = true;
                return Ok(End::OutOfTime);
            }
            delta = approach(delta, level, step);
            let q = r.step(delta, cfg.dt)?;
            let (x0, y0) = self.point();
            self.out.max_step_ratio = self.out.max_step_ratio.max((q.x - x0).hypot(q.y - y0) / (cfg.speed * cfg.dt));
            let near = self.dist((q.x, q.y)).min(self.nearest.last().copied().unwrap_or(f64::INFINITY));
            self.path.push((q.x, q.y));
            self.steering.push(delta);
            self.nearest.push(near);
            if !(self.safe)(q.x, q.y) || q.min_load.is_some_and(|l| l < cfg.min_predicted_load) {
                self.out.dropped += 1;
                return Ok(End::Cut);
            }
            if self.prunable(d_rad, (n - 1 - k + after) as f64 * cfg.dt) {
                self.out.pruned += 1;
                return Ok(End::Pruned);
            }
        }
        Ok(End::Done)
    }

    /// The branch as it stands.
    fn branch(&self) -> Branch {
        // s_f (B.9) is the end point's distance to the target, or the least distance along
        // the path when the prediction reaches the target before its end (the run ends there).
        let end = self.dist(self.point());
        let nearest = self.nearest.last().copied().unwrap_or(f64::INFINITY);
        let s_f = if nearest <= self.p.cfg.target_radius { nearest } else { end };
        let d_deg = self.d_rad.last().copied().unwrap_or(0.0).to_degrees();
        Branch {
            levels: self.levels.clone(),
            cost: s_f + self.p.cfg.w_cf * d_deg,
            s_f,
            d_deg,
            path: self.path.clone(),
            steering: self.steering.clone(),
        }
    }

    /// The pool level at `depth` (the angle at the step for none).
    fn level_at(&self, depth: usize) -> f64 {
        depth.checked_sub(1).map(|i| self.p.pool[self.levels[i]]).unwrap_or(self.p.start.delta)
    }

    /// d once level `i` is taken below the present branch [rad]: the same sums as
    /// [`Walk::branch`]'s, in the same order.
    fn d_with(&self, i: usize) -> f64 {
        let depth = self.levels.len();
        self.d_rad[depth] + (self.p.pool[i] - self.level_at(depth)).abs()
    }

    /// Prediction steps below the interval at `depth`.
    fn steps_after(&self, depth: usize) -> usize {
        (self.p.cfg.np - depth - 1) * self.p.cfg.steps_per_interval()
    }

    /// Take level `i` at the present depth, simulated from the present state; false if it
    /// was cut or pruned (the branch is then as before).
    fn take(&mut self, r: &mut dyn Rollout, i: usize) -> Result<bool> {
        let depth = self.levels.len();
        let d = self.d_with(i);
        let mark = self.path.len();
        let delta = self.steering.last().copied().unwrap_or(self.p.start.delta);
        if self.interval(r, delta, self.p.pool[i], d, self.steps_after(depth))? != End::Done {
            self.truncate(mark);
            return Ok(false);
        }
        self.levels.push(i);
        self.d_rad.push(d);
        if self.levels.len() < self.p.cfg.np {
            let b = self.branch();
            self.out.consider_partial(b);
        }
        Ok(true)
    }

    fn truncate(&mut self, mark: usize) {
        self.path.truncate(mark);
        self.steering.truncate(mark);
        self.nearest.truncate(mark);
    }

    /// Undo the last [`Walk::take`].
    fn untake(&mut self, mark: usize) {
        self.levels.pop();
        self.d_rad.pop();
        self.truncate(mark);
    }

    /// The order to visit the levels below the present branch: the hint's level first when
    /// the branch follows the hint, then the least change of level (the least d), then the
    /// lower index.
    fn order(&self) -> Vec<usize> {
        let depth = self.levels.len();
        let hinted =
            self.p.hint.as_ref().filter(|h| h.len() > depth && h[..depth] == self.levels[..]).map(|h| h[depth]);
        let mut v: Vec<usize> = (0..self.p.pool.len()).collect();
        if self.prune {
            let from = self.level_at(depth);
            v.sort_by(|&a, &b| {
                let key = |i: usize| (Some(i) != hinted, (self.p.pool[i] - from).abs());
                let (ka, kb) = (key(a), key(b));
                ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1)).then(a.cmp(&b))
            });
        }
        v
    }

    /// Depth-first below the present branch.
    fn dfs(&mut self, r: &mut dyn Rollout) -> Result<()> {
        let depth = self.levels.len();
        if depth == self.p.cfg.np {
            self.out.leaves += 1;
            let b = self.branch();
            self.incumbent.offer(b.cost);
            self.out.consider_leaf(b);
            return Ok(());
        }
        let remaining = (self.steps_after(depth) + self.p.cfg.steps_per_interval()) as f64 * self.p.cfg.dt;
        let mark = self.path.len();
        // The state here is saved before the first child is simulated and restored before
        // each later one.
        let (mut saved, mut dirty) = (false, false);
        for i in self.order() {
            if self.out.out_of_time {
                break;
            }
            if self.prunable(self.d_with(i), remaining) {
                self.out.pruned += 1;
                continue;
            }
            if !saved {
                r.save(depth)?;
                saved = true;
            }
            if dirty {
                r.restore(depth)?;
            }
            dirty = true;
            if self.take(r, i)? {
                self.dfs(r)?;
                self.untake(mark);
            }
        }
        Ok(())
    }

    /// A subtree below the prefix of pool indices `prefix`, from the step's state.
    fn task(&mut self, r: &mut dyn Rollout, prefix: &[usize]) -> Result<()> {
        self.levels.clear();
        self.path.clear();
        self.steering.clear();
        self.nearest.clear();
        self.d_rad.clear();
        self.d_rad.push(0.0);
        // The whole subtree may be out of reach of the incumbent already.
        let total = self.p.cfg.np * self.p.cfg.steps_per_interval();
        let mut d = 0.0;
        let mut prev = self.p.start.delta;
        for &i in prefix {
            d += (self.p.pool[i] - prev).abs();
            prev = self.p.pool[i];
        }
        if self.prunable(d, total as f64 * self.p.cfg.dt) {
            self.out.pruned += 1;
            return Ok(());
        }
        let Some((&a, rest)) = prefix.split_first() else {
            r.begin(&self.p.start, self.p.plant)?;
            return self.dfs(r);
        };
        // The first interval is simulated once per worker and kept (its predictor state in
        // slot n_p + a); a cut or pruned one stays so, as the incumbent only falls.
        let slot = self.p.cfg.np + a;
        match &self.first[a] {
            First::Dead => return Ok(()),
            First::Ready { path, steering, nearest, d_rad } => {
                r.restore(slot)?;
                self.path.clone_from(path);
                self.steering.clone_from(steering);
                self.nearest.clone_from(nearest);
                self.levels.push(a);
                self.d_rad.push(*d_rad);
            }
            First::Unknown => {
                r.begin(&self.p.start, self.p.plant)?;
                if !self.take(r, a)? {
                    self.first[a] = First::Dead;
                    return Ok(());
                }
                r.save(slot)?;
                self.first[a] = First::Ready {
                    path: self.path.clone(),
                    steering: self.steering.clone(),
                    nearest: self.nearest.clone(),
                    d_rad: self.d_rad[1],
                };
            }
        }
        for &i in rest {
            if !self.take(r, i)? {
                return Ok(());
            }
        }
        self.dfs(r)
    }
}

/// A worker's first interval of one level, kept across its tasks.
#[derive(Clone, Debug)]
enum First {
    Unknown,
    /// Cut or pruned.
    Dead,
    /// Simulated: its path, steering, least distances and d [rad].
    Ready {
        path: Vec<(f64, f64)>,
        steering: Vec<f64>,
        nearest: Vec<f64>,
        d_rad: f64,
    },
}

/// Search the tree of `p` with the `workers` (one thread each) and the safe-region test
/// `safe(x, y)`. With pruning on, a search that predicts a step longer than the bound
/// assumes (`SearchConfig::reach_factor`) is run again without pruning.
pub fn search<F>(p: &Problem, workers: &mut [Box<dyn Rollout>], safe: &F) -> Result<SearchResult>
where
    F: Fn(f64, f64) -> bool + Sync,
{
    let clock = Clock::new(p.cfg.budget);
    let r = search_with(p, workers, safe, p.cfg.prune, &clock)?;
    if !p.cfg.prune || r.max_step_ratio <= p.cfg.reach_factor {
        return Ok(r);
    }
    if r.out_of_time {
        log::warn!(
            "a predicted step of {:.4} U_0 dt is longer than the bound's {} U_0 dt, and the budget is spent: the pruned search's leaf is used",
            r.max_step_ratio,
            p.cfg.reach_factor
        );
        return Ok(r);
    }
    log::warn!(
        "a predicted step of {:.4} U_0 dt is longer than the bound's {} U_0 dt: the search is run again without pruning",
        r.max_step_ratio,
        p.cfg.reach_factor
    );
    let mut full = search_with(p, workers, safe, false, &clock)?;
    full.rerun_unpruned = true;
    // A re-run the budget stopped keeps the pruned search's leaves too (feasible either way).
    if full.out_of_time {
        if let Some(b) = r.best {
            full.consider_leaf(b);
        }
        if let Some(b) = r.deepest {
            full.consider_partial(b);
        }
    }
    Ok(full)
}

fn search_with<F>(
    p: &Problem,
    workers: &mut [Box<dyn Rollout>],
    safe: &F,
    prune: bool,
    clock: &Clock,
) -> Result<SearchResult>
where
    F: Fn(f64, f64) -> bool + Sync,
{
    if workers.is_empty() {
        return Err(anyhow!("the search has no predictor"));
    }
    let ns = p.pool.len();
    // Prefixes of the first two levels (one when n_p = 1, none for a single worker).
    let depth = if workers.len() == 1 { 0 } else { p.cfg.np.min(2) };
    let mut tasks: Vec<Vec<usize>> = match depth {
        0 => vec![Vec::new()],
        1 => (0..ns).map(|i| vec![i]).collect(),
        _ => (0..ns * ns).map(|k| vec![k / ns, k % ns]).collect(),
    };
    if prune {
        // The hint's prefix first, then by the prefix's d (the leaves most likely cheap).
        let d = |t: &[usize]| {
            let mut prev = p.start.delta;
            t.iter().fold(0.0, |acc, &i| {
                let s = acc + (p.pool[i] - prev).abs();
                prev = p.pool[i];
                s
            })
        };
        let hinted = |t: &[usize]| p.hint.as_ref().is_some_and(|h| h.len() >= t.len() && h[..t.len()] == *t);
        tasks.sort_by(|a, b| hinted(b).cmp(&hinted(a)).then(d(a).total_cmp(&d(b))).then(a.cmp(b)));
    }
    let incumbent = Incumbent::new();
    let next = AtomicUsize::new(0);
    let total = Mutex::new(SearchResult::default());
    let first_error = Mutex::new(None);
    std::thread::scope(|s| {
        for w in workers.iter_mut() {
            let (tasks, next, total, first_error, incumbent) = (&tasks, &next, &total, &first_error, &incumbent);
            s.spawn(move || {
                let mut walk = Walk {
                    p,
                    safe,
                    incumbent,
                    clock,
                    prune,
                    levels: Vec::new(),
                    path: Vec::new(),
                    steering: Vec::new(),
                    nearest: Vec::new(),
                    d_rad: Vec::new(),
                    first: vec![First::Unknown; ns],
                    out: Default::default(),
                };
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= tasks.len() || walk.out.out_of_time {
                        break;
                    }
                    if let Err(e) = walk.task(w.as_mut(), &tasks[k]) {
                        first_error.lock().expect("no panic holds the lock").get_or_insert(e);
                        next.store(tasks.len(), Ordering::Relaxed);
                        break;
                    }
                }
                total.lock().expect("no panic holds the lock").merge(walk.out);
            });
        }
    });
    if let Some(e) = first_error.into_inner().expect("no panic holds the lock") {
        return Err(e);
    }
    Ok(total.into_inner().expect("no panic holds the lock"))
}

#[cfg(test)]
mod tests {
    use super::super::predictor::Predicted;
    use super::*;

    /// A toy model worked out by hand: 10 m/s ahead (+y) and 10 delta m/s sideways (+x).
    #[derive(Default)]
    struct Toy {
        p: (f64, f64),
        slots: Vec<(f64, f64)>,
    }

    impl Rollout for Toy {
        fn begin(&mut self, s: &VehicleState, _: Option<&PlantState>) -> Result<()> {
            self.p = (s.x, s.y);
            Ok(())
        }
        fn save(&mut self, slot: usize) -> Result<()> {
            self.slots.resize(self.slots.len().max(slot + 1), (0.0, 0.0));
            self.slots[slot] = self.p;
            Ok(())
        }
        fn restore(&mut self, slot: usize) -> Result<()> {
            self.p = self.slots[slot];
            Ok(())
        }
        fn step(&mut self, delta: f64, dt: f64) -> Result<Predicted> {
            self.p = (self.p.0 + 10.0 * delta * dt, self.p.1 + 10.0 * dt);
            Ok(Predicted { x: self.p.0, y: self.p.1, min_load: None })
        }
    }

    fn config() -> SearchConfig {
        SearchConfig {
            speed: 10.0,
            np: 2,
            ns: 3,
            tp: 2.0,
            te: 0.5,
            dt: 0.01,
            // Instant level changes, so each interval moves 5 m sideways per level.
            gamma_max: 1000.0,
            // One level change (0.5 rad = 28.65 deg) costs 0.573 m.
            w_cf: 0.02,
            delta_max: 0.5,
            safety_margin: 0.0,
            min_predicted_load: 0.0,
            range_slack: 0.0,
            target_radius: 1.0,
            threads: 1,
            budget: None,
            prune: true,
            // The toy moves at 10 sqrt(1 + delta^2) m/s, at most 11.18 m/s in this pool.
            reach_factor: 1.12,
        }
    }

    fn toys(n: usize) -> Vec<Box<dyn Rollout>> {
        (0..n).map(|_| Box::new(Toy::default()) as Box<dyn Rollout>).collect()
    }

    /// The tests' problem: target (2, 20), from rest at the origin, with `hint`.
    fn problem(cfg: &SearchConfig, hint: Option<Vec<usize>>) -> Problem<'_> {
        Problem { cfg, pool: cfg.pool(), target: (2.0, 20.0), start: VehicleState::default(), plant: None, hint }
    }

    /// Pool {-0.5, 0, 0.5} rad, two 1 s intervals: the end points are x = 5 (l1 + l2) m at
    /// y = 20 m for levels l in {-1, 0, 1}. Target (2, 20); a block at x in [-0.5, 3],
    /// y in [12, 16] cuts (0, 0), (0, 1) and (1, -1) in their second interval. Of the six
    /// leaves left, J = s_f + 0.573 d: (1, 0) 3 + 2(0.573) = 4.146, (-1, 1) 2 + 3(0.573) =
    /// 3.719, (0, -1) 7.573, (-1, 0) 8.146, (1, 1) 8.573, (-1, -1) 12.573. The optimum is
    /// (-1, 1): left first, then right around the block, not the greedy right turn.
    #[test]
    fn the_search_finds_the_hand_worked_optimum_around_one_block() {
        let safe = |x: f64, y: f64| !((-0.5..=3.0).contains(&x) && (12.0..=16.0).contains(&y));
        let unit = 0.5f64.to_degrees() * 0.02;
        let mut full: Option<Branch> = None;
        for prune in [false, true] {
            let cfg = SearchConfig { prune, ..config() };
            let problem = problem(&cfg, None);
            assert_eq!(problem.pool, vec![-0.5, 0.0, 0.5]);
            for n in [1, 2, 3] {
                let r = search(&problem, &mut toys(n), &safe).unwrap();
                let best = r.best.expect("a leaf survives");
                assert_eq!(best.levels, vec![0, 2], "{n} workers, pruning {prune}");
                assert!((best.s_f - 2.0).abs() < 1e-9 && (best.d_deg - 1.5f64.to_degrees()).abs() < 1e-9);
                assert!((best.cost - (2.0 + 3.0 * unit)).abs() < 1e-9, "{}", best.cost);
                let &(x, y) = best.path.last().unwrap();
                assert!((x - 0.0).abs() < 1e-9 && (y - 20.0).abs() < 1e-9, "({x}, {y})");
                assert_eq!(best.steering.len(), 200);
                assert_eq!(r.deepest.as_ref().map(|b| b.levels.clone()), Some(vec![0, 2]));
                assert!(r.max_step_ratio > 1.11 && r.max_step_ratio <= 1.12 && !r.rerun_unpruned);
                if prune {
                    // The same leaf to the bit as the full search, from fewer leaves.
                    assert_eq!(Some(&best), full.as_ref(), "{n} workers");
                    assert!(r.leaves < 6 && r.pruned > 0, "{n} workers: {} leaves, {} pruned", r.leaves, r.pruned);
                } else {
                    assert_eq!((r.leaves, r.pruned), (6, 0), "{n} workers");
                    full = Some(best);
                }
            }
        }
    }

    /// Visiting the optimum first (the hint) or last changes the work, not the leaf; and a
    /// bound whose speed assumption the predictions break (here 1.0 U_0 against the toy's
    /// 1.118 U_0) is not trusted: the search runs again in full.
    #[test]
    fn the_pruned_search_ignores_the_visiting_order_and_reruns_when_its_assumption_fails() {
        let safe = |x: f64, y: f64| !((-0.5..=3.0).contains(&x) && (12.0..=16.0).contains(&y));
        let cfg = config();
        let run = |cfg: &SearchConfig, hint: Option<Vec<usize>>| {
            let problem = problem(cfg, hint);
            search(&problem, &mut toys(1), &safe).unwrap()
        };
        let plain = run(&cfg, None);
        let hinted = run(&cfg, Some(vec![0, 2]));
        let misled = run(&cfg, Some(vec![2, 2]));
        assert_eq!(hinted.best, plain.best);
        assert_eq!(misled.best, plain.best);
        assert!(hinted.leaves <= plain.leaves, "{} against {}", hinted.leaves, plain.leaves);
        let tight = run(&SearchConfig { reach_factor: 1.0, ..cfg.clone() }, None);
        assert!(tight.rerun_unpruned && tight.leaves == 6 && tight.pruned == 0);
        assert_eq!(tight.best, plain.best);
        assert!(SearchConfig { reach_factor: 0.9, ..cfg }.validate().is_err());
    }

    /// A wall across the whole second interval: no leaf survives, and the fall-back is the
    /// least-cost one-interval branch (straight on: (0) ends nearest the target).
    #[test]
    fn with_no_surviving_leaf_the_deepest_branch_is_the_fallback() {
        let cfg = config();
        let problem = problem(&cfg, None);
        let safe = |_x: f64, y: f64| y < 15.0;
        let mut workers: Vec<Box<dyn Rollout>> = vec![Box::new(Toy::default()), Box::new(Toy::default())];
        let r = search(&problem, &mut workers, &safe).unwrap();
        assert!(r.best.is_none() && r.leaves == 0);
        // After one interval the end points are x = -5, 0, 5 at y = 10: s_f = 12.2, 10.2 and
        // 10.4 m plus 0.573 m for a level change; (0) costs 10.198.
        assert_eq!(r.deepest.unwrap().levels, vec![1]);
    }

    /// The toy, 1 ms of wall time per prediction step.
    struct SlowToy(Toy);

    impl Rollout for SlowToy {
        fn begin(&mut self, s: &VehicleState, p: Option<&PlantState>) -> Result<()> {
            self.0.begin(s, p)
        }
        fn save(&mut self, slot: usize) -> Result<()> {
            self.0.save(slot)
        }
        fn restore(&mut self, slot: usize) -> Result<()> {
            self.0.restore(slot)
        }
        fn step(&mut self, delta: f64, dt: f64) -> Result<Predicted> {
            std::thread::sleep(std::time::Duration::from_millis(1));
            self.0.step(delta, dt)
        }
    }

    /// A budget stops the search where it is and keeps the best leaf found by then. The full
    /// search in index order with one worker completes leaf (0, 0) after 200 steps (at least
    /// 0.2 s), (0, 1) after 300 and reaches the optimum (0, 2) after 400 (at least 0.4 s): a
    /// 0.39 s budget ends after one or two leaves (the second the better), whatever the
    /// machine's load up to 1.9 ms a step. A budget too short for any step finds nothing, and
    /// a generous one changes nothing.
    #[test]
    fn a_search_over_its_budget_keeps_the_best_leaf_found_so_far() {
        let safe = |x: f64, y: f64| !((-0.5..=3.0).contains(&x) && (12.0..=16.0).contains(&y));
        let run = |budget: Option<f64>, slow: bool| {
            let cfg = SearchConfig { prune: false, budget, ..config() };
            let problem = problem(&cfg, None);
            let mut w: Vec<Box<dyn Rollout>> =
                vec![if slow { Box::new(SlowToy(Toy::default())) } else { Box::new(Toy::default()) }];
            search(&problem, &mut w, &safe).unwrap()
        };
        let cut = run(Some(0.39), true);
        assert!(cut.out_of_time);
        let found = cut.best.expect("a leaf in time").levels;
        match cut.leaves {
            1 => assert_eq!(found, vec![0, 0]),
            2 => assert_eq!(found, vec![0, 1]),
            n => panic!("{n} leaves in 0.39 s"),
        }
        let none = run(Some(1e-9), true);
        assert!(none.out_of_time && none.best.is_none() && none.leaves == 0);
        let exact = run(None, false);
        let generous = run(Some(100.0), false);
        assert!(!exact.out_of_time && !generous.out_of_time);
        assert_eq!(generous.best, exact.best);
        assert_eq!(exact.best.unwrap().levels, vec![0, 2]);
        assert!(SearchConfig { budget: Some(0.0), ..config() }.validate().is_err());
        assert!(SearchConfig { budget: Some(f64::NAN), ..config() }.validate().is_err());
    }
}

//! The dynamic optimizer of Appendix B.2: the depth-first exhaustive search over the steering
//! sequences. Each of the n_p intervals holds one level of the pool (B.14), reached from the
//! angle at the interval's start by a ramp at gamma_max (B.6); a branch whose predicted
//! front centre leaves the safe region (B.12) or whose predicted tire load drops below the
//! limit is cut there; every complete leaf costs J = s_f + w_cf d (B.8, B.9, B.15), s_f
//! the end point's distance to the target unless the path reaches the target on the way.
//! The subtrees below the first two levels are shared out to the workers.

use super::config::SearchConfig;
use super::predictor::Rollout;
use crate::control::VehicleState;
use crate::sim::plant::PlantState;
use anyhow::{anyhow, Result};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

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
    /// Complete feasible leaves.
    pub leaves: usize,
    /// Intervals simulated (tree nodes, those shared by two workers counted twice).
    pub nodes: usize,
    /// Intervals cut by a constraint.
    pub dropped: usize,
}

impl SearchResult {
    fn merge(&mut self, o: SearchResult) {
        self.leaves += o.leaves;
        self.nodes += o.nodes;
        self.dropped += o.dropped;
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
}

/// Move `from` towards `to` by at most `step`.
fn approach(from: f64, to: f64, step: f64) -> f64 {
    from + (to - from).clamp(-step, step)
}

/// The search state of one worker along its current branch.
struct Walk<'p, 'a, F> {
    p: &'p Problem<'a>,
    safe: &'p F,
    levels: Vec<usize>,
    path: Vec<(f64, f64)>,
    steering: Vec<f64>,
    out: SearchResult,
}

impl<F: Fn(f64, f64) -> bool + Sync> Walk<'_, '_, F> {
    /// Simulate one interval from the angle `delta` towards pool level `level`; false if a
    /// constraint cut it.
    fn interval(&mut self, r: &mut dyn Rollout, delta: f64, level: f64) -> Result<bool> {
        let cfg = self.p.cfg;
        let step = cfg.gamma_max * cfg.dt;
        let mut delta = delta;
        self.out.nodes += 1;
        for _ in 0..cfg.steps_per_interval() {
            delta = approach(delta, level, step);
            let q = r.step(delta, cfg.dt)?;
            self.path.push((q.x, q.y));
            self.steering.push(delta);
            if !(self.safe)(q.x, q.y) || q.min_load.is_some_and(|l| l < cfg.min_predicted_load) {
                self.out.dropped += 1;
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The branch as it stands.
    fn branch(&self) -> Branch {
        // s_f (B.9) is the end point's distance to the target, or the least distance along
        // the path when the prediction reaches the target before its end (the run ends there).
        let (tx, ty) = self.p.target;
        let dist = |&(x, y): &(f64, f64)| (tx - x).hypot(ty - y);
        let end = self.path.last().map(dist).unwrap_or_else(|| dist(&(self.p.start.x, self.p.start.y)));
        let nearest = self.path.iter().map(dist).fold(f64::INFINITY, f64::min);
        let s_f = if nearest <= self.p.cfg.target_radius { nearest } else { end };
        let mut prev = self.p.start.delta;
        let mut d = 0.0;
        for &i in &self.levels {
            d += (self.p.pool[i] - prev).abs();
            prev = self.p.pool[i];
        }
        let d_deg = d.to_degrees();
        Branch {
            levels: self.levels.clone(),
            cost: s_f + self.p.cfg.w_cf * d_deg,
            s_f,
            d_deg,
            path: self.path.clone(),
            steering: self.steering.clone(),
        }
    }

    /// Depth-first below the present branch, at `depth`.
    fn dfs(&mut self, r: &mut dyn Rollout, depth: usize) -> Result<()> {
        if depth == self.p.cfg.np {
            self.out.leaves += 1;
            let b = self.branch();
            self.out.consider_leaf(b);
            return Ok(());
        }
        r.save(depth)?;
        let delta = self.steering.last().copied().unwrap_or(self.p.start.delta);
        let mark = self.path.len();
        for (i, &level) in self.p.pool.iter().enumerate() {
            if i > 0 {
                r.restore(depth)?;
            }
            let ok = self.interval(r, delta, level)?;
            self.levels.push(i);
            if ok {
                if depth + 1 < self.p.cfg.np {
                    let b = self.branch();
                    self.out.consider_partial(b);
                }
                self.dfs(r, depth + 1)?;
            }
            self.levels.pop();
            self.path.truncate(mark);
            self.steering.truncate(mark);
        }
        Ok(())
    }

    /// A subtree below the prefix of pool indices `prefix`, from the step's state.
    fn task(&mut self, r: &mut dyn Rollout, prefix: &[usize]) -> Result<()> {
        r.begin(&self.p.start, self.p.plant)?;
        self.levels.clear();
        self.path.clear();
        self.steering.clear();
        for &i in prefix {
            let delta = self.steering.last().copied().unwrap_or(self.p.start.delta);
            if !self.interval(r, delta, self.p.pool[i])? {
                return Ok(());
            }
            self.levels.push(i);
            if self.levels.len() < self.p.cfg.np {
                let b = self.branch();
                self.out.consider_partial(b);
            }
        }
        self.dfs(r, prefix.len())
    }
}

/// Search the tree of `p` with the `workers` (one thread each) and the safe-region test
/// `safe(x, y)`.
pub fn search<F>(p: &Problem, workers: &mut [Box<dyn Rollout>], safe: &F) -> Result<SearchResult>
where
    F: Fn(f64, f64) -> bool + Sync,
{
    if workers.is_empty() {
        return Err(anyhow!("the search has no predictor"));
    }
    let ns = p.pool.len();
    // Prefixes of the first two levels (one when n_p = 1, none for a single worker).
    let depth = if workers.len() == 1 { 0 } else { p.cfg.np.min(2) };
    let tasks: Vec<Vec<usize>> = match depth {
        0 => vec![Vec::new()],
        1 => (0..ns).map(|i| vec![i]).collect(),
        _ => (0..ns * ns).map(|k| vec![k / ns, k % ns]).collect(),
    };
    let next = AtomicUsize::new(0);
    let total = Mutex::new(SearchResult::default());
    let first_error = Mutex::new(None);
    std::thread::scope(|s| {
        for w in workers.iter_mut() {
            let (tasks, next, total, first_error) = (&tasks, &next, &total, &first_error);
            s.spawn(move || {
                let mut walk = Walk {
                    p,
                    safe,
                    levels: Vec::new(),
                    path: Vec::new(),
                    steering: Vec::new(),
                    out: Default::default(),
                };
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= tasks.len() {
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
        }
    }

    /// Pool {-0.5, 0, 0.5} rad, two 1 s intervals: the end points are x = 5 (l1 + l2) m at
    /// y = 20 m for levels l in {-1, 0, 1}. Target (2, 20); a block at x in [-0.5, 3],
    /// y in [12, 16] cuts (0, 0), (0, 1) and (1, -1) in their second interval. Of the six
    /// leaves left, J = s_f + 0.573 d: (1, 0) 3 + 2(0.573) = 4.146, (-1, 1) 2 + 3(0.573) =
    /// 3.719, (0, -1) 7.573, (-1, 0) 8.146, (1, 1) 8.573, (-1, -1) 12.573. The optimum is
    /// (-1, 1): left first, then right around the block, not the greedy right turn.
    #[test]
    fn the_search_finds_the_hand_worked_optimum_around_one_block() {
        let cfg = config();
        let problem =
            Problem { cfg: &cfg, pool: cfg.pool(), target: (2.0, 20.0), start: VehicleState::default(), plant: None };
        assert_eq!(problem.pool, vec![-0.5, 0.0, 0.5]);
        let safe = |x: f64, y: f64| !((-0.5..=3.0).contains(&x) && (12.0..=16.0).contains(&y));
        for n in [1, 2, 3] {
            let mut workers: Vec<Box<dyn Rollout>> =
                (0..n).map(|_| Box::new(Toy::default()) as Box<dyn Rollout>).collect();
            let r = search(&problem, &mut workers, &safe).unwrap();
            let best = r.best.expect("a leaf survives");
            assert_eq!(best.levels, vec![0, 2], "{n} workers");
            assert_eq!(r.leaves, 6, "{n} workers");
            let unit = 0.5f64.to_degrees() * 0.02;
            assert!((best.s_f - 2.0).abs() < 1e-9 && (best.d_deg - 1.5f64.to_degrees()).abs() < 1e-9);
            assert!((best.cost - (2.0 + 3.0 * unit)).abs() < 1e-9, "{}", best.cost);
            let &(x, y) = best.path.last().unwrap();
            assert!((x - 0.0).abs() < 1e-9 && (y - 20.0).abs() < 1e-9, "({x}, {y})");
            assert_eq!(best.steering.len(), 200);
            assert_eq!(r.deepest.as_ref().map(|b| b.levels.clone()), Some(vec![0, 2]));
        }
    }

    /// A wall across the whole second interval: no leaf survives, and the fall-back is the
    /// least-cost one-interval branch (straight on: (0) ends nearest the target).
    #[test]
    fn with_no_surviving_leaf_the_deepest_branch_is_the_fallback() {
        let cfg = config();
        let problem =
            Problem { cfg: &cfg, pool: cfg.pool(), target: (2.0, 20.0), start: VehicleState::default(), plant: None };
        let safe = |_x: f64, y: f64| y < 15.0;
        let mut workers: Vec<Box<dyn Rollout>> = vec![Box::new(Toy::default()), Box::new(Toy::default())];
        let r = search(&problem, &mut workers, &safe).unwrap();
        assert!(r.best.is_none() && r.leaves == 0);
        // After one interval the end points are x = -5, 0, 5 at y = 10: s_f = 12.2, 10.2 and
        // 10.4 m plus 0.573 m for a level change; (0) costs 10.198.
        assert_eq!(r.deepest.unwrap().levels, vec![1]);
    }
}

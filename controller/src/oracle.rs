//! The full-knowledge oracle: can a field be driven at all at constant speed U, knowing the
//! whole map? A hybrid-A* search over the vehicle's feasible motions: the 2-DoF bicycle at
//! U (eq. 5.9 with (2.29)-(2.33), the constant-speed MPC's own prediction model), steered by
//! the steering rate gamma in {-gamma_max, 0, +gamma_max} held for one primitive, with
//! |delta| <= delta_max(U) (5.11) from the characterised limits; the body footprint
//! (`sim::geometry`, the closed loop's verdict geometry) kept clear of every obstacle
//! polygon; goal: the front centre inside the target's acceptance box (5.21).
//!
//! The search is resolution-complete, not complete: states are merged per cell of
//! (x, y, psi, delta) ([`OracleSettings`]), so "no path" means no path made of these
//! primitives was found at this resolution inside the search area (the bounding box of the
//! start, the target and the obstacles, widened by `margin`). `docs/random-fields.md` has the
//! resolution and the limits.

use crate::characterize::Limits;
use crate::models::ConstantSpeed2Dof;
use crate::scenario::Scenario;
use crate::sim::geometry;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashSet};

/// The oracle's resolution and limits (defaults in [`OracleSettings::new`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OracleSettings {
    /// Constant speed U [m/s].
    pub speed: f64,
    /// Steering limit delta_max(U) [rad] (5.11).
    pub delta_max: f64,
    /// Steering-rate limit gamma_max [rad/s] (Table 5.2: 10 deg/s).
    pub rate_max: f64,
    /// Least body clearance to every obstacle [m] (0: contact is a collision, as in the
    /// closed loop's verdict; the soft distance for soft collisions).
    pub clearance: f64,
    /// Duration of one motion primitive [s].
    pub primitive: f64,
    /// Integration step (RK4) and collision-check spacing inside a primitive [s].
    pub substep: f64,
    /// Cell size of the merged states in x and y [m].
    pub cell: f64,
    /// Heading bin [rad].
    pub heading_bin: f64,
    /// Half-width of the target's acceptance box sigma [m] (Table 5.2: 5 m).
    pub sigma: f64,
    /// Heading tolerance at a target with a heading [rad] (the closed loop's 10 deg).
    pub heading_tolerance: f64,
    /// The search area: the bounding box of start, target and obstacles widened by this [m].
    pub margin: f64,
    /// Expansions before the search gives up (the verdict is then `undecided`).
    pub max_expansions: usize,
    /// Weight of the heuristic (1: A*, the shortest path; above 1: a path found sooner). The
    /// question is whether a path exists, so any weight keeps the verdict: with no path every
    /// reachable cell is expanded whatever the order.
    pub heuristic_weight: f64,
}

impl OracleSettings {
    /// Defaults at speed `u`: delta_max(u) from `limits`, gamma_max 10 deg/s, 0.2 s
    /// primitives checked every 0.05 s, 1 m x 1 m x 5 deg cells (delta merged per
    /// gamma_max x primitive = 2 deg), sigma 5 m, a 20 m margin, 400 000 expansions, the
    /// heuristic weighted 3.
    pub fn new(u: f64, limits: &Limits) -> Self {
        Self {
            speed: u,
            delta_max: limits.delta_max(u),
            rate_max: 10f64.to_radians(),
            clearance: 0.0,
            primitive: 0.2,
            substep: 0.05,
            cell: 1.0,
            heading_bin: 5f64.to_radians(),
            sigma: 5.0,
            heading_tolerance: 10f64.to_radians(),
            margin: 20.0,
            max_expansions: 400_000,
            heuristic_weight: 3.0,
        }
    }
}

/// The oracle's answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// A collision-free path to the target box exists (one is returned).
    Path,
    /// Every reachable state was expanded without reaching the target.
    NoPath,
    /// The expansion limit was hit first.
    Undecided,
}

/// The answer with its evidence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OracleResult {
    pub verdict: Verdict,
    pub settings: OracleSettings,
    pub expansions: usize,
    /// Duration of the path found [s].
    pub path_time: Option<f64>,
    /// Least body clearance along the path found [m].
    pub path_clearance: Option<f64>,
    /// Front-centre poses (x, y, psi) of the path found, one per primitive.
    pub path: Vec<[f64; 3]>,
}

/// The obstacles with a bounding circle each, for a cheap first test.
struct World {
    obstacles: Vec<Vec<(f64, f64)>>,
    circles: Vec<(f64, f64, f64)>,
    bounds: [f64; 4],
}

/// Half the body's diagonal: every footprint point is within it of the body's centre.
fn body_radius() -> f64 {
    0.5 * geometry::LENGTH.hypot(geometry::WIDTH)
}

impl World {
    fn new(sc: &Scenario, margin: f64) -> Self {
        let obstacles: Vec<Vec<(f64, f64)>> =
            sc.obstacle_polygons().iter().map(|p| p.iter().map(|q| (q.x, q.y)).collect()).collect();
        let circles = obstacles
            .iter()
            .map(|o| {
                let n = o.len() as f64;
                let (cx, cy) = (o.iter().map(|p| p.0).sum::<f64>() / n, o.iter().map(|p| p.1).sum::<f64>() / n);
                let r = o.iter().map(|p| (p.0 - cx).hypot(p.1 - cy)).fold(0.0, f64::max);
                (cx, cy, r)
            })
            .collect();
        let mut b = [
            sc.start.x.min(sc.target.x),
            sc.start.y.min(sc.target.y),
            sc.start.x.max(sc.target.x),
            sc.start.y.max(sc.target.y),
        ];
        for p in obstacles.iter().flatten() {
            b = [b[0].min(p.0), b[1].min(p.1), b[2].max(p.0), b[3].max(p.1)];
        }
        Self { obstacles, circles, bounds: [b[0] - margin, b[1] - margin, b[2] + margin, b[3] + margin] }
    }

    /// Whether the body at front-centre pose (x, y, psi) keeps `clearance` from every
    /// obstacle (and more than 0) and stays inside the search area.
    fn free(&self, x: f64, y: f64, psi: f64, clearance: f64) -> bool {
        let b = &self.bounds;
        if x < b[0] || x > b[2] || y < b[1] || y > b[3] {
            return false;
        }
        // The body's centre: half the length behind the front overhang's end.
        let back = 0.5 * geometry::LENGTH - geometry::FRONT_OVERHANG;
        let (cx, cy) = (x - back * psi.cos(), y - back * psi.sin());
        let reach = body_radius() + clearance;
        self.obstacles.iter().zip(&self.circles).all(|(o, &(ox, oy, r))| {
            (ox - cx).hypot(oy - cy) > r + reach || {
                let d = geometry::clearance(std::slice::from_ref(o), x, y, psi);
                d > 0.0 && d >= clearance
            }
        })
    }

    fn clearance(&self, x: f64, y: f64, psi: f64) -> f64 {
        geometry::clearance(&self.obstacles, x, y, psi)
    }
}

/// One search node: the continuous state [x, y, psi, V, omega_z, delta] of the 2-DoF model.
struct Node {
    state: [f64; 6],
    steps: usize,
    parent: usize,
}

#[derive(PartialEq)]
struct Open(f64, usize);
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Open {
    // A min-heap on the estimated total time, ties to the newer node.
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(self.1.cmp(&o.1))
    }
}

/// Search `sc` from its start pose (straight running, delta = 0) to its target box.
pub fn search(sc: &Scenario, s: &OracleSettings) -> OracleResult {
    let start = sc.start_pose();
    search_from(sc, s, [start.x, start.y, start.psi, 0.0, 0.0, 0.0])
}

/// [`search`] from the 2-DoF state `x0` = [x, y, psi, V, omega_z, delta] (front centre,
/// heading, lateral speed, yaw rate, steering angle) instead of the scenario's start: may a
/// truck in that state still reach the target? The search area is the scenario's.
pub fn search_from(sc: &Scenario, s: &OracleSettings, x0: [f64; 6]) -> OracleResult {
    let world = World::new(sc, s.margin);
    let model = ConstantSpeed2Dof::new(s.speed);
    let target = sc.target_point();
    let delta_bin = (s.rate_max * s.primitive).max(1e-6);
    let key = |x: &[f64; 6]| {
        let psi = crate::perception::geom::wrap_pi(x[2]);
        (
            (x[0] / s.cell).floor() as i64,
            (x[1] / s.cell).floor() as i64,
            (psi / s.heading_bin).round() as i64 % (std::f64::consts::TAU / s.heading_bin).round() as i64,
            (x[5] / delta_bin).round() as i64,
        )
    };
    let at_goal = |x: &[f64; 6]| {
        let (dx, dy) = (target.0 - x[0], target.1 - x[1]);
        dx.abs() <= s.sigma
            && dy.abs() <= s.sigma
            && target.2.is_none_or(|h| crate::perception::geom::wrap_pi(x[2] - h).abs() < s.heading_tolerance)
    };
    // Admissible: the front centre moves at most U (plus its small lateral speed) towards
    // the box, so the straight-line distance to the box over U never overestimates.
    let heuristic = |x: &[f64; 6]| {
        let (dx, dy) = ((target.0 - x[0]).abs() - s.sigma, (target.1 - x[1]).abs() - s.sigma);
        dx.max(0.0).hypot(dy.max(0.0)) / (1.05 * s.speed)
    };
    let result = |verdict, expansions, nodes: &[Node], end: Option<usize>| {
        let mut path = Vec::new();
        let mut k = end;
        while let Some(i) = k {
            let n: &Node = &nodes[i];
            path.push([n.state[0], n.state[1], n.state[2]]);
            k = (i != 0).then_some(n.parent);
        }
        path.reverse();
        let path_clearance =
            end.map(|_| path.iter().map(|p| world.clearance(p[0], p[1], p[2])).fold(f64::INFINITY, f64::min));
        OracleResult {
            verdict,
            settings: s.clone(),
            expansions,
            path_time: end.map(|i| nodes[i].steps as f64 * s.primitive),
            path_clearance,
            path,
        }
    };
    let x0 = [x0[0], x0[1], x0[2], x0[3], x0[4], x0[5].clamp(-s.delta_max, s.delta_max)];
    let mut nodes = vec![Node { state: x0, steps: 0, parent: 0 }];
    if !world.free(x0[0], x0[1], x0[2], s.clearance) {
        return result(Verdict::NoPath, 0, &nodes, None);
    }
    if at_goal(&x0) {
        return result(Verdict::Path, 0, &nodes, Some(0));
    }
    let mut open = BinaryHeap::new();
    let mut seen: HashSet<(i64, i64, i64, i64)> = HashSet::new();
    seen.insert(key(&x0));
    open.push(Open(s.heuristic_weight * heuristic(&x0), 0));
    let substeps = (s.primitive / s.substep).round().max(1.0) as usize;
    let h = s.primitive / substeps as f64;
    let mut expansions = 0;
    while let Some(Open(_, i)) = open.pop() {
        expansions += 1;
        if expansions > s.max_expansions {
            return result(Verdict::Undecided, expansions, &nodes, None);
        }
        let (x, steps) = (nodes[i].state, nodes[i].steps);
        'controls: for gamma in [-s.rate_max, 0.0, s.rate_max] {
            let mut y = x;
            for _ in 0..substeps {
                y = rk4(&model, &y, gamma, h, s.delta_max);
                if !world.free(y[0], y[1], y[2], s.clearance) {
                    continue 'controls;
                }
                if at_goal(&y) {
                    nodes.push(Node { state: y, steps: steps + 1, parent: i });
                    return result(Verdict::Path, expansions, &nodes, Some(nodes.len() - 1));
                }
            }
            if seen.insert(key(&y)) {
                nodes.push(Node { state: y, steps: steps + 1, parent: i });
                let g = (steps + 1) as f64 * s.primitive;
                open.push(Open(g + s.heuristic_weight * heuristic(&y), nodes.len() - 1));
            }
        }
    }
    result(Verdict::NoPath, expansions, &nodes, None)
}

/// One RK4 step of the 2-DoF model (5.9) with steering rate `gamma`, the steering held
/// inside +/- delta_max (the rate is cut to 0 at the limit).
fn rk4(m: &ConstantSpeed2Dof, x: &[f64; 6], gamma: f64, h: f64, delta_max: f64) -> [f64; 6] {
    let g = if (x[5] >= delta_max && gamma > 0.0) || (x[5] <= -delta_max && gamma < 0.0) { 0.0 } else { gamma };
    let f = |x: &[f64; 6]| {
        let mut dx = [0.0; 6];
        m.dynamics(x, &[g], &mut dx);
        dx
    };
    let add = |a: &[f64; 6], k: &[f64; 6], c: f64| std::array::from_fn::<f64, 6, _>(|i| a[i] + c * k[i]);
    let k1 = f(x);
    let k2 = f(&add(x, &k1, 0.5 * h));
    let k3 = f(&add(x, &k2, 0.5 * h));
    let k4 = f(&add(x, &k3, h));
    let mut y: [f64; 6] = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    y[5] = y[5].clamp(-delta_max, delta_max);
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Obstacle;

    /// A 40 m wide walled corridor from y = -20 to `len` + 20, start at the origin heading +y,
    /// target (tx, len), with extra rectangles.
    fn corridor(len: f64, tx: f64, rects: &[[f64; 4]]) -> Scenario {
        let mut text = format!(
            "name = \"t\"\n[start]\nx = 0.0\ny = 0.0\npsi_deg = 90.0\nspeed = 15.0\n[target]\nx = {tx:?}\ny = {len:?}\n"
        );
        let mut all = vec![[-21.0, -20.0, -20.0, len + 20.0], [20.0, -20.0, 21.0, len + 20.0]];
        all.extend_from_slice(rects);
        for r in all {
            text.push_str(&format!("[[obstacles]]\nrect = [{:?}, {:?}, {:?}, {:?}]\n", r[0], r[1], r[2], r[3]));
        }
        let sc = Scenario::from_toml(&text, "oracle test").expect("valid");
        assert!(sc.obstacles.iter().all(|o: &Obstacle| o.rect.is_some()));
        sc
    }

    fn verdict(sc: &Scenario, u: f64) -> OracleResult {
        search(sc, &OracleSettings::new(u, Limits::hmmwv()))
    }

    #[test]
    fn oracle_finds_a_path_in_an_empty_corridor_and_its_path_is_clear() {
        let r = verdict(&corridor(150.0, 0.0, &[]), 15.0);
        assert_eq!(r.verdict, Verdict::Path);
        let last = r.path.last().unwrap();
        assert!((last[1] - 150.0).abs() <= 5.0 && last[0].abs() <= 5.0, "{last:?}");
        // Straight ahead: about 145 m at 15 m/s, and the walls 18.9 m away.
        assert!((r.path_time.unwrap() - 145.0 / 15.0).abs() < 0.5, "{:?}", r.path_time);
        assert!(r.path_clearance.unwrap() > 15.0);
    }

    #[test]
    fn oracle_finds_no_path_through_a_wall_across_the_corridor() {
        let r = verdict(&corridor(150.0, 0.0, &[[-20.0, 80.0, 20.0, 82.0]]), 15.0);
        assert_eq!(r.verdict, Verdict::NoPath, "{} expansions", r.expansions);
    }

    #[test]
    fn oracle_finds_no_path_through_a_gap_narrower_than_the_body() {
        // A 2.0 m gap (the body is 2.16 m wide) on the straight line, at 10 m/s where turning
        // is easy; a 4 m gap passes.
        let wall = |gap: f64| corridor(150.0, 0.0, &[[-20.0, 80.0, -0.5 * gap, 82.0], [0.5 * gap, 80.0, 20.0, 82.0]]);
        assert_eq!(verdict(&wall(2.0), 10.0).verdict, Verdict::NoPath);
        assert_eq!(verdict(&wall(4.0), 10.0).verdict, Verdict::Path);
    }

    #[test]
    fn oracle_gap_needing_a_sharp_turn_is_drivable_slowly_and_not_fast() {
        // An 8 m gap 12 m to the side, 45 m ahead: an S-bend of 12 m in about 40 m needs a
        // turn radius near 20 m, which delta_max(10 m/s) = 9.5 deg gives and delta_max(25 m/s)
        // = 2.25 deg (radius above 100 m) does not.
        let sc = corridor(100.0, 12.0, &[[-20.0, 45.0, 8.0, 47.0], [16.0, 45.0, 20.0, 47.0]]);
        assert_eq!(verdict(&sc, 10.0).verdict, Verdict::Path);
        assert_eq!(verdict(&sc, 25.0).verdict, Verdict::NoPath);
    }

    #[test]
    fn a_truck_close_in_front_of_a_block_is_lost_at_speed_and_not_farther_back() {
        // A 16 m wide block across the middle of the corridor, 60 m ahead. From the start the
        // truck at 15 m/s swerves past it; from 8 m in front, heading at it, it cannot.
        let sc = corridor(150.0, 0.0, &[[-8.0, 60.0, 8.0, 62.0]]);
        let s = OracleSettings::new(15.0, Limits::hmmwv());
        assert_eq!(search(&sc, &s).verdict, Verdict::Path);
        let straight = |y: f64| [0.0, y, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0];
        assert_eq!(search_from(&sc, &s, straight(0.0)).verdict, Verdict::Path);
        assert_eq!(search_from(&sc, &s, straight(52.0)).verdict, Verdict::NoPath);
        // The lateral state counts: 36 m before the block, straight, it is lost; already at
        // full lock (the steering ramps at 10 deg/s otherwise) it still gets past.
        assert_eq!(search_from(&sc, &s, straight(24.0)).verdict, Verdict::NoPath);
        let turning = [0.0, 24.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0, s.delta_max];
        assert_eq!(search_from(&sc, &s, turning).verdict, Verdict::Path);
        assert_eq!(search_from(&sc, &s, straight(20.0)).verdict, Verdict::Path);
    }
}

//! Random obstacle fields: convex obstacles (rotated rectangles and random convex polygons)
//! scattered in a walled corridor from the start to the target, with clear zones around
//! both, written as an ordinary [`Scenario`]. Deterministic per seed (ChaCha8, the same
//! generator as the LIDAR noise, reproducible across platforms).
//!
//! The frame: start at the origin heading +y (psi = 90 deg, as the thesis's test cases),
//! target at (0, length), corridor |x| <= width / 2. Every parameter and its default is in
//! [`FieldParams`]; `docs/random-fields.md` says why each default is what it is.

use super::{Obstacle, Params, Scenario, Start, Target};
use crate::control::ControllerKind;
use crate::perception::geom::{is_convex, polygon_polygon_distance, signed_area};
use crate::perception::{SpeedMode, P2};
use crate::sim::closed_loop::LowLevel;
use anyhow::{ensure, Result};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The parameters of a random field (defaults in [`Default`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FieldParams {
    /// Obstacles to place (fewer only if `attempts` placements per obstacle all fail; the
    /// note says so). Default 10: one every 25 m of the default corridor.
    pub obstacles: usize,
    /// Start-to-target distance [m]. Default 250 m: about 17 s at 15 m/s, a few seconds of
    /// compute per closed-loop run, and 2.5 LIDAR ranges so the field is not seen at once.
    pub length: f64,
    /// Corridor width between the walls' inner faces [m]. Default 40 m: wider than the
    /// lateral offset of a swerve at delta_max(15 m/s), narrower than a free field.
    pub width: f64,
    /// Walls along both sides of the corridor (1 m thick, from 20 m behind the start to
    /// 20 m past the target), so the corridor is the whole drivable world and the oracle's
    /// search area is the controller's. Default on.
    pub walls: bool,
    /// Smallest and largest obstacle extent (a rectangle's sides, a polygon's ellipse
    /// diameters) [m]. Defaults 3 m and 12 m: from a car-sized block to a third of the
    /// corridor.
    pub size_min: f64,
    pub size_max: f64,
    /// Share of rotated rectangles among the obstacles (the rest random convex polygons of
    /// 3 to 8 vertices). Default 0.5.
    pub rect_share: f64,
    /// No obstacle within this distance of the start [m]. Default 40 m: the LIDAR sees the
    /// first obstacle at least 2.5 s ahead at 15 m/s, past the first MPC steps.
    pub clear_start: f64,
    /// No obstacle within this distance of the target [m]. Default 20 m: the 5 m target box
    /// and a straight approach to it stay free.
    pub clear_target: f64,
    /// Least gap between two obstacles [m]. Default 0.5 m: obstacles never overlap (each stays
    /// a convex obstacle), but may form walls with gaps narrower than the truck.
    pub min_gap: f64,
    /// Least gap between an obstacle and a wall [m]. Default 0.5 m.
    pub wall_gap: f64,
    /// Placement attempts per obstacle. Default 200.
    pub attempts: usize,
}

impl Default for FieldParams {
    fn default() -> Self {
        Self {
            obstacles: 10,
            length: 250.0,
            width: 40.0,
            walls: true,
            size_min: 3.0,
            size_max: 12.0,
            rect_share: 0.5,
            clear_start: 40.0,
            clear_target: 20.0,
            min_gap: 0.5,
            wall_gap: 0.5,
            attempts: 200,
        }
    }
}

/// What the scenario is run with: the controller, its start speed and the LIDAR range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSetting {
    pub controller: ControllerKind,
    /// Start speed U_0 [m/s].
    pub speed: f64,
    /// LIDAR range R_LIDAR [m] (default 100 m, Table 5.2).
    pub lidar_range: f64,
}

impl Default for RunSetting {
    fn default() -> Self {
        Self { controller: ControllerKind::ConstantSpeed, speed: 15.0, lidar_range: 100.0 }
    }
}

/// Wall thickness [m] and how far the walls reach behind the start and past the target [m].
pub const WALL_THICKNESS: f64 = 1.0;
pub const WALL_OVERHANG: f64 = 20.0;

impl FieldParams {
    /// Refuse parameters no field can be made with.
    pub fn validate(&self) -> Result<()> {
        ensure!(self.length >= 50.0 && self.length <= 5000.0, "length {} m: must be in [50, 5000] m", self.length);
        ensure!(self.width >= 10.0 && self.width <= 1000.0, "width {} m: must be in [10, 1000] m", self.width);
        ensure!(
            self.size_min > 0.0 && self.size_min <= self.size_max && self.size_max < self.width,
            "obstacle sizes [{}, {}] m: need 0 < min <= max < the corridor width",
            self.size_min,
            self.size_max
        );
        ensure!((0.0..=1.0).contains(&self.rect_share), "rect share {}: must be in [0, 1]", self.rect_share);
        for (v, name) in [
            (self.clear_start, "clear zone at the start"),
            (self.clear_target, "clear zone at the target"),
            (self.min_gap, "gap between obstacles"),
            (self.wall_gap, "gap to the walls"),
        ] {
            ensure!(v.is_finite() && v >= 0.0, "{name} {v} m: must be a non-negative number");
        }
        ensure!(
            self.clear_start + self.clear_target < self.length,
            "the clear zones ({} m + {} m) leave no room in a {} m corridor",
            self.clear_start,
            self.clear_target,
            self.length
        );
        ensure!(self.obstacles <= 10_000, "{} obstacles: at most 10 000", self.obstacles);
        Ok(())
    }

    /// The corridor's walls as rectangles (empty without walls).
    pub fn wall_obstacles(&self) -> Vec<Obstacle> {
        if !self.walls {
            return Vec::new();
        }
        let (h, y0, y1) = (0.5 * self.width, -WALL_OVERHANG, self.length + WALL_OVERHANG);
        [[-h - WALL_THICKNESS, y0, -h, y1], [h, y0, h + WALL_THICKNESS, y1]]
            .into_iter()
            .map(|r| Obstacle { rect: Some(r), ..Default::default() })
            .collect()
    }
}

/// Round to a millimetre (or 0.1 deg), so the TOML is short and reads back exactly.
fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, without collinear points.
fn convex_hull(mut pts: Vec<P2>) -> Vec<P2> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup_by(|a, b| a.dist(*b) < 1e-9);
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: P2, a: P2, b: P2| (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    let chain = |it: &mut dyn Iterator<Item = P2>| {
        let mut h: Vec<P2> = Vec::new();
        for p in it {
            while h.len() >= 2 && cross(h[h.len() - 2], h[h.len() - 1], p) <= 0.0 {
                h.pop();
            }
            h.push(p);
        }
        h.pop();
        h
    };
    let mut hull = chain(&mut pts.iter().copied());
    hull.extend(chain(&mut pts.iter().rev().copied()));
    hull
}

/// One candidate obstacle centred at `c`: a rotated rectangle, or the convex hull of 3-8
/// points drawn in a rotated ellipse.
fn candidate(rng: &mut ChaCha8Rng, p: &FieldParams, c: P2) -> Obstacle {
    let size = |rng: &mut ChaCha8Rng| mm(rng.random_range(p.size_min..=p.size_max));
    let angle = (rng.random_range(0.0..180.0f64) * 10.0).round() / 10.0;
    if rng.random_range(0.0..1.0f64) < p.rect_share {
        return Obstacle {
            center: Some([mm(c.x), mm(c.y)]),
            size: Some([size(rng), size(rng)]),
            angle_deg: Some(angle),
            ..Default::default()
        };
    }
    let (a, b) = (0.5 * size(rng), 0.5 * size(rng));
    let (s, co) = angle.to_radians().sin_cos();
    let k = rng.random_range(3..=8usize);
    let pts: Vec<P2> = (0..k)
        .map(|_| {
            // A point of the ellipse's outer band, so the hull keeps about the drawn extent.
            let t = rng.random_range(0.0..std::f64::consts::TAU);
            let r = rng.random_range(0.7..=1.0f64);
            let (u, v) = (r * a * t.cos(), r * b * t.sin());
            P2::new(mm(c.x + co * u - s * v), mm(c.y + s * u + co * v))
        })
        .collect();
    let hull = convex_hull(pts);
    Obstacle { polygon: Some(hull.iter().map(|q| [q.x, q.y]).collect()), ..Default::default() }
}

/// Why the obstacle polygon `poly` cannot be placed among `placed`, or `None`.
fn misplaced(p: &FieldParams, poly: &[P2], placed: &[Vec<P2>], start: P2, target: P2) -> Option<&'static str> {
    if poly.len() < 3 || super::shape::polygon_problem(poly).is_some() || !is_convex(poly, 1e-9) {
        return Some("not a convex polygon");
    }
    if signed_area(poly).abs() < 0.25 * p.size_min * p.size_min {
        return Some("too thin");
    }
    let inner = 0.5 * p.width - if p.walls { p.wall_gap } else { 0.0 };
    if poly.iter().any(|q| q.x.abs() > inner || q.y < 0.0 || q.y > p.length) {
        return Some("outside the corridor");
    }
    if super::shape::point_polygon_distance(start, poly) < p.clear_start {
        return Some("in the start's clear zone");
    }
    if super::shape::point_polygon_distance(target, poly) < p.clear_target {
        return Some("in the target's clear zone");
    }
    if placed.iter().any(|o| polygon_polygon_distance(o, poly) < p.min_gap) {
        return Some("too near another obstacle");
    }
    None
}

/// The random field of `seed`: a scenario named `random-<seed>` for `run`.
pub fn generate(seed: u64, p: &FieldParams, run: &RunSetting) -> Result<Scenario> {
    p.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (start, target) = (P2::new(0.0, 0.0), P2::new(0.0, p.length));
    let mut obstacles = Vec::with_capacity(p.obstacles);
    let mut placed: Vec<Vec<P2>> = Vec::with_capacity(p.obstacles);
    let half = 0.5 * p.width;
    for _ in 0..p.obstacles {
        for _ in 0..p.attempts.max(1) {
            let c = P2::new(rng.random_range(-half..=half), rng.random_range(0.0..=p.length));
            let o = candidate(&mut rng, p, c);
            let Ok(poly) = o.to_polygon() else { continue };
            if misplaced(p, &poly, &placed, start, target).is_none() {
                placed.push(poly);
                obstacles.push(o);
                break;
            }
        }
    }
    let short = p.obstacles - obstacles.len();
    let mut note = format!(
        "Generated by `agv scenario random --seed {seed}`: {} convex obstacles (asked {}) in a {} m x {} m corridor{}, \
         sizes {}-{} m, {}% rectangles, clear zones {} m (start) and {} m (target), gaps >= {} m.",
        obstacles.len(),
        p.obstacles,
        p.length,
        p.width,
        if p.walls { " between two walls" } else { " without walls" },
        p.size_min,
        p.size_max,
        (100.0 * p.rect_share).round(),
        p.clear_start,
        p.clear_target,
        p.min_gap
    );
    if short > 0 {
        note.push_str(&format!(" {short} obstacle(s) found no place in {} attempts.", p.attempts));
    }
    obstacles.extend(p.wall_obstacles());
    let variable = run.controller == ControllerKind::VariableSpeed;
    let params = Params {
        speed_mode: if variable { SpeedMode::Variable } else { SpeedMode::Constant },
        // Both NLMPCs on the Ch. 6 fields run with T_e = 0.5 s (Sec. 6.3); the constant-speed
        // one keeps its own default (T_p,max / 15, Table 5.2).
        execution: variable.then_some(0.5),
        ..Params::default()
    };
    let sc = Scenario {
        name: format!("random-{seed}"),
        description: format!("random field, seed {seed}"),
        note,
        controller: Some(run.controller),
        // The variable-speed controller drives the powertrain through the pedals (Ch. 6).
        low_level: variable.then_some(LowLevel::Pedal),
        start: Start { x: 0.0, y: 0.0, psi_deg: 90.0, speed: run.speed },
        target: Target { x: 0.0, y: p.length, psi_deg: None },
        lidar: super::LidarSettings { range: run.lidar_range, seed, ..Default::default() },
        params,
        obstacles,
    };
    // The scenario's own checks (ranges, simple polygons, start and target clear).
    let text = to_toml(&sc)?;
    Scenario::from_toml(&text, &format!("random field {seed}"))
}

/// The scenario as TOML text (the format `Scenario::load` reads).
pub fn to_toml(sc: &Scenario) -> Result<String> {
    Ok(toml::to_string(sc)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(seed: u64) -> (Scenario, FieldParams) {
        let p = FieldParams::default();
        (generate(seed, &p, &RunSetting::default()).expect("generates"), p)
    }

    #[test]
    fn random_field_is_deterministic_per_seed_and_differs_between_seeds() {
        let (a, _) = field(7);
        let (b, _) = field(7);
        assert_eq!(to_toml(&a).unwrap(), to_toml(&b).unwrap());
        let (c, _) = field(8);
        assert_ne!(a.obstacles, c.obstacles);
    }

    #[test]
    fn random_field_obstacles_are_convex_inside_the_corridor_and_clear_of_start_and_target() {
        let mut kinds = (0, 0);
        for seed in 0..40 {
            let (sc, p) = field(seed);
            let walls = p.wall_obstacles().len();
            assert_eq!(sc.obstacles.len(), p.obstacles + walls, "seed {seed}: all obstacles placed");
            let polys = sc.obstacle_polygons();
            let (inner, walls_p) = polys.split_at(polys.len() - walls);
            for (i, o) in inner.iter().enumerate() {
                assert!(is_convex(o, 1e-9), "seed {seed} obstacle {i} convex");
                assert!(o.iter().all(|q| q.x.abs() <= 0.5 * p.width - p.wall_gap && (0.0..=p.length).contains(&q.y)));
                let ds = crate::scenario::shape::point_polygon_distance(P2::new(0.0, 0.0), o);
                let dt = crate::scenario::shape::point_polygon_distance(P2::new(0.0, p.length), o);
                assert!(ds >= p.clear_start && dt >= p.clear_target, "seed {seed} obstacle {i}: {ds} {dt}");
                for (j, q) in inner.iter().enumerate().skip(i + 1) {
                    assert!(polygon_polygon_distance(o, q) >= p.min_gap, "seed {seed}: {i} and {j} overlap");
                }
                for w in walls_p {
                    assert!(polygon_polygon_distance(o, w) >= p.wall_gap - 1e-9);
                }
            }
            for o in &sc.obstacles[..p.obstacles] {
                if o.polygon.is_some() {
                    kinds.1 += 1
                } else {
                    kinds.0 += 1
                }
            }
        }
        // Both shapes occur, in about the asked share.
        assert!(kinds.0 > 120 && kinds.1 > 120, "{kinds:?}");
    }

    #[test]
    fn random_field_toml_round_trips_through_the_scenario_parser() {
        for seed in [1, 2, 3, 99] {
            let (sc, _) = field(seed);
            let text = to_toml(&sc).unwrap();
            let back = Scenario::from_toml(&text, "round trip").expect("parses");
            assert_eq!(back, sc);
            assert_eq!(back.intended_controller(), ControllerKind::ConstantSpeed);
        }
        let v = generate(
            5,
            &FieldParams::default(),
            &RunSetting { controller: ControllerKind::VariableSpeed, ..Default::default() },
        )
        .unwrap();
        assert_eq!(v.intended_controller(), ControllerKind::VariableSpeed);
        assert_eq!(v.low_level, Some(LowLevel::Pedal));
    }

    #[test]
    fn random_field_refuses_impossible_parameters() {
        let bad = [
            FieldParams { size_min: 5.0, size_max: 2.0, ..Default::default() },
            FieldParams { clear_start: 200.0, clear_target: 100.0, ..Default::default() },
            FieldParams { width: f64::NAN, ..Default::default() },
        ];
        for p in bad {
            assert!(generate(1, &p, &RunSetting::default()).is_err(), "{p:?}");
        }
    }
}

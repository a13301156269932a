//! Scenarios: obstacle maps of static polygons with start pose and speed, target, LIDAR
//! settings and algorithm parameters, read from TOML; the thesis's test cases ship
//! built in (`controller/scenarios/*.toml`).
//!
//! Schema (angles in degrees at this edge, SI otherwise). Every value is checked at load
//! (`checks`: the same checks as the CLI flags; coordinates within 10 km, the target at most
//! 5 km from the start) and so is the geometry (`shape`: simple obstacle polygons of positive
//! area, start and target outside the obstacles), with the obstacle's number from 1:
//!
//! ```toml
//! name = "my-field"              # required
//! description = "..."            # optional
//! note = "how the geometry was derived"   # optional
//! controller = "constant-speed"  # the controller it is written for: constant-speed (Ch. 5),
//!                                # variable-speed (Ch. 6), exhaustive-search (Ch. 3);
//!                                # default: from params.speed_mode
//! low_level = "torque"           # or "pedal": throttle and brake into the powertrain (Ch. 6-7)
//!
//! [start]                        # required: LIDAR (front centre) pose and speed
//! x = 0.0
//! y = 0.0
//! psi_deg = 90.0                 # heading, from +x counter-clockwise
//! speed = 20.0                   # m/s, 5..40
//!
//! [target]                       # required
//! x = 0.0
//! y = 300.0
//! psi_deg = 90.0                 # optional final heading
//!
//! [lidar]                        # optional, defaults shown
//! range = 100.0                  # R_LIDAR, m, 20..500
//! resolution_deg = 1.0           # epsilon
//! noise = 0.1                    # uniform +/- m
//! seed = 1
//!
//! [params]                       # optional, defaults shown
//! safety_margin = 3.0            # l_SM, m (Table 5.2)
//! simplify_tolerance = 0.2       # RDP, m; default max(2 * noise, 0.02)
//! opening_tolerance = 0.25       # RDP of the opening arcs, m
//! chain_break = 1.0              # range jump that splits obstacle chains, m
//! max_incidence_deg = 80.0       # grazing surfaces still followed as one chain
//! partition = "convex"           # or "polar"
//! speed_mode = "constant"        # or "variable" (terminal regions)
//! reach_model = "two_dof"        # or "kinematic" (extreme trajectories)
//! delta_max_deg = 3.18           # steering limit; default delta_max(U_0) of the limits file
//! execution = 0.5                # T_e, s; default the controller's (Table 5.2: T_p,max / 15)
//! wheelbase = 3.30               # m
//! horizon_factor = 1.2           # fan length / R_LIDAR
//!
//! [[obstacles]]                  # any number; each one of:
//! polygon = [[0.0, 50.0], [10.0, 50.0], [5.0, 60.0]]
//! [[obstacles]]
//! rect = [-5.0, 80.0, 5.0, 90.0] # x_min, y_min, x_max, y_max
//! [[obstacles]]
//! center = [30.0, 120.0]         # rotated rectangle
//! size = [10.0, 4.0]
//! angle_deg = 30.0
//! ```

use crate::control::ControllerKind;
pub mod checks;
pub mod random;
pub mod shape;

use crate::perception::{
    ChainBreak, LidarConfig, ObstacleField, PartitionKind, PerceptionParams, Pose, ReachModel, SpeedMode, P2,
};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Start state: LIDAR pose and speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Start {
    pub x: f64,
    pub y: f64,
    pub psi_deg: f64,
    pub speed: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    pub x: f64,
    pub y: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub psi_deg: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarSettings {
    pub range: f64,
    pub resolution_deg: f64,
    pub noise: f64,
    pub seed: u64,
}

impl Default for LidarSettings {
    fn default() -> Self {
        Self { range: 100.0, resolution_deg: 1.0, noise: 0.1, seed: 1 }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    pub safety_margin: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub simplify_tolerance: Option<f64>,
    pub opening_tolerance: f64,
    pub chain_break: f64,
    pub max_incidence_deg: f64,
    pub partition: PartitionKind,
    pub speed_mode: SpeedMode,
    pub reach_model: ReachModel,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta_max_deg: Option<f64>,
    /// Execution horizon T_e [s] for every controller run on the scenario (Sec. 6.3 runs both
    /// NLMPCs with 0.5 s); default the controller's own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub execution: Option<f64>,
    pub wheelbase: f64,
    pub horizon_factor: f64,
}

impl Default for Params {
    fn default() -> Self {
        let p = PerceptionParams::default();
        Self {
            safety_margin: p.safety_margin,
            simplify_tolerance: None,
            opening_tolerance: p.opening_tolerance,
            chain_break: p.chain_break.distance,
            max_incidence_deg: p.chain_break.max_incidence.to_degrees(),
            partition: p.partition,
            speed_mode: p.speed_mode,
            reach_model: p.reach_model,
            delta_max_deg: None,
            execution: None,
            wheelbase: p.wheelbase,
            horizon_factor: p.horizon_factor,
        }
    }
}

/// One obstacle: exactly one of `polygon`, `rect`, or `center` + `size` (+ `angle_deg`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<[f64; 2]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rect: Option<[f64; 4]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
}

impl Obstacle {
    /// The obstacle as a closed polygon (inertial, metres).
    pub fn to_polygon(&self) -> Result<Vec<P2>> {
        match (&self.polygon, &self.rect, &self.center) {
            (Some(p), None, None) => {
                if p.len() < 3 {
                    bail!("a polygon needs at least 3 vertices, got {}", p.len());
                }
                Ok(p.iter().map(|&a| P2::from(a)).collect())
            }
            (None, Some(r), None) => {
                let [x0, y0, x1, y1] = *r;
                if !(x1 > x0 && y1 > y0) {
                    bail!("rect = [x_min, y_min, x_max, y_max] needs x_max > x_min and y_max > y_min, got {r:?}");
                }
                Ok(vec![P2::new(x0, y0), P2::new(x1, y0), P2::new(x1, y1), P2::new(x0, y1)])
            }
            (None, None, Some(c)) => {
                let Some([w, h]) = self.size else { bail!("`center` needs `size = [w, h]`") };
                if !(w > 0.0 && h > 0.0) {
                    bail!("size must be positive, got [{w}, {h}]");
                }
                let a = self.angle_deg.unwrap_or(0.0).to_radians();
                let (ca, sa) = (a.cos(), a.sin());
                Ok([(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .iter()
                    .map(|&(u, v)| {
                        let (dx, dy) = (0.5 * w * u, 0.5 * h * v);
                        P2::new(c[0] + ca * dx - sa * dy, c[1] + sa * dx + ca * dy)
                    })
                    .collect())
            }
            _ => bail!("an obstacle needs exactly one of `polygon`, `rect`, or `center` + `size`"),
        }
    }
}

/// A scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub note: String,
    /// The controller the scenario is written for (default: from `params.speed_mode`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<ControllerKind>,
    /// How the plant's longitudinal inputs are made (default torque; the Ch. 6-7 fields drive
    /// the powertrain through the pedals).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low_level: Option<crate::sim::closed_loop::LowLevel>,
    pub start: Start,
    pub target: Target,
    #[serde(default)]
    pub lidar: LidarSettings,
    #[serde(default)]
    pub params: Params,
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
}

/// The built-in scenarios: (name, TOML text).
pub const BUILTIN: &[(&str, &str)] = &[
    ("ch5-tc1", include_str!("../../scenarios/ch5-tc1.toml")),
    ("ch5-tc2", include_str!("../../scenarios/ch5-tc2.toml")),
    ("ch5-tc3", include_str!("../../scenarios/ch5-tc3.toml")),
    ("map-a", include_str!("../../scenarios/map-a.toml")),
    ("map-b", include_str!("../../scenarios/map-b.toml")),
    ("map-c", include_str!("../../scenarios/map-c.toml")),
    ("ch6-tc1", include_str!("../../scenarios/ch6-tc1.toml")),
    ("ch6-tc2", include_str!("../../scenarios/ch6-tc2.toml")),
    ("ch6-tc3", include_str!("../../scenarios/ch6-tc3.toml")),
    ("ch7", include_str!("../../scenarios/ch7.toml")),
];

impl Scenario {
    /// Parse and validate TOML text; `origin` names the source in error messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self> {
        let s: Scenario = toml::from_str(text).with_context(|| format!("{origin}: not a valid scenario file"))?;
        s.validate().with_context(|| format!("{origin}: invalid scenario"))?;
        Ok(s)
    }

    /// The controller the scenario is written for: the `controller` key, else the
    /// constant-speed NLMPC for `speed_mode = "constant"` and the variable-speed one for
    /// `"variable"`.
    pub fn intended_controller(&self) -> ControllerKind {
        self.controller.unwrap_or(match self.params.speed_mode {
            SpeedMode::Constant => ControllerKind::ConstantSpeed,
            SpeedMode::Variable => ControllerKind::VariableSpeed,
        })
    }

    /// A built-in scenario by name, or a TOML file by path.
    pub fn load(name_or_path: &str) -> Result<Self> {
        if let Some((n, text)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
            return Self::from_toml(text, &format!("built-in scenario `{n}`"));
        }
        let path = Path::new(name_or_path);
        if !path.exists() {
            let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
            bail!("`{name_or_path}` is neither a built-in scenario ({}) nor an existing file", names.join(", "));
        }
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// All built-in scenarios, parsed.
    pub fn builtins() -> Result<Vec<Self>> {
        BUILTIN.iter().map(|(n, t)| Self::from_toml(t, &format!("built-in scenario `{n}`"))).collect()
    }

    fn validate(&self) -> Result<()> {
        // One check per setting, the same ones the CLI flags go through (`checks`).
        checks::coordinate(self.start.x, "start.x")?;
        checks::coordinate(self.start.y, "start.y")?;
        checks::angle_deg(self.start.psi_deg, "start.psi_deg")?;
        checks::speed(self.start.speed, "start.speed")?;
        checks::coordinate(self.target.x, "target.x")?;
        checks::coordinate(self.target.y, "target.y")?;
        if let Some(h) = self.target.psi_deg {
            checks::angle_deg(h, "target.psi_deg")?;
        }
        checks::target_distance((self.target.x - self.start.x).hypot(self.target.y - self.start.y))?;
        checks::lidar_range(self.lidar.range, "lidar.range")?;
        if !(self.lidar.resolution_deg >= 0.01 && self.lidar.resolution_deg <= 90.0) {
            bail!("lidar.resolution_deg {}: must be in [0.01, 90] deg", self.lidar.resolution_deg);
        }
        checks::non_negative(self.lidar.noise, "lidar.noise", "m")?;
        let p = &self.params;
        checks::safety_margin(p.safety_margin, self.lidar.range, "params.safety_margin")?;
        if let Some(t) = p.simplify_tolerance {
            checks::non_negative(t, "params.simplify_tolerance", "m")?;
        }
        checks::non_negative(p.opening_tolerance, "params.opening_tolerance", "m")?;
        checks::positive(p.chain_break, "params.chain_break", "m")?;
        if !(p.max_incidence_deg > 0.0 && p.max_incidence_deg < 90.0) {
            bail!("params.max_incidence_deg {}: must be in (0, 90) deg", p.max_incidence_deg);
        }
        if let Some(d) = p.delta_max_deg {
            if !(d > 0.0 && d <= 45.0) {
                bail!("params.delta_max_deg {d}: must be in (0, 45] deg");
            }
        }
        if let Some(t) = p.execution {
            checks::execution(t, checks::HORIZON_MAX.1, "params.execution")?;
        }
        checks::positive(p.wheelbase, "params.wheelbase", "m")?;
        if !(p.horizon_factor >= 1.0 && p.horizon_factor <= 5.0) {
            bail!("params.horizon_factor {}: must be in [1, 5] (the fan is followed past R_LIDAR)", p.horizon_factor);
        }
        let mut polygons = Vec::with_capacity(self.obstacles.len());
        for (i, o) in self.obstacles.iter().enumerate() {
            let p = o.to_polygon().with_context(|| format!("obstacle {}", i + 1))?;
            for (k, q) in p.iter().enumerate() {
                checks::coordinate(q.x, &format!("obstacle {}: vertex {} x", i + 1, k + 1))?;
                checks::coordinate(q.y, &format!("obstacle {}: vertex {} y", i + 1, k + 1))?;
            }
            if let Some(why) = shape::polygon_problem(&p) {
                bail!("obstacle {}: {why}", i + 1);
            }
            polygons.push(p);
        }
        self.check_start_and_target(&polygons)
    }

    /// The start refused with the vehicle body on an obstacle (the run's collision: contact
    /// of the body, [`crate::sim::geometry::footprint`]); inside the safety margin only warned
    /// about (the perception plans from outside the margin polygon, as it does when the truck
    /// drifts into the margin). The target refused inside an obstacle (no plan can end there).
    fn check_start_and_target(&self, polygons: &[Vec<P2>]) -> Result<()> {
        use crate::sim::geometry;
        let s = self.start_pose();
        if let Some((k, d)) = shape::nearest_obstacle(polygons, s.position()) {
            let obstacles: Vec<Vec<(f64, f64)>> =
                polygons.iter().map(|p| p.iter().map(|q| (q.x, q.y)).collect()).collect();
            if let Some(k) =
                obstacles.iter().position(|o| geometry::clearance(std::slice::from_ref(o), s.x, s.y, s.psi) <= 0.0)
            {
                bail!(
                    "the start ({}, {}) at {} deg puts the vehicle body ({} m x {} m, centred on the wheelbase \
                     behind the front centre) on obstacle {}: a collision at t = 0",
                    self.start.x,
                    self.start.y,
                    self.start.psi_deg,
                    geometry::LENGTH,
                    geometry::WIDTH,
                    k + 1
                );
            }
            if d < self.params.safety_margin {
                log::warn!(
                    "{}: the start is {d:.2} m from obstacle {}, inside the safety margin l_SM = {} m",
                    self.name,
                    k + 1,
                    self.params.safety_margin
                );
            }
        }
        let t = P2::new(self.target.x, self.target.y);
        if let Some((k, d)) = shape::nearest_obstacle(polygons, t) {
            if d == 0.0 {
                bail!("the target ({}, {}) is inside obstacle {}", self.target.x, self.target.y, k + 1);
            }
        }
        Ok(())
    }

    /// Start pose (radians inside).
    pub fn start_pose(&self) -> Pose {
        Pose::new(self.start.x, self.start.y, self.start.psi_deg.to_radians())
    }

    /// Target position [m] and passing direction [rad], if it has one.
    pub fn target_point(&self) -> (f64, f64, Option<f64>) {
        (self.target.x, self.target.y, self.target.psi_deg.map(f64::to_radians))
    }

    pub fn obstacle_polygons(&self) -> Vec<Vec<P2>> {
        self.obstacles.iter().filter_map(|o| o.to_polygon().ok()).collect()
    }

    pub fn field(&self) -> ObstacleField {
        ObstacleField::new(self.obstacle_polygons())
    }

    pub fn lidar_config(&self) -> LidarConfig {
        LidarConfig {
            range: self.lidar.range,
            resolution: self.lidar.resolution_deg.to_radians(),
            noise: self.lidar.noise,
            seed: self.lidar.seed,
        }
    }

    pub fn perception_params(&self) -> PerceptionParams {
        let p = &self.params;
        PerceptionParams {
            safety_margin: p.safety_margin,
            simplify_tolerance: p.simplify_tolerance,
            opening_tolerance: p.opening_tolerance,
            chain_break: ChainBreak { distance: p.chain_break, max_incidence: p.max_incidence_deg.to_radians() },
            partition: p.partition,
            speed_mode: p.speed_mode,
            reach_model: p.reach_model,
            delta_max: p.delta_max_deg.map(f64::to_radians),
            wheelbase: p.wheelbase,
            horizon_factor: p.horizon_factor,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_builtins_load_and_are_documented() {
        let all = Scenario::builtins().expect("all built-ins parse");
        assert_eq!(all.len(), 10);
        for s in &all {
            assert!(!s.note.trim().is_empty(), "{} has no derivation note", s.name);
            assert_eq!(Scenario::load(&s.name).expect("by name"), *s);
            assert!(!s.field().contains(s.start_pose().position()), "{} starts inside an obstacle", s.name);
        }
        let tc2 = Scenario::load("ch5-tc2").expect("ch5-tc2");
        assert_eq!(tc2.obstacles.len(), 50);
        for p in tc2.obstacle_polygons() {
            let a = crate::perception::geom::signed_area(&p).abs();
            assert!((a - 100.0).abs() < 1e-9, "10 m x 10 m obstacles");
        }
        assert_eq!(Scenario::load("ch5-tc3").expect("lane change").params.safety_margin, 1.6);
    }

    #[test]
    fn scenario_malformed_files_give_clear_errors() {
        let base =
            "name = \"x\"\n[start]\nx = 0.0\ny = 0.0\npsi_deg = 90.0\nspeed = 10.0\n[target]\nx = 0.0\ny = 100.0\n";
        assert!(Scenario::from_toml(base, "ok").is_ok());
        let cases = [
            ("name = \"x\"\n", "start"),
            (&format!("{base}[[obstacles]]\nrect = [1.0, 1.0, 0.0, 2.0]\n"), "x_max > x_min"),
            (&format!("{base}[[obstacles]]\npolygon = [[0.0, 0.0], [1.0, 1.0]]\n"), "at least 3"),
            (&format!("{base}[[obstacles]]\nrect = [0.0, 0.0, 1.0, 1.0]\npolygon = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]\n"), "exactly one"),
            (&format!("{base}[lidar]\nrange = -1.0\n"), "lidar.range"),
            (&format!("{base}[lidar]\nrange_m = 10.0\n"), "unknown field"),
            (&format!("{base}[params]\nsafety_margin = -3.0\n"), "safety_margin"),
        ];
        for (text, want) in cases {
            let e = format!("{:#}", Scenario::from_toml(text, "test.toml").expect_err(want));
            assert!(e.contains(want) && e.contains("test.toml"), "error `{e}` should mention `{want}`");
        }
        let e = format!("{:#}", Scenario::load("no-such-scenario").expect_err("missing"));
        assert!(e.contains("ch5-tc1"), "lists the built-ins: {e}");
    }

    #[test]
    fn scenario_ranges_and_geometry_are_checked_at_load() {
        let base =
            "name = \"x\"\n[start]\nx = 0.0\ny = 0.0\npsi_deg = 90.0\nspeed = 15.0\n[target]\nx = 0.0\ny = 200.0\n";
        let block = "[[obstacles]]\nrect = [-5.0, 50.0, 5.0, 60.0]\n";
        let cases = [
            (base.replace("speed = 15.0", "speed = 0.0"), "start.speed 0: must be in [5, 40] m/s"),
            (format!("{base}[lidar]\nrange = 1e9\n"), "lidar.range 1e9: must be in [20, 500] m"),
            (base.replace("y = 200.0", "y = 1e15"), "target.y 1e15"),
            (format!("{base}psi_deg = inf\n"), "target.psi_deg inf"),
            (format!("{base}[params]\nwheelbase = nan\n"), "params.wheelbase NaN"),
            (format!("{base}[params]\nhorizon_factor = 0.0\n"), "params.horizon_factor 0"),
            (
                format!("{base}{block}[[obstacles]]\npolygon = [[0.0, 90.0], [1.0, 90.0], [2.0, 90.0]]\n"),
                "obstacle 2: zero area",
            ),
            (
                format!("{base}[[obstacles]]\npolygon = [[0.0, 90.0], [9.0, 99.0], [9.0, 90.0], [0.0, 99.0]]\n"),
                "obstacle 1: self-intersecting",
            ),
            (
                format!("{base}{block}[[obstacles]]\ncenter = [0.0, 0.0]\nsize = [4.0, 4.0]\n"),
                "puts the vehicle body (4.57 m x 2.16 m, centred on the wheelbase behind the front centre) on obstacle 2",
            ),
            (
                format!("{base}[[obstacles]]\ncenter = [0.0, 200.0]\nsize = [4.0, 4.0]\n"),
                "the target (0, 200) is inside obstacle 1",
            ),
        ];
        for (text, want) in cases {
            let e = format!("{:#}", Scenario::from_toml(&text, "t.toml").expect_err(want));
            assert!(e.contains(want), "error `{e}` should mention `{want}`");
        }
        assert!(Scenario::from_toml(&format!("{base}{block}"), "ok").is_ok());
    }
}

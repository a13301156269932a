//! The closed-loop runs of the model-fidelity study (Sec. 3.3) and their table: one run per
//! map and prediction model, the metrics of Sec. 3.3.1 beside the thesis's Tables 3.2-3.3.

use super::config::SearchConfig;
use super::controller::ExhaustiveSearch;
use super::predictor::ModelKind;
use crate::characterize::Limits;
use crate::fmu::Fmu;
use crate::scenario::Scenario;
use crate::sim::closed_loop::{self, LowLevel, Outcome, RunConfig, RunResult};
use anyhow::Result;
use std::fmt::Write as _;

/// Changes to a map's Table 3.2 / 3.3 settings.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    pub np: Option<usize>,
    pub ns: Option<usize>,
    /// Prediction horizon T_p [s].
    pub tp: Option<f64>,
    /// Execution horizon T_e [s].
    pub te: Option<f64>,
    pub threads: Option<usize>,
    pub speed: Option<f64>,
    pub lidar_range: Option<f64>,
    pub time_limit: Option<f64>,
    /// Predict the load-transfer variants without the drag's share.
    pub no_drag_load_transfer: bool,
    /// Search every branch (no branch-and-bound, [`SearchConfig::prune`]).
    pub no_prune: bool,
    /// The bound's speed assumption [`SearchConfig::reach_factor`].
    pub reach_factor: Option<f64>,
    /// Wall-time budget of one search [`SearchConfig::budget`] [s].
    pub budget: Option<f64>,
}

/// The run configuration and the controller for `scenario` with `model`.
pub fn setup(
    fmu: &Fmu,
    scenario: Scenario,
    model: ModelKind,
    limits: &Limits,
    o: &Overrides,
) -> Result<(RunConfig, ExhaustiveSearch)> {
    let mut cfg = RunConfig::new(scenario, o.speed, o.lidar_range, limits);
    cfg.low_level = LowLevel::Torque;
    if let Some(t) = o.time_limit {
        cfg.time_limit = t;
    }
    cfg.validate()?;
    let mut s = SearchConfig::new(cfg.speed, cfg.lidar_range, cfg.scenario.params.safety_margin, limits);
    s.np = o.np.unwrap_or(s.np);
    s.ns = o.ns.unwrap_or(s.ns);
    s.tp = o.tp.unwrap_or(s.tp);
    s.te = o.te.map(|t| (t / s.dt).round() * s.dt).unwrap_or(s.te);
    s.threads = o.threads.unwrap_or(s.threads);
    s.prune = !o.no_prune;
    s.reach_factor = o.reach_factor.unwrap_or(s.reach_factor);
    s.budget = o.budget.or(s.budget);
    let c = ExhaustiveSearch::new(s, model, &cfg.scenario, Some(fmu), !o.no_drag_load_transfer)?;
    Ok((cfg, c))
}

/// One closed-loop run of the study.
pub fn run(
    fmu: &Fmu,
    scenario: Scenario,
    model: ModelKind,
    limits: &Limits,
    o: &Overrides,
) -> Result<(RunConfig, RunResult)> {
    let (cfg, mut c) = setup(fmu, scenario, model, limits, o)?;
    let res = closed_loop::run(fmu, &cfg, &mut c)?;
    Ok((cfg, res))
}

/// The thesis's (T_total [s], E_control [deg s], I_curvature [s/m]) per map and model;
/// `None`: "Fail" (Tables 3.2, 3.3).
pub fn thesis_metrics(map: &str, model: ModelKind) -> Option<Option<(f64, f64, f64)>> {
    let i = ModelKind::ALL.iter().position(|m| *m == model)?;
    let a =
        [(32.6, 44.6, 0.2037), (32.6, 44.4, 0.2006), (33.0, 47.2, 0.2135), (32.5, 39.9, 0.1850), (32.8, 42.7, 0.1909)];
    let b =
        [(18.4, 19.1, 0.0793), (18.3, 16.5, 0.0671), (18.5, 20.2, 0.0929), (18.5, 16.8, 0.0812), (18.4, 18.1, 0.0768)];
    let c = [None, None, None, Some((40.0, 40.8, 0.1356)), Some((41.6, 43.3, 0.1422))];
    match map {
        "map-a" => Some(Some(a[i])),
        "map-b" => Some(Some(b[i])),
        "map-c" => Some(c[i]),
        _ => None,
    }
}

/// One row of the study's table.
#[derive(Clone, Debug)]
pub struct Row {
    pub map: String,
    pub model: ModelKind,
    pub outcome: Outcome,
    pub ended_by: String,
    pub t_total: Option<f64>,
    /// E_control (3.1) [deg s].
    pub e_control_deg_s: f64,
    /// I_curvature (3.2) [s/m].
    pub i_curvature: f64,
    pub min_clearance: f64,
    pub min_tire_load: f64,
    pub steps: usize,
    pub fallbacks: usize,
    pub median_step_ms: f64,
    pub max_step_ms: f64,
    pub wall_s: f64,
    /// The run's directory, relative to the study's.
    pub dir: String,
}

impl Row {
    pub fn new(map: &str, model: ModelKind, res: &RunResult, dir: &str) -> Self {
        let s = &res.summary;
        Self {
            map: map.to_string(),
            model,
            outcome: s.outcome,
            ended_by: s.ended_by.to_string(),
            t_total: s.time_to_target,
            e_control_deg_s: s.control_effort.to_degrees(),
            i_curvature: s.curvature_integral,
            min_clearance: s.min_clearance,
            min_tire_load: s.min_tire_load,
            steps: s.mpc_steps,
            fallbacks: s.failsafe_count,
            median_step_ms: s.median_solve_ms,
            max_step_ms: s.max_solve_ms,
            wall_s: s.wall_time,
            dir: dir.to_string(),
        }
    }

    /// Success or a soft outcome: reached the target without touching anything.
    pub fn reached(&self) -> bool {
        matches!(self.outcome, Outcome::Success | Outcome::SoftCollision | Outcome::SoftLiftOff)
    }
}

fn outcome_name(o: Outcome) -> String {
    serde_json::to_value(o).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// `table.csv`: one line per run.
pub fn table_csv(rows: &[Row]) -> String {
    let mut s = String::from("map,model,outcome,ended_by,T_total [s],E_control [deg s],I_curvature [s/m],thesis T_total [s],thesis E_control [deg s],thesis I_curvature [s/m],min_clearance [m],min_tire_load [N],mpc_steps,fallback_steps,median_step [ms],max_step [ms],wall [s],dir\n");
    for r in rows {
        let th = thesis_metrics(&r.map, r.model);
        let (a, b, c) = match th {
            Some(Some((a, b, c))) => (a.to_string(), b.to_string(), c.to_string()),
            Some(None) => ("fail".into(), String::new(), String::new()),
            None => Default::default(),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:.3},{:.5},{a},{b},{c},{:.3},{:.0},{},{},{:.1},{:.1},{:.1},{}",
            r.map,
            r.model.name(),
            outcome_name(r.outcome),
            r.ended_by,
            r.t_total.map(|t| format!("{t:.2}")).unwrap_or_default(),
            r.e_control_deg_s,
            r.i_curvature,
            r.min_clearance,
            r.min_tire_load,
            r.steps,
            r.fallbacks,
            r.median_step_ms,
            r.max_step_ms,
            r.wall_s,
            r.dir
        );
    }
    s
}

/// `table.md`: per map, the models side by side with the thesis's values.
pub fn table_md(rows: &[Row]) -> String {
    let mut maps: Vec<&str> = Vec::new();
    for r in rows {
        if !maps.contains(&r.map.as_str()) {
            maps.push(&r.map);
        }
    }
    let mut s = String::new();
    for map in maps {
        let rs: Vec<&Row> = rows.iter().filter(|r| r.map == map).collect();
        let _ = writeln!(s, "### {map}\n");
        let _ = write!(s, "| | ");
        for r in &rs {
            let (v, t, l) = r.model.columns();
            let _ = write!(s, "{} ({v}, {t}, LT {l}) | ", r.model.name());
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "|---|{}", "---|".repeat(rs.len()));
        let line = |s: &mut String, name: &str, f: &dyn Fn(&Row) -> String| {
            let _ = write!(s, "| {name} | ");
            for r in &rs {
                let _ = write!(s, "{} | ", f(r));
            }
            let _ = writeln!(s);
        };
        let th = |r: &Row, k: usize| match thesis_metrics(&r.map, r.model) {
            Some(Some(v)) => format!("{}", [v.0, v.1, v.2][k]),
            Some(None) => "Fail".into(),
            None => "-".into(),
        };
        line(&mut s, "outcome", &|r| format!("{} ({})", outcome_name(r.outcome), r.ended_by));
        line(&mut s, "T_total [s]", &|r| {
            r.t_total.filter(|_| r.reached()).map(|t| format!("{t:.2}")).unwrap_or("Fail".into())
        });
        line(&mut s, "thesis T_total [s]", &|r| th(r, 0));
        line(&mut s, "E_control [deg s]", &|r| {
            if r.reached() {
                format!("{:.1}", r.e_control_deg_s)
            } else {
                "-".into()
            }
        });
        line(&mut s, "thesis E_control [deg s]", &|r| th(r, 1));
        line(&mut s, "I_curvature [s/m]", &|r| if r.reached() { format!("{:.4}", r.i_curvature) } else { "-".into() });
        line(&mut s, "thesis I_curvature [s/m]", &|r| th(r, 2));
        line(&mut s, "min body clearance [m]", &|r| format!("{:.2}", r.min_clearance));
        line(&mut s, "min tire load [N]", &|r| format!("{:.0}", r.min_tire_load));
        line(&mut s, "MPC steps / fall-backs", &|r| format!("{} / {}", r.steps, r.fallbacks));
        line(&mut s, "step median / max [ms]", &|r| format!("{:.0} / {:.0}", r.median_step_ms, r.max_step_ms));
        line(&mut s, "wall time [s]", &|r| format!("{:.1}", r.wall_s));
        let reached: Vec<f64> = rs.iter().filter(|r| r.reached()).filter_map(|r| r.t_total).collect();
        if reached.len() > 1 {
            let (lo, hi) = reached.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &t| (a.min(t), b.max(t)));
            let _ = writeln!(
                s,
                "\nT_total spread over the models that reached the target: {:.2} % ((max - min) / min).",
                100.0 * (hi - lo) / lo
            );
        }
        let _ = writeln!(s);
    }
    s
}

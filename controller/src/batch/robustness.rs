//! The robustness study of Ch. 7 on the batch runner: uncertain plants (the optimised
//! Latin-hypercube design, or the nominal plant and the worst cases S1-S6) x the formulations
//! MPC0-MPC4, or the state-measurement noise study of Sec. 7.3 (the nominal plant, MPC0,
//! N noise seeds). This file holds the study's definition (manifest, run list) and its tables,
//! computed from the run records alone, so merged shards give the same tables as one
//! unsharded study; the `agv` CLI executes the runs (`cli/robustness.rs`).

use super::{Record, RunSpec, Status};
use crate::ocp::robust::RobustKind;
use crate::robust::{lhd, ParamSet};
use anyhow::{ensure, Result};
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Which plants the study runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Plants {
    /// The optimised Latin-hypercube design of Sec. 7.2: `n` plants from `seed`
    /// ([`lhd::optimized`] with its default settings), or the samples of a design file.
    Lhd { n: usize, seed: u64, samples: Vec<Vec<f64>> },
    /// The named sets (S0, the nominal plant, and the worst cases of Tables 7.3-7.4).
    Named { names: Vec<String> },
    /// The nominal plant with state-measurement noise (Sec. 7.3), one run per noise seed
    /// `seed .. seed + n`.
    Noise { n: usize, seed: u64 },
}

/// The study's parameters: everything that fixes its runs (its manifest).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Study {
    pub plants: Plants,
    pub formulations: Vec<RobustKind>,
    /// The scenario (a built-in name or a file) every run drives.
    pub scenario: String,
    /// p_traj and p_load of the formulations.
    pub traj_set: ParamSet,
    pub load_set: ParamSet,
    /// The NLP solver of the OCPs.
    pub nlp_solver: crate::nlp::NlpSolverKind,
    /// Wall-time budget per OCP solve [s], if not the controller's default.
    pub solve_budget: Option<f64>,
    /// Wall-time budget per run [s].
    pub run_budget: f64,
    /// The prediction margin on F_z,threshold [N], if not the robust controller's default
    /// (0, the thesis's constraint).
    #[serde(default)]
    pub fz_margin: Option<f64>,
    /// The pedal feed-forward's acceleration (`agv run --feed-forward`).
    #[serde(default)]
    pub feed_forward: crate::sim::closed_loop::FeedForwardSource,
}

/// The manifest's `study` key.
pub const NAME: &str = "robustness";

/// One plant of the study: its label (`lhd-07`, `S2`, `noise-03`), its parameter set and,
/// for the noise study, the seed of its measurement noise.
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    pub label: String,
    pub set: ParamSet,
    pub noise_seed: Option<u64>,
}

impl Study {
    pub fn manifest(&self) -> serde_json::Value {
        serde_json::json!({ "study": NAME, "version": 1, "parameters": self })
    }

    /// The study of a manifest (`agv study merge`).
    pub fn from_manifest(v: &serde_json::Value) -> Result<Self> {
        ensure!(v.get("study").and_then(|s| s.as_str()) == Some(NAME), "not a {NAME} study");
        Ok(serde_json::from_value(v.get("parameters").cloned().unwrap_or_default())?)
    }

    /// The LHD plants of Sec. 7.2: `n` samples of the optimised design from `seed`.
    pub fn lhd_plants(n: usize, seed: u64) -> Result<Plants> {
        let d = lhd::optimized(n, 12, seed, &lhd::LhdSettings::default())?;
        Ok(Plants::Lhd { n, seed, samples: d.samples })
    }

    /// The plants in study order.
    pub fn plants(&self) -> Result<Vec<Plant>> {
        Ok(match &self.plants {
            Plants::Lhd { samples, .. } => samples
                .iter()
                .enumerate()
                .map(|(k, u)| {
                    Ok(Plant { label: format!("lhd-{k:02}"), set: ParamSet::from_sample(u)?, noise_seed: None })
                })
                .collect::<Result<_>>()?,
            Plants::Named { names } => names
                .iter()
                .map(|n| Ok(Plant { label: n.clone(), set: n.parse()?, noise_seed: None }))
                .collect::<Result<_>>()?,
            Plants::Noise { n, seed } => (0..*n)
                .map(|k| Plant {
                    label: format!("noise-{k:02}"),
                    set: ParamSet::NOMINAL,
                    noise_seed: Some(seed.wrapping_add(k as u64)),
                })
                .collect(),
        })
    }

    /// Run k: plant k / F, formulation k mod F (so a round-robin shard gets every
    /// formulation), named `<plant>-<formulation>`.
    pub fn runs(&self) -> Result<Vec<RunSpec>> {
        let plants = self.plants()?;
        let f = self.formulations.len();
        ensure!(f >= 1, "no formulation to run");
        let mut runs = Vec::with_capacity(plants.len() * f);
        for (p, plant) in plants.iter().enumerate() {
            for (j, kind) in self.formulations.iter().enumerate() {
                runs.push(RunSpec {
                    index: p * f + j,
                    id: format!("{}-{}", plant.label, kind.name()),
                    meta: serde_json::json!({
                        "plant": plant.label,
                        "factors": plant.set.factors,
                        "formulation": kind.name(),
                        "noise_seed": plant.noise_seed,
                    }),
                });
            }
        }
        Ok(runs)
    }

    /// The plant and the formulation of run `index`.
    pub fn run_of(&self, index: usize) -> Result<(Plant, RobustKind)> {
        let plants = self.plants()?;
        let f = self.formulations.len();
        let plant = plants.get(index / f.max(1)).cloned().ok_or_else(|| anyhow::anyhow!("no run {index}"))?;
        Ok((plant, self.formulations[index % f]))
    }
}

/// What a run records for the tables (the record's `data`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobustRun {
    pub plant: String,
    pub formulation: RobustKind,
    /// The closed loop's outcome (`success`, `wheel_lift_off`, ...), `None` over budget.
    pub outcome: Option<String>,
    /// The safety issues of Sec. 7.2, each judged on its own (a run may have several).
    pub issues: Issues,
    pub time_to_target: Option<f64>,
    /// Path length / T_total [m/s] (Table 7.7).
    pub average_speed: Option<f64>,
    /// Integral of |a_x| [m/s] and of |delta_f| [deg s] over the run (Table 7.7).
    pub acceleration_effort: f64,
    pub steering_effort_deg_s: f64,
    pub min_tire_load: f64,
    pub min_clearance: f64,
    pub heading_error_deg: Option<f64>,
    pub sim_time: f64,
    /// OCPs solved, their median and largest wall time [ms], the steps that fell back.
    pub ocp_count: usize,
    pub median_solve_ms: f64,
    pub max_solve_ms: f64,
    pub total_solve_ms: f64,
    pub failsafe_count: usize,
    pub mpc_steps: usize,
}

/// The safety issues and task incompletion of Sec. 7.2 and Table 7.6.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Issues {
    /// The body touched an obstacle.
    pub collision: bool,
    /// A tire load reached zero (the run is terminated).
    pub lift_off: bool,
    /// The body within the soft distance of an obstacle without touching it.
    pub soft_collision: bool,
    /// A tire load below F_z,threshold but above zero.
    pub soft_lift_off: bool,
    /// The target not reached, or reached with the heading 10 deg or more off.
    pub task_incomplete: bool,
}

impl Issues {
    pub fn any(&self) -> bool {
        self.collision || self.lift_off || self.soft_collision || self.soft_lift_off || self.task_incomplete
    }
}

/// An issue's row name in the tables and how to read it.
type IssueRow = (&'static str, fn(&Issues) -> bool);

const ISSUE_ROWS: [IssueRow; 5] = [
    ("collision", |i| i.collision),
    ("wheel lift-off", |i| i.lift_off),
    ("soft collision", |i| i.soft_collision),
    ("soft wheel lift-off", |i| i.soft_lift_off),
    ("task incompletion", |i| i.task_incomplete),
];

/// Table 7.6 / 7.8 of the thesis for the formulations it has (`None` for a plant set the
/// thesis did not run).
fn thesis_failures(plants: &Plants, kind: RobustKind) -> Option<usize> {
    let k = RobustKind::ALL.iter().position(|&x| x == kind)?;
    match plants {
        Plants::Lhd { n: 50, .. } => Some([12, 9, 40, 0, 0][k]),
        Plants::Named { names } if names.len() == 7 => Some([6, 3, 5, 2, 0][k]),
        Plants::Noise { n: 50, .. } if kind == RobustKind::Mpc0 => Some(0),
        _ => None,
    }
}

/// The study's tables as markdown, CSV and JSON (from the records' results alone, so a merge
/// of shards writes the same bytes as one unsharded study), and the solve statistics, which
/// hold wall times (`timing.md`).
pub struct Tables {
    pub md: String,
    pub csv: String,
    pub summary: serde_json::Value,
    pub timing: String,
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The tables from the records: issues and failures per formulation (Tables 7.6 / 7.8), the
/// task-completion metrics over the plants every formulation but MPC2 clears (Table 7.7),
/// every failed run with its issues; and the per-formulation solve statistics.
pub fn tables(study: &Study, records: &[Record]) -> Tables {
    let runs: Vec<(&Record, Option<RobustRun>)> =
        records.iter().map(|r| (r, serde_json::from_value::<RobustRun>(r.data.clone()).ok())).collect();
    let n_plants = study.plants().map(|p| p.len()).unwrap_or(0);
    let of = |k: RobustKind| -> Vec<&RobustRun> {
        runs.iter().filter_map(|(_, d)| d.as_ref()).filter(|d| d.formulation == k).collect()
    };
    let mut md = String::new();
    let mut csv = String::from("formulation,runs,collision,lift_off,soft_collision,soft_lift_off,task_incomplete,failures,over_budget_or_error,thesis_failures\n");
    let _ = writeln!(md, "# Robustness study (Ch. 7) on {}\n", study.scenario);
    let _ = writeln!(
        md,
        "{} plant(s) x {} formulation(s); {} of {} runs recorded.\n",
        n_plants,
        study.formulations.len(),
        records.len(),
        n_plants * study.formulations.len()
    );
    let _ = writeln!(md, "## Safety issues and failures per formulation (Tables 7.6 / 7.8)\n");
    let header: Vec<String> = study.formulations.iter().map(|k| k.name().to_uppercase()).collect();
    let _ = writeln!(md, "| | {} |", header.join(" | "));
    let _ = writeln!(md, "|---|{}", "---|".repeat(header.len()));
    let _ = writeln!(
        md,
        "| runs | {} |",
        study.formulations.iter().map(|&k| of(k).len().to_string()).collect::<Vec<_>>().join(" | ")
    );
    for (name, f) in ISSUE_ROWS {
        let cells: Vec<String> =
            study.formulations.iter().map(|&k| of(k).iter().filter(|d| f(&d.issues)).count().to_string()).collect();
        let _ = writeln!(md, "| {name} | {} |", cells.join(" | "));
    }
    let fails = |k: RobustKind| of(k).iter().filter(|d| d.issues.any()).count();
    let unfinished = |k: RobustKind| {
        runs.iter()
            .filter(|(r, d)| {
                r.meta.get("formulation").and_then(|v| v.as_str()) == Some(k.name())
                    && (r.status != Status::Done || d.is_none())
            })
            .count()
    };
    let _ = writeln!(
        md,
        "| **failures** | {} |",
        study.formulations.iter().map(|&k| format!("**{}**", fails(k))).collect::<Vec<_>>().join(" | ")
    );
    let _ = writeln!(
        md,
        "| thesis failures | {} |",
        study
            .formulations
            .iter()
            .map(|&k| thesis_failures(&study.plants, k).map_or("-".into(), |v| v.to_string()))
            .collect::<Vec<_>>()
            .join(" | ")
    );
    let _ = writeln!(
        md,
        "| over budget / error | {} |\n",
        study.formulations.iter().map(|&k| unfinished(k).to_string()).collect::<Vec<_>>().join(" | ")
    );
    for &k in &study.formulations {
        let r = of(k);
        let c = |f: fn(&Issues) -> bool| r.iter().filter(|d| f(&d.issues)).count();
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{}",
            k.name(),
            r.len(),
            c(ISSUE_ROWS[0].1),
            c(ISSUE_ROWS[1].1),
            c(ISSUE_ROWS[2].1),
            c(ISSUE_ROWS[3].1),
            c(ISSUE_ROWS[4].1),
            fails(k),
            unfinished(k),
            thesis_failures(&study.plants, k).map_or(String::new(), |v| v.to_string())
        );
    }
    // Table 7.7: the plants that MPC0 and every other formulation but MPC2 clear.
    let perf: Vec<RobustKind> = study.formulations.iter().copied().filter(|&k| k != RobustKind::Mpc2).collect();
    let clean_plants: Vec<String> = study
        .plants()
        .unwrap_or_default()
        .iter()
        .map(|p| p.label.clone())
        .filter(|label| perf.iter().all(|&k| of(k).iter().any(|d| &d.plant == label && !d.issues.any())))
        .collect();
    if perf.contains(&RobustKind::Mpc0) && perf.len() > 1 {
        let _ = writeln!(
            md,
            "## Task completion on the {} plant(s) that {} all clear (Table 7.7)\n",
            clean_plants.len(),
            perf.iter().map(|k| k.name().to_uppercase()).collect::<Vec<_>>().join(", ")
        );
        let _ = writeln!(md, "| | {} |", perf.iter().map(|k| k.name().to_uppercase()).collect::<Vec<_>>().join(" | "));
        let _ = writeln!(md, "|---|{}", "---|".repeat(perf.len()));
        let metric = |name: &str, f: fn(&RobustRun) -> Option<f64>| {
            let cells: Vec<String> = perf
                .iter()
                .map(|&k| {
                    let v: Vec<f64> =
                        of(k).iter().filter(|d| clean_plants.contains(&d.plant)).filter_map(|d| f(d)).collect();
                    mean(&v).map_or("-".into(), |m| format!("{m:.1}"))
                })
                .collect();
            format!("| {name} | {} |\n", cells.join(" | "))
        };
        md.push_str(&metric("time to target [s]", |d| d.time_to_target));
        md.push_str(&metric("average speed [m/s]", |d| d.average_speed));
        md.push_str(&metric("acceleration effort [m/s]", |d| Some(d.acceleration_effort)));
        md.push_str(&metric("steering effort [deg s]", |d| Some(d.steering_effort_deg_s)));
        md.push('\n');
        let _ = writeln!(md, "Thesis (38 plants): time 27.1 / 27.7 / 30.2 / 30.2 s, speed 20.8 / 20.1 / 18.6 / 18.6 m/s, acceleration effort 11.3 / 12.8 / 16.7 / 16.8, steering effort 29.4 / 27.1 / 29.0 / 29.3 for MPC0 / MPC1 / MPC3 / MPC4.\n");
    }
    let _ = writeln!(md, "## Failed runs\n");
    let _ = writeln!(md, "| run | outcome | issues | min tire load [N] | min clearance [m] | heading error [deg] |");
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    for (r, d) in &runs {
        match d {
            Some(d) if d.issues.any() || r.status != Status::Done => {
                let issues: Vec<&str> = ISSUE_ROWS.iter().filter(|(_, f)| f(&d.issues)).map(|(n, _)| *n).collect();
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {:.0} | {:.2} | {} |",
                    r.id,
                    d.outcome.as_deref().unwrap_or("over budget"),
                    issues.join(", "),
                    d.min_tire_load,
                    d.min_clearance,
                    d.heading_error_deg.map_or("-".into(), |h| format!("{h:.1}"))
                );
            }
            None => {
                let _ =
                    writeln!(md, "| {} | {:?} | {} | - | - | - |", r.id, r.status, r.message.as_deref().unwrap_or(""));
            }
            _ => {}
        }
    }
    let mut timing =
        String::from("# Solve statistics per formulation (wall times: they differ between runs and machines)\n\n");
    let _ = writeln!(timing, "| | runs | OCPs | median solve [ms] | largest solve [ms] | solve time per run [s] | fall-back steps | MPC steps |");
    let _ = writeln!(timing, "|---|---|---|---|---|---|---|---|");
    for &k in &study.formulations {
        let r = of(k);
        let mut med: Vec<f64> = r.iter().map(|d| d.median_solve_ms).collect();
        let max = r.iter().map(|d| d.max_solve_ms).fold(0.0, f64::max);
        let per_run = mean(&r.iter().map(|d| d.total_solve_ms * 1e-3).collect::<Vec<_>>()).unwrap_or(f64::NAN);
        let _ = writeln!(
            timing,
            "| {} | {} | {} | {:.1} | {:.0} | {:.1} | {} | {} |",
            k.name().to_uppercase(),
            r.len(),
            r.iter().map(|d| d.ocp_count).sum::<usize>(),
            median(&mut med),
            max,
            per_run,
            r.iter().map(|d| d.failsafe_count).sum::<usize>(),
            r.iter().map(|d| d.mpc_steps).sum::<usize>()
        );
    }
    let summary = serde_json::json!({
        "study": NAME,
        "scenario": study.scenario,
        "plants": n_plants,
        "records": records.len(),
        "formulations": study.formulations.iter().map(|&k| serde_json::json!({
            "formulation": k.name(),
            "runs": of(k).len(),
            "failures": fails(k),
            "thesis_failures": thesis_failures(&study.plants, k),
            "collision": of(k).iter().filter(|d| d.issues.collision).count(),
            "lift_off": of(k).iter().filter(|d| d.issues.lift_off).count(),
            "soft_collision": of(k).iter().filter(|d| d.issues.soft_collision).count(),
            "soft_lift_off": of(k).iter().filter(|d| d.issues.soft_lift_off).count(),
            "task_incomplete": of(k).iter().filter(|d| d.issues.task_incomplete).count(),
            "unfinished": unfinished(k),
        })).collect::<Vec<_>>(),
        "table_7_7_plants": clean_plants,
    });
    Tables { md, csv, summary, timing }
}

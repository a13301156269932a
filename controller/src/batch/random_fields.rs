//! The random-field study: N generated fields (field k from seed S + k), one closed-loop run
//! each, every failure classified by the full-knowledge oracle ([`crate::oracle`]) as "no
//! drivable path even with full knowledge" or "the controller's failure". This file holds the
//! study's definition (its manifest and run list) and its tables, computed from the run
//! records alone, so a merge of shards writes the same bytes as an unsharded study; the
//! `agv` CLI executes the runs (`cli/study.rs`).

use super::failure::{FailureAccount, Mechanism, PlanKind};
use super::{Record, RunSpec, Status};
use crate::control::ControllerKind;
use crate::nlp::NlpSolverKind;
use crate::oracle::Verdict;
use crate::scenario::random::FieldParams;
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// The study's parameters: everything that fixes its runs (its manifest).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Study {
    pub n: usize,
    /// Field k uses seed `seed + k`.
    pub seed: u64,
    pub controller: ControllerKind,
    /// Start speed (constant-speed: the speed) [m/s].
    pub speed: f64,
    pub lidar_range: f64,
    pub field: FieldParams,
    /// Wall-time budget per run [s].
    pub run_budget: f64,
    /// Wall-time budget per OCP solve [s], if not the controller's default.
    pub solve_budget: Option<f64>,
    /// The NLP solver of the OCPs. Studies written before it was a parameter ran the SQP
    /// and have no key for it, so the SQP is written as no key: their manifests still match.
    #[serde(default = "sqp", skip_serializing_if = "is_sqp")]
    pub nlp_solver: NlpSolverKind,
}

fn sqp() -> NlpSolverKind {
    NlpSolverKind::Sqp
}

fn is_sqp(s: &NlpSolverKind) -> bool {
    *s == NlpSolverKind::Sqp
}

/// The manifest's `study` key.
pub const NAME: &str = "random-fields";

impl Study {
    pub fn manifest(&self) -> serde_json::Value {
        serde_json::json!({ "study": NAME, "version": 1, "parameters": self })
    }

    /// The study of a manifest (`agv study merge`).
    pub fn from_manifest(v: &serde_json::Value) -> anyhow::Result<Self> {
        anyhow::ensure!(v.get("study").and_then(|s| s.as_str()) == Some(NAME), "not a {NAME} study");
        Ok(serde_json::from_value(v.get("parameters").cloned().unwrap_or_default())?)
    }

    pub fn seed_of(&self, k: usize) -> u64 {
        self.seed.wrapping_add(k as u64)
    }

    /// Run k: `field-<k>` with its seed.
    pub fn runs(&self) -> Vec<RunSpec> {
        (0..self.n)
            .map(|k| RunSpec { index: k, id: run_id(k), meta: serde_json::json!({ "seed": self.seed_of(k) }) })
            .collect()
    }
}

pub fn run_id(k: usize) -> String {
    format!("field-{k:05}")
}

/// What a run records for the tables (the record's `data`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FieldRun {
    pub seed: u64,
    /// Obstacles placed (walls not counted).
    pub obstacles: usize,
    /// The closed loop's outcome (`success`, `collision`, ...), or `None` over budget.
    pub outcome: Option<String>,
    pub ended_by: Option<String>,
    pub sim_time: f64,
    pub time_to_target: Option<f64>,
    pub min_clearance: Option<f64>,
    pub min_tire_load: Option<f64>,
    pub oracle: OracleSummary,
    /// What the run shows about its failure ([`super::failure::account`]); none for a success, an
    /// over-budget run and the records written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub account: Option<FailureAccount>,
}

/// The oracle's answers for a field, cached in the run directory (`oracle.json` has the
/// paths).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OracleSummary {
    /// The speed it searched at [m/s].
    pub speed: f64,
    /// A path without contact (collision, lift-off, task and time-out failures).
    pub contact: Verdict,
    /// A path keeping the soft distance (soft collisions).
    pub soft: Verdict,
}

/// The outcome rows of the table, in order, with their labels.
pub const OUTCOMES: [(&str, &str); 7] = [
    ("success", "success"),
    ("collision", "collision"),
    ("wheel_lift_off", "wheel lift-off"),
    ("soft_collision", "soft collision"),
    ("soft_lift_off", "soft lift-off"),
    ("task_incomplete", "task incomplete"),
    ("timeout", "time-out"),
];

/// A failure's class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Class {
    /// The oracle finds no path: no controller could have done it at this speed.
    NoDrivablePath,
    /// The oracle finds a path the controller did not.
    ControllerFailure,
    /// The oracle gave up (expansion limit).
    OracleUndecided,
}

impl Class {
    pub fn label(self) -> &'static str {
        match self {
            Self::NoDrivablePath => "no drivable path even with full knowledge",
            Self::ControllerFailure => "the controller's failure",
            Self::OracleUndecided => "oracle undecided",
        }
    }

    fn of(v: Verdict) -> Self {
        match v {
            Verdict::Path => Self::ControllerFailure,
            Verdict::NoPath => Self::NoDrivablePath,
            Verdict::Undecided => Self::OracleUndecided,
        }
    }
}

/// The class of a failed run: by the oracle with the soft distance for a soft collision,
/// by the contact oracle otherwise; `None` for a success.
pub fn classify(r: &FieldRun) -> Option<Class> {
    match r.outcome.as_deref() {
        Some("success") => None,
        Some("soft_collision") => Some(Class::of(r.oracle.soft)),
        _ => Some(Class::of(r.oracle.contact)),
    }
}

/// The three files of the study's tables.
pub struct Tables {
    pub md: String,
    pub csv: String,
    pub summary: serde_json::Value,
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}")).unwrap_or_default()
}

/// The account's CSV cells: mechanism, event time and speed, fall-back steps, steps, at the
/// steering limit, the margin oracle's verdict.
fn account_cells(a: &FailureAccount) -> String {
    format!(
        "{},{:.2},{:.2},{},{},{},{},{},{},{},{},{},{},{}",
        a.mechanism.key(),
        a.t,
        a.speed,
        a.fallback_steps,
        a.steps,
        a.reduced_margin,
        a.rest_of_plan,
        a.braking,
        opt(a.least_margin, 2),
        a.steering_at_limit,
        a.margin_path.map(verdict_name).unwrap_or_default(),
        opt(a.old_plans_from, 2),
        opt(a.last_escape, 2),
        a.last_escape_plan.map(PlanKind::label).unwrap_or_default()
    )
}

fn verdict_name(v: Verdict) -> &'static str {
    match v {
        Verdict::Path => "path",
        Verdict::NoPath => "no_path",
        Verdict::Undecided => "undecided",
    }
}

/// The tables of `records` (complete runs, in run order) of `study`. Deterministic: no wall
/// time, no path; numbers at fixed precision.
pub fn tables(study: &Study, records: &[Record]) -> Tables {
    let parsed: Vec<(&Record, Option<FieldRun>)> =
        records.iter().map(|r| (r, serde_json::from_value::<FieldRun>(r.data.clone()).ok())).collect();
    let mut csv = String::from(
        "run,seed,status,outcome,ended_by,sim_time [s],time_to_target [s],min_clearance [m],min_tire_load [N],\
         obstacles,oracle_speed [m/s],oracle_contact,oracle_soft,class,mechanism,event_t [s],event_speed [m/s],\
         fallback_steps,steps,reduced_margin_steps,rest_of_plan_steps,braking_steps,least_margin [m],steering_at_limit,oracle_margin,old_plans_from [s],last_escape [s],last_escape_plan\n",
    );
    let mut counts = vec![[0usize; 4]; OUTCOMES.len()];
    let (mut over, mut panicked, mut errors) = (0, 0, 0);
    let mut oracle_counts = [[0usize; 3]; 2];
    let mut failures = Vec::new();
    // Failures per mechanism and class (failure::Mechanism::ALL x Class).
    let mut mechanisms = [[0usize; 3]; Mechanism::ALL.len()];
    // Constant-speed collisions asked for their last escape: (plan kind there, none if no
    // step had one; class; time from there to the contact).
    let mut last_escapes: Vec<(Option<PlanKind>, usize, Option<f64>)> = Vec::new();
    for (rec, run) in &parsed {
        let seed = rec.meta.get("seed").and_then(|s| s.as_u64()).unwrap_or_default();
        let status = match rec.status {
            Status::Done => "done",
            Status::OverBudget => "over_budget",
            Status::Panicked => "panicked",
            Status::Error => "error",
        };
        match rec.status {
            Status::OverBudget => over += 1,
            Status::Panicked => panicked += 1,
            Status::Error => errors += 1,
            Status::Done => {}
        }
        let Some(run) = run else {
            let _ = writeln!(csv, "{},{seed},{status}{}", rec.id, ",".repeat(25));
            continue;
        };
        for (i, v) in [run.oracle.contact, run.oracle.soft].into_iter().enumerate() {
            oracle_counts[i][v as usize] += 1;
        }
        let class = classify(run).filter(|_| rec.status == Status::Done);
        if rec.status == Status::Done {
            if let Some(row) = OUTCOMES.iter().position(|(k, _)| Some(*k) == run.outcome.as_deref()) {
                counts[row][0] += 1;
                if let Some(c) = class {
                    counts[row][1 + c as usize] += 1;
                }
            }
        }
        if let Some(c) = class {
            failures.push(serde_json::json!({
                "run": rec.id, "seed": seed, "outcome": run.outcome, "ended_by": run.ended_by,
                "sim_time": run.sim_time, "min_clearance": run.min_clearance, "class": c,
                "account": run.account,
            }));
            if let Some(a) = &run.account {
                let m = Mechanism::ALL.iter().position(|&m| m == a.mechanism).unwrap_or(0);
                mechanisms[m][c as usize] += 1;
                if run.outcome.as_deref() == Some("collision") && study.controller == ControllerKind::ConstantSpeed {
                    last_escapes.push((a.last_escape_plan, c as usize, a.last_escape.map(|t0| a.t - t0)));
                }
            }
        }
        let acc = run.account.as_ref().filter(|_| class.is_some());
        let _ = writeln!(
            csv,
            "{},{seed},{status},{},{},{:.2},{},{},{},{},{},{},{},{},{}",
            rec.id,
            run.outcome.as_deref().unwrap_or(""),
            run.ended_by.as_deref().unwrap_or(""),
            run.sim_time,
            opt(run.time_to_target, 2),
            opt(run.min_clearance, 3),
            opt(run.min_tire_load, 0),
            run.obstacles,
            run.oracle.speed,
            verdict_name(run.oracle.contact),
            verdict_name(run.oracle.soft),
            class
                .map(|c| serde_json::to_value(c).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default())
                .unwrap_or_default(),
            acc.map(account_cells).unwrap_or_else(|| ",,,,,,,,,,,,,".into())
        );
    }
    let expected: Vec<String> = (0..study.n).map(run_id).collect();
    let missing: Vec<&String> = expected.iter().filter(|id| !records.iter().any(|r| &r.id == *id)).collect();
    let controller = match study.controller {
        ControllerKind::ConstantSpeed => format!("the constant-speed NLMPC at {} m/s", study.speed),
        ControllerKind::VariableSpeed => format!("the variable-speed NLMPC from {} m/s", study.speed),
        other => other.name().to_string(),
    };
    let f = &study.field;
    let mut md = format!(
        "# Random fields: {controller}\n\n{} fields, seeds {} to {} (field k: seed {} + k); {} m x {} m corridor{}, \
         {} obstacles of {}-{} m; R_LIDAR {} m; {} s wall-time budget per run.\n\n",
        study.n,
        study.seed,
        study.seed_of(study.n.saturating_sub(1)),
        study.seed,
        f.length,
        f.width,
        if f.walls { " between walls" } else { "" },
        f.obstacles,
        f.size_min,
        f.size_max,
        study.lidar_range,
        study.run_budget
    );
    if !missing.is_empty() {
        let _ =
            writeln!(md, "**Incomplete: {} of {} runs missing** (first: {}).\n", missing.len(), study.n, missing[0]);
    }
    md.push_str("| outcome | runs | no drivable path even with full knowledge | the controller's failure | oracle undecided |\n");
    md.push_str("|---|---:|---:|---:|---:|\n");
    for ((_, label), c) in OUTCOMES.iter().zip(&counts) {
        if *label == "success" {
            let _ = writeln!(md, "| {label} | {} | | | |", c[0]);
        } else {
            let _ = writeln!(md, "| {label} | {} | {} | {} | {} |", c[0], c[1], c[2], c[3]);
        }
    }
    let _ = writeln!(md, "| over the wall-time budget | {over} | | | |");
    let _ = writeln!(md, "| panicked | {panicked} | | | |");
    let _ = writeln!(md, "| error | {errors} | | | |");
    let _ = writeln!(md, "| **total** | {} | | | |\n", records.len());
    let speed = parsed.iter().find_map(|(_, r)| r.as_ref().map(|r| r.oracle.speed)).unwrap_or(study.speed);
    let _ = writeln!(
        md,
        "Oracle at {speed} m/s over all fields: without contact {} path, {} no path, {} undecided; \
         keeping the soft distance {} path, {} no path, {} undecided.\n",
        oracle_counts[0][0],
        oracle_counts[0][1],
        oracle_counts[0][2],
        oracle_counts[1][0],
        oracle_counts[1][1],
        oracle_counts[1][2]
    );
    if !failures.is_empty() {
        if mechanisms.iter().flatten().any(|&n| n > 0) {
            md.push_str(
                "## Why, from the runs\n\nEach failure's mechanism, read from its run (`failure::account`: the MPC's \
                 fall-back steps in the 2.5 s before the event (plans with a reduced margin, least-violation plans, the rest of the previous plan), the steering there, and for contact failures the \
                 oracle asked for a way that keeps the planning margin):\n\n",
            );
            md.push_str("| mechanism | failures | no drivable path | the controller's failure | oracle undecided |\n");
            md.push_str("|---|---:|---:|---:|---:|\n");
            for (m, c) in Mechanism::ALL.iter().zip(&mechanisms) {
                if c.iter().sum::<usize>() > 0 {
                    let _ = writeln!(
                        md,
                        "| {} | {} | {} | {} | {} |",
                        m.label(),
                        c.iter().sum::<usize>(),
                        c[0],
                        c[1],
                        c[2]
                    );
                }
            }
            md.push('\n');
        }
        if !last_escapes.is_empty() {
            md.push_str(
                "Constant-speed collisions: the contact oracle from the plant's state at each MPC step before the \
                 contact, latest first; the last step from which a way still existed, and what the controller \
                 planned there.\n\n\
                 | plan at the last step with a way out | collisions | no drivable path | the controller's failure \
                 | time from there to contact, median (range) [s] |\n|---|---:|---:|---:|---|\n",
            );
            let kinds = [Some(PlanKind::FullMargin), Some(PlanKind::ReducedMargin), Some(PlanKind::OldPlan), None];
            for kind in kinds {
                let rows: Vec<_> = last_escapes.iter().filter(|r| r.0 == kind).collect();
                if rows.is_empty() {
                    continue;
                }
                let mut dt: Vec<f64> = rows.iter().filter_map(|r| r.2).collect();
                dt.sort_by(f64::total_cmp);
                let span = match (dt.first(), dt.last()) {
                    (Some(lo), Some(hi)) => format!("{:.2} ({lo:.2}-{hi:.2})", dt[dt.len() / 2]),
                    _ => String::new(),
                };
                let n = |c: usize| rows.iter().filter(|r| r.1 == c).count();
                let label = kind.map_or("none found", PlanKind::label);
                let _ = writeln!(md, "| {label} | {} | {} | {} | {span} |", rows.len(), n(0), n(1));
            }
            md.push('\n');
        }
        md.push_str(
            "## Failures\n\nEvent: first contact (collision), least body clearance (soft collision), least wheel load \
             (lift-offs), closest approach to the target (task incomplete), the end (time-out). Fall-back steps: of \
             the MPC steps in the 2.5 s before it; least l_SM: of their reduced-margin plans. Margin way: the oracle's answer for a way keeping l_SM less the \
             body's half-width. Last way out: the time from the last MPC step from whose state the contact oracle \
             still found a way to the contact, and that step's plan (constant-speed collisions).\n\n\
             | run | seed | outcome | ended by | t [s] | min body clearance [m] | class | event t [s] | speed [m/s] \
             | fall-back steps | least l_SM [m] | at steering limit | margin way | last way out [s before] | mechanism |\n",
        );
        md.push_str("|---|---:|---|---|---:|---:|---|---:|---:|---:|---:|---|---|---|---|\n");
        for (rec, run) in &parsed {
            let Some(run) = run else { continue };
            let Some(c) = classify(run).filter(|_| rec.status == Status::Done) else { continue };
            let a = run.account.as_ref();
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                rec.id,
                run.seed,
                run.outcome.as_deref().unwrap_or("").replace('_', " "),
                run.ended_by.as_deref().unwrap_or(""),
                run.sim_time,
                opt(run.min_clearance, 3),
                c.label(),
                opt(a.map(|a| a.t), 2),
                opt(a.map(|a| a.speed), 1),
                a.map(|a| format!("{} of {}", a.fallback_steps, a.steps)).unwrap_or_default(),
                opt(a.and_then(|a| a.least_margin), 2),
                a.map(|a| if a.steering_at_limit { "yes" } else { "no" }).unwrap_or_default(),
                a.and_then(|a| a.margin_path).map(verdict_name).unwrap_or_default().replace('_', " "),
                a.and_then(|a| Some(format!("{:.2} ({})", a.t - a.last_escape?, a.last_escape_plan?.label())))
                    .unwrap_or_default(),
                a.map(|a| a.mechanism.label()).unwrap_or_default()
            );
        }
        md.push('\n');
    }
    let outcome_counts: serde_json::Map<String, serde_json::Value> = OUTCOMES
        .iter()
        .zip(&counts)
        .map(|((k, _), c)| {
            (
                k.to_string(),
                serde_json::json!({ "runs": c[0], "no_drivable_path": c[1], "controller_failure": c[2], "oracle_undecided": c[3] }),
            )
        })
        .collect();
    let summary = serde_json::json!({
        "study": study.manifest(),
        "runs": records.len(),
        "missing": missing,
        "outcomes": outcome_counts,
        "over_budget": over,
        "panicked": panicked,
        "error": errors,
        "oracle": { "speed": speed, "contact": oracle_counts[0], "soft": oracle_counts[1], "order": ["path", "no_path", "undecided"] },
        "failures": failures,
        "mechanisms": Mechanism::ALL.iter().zip(&mechanisms).map(|(m, c)| serde_json::json!({
            "mechanism": m.key(), "no_drivable_path": c[0], "controller_failure": c[1], "oracle_undecided": c[2],
        })).collect::<Vec<_>>(),
    });
    Tables { md, csv, summary }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(k: usize, status: Status, outcome: Option<&str>, contact: Verdict, soft: Verdict) -> Record {
        let run = FieldRun {
            seed: 10 + k as u64,
            obstacles: 10,
            outcome: outcome.map(String::from),
            ended_by: outcome.map(|_| "target reached".into()),
            sim_time: 17.0,
            time_to_target: Some(17.0),
            min_clearance: Some(1.0),
            min_tire_load: Some(3000.0),
            oracle: OracleSummary { speed: 15.0, contact, soft },
            account: None,
        };
        Record {
            index: k,
            id: run_id(k),
            status,
            message: None,
            meta: serde_json::json!({ "seed": 10 + k }),
            data: serde_json::to_value(run).unwrap(),
            wall_time: k as f64,
        }
    }

    #[test]
    fn random_fields_tables_count_and_classify_each_failure() {
        let study = Study {
            n: 6,
            seed: 10,
            controller: ControllerKind::ConstantSpeed,
            speed: 15.0,
            lidar_range: 100.0,
            field: FieldParams::default(),
            run_budget: 60.0,
            solve_budget: None,
            nlp_solver: NlpSolverKind::Ipm,
        };
        let records = vec![
            rec(0, Status::Done, Some("success"), Verdict::Path, Verdict::Path),
            rec(1, Status::Done, Some("collision"), Verdict::NoPath, Verdict::NoPath),
            rec(2, Status::Done, Some("collision"), Verdict::Path, Verdict::NoPath),
            // A soft collision is judged by the oracle that keeps the soft distance.
            rec(3, Status::Done, Some("soft_collision"), Verdict::Path, Verdict::NoPath),
            rec(4, Status::OverBudget, None, Verdict::Path, Verdict::Path),
        ];
        // Run 2 with its account: contact after three fall-back steps, a way with the margin existed.
        let mut records = records;
        records[2].data["account"] = serde_json::to_value(FailureAccount {
            t: 12.34,
            x: 1.0,
            y: 150.0,
            speed: 15.0,
            steering_deg: 2.0,
            steering_at_limit: false,
            steps: 6,
            fallback_steps: 3,
            reduced_margin: 1,
            least_violation: 0,
            rest_of_plan: 2,
            braking: 0,
            last_full_plan: Some(10.5),
            target_distance: None,
            margin_path: Some(Verdict::Path),
            mechanism: Mechanism::ReducedMarginMarginPathExisted,
            least_margin: Some(1.4),
            old_plan_at_event: false,
            old_plans_from: None,
            last_escape: Some(10.5),
            last_escape_plan: Some(PlanKind::FullMargin),
        })
        .unwrap();
        let t = tables(&study, &records);
        let why = format!("| {} | 1 | 0 | 1 | 0 |", Mechanism::ReducedMarginMarginPathExisted.label());
        assert!(t.md.contains(&why), "{}", t.md);
        assert!(t.md.contains("| 12.34 | 15.0 | 3 of 6 | 1.40 | no | path | 1.84 (full margin) |"), "{}", t.md);
        assert!(t.md.contains("| full margin | 1 | 0 | 1 | 1.84 (1.84-1.84) |"), "{}", t.md);
        // Every CSV line has the header's columns.
        let cols = t.csv.lines().next().unwrap().split(',').count();
        assert!(t.csv.lines().all(|l| l.split(',').count() == cols), "{}", t.csv);
        assert!(
            t.csv.contains(
                ",reduced_margin_margin_path_existed,12.34,15.00,3,6,1,2,0,1.40,false,path,,10.50,full margin\n"
            ),
            "{}",
            t.csv
        );
        assert!(t.md.contains("| collision | 2 | 1 | 1 | 0 |"), "{}", t.md);
        assert!(t.md.contains("| soft collision | 1 | 1 | 0 | 0 |"), "{}", t.md);
        assert!(t.md.contains("| over the wall-time budget | 1 |"), "{}", t.md);
        assert!(t.md.contains("1 of 6 runs missing"), "{}", t.md);
        assert_eq!(t.summary["failures"].as_array().unwrap().len(), 3);
        assert_eq!(t.summary["missing"][0], "field-00005");
        assert_eq!(t.csv.lines().count(), 1 + records.len());
        // Wall times do not reach the tables.
        let mut slower = records.clone();
        slower.iter_mut().for_each(|r| r.wall_time += 100.0);
        assert_eq!(tables(&study, &slower).md, t.md);
        assert_eq!(Study::from_manifest(&study.manifest()).unwrap(), study);
    }

    #[test]
    fn a_manifest_written_before_the_solver_was_a_parameter_is_an_sqp_study() {
        let ipm = Study {
            n: 3,
            seed: 1,
            controller: ControllerKind::ConstantSpeed,
            speed: 15.0,
            lidar_range: 100.0,
            field: FieldParams::default(),
            run_budget: 900.0,
            solve_budget: Some(30.0),
            nlp_solver: NlpSolverKind::Ipm,
        };
        let sqp = Study { nlp_solver: NlpSolverKind::Sqp, ..ipm.clone() };
        assert_eq!(ipm.manifest()["parameters"]["nlp_solver"], "ipm");
        // The SQP is written as no key, as the older manifests have it, so they still match.
        let mut old = sqp.manifest();
        assert!(old["parameters"].get("nlp_solver").is_none());
        old["parameters"].as_object_mut().unwrap().remove("nlp_solver");
        assert_eq!(Study::from_manifest(&old).unwrap(), sqp);
        assert_ne!(ipm.manifest(), sqp.manifest());
    }
}

//! `agv study robustness` as a process (issue 22 items 4-6): a small study (two plants, two
//! formulations, a short field) records the formulation and the plant's parameter set in every
//! run's summary.json; two shards merged by `agv study merge` give the unsharded study's tables
//! byte for byte (and the same figures); the noise study perturbs the measured pose. Needs the plant FMU
//! (scripts/build-fmu.sh).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn plant_fmu() -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(p.is_file(), "{} is missing: build it with scripts/build-fmu.sh", p.display());
    p.to_str().unwrap().to_owned()
}

/// A short field for the robust controller: one block 90 m ahead, the target 200 m ahead.
const FIELD: &str = r#"
name = "short-robust"
controller = "robust"
low_level = "pedal"
[start]
x = 0.0
y = 0.0
psi_deg = 90.0
speed = 20.0
[target]
x = 0.0
y = 200.0
psi_deg = 90.0
[lidar]
range = 100.0
resolution_deg = 1.0
noise = 0.1
seed = 1
[params]
safety_margin = 3.0
partition = "convex"
speed_mode = "variable"
execution = 0.5
[[obstacles]]
rect = [-15.0, 90.0, 5.0, 100.0]
"#;

fn agv(args: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_agv"));
    c.args(args);
    for k in ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN", "JOB_COMPLETION_INDEX"] {
        c.env_remove(k);
    }
    c.output().expect("agv runs")
}

fn ok(o: &Output) {
    assert!(o.status.success(), "agv failed ({}): {}", o.status, String::from_utf8_lossy(&o.stderr));
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn study(scenario: &Path, out: &Path, extra: &[&str]) -> Output {
    let fmu = plant_fmu();
    let mut a = vec![
        "-q",
        "study",
        "robustness",
        "--plants",
        "worst-cases",
        "--sets",
        "S0,S2",
        "--formulations",
        "mpc0,mpc3",
        "--scenario",
        scenario.to_str().unwrap(),
        "--solve-budget",
        "10",
        "--jobs",
        "2",
        "--fmu",
        &fmu,
        "--out",
        out.to_str().unwrap(),
    ];
    a.extend_from_slice(extra);
    agv(&a)
}

#[test]
fn robustness_study_records_its_runs_and_two_shards_merge_to_the_unsharded_tables() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("short.toml");
    std::fs::write(&scenario, FIELD).unwrap();
    let whole = dir.path().join("whole");
    ok(&study(&scenario, &whole, &[]));
    // Every run directory is an `agv run` directory naming its formulation and plant.
    for (id, formulation, plant_params) in
        [("S0-mpc0", "mpc0", 0), ("S0-mpc3", "mpc3", 0), ("S2-mpc0", "mpc0", 12), ("S2-mpc3", "mpc3", 12)]
    {
        let s: serde_json::Value = serde_json::from_str(&read(&whole.join(id).join("summary.json"))).unwrap();
        assert_eq!(s["controller"], formulation, "{id}");
        assert_eq!(s["plant_params"].as_array().unwrap().len(), plant_params, "{id}");
        for f in ["time_series.csv", "scenario.json", "plans.json", "solves.csv"] {
            assert!(whole.join(id).join(f).is_file(), "{id}/{f}");
        }
    }
    let md = read(&whole.join("table.md"));
    assert!(md.contains("| | MPC0 | MPC3 |") && md.contains("| runs | 2 | 2 |"), "{md}");
    // Two shards, merged.
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    ok(&study(&scenario, &a, &["--shard", "0/2"]));
    ok(&study(&scenario, &b, &["--shard", "1/2"]));
    assert!(!a.join("table.md").exists(), "a shard writes no tables");
    let merged = dir.path().join("merged");
    ok(&agv(&["-q", "study", "merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out", merged.to_str().unwrap()]));
    // The figures (Figs. 7.14-7.16) too: one per formulation, drawn from the runs' files.
    for f in ["table.md", "table.csv", "summary.json", "figure-mpc0.svg", "figure-mpc3.svg"] {
        assert_eq!(read(&merged.join(f)), read(&whole.join(f)), "{f}");
    }
    let fig = read(&whole.join("figure-mpc3.svg"));
    assert!(fig.contains("MPC3 on ") && fig.contains(": 2 runs, ") && fig.contains("F_z,threshold"), "{fig}");
    assert!(whole.join("figure-mpc3.png").is_file());
}

#[test]
fn noise_study_perturbs_the_measured_pose_and_is_deterministic_per_seed() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("short.toml");
    std::fs::write(&scenario, FIELD).unwrap();
    let fmu = plant_fmu();
    let run = |out: &Path| {
        let args = [
            "-q",
            "study",
            "robustness",
            "--plants",
            "noise",
            "--n",
            "1",
            "--seed",
            "5",
            "--scenario",
            scenario.to_str().unwrap(),
            "--solve-budget",
            "10",
            "--fmu",
            &fmu,
            "--out",
            out.to_str().unwrap(),
        ];
        ok(&agv(&args));
        read(&out.join("noise-00-mpc0").join("time_series.csv"))
    };
    let (a, b) = (run(&dir.path().join("a")), run(&dir.path().join("b")));
    // The plant's path is the same for the same noise seed (wall times are not in the file).
    assert_eq!(a, b);
    // And differs from the exact-measurement run of the same plant and formulation.
    let exact = dir.path().join("exact");
    ok(&agv(&[
        "-q",
        "run",
        "--scenario",
        scenario.to_str().unwrap(),
        "--formulation",
        "mpc0",
        "--nlp-solver",
        "ipm",
        "--solve-budget",
        "10",
        "--fmu",
        &fmu,
        "-o",
        exact.to_str().unwrap(),
    ]));
    assert_ne!(read(&exact.join("time_series.csv")), a);
}

/// `DriverSettings::sqp_rescue` with `--nlp-solver ipm`: on the S1 plant, MPC4 reaches the
/// step at 13.0 s (the second block entering the LIDAR range) where the interior point ends
/// every OCP without a plan (off: "no OCP solved", the fail-safe); with the SQP solving that
/// step's OCPs again the step has a plan and its SQP solves are recorded as `sqp_rescue`. The
/// robust controller's default, `ipm-sqp` (the SQP on every OCP the interior point leaves
/// unsolved), has a plan at every step too. The solve budget is lifted so the run does not
/// depend on the load.
#[test]
fn the_sqp_solves_a_step_the_interior_point_leaves_without_a_plan() {
    let fmu = plant_fmu();
    let dir = tempfile::tempdir().unwrap();
    let run = |solver: &str, rescue: &str| {
        let out = dir.path().join(format!("{solver}-{rescue}"));
        let o = agv(&[
            "-q",
            "run",
            "--fmu",
            &fmu,
            "--scenario",
            "ch7",
            "--formulation",
            "mpc4",
            "--plant-set",
            "S1",
            "--time-limit",
            "14",
            "--solve-budget",
            "30",
            "--nlp-solver",
            solver,
            "--sqp-rescue",
            rescue,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(out.join("summary.json").is_file(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: serde_json::Value = serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
        let plans: serde_json::Value = serde_json::from_str(&read(&out.join("plans.json"))).unwrap();
        let unplanned = plans
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["failsafe"].as_str().is_some_and(|f| f.starts_with("no OCP solved")))
            .count();
        let solves = read(&out.join("solves.csv"));
        let rescued: Vec<&str> = solves.lines().filter(|l| l.ends_with(",sqp_rescue")).collect();
        (summary["sqp_rescues"].as_u64().unwrap(), unplanned, rescued.iter().any(|l| l.contains(",Converged,")))
    };
    let (n_off, unplanned_off, _) = run("ipm", "off");
    assert_eq!(n_off, 0);
    assert!(unplanned_off >= 1, "the interior point alone leaves a step without a plan");
    let (n_on, unplanned_on, converged) = run("ipm", "on");
    assert!(n_on > 0 && converged, "{n_on} SQP solves, one converged: {converged}");
    assert_eq!(unplanned_on, 0);
    let (n_chain, unplanned_chain, _) = run("ipm-sqp", "off");
    assert_eq!((n_chain, unplanned_chain), (0, 0), "ipm-sqp leaves no step without a plan");
}

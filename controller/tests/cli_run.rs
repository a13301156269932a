//! `agv run` and `agv scan` as a process (issue 16, items 4-9): one exit code per outcome,
//! every setting refused outside its range before anything runs (no panic, no unbounded
//! run), the scenario geometry checked at load, and `scan` with a pose inside an obstacle,
//! JSON-only standard output and the same terminal-region fall-back as `run`. The closed-loop
//! cases need the plant FMU (scripts/build-fmu.sh).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn agv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_agv")).args(args).output().expect("agv runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn plant_fmu() -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(p.is_file(), "{} is missing: build it with scripts/build-fmu.sh", p.display());
    p.to_str().unwrap().to_owned()
}

/// A scenario file: start at the origin heading +y at `speed`, the target straight ahead at
/// `target_y`, then `extra` TOML (a target heading, `[lidar]`, obstacles).
fn scenario(dir: &Path, name: &str, speed: f64, target_y: f64, extra: &str) -> String {
    let text = format!(
        "name = \"{name}\"\n[start]\nx = 0.0\ny = 0.0\npsi_deg = 90.0\nspeed = {speed:?}\n[target]\nx = 0.0\ny = {target_y:?}\n{extra}"
    );
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_owned()
}

fn summary_outcome(out: &Path) -> String {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    v["outcome"].as_str().unwrap().to_owned()
}

#[test]
fn run_exits_with_the_code_of_its_outcome() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = plant_fmu();
    let short = scenario(dir.path(), "short", 20.0, 60.0, "");
    // A wall across the path 15 m ahead at 20 m/s: no steering avoids it.
    let wall = scenario(dir.path(), "wall", 20.0, 80.0, "[[obstacles]]\nrect = [-50.0, 15.0, 50.0, 20.0]\n");
    // The target reached heading +y where it asks for +x.
    let heading = scenario(dir.path(), "heading", 20.0, 60.0, "psi_deg = 0.0\n");
    // A block 1.8 m right of the straight path: the body's side passes 0.72 m from it, inside
    // the soft distance 0.8 l_SM - 1.08 m = 1.32 m, without touching.
    let side = scenario(dir.path(), "side", 20.0, 60.0, "[[obstacles]]\nrect = [1.8, 10.0, 10.0, 40.0]\n");
    let cases: [(&str, &[&str], i32, &str); 5] = [
        (&short, &[], 0, "success"),
        (&wall, &["--fallback-margins", ""], 3, "collision"),
        (&side, &["--fallback-margins", ""], 5, "soft_collision"),
        (&heading, &[], 7, "task_incomplete"),
        (&short, &["--time-limit", "0.5"], 8, "timeout"),
    ];
    for (k, (file, extra, code, outcome)) in cases.iter().enumerate() {
        let out = dir.path().join(format!("out{k}"));
        let mut args = vec!["run", "--scenario", file, "--fmu", &fmu, "-o", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let r = agv(&args);
        assert_eq!(r.status.code(), Some(*code), "{args:?}: {}", stderr(&r));
        // The results are written whatever the outcome, and agree with the code.
        assert_eq!(summary_outcome(&out), *outcome, "{args:?}");
    }
    // The help documents every code.
    let help = String::from_utf8_lossy(&agv(&["run", "--help"]).stdout).into_owned();
    for line in [
        "0  success",
        "1  error",
        "2  usage error",
        "3  collision",
        "4  wheel lift-off",
        "5  soft collision",
        "6  soft lift-off",
        "7  task incomplete",
        "8  time-out",
    ] {
        assert!(help.contains(line), "{line:?} not in agv run --help");
    }
}

#[test]
fn run_refuses_settings_out_of_range_before_opening_the_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let speed0 = scenario(dir.path(), "speed0", 0.0, 200.0, "");
    let range_file = scenario(dir.path(), "range", 15.0, 200.0, "[lidar]\nrange = 1e9\n");
    let far = scenario(dir.path(), "far", 15.0, 1e15, "");
    let far_inside = scenario(dir.path(), "far-inside", 15.0, 9000.0, "");
    let margin = scenario(dir.path(), "margin", 15.0, 200.0, "[params]\nsafety_margin = 60.0\n");
    let margin12 = scenario(dir.path(), "margin12", 15.0, 200.0, "[params]\nsafety_margin = 12.0\n");
    let nan_heading = scenario(dir.path(), "nan-heading", 15.0, 200.0, "psi_deg = nan\n");
    // A missing FMU: every case must fail on its setting, before the FMU is needed.
    let cases: Vec<(Vec<&str>, &str)> = vec![
        // Item 5: panics before.
        (vec!["--speed", "0"], "--speed 0: must be in [5, 40] m/s"),
        (vec!["--speed", "1e-300"], "--speed 1e-300: must be in [5, 40] m/s"),
        (vec!["--lidar-range", "nan"], "--lidar-range NaN: must be in [20, 500] m"),
        (vec!["--lidar-range", "inf"], "--lidar-range inf: must be in [20, 500] m"),
        (vec!["--scenario", &speed0], "start.speed 0: must be in [5, 40] m/s"),
        // Item 6: unbounded memory before.
        (vec!["--lidar-range", "1e9"], "--lidar-range 1e9: must be in [20, 500] m"),
        (vec!["--lidar-range", "1e6"], "--lidar-range 1000000: must be in [20, 500] m"),
        (vec!["--scenario", &range_file], "lidar.range 1e9: must be in [20, 500] m"),
        (vec!["--scenario", &far], "target.y 1e15: must be in [-10000, 10000] m"),
        (vec!["--scenario", &far_inside], "the target is 9000 m from the start: at most 5000 m"),
        (vec!["--time-limit", "2e14"], "--time-limit 2e14: must be in (0, 3600] s"),
        // Item 7: accepted but meaningless before.
        (vec!["--lidar-range", "0"], "--lidar-range 0: must be in [20, 500] m"),
        (vec!["--lidar-range=-10"], "--lidar-range -10: must be in [20, 500] m"),
        (vec!["--time-limit", "nan"], "--time-limit NaN: must be in (0, 3600] s"),
        (vec!["--time-limit", "0"], "--time-limit 0: must be in (0, 3600] s"),
        (vec!["--target-box", "50"], "--target-box 50: must be in (0, 5] m, inside the acceptance box sigma = 5 m"),
        (vec!["--target-box", "nan"], "--target-box NaN"),
        (vec!["--horizon-max", "inf"], "--horizon-max inf: must be in [0.5, 100] s"),
        (vec!["--horizon-max", "0"], "--horizon-max 0"),
        (vec!["--horizon-min", "nan"], "--horizon-min NaN: must be in (0, T_p,max = 5.000] s"),
        (vec!["--horizon-min", "6"], "--horizon-min 6"),
        (vec!["--execution", "inf"], "--execution inf: must be in [0.01, T_p,max = 5.000] s"),
        (vec!["--execution", "nan"], "--execution NaN"),
        (vec!["--solve-budget", "nan"], "--solve-budget NaN: must be a positive number"),
        (vec!["--solve-budget=-1"], "--solve-budget -1"),
        (vec!["--least-violation-max", "inf"], "--least-violation-max inf: must be a finite number >= 0 m"),
        (vec!["--w-heading-box", "nan"], "--w-heading-box NaN"),
        (vec!["--weights", "1,inf,0.1,1e-4"], "--weights w_cf inf"),
        (vec!["--weights", "1,10,-0.1,1e-4"], "--weights w_delta -0.1"),
        (vec!["--fallback-margins", "2,nan"], "--fallback-margins NaN"),
        (vec!["--scenario", &margin], "params.safety_margin 60: must be below half the LIDAR range (50 m)"),
        // The file's l_SM against the flag's range.
        (vec!["--scenario", &margin12, "--lidar-range", "20"], "l_SM 12: must be below half the LIDAR range (10 m)"),
        (vec!["--scenario", &nan_heading], "target.psi_deg NaN"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["run", "--fmu", "/nonexistent.fmu", "-o", "/nonexistent/out"];
        args.extend(extra.iter().copied());
        let r = agv(&args);
        let e = stderr(&r);
        assert_eq!(r.status.code(), Some(1), "{args:?}: {e}");
        assert!(e.starts_with("error: ") && e.contains(needle), "{args:?}: {needle:?} not in {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
    // In range, the settings pass and the missing FMU is the error.
    let r = agv(&["run", "--fmu", "/nonexistent.fmu", "--speed", "40", "--lidar-range", "20", "--target-box", "5"]);
    assert!(stderr(&r).contains("cannot open the plant FMU /nonexistent.fmu"), "{}", stderr(&r));
}

#[test]
fn run_at_the_largest_lidar_range_and_lowest_speed_stays_bounded() {
    // T_p,max = 500 m / 5 m/s = 100 s, the longest horizon the checks allow: two seconds of it
    // finish (before: 1e6 m grew without end).
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let fmu = plant_fmu();
    let args = [
        "run",
        "--fmu",
        &fmu,
        "--speed",
        "5",
        "--lidar-range",
        "500",
        "--time-limit",
        "2",
        "-o",
        out.to_str().unwrap(),
    ];
    let r = agv(&args);
    assert_eq!(r.status.code(), Some(8), "time-out: {}", stderr(&r));
    assert_eq!(summary_outcome(&out), "timeout");
}

#[test]
fn scenario_geometry_is_refused_at_load_with_the_obstacle_and_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let block = "[[obstacles]]\nrect = [-5.0, 50.0, 5.0, 60.0]\n";
    let cases = [
        (
            "collinear",
            format!("{block}[[obstacles]]\npolygon = [[-5.0, 80.0], [0.0, 80.0], [5.0, 80.0]]\n"),
            "obstacle 2: zero area: its vertices are collinear",
        ),
        (
            "bowtie",
            "[[obstacles]]\npolygon = [[-5.0, 50.0], [5.0, 60.0], [5.0, 50.0], [-5.0, 60.0]]\n".to_string(),
            "obstacle 1: self-intersecting: edges 1 and 3 cross",
        ),
        (
            "flat",
            "[[obstacles]]\nrect = [-5.0, 50.0, 5.0, 50.0]\n".to_string(),
            "needs x_max > x_min and y_max > y_min",
        ),
        (
            "thin",
            "[[obstacles]]\nrect = [-5.0, 50.0, 5.0, 50.000000000001]\n".to_string(),
            "obstacle 1: vertices 2 and 3 coincide",
        ),
        (
            "closed",
            "[[obstacles]]\npolygon = [[-5.0, 50.0], [5.0, 50.0], [5.0, 60.0], [-5.0, 50.0]]\n".to_string(),
            "obstacle 1: vertices 4 and 1 coincide",
        ),
        (
            "start-inside",
            format!("{block}[[obstacles]]\nrect = [-5.0, -3.0, 5.0, 3.0]\n"),
            "puts the vehicle body (4.57 m x 2.16 m, centred on the wheelbase behind the front centre) on obstacle 2",
        ),
        (
            "start-close",
            "[[obstacles]]\nrect = [0.5, -3.0, 5.0, 3.0]\n".to_string(),
            "on obstacle 1: a collision at t = 0",
        ),
        ("body", "[[obstacles]]\nrect = [-0.5, -4.0, 0.5, -2.0]\n".to_string(), "puts the vehicle body"),
        (
            "target-inside",
            "[[obstacles]]\nrect = [-5.0, 190.0, 5.0, 210.0]\n".to_string(),
            "the target (0, 200) is inside obstacle 1",
        ),
    ];
    for (name, extra, needle) in cases {
        let file = scenario(dir.path(), name, 15.0, 200.0, &extra);
        for cmd in ["run", "scan"] {
            let r = agv(&[cmd, "--scenario", &file, "--fmu", "/nonexistent.fmu"][..if cmd == "run" { 5 } else { 3 }]);
            let e = stderr(&r);
            assert_eq!(r.status.code(), Some(1), "{cmd} {name}: {e}");
            assert!(e.contains("invalid scenario") && e.contains(needle), "{cmd} {name}: {needle:?} not in {e}");
        }
    }
    // A start inside the safety margin (1.5 m from a block, l_SM = 3 m) loads, with a warning.
    let file = scenario(dir.path(), "in-margin", 15.0, 200.0, "[[obstacles]]\nrect = [1.5, -3.0, 5.0, 3.0]\n");
    let r = agv(&["scan", "--scenario", &file]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains("inside the safety margin l_SM = 3 m"), "{}", stderr(&r));
}

#[test]
fn scan_refuses_a_pose_in_an_obstacle_and_prints_only_json_with_json_to_stdout() {
    // ch5-tc1's first block covers (0, 110).
    let r = agv(&["scan", "--scenario", "ch5-tc1", "--pose", "0,110,90"]);
    assert_eq!(r.status.code(), Some(1));
    assert!(stderr(&r).contains("the pose (0, 110) is inside obstacle 1"), "{}", stderr(&r));

    for quiet in [false, true] {
        let mut args = vec!["scan", "--scenario", "ch5-tc2", "--json", "-"];
        if quiet {
            args.insert(0, "-q");
        }
        let r = agv(&args);
        assert!(r.status.success(), "{}", stderr(&r));
        let v: serde_json::Value = serde_json::from_slice(&r.stdout).expect("standard output is JSON only");
        assert_eq!(v["scenario"], "ch5-tc2");
        // The summary went to standard error, or nowhere with -q.
        assert_eq!(stderr(&r).contains("sequence(s)"), !quiet, "{}", stderr(&r));
    }
    // Without --json - the summary stays on standard output.
    let r = agv(&["scan", "--scenario", "ch5-tc2"]);
    assert!(String::from_utf8_lossy(&r.stdout).contains("sequence(s)"));
}

#[test]
fn scan_reports_the_sequences_run_plans_with_in_an_empty_field() {
    // Constant-speed terminal regions give no sequence in an empty field at 10 m/s, and at
    // 15 m/s with 150 m or more (with the plant's steering limit, 4.66 deg at 15 m/s, the
    // extreme trajectories still reach the opening at 130 m); `run` then plans to every
    // opening, and `scan` says so.
    let dir = tempfile::tempdir().unwrap();
    let cases = [(10.0, 100.0), (15.0, 150.0), (15.0, 200.0)];
    for (speed, range) in cases {
        let file = scenario(dir.path(), "empty", speed, 200.0, &format!("[lidar]\nrange = {range:?}\n"));
        let r = agv(&["-q", "scan", "--scenario", &file, "--json", "-"]);
        assert!(r.status.success(), "{}", stderr(&r));
        let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
        let n = v["sequences"].as_array().unwrap().len();
        assert!(n >= 1, "{speed} m/s, {range} m: {n} sequences");
        assert_eq!(v["terminal_fell_back"], true, "{speed} m/s, {range} m");
    }
    // Where the constant-speed regions do give sequences, no fall-back.
    let r = agv(&["-q", "scan", "--scenario", "ch5-tc1", "--json", "-"]);
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(!v["sequences"].as_array().unwrap().is_empty());
    assert_eq!(v["terminal_fell_back"], false);
}

/// The variable-speed controller (Ch. 6): a start speed outside [U_min, U_max] = [5, 29] m/s
/// and flags of the other controller are clear errors before the FMU is opened; a start
/// inside an obstacle's safety margin runs, with its infeasible steps recorded as fail-safe
/// steps, and so does a solve budget no OCP can meet.
#[test]
fn variable_speed_refuses_bad_settings_and_records_fail_safe_steps() {
    let dir = tempfile::tempdir().unwrap();
    let fast = scenario(dir.path(), "fast", 32.0, 300.0, "controller = \"variable-speed\"\n");
    let fast = {
        // `controller` must precede the tables: rewrite with it first.
        let text = std::fs::read_to_string(&fast).unwrap().replace("controller = \"variable-speed\"\n", "");
        std::fs::write(&fast, format!("controller = \"variable-speed\"\n{text}")).unwrap();
        fast
    };
    for (args, want) in [
        (vec!["--scenario", fast.as_str()], "start speed 32: must be in [5, 29] m/s"),
        (vec!["--scenario", "ch6-tc1", "--speed", "30"], "start speed 30: must be in [5, 29] m/s"),
        (vec!["--scenario", "ch6-tc1", "--u-threshold", "40"], "--u-threshold 40: must be in [5, 29] m/s"),
        (vec!["--scenario", "ch6-tc1", "--weights", "1,1,1,1"], "--weights is a setting of the constant-speed"),
        (vec!["--scenario", "ch5-tc1", "--u-threshold", "20"], "--u-threshold is a setting of the variable-speed"),
    ] {
        let mut a = vec!["run", "--fmu", "/nonexistent.fmu"];
        a.extend(args.iter());
        let o = agv(&a);
        assert_eq!(o.status.code(), Some(1), "{a:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{a:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{a:?}: {}", stderr(&o));
    }
    // A block 2 m ahead of the front, inside l_SM = 3 m: with the SQP the OCPs are infeasible
    // at first; the steps fall back and say so, and the run ends normally. (The interior point
    // solves the one-region OCP, whose rows the start state relaxes; the truck hits the block
    // either way, 0.2 s ahead at 10 m/s.)
    let tight = {
        let p = dir.path().join("tight.toml");
        std::fs::write(
            &p,
            "name = \"tight\"\ncontroller = \"variable-speed\"\nlow_level = \"pedal\"\n[start]\nx = 0.0\ny = 0.0\npsi_deg = 90.0\nspeed = 10.0\n\
             [target]\nx = 0.0\ny = 200.0\n[[obstacles]]\nrect = [-1.0, 2.0, 6.0, 6.0]\n",
        )
        .unwrap();
        p.to_str().unwrap().to_owned()
    };
    let fmu = plant_fmu();
    for (name, args) in [
        ("tight", vec!["--scenario", tight.as_str(), "--time-limit", "3", "--nlp-solver", "sqp"]),
        ("budget", vec!["--scenario", "ch6-tc1", "--time-limit", "2", "--solve-budget", "1e-6"]),
    ] {
        let out = dir.path().join(name);
        let mut a = vec!["run", "--fmu", fmu.as_str(), "--out", out.to_str().unwrap()];
        a.extend(args.iter());
        let o = agv(&a);
        assert!(!stderr(&o).contains("panicked"), "{name}: {}", stderr(&o));
        assert!(matches!(o.status.code(), Some(0 | 3..=8)), "{name}: exit {:?}: {}", o.status.code(), stderr(&o));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        assert!(s["failsafe_count"].as_u64().unwrap() >= 1, "{name}: {s}");
        let plans = std::fs::read_to_string(out.join("plans.json")).unwrap();
        assert!(
            plans.contains("rest of the previous plan") || plans.contains("steering held") || plans.contains("l_SM"),
            "{name}"
        );
    }
}

//! The batch runner as a process (issue 22 item 6, issue 23 item 3): `agv study random-fields`
//! interrupted by SIGINT resumes and writes the same tables as an uninterrupted study; two
//! shards (one from `--shard`, one from the Slurm array variables) merged by `agv study merge`
//! equal the unsharded study byte for byte; a half-written (temporary) run directory is never
//! counted; a run over its wall-time budget is recorded as such. Tiny fields (80 m, two
//! obstacles) and a 10 s solve budget, so every run is short and does not depend on the load.
//! Needs the plant FMU (scripts/build-fmu.sh).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const N: usize = 6;

fn plant_fmu() -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(p.is_file(), "{} is missing: build it with scripts/build-fmu.sh", p.display());
    p.to_str().unwrap().to_owned()
}

/// The study's command line into `out`, with `extra` flags.
fn study_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = [
        "-q",
        "study",
        "random-fields",
        "--n",
        &N.to_string(),
        "--seed",
        "11",
        "--length",
        "80",
        "--obstacles",
        "2",
        "--clear-start",
        "30",
        "--clear-target",
        "10",
        "--solve-budget",
        "10",
        "--jobs",
        "2",
        "--fmu",
        &plant_fmu(),
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

fn agv(args: &[String], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_agv"));
    c.args(args);
    for k in ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN", "JOB_COMPLETION_INDEX"] {
        c.env_remove(k);
    }
    c.envs(env.iter().copied());
    c.output().expect("agv runs")
}

fn ok(o: &Output) {
    assert!(o.status.success(), "agv failed ({}): {}", o.status, String::from_utf8_lossy(&o.stderr));
}

/// The complete run directories of `out` (names without the leading dot, with a record).
fn complete(out: &Path) -> Vec<String> {
    let Ok(rd) = std::fs::read_dir(out) else { return Vec::new() };
    let mut v: Vec<String> = rd
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("record.json").is_file())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The three table files of a study directory.
fn tables(out: &Path) -> [String; 3] {
    ["table.md", "table.csv", "summary.json"].map(|f| read(&out.join(f)))
}

/// The uninterrupted, unsharded study, run once for all tests.
fn baseline() -> &'static (tempfile::TempDir, [String; 3]) {
    static B: OnceLock<(tempfile::TempDir, [String; 3])> = OnceLock::new();
    B.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("whole");
        ok(&agv(&study_args(&out, &[]), &[]));
        assert_eq!(complete(&out).len(), N);
        let t = tables(&out);
        (dir, t)
    })
}

#[test]
fn batch_study_interrupted_by_sigint_resumes_to_the_same_tables() {
    let (_, whole) = baseline();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("interrupted");
    let mut args = study_args(&out, &[]);
    let j = args.iter().position(|a| a == "--jobs").unwrap();
    args[j + 1] = "1".into();
    let mut child = Command::new(env!("CARGO_BIN_EXE_agv"))
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("agv starts");
    // Interrupt once the first run is complete (a second is then in flight).
    let t0 = Instant::now();
    while complete(&out).is_empty() {
        assert!(child.try_wait().unwrap().is_none(), "the study ended before its first run was complete");
        assert!(t0.elapsed() < Duration::from_secs(300), "no run complete within 300 s");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    assert!(Command::new("kill").args(["-s", "INT", &child.id().to_string()]).status().unwrap().success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "SIGINT ends the study with 128 + 2");
    let done = complete(&out);
    assert!(!done.is_empty() && done.len() < N, "interrupted part-way: {done:?}");
    assert!(!out.join("table.md").exists(), "no tables from an interrupted study");
    // Resumed: the complete runs are kept, the rest run, the tables are the uninterrupted ones.
    let o = agv(&study_args(&out, &[]), &[]);
    ok(&o);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains(&format!("{} done before", done.len())), "{said}");
    assert_eq!(complete(&out).len(), N);
    assert_eq!(&tables(&out), whole);
}

#[test]
fn batch_two_shards_merged_equal_the_unsharded_study() {
    let (_, whole) = baseline();
    let dir = tempfile::tempdir().unwrap();
    let (a, b, merged) = (dir.path().join("shard0"), dir.path().join("shard1"), dir.path().join("merged"));
    ok(&agv(&study_args(&a, &["--shard", "0/2"]), &[]));
    // The second shard's index and count from a Slurm job array (ids 1..2 here).
    ok(&agv(
        &study_args(&b, &[]),
        &[("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_COUNT", "2")],
    ));
    assert_eq!(complete(&a), ["field-00000", "field-00002", "field-00004"]);
    assert_eq!(complete(&b), ["field-00001", "field-00003", "field-00005"]);
    assert!(!a.join("table.md").exists(), "a shard writes no tables");
    let args = |v: &[&Path]| {
        let mut x = vec!["-q".to_string(), "study".into(), "merge".into()];
        x.extend(v.iter().map(|p| p.to_str().unwrap().to_string()));
        x.extend(["--out".to_string(), merged.to_str().unwrap().to_string()]);
        x
    };
    ok(&agv(&args(&[&a, &b]), &[]));
    assert_eq!(&tables(&merged), whole);
    let loc = read(&merged.join("locations.csv"));
    assert_eq!(loc.lines().count(), 1 + N, "{loc}");
    // One shard alone is incomplete: merge says so (exit 9) and the table lists it.
    let o = agv(&args(&[&a]), &[]);
    assert_eq!(o.status.code(), Some(9));
    assert!(read(&merged.join("table.md")).contains("3 of 6 runs missing"));
}

#[test]
fn batch_half_written_run_is_never_counted_and_runs_again() {
    let (base, whole) = baseline();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("copy");
    std::fs::create_dir_all(&out).unwrap();
    let src = base.path().join("whole");
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_owned();
        if p.is_dir() {
            std::fs::create_dir_all(out.join(&name)).unwrap();
            for f in std::fs::read_dir(&p).unwrap() {
                let f = f.unwrap().path();
                std::fs::copy(&f, out.join(&name).join(f.file_name().unwrap())).unwrap();
            }
        } else if name == "study.json" {
            std::fs::copy(&p, out.join(&name)).unwrap();
        }
    }
    // Run 3 as an interrupted attempt leaves it: a temporary with a half-written record.
    std::fs::rename(out.join("field-00003"), out.join(".tmp-field-00003")).unwrap();
    std::fs::write(out.join(".tmp-field-00003/record.json"), "{\"index\": 3, \"id\": \"fie").unwrap();
    let o = agv(&["-q".into(), "study".into(), "merge".into(), out.to_str().unwrap().into()], &[]);
    assert_eq!(o.status.code(), Some(9), "the temporary is not a run");
    let md = read(&out.join("table.md"));
    assert!(md.contains("1 of 6 runs missing") && md.contains("| **total** | 5 |"), "{md}");
    // The study again: only run 3 runs, the temporary is gone, the tables are the whole ones.
    let o = agv(&study_args(&out, &[]), &[]);
    ok(&o);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("1 run(s) of shard 0/1") && said.contains("5 done before, 1 unfinished removed"), "{said}");
    assert!(!out.join(".tmp-field-00003").exists());
    assert_eq!(&tables(&out), whole);
}

#[test]
fn batch_run_over_its_wall_time_budget_is_recorded_not_a_hang() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("budget");
    // 20 ms: far less than any closed-loop run takes (a short run now ends in about 0.3 s).
    let mut args = study_args(&out, &["--run-budget", "0.02"]);
    let n = args.iter().position(|a| a == "--n").unwrap();
    args[n + 1] = "1".into();
    let t0 = Instant::now();
    ok(&agv(&args, &[]));
    assert!(t0.elapsed() < Duration::from_secs(60));
    let md = read(&out.join("table.md"));
    assert!(md.contains("| over the wall-time budget | 1 |") && md.contains("| **total** | 1 |"), "{md}");
    let rec: serde_json::Value = serde_json::from_str(&read(&out.join("field-00000/record.json"))).unwrap();
    assert_eq!(rec["status"], "over_budget");
    // Resuming a finished study changes nothing.
    ok(&agv(&args, &[]));
    assert_eq!(read(&out.join("table.md")), md);
}

//! Extracted FMUs are removed when `agv` is ended by SIGTERM or SIGINT (issue 16, item 12),
//! for `agv fmu simulate` (the minimal C FMU) and `agv run` (the plant FMU), and the exit
//! status is 128 + the signal number. Each run gets its own TMPDIR, so "no `fmu-*` left"
//! is exact.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The extraction directories below `tmp`.
fn extracted(tmp: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(tmp)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("fmu-")))
        .collect()
}

/// Start `agv args` with TMPDIR = `tmp` and wait until it has extracted its FMU.
fn start(tmp: &Path, args: &[&str]) -> Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_agv"))
        .args(args)
        .env("TMPDIR", tmp)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("agv starts");
    let t0 = Instant::now();
    while extracted(tmp).is_empty() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("agv {args:?} ended ({status}) before extracting its FMU");
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "agv {args:?} did not extract its FMU within 60 s");
        std::thread::sleep(Duration::from_millis(5));
    }
    child
}

/// Send `signal` (a name for kill -s), wait for the exit and return its code.
fn signal_and_wait(child: &mut Child, signal: &str) -> Option<i32> {
    let ok = Command::new("kill").args(["-s", signal, &child.id().to_string()]).status().expect("kill runs");
    assert!(ok.success(), "kill -s {signal} failed");
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status.code();
        }
        if t0.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("agv did not exit within 30 s of SIG{signal}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn check(args: &[&str], settle: Duration) {
    for (signal, code) in [("TERM", 143), ("INT", 130)] {
        let tmp = tempfile::tempdir().unwrap();
        let mut child = start(tmp.path(), args);
        assert_eq!(extracted(tmp.path()).len(), 1);
        std::thread::sleep(settle);
        assert!(child.try_wait().unwrap().is_none(), "agv {args:?} ended before the signal: not a long run");
        assert_eq!(signal_and_wait(&mut child, signal), Some(code), "exit status after SIG{signal}");
        assert_eq!(extracted(tmp.path()), Vec::<PathBuf>::new(), "SIG{signal} left the extracted FMU behind");
    }
}

#[test]
fn fmu_simulate_removes_its_extracted_fmu_on_sigterm_and_sigint() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::build_fmu(dir.path(), "mini", &[]);
    let out = dir.path().join("out.csv");
    // 1e9 steps: far longer than the test waits.
    let args = ["fmu", "simulate", fmu.to_str().unwrap(), "--stop-time", "1e6", "--step", "0.001"];
    check(&[&args[..], &["-o", out.to_str().unwrap()]].concat(), Duration::from_millis(100));
}

#[test]
fn agv_run_removes_its_extracted_fmu_on_sigterm_and_sigint() {
    let fmu = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(
        fmu.is_file(),
        "{} is missing: build it with scripts/build-fmu.sh (the test script does this)",
        fmu.display()
    );
    let out = tempfile::tempdir().unwrap();
    // Ch. 6 test case 3 (about 3x real time, several seconds): ch5-tc1 with the interior point
    // can end within the half second the test waits.
    let args = ["run", "--scenario", "ch6-tc3", "--fmu", fmu.to_str().unwrap(), "-o", out.path().to_str().unwrap()];
    check(&args, Duration::from_millis(500));
}

//! Benchmark (not a test): the real-time factors of issue 19, the closed loop with everything
//! included (plant FMU, LIDAR, perception, every OCP, the low-level controller), set up from
//! `agv run`'s own flags (`RunArgs::from_flags`, `cli::run::setup`), as many threads as cores, the 1 s
//! per-solve budget; only the result files and plots are not written. Chapter 5 test cases
//! 1-3 and Chapter 6 test case 2, LIDAR seeds 1-5, the default solver (the interior point)
//! and the SQP run side by side (one after the other for each seed, so both see the same
//! load); the machine's load average is printed before and after.
//!
//! Goals: test case 1 at 20 m/s at least 50x real time, the others at least 10x.
//!
//! Run: scripts/build-fmu.sh && cargo bench -p agv-tests --bench realtime [-- SEEDS]

use agv::cli::run::{setup, RunArgs, Setup};
use agv::fmu::Fmu;
use agv::sim::closed_loop;
use common::{load_average, median};
use std::path::PathBuf;

mod common;

/// A case: name, `agv run` flags, the real-time goal.
const CASES: [(&str, &str, f64); 4] = [
    ("ch5 tc1 20 m/s", "--scenario ch5-tc1 --speed 20 --lidar-range 100", 50.0),
    ("ch5 tc2 20 m/s", "--scenario ch5-tc2 --speed 20", 10.0),
    ("ch5 tc3 15 m/s", "--scenario ch5-tc3 --speed 15 --horizon-max 3.0 --execution 0.3", 10.0),
    ("ch6 tc2", "--scenario ch6-tc2 --controller variable-speed", 10.0),
];
const SOLVERS: [&str; 2] = ["ipm", "sqp"];

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    let fmu = Fmu::open(&path).unwrap_or_else(|e| panic!("{}: {e}; run scripts/build-fmu.sh first", path.display()));
    let seeds: Vec<u64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let seeds = if seeds.is_empty() { vec![1, 2, 3, 4, 5] } else { seeds };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("realtime: seeds {seeds:?}, {cores} cores, load average before: {}", load_average());
    let mut rows = Vec::new();
    for (name, flags, goal) in CASES {
        // (solver, outcome letters, real-time factors)
        let mut per: Vec<(&str, Vec<String>, Vec<f64>)> =
            SOLVERS.iter().map(|&s| (s, Vec::new(), Vec::new())).collect();
        for &seed in &seeds {
            for (solver, outcomes, factors) in per.iter_mut() {
                let mut argv: Vec<String> = flags.split_whitespace().map(String::from).collect();
                argv.extend(["--nlp-solver".into(), solver.to_string(), "--lidar-seed".into(), seed.to_string()]);
                let args = RunArgs::from_flags(&argv).expect("agv run flags");
                let Setup::Mpc(cfg, mut controller) = setup(&args).expect("set-up") else { panic!("an NLMPC case") };
                let r = closed_loop::run(&fmu, &cfg, controller.as_mut()).expect("closed loop");
                let s = &r.summary;
                println!(
                    "{name}, {solver}, seed {seed}: {:?}, sim {:.2} s, wall {:.3} s, {:.1}x real time, {} OCPs, {} iterations",
                    s.outcome, s.sim_time, s.wall_time, s.real_time_factor, s.ocp_count, s.ocp_iterations
                );
                outcomes.push(format!("{:?}", s.outcome));
                factors.push(s.real_time_factor);
            }
        }
        for (solver, outcomes, factors) in per {
            rows.push((name, solver, outcomes.join(", "), factors, goal));
        }
    }
    println!("load average after: {}", load_average());
    println!("| case | solver | outcomes | x real time per seed | median | goal |");
    println!("|---|---|---|---|---|---|");
    for (name, solver, outcomes, factors, goal) in rows {
        let m = median(factors.clone());
        let per: Vec<String> = factors.iter().map(|f| format!("{f:.1}")).collect();
        // The goal is the default solver's (the first); the others run beside it for the ratio.
        let verdict = match (solver == SOLVERS[0], m >= goal) {
            (true, true) => format!("{goal:.0}x met"),
            (true, false) => format!("{goal:.0}x NOT met"),
            (false, _) => "-".into(),
        };
        println!("| {name} | {solver} | {outcomes} | {} | {m:.1} | {verdict} |", per.join(", "));
    }
}

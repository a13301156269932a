//! Benchmark (not a test): Chapter 5 test case 1 at 20 m/s with R_LIDAR = 100 m, the whole
//! closed loop (plant FMU, LIDAR, perception, every OCP, speed hold), as the CLI runs it
//! (with the 1 s per-solve budget). Reports the real-time factor (simulated / wall time);
//! goal >= 10. The thesis's MATLAB was 10x slower than real time.
//!
//! The SQP and the interior-point solver (the default, with the MPC's adaptive barrier
//! update, and with the monotone one) run side by side, and both warm started from the
//! previous step's plan (`DriverSettings::warm_start`).
//!
//! Run: scripts/build-fmu.sh && cargo bench -p agv-tests --bench closed_loop

use agv::characterize::Limits;
use agv::fmu::Fmu;
use agv::mpc::constant_speed;
use agv::nlp::{MuStrategy, NlpSolverKind};
use agv::scenario::Scenario;
use agv::sim::closed_loop::{self, RunConfig};
use std::path::PathBuf;

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    let fmu = Fmu::open(&path).unwrap_or_else(|e| panic!("{}: {e}; run scripts/build-fmu.sh first", path.display()));
    let runs = 3;
    let mut rtf = Vec::new();
    // The SQP on one and on all threads, and the interior-point solver (the default) on all, with
    // its two barrier updates.
    let configs = [
        (1usize, NlpSolverKind::Sqp, MuStrategy::Adaptive, false),
        (0, NlpSolverKind::Sqp, MuStrategy::Adaptive, false),
        (0, NlpSolverKind::Sqp, MuStrategy::Adaptive, true),
        (0, NlpSolverKind::Ipm, MuStrategy::Adaptive, false),
        (0, NlpSolverKind::Ipm, MuStrategy::Adaptive, true),
        (0, NlpSolverKind::Ipm, MuStrategy::Monotone, false),
    ];
    let label = |threads: usize, nlp: NlpSolverKind, mu: MuStrategy, warm: bool| {
        let threads = if threads == 0 { "all".to_string() } else { threads.to_string() };
        let start = if warm { "warm" } else { "cold" };
        match nlp {
            NlpSolverKind::Sqp => format!("{nlp:?} {start}, {threads} thread(s)"),
            _ => format!("{nlp:?} ({mu:?} barrier) {start}, {threads} thread(s)"),
        }
    };
    for (k, &(threads, nlp, mu, warm)) in configs.iter().enumerate() {
        for _ in 0..runs {
            let limits = Limits::default_hmmwv();
            let cfg = RunConfig::new(Scenario::load("ch5-tc1").unwrap(), Some(20.0), Some(100.0), &limits);
            let mut mpc = constant_speed::Config::for_scenario(&cfg.scenario, 20.0, 100.0, &limits);
            mpc.driver.threads = threads;
            mpc.driver.nlp.solver = nlp;
            mpc.driver.nlp.ipm.mu_strategy = mu;
            mpc.driver.warm_start = warm;
            let r = closed_loop::run(&fmu, &cfg, &mut mpc.controller(&cfg.scenario, cfg.lidar_range)).unwrap();
            let s = &r.summary;
            println!("{}: {:?}, sim {:.2} s, wall {:.2} s, real-time factor {:.1}, {} OCPs, {} iterations, median {:.1} ms, p95 {:.1} ms, max {:.1} ms",
                label(threads, nlp, mu, warm), s.outcome, s.sim_time, s.wall_time, s.real_time_factor, s.ocp_count, s.ocp_iterations, s.median_solve_ms, s.p95_solve_ms, s.max_solve_ms);
            rtf.push((k, s.real_time_factor));
        }
    }
    for (k, &(threads, nlp, mu, warm)) in configs.iter().enumerate() {
        let mut v: Vec<f64> = rtf.iter().filter(|r| r.0 == k).map(|r| r.1).collect();
        v.sort_by(f64::total_cmp);
        println!(
            "closed_loop ch5-tc1 20 m/s: median real-time factor {:.1} ({})",
            v[v.len() / 2],
            label(threads, nlp, mu, warm)
        );
    }
}

//! Benchmark (not a test): Chapter 6 test case 2 with the variable-speed NLMPC, the whole
//! closed loop (plant FMU in pedal mode, LIDAR, perception, every OCP, PI speed controller),
//! as the CLI runs it (1 s per-solve budget), with the SQP and with the interior point, each
//! cold and warm started (`DriverSettings::warm_start`), side by side. Reports the real-time factor (simulated / wall time; goal >= 10) and, per OCP,
//! the median / p95 / max solve time and the share solved within T_e = 0.5 s (the thesis:
//! 64 % with partial C++, 30x slower than real time in the worst case).
//!
//! Run: scripts/build-fmu.sh && cargo bench -p agv-tests --bench variable_speed

use agv::characterize::Limits;
use agv::fmu::Fmu;
use agv::mpc::variable_speed;
use agv::nlp::NlpSolverKind;
use agv::scenario::Scenario;
use agv::sim::closed_loop::{self, RunConfig};
use std::path::PathBuf;

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    let fmu = Fmu::open(&path).unwrap_or_else(|e| panic!("{}: {e}; run scripts/build-fmu.sh first", path.display()));
    let limits = Limits::default_hmmwv();
    let sc = Scenario::load("ch6-tc2").expect("built-in scenario");
    let mut cfg = RunConfig::new(sc, None, None, &limits);
    cfg.low_level = cfg.scenario.low_level.unwrap_or_default();
    println!(
        "ch6-tc2, variable-speed NLMPC, pedal mode, {} cores",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!(
        "| solver | start | outcome | sim [s] | wall [s] | x real time | OCPs | iterations | median / p95 / max solve [ms] | within T_e |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (solver, warm) in [
        (NlpSolverKind::Sqp, false),
        (NlpSolverKind::Sqp, true),
        (NlpSolverKind::Ipm, false),
        (NlpSolverKind::Ipm, true),
    ] {
        let mut c = variable_speed::Config::for_scenario(&cfg.scenario, cfg.lidar_range, &limits);
        c.driver.nlp.solver = solver;
        c.driver.warm_start = warm;
        let res = closed_loop::run(&fmu, &cfg, &mut c.controller(&cfg.scenario, cfg.lidar_range)).expect("run");
        let s = &res.summary;
        let within = res.solves.iter().filter(|r| r.solve_ms <= 1e3 * c.driver.execution).count();
        println!(
            "| {solver:?} | {} | {:?} | {:.2} | {:.2} | {:.2} | {} | {} | {:.1} / {:.1} / {:.1} | {:.0} % |",
            if warm { "warm" } else { "cold" },
            s.outcome,
            s.sim_time,
            s.wall_time,
            s.real_time_factor,
            s.ocp_count,
            s.ocp_iterations,
            s.median_solve_ms,
            s.p95_solve_ms,
            s.max_solve_ms,
            100.0 * within as f64 / res.solves.len().max(1) as f64
        );
    }
}

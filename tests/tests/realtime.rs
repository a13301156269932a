//! The delay-aware closed loop (`RunConfig::latency`, `agv run --latency`): a fixed latency
//! is deterministic and charged on every step, and a step charged more than its execution
//! horizon misses its deadline, keeps the commands in force and is recorded. The per-solve
//! wall-time budget is lifted so that the runs do not depend on the machine's load.

use agv::characterize::Limits;
use agv::control::Latency;
use agv::fmu::Fmu;
use agv::mpc::constant_speed;
use agv::scenario::Scenario;
use agv::sim::closed_loop::{self, RunConfig};
use std::path::PathBuf;

fn plant_fmu() -> Fmu {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(p.is_file(), "{} is missing: build it with scripts/build-fmu.sh (the test script does this)", p.display());
    Fmu::open(&p).unwrap()
}

/// Test case 1 at 20 m/s with R_LIDAR 100 m (T_e = 0.33 s) with the latency `latency`.
fn case(latency: Latency) -> (RunConfig, constant_speed::Config) {
    let limits = Limits::default_hmmwv();
    let mut cfg = RunConfig::new(Scenario::load("ch5-tc1").unwrap(), Some(20.0), Some(100.0), &limits);
    cfg.latency = Some(latency);
    let mut mpc = constant_speed::Config::for_scenario(&cfg.scenario, 20.0, 100.0, &limits);
    mpc.driver.nlp.sqp.time_limit = f64::INFINITY;
    mpc.driver.nlp.ipm.time_limit = f64::INFINITY;
    (cfg, mpc)
}

fn run(fmu: &Fmu, cfg: &RunConfig, mpc: &constant_speed::Config) -> closed_loop::RunResult {
    closed_loop::run(fmu, cfg, &mut mpc.controller(&cfg.scenario, cfg.lidar_range)).unwrap()
}

#[test]
fn a_fixed_latency_is_deterministic_and_charged_on_every_step() {
    let fmu = plant_fmu();
    let (cfg, mpc) = case(Latency::Fixed(0.2));
    let te = mpc.driver.execution;
    let res = run(&fmu, &cfg, &mpc);
    let s = &res.summary;
    println!(
        "latency 0.2 s: {:?} ({}), {} steps, {} missed, {:.1}x real time",
        s.outcome, s.ended_by, s.mpc_steps, s.missed_deadlines, s.real_time_factor
    );
    assert_eq!(s.latency, Some(Latency::Fixed(0.2)));
    assert!(s.mean_latency.is_some_and(|l| (l - 0.2).abs() < 1e-12), "{:?}", s.mean_latency);
    assert_eq!((s.max_latency, s.missed_deadlines), (Some(0.2), 0));
    assert!(s.mpc_steps > 10);
    // Every plan starts 0.2 s after its measurement, the measurements T_e apart.
    for (k, p) in res.plans.iter().enumerate() {
        assert!((p.t - (k as f64 * te + 0.2)).abs() < 1e-6, "plan {k} starts at {} s", p.t);
    }
    // Before the first plan takes effect the plant runs the initial commands (steering 0).
    assert!(res.samples.iter().take_while(|x| x.t < 0.2 - 1e-9).all(|x| x.steering == 0.0));
    let again = run(&fmu, &cfg, &mpc);
    assert_eq!(again.samples.len(), res.samples.len());
    assert!(again
        .samples
        .iter()
        .zip(&res.samples)
        .all(|(a, b)| a.out.x == b.out.x && a.out.y == b.out.y && a.steering == b.steering));
}

#[test]
fn a_step_charged_more_than_its_execution_horizon_keeps_the_commands_in_force_and_is_recorded() {
    let fmu = plant_fmu();
    let (mut cfg, mpc) = case(Latency::Fixed(0.4));
    assert!(0.4 > mpc.driver.execution);
    cfg.time_limit = 3.0;
    let res = run(&fmu, &cfg, &mpc);
    let s = &res.summary;
    assert!(s.mpc_steps >= 9, "{s:?}");
    assert_eq!(s.missed_deadlines, s.mpc_steps);
    assert_eq!(s.failsafe_count, s.mpc_steps);
    assert!(res.plans.iter().all(|p| p.failsafe.as_deref().is_some_and(|f| f.starts_with("deadline missed"))));
    // No plan ever took effect: the initial commands (steering 0) stayed in force.
    assert!(res.samples.iter().all(|x| x.steering == 0.0));
    // The OCPs were solved all the same (and recorded).
    assert!(s.ocp_count >= s.mpc_steps);
}

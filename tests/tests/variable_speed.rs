//! The variable-speed NLMPC of Ch. 6 in closed loop with the plant FMU in pedal mode
//! (powertrain, brake, PI speed controller): test case 1 with both controllers, and the
//! determinism of a run for a LIDAR seed (the full table over seeds: scripts/ch6-cases.sh).
//! The per-solve budget is lifted so that the runs do not depend on the machine's load.

use agv::characterize::Limits;
use agv::fmu::Fmu;
use agv::mpc::{constant_speed, variable_speed};
use agv::scenario::Scenario;
use agv::sim::closed_loop::{self, LowLevel, Outcome, RunConfig};
use std::path::PathBuf;

fn plant_fmu() -> Fmu {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(p.is_file(), "{} is missing: build it with scripts/build-fmu.sh (the test script does this)", p.display());
    Fmu::open(&p).unwrap()
}

fn run_config(name: &str) -> RunConfig {
    let sc = Scenario::load(name).unwrap();
    let mut cfg = RunConfig::new(sc, None, None, &Limits::default_hmmwv());
    cfg.low_level = cfg.scenario.low_level.unwrap_or_default();
    cfg
}

fn variable(cfg: &RunConfig) -> agv::mpc::Nlmpc<variable_speed::VariableSpeed> {
    let mut c = variable_speed::Config::for_scenario(&cfg.scenario, cfg.lidar_range, &Limits::default_hmmwv());
    c.driver.nlp.sqp.time_limit = f64::INFINITY;
    c.driver.nlp.ipm.time_limit = f64::INFINITY;
    c.controller(&cfg.scenario, cfg.lidar_range)
}

/// The constant-speed NLMPC with the steering limit of the run's low-level mode, as `agv run`
/// builds it.
fn constant(cfg: &RunConfig) -> agv::mpc::Nlmpc<constant_speed::ConstantSpeed> {
    let limits = Limits::default_hmmwv().for_low_level(cfg.low_level);
    let mut c = constant_speed::Config::for_scenario(&cfg.scenario, cfg.speed, cfg.lidar_range, &limits);
    c.driver.nlp.sqp.time_limit = f64::INFINITY;
    c.driver.nlp.ipm.time_limit = f64::INFINITY;
    c.controller(&cfg.scenario, cfg.lidar_range)
}

/// Sec. 6.3.1: both controllers clear test case 1 without lift-off; the variable-speed one
/// speeds up past 20 m/s, keeps its rear loads above F_z,threshold in the plant as planned,
/// and arrives earlier (the thesis: 1.7 s of about 25 s).
#[test]
fn test_case_1_both_controllers_succeed_and_variable_speed_arrives_earlier() {
    let fmu = plant_fmu();
    let cfg = run_config("ch6-tc1");
    assert_eq!(cfg.low_level, LowLevel::Pedal);
    let vs = closed_loop::run(&fmu, &cfg, &mut variable(&cfg)).unwrap().summary;
    let cs = closed_loop::run(&fmu, &cfg, &mut constant(&cfg)).unwrap().summary;
    assert_eq!(vs.outcome, Outcome::Success, "{vs:?}");
    assert_eq!(cs.outcome, Outcome::Success, "{cs:?}");
    let (tv, tc) = (vs.time_to_target.unwrap(), cs.time_to_target.unwrap());
    assert!(tv < tc - 0.5, "variable {tv} s, constant {tc} s");
    assert!(vs.max_speed > 21.0 && vs.max_speed < 24.0, "peak {}", vs.max_speed);
    assert!(cs.max_speed < 20.5, "constant-speed peak {}", cs.max_speed);
    let predicted = vs.min_predicted_rear_load.expect("the variable-speed plans predict rear loads");
    assert!(predicted >= 1000.0 - 1.0, "predicted {predicted}");
    assert!(vs.min_rear_tire_load >= 1000.0, "plant rear load {}", vs.min_rear_tire_load);
    assert!(vs.max_horizon.unwrap() > vs.min_horizon.unwrap() + 0.1, "T_p varies: {vs:?}");
}

/// Two runs with the same LIDAR seed give the same samples, bit for bit.
#[test]
fn a_variable_speed_run_is_deterministic_for_a_seed() {
    let fmu = plant_fmu();
    let mut cfg = run_config("ch6-tc1");
    cfg.time_limit = 9.0;
    let a = closed_loop::run(&fmu, &cfg, &mut variable(&cfg)).unwrap();
    let b = closed_loop::run(&fmu, &cfg, &mut variable(&cfg)).unwrap();
    assert_eq!(a.samples.len(), b.samples.len());
    for (p, q) in a.samples.iter().zip(&b.samples) {
        assert_eq!(
            (p.out.x, p.out.y, p.out.u, p.steering, p.speed_ref),
            (q.out.x, q.out.y, q.out.u, q.steering, q.speed_ref)
        );
    }
    assert!(a.plans.iter().any(|p| !p.speed.is_empty()), "the plans carry reference speeds");
}

/// Sec. 6.3.2: the wall of test case 2 cannot be cleared at a constant 20 m/s (the thesis:
/// a collision after 11.5 s), while the variable-speed truck slows down, clears it with every
/// plant rear load above F_z,threshold = 1000 N, and reaches the target; its horizon T_p
/// varies from step to step (Fig. 6.12).
#[test]
fn test_case_2_constant_speed_collides_and_variable_speed_slows_down_and_succeeds() {
    let fmu = plant_fmu();
    let cfg = run_config("ch6-tc2");
    let cs = closed_loop::run(&fmu, &cfg, &mut constant(&cfg)).unwrap().summary;
    assert_eq!(cs.outcome, Outcome::Collision, "{cs:?}");
    assert!(cs.min_tire_load > 1.0, "the constant-speed truck stays on its wheels: {cs:?}");
    let vs = closed_loop::run(&fmu, &cfg, &mut variable(&cfg)).unwrap().summary;
    assert_eq!(vs.outcome, Outcome::Success, "{vs:?}");
    assert!(vs.min_speed < 15.0, "slowest {}", vs.min_speed);
    assert!(vs.min_rear_tire_load >= 1000.0, "plant rear load {}", vs.min_rear_tire_load);
    assert!(vs.max_horizon.unwrap() > vs.min_horizon.unwrap() + 1.0, "T_p varies: {vs:?}");
}

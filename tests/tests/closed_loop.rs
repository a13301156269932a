//! The constant-speed NLMPC in closed loop with the plant FMU (issue 6), the CI-sized
//! subset of Chapter 5: test case 1 at 15, 20 and 25 m/s (at 20 m/s also with the
//! interior-point solver, as test case 2), its collision at 30 m/s with 100 m and its success at 30 m/s with
//! 140 m, test case 2 and test case 3 (the full list with 10 m/s and the Table 5.4 weight
//! sets: scripts/ch5-cases.sh). The per-solve
//! wall-time budget is lifted here so that the runs are deterministic on a loaded machine
//! (the fail-safe on over-budget solves is exercised in the CLI runs).

use agv::characterize::Limits;
use agv::fmu::Fmu;
use agv::mpc::constant_speed;
use agv::scenario::Scenario;
use agv::sim::closed_loop::{self, Outcome, RunConfig};
use agv::sim::results;
use std::path::PathBuf;

fn plant_fmu() -> Fmu {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(p.is_file(), "{} is missing: build it with scripts/build-fmu.sh (the test script does this)", p.display());
    Fmu::open(&p).unwrap()
}

/// A run of the constant-speed NLMPC: the closed loop's configuration and the controller's.
#[derive(Clone)]
struct Case {
    cfg: RunConfig,
    mpc: constant_speed::Config,
}

fn config(name: &str, speed: f64, range: f64) -> Case {
    let limits = Limits::default_hmmwv();
    let cfg = RunConfig::new(Scenario::load(name).unwrap(), Some(speed), Some(range), &limits);
    let mut mpc = constant_speed::Config::for_scenario(&cfg.scenario, speed, range, &limits);
    mpc.driver.nlp.sqp.time_limit = f64::INFINITY;
    mpc.driver.nlp.ipm.time_limit = f64::INFINITY;
    Case { cfg, mpc }
}

fn run(fmu: &Fmu, c: &Case) -> closed_loop::RunResult {
    closed_loop::run(fmu, &c.cfg, &mut c.mpc.controller(&c.cfg.scenario, c.cfg.lidar_range)).unwrap()
}

fn check_success(name: &str, speed: f64, range: f64) -> closed_loop::RunResult {
    check_run(config(name, speed, range), true)
}

/// Test case 1 asks for the target's heading too (Sec. 5.3.1: "passes the target from the
/// desired direction"): success, not only the target reached.
fn check_heading(res: &closed_loop::RunResult) {
    let s = &res.summary;
    assert_eq!(s.outcome, Outcome::Success, "heading error {:?} deg: {s:?}", s.heading_error_deg);
}

/// Run, check that the target is reached collision free and within the steering bound, and
/// (with `repeat`) that a second run gives the same trajectory.
fn check_run(case: Case, repeat: bool) -> closed_loop::RunResult {
    let fmu = plant_fmu();
    let cfg = &case.cfg;
    let (name, speed, range) = (cfg.scenario.name.clone(), cfg.speed, cfg.lidar_range);
    let res = run(&fmu, &case);
    let s = &res.summary;
    println!("{name} at {speed} m/s, R {range} m: {:?} ({}), T {:?} s, E_control {:.3}, I_curv {:.4}, min clearance {:.2} m, min Fz {:.0} N, {} OCPs, median {:.1} ms, {:.1}x real time",
        s.outcome, s.ended_by, s.time_to_target, s.control_effort, s.curvature_integral, s.min_clearance, s.min_tire_load, s.ocp_count, s.median_solve_ms, s.real_time_factor);
    assert_eq!(s.ended_by, closed_loop::EndReason::TargetReached, "{s:?}");
    assert!(!matches!(s.outcome, Outcome::Collision | Outcome::WheelLiftOff | Outcome::Timeout), "{s:?}");
    assert!(s.min_clearance > 0.0 && s.min_tire_load > 0.0);
    assert!(s.max_abs_steering_deg <= case.mpc.ocp.delta_max.to_degrees() + 1e-9, "steering bound violated");
    assert!(s.ocp_count > 10 && s.mpc_steps > 10);
    if !repeat {
        return res;
    }
    // Deterministic: the same run again gives the same trajectory.
    let again = run(&fmu, &case);
    assert_eq!(again.samples.len(), res.samples.len());
    assert!(again.samples.iter().zip(&res.samples).all(|(a, b)| a.out.x == b.out.x && a.out.y == b.out.y));
    res
}

#[test]
fn test_case_1_at_20_m_per_s_succeeds_and_writes_its_results() {
    let res = check_success("ch5-tc1", 20.0, 100.0);
    check_heading(&res);
    // With the target in range T_p,min drops to the time to the box: the last steps before the
    // target still solve (they fell back to the previous plan when T_p,min asked for more).
    let t_end = res.summary.time_to_target.unwrap();
    let late: Vec<_> = res.plans.iter().filter(|p| p.t > t_end - 2.0 && p.failsafe.is_some()).map(|p| p.t).collect();
    assert!(late.is_empty(), "fail-safe steps in the last 2 s: {late:?}");
    let case = config("ch5-tc1", 20.0, 100.0);
    let dir = tempfile::tempdir().unwrap();
    results::write(&res, &case.cfg, dir.path()).unwrap();
    for f in ["time_series.csv", "summary.json", "scenario.json", "solves.csv", "plot.svg", "plot.png"] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let header = std::fs::read_to_string(dir.path().join("time_series.csv")).unwrap();
    let header = header.lines().next().unwrap();
    for col in [
        "t [s]",
        "x [m]",
        "y [m]",
        "X [m]",
        "Y [m]",
        "psi [rad]",
        "U [m/s]",
        "steering_angle [rad]",
        "Fz_fl [N]",
        "Fz_rr [N]",
    ] {
        assert!(header.contains(col), "{col} missing from {header}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap()).unwrap();
    for key in [
        "outcome",
        "time_to_target",
        "control_effort",
        "curvature_integral",
        "min_tire_load",
        "min_clearance",
        "heading_error_deg",
        "ocp_count",
        "median_solve_ms",
        "p95_solve_ms",
        "max_solve_ms",
        "failsafe_count",
        "real_time_factor",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    let scenario: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("scenario.json")).unwrap()).unwrap();
    assert!(scenario["obstacles"].as_array().unwrap().len() == 2 && scenario["target"]["x"].is_number());
}

#[test]
fn test_case_1_at_15_m_per_s_succeeds() {
    check_heading(&check_success("ch5-tc1", 15.0, 100.0));
}

#[test]
fn test_case_1_at_25_m_per_s_succeeds() {
    check_heading(&check_run(config("ch5-tc1", 25.0, 100.0), false));
}

/// Sec. 5.3.1: at 30 m/s the 100 m LIDAR sees the second obstacle too late and the truck
/// cannot turn sharply enough at delta_max(30 m/s): it hits the second obstacle.
#[test]
fn test_case_1_at_30_m_per_s_with_100_m_hits_the_second_obstacle() {
    let case = config("ch5-tc1", 30.0, 100.0);
    let res = run(&plant_fmu(), &case);
    let s = &res.summary;
    println!(
        "ch5-tc1 at 30 m/s, R 100 m: {:?} ({}), min clearance {:.2} m, min Fz {:.0} N",
        s.outcome, s.ended_by, s.min_clearance, s.min_tire_load
    );
    assert_eq!(s.outcome, Outcome::Collision, "{s:?}");
    let last = res.samples.last().unwrap();
    assert!(
        last.out.y > 200.0 && last.out.y < 245.0,
        "the collision is at the second obstacle (y = 220-240 m): y = {}",
        last.out.y
    );
    assert!(s.max_abs_steering_deg <= case.mpc.ocp.delta_max.to_degrees() + 1e-9 && s.min_tire_load > 0.0);
}

/// Sec. 5.3.1, Fig. 5.7: with a 140 m LIDAR (T_p,max 4.7 s, T_e 0.31 s) the truck sees the
/// second obstacle early enough at 30 m/s and passes the target with its heading.
#[test]
fn test_case_1_at_30_m_per_s_with_140_m_succeeds() {
    let res = check_run(config("ch5-tc1", 30.0, 140.0), false);
    check_heading(&res);
    let tp = res.summary.controller_settings["formulation"]["horizon_max"].as_f64().unwrap();
    assert!((tp - 140.0 / 30.0).abs() < 1e-9);
}

/// Test case 2 (Sec. 5.3.2): the 50-obstacle field at 20 m/s, cost (5.12).
#[test]
fn test_case_2_dense_field_at_20_m_per_s_succeeds() {
    check_run(config("ch5-tc2", 20.0, 100.0), false);
}

/// Test case 3 (Sec. 5.3.3, Table 5.3): the NATO double lane change at 15 m/s with
/// R_LIDAR 50 m and the horizons of scripts/ch5-cases.sh (T_p,max 3.0 s, T_e 0.3 s).
#[test]
fn test_case_3_double_lane_change_at_15_m_per_s_is_collision_free() {
    let mut case = config("ch5-tc3", 15.0, 50.0);
    case.mpc.set_horizon_max(3.0);
    assert!((case.mpc.driver.execution - 0.2).abs() < 1e-12);
    case.mpc.driver.execution = 0.3;
    check_run(case, false);
}

/// The interior point is the MPC's default solver; the SQP behind the same MPC (`agv run
/// --nlp-solver sqp`): test case 1 at 20 m/s succeeds, deterministically, and the summary
/// records the solver.
#[test]
fn test_case_1_at_20_m_per_s_succeeds_with_the_sqp_solver() {
    let mut case = config("ch5-tc1", 20.0, 100.0);
    assert_eq!(case.mpc.driver.nlp.solver, agv::nlp::NlpSolverKind::Ipm, "the MPC's default");
    assert_eq!(case.mpc.driver.nlp.ipm.mu_strategy, agv::nlp::MuStrategy::Adaptive, "the MPC's default");
    case.mpc.driver.nlp.solver = agv::nlp::NlpSolverKind::Sqp;
    let res = check_run(case, true);
    assert_eq!(res.summary.controller_settings["driver"]["nlp"]["solver"], "sqp");
}

/// The interior point with the MPC's barrier update, IPOPT's adaptive one (`agv run
/// --nlp-solver ipm`): test case 2 succeeds, with the clearance the monotone update misses on
/// this seed (`--ipm-barrier monotone`: a soft collision at 2.17 m, docs/results/ch5-results.md), and
/// the summary records the update.
#[test]
fn test_case_2_succeeds_with_the_interior_point_and_the_adaptive_barrier() {
    let case = config("ch5-tc2", 20.0, 100.0);
    assert_eq!(case.mpc.driver.nlp.solver, agv::nlp::NlpSolverKind::Ipm);
    assert_eq!(case.mpc.driver.nlp.ipm.mu_strategy, agv::nlp::MuStrategy::Adaptive);
    let res = check_run(case, false);
    assert_eq!(res.summary.controller_settings["driver"]["nlp"]["ipm"]["mu_strategy"], "adaptive");
    assert_eq!(res.summary.outcome, Outcome::Success, "{:?}", res.summary);
}

/// A steering limit the scenario states replaces the characterisation's delta_max(U_0):
/// test case 3 runs with Table 5.3's 5.14 deg, test case 1 with the limits file's value.
#[test]
fn the_scenario_steering_limit_replaces_the_characterisation() {
    let limits = Limits::default_hmmwv();
    let tc3 = config("ch5-tc3", 15.0, 50.0);
    let d3 = tc3.mpc.ocp.delta_max.to_degrees();
    assert!((d3 - 5.14).abs() < 1e-12, "{d3}");
    let tc1 = config("ch5-tc1", 15.0, 100.0);
    assert_eq!(tc1.mpc.ocp.delta_max, limits.delta_max(15.0));
    assert!(limits.delta_max(15.0).to_degrees() < 5.0, "the plant's own limit at 15 m/s is below Table 5.3's");
}

/// The four prediction models of Sec. 2.3.3 (linear or Pacejka tire, constant or varying axle
/// loads) drive the same MPC: each plans its own steering once the first obstacle is in
/// view (it is 100 m ahead at the start), and the summary says which model ran.
#[test]
fn the_mpc_runs_with_each_prediction_model_variant() {
    use agv::models::LateralTire;
    let fmu = plant_fmu();
    let mut first_plans = Vec::new();
    for (tire, load_transfer) in [
        (LateralTire::Pacejka, true),
        (LateralTire::Pacejka, false),
        (LateralTire::Linear, true),
        (LateralTire::Linear, false),
    ] {
        let mut case = config("ch5-tc1", 20.0, 100.0);
        case.cfg.time_limit = 2.0;
        (case.mpc.ocp.tire, case.mpc.ocp.load_transfer) = (tire, load_transfer);
        let res = run(&fmu, &case);
        let s = &res.summary;
        let f = &s.controller_settings["formulation"];
        assert_eq!(f["tire"], serde_json::to_value(tire).unwrap());
        assert_eq!(f["load_transfer"], load_transfer);
        assert_eq!(s.outcome, Outcome::Timeout, "{s:?}");
        let first = res.plans.iter().find(|p| p.t >= 1.0).expect("a step after 1 s");
        assert!(
            first.failsafe.is_none() && first.steering.len() > 20,
            "{tire:?}, load transfer {load_transfer}: {:?}",
            first.failsafe
        );
        // The first obstacle covers the straight line: every model plans to steer right.
        assert!(first.steering.iter().any(|d| *d < -0.005), "{tire:?}, {load_transfer}: {:?}", first.steering);
        first_plans.push(first.steering.clone());
    }
    for i in 0..first_plans.len() {
        for j in 0..i {
            let d = first_plans[i].iter().zip(&first_plans[j]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(d > 1e-5, "variants {i} and {j} planned the same steering (max difference {d:e} rad)");
        }
    }
    let json = serde_json::to_value(
        &run(&fmu, &{
            let mut c = config("ch5-tc1", 20.0, 100.0);
            c.cfg.time_limit = 0.5;
            c.mpc.ocp.tire = LateralTire::Linear;
            c
        })
        .summary,
    )
    .unwrap();
    assert_eq!(json["controller_settings"]["formulation"]["tire"], "linear");
    assert_eq!(json["controller"], "constant-speed");
}

#[test]
fn an_unknown_scenario_is_a_clear_error() {
    let e = format!("{:#}", Scenario::load("no-such-scenario").unwrap_err());
    assert!(e.contains("no-such-scenario"), "{e}");
}

/// A trivial controller of a few lines: steer straight and ask for a constant speed.
struct Straight {
    speed: Option<f64>,
}

impl agv::control::Controller for Straight {
    fn name(&self) -> &str {
        "straight"
    }
    fn settings(&self) -> serde_json::Value {
        serde_json::json!({ "speed": self.speed })
    }
    fn step(&mut self, obs: &agv::control::Observation) -> agv::control::Step {
        let commands = agv::control::Commands {
            sample: 0.05,
            steering: vec![0.0],
            speed: self.speed.map(|u| vec![u]),
            acceleration: None,
        };
        agv::control::Step { commands, next: obs.t + 0.5, plan: None, solves: Vec::new() }
    }
}

/// The closed loop runs any controller, unchanged, in both low-level modes: the trivial one
/// drives an empty field straight to the target, its speed held by the wheel-torque hold
/// (torque mode, the run's set speed) or by the PI on throttle and brake through the plant's
/// powertrain (pedal mode, the controller's reference).
#[test]
fn a_trivial_controller_drives_through_the_same_loop_in_both_low_level_modes() {
    let scenario = Scenario::from_toml(
        "name = \"empty\"\n[start]\nx = 0.0\ny = 0.0\npsi_deg = 90.0\nspeed = 15.0\n[target]\nx = 0.0\ny = 150.0\n",
        "test",
    )
    .unwrap();
    let fmu = plant_fmu();
    for (mode, speed) in [(closed_loop::LowLevel::Torque, None), (closed_loop::LowLevel::Pedal, Some(15.0))] {
        let mut cfg = RunConfig::new(scenario.clone(), None, Some(100.0), &Limits::default_hmmwv());
        cfg.low_level = mode;
        let res = closed_loop::run(&fmu, &cfg, &mut Straight { speed }).unwrap();
        let s = &res.summary;
        assert_eq!(s.outcome, Outcome::Success, "{mode:?}: {s:?}");
        assert_eq!((s.controller.as_str(), s.low_level), ("straight", mode));
        let t = s.time_to_target.unwrap();
        assert!((t - 145.0 / 15.0).abs() < 0.5, "{mode:?}: {t} s for 145 m at 15 m/s");
        let (lo, hi) = res.samples.iter().fold((f64::INFINITY, 0.0f64), |(l, h), x| (l.min(x.out.u), h.max(x.out.u)));
        let last = res.samples.last().unwrap().out.u;
        println!("{mode:?}: U in [{lo:.3}, {hi:.3}] m/s, {last:.3} m/s at the end, T {t:.2} s");
        assert!(res.samples.iter().all(|x| x.steering == 0.0), "{mode:?}");
        assert!(lo > 14.0 && hi < 15.5 && (last - 15.0).abs() < 0.1, "{mode:?}: U in [{lo}, {hi}], {last} at the end");
        assert!(res.plans.is_empty() && res.solves.is_empty());
        let pedals = res.samples.iter().any(|x| x.throttle > 0.0);
        let torque = res.samples.iter().any(|x| x.drive_torque != 0.0);
        assert_eq!((pedals, torque), (mode == closed_loop::LowLevel::Pedal, mode == closed_loop::LowLevel::Torque));
    }
}

/// A scenario file of `tests/scenarios/`.
fn field(file: &str) -> String {
    format!("{}/scenarios/{file}", env!("CARGO_MANIFEST_DIR"))
}

/// The run ends at the target with the body clear of every obstacle.
fn check_clear(res: &closed_loop::RunResult, what: &str) {
    let s = &res.summary;
    println!(
        "{what}: {:?} ({}), T {:?} s, min body clearance {:.2} m, min front-centre clearance {:.2} m, {} OCPs, {} fail-safe steps",
        s.outcome, s.ended_by, s.time_to_target, s.min_clearance, s.min_front_clearance, s.ocp_count, s.failsafe_count
    );
    assert_eq!(s.ended_by, closed_loop::EndReason::TargetReached, "{what}: {s:?}");
    assert!(!matches!(s.outcome, Outcome::Collision | Outcome::WheelLiftOff | Outcome::Timeout), "{what}: {s:?}");
    assert!(s.min_clearance > 0.0, "{what}: the body touched an obstacle: {s:?}");
}

/// Issue 16 item 1: the target (0, 200) within the LIDAR range from the start, behind a block
/// 6 m off the path. The target lies in the block's shadow, outside the scanned safe region, so
/// the box (5.21) cannot be the terminal condition yet: every OCP was infeasible from t = 0 and
/// the truck hit the block at 3.27 s with 250 m and 300 m (succeeding with 100 m). Now the first
/// step has a feasible OCP and the run ends at the target, with more range as with less.
#[test]
fn a_block_between_the_truck_and_a_target_in_range_is_avoided() {
    let fmu = plant_fmu();
    for range in [100.0, 250.0, 300.0] {
        let case = config(&field("block-offset-6m.toml"), 15.0, range);
        let res = run(&fmu, &case);
        let first: Vec<_> = res.solves.iter().filter(|r| r.t == 0.0).collect();
        assert!(first.iter().any(|r| r.status.ok()), "R {range} m: no OCP of the first step solved: {first:?}");
        assert!(res.plans[0].failsafe.is_none(), "R {range} m: {:?}", res.plans[0].failsafe);
        check_clear(&res, &format!("6 m-shifted block, R {range} m"));
        assert_eq!(res.summary.outcome, Outcome::Success, "R {range} m: {:?}", res.summary);
    }
}

/// Issue 16 item 1 on test case 1: at 20 m/s with R_LIDAR 400 m the target (450 m ahead) is
/// in range behind block 1 from the start; the truck hit block 1 at 11.06 s. With the 20 s
/// horizon the phases have 3 mesh intervals (`Settings::mesh_length`); with one, the plan cut
/// block 2's corner (0.54 m footprint clearance). (500 m succeeds too, docs/ch5-results.md,
/// but takes over a minute here.)
#[test]
fn test_case_1_with_a_400_m_lidar_range_succeeds() {
    let case = config("ch5-tc1", 20.0, 400.0);
    assert_eq!(case.mpc.ocp.mesh_length, 150.0);
    let res = run(&plant_fmu(), &case);
    check_clear(&res, "ch5-tc1 at 20 m/s, R 400 m");
    check_heading(&res);
    assert!(res.summary.min_front_clearance > case.mpc.driver.reduced_margins[0], "{:?}", res.summary);
}

/// Issue 16 item 2: a block straight ahead, symmetric about the path (15 m/s, R_LIDAR 100 m).
/// The start region reaches the range arc left and right of the block, so it is a terminal
/// region; its OCP planned straight at the block face, ending in front of it (the cheapest end
/// under (5.18), nearest the target) and won over the sequences around the block until those
/// were out of reach: a collision at 3.27 s with the steering at 0 on seeds 1, 2 and 7. With
/// the plan leaving through an opening of its terminal region the truck turns away within the
/// first second and passes.
#[test]
fn a_symmetric_block_straight_ahead_is_avoided() {
    let fmu = plant_fmu();
    for seed in [1, 2, 7] {
        let mut case = config(&field("block-symmetric.toml"), 15.0, 100.0);
        case.cfg.scenario.lidar.seed = seed;
        let res = run(&fmu, &case);
        let early = res.samples.iter().filter(|s| s.t <= 1.0).map(|s| s.steering.abs()).fold(0.0, f64::max);
        assert!(early.to_degrees() > 1.0, "seed {seed}: steering within 1 s at most {:.3} deg", early.to_degrees());
        check_clear(&res, &format!("symmetric block, seed {seed}"));
        assert_eq!(res.summary.outcome, Outcome::Success, "seed {seed}: {:?}", res.summary);
    }
}

/// A pocket a hypothetical opening leads into (`DriverSettings::seen_openings_first`): a wall
/// of two blocks 50 m ahead with a 6 m gap, which l_SM = 3 m closes, and a block to the
/// right whose laser shadow is the only hypothetical opening in reach. Keeping to it (the
/// thesis's rule, Fig. 5.11) drives the truck behind the block against the wall; the
/// constant-speed controller's default plans to the opening it sees through the gap with the
/// first fall-back margin, 2 m, and passes the gap keeping more than the soft distance.
#[test]
fn an_opening_seen_through_a_gap_comes_before_a_hypothetical_pocket() {
    let text = "name = \"seen-gap\"\ncontroller = \"constant-speed\"\n\
        [start]\nx = 0.0\ny = 0.0\npsi_deg = 90.0\nspeed = 15.0\n[target]\nx = 0.0\ny = 200.0\n\
        [lidar]\nrange = 100.0\nnoise = 0.0\n[params]\nsafety_margin = 3.0\n\
        [[obstacles]]\nrect = [-20.0, 50.0, -3.0, 56.0]\n[[obstacles]]\nrect = [3.0, 50.0, 20.0, 56.0]\n\
        [[obstacles]]\nrect = [-21.0, -10.0, -20.0, 150.0]\n[[obstacles]]\nrect = [20.0, -10.0, 21.0, 150.0]\n\
        [[obstacles]]\nrect = [8.0, 30.0, 12.0, 34.0]\n";
    let limits = Limits::default_hmmwv();
    let sc = Scenario::from_toml(text, "seen-gap").unwrap();
    let cfg = RunConfig::new(sc, Some(15.0), Some(100.0), &limits);
    let mut mpc = constant_speed::Config::for_scenario(&cfg.scenario, 15.0, 100.0, &limits);
    mpc.driver.nlp.ipm.time_limit = f64::INFINITY;
    assert!(mpc.driver.seen_openings_first, "the constant-speed default");
    let fmu = plant_fmu();
    let seen = run(&fmu, &Case { cfg: cfg.clone(), mpc: mpc.clone() });
    assert_eq!(seen.summary.outcome, Outcome::Success, "{:?}", seen.summary);
    let first = seen.plans[0].failsafe.as_deref().unwrap_or_default();
    assert!(first.contains("only hypothetical ones: plan with l_SM = 2.00 m"), "{first}");
    mpc.driver.seen_openings_first = false;
    let pocket = run(&fmu, &Case { cfg, mpc });
    assert_eq!(pocket.summary.outcome, Outcome::Collision, "{:?}", pocket.summary);
    assert!(pocket.plans[0].failsafe.is_none(), "the hypothetical opening solves with l_SM");
}

//! The model-fidelity study's pieces against the plant FMU: the 14-DoF predictor (a second
//! instance of the FMU started from the plant's serialised state) continues the plant bit
//! for bit, its branches restore exactly, and a CI-sized closed-loop run of the
//! exhaustive-search MPC on MAP A (the full study: `agv study fidelity`), and the
//! branch-and-bound choosing at every step of closed-loop runs the leaf the full search
//! chooses.

use agv::characterize::Limits;
use agv::control::speed_hold::SpeedHold;
use agv::control::{Controller, Observation, Step, VehicleState};
use agv::fmu::Fmu;
use agv::scenario::Scenario;
use agv::search::fmu_predictor::FmuRollout;
use agv::search::study::{self, Overrides};
use agv::search::{ExhaustiveSearch, ModelKind, Rollout};
use agv::sim::closed_loop::{self, Outcome};
use agv::sim::plant::{PlantConfig, PlantFmu, PlantInputs, PlantState};
use std::path::PathBuf;

fn plant_fmu() -> Fmu {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(p.is_file(), "{} is missing: build it with scripts/build-fmu.sh (the test script does this)", p.display());
    Fmu::open(&p).unwrap()
}

fn steer(k: usize) -> f64 {
    2f64.to_radians() * (0.013 * k as f64).sin()
}

/// The plant stepped `k0..k1` with the steering of [`steer`] and the torque of `hold`.
fn drive(plant: &mut PlantFmu, hold: &mut SpeedHold, k0: usize, k1: usize) -> Vec<[u64; 3]> {
    (k0..k1)
        .map(|k| {
            let o = *plant.outputs();
            let torque = hold.update_cornering(20.0, o.u, o.v, o.yaw_rate, 0.01);
            let inputs = PlantInputs { steering_angle: steer(k), drive_torque: torque, ..Default::default() };
            let o = plant.step(&inputs, 0.01).unwrap();
            [o.x.to_bits(), o.y.to_bits(), o.fz.iter().copied().fold(f64::INFINITY, f64::min).to_bits()]
        })
        .collect()
}

fn predict(r: &mut FmuRollout, k0: usize, k1: usize) -> Vec<[u64; 3]> {
    (k0..k1)
        .map(|k| {
            let q = r.step(steer(k), 0.01).unwrap();
            [q.x.to_bits(), q.y.to_bits(), q.min_load.unwrap().to_bits()]
        })
        .collect()
}

#[test]
fn the_fmu_predictor_continues_the_plant_bit_for_bit() {
    let fmu = plant_fmu();
    let cfg = PlantConfig { initial_speed: 20.0, ..Default::default() };
    let mut plant = PlantFmu::start(&fmu, "plant", &cfg).unwrap();
    let mut hold = SpeedHold::torque_mode(20.0);
    drive(&mut plant, &mut hold, 0, 300);
    let state = plant.serialize().unwrap();
    assert!((state.time - 3.0).abs() < 1e-12);
    // The predictor starts its speed hold afresh at each MPC step; so does the plant here.
    let mut r = FmuRollout::new(&fmu, "predictor", 20.0).unwrap();
    r.begin(&VehicleState::default(), Some(&state)).unwrap();
    r.save(0).unwrap();
    let predicted = predict(&mut r, 300, 500);
    let actual = drive(&mut plant, &mut SpeedHold::torque_mode(20.0), 300, 500);
    assert_eq!(predicted.len(), 200);
    assert!(predicted == actual, "the predictor's rollout differs from the plant's continuation");
    // A branch with other steering, then back to the saved state: the same rollout again.
    for _ in 0..50 {
        r.step(-1f64.to_radians(), 0.01).unwrap();
    }
    r.restore(0).unwrap();
    assert!(predict(&mut r, 300, 500) == actual, "a restored branch differs");
    // And the state did move: a different steering gives a different path.
    r.restore(0).unwrap();
    let other: Vec<u64> = (0..200).map(|_| r.step(0.0, 0.01).unwrap().x.to_bits()).collect();
    assert_ne!(other.last(), actual.last().map(|a| &a[0]));
}

#[test]
fn the_fmu_predictor_refuses_to_start_without_the_plant_state() {
    let fmu = plant_fmu();
    let mut r = FmuRollout::new(&fmu, "predictor", 20.0).unwrap();
    let e = r.begin(&VehicleState::default(), None).unwrap_err();
    assert!(format!("{e}").contains("plant's state"), "{e}");
}

/// MAP A with the simplest model (the thesis: it performs like the 14-DoF one at 20 m/s):
/// the target reached without touching an obstacle, in a time between the straight line's
/// (600 m at 20 m/s) and 15 % more, every step with a surviving leaf, within delta_max.
#[test]
fn map_a_with_the_linear_constant_load_model_reaches_the_target() {
    let fmu = plant_fmu();
    let limits = Limits::default_hmmwv();
    let (cfg, res) =
        study::run(&fmu, Scenario::load("map-a").unwrap(), ModelKind::Linear, &limits, &Overrides::default()).unwrap();
    let s = &res.summary;
    assert!(matches!(s.outcome, Outcome::Success | Outcome::SoftLiftOff), "{s:?}");
    let t = s.time_to_target.unwrap();
    let straight = (cfg.scenario.target.y - cfg.scenario.start.y) / cfg.speed;
    assert!(t > straight && t < 1.15 * straight, "T_total {t} s against {straight} s straight");
    assert_eq!(s.failsafe_count, 0);
    assert!(s.min_clearance > 0.5, "{}", s.min_clearance);
    assert!(s.max_abs_steering_deg <= limits.delta_max(20.0).to_degrees() + 1e-9);
    assert_eq!(s.controller, "exhaustive-search");
    assert_eq!(s.controller_settings["prediction_model"], "2dof-linear");
    // 625 leaves at most per step, each step re-planned at T_e = 0.5 s.
    assert!(res.solves.iter().all(|r| r.regions <= 625 && r.regions > 0));
    assert_eq!(s.mpc_steps, (t / 0.5).ceil() as usize);
}

/// The pruned search drives; the full search plans from the same observation beside it and
/// every step's choice of the two is compared.
struct Twin {
    pruned: ExhaustiveSearch,
    full: ExhaustiveSearch,
    steps: usize,
    /// Steps whose plans differ (time, what).
    mismatches: Vec<(f64, String)>,
    /// Intervals simulated: pruned, full.
    intervals: (usize, usize),
    fallbacks: usize,
}

/// A step's choice to the bit: J, the steering, the predicted path and the fall-back note.
type Choice = (u64, Vec<u64>, Vec<(u64, u64)>, Option<String>);

fn choice(s: &Step) -> Choice {
    let plan = s.plan.as_ref().expect("the search records its plan");
    (
        s.solves[0].objective.to_bits(),
        plan.steering.iter().map(|d| d.to_bits()).collect(),
        plan.path.iter().map(|p| (p.0.to_bits(), p.1.to_bits())).collect(),
        plan.failsafe.clone(),
    )
}

impl Controller for Twin {
    fn name(&self) -> &str {
        self.pruned.name()
    }
    fn settings(&self) -> serde_json::Value {
        self.pruned.settings()
    }
    fn steering_limit(&self) -> Option<f64> {
        self.pruned.steering_limit()
    }
    fn wants_plant_state(&self) -> bool {
        self.pruned.wants_plant_state()
    }
    fn plant_state(&mut self, state: PlantState) {
        self.full.plant_state(state.clone());
        self.pruned.plant_state(state);
    }
    fn step(&mut self, obs: &Observation) -> Step {
        let a = self.pruned.step(obs);
        let b = self.full.step(obs);
        self.steps += 1;
        self.intervals.0 += a.solves[0].iterations;
        self.intervals.1 += b.solves[0].iterations;
        let (ca, cb) = (choice(&a), choice(&b));
        if ca.3.is_some() {
            self.fallbacks += 1;
        }
        if ca != cb {
            let what = format!("J {} against {}", f64::from_bits(ca.0), f64::from_bits(cb.0));
            self.mismatches.push((obs.t, what));
        }
        a
    }
}

/// A closed-loop run of `model` on `map` (for at most `time_limit` s) with the twin.
fn twin_run(map: &str, model: ModelKind, time_limit: f64) -> (Twin, Outcome) {
    let fmu = plant_fmu();
    let limits = Limits::default_hmmwv();
    let sc = Scenario::load(map).unwrap();
    let o = Overrides { time_limit: Some(time_limit), ..Default::default() };
    let (cfg, pruned) = study::setup(&fmu, sc.clone(), model, &limits, &o).unwrap();
    let (_, full) = study::setup(&fmu, sc, model, &limits, &Overrides { no_prune: true, ..o }).unwrap();
    assert!(pruned.config().prune && !full.config().prune);
    let mut twin = Twin { pruned, full, steps: 0, mismatches: Vec::new(), intervals: (0, 0), fallbacks: 0 };
    let res = closed_loop::run(&fmu, &cfg, &mut twin).unwrap();
    (twin, res.summary.outcome)
}

/// MAP A with a 2-DoF model to the target, MAP C with the Magic Formula model through the
/// start of its turn, and MAP C with the linear model into the wall (steps with no leaf and
/// their fall-backs): at every step the pruned search picks exactly the full search's leaf,
/// having simulated fewer intervals.
#[test]
fn the_pruned_search_chooses_the_full_searchs_leaf_at_every_step() {
    for (map, model, limit, outcome) in [
        ("map-a", ModelKind::LinearLoadTransfer, 60.0, Outcome::Success),
        ("map-c", ModelKind::MagicFormulaLoadTransfer, 12.0, Outcome::Timeout),
        ("map-c", ModelKind::Linear, 60.0, Outcome::Collision),
    ] {
        let (twin, got) = twin_run(map, model, limit);
        let name = format!("{map} with {}", model.name());
        assert_eq!(got, outcome, "{name}");
        assert!(twin.steps >= 16, "{name}: {} steps", twin.steps);
        assert!(twin.mismatches.is_empty(), "{name}: {:?}", twin.mismatches);
        assert!(twin.intervals.0 < twin.intervals.1, "{name}: {:?} intervals", twin.intervals);
        if model == ModelKind::Linear {
            assert!(twin.fallbacks > 0, "{name}: no step without a leaf");
        }
        // The bound's speed assumption held on every simulated step.
        let t = twin.pruned.totals();
        let reach = twin.pruned.config().reach_factor;
        assert!(t.reruns_unpruned == 0 && t.max_step_ratio > 0.99 && t.max_step_ratio <= reach, "{name}: {t:?}");
    }
}

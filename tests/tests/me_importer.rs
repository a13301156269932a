//! The importer's Model Exchange path (`agv fmu simulate --interface me`, `agv::fmu::me`) on
//! the plant FMU: the structure `agv fmu info` shows, and our Dormand-Prince integrator with
//! event location against the FMU's own CS step on the same piecewise-constant inputs (the
//! runs of `me_crosscheck.rs`, where fmpy's CVODE integrates instead). Tolerances as there:
//! rtol x distance in torque mode; in powertrain mode 0.1 m and the same shifts, each within
//! one CS step.
//!
//! Needs the FMU of `scripts/build-fmu.sh`.

use agv::fmu::input::InputTable;
use agv::fmu::me::{simulate_me, MeStructure};
use agv::fmu::simulate::{simulate, SimulateOptions, SimulationResult};
use agv::fmu::{Fmu, Interface};
use std::path::PathBuf;

fn fmu_path() -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(p.is_file(), "{} is missing: run scripts/build-fmu.sh (the test script does this)", p.display());
    p
}

fn options(fmu: &Fmu, csv: &str, stop: f64, params: &[(&str, &str)]) -> SimulateOptions {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("inputs.csv");
    std::fs::write(&path, csv).unwrap();
    SimulateOptions {
        start_time: 0.0,
        stop_time: stop,
        step: 0.01,
        params: params.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
        input: Some(InputTable::from_path(&path, fmu.description()).unwrap()),
    }
}

fn last(r: &SimulationResult, name: &str) -> f64 {
    r.rows.last().unwrap()[r.column(name).unwrap()]
}

fn shifts(r: &SimulationResult) -> Vec<(f64, f64, f64)> {
    let g = r.column("gear").unwrap();
    r.rows.windows(2).filter(|w| w[1][g] != w[0][g]).map(|w| (w[1][0], w[0][g], w[1][g])).collect()
}

#[test]
fn info_structure_lists_the_states_and_indicators() {
    let me = MeStructure::of_fmu(&fmu_path()).unwrap().expect("the plant FMU has <ModelExchange>");
    assert_eq!((me.model_identifier.as_str(), me.states, me.event_indicators), ("agv_plant", 37, 16));
}

#[test]
fn dormand_prince_with_events_agrees_with_the_cs_step() {
    let fmu = Fmu::open(&fmu_path()).unwrap();
    let me_fmu = Fmu::open_for(&fmu_path(), Interface::ModelExchange).unwrap();
    let rtol = 1e-6;

    // Table 3.1 in torque mode, the steering held over 0.1 s (input events at every change).
    let mut csv = String::from("time,steering_angle,drive_torque\n");
    for k in 0..500 {
        let (t0, t1) = (0.1 * k as f64, 0.1 * (k + 1) as f64);
        let s = 2f64.to_radians() * (2.0 * std::f64::consts::PI * 0.2 * t0).sin();
        csv += &format!("{t0},{s},560\n{t1},{s},560\n");
    }
    let o = options(&fmu, &csv, 50.0, &[("use_powertrain", "false"), ("initial_speed", "20")]);
    let cs = simulate(&fmu, &o).unwrap();
    let (me, stats) = simulate_me(&me_fmu, &o, rtol).unwrap();
    assert_eq!(me.rows.len(), cs.rows.len(), "the same output points");
    let dist = (last(&cs, "x") - cs.rows[0][cs.column("x").unwrap()]).hypot(last(&cs, "y"));
    let dp = (last(&me, "x") - last(&cs, "x")).hypot(last(&me, "y") - last(&cs, "y"));
    println!("Table 3.1: ME - CS {dp:.3e} m over {dist:.1} m; {stats:?}");
    assert!(dist > 900.0 && last(&cs, "y").abs() > 50.0, "the run drove and steered");
    assert!(dp <= rtol * dist, "final positions differ by {dp} m");
    assert!((last(&me, "U") - last(&cs, "U")).abs() <= rtol * last(&cs, "U"));
    assert!(stats.time_events >= 499, "every input change is an event: {stats:?}");

    // Full throttle from rest, then full brake.
    let csv = "time,throttle,brake\n0,1,0\n30,1,0\n30,0,1\n40,0,1\n";
    let o = options(&fmu, csv, 40.0, &[("use_powertrain", "true")]);
    let cs = simulate(&fmu, &o).unwrap();
    let (me, stats) = simulate_me(&me_fmu, &o, rtol).unwrap();
    let dp = (last(&me, "x") - last(&cs, "x")).hypot(last(&me, "y") - last(&cs, "y"));
    let (sm, sc) = (shifts(&me), shifts(&cs));
    println!("powertrain: ME - CS {dp:.3e} m; shifts ME {sm:?}, CS {sc:?}; {stats:?}");
    assert!(dp <= 0.1, "final positions differ by {dp} m");
    assert!(last(&me, "U") < 0.05 && last(&cs, "U") < 0.05, "both stopped");
    let gears: Vec<f64> = std::iter::once(sm[0].1).chain(sm.iter().map(|s| s.2)).collect();
    assert_eq!(gears, [1.0, 2.0, 3.0, 4.0, 3.0, 2.0, 1.0], "through every gear up and back down");
    assert_eq!(sm.len(), sc.len());
    for (a, b) in sm.iter().zip(&sc) {
        assert_eq!((a.1, a.2), (b.1, b.2));
        assert!((a.0 - b.0).abs() <= 0.01 + 1e-9, "shift {a:?} (ME) against {b:?} (CS)");
    }
    assert!(stats.state_events >= 6, "the shifts are state events: {stats:?}");
}

#[test]
fn bad_tolerances_are_refused_with_a_message() {
    let fmu = Fmu::open_for(&fmu_path(), Interface::ModelExchange).unwrap();
    let o = options(&fmu, "time,throttle\n0,0\n", 1.0, &[]);
    for rtol in [0.0, -1.0, f64::NAN, 2.0] {
        let e = simulate_me(&fmu, &o, rtol).unwrap_err().to_string();
        assert!(e.contains("relative tolerance"), "{e}");
    }
    // The Model Exchange integrator needs the FMU loaded for Model Exchange.
    let cs = Fmu::open(&fmu_path()).unwrap();
    let e = simulate_me(&cs, &o, 1e-6).unwrap_err();
    assert!(format!("{e:#}").contains("opened for Co-Simulation"), "{e:#}");
    let e = simulate(&fmu, &o).unwrap_err().to_string();
    assert!(e.contains("opened for Model Exchange"), "{e}");
}

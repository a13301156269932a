//! End to end: the plant FMU (built by `scripts/build-fmu.sh` into
//! `<workspace>/target/fmu/agv_plant.fmu`) through the importer: open and inspect it,
//! simulate it through the `agv fmu simulate` command, save/restore and serialise its
//! state, and check that a NaN input is refused.

use std::path::PathBuf;

use agv::fmu::input::InputTable;
use agv::fmu::simulate::{simulate, SimulateOptions};
use agv::fmu::{Causality, Fmu, FmuError, FmuInstance, VarType};
use clap::Parser as _;

/// The FMU, or a failure telling how to build it (never a silent skip).
fn plant_fmu() -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    assert!(
        p.is_file(),
        "{} is missing: build the plant FMU first with scripts/build-fmu.sh (the test script does this)",
        p.display()
    );
    p
}

fn open() -> Fmu {
    Fmu::open(&plant_fmu()).expect("the plant FMU opens")
}

/// Sinusoidal steering (amplitude 2 deg, 0.5 Hz) and constant throttle, as input CSV.
fn input_csv() -> String {
    let mut s = String::from("time [s],steering_angle [deg],throttle\n");
    for i in 0..=40 {
        let t = f64::from(i) * 0.05;
        s.push_str(&format!("{t},{},{}\n", 2.0 * (std::f64::consts::PI * t).sin(), 0.3));
    }
    s
}

#[test]
fn info_lists_the_interface_and_every_function_resolves() {
    let fmu = open();
    let md = fmu.description();
    assert_eq!(md.fmi_version, "2.0");
    let cs = md.co_simulation.as_ref().expect("the plant FMU has <CoSimulation>");
    assert_eq!(cs.model_identifier, "agv_plant");
    assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
    assert_eq!(md.model_identifier(agv::fmu::Interface::ModelExchange), Some("agv_plant"));
    for name in ["steering_angle", "throttle", "brake", "drive_torque"] {
        let v = md.variable(name).unwrap_or_else(|| panic!("input {name} missing"));
        assert_eq!((v.causality, v.var_type), (Causality::Input, VarType::Real), "{name}");
    }
    for name in ["x", "y", "U"] {
        let v = md.variable(name).unwrap_or_else(|| panic!("output {name} missing"));
        assert_eq!(v.causality, Causality::Output, "{name}");
    }
    assert_eq!(md.variable("steering_angle").unwrap().unit.as_deref(), Some("rad"));
    assert!(
        fmu.library().missing_optional().is_empty(),
        "our FMU exports every function: {:?}",
        fmu.library().missing_optional()
    );
    let text = agv::cli::fmu::render_info(md);
    assert!(text.contains("steering_angle") && text.contains("canGetAndSetFMUstate"), "{text}");
}

#[test]
fn simulate_two_seconds_through_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    let output = dir.path().join("out.csv");
    std::fs::write(&input, input_csv()).unwrap();
    let fmu = plant_fmu();
    let args = [
        "agv",
        "fmu",
        "simulate",
        fmu.to_str().unwrap(),
        "--stop-time",
        "2",
        "--step",
        "0.01",
        "--input",
        input.to_str().unwrap(),
        "--param",
        "initial_speed=15",
        "--param",
        "use_powertrain=true",
        "--output",
        output.to_str().unwrap(),
    ];
    agv::cli::run(agv::cli::Cli::parse_from(args)).expect("agv fmu simulate runs");
    let mut rdr = csv::Reader::from_path(&output).unwrap();
    let headers = rdr.headers().unwrap().clone();
    assert_eq!(&headers[0], "time [s]");
    assert!(headers.iter().any(|h| h == "x [m]") && headers.iter().any(|h| h == "U [m/s]"), "{headers:?}");
    let rows: Vec<Vec<f64>> =
        rdr.records().map(|r| r.unwrap().iter().map(|c| c.parse::<f64>().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 201, "one row at the start and one per step");
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[200][0] - 2.0).abs() < 1e-12);
    let x = headers.iter().position(|h| h == "x [m]").unwrap();
    let u = headers.iter().position(|h| h == "U [m/s]").unwrap();
    assert!((rows[0][u] - 15.0).abs() < 1e-9, "initial_speed was applied: U(0) = {}", rows[0][u]);
    assert!(rows[200][x] > rows[0][x] + 20.0, "the truck moved forward: x {} -> {}", rows[0][x], rows[200][x]);
    assert!(rows.iter().flatten().all(|v| v.is_finite()));

    // The same run through the library gives the same numbers as the CSV (full precision).
    let fmu = open();
    let table = InputTable::from_reader(input_csv().as_bytes(), fmu.description()).unwrap();
    let opts = SimulateOptions {
        start_time: 0.0,
        stop_time: 2.0,
        step: 0.01,
        params: vec![("initial_speed".into(), "15".into()), ("use_powertrain".into(), "true".into())],
        input: Some(table),
    };
    let res = simulate(&fmu, &opts).unwrap();
    assert_eq!(res.rows, rows, "CSV output round-trips every value bit for bit");
}

#[test]
fn simulate_refuses_bad_requests_clearly() {
    let fmu = open();
    let run = |params: Vec<(&str, &str)>| {
        let opts = SimulateOptions {
            start_time: 0.0,
            stop_time: 0.1,
            step: 0.01,
            params: params.into_iter().map(|(a, b)| (a.to_owned(), b.to_owned())).collect(),
            input: None,
        };
        format!("{:#}", simulate(&fmu, &opts).unwrap_err())
    };
    assert!(run(vec![("x", "1")]).contains("cannot be set"), "setting an output");
    assert!(run(vec![("nope", "1")]).contains("no variable named \"nope\""));
    assert!(run(vec![("initial_speed", "fast")]).contains("cannot parse \"fast\""));
    assert!(run(vec![("initial_speed", "NaN")]).contains("non-finite"));
    assert!(run(vec![("use_powertrain", "maybe")]).contains("true/false"));
}

/// Steer sinusoidally and record (x, y, U, psi) per step.
fn run_to(inst: &mut FmuInstance, t_end: f64, h: f64) -> Vec<[f64; 4]> {
    let steer = inst.value_reference("steering_angle", VarType::Real).unwrap();
    let outs = inst.value_references(&["x", "y", "U", "psi"], VarType::Real).unwrap();
    let mut y = [0.0; 4];
    let mut rec = Vec::new();
    while inst.time() < t_end - 1e-9 {
        let t = inst.time();
        inst.set_real(&[steer], &[0.05 * (2.0 * t).sin()]).unwrap();
        inst.step(h).unwrap();
        inst.get_real_into(&outs, &mut y).unwrap();
        rec.push(y);
    }
    rec
}

fn started(fmu: &Fmu, name: &str) -> FmuInstance {
    let mut inst = fmu.instantiate(name).unwrap();
    inst.set_real_by_name("initial_speed", 20.0).unwrap();
    inst.initialize(0.0, None).unwrap();
    inst
}

#[test]
fn state_restore_and_serialisation_replay_exactly() {
    let fmu = open();
    let mut a = started(&fmu, "a");
    run_to(&mut a, 0.5, 0.01);
    let t1 = a.time();
    let saved = a.get_state().unwrap();
    let first = run_to(&mut a, 1.0, 0.01);
    assert_eq!(first.len(), 50);
    a.set_state_at(&saved, t1).unwrap();
    let again = run_to(&mut a, 1.0, 0.01);
    assert_eq!(first, again, "restored state replays bit for bit");

    let bytes = a.serialize_state(&saved).unwrap();
    assert!(!bytes.is_empty());
    let mut b = started(&fmu, "b");
    let state = b.deserialize_state(&bytes).unwrap();
    b.set_state_at(&state, t1).unwrap();
    let fresh = run_to(&mut b, 1.0, 0.01);
    assert_eq!(first, fresh, "a serialised state restored into a fresh instance replays bit for bit");
}

#[test]
fn a_nan_input_is_an_error() {
    let fmu = open();
    let mut inst = started(&fmu, "nan");
    // By name, the wrapper refuses it before the FMU sees it: the instance stays usable.
    let e = inst.set_real_by_name("throttle", f64::INFINITY).unwrap_err();
    assert!(matches!(e, FmuError::NonFinite { .. }), "{e}");
    inst.step(0.01).unwrap();
    assert!((inst.last_successful_time().unwrap() - 0.01).abs() < 1e-12, "fmi2GetRealStatus answers");
    assert!(!inst.terminated().unwrap());
    // By value reference it reaches the FMU, which answers fmi2Error (and logs why).
    let steer = inst.value_reference("steering_angle", VarType::Real).unwrap();
    let e = inst.set_real(&[steer], &[f64::NAN]).unwrap_err();
    assert!(
        matches!(e, FmuError::Status { status: fmi_sys::fmi2Status::fmi2Error, .. }),
        "the FMU itself refuses NaN: {e}"
    );
    assert!(e.to_string().starts_with("fmi2SetReal failed with fmi2Error"), "{e}");
}

#[test]
fn an_out_of_range_input_names_its_bounds_as_numbers() {
    // throttle has min 0 and max 1; the FMU's refusal reaches the user through the importer.
    let fmu = open();
    let mut inst = started(&fmu, "range");
    let throttle = inst.value_reference("throttle", VarType::Real).unwrap();
    let e = inst.set_real(&[throttle], &[1.5]).unwrap_err().to_string();
    assert!(e.contains("value 1.5 of throttle is outside [min, max] = [0, 1]"), "{e}");
    assert!(!e.contains("Some(") && !e.contains("None"), "no Rust Option syntax in the message: {e}");
}

#[test]
fn a_wrong_guid_is_reported_without_rust_option_syntax() {
    // The plant's library instantiated under another description's GUID.
    let fmu = open();
    let mut md = (**fmu.description()).clone();
    md.guid = "{not-this-fmu}".into();
    let e = FmuInstance::instantiate(fmu.library().clone(), std::sync::Arc::new(md), None, "g", Default::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("wrong GUID \"{not-this-fmu}\", expected"), "{e}");
    assert!(!e.contains("Some("), "{e}");
}

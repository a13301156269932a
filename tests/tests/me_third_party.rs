//! The importer on a Model-Exchange-only FMU that it did not build: the bouncing ball of
//! `tests/fixtures/bouncing_ball_me.c` (hand-written C, no Co-Simulation function at all),
//! compiled here with the system C compiler and packed as an .fmu.
//!
//! `agv fmu simulate` picks Model Exchange for it by itself, refuses `--interface cs` with a
//! hint, and its Dormand-Prince run with state events (the bounces) and time events (a
//! tick every 0.25 s) is checked against the closed-form solution: between bounces the
//! ball's height is a parabola, which a 5th-order Runge-Kutta method integrates exactly, so
//! the only error left is the located bounce time (bisected to 1e-12 s); a bound of 1e-8 m
//! and 1e-8 m/s leaves a wide margin over that and still fails on any missed or misplaced
//! bounce (the speed jumps by several m/s there).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use agv::fmu::{Fmu, Interface, OpenError};
use clap::Parser as _;

const DESCRIPTION: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="bouncing_ball" guid="{ball-0001}"
  generationTool="hand-written C" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="ball" completedIntegratorStepNotNeeded="true"/>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="h" valueReference="0" causality="output" initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="1" initial="calculated"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="2" causality="output" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="3" initial="calculated"><Real derivative="3"/></ScalarVariable>
    <ScalarVariable name="g" valueReference="4" causality="parameter" variability="fixed"><Real start="9.81"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="5" causality="parameter" variability="fixed"><Real start="0.7"/></ScalarVariable>
    <ScalarVariable name="bounces" valueReference="6" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="ticks" valueReference="7" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="period" valueReference="8" causality="parameter" variability="fixed"><Real start="0.25"/></ScalarVariable>
    <ScalarVariable name="h0" valueReference="9" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="3"/><Unknown index="7"/><Unknown index="8"/></Outputs>
    <Derivatives><Unknown index="2"/><Unknown index="4"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>
"#;

/// Compile the ball (with the C preprocessor `defines`) and pack it as `<dir>/ball.fmu`.
fn build_ball_with(dir: &Path, defines: &[&str]) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bouncing_ball_me.c");
    let so = dir.join("ball.so");
    let out = Command::new("cc")
        .args(["-shared", "-fPIC", "-O1", "-fvisibility=hidden", "-o"])
        .arg(&so)
        .arg(&src)
        .arg("-lm")
        .args(defines.iter().map(|d| format!("-D{d}")))
        .output()
        .expect("a C compiler (cc) is needed to build the test FMU");
    assert!(out.status.success(), "cc failed: {}", String::from_utf8_lossy(&out.stderr));
    let fmu = dir.join("ball.fmu");
    let mut w = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    w.start_file("modelDescription.xml", opts).unwrap();
    w.write_all(DESCRIPTION.as_bytes()).unwrap();
    w.start_file("binaries/linux64/ball.so", opts).unwrap();
    w.write_all(&std::fs::read(&so).unwrap()).unwrap();
    w.finish().unwrap();
    fmu
}

fn build_ball(dir: &Path) -> PathBuf {
    build_ball_with(dir, &[])
}

/// The closed-form height and speed at `t`, and the bounces so far.
fn exact(t: f64, h0: f64, g: f64, e: f64) -> (f64, f64, i32) {
    let t1 = (2.0 * h0 / g).sqrt();
    if t < t1 {
        return (h0 - 0.5 * g * t * t, -g * t, 0);
    }
    // After bounce k at t_k the ball leaves the ground at w_k = e^k g t1.
    let (mut tk, mut w, mut k) = (t1, e * g * t1, 1);
    while t >= tk + 2.0 * w / g {
        tk += 2.0 * w / g;
        w *= e;
        k += 1;
    }
    let s = t - tk;
    (w * s - 0.5 * g * s * s, w - g * s, k)
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut rdr = csv::Reader::from_path(path).unwrap();
    let headers = rdr.headers().unwrap().iter().map(str::to_owned).collect();
    let rows = rdr.records().map(|r| r.unwrap().iter().map(|c| c.parse::<f64>().unwrap()).collect()).collect();
    (headers, rows)
}

#[test]
fn a_model_exchange_only_fmu_opens_for_model_exchange_only() {
    let dir = tempfile::tempdir().unwrap();
    let path = build_ball(dir.path());

    let md = Fmu::read_model_description(&path).unwrap();
    assert_eq!(md.interfaces(), [Interface::ModelExchange]);
    let text = agv::cli::fmu::render_info(&md);
    assert!(text.contains("Interfaces        Model Exchange\n"), "{text}");
    assert!(text.contains("Model Exchange    modelIdentifier ball"), "{text}");
    let me = agv::fmu::me::MeStructure::of_fmu(&path).unwrap().unwrap();
    assert_eq!((me.states, me.event_indicators), (2, 1));

    let e = Fmu::open(&path).unwrap_err();
    assert!(matches!(e, OpenError::NoInterface { asked: Interface::CoSimulation, .. }), "{e}");
    assert!(
        e.to_string().contains("has no Co-Simulation interface") && e.to_string().contains("Model Exchange only"),
        "{e}"
    );

    // Loaded for Model Exchange, no Co-Simulation function is looked up (there are none).
    let fmu = Fmu::open_for(&path, Interface::ModelExchange).unwrap();
    assert_eq!(fmu.interface(), Interface::ModelExchange);
    let f = fmu.library().functions();
    assert!(f.me.is_some() && f.do_step.is_none() && f.get_real_status.is_none());
    let mut inst = fmu.instantiate("ball").unwrap();
    assert_eq!(inst.interface(), Interface::ModelExchange);
    inst.initialize(0.0, None).unwrap();
    let e = inst.step(0.1).unwrap_err().to_string();
    assert!(e.contains("fmi2DoStep is not available") && e.contains("Model Exchange"), "{e}");
}

#[test]
fn agv_fmu_simulate_integrates_the_bouncing_ball_as_the_closed_form_says() {
    let dir = tempfile::tempdir().unwrap();
    let path = build_ball(dir.path());
    let out = dir.path().join("ball.csv");
    let fmu = path.to_str().unwrap();
    let o = out.to_str().unwrap();

    // --interface cs is refused with the hint; no --interface picks Model Exchange.
    let e = agv::cli::run(agv::cli::Cli::parse_from(["agv", "fmu", "simulate", fmu, "--interface", "cs", "-o", o]))
        .unwrap_err();
    let e = format!("{e:#}");
    assert!(e.contains("use --interface me") && e.contains("no Co-Simulation interface"), "{e}");
    let (h0, g, e_rest) = (1.5, 9.81, 0.7);
    agv::cli::run(agv::cli::Cli::parse_from([
        "agv",
        "fmu",
        "simulate",
        fmu,
        "--stop-time",
        "2",
        "--step",
        "0.01",
        "--rtol",
        "1e-6",
        "--param",
        "h0=1.5",
        "-o",
        o,
    ]))
    .expect("agv fmu simulate runs the ME-only FMU");

    let (headers, rows) = read_csv(&out);
    assert_eq!(headers, ["time [s]", "h", "v", "bounces", "ticks"]);
    assert_eq!(rows.len(), 201, "one row at the start and one per step");
    let (mut worst_h, mut worst_v) = (0.0f64, 0.0f64);
    for r in &rows {
        let (t, h, v) = (r[0], r[1], r[2]);
        let (he, ve, k) = exact(t, h0, g, e_rest);
        worst_h = worst_h.max((h - he).abs());
        worst_v = worst_v.max((v - ve).abs());
        assert_eq!(r[3] as i32, k, "bounces at t = {t}");
        // A row on a time event holds the values just before it (the event is handled after).
        assert_eq!(r[4] as i32, ((t - 1e-9) / 0.25).floor().max(0.0) as i32, "ticks at t = {t}");
    }
    println!("bouncing ball: largest |h - exact| {worst_h:.2e} m, |v - exact| {worst_v:.2e} m/s");
    assert!(worst_h < 1e-8 && worst_v < 1e-8, "h off by {worst_h} m, v by {worst_v} m/s");
    assert_eq!(rows.last().unwrap()[3], 3.0, "three bounces in 2 s from 1.5 m");
}

#[test]
fn a_chattering_fmu_stops_with_an_error_instead_of_hanging() {
    // dh/dt = -sign(h) from h0 = 1: at t = 1 s every step crosses h = 0 and is pushed back.
    let dir = tempfile::tempdir().unwrap();
    let path = build_ball_with(dir.path(), &["CHATTER"]);
    let out = dir.path().join("ball.csv");
    let started = std::time::Instant::now();
    let e = agv::cli::run(agv::cli::Cli::parse_from([
        "agv",
        "fmu",
        "simulate",
        path.to_str().unwrap(),
        "--stop-time",
        "2",
        "-o",
        out.to_str().unwrap(),
    ]))
    .unwrap_err();
    let e = format!("{e:#}");
    let secs = started.elapsed().as_secs_f64();
    println!("{e} after {secs:.2} s");
    assert!(
        e.contains("event indicators chatter at t = 1") || e.contains("event indicators chatter at t = 0.99"),
        "{e}"
    );
    assert!(secs < 30.0, "it stopped promptly ({secs} s)");
}

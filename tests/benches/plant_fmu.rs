//! Benchmark (not a test): the 50 s sinusoidal steering manoeuvre of Table 3.1 at 20 m/s
//! (2 deg at 0.2 Hz, torque mode, constant wheel torque) on the plant FMU through the
//! importer, communication step 0.01 s, reading every output at every step as the closed
//! loop does. Side by side in the same run: the same manoeuvre on the model code directly,
//! so the ratio shows the cost of the FMI boundary. The thesis's MATLAB 14-DoF model took
//! 14.17 s (Table 3.1); the goal is at most 0.1 s on one core.
//!
//! Run: scripts/build-fmu.sh && cargo bench -p agv-tests --bench plant_fmu

use agv::fmu::{Fmu, VarType};
use std::path::PathBuf;
use std::time::Instant;

mod common;
use common::{load_average, median};

const T_END: f64 = 50.0;
const H: f64 = 0.01;

fn steer(t: f64) -> f64 {
    2f64.to_radians() * (2.0 * std::f64::consts::PI * 0.2 * t).sin()
}

fn through_fmu(fmu: &Fmu) -> (f64, f64) {
    let mut inst = fmu.instantiate("bench").unwrap();
    inst.set_real_by_name("initial_speed", 20.0).unwrap();
    inst.set("use_powertrain", &agv::fmu::Value::Boolean(false)).unwrap();
    inst.initialize(0.0, Some(T_END)).unwrap();
    let inputs = [
        inst.value_reference("steering_angle", VarType::Real).unwrap(),
        inst.value_reference("drive_torque", VarType::Real).unwrap(),
    ];
    let outs: Vec<u32> =
        fmu.description().outputs().filter(|v| v.var_type == VarType::Real).map(|v| v.value_reference).collect();
    let mut buf = vec![0.0; outs.len()];
    let n = (T_END / H).round() as usize;
    let t0 = Instant::now();
    for k in 0..n {
        let t = k as f64 * H;
        inst.set_real(&inputs, &[steer(t), 560.0]).unwrap();
        inst.do_step(t, H).unwrap();
        inst.get_real_into(&outs, &mut buf).unwrap();
    }
    (t0.elapsed().as_secs_f64(), buf[0])
}

fn direct() -> (f64, f64) {
    let mut p = agv_plant::plant::Plant::new();
    p.start.initial_speed = 20.0;
    p.start.use_powertrain = false;
    p.init().unwrap();
    let n = (T_END / H).round() as usize;
    let t0 = Instant::now();
    for k in 0..n {
        let t = k as f64 * H;
        p.inputs.steering_angle = steer(t);
        p.inputs.drive_torque = 560.0;
        p.step(H).unwrap();
    }
    (t0.elapsed().as_secs_f64(), p.outputs().x)
}

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    let fmu = Fmu::open(&path).unwrap_or_else(|e| panic!("{}: {e}; run scripts/build-fmu.sh first", path.display()));
    let runs = 11;
    let (mut tf, mut td) = (Vec::new(), Vec::new());
    let (mut xf, mut xd) = (0.0, 0.0);
    for _ in 0..runs {
        let (a, x) = through_fmu(&fmu);
        tf.push(a);
        xf = x;
        let (b, y) = direct();
        td.push(b);
        xd = y;
    }
    let (mf, md) = (median(tf), median(td));
    println!(
        "plant_fmu: 50 s sinusoidal steering at 20 m/s, step {H} s, {runs} runs each, interleaved; load average {}",
        load_average()
    );
    println!(
        "  through the importer: median {:.1} ms ({:.0}x real time; thesis MATLAB 14.17 s, {:.0}x slower)",
        mf * 1e3,
        T_END / mf,
        14.172 / mf
    );
    println!(
        "  model code directly:  median {:.1} ms; FMI boundary overhead {:.1} %",
        md * 1e3,
        (mf / md - 1.0) * 100.0
    );
    println!("  final x: FMU {xf:.6} m, direct {xd:.6} m");
    assert!((xf - xd).abs() < 1e-9, "the FMU and the model code disagree");
}

//! Benchmark (not a test): the plant FMU's two interfaces on the same runs through our
//! importer: Co-Simulation (`agv fmu simulate`, the FMU's RK4) beside Model Exchange
//! (`agv fmu simulate --interface me`, the importer's Dormand-Prince 5(4) with events, rtol
//! 1e-6). The runs are those of `tests/tests/me_importer.rs`: Table 3.1 in torque mode with
//! the steering held over 0.1 s (50 s), and full throttle then full brake in powertrain mode
//! (40 s); outputs every 10 ms. The same runs through fmpy's CVODE:
//! `.venv/bin/python scripts/me-crosscheck.py --fmu target/fmu/agv_plant.fmu --repeat 5`.
//!
//! Run: scripts/build-fmu.sh && cargo bench -p agv-tests --bench model_exchange

use agv::fmu::input::InputTable;
use agv::fmu::me::simulate_me;
use agv::fmu::simulate::{simulate, SimulateOptions};
use agv::fmu::{Fmu, Interface};
use std::path::PathBuf;
use std::time::Instant;

fn options(fmu: &Fmu, dir: &std::path::Path, csv: &str, stop: f64, params: &[(&str, &str)]) -> SimulateOptions {
    let path = dir.join(format!("inputs-{stop}.csv"));
    std::fs::write(&path, csv).unwrap();
    SimulateOptions {
        start_time: 0.0,
        stop_time: stop,
        step: 0.01,
        params: params.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
        input: Some(InputTable::from_path(&path, fmu.description()).unwrap()),
    }
}

fn best(n: usize, mut f: impl FnMut()) -> f64 {
    (0..n)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    let fmu = Fmu::open(&path).expect("run scripts/build-fmu.sh first");
    let me_fmu = Fmu::open_for(&path, Interface::ModelExchange).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut table31 = String::from("time,steering_angle,drive_torque\n");
    for k in 0..500 {
        let (t0, t1) = (0.1 * k as f64, 0.1 * (k + 1) as f64);
        let s = 2f64.to_radians() * (2.0 * std::f64::consts::PI * 0.2 * t0).sin();
        table31 += &format!("{t0},{s},560\n{t1},{s},560\n");
    }
    let runs = [
        (
            "Table 3.1 (torque mode, 50 s)",
            options(&fmu, dir.path(), &table31, 50.0, &[("use_powertrain", "false"), ("initial_speed", "20")]),
        ),
        (
            "full throttle then full brake (powertrain mode, 40 s)",
            options(
                &fmu,
                dir.path(),
                "time,throttle,brake\n0,1,0\n30,1,0\n30,0,1\n40,0,1\n",
                40.0,
                &[("use_powertrain", "true")],
            ),
        ),
    ];
    for (name, o) in &runs {
        let cs = best(5, || {
            simulate(&fmu, o).unwrap();
        });
        let mut stats = None;
        let me = best(5, || {
            stats = Some(simulate_me(&me_fmu, o, 1e-6).unwrap().1);
        });
        println!(
            "{name}: CS {:.1} ms, ME (DOPRI5, rtol 1e-6) {:.1} ms ({:.1}x), {:?}",
            1e3 * cs,
            1e3 * me,
            me / cs,
            stats.unwrap()
        );
    }
}

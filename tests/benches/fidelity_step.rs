//! Benchmark (not a test): one step of the exhaustive-search MPC (n_p = 4, n_s = 5: 625
//! leaves) with each of the five prediction models, at the start of MAP A (20 m/s, T_p =
//! 6.48 s) and MAP C (30 m/s, T_p = 9.19 s), with the search's default threads (the
//! machine's cores). The 14-DoF predictor's step should stay within T_e = 0.5 s.
//!
//! Run: scripts/build-fmu.sh && cargo bench -p agv-tests --bench fidelity_step

use agv::characterize::Limits;
use agv::control::{Controller, Observation, VehicleState};
use agv::fmu::Fmu;
use agv::perception::P2;
use agv::scenario::Scenario;
use agv::search::study::{self, Overrides};
use agv::search::ModelKind;
use agv::sim::plant::{PlantConfig, PlantFmu};
use std::path::PathBuf;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    let fmu = Fmu::open(&path).unwrap_or_else(|e| panic!("{}: {e}; run scripts/build-fmu.sh first", path.display()));
    let limits = Limits::default_hmmwv();
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    println!("fidelity_step: one MPC step per model, {cores} threads, median of the runs");
    for map in ["map-a", "map-c"] {
        let sc = Scenario::load(map).unwrap();
        let start = sc.start_pose();
        let speed = sc.start.speed;
        let cfg = PlantConfig {
            initial_speed: speed,
            initial_x: start.x,
            initial_y: start.y,
            initial_yaw: start.psi,
            ..Default::default()
        };
        let mut plant = PlantFmu::start(&fmu, "bench-plant", &cfg).unwrap();
        let o = *plant.outputs();
        let scan = sc.field().scan(P2::new(o.x, o.y), o.psi, &sc.lidar_config());
        let state = VehicleState { x: o.x, y: o.y, psi: o.psi, u: o.u, v: o.v, r: o.yaw_rate, delta: 0.0, a_x: o.a_x };
        for m in ModelKind::ALL {
            let (_, mut c) = study::setup(&fmu, sc.clone(), m, &limits, &Overrides::default()).unwrap();
            let runs = if m == ModelKind::FourteenDof { 5 } else { 11 };
            let mut times = Vec::new();
            let mut leaves = 0;
            for _ in 0..runs {
                if c.wants_plant_state() {
                    c.plant_state(plant.serialize().unwrap());
                }
                let t0 = Instant::now();
                let step = c.step(&Observation { t: 0.0, state, scan: &scan });
                times.push(t0.elapsed().as_secs_f64());
                leaves = step.solves[0].regions;
            }
            println!(
                "  {map} ({speed} m/s, T_p {:.2} s) {:>15}: median {:7.1} ms, max {:7.1} ms, {leaves} leaves",
                c.config().tp,
                m.name(),
                median(times.clone()) * 1e3,
                times.iter().copied().fold(0.0, f64::max) * 1e3
            );
        }
    }
}

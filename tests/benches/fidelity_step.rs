//! Benchmark (not a test): one step of the exhaustive-search MPC (n_p = 4, n_s = 5: 625
//! leaves) with each of the five prediction models, at the start of MAP A (20 m/s, T_p =
//! 6.48 s) and MAP C (30 m/s, T_p = 10.78 s), with the search's default threads (the
//! machine's cores), with the branch-and-bound (the default) and without it (every branch).
//! Each line gives both, the intervals simulated, and whether the two chose the same leaf
//! (steering, path and J to the bit). The 14-DoF predictor's step should stay within
//! T_e = 0.5 s. The load average is printed before and after (the machine may be shared).
//!
//! Run: scripts/build-fmu.sh && cargo bench -p agv-tests --bench fidelity_step

use agv::characterize::Limits;
use agv::control::{Controller, Observation, Step, VehicleState};
use agv::fmu::Fmu;
use agv::perception::P2;
use agv::scenario::Scenario;
use agv::search::study::{self, Overrides};
use agv::search::ModelKind;
use agv::sim::plant::{PlantConfig, PlantFmu};
use std::path::PathBuf;
use std::time::Instant;

mod common;
use common::{load_average, median};

/// The chosen leaf of a step, to the bit: J, the steering and the predicted path.
fn leaf(s: &Step) -> (u64, Vec<u64>, Vec<(u64, u64)>) {
    let plan = s.plan.as_ref().expect("the search records its plan");
    (
        s.solves[0].objective.to_bits(),
        plan.steering.iter().map(|d| d.to_bits()).collect(),
        plan.path.iter().map(|p| (p.0.to_bits(), p.1.to_bits())).collect(),
    )
}

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/agv_plant.fmu");
    let fmu = Fmu::open(&path).unwrap_or_else(|e| panic!("{}: {e}; run scripts/build-fmu.sh first", path.display()));
    let limits = Limits::default_hmmwv();
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    println!(
        "fidelity_step: one MPC step per model, {cores} threads, median of the runs; load average {}",
        load_average()
    );
    println!("  pruned: median / max [ms], intervals, leaves | full search: median / max [ms], intervals | same leaf");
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
            let runs = if m == ModelKind::FourteenDof { 5 } else { 11 };
            let mut line = Vec::new();
            let mut leaves = Vec::new();
            let mut tp = 0.0;
            for no_prune in [false, true] {
                let o = Overrides { no_prune, ..Default::default() };
                let (_, mut c) = study::setup(&fmu, sc.clone(), m, &limits, &o).unwrap();
                tp = c.config().tp;
                let mut times = Vec::new();
                let mut last = None;
                for _ in 0..runs {
                    if c.wants_plant_state() {
                        c.plant_state(plant.serialize().unwrap());
                    }
                    let t0 = Instant::now();
                    let step = c.step(&Observation { t: 0.0, state, scan: &scan });
                    times.push(t0.elapsed().as_secs_f64());
                    last = Some(step);
                }
                let step = last.expect("at least one run");
                let s = &step.solves[0];
                line.push(format!(
                    "{:7.1} / {:7.1} ms, {:3} intervals, {:3} leaves",
                    median(times.clone()) * 1e3,
                    times.iter().copied().fold(0.0, f64::max) * 1e3,
                    s.iterations,
                    s.regions
                ));
                leaves.push(leaf(&step));
            }
            println!(
                "  {map} ({speed} m/s, T_p {tp:.2} s) {:>15}: {} | {} | {}",
                m.name(),
                line[0],
                line[1],
                if leaves[0] == leaves[1] { "yes" } else { "NO" }
            );
        }
    }
    println!("load average after: {}", load_average());
}

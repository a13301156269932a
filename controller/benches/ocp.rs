//! Benchmark of the variable-speed 4-phase OCP (Ch. 6) solved by our SQP from the
//! centroid-polyline guess (cold) and, MPC-like, from the previous solution after the measured
//! initial state moved (warm), on one core (Clarabel runs single-threaded).

use agv::nlp::{SqpSettings, SqpSolver, WarmStart};
use agv::ocp::{catalog, Transcription};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let p = catalog::ch6_four_region(1, 8);
    let guess = p.guess.clone();
    let Ok(tr) = Transcription::new(p.ocp) else { return };
    let Ok(x0) = tr.initial_point(&guess) else { return };
    let solver = SqpSolver::new(SqpSettings::default());
    let cold = WarmStart { x: x0, ..Default::default() };
    let sol = solver.solve(&tr, &cold);
    eprintln!("ch6 4-phase: status {:?}, {} SQP iterations, J = {:.10e}", sol.status, sol.stats.iterations, sol.objective);
    let mut g = c.benchmark_group("ocp");
    g.sample_size(20);
    g.bench_function("variable_speed_4phase_cold", |b| b.iter(|| black_box(solver.solve(&tr, black_box(&cold)))));
    // MPC-like re-solve: the previous primal-dual solution as warm start for a problem whose
    // measured initial state moved (0.3 m lateral, 1 deg heading, +0.2 m/s).
    let p2 = catalog::ch6_four_region(1, 8);
    let mut ocp2 = p2.ocp;
    ocp2.initial_state[1] = Some(0.3);
    ocp2.initial_state[2] = Some(1f64.to_radians());
    ocp2.initial_state[3] = Some(15.2);
    let Ok(tr2) = Transcription::new(ocp2) else { return };
    let warm = sol.warm_start();
    let r2 = solver.solve(&tr2, &warm);
    eprintln!("ch6 4-phase warm re-solve: status {:?}, {} SQP iterations, {} QP iterations", r2.status, r2.stats.iterations, r2.stats.qp_iterations);
    g.bench_function("variable_speed_4phase_warm_perturbed", |b| b.iter(|| black_box(solver.solve(&tr2, black_box(&warm)))));
    let mpc = SqpSolver::new(SqpSettings::mpc());
    let r3 = mpc.solve(&tr2, &warm);
    eprintln!(
        "ch6 4-phase warm re-solve, MPC tolerances: status {:?}, {} SQP iterations, J = {:.10e} (tight: {:.10e})",
        r3.status, r3.stats.iterations, r3.objective, r2.objective
    );
    g.bench_function("variable_speed_4phase_warm_perturbed_mpc_tol", |b| b.iter(|| black_box(mpc.solve(&tr2, black_box(&warm)))));
    // Build + transcribe + guess, what the MPC pays per region sequence besides the solve.
    g.bench_function("variable_speed_4phase_transcribe", |b| {
        b.iter(|| {
            let p = catalog::ch6_four_region(1, 8);
            let g2 = p.guess.clone();
            let t = Transcription::new(p.ocp).ok();
            black_box(t.and_then(|t| t.initial_point(&g2).ok()))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

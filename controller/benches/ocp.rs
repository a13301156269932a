//! Benchmark of the variable-speed 4-phase OCP (Ch. 6) solved by our SQP from the
//! centroid-polyline guess (cold) and from its own solution (warm), on one core.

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
    let warm = sol.warm_start();
    g.bench_function("variable_speed_4phase_warm", |b| b.iter(|| black_box(solver.solve(&tr, black_box(&warm)))));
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

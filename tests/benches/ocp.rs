//! Benchmark (not a test): the OCP core on one core, both NLP solvers side by side in one run.
//!
//! Problems: the Ch. 5 constant-speed 2-DoF OCP over three regions (`ch5_three_region(2, 5)`)
//! and the Ch. 6 variable-speed 3-DoF OCP over four regions (`ch6_four_region(1, 8)`), each
//! solved cold from the catalog's guess and warm (MPC-like: the initial state moved, started
//! from the previous solution's primal-dual point). The goal of issue 5: the variable-speed
//! 4-phase OCP in <= 10 ms median, >= 5x faster than CasADi + IPOPT (whose times come from
//! `scripts/ocp-crosscheck.sh`).
//!
//! Run: cargo bench -p agv-tests --bench ocp [-- REPEATS]

use agv::nlp::sqp::SqpResult;
use agv::nlp::{IpmSettings, IpmSolver, SqpSettings, SqpSolver, WarmStart};
use agv::ocp::catalog::{self, Problem};
use agv::ocp::{OcpModel, Transcription};
use std::time::Instant;

#[derive(Clone, Copy, PartialEq)]
enum Solver {
    Sqp,
    Ipm,
}

fn solve<M: OcpModel>(s: Solver, tr: &Transcription<M>, w: &WarmStart) -> SqpResult {
    match s {
        Solver::Sqp => SqpSolver::new(SqpSettings::default()).solve(tr, w),
        Solver::Ipm => IpmSolver::new(IpmSettings::default()).solve(tr, w),
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Cold and warm medians [ms] of both solvers, interleaved so load drift hits both alike.
fn bench<M: OcpModel + Clone>(name: &str, p: Problem<M>, moved: &dyn Fn(&mut agv::ocp::Ocp<M>), repeats: usize) {
    let guess = p.guess.clone();
    let mut ocp2 = p.ocp.clone();
    moved(&mut ocp2);
    let tr = Transcription::new(p.ocp).expect("transcription");
    let tr2 = Transcription::new(ocp2).expect("transcription");
    let x0 = tr.initial_point(&guess).expect("guess");
    let cold_start = WarmStart { x: x0, ..Default::default() };
    let mut rows = Vec::new();
    for s in [Solver::Sqp, Solver::Ipm] {
        let first = solve(s, &tr, &cold_start);
        let warm = first.warm_start();
        let (mut cold, mut hot) = (Vec::new(), Vec::new());
        let (mut rc, mut rw) = (first.clone(), first.clone());
        for _ in 0..repeats {
            let t = Instant::now();
            rc = solve(s, &tr, &cold_start);
            cold.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            rw = solve(s, &tr2, &warm);
            hot.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let label = if s == Solver::Sqp { "sqp" } else { "ipm" };
        println!(
            "{name:18} {label}: cold {:?} J={:.8e} {} it median {:7.2} ms | warm {:?} J={:.8e} {} it median {:7.2} ms",
            rc.status, rc.objective, rc.stats.iterations, median(&mut cold), rw.status, rw.objective, rw.stats.iterations, median(&mut hot)
        );
        rows.push((median(&mut cold), median(&mut hot)));
    }
    println!("{name:18} sqp/ipm time ratio: cold {:.2}, warm {:.2}", rows[0].0 / rows[1].0, rows[0].1 / rows[1].1);
}

fn main() {
    let repeats: usize = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(10);
    bench(
        "ch5_2dof_3region",
        catalog::ch5_three_region(2, 5),
        &|o| {
            o.initial_state[1] = Some(0.2);
            o.initial_state[2] = Some(0.5f64.to_radians());
        },
        repeats,
    );
    bench(
        "ch6_3dof_4region",
        catalog::ch6_four_region(1, 8),
        &|o| {
            o.initial_state[1] = Some(0.3);
            o.initial_state[2] = Some(1f64.to_radians());
            o.initial_state[3] = Some(15.2);
        },
        repeats,
    );
}

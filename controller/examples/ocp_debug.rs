//! Developer aid: solve one catalog problem with per-iteration output.
//!
//! `ocp_debug ch5|ch6|bd3 INTERVALS DEGREE [MERIT_MEMORY PENALTY_INIT MIN_EIG]`
use agv::nlp::{SqpSettings, SqpSolver, WarmStart};
use agv::ocp::catalog::{self, Problem};
use agv::ocp::{OcpModel, Transcription};

fn run<M: OcpModel>(p: Problem<M>, settings: SqpSettings) {
    let g = p.guess.clone();
    let Ok(tr) = Transcription::new(p.ocp) else { return };
    let Ok(x0) = tr.initial_point(&g) else { return };
    let r = SqpSolver::new(settings).solve(&tr, &WarmStart { x: x0, ..Default::default() });
    eprintln!("{:?} J={:.12e} {:?}", r.status, r.objective, r.stats);
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let arg = |k: usize| a.get(k).map(|s| s.as_str());
    let i: usize = arg(2).and_then(|v| v.parse().ok()).unwrap_or(1);
    let d: usize = arg(3).and_then(|v| v.parse().ok()).unwrap_or(8);
    let mem: usize = arg(4).and_then(|v| v.parse().ok()).unwrap_or(4);
    let pen: f64 = arg(5).and_then(|v| v.parse().ok()).unwrap_or(1.0);
    let me: f64 = arg(6).and_then(|v| v.parse().ok()).unwrap_or(1e-6);
    let settings = SqpSettings::builder()
        .verbose(std::env::var("QUIET").is_err())
        .merit_memory(mem)
        .penalty_init(pen)
        .hess_min_eig(me)
        .max_iter(400)
        .build();
    match arg(1) {
        Some("ch5") => run(catalog::ch5_three_region(i, d), settings),
        Some("bd3") => run(catalog::bryson_denham_three_phase(d), settings),
        _ => run(catalog::ch6_four_region(i, d), settings),
    }
}

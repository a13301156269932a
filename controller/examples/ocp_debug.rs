//! Developer aid: solve one catalog problem verbosely (`ocp_debug ch6 INTERVALS DEGREE`).
use agv::nlp::{SqpSettings, SqpSolver, WarmStart};
use agv::ocp::{catalog, Transcription};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let i: usize = a.get(2).and_then(|v| v.parse().ok()).unwrap_or(1);
    let d: usize = a.get(3).and_then(|v| v.parse().ok()).unwrap_or(8);
    let p = if a.get(1).map(|s| s.as_str()) == Some("ch5") { None } else { Some(catalog::ch6_four_region(i, d)) };
    let mem: usize = a.get(4).and_then(|v| v.parse().ok()).unwrap_or(4);
    let pen: f64 = a.get(5).and_then(|v| v.parse().ok()).unwrap_or(1.0);
    let me: f64 = a.get(6).and_then(|v| v.parse().ok()).unwrap_or(1e-8);
    let settings = SqpSettings::builder().verbose(true).merit_memory(mem).penalty_init(pen).hess_min_eig(me).build();
    if let Some(p) = p {
        let g = p.guess.clone();
        let Ok(tr) = Transcription::new(p.ocp) else { return };
        let Ok(x0) = tr.initial_point(&g) else { return };
        let r = SqpSolver::new(settings).solve(&tr, &WarmStart { x: x0, ..Default::default() });
        eprintln!("{:?} {:?}", r.status, r.stats);
    } else {
        let p = catalog::ch5_three_region(i, d);
        let g = p.guess.clone();
        let Ok(tr) = Transcription::new(p.ocp) else { return };
        let Ok(x0) = tr.initial_point(&g) else { return };
        let r = SqpSolver::new(settings).solve(&tr, &WarmStart { x: x0, ..Default::default() });
        eprintln!("{:?} {:?}", r.status, r.stats);
    }
}

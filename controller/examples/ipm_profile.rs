//! Developer aid: where the interior point's time goes on the cross-check's cold problems.
//!
//! `ipm_profile [REPEATS]`: per problem, the median solve time with the KKT analysis done in
//! every solve (as the cross-check runs) and kept between solves, and the median split into
//! functions and Jacobians, Hessians, KKT factorisations and solves, and the rest.
//! The interior point runs with the cross-check's settings (`common::crosscheck_ipm`);
//! `AGV_IPM_MU_STRATEGY=monotone` uses the monotone barrier update instead of the MPC's.
#[path = "common/mod.rs"]
mod common;

use agv::nlp::{IpmSettings, IpmSolver, KktCache, MuStrategy, Nlp, NlpResult, WarmStart};
use agv::ocp::catalog::{self, Problem};
use agv::ocp::{OcpModel, Transcription};
use std::sync::Arc;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn profile<M: OcpModel>(p: Problem<M>, name: &str, st: &IpmSettings, repeats: usize) {
    if std::env::var("ONLY").is_ok_and(|o| o != name) {
        return;
    }
    let Ok(tr) = Transcription::new(p.ocp) else { return };
    let Ok(x0) = tr.initial_point(&p.guess) else { return };
    let warm = WarmStart { x: x0, ..Default::default() };
    let uncached = IpmSolver::with_cache(st.clone(), Arc::new(KktCache::new(0)));
    let cached = IpmSolver::new(st.clone());
    let (mut tu, mut tc, mut parts) = (Vec::new(), Vec::new(), [Vec::new(), Vec::new(), Vec::new()]);
    let mut last: Option<NlpResult> = None;
    for _ in 0..repeats {
        let t = Instant::now();
        let r = uncached.solve(&tr, &warm);
        tu.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        let rc = cached.solve(&tr, &warm);
        tc.push(t.elapsed().as_secs_f64() * 1e3);
        parts[0].push(r.stats.time_eval * 1e3);
        parts[1].push(r.stats.time_hess * 1e3);
        parts[2].push(r.stats.time_step * 1e3);
        last = Some(rc);
    }
    let r = last.expect("one solve");
    let [e, h, s] = parts.map(median);
    let (u, c) = (median(tu), median(tc));
    println!(
        "{name:26} n={:4} m={:4} it={:3} fact={:3} uncached {u:7.3} ms cached {c:7.3} | eval {e:6.3} hess {h:6.3} kkt {s:6.3} rest {:6.3}",
        tr.n(),
        tr.m(),
        r.stats.iterations,
        r.stats.kkt_factorizations,
        u - e - h - s
    );
}

fn main() {
    let repeats = std::env::args().nth(1).and_then(|v| v.parse().ok()).unwrap_or(20);
    let mut st = common::crosscheck_ipm();
    if std::env::var("AGV_IPM_MU_STRATEGY").as_deref() == Ok("monotone") {
        st.mu_strategy = MuStrategy::Monotone;
    }
    profile(catalog::bryson_denham(3, 4), "bryson_denham", &st, repeats);
    profile(catalog::bryson_denham(1, 30), "bryson_denham_p30", &st, repeats);
    profile(catalog::min_time_double_integrator(10, 5), "min_time_double_integrator", &st, repeats);
    profile(catalog::min_time_two_phase(4), "min_time_2phase", &st, repeats);
    profile(catalog::bryson_denham_three_phase(6), "bryson_denham_3phase", &st, repeats);
    profile(catalog::ch5_three_region(2, 5), "ch5_2dof_3region", &st, repeats);
    profile(agv::mpc::constant_speed::corridor_problem(), "ch5_mpc_3region", &st, repeats);
    profile(catalog::ch6_four_region(1, 8), "ch6_3dof_4region", &st, repeats);
}

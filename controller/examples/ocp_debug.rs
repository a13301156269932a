//! Developer aid: solve one catalog problem with per-iteration output.
//!
//! `ocp_debug ch5|ch6|bd3|warm INTERVALS DEGREE [MERIT_MEMORY PENALTY_INIT MIN_EIG]`
//! (`QUIET=1` drops the per-iteration lines). `AGV_NLP=ipm` solves with the interior-point
//! method instead of the SQP (`AGV_IPM_MU`, `AGV_IPM_KAPPA`, `AGV_IPM_PUSH` override its
//! mu_init, kappa_mu and bound_push, `AGV_IPM_TOL` the stationarity and complementarity tolerances; `AGV_IPM_MU_STRATEGY`, `AGV_IPM_CORRECTOR` the barrier update).
use agv::nlp::{IpmSettings, IpmSolver, MuOracle, MuStrategy, SqpSettings, SqpSolver, WarmStart};
use agv::ocp::catalog::{self, Problem};
use agv::ocp::{OcpModel, Transcription};

/// `AGV_IPM_MU_STRATEGY=monotone|adaptive` (`AGV_IPM_MU_STRATEGY_WARM` for a warm start), `AGV_IPM_CORRECTOR=0|1`, `AGV_IPM_ORACLE=probing|loqo`
/// and `AGV_IPM_SAFEGUARD` override the barrier update's settings.
fn ipm_strategy(d: IpmSettings) -> IpmSettings {
    let mu_strategy = match std::env::var("AGV_IPM_MU_STRATEGY").as_deref() {
        Ok("adaptive") => MuStrategy::Adaptive,
        Ok("monotone") => MuStrategy::Monotone,
        _ => d.mu_strategy,
    };
    let mu_strategy_warm = match std::env::var("AGV_IPM_MU_STRATEGY_WARM").as_deref() {
        Ok("adaptive") => MuStrategy::Adaptive,
        Ok("monotone") => MuStrategy::Monotone,
        _ => d.mu_strategy_warm,
    };
    let mehrotra_corrector = std::env::var("AGV_IPM_CORRECTOR").map(|v| v == "1").unwrap_or(d.mehrotra_corrector);
    let mu_oracle = match std::env::var("AGV_IPM_ORACLE").as_deref() {
        Ok("loqo") => MuOracle::Loqo,
        Ok("probing") => MuOracle::Probing,
        _ => d.mu_oracle,
    };
    let f =
        std::env::var("AGV_IPM_SAFEGUARD").ok().and_then(|v| v.parse().ok()).unwrap_or(d.adaptive_mu_safeguard_factor);
    IpmSettings { mu_strategy, mu_strategy_warm, mehrotra_corrector, mu_oracle, adaptive_mu_safeguard_factor: f, ..d }
}

fn run<M: OcpModel>(p: Problem<M>, settings: SqpSettings) {
    let g = p.guess.clone();
    let Ok(tr) = Transcription::new(p.ocp) else { return };
    let Ok(x0) = tr.initial_point(&g) else { return };
    {
        use agv::nlp::Nlp;
        let nnz_h: usize = tr.hess_blocks().iter().map(|b| b.dim() * b.dim()).sum();
        eprintln!("n={} m={} jac_nnz={} hess_block_entries={}", tr.n(), tr.m(), tr.jac_structure().len(), nnz_h);
    }
    let warm = WarmStart { x: x0, ..Default::default() };
    let r = if std::env::var("AGV_NLP").as_deref() == Ok("ipm") {
        // AGV_IPM_MU, AGV_IPM_KAPPA, AGV_IPM_PUSH override mu_init, kappa_mu, bound_push.
        let env = |k: &str, d: f64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
        let d = IpmSettings::default();
        let s = IpmSettings {
            verbose: settings.verbose,
            mu_init: env("AGV_IPM_MU", d.mu_init),
            kappa_mu: env("AGV_IPM_KAPPA", d.kappa_mu),
            bound_push: env("AGV_IPM_PUSH", d.bound_push),
            tol_stationarity: env("AGV_IPM_TOL", d.tol_stationarity),
            tol_complementarity: env("AGV_IPM_TOL", d.tol_complementarity),
            ..ipm_strategy(d)
        };
        // AGV_REPEAT=N: N more solves by the same solver (its KKT analysis cached after the
        // first), for profilers and for the median time of a steady run.
        let solver = IpmSolver::new(s);
        let r = solver.solve(&tr, &warm);
        let reps: usize = std::env::var("AGV_REPEAT").ok().and_then(|v| v.parse().ok()).unwrap_or(0);
        if reps > 0 {
            let runs: Vec<_> = (0..reps).map(|_| solver.solve(&tr, &warm).stats).collect();
            let median = |f: &dyn Fn(&agv::nlp::NlpStats) -> f64| {
                let mut t: Vec<f64> = runs.iter().map(|s| f(s) * 1e3).collect();
                t.sort_by(|a, b| a.total_cmp(b));
                (t[reps / 2], t[0])
            };
            let (m, b) = median(&|s| s.solve_time);
            eprintln!(
                "{reps} repeats: median {m:.3} ms, best {b:.3} ms; medians: functions and Jacobians {:.3} ms, Hessians {:.3} ms, KKT {:.3} ms",
                median(&|s| s.time_eval).0,
                median(&|s| s.time_hess).0,
                median(&|s| s.time_step).0
            );
        }
        r
    } else {
        SqpSolver::new(settings).solve(&tr, &warm)
    };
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
        .qp_linear_solver(std::env::var("AGV_QP_SOLVER").unwrap_or_else(|_| "faer".into()))
        .build();
    match arg(1) {
        Some("ch5") => run(catalog::ch5_three_region(i, d), settings),
        Some("bd3") => run(catalog::bryson_denham_three_phase(d), settings),
        Some("warm") => {
            // Cold solve, then an MPC-like re-solve after the initial state moved.
            let p = catalog::ch6_four_region(i, d);
            let g = p.guess.clone();
            let mut ocp2 = p.ocp.clone();
            let Ok(tr) = Transcription::new(p.ocp) else { return };
            let Ok(x0) = tr.initial_point(&g) else { return };
            let ipm = std::env::var("AGV_NLP").as_deref() == Ok("ipm");
            let solve = |tr: &Transcription<_>, w: &WarmStart, verbose: bool| {
                if ipm {
                    // AGV_IPM_PUSHW, AGV_IPM_MUW override bound_push_warm and mu_init_warm.
                    let env = |k: &str, d: f64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
                    let d = IpmSettings::default();
                    let s = IpmSettings {
                        verbose,
                        bound_push_warm: env("AGV_IPM_PUSHW", d.bound_push_warm),
                        mu_init_warm: env("AGV_IPM_MUW", d.mu_init_warm),
                        ..ipm_strategy(d)
                    };
                    IpmSolver::new(s).solve(tr, w)
                } else {
                    SqpSolver::new(SqpSettings { verbose, ..settings.clone() }).solve(tr, w)
                }
            };
            let r = solve(&tr, &WarmStart { x: x0, ..Default::default() }, false);
            eprintln!(
                "cold: {:?} J={:.12e} it={} {:.1} ms",
                r.status,
                r.objective,
                r.stats.iterations,
                r.stats.solve_time * 1e3
            );
            ocp2.initial_state[1] = Some(0.3);
            ocp2.initial_state[2] = Some(1f64.to_radians());
            ocp2.initial_state[3] = Some(15.2);
            let Ok(tr2) = Transcription::new(ocp2) else { return };
            let r2 = solve(&tr2, &r.warm_start(), settings.verbose);
            eprintln!("{:?} J={:.12e} {:?}", r2.status, r2.objective, r2.stats);
        }
        _ => run(catalog::ch6_four_region(i, d), settings),
    }
}

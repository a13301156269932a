//! Tests of the OCP core: known analytic solutions, infeasibility, NaN handling, and exact
//! derivatives checked against finite differences (here only, never in the solver).

use super::catalog::{self, Problem};
use super::{Ocp, OcpModel, Phase, Transcription};
use crate::models::Scalar;
use crate::nlp::{IpmSettings, IpmSolver, Nlp, SqpSettings, SqpSolver, Status, WarmStart};
use crate::ocp::Guess;
use std::time::Instant;

fn solve<M: OcpModel>(p: Problem<M>) -> (Transcription<M>, crate::nlp::NlpResult) {
    let tr = Transcription::new(p.ocp).expect("transcription");
    let x0 = tr.initial_point(&p.guess).expect("guess");
    let solver = SqpSolver::new(SqpSettings::default());
    let r = solver.solve(&tr, &WarmStart { x: x0, ..Default::default() });
    (tr, r)
}

fn max_violation<P: Nlp>(nlp: &P, x: &[f64]) -> f64 {
    let mut c = vec![0.0; nlp.m()];
    nlp.eval(x, &mut c).expect("finite");
    let (mut lo, mut hi) = (vec![0.0; nlp.m()], vec![0.0; nlp.m()]);
    nlp.con_bounds(&mut lo, &mut hi);
    c.iter().zip(lo.iter().zip(&hi)).map(|(v, (l, h))| (l - v).max(v - h).max(0.0)).fold(0.0, f64::max)
}

#[test]
fn bryson_denham_h_mesh_is_exact() {
    // Three intervals split the horizon at the junctions 3l = 1/3, 1 - 3l = 2/3: the
    // optimal x is a cubic on each, so 4 LGR points per interval reproduce J* = 4 exactly.
    let p = catalog::bryson_denham(3, 4);
    let jstar = p.objective.unwrap_or(f64::NAN);
    let (tr, r) = solve(p);
    assert_eq!(r.status, Status::Converged, "{:?}", r.stats);
    assert!((r.objective - jstar).abs() < 1e-6, "J = {}", r.objective);
    assert!(max_violation(&tr, &r.x) < 1e-8);
}

#[test]
fn bryson_denham_single_interval_converges_to_analytic() {
    let p = catalog::bryson_denham(1, 30);
    let (_, r) = solve(p);
    assert_eq!(r.status, Status::Converged, "{:?}", r.stats);
    assert!((r.objective - 4.0).abs() < 2e-2, "J = {}", r.objective);
}

#[test]
fn bryson_denham_three_free_phases_find_the_junctions() {
    // The durations enter the PSD-clipped Hessian blocks only through indefinite cross terms,
    // so this problem converges linearly: allow many iterations.
    let p = catalog::bryson_denham_three_phase(6);
    let tr = Transcription::new(p.ocp).expect("transcription");
    let x0 = tr.initial_point(&p.guess).expect("guess");
    let r = SqpSolver::new(SqpSettings::builder().max_iter(400).build())
        .solve(&tr, &WarmStart { x: x0, ..Default::default() });
    assert!(matches!(r.status, Status::Converged | Status::Acceptable), "{:?} {:?}", r.status, r.stats);
    assert!((r.objective - 4.0).abs() < 1e-5, "J = {}", r.objective);
    let plan = tr.plan(&r.x);
    for ph in &plan.phases {
        // J is quadratic in the junction error, so 1e-5 in J is ~3e-3 in the times.
        assert!(
            (ph.duration - 1.0 / 3.0).abs() < 5e-3,
            "durations {:?}",
            plan.phases.iter().map(|p| p.duration).collect::<Vec<_>>()
        );
    }
}

#[test]
fn min_time_double_integrator_single_phase_is_bang_bang() {
    let (tr, r) = solve(catalog::min_time_double_integrator(10, 5));
    assert!(matches!(r.status, Status::Converged | Status::Acceptable), "{:?} {:?}", r.status, r.stats);
    assert!((r.objective - 2.0).abs() < 2e-2, "T = {}", r.objective);
    let plan = tr.plan(&r.x);
    let (_, u_early) = plan.sample(0.3);
    let (_, u_late) = plan.sample(1.7);
    assert!(u_early[0] < -0.99 && u_late[0] > 0.99, "u {u_early:?} {u_late:?}");
}

#[test]
fn min_time_two_phase_free_times() {
    let (tr, r) = solve(catalog::min_time_two_phase(4));
    assert!(matches!(r.status, Status::Converged | Status::Acceptable), "{:?} {:?}", r.status, r.stats);
    assert!((r.objective - 2.0).abs() < 2e-2, "T = {}", r.objective);
    let plan = tr.plan(&r.x);
    assert!((plan.phases[0].duration + plan.phases[1].duration - r.objective).abs() < 1e-9);
    assert!(max_violation(&tr, &r.x) < 1e-8);
}

#[test]
fn infeasible_problem_is_reported_quickly() {
    let t0 = Instant::now();
    let (_, r) = solve(catalog::infeasible_double_integrator());
    assert_eq!(r.status, Status::Infeasible, "{:?}", r.stats);
    assert!(r.stats.iterations <= 10, "{} iterations", r.stats.iterations);
    assert!(t0.elapsed().as_secs_f64() < 1.0);
}

/// x' = ln(x): NaN for x < 0.
struct LogModel;
impl OcpModel for LogModel {
    fn nx(&self) -> usize {
        1
    }
    fn nu(&self) -> usize {
        1
    }
    fn dynamics<S: Scalar>(&self, x: &[S], u: &[S], _p: &[f64], dx: &mut [S]) {
        dx[0] = x[0].ln() + u[0];
    }
}

#[test]
fn nan_from_the_model_is_a_status() {
    let ocp = Ocp::new(LogModel, vec![Phase::new(1, 1, 5).duration(1.0, 1.0)]).initial_state(&[-1.0]);
    let tr = Transcription::new(ocp).expect("transcription");
    let g = Guess::StraightLine { from: vec![-1.0], to: vec![-1.0], u: vec![0.0], durations: vec![1.0] };
    let x0 = tr.initial_point(&g).expect("guess");
    let r = SqpSolver::new(SqpSettings::default()).solve(&tr, &WarmStart { x: x0, ..Default::default() });
    assert_eq!(r.status, Status::NumericalFailure);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let ocp = Ocp::new(LogModel, vec![Phase::new(2, 1, 5)]);
    assert!(Transcription::new(ocp).is_err());
    let ocp = Ocp::new(LogModel, vec![Phase::new(1, 1, 5).mesh(1, 0)]);
    assert!(Transcription::new(ocp).is_ok()); // degree is raised to 1
    let ocp: Ocp<LogModel> = Ocp::new(LogModel, vec![]);
    assert!(Transcription::new(ocp).is_err());
    let tr = Transcription::new(Ocp::new(LogModel, vec![Phase::new(1, 1, 3)])).expect("ok");
    let g = Guess::StraightLine { from: vec![1.0, 2.0], to: vec![1.0], u: vec![0.0], durations: vec![1.0] };
    assert!(tr.initial_point(&g).is_err());
}

/// Central-difference check of the gradient, the Jacobian and the Hessian blocks.
fn check_derivatives<P: Nlp>(nlp: &P, x: &[f64], tol: f64) {
    let (n, m) = (nlp.n(), nlp.m());
    let nnz = nlp.jac_structure().len();
    let (mut g, mut c, mut j) = (vec![0.0; n], vec![0.0; m], vec![0.0; nnz]);
    nlp.eval_derivs(x, &mut g, &mut c, &mut j).expect("finite");
    let mut dense = vec![0.0; m * n];
    for (k, &(r, col)) in nlp.jac_structure().iter().enumerate() {
        dense[r * n + col] += j[k];
    }
    let (mut cp, mut cm) = (vec![0.0; m], vec![0.0; m]);
    let mut xp = x.to_vec();
    for col in 0..n {
        let h = 1e-6 * (1.0 + x[col].abs());
        xp[col] = x[col] + h;
        let fp = nlp.eval(&xp, &mut cp).expect("finite");
        xp[col] = x[col] - h;
        let fm = nlp.eval(&xp, &mut cm).expect("finite");
        xp[col] = x[col];
        let fd = (fp - fm) / (2.0 * h);
        assert!((fd - g[col]).abs() <= tol * (1.0 + fd.abs()), "grad {col}: fd {fd} ad {}", g[col]);
        for r in 0..m {
            let fd = (cp[r] - cm[r]) / (2.0 * h);
            let ad = dense[r * n + col];
            assert!((fd - ad).abs() <= tol * (1.0 + fd.abs()), "jac ({r},{col}): fd {fd} ad {ad}");
        }
    }
    // Hessian of L = f + lambda^T c against differences of the Lagrangian gradient.
    let lambda: Vec<f64> = (0..m).map(|i| ((i * 7919) % 13) as f64 / 13.0 - 0.4).collect();
    let blocks_def = nlp.hess_blocks();
    let mut blocks: Vec<Vec<f64>> = blocks_def.iter().map(|b| vec![0.0; b.dim() * b.dim()]).collect();
    nlp.eval_hess(x, 1.0, &lambda, &mut blocks).expect("finite");
    let mut hd = vec![0.0; n * n];
    for (b, def) in blocks.iter().zip(blocks_def) {
        let k = def.dim();
        for jl in 0..k {
            for il in 0..k {
                for &gi in &def.coords[il] {
                    for &gj in &def.coords[jl] {
                        hd[gi * n + gj] += b[jl * k + il];
                    }
                }
            }
        }
    }
    let grad_l = |x: &[f64]| {
        let (mut g, mut c, mut j) = (vec![0.0; n], vec![0.0; m], vec![0.0; nnz]);
        nlp.eval_derivs(x, &mut g, &mut c, &mut j).expect("finite");
        for (k, &(r, col)) in nlp.jac_structure().iter().enumerate() {
            g[col] += lambda[r] * j[k];
        }
        g
    };
    for col in 0..n {
        let h = 1e-5 * (1.0 + x[col].abs());
        xp[col] = x[col] + h;
        let gp = grad_l(&xp);
        xp[col] = x[col] - h;
        let gm = grad_l(&xp);
        xp[col] = x[col];
        for r in 0..n {
            let fd = (gp[r] - gm[r]) / (2.0 * h);
            let ad = hd[r * n + col];
            assert!((fd - ad).abs() <= 10.0 * tol * (1.0 + fd.abs()), "hess ({r},{col}): fd {fd} ad {ad}");
        }
    }
}

fn perturbed_guess<M: OcpModel>(tr: &Transcription<M>, g: &Guess) -> Vec<f64> {
    let mut x = tr.initial_point(g).expect("guess");
    for (i, v) in x.iter_mut().enumerate() {
        *v += 0.01 * (((i * 31) % 17) as f64 / 17.0 - 0.5);
    }
    x
}

#[test]
fn dual_number_derivatives_match_finite_differences_ch5() {
    let p = catalog::ch5_three_region(1, 4);
    let tr = Transcription::new(p.ocp).expect("ok");
    let x = perturbed_guess(&tr, &p.guess);
    check_derivatives(&tr, &x, 1e-5);
}

#[test]
fn dual_number_derivatives_match_finite_differences_ch6() {
    let p = catalog::ch6_four_region(1, 3);
    let tr = Transcription::new(p.ocp).expect("ok");
    let x = perturbed_guess(&tr, &p.guess);
    check_derivatives(&tr, &x, 1e-5);
}

#[test]
fn dual_number_derivatives_match_finite_differences_known_problems() {
    for p in [catalog::bryson_denham_three_phase(4), catalog::min_time_two_phase(3)] {
        let tr = Transcription::new(p.ocp).expect("ok");
        let x = perturbed_guess(&tr, &p.guess);
        check_derivatives(&tr, &x, 1e-6);
    }
}

#[test]
fn ch5_constant_speed_three_regions_solves() {
    let (tr, r) = solve(catalog::ch5_three_region(2, 5));
    assert_eq!(r.status, Status::Converged, "{:?}", r.stats);
    assert!(max_violation(&tr, &r.x) < 1e-7);
    let plan = tr.plan(&r.x);
    assert!((plan.horizon() - 5.0).abs() < 1e-6, "T_p {}", plan.horizon());
}

/// The Ch. 6 problem (with the 1 + tanh soft term its optimum is a fast plan, no longer the
/// crawl at U_min that the printed tanh rewards) ends within the acceptable tolerances: the
/// SQP stalls at a stationarity of about 1.4e-6, just above its 1e-6 tolerance.
fn solved_ch6(r: &crate::nlp::NlpResult) {
    assert!(matches!(r.status, Status::Converged | Status::Acceptable), "{:?}", r.stats);
    assert!(r.stats.residuals.stationarity < 1e-5, "{:?}", r.stats);
}

#[test]
fn ch6_variable_speed_four_regions_solves_and_warm_starts() {
    let (tr, r) = solve(catalog::ch6_four_region(1, 8));
    solved_ch6(&r);
    assert!(max_violation(&tr, &r.x) < 1e-7);
    // A warm start from the solution converges at once.
    let r2 = SqpSolver::new(SqpSettings::default()).solve(&tr, &r.warm_start());
    solved_ch6(&r2);
    assert!(r2.stats.iterations <= 12, "{}", r2.stats.iterations);
    assert!((r2.objective - r.objective).abs() < 1e-8);
}

/// A vehicle OCP made infeasible by a steering bound too tight for the corridor's bend
/// (0.05 deg at 20 m/s cannot shift the truck the 4-10 m the regions ask for). The elastic
/// mode must end in `Infeasible` within a few iterations: it used to raise its weight
/// tenfold per iteration with the merit penalty until Clarabel failed (NumericalFailure).
#[test]
fn infeasible_vehicle_ocp_is_reported_as_infeasible() {
    let mut p = catalog::ch5_three_region(1, 5);
    for ph in &mut p.ocp.phases {
        ph.x_lo[5] = -0.05f64.to_radians();
        ph.x_hi[5] = 0.05f64.to_radians();
    }
    let tr = Transcription::new(p.ocp).expect("transcription");
    let x0 = tr.initial_point(&p.guess).expect("guess");
    let t0 = Instant::now();
    let r = SqpSolver::new(SqpSettings::mpc()).solve(&tr, &WarmStart { x: x0, ..Default::default() });
    assert_eq!(r.status, Status::Infeasible, "{:?}", r.stats);
    assert!(r.stats.iterations <= 30, "{} iterations", r.stats.iterations);
    assert!(
        r.stats.residuals.feasibility > 1e-3,
        "an infeasible problem left a violation of {}",
        r.stats.residuals.feasibility
    );
    assert!(t0.elapsed().as_secs_f64() < 2.0);
}

// ---- The interior-point solver on the same problems -------------------------------------

fn solve_ipm<M: OcpModel>(p: Problem<M>) -> (Transcription<M>, crate::nlp::NlpResult) {
    let tr = Transcription::new(p.ocp).expect("transcription");
    let x0 = tr.initial_point(&p.guess).expect("guess");
    let r = IpmSolver::new(IpmSettings::default()).solve(&tr, &WarmStart { x: x0, ..Default::default() });
    (tr, r)
}

#[test]
fn ipm_bryson_denham_h_mesh_is_exact() {
    let (tr, r) = solve_ipm(catalog::bryson_denham(3, 4));
    assert_eq!(r.status, Status::Converged, "{:?}", r.stats);
    assert!((r.objective - 4.0).abs() < 1e-6, "J = {}", r.objective);
    assert!(max_violation(&tr, &r.x) < 1e-8);
    let (_, r30) = solve_ipm(catalog::bryson_denham(1, 30));
    assert!(matches!(r30.status, Status::Converged | Status::Acceptable), "{:?}", r30.stats);
    assert!((r30.objective - 4.0).abs() < 2e-2, "J = {}", r30.objective);
}

#[test]
fn ipm_three_free_phases_find_the_junctions_superlinearly() {
    // The SQP needs about 200 iterations here (linear convergence with clipped blocks); with
    // the exact Hessian and inertia correction the interior-point method needs a few dozen.
    let (tr, r) = solve_ipm(catalog::bryson_denham_three_phase(6));
    assert_eq!(r.status, Status::Converged, "{:?}", r.stats);
    assert!(r.stats.iterations <= 40, "{} iterations", r.stats.iterations);
    assert!((r.objective - 4.0).abs() < 1e-5, "J = {}", r.objective);
    let plan = tr.plan(&r.x);
    for ph in &plan.phases {
        assert!(
            (ph.duration - 1.0 / 3.0).abs() < 5e-3,
            "durations {:?}",
            plan.phases.iter().map(|p| p.duration).collect::<Vec<_>>()
        );
    }
}

#[test]
fn ipm_min_time_is_bang_bang_and_free_phase_times_sum_up() {
    let (tr, r) = solve_ipm(catalog::min_time_double_integrator(10, 5));
    assert_eq!(r.status, Status::Converged, "{:?}", r.stats);
    assert!((r.objective - 2.0).abs() < 2e-2, "T = {}", r.objective);
    let plan = tr.plan(&r.x);
    let (_, u_early) = plan.sample(0.3);
    let (_, u_late) = plan.sample(1.7);
    assert!(u_early[0] < -0.99 && u_late[0] > 0.99, "u {u_early:?} {u_late:?}");
    // Two free phases from a guess near the continuous split (T1 = T2 = 1).
    let mut p = catalog::min_time_two_phase(4);
    p.guess = Guess::StraightLine { from: vec![1.0, 0.0], to: vec![0.0, 0.0], u: vec![0.0], durations: vec![1.2, 1.2] };
    let (tr, r) = solve_ipm(p);
    assert_eq!(r.status, Status::Converged, "{:?}", r.stats);
    assert!((r.objective - 2.0).abs() < 2e-2, "T = {}", r.objective);
    let plan = tr.plan(&r.x);
    assert!((plan.phases[0].duration + plan.phases[1].duration - r.objective).abs() < 1e-9);
    assert!(max_violation(&tr, &r.x) < 1e-8);
}

#[test]
fn ipm_infeasible_problems_are_reported_quickly() {
    let t0 = Instant::now();
    let (_, r) = solve_ipm(catalog::infeasible_double_integrator());
    assert_eq!(r.status, Status::Infeasible, "{:?}", r.stats);
    assert!(r.stats.iterations <= 60, "{} iterations", r.stats.iterations);
    let mut p = catalog::ch5_three_region(1, 5);
    for ph in &mut p.ocp.phases {
        ph.x_lo[5] = -0.05f64.to_radians();
        ph.x_hi[5] = 0.05f64.to_radians();
    }
    let (_, r) = solve_ipm(p);
    assert_eq!(r.status, Status::Infeasible, "{:?}", r.stats);
    assert!(r.stats.iterations <= 60, "{} iterations", r.stats.iterations);
    assert!(r.stats.residuals.feasibility > 1e-3);
    assert!(t0.elapsed().as_secs_f64() < 2.0);
}

#[test]
fn ipm_nan_from_the_model_is_a_status() {
    let ocp = Ocp::new(LogModel, vec![Phase::new(1, 1, 5).duration(1.0, 1.0)]).initial_state(&[-1.0]);
    let tr = Transcription::new(ocp).expect("transcription");
    let g = Guess::StraightLine { from: vec![-1.0], to: vec![-1.0], u: vec![0.0], durations: vec![1.0] };
    let x0 = tr.initial_point(&g).expect("guess");
    let r = IpmSolver::new(IpmSettings::default()).solve(&tr, &WarmStart { x: x0, ..Default::default() });
    assert_eq!(r.status, Status::NumericalFailure);
}

#[test]
fn ipm_vehicle_problems_solve_and_agree_with_the_sqp() {
    let (tr, r) = solve_ipm(catalog::ch5_three_region(2, 5));
    assert_eq!(r.status, Status::Converged, "{:?}", r.stats);
    assert!(max_violation(&tr, &r.x) < 1e-7);
    let (_, rs) = solve(catalog::ch5_three_region(2, 5));
    assert!((r.objective - rs.objective).abs() < 1e-6 * rs.objective.abs(), "ipm {} sqp {}", r.objective, rs.objective);
    let (tr, r) = solve_ipm(catalog::ch6_four_region(1, 8));
    solved_ch6(&r);
    assert!(max_violation(&tr, &r.x) < 1e-7);
    // Warm start from the SQP's solution of the same NLP (a strict local minimum: the SQP's
    // QPs see a convexified Hessian, so it stops at no saddle): a few iterations, same point.
    let (_, rs) = solve(catalog::ch6_four_region(1, 8));
    solved_ch6(&rs);
    let r2 = IpmSolver::new(IpmSettings::default()).solve(&tr, &rs.warm_start());
    solved_ch6(&r2);
    assert!(r2.stats.iterations <= 10, "{}", r2.stats.iterations);
    assert!((r2.objective - rs.objective).abs() < 1e-6 * rs.objective.abs(), "{} vs {}", r2.objective, rs.objective);
}

/// The adaptive barrier update (a setting, not the default) on the same problems: converged
/// where the monotone rule converges, and infeasible problems still reported quickly.
#[test]
fn ipm_adaptive_barrier_update_solves_and_reports_infeasibility() {
    use crate::nlp::{MuOracle, MuStrategy};
    for (oracle, corrector) in [(MuOracle::Probing, false), (MuOracle::Loqo, false), (MuOracle::Probing, true)] {
        let s = IpmSettings {
            mu_strategy: MuStrategy::Adaptive,
            mu_oracle: oracle,
            mehrotra_corrector: corrector,
            ..IpmSettings::default()
        };
        fn run<M: OcpModel>(p: Problem<M>, s: &IpmSettings) -> (f64, crate::nlp::NlpResult) {
            let tr = Transcription::new(p.ocp).expect("transcription");
            let x0 = tr.initial_point(&p.guess).expect("guess");
            let r = IpmSolver::new(s.clone()).solve(&tr, &WarmStart { x: x0, ..Default::default() });
            (max_violation(&tr, &r.x), r)
        }
        let (viol, r) = run(catalog::bryson_denham(3, 4), &s);
        assert_eq!(r.status, Status::Converged, "{oracle:?} {corrector}: {:?}", r.stats);
        // The objective is off by about the final complementarity times the bound count:
        // 1.7e-6 here with the probing oracle (the monotone rule's test asks for 1e-6).
        assert!((r.objective - 4.0).abs() < 1e-5 && viol < 1e-8, "J = {}", r.objective);
        let t0 = Instant::now();
        let (_, r) = run(catalog::infeasible_double_integrator(), &s);
        assert_eq!(r.status, Status::Infeasible, "{oracle:?} {corrector}: {:?}", r.stats);
        assert!(r.stats.iterations <= 60, "{} iterations", r.stats.iterations);
        assert!(t0.elapsed().as_secs_f64() < 2.0);
    }
}

/// Where the ray from the plan's end along its final heading crosses the line x = 115 (the
/// last region's right edge in `catalog::ch5_three_region`).
fn exit_height<M: OcpModel>(tr: &Transcription<M>, x: &[f64]) -> f64 {
    let plan = tr.plan(x);
    let end = plan.sample(plan.horizon()).0;
    assert!(end[2].cos() > 0.0, "the plan ends heading away from x = 115: psi {}", end[2]);
    end[1] + (115.0 - end[0]) * end[2].tan()
}

/// The exit condition of the constant-speed OCP (`ConstantSpeedOcp::exit`): the ray from the
/// end point along the final heading must cross the arc A -> B. Asked to leave through the
/// lowest 3 m of the last region's right edge, which the free solution misses, the solution
/// does, and the exact derivatives of the two event rows match finite differences.
#[test]
fn ch5_exit_condition_turns_the_final_heading_through_the_arc() {
    let (tr, r) = solve(catalog::ch5_three_region(2, 5));
    assert_eq!(r.status, Status::Converged);
    let free = exit_height(&tr, &r.x);
    assert!(free > 3.0, "the free solution already leaves through y in [0, 3]: {free}");
    let mut p = catalog::ch5_three_region(2, 5);
    p.ocp.model.exit = Some([115.0, 0.0, 115.0, 3.0]);
    let tr = Transcription::new(p.ocp).expect("ok");
    check_derivatives(&tr, &perturbed_guess(&tr, &p.guess), 1e-5);
    let x0 = tr.initial_point(&p.guess).expect("guess");
    let r = SqpSolver::new(SqpSettings::default()).solve(&tr, &WarmStart { x: x0, ..Default::default() });
    assert_eq!(r.status, Status::Converged, "{:?}", r.stats);
    let y = exit_height(&tr, &r.x);
    assert!((-1e-4..=3.0 + 1e-4).contains(&y), "the ray crosses x = 115 at y = {y}, outside [0, 3]");
    assert!(max_violation(&tr, &r.x) < 1e-6);
}

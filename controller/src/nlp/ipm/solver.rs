//! One solve: the set-up (starting point, multipliers, scratch space), then per iteration
//! the termination tests, the barrier update, the KKT step, the line search and the update
//! of the iterate, each in its own function on the solve's state [`Run`].

use super::barrier::{self, Decision, KktError, MonotoneRule, Params};
use super::bounds::RowKind;
use super::filter::{Current, GAMMA_PHI, GAMMA_THETA};
use super::inertia::InertiaCorrection;
use super::iterate::Iterate;
use super::linesearch::{line_search, Search};
use super::step::newton_step;
use super::workspace::{masked_jac, Linear, Problem, Workspace};
use super::{restoration, IpmSettings, MuOracle, MuStrategy};
use crate::nlp::kkt::Kkt;
use crate::nlp::kkt_cache::KktCache;
use crate::nlp::result::{NlpResult, NlpStats, Residuals, Status, WarmStart};
use crate::nlp::Nlp;
use std::ops::ControlFlow;
use std::time::Instant;

const KAPPA_EPS: f64 = 10.0;
/// The restoration phase ends at a point with this fraction of the violation where the line
/// search failed (and acceptable to the filter).
const RESTORED_THETA: f64 = 0.1;

/// The state of one solve: the problem, the KKT matrix, the scratch space, the iterate and
/// the barrier's, the inertia correction's and the counters' memory between iterations.
pub(super) struct Run<'a, P: Nlp + ?Sized> {
    nlp: &'a P,
    st: &'a IpmSettings,
    prob: Problem<'a>,
    kkt: Kkt,
    ws: Workspace,
    it: Iterate,
    par: Params,
    bar: barrier::Barrier,
    adaptive: bool,
    rule: MonotoneRule,
    inertia: InertiaCorrection,
    stats: NlpStats,
    start: Instant,
    acceptable_count: usize,
    infeasible_count: usize,
    restorations: usize,
}

/// The iterate's KKT error (mu = 0), its complementarity scaling and whether it is acceptable.
struct Measure {
    r: Residuals,
    sc: f64,
    acceptable: bool,
}

/// The barrier update's outcome and the quantities the free mode's oracle needs.
struct Centre {
    decision: Decision,
    avg_compl: f64,
    min_compl: f64,
    q: KktError,
}

/// Solve `nlp` from `warm` (see [`super::IpmSolver::solve`]).
pub(super) fn solve<P: Nlp + ?Sized>(nlp: &P, st: &IpmSettings, cache: &KktCache, warm: &WarmStart) -> NlpResult {
    match Run::setup(nlp, st, cache, warm) {
        Ok(run) => run.iterate(),
        Err(result) => *result,
    }
}

impl<'a, P: Nlp + ?Sized> Run<'a, P> {
    /// The starting point, its functions and multipliers, and the solve's scratch space; a
    /// result if the KKT matrix cannot be analysed or the functions not evaluated.
    fn setup(nlp: &'a P, st: &'a IpmSettings, cache: &KktCache, warm: &WarmStart) -> Result<Self, Box<NlpResult>> {
        let start = Instant::now();
        let mut stats = NlpStats::default();
        let prob = Problem::new(nlp);
        let (n, m) = (prob.n, prob.m);
        let warm_given = warm.lambda.len() == m && m > 0;
        let push = if warm_given { st.bound_push_warm } else { st.bound_push };
        let mut it = Iterate::new(&prob, prob.initial_x(&warm.x, push));
        let fail = |x: Vec<f64>, mut stats: NlpStats| {
            stats.solve_time = start.elapsed().as_secs_f64();
            let (lambda, z_bounds) = (vec![0.0; m], vec![0.0; n]);
            Box::new(NlpResult { status: Status::NumericalFailure, x, objective: f64::NAN, lambda, z_bounds, stats })
        };
        if prob.sb.crossed() {
            // No point satisfies row bounds that cross: infeasible before any iteration. (A
            // variable whose bounds meet or cross is fixed at its lower bound, as before.)
            let mut r = fail(it.x, stats);
            r.status = Status::Infeasible;
            return Err(r);
        }
        let Ok(mut kkt) = cache.kkt(nlp, &prob.fixed) else { return Err(fail(it.x, stats)) };
        debug_assert_eq!(kkt.nf, prob.nf);
        let mut ws = Workspace::new(&prob);
        let te = Instant::now();
        match nlp.eval_derivs(&it.x, &mut it.grad, &mut it.c, &mut it.jac) {
            Ok(f) => it.f = f,
            Err(_) => return Err(fail(it.x, stats)),
        }
        stats.time_eval += te.elapsed().as_secs_f64();
        let mu = initial_multipliers(&prob, &mut it, warm, push, st);
        if !warm_given && m > 0 {
            least_squares_multipliers(&mut kkt, &prob, &mut it, &mut ws.lin, st.constr_mult_init_max);
            stats.kkt_factorizations += 1;
        }
        let mu_min = (st.tol_complementarity.min(st.tol_stationarity) / (KAPPA_EPS + 1.0)).min(1e-9);
        let theta0 = it.theta(&prob).max(1.0);
        let tau = st.tau_min.max(1.0 - mu);
        let par = Params { mu, tau, filter: Vec::new(), theta_min: 1e-4 * theta0, theta_max: 1e4 * theta0 };
        let strategy = if warm_given { st.mu_strategy_warm } else { st.mu_strategy };
        let bar = barrier::Barrier::new(strategy, st.adaptive_mu_safeguard_factor);
        let (kappa_mu, theta_mu, tau_min) = (st.kappa_mu, st.theta_mu, st.tau_min);
        let rule = MonotoneRule { kappa_eps: KAPPA_EPS, kappa_mu, theta_mu, mu_min, tau_min };
        let adaptive = strategy == MuStrategy::Adaptive;
        let inertia = InertiaCorrection::default();
        let (acceptable_count, infeasible_count, restorations) = (0, 0, 0);
        Ok(Self {
            nlp,
            st,
            prob,
            kkt,
            ws,
            it,
            par,
            bar,
            adaptive,
            rule,
            inertia,
            stats,
            start,
            acceptable_count,
            infeasible_count,
            restorations,
        })
    }

    /// The iteration, up to `max_iter` steps.
    fn iterate(mut self) -> NlpResult {
        for iter in 0..=self.st.max_iter {
            self.stats.iterations = iter;
            let meas = match self.measure(iter) {
                ControlFlow::Continue(meas) => meas,
                ControlFlow::Break(status) => return self.finish(status),
            };
            let centre = self.update_barrier();
            if let Err(status) = self.eval_hessian() {
                return self.finish(status);
            }
            let tq = Instant::now();
            let factors = self.factorise();
            if factors.is_some() {
                self.direction(&centre, &meas);
            }
            self.stats.time_step += tq.elapsed().as_secs_f64();
            let Some((delta_c, attempt)) = factors else { return self.finish(Status::NumericalFailure) };
            if !self.ws.d.is_finite() {
                return self.finish(Status::NumericalFailure);
            }
            // Fraction to the boundary (eqs 15, 16).
            let (alpha_max, alpha_z) = self.it.step_lengths(&self.prob, &self.ws.d, self.par.tau);
            let (found, cur) = self.search(alpha_max);
            let Some((alpha, f_type)) = found else {
                match self.restore(&meas, &cur) {
                    ControlFlow::Continue(()) => continue,
                    ControlFlow::Break(status) => return self.finish(status),
                }
            };
            if let Some(status) = self.take_step(alpha, alpha_z, f_type, &cur) {
                return self.finish(status);
            }
            let delta_w = self.ws.lin.delta_w;
            trace_iteration!(self.st.verbose, "    step alpha={alpha:.3e} alpha_z={alpha_z:.3e} {} dw={delta_w:.1e} dc={delta_c:.1e} factorisations={attempt}", if f_type { "f" } else { "h" });
        }
        self.finish(Status::IterationLimit)
    }

    /// J^T lambda and the KKT error at mu = 0; the termination tests (converged, acceptable,
    /// iteration and time limits).
    fn measure(&mut self, iter: usize) -> ControlFlow<Status, Measure> {
        let st = self.st;
        self.it.update_jt_lam(&self.prob);
        let (r, sc) = self.it.residuals(&self.prob, 0.0);
        self.stats.residuals = r;
        let (f, mu) = (self.it.f, self.par.mu);
        trace_iteration!(
            st.verbose,
            "ipm {iter:3} f={f:.10e} feas={:.2e} stat={:.2e} compl={:.2e} mu={mu:.1e} dw={:.1e}{}",
            r.feasibility,
            r.stationarity,
            r.complementarity,
            self.inertia.delta_w_last,
            if self.bar.is_free() { " free" } else { "" }
        );
        if r.feasibility <= st.tol_feasibility
            && r.stationarity <= st.tol_stationarity * r.dual_scale
            && r.complementarity <= st.tol_complementarity * sc
        {
            return ControlFlow::Break(Status::Converged);
        }
        let acceptable = r.feasibility <= st.acceptable_feasibility
            && r.stationarity <= st.acceptable_stationarity * r.dual_scale
            && r.complementarity <= st.acceptable_complementarity * sc;
        self.acceptable_count = if acceptable { self.acceptable_count + 1 } else { 0 };
        if self.acceptable_count >= st.acceptable_iter {
            return ControlFlow::Break(Status::Acceptable);
        }
        if iter == st.max_iter {
            return ControlFlow::Break(Status::IterationLimit);
        }
        if self.start.elapsed().as_secs_f64() >= st.time_limit {
            return ControlFlow::Break(Status::TimeLimit);
        }
        ControlFlow::Continue(Measure { r, sc, acceptable })
    }

    /// Barrier update (barrier.rs: monotone, or the adaptive free/monotone modes).
    fn update_barrier(&mut self) -> Centre {
        let (prob, it) = (&self.prob, &self.it);
        let ((avg_compl, min_compl), q) = if self.adaptive {
            (it.complementarity_along(prob, &self.ws.d, 0.0, 0.0), it.kkt_quality(prob))
        } else {
            ((0.0, 0.0), KktError::default())
        };
        let barrier_err = |mu: f64| {
            let (e, sc) = it.residuals(prob, mu);
            (e.stationarity / e.dual_scale).max(e.feasibility).max(e.complementarity / sc)
        };
        let decision = self.bar.update(&q, avg_compl, &mut self.par, barrier_err, &self.rule);
        Centre { decision, avg_compl, min_compl, q }
    }

    /// The Lagrangian Hessian at the iterate, into the workspace.
    fn eval_hessian(&mut self) -> Result<(), Status> {
        let (it, lin) = (&self.it, &mut self.ws.lin);
        let th = Instant::now();
        if self.nlp.eval_hess(&it.x, 1.0, &it.lam, &mut lin.blocks).is_err()
            || !lin.blocks.iter().all(|b| crate::nlp::all_finite(b))
        {
            return Err(Status::NumericalFailure);
        }
        self.stats.time_hess += th.elapsed().as_secs_f64();
        Ok(())
    }

    /// The primal-dual KKT matrix (eq. 13, slacks eliminated), factorised with the inertia
    /// correction (Algorithm IC, Sec. 3.1). Returns (delta_c, factorisations); delta_w is left
    /// in the workspace.
    fn factorise(&mut self) -> Option<(f64, usize)> {
        let (prob, it, lin) = (&self.prob, &self.it, &mut self.ws.lin);
        for (k, &j) in prob.free_vars.iter().enumerate() {
            lin.sig_x[k] = prob.xb.sigma(j, it.x[j], it.zl[j], it.zu[j]);
        }
        for i in 0..prob.m {
            lin.sig_s[i] = prob.sb.sigma(i, it.s[i], it.vl[i], it.vu[i]);
        }
        masked_jac(&it.jac, prob.structure, &prob.kind, &mut lin.jac_used);
        let Some((delta_w, delta_c, attempt)) = self.inertia.factor(&mut self.kkt, lin, &prob.kind, self.par.mu) else {
            self.stats.kkt_factorizations += self.inertia.last_attempts as u64;
            return None;
        };
        lin.delta_w = delta_w;
        self.stats.kkt_factorizations += attempt as u64;
        Some((delta_c, attempt))
    }

    /// The step into `ws.d`. Free mode: the affine-scaling predictor (targets 0) sets mu by
    /// Mehrotra's oracle; the corrector adds its second-order complementarity term (Nocedal,
    /// Wachter & Waltz 2009, Sec. 3.1; Mehrotra 1992). Otherwise the Newton step at mu.
    fn direction(&mut self, c: &Centre, meas: &Measure) {
        let st = self.st;
        let (prob, it, ws, kkt) = (&self.prob, &self.it, &mut self.ws, &mut self.kkt);
        let mut corrected = false;
        if c.decision == Decision::Free {
            let r = &meas.r;
            let nlp_err = (r.stationarity / r.dual_scale).max(r.feasibility).max(r.complementarity / meas.sc);
            if st.mu_oracle == MuOracle::Probing || st.mehrotra_corrector {
                ws.targets.fill(0.0);
                newton_step(kkt, prob, it, &mut ws.lin, &ws.targets, &mut ws.aff);
            }
            let sigma = match st.mu_oracle {
                MuOracle::Probing => {
                    let (ap, ad) = it.step_lengths(prob, &ws.aff, 1.0);
                    barrier::probing_sigma(c.avg_compl, it.complementarity_along(prob, &ws.aff, ap, ad).0)
                }
                MuOracle::Loqo => barrier::loqo_sigma(c.avg_compl, c.min_compl),
            };
            self.bar.oracle(sigma, c.avg_compl, &c.q, nlp_err, &self.rule, &mut self.par);
            if st.mehrotra_corrector && ws.lin.delta_w == 0.0 {
                // The corrected step is kept where it does not raise the average
                // complementarity (IPOPT's corrector_compl_avrg_red_fact = 1).
                ws.targets.corrector(self.par.mu, &ws.aff, &prob.xb, &prob.sb);
                newton_step(kkt, prob, it, &mut ws.lin, &ws.targets, &mut ws.d);
                let (ap, ad) = it.step_lengths(prob, &ws.d, self.par.tau);
                corrected = it.complementarity_along(prob, &ws.d, ap, ad).0 <= c.avg_compl;
            }
        }
        if !corrected {
            ws.targets.fill(self.par.mu);
            newton_step(kkt, prob, it, &mut ws.lin, &ws.targets, &mut ws.d);
        }
    }

    /// Filter line search (Sec. 2.3) from `alpha_max`: the accepted step length and its type
    /// (f or h), and the current point's side of the filter test.
    fn search(&mut self, alpha_max: f64) -> (Option<(f64, bool)>, Current) {
        let te = Instant::now();
        let s = Search::new(&self.prob, &self.it, &self.ws, &self.par, self.st.max_soc);
        let found = line_search(self.nlp, &mut self.kkt, &self.prob, &self.it, &mut self.ws, &s, alpha_max);
        self.stats.time_eval += te.elapsed().as_secs_f64();
        if let Some((_, _, true)) = found {
            self.stats.soc_steps += 1;
        }
        (found.map(|(alpha, f_type, _)| (alpha, f_type)), s.cur)
    }

    /// No acceptable step: the restoration phase (restoration.rs) looks for a point with less
    /// violation that the filter (with the current point added) accepts. `Continue` from the
    /// restored point, or the end of the solve.
    fn restore(&mut self, meas: &Measure, cur: &Current) -> ControlFlow<Status> {
        let st = self.st;
        let infeasible =
            if meas.r.feasibility > st.acceptable_feasibility { Status::Infeasible } else { Status::NumericalFailure };
        if meas.acceptable || !st.restoration || self.restorations >= st.max_restorations {
            return ControlFlow::Break(if meas.acceptable { Status::Acceptable } else { infeasible });
        }
        self.restorations += 1;
        self.par.filter.push(((1.0 - GAMMA_THETA) * cur.theta, cur.phi - GAMMA_PHI * cur.theta));
        let (prob, par) = (&self.prob, &self.par);
        let (kind, cl, xb, sb, free_vars, structure) =
            (&prob.kind, &prob.cl, &prob.xb, &prob.sb, &prob.free_vars, prob.structure);
        let (n_blocks, tau, mu, tol_feasibility) = (&prob.n_blocks, par.tau, par.mu, st.tol_feasibility);
        let rctx = restoration::Ctx { kind, cl, xb, sb, free_vars, structure, n_blocks, tau, mu, tol_feasibility };
        let mut accept = |xt: &[f64], stt: &[f64], ct: &[f64], ft: f64| -> bool {
            let theta_t = prob.theta(ct, stt);
            let phi_t = prob.barrier(ft, xt, stt, mu);
            theta_t <= RESTORED_THETA * cur.theta
                && phi_t.is_finite()
                && !par.filter.iter().any(|&(tf, pf)| theta_t >= tf && phi_t >= pf)
        };
        let te = Instant::now();
        let outcome = restoration::restore(self.nlp, &mut self.kkt, &rctx, &self.it, &mut accept);
        self.stats.time_eval += te.elapsed().as_secs_f64();
        let it = &mut self.it;
        match outcome {
            restoration::Outcome::Restored { x, s, c, f, grad, jac, iterations } => {
                self.stats.restoration_iterations += iterations;
                (it.x, it.s, it.c, it.f, it.grad, it.jac) = (x, s, c, f, grad, jac);
                // Bound multipliers centred at mu (gap * z = mu), constraint multipliers reset.
                prob.xb.centred_multipliers(&it.x, |_| 0.0, mu, &mut it.zl, &mut it.zu);
                prob.sb.centred_multipliers(&it.s, |_| 0.0, mu, &mut it.vl, &mut it.vu);
                it.lam.fill(0.0);
                self.infeasible_count = 0;
                ControlFlow::Continue(())
            }
            restoration::Outcome::Infeasible { x, s, iterations } => {
                self.stats.restoration_iterations += iterations;
                (it.x, it.s) = (x, s);
                ControlFlow::Break(Status::Infeasible)
            }
            restoration::Outcome::Failed { iterations } => {
                self.stats.restoration_iterations += iterations;
                ControlFlow::Break(infeasible)
            }
        }
    }

    /// Move to the accepted trial point `ws.trial`: the filter augmented after an h-type
    /// step, the functions evaluated there, the multipliers stepped. Ends the solve where the
    /// steps only serve a violation that barely decreases (infeasibility).
    fn take_step(&mut self, alpha: f64, alpha_z: f64, f_type: bool, cur: &Current) -> Option<Status> {
        let (st, theta) = (self.st, cur.theta);
        if !f_type {
            self.par.filter.push(((1.0 - GAMMA_THETA) * theta, cur.phi - GAMMA_PHI * theta));
        }
        let (it, trial) = (&mut self.it, &mut self.ws.trial);
        let te = Instant::now();
        let Ok(ft) = self.nlp.eval_derivs(&trial.x, &mut it.grad, &mut it.c, &mut it.jac) else {
            return Some(Status::NumericalFailure);
        };
        self.stats.time_eval += te.elapsed().as_secs_f64();
        let theta_new = self.prob.theta(&it.c, &trial.s);
        it.f = ft;
        std::mem::swap(&mut it.x, &mut trial.x);
        std::mem::swap(&mut it.s, &mut trial.s);
        if !f_type && theta_new > 0.9 * theta && theta > st.acceptable_feasibility && alpha < 0.1 {
            self.infeasible_count += 1;
            if self.infeasible_count >= st.infeasible_iter {
                return Some(Status::Infeasible);
            }
        } else {
            self.infeasible_count = 0;
        }
        it.step_multipliers(&self.prob, &self.ws.d, alpha, alpha_z, self.par.mu);
        None
    }

    fn finish(self, status: Status) -> NlpResult {
        self.it.finish(status, &self.prob, self.stats, self.start)
    }
}

/// The slacks pushed into their bounds from c(x) and the starting multipliers; returns the
/// barrier parameter to start with. Bound multipliers: from the warm start's signed z
/// (z > 0 at an upper bound) or 1. A warm start begins at the barrier parameter its own point
/// is centred for: the mean complementarity gap * z of its multipliers, clipped to
/// [mu_warm_min, mu_init_warm]; a multiplier below mu0 / gap (an inactive bound) is raised to
/// it, so every pair starts with gap * z >= mu0 and no pair far below the others.
fn initial_multipliers(prob: &Problem, it: &mut Iterate, warm: &WarmStart, push: f64, st: &IpmSettings) -> f64 {
    let m = prob.m;
    for i in 0..m {
        it.s[i] = if prob.ineq[i] { prob.sb.push_inside(i, it.c[i], push) } else { 0.0 };
    }
    if !(warm.lambda.len() == m && m > 0) {
        prob.xb.fill_multipliers(1.0, &mut it.zl, &mut it.zu);
        prob.sb.fill_multipliers(1.0, &mut it.vl, &mut it.vu);
        return st.mu_init;
    }
    for i in 0..m {
        let l = warm.lambda[i];
        it.lam[i] = if l.is_finite() && prob.kind[i] != RowKind::Free { l } else { 0.0 };
    }
    let zw = |j: usize| warm.z_bounds.get(j).copied().filter(|v| v.is_finite()).unwrap_or(0.0);
    let (sx, nx) = prob.xb.complementarity_sum(&it.x, zw);
    let (ss, ns) = prob.sb.complementarity_sum(&it.s, |i| it.lam[i]);
    let mu0 = if nx + ns > 0 { (sx + ss) / (nx + ns) as f64 } else { st.mu_init_warm };
    let mu0 = mu0.clamp(st.mu_warm_min, st.mu_init_warm);
    prob.xb.centred_multipliers(&it.x, zw, mu0, &mut it.zl, &mut it.zu);
    prob.sb.centred_multipliers(&it.s, |i| it.lam[i], mu0, &mut it.vl, &mut it.vu);
    mu0
}

/// Cold start: least-squares multipliers (IPOPT Sec. 3.6) from
/// [I J^T; J 0] [w; lam] = [-(grad - zl + zu); 0], kept if none exceeds `max`.
fn least_squares_multipliers(kkt: &mut Kkt, prob: &Problem, it: &mut Iterate, lin: &mut Linear, max: f64) {
    let dx = vec![1.0; prob.nf];
    let dc: Vec<f64> = prob.kind.iter().map(|k| if *k == RowKind::Free { 1.0 } else { 0.0 }).collect();
    for b in lin.blocks.iter_mut() {
        b.fill(0.0);
    }
    masked_jac(&it.jac, prob.structure, &prob.kind, &mut lin.jac_used);
    kkt.fill(&lin.blocks, &lin.jac_used, &dx, &dc);
    kkt.shift_dual(1e-12);
    if kkt.factor().is_none() {
        return;
    }
    let rhs = &mut lin.sol;
    rhs.fill(0.0);
    for (k, &j) in prob.free_vars.iter().enumerate() {
        rhs[k] = -(it.grad[j] - it.zl[j] + it.zu[j]);
    }
    kkt.solve(rhs);
    let lam0 = &rhs[prob.nf..];
    let big = lam0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if big.is_finite() && big <= max {
        for ((l, &l0), kind) in it.lam.iter_mut().zip(lam0).zip(&prob.kind) {
            if *kind != RowKind::Free {
                *l = l0;
            }
        }
    }
}

//! A primal-dual interior-point NLP solver with a filter line search (the algorithm of
//! IPOPT: Wachter & Biegler, Math. Program. 106, 2006), on the same [`Nlp`] trait as the SQP.
//!
//! One sparse LDL^T of the KKT matrix per iteration with the exact Lagrangian Hessian,
//! convexified by an inertia correction (a multiple of the identity on the primal block)
//! instead of the SQP's per-block eigenvalue clipping, so the local convergence is that of
//! Newton's method. Inequality rows get slacks; fixed variables are left out of the KKT.
//!
//! Outcomes are the SQP's [`Status`] and [`SqpResult`], so callers can use either solver.
//! Simplifications against IPOPT, on purpose: the monotone (Fiacco-McCormick) barrier
//! update only, no feasibility-restoration phase (a line search that fails, or a violation
//! that stops decreasing while the step only serves feasibility, ends as `Infeasible` when the
//! violation is above the acceptable level), and no NLP scaling (the OCPs are scaled by
//! their formulations).

use super::kkt::Kkt;
use super::sqp::{Residuals, SqpResult, SqpStats, Status, WarmStart};
use super::Nlp;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Settings of [`IpmSolver`]. Build with [`IpmSettings::builder`] or take [`Default`];
/// the defaults are IPOPT's where IPOPT has the option.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IpmSettings {
    /// Maximum iterations (default 300).
    pub max_iter: usize,
    /// Wall-time limit [s] (default: none).
    pub time_limit: f64,
    /// Termination, as the SQP's: stationarity (scaled by s_d, default 1e-6), constraint
    /// violation (absolute, default 1e-8) and complementarity (scaled, default 1e-6).
    pub tol_stationarity: f64,
    pub tol_feasibility: f64,
    pub tol_complementarity: f64,
    /// Acceptable level (defaults 1e-4, 1e-6, 1e-4) held for `acceptable_iter` iterations
    /// (default 10).
    pub acceptable_stationarity: f64,
    pub acceptable_feasibility: f64,
    pub acceptable_complementarity: f64,
    pub acceptable_iter: usize,
    /// Initial barrier parameter (default 0.1).
    pub mu_init: f64,
    /// Initial barrier parameter when the start has multipliers (default 1e-4).
    pub mu_init_warm: f64,
    /// Barrier decrease: mu <- max(mu_min, min(kappa_mu mu, mu^theta_mu)) (defaults 0.2, 1.5).
    pub kappa_mu: f64,
    pub theta_mu: f64,
    /// Smallest fraction-to-the-boundary parameter tau (default 0.99).
    pub tau_min: f64,
    /// Push of the starting point into the bounds, absolute and relative to the bound range
    /// (IPOPT's bound_push and bound_frac, default 1e-2 each; 1e-5 for a warm start).
    pub bound_push: f64,
    pub bound_push_warm: f64,
    /// Largest least-squares multiplier estimate kept at a cold start (default 1e3).
    pub constr_mult_init_max: f64,
    /// Second-order corrections tried after a rejected full step (default 4).
    pub max_soc: usize,
    /// Steps that end as `Infeasible` after this many consecutive iterations in which the
    /// line search needed the violation to decrease and it barely did (default 15).
    pub infeasible_iter: usize,
    /// Print one line per iteration to stderr (default false).
    pub verbose: bool,
}

impl Default for IpmSettings {
    fn default() -> Self {
        Self {
            max_iter: 300,
            time_limit: f64::INFINITY,
            tol_stationarity: 1e-6,
            tol_feasibility: 1e-8,
            tol_complementarity: 1e-6,
            acceptable_stationarity: 1e-4,
            acceptable_feasibility: 1e-6,
            acceptable_complementarity: 1e-4,
            acceptable_iter: 10,
            mu_init: 0.1,
            mu_init_warm: 1e-4,
            kappa_mu: 0.2,
            theta_mu: 1.5,
            tau_min: 0.99,
            bound_push: 1e-2,
            bound_push_warm: 1e-5,
            constr_mult_init_max: 1e3,
            max_soc: 4,
            infeasible_iter: 15,
            verbose: false,
        }
    }
}

impl IpmSettings {
    pub fn builder() -> IpmSettingsBuilder {
        IpmSettingsBuilder(Self::default())
    }

    /// Preset for MPC re-solves, the tolerances of [`super::SqpSettings::mpc`].
    pub fn mpc() -> Self {
        Self { tol_stationarity: 1e-4, tol_feasibility: 1e-6, tol_complementarity: 1e-4, ..Self::default() }
    }
}

/// Builder for [`IpmSettings`].
#[derive(Clone, Debug)]
pub struct IpmSettingsBuilder(IpmSettings);

macro_rules! setters {
    ($($name:ident : $t:ty),*) => {
        impl IpmSettingsBuilder {
            $(pub fn $name(mut self, v: $t) -> Self { self.0.$name = v; self })*
            pub fn build(self) -> IpmSettings { self.0 }
        }
    };
}
setters!(max_iter: usize, time_limit: f64, tol_stationarity: f64, tol_feasibility: f64,
    tol_complementarity: f64, acceptable_stationarity: f64, acceptable_feasibility: f64,
    acceptable_complementarity: f64, acceptable_iter: usize, mu_init: f64, mu_init_warm: f64,
    kappa_mu: f64, theta_mu: f64, tau_min: f64, bound_push: f64, bound_push_warm: f64,
    constr_mult_init_max: f64, max_soc: usize, infeasible_iter: usize, verbose: bool);

// Filter line-search constants (Wachter & Biegler 2006, Sec. 2.3; IPOPT's defaults).
const GAMMA_THETA: f64 = 1e-5;
const GAMMA_PHI: f64 = 1e-8;
const DELTA_SWITCH: f64 = 1.0;
const S_THETA: f64 = 1.1;
const S_PHI: f64 = 2.3;
const ETA_PHI: f64 = 1e-8;
const KAPPA_SOC: f64 = 0.99;
const KAPPA_EPS: f64 = 10.0;
const KAPPA_SIGMA: f64 = 1e10;
// Inertia correction (Sec. 3.1).
const DELTA_W_INIT: f64 = 1e-4;
const DELTA_W_MIN: f64 = 1e-20;
const DELTA_W_MAX: f64 = 1e40;
const KAPPA_W_MINUS: f64 = 1.0 / 3.0;
const KAPPA_W_PLUS: f64 = 8.0;
const KAPPA_W_PLUS_FIRST: f64 = 100.0;
const DELTA_C: f64 = 1e-8;

/// How a constraint row enters the barrier problem.
#[derive(Clone, Copy, PartialEq)]
enum RowKind {
    /// c_i(x) = c_lo_i.
    Eq,
    /// c_i(x) - s_i = 0 with c_lo_i <= s_i <= c_hi_i (one bound may be infinite).
    Ineq,
    /// No finite bound: the row is ignored, its multiplier stays 0.
    Free,
}

/// One side of a bounded quantity (a variable or a slack): value - bound >= 0 or
/// bound - value >= 0, with its multiplier.
struct Side {
    lo: Vec<f64>,
    hi: Vec<f64>,
    has_lo: Vec<bool>,
    has_hi: Vec<bool>,
}

impl Side {
    fn new(lo: Vec<f64>, hi: Vec<f64>, active: &[bool]) -> Self {
        let has_lo = lo.iter().zip(active).map(|(v, &a)| a && v.is_finite()).collect();
        let has_hi = hi.iter().zip(active).map(|(v, &a)| a && v.is_finite()).collect();
        Self { lo, hi, has_lo, has_hi }
    }
    /// Move v strictly inside its bounds (IPOPT's bound_push / bound_frac, Sec. 3.6).
    fn push_inside(&self, j: usize, v: f64, push: f64) -> f64 {
        let (l, h) = (self.lo[j], self.hi[j]);
        let (hl, hh) = (self.has_lo[j], self.has_hi[j]);
        let mut v = v;
        if hl && hh {
            let pl = (push * l.abs().max(1.0)).min(push * (h - l));
            let ph = (push * h.abs().max(1.0)).min(push * (h - l));
            v = v.clamp(l + pl, h - ph);
        } else if hl {
            v = v.max(l + push * l.abs().max(1.0));
        } else if hh {
            v = v.min(h - push * h.abs().max(1.0));
        }
        v
    }
    fn gap_lo(&self, j: usize, v: f64) -> f64 {
        v - self.lo[j]
    }
    fn gap_hi(&self, j: usize, v: f64) -> f64 {
        self.hi[j] - v
    }
}

/// The interior-point solver.
pub struct IpmSolver {
    pub settings: IpmSettings,
}

struct Point {
    x: Vec<f64>,
    s: Vec<f64>,
    lam: Vec<f64>,
    zl: Vec<f64>,
    zu: Vec<f64>,
    vl: Vec<f64>,
    vu: Vec<f64>,
}

fn fraction_to_boundary(tau: f64, v: &[f64], dv: &[f64], lo: &[f64], hi: &[f64], has_lo: &[bool], has_hi: &[bool]) -> f64 {
    let mut a = 1.0f64;
    for j in 0..v.len() {
        if has_lo[j] && dv[j] < 0.0 {
            a = a.min(-tau * (v[j] - lo[j]) / dv[j]);
        }
        if has_hi[j] && dv[j] > 0.0 {
            a = a.min(tau * (hi[j] - v[j]) / dv[j]);
        }
    }
    a
}

fn mult_fraction(tau: f64, z: &[f64], dz: &[f64], has: &[bool]) -> f64 {
    let mut a = 1.0f64;
    for j in 0..z.len() {
        if has[j] && dz[j] < 0.0 {
            a = a.min(-tau * z[j] / dz[j]);
        }
    }
    a
}

impl IpmSolver {
    pub fn new(settings: IpmSettings) -> Self {
        Self { settings }
    }

    /// Solve from `warm.x`; with `warm.lambda` (and `warm.z_bounds`) the barrier starts at
    /// `mu_init_warm` and the point is pushed into the bounds by `bound_push_warm` only.
    pub fn solve<P: Nlp + ?Sized>(&self, nlp: &P, warm: &WarmStart) -> SqpResult {
        let st = &self.settings;
        let start = Instant::now();
        let (n, m) = (nlp.n(), nlp.m());
        let mut stats = SqpStats::default();
        let (mut xl, mut xu) = (vec![0.0; n], vec![0.0; n]);
        let (mut cl, mut cu) = (vec![0.0; m], vec![0.0; m]);
        nlp.var_bounds(&mut xl, &mut xu);
        nlp.con_bounds(&mut cl, &mut cu);
        let fixed: Vec<bool> = (0..n).map(|j| xl[j] >= xu[j]).collect();
        let kind: Vec<RowKind> = (0..m)
            .map(|i| {
                if cl[i] == cu[i] {
                    RowKind::Eq
                } else if cl[i].is_finite() || cu[i].is_finite() {
                    RowKind::Ineq
                } else {
                    RowKind::Free
                }
            })
            .collect();
        let ineq: Vec<bool> = kind.iter().map(|k| *k == RowKind::Ineq).collect();
        let free: Vec<bool> = fixed.iter().map(|f| !f).collect();
        let xb = Side::new(xl.clone(), xu.clone(), &free);
        let sb = Side::new(cl.clone(), cu.clone(), &ineq);
        let warm_given = warm.lambda.len() == m && m > 0;
        let push = if warm_given { st.bound_push_warm } else { st.bound_push };
        let mut x: Vec<f64> = (0..n)
            .map(|j| {
                let v = warm.x.get(j).copied().filter(|v| v.is_finite()).unwrap_or(0.0);
                if fixed[j] {
                    xl[j]
                } else {
                    xb.push_inside(j, v, push)
                }
            })
            .collect();
        let fail = |status: Status, x: Vec<f64>, f: f64, mut stats: SqpStats| {
            stats.solve_time = start.elapsed().as_secs_f64();
            SqpResult { status, x, objective: f, lambda: vec![0.0; m], z_bounds: vec![0.0; n], stats }
        };
        let mut kkt = match Kkt::new(nlp, &fixed) {
            Ok(k) => k,
            Err(_) => return fail(Status::NumericalFailure, x, f64::NAN, stats),
        };
        let nnz = nlp.jac_structure().len();
        let structure = nlp.jac_structure();
        let blocks_def = nlp.hess_blocks();
        let mut blocks: Vec<Vec<f64>> = blocks_def.iter().map(|b| vec![0.0; b.dim() * b.dim()]).collect();
        let (mut grad, mut c, mut jac) = (vec![0.0; n], vec![0.0; m], vec![0.0; nnz]);
        let te = Instant::now();
        let Ok(mut f) = nlp.eval_derivs(&x, &mut grad, &mut c, &mut jac) else {
            return fail(Status::NumericalFailure, x, f64::NAN, stats);
        };
        stats.time_eval += te.elapsed().as_secs_f64();
        let s: Vec<f64> = (0..m).map(|i| if ineq[i] { sb.push_inside(i, c[i], push) } else { 0.0 }).collect();
        // Bound multipliers: from the warm start's signed z (z > 0 at an upper bound) or 1.
        let mut zl = vec![0.0; n];
        let mut zu = vec![0.0; n];
        let zfloor = if warm_given { st.mu_init_warm } else { 1.0 };
        for j in 0..n {
            let zw = warm.z_bounds.get(j).copied().filter(|v| v.is_finite() && warm_given).unwrap_or(0.0);
            if xb.has_lo[j] {
                zl[j] = if warm_given { (-zw).max(zfloor) } else { 1.0 };
            }
            if xb.has_hi[j] {
                zu[j] = if warm_given { zw.max(zfloor) } else { 1.0 };
            }
        }
        let mut lam = vec![0.0; m];
        let mut vl = vec![0.0; m];
        let mut vu = vec![0.0; m];
        if warm_given {
            for i in 0..m {
                let l = if warm.lambda[i].is_finite() && kind[i] != RowKind::Free { warm.lambda[i] } else { 0.0 };
                lam[i] = l;
                if sb.has_lo[i] {
                    vl[i] = (-l).max(zfloor);
                }
                if sb.has_hi[i] {
                    vu[i] = l.max(zfloor);
                }
            }
        } else {
            for i in 0..m {
                if sb.has_lo[i] {
                    vl[i] = 1.0;
                }
                if sb.has_hi[i] {
                    vu[i] = 1.0;
                }
            }
        }
        let mut p = Point { x: std::mem::take(&mut x), s, lam, zl, zu, vl, vu };
        let nf = kkt.nf;
        let free_vars: Vec<usize> = (0..n).filter(|&j| !fixed[j]).collect();
        // Cold start: least-squares multipliers (IPOPT Sec. 3.6) from
        // [I J^T; J 0] [w; lam] = [-(grad - zl + zu); 0].
        if !warm_given && m > 0 {
            let dx = vec![1.0; nf];
            let dc: Vec<f64> = kind.iter().map(|k| if *k == RowKind::Free { 1.0 } else { 0.0 }).collect();
            for b in blocks.iter_mut() {
                b.fill(0.0);
            }
            let jac_used = masked_jac(&jac, structure, &kind);
            kkt.fill(&blocks, &jac_used, &dx, &dc);
            kkt.shift_dual(1e-12);
            stats.qp_iterations += 1;
            if kkt.factor().is_some() {
                let mut rhs = vec![0.0; nf + m];
                for (k, &j) in free_vars.iter().enumerate() {
                    rhs[k] = -(grad[j] - p.zl[j] + p.zu[j]);
                }
                kkt.solve(&mut rhs);
                let lam0 = &rhs[nf..];
                let big = lam0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                if big.is_finite() && big <= st.constr_mult_init_max {
                    for i in 0..m {
                        if kind[i] != RowKind::Free {
                            p.lam[i] = lam0[i];
                        }
                    }
                }
            }
        }
        let mut mu = if warm_given { st.mu_init_warm } else { st.mu_init };
        let mu_min = (st.tol_complementarity.min(st.tol_stationarity) / (KAPPA_EPS + 1.0)).min(1e-9);
        let mut tau = st.tau_min.max(1.0 - mu);
        let mut filter: Vec<(f64, f64)> = Vec::new();
        let theta_of = |c: &[f64], s: &[f64]| -> f64 {
            let mut t = 0.0;
            for i in 0..m {
                t += match kind[i] {
                    RowKind::Eq => (c[i] - cl[i]).abs(),
                    RowKind::Ineq => (c[i] - s[i]).abs(),
                    RowKind::Free => 0.0,
                };
            }
            t
        };
        let barrier = |f: f64, x: &[f64], s: &[f64], mu: f64| -> f64 {
            let mut phi = f;
            for j in 0..n {
                if xb.has_lo[j] {
                    phi -= mu * xb.gap_lo(j, x[j]).ln();
                }
                if xb.has_hi[j] {
                    phi -= mu * xb.gap_hi(j, x[j]).ln();
                }
            }
            for i in 0..m {
                if sb.has_lo[i] {
                    phi -= mu * sb.gap_lo(i, s[i]).ln();
                }
                if sb.has_hi[i] {
                    phi -= mu * sb.gap_hi(i, s[i]).ln();
                }
            }
            phi
        };
        let theta0 = theta_of(&c, &p.s);
        let theta_max = 1e4 * theta0.max(1.0);
        let theta_min = 1e-4 * theta0.max(1.0);
        let mut delta_w_last = 0.0f64;
        let mut last_needed = false;
        let mut jac_degenerate = false;
        let mut acceptable_count = 0usize;
        let mut infeasible_count = 0usize;
        let mut jt_lam = vec![0.0; n];
        let mut ctrial = vec![0.0; m];
        let (mut dxf, mut ds, mut dlam) = (vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        let (mut dzl, mut dzu, mut dvl, mut dvu) = (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
        let mut rhs = vec![0.0; nf + m];
        for iter in 0..=st.max_iter {
            stats.iterations = iter;
            // J^T lambda and the KKT error at mu = 0 and at mu.
            jt_lam.fill(0.0);
            for (k, &(i, j)) in structure.iter().enumerate() {
                if kind[i] != RowKind::Free {
                    jt_lam[j] += jac[k] * p.lam[i];
                }
            }
            let res = residuals(&p, &grad, &jt_lam, &c, &cl, &kind, &xb, &sb, &fixed, 0.0);
            stats.residuals = res.0;
            let r = res.0;
            if st.verbose {
                eprintln!(
                    "ipm {iter:3} f={f:.10e} feas={:.2e} stat={:.2e} compl={:.2e} mu={mu:.1e} dw={delta_w_last:.1e}",
                    r.feasibility, r.stationarity, r.complementarity
                );
            }
            let sc = res.1;
            if r.feasibility <= st.tol_feasibility
                && r.stationarity <= st.tol_stationarity * r.dual_scale
                && r.complementarity <= st.tol_complementarity * sc
            {
                return finish(Status::Converged, p, f, &jt_lam, &grad, &fixed, &kind, stats, start);
            }
            let acceptable = r.feasibility <= st.acceptable_feasibility
                && r.stationarity <= st.acceptable_stationarity * r.dual_scale
                && r.complementarity <= st.acceptable_complementarity * sc;
            acceptable_count = if acceptable { acceptable_count + 1 } else { 0 };
            if acceptable_count >= st.acceptable_iter {
                return finish(Status::Acceptable, p, f, &jt_lam, &grad, &fixed, &kind, stats, start);
            }
            if iter == st.max_iter {
                break;
            }
            if start.elapsed().as_secs_f64() >= st.time_limit {
                return finish(Status::TimeLimit, p, f, &jt_lam, &grad, &fixed, &kind, stats, start);
            }
            // Barrier update (monotone, Sec. 2.1, eq. 7).
            loop {
                let e_mu = residuals(&p, &grad, &jt_lam, &c, &cl, &kind, &xb, &sb, &fixed, mu);
                let err = (e_mu.0.stationarity / e_mu.0.dual_scale).max(e_mu.0.feasibility).max(e_mu.0.complementarity / e_mu.1);
                if err > KAPPA_EPS * mu || mu <= mu_min {
                    break;
                }
                mu = mu_min.max((st.kappa_mu * mu).min(mu.powf(st.theta_mu)));
                tau = st.tau_min.max(1.0 - mu);
                filter.clear();
            }
            // Hessian and the primal-dual KKT system (eq. 13, slacks eliminated).
            let th = Instant::now();
            if nlp.eval_hess(&p.x, 1.0, &p.lam, &mut blocks).is_err() || !blocks.iter().all(|b| super::all_finite(b)) {
                return finish(Status::NumericalFailure, p, f, &jt_lam, &grad, &fixed, &kind, stats, start);
            }
            stats.time_hess += th.elapsed().as_secs_f64();
            let tq = Instant::now();
            let mut sig_x = vec![0.0; nf];
            for (k, &j) in free_vars.iter().enumerate() {
                let mut sgm = 0.0;
                if xb.has_lo[j] {
                    sgm += p.zl[j] / xb.gap_lo(j, p.x[j]);
                }
                if xb.has_hi[j] {
                    sgm += p.zu[j] / xb.gap_hi(j, p.x[j]);
                }
                sig_x[k] = sgm;
            }
            let sig_s: Vec<f64> = (0..m)
                .map(|i| {
                    let mut sgm = 0.0;
                    if sb.has_lo[i] {
                        sgm += p.vl[i] / sb.gap_lo(i, p.s[i]);
                    }
                    if sb.has_hi[i] {
                        sgm += p.vu[i] / sb.gap_hi(i, p.s[i]);
                    }
                    sgm
                })
                .collect();
            let jac_used = masked_jac(&jac, structure, &kind);
            // Inertia correction (Algorithm IC, Sec. 3.1).
            // Where the last iteration needed a correction, start from a third of it rather
            // than from zero (saves the factorisation that would be rejected).
            let mut delta_w = if delta_w_last > 0.0 && last_needed { DELTA_W_MIN.max(KAPPA_W_MINUS * delta_w_last) } else { 0.0 };
            // Once the Jacobian showed itself rank deficient, delta_c stays on (IPOPT's
            // perturb_always_cd after a structural degeneracy).
            let mut delta_c = if jac_degenerate { DELTA_C * mu.powf(0.25) } else { 0.0 };
            let mut attempt = 0;
            let ok = loop {
                attempt += 1;
                let dc: Vec<f64> = (0..m)
                    .map(|i| match kind[i] {
                        RowKind::Eq => delta_c,
                        RowKind::Ineq => 1.0 / (sig_s[i] + delta_w).max(1e-300) + delta_c,
                        RowKind::Free => 1.0,
                    })
                    .collect();
                let dxd: Vec<f64> = sig_x.iter().map(|v| v + delta_w).collect();
                kkt.fill(&blocks, &jac_used, &dxd, &dc);
                stats.qp_iterations += 1;
                match kkt.factor() {
                    Some(inr) if inr.pos == nf && inr.neg == m && inr.zero == 0 => break true,
                    other => {
                        // Too few negative pivots (or a zero one): the constraint Jacobian is
                        // rank deficient, which delta_c cures; too few positive ones: W is not
                        // positive definite on the null space of J, which delta_w cures.
                        let dual_deficient = other.map_or(true, |i| i.zero > 0 || i.neg < m);
                        if dual_deficient && delta_c == 0.0 {
                            delta_c = DELTA_C * mu.powf(0.25);
                            jac_degenerate = true;
                            continue;
                        }
                        if delta_w == 0.0 {
                            delta_w = if delta_w_last == 0.0 { DELTA_W_INIT } else { DELTA_W_MIN.max(KAPPA_W_MINUS * delta_w_last) };
                        } else {
                            delta_w *= if delta_w_last == 0.0 { KAPPA_W_PLUS_FIRST } else { KAPPA_W_PLUS };
                        }
                        if delta_w > DELTA_W_MAX || attempt > 60 {
                            break false;
                        }
                    }
                }
            };
            if !ok {
                stats.time_qp += tq.elapsed().as_secs_f64();
                return finish(Status::NumericalFailure, p, f, &jt_lam, &grad, &fixed, &kind, stats, start);
            }
            last_needed = delta_w > 0.0;
            if delta_w > 0.0 {
                delta_w_last = delta_w;
            }
            // Right-hand side.
            let mut rs = vec![0.0; m];
            for (k, &j) in free_vars.iter().enumerate() {
                let mut g = grad[j] + jt_lam[j];
                if xb.has_lo[j] {
                    g -= mu / xb.gap_lo(j, p.x[j]);
                }
                if xb.has_hi[j] {
                    g += mu / xb.gap_hi(j, p.x[j]);
                }
                rhs[k] = -g;
            }
            for i in 0..m {
                rhs[nf + i] = match kind[i] {
                    RowKind::Eq => -(c[i] - cl[i]),
                    RowKind::Ineq => {
                        let mut r = -p.lam[i];
                        if sb.has_lo[i] {
                            r -= mu / sb.gap_lo(i, p.s[i]);
                        }
                        if sb.has_hi[i] {
                            r += mu / sb.gap_hi(i, p.s[i]);
                        }
                        rs[i] = r;
                        -(c[i] - p.s[i]) - r / (sig_s[i] + delta_w)
                    }
                    RowKind::Free => 0.0,
                };
            }
            let rhs0 = rhs.clone();
            kkt.solve(&mut rhs);
            refine(&mut kkt, &rhs0, &mut rhs);
            stats.time_qp += tq.elapsed().as_secs_f64();
            // Recover the full step.
            dxf.fill(0.0);
            for (k, &j) in free_vars.iter().enumerate() {
                dxf[j] = rhs[k];
            }
            for i in 0..m {
                dlam[i] = if kind[i] == RowKind::Free { 0.0 } else { rhs[nf + i] };
                ds[i] = if ineq[i] { (dlam[i] - rs[i]) / (sig_s[i] + delta_w) } else { 0.0 };
            }
            for j in 0..n {
                dzl[j] = if xb.has_lo[j] { (mu - p.zl[j] * xb.gap_lo(j, p.x[j]) - p.zl[j] * dxf[j]) / xb.gap_lo(j, p.x[j]) } else { 0.0 };
                dzu[j] = if xb.has_hi[j] { (mu - p.zu[j] * xb.gap_hi(j, p.x[j]) + p.zu[j] * dxf[j]) / xb.gap_hi(j, p.x[j]) } else { 0.0 };
            }
            for i in 0..m {
                dvl[i] = if sb.has_lo[i] { (mu - p.vl[i] * sb.gap_lo(i, p.s[i]) - p.vl[i] * ds[i]) / sb.gap_lo(i, p.s[i]) } else { 0.0 };
                dvu[i] = if sb.has_hi[i] { (mu - p.vu[i] * sb.gap_hi(i, p.s[i]) + p.vu[i] * ds[i]) / sb.gap_hi(i, p.s[i]) } else { 0.0 };
            }
            if !super::all_finite(&dxf) || !super::all_finite(&ds) || !super::all_finite(&dlam) {
                return finish(Status::NumericalFailure, p, f, &jt_lam, &grad, &fixed, &kind, stats, start);
            }
            // Fraction to the boundary (eqs 15, 16).
            let alpha_max = fraction_to_boundary(tau, &p.x, &dxf, &xb.lo, &xb.hi, &xb.has_lo, &xb.has_hi)
                .min(fraction_to_boundary(tau, &p.s, &ds, &sb.lo, &sb.hi, &sb.has_lo, &sb.has_hi));
            let alpha_z = mult_fraction(tau, &p.zl, &dzl, &xb.has_lo)
                .min(mult_fraction(tau, &p.zu, &dzu, &xb.has_hi))
                .min(mult_fraction(tau, &p.vl, &dvl, &sb.has_lo))
                .min(mult_fraction(tau, &p.vu, &dvu, &sb.has_hi));
            // Filter line search (Sec. 2.3).
            let te = Instant::now();
            let theta = theta_of(&c, &p.s);
            let phi = barrier(f, &p.x, &p.s, mu);
            let mut gphi_d = 0.0;
            for j in 0..n {
                let mut g = grad[j];
                if xb.has_lo[j] {
                    g -= mu / xb.gap_lo(j, p.x[j]);
                }
                if xb.has_hi[j] {
                    g += mu / xb.gap_hi(j, p.x[j]);
                }
                gphi_d += g * dxf[j];
            }
            for i in 0..m {
                let mut g = 0.0;
                if sb.has_lo[i] {
                    g -= mu / sb.gap_lo(i, p.s[i]);
                }
                if sb.has_hi[i] {
                    g += mu / sb.gap_hi(i, p.s[i]);
                }
                gphi_d += g * ds[i];
            }
            let alpha_min = {
                let mut a = GAMMA_THETA;
                if gphi_d < 0.0 {
                    a = a.min(GAMMA_PHI * theta / -gphi_d);
                    if theta <= theta_min {
                        a = a.min(DELTA_SWITCH * theta.powf(S_THETA) / (-gphi_d).powf(S_PHI));
                    }
                }
                0.05 * a
            };
            let mut alpha = alpha_max;
            let mut accepted: Option<(Vec<f64>, Vec<f64>, f64, bool)> = None;
            let mut xt = vec![0.0; n];
            let mut stt = vec![0.0; m];
            let mut first = true;
            while alpha >= alpha_min.min(alpha_max) && accepted.is_none() {
                for j in 0..n {
                    xt[j] = p.x[j] + alpha * dxf[j];
                }
                for i in 0..m {
                    stt[i] = p.s[i] + alpha * ds[i];
                }
                let trial = nlp.eval(&xt, &mut ctrial).ok();
                if let Some(ft) = trial {
                    let theta_t = theta_of(&ctrial, &stt);
                    let phi_t = barrier(ft, &xt, &stt, mu);
                    let verdict = filter_verdict(theta, phi, theta_t, phi_t, alpha, gphi_d, theta_min, theta_max, &filter);
                    if let Some(f_type) = verdict {
                        accepted = Some((xt.clone(), stt.clone(), alpha, f_type));
                        break;
                    }
                    // Second-order correction after a rejected first trial that increased the
                    // violation (Sec. 2.4).
                    if first && theta_t >= theta && st.max_soc > 0 {
                        if let Some(acc) = self.second_order_correction(
                            nlp, &mut kkt, &p, &dxf, &ds, alpha, &c, &cl, &kind, &ineq, &xb, &sb, &free_vars, &sig_s, delta_w, tau,
                            theta, phi, gphi_d, theta_min, theta_max, &filter, mu, &rhs0, &barrier, &theta_of, &mut stats,
                        ) {
                            accepted = Some(acc);
                            break;
                        }
                    }
                }
                first = false;
                alpha *= 0.5;
            }
            stats.time_eval += te.elapsed().as_secs_f64();
            let Some((xn, sn, alpha, f_type)) = accepted else {
                // No acceptable step: without a restoration phase the run ends here.
                let status = if acceptable {
                    Status::Acceptable
                } else if r.feasibility > st.acceptable_feasibility {
                    Status::Infeasible
                } else {
                    Status::NumericalFailure
                };
                return finish(status, p, f, &jt_lam, &grad, &fixed, &kind, stats, start);
            };
            if !f_type {
                filter.push(((1.0 - GAMMA_THETA) * theta, phi - GAMMA_PHI * theta));
            }
            // Infeasibility: the steps only serve the violation and it barely decreases.
            let te2 = Instant::now();
            let ft = match nlp.eval_derivs(&xn, &mut grad, &mut c, &mut jac) {
                Ok(v) => v,
                Err(_) => return finish(Status::NumericalFailure, p, f, &jt_lam, &grad, &fixed, &kind, stats, start),
            };
            stats.time_eval += te2.elapsed().as_secs_f64();
            let theta_new = theta_of(&c, &sn);
            if !f_type && theta_new > 0.9 * theta && theta > st.acceptable_feasibility && alpha < 0.1 {
                infeasible_count += 1;
                if infeasible_count >= st.infeasible_iter {
                    p.x = xn;
                    p.s = sn;
                    return finish(Status::Infeasible, p, ft, &jt_lam, &grad, &fixed, &kind, stats, start);
                }
            } else {
                infeasible_count = 0;
            }
            f = ft;
            p.x = xn;
            p.s = sn;
            for i in 0..m {
                p.lam[i] += alpha * dlam[i];
            }
            for j in 0..n {
                p.zl[j] += alpha_z * dzl[j];
                p.zu[j] += alpha_z * dzu[j];
            }
            for i in 0..m {
                p.vl[i] += alpha_z * dvl[i];
                p.vu[i] += alpha_z * dvu[i];
            }
            // Keep the primal-dual Hessian close to the primal one (eq. 16).
            for j in 0..n {
                if xb.has_lo[j] {
                    let g = xb.gap_lo(j, p.x[j]);
                    p.zl[j] = p.zl[j].clamp(mu / (KAPPA_SIGMA * g), KAPPA_SIGMA * mu / g);
                }
                if xb.has_hi[j] {
                    let g = xb.gap_hi(j, p.x[j]);
                    p.zu[j] = p.zu[j].clamp(mu / (KAPPA_SIGMA * g), KAPPA_SIGMA * mu / g);
                }
            }
            for i in 0..m {
                if sb.has_lo[i] {
                    let g = sb.gap_lo(i, p.s[i]);
                    p.vl[i] = p.vl[i].clamp(mu / (KAPPA_SIGMA * g), KAPPA_SIGMA * mu / g);
                }
                if sb.has_hi[i] {
                    let g = sb.gap_hi(i, p.s[i]);
                    p.vu[i] = p.vu[i].clamp(mu / (KAPPA_SIGMA * g), KAPPA_SIGMA * mu / g);
                }
            }
            if st.verbose {
                eprintln!("    step alpha={alpha:.3e} alpha_z={alpha_z:.3e} {} dw={delta_w:.1e} dc={delta_c:.1e} factorisations={attempt}", if f_type { "f" } else { "h" });
            }
        }
        jt_lam.fill(0.0);
        for (k, &(i, j)) in structure.iter().enumerate() {
            if kind[i] != RowKind::Free {
                jt_lam[j] += jac[k] * p.lam[i];
            }
        }
        stats.iterations = st.max_iter;
        finish(Status::IterationLimit, p, f, &jt_lam, &grad, &fixed, &kind, stats, start)
    }

    /// Second-order corrections (Sec. 2.4): re-solve with the constraint residual of the
    /// trial point accumulated into the right-hand side, up to `max_soc` times.
    #[allow(clippy::too_many_arguments)]
    fn second_order_correction<P: Nlp + ?Sized>(
        &self,
        nlp: &P,
        kkt: &mut Kkt,
        p: &Point,
        dx: &[f64],
        ds: &[f64],
        alpha: f64,
        c: &[f64],
        cl: &[f64],
        kind: &[RowKind],
        ineq: &[bool],
        xb: &Side,
        sb: &Side,
        free_vars: &[usize],
        sig_s: &[f64],
        delta_w: f64,
        tau: f64,
        theta: f64,
        phi: f64,
        gphi_d: f64,
        theta_min: f64,
        theta_max: f64,
        filter: &[(f64, f64)],
        mu: f64,
        rhs0: &[f64],
        barrier: &dyn Fn(f64, &[f64], &[f64], f64) -> f64,
        theta_of: &dyn Fn(&[f64], &[f64]) -> f64,
        stats: &mut SqpStats,
    ) -> Option<(Vec<f64>, Vec<f64>, f64, bool)> {
        let (n, m) = (p.x.len(), c.len());
        let nf = free_vars.len();
        // c_soc = alpha c(x) + c(x + alpha d); only the constraint part of the rhs changes.
        let mut csoc: Vec<f64> = (0..m)
            .map(|i| match kind[i] {
                RowKind::Eq => alpha * (c[i] - cl[i]),
                RowKind::Ineq => alpha * (c[i] - p.s[i]),
                RowKind::Free => 0.0,
            })
            .collect();
        let mut xt: Vec<f64> = (0..n).map(|j| p.x[j] + alpha * dx[j]).collect();
        let mut stt: Vec<f64> = (0..m).map(|i| p.s[i] + alpha * ds[i]).collect();
        let mut ct = vec![0.0; m];
        nlp.eval(&xt, &mut ct).ok()?;
        let mut theta_old = theta_of(&ct, &stt);
        for _ in 0..self.settings.max_soc {
            for i in 0..m {
                csoc[i] += match kind[i] {
                    RowKind::Eq => ct[i] - cl[i],
                    RowKind::Ineq => ct[i] - stt[i],
                    RowKind::Free => 0.0,
                };
            }
            let mut rhs = rhs0.to_vec();
            let mut rs = vec![0.0; m];
            for i in 0..m {
                match kind[i] {
                    RowKind::Eq => rhs[nf + i] = -csoc[i],
                    RowKind::Ineq => {
                        let mut r = -p.lam[i];
                        if sb.has_lo[i] {
                            r -= mu / sb.gap_lo(i, p.s[i]);
                        }
                        if sb.has_hi[i] {
                            r += mu / sb.gap_hi(i, p.s[i]);
                        }
                        rs[i] = r;
                        rhs[nf + i] = -csoc[i] - r / (sig_s[i] + delta_w);
                    }
                    RowKind::Free => {}
                }
            }
            kkt.solve(&mut rhs);
            let mut dxs = vec![0.0; n];
            for (k, &j) in free_vars.iter().enumerate() {
                dxs[j] = rhs[k];
            }
            let dss: Vec<f64> = (0..m).map(|i| if ineq[i] { (rhs[nf + i] - rs[i]) / (sig_s[i] + delta_w) } else { 0.0 }).collect();
            let a = fraction_to_boundary(tau, &p.x, &dxs, &xb.lo, &xb.hi, &xb.has_lo, &xb.has_hi)
                .min(fraction_to_boundary(tau, &p.s, &dss, &sb.lo, &sb.hi, &sb.has_lo, &sb.has_hi));
            for j in 0..n {
                xt[j] = p.x[j] + a * dxs[j];
            }
            for i in 0..m {
                stt[i] = p.s[i] + a * dss[i];
            }
            let ft = nlp.eval(&xt, &mut ct).ok()?;
            let theta_t = theta_of(&ct, &stt);
            let phi_t = barrier(ft, &xt, &stt, mu);
            if let Some(f_type) = filter_verdict(theta, phi, theta_t, phi_t, alpha, gphi_d, theta_min, theta_max, filter) {
                stats.soc_steps += 1;
                return Some((xt, stt, alpha, f_type));
            }
            if theta_t > KAPPA_SOC * theta_old {
                return None;
            }
            theta_old = theta_t;
        }
        None
    }
}

/// The filter's verdict on a trial point: `Some(true)` for an f-type (Armijo) step,
/// `Some(false)` for an h-type step (the filter is then augmented), `None` for a rejection.
#[allow(clippy::too_many_arguments)]
fn filter_verdict(
    theta: f64,
    phi: f64,
    theta_t: f64,
    phi_t: f64,
    alpha: f64,
    gphi_d: f64,
    theta_min: f64,
    theta_max: f64,
    filter: &[(f64, f64)],
) -> Option<bool> {
    if !theta_t.is_finite() || !phi_t.is_finite() || theta_t > theta_max {
        return None;
    }
    if filter.iter().any(|&(tf, pf)| theta_t >= tf && phi_t >= pf) {
        return None;
    }
    // Switching condition (eq. 19) and Armijo (eq. 20).
    let switching = gphi_d < 0.0 && alpha * (-gphi_d).powf(S_PHI) > DELTA_SWITCH * theta.powf(S_THETA);
    if theta <= theta_min && switching {
        return if phi_t <= phi + ETA_PHI * alpha * gphi_d { Some(true) } else { None };
    }
    if switching && phi_t <= phi + ETA_PHI * alpha * gphi_d {
        return Some(true);
    }
    // Sufficient decrease with respect to the current point (eq. 18).
    let tol = 10.0 * f64::EPSILON * phi.abs().max(1.0);
    if theta_t <= (1.0 - GAMMA_THETA) * theta || phi_t <= phi - GAMMA_PHI * theta + tol {
        return Some(false);
    }
    None
}

/// The Jacobian values with the rows of unbounded constraints zeroed.
fn masked_jac(jac: &[f64], structure: &[(usize, usize)], kind: &[RowKind]) -> Vec<f64> {
    jac.iter().zip(structure).map(|(&v, &(i, _))| if kind[i] == RowKind::Free { 0.0 } else { v }).collect()
}

/// Iterative refinement of a KKT solve: up to two corrections while they help.
fn refine(kkt: &mut Kkt, b: &[f64], x: &mut [f64]) {
    let dim = b.len();
    let mut r = vec![0.0; dim];
    let bn = b.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1.0);
    for _ in 0..2 {
        kkt.multiply(x, &mut r);
        let mut rn = 0.0f64;
        for k in 0..dim {
            r[k] = b[k] - r[k];
            rn = rn.max(r[k].abs());
        }
        if rn <= 1e-14 * bn {
            return;
        }
        kkt.solve(&mut r);
        for k in 0..dim {
            x[k] += r[k];
        }
    }
}

/// The KKT residuals of the barrier problem at `mu` (mu = 0: of the NLP), in the SQP's
/// [`Residuals`] form, and the complementarity scaling s_c (IPOPT eq. 5).
#[allow(clippy::too_many_arguments)]
fn residuals(
    p: &Point,
    grad: &[f64],
    jt_lam: &[f64],
    c: &[f64],
    cl: &[f64],
    kind: &[RowKind],
    xb: &Side,
    sb: &Side,
    fixed: &[bool],
    mu: f64,
) -> (Residuals, f64) {
    let (n, m) = (p.x.len(), c.len());
    let mut stat = 0.0f64;
    let mut compl = 0.0f64;
    let mut feas = 0.0f64;
    let (mut z1, mut nz) = (0.0f64, 0usize);
    for j in 0..n {
        if fixed[j] {
            continue;
        }
        stat = stat.max((grad[j] + jt_lam[j] - p.zl[j] + p.zu[j]).abs());
        if xb.has_lo[j] {
            compl = compl.max((xb.gap_lo(j, p.x[j]) * p.zl[j] - mu).abs());
            z1 += p.zl[j].abs();
            nz += 1;
        }
        if xb.has_hi[j] {
            compl = compl.max((xb.gap_hi(j, p.x[j]) * p.zu[j] - mu).abs());
            z1 += p.zu[j].abs();
            nz += 1;
        }
    }
    let mut l1 = 0.0f64;
    for i in 0..m {
        match kind[i] {
            RowKind::Eq => feas = feas.max((c[i] - cl[i]).abs()),
            RowKind::Ineq => {
                // Violation of the original bounds (the slack is within its own).
                let v = (sb.lo[i] - c[i]).max(c[i] - sb.hi[i]).max(0.0);
                feas = feas.max(v.max((c[i] - p.s[i]).abs()));
                stat = stat.max((-p.lam[i] - p.vl[i] + p.vu[i]).abs());
                if sb.has_lo[i] {
                    compl = compl.max((sb.gap_lo(i, p.s[i]) * p.vl[i] - mu).abs());
                    z1 += p.vl[i].abs();
                    nz += 1;
                }
                if sb.has_hi[i] {
                    compl = compl.max((sb.gap_hi(i, p.s[i]) * p.vu[i] - mu).abs());
                    z1 += p.vu[i].abs();
                    nz += 1;
                }
            }
            RowKind::Free => {}
        }
        l1 += p.lam[i].abs();
    }
    let s_max = 100.0;
    let dual_scale = ((l1 + z1) / ((n + m).max(1) as f64)).max(s_max) / s_max;
    let s_c = (z1 / (nz.max(1) as f64)).max(s_max) / s_max;
    (Residuals { stationarity: stat, feasibility: feas, complementarity: compl, dual_scale }, s_c)
}

/// The result in the SQP's form: lambda per row (> 0 where the upper bound is active) and the
/// signed bound multipliers z = z_U - z_L (for a fixed variable: the value closing the
/// stationarity of its gradient row).
#[allow(clippy::too_many_arguments)]
fn finish(
    status: Status,
    p: Point,
    f: f64,
    jt_lam: &[f64],
    grad: &[f64],
    fixed: &[bool],
    kind: &[RowKind],
    mut stats: SqpStats,
    start: Instant,
) -> SqpResult {
    let n = p.x.len();
    let z: Vec<f64> = (0..n)
        .map(|j| if fixed[j] { -(grad[j] + jt_lam[j]) } else { p.zu[j] - p.zl[j] })
        .collect();
    let lambda: Vec<f64> = p.lam.iter().zip(kind).map(|(&l, k)| if *k == RowKind::Free { 0.0 } else { l }).collect();
    stats.solve_time = start.elapsed().as_secs_f64();
    SqpResult { status, x: p.x, objective: f, lambda, z_bounds: z, stats }
}

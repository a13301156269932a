//! The hp Legendre-Gauss-Radau transcription of a multi-phase [`Ocp`] into a sparse [`Nlp`].
//!
//! Variables, phase by phase: for every collocation point (x, u), then the phase end point x,
//! then the phase duration T^i. Constraints, phase by phase: for every collocation point the
//! nx collocation defects (5.24) in differential form, D X - (T^i h_j / 2) f(X, U) = 0, and
//! the path constraints; the path constraints again at the end point (optional); then the
//! phase continuity rows (5.3)/(6.7), the horizon row (5.8)/(6.10) and the event rows (6.9).
//! The Lagrangian Hessian is one dense block per collocation point over (x_k, u_k, T^i), one
//! per constrained end point, and one over (x(0), x(T_p), T_p) for the Mayer and event terms.
//! The node blocks keep only the node variables the phase's functions can depend on (probed
//! once per phase, `derivs::node_support`).

use super::derivs::{self, BoundaryFirst, NodeFirst, NodeSupport, MAX_BLOCK};
use super::guess::Guess;
use super::lgr::Lgr;
use super::{Ocp, OcpError, OcpModel};
use crate::nlp::{HessBlock, Nlp, NonFinite};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

#[derive(Clone, Debug)]
struct Interval {
    /// LGR points.
    n: usize,
    /// Index of the interval's first point within the phase.
    first: usize,
    /// Fraction of the phase duration.
    frac: f64,
    /// Fraction of the phase duration before the interval.
    start: f64,
    /// Index into the LGR cache.
    lgr: usize,
}

#[derive(Clone, Debug)]
struct PhaseLayout {
    var0: usize,
    n_col: usize,
    intervals: Vec<Interval>,
    ng: usize,
    row0: usize,
    /// Where the node Hessians of this phase can be nonzero (the blocks' coordinates).
    sup: NodeSupport,
    /// The same for the end-point path-constraint block.
    end_sup: NodeSupport,
}

/// The transcribed NLP of an [`Ocp`].
pub struct Transcription<M: OcpModel> {
    ocp: Ocp<M>,
    nx: usize,
    nu: usize,
    ne: usize,
    phases: Vec<PhaseLayout>,
    lgr: Vec<Lgr>,
    n: usize,
    m: usize,
    row_cont: usize,
    row_hor: usize,
    row_ev: usize,
    jac: Vec<(usize, usize)>,
    blocks: Vec<HessBlock>,
    scratch: RefCell<Scratch>,
}

#[derive(Default)]
struct Scratch {
    node: NodeFirst,
    bnd: BoundaryFirst,
    fx: Vec<f64>,
    g: Vec<f64>,
}

/// The optimal trajectory of one phase.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PhasePlan {
    /// Time of every state point (collocation points and the end point) [s].
    pub t: Vec<f64>,
    pub x: Vec<Vec<f64>>,
    /// Control at every point (the end point repeats the last collocated control).
    pub u: Vec<Vec<f64>>,
    pub duration: f64,
}

/// The optimal multi-phase trajectory: what the MPC reads its commands from.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Plan {
    pub phases: Vec<PhasePlan>,
}

impl Plan {
    /// The first two state components (the vehicle models' x, y) at every node, in order.
    pub fn xy(&self) -> Vec<(f64, f64)> {
        self.phases.iter().flat_map(|p| p.x.iter().map(|x| (x[0], x[1]))).collect()
    }

    /// Prediction horizon T_p = sum of the phase durations.
    pub fn horizon(&self) -> f64 {
        self.phases.iter().map(|p| p.duration).sum()
    }
    /// Final state.
    pub fn final_state(&self) -> Option<&[f64]> {
        self.phases.last().and_then(|p| p.x.last()).map(|v| v.as_slice())
    }
    /// State and control at time `t` (linear interpolation between points, clamped to the
    /// horizon).
    pub fn sample(&self, t: f64) -> (Vec<f64>, Vec<f64>) {
        let mut pts: Vec<(f64, &Vec<f64>, &Vec<f64>)> = Vec::new();
        for ph in &self.phases {
            for ((ti, xi), ui) in ph.t.iter().zip(&ph.x).zip(&ph.u) {
                pts.push((*ti, xi, ui));
            }
        }
        interp(&pts, t)
    }
    /// A [`Guess`] from this plan shifted by `shift` seconds (the previous MPC plan moved by
    /// the execution horizon): the first phase is shortened by `shift`.
    pub fn shifted_guess(&self, shift: f64) -> Guess {
        let mut t = Vec::new();
        let mut x = Vec::new();
        let mut u = Vec::new();
        for ph in &self.phases {
            for ((ti, xi), ui) in ph.t.iter().zip(&ph.x).zip(&ph.u) {
                t.push(ti - shift);
                x.push(xi.clone());
                u.push(ui.clone());
            }
        }
        let mut durations: Vec<f64> = self.phases.iter().map(|p| p.duration).collect();
        let mut rest = shift;
        for d in durations.iter_mut() {
            let cut = rest.min(*d * 0.9);
            *d -= cut;
            rest -= cut;
        }
        Guess::Trajectory { t, x, u, durations }
    }
}

pub(crate) fn interp(pts: &[(f64, &Vec<f64>, &Vec<f64>)], t: f64) -> (Vec<f64>, Vec<f64>) {
    if pts.is_empty() {
        return (Vec::new(), Vec::new());
    }
    if t <= pts[0].0 {
        return (pts[0].1.clone(), pts[0].2.clone());
    }
    for w in pts.windows(2) {
        let (t0, x0, u0) = w[0];
        let (t1, x1, u1) = w[1];
        if t <= t1 {
            let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
            let lx = x0.iter().zip(x1).map(|(a, b)| a + s * (b - a)).collect();
            let lu = u0.iter().zip(u1).map(|(a, b)| a + s * (b - a)).collect();
            return (lx, lu);
        }
    }
    let last = pts[pts.len() - 1];
    (last.1.clone(), last.2.clone())
}

impl<M: OcpModel> Transcription<M> {
    /// Lay out the NLP. Fails on inconsistent dimensions, never panics.
    pub fn new(ocp: Ocp<M>) -> Result<Self, OcpError> {
        let nx = ocp.model.nx();
        let nu = ocp.model.nu();
        let ne = ocp.model.n_event();
        if ocp.phases.is_empty() {
            return Err(OcpError::NoPhases);
        }
        if ocp.initial_state.len() != nx {
            return Err(OcpError::InitialState { got: ocp.initial_state.len(), expected: nx });
        }
        if nx + nu + 1 > MAX_BLOCK {
            return Err(OcpError::BlockTooLarge(nx + nu + 1));
        }
        if 2 * nx + 1 > MAX_BLOCK {
            return Err(OcpError::BlockTooLarge(2 * nx + 1));
        }
        let mut lgr: Vec<Lgr> = Vec::new();
        let mut phases = Vec::new();
        let (mut var, mut row) = (0usize, 0usize);
        for (i, ph) in ocp.phases.iter().enumerate() {
            for (what, got, expected) in [
                ("x_lo", ph.x_lo.len(), nx),
                ("x_hi", ph.x_hi.len(), nx),
                ("u_lo", ph.u_lo.len(), nu),
                ("u_hi", ph.u_hi.len(), nu),
            ] {
                if got != expected {
                    return Err(OcpError::Dimension { phase: i, what, got, expected });
                }
            }
            if ph.mesh.is_empty() || ph.mesh.contains(&0) {
                return Err(OcpError::Mesh { phase: i });
            }
            let k = ph.mesh.len();
            let mut intervals = Vec::new();
            let mut first = 0;
            for (j, &n) in ph.mesh.iter().enumerate() {
                let idx = match lgr.iter().position(|l| l.n() == n) {
                    Some(p) => p,
                    None => {
                        lgr.push(Lgr::new(n));
                        lgr.len() - 1
                    }
                };
                intervals.push(Interval { n, first, frac: 1.0 / k as f64, start: j as f64 / k as f64, lgr: idx });
                first += n;
            }
            let n_col = first;
            let ng = ocp.model.n_path(&ph.params);
            let sup = derivs::node_support(&ocp.model, nx, nu, &ph.params, ng, ph.constrain_end);
            let end_sup = sup.path_only();
            phases.push(PhaseLayout { var0: var, n_col, intervals, ng, row0: row, sup, end_sup });
            var += n_col * (nx + nu) + nx + 1;
            row += n_col * (nx + ng) + if ph.constrain_end { ng } else { 0 };
        }
        let row_cont = row;
        let row_hor = row_cont + nx * (phases.len() - 1);
        let row_ev = row_hor + 1;
        let m = row_ev + ne;
        let mut t = Self {
            ocp,
            nx,
            nu,
            ne,
            phases,
            lgr,
            n: var,
            m,
            row_cont,
            row_hor,
            row_ev,
            jac: Vec::new(),
            blocks: Vec::new(),
            scratch: RefCell::new(Scratch::default()),
        };
        t.build_structure();
        let (mut lo, mut hi) = (vec![0.0; t.n], vec![0.0; t.n]);
        t.var_bounds(&mut lo, &mut hi);
        if let Some(j) = (0..t.n).find(|&j| !(lo[j] <= hi[j])) {
            return Err(OcpError::Bounds(format!("variable {j}: lower {} > upper {}", lo[j], hi[j])));
        }
        Ok(t)
    }

    pub fn ocp(&self) -> &Ocp<M> {
        &self.ocp
    }
    pub fn model(&self) -> &M {
        &self.ocp.model
    }

    #[inline]
    fn xi(&self, ph: usize, point: usize) -> usize {
        let l = &self.phases[ph];
        l.var0 + point * (self.nx + self.nu)
    }
    #[inline]
    fn ui(&self, ph: usize, point: usize) -> usize {
        self.xi(ph, point) + self.nx
    }
    #[inline]
    fn ti(&self, ph: usize) -> usize {
        let l = &self.phases[ph];
        l.var0 + l.n_col * (self.nx + self.nu) + self.nx
    }
    fn x_end(&self, ph: usize) -> usize {
        self.xi(ph, self.phases[ph].n_col)
    }
    fn last(&self) -> usize {
        self.phases.len() - 1
    }

    fn build_structure(&mut self) {
        let nx = self.nx;
        let mut jac = Vec::new();
        let mut blocks = Vec::new();
        for ph in 0..self.phases.len() {
            let l = self.phases[ph].clone();
            let ti = self.ti(ph);
            for iv in &l.intervals {
                for k in 0..iv.n {
                    let p = iv.first + k;
                    let row = l.row0 + p * (nx + l.ng);
                    for d in 0..nx {
                        for s in 0..=iv.n {
                            if s != k {
                                jac.push((row + d, self.xi(ph, iv.first + s) + d));
                            }
                        }
                        // Only the entries of df_d/dz that can be nonzero (z = (x, u) is
                        // contiguous from xi).
                        for &e in &l.sup.jf_cols[d] {
                            jac.push((row + d, self.xi(ph, p) + e));
                        }
                        jac.push((row + d, ti));
                    }
                    for r in 0..l.ng {
                        for &e in &l.sup.jg_cols[r] {
                            jac.push((row + nx + r, self.xi(ph, p) + e));
                        }
                    }
                    let mut coords: Vec<Vec<usize>> = l.sup.cols.iter().map(|&e| vec![self.xi(ph, p) + e]).collect();
                    coords.push(vec![ti]);
                    blocks.push(HessBlock { coords });
                }
            }
            if self.ocp.phases[ph].constrain_end && l.ng > 0 {
                let row = l.row0 + l.n_col * (nx + l.ng);
                let xe = self.x_end(ph);
                let ul = self.ui(ph, l.n_col - 1);
                for r in 0..l.ng {
                    for &e in &l.sup.jg_cols[r] {
                        jac.push((row + r, if e < nx { xe + e } else { ul + e - nx }));
                    }
                }
                let coords = l.end_sup.cols.iter().map(|&e| vec![if e < nx { xe + e } else { ul + e - nx }]).collect();
                blocks.push(HessBlock { coords });
            }
        }
        for ph in 0..self.phases.len().saturating_sub(1) {
            for d in 0..nx {
                let row = self.row_cont + ph * nx + d;
                jac.push((row, self.x_end(ph) + d));
                jac.push((row, self.xi(ph + 1, 0) + d));
            }
        }
        for ph in 0..self.phases.len() {
            jac.push((self.row_hor, self.ti(ph)));
        }
        let (x0, xf) = (self.xi(0, 0), self.x_end(self.last()));
        for r in 0..self.ne {
            for e in 0..nx {
                jac.push((self.row_ev + r, x0 + e));
            }
            for e in 0..nx {
                jac.push((self.row_ev + r, xf + e));
            }
            for ph in 0..self.phases.len() {
                jac.push((self.row_ev + r, self.ti(ph)));
            }
        }
        let mut coords: Vec<Vec<usize>> = (0..nx).map(|e| vec![x0 + e]).collect();
        coords.extend((0..nx).map(|e| vec![xf + e]));
        coords.push((0..self.phases.len()).map(|ph| self.ti(ph)).collect());
        blocks.push(HessBlock { coords });
        self.jac = jac;
        self.blocks = blocks;
    }

    fn durations(&self, x: &[f64]) -> Vec<f64> {
        (0..self.phases.len()).map(|ph| x[self.ti(ph)]).collect()
    }

    /// The NLP vector for an initial guess, projected into the variable bounds.
    pub fn initial_point(&self, guess: &Guess) -> Result<Vec<f64>, OcpError> {
        let traj = guess.trajectory(&self.ocp, self.phases.len())?;
        let durations = guess.durations();
        let mut x = vec![0.0; self.n];
        let mut t0 = 0.0;
        for ph in 0..self.phases.len() {
            let tph = durations[ph].max(1e-6);
            let l = &self.phases[ph];
            for iv in &l.intervals {
                let lg = &self.lgr[iv.lgr];
                for k in 0..iv.n {
                    let tau = (lg.nodes[k] + 1.0) * 0.5;
                    let t = t0 + tph * (iv.start + iv.frac * tau);
                    let (xs, us) = traj.at(t);
                    let p = iv.first + k;
                    let (a, b) = (self.xi(ph, p), self.ui(ph, p));
                    x[a..a + self.nx].copy_from_slice(&xs[..self.nx]);
                    x[b..b + self.nu].copy_from_slice(&us[..self.nu]);
                }
            }
            t0 += tph;
            let (xs, _) = traj.at(t0);
            let a = self.x_end(ph);
            x[a..a + self.nx].copy_from_slice(&xs[..self.nx]);
            x[self.ti(ph)] = tph;
        }
        let (mut lo, mut hi) = (vec![0.0; self.n], vec![0.0; self.n]);
        self.var_bounds(&mut lo, &mut hi);
        for j in 0..self.n {
            if !x[j].is_finite() {
                return Err(OcpError::Guess(format!("non-finite value for variable {j}")));
            }
            x[j] = x[j].clamp(lo[j], hi[j]);
        }
        Ok(x)
    }

    /// Read the trajectory out of an NLP vector.
    pub fn plan(&self, x: &[f64]) -> Plan {
        let mut phases = Vec::new();
        let mut t0 = 0.0;
        for ph in 0..self.phases.len() {
            let tph = x[self.ti(ph)];
            let l = &self.phases[ph];
            let mut pp = PhasePlan { t: Vec::new(), x: Vec::new(), u: Vec::new(), duration: tph };
            for iv in &l.intervals {
                let lg = &self.lgr[iv.lgr];
                for k in 0..iv.n {
                    let tau = (lg.nodes[k] + 1.0) * 0.5;
                    pp.t.push(t0 + tph * (iv.start + iv.frac * tau));
                    let p = iv.first + k;
                    pp.x.push(x[self.xi(ph, p)..self.xi(ph, p) + self.nx].to_vec());
                    pp.u.push(x[self.ui(ph, p)..self.ui(ph, p) + self.nu].to_vec());
                }
            }
            t0 += tph;
            pp.t.push(t0);
            let a = self.x_end(ph);
            pp.x.push(x[a..a + self.nx].to_vec());
            let lastu = pp.u.last().cloned().unwrap_or_else(|| vec![0.0; self.nu]);
            pp.u.push(lastu);
            phases.push(pp);
        }
        Plan { phases }
    }

    /// Per-interval LGR data (nodes, weights, differentiation matrix) with the interval's
    /// fraction of its phase, phase by phase: what an external transcription needs to build
    /// the identical NLP.
    pub fn mesh_data(&self) -> Vec<Vec<(f64, &Lgr)>> {
        self.phases.iter().map(|l| l.intervals.iter().map(|iv| (iv.frac, &self.lgr[iv.lgr])).collect()).collect()
    }

    fn core(&self, x: &[f64], c: &mut [f64], mut grad: Option<&mut [f64]>, mut jac: Option<&mut [f64]>) -> f64 {
        let (nx, nu) = (self.nx, self.nu);
        let nz = nx + nu;
        let m = &self.ocp.model;
        let mut sc = self.scratch.borrow_mut();
        let sc = &mut *sc;
        if let Some(g) = grad.as_deref_mut() {
            g.fill(0.0);
        }
        let mut obj = 0.0;
        let mut jk = 0usize;
        for ph in 0..self.phases.len() {
            let l = &self.phases[ph];
            let par = &self.ocp.phases[ph].params;
            let tph = x[self.ti(ph)];
            let ti = self.ti(ph);
            let ng = l.ng;
            sc.node.f.resize(nx, 0.0);
            sc.node.jf.resize(nx * nz, 0.0);
            sc.node.g.resize(ng, 0.0);
            sc.node.jg.resize(ng * nz, 0.0);
            sc.node.gl.resize(nz, 0.0);
            sc.fx.resize(nx, 0.0);
            sc.g.resize(ng, 0.0);
            for iv in &l.intervals {
                let lg = &self.lgr[iv.lgr];
                let s = 0.5 * iv.frac;
                for k in 0..iv.n {
                    let p = iv.first + k;
                    let xa = self.xi(ph, p);
                    let xs = &x[xa..xa + nx];
                    let us = &x[xa + nx..xa + nz];
                    let row = l.row0 + p * (nx + ng);
                    let (fval, gval, lval): (&[f64], &[f64], f64) = if jac.is_some() {
                        derivs::node_first(m, xs, us, par, &mut sc.node);
                        (&sc.node.f, &sc.node.g, sc.node.l)
                    } else {
                        let lv = m.node(xs, us, par, &mut sc.fx, &mut sc.g);
                        (&sc.fx, &sc.g, lv)
                    };
                    for d in 0..nx {
                        let mut v = 0.0;
                        for sp in 0..=iv.n {
                            v += lg.d(k, sp) * x[self.xi(ph, iv.first + sp) + d];
                        }
                        c[row + d] = v - s * tph * fval[d];
                    }
                    c[row + nx..row + nx + ng].copy_from_slice(gval);
                    let w = lg.weights[k];
                    obj += s * tph * w * lval;
                    if let Some(g) = grad.as_deref_mut() {
                        for e in 0..nz {
                            g[xa + e] += s * tph * w * sc.node.gl[e];
                        }
                        g[ti] += s * w * lval;
                    }
                    if let Some(j) = jac.as_deref_mut() {
                        for d in 0..nx {
                            for sp in 0..=iv.n {
                                if sp != k {
                                    j[jk] = lg.d(k, sp);
                                    jk += 1;
                                }
                            }
                            for &e in &l.sup.jf_cols[d] {
                                let mut v = -s * tph * sc.node.jf[d * nz + e];
                                if e == d {
                                    v += lg.d(k, k);
                                }
                                j[jk] = v;
                                jk += 1;
                            }
                            j[jk] = -s * sc.node.f[d];
                            jk += 1;
                        }
                        for r in 0..ng {
                            for &e in &l.sup.jg_cols[r] {
                                j[jk] = sc.node.jg[r * nz + e];
                                jk += 1;
                            }
                        }
                    }
                }
            }
            if self.ocp.phases[ph].constrain_end && ng > 0 {
                let row = l.row0 + l.n_col * (nx + ng);
                let xe = self.x_end(ph);
                let ul = self.ui(ph, l.n_col - 1);
                let xs = &x[xe..xe + nx];
                let us = &x[ul..ul + nu];
                if let Some(j) = jac.as_deref_mut() {
                    derivs::node_first(m, xs, us, par, &mut sc.node);
                    c[row..row + ng].copy_from_slice(&sc.node.g);
                    for r in 0..ng {
                        for &e in &l.sup.jg_cols[r] {
                            j[jk] = sc.node.jg[r * nz + e];
                            jk += 1;
                        }
                    }
                } else {
                    m.path(xs, us, par, &mut sc.g);
                    c[row..row + ng].copy_from_slice(&sc.g);
                }
            }
        }
        for ph in 0..self.phases.len().saturating_sub(1) {
            for d in 0..nx {
                let row = self.row_cont + ph * nx + d;
                c[row] = x[self.x_end(ph) + d] - x[self.xi(ph + 1, 0) + d];
                if let Some(j) = jac.as_deref_mut() {
                    j[jk] = 1.0;
                    j[jk + 1] = -1.0;
                    jk += 2;
                }
            }
        }
        let durations = self.durations(x);
        let tp: f64 = durations.iter().sum();
        c[self.row_hor] = tp;
        if let Some(j) = jac.as_deref_mut() {
            for _ in 0..self.phases.len() {
                j[jk] = 1.0;
                jk += 1;
            }
        }
        let (x0a, xfa) = (self.xi(0, 0), self.x_end(self.last()));
        let x0 = &x[x0a..x0a + nx];
        let xf = &x[xfa..xfa + nx];
        let nw = 2 * nx + 1;
        if grad.is_some() || jac.is_some() {
            sc.bnd.gphi.resize(nw, 0.0);
            sc.bnd.e.resize(self.ne, 0.0);
            sc.bnd.je.resize(self.ne * nw, 0.0);
            derivs::boundary_first(m, x0, xf, tp, &mut sc.bnd);
            obj += sc.bnd.phi;
            c[self.row_ev..self.row_ev + self.ne].copy_from_slice(&sc.bnd.e);
            if let Some(g) = grad {
                for e in 0..nx {
                    g[x0a + e] += sc.bnd.gphi[e];
                    g[xfa + e] += sc.bnd.gphi[nx + e];
                }
                for ph in 0..self.phases.len() {
                    g[self.ti(ph)] += sc.bnd.gphi[2 * nx];
                }
            }
            if let Some(j) = jac.as_deref_mut() {
                for r in 0..self.ne {
                    j[jk..jk + 2 * nx].copy_from_slice(&sc.bnd.je[r * nw..r * nw + 2 * nx]);
                    jk += 2 * nx;
                    for _ in 0..self.phases.len() {
                        j[jk] = sc.bnd.je[r * nw + 2 * nx];
                        jk += 1;
                    }
                }
            }
        } else {
            obj += m.mayer(x0, xf, tp);
            let mut e = vec![0.0; self.ne];
            m.events(x0, xf, tp, &mut e);
            c[self.row_ev..self.row_ev + self.ne].copy_from_slice(&e);
        }
        debug_assert!(jac.is_none() || jk == self.jac.len());
        obj
    }
}

fn check(obj: f64, c: &[f64], more: &[f64]) -> Result<f64, NonFinite> {
    if obj.is_finite() && crate::nlp::all_finite(c) && crate::nlp::all_finite(more) {
        Ok(obj)
    } else {
        Err(NonFinite)
    }
}

impl<M: OcpModel> Nlp for Transcription<M> {
    fn n(&self) -> usize {
        self.n
    }
    fn m(&self) -> usize {
        self.m
    }
    fn var_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        let (nx, nu) = (self.nx, self.nu);
        for ph in 0..self.phases.len() {
            let spec = &self.ocp.phases[ph];
            let l = &self.phases[ph];
            for p in 0..=l.n_col {
                let a = self.xi(ph, p);
                lo[a..a + nx].copy_from_slice(&spec.x_lo);
                hi[a..a + nx].copy_from_slice(&spec.x_hi);
                if p < l.n_col {
                    lo[a + nx..a + nx + nu].copy_from_slice(&spec.u_lo);
                    hi[a + nx..a + nx + nu].copy_from_slice(&spec.u_hi);
                }
            }
            let ti = self.ti(ph);
            lo[ti] = spec.duration.0.max(1e-6);
            hi[ti] = spec.duration.1;
        }
        for (e, v) in self.ocp.initial_state.iter().enumerate() {
            if let Some(v) = v {
                lo[e] = *v;
                hi[e] = *v;
            }
        }
    }
    fn con_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        let nx = self.nx;
        lo.fill(0.0);
        hi.fill(0.0);
        for ph in 0..self.phases.len() {
            let l = &self.phases[ph];
            let par = &self.ocp.phases[ph].params;
            let ng = l.ng;
            let (mut gl, mut gh) = (vec![0.0; ng], vec![0.0; ng]);
            self.ocp.model.path_bounds(par, &mut gl, &mut gh);
            for p in 0..l.n_col {
                let row = l.row0 + p * (nx + ng) + nx;
                lo[row..row + ng].copy_from_slice(&gl);
                hi[row..row + ng].copy_from_slice(&gh);
            }
            if self.ocp.phases[ph].constrain_end {
                let row = l.row0 + l.n_col * (nx + ng);
                lo[row..row + ng].copy_from_slice(&gl);
                hi[row..row + ng].copy_from_slice(&gh);
            }
        }
        lo[self.row_hor] = self.ocp.horizon.0;
        hi[self.row_hor] = self.ocp.horizon.1;
        self.ocp.model.event_bounds(&mut lo[self.row_ev..], &mut hi[self.row_ev..]);
    }
    fn jac_structure(&self) -> &[(usize, usize)] {
        &self.jac
    }
    fn hess_blocks(&self) -> &[HessBlock] {
        &self.blocks
    }
    fn eval(&self, x: &[f64], c: &mut [f64]) -> Result<f64, NonFinite> {
        if !crate::nlp::all_finite(x) {
            return Err(NonFinite);
        }
        let obj = self.core(x, c, None, None);
        check(obj, c, &[])
    }
    fn eval_derivs(&self, x: &[f64], grad: &mut [f64], c: &mut [f64], jac: &mut [f64]) -> Result<f64, NonFinite> {
        if !crate::nlp::all_finite(x) {
            return Err(NonFinite);
        }
        let obj = self.core(x, c, Some(grad), Some(jac));
        check(obj, c, grad).and_then(|o| check(o, jac, &[]))
    }
    fn eval_hess(&self, x: &[f64], sigma: f64, lambda: &[f64], blocks: &mut [Vec<f64>]) -> Result<(), NonFinite> {
        let (nx, nu) = (self.nx, self.nu);
        let nz = nx + nu;
        let m = &self.ocp.model;
        let mut b = 0usize;
        let mut a = vec![0.0; nx];
        for ph in 0..self.phases.len() {
            let l = &self.phases[ph];
            let par = &self.ocp.phases[ph].params;
            let tph = x[self.ti(ph)];
            let ng = l.ng;
            for iv in &l.intervals {
                let lg = &self.lgr[iv.lgr];
                let s = 0.5 * iv.frac;
                for k in 0..iv.n {
                    let p = iv.first + k;
                    let xa = self.xi(ph, p);
                    let row = l.row0 + p * (nx + ng);
                    for d in 0..nx {
                        a[d] = -s * lambda[row + d];
                    }
                    let mu = &lambda[row + nx..row + nx + ng];
                    let out = &mut blocks[b];
                    let kb = l.sup.cols.len() + 1;
                    out.resize(kb * kb, 0.0);
                    derivs::node_hess_reduced(
                        m,
                        &x[xa..xa + nx],
                        &x[xa + nx..xa + nz],
                        par,
                        Some(tph),
                        &a,
                        sigma * s * lg.weights[k],
                        mu,
                        &l.sup,
                        out,
                    );
                    b += 1;
                }
            }
            if self.ocp.phases[ph].constrain_end && ng > 0 {
                let row = l.row0 + l.n_col * (nx + ng);
                let xe = self.x_end(ph);
                let ul = self.ui(ph, l.n_col - 1);
                let out = &mut blocks[b];
                let kb = l.end_sup.cols.len();
                out.resize(kb * kb, 0.0);
                derivs::node_hess_reduced(
                    m,
                    &x[xe..xe + nx],
                    &x[ul..ul + nu],
                    par,
                    None,
                    &[],
                    0.0,
                    &lambda[row..row + ng],
                    &l.end_sup,
                    out,
                );
                b += 1;
            }
        }
        let (x0a, xfa) = (self.xi(0, 0), self.x_end(self.last()));
        let tp: f64 = self.durations(x).iter().sum();
        let nw = 2 * nx + 1;
        let out = &mut blocks[b];
        out.resize(nw * nw, 0.0);
        derivs::boundary_hess(
            m,
            &x[x0a..x0a + nx],
            &x[xfa..xfa + nx],
            tp,
            sigma,
            &lambda[self.row_ev..self.row_ev + self.ne],
            out,
        );
        if blocks.iter().all(|blk| crate::nlp::all_finite(blk)) {
            Ok(())
        } else {
            Err(NonFinite)
        }
    }
}

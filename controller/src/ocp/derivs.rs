//! Exact first and second derivatives of the per-node OCP functions with num-dual numbers.
//!
//! Each evaluation seeds one vector dual number per local variable (state, control, and the
//! phase duration where it enters), sized by a compile-time bound `N` chosen from the block
//! size at run time, so no heap work happens inside the dual arithmetic.

use super::OcpModel;
use num_dual::{Dual2SVec64, DualSVec64};

/// Values and Jacobians at one node, with respect to z = (x, u).
#[derive(Clone, Debug, Default)]
pub(crate) struct NodeFirst {
    pub f: Vec<f64>,
    /// Row-major nx x nz.
    pub jf: Vec<f64>,
    pub g: Vec<f64>,
    /// Row-major ng x nz.
    pub jg: Vec<f64>,
    pub l: f64,
    pub gl: Vec<f64>,
}

/// Values and Jacobians of the boundary functions with respect to w = (x0, xf, T_p).
#[derive(Clone, Debug, Default)]
pub(crate) struct BoundaryFirst {
    pub phi: f64,
    pub gphi: Vec<f64>,
    pub e: Vec<f64>,
    /// Row-major ne x nw.
    pub je: Vec<f64>,
}

/// Largest block handled.
pub(crate) const MAX_BLOCK: usize = 32;

macro_rules! dispatch {
    ($k:expr, $f:ident :: <$m:ty> ( $($a:expr),* )) => {
        match $k {
            0..=2 => $f::<$m, 2>($($a),*),
            3..=4 => $f::<$m, 4>($($a),*),
            5..=8 => $f::<$m, 8>($($a),*),
            9..=12 => $f::<$m, 12>($($a),*),
            13..=16 => $f::<$m, 16>($($a),*),
            17..=24 => $f::<$m, 24>($($a),*),
            _ => $f::<$m, 32>($($a),*),
        }
    };
}

fn d1<const N: usize>(v: &DualSVec64<N>, out: &mut [f64]) {
    match &v.eps.0 {
        Some(m) => out.copy_from_slice(&m.as_slice()[..out.len()]),
        None => out.fill(0.0),
    }
}

pub(crate) fn node_first<M: OcpModel>(m: &M, x: &[f64], u: &[f64], p: &[f64], out: &mut NodeFirst) {
    let nz = x.len() + u.len();
    dispatch!(nz, node_first_n::<M>(m, x, u, p, out))
}

fn node_first_n<M: OcpModel, const N: usize>(m: &M, x: &[f64], u: &[f64], p: &[f64], out: &mut NodeFirst) {
    let (nx, nu) = (x.len(), u.len());
    let nz = nx + nu;
    let ng = out.g.len();
    let xs: Vec<DualSVec64<N>> =
        x.iter().enumerate().map(|(i, &v)| DualSVec64::from_re(v).derivative(i)).collect();
    let us: Vec<DualSVec64<N>> =
        u.iter().enumerate().map(|(i, &v)| DualSVec64::from_re(v).derivative(nx + i)).collect();
    let zero = DualSVec64::<N>::from_re(0.0);
    let mut f = vec![zero; nx];
    m.dynamics(&xs, &us, p, &mut f);
    for (i, fi) in f.iter().enumerate() {
        out.f[i] = fi.re;
        d1(fi, &mut out.jf[i * nz..(i + 1) * nz]);
    }
    if ng > 0 {
        let mut g = vec![zero; ng];
        m.path(&xs, &us, p, &mut g);
        for (i, gi) in g.iter().enumerate() {
            out.g[i] = gi.re;
            d1(gi, &mut out.jg[i * nz..(i + 1) * nz]);
        }
    }
    let l = m.lagrange(&xs, &us, p);
    out.l = l.re;
    d1(&l, &mut out.gl[..nz]);
}

/// Hessian (column-major k x k, k = nz or nz + 1) of
/// psi(z, T) = T (a^T f(z) + b L(z)) + mu^T g(z)   (with T), or a^T f + b L + mu^T g (without).
#[allow(clippy::too_many_arguments)]
pub(crate) fn node_hess<M: OcpModel>(
    m: &M,
    x: &[f64],
    u: &[f64],
    p: &[f64],
    t: Option<f64>,
    a: &[f64],
    b: f64,
    mu: &[f64],
    out: &mut [f64],
) {
    let k = x.len() + u.len() + usize::from(t.is_some());
    dispatch!(k, node_hess_n::<M>(m, x, u, p, t, a, b, mu, out))
}

#[allow(clippy::too_many_arguments)]
fn node_hess_n<M: OcpModel, const N: usize>(
    m: &M,
    x: &[f64],
    u: &[f64],
    p: &[f64],
    t: Option<f64>,
    a: &[f64],
    b: f64,
    mu: &[f64],
    out: &mut [f64],
) {
    let (nx, nu) = (x.len(), u.len());
    let k = nx + nu + usize::from(t.is_some());
    let xs: Vec<Dual2SVec64<N>> =
        x.iter().enumerate().map(|(i, &v)| Dual2SVec64::from_re(v).derivative(i)).collect();
    let us: Vec<Dual2SVec64<N>> =
        u.iter().enumerate().map(|(i, &v)| Dual2SVec64::from_re(v).derivative(nx + i)).collect();
    let zero = Dual2SVec64::<N>::from_re(0.0);
    let mut f = vec![zero; nx];
    m.dynamics(&xs, &us, p, &mut f);
    let mut s = zero;
    for (fi, &ai) in f.iter().zip(a) {
        if ai != 0.0 {
            s += *fi * ai;
        }
    }
    if b != 0.0 {
        s += m.lagrange(&xs, &us, p) * b;
    }
    if let Some(tv) = t {
        let ts = Dual2SVec64::<N>::from_re(tv).derivative(nx + nu);
        s *= ts;
    }
    if !mu.is_empty() && mu.iter().any(|&v| v != 0.0) {
        let mut g = vec![zero; mu.len()];
        m.path(&xs, &us, p, &mut g);
        for (gi, &mi) in g.iter().zip(mu) {
            if mi != 0.0 {
                s += *gi * mi;
            }
        }
    }
    copy_hess(&s, k, out);
}

fn copy_hess<const N: usize>(s: &Dual2SVec64<N>, k: usize, out: &mut [f64]) {
    match &s.v2.0 {
        Some(h) => {
            for j in 0..k {
                for i in 0..k {
                    out[j * k + i] = h[(i, j)];
                }
            }
        }
        None => out[..k * k].fill(0.0),
    }
}

pub(crate) fn boundary_first<M: OcpModel>(m: &M, x0: &[f64], xf: &[f64], tp: f64, out: &mut BoundaryFirst) {
    let nw = 2 * x0.len() + 1;
    dispatch!(nw, boundary_first_n::<M>(m, x0, xf, tp, out))
}

fn boundary_first_n<M: OcpModel, const N: usize>(
    m: &M,
    x0: &[f64],
    xf: &[f64],
    tp: f64,
    out: &mut BoundaryFirst,
) {
    let nx = x0.len();
    let nw = 2 * nx + 1;
    let a: Vec<DualSVec64<N>> =
        x0.iter().enumerate().map(|(i, &v)| DualSVec64::from_re(v).derivative(i)).collect();
    let b: Vec<DualSVec64<N>> =
        xf.iter().enumerate().map(|(i, &v)| DualSVec64::from_re(v).derivative(nx + i)).collect();
    let t = DualSVec64::<N>::from_re(tp).derivative(2 * nx);
    let phi = m.mayer(&a, &b, t);
    out.phi = phi.re;
    d1(&phi, &mut out.gphi[..nw]);
    let ne = out.e.len();
    if ne > 0 {
        let mut e = vec![DualSVec64::<N>::from_re(0.0); ne];
        m.events(&a, &b, t, &mut e);
        for (i, ei) in e.iter().enumerate() {
            out.e[i] = ei.re;
            d1(ei, &mut out.je[i * nw..(i + 1) * nw]);
        }
    }
}

/// Hessian (column-major, nw x nw) of sigma phi + nu^T e over w = (x0, xf, T_p).
#[allow(clippy::too_many_arguments)]
pub(crate) fn boundary_hess<M: OcpModel>(
    m: &M,
    x0: &[f64],
    xf: &[f64],
    tp: f64,
    sigma: f64,
    nu: &[f64],
    out: &mut [f64],
) {
    let nw = 2 * x0.len() + 1;
    dispatch!(nw, boundary_hess_n::<M>(m, x0, xf, tp, sigma, nu, out))
}

fn boundary_hess_n<M: OcpModel, const N: usize>(
    m: &M,
    x0: &[f64],
    xf: &[f64],
    tp: f64,
    sigma: f64,
    nu: &[f64],
    out: &mut [f64],
) {
    let nx = x0.len();
    let a: Vec<Dual2SVec64<N>> =
        x0.iter().enumerate().map(|(i, &v)| Dual2SVec64::from_re(v).derivative(i)).collect();
    let b: Vec<Dual2SVec64<N>> =
        xf.iter().enumerate().map(|(i, &v)| Dual2SVec64::from_re(v).derivative(nx + i)).collect();
    let t = Dual2SVec64::<N>::from_re(tp).derivative(2 * nx);
    let mut s = m.mayer(&a, &b, t) * sigma;
    if !nu.is_empty() {
        let mut e = vec![Dual2SVec64::<N>::from_re(0.0); nu.len()];
        m.events(&a, &b, t, &mut e);
        for (ei, &v) in e.iter().zip(nu) {
            s += *ei * v;
        }
    }
    copy_hess(&s, 2 * nx + 1, out);
}

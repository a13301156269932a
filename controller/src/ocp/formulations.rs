//! The constant-speed (Ch. 5.2) and variable-speed (Ch. 6.2) obstacle-avoidance formulations
//! as [`OcpModel`]s. Phase parameters are the region's half-plane rows (A, B, C) of eq. (4.2),
//! A x + B y <= C, stored flat as [A_1, B_1, C_1, A_2, ...].

use super::{Guess, OcpModel};
use crate::models::bicycle::RearLoads;
use crate::models::{c, ConstantSpeed2Dof, Scalar, VariableSpeed3Dof};
use serde::{Deserialize, Serialize};

/// Half-plane rows (4.2) of a convex polygon given counter-clockwise, normalised so each row
/// value is a signed distance in metres.
pub fn region_rows(vertices: &[(f64, f64)]) -> Vec<f64> {
    let k = vertices.len();
    let mut rows = Vec::with_capacity(3 * k);
    for i in 0..k {
        let (px, py) = vertices[i];
        let (qx, qy) = vertices[(i + 1) % k];
        let (ex, ey) = (qx - px, qy - py);
        let len = (ex * ex + ey * ey).sqrt();
        if len > 0.0 {
            rows.extend([ey / len, -ex / len, (ey * px - ex * py) / len]);
        }
    }
    rows
}

/// Centroid (vertex mean) of a polygon.
pub fn vertex_mean(vertices: &[(f64, f64)]) -> (f64, f64) {
    let k = vertices.len().max(1) as f64;
    let (sx, sy) = vertices.iter().fold((0.0, 0.0), |a, v| (a.0 + v.0, a.1 + v.1));
    (sx / k, sy / k)
}

pub(crate) fn region<S: Scalar>(x: S, y: S, p: &[f64], g: &mut [S]) {
    for (k, row) in p.chunks_exact(3).enumerate() {
        g[k] = x * row[0] + y * row[1] - row[2];
    }
}

/// Where the vehicle should go (Sec. 5.2.4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Target {
    pub x: f64,
    pub y: f64,
    /// Desired passing direction psi_t [rad], if any (5.18)-(5.20).
    pub heading: Option<f64>,
    /// Target within LIDAR range: replace s_f/s_0 and psi_diff by the box (5.21) of half-width sigma.
    pub in_range: bool,
    pub sigma: f64,
}

/// An angle difference wrapped to (-pi, pi] as in (5.16): atan2(sin e, cos e).
fn wrapped<S: Scalar>(e: S) -> S {
    e.sin().atan2(e.cos())
}

/// s_f / s_0 + w_psi psi_diff^2, eqs. (5.13)-(5.16); s_f smoothed as sqrt(d^2 + eps^2).
fn distance_heading_cost<S: Scalar>(t: &Target, s0: f64, eps: f64, w_psi: f64, x: S, y: S, psi: S) -> S {
    let dx = -x + t.x;
    let dy = -y + t.y;
    let sf = (dx * dx + dy * dy + eps * eps).sqrt();
    let psi_trg = dy.atan2(dx); // (5.15)
    let diff = wrapped(psi - psi_trg); // (5.16)
    sf / s0 + diff * diff * w_psi
}

/// Line-distance integrand [l_a x + l_b y + l_c]^2 of (5.19)-(5.20).
pub(crate) fn line_term<S: Scalar>(t: &Target, x: S, y: S) -> S {
    match t.heading {
        Some(h) => {
            let (la, lb) = (h.sin(), -h.cos());
            let lc = -h.sin() * t.x + h.cos() * t.y;
            let v = x * la + y * lb + lc;
            v * v
        }
        None => c(0.0),
    }
}

/// Ch. 5 constant-speed OCP (5.1)-(5.8) with the 2-DoF model (5.9), cost (5.12)/(5.18).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConstantSpeedOcp {
    pub vehicle: ConstantSpeed2Dof,
    pub target: Target,
    /// s_0, eq. (5.13): distance from the initial position to the target.
    pub s0: f64,
    /// Weights of Table 5.1.
    pub w_psi: f64,
    pub w_cf: f64,
    pub w_delta: f64,
    pub w_dt: f64,
    /// Smoothing of s_f = sqrt(d^2 + eps^2), differentiable at the target [m].
    pub eps: f64,
    /// Weight of the terminal heading term w (psi(T_p) - psi_t)^2 (wrapped as in (5.16)) that
    /// stands in for w_psi psi_diff^2 when the box (5.21) replaces the terminal terms and the
    /// target has a heading: not in the thesis (0 there), which leaves the passing direction
    /// to w_dt v_dt alone; the MPC sets it (`Settings::w_heading_box`).
    #[serde(default)]
    pub w_heading_box: f64,
    /// The terminal region's opening the plan must leave through, as the first and last
    /// vertex (A, B) of its arc in counter-clockwise order: the ray from the end point along
    /// the final heading crosses the arc, cross(A - p, h) >= 0 and cross(h, B - p) >= 0 with
    /// p = (x, y)(T_p), h = (cos, sin) psi(T_p). Not in the thesis, which asks only that the
    /// trajectory end in the terminal region (Sec. 4.4): the cost (5.12)/(5.18) assumes free
    /// space beyond the end, true beyond an opening and false at an obstacle face, where a
    /// plan that ends in front of the face is a dead end. `None` (the box (5.21), or no arc).
    #[serde(default)]
    pub exit: Option<[f64; 4]>,
}

/// Number of event rows of the exit condition ([`ConstantSpeedOcp::exit`]).
const EXIT_ROWS: usize = 2;

/// cross(A - p, h) and cross(h, B - p) of the exit condition, p = (x, y), h = (cos, sin) psi.
fn exit_rows<S: Scalar>(ab: &[f64; 4], x: S, y: S, psi: S, e: &mut [S]) {
    let (hx, hy) = (psi.cos(), psi.sin());
    let (ax, ay) = (-x + ab[0], -y + ab[1]);
    let (bx, by) = (-x + ab[2], -y + ab[3]);
    e[0] = ax * hy - ay * hx;
    e[1] = hx * by - hy * bx;
}

impl ConstantSpeedOcp {
    /// Table 5.1 weights: w_psi 1, w_cf 10, w_delta 0.1, w_dt 1e-4.
    pub fn new(u0: f64, target: Target, start: (f64, f64)) -> Self {
        let s0 = ((target.x - start.0).powi(2) + (target.y - start.1).powi(2)).sqrt().max(1e-3);
        Self {
            vehicle: ConstantSpeed2Dof::new(u0),
            target,
            s0,
            w_psi: 1.0,
            w_cf: 10.0,
            w_delta: 0.1,
            w_dt: 1e-4,
            eps: 1e-2,
            w_heading_box: 0.0,
            exit: None,
        }
    }
    /// State bounds: |delta| <= `delta_max`, the steering limit delta_max(U_0) of (5.11)
    /// (`Limits::delta_max` of the plant the OCP is for).
    pub fn state_bounds(&self, delta_max: f64) -> (Vec<f64>, Vec<f64>) {
        let dm = delta_max;
        let inf = f64::INFINITY;
        (vec![-inf, -inf, -inf, -inf, -inf, -dm], vec![inf, inf, inf, inf, inf, dm])
    }
    /// Steering-rate bounds: 10 deg/s (Table 5.2).
    pub fn control_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let g = 10f64.to_radians();
        (vec![-g], vec![g])
    }
    /// Guess: a polyline through the start and the given way points at speed U_0.
    pub fn polyline_guess(&self, x0: &[f64], waypoints: &[(f64, f64)], durations: Vec<f64>) -> Guess {
        polyline(x0, waypoints, self.vehicle.u0, durations, |x, y, psi| vec![x, y, psi, 0.0, 0.0, 0.0], vec![0.0])
    }
}

fn polyline(
    x0: &[f64],
    waypoints: &[(f64, f64)],
    speed: f64,
    durations: Vec<f64>,
    state: impl Fn(f64, f64, f64) -> Vec<f64>,
    u: Vec<f64>,
) -> Guess {
    let mut pts = vec![(x0[0], x0[1])];
    pts.extend_from_slice(waypoints);
    let mut t = vec![0.0];
    let mut xs = Vec::new();
    let mut acc = 0.0;
    let heading = |a: (f64, f64), b: (f64, f64)| (b.1 - a.1).atan2(b.0 - a.0);
    for i in 0..pts.len() {
        let h = if i + 1 < pts.len() { heading(pts[i], pts[i + 1]) } else { heading(pts[i - 1], pts[i]) };
        if i > 0 {
            let d = ((pts[i].0 - pts[i - 1].0).powi(2) + (pts[i].1 - pts[i - 1].1).powi(2)).sqrt();
            acc += d / speed.max(1e-3);
            t.push(acc);
        }
        xs.push(state(pts[i].0, pts[i].1, h));
    }
    let us = vec![u; xs.len()];
    Guess::Trajectory { t, x: xs, u: us, durations }
}

impl OcpModel for ConstantSpeedOcp {
    fn nx(&self) -> usize {
        ConstantSpeed2Dof::NX
    }
    fn nu(&self) -> usize {
        ConstantSpeed2Dof::NU
    }
    fn n_path(&self, p: &[f64]) -> usize {
        p.len() / 3
    }
    fn n_event(&self) -> usize {
        let exit = if self.exit.is_some() { EXIT_ROWS } else { 0 };
        if self.target.in_range {
            2 + exit
        } else {
            exit
        }
    }
    fn dynamics<S: Scalar>(&self, x: &[S], u: &[S], _p: &[f64], dx: &mut [S]) {
        self.vehicle.dynamics(x, u, dx); // (5.2) = (5.9)
    }
    fn path<S: Scalar>(&self, x: &[S], _u: &[S], p: &[f64], g: &mut [S]) {
        region(x[0], x[1], p, g); // (5.4) = (4.2)
    }
    fn lagrange<S: Scalar>(&self, x: &[S], u: &[S], _p: &[f64]) -> S {
        // w_cf v_cf (5.17) + w_dt v_dt (5.19)
        let cf = (u[0] * u[0] + x[5] * x[5] * self.w_delta) * self.w_cf;
        cf + line_term(&self.target, x[0], x[1]) * self.w_dt
    }
    fn mayer<S: Scalar>(&self, _x0: &[S], xf: &[S], _tp: S) -> S {
        if self.target.in_range {
            match self.target.heading {
                Some(h) if self.w_heading_box > 0.0 => {
                    let diff = wrapped(xf[2] - h);
                    diff * diff * self.w_heading_box
                }
                _ => c(0.0),
            }
        } else {
            distance_heading_cost(&self.target, self.s0, self.eps, self.w_psi, xf[0], xf[1], xf[2])
        }
    }
    fn events<S: Scalar>(&self, _x0: &[S], xf: &[S], _tp: S, e: &mut [S]) {
        let mut k = 0;
        if self.target.in_range {
            e[0] = xf[0]; // (5.21)
            e[1] = xf[1];
            k = 2;
        }
        if let Some(ab) = &self.exit {
            exit_rows(ab, xf[0], xf[1], xf[2], &mut e[k..k + EXIT_ROWS]);
        }
    }
    fn event_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        let mut k = 0;
        if self.target.in_range {
            let (t, s) = (&self.target, self.target.sigma);
            lo[..2].copy_from_slice(&[t.x - s, t.y - s]);
            hi[..2].copy_from_slice(&[t.x + s, t.y + s]);
            k = 2;
        }
        if self.exit.is_some() {
            lo[k..k + EXIT_ROWS].fill(0.0);
            hi[k..k + EXIT_ROWS].fill(f64::INFINITY);
        }
    }
}

/// Ch. 6 variable-speed OCP (6.1)-(6.10) with the 3-DoF model (6.11) and cost (6.33).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VariableSpeedOcp {
    pub vehicle: VariableSpeed3Dof,
    pub target: Target,
    pub s0: f64,
    /// Table 6.1 weights.
    pub w_psi: f64,
    pub w_t: f64,
    pub w_dt: f64,
    pub w_fz: f64,
    pub w_cf: f64,
    pub w_delta: f64,
    pub w_gamma: f64,
    pub w_j: f64,
    /// F_z,threshold [N] (Table 6.1: 1000).
    pub fz_threshold: f64,
    /// F_z,a, F_z,b of (6.34) [N] (Table 6.1: 1300, 100).
    pub fz_a: f64,
    pub fz_b: f64,
    /// U_threshold of (6.31) [m/s].
    pub u_threshold: f64,
    /// R_LIDAR and R_sigma of (6.32) [m] (Table 6.1: 100, 5); `None` drops (6.32).
    pub lidar_range: Option<(f64, f64)>,
    pub eps: f64,
    /// Weight of the terminal heading term (psi(T_p) - psi_t)^2 while the box (5.21) is the
    /// terminal condition and the target has a heading, as [`ConstantSpeedOcp::w_heading_box`]
    /// (0: the thesis).
    #[serde(default)]
    pub w_heading_box: f64,
}

impl VariableSpeedOcp {
    pub fn new(target: Target, start: (f64, f64)) -> Self {
        let s0 = ((target.x - start.0).powi(2) + (target.y - start.1).powi(2)).sqrt().max(1e-3);
        let in_range = target.in_range;
        Self {
            vehicle: VariableSpeed3Dof::default(),
            target,
            s0,
            w_psi: 0.01,
            w_t: 0.05,
            w_dt: 1e-5,
            w_fz: 0.5,
            w_cf: 1.0,
            w_delta: 0.1,
            w_gamma: 1.0,
            w_j: 0.01,
            fz_threshold: 1000.0,
            fz_a: 1300.0,
            fz_b: 100.0,
            u_threshold: 29.0,
            lidar_range: if in_range { None } else { Some((100.0, 5.0)) },
            eps: 1e-2,
            w_heading_box: 0.0,
        }
    }
    /// Bounds of Table 6.1: U in [5, 29] m/s, delta in [-30, 30] deg (6.12)-(6.14); a_x in
    /// [-5, 3] m/s^2 as a box around the speed-dependent limits (6.15).
    pub fn state_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let inf = f64::INFINITY;
        let d = 30f64.to_radians();
        (vec![-inf, -inf, -inf, 5.0, -inf, -inf, -d, -5.0], vec![inf, inf, inf, 29.0, inf, inf, d, 3.0])
    }
    /// Steering rate +-5 deg/s, jerk +-5 m/s^3 (6.13), (6.16), Table 6.1.
    pub fn control_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let g = 5f64.to_radians();
        (vec![-g, -5.0], vec![g, 5.0])
    }
    /// Guess: a polyline through the start and way points at the start speed.
    pub fn polyline_guess(&self, x0: &[f64], waypoints: &[(f64, f64)], durations: Vec<f64>) -> Guess {
        let u = x0[3];
        polyline(x0, waypoints, u, durations, |x, y, psi| vec![x, y, psi, u, 0.0, 0.0, 0.0, 0.0], vec![0.0, 0.0])
    }
}

impl VariableSpeedOcp {
    /// The phase parameters: the rear-load floor [N] of the phase, then the region's rows.
    pub fn phase_params(floor: f64, rows: &[f64]) -> Vec<f64> {
        let mut p = Vec::with_capacity(rows.len() + 1);
        p.push(floor * 1e-3);
        p.extend_from_slice(rows);
        p
    }

    fn path_from<S: Scalar>(&self, x: &[S], p: &[f64], loads: &RearLoads<S>, g: &mut [S]) {
        // Rear wheel loads in kN, (6.27) with both signs (the corrected (6.28)): >= the floor.
        g[0] = loads.rl * 1e-3;
        g[1] = loads.rr * 1e-3;
        // Acceleration limits (6.15) with (6.17)-(6.18).
        let pv = &self.vehicle.params;
        g[2] = x[7] - pv.ax_max(x[3]);
        g[3] = pv.ax_min(x[3]) - x[7];
        region(x[0], x[1], &p[1..], &mut g[VS_PATH..]); // (6.5) = (6.19)
    }

    fn lagrange_from<S: Scalar>(&self, x: &[S], u: &[S], loads: &RearLoads<S>) -> S {
        // Integral terms of (6.33). The soft wheel-load term is 1 + tanh(-(F - F_z,a) / F_z,b)
        // per rear tire, not the printed tanh alone: that one is -1 at healthy loads, so
        // -2 w_fz per second of horizon outweighs w_t and rewards the slowest plan; shifted,
        // it is 0 at healthy loads, 1 at F_z,a and about 2 at F_z,threshold (Fig. 6.7).
        let soft =
            ((loads.rl - self.fz_a) / (-self.fz_b)).tanh() + ((loads.rr - self.fz_a) / (-self.fz_b)).tanh() + 2.0;
        let cf = x[6] * x[6] * self.w_delta + u[0] * u[0] * self.w_gamma + u[1] * u[1] * self.w_j;
        line_term(&self.target, x[0], x[1]) * self.w_dt + soft * self.w_fz + cf * self.w_cf
    }
}

/// Number of model path constraints of [`VariableSpeedOcp`] before the region rows. Its
/// phase parameters are [floor, A_1, B_1, C_1, ...] ([`VariableSpeedOcp::phase_params`]): the
/// rear-load floor in kN, F_z,threshold except where the measured start is below it.
const VS_PATH: usize = 4;

impl OcpModel for VariableSpeedOcp {
    fn nx(&self) -> usize {
        VariableSpeed3Dof::NX
    }
    fn nu(&self) -> usize {
        VariableSpeed3Dof::NU
    }
    fn n_path(&self, p: &[f64]) -> usize {
        VS_PATH + p.len().saturating_sub(1) / 3
    }
    fn n_event(&self) -> usize {
        1 + if self.lidar_range.is_some() { 1 } else { 0 } + if self.target.in_range { 2 } else { 0 }
    }
    fn dynamics<S: Scalar>(&self, x: &[S], u: &[S], _p: &[f64], dx: &mut [S]) {
        self.vehicle.dynamics(x, u, dx); // (6.2) = (6.11)
    }
    fn path<S: Scalar>(&self, x: &[S], _u: &[S], p: &[f64], g: &mut [S]) {
        let loads = self.vehicle.rear_loads(x);
        self.path_from(x, p, &loads, g);
    }
    fn path_bounds(&self, p: &[f64], lo: &mut [f64], hi: &mut [f64]) {
        lo.fill(f64::NEG_INFINITY);
        hi.fill(0.0);
        let floor = p.first().copied().unwrap_or(self.fz_threshold * 1e-3);
        lo[0] = floor;
        lo[1] = floor;
        hi[0] = f64::INFINITY;
        hi[1] = f64::INFINITY;
    }
    fn lagrange<S: Scalar>(&self, x: &[S], u: &[S], _p: &[f64]) -> S {
        let loads = self.vehicle.rear_loads(x);
        self.lagrange_from(x, u, &loads)
    }
    fn node<S: Scalar>(&self, x: &[S], u: &[S], p: &[f64], dx: &mut [S], g: &mut [S]) -> S {
        // One evaluation of the tire forces for the dynamics and the rear loads.
        let loads = self.vehicle.dynamics_and_rear_loads(x, u, dx); // (6.2) = (6.11)
        self.path_from(x, p, &loads, g);
        self.lagrange_from(x, u, &loads)
    }
    fn mayer<S: Scalar>(&self, _x0: &[S], xf: &[S], tp: S) -> S {
        let time = tp * self.w_t;
        if self.target.in_range {
            match self.target.heading {
                Some(h) if self.w_heading_box > 0.0 => {
                    let diff = wrapped(xf[2] - h);
                    time + diff * diff * self.w_heading_box
                }
                _ => time,
            }
        } else {
            distance_heading_cost(&self.target, self.s0, self.eps, self.w_psi, xf[0], xf[1], xf[2]) + time
        }
    }
    fn events<S: Scalar>(&self, x0: &[S], xf: &[S], _tp: S, e: &mut [S]) {
        e[0] = xf[3]; // (6.31)
        let mut k = 1;
        if self.lidar_range.is_some() {
            let dx = xf[0] - x0[0];
            let dy = xf[1] - x0[1];
            e[k] = (dx * dx + dy * dy) * 1e-4; // (6.32), squared, in hm^2
            k += 1;
        }
        if self.target.in_range {
            e[k] = xf[0]; // (5.21)
            e[k + 1] = xf[1];
        }
    }
    fn event_bounds(&self, lo: &mut [f64], hi: &mut [f64]) {
        lo[0] = f64::NEG_INFINITY;
        hi[0] = self.u_threshold;
        let mut k = 1;
        if let Some((r, rs)) = self.lidar_range {
            lo[k] = (r - rs).powi(2) * 1e-4;
            hi[k] = r * r * 1e-4;
            k += 1;
        }
        if self.target.in_range {
            let (t, s) = (&self.target, self.target.sigma);
            lo[k..k + 2].copy_from_slice(&[t.x - s, t.y - s]);
            hi[k..k + 2].copy_from_slice(&[t.x + s, t.y + s]);
        }
    }
}

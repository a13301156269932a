//! Fourteen-DoF body, eqs 2.1-2.15: sprung mass in six DoF (body-fixed frame x forward,
//! y left, z up), Cardan angles, inertial position, roll-centre jacking forces, four
//! unsprung vertical DoF on suspension springs and dampers with tire vertical stiffness,
//! and four wheel spins.
//!
//! Modelling choices beyond the thesis's compact equations (its refs [83-85] are not
//! reproduced there):
//! - The unsprung masses follow the body horizontally, so eqs 2.1, 2.2 and 2.6 are written
//!   for the whole vehicle (mass M_t, yaw inertia I_zz of Table 7.1) about the
//!   whole-vehicle CoG at L_f behind the front axle, while eqs 2.3-2.5 and 2.13-2.14 are
//!   written for the sprung and unsprung masses with the sprung CoG location.
//! - Tire forces act at the contact patches in the road plane and are expressed in the
//!   body frame; lateral forces reach the sprung mass through links whose instant centres
//!   put the roll centre at h_rc (jacking force F_dz = -sgn(y) F_y h_rc / (L_t / 2)).
//! - Rolling resistance is a moment on each wheel, f_roll F_z R_t against its spin.

use crate::params::Params;

/// Corner order used everywhere: front left, front right, rear left, rear right.
pub const CORNERS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// Geometry fixed by the parameters, computed once at initialisation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Geometry {
    /// Longitudinal position of each corner from the whole-vehicle CoG [m].
    pub x: [f64; 4],
    /// Longitudinal position of each corner from the sprung CoG [m].
    pub x_s: [f64; 4],
    /// Lateral position of each corner [m].
    pub y: [f64; 4],
    /// Roll-centre height of each corner's axle [m].
    pub h_rc: [f64; 4],
    /// Spring stiffness and damping per corner.
    pub k: [f64; 4],
    pub b: [f64; 4],
    /// Distance from the sprung CoG down to the wheel centre at zero spring compression [m].
    pub d0: [f64; 4],
    /// Static spring compression [m].
    pub x_susp0: [f64; 4],
    /// Static tire load [N].
    pub fz0: [f64; 4],
    /// Sprung CoG height at rest [m].
    pub z0: f64,
}

impl Geometry {
    /// The geometry and static equilibrium of parameter set `p`.
    pub fn new(p: &Params) -> Self {
        let l_r = p.l_r();
        let m_t = p.m_total();
        // Sprung CoG from the front axle: M_t L_f = M_s L_fs + 2 M_u L_v.
        let l_fs = (m_t * p.L_f - 2.0 * p.M_u * p.L_v) / p.M_s;
        let half = 0.5 * p.L_t;
        let mut g = Geometry {
            x: [p.L_f, p.L_f, -l_r, -l_r],
            x_s: [l_fs, l_fs, l_fs - p.L_v, l_fs - p.L_v],
            y: [half, -half, half, -half],
            h_rc: [p.h_rc_f, p.h_rc_f, p.h_rc_r, p.h_rc_r],
            k: [p.k_susp_f, p.k_susp_f, p.k_susp_r, p.k_susp_r],
            b: [p.b_susp_f, p.b_susp_f, p.b_susp_r, p.b_susp_r],
            ..Default::default()
        };
        let mut h_w = [0.0; 4];
        for i in 0..4 {
            // Static axle loads from the whole-vehicle CoG, split evenly left/right.
            let axle = if i < 2 { l_r } else { p.L_f } / p.L_v;
            g.fz0[i] = 0.5 * m_t * p.g * axle;
            g.x_susp0[i] = (g.fz0[i] - p.M_u * p.g) / g.k[i];
            h_w[i] = p.R_t - g.fz0[i] / p.k_tire;
        }
        // M_t h_CG = M_s z0 + M_u sum(h_w).
        g.z0 = (m_t * p.h_CG - p.M_u * h_w.iter().sum::<f64>()) / p.M_s;
        for i in 0..4 {
            g.d0[i] = g.z0 - h_w[i] + g.x_susp0[i];
        }
        g
    }
}

/// Body states. Velocities in the body frame, angles in rad.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyState {
    pub u: f64,
    pub v: f64,
    pub w: f64,
    /// Roll, pitch and yaw rates omega_x, omega_y, omega_z [rad/s].
    pub p: f64,
    pub q: f64,
    pub r: f64,
    pub phi: f64,
    pub theta: f64,
    pub psi: f64,
    /// Whole-vehicle CoG position in the inertial frame and sprung CoG height [m].
    pub x: f64,
    pub y: f64,
    pub z: f64,
    /// Suspension compression from the spring's free length [m] (eq. 2.14).
    pub x_susp: [f64; 4],
    /// Unsprung vertical velocity in the body frame [m/s] (eq. 2.13).
    pub w_u: [f64; 4],
    /// Wheel spin [rad/s] (eq. 2.15).
    pub omega: [f64; 4],
}

/// Tire-level quantities the body needs from the tire model, per corner: forces in the
/// road plane, already rotated into the (unsteered) body x/y axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CornerForces {
    /// Road-plane tire force along the body x and y axes [N].
    pub fx: [f64; 4],
    pub fy: [f64; 4],
    /// Tire vertical load [N].
    pub fz: [f64; 4],
    /// Longitudinal force in the wheel's own frame, F_tx of eq. 2.15 [N].
    pub fx_wheel: [f64; 4],
    /// Wheel torque from drive and brake [N m] (eq. 2.15, tau).
    pub torque: [f64; 4],
    /// Rolling-resistance torque [N m] ([`rolling_resistance`]).
    pub rolling: [f64; 4],
}

/// Rolling-resistance torque of a wheel under load `fz` spinning at `omega` [N m]: f_roll F_z
/// R_t against the spin, faded linearly to zero within `brake_omega_eps` of rest.
pub fn rolling_resistance(p: &Params, fz: f64, omega: f64) -> f64 {
    p.f_roll * fz * p.R_t * (omega / p.brake_omega_eps).clamp(-1.0, 1.0)
}

/// Height of each wheel centre above the road [m].
pub fn wheel_centre_heights(g: &Geometry, s: &BodyState) -> [f64; 4] {
    let (sp, cp) = s.phi.sin_cos();
    let (st, ct) = s.theta.sin_cos();
    let mut h = [0.0; 4];
    for i in 0..4 {
        h[i] = s.z - st * g.x_s[i] + sp * ct * g.y[i] - cp * ct * (g.d0[i] - s.x_susp[i]);
    }
    h
}

/// Suspension compression rates x_susp' = w_u - w_s, eq. 2.14, with w_s the vertical
/// velocity of the sprung corner.
pub fn suspension_rates(g: &Geometry, s: &BodyState) -> [f64; 4] {
    let mut r = [0.0; 4];
    for i in 0..4 {
        let w_s = s.w + s.p * g.y[i] - s.q * g.x_s[i];
        r[i] = s.w_u[i] - w_s; // eq. 2.14
    }
    r
}

/// Time derivative of [`wheel_centre_heights`] (the tire deflection rate with the sign
/// reversed), from the Cardan-angle rates (eqs 2.7-2.9), eq. 2.12 and eq. 2.14.
pub fn wheel_centre_rates(g: &Geometry, s: &BodyState, x_susp_rate: &[f64; 4]) -> [f64; 4] {
    let (sp, cp) = s.phi.sin_cos();
    let (st, ct) = s.theta.sin_cos();
    let dphi = s.p + (s.q * sp + s.r * cp) * st / ct;
    let dtheta = s.q * cp - s.r * sp;
    let dz = -s.u * st + s.v * sp * ct + s.w * cp * ct;
    let mut h = [0.0; 4];
    for i in 0..4 {
        h[i] = dz - ct * dtheta * g.x_s[i]
            + (cp * ct * dphi - sp * st * dtheta) * g.y[i]
            + (sp * ct * dphi + cp * st * dtheta) * (g.d0[i] - s.x_susp[i])
            + cp * ct * x_susp_rate[i];
    }
    h
}

/// Vertical tire loads F_tz from deflection and deflection rate, never pulling (>= 0),
/// given the wheel-centre heights and their rates.
pub fn tire_loads(p: &Params, h: &[f64; 4], h_rate: &[f64; 4]) -> [f64; 4] {
    let mut f = [0.0; 4];
    for i in 0..4 {
        let defl = p.R_t - h[i];
        f[i] = if defl > 0.0 { (p.k_tire * defl - p.b_tire * h_rate[i]).max(0.0) } else { 0.0 };
    }
    f
}

/// Right-hand side of eqs 2.1-2.15 for the body given the tire forces. Returns the state
/// derivative and the body-frame acceleration of the CoG (a_x, a_y).
/// `x_susp_rate` is [`suspension_rates`] of `s` (the caller has it from the tire loads).
pub fn rates(
    p: &Params,
    g: &Geometry,
    s: &BodyState,
    f: &CornerForces,
    x_susp_rate: &[f64; 4],
) -> (BodyState, [f64; 2]) {
    let m_t = p.m_total();
    let (sp, cp) = s.phi.sin_cos();
    let (st, ct) = s.theta.sin_cos();
    let tt = st / ct;

    // Tire forces from the road frame (yaw-aligned) into the body frame:
    // F_b = R_x(phi)^T R_y(theta)^T F_road.
    let mut fbx = [0.0; 4];
    let mut fby = [0.0; 4];
    let mut fbz = [0.0; 4];
    for i in 0..4 {
        let (a, b, c) = (f.fx[i], f.fy[i], f.fz[i]);
        let x1 = a * ct - c * st;
        let z1 = a * st + c * ct;
        fbx[i] = x1;
        fby[i] = b * cp + z1 * sp;
        fbz[i] = -b * sp + z1 * cp; // F_uz: vertical force into the unsprung mass
    }
    let sum_fx: f64 = fbx.iter().sum();
    let sum_fy: f64 = fby.iter().sum();
    let f_aero = 0.5 * p.rho_air * p.CdA * s.u * s.u.abs();

    // Eqs 2.1-2.2 for the whole vehicle.
    let du = (sum_fx - f_aero) / m_t + p.g * st - s.q * s.w + s.r * s.v;
    let dv = sum_fy / m_t - p.g * sp * ct - s.r * s.u + s.p * s.w;
    let a_x = (sum_fx - f_aero) / m_t + p.g * st; // du + q w - r v
    let a_y = sum_fy / m_t - p.g * sp * ct; // dv + r u - p w

    // Spring/damper and jacking forces.
    let mut d = BodyState { u: du, v: dv, x_susp: *x_susp_rate, ..Default::default() };
    let mut f_s = [0.0; 4];
    let mut f_dz = [0.0; 4];
    for i in 0..4 {
        f_s[i] = g.k[i] * s.x_susp[i] + g.b[i] * d.x_susp[i];
        f_dz[i] = -g.y[i].signum() * g.h_rc[i] / (0.5 * p.L_t) * fby[i];
    }

    // Eq. 2.3: sprung vertical.
    let sum_sz: f64 = (0..4).map(|i| f_s[i] + f_dz[i]).sum();
    d.w = sum_sz / p.M_s - p.g * cp * ct - s.p * s.v + s.q * s.u;

    // Eqs 2.4-2.5 with the moments of the horizontal link forces (applied at the ground,
    // less the unsprung inertia at the wheel centres) and the gyroscopic terms.
    let arm_g = s.z;
    let arm_u = s.z - p.R_t;
    let m_x: f64 = (0..4).map(|i| g.y[i] * (f_s[i] + f_dz[i])).sum::<f64>() + arm_g * sum_fy
        - arm_u * 4.0 * p.M_u * (sum_fy / m_t);
    let m_y: f64 = -(0..4).map(|i| g.x_s[i] * (f_s[i] + f_dz[i])).sum::<f64>() - arm_g * sum_fx
        + arm_u * 4.0 * p.M_u * ((sum_fx - f_aero) / m_t);
    d.p = (m_x + (p.I_yy - p.I_zz) * s.q * s.r) / p.I_xx;
    d.q = (m_y + (p.I_zz - p.I_xx) * s.p * s.r) / p.I_yy;
    // Eq. 2.6, whole vehicle.
    let m_z: f64 = (0..4).map(|i| g.x[i] * fby[i] - g.y[i] * fbx[i]).sum();
    d.r = (m_z + (p.I_xx - p.I_yy) * s.p * s.q) / p.I_zz;

    // Eqs 2.7-2.9, Cardan angles of the yaw-pitch-roll sequence (the printed eqs 2.7 and
    // 2.9 swap the left-hand sides of phi and psi; this is the standard form).
    d.phi = s.p + (s.q * sp + s.r * cp) * tt;
    d.theta = s.q * cp - s.r * sp;
    d.psi = (s.q * sp + s.r * cp) / ct;

    // Eqs 2.10-2.12.
    let (ss, cs) = s.psi.sin_cos();
    d.x = s.u * ct * cs + s.v * (-cp * ss + sp * st * cs) + s.w * (sp * ss + cp * st * cs);
    d.y = s.u * ct * ss + s.v * (cp * cs + sp * st * ss) + s.w * (-sp * cs + cp * st * ss);
    d.z = -s.u * st + s.v * sp * ct + s.w * cp * ct;

    for i in 0..4 {
        // Eq. 2.13: unsprung vertical, u_u = U and v_u = V.
        d.w_u[i] = (fbz[i] - f_dz[i] - f_s[i]) / p.M_u - p.g * cp * ct - s.p * s.v + s.q * s.u;
        // Eq. 2.15 with rolling resistance.
        d.omega[i] = (f.torque[i] - f.fx_wheel[i] * p.R_t - f.rolling[i]) / p.I_w;
    }
    (d, [a_x, a_y])
}

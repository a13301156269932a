//! Single-track (bicycle) vehicle models of Ch. 2.3, 5.2.1 and 6.2.1, with steering rate
//! (and jerk) as controls, plus the wheel-load predictions of Ch. 6.2.4.

use super::{c, LateralTire, Scalar, VehicleParams};
use serde::{Deserialize, Serialize};

/// Lateral axle forces and the axle loads they were computed at, shared by both models.
pub(crate) struct AxleForces<S> {
    pub fyf: S,
    pub fyr: S,
    pub fzf: S,
    pub fzr: S,
}

#[allow(clippy::too_many_arguments)] // the model switches and the four states the forces depend on
fn axle_forces<S: Scalar>(
    p: &VehicleParams,
    tire: LateralTire,
    load_transfer: bool,
    aero_transfer: bool,
    u: S,
    v: S,
    r: S,
    delta: S,
    ax: S,
) -> AxleForces<S> {
    // Slip angles, eqs. (2.39)-(2.40).
    let alpha_f = ((v + r * p.lf) / u).atan() - delta;
    let alpha_r = ((v - r * p.lr) / u).atan();
    // Axle loads: static (2.43)-(2.44) or with longitudinal load transfer (2.47)-(2.48).
    let (mut fzf, mut fzr) = (c::<S>(p.fz_f0()), c::<S>(p.fz_r0()));
    if load_transfer {
        let mut dfz = (ax - v * r) * p.k_zx;
        if aero_transfer {
            dfz += p.aero_transfer(u);
        }
        fzf -= dfz;
        fzr += dfz;
    }
    AxleForces { fyf: tire.axle_force(&p.tire, fzf, alpha_f), fyr: tire.axle_force(&p.tire, fzr, alpha_r), fzf, fzr }
}

/// Two-DoF constant-speed model, eq. (5.9): state [x, y, psi, V, omega_z, delta_f],
/// control [gamma_f] (steering rate).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConstantSpeed2Dof {
    pub params: VehicleParams,
    /// Constant longitudinal speed U_0 [m/s].
    pub u0: f64,
    pub tire: LateralTire,
    /// Longitudinal load transfer in the axle loads (2.47)-(2.48) (with U' = 0).
    pub load_transfer: bool,
    /// With `load_transfer`, also the drag's load transfer [`VehicleParams::aero_transfer`]
    /// (not in the thesis's model; on by default: without it the model over-predicts the
    /// plant's yaw rate by 7-19 % at 20-30 m/s).
    #[serde(default)]
    pub aero_load_transfer: bool,
}

impl ConstantSpeed2Dof {
    pub const NX: usize = 6;
    pub const NU: usize = 1;

    /// The thesis's MPC model: Pacejka tire with load transfer (Sec. 5.2.1).
    pub fn new(u0: f64) -> Self {
        Self {
            params: VehicleParams::default(),
            u0,
            tire: LateralTire::Pacejka,
            load_transfer: true,
            aero_load_transfer: true,
        }
    }

    /// xi' = f_2DoF(xi) + B_2DoF zeta, eq. (5.9) with (2.29)-(2.33).
    pub fn dynamics<S: Scalar>(&self, x: &[S], u: &[S], dx: &mut [S]) {
        let p = &self.params;
        let (psi, v, r, delta) = (x[2], x[3], x[4], x[5]);
        let u0 = c::<S>(self.u0);
        let f = axle_forces(p, self.tire, self.load_transfer, self.aero_load_transfer, u0, v, r, delta, c(0.0));
        let (s, co) = psi.sin_cos();
        let lat = v + r * p.lf;
        dx[0] = co * self.u0 - lat * s; // (2.31)
        dx[1] = s * self.u0 + lat * co; // (2.32)
        dx[2] = r; // (2.33)
        dx[3] = (f.fyf + f.fyr) / p.mass - r * self.u0; // (2.29)
        dx[4] = (f.fyf * p.lf - f.fyr * p.lr) / p.izz; // (2.30)
        dx[5] = u[0]; // delta' = gamma_f (5.9)
    }

    /// The steady turn at constant steering `delta` [rad]: the state [x, y, psi, V, omega_z,
    /// delta] after 20 s of explicit Euler from straight running (1 ms steps; the yaw and
    /// lateral modes settle within about 2 s). For model-against-plant checks.
    pub fn steady_turn(&self, delta: f64) -> [f64; 6] {
        let mut x = [0.0, 0.0, 0.0, 0.0, 0.0, delta];
        let mut dx = [0.0; 6];
        for _ in 0..20_000 {
            self.dynamics(&x, &[0.0], &mut dx);
            for i in 0..6 {
                x[i] += 1e-3 * dx[i];
            }
        }
        x
    }
}

/// Three-DoF variable-speed model, eq. (6.11): state [x, y, psi, U, V, omega_z, delta_f, a_x],
/// control [gamma_f, J_x] (steering rate, longitudinal jerk).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VariableSpeed3Dof {
    pub params: VehicleParams,
    pub tire: LateralTire,
    pub load_transfer: bool,
    /// The drag's load transfer in the axle and wheel loads, as in [`ConstantSpeed2Dof`]. Off
    /// by default: the Ch. 6 problems and their cross-check keep the thesis's (6.24) until
    /// the variable-speed study is re-measured with it.
    #[serde(default)]
    pub aero_load_transfer: bool,
    /// Scale each axle's lateral force by the friction ellipse sqrt(1 - (F_x / mu F_z)^2) with
    /// the longitudinal force F_x = M_t a_x / 2 per axle (the plant drives and brakes every
    /// wheel with the same torque). Not in the thesis, whose 3-DoF tires are pure slip: on
    /// this plant (combined-slip tires) braking in a turn takes lateral grip from the rear,
    /// whose load the braking lowers, and the truck turns harder than the pure-slip model
    /// predicts (docs/results/ch6-results.md). Off by default.
    #[serde(default)]
    pub combined_slip: bool,
}

impl Default for VariableSpeed3Dof {
    fn default() -> Self {
        Self {
            params: VehicleParams::default(),
            tire: LateralTire::Pacejka,
            load_transfer: true,
            aero_load_transfer: false,
            combined_slip: false,
        }
    }
}

/// The friction-ellipse factor sqrt(1 - r^2), r = F_x / (mu F_z), of an axle with load `fz`
/// and longitudinal force `fx`, mu the lateral Magic Formula's peak D / F_z at the per-tire
/// load; r^2 saturates smoothly below 0.9 so the factor stays above 0.3.
fn ellipse_factor<S: Scalar>(mf: &crate::models::PacejkaLateral, fz: S, fx: S) -> S {
    let dfz = (fz * 0.5 - mf.fz0) / mf.fz0;
    let mu = dfz * mf.pdy2 + mf.pdy1;
    let r = fx / (mu * fz);
    let r2 = r * r;
    let q = r2 / 0.9;
    let q4 = q * q * q * q;
    let r2s = r2 / (q4 + 1.0).sqrt().sqrt();
    (-r2s + 1.0).sqrt()
}

/// Predicted rear wheel loads [N] (left, right), eqs. (6.22)-(6.26).
pub struct RearLoads<S> {
    pub rl: S,
    pub rr: S,
}

impl VariableSpeed3Dof {
    pub const NX: usize = 8;
    pub const NU: usize = 2;

    /// xi' = f_3DoF(xi) + B_3DoF zeta, eq. (6.11).
    pub fn dynamics<S: Scalar>(&self, x: &[S], u: &[S], dx: &mut [S]) {
        let f = self.forces(x);
        self.dynamics_from(x, u, &f, dx);
    }

    /// Rear tire vertical loads: (6.22)-(6.23) with dF_zx = K_zx (U' - V r) (6.24) and
    /// dF_zyr = K_zyr (V' + U r) = K_zyr (F_yf + F_yr) / M_t (6.26 with 6.11).
    pub fn rear_loads<S: Scalar>(&self, x: &[S]) -> RearLoads<S> {
        let f = self.forces(x);
        self.rear_loads_from(x, &f)
    }

    /// [`Self::dynamics`] and [`Self::rear_loads`] with one evaluation of the tire forces (the
    /// OCP's node functions need both; the tires are most of their cost).
    pub fn dynamics_and_rear_loads<S: Scalar>(&self, x: &[S], u: &[S], dx: &mut [S]) -> RearLoads<S> {
        let f = self.forces(x);
        self.dynamics_from(x, u, &f, dx);
        self.rear_loads_from(x, &f)
    }

    /// The axle forces at the model state `x` (reads U, V, omega_z, delta_f, a_x = x[3..8]).
    pub(crate) fn forces<S: Scalar>(&self, x: &[S]) -> AxleForces<S> {
        let (uu, v, r, delta, ax) = (x[3], x[4], x[5], x[6], x[7]);
        let p = &self.params;
        let f = axle_forces(p, self.tire, self.load_transfer, self.aero_load_transfer, uu, v, r, delta, ax);
        if !self.combined_slip {
            return f;
        }
        // At the axle loads the tire forces were computed at.
        let fx = ax * (0.5 * p.mass);
        AxleForces {
            fyf: f.fyf * ellipse_factor(&p.tire, f.fzf, fx),
            fyr: f.fyr * ellipse_factor(&p.tire, f.fzr, fx),
            ..f
        }
    }

    fn dynamics_from<S: Scalar>(&self, x: &[S], u: &[S], f: &AxleForces<S>, dx: &mut [S]) {
        let p = &self.params;
        let (psi, uu, v, r, ax) = (x[2], x[3], x[4], x[5], x[7]);
        let (s, co) = psi.sin_cos();
        let lat = v + r * p.lf;
        dx[0] = uu * co - lat * s;
        dx[1] = uu * s + lat * co;
        dx[2] = r;
        dx[3] = ax; // (2.34)
        dx[4] = (f.fyf + f.fyr) / p.mass - uu * r;
        dx[5] = (f.fyf * p.lf - f.fyr * p.lr) / p.izz;
        dx[6] = u[0];
        dx[7] = u[1];
    }

    /// The rear wheel loads at the state `x` (reads U, V, omega_z, a_x) with the axle forces `f`.
    pub(crate) fn rear_loads_from<S: Scalar>(&self, x: &[S], f: &AxleForces<S>) -> RearLoads<S> {
        let p = &self.params;
        let (v, r, ax) = (x[4], x[5], x[7]);
        let mut dfx = (ax - v * r) * p.k_zx;
        if self.load_transfer && self.aero_load_transfer {
            dfx += p.aero_transfer(x[3]);
        }
        let dfy = (f.fyf + f.fyr) * (p.k_zyr / p.mass);
        let base = (dfx + p.fz_r0()) * 0.5;
        RearLoads { rl: base - dfy, rr: base + dfy }
    }

    /// The four wheel loads [N] (front left, front right, rear left, rear right), eqs.
    /// (6.20)-(6.26): F_z,f/r = (F_z,f0/r0 -/+ dF_zx) / 2 -/+ K_zyf/r a_y with a_y = (F_yf +
    /// F_yr) / M_t; the rear pair is [`Self::rear_loads`].
    pub fn wheel_loads<S: Scalar>(&self, x: &[S]) -> [S; 4] {
        let f = self.forces(x);
        let p = &self.params;
        let rear = self.rear_loads_from(x, &f);
        let (v, r, ax) = (x[4], x[5], x[7]);
        let mut dfx = (ax - v * r) * p.k_zx;
        if self.load_transfer && self.aero_load_transfer {
            dfx += p.aero_transfer(x[3]);
        }
        let dfy = (f.fyf + f.fyr) * (p.k_zyf / p.mass);
        let base = (-dfx + p.fz_f0()) * 0.5;
        [base - dfy, base + dfy, rear.rl, rear.rr]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_steer_turns_left_with_plausible_lateral_acceleration() {
        let p = VehicleParams::default();
        assert!(p.fz_f0() > p.fz_r0()); // docs/thesis-numbers.md: static F_z,f0 > F_z,r0
                                        // M_s + 4 M_u = 2688.7 kg vs M_t = 2689 kg (Table 6.1)
        assert!((p.fz_f0() + p.fz_r0() - p.mass * p.g).abs() < 5.0);
        for tire in [LateralTire::Linear, LateralTire::Pacejka] {
            let m = ConstantSpeed2Dof { tire, ..ConstantSpeed2Dof::new(20.0) };
            let x = m.steady_turn(2f64.to_radians());
            let ay = 20.0 * x[4]; // steady state: V' = 0, a_y = U r
            assert!(x[4] > 0.0 && x[1] > 0.0, "{tire:?}: r = {}", x[4]);
            assert!(ay > 1.0 && ay < 0.8 * p.g, "{tire:?}: a_y = {ay}");
        }
    }

    #[test]
    fn rear_loads_shift_to_the_outer_wheel_and_with_acceleration() {
        let m = VariableSpeed3Dof::default();
        let fz_r0 = m.params.fz_r0();
        // straight, no acceleration: half the static rear axle load each
        let l = m.rear_loads(&[0.0, 0.0, 0.0, 15.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((l.rl - 0.5 * fz_r0).abs() < 1e-9 && (l.rr - 0.5 * fz_r0).abs() < 1e-9);
        // accelerating loads the rear axle (2.48)
        let l = m.rear_loads(&[0.0, 0.0, 0.0, 15.0, 0.0, 0.0, 0.0, 2.0]);
        assert!(l.rl + l.rr > fz_r0);
        // left turn (positive yaw rate, front slip from positive steer): right wheel gains
        let l = m.rear_loads(&[0.0, 0.0, 0.0, 15.0, 0.0, 0.1, 3f64.to_radians(), 0.0]);
        assert!(l.rr > l.rl, "rl {} rr {}", l.rl, l.rr);
    }
}

//! Hydraulic brake, eqs 2.27-2.28 (single-state model of Gerdes and Hedrick): pedal,
//! vacuum booster, master cylinder, Bernoulli flow into the wheel-cylinder volume, cubic
//! wheel-cylinder pressure and the brake torque at every wheel.

use crate::params::Params;

/// Master-cylinder pressure for a brake command in [0, 1]: booster output minus preload
/// and seal friction over the piston area, never negative [Pa].
pub fn master_cylinder_pressure(p: &Params, brake: f64) -> f64 {
    let f = brake.clamp(0.0, 1.0) * p.brake_pedal_force_max * p.brake_booster_gain;
    ((f - p.brake_mc_preload - p.brake_seal_friction) / p.brake_mc_area).max(0.0)
}

/// Wheel-cylinder pressure P_w(V), the cubic of eq. 2.27 [Pa].
pub fn wheel_cylinder_pressure(p: &Params, volume: f64) -> f64 {
    let v = volume.max(0.0);
    v * (p.brake_pw_c1 + v * (p.brake_pw_c2 + v * p.brake_pw_c3))
}

/// dV_brake/dt, eq. 2.27, with the square root made linear below `brake_dp_reg` so that
/// the flow is Lipschitz at equilibrium: sgn(d) sqrt(|d|) becomes d / sqrt(|d| + d_reg),
/// equal to it for |d| >> d_reg and linear for |d| << d_reg.
pub fn volume_rate(p: &Params, brake: f64, volume: f64) -> f64 {
    let d = master_cylinder_pressure(p, brake) - wheel_cylinder_pressure(p, volume);
    let rate = p.brake_Cq * d / (d.abs() + p.brake_dp_reg).sqrt();
    // The wheel cylinder cannot hold less than no fluid.
    if volume <= 0.0 && rate < 0.0 {
        0.0
    } else {
        rate
    }
}

/// Brake torque magnitude at each wheel, eq. 2.28 [N m].
pub fn brake_torque(p: &Params, volume: f64) -> f64 {
    (p.brake_K_b * (wheel_cylinder_pressure(p, volume) - p.brake_P_po)).max(0.0)
}

/// Time constant [s] in which a brake that can hold a wheel brings it to rest: numerical,
/// four RK4 substeps of the default 5 ms `integrator_step`, so the held wheel's ODE stays
/// stable for the co-simulation step and smooth for Model Exchange.
pub const HOLD_TIME: f64 = 0.02;

/// Torque of a friction brake of capacity `capacity` on a wheel of `inertia` spinning at
/// `omega` under the other torques on it, `other` (drive, tire, rolling resistance): the
/// torque that stops the wheel within [`HOLD_TIME`], at most the capacity either way. A
/// spinning wheel gets the full capacity against its spin (kinetic friction, as eq. 2.28
/// gives it); a wheel the brake can hold is held at rest (static friction), so a braked
/// truck stands still. (A friction law that fades to zero at zero spin instead lets any
/// drive torque below the capacity turn the wheel: an idling truck under a full brake
/// crept at 7.8 mm/s.)
pub fn opposing(capacity: f64, omega: f64, other: f64, inertia: f64) -> f64 {
    let capacity = capacity.max(0.0);
    (-(other + inertia * omega / HOLD_TIME)).clamp(-capacity, capacity)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_pedal_pressure_and_torque() {
        let p = Params::default();
        let pmc = master_cylinder_pressure(&p, 1.0);
        assert!((pmc - 7.82e6).abs() < 0.05e6, "{pmc}");
        assert_eq!(master_cylinder_pressure(&p, 0.0), 0.0);
        // equilibrium volume: P_w(V) = P_mc, found by bisection
        let (mut lo, mut hi) = (0.0, 1e-4);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if wheel_cylinder_pressure(&p, m) < pmc {
                lo = m
            } else {
                hi = m
            }
        }
        assert!(volume_rate(&p, 1.0, lo).abs() < 1e-9);
        let tb = brake_torque(&p, lo);
        assert!((tb - 1534.0).abs() < 20.0, "{tb}");
    }

    /// Spinning: the full capacity against the spin. At rest under a torque the brake can
    /// hold: exactly that torque back (no creep). Under more than the capacity: the capacity.
    #[test]
    fn brake_opposes_spin_and_holds_a_wheel_at_rest() {
        let i_w = Params::default().I_w;
        assert_eq!(opposing(1000.0, 3.0, 0.0, i_w), -1000.0);
        assert_eq!(opposing(1000.0, -3.0, 0.0, i_w), 1000.0);
        assert_eq!(opposing(1000.0, 0.0, 0.0, i_w), 0.0);
        assert_eq!(opposing(1000.0, 0.0, 45.0, i_w), -45.0);
        assert_eq!(opposing(1000.0, 0.0, -45.0, i_w), 45.0);
        assert_eq!(opposing(1000.0, 0.0, 1500.0, i_w), -1000.0);
        // A held wheel's spin decays with HOLD_TIME: d omega / dt = -omega / HOLD_TIME.
        let (omega, other) = (0.1, 45.0);
        let t = opposing(1000.0, omega, other, i_w);
        assert!(((t + other) / i_w + omega / HOLD_TIME).abs() < 1e-9);
        // No brake, no torque.
        assert_eq!(opposing(0.0, 3.0, 45.0, i_w), 0.0);
    }
}

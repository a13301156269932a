//! Speed hold: a PI controller with saturation and anti-windup (conditional integration),
//! in two output forms: a total wheel torque (torque mode, Ch. 3 and 5: "the plant must
//! hold the speed") and a command in [-1, 1] split into throttle / brake (Ch. 6-7).

use crate::models::VehicleParams;

/// PI speed controller.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedHold {
    /// Proportional gain [output per m/s].
    pub kp: f64,
    /// Integral gain [output per m].
    pub ki: f64,
    /// Output limits.
    pub min: f64,
    pub max: f64,
    /// Feed-forward added to the output (resistance at the set speed).
    pub feed_forward: f64,
    /// Output per newton of longitudinal tire force, for the cornering feed-forward of
    /// [`Self::update_cornering`] (the tire radius R_t for a wheel torque; 0: none).
    pub force_to_output: f64,
    /// Total mass M_t [kg] (Table 6.1) of the cornering feed-forward.
    pub mass: f64,
    integral: f64,
}

impl SpeedHold {
    /// Wheel-torque speed hold for the 2689 kg truck (torque mode): 2 s time constant,
    /// M_t R_t / 2 s ~ 740 N m per m/s, integral over 4 s, limits of the traction (about
    /// 0.8 g) and of full braking. The truck's figures are [`VehicleParams::default`]'s.
    pub fn torque_mode(set_speed: f64) -> Self {
        let p = VehicleParams::default();
        // Resistance at the set speed: drag 0.5 rho C_d A U^2 and rolling resistance
        // f_r M_t g, times the tire radius R_t.
        let resistance = p.resistance(set_speed) * p.tire_radius;
        Self {
            kp: 3000.0,
            ki: 750.0,
            min: -16_000.0,
            max: 12_000.0,
            feed_forward: resistance,
            force_to_output: p.tire_radius,
            mass: p.mass,
            integral: 0.0,
        }
    }

    /// Throttle/brake speed hold (powertrain mode): output in [-1, 1].
    pub fn pedal_mode() -> Self {
        Self {
            kp: 0.5,
            ki: 0.1,
            min: -1.0,
            max: 1.0,
            feed_forward: 0.0,
            force_to_output: 0.0,
            mass: VehicleParams::default().mass,
            integral: 0.0,
        }
    }

    /// The command for speed error `set - measured` over a sample of `dt` seconds.
    pub fn update(&mut self, set: f64, measured: f64, dt: f64) -> f64 {
        self.command(set, measured, 0.0, dt)
    }

    fn command(&mut self, set: f64, measured: f64, extra: f64, dt: f64) -> f64 {
        let ff = self.feed_forward + extra;
        let e = set - measured;
        let unsat = ff + self.kp * e + self.ki * self.integral;
        // Conditional integration: do not wind up into a saturated output.
        if !((unsat >= self.max && e > 0.0) || (unsat <= self.min && e < 0.0)) {
            self.integral += e * dt;
        }
        (ff + self.kp * e + self.ki * self.integral).clamp(self.min, self.max)
    }

    /// [`Self::update`] with the cornering term of the longitudinal balance added to the
    /// feed-forward: at constant U, eq. (2.1) asks the tires for M_t (U' - V omega_z) = -M_t V
    /// omega_z on top of the resistance, the drag of the slip angles in a turn (about 1.3 kN
    /// at 30 m/s and a_y = 5 m/s^2). `v` [m/s] and `yaw_rate` [rad/s] are the measured body
    /// states; `force_to_output` converts that force into the output. Without it the
    /// integral catches the turn's drag late and the speed overshoots by about 0.5 m/s at
    /// 30 m/s when the turn ends.
    pub fn update_cornering(&mut self, set: f64, measured: f64, v: f64, yaw_rate: f64, dt: f64) -> f64 {
        self.command(set, measured, -self.mass * v * yaw_rate * self.force_to_output, dt)
    }

    /// Split a [-1, 1] pedal command into (throttle, brake).
    pub fn pedals(command: f64) -> (f64, f64) {
        (command.clamp(0.0, 1.0), (-command).clamp(0.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holds_a_first_order_plant_and_does_not_wind_up() {
        // M dU/dt = tau / R - resistance.
        let (m, r) = (2689.0, 0.55);
        let mut c = SpeedHold::torque_mode(20.0);
        let mut u = 18.0;
        for _ in 0..4000 {
            let tau = c.update(20.0, u, 0.01);
            u += 0.01 * (tau / r - (0.5 * 1.225 * 2.52 * u * u + 0.015 * m * 9.81)) / m;
        }
        assert!((u - 20.0).abs() < 1e-3, "{u}");
        let mut sat = SpeedHold::torque_mode(20.0);
        for _ in 0..1000 {
            sat.update(40.0, 0.0, 0.01);
        }
        assert!(sat.integral < 5.0, "wound up: {}", sat.integral);
        assert_eq!(SpeedHold::pedals(-0.4), (0.0, 0.4));
        // In a steady turn the cornering feed-forward supplies the slip-angle drag -M V r:
        // the same plant with that drag added holds the speed with no integral left over.
        let (v, yaw) = (-2.0, 0.2);
        let mut ff = SpeedHold::torque_mode(20.0);
        let mut u = 20.0;
        for _ in 0..4000 {
            let tau = ff.update_cornering(20.0, u, v, yaw, 0.01);
            u += 0.01 * (tau / r - (0.5 * 1.225 * 2.52 * u * u + 0.015 * m * 9.81) + m * v * yaw) / m;
        }
        assert!((u - 20.0).abs() < 1e-6 && ff.integral.abs() < 1e-6, "u {u}, integral {}", ff.integral);
    }
}

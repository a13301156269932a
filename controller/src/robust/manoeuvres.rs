//! The open-loop evaluation manoeuvres of Sec. 7.4: constant longitudinal acceleration and
//! constant steering for 2 s from straight running, on the 3-DoF prediction model, and the two
//! metrics of Sec. 7.4.1 (the smallest wheel load and the trajectory's "stiffness").

use crate::models::VariableSpeed3Dof;
use serde::Serialize;

/// Length of every evaluation manoeuvre [s] (Sec. 7.4.2).
pub const HORIZON: f64 = 2.0;
/// Integration step of the open-loop runs [s] (RK4; the metrics change by less than 0.1 %
/// against 1 ms).
pub const STEP: f64 = 0.01;
/// The wheel load below which a manoeuvre is unsafe [N] (F_z,threshold, Table 6.1).
pub const FZ_THRESHOLD: f64 = 1000.0;
/// The speed range a manoeuvre must stay in over its 2 s [m/s] (Sec. 7.4.2).
pub const SPEED_RANGE: (f64, f64) = (5.0, 29.0);

/// One constant-steering constant-acceleration manoeuvre from straight running.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Manoeuvre {
    /// Initial speed U_0 [m/s].
    pub u0: f64,
    /// Longitudinal acceleration a_x [m/s^2].
    pub ax: f64,
    /// Front steering angle delta_f [deg].
    pub delta_deg: f64,
}

/// The check manoeuvres A, B and C of Sec. 7.4.3 (acceleration, moderate and hard
/// deceleration from 16 m/s, steering chosen for similar smallest loads).
pub const CHECK: [(&str, Manoeuvre); 3] = [
    ("A", Manoeuvre { u0: 16.0, ax: 1.0, delta_deg: 3.0 }),
    ("B", Manoeuvre { u0: 16.0, ax: -1.0, delta_deg: 2.5 }),
    ("C", Manoeuvre { u0: 16.0, ax: -3.0, delta_deg: 1.5 }),
];

/// The example of Fig. 7.4 (M_load 1.72 kN, M_traj 128 m^2 on the nominal model).
pub const FIG_7_4: Manoeuvre = Manoeuvre { u0: 16.0, ax: -1.0, delta_deg: 3.0 };

/// `n` values from `lo` to `hi` in steps of `step` (the grid of Table 7.2, exact decimals).
fn grid(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = ((hi - lo) / step).round() as usize;
    (0..=n).map(|k| lo + k as f64 * step).collect()
}

/// The manoeuvres of Table 7.2: a_x from -5 to 2 m/s^2 by 0.5, U_0 from 5 to 29 m/s by 2 and
/// delta_f from 1 to 10 deg by 0.5, without the (U_0, a_x) pairs whose speed leaves [5, 29] m/s
/// within the 2 s (Fig. 7.5). Ordered by U_0, then a_x, then delta_f.
pub fn table_7_2() -> Vec<Manoeuvre> {
    let (lo, hi) = SPEED_RANGE;
    let mut out = Vec::new();
    for u0 in grid(5.0, 29.0, 2.0) {
        for ax in grid(-5.0, 2.0, 0.5) {
            // The speed is linear in time, so its end value decides.
            let u_end = u0 + ax * HORIZON;
            if u_end < lo - 1e-9 || u_end > hi + 1e-9 {
                continue;
            }
            for delta_deg in grid(1.0, 10.0, 0.5) {
                out.push(Manoeuvre { u0, ax, delta_deg });
            }
        }
    }
    out
}

/// The open-loop response of one manoeuvre, sampled every [`STEP`] from t = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Response {
    /// Front-centre position [m] in the frame of the initial heading (x along it, y to the left).
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// The smallest of the four wheel loads at each sample [N].
    pub min_fz: Vec<f64>,
}

/// The two metrics of Sec. 7.4.1 and the safe flag of Algorithm 1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// M_load: the smallest wheel load over time and the four tires [N].
    pub m_load: f64,
    /// M_traj: the area between the path and the lateral axis, int s_long d s_lat [m^2]
    /// (smaller is stiffer).
    pub m_traj: f64,
    /// Every wheel load at or above [`FZ_THRESHOLD`].
    pub safe: bool,
}

/// Run `m` on `model` (state [x, y, psi, U, V, omega_z, delta_f, a_x] of eq. (6.11) with
/// V = omega_z = 0 at the start and both controls zero, so delta_f and a_x stay constant).
pub fn simulate(model: &VariableSpeed3Dof, m: &Manoeuvre) -> Response {
    let steps = (HORIZON / STEP).round() as usize;
    let mut s = [0.0, 0.0, 0.0, m.u0, 0.0, 0.0, m.delta_deg.to_radians(), m.ax];
    let u = [0.0; 2];
    let mut out = Response {
        x: Vec::with_capacity(steps + 1),
        y: Vec::with_capacity(steps + 1),
        min_fz: Vec::with_capacity(steps + 1),
    };
    let f = |s: &[f64; 8]| {
        let mut d = [0.0; 8];
        model.dynamics(s, &u, &mut d);
        d
    };
    let add = |a: &[f64; 8], b: &[f64; 8], h: f64| std::array::from_fn::<f64, 8, _>(|i| a[i] + h * b[i]);
    for k in 0..=steps {
        out.x.push(s[0]);
        out.y.push(s[1]);
        out.min_fz.push(model.wheel_loads(&s).into_iter().fold(f64::INFINITY, f64::min));
        if k == steps {
            break;
        }
        // Classical RK4.
        let k1 = f(&s);
        let k2 = f(&add(&s, &k1, 0.5 * STEP));
        let k3 = f(&add(&s, &k2, 0.5 * STEP));
        let k4 = f(&add(&s, &k3, STEP));
        for i in 0..8 {
            s[i] += STEP / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    out
}

impl Response {
    /// The metrics of this response: M_load the minimum of `min_fz`; M_traj = int x dy by the
    /// trapezoid rule (x along the initial heading, y the lateral offset).
    pub fn metrics(&self) -> Metrics {
        let m_load = self.min_fz.iter().copied().fold(f64::INFINITY, f64::min);
        let m_traj = self.x.windows(2).zip(self.y.windows(2)).map(|(x, y)| 0.5 * (x[0] + x[1]) * (y[1] - y[0])).sum();
        Metrics { m_load, m_traj, safe: m_load >= FZ_THRESHOLD }
    }
}

/// [`simulate`] then [`Response::metrics`].
pub fn metrics(model: &VariableSpeed3Dof, m: &Manoeuvre) -> Metrics {
    simulate(model, m).metrics()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_7_2_has_3021_manoeuvres_inside_the_speed_range() {
        let all = table_7_2();
        assert_eq!(all.len(), 3021);
        assert_eq!(all.len() % 19, 0, "19 steering angles per (U0, ax) pair");
        for m in &all {
            let end = m.u0 + HORIZON * m.ax;
            assert!((5.0..=29.0).contains(&end), "{m:?}");
            assert!((1.0..=10.0).contains(&m.delta_deg) && (-5.0..=2.0).contains(&m.ax));
        }
        // The extreme pairs: 5 m/s only with a_x >= 0, 29 m/s only with a_x <= 0.
        assert!(all.iter().any(|m| m.u0 == 5.0 && m.ax == 2.0));
        assert!(!all.iter().any(|m| m.u0 == 5.0 && m.ax < 0.0));
        assert!(!all.iter().any(|m| m.u0 == 29.0 && m.ax > 0.0));
        assert!(all.iter().any(|m| m.u0 == 29.0 && m.ax == -5.0));
    }

    #[test]
    fn the_nominal_example_of_fig_7_4_is_reproduced() {
        // The thesis's own model: Table 6.1's load-transfer coefficients 806 / 675 / 1076.
        let m = metrics(&VariableSpeed3Dof::default(), &FIG_7_4);
        assert!((m.m_load - 1720.0).abs() < 20.0, "M_load {} N against 1.72 kN", m.m_load);
        assert!((m.m_traj - 128.0).abs() < 1.5, "M_traj {} m^2 against 128 m^2", m.m_traj);
        assert!(m.safe);
    }

    #[test]
    fn the_metrics_follow_the_commands() {
        let model = VariableSpeed3Dof::default();
        let base = metrics(&model, &FIG_7_4);
        // More steering: a tighter path (larger area) and less load on the inner wheels.
        let more = metrics(&model, &Manoeuvre { delta_deg: 4.0, ..FIG_7_4 });
        assert!(more.m_traj > base.m_traj && more.m_load < base.m_load);
        // Straight ahead: no lateral offset, and the loads are the static ones shifted by a_x.
        let r = simulate(&model, &Manoeuvre { delta_deg: 0.0, ..FIG_7_4 });
        assert!(r.y.iter().all(|y| y.abs() < 1e-12) && r.metrics().m_traj.abs() < 1e-9);
        let p = &model.params;
        // (6.22) at a_x = -1 m/s^2, V = omega_z = 0.
        let rear = 0.5 * (p.fz_r0() - p.k_zx);
        assert!((r.metrics().m_load - rear).abs() < 1e-6);
        // Travelled distance U0 t + a_x t^2 / 2 along x.
        assert!((r.x.last().unwrap() - (16.0 * 2.0 - 0.5 * 4.0)).abs() < 1e-9);
        // Hard steering at speed lifts a wheel: unsafe.
        assert!(!metrics(&model, &Manoeuvre { u0: 25.0, ax: 0.0, delta_deg: 8.0 }).safe);
    }
}

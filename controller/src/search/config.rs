//! The algorithm parameters of Table B.1 and the ones the thesis leaves out.

use crate::characterize::Limits;
use anyhow::{ensure, Result};
use serde::Serialize;

/// Settings of the exhaustive-search MPC (Table B.1 plus the unstated ones).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SearchConfig {
    /// Constant speed U_0 of the prediction [m/s].
    pub speed: f64,
    /// Intervals over the prediction horizon, n_p (Table 3.2: 4).
    pub np: usize,
    /// Levels in the steering pool, n_s (Table 3.2: 5); odd so that the pool holds 0 (B.14).
    pub ns: usize,
    /// Prediction horizon T_p [s].
    pub tp: f64,
    /// Execution horizon T_e [s] (Table 3.2: 0.5).
    pub te: f64,
    /// Step of the predictions and of the commands [s] (the plant's communication step).
    pub dt: f64,
    /// Steering-rate limit gamma_max of the ramps between levels [rad/s] (B.6): 10 deg/s,
    /// the rate the repository's extreme trajectories and characterisation use.
    pub gamma_max: f64,
    /// Weight w_cf of the steering variation d (B.8, B.15) [m per degree]: 1 m/deg.
    pub w_cf: f64,
    /// Steering limit delta~_max(U_0) (B.13) [rad], the pool's extremes.
    pub delta_max: f64,
    /// Safety margin l_SM around the LIDAR points [m] (B.12).
    pub safety_margin: f64,
    /// A predicted tire load below this drops the branch (models that predict wheel loads:
    /// the 14-DoF one) [N]; 0 is lift-off itself.
    pub min_predicted_load: f64,
    /// Points predicted within this distance of the LIDAR range are judged at the range less
    /// this distance [m]: at U_0 T_p = R_LIDAR (B.16) the straight branch ends on the
    /// sensor's range arc, which the polygon only approximates by chords.
    pub range_slack: f64,
    /// A branch whose path comes this close to the target [m] costs its least distance to
    /// it instead of its end point's (B.9): the run ends at the target, whatever the rest
    /// of the branch does. 5 m, the acceptance box's half-width.
    pub target_radius: f64,
    /// Worker threads (each with its own predictor); 0: the available parallelism.
    pub threads: usize,
    /// Wall-time budget of one search [s]: when it runs out, the search stops and the step
    /// uses the best complete leaf found so far (the previous step's leaf is visited first),
    /// or falls back as with no surviving leaf. `None` (the default): every search runs to
    /// its end, exact and the same on any machine; with a budget the result depends on the
    /// machine's speed and load.
    pub budget: Option<f64>,
    /// Branch-and-bound: skip a subtree whose lower bound on J is above the best complete
    /// leaf's J found so far. Exact (the same best leaf as the full search) as long as no
    /// predicted front-centre step is longer than `reach_factor` U_0 dt; on by default.
    pub prune: bool,
    /// The bound's assumption on the predicted front centre's speed, as a multiple of U_0:
    /// over the rest of the horizon the front centre travels at most `reach_factor` U_0 per
    /// unit time. Checked on every simulated step (a search that sees a faster step is run
    /// again without pruning).
    pub reach_factor: f64,
}

impl SearchConfig {
    /// Table 3.2 / 3.3 settings at `speed` with LIDAR range `range`: n_p = 4, n_s = 5,
    /// T_e = 0.5 s and T_p = R_LIDAR / U_0, the longest horizon (B.16) allows; with the
    /// tables' ranges that is 6.48 s at 20 m/s and 9.19 s at 30 m/s, each T_p,min + T_e
    /// (B.17). (Table 3.2 prints 6.98 s at 20 m/s, which would break B.16: 20 x 6.98 >
    /// 129.6 m.)
    pub fn new(speed: f64, range: f64, safety_margin: f64, limits: &Limits) -> Self {
        Self {
            speed,
            np: 4,
            ns: 5,
            // Rounded down to the 0.01 s step (with a hair for 129.6 / 20 = 6.4799...).
            tp: ((range / speed) / 0.01 + 1e-6).floor() * 0.01,
            te: 0.5,
            dt: 0.01,
            gamma_max: 10f64.to_radians(),
            w_cf: 1.0,
            delta_max: limits.delta_max(speed),
            safety_margin,
            min_predicted_load: 0.0,
            range_slack: 0.5,
            target_radius: 5.0,
            threads: 0,
            budget: None,
            prune: true,
            reach_factor: 1.05,
        }
    }

    /// The steering pool (B.14): n_s levels evenly spaced over [-delta_max, delta_max].
    pub fn pool(&self) -> Vec<f64> {
        let n = self.ns.max(2);
        (0..n).map(|i| self.delta_max * (2.0 * i as f64 / (n - 1) as f64 - 1.0)).collect()
    }

    /// Prediction steps per interval, T_p / (n_p dt) rounded.
    pub fn steps_per_interval(&self) -> usize {
        ((self.tp / self.np as f64 / self.dt).round() as usize).max(1)
    }

    /// Refuse settings the search cannot run with.
    pub fn validate(&self) -> Result<()> {
        ensure!(self.np >= 1 && self.np <= 8, "n_p = {} must be in 1..=8", self.np);
        ensure!(self.ns >= 2 && self.ns <= 15, "n_s = {} must be in 2..=15", self.ns);
        ensure!(
            (self.ns as f64).powi(self.np as i32) <= 1e6,
            "n_s^n_p = {}^{} leaves is more than the search's 10^6",
            self.ns,
            self.np
        );
        ensure!(self.dt > 0.0 && self.dt <= 0.1, "prediction step {} s must be in (0, 0.1]", self.dt);
        ensure!(self.tp >= self.dt * self.np as f64, "T_p = {} s is shorter than n_p steps", self.tp);
        ensure!(self.te >= self.dt && self.te <= self.tp, "T_e = {} s must be in [dt, T_p = {} s]", self.te, self.tp);
        ensure!(self.gamma_max > 0.0, "the steering-rate limit must be positive");
        ensure!(self.w_cf >= 0.0, "w_cf = {} must not be negative", self.w_cf);
        ensure!(self.delta_max > 0.0 && self.delta_max < 0.7, "delta_max = {} rad is out of range", self.delta_max);
        ensure!(self.safety_margin >= 0.0, "l_SM = {} m must not be negative", self.safety_margin);
        if let Some(b) = self.budget {
            ensure!(b > 0.0 && b.is_finite(), "the search budget {b} s must be positive and finite");
        }
        ensure!(
            self.reach_factor >= 1.0 && self.reach_factor.is_finite(),
            "the reach factor {} must be at least 1 (the front centre moves at U_0 or faster)",
            self.reach_factor
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_settings_give_the_horizons_of_b16_and_the_even_pool_of_b14() {
        let limits = Limits::default_hmmwv();
        // MAP A/B: Table 3.2's R_LIDAR at 20 m/s; U_0 T_p <= R_LIDAR (B.16) with equality.
        let a = SearchConfig::new(20.0, 129.6, 3.0, &limits);
        assert!((a.tp - 6.48).abs() < 1e-9, "{}", a.tp);
        assert!(20.0 * a.tp <= 129.6 + 1e-9);
        assert_eq!((a.np, a.ns, a.steps_per_interval()), (4, 5, 162));
        let d = limits.delta_max(20.0);
        let pool = a.pool();
        let expect = [-d, -0.5 * d, 0.0, 0.5 * d, d];
        assert!(pool.iter().zip(expect).all(|(p, e)| (p - e).abs() < 1e-15), "{pool:?}");
        assert!(a.validate().is_ok());
        // MAP C: 323.4 m at 30 m/s gives 10.78 s.
        let c = SearchConfig::new(30.0, 323.4, 3.0, &limits);
        assert!((c.tp - 10.78).abs() < 1e-9, "{}", c.tp);
        assert!(30.0 * c.tp <= 323.4 + 1e-9);
        // Out-of-range settings are refused with a message, not a panic.
        let bad = SearchConfig { ns: 1, ..a.clone() };
        assert!(bad.validate().unwrap_err().to_string().contains("n_s"));
        let bad = SearchConfig { te: 10.0, ..a };
        assert!(bad.validate().unwrap_err().to_string().contains("T_e"));
    }
}

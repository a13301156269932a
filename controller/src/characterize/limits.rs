//! The vehicle limits file: what the MPC knows of the plant, derived offline by
//! `agv characterize` (TOML, documented field by field). The controller loads the committed
//! `controller/limits/hmmwv.toml` by default.

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The committed limits of the default plant.
pub const DEFAULT_LIMITS_TOML: &str = include_str!("../../limits/hmmwv.toml");

/// Vehicle limits from a characterisation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Where the numbers come from.
    pub source: Source,
    /// The steering limit delta_max(U) of eq. 5.11 (Fig. 5.2, Table 5.2).
    pub steering_limit: SteeringLimit,
    /// The acceleration limits of eqs 6.17-6.18 (Fig. 6.2) and the top speed (Fig. 6.1).
    pub acceleration: Acceleration,
    /// Static axle loads and load-transfer coefficients of eqs 6.20-6.26 (Fig. 6.3-6.4).
    pub load_transfer: LoadTransfer,
    /// Minimum prediction time and detection range (Fig. 5.13).
    pub prediction: Prediction,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Source {
    /// GUID of the characterised FMU.
    pub fmu_guid: String,
    /// Model name of the FMU.
    pub model_name: String,
    /// The command that produced the file.
    pub command: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SteeringLimit {
    /// Minimum tire vertical load that defines the limit [N].
    pub min_tire_load: f64,
    /// Steering rate of the ramp to the angle [deg/s].
    pub ramp_rate_deg_s: f64,
    /// Speeds [m/s].
    pub speeds: Vec<f64>,
    /// delta_max at each speed [deg] (road wheel), in torque mode (the wheel-torque speed hold).
    pub delta_max_deg: Vec<f64>,
    /// delta_max at each speed [deg] in pedal mode: throttle and brake through the powertrain
    /// from the PI speed controller of Fig. 6.8, which holds the speed less tightly in the turn
    /// than the wheel-torque hold. Absent in files written before it was measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pedal_delta_max_deg: Option<Vec<f64>>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Acceleration {
    /// a_x,max(U) = c1 U^3 + c2 U^2 + c3 U + c4 [m/s^2], eq. 6.17: [c1, c2, c3, c4].
    pub a_max_coeffs: [f64; 4],
    /// a_x,min(U) = c5 U^3 + c6 U^2 + c7 U + c8 [m/s^2], eq. 6.18: [c5, c6, c7, c8].
    pub a_min_coeffs: [f64; 4],
    /// Speed range of the fit of a_x,max [m/s].
    pub a_max_range: [f64; 2],
    /// Speed range of the fit of a_x,min [m/s].
    pub a_min_range: [f64; 2],
    /// Top speed under full throttle [m/s].
    pub top_speed: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadTransfer {
    /// Static front and rear axle loads F_z,f0 and F_z,r0 [N].
    pub fz_f0: f64,
    pub fz_r0: f64,
    /// Longitudinal load transfer coefficient K_zx [N/(m/s^2)], eq. 6.24.
    pub k_zx: f64,
    /// Front and rear lateral load transfer coefficients [N/(m/s^2)], eqs 6.25-6.26.
    pub k_zyf: f64,
    pub k_zyr: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// Speeds [m/s].
    pub speeds: Vec<f64>,
    /// Time of the 90 deg turn at the steering limit: the minimum prediction time [s].
    pub t_min: Vec<f64>,
    /// U T_min (eq. 5.27): the minimum detection range [m].
    pub r_min: Vec<f64>,
}

/// Piecewise-linear interpolation of a table with increasing `xs`, held constant outside it.
pub fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x <= xs[0] {
        return ys[0];
    }
    for i in 1..xs.len() {
        if x <= xs[i] {
            let w = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
            return ys[i - 1] + w * (ys[i] - ys[i - 1]);
        }
    }
    ys[ys.len() - 1]
}

impl Limits {
    /// The committed limits of the default plant FMU.
    pub fn default_hmmwv() -> Self {
        Self::hmmwv().clone()
    }

    /// The committed limits of the default plant FMU, parsed once.
    pub fn hmmwv() -> &'static Self {
        static LIMITS: std::sync::OnceLock<Limits> = std::sync::OnceLock::new();
        LIMITS.get_or_init(|| Self::from_toml(DEFAULT_LIMITS_TOML).expect("the committed limits file parses"))
    }

    /// Parse and check a limits file's text.
    pub fn from_toml(text: &str) -> Result<Self> {
        let l: Limits = toml::from_str(text).context("malformed limits file")?;
        l.check()?;
        Ok(l)
    }

    /// Read a limits file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::from_toml(&text).with_context(|| format!("in {}", path.display()))
    }

    /// The file's text.
    pub fn to_toml(&self) -> String {
        let body = toml::to_string(self).expect("limits serialise");
        format!(
            "# Vehicle limits of the plant FMU, derived by `agv characterize` (thesis Sec. 5.2.3, 6.2.2,\n\
             # 6.2.4 and Fig. 5.13). Units: m/s, deg, m/s^2, N, N/(m/s^2), s, m. Regenerate with\n\
             # `{}`; a test checks that this file equals a fresh characterisation.\n\n{body}",
            self.source.command
        )
    }

    fn check(&self) -> Result<()> {
        let s = &self.steering_limit;
        if s.speeds.len() < 2 || s.speeds.len() != s.delta_max_deg.len() || s.speeds.windows(2).any(|w| w[1] <= w[0]) {
            bail!("steering_limit: speeds must increase and match delta_max_deg");
        }
        if s.pedal_delta_max_deg.as_ref().is_some_and(|d| d.len() != s.speeds.len()) {
            bail!("steering_limit: pedal_delta_max_deg must match speeds");
        }
        let p = &self.prediction;
        if p.speeds.len() != p.t_min.len() || p.speeds.len() != p.r_min.len() {
            bail!("prediction: speeds, t_min and r_min must have the same length");
        }
        Ok(())
    }

    /// These limits as the plant driven in `mode` sees them: in pedal mode the steering limit
    /// is the pedal-mode table where the file has one. Every run calls this once, so
    /// [`Self::delta_max`] is the limit of the run's low-level mode.
    pub fn for_low_level(&self, mode: crate::sim::closed_loop::LowLevel) -> Limits {
        let mut l = self.clone();
        if mode == crate::sim::closed_loop::LowLevel::Pedal {
            if let Some(d) = &self.steering_limit.pedal_delta_max_deg {
                l.steering_limit.delta_max_deg = d.clone();
            }
        }
        l
    }

    /// delta_max(U) [rad], interpolated linearly in speed (held outside the table).
    pub fn delta_max(&self, u: f64) -> f64 {
        interp(&self.steering_limit.speeds, &self.steering_limit.delta_max_deg, u).to_radians()
    }

    /// a_x,max(U) [m/s^2], eq. 6.17.
    pub fn a_max(&self, u: f64) -> f64 {
        super::fit::polyval(&self.acceleration.a_max_coeffs, u)
    }

    /// a_x,min(U) [m/s^2], eq. 6.18.
    pub fn a_min(&self, u: f64) -> f64 {
        super::fit::polyval(&self.acceleration.a_min_coeffs, u)
    }
}

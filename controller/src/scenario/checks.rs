//! The valid range of every run setting, one check per setting, shared by the scenario loader
//! (file keys such as `start.speed`) and the CLI (flags such as `--speed`): the caller passes
//! the name the user wrote, so the error names it, the value and the valid range with its reason.
//!
//! The limits (README, "Limits of the settings"):
//! - speed U_0 in [5, 40] m/s: the constant-speed controller is the high-speed one (the
//!   thesis drives 5-30 m/s); T_p,max = R_LIDAR / U_0 (5.27) grows without bound as U_0 -> 0,
//!   and with it the plan, sampled every 0.05 s;
//! - LIDAR range R_LIDAR in [20, 500] m: a real planar LIDAR sees a few hundred metres; the
//!   range sets T_p,max (5.27) and the length of every plan; below 20 m the safety margin
//!   leaves too little of the scan to plan in;
//! - every coordinate within 10 km of the origin, the target at most 5 km from the start;
//! - time limit in (0, 3600] s of simulated time (the run keeps every 0.01 s sample in memory).

use anyhow::{bail, Result};

/// Constant speed U_0 [m/s]: the lowest and highest accepted.
pub const SPEED: (f64, f64) = (5.0, 40.0);
/// LIDAR range R_LIDAR [m]: the lowest and highest accepted.
pub const LIDAR_RANGE: (f64, f64) = (20.0, 500.0);
/// Largest |x| or |y| of any point of a scenario [m].
pub const COORDINATE_MAX: f64 = 10_000.0;
/// Largest distance from the start to the target [m].
pub const TARGET_DISTANCE_MAX: f64 = 5_000.0;
/// Largest time limit of a run [s] (simulated time).
pub const TIME_LIMIT_MAX: f64 = 3_600.0;
/// Maximum prediction horizon T_p,max [s]: the lowest and highest accepted (the highest is
/// the default R_LIDAR / U_0 (5.27) at the extremes above: 500 m / 5 m/s).
pub const HORIZON_MAX: (f64, f64) = (0.5, 100.0);
/// Shortest execution horizon T_e [s]: the plant's communication step.
pub const EXECUTION_MIN: f64 = 0.01;

/// `v` as the user would write it: plain, or in exponent notation when very large or small.
pub fn show(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e7).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `v` in [lo, hi] (NaN fails), else an error naming the setting, the range and why.
fn within(v: f64, (lo, hi): (f64, f64), name: &str, unit: &str, why: &str) -> Result<f64> {
    if !(lo..=hi).contains(&v) {
        bail!("{name} {}: must be in [{lo}, {hi}] {unit} ({why})", show(v));
    }
    Ok(v)
}

/// Speed bounds U_min, U_max of the variable-speed controller [m/s] (Table 6.1).
pub const VARIABLE_SPEED: (f64, f64) = (5.0, 29.0);

/// A speed the variable-speed controller plans with (start speed, U_threshold) [m/s].
pub fn variable_speed(v: f64, name: &str) -> Result<f64> {
    within(
        v,
        VARIABLE_SPEED,
        name,
        "m/s",
        "the variable-speed controller's speed bounds U_min, U_max of Table 6.1; 29 m/s is \
         about the plant's top speed under full throttle",
    )
}

/// Constant speed U_0 [m/s].
pub fn speed(v: f64, name: &str) -> Result<f64> {
    within(
        v,
        SPEED,
        name,
        "m/s",
        "the constant-speed controller's range: the thesis drives 5-30 m/s, and the horizon \
         T_p,max = R_LIDAR / U_0 grows without bound as the speed goes to 0",
    )
}

/// LIDAR range R_LIDAR [m].
pub fn lidar_range(v: f64, name: &str) -> Result<f64> {
    within(
        v,
        LIDAR_RANGE,
        name,
        "m",
        "a real planar LIDAR sees a few hundred metres, and the range sets the horizon \
         T_p,max = R_LIDAR / U_0 and the length of every plan; below 20 m the safety margin \
         leaves too little of the scan to plan in",
    )
}

/// A coordinate of the start, the target, an obstacle vertex or a scan pose [m].
pub fn coordinate(v: f64, name: &str) -> Result<f64> {
    within(v, (-COORDINATE_MAX, COORDINATE_MAX), name, "m", "a field of at most 20 km x 20 km")
}

/// Distance from the start to the target [m].
pub fn target_distance(d: f64) -> Result<f64> {
    if d.is_nan() || d > TARGET_DISTANCE_MAX {
        bail!(
            "the target is {} m from the start: at most {TARGET_DISTANCE_MAX} m (the run's time limit \
             and memory grow with the distance)",
            show(d)
        );
    }
    Ok(d)
}

/// An angle in degrees (headings): finite.
pub fn angle_deg(v: f64, name: &str) -> Result<f64> {
    if !v.is_finite() {
        bail!("{name} {}: must be a finite angle in degrees", show(v));
    }
    Ok(v)
}

/// Time limit of a run [s].
pub fn time_limit(v: f64, name: &str) -> Result<f64> {
    if !(v > 0.0 && v <= TIME_LIMIT_MAX) {
        bail!(
            "{name} {}: must be in (0, {TIME_LIMIT_MAX}] s of simulated time (the run keeps every 0.01 s \
             sample in memory)",
            show(v)
        );
    }
    Ok(v)
}

/// Maximum prediction horizon T_p,max [s].
pub fn horizon_max(v: f64, name: &str) -> Result<f64> {
    within(v, HORIZON_MAX, name, "s", "at least ten 0.05 s command samples; at most R_LIDAR / U_0 at 500 m and 5 m/s")
}

/// Minimum prediction horizon T_p,min [s] (5.8), given T_p,max.
pub fn horizon_min(v: f64, horizon_max: f64, name: &str) -> Result<f64> {
    if !(v > 0.0 && v <= horizon_max) {
        bail!("{name} {}: must be in (0, T_p,max = {horizon_max:.3}] s", show(v));
    }
    Ok(v)
}

/// Execution horizon T_e [s], given T_p,max.
pub fn execution(v: f64, horizon_max: f64, name: &str) -> Result<f64> {
    if !(v >= EXECUTION_MIN && v <= horizon_max) {
        bail!(
            "{name} {}: must be in [{EXECUTION_MIN}, T_p,max = {horizon_max:.3}] s (at least one plant step, \
             at most the plan)",
            show(v)
        );
    }
    Ok(v)
}

/// Half-width of the terminal box the OCPs plan into [m], inside the acceptance box `sigma`.
pub fn target_box(v: f64, sigma: f64, name: &str) -> Result<f64> {
    if !(v > 0.0 && v <= sigma) {
        bail!("{name} {}: must be in (0, {sigma}] m, inside the acceptance box sigma = {sigma} m", show(v));
    }
    Ok(v)
}

/// Wall-time budget of one OCP solve [s]; `inf` lifts it (deterministic runs).
pub fn solve_budget(v: f64, name: &str) -> Result<f64> {
    if v.is_nan() || v <= 0.0 {
        bail!("{name} {}: must be a positive number of seconds (inf: no budget)", show(v));
    }
    Ok(v)
}

/// A finite, non-negative quantity (weights, tolerances, margins, noise).
pub fn non_negative(v: f64, name: &str, unit: &str) -> Result<f64> {
    if !(v.is_finite() && v >= 0.0) {
        bail!(
            "{name} {}: must be a finite number >= 0{}",
            show(v),
            if unit.is_empty() { String::new() } else { format!(" {unit}") }
        );
    }
    Ok(v)
}

/// A finite, positive quantity.
pub fn positive(v: f64, name: &str, unit: &str) -> Result<f64> {
    if !(v.is_finite() && v > 0.0) {
        bail!(
            "{name} {}: must be a finite number > 0{}",
            show(v),
            if unit.is_empty() { String::new() } else { format!(" {unit}") }
        );
    }
    Ok(v)
}

/// Safety margin l_SM [m]: non-negative and below half the LIDAR range (the margin is taken
/// off every side of the scan; a wider one leaves nothing to plan in).
pub fn safety_margin(v: f64, lidar_range: f64, name: &str) -> Result<f64> {
    non_negative(v, name, "m")?;
    if v.is_nan() || v >= 0.5 * lidar_range {
        bail!(
            "{name} {v}: must be below half the LIDAR range ({} m): nothing of the scan is left to plan in",
            0.5 * lidar_range
        );
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_refuse_nan_inf_zero_negative_and_out_of_range_with_the_range() {
        for v in [f64::NAN, f64::INFINITY, -10.0, 0.0, 1e-300, 4.99, 40.01] {
            let e = speed(v, "--speed").expect_err("refused").to_string();
            assert!(e.starts_with("--speed ") && e.contains("[5, 40] m/s"), "{e}");
        }
        assert_eq!(speed(5.0, "s").unwrap(), 5.0);
        assert_eq!(speed(40.0, "s").unwrap(), 40.0);
        for v in [f64::NAN, f64::INFINITY, -10.0, 0.0, 19.9, 500.1, 1e6, 1e9] {
            let e = lidar_range(v, "lidar.range").expect_err("refused").to_string();
            assert!(e.contains("[20, 500] m"), "{e}");
        }
        assert!(lidar_range(500.0, "r").is_ok() && lidar_range(20.0, "r").is_ok());
        for v in [f64::NAN, f64::INFINITY, 0.0, -1.0, 3600.5, 2e14] {
            assert!(time_limit(v, "--time-limit").unwrap_err().to_string().contains("(0, 3600] s"));
        }
        assert!(time_limit(3600.0, "t").is_ok() && time_limit(0.01, "t").is_ok());
        for v in [f64::NAN, 0.0, -1.0, 5.01, 50.0, f64::INFINITY] {
            assert!(target_box(v, 5.0, "--target-box").unwrap_err().to_string().contains("sigma = 5 m"));
        }
        assert!(target_box(5.0, 5.0, "b").is_ok() && target_box(2.5, 5.0, "b").is_ok());
        assert!(execution(f64::INFINITY, 5.0, "--execution").is_err() && execution(0.3, 5.0, "e").is_ok());
        assert!(horizon_max(1e-300, "h").is_err() && horizon_max(3.0, "h").is_ok());
        assert!(horizon_min(f64::NAN, 3.0, "h").is_err() && horizon_min(3.1, 3.0, "h").is_err());
        assert!(solve_budget(f64::NAN, "b").is_err() && solve_budget(0.0, "b").is_err());
        assert!(solve_budget(f64::INFINITY, "b").is_ok());
        assert!(non_negative(f64::NAN, "w", "").is_err() && non_negative(-1e-9, "w", "").is_err());
        assert!(positive(0.0, "w", "m").is_err() && positive(1.0, "w", "m").is_ok());
        assert!(coordinate(1e15, "target.y").unwrap_err().to_string().contains("10000"));
        assert!(target_distance(1e15).unwrap_err().to_string().contains("at most 5000 m"));
        assert!(target_distance(f64::NAN).is_err() && target_distance(450.0).is_ok());
        assert!(safety_margin(60.0, 100.0, "m").is_err() && safety_margin(3.0, 100.0, "m").is_ok());
        assert!(angle_deg(f64::NAN, "psi").is_err() && angle_deg(-90.0, "psi").is_ok());
    }
}

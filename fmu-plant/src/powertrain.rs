//! Diesel powertrain, eqs 2.20-2.26: engine map with fuel controller (turbo lag, idle
//! cut-off and governor), flywheel, three-element torque converter, 4-speed automatic with
//! shift logic, compliant driveshaft with gear efficiency and churning loss, differential.
//!
//! Continuous states: engine speed, turbine speed, lagged fuel command, driveshaft twist.
//! Discrete states: the gear and the time since the last shift.

use crate::params::Params;

/// Full-load engine torque map, CHR (rpm -> N m), extended above 2500 rpm to the
/// governor band where the fuel controller cuts the fuel anyway.
const ENGINE_MAP_RPM: [f64; 12] =
    [0.0, 800.0, 1000.0, 1200.0, 1400.0, 1600.0, 1800.0, 2000.0, 2200.0, 2400.0, 2500.0, 3000.0];
const ENGINE_MAP_NM: [f64; 12] = [300.0, 382.0, 579.0, 706.0, 774.0, 793.0, 774.0, 728.0, 664.0, 593.0, 558.0, 450.0];
/// Speed ratios of the capacity-factor curve (values are parameters `tc_K_*`).
const TC_K_SR: [f64; 6] = [0.0, 0.25, 0.5, 0.75, 0.9, 1.0];
/// Torque-converter torque ratio alpha(w_r), CHR (coupling region 1.0 above w_r = 1).
const TC_TR_SR: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];
const TC_TR: [f64; 5] = [2.0, 1.8, 1.5, 1.15, 1.0];

/// Piecewise-linear interpolation, held constant outside the table.
pub fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x <= xs[0] {
        return ys[0];
    }
    for i in 1..xs.len() {
        if x <= xs[i] {
            let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
            return ys[i - 1] + t * (ys[i] - ys[i - 1]);
        }
    }
    ys[ys.len() - 1]
}

/// Continuous powertrain states.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PowertrainState {
    /// Engine (= pump) speed [rad/s].
    pub omega_engine: f64,
    /// Turbine speed [rad/s].
    pub omega_turbine: f64,
    /// Fuel command after the turbo lag [0..1].
    pub fuel: f64,
    /// Driveshaft twist [rad].
    pub shaft_twist: f64,
}

/// What the powertrain delivers at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PowertrainOutput {
    /// Total driving torque at the wheels, tau_driving of eq. 2.25 [N m].
    pub tau_driving: f64,
    pub tau_engine: f64,
    pub tau_pump: f64,
    pub tau_turbine: f64,
}

/// Fuel command of the fuel controller before the turbo lag: the driver's throttle, raised
/// by the idle controller's linear cut-off below idle speed and cut by the governor.
pub fn fuel_command(p: &Params, throttle: f64, omega_engine: f64) -> f64 {
    let idle = idle_argument(p, omega_engine).clamp(0.0, 1.0) * 0.25;
    let demand = throttle.clamp(0.0, 1.0).max(idle);
    let gov = ((p.omega_gov_end - omega_engine) / (p.omega_gov_end - p.omega_gov_start)).clamp(0.0, 1.0);
    demand * gov
}

/// The idle controller's linear cut-off before its clamp to [0, 1]: 0 at idle speed plus half
/// the band, 1 at idle speed minus half the band.
pub fn idle_argument(p: &Params, omega_engine: f64) -> f64 {
    (p.omega_idle - omega_engine) / p.omega_idle_band + 0.5
}

/// Engine torque from the map: fuel times full-load torque minus friction [N m].
pub fn engine_torque(p: &Params, fuel: f64, omega_engine: f64) -> f64 {
    let rpm = omega_engine * 30.0 / std::f64::consts::PI;
    let full = p.engine_torque_scale * interp(&ENGINE_MAP_RPM, &ENGINE_MAP_NM, rpm);
    fuel.clamp(0.0, 1.0) * full - (p.engine_friction_0 + p.engine_friction_1 * omega_engine.max(0.0))
}

fn tc_k(p: &Params) -> [f64; 6] {
    [p.tc_K_0, p.tc_K_025, p.tc_K_05, p.tc_K_075, p.tc_K_09, p.tc_K_1]
}

/// Width in speed ratio of the blend from the driving branch's torque at the coupling point
/// into the overrun branch (see [`torque_converter`]).
pub const TC_BLEND: f64 = 0.01;

/// Pump and turbine torques of the torque converter, eqs 2.21-2.23. Returns
/// (tau_pump, tau_turbine). Above w_r = 1 the converter runs as a fluid coupling in reverse
/// (engine braking) with the coupling-point capacity factor.
///
/// Eq. 2.21's sign(1 - w_r) makes the torque jump at w_r = 1 from the driving branch's
/// (omega_p / K_1)^2 to the overrun branch's 0; over w_r in (1, 1 + TC_BLEND] the torque
/// passes linearly from the one to the other instead, so the right-hand side is continuous
/// and the brief sliding on w_r = 1 of a braked coast becomes a boundary layer.
pub fn torque_converter(p: &Params, omega_pump: f64, omega_turbine: f64) -> (f64, f64) {
    let wp = omega_pump.max(1e-3);
    let wr = (omega_turbine / wp).max(0.0); // eq. 2.23
    if wr <= 1.0 {
        let k = interp(&TC_K_SR, &tc_k(p), wr);
        let tp = (wp / k).powi(2); // eq. 2.21, sign(1 - w_r) = +1
        (tp, interp(&TC_TR_SR, &TC_TR, wr) * tp) // eq. 2.22
    } else {
        // Overrun: the turbine drives the pump. Capacity referred to the turbine, with a
        // smooth onset from w_r = 1 (the capacity factor there is 35).
        let k = p.tc_K_1;
        let slip = omega_turbine - wp;
        let over = -(slip * (omega_turbine / k).powi(2) / (slip + 0.05 * omega_turbine + 1e-6)).max(0.0);
        // The blend from the driving branch at w_r = 1 (torque ratio 1 there, eq. 2.22).
        let lambda = ((wr - 1.0) / TC_BLEND).min(1.0);
        let tp = (1.0 - lambda) * (wp / k).powi(2) + lambda * over;
        (tp, tp)
    }
}

/// Transmission output speed the shift logic watches [rad/s].
pub fn shaft_speed(p: &Params, omega_wheel_mean: f64) -> f64 {
    omega_wheel_mean * p.r_differential // eq. 2.26
}

/// Shaft speed above which gear `n` (1..3) shifts up, interpolated in the throttle.
pub fn upshift_speed(p: &Params, n: i32, throttle: f64) -> f64 {
    let th = throttle.clamp(0.0, 1.0);
    let (lo, hi) = match n {
        1 => (p.shift_up_1_lo, p.shift_up_1_hi),
        2 => (p.shift_up_2_lo, p.shift_up_2_hi),
        _ => (p.shift_up_3_lo, p.shift_up_3_hi),
    };
    lo + th * (hi - lo)
}

/// Shift logic on shaft speed and throttle with hysteresis: the gear to use next, given the
/// present `gear`, shaft speed and throttle.
pub fn shift_logic(p: &Params, gear: i32, omega_shaft: f64, throttle: f64) -> i32 {
    let up = |n: i32| upshift_speed(p, n, throttle);
    if gear < 4 && omega_shaft > up(gear) {
        gear + 1
    } else if gear > 1 && omega_shaft < up(gear - 1) - p.shift_hysteresis {
        gear - 1
    } else {
        gear
    }
}

/// The gear the shift logic settles in at `omega_shaft` and `throttle`, from first gear.
pub fn settled_gear(p: &Params, omega_shaft: f64, throttle: f64) -> i32 {
    let mut g = 1;
    loop {
        let n = shift_logic(p, g, omega_shaft, throttle);
        if n <= g {
            return g;
        }
        g = n;
    }
}

/// Time derivatives of the powertrain states and its output, for `throttle`, the mean
/// wheel speed and the gear.
pub fn derivatives(
    p: &Params,
    s: &PowertrainState,
    throttle: f64,
    omega_wheel_mean: f64,
    gear: i32,
) -> (PowertrainState, PowertrainOutput) {
    let fuel_cmd = fuel_command(p, throttle, s.omega_engine);
    let tau_engine = engine_torque(p, s.fuel, s.omega_engine);
    let (tau_pump, tau_turbine) = torque_converter(p, s.omega_engine, s.omega_turbine);
    let ratio = p.gear_ratio(gear);
    let omega_out = s.omega_turbine / ratio;
    let omega_shaft = shaft_speed(p, omega_wheel_mean); // eq. 2.26
    let twist_rate = omega_out - omega_shaft;
    let tau_shaft = p.k_shaft * s.shaft_twist + p.b_shaft * twist_rate;
    // Gear efficiency scales the torque multiplication; losses always oppose the flow.
    let load_at_turbine =
        if tau_shaft >= 0.0 { tau_shaft / (ratio * p.gear_efficiency) } else { tau_shaft * p.gear_efficiency / ratio }
            + p.churning_loss * s.omega_turbine;
    let e_diff = if tau_shaft >= 0.0 { p.e_differential } else { 1.0 / p.e_differential };
    let tau_driving = tau_shaft * p.r_differential * e_diff; // eq. 2.25
    let d = PowertrainState {
        omega_engine: (tau_engine - tau_pump) / p.I_engine, // eq. 2.20
        omega_turbine: (tau_turbine - load_at_turbine) / p.I_turbine, // eq. 2.24
        fuel: (fuel_cmd - s.fuel) / p.tau_turbo,
        shaft_twist: twist_rate,
    };
    (d, PowertrainOutput { tau_driving, tau_engine, tau_pump, tau_turbine })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stall_torque_ratio_and_coupling() {
        let p = Params::default();
        let (tp, tt) = torque_converter(&p, 150.0, 0.0);
        assert!((tp - (150.0f64 / p.tc_K_0).powi(2)).abs() < 1e-9 && (tt / tp - 2.0).abs() < 1e-12);
        let (tp1, tt1) = torque_converter(&p, 150.0, 150.0);
        assert!((tp1 - (150.0f64 / p.tc_K_1).powi(2)).abs() < 1e-9 && (tt1 - tp1).abs() < 1e-12);
        let (tpo, _) = torque_converter(&p, 150.0, 160.0);
        assert!(tpo < 0.0, "overrun brakes the turbine");
    }

    #[test]
    fn converter_torque_is_continuous_through_the_coupling_point() {
        let p = Params::default();
        let wp = 176.0;
        let coupling = (wp / p.tc_K_1).powi(2);
        for wr in [1.0, 1.0 + TC_BLEND] {
            let (below, above) = (torque_converter(&p, wp, wp * wr - 1e-9), torque_converter(&p, wp, wp * wr + 1e-9));
            assert!((below.0 - above.0).abs() < 1e-6 && (below.1 - above.1).abs() < 1e-6, "jump at w_r = {wr}");
        }
        // Through the blend the torque falls steadily from the coupling torque to the overrun one.
        let over = torque_converter(&p, wp, wp * (1.0 + TC_BLEND)).0;
        let mut last = coupling;
        for i in 1..=10 {
            let t = torque_converter(&p, wp, wp * (1.0 + 0.1 * i as f64 * TC_BLEND));
            assert!(t.0 < last && t.0 >= over - 1e-12, "w_r = 1 + {} blend: {t:?}", 0.1 * i as f64);
            assert_eq!(t.0, t.1, "a fluid coupling above w_r = 1");
            last = t.0;
        }
        assert!(over < 0.0 && coupling > 20.0);
    }

    #[test]
    fn shift_logic_has_hysteresis_and_holds_third_at_full_throttle() {
        let p = Params::default();
        let w = |u: f64| u / p.R_t * p.r_differential;
        assert_eq!(settled_gear(&p, w(2.0), 1.0), 1);
        assert_eq!(settled_gear(&p, w(15.0), 1.0), 2);
        assert_eq!(settled_gear(&p, w(29.0), 1.0), 3);
        assert_eq!(settled_gear(&p, w(29.0), 0.0), 4);
        // just below the 1->2 upshift speed after an upshift: no immediate downshift
        let up = p.shift_up_1_hi;
        assert_eq!(shift_logic(&p, 2, up - 0.5 * p.shift_hysteresis, 1.0), 2);
        assert_eq!(shift_logic(&p, 2, up - 1.5 * p.shift_hysteresis, 1.0), 1);
    }

    #[test]
    fn idle_controller_and_governor() {
        let p = Params::default();
        assert!(fuel_command(&p, 0.0, 0.5 * p.omega_idle) > 0.0);
        assert_eq!(fuel_command(&p, 0.0, 2.0 * p.omega_idle), 0.0);
        assert_eq!(fuel_command(&p, 1.0, p.omega_gov_end + 1.0), 0.0);
        assert_eq!(fuel_command(&p, 1.0, 0.5 * (p.omega_gov_start + p.omega_idle)), 1.0);
    }
}

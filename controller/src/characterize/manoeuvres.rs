//! The manoeuvres of the characterisation, each driving the plant FMU through
//! [`PlantFmu`]: the lift-off map and steering limit (Sec. 5.2.3, Fig. 5.1-5.2), the
//! full-throttle / full-brake cycle (Sec. 6.2.2, Fig. 6.1-6.2), the load-transfer sweeps and
//! their check (Sec. 6.2.4, Fig. 6.3-6.5) and the 90 deg turns (Fig. 5.12-5.13).

use crate::control::speed_hold::SpeedHold;
use crate::fmu::Fmu;
use crate::sim::closed_loop::LowLevel;
use crate::sim::plant::{PlantConfig, PlantFmu, PlantInputs, PlantOutputs};
use anyhow::Result;

/// Communication step of every manoeuvre [s].
pub const DT: f64 = 0.01;

/// The steady straight run a lift-off manoeuvre starts from: the plant's saved state and, in
/// pedal mode, the PI speed controller settled on it.
pub struct LiftoffStart {
    pub state: (crate::fmu::FmuState, f64),
    pub mode: LowLevel,
    hold: SpeedHold,
}

/// The lift-off manoeuvre: the speed held by the low-level controller of the start's mode
/// (torque mode: the wheel-torque PI; pedal mode: the throttle/brake PI into the powertrain),
/// the steering ramped at `rate` [rad/s] from 0 to `delta` [rad] and then held for `hold`
/// seconds. Returns the minimum of the four tire loads over the run [N].
pub fn liftoff_run(
    plant: &mut PlantFmu,
    start: &LiftoffStart,
    u: f64,
    delta: f64,
    rate: f64,
    hold: f64,
) -> Result<f64> {
    plant.restore(&start.state)?;
    let mut hold_ctl = start.hold.clone();
    let n = ((delta / rate + hold) / DT).ceil() as usize;
    let mut min_load = f64::INFINITY;
    for k in 0..n {
        let t = k as f64 * DT;
        let o = *plant.outputs();
        let command = hold_ctl.update(u, o.u, DT);
        let steering_angle = (rate * t).min(delta);
        let inputs = match start.mode {
            LowLevel::Torque => PlantInputs { steering_angle, drive_torque: command, ..Default::default() },
            LowLevel::Pedal => {
                let (throttle, brake) = SpeedHold::pedals(command);
                PlantInputs { steering_angle, throttle, brake, ..Default::default() }
            }
        };
        let o = plant.step(&inputs, DT)?;
        min_load = min_load.min(o.fz.iter().copied().fold(f64::INFINITY, f64::min));
    }
    Ok(min_load)
}

/// A plant in torque mode at speed `u`, and its saved start state.
pub fn torque_mode_start(fmu: &Fmu, u: f64) -> Result<(PlantFmu, LiftoffStart)> {
    let mut p = PlantFmu::start(fmu, "characterize", &PlantConfig { initial_speed: u, ..Default::default() })?;
    let state = p.save()?;
    Ok((p, LiftoffStart { state, mode: LowLevel::Torque, hold: SpeedHold::torque_mode(u) }))
}

/// A plant in pedal mode driven straight at `u` for [`PEDAL_SETTLE`] seconds by the pedal PI,
/// so that the engine, gear and the PI's integral are in their steady state, and that state.
pub fn pedal_mode_start(fmu: &Fmu, u: f64) -> Result<(PlantFmu, LiftoffStart)> {
    let config = PlantConfig { initial_speed: u, use_powertrain: true, ..Default::default() };
    let mut p = PlantFmu::start(fmu, "characterize-pedal", &config)?;
    let mut hold = SpeedHold::pedal_mode();
    for _ in 0..(PEDAL_SETTLE / DT).round() as usize {
        let o = *p.outputs();
        let (throttle, brake) = SpeedHold::pedals(hold.update(u, o.u, DT));
        p.step(&PlantInputs { throttle, brake, ..Default::default() }, DT)?;
    }
    let state = p.save()?;
    Ok((p, LiftoffStart { state, mode: LowLevel::Pedal, hold }))
}

/// Straight driving before a pedal-mode lift-off manoeuvre [s].
pub const PEDAL_SETTLE: f64 = 20.0;

/// The steering angle [rad] at which the minimum tire load of [`liftoff_run`] falls to
/// `threshold` [N], between a safe angle `lo` and an unsafe angle `hi`, by bisection to
/// `tol` [rad].
#[allow(clippy::too_many_arguments)] // the manoeuvre's nine settings, each documented above
pub fn steering_limit(
    plant: &mut PlantFmu,
    start: &LiftoffStart,
    u: f64,
    mut lo: f64,
    mut hi: f64,
    threshold: f64,
    rate: f64,
    hold: f64,
    tol: f64,
) -> Result<f64> {
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if liftoff_run(plant, start, u, mid, rate, hold)? >= threshold {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// One sample of a recorded run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub inputs: PlantInputs,
    pub out: PlantOutputs,
}

/// Full throttle from rest until the speed settles (change below 0.02 m/s over 5 s, at most
/// `max_time`), then full brake until the truck stops (Fig. 6.1). Powertrain mode.
/// Returns the samples and the index where braking starts.
pub fn throttle_brake_cycle(fmu: &Fmu, max_time: f64) -> Result<(Vec<Sample>, usize)> {
    let mut p =
        PlantFmu::start(fmu, "characterize-accel", &PlantConfig { use_powertrain: true, ..Default::default() })?;
    let mut rec = Vec::new();
    let full = PlantInputs { throttle: 1.0, ..Default::default() };
    let window = (5.0 / DT) as usize;
    while p.time() < max_time {
        let o = *p.step(&full, DT)?;
        rec.push(Sample { t: p.time(), inputs: full, out: o });
        let n = rec.len();
        if n > window && p.time() > 20.0 && (rec[n - 1].out.u - rec[n - 1 - window].out.u).abs() < 0.02 {
            break;
        }
    }
    let brake_start = rec.len();
    let brake = PlantInputs { brake: 1.0, ..Default::default() };
    while p.outputs().u > 0.2 && p.time() < 2.0 * max_time {
        let o = *p.step(&brake, DT)?;
        rec.push(Sample { t: p.time(), inputs: brake, out: o });
    }
    Ok((rec, brake_start))
}

/// Straight runs at constant pedal for the longitudinal load transfer (Fig. 6.3): each
/// throttle level from rest for `duration` s, each brake level from `brake_speed` until the
/// truck is below 2 m/s. Returns (a_x, U, front axle load) samples every 0.1 s where
/// |a_x| > 0.05 m/s^2 and U > 2 m/s.
pub fn longitudinal_sweeps(fmu: &Fmu, levels: &[f64], duration: f64, brake_speed: f64) -> Result<Vec<(f64, f64, f64)>> {
    let mut pts = Vec::new();
    let keep = |o: &PlantOutputs, k: usize, pts: &mut Vec<(f64, f64, f64)>| {
        if k.is_multiple_of(10) && o.a_x.abs() > 0.05 && o.u > 2.0 {
            pts.push((o.a_x, o.u, o.fz[0] + o.fz[1]));
        }
    };
    for &level in levels {
        let mut p =
            PlantFmu::start(fmu, "characterize-kzx", &PlantConfig { use_powertrain: true, ..Default::default() })?;
        let inp = PlantInputs { throttle: level, ..Default::default() };
        for k in 0..(duration / DT) as usize {
            let o = *p.step(&inp, DT)?;
            keep(&o, k, &mut pts);
        }
        let mut p = PlantFmu::start(
            fmu,
            "characterize-kzx",
            &PlantConfig { use_powertrain: true, initial_speed: brake_speed, ..Default::default() },
        )?;
        let inp = PlantInputs { brake: level, ..Default::default() };
        let mut k = 0;
        while p.outputs().u > 2.0 && k < 100_000 {
            let o = *p.step(&inp, DT)?;
            keep(&o, k, &mut pts);
            k += 1;
        }
    }
    Ok(pts)
}

/// Sinusoidal steering with slowly varying speed (Fig. 6.5a-b), powertrain mode: steering
/// `amp` [rad] at `freq` [Hz]; the pedal command follows 0.35 + 0.45 sin(2 pi t / `period`)
/// (positive throttle, negative brake), from `u0` for `duration` seconds.
pub fn sine_steer_varying_speed(
    fmu: &Fmu,
    u0: f64,
    amp: f64,
    freq: f64,
    period: f64,
    duration: f64,
) -> Result<Vec<Sample>> {
    let mut p = PlantFmu::start(
        fmu,
        "characterize-kzy",
        &PlantConfig { use_powertrain: true, initial_speed: u0, ..Default::default() },
    )?;
    let mut rec = Vec::new();
    for k in 0..(duration / DT).round() as usize {
        let t = k as f64 * DT;
        let pedal = 0.35 + 0.45 * (2.0 * std::f64::consts::PI * t / period).sin();
        let (throttle, brake) = SpeedHold::pedals(pedal);
        let inputs = PlantInputs {
            steering_angle: amp * (2.0 * std::f64::consts::PI * freq * t).sin(),
            throttle,
            brake,
            drive_torque: 0.0,
        };
        let o = *p.step(&inputs, DT)?;
        rec.push(Sample { t: p.time(), inputs, out: o });
    }
    Ok(rec)
}

/// Static tire loads at rest (torque mode, 1 s), fl, fr, rl, rr [N].
pub fn static_loads(fmu: &Fmu) -> Result<[f64; 4]> {
    let mut p = PlantFmu::start(fmu, "characterize-static", &PlantConfig::default())?;
    for _ in 0..100 {
        p.step(&PlantInputs::default(), DT)?;
    }
    Ok(p.outputs().fz)
}

/// The 90 deg turn at the steering limit (Fig. 5.12): torque mode with speed hold, the
/// steering at `delta` [rad] from the start (the initial steering angle at its bound), until
/// the heading has turned by 90 deg. Returns the time taken and the front-centre path.
pub fn ninety_degree_turn(fmu: &Fmu, u: f64, delta: f64) -> Result<(f64, Vec<(f64, f64)>)> {
    let mut p = PlantFmu::start(fmu, "characterize-turn", &PlantConfig { initial_speed: u, ..Default::default() })?;
    let mut hold = SpeedHold::torque_mode(u);
    let mut path = vec![(p.outputs().x, p.outputs().y)];
    while p.outputs().psi < std::f64::consts::FRAC_PI_2 && p.time() < 120.0 {
        let o = *p.outputs();
        let inp = PlantInputs { steering_angle: delta, drive_torque: hold.update(u, o.u, DT), ..Default::default() };
        let o = p.step(&inp, DT)?;
        path.push((o.x, o.y));
    }
    Ok((p.time(), path))
}

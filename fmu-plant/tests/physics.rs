//! Physics of the plant against independent expectations (issue 2): static loads, mirror
//! symmetry, linear-bicycle understeer, top speed, braking, coasting, determinism and
//! state serialisation. These drive the model code directly; the same runs through the
//! FMI boundary are in the FMI and importer tests.

use agv_plant::params::Params;
use agv_plant::plant::Plant;
use agv_plant::tire;

fn plant(speed: f64, powertrain: bool) -> Plant {
    let mut p = Plant::new();
    p.start.initial_speed = speed;
    p.start.use_powertrain = powertrain;
    p.init().unwrap();
    p
}

/// Run for `t_end` with a communication step of 0.01 s and a command function.
fn run(p: &mut Plant, t_end: f64, mut cmd: impl FnMut(f64, &mut Plant)) -> Vec<(f64, agv_plant::plant::Outputs)> {
    let h = 0.01;
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * h;
        cmd(t, p);
        p.step(h).unwrap();
        out.push((t + h, *p.outputs()));
    }
    out
}

#[test]
fn at_rest_loads_add_up_to_the_weight_and_the_front_carries_more() {
    let mut p = plant(0.0, false);
    let trace = run(&mut p, 2.0, |_, _| {});
    let o = trace.last().unwrap().1;
    let w = Params::default().m_total() * Params::default().g;
    let sum: f64 = o.Fz.iter().sum();
    assert!((sum / w - 1.0).abs() < 0.005, "sum {sum} vs weight {w}");
    assert!(o.Fz[0] + o.Fz[1] > o.Fz[2] + o.Fz[3], "{:?}", o.Fz);
    assert!(o.U.abs() < 1e-6 && o.Z.is_finite());
}

#[test]
fn left_and_right_steer_mirror_each_other() {
    let steer = |sign: f64| {
        let mut p = plant(15.0, false);
        run(&mut p, 6.0, move |t, p| {
            p.inputs.steering_angle = sign * 0.04 * (2.0 * std::f64::consts::PI * 0.5 * t).sin();
            p.inputs.drive_torque = 600.0;
        })
    };
    let (l, r) = (steer(1.0), steer(-1.0));
    let mut max_y: f64 = 0.0;
    for ((_, a), (_, b)) in l.iter().zip(&r) {
        max_y = max_y.max(a.y.abs());
        assert!((a.x - b.x).abs() < 1e-6 * (1.0 + a.x.abs()), "x {} {}", a.x, b.x);
        assert!((a.y + b.y).abs() < 1e-4 * (1.0 + a.y.abs()), "y {} {}", a.y, b.y);
        assert!((a.psi + b.psi).abs() < 1e-5, "psi {} {}", a.psi, b.psi);
        assert!((a.Fz[0] - b.Fz[1]).abs() < 1e-3 * a.Fz[0], "Fz {} {}", a.Fz[0], b.Fz[1]);
    }
    assert!(max_y > 1.0, "the manoeuvre must actually turn: {max_y}");
}

#[test]
fn steady_cornering_matches_the_linear_bicycle_understeer() {
    let prm = Params::default();
    let (u, delta) = (15.0, 0.01);
    let mut p = plant(u, false);
    // Hold the speed with a simple wheel-torque controller on the test side.
    let trace = run(&mut p, 8.0, |_, p| {
        p.inputs.steering_angle = delta;
        p.inputs.drive_torque = 3000.0 * (u - p.outputs().U) + 400.0;
    });
    let o = trace.last().unwrap().1;
    // Linear bicycle: yaw-rate gain U / (L + K_us U^2), K_us = M (L_r/C_f - L_f/C_r) / L,
    // axle cornering stiffness from the tire model at the static axle loads.
    let m = prm.m_total();
    let fz_f = 0.5 * m * prm.g * prm.l_r() / prm.L_v;
    let fz_r = 0.5 * m * prm.g * prm.L_f / prm.L_v;
    let c_f = 2.0 * tire::cornering_stiffness(&prm, fz_f).abs();
    let c_r = 2.0 * tire::cornering_stiffness(&prm, fz_r).abs();
    let k_us = m * (prm.l_r() / c_f - prm.L_f / c_r) / prm.L_v;
    let r_lin = o.U * delta / (prm.L_v + k_us * o.U * o.U);
    let rel = (o.yaw_rate / r_lin - 1.0).abs();
    println!("yaw rate plant {} linear {} (K_us {k_us}), a_y {}", o.yaw_rate, r_lin, o.a_y);
    assert!(o.a_y > 0.5 && o.a_y < 2.5, "small lateral acceleration: {}", o.a_y);
    assert!(rel < 0.10, "yaw rate {} vs linear bicycle {} ({:.1} %)", o.yaw_rate, r_lin, rel * 100.0);
}

#[test]
fn full_throttle_from_rest_reaches_about_29_m_per_s() {
    let mut p = plant(0.0, true);
    let trace = run(&mut p, 70.0, |_, p| p.inputs.throttle = 1.0);
    let top = trace.iter().map(|(_, o)| o.U).fold(0.0, f64::max);
    println!("top speed {top} m/s");
    assert!((27.5..=30.5).contains(&top), "top speed {top}");
    // it has settled: the last 5 s change the speed by less than 0.1 m/s
    let n = trace.len();
    assert!((trace[n - 1].1.U - trace[n - 500].1.U).abs() < 0.1);
}

#[test]
fn full_brake_from_20_decelerates_about_4_to_4_7_and_stops_without_reversing() {
    let mut p = plant(20.0, true);
    let trace = run(&mut p, 10.0, |_, p| p.inputs.brake = 1.0);
    let t_at = |v: f64| trace.iter().find(|(_, o)| o.U <= v).map(|(t, _)| *t).unwrap();
    let decel = (18.0 - 5.0) / (t_at(5.0) - t_at(18.0));
    println!("mean deceleration 18 -> 5 m/s: {decel} m/s^2");
    assert!((4.0..=4.7).contains(&decel), "deceleration {decel}");
    // It does not roll back: the held wheels keep the contact patches, and the body only
    // rocks back on its suspension and tire compliance as it stops (millimetres).
    let furthest = trace.iter().map(|(_, o)| o.X).fold(f64::NEG_INFINITY, f64::max);
    let back = furthest - trace.last().unwrap().1.X;
    println!("rocked back {back} m after the stop");
    assert!(back < 0.02, "rolled back {back} m");
    assert!(trace.last().unwrap().1.U.abs() < 1e-3, "did not stop: {}", trace.last().unwrap().1.U);
    assert!(trace.iter().all(|(_, o)| o.omega.iter().all(|w| *w > -0.05)), "a wheel spun backwards");
}

/// A truck standing in first gear at idle under a fully pressed brake stays where it is (the
/// brake's static friction holds the idle's creep torque; a friction law that fades to zero
/// at rest let it creep at 7.8 mm/s).
#[test]
fn a_braked_truck_in_gear_at_idle_stands_still() {
    let mut p = plant(0.0, true);
    let trace = run(&mut p, 60.0, |_, p| p.inputs.brake = 1.0);
    let (x0, x1) = (trace[0].1.X, trace.last().unwrap().1.X);
    println!("moved {} m in 60 s; engine {} rad/s", x1 - x0, trace.last().unwrap().1.engine_speed);
    assert!(trace.last().unwrap().1.engine_speed > 70.0, "the engine idles in gear");
    assert!((x1 - x0).abs() < 1e-3, "crept {} m", x1 - x0);
}

#[test]
fn coasting_decelerates_monotonically() {
    for powertrain in [true, false] {
        let mut p = plant(20.0, powertrain);
        let trace = run(&mut p, 20.0, |_, _| {});
        for w in trace.windows(2) {
            assert!(w[1].1.U <= w[0].1.U + 1e-9, "powertrain {powertrain}: U rose at t = {}", w[1].0);
        }
        let end = trace.last().unwrap().1.U;
        assert!(end < 19.0 && end > 5.0, "coasting end speed {end}");
    }
}

#[test]
fn same_inputs_give_bit_identical_outputs() {
    let go = || {
        let mut p = plant(12.0, true);
        run(&mut p, 5.0, |t, p| {
            p.inputs.steering_angle = 0.05 * (t * 2.0).sin();
            p.inputs.throttle = 0.5;
        })
    };
    let (a, b) = (go(), go());
    assert!(a.iter().zip(&b).all(|(x, y)| x.1 == y.1));
}

#[test]
fn serialised_state_restores_exactly() {
    let mut p = plant(12.0, true);
    let cmd = |t: f64, p: &mut Plant| {
        p.inputs.steering_angle = 0.05 * (t * 2.0).sin();
        p.inputs.throttle = 0.6;
    };
    run(&mut p, 2.0, cmd);
    let saved = p.to_bytes();
    let first: Vec<_> = run(&mut p, 2.0, cmd);
    let mut fresh = Plant::new();
    fresh.from_bytes(&saved).unwrap();
    let second: Vec<_> = run(&mut fresh, 2.0, cmd);
    assert!(first.iter().zip(&second).all(|(x, y)| x.1 == y.1));
    assert!(fresh.from_bytes(&saved[..saved.len() - 1]).is_err());
    assert!(fresh.from_bytes(b"junk").is_err());
}

#[test]
fn the_initial_state_is_the_static_equilibrium() {
    // Built from the analytic static loads: nothing moves when nothing is commanded.
    let mut p = plant(0.0, false);
    let z0 = p.outputs().Z;
    let fz0 = p.outputs().Fz;
    let trace = run(&mut p, 1.0, |_, _| {});
    for (_, o) in &trace {
        assert!((o.Z - z0).abs() < 1e-6, "Z moved by {}", o.Z - z0);
        assert!(o.Fz.iter().zip(&fz0).all(|(a, b)| (a - b).abs() < 0.5), "{:?} vs {:?}", o.Fz, fz0);
    }
}

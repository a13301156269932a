//! The open-loop comparison of Sec. 3.2 (Figs. 3.1-3.2: each 2-DoF variant against the
//! 14-DoF plant under one steering manoeuvre at 30 m/s) and the timing of Table 3.1 (the
//! 50 s sinusoidal steering manoeuvre on each of the five models).

use super::predictor::{ModelKind, Rollout, TwoDofRollout};
use crate::control::speed_hold::SpeedHold;
use crate::control::VehicleState;
use crate::fmu::Fmu;
use crate::report::svg::{figure, Panel, Series};
use crate::sim::plant::{PlantConfig, PlantFmu, PlantInputs};
use anyhow::Result;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::time::Instant;

const DT: f64 = 0.01;

/// The manoeuvre of the comparison (the thesis does not give its Fig. 3.1a): one period of
/// a sine of `amplitude` [rad] over `period` [s], starting at 1 s, then straight.
pub fn sine_steer(t: f64, amplitude: f64, period: f64) -> f64 {
    let s = t - 1.0;
    if (0.0..period).contains(&s) {
        amplitude * (2.0 * PI * s / period).sin()
    } else {
        0.0
    }
}

/// Amplitude of the comparison's steering [deg]: 2 deg, about the plant's steady-state
/// lift-off limit at 30 m/s (1.95 deg). The thesis's run reached 9 deg of slip; on this
/// plant a 4 deg sine already lifts the inner wheels and spins the truck, so the
/// comparison stays in the range the MPC uses.
pub const AMPLITUDE_DEG: f64 = 2.0;
/// Its period [s].
pub const PERIOD: f64 = 4.0;
/// Length of the comparison [s].
pub const DURATION: f64 = 8.0;

/// One model's response: per sample (x, y, alpha_f, alpha_r, F_zf, F_zr).
#[derive(Clone, Debug)]
pub struct Response {
    pub name: String,
    pub samples: Vec<[f64; 6]>,
}

/// The comparison: time, steering, the plant's response and the four 2-DoF ones.
#[derive(Clone, Debug)]
pub struct OpenLoop {
    pub speed: f64,
    pub t: Vec<f64>,
    pub steering: Vec<f64>,
    pub plant: Response,
    pub models: Vec<Response>,
}

/// Run the manoeuvre at `speed` on the plant (torque mode, the closed loop's speed hold) and
/// on the four 2-DoF variants.
pub fn compare(fmu: &Fmu, speed: f64) -> Result<OpenLoop> {
    let amp = AMPLITUDE_DEG.to_radians();
    let n = (DURATION / DT).round() as usize;
    let cfg = PlantConfig { initial_speed: speed, initial_yaw: PI / 2.0, ..Default::default() };
    let mut plant = PlantFmu::start(fmu, "open-loop", &cfg)?;
    let mut hold = SpeedHold::torque_mode(speed);
    let (mut t, mut steering, mut ps) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..n {
        let d = sine_steer(k as f64 * DT, amp, PERIOD);
        let o = *plant.outputs();
        let torque = hold.update_cornering(speed, o.u, o.v, o.yaw_rate, DT);
        let o = *plant.step(&PlantInputs { steering_angle: d, drive_torque: torque, ..Default::default() }, DT)?;
        t.push((k + 1) as f64 * DT);
        steering.push(d);
        let af = 0.5 * (o.alpha[0] + o.alpha[1]);
        let ar = 0.5 * (o.alpha[2] + o.alpha[3]);
        ps.push([o.x, o.y, af, ar, o.fz[0] + o.fz[1], o.fz[2] + o.fz[3]]);
    }
    let start = VehicleState { u: speed, psi: PI / 2.0, ..Default::default() };
    let mut models = Vec::new();
    for m in &ModelKind::ALL[..4] {
        let Some(model) = m.two_dof(speed, true) else { continue };
        let mut r = TwoDofRollout::new(model);
        r.begin(&start, None)?;
        let mut s = Vec::with_capacity(n);
        for &d in &steering {
            let q = r.step(d, DT)?;
            let (af, ar) = r.slip_angles();
            let (ff, fr) = r.axle_loads();
            s.push([q.x, q.y, af, ar, ff, fr]);
        }
        models.push(Response { name: m.name().to_string(), samples: s });
    }
    Ok(OpenLoop { speed, t, steering, plant: Response { name: "14dof (plant)".into(), samples: ps }, models })
}

impl OpenLoop {
    /// The largest distance of each 2-DoF path from the plant's at the same time [m].
    pub fn max_deviation(&self) -> Vec<(String, f64)> {
        self.models
            .iter()
            .map(|m| {
                let d = m
                    .samples
                    .iter()
                    .zip(&self.plant.samples)
                    .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
                    .fold(0.0, f64::max);
                (m.name.clone(), d)
            })
            .collect()
    }

    /// The largest |front slip angle| of each response [deg].
    pub fn max_front_slip_deg(r: &Response) -> f64 {
        r.samples.iter().map(|s| s[2].abs()).fold(0.0, f64::max).to_degrees()
    }

    /// Every response, one line per sample.
    pub fn csv(&self) -> String {
        let mut s = String::from("t [s],steering [rad]");
        for r in std::iter::once(&self.plant).chain(&self.models) {
            for c in ["x [m]", "y [m]", "alpha_f [rad]", "alpha_r [rad]", "Fz_f [N]", "Fz_r [N]"] {
                let _ = write!(s, ",{} {c}", r.name);
            }
        }
        s.push('\n');
        for (k, t) in self.t.iter().enumerate() {
            let _ = write!(s, "{t},{}", self.steering[k]);
            for r in std::iter::once(&self.plant).chain(&self.models) {
                for v in r.samples[k] {
                    let _ = write!(s, ",{v}");
                }
            }
            s.push('\n');
        }
        s
    }

    /// Fig. 3.2: trajectories, slip angles and axle loads.
    pub fn figure(&self) -> String {
        let all: Vec<&Response> = std::iter::once(&self.plant).chain(&self.models).collect();
        let col = |k: usize, scale: f64| -> Vec<Series> {
            all.iter()
                .map(|r| Series::new(r.name.clone(), self.t.clone(), r.samples.iter().map(|s| s[k] * scale).collect()))
                .collect()
        };
        let traj = Panel {
            title: format!("trajectory at {} m/s", self.speed),
            x_label: "lateral x [m]".into(),
            y_label: "forward y [m]".into(),
            series: all
                .iter()
                .map(|r| {
                    Series::new(
                        r.name.clone(),
                        r.samples.iter().map(|s| s[0]).collect(),
                        r.samples.iter().map(|s| s[1]).collect(),
                    )
                })
                .collect(),
            ..Default::default()
        };
        let steer = Panel {
            title: "steering".into(),
            x_label: "t [s]".into(),
            y_label: "delta_f [deg]".into(),
            series: vec![Series::new(
                "delta_f",
                self.t.clone(),
                self.steering.iter().map(|d| d.to_degrees()).collect(),
            )],
            ..Default::default()
        };
        let p = |title: &str, y: &str, series| Panel {
            title: title.into(),
            x_label: "t [s]".into(),
            y_label: y.into(),
            series,
            ..Default::default()
        };
        let d = 180.0 / PI;
        let panels = [
            traj,
            steer,
            p("front slip angle", "alpha_f [deg]", col(2, d)),
            p("rear slip angle", "alpha_r [deg]", col(3, d)),
            p("front axle load", "F_z,f [N]", col(4, 1.0)),
            p("rear axle load", "F_z,r [N]", col(5, 1.0)),
        ];
        figure("Open loop: 2-DoF variants against the 14-DoF plant (Sec. 3.2)", &panels, 2, 600.0, 360.0)
    }

    /// The comparison in a few lines of Markdown.
    pub fn summary_md(&self) -> String {
        let mut s = format!(
            "## Open loop (Sec. 3.2)\n\nOne {AMPLITUDE_DEG} deg, {PERIOD} s sine steer at {} m/s, {DURATION} s. The plant's largest |alpha_f|: {:.2} deg.\n\n| model | max deviation from the plant [m] | max abs alpha_f [deg] |\n|---|---|---|\n",
            self.speed,
            Self::max_front_slip_deg(&self.plant)
        );
        for ((name, dev), r) in self.max_deviation().iter().zip(&self.models) {
            let _ = writeln!(s, "| {name} | {dev:.2} | {:.2} |", Self::max_front_slip_deg(r));
        }
        s.push('\n');
        s
    }
}

/// The steering of Table 3.1's manoeuvre: 2 deg at 0.2 Hz for 50 s (as `benches/plant_fmu.rs`).
pub fn timing_steer(t: f64) -> f64 {
    2f64.to_radians() * (2.0 * PI * 0.2 * t).sin()
}

/// Mean and standard deviation [s] of `runs` runs of the 50 s manoeuvre at 20 m/s per model
/// (the 14-DoF one on the plant FMU with its speed hold), 0.01 s steps.
pub fn timing(fmu: &Fmu, runs: usize) -> Result<Vec<(ModelKind, f64, f64)>> {
    let n = (50.0 / DT).round() as usize;
    let mut out = Vec::new();
    for m in ModelKind::ALL {
        let mut times = Vec::with_capacity(runs);
        for _ in 0..runs {
            let t0 = Instant::now();
            let mut sink = 0.0;
            match m.two_dof(20.0, true) {
                Some(model) => {
                    let mut r = TwoDofRollout::new(model);
                    r.begin(&VehicleState { u: 20.0, ..Default::default() }, None)?;
                    for k in 0..n {
                        sink += r.step(timing_steer(k as f64 * DT), DT)?.x;
                    }
                }
                None => {
                    let cfg = PlantConfig { initial_speed: 20.0, ..Default::default() };
                    let mut plant = PlantFmu::start(fmu, "timing", &cfg)?;
                    let mut hold = SpeedHold::torque_mode(20.0);
                    for k in 0..n {
                        let o = *plant.outputs();
                        let torque = hold.update_cornering(20.0, o.u, o.v, o.yaw_rate, DT);
                        let inputs = PlantInputs {
                            steering_angle: timing_steer(k as f64 * DT),
                            drive_torque: torque,
                            ..Default::default()
                        };
                        sink += plant.step(&inputs, DT)?.x;
                    }
                }
            }
            std::hint::black_box(sink);
            times.push(t0.elapsed().as_secs_f64());
        }
        let mean = times.iter().sum::<f64>() / runs as f64;
        let var = times.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / (runs.max(2) - 1) as f64;
        out.push((m, mean, var.sqrt()));
    }
    Ok(out)
}

/// The thesis's Table 3.1 means [s], in [`ModelKind::ALL`]'s order.
pub const THESIS_TABLE_3_1: [f64; 5] = [0.6048, 0.6209, 0.6492, 0.6541, 14.172];

/// Table 3.1 side by side with the thesis's.
pub fn timing_md(rows: &[(ModelKind, f64, f64)]) -> String {
    let base = rows.first().map(|r| r.1).unwrap_or(1.0);
    let mut s = String::from("## Timing (Table 3.1): 50 s sinusoidal steering, 0.01 s steps\n\n| model | mean [ms] | std [ms] | x the first model | thesis [s] | thesis ratio |\n|---|---|---|---|---|---|\n");
    for (i, (m, mean, sd)) in rows.iter().enumerate() {
        let th = THESIS_TABLE_3_1.get(i).copied().unwrap_or(f64::NAN);
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.1} | {th} | {:.1} |",
            m.name(),
            mean * 1e3,
            sd * 1e3,
            mean / base,
            th / THESIS_TABLE_3_1[0]
        );
    }
    s.push('\n');
    s
}

/// Table 3.1 as CSV.
pub fn timing_csv(rows: &[(ModelKind, f64, f64)]) -> String {
    let mut s = String::from("model,mean [s],std [s],thesis mean [s]\n");
    for (i, (m, mean, sd)) in rows.iter().enumerate() {
        let _ = writeln!(s, "{},{mean},{sd},{}", m.name(), THESIS_TABLE_3_1.get(i).copied().unwrap_or(f64::NAN));
    }
    s
}

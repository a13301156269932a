//! `agv characterize`: the offline characterisation of the plant FMU that the MPC relies
//! on (thesis Sec. 5.2.3, 6.2.2, 6.2.4, Fig. 5.1-5.2, 5.12-5.13, 6.1-6.5), the comparison
//! with the thesis's figures, and the vehicle limits file.
//!
//! Data flow: [`manoeuvres`] drive the FMU -> [`fit`] -> [`Limits`] + [`Check`]s ->
//! [`figures`] and CSV files.

pub mod figures;
pub mod fit;
pub mod limits;
pub mod manoeuvres;

pub use limits::Limits;

use crate::fmu::Fmu;
use crate::sim::plant::check_required;
use anyhow::{Context, Result};
use manoeuvres::Sample;

/// What to run. [`Settings::full`] is the thesis's grid; [`Settings::quick`] a reduced one
/// for tests.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Speeds of the lift-off map and of the steering-limit table [m/s].
    pub speeds: Vec<f64>,
    /// Steering angles of the lift-off map [deg] (Fig. 5.1: 0 to 14 deg).
    pub angles_deg: Vec<f64>,
    /// Minimum tire load that defines the steering limit [N] (Fig. 5.2: 500 N).
    pub min_tire_load: f64,
    /// Steering rate of the ramp [deg/s] (Table 5.2: 10 deg/s).
    pub ramp_rate_deg_s: f64,
    /// Time the angle is held after the ramp [s].
    pub hold_s: f64,
    /// Resolution of the steering limit [deg].
    pub tolerance_deg: f64,
    /// Pedal levels of the longitudinal load-transfer sweeps (Fig. 6.3).
    pub pedal_levels: Vec<f64>,
    /// Speeds of the 90 deg turns (Fig. 5.12-5.13) [m/s].
    pub turn_speeds: Vec<f64>,
    /// Worker threads (0: the available cores).
    pub threads: usize,
}

impl Settings {
    /// The thesis's grid: 10 to 30 m/s every 2.5 m/s, 0 to 14 deg every 0.5 deg.
    pub fn full() -> Self {
        Self {
            speeds: (0..9).map(|i| 10.0 + 2.5 * i as f64).collect(),
            angles_deg: (0..29).map(|i| 0.5 * i as f64).collect(),
            min_tire_load: 500.0,
            ramp_rate_deg_s: 10.0,
            hold_s: 4.0,
            tolerance_deg: 0.005,
            pedal_levels: vec![0.25, 0.5, 0.75, 1.0],
            turn_speeds: (0..9).map(|i| 10.0 + 2.5 * i as f64).collect(),
            threads: 0,
        }
    }

    /// A reduced grid for tests: the five speeds of Table 5.2, 1 deg steps.
    pub fn quick() -> Self {
        Self {
            speeds: vec![10.0, 15.0, 20.0, 25.0, 30.0],
            angles_deg: (0..15).map(|i| i as f64).collect(),
            tolerance_deg: 0.02,
            pedal_levels: vec![0.5, 1.0],
            turn_speeds: vec![10.0, 20.0, 30.0],
            ..Self::full()
        }
    }
}

/// One comparison with the thesis.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Check {
    pub figure: String,
    pub thesis: String,
    pub ours: String,
    pub band: String,
    pub inside: bool,
}

/// Everything a characterisation produced.
#[derive(Clone, Debug)]
pub struct Characterization {
    pub settings: Settings,
    pub limits: Limits,
    /// Minimum tire load [N] per speed (rows) and angle (columns) (Fig. 5.1).
    pub min_load: Vec<Vec<f64>>,
    /// The same in pedal mode.
    pub pedal_min_load: Vec<Vec<f64>>,
    /// The full-throttle / full-brake cycle and the index where braking starts (Fig. 6.1).
    pub cycle: (Vec<Sample>, usize),
    /// Binned acceleration data (U, a) for the fits of eqs 6.17-6.18.
    pub a_max_bins: Vec<(f64, f64)>,
    pub a_min_bins: Vec<(f64, f64)>,
    /// (a_x, U, Delta F_zx) points of the constant-pedal sweeps (Fig. 6.3).
    pub kzx_points: Vec<(f64, f64, f64)>,
    /// The sinusoidal-steering, varying-speed run used for K_zyf and K_zyr (Fig. 6.4).
    pub kzy_run: Vec<Sample>,
    /// The check manoeuvre of Fig. 6.5 and the loads predicted by eqs 6.20-6.26.
    pub validation: Vec<Sample>,
    pub predicted: Vec<[f64; 4]>,
    /// Relative RMS error of the predicted loads per tire (fl, fr, rl, rr).
    pub prediction_error: [f64; 4],
    /// 90 deg turns: speed, time, path (Fig. 5.12).
    pub turns: Vec<Turn>,
    pub checks: Vec<Check>,
}

/// A 90 deg turn of Fig. 5.12: speed [m/s], time [s] and the path (x, y) [m].
pub type Turn = (f64, f64, Vec<(f64, f64)>);

/// One speed's row of the characterisation and its steering limit [deg].
/// Per speed: the torque-mode lift-off row and limit, the pedal-mode row and limit.
type SpeedRow = (Vec<f64>, f64, Vec<f64>, f64);

/// Thesis values (docs/thesis-numbers.md).
pub mod thesis {
    /// Table 5.2 / Fig. 5.2: delta_max [deg] at 10, 15, 20, 25, 30 m/s for 500 N.
    pub const DELTA_MAX: [(f64, f64); 5] = [(10.0, 10.5), (15.0, 5.14), (20.0, 3.18), (25.0, 2.24), (30.0, 1.72)];
    /// Eq. 6.17 c1..c4 and eq. 6.18 c5..c8.
    pub const A_MAX: [f64; 4] = [-1.28e-4, 8.59e-3, -0.2257, 3.0828];
    pub const A_MIN: [f64; 4] = [-1.38e-4, 6.85e-3, -0.1204, -3.5589];
    pub const K_ZX: f64 = 806.0;
    pub const K_ZYF: f64 = 675.0;
    pub const K_ZYR: f64 = 1076.0;
    pub const TOP_SPEED: f64 = 29.0;
}

fn bin_mean(data: impl Iterator<Item = (f64, f64)>, width: f64, lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let n = ((hi - lo) / width).ceil().max(1.0) as usize;
    let mut acc = vec![(0.0, 0.0, 0usize); n];
    for (u, a) in data {
        if u >= lo && u < hi {
            let k = (((u - lo) / width) as usize).min(n - 1);
            acc[k].0 += u;
            acc[k].1 += a;
            acc[k].2 += 1;
        }
    }
    acc.into_iter().filter(|b| b.2 > 0).map(|b| (b.0 / b.2 as f64, b.1 / b.2 as f64)).collect()
}

/// Run the characterisation of `fmu`. `progress(done, total)` is called as work completes.
pub fn run(
    fmu: &Fmu,
    settings: &Settings,
    command: &str,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Characterization> {
    check_required(fmu)?;
    let threads = if settings.threads == 0 {
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    } else {
        settings.threads
    };
    let rate = settings.ramp_rate_deg_s.to_radians();
    let per_speed = 2 * (settings.angles_deg.len() as u64 + 6);
    let total = per_speed * settings.speeds.len() as u64 + 4 + settings.turn_speeds.len() as u64;
    let done = std::sync::atomic::AtomicU64::new(0);
    let tick = |n: u64| progress(done.fetch_add(n, std::sync::atomic::Ordering::Relaxed) + n, total);

    // Lift-off map and steering limit, one speed per task, in parallel (Fig. 5.1-5.2): the
    // map and limit in torque mode, then the limit in pedal mode (the map's angles bracket it).
    let map_and_limit = |plant: &mut crate::sim::plant::PlantFmu,
                         start: &manoeuvres::LiftoffStart,
                         u: f64|
     -> Result<(Vec<f64>, f64)> {
        let mut row = Vec::with_capacity(settings.angles_deg.len());
        for &a in &settings.angles_deg {
            row.push(manoeuvres::liftoff_run(plant, start, u, a.to_radians(), rate, settings.hold_s)?);
            tick(1);
        }
        let first_bad = row.iter().position(|&m| m < settings.min_tire_load);
        let limit = match first_bad {
            Some(0) => 0.0,
            Some(i) => manoeuvres::steering_limit(
                plant,
                start,
                u,
                settings.angles_deg[i - 1].to_radians(),
                settings.angles_deg[i].to_radians(),
                settings.min_tire_load,
                rate,
                settings.hold_s,
                settings.tolerance_deg.to_radians(),
            )?
            .to_degrees(),
            None => *settings.angles_deg.last().unwrap_or(&0.0),
        };
        tick(6);
        Ok((row, limit))
    };
    let speed_task = |u: f64| -> Result<SpeedRow> {
        let (mut plant, start) = manoeuvres::torque_mode_start(fmu, u)?;
        let (row, limit) = map_and_limit(&mut plant, &start, u)?;
        let (mut plant, start) = manoeuvres::pedal_mode_start(fmu, u)?;
        let (pedal_row, pedal_limit) = map_and_limit(&mut plant, &start, u)?;
        Ok((row, limit, pedal_row, pedal_limit))
    };
    let mut rows: Vec<Option<Result<SpeedRow>>> = (0..settings.speeds.len()).map(|_| None).collect();
    let mut cycle = None;
    let mut kzx = None;
    let mut kzy = None;
    let mut val = None;
    let mut statics = None;
    std::thread::scope(|s| {
        // The longitudinal and lateral runs go in parallel with the lift-off map.
        let h_cycle = s.spawn(|| {
            let r = manoeuvres::throttle_brake_cycle(fmu, 120.0);
            tick(1);
            r
        });
        let h_kzx = s.spawn(|| {
            let r = manoeuvres::longitudinal_sweeps(fmu, &settings.pedal_levels, 20.0, 25.0);
            tick(1);
            r
        });
        let h_kzy = s.spawn(|| {
            let a = manoeuvres::sine_steer_varying_speed(fmu, 12.0, 2f64.to_radians(), 0.25, 40.0, 60.0);
            let b = manoeuvres::sine_steer_varying_speed(fmu, 10.0, 1.5f64.to_radians(), 0.4, 25.0, 40.0);
            let c = manoeuvres::static_loads(fmu);
            tick(2);
            (a, b, c)
        });
        let next = std::sync::atomic::AtomicUsize::new(0);
        let slots: Vec<std::sync::Mutex<Option<Result<SpeedRow>>>> =
            (0..settings.speeds.len()).map(|_| std::sync::Mutex::new(None)).collect();
        std::thread::scope(|s2| {
            for _ in 0..threads.max(1) {
                s2.spawn(|| loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if i >= settings.speeds.len() {
                        break;
                    }
                    *slots[i].lock().unwrap() = Some(speed_task(settings.speeds[i]));
                });
            }
        });
        for (r, slot) in rows.iter_mut().zip(slots) {
            *r = slot.into_inner().unwrap();
        }
        cycle = Some(h_cycle.join().expect("cycle thread"));
        kzx = Some(h_kzx.join().expect("kzx thread"));
        let (a, b, c) = h_kzy.join().expect("kzy thread");
        kzy = Some(a);
        val = Some(b);
        statics = Some(c);
    });
    let mut min_load = Vec::new();
    let mut delta_max = Vec::new();
    let mut pedal_min_load = Vec::new();
    let mut pedal_delta_max = Vec::new();
    for (r, u) in rows.into_iter().zip(&settings.speeds) {
        let (row, lim, prow, plim) =
            r.expect("every speed ran").with_context(|| format!("lift-off runs at {u} m/s"))?;
        min_load.push(row);
        delta_max.push(lim);
        pedal_min_load.push(prow);
        pedal_delta_max.push(plim);
    }
    let (cycle, brake_start) = cycle.unwrap().context("full-throttle / full-brake cycle")?;
    let kzx_points_raw = kzx.unwrap().context("constant-pedal sweeps")?;
    let kzy_run = kzy.unwrap().context("sinusoidal steering run")?;
    let validation = val.unwrap().context("load-prediction check run")?;
    let fz0 = statics.unwrap().context("static loads")?;
    let (fz_f0, fz_r0) = (fz0[0] + fz0[1], fz0[2] + fz0[3]);

    // Acceleration limits (eqs 6.17-6.18), fitted to 0.5 m/s bins of the cycle. Braking
    // data start 1 s after the pedal, once the wheel-cylinder pressure has built up.
    let top_speed = cycle[..brake_start].iter().map(|s| s.out.u).fold(0.0, f64::max);
    let a_max_range = [4.0, (top_speed - 1.0).min(27.0)];
    let a_min_range = [2.0, top_speed];
    let a_max_bins =
        bin_mean(cycle[..brake_start].iter().map(|s| (s.out.u, s.out.a_x)), 0.5, a_max_range[0], a_max_range[1]);
    let t_brake = cycle.get(brake_start).map(|s| s.t).unwrap_or(f64::INFINITY);
    let a_min_bins = bin_mean(
        cycle[brake_start..].iter().filter(|s| s.t > t_brake + 1.0).map(|s| (s.out.u, s.out.a_x)),
        0.5,
        a_min_range[0],
        a_min_range[1],
    );
    let fit4 = |b: &[(f64, f64)]| -> Result<[f64; 4]> {
        let (x, y): (Vec<f64>, Vec<f64>) = b.iter().copied().unzip();
        let c = fit::polyfit(&x, &y, 3).context("too few points for the cubic fit")?;
        Ok([c[0], c[1], c[2], c[3]])
    };
    let a_max_coeffs = fit4(&a_max_bins)?;
    let a_min_coeffs = fit4(&a_min_bins)?;

    // Load transfer (eqs 6.20-6.26).
    let kzx_points: Vec<(f64, f64, f64)> = kzx_points_raw.iter().map(|&(a, u, front)| (a, u, fz_f0 - front)).collect();
    let (ax, dfx): (Vec<f64>, Vec<f64>) = kzx_points.iter().map(|p| (p.0, p.2)).unzip();
    let k_zx = fit::slope_through_origin(&ax, &dfx).context("no longitudinal load-transfer data")?;
    let ay: Vec<f64> = kzy_run.iter().map(|s| s.out.a_y).collect();
    let dyf: Vec<f64> = kzy_run.iter().map(|s| 0.5 * (s.out.fz[1] - s.out.fz[0])).collect();
    let dyr: Vec<f64> = kzy_run.iter().map(|s| 0.5 * (s.out.fz[3] - s.out.fz[2])).collect();
    let k_zyf = fit::slope_through_origin(&ay, &dyf).context("no lateral load-transfer data")?;
    let k_zyr = fit::slope_through_origin(&ay, &dyr).context("no lateral load-transfer data")?;
    tick(1);

    // Fig. 6.5: prediction on a manoeuvre not used for fitting.
    let predicted: Vec<[f64; 4]> = validation
        .iter()
        .map(|s| {
            let dx = k_zx * s.out.a_x; // eq. 6.24 (a_x = dU/dt - V w_z)
            let (df, dr) = (k_zyf * s.out.a_y, k_zyr * s.out.a_y); // eqs 6.25-6.26
            [0.5 * (fz_f0 - dx) - df, 0.5 * (fz_f0 - dx) + df, 0.5 * (fz_r0 + dx) - dr, 0.5 * (fz_r0 + dx) + dr]
            // eqs 6.20-6.23
        })
        .collect();
    let mut prediction_error = [0.0; 4];
    for (i, e) in prediction_error.iter_mut().enumerate() {
        let n = validation.len().max(1) as f64;
        let rms =
            (validation.iter().zip(&predicted).map(|(s, p)| (p[i] - s.out.fz[i]).powi(2)).sum::<f64>() / n).sqrt();
        let mean = validation.iter().map(|s| s.out.fz[i]).sum::<f64>() / n;
        *e = rms / mean;
    }

    // Steering-limit table and 90 deg turns (Fig. 5.12-5.13).
    let steering_limit = limits::SteeringLimit {
        min_tire_load: settings.min_tire_load,
        ramp_rate_deg_s: settings.ramp_rate_deg_s,
        speeds: settings.speeds.clone(),
        delta_max_deg: delta_max.clone(),
        pedal_delta_max_deg: Some(pedal_delta_max),
    };
    let mut turns = Vec::new();
    for &u in &settings.turn_speeds {
        let d = limits::interp(&settings.speeds, &delta_max, u).to_radians();
        let (t, path) = manoeuvres::ninety_degree_turn(fmu, u, d)?;
        turns.push((u, t, path));
        tick(1);
    }
    let md = fmu.description();
    let limits = Limits {
        source: limits::Source {
            fmu_guid: md.guid.clone(),
            model_name: md.model_name.clone(),
            command: command.to_string(),
        },
        steering_limit,
        acceleration: limits::Acceleration { a_max_coeffs, a_min_coeffs, a_max_range, a_min_range, top_speed },
        load_transfer: limits::LoadTransfer { fz_f0, fz_r0, k_zx, k_zyf, k_zyr },
        prediction: limits::Prediction {
            speeds: settings.turn_speeds.clone(),
            t_min: turns.iter().map(|t| t.1).collect(),
            r_min: turns.iter().map(|t| t.0 * t.1).collect(),
        },
    };
    let mut ch = Characterization {
        settings: settings.clone(),
        limits,
        min_load,
        pedal_min_load,
        cycle: (cycle, brake_start),
        a_max_bins,
        a_min_bins,
        kzx_points,
        kzy_run,
        validation,
        predicted,
        prediction_error,
        turns,
        checks: Vec::new(),
    };
    ch.checks = checks(&ch);
    Ok(ch)
}

/// The comparison with the thesis's derived figures and the bands of docs/thesis-numbers.md.
pub fn checks(ch: &Characterization) -> Vec<Check> {
    let l = &ch.limits;
    let mut out = Vec::new();
    let mut push = |figure: &str, thesis: String, ours: String, band: &str, inside: bool| {
        out.push(Check { figure: figure.into(), thesis, ours, band: band.into(), inside });
    };
    for (u, d) in thesis::DELTA_MAX {
        if u < l.steering_limit.speeds[0] - 1e-9 || u > *l.steering_limit.speeds.last().unwrap() + 1e-9 {
            continue;
        }
        let ours = l.delta_max(u).to_degrees();
        push(
            &format!("delta_max at {u} m/s (Fig. 5.2) [deg]"),
            format!("{d:.2}"),
            format!("{ours:.2}"),
            "+/-20 %",
            (ours / d - 1.0).abs() <= 0.2,
        );
    }
    let lt = &l.load_transfer;
    push(
        "K_zx (Fig. 6.3) [N/(m/s^2)]",
        format!("{}", thesis::K_ZX),
        format!("{:.0}", lt.k_zx),
        "+/-15 %",
        (lt.k_zx / thesis::K_ZX - 1.0).abs() <= 0.15,
    );
    push(
        "K_zyf (Fig. 6.4) [N/(m/s^2)]",
        format!("{}", thesis::K_ZYF),
        format!("{:.0}", lt.k_zyf),
        "+/-20 %",
        (lt.k_zyf / thesis::K_ZYF - 1.0).abs() <= 0.2,
    );
    push(
        "K_zyr (Fig. 6.4) [N/(m/s^2)]",
        format!("{}", thesis::K_ZYR),
        format!("{:.0}", lt.k_zyr),
        "+/-20 %",
        (lt.k_zyr / thesis::K_ZYR - 1.0).abs() <= 0.2,
    );
    push("K_zyr > K_zyf", "holds".into(), format!("{}", lt.k_zyr > lt.k_zyf), "holds", lt.k_zyr > lt.k_zyf);
    push(
        "static axle loads F_zf0 > F_zr0 [N]",
        "holds".into(),
        format!("{:.0} > {:.0}", lt.fz_f0, lt.fz_r0),
        "holds",
        lt.fz_f0 > lt.fz_r0,
    );
    let dev = |c: &[f64; 4], t: &[f64; 4], lo: f64, hi: f64| -> (f64, f64) {
        (0..=100)
            .map(|i| lo + (hi - lo) * i as f64 / 100.0)
            .map(|u| (u, (fit::polyval(c, u) - fit::polyval(t, u)).abs()))
            .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a })
    };
    let (u1, d1) = dev(&l.acceleration.a_max_coeffs, &thesis::A_MAX, 5.0, 25.0);
    let at = |c: &[f64; 4]| [5.0, 10.0, 15.0, 20.0, 25.0].map(|u| format!("{:.2}", fit::polyval(c, u))).join(" ");
    push(
        "a_x,max(U) at 5/10/15/20/25 m/s (eq. 6.17) [m/s^2]",
        at(&thesis::A_MAX),
        format!("{} (max dev {d1:.2} at {u1:.1} m/s)", at(&l.acceleration.a_max_coeffs)),
        "+/-0.4 m/s^2 over 5-25 m/s",
        d1 <= 0.4,
    );
    let (u2, d2) = dev(&l.acceleration.a_min_coeffs, &thesis::A_MIN, 5.0, 29.0);
    let at2 = |c: &[f64; 4]| [5.0, 10.0, 20.0, 29.0].map(|u| format!("{:.2}", fit::polyval(c, u))).join(" ");
    push(
        "a_x,min(U) at 5/10/20/29 m/s (eq. 6.18) [m/s^2]",
        at2(&thesis::A_MIN),
        format!("{} (max dev {d2:.2} at {u2:.1} m/s)", at2(&l.acceleration.a_min_coeffs)),
        "+/-0.5 m/s^2 over 5-29 m/s",
        d2 <= 0.5,
    );
    let ts = l.acceleration.top_speed;
    push(
        "top speed, full throttle (Fig. 6.1) [m/s]",
        "about 29".into(),
        format!("{ts:.2}"),
        "27.5 to 30.5",
        (27.5..=30.5).contains(&ts),
    );
    let e = ch.prediction_error;
    let emax = e.iter().copied().fold(0.0, f64::max);
    let pr = &l.prediction;
    let u100 = pr
        .r_min
        .windows(2)
        .zip(pr.speeds.windows(2))
        .find(|(r, _)| r[0] <= 100.0 && r[1] > 100.0)
        .map(|(r, u)| u[0] + (100.0 - r[0]) / (r[1] - r[0]) * (u[1] - u[0]));
    if let Some(u) = u100 {
        push(
            "speed whose 90 deg turn fits 100 m of LIDAR range (Fig. 5.13b) [m/s]",
            "about 17".into(),
            format!("{u:.1}"),
            "no band given",
            true,
        );
    }
    push(
        "wheel-load prediction error (Fig. 6.5), RMS / mean load",
        "about 5 %".into(),
        format!("rl {:.1} %, worst tire {:.1} %", 100.0 * e[2], 100.0 * emax),
        "<= 10 %",
        emax <= 0.10,
    );
    out
}

/// The comparison as a Markdown table.
pub fn checks_markdown(checks: &[Check]) -> String {
    let mut s = String::from("| figure | thesis | ours | band | inside |\n|---|---|---|---|---|\n");
    for c in checks {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            c.figure,
            c.thesis,
            c.ours,
            c.band,
            if c.inside { "yes" } else { "NO" }
        ));
    }
    s
}

/// Write the limits file, the CSVs of the raw sweeps, the figures and the report into `dir`.
pub fn write_outputs(ch: &Characterization, dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut written = Vec::new();
    let mut put = |name: &str, text: String| -> Result<()> {
        let p = dir.join(name);
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))?;
        written.push(p);
        Ok(())
    };
    put("limits.toml", ch.limits.to_toml())?;
    let mut s = String::from("speed [m/s],steering [deg],min_tire_load [N],min_tire_load_pedal [N]\n");
    for ((u, row), prow) in ch.settings.speeds.iter().zip(&ch.min_load).zip(&ch.pedal_min_load) {
        for ((a, m), pm) in ch.settings.angles_deg.iter().zip(row).zip(prow) {
            s.push_str(&format!("{u},{a},{m},{pm}\n"));
        }
    }
    put("liftoff_map.csv", s)?;
    let sl = &ch.limits.steering_limit;
    let mut s = String::from("speed [m/s],delta_max [deg],delta_max_pedal [deg]\n");
    for (i, (u, d)) in sl.speeds.iter().zip(&sl.delta_max_deg).enumerate() {
        let p = sl.pedal_delta_max_deg.as_ref().map_or(f64::NAN, |p| p[i]);
        s.push_str(&format!("{u},{d},{p}\n"));
    }
    put("steering_limit.csv", s)?;
    let series = |rec: &[Sample]| {
        let mut s = String::from("time [s],U [m/s],a_x [m/s2],a_y [m/s2],steering_angle [rad],throttle [1],brake [1],Fz_fl [N],Fz_fr [N],Fz_rl [N],Fz_rr [N]\n");
        for r in rec {
            let o = &r.out;
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{},{}\n",
                r.t,
                o.u,
                o.a_x,
                o.a_y,
                r.inputs.steering_angle,
                r.inputs.throttle,
                r.inputs.brake,
                o.fz[0],
                o.fz[1],
                o.fz[2],
                o.fz[3]
            ));
        }
        s
    };
    put("accel_cycle.csv", series(&ch.cycle.0))?;
    put("lateral_transfer_run.csv", series(&ch.kzy_run))?;
    let mut s = String::from("a_x [m/s2],U [m/s],delta_Fzx [N]\n");
    for p in &ch.kzx_points {
        s.push_str(&format!("{},{},{}\n", p.0, p.1, p.2));
    }
    put("longitudinal_transfer.csv", s)?;
    let mut s = String::from("time [s],Fz_fl [N],Fz_fr [N],Fz_rl [N],Fz_rr [N],Fz_fl_pred [N],Fz_fr_pred [N],Fz_rl_pred [N],Fz_rr_pred [N]\n");
    for (r, p) in ch.validation.iter().zip(&ch.predicted) {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            r.t, r.out.fz[0], r.out.fz[1], r.out.fz[2], r.out.fz[3], p[0], p[1], p[2], p[3]
        ));
    }
    put("load_prediction_check.csv", s)?;
    let mut s = String::from("speed [m/s],t_min [s],r_min [m]\n");
    for (u, t, _) in &ch.turns {
        s.push_str(&format!("{u},{t},{}\n", u * t));
    }
    put("prediction_limits.csv", s)?;
    let mut pngs = Vec::new();
    for (name, svg) in figures::all(ch) {
        let png = dir.join(name.replace(".svg", ".png"));
        crate::report::png::write_png(&svg, &png)?;
        put(&name, svg)?;
        pngs.push(png);
    }
    put(
        "report.md",
        format!("# Plant characterisation\n\n`{}`\n\n{}", ch.limits.source.command, checks_markdown(&ch.checks)),
    )?;
    put("checks.json", serde_json::to_string_pretty(&ch.checks)?)?;
    written.extend(pngs);
    Ok(written)
}

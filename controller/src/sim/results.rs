//! The files of a closed-loop run: `time_series.csv` (units in the header), `summary.json`,
//! `scenario.json` (the resolved scenario), `solves.csv` (every OCP), `plans.json` and the
//! figure `plot.svg` / `plot.png` (trajectory over the obstacles with the planned
//! trajectories, steering with its bounds, speed, tire loads).

use super::closed_loop::{LowLevel, RunConfig, RunResult};
use crate::report::svg::{Panel, Series};
use crate::report::trajectory;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// The figure of a run.
pub fn run_figure(res: &RunResult, cfg: &RunConfig) -> String {
    let t: Vec<f64> = res.samples.iter().map(|s| s.t).collect();
    let mut planned_x = Vec::new();
    let mut planned_y = Vec::new();
    for p in &res.plans {
        for &(x, y) in &p.path {
            planned_x.push(x);
            planned_y.push(y);
        }
        planned_x.push(f64::NAN);
        planned_y.push(f64::NAN);
    }
    let sc = &cfg.scenario;
    let mut traj = Panel {
        title: format!(
            "{}: {:?}, U0 = {} m/s, R_LIDAR = {} m",
            sc.name, res.summary.outcome, cfg.speed, cfg.lidar_range
        ),
        x_label: "x [m]".into(),
        y_label: "y [m]".into(),
        series: vec![
            Series::new("planned at each step", planned_x, planned_y).dashed(),
            Series::new(
                "driven (front centre)",
                res.samples.iter().map(|s| s.out.x).collect(),
                res.samples.iter().map(|s| s.out.y).collect(),
            ),
            Series::new("target", vec![sc.target.x], vec![sc.target.y]).markers(),
        ],
        equal_aspect: true,
        polygons: sc.obstacle_polygons().iter().map(|p| p.iter().map(|q| (q.x, q.y)).collect()).collect(),
        view: None,
    };
    if let Some(h) = sc.target.psi_deg {
        let (s, c) = h.to_radians().sin_cos();
        traj.series.push(Series::new(
            "target heading",
            vec![sc.target.x - 10.0 * c, sc.target.x + 10.0 * c],
            vec![sc.target.y - 10.0 * s, sc.target.y + 10.0 * s],
        ));
    }
    let (t0, t1) = (0.0, t.last().copied().unwrap_or(1.0));
    let mut steer_series =
        vec![Series::new("command", t.clone(), res.samples.iter().map(|s| s.steering.to_degrees()).collect())];
    if let Some(dm) = res.steering_limit.map(f64::to_degrees) {
        steer_series.push(
            Series::new(
                format!("+/- delta_max = {dm:.2} deg"),
                vec![t0, t1, f64::NAN, t0, t1],
                vec![dm, dm, f64::NAN, -dm, -dm],
            )
            .dashed(),
        );
    }
    let steer = Panel {
        title: "Road-wheel steering angle".into(),
        x_label: "time [s]".into(),
        y_label: "delta [deg]".into(),
        series: steer_series,
        ..Default::default()
    };
    let speed = Panel {
        title: "Longitudinal speed".into(),
        x_label: "time [s]".into(),
        y_label: "U [m/s]".into(),
        series: vec![Series::new("", t.clone(), res.samples.iter().map(|s| s.out.u).collect())],
        ..Default::default()
    };
    let names = ["Fz_fl", "Fz_fr", "Fz_rl", "Fz_rr"];
    let mut loads: Vec<Series> =
        (0..4).map(|i| Series::new(names[i], t.clone(), res.samples.iter().map(|s| s.out.fz[i]).collect())).collect();
    loads.push(Series::new(format!("{} N", cfg.soft_load), vec![t0, t1], vec![cfg.soft_load; 2]).dashed());
    let loads = Panel {
        title: "Tire vertical loads".into(),
        x_label: "time [s]".into(),
        y_label: "F_z [N]".into(),
        series: loads,
        ..Default::default()
    };
    let mut panels = vec![steer, speed, loads];
    if res.summary.low_level == LowLevel::Pedal {
        panels.extend(pedal_panels(res, (t0, t1)));
    }
    // The view fitted to the driven and planned paths, the target and the obstacles near
    // them; the layout (trajectory beside or above the time series) follows its shape.
    let points: Vec<(f64, f64)> =
        traj.series.iter().flat_map(|s| s.x.iter().copied().zip(s.y.iter().copied())).collect();
    traj.view = trajectory::fit_view(&points, &traj.polygons, trajectory::NEAR);
    trajectory::run_layout(
        &format!("Closed loop: {} controller on the 14-DoF plant FMU ({})", res.summary.controller, sc.name),
        &traj,
        &panels,
    )
}

/// The panels of a pedal-mode run (Ch. 6): reference vs actual speed, throttle, brake and
/// gear, the plant's rear tire loads beside the predicted ones with F_z,threshold, and T_p
/// per step.
fn pedal_panels(res: &RunResult, (t0, t1): (f64, f64)) -> Vec<Panel> {
    let t: Vec<f64> = res.samples.iter().map(|s| s.t).collect();
    let col = |f: &dyn Fn(&super::closed_loop::Sample) -> f64| res.samples.iter().map(f).collect::<Vec<f64>>();
    let speed = Panel {
        title: "Reference and actual speed".into(),
        x_label: "time [s]".into(),
        y_label: "U [m/s]".into(),
        series: vec![
            Series::new("reference", t.clone(), col(&|s| s.speed_ref)).dashed(),
            Series::new("actual", t.clone(), col(&|s| s.out.u)),
        ],
        ..Default::default()
    };
    let pedals = Panel {
        title: "Throttle, brake and gear / 4".into(),
        x_label: "time [s]".into(),
        y_label: "[1]".into(),
        series: vec![
            Series::new("throttle", t.clone(), col(&|s| s.throttle)),
            Series::new("brake", t.clone(), col(&|s| s.brake)),
            Series::new("gear / 4", t.clone(), col(&|s| s.out.gear as f64 / 4.0)).dashed(),
        ],
        ..Default::default()
    };
    let predicted = super::closed_loop::executed_rear_loads(&res.plans, t1);
    let pt: Vec<f64> = predicted.iter().map(|(t, _)| *t).collect();
    let (prl, prr) = (predicted.iter().map(|(_, l)| l[0]).collect(), predicted.iter().map(|(_, l)| l[1]).collect());
    let mut loads = vec![
        Series::new("Fz_rl plant", t.clone(), col(&|s| s.out.fz[2])),
        Series::new("Fz_rr plant", t.clone(), col(&|s| s.out.fz[3])),
    ];
    if !pt.is_empty() {
        loads.push(Series::new("Fz_rl predicted", pt.clone(), prl).dashed());
        loads.push(Series::new("Fz_rr predicted", pt, prr).dashed());
    }
    if let Some(th) = res.summary.controller_settings.pointer("/formulation/fz_threshold").and_then(|v| v.as_f64()) {
        loads.push(Series::new(format!("F_z,threshold {th} N"), vec![t0, t1], vec![th; 2]).dashed());
        let margin = res.summary.controller_settings.pointer("/formulation/fz_margin").and_then(|v| v.as_f64());
        if let Some(m) = margin.filter(|m| *m > 0.0) {
            let floor = th + m;
            loads.push(Series::new(format!("planned floor {floor} N"), vec![t0, t1], vec![floor; 2]).dashed());
        }
    }
    let loads = Panel {
        title: "Rear tire loads: plant and predicted".into(),
        x_label: "time [s]".into(),
        y_label: "F_z [N]".into(),
        series: loads,
        ..Default::default()
    };
    let mut panels = vec![speed, pedals, loads];
    let steps: Vec<&crate::mpc::StepPlan> = res.plans.iter().filter(|p| p.failsafe.is_none()).collect();
    if !steps.is_empty() {
        panels.push(Panel {
            title: "Prediction horizon T_p per step".into(),
            x_label: "time [s]".into(),
            y_label: "T_p [s]".into(),
            series: vec![Series::new(
                "",
                steps.iter().map(|p| p.t).collect(),
                steps.iter().map(|p| p.horizon).collect(),
            )
            .markers()],
            ..Default::default()
        });
    }
    panels
}

/// Write every file of a run into `dir`.
pub fn write(res: &RunResult, cfg: &RunConfig, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut written = Vec::new();
    let mut put = |name: &str, bytes: Vec<u8>| -> Result<()> {
        let p = dir.join(name);
        std::fs::write(&p, bytes).with_context(|| format!("cannot write {}", p.display()))?;
        written.push(p);
        Ok(())
    };
    // Pedal mode adds the speed reference and the pedals; torque mode keeps the Ch. 5 columns.
    let pedal = res.summary.low_level == LowLevel::Pedal;
    let mut s = String::from("t [s],x [m],y [m],X [m],Y [m],psi [rad],U [m/s],V [m/s],yaw_rate [rad/s],a_x [m/s2],a_y [m/s2],steering_angle [rad],drive_torque [N.m],Fz_fl [N],Fz_fr [N],Fz_rl [N],Fz_rr [N],clearance [m],footprint_clearance [m]");
    if pedal {
        s.push_str(",speed_ref [m/s],throttle [1],brake [1],brake_pressure [Pa],gear [1],engine_speed [rad/s]");
    }
    s.push('\n');
    for r in &res.samples {
        let o = &r.out;
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.t,
            o.x,
            o.y,
            o.cog_x,
            o.cog_y,
            o.psi,
            o.u,
            o.v,
            o.yaw_rate,
            o.a_x,
            o.a_y,
            r.steering,
            r.drive_torque,
            o.fz[0],
            o.fz[1],
            o.fz[2],
            o.fz[3],
            r.clearance,
            r.footprint_clearance
        ));
        if pedal {
            s.push_str(&format!(
                ",{},{},{},{},{},{}",
                r.speed_ref, r.throttle, r.brake, o.brake_pressure, o.gear, o.engine_speed
            ));
        }
        s.push('\n');
    }
    put("time_series.csv", s.into_bytes())?;
    put("summary.json", serde_json::to_vec_pretty(&res.summary)?)?;
    let sc = &cfg.scenario;
    let obstacles: Vec<Vec<[f64; 2]>> =
        sc.obstacle_polygons().iter().map(|p| p.iter().map(|q| [q.x, q.y]).collect()).collect();
    let scenario = serde_json::json!({
        "name": sc.name,
        "description": sc.description,
        "start": { "x": sc.start.x, "y": sc.start.y, "psi_deg": sc.start.psi_deg, "speed": cfg.speed },
        "target": { "x": sc.target.x, "y": sc.target.y, "heading": sc.target.psi_deg },
        "lidar": { "range": cfg.lidar_range, "resolution_deg": sc.lidar.resolution_deg, "noise": sc.lidar.noise, "seed": sc.lidar.seed },
        "safety_margin": sc.params.safety_margin,
        "obstacles": obstacles,
    });
    put("scenario.json", serde_json::to_vec_pretty(&scenario)?)?;
    let mut s = String::from("t [s],terminal_region,regions,status,objective,iterations,solve_ms [ms],start\n");
    for r in &res.solves {
        let start = serde_json::to_value(r.start).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{start}\n",
            r.t, r.terminal, r.regions, r.status, r.objective, r.iterations, r.solve_ms
        ));
    }
    put("solves.csv", s.into_bytes())?;
    put("plans.json", serde_json::to_vec(&res.plans)?)?;
    let svg = run_figure(res, cfg);
    put("plot.png", crate::report::png::svg_to_png(&svg, 1.0)?)?;
    put("plot.svg", svg.into_bytes())?;
    Ok(written)
}

//! `agv study robustness`: the Ch. 7 study on the batch runner ([`crate::batch::robustness`]):
//! uncertain plants x the formulations MPC0-MPC4, or the state-measurement noise study.

use super::run::RunArgs;
use super::study::BatchArgs;
use crate::batch::{self, robustness};
use crate::fmu::Fmu;
use crate::ocp::robust::RobustKind;
use crate::robust::{lhd, ParamSet};
use crate::sim::closed_loop::{self, Outcome};
use crate::sim::results;
use anyhow::{Context, Result};
use clap::{Args, Parser, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Which plants `agv study robustness` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlantsKind {
    /// The optimised Latin-hypercube design (Sec. 7.2; Tables 7.6-7.7).
    Lhd,
    /// The nominal plant and the worst cases S1-S6 (Tables 7.3-7.4; Table 7.8).
    WorstCases,
    /// The nominal plant with state-measurement noise, MPC0 (Sec. 7.3).
    Noise,
}

/// Arguments of `agv study robustness`.
#[derive(Debug, Args)]
pub struct RobustnessArgs {
    /// The plants: lhd, worst-cases or noise.
    #[arg(long, value_enum, default_value_t = PlantsKind::Lhd)]
    pub plants: PlantsKind,
    /// Number of LHD plants, or of noise runs.
    #[arg(long, default_value_t = 50)]
    pub n: usize,
    /// Seed of the LHD's optimisation, or of the first noise run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// An LHD design file (CSV with Table 7.1's columns, as `lhd::Design::to_csv` writes)
    /// instead of the optimised design of --seed.
    #[arg(long, value_name = "CSV")]
    pub design: Option<PathBuf>,
    /// With --plants worst-cases: the sets, comma-separated (names S0-S6 or .json files)
    /// [default: S0,S1,...,S6].
    #[arg(long, value_delimiter = ',')]
    pub sets: Vec<String>,
    /// The formulations, comma-separated [default: mpc0,...,mpc4; noise: mpc0].
    #[arg(long, value_enum, value_delimiter = ',')]
    pub formulations: Vec<RobustKind>,
    /// The scenario every run drives.
    #[arg(long, default_value = "ch7")]
    pub scenario: String,
    /// p_traj and p_load of the formulations [default: S1, S2].
    #[arg(long, value_name = "SET")]
    pub traj_set: Option<ParamSet>,
    #[arg(long, value_name = "SET")]
    pub load_set: Option<ParamSet>,
    /// NLP solver of the OCPs (the robust controller's: the interior point, then the SQP
    /// where it fails; docs/results/robustness.md).
    #[arg(long, value_enum, default_value_t = crate::mpc::robust::NLP_SOLVER)]
    pub nlp_solver: crate::nlp::NlpSolverKind,
    /// Wall-time budget of one OCP solve [s] [default: the controller's, 1 s].
    #[arg(long)]
    pub solve_budget: Option<f64>,
    /// Prediction margin [N] on F_z,threshold in the OCPs' rear-load constraint [default: the
    /// robust controller's, 0: the thesis's constraint].
    #[arg(long)]
    pub fz_margin: Option<f64>,
    /// Pedal feed-forward: the slope of the reference speed or the plan's a_x
    /// (`agv run --feed-forward`).
    #[arg(long, value_enum, default_value_t = closed_loop::FeedForwardSource::Slope)]
    pub feed_forward: closed_loop::FeedForwardSource,
    /// The plant FMU.
    #[arg(long, default_value = "target/fmu/agv_plant.fmu")]
    pub fmu: PathBuf,
    /// Output directory [default: results/study/robustness-<plants>].
    #[arg(short, long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub batch: BatchArgs,
}

/// `agv run`'s flags, parsed for the runs of a study (the same defaults and checks).
#[derive(Parser)]
struct RunArgsParser {
    #[command(flatten)]
    run: RunArgs,
}

/// The study of the flags.
pub fn study_of(args: &RobustnessArgs) -> Result<robustness::Study> {
    anyhow::ensure!(args.n >= 1, "--n 0: at least one plant");
    let plants = match args.plants {
        PlantsKind::Lhd => match &args.design {
            Some(p) => {
                let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
                let d = lhd::Design::from_csv(&text, &crate::robust::names())
                    .with_context(|| format!("{}: not a design of Table 7.1's parameters", p.display()))?;
                robustness::Plants::Lhd { n: d.samples.len(), seed: 0, samples: d.samples }
            }
            None => robustness::Study::lhd_plants(args.n, args.seed)?,
        },
        PlantsKind::WorstCases => {
            let names: Vec<String> =
                if args.sets.is_empty() { (0..=6).map(|k| format!("S{k}")).collect() } else { args.sets.clone() };
            for n in &names {
                n.parse::<ParamSet>().with_context(|| format!("--sets {n}"))?;
            }
            robustness::Plants::Named { names }
        }
        PlantsKind::Noise => robustness::Plants::Noise { n: args.n, seed: args.seed },
    };
    let formulations = if !args.formulations.is_empty() {
        args.formulations.clone()
    } else if args.plants == PlantsKind::Noise {
        vec![RobustKind::Mpc0]
    } else {
        RobustKind::ALL.to_vec()
    };
    let rs = crate::mpc::robust::RobustSettings::thesis(RobustKind::Mpc4);
    if let Some(b) = args.solve_budget {
        crate::scenario::checks::solve_budget(b, "--solve-budget")?;
    }
    crate::scenario::Scenario::load(&args.scenario)?;
    Ok(robustness::Study {
        plants,
        formulations,
        scenario: args.scenario.clone(),
        traj_set: args.traj_set.unwrap_or(rs.traj_set),
        load_set: args.load_set.unwrap_or(rs.load_set),
        nlp_solver: args.nlp_solver,
        solve_budget: args.solve_budget,
        run_budget: args.batch.run_budget,
        fz_margin: args.fz_margin,
        feed_forward: args.feed_forward,
    })
}

/// Run `agv study robustness`.
pub fn run(args: RobustnessArgs, quiet: bool) -> Result<u8> {
    let study = study_of(&args)?;
    let opts = args.batch.options("robustness", quiet)?;
    let kind = match args.plants {
        PlantsKind::Lhd => "lhd",
        PlantsKind::WorstCases => "worst-cases",
        PlantsKind::Noise => "noise",
    };
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from(format!("results/study/robustness-{kind}")));
    batch::ensure_manifest(&out, &study.manifest())?;
    let fmu = Fmu::open(&args.fmu).with_context(|| super::fmu::open_plant_context(&args.fmu))?;
    let report = batch::run(&out, &study.runs()?, &opts, |spec, ctx| robust_run(&study, &fmu, spec, ctx))?;
    let mut stdout = std::io::stdout().lock();
    if !super::study::print_batch_report(&mut stdout, &report, &opts, &out)? {
        return Ok(0);
    }
    let found = batch::collect(std::slice::from_ref(&out))?;
    let records: Vec<batch::Record> = found.iter().map(|r| r.0.clone()).collect();
    let t = robustness::tables(&study, &records);
    write_tables(&out, &t)?;
    write_figures(&out, &study, &found)?;
    writeln!(stdout, "{}\n{}", t.md, t.timing)?;
    writeln!(stdout, "results: {}", out.display())?;
    Ok(0)
}

/// Write a study's table files into `out` (each atomically).
pub fn write_tables(out: &Path, t: &robustness::Tables) -> Result<()> {
    super::study::write_atomic(
        out,
        &[
            ("table.md", t.md.clone().into_bytes()),
            ("table.csv", t.csv.clone().into_bytes()),
            ("summary.json", serde_json::to_vec_pretty(&t.summary)?),
            ("timing.md", t.timing.clone().into_bytes()),
        ],
    )
}

/// Points of a curve.
type Curve = Vec<(f64, f64)>;

/// A run's path (x, y) and least rear tire load against time, every 0.1 s of its
/// `time_series.csv`.
fn run_series(dir: &Path) -> Result<(Curve, Curve)> {
    let table = crate::report::timeseries::Table::read(&dir.join("time_series.csv"))?;
    let col = |name: &str| table.col(name).with_context(|| format!("{}: no column {name}", dir.display()));
    let (t, x, y, rl, rr) = (col("t")?, col("x")?, col("y")?, col("Fz_rl")?, col("Fz_rr")?);
    let every = (0..t.len()).step_by(10);
    let path = every.clone().map(|i| (x[i], y[i])).collect();
    let load = every.map(|i| (t[i], rl[i].min(rr[i]))).collect();
    Ok((path, load))
}

/// Figs. 7.14-7.16: per formulation, every run's path over the field and its least rear
/// tire load against time, the failed runs (any issue of Sec. 7.2) in red; `figure-<mpcN>.svg`
/// and `.png` in `out`. Drawn from the runs' files, so merged shards draw the same figures.
pub fn write_figures(out: &Path, study: &robustness::Study, found: &[(batch::Record, PathBuf)]) -> Result<()> {
    use crate::report::svg::{figure, Panel, Series};
    let mut obstacles: Option<Vec<Vec<(f64, f64)>>> = None;
    for &k in &study.formulations {
        let mut runs: Vec<(&batch::Record, &PathBuf, robustness::RobustRun)> = found
            .iter()
            .filter(|(r, _)| r.status == batch::Status::Done)
            .filter_map(|(r, d)| {
                serde_json::from_value::<robustness::RobustRun>(r.data.clone()).ok().map(|x| (r, d, x))
            })
            .filter(|(_, _, x)| x.formulation == k)
            .collect();
        if runs.is_empty() {
            continue;
        }
        runs.sort_by_key(|(r, _, _)| r.index);
        if obstacles.is_none() {
            let sc: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(runs[0].1.join("scenario.json"))?)?;
            obstacles = serde_json::from_value::<Vec<Vec<[f64; 2]>>>(sc["obstacles"].clone())
                .ok()
                .map(|o| o.iter().map(|p| p.iter().map(|q| (q[1], q[0])).collect()).collect());
        }
        let mut traj = Panel {
            title: "paths (lateral scale exaggerated)".into(),
            x_label: "y [m]".into(),
            y_label: "x [m]".into(),
            polygons: obstacles.clone().unwrap_or_default(),
            ..Default::default()
        };
        let mut load = Panel {
            title: "least rear tire load".into(),
            x_label: "t [s]".into(),
            y_label: "F_z [N]".into(),
            ..Default::default()
        };
        let failed = runs.iter().filter(|r| r.2.issues.any()).count();
        let (mut first_ok, mut first_failed) = (true, true);
        // The clean runs first, so the failed ones are drawn over them.
        runs.sort_by_key(|r| r.2.issues.any());
        for (_, dir, run) in &runs {
            let (path, fz) = run_series(dir)?;
            let bad = run.issues.any();
            let (color, first) = if bad { ("#d62728", &mut first_failed) } else { ("#7aa6c8", &mut first_ok) };
            let label = match (*first, bad) {
                (true, true) => format!("failed ({failed})"),
                (true, false) => format!("clean ({})", runs.len() - failed),
                _ => String::new(),
            };
            *first = false;
            let (ys, xs): (Vec<f64>, Vec<f64>) = path.iter().map(|&(x, y)| (y, x)).unzip();
            traj.series.push(Series::new(label.clone(), ys, xs).color(color));
            let (t, f): (Vec<f64>, Vec<f64>) = fz.into_iter().unzip();
            load.series.push(Series::new(label, t, f).color(color));
        }
        let t_end = load.series.iter().flat_map(|s| s.x.last().copied()).fold(0.0, f64::max);
        let fz = crate::robust::manoeuvres::FZ_THRESHOLD;
        load.series.push(Series::new("F_z,threshold", vec![0.0, t_end], vec![fz, fz]).dashed().color("#333333"));
        let title = format!("{} on {}: {} runs, {failed} failed", k.name().to_uppercase(), study.scenario, runs.len());
        let svg = figure(&title, &[traj, load], 1, 1100.0, 340.0);
        let name = format!("figure-{}", k.name());
        let png = crate::report::png::svg_to_png(&svg, 1.0)?;
        super::study::write_atomic(out, &[(&format!("{name}.svg"), svg.into_bytes()), (&format!("{name}.png"), png)])?;
    }
    Ok(())
}

/// The issues of Sec. 7.2 from a run's summary, each judged on its own: the hard ones end
/// the run; a run ended by one is not also counted as an incomplete task (as Table 7.6).
pub fn issues(s: &closed_loop::Summary, cfg: &closed_loop::RunConfig) -> robustness::Issues {
    let collision = s.outcome == Outcome::Collision;
    let lift_off = s.outcome == Outcome::WheelLiftOff;
    robustness::Issues {
        collision,
        lift_off,
        soft_collision: !collision && s.min_clearance < cfg.soft_distance,
        soft_lift_off: !lift_off && s.min_tire_load < cfg.soft_load,
        task_incomplete: !collision
            && !lift_off
            && (s.time_to_target.is_none()
                || s.heading_error_deg.is_some_and(|h| h.abs() >= cfg.heading_tolerance_deg)),
    }
}

/// One run: `agv run --controller robust --formulation K --plant-set P` on the study's
/// scenario, every file of `agv run` in the run's directory.
fn robust_run(
    study: &robustness::Study,
    fmu: &Fmu,
    spec: &batch::RunSpec,
    ctx: &batch::RunContext,
) -> Result<batch::JobOutput> {
    let (plant, kind) = study.run_of(spec.index)?;
    let fmt = |s: &ParamSet| s.factors.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(",");
    let mut argv: Vec<String> = vec![
        "agv-run".into(),
        "--scenario".into(),
        study.scenario.clone(),
        "--controller".into(),
        "robust".into(),
        "--formulation".into(),
        kind.name().into(),
        "--traj-set".into(),
        fmt(&study.traj_set),
        "--load-set".into(),
        fmt(&study.load_set),
        "--plant-set".into(),
        fmt(&plant.set),
        "--nlp-solver".into(),
        study.nlp_solver.to_possible_value().map(|v| v.get_name().to_string()).unwrap_or_default(),
    ];
    if let Some(b) = study.solve_budget {
        argv.extend(["--solve-budget".into(), b.to_string()]);
    }
    if let Some(m) = study.fz_margin {
        argv.extend(["--fz-margin".into(), m.to_string()]);
    }
    if let Some(v) = study.feed_forward.to_possible_value() {
        argv.extend(["--feed-forward".into(), v.get_name().to_string()]);
    }
    let args = RunArgsParser::try_parse_from(&argv).context("the run's settings")?.run;
    let super::run::Setup::Mpc(mut cfg, mut controller) = super::run::setup(&args)? else {
        anyhow::bail!("the robustness study runs the robust NLMPC");
    };
    cfg.state_noise = plant.noise_seed.map(closed_loop::StateNoise::thesis);
    let remaining = ctx.deadline.saturating_duration_since(std::time::Instant::now()).as_secs_f64();
    cfg.wall_budget = Some(remaining);
    let over = |sim_time: f64| robustness::RobustRun {
        plant: plant.label.clone(),
        formulation: kind,
        outcome: None,
        issues: Default::default(),
        time_to_target: None,
        average_speed: None,
        acceleration_effort: 0.0,
        steering_effort_deg_s: 0.0,
        min_tire_load: f64::NAN,
        min_clearance: f64::NAN,
        heading_error_deg: None,
        sim_time,
        ocp_count: 0,
        median_solve_ms: 0.0,
        max_solve_ms: 0.0,
        total_solve_ms: 0.0,
        failsafe_count: 0,
        mpc_steps: 0,
    };
    let res = match closed_loop::run(fmu, &cfg, controller.as_mut()) {
        Ok(res) => res,
        Err(e) => {
            let Some(o) = e.downcast_ref::<closed_loop::OverWallBudget>() else { return Err(e) };
            return Ok(batch::JobOutput {
                status: batch::Status::OverBudget,
                data: serde_json::to_value(over(o.sim_time))?,
            });
        }
    };
    results::write(&res, &cfg, ctx.dir)?;
    let s = &res.summary;
    let path: f64 = res.samples.windows(2).map(|w| (w[1].out.x - w[0].out.x).hypot(w[1].out.y - w[0].out.y)).sum();
    let data = robustness::RobustRun {
        outcome: serde_json::to_value(s.outcome)?.as_str().map(String::from),
        issues: issues(s, &cfg),
        time_to_target: s.time_to_target,
        average_speed: s.time_to_target.map(|t| path / t.max(1e-9)),
        acceleration_effort: s.acceleration_effort,
        steering_effort_deg_s: s.control_effort.to_degrees(),
        min_tire_load: s.min_tire_load,
        min_clearance: s.min_clearance,
        heading_error_deg: s.heading_error_deg,
        sim_time: s.sim_time,
        ocp_count: s.ocp_count,
        median_solve_ms: s.median_solve_ms,
        max_solve_ms: s.max_solve_ms,
        total_solve_ms: s.total_solve_ms,
        failsafe_count: s.failsafe_count,
        mpc_steps: s.mpc_steps,
        ..over(s.sim_time)
    };
    Ok(batch::JobOutput { status: batch::Status::Done, data: serde_json::to_value(data)? })
}

/// `agv study merge` of a robustness study's shards: the tables of every run found.
pub fn merge(dirs: &[PathBuf], out: Option<&Path>, manifest: &serde_json::Value) -> Result<u8> {
    let study = robustness::Study::from_manifest(manifest)
        .with_context(|| format!("{}: the study of its study.json", dirs[0].display()))?;
    let found = batch::collect(dirs)?;
    let out = out.map(Path::to_path_buf).unwrap_or_else(|| dirs[0].clone());
    batch::ensure_manifest(&out, manifest)?;
    let records: Vec<batch::Record> = found.iter().map(|r| r.0.clone()).collect();
    let t = robustness::tables(&study, &records);
    write_tables(&out, &t)?;
    write_figures(&out, &study, &found)?;
    super::study::write_locations(&out, &found)?;
    let total = study.runs()?.len();
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{}", t.md)?;
    writeln!(
        stdout,
        "merged {} run(s) of {} from {} director(ies) into {}",
        records.len(),
        total,
        dirs.len(),
        out.display()
    )?;
    Ok(if records.len() == total { 0 } else { 9 })
}

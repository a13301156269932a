//! `agv study fidelity`: the model-fidelity study of Ch. 3 (the open-loop comparison of
//! Sec. 3.2, the timing of Table 3.1 and the closed-loop runs of Tables 3.2-3.3 on MAP A, B
//! and C), and the exhaustive-search runs of `agv run` on the Ch. 3 maps.

use super::run::RunArgs;
use crate::characterize::Limits;
use crate::fmu::Fmu;
use crate::models::LateralTire;
use crate::report::svg::{figure, Panel, Series};
use crate::scenario::Scenario;
use crate::search::openloop;
use crate::search::study::{self, Overrides, Row};
use crate::search::ModelKind;
use crate::sim::results;
use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Arguments of `agv study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub study: Study,
}

/// The studies.
#[derive(Debug, Subcommand)]
pub enum Study {
    /// The model-fidelity study of Ch. 3: five prediction models in the exhaustive-search
    /// MPC on MAP A, B and C, the open-loop comparison and the timing table.
    Fidelity(FidelityArgs),
}

/// Arguments of `agv study fidelity`.
#[derive(Debug, Args)]
pub struct FidelityArgs {
    /// Prediction models to run, comma-separated [default: all five].
    #[arg(long, value_enum, value_delimiter = ',')]
    pub models: Vec<ModelKind>,
    /// Maps (built-in scenario names or TOML files), comma-separated; "" for none (the open
    /// loop and the timing only).
    #[arg(long, value_delimiter = ',', default_value = "map-a,map-b,map-c")]
    pub maps: Vec<String>,
    /// The plant FMU.
    #[arg(long, default_value = "target/fmu/agv_plant.fmu")]
    pub fmu: PathBuf,
    /// Output directory.
    #[arg(short, long, default_value = "results/study/fidelity")]
    pub out: PathBuf,
    /// Intervals over the prediction horizon n_p [default: 4].
    #[arg(long)]
    pub np: Option<usize>,
    /// Levels of the steering pool n_s [default: 5].
    #[arg(long)]
    pub ns: Option<usize>,
    /// Search threads [default: the available cores].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Runs per model for the timing table (Table 3.1: 10).
    #[arg(long, default_value_t = 10)]
    pub timing_runs: usize,
    /// Skip the open-loop comparison and the timing table.
    #[arg(long)]
    pub closed_loop_only: bool,
    /// Predict the load-transfer variants with the thesis's (2.47)-(2.48) only, without the
    /// drag's load transfer.
    #[arg(long)]
    pub no_drag_load_transfer: bool,
}

/// Run `agv study`.
pub fn run(args: StudyArgs) -> Result<u8> {
    match args.study {
        Study::Fidelity(a) => fidelity(a),
    }
}

/// The 2-DoF variant `agv run`'s model flags name.
fn model_of(args: &RunArgs) -> ModelKind {
    match (args.mpc_tire, args.constant_axle_loads) {
        (LateralTire::Linear, true) => ModelKind::Linear,
        (LateralTire::Linear, false) => ModelKind::LinearLoadTransfer,
        (LateralTire::Pacejka, true) => ModelKind::MagicFormula,
        (LateralTire::Pacejka, false) => ModelKind::MagicFormulaLoadTransfer,
    }
}

/// `agv run` with the exhaustive-search controller: the 2-DoF variant of `--mpc-tire` and
/// `--constant-axle-loads` (the 14-DoF predictor runs through `agv study fidelity
/// --models 14dof`); `--execution` is T_e, `--horizon-max` T_p.
pub fn run_exhaustive(args: &RunArgs, scenario: Scenario, limits: &Limits) -> Result<u8> {
    let fmu = Fmu::open(&args.fmu).with_context(|| super::fmu::open_plant_context(&args.fmu))?;
    let model = model_of(args);
    let o = Overrides {
        tp: args.horizon_max,
        te: args.execution,
        speed: args.speed,
        lidar_range: args.lidar_range,
        time_limit: args.time_limit,
        no_drag_load_transfer: args.no_drag_load_transfer,
        ..Default::default()
    };
    let (cfg, res) = study::run(&fmu, scenario, model, limits, &o)?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!("results/run/{}-{}-{}ms", cfg.scenario.name, model.name(), cfg.speed))
    });
    results::write(&res, &cfg, &out)?;
    let s = &res.summary;
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "{} with {}: {:?} ({}) after {:.2} s; min body clearance {:.2} m; {} steps, median {:.0} ms, max {:.0} ms; {} fall-backs",
        s.scenario,
        model.name(),
        s.outcome,
        s.ended_by,
        s.sim_time,
        s.min_clearance,
        s.mpc_steps,
        s.median_solve_ms,
        s.max_solve_ms,
        s.failsafe_count
    )?;
    writeln!(stdout, "results: {}", out.display())?;
    Ok(super::run::exit_code(s.outcome))
}

fn write(path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// One run's driven path for the map figure: the model, the front-centre points, the outcome.
type DrivenPath = (ModelKind, Vec<(f64, f64)>, String);

/// The five driven trajectories of one map over its obstacles (Figs. 3.3-3.5).
fn map_figure(scenario: &Scenario, runs: &[DrivenPath]) -> String {
    let mut series: Vec<Series> = runs
        .iter()
        .map(|(m, p, outcome)| {
            Series::new(
                format!("{} ({outcome})", m.name()),
                p.iter().map(|q| q.0).collect(),
                p.iter().map(|q| q.1).collect(),
            )
        })
        .collect();
    series.push(Series::new("target", vec![scenario.target.x], vec![scenario.target.y]).markers());
    let panel = Panel {
        title: format!("{}: driven front-centre paths per prediction model", scenario.name),
        x_label: "x [m]".into(),
        y_label: "y [m]".into(),
        series,
        equal_aspect: true,
        polygons: scenario.obstacle_polygons().iter().map(|p| p.iter().map(|q| (q.x, q.y)).collect()).collect(),
        view: None,
    };
    figure(&format!("Model fidelity, {}", scenario.name), &[panel], 1, 900.0, 900.0)
}

fn fidelity(args: FidelityArgs) -> Result<u8> {
    let models = if args.models.is_empty() { ModelKind::ALL.to_vec() } else { args.models.clone() };
    let maps: Vec<Scenario> =
        args.maps.iter().filter(|m| !m.is_empty()).map(|m| Scenario::load(m)).collect::<Result<_>>()?;
    let fmu = Fmu::open(&args.fmu).with_context(|| super::fmu::open_plant_context(&args.fmu))?;
    let limits = Limits::default_hmmwv();
    std::fs::create_dir_all(&args.out).with_context(|| format!("cannot create {}", args.out.display()))?;
    let total = (maps.len() * models.len()) as u64 + if args.closed_loop_only { 0 } else { 2 };
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} fidelity [{bar:40}] {pos}/{len} {msg} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let started = std::time::Instant::now();
    let mut report = String::new();
    if !args.closed_loop_only {
        bar.set_message("open loop (Sec. 3.2)");
        let ol = openloop::compare(&fmu, 30.0)?;
        write(&args.out.join("open_loop.csv"), ol.csv())?;
        let svg = ol.figure();
        crate::report::png::write_png(&svg, &args.out.join("open_loop.png"))?;
        write(&args.out.join("open_loop.svg"), svg)?;
        report.push_str(&ol.summary_md());
        bar.inc(1);
        bar.set_message("timing (Table 3.1)");
        let timing = openloop::timing(&fmu, args.timing_runs.max(1))?;
        report.push_str(&openloop::timing_md(&timing));
        write(&args.out.join("timing.csv"), openloop::timing_csv(&timing))?;
        bar.inc(1);
    }
    let o = Overrides {
        np: args.np,
        ns: args.ns,
        threads: args.threads,
        no_drag_load_transfer: args.no_drag_load_transfer,
        ..Default::default()
    };
    let mut rows = Vec::new();
    for sc in &maps {
        let mut paths = Vec::new();
        for &m in &models {
            bar.set_message(format!("{} with {}", sc.name, m.name()));
            let (cfg, res) = study::run(&fmu, sc.clone(), m, &limits, &o)
                .with_context(|| format!("{} with the {} model", sc.name, m.name()))?;
            let dir = format!("{}-{}", sc.name, m.name());
            results::write(&res, &cfg, &args.out.join(&dir))?;
            let row = Row::new(&sc.name, m, &res, &dir);
            paths.push((m, res.samples.iter().map(|s| (s.out.x, s.out.y)).collect(), format!("{:?}", row.outcome)));
            rows.push(row);
            bar.inc(1);
        }
        let svg = map_figure(sc, &paths);
        crate::report::png::write_png(&svg, &args.out.join(format!("{}.png", sc.name)))?;
        write(&args.out.join(format!("{}.svg", sc.name)), svg)?;
    }
    bar.finish_and_clear();
    let mut md = String::from("# Model-fidelity study (Ch. 3)\n\n");
    md.push_str(&report);
    md.push_str("## Closed loop (Tables 3.2, 3.3)\n\n");
    md.push_str(&study::table_md(&rows));
    md.push_str(&format!("Whole study: {:.0} s wall time.\n", started.elapsed().as_secs_f64()));
    write(&args.out.join("table.md"), &md)?;
    write(&args.out.join("table.csv"), study::table_csv(&rows))?;
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{md}")?;
    writeln!(stdout, "results: {}", args.out.display())?;
    Ok(0)
}

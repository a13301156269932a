//! `agv study fidelity`: the model-fidelity study of Ch. 3 (the open-loop comparison of
//! Sec. 3.2, the timing of Table 3.1 and the closed-loop runs of Tables 3.2-3.3 on MAP A, B
//! and C), and the exhaustive-search runs of `agv run` on the Ch. 3 maps; `agv study
//! random-fields` on the batch runner ([`crate::batch`]) and `agv study merge`.

use super::run::RunArgs;
use crate::batch::{self, random_fields, Options, Shard};
use crate::characterize::Limits;
use crate::control::ControllerKind;
use crate::fmu::Fmu;
use crate::models::LateralTire;
use crate::report::svg::{figure, Panel, Series};
use crate::scenario::checks;
use crate::scenario::random::{self, RunSetting};
use crate::scenario::Scenario;
use crate::search::openloop;
use crate::search::study::{self, Overrides, Row};
use crate::search::ModelKind;
use crate::sim::closed_loop;
use crate::sim::results;
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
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
    /// N random fields (field k from seed S + k), one closed-loop run each on the batch
    /// runner (resumable, parallel, sharded), every failure classified by the full-knowledge
    /// oracle.
    RandomFields(RandomFieldsArgs),
    /// The robustness study of Ch. 7: uncertain plants (the optimised Latin-hypercube design,
    /// or the nominal plant and the worst cases S1-S6) x the formulations MPC0-MPC4, or the
    /// state-measurement noise study, on the batch runner.
    Robustness(super::robustness::RobustnessArgs),
    /// Gather the run directories of a study's shards (or of one output directory) into its
    /// tables.
    Merge(MergeArgs),
}

/// The batch runner's flags, shared by the batch studies.
#[derive(Debug, Clone, Args)]
pub struct BatchArgs {
    /// Parallel runs [default: the available cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only the slice i/n (runs k with k mod n = i, i from 0) [default: from
    /// SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT or JOB_COMPLETION_INDEX with --shard-count,
    /// else the whole study]. A sharded run writes no tables: `agv study merge` does.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// The shard count with an index from JOB_COMPLETION_INDEX (Kubernetes Indexed Jobs)
    /// [default: AGV_SHARD_COUNT].
    #[arg(long)]
    pub shard_count: Option<usize>,
    /// Wall-time budget of one run [s]; a run over it is recorded as over budget.
    #[arg(long, default_value_t = 300.0)]
    pub run_budget: f64,
}

impl BatchArgs {
    /// The shard: `--shard`, else the scheduler's array index (read here, in the CLI only).
    pub fn shard(&self) -> Result<Shard> {
        let env = |k: &str| std::env::var(k).ok().filter(|v| !v.trim().is_empty());
        let num = |k: &str, v: String| -> Result<usize> {
            v.trim().parse::<usize>().with_context(|| format!("{k}={v}: not a non-negative integer"))
        };
        if let Some(s) = &self.shard {
            return Shard::parse(s).with_context(|| format!("--shard {s}"));
        }
        let count_flag = || -> Result<Option<usize>> {
            match (self.shard_count, env("AGV_SHARD_COUNT")) {
                (Some(n), _) => Ok(Some(n)),
                (None, Some(v)) => num("AGV_SHARD_COUNT", v).map(Some),
                (None, None) => Ok(None),
            }
        };
        if let Some(id) = env("SLURM_ARRAY_TASK_ID") {
            let min = env("SLURM_ARRAY_TASK_MIN").map(|v| num("SLURM_ARRAY_TASK_MIN", v)).transpose()?.unwrap_or(0);
            let id = num("SLURM_ARRAY_TASK_ID", id)?;
            let count = match (count_flag()?, env("SLURM_ARRAY_TASK_COUNT")) {
                (Some(n), _) => n,
                (None, Some(v)) => num("SLURM_ARRAY_TASK_COUNT", v)?,
                (None, None) => {
                    anyhow::bail!("SLURM_ARRAY_TASK_ID is set but not SLURM_ARRAY_TASK_COUNT: give --shard-count")
                }
            };
            anyhow::ensure!(id >= min, "SLURM_ARRAY_TASK_ID {id} below SLURM_ARRAY_TASK_MIN {min}");
            return Shard::new(id - min, count).context("the Slurm array task");
        }
        if let Some(id) = env("JOB_COMPLETION_INDEX") {
            let id = num("JOB_COMPLETION_INDEX", id)?;
            let Some(count) = count_flag()? else {
                anyhow::bail!(
                    "JOB_COMPLETION_INDEX is set: give the job's completions as --shard-count or AGV_SHARD_COUNT"
                )
            };
            return Shard::new(id, count).context("the Indexed Job's completion index");
        }
        Ok(Shard::default())
    }

    pub(crate) fn options(&self, label: &str, quiet: bool) -> Result<Options> {
        checks::positive(self.run_budget, "--run-budget", "s")?;
        let jobs = self.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        anyhow::ensure!(jobs >= 1, "--jobs 0: at least one run at a time");
        Ok(Options {
            jobs,
            shard: self.shard()?,
            run_budget: std::time::Duration::from_secs_f64(self.run_budget),
            label: label.to_string(),
            progress: !quiet,
        })
    }
}

/// Arguments of `agv study random-fields`.
#[derive(Debug, Args)]
pub struct RandomFieldsArgs {
    /// Number of fields.
    #[arg(long)]
    pub n: usize,
    /// Seed of field 0; field k uses seed S + k.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The controller: constant-speed (Ch. 5) or variable-speed (Ch. 6, pedal mode).
    #[arg(long, value_enum, default_value_t = ControllerKind::ConstantSpeed)]
    pub controller: ControllerKind,
    /// Start speed U_0 [m/s] (the constant speed; the variable-speed controller's start speed
    /// and U_threshold).
    #[arg(long, default_value_t = 15.0)]
    pub speed: f64,
    /// LIDAR range R_LIDAR [m].
    #[arg(long, default_value_t = 100.0)]
    pub lidar_range: f64,
    #[command(flatten)]
    pub field: super::scenarios::FieldArgs,
    /// Wall-time budget of one OCP solve [s] [default: the controller's, 1 s].
    #[arg(long)]
    pub solve_budget: Option<f64>,
    /// NLP solver of the OCPs [default: `agv run`'s]. Part of the study's manifest: a study
    /// resumes only with the solver it started with.
    #[arg(long, value_enum, default_value_t = crate::mpc::driver::mpc_nlp_settings().solver)]
    pub nlp_solver: crate::nlp::NlpSolverKind,
    /// The plant FMU.
    #[arg(long, default_value = "target/fmu/agv_plant.fmu")]
    pub fmu: PathBuf,
    /// Output directory [default: results/study/random-fields-<controller>-<speed>ms].
    #[arg(short, long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub batch: BatchArgs,
}

/// Arguments of `agv study merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' output directories (each with the same study.json).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the tables [default: the first directory].
    #[arg(short, long)]
    pub out: Option<PathBuf>,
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
    /// Search every branch: no branch-and-bound (the same leaves, more work).
    #[arg(long)]
    pub no_prune: bool,
    /// The branch-and-bound's bound on the predicted front centre's speed, in U_0 [default:
    /// 1.05].
    #[arg(long)]
    pub reach_factor: Option<f64>,
    /// Wall-time budget of one search step [s]: when it runs out, the step takes the best
    /// leaf found so far (recorded as TimeLimit in solves.csv, counted in summary.json's
    /// search_totals.over_budget). Not deterministic [default: none, every search runs to
    /// its end].
    #[arg(long, value_name = "SECONDS")]
    pub search_budget: Option<f64>,
}

/// Run `agv study`.
pub fn run(args: StudyArgs, quiet: bool) -> Result<u8> {
    match args.study {
        Study::Fidelity(a) => fidelity(a),
        Study::RandomFields(a) => random_fields_study(a, quiet),
        Study::Robustness(a) => super::robustness::run(a, quiet),
        Study::Merge(a) => merge(a),
    }
}

/// Write `files` (name, bytes) into `out`, each atomically: a temporary name, then a rename.
pub(crate) fn write_atomic(out: &Path, files: &[(&str, Vec<u8>)]) -> Result<()> {
    for (name, bytes) in files {
        let tmp = out.join(format!("{}{name}", batch::TMP_PREFIX));
        write(&tmp, bytes)?;
        std::fs::rename(&tmp, out.join(name)).with_context(|| format!("cannot write {}", out.join(name).display()))?;
    }
    Ok(())
}

/// Write the three table files of a study into `out`.
fn write_tables(out: &Path, t: &random_fields::Tables) -> Result<()> {
    write_atomic(
        out,
        &[
            ("table.md", t.md.clone().into_bytes()),
            ("table.csv", t.csv.clone().into_bytes()),
            ("summary.json", serde_json::to_vec_pretty(&t.summary)?),
        ],
    )
}

/// Print what a batch did; `false` for a shard, which writes no tables (`agv study merge` does).
pub(crate) fn print_batch_report(
    stdout: &mut impl Write,
    report: &batch::Report,
    opts: &Options,
    out: &Path,
) -> Result<bool> {
    writeln!(
        stdout,
        "{} run(s) of shard {} in {:.0} s ({} done before, {} unfinished removed)",
        report.executed, opts.shard, report.wall_time, report.resumed, report.stale_removed
    )?;
    if !opts.shard.is_whole() {
        writeln!(stdout, "results: {} (shard {}; `agv study merge` writes the tables)", out.display(), opts.shard)?;
        return Ok(false);
    }
    Ok(true)
}

/// `locations.csv` of a merge: where each run is (the tables name runs by id only, so they
/// match an unsharded study).
pub(crate) fn write_locations(out: &Path, found: &[(batch::Record, PathBuf)]) -> Result<()> {
    let mut loc = String::from("run,directory\n");
    for (r, p) in found {
        loc.push_str(&format!("{},{}\n", r.id, p.display()));
    }
    write(&out.join("locations.csv"), loc)
}

fn random_fields_study(args: RandomFieldsArgs, quiet: bool) -> Result<u8> {
    match args.controller {
        ControllerKind::ConstantSpeed => checks::speed(args.speed, "--speed")?,
        ControllerKind::VariableSpeed => checks::variable_speed(args.speed, "--speed")?,
        other => {
            anyhow::bail!("--controller {}: the random-field study runs constant-speed or variable-speed", other.name())
        }
    };
    checks::lidar_range(args.lidar_range, "--lidar-range")?;
    if let Some(b) = args.solve_budget {
        checks::solve_budget(b, "--solve-budget")?;
    }
    let field = args.field.params();
    field.validate()?;
    anyhow::ensure!(args.n >= 1, "--n 0: at least one field");
    let study = random_fields::Study {
        n: args.n,
        seed: args.seed,
        controller: args.controller,
        speed: args.speed,
        lidar_range: args.lidar_range,
        field,
        run_budget: args.batch.run_budget,
        solve_budget: args.solve_budget,
        nlp_solver: args.nlp_solver,
    };
    let opts = args.batch.options("random fields", quiet)?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!("results/study/random-fields-{}-{}ms", args.controller.name(), args.speed))
    });
    batch::ensure_manifest(&out, &study.manifest())?;
    let fmu = Fmu::open(&args.fmu).with_context(|| super::fmu::open_plant_context(&args.fmu))?;
    let limits = Limits::default_hmmwv();
    let report = batch::run(&out, &study.runs(), &opts, |spec, ctx| field_run(&study, &fmu, &limits, spec, ctx))?;
    let mut stdout = std::io::stdout().lock();
    if !print_batch_report(&mut stdout, &report, &opts, &out)? {
        return Ok(0);
    }
    // The tables from the records on disk, as `agv study merge` reads them.
    let records: Vec<batch::Record> = batch::collect(std::slice::from_ref(&out))?.into_iter().map(|r| r.0).collect();
    let t = random_fields::tables(&study, &records);
    write_tables(&out, &t)?;
    writeln!(stdout, "{}", t.md)?;
    writeln!(stdout, "results: {}", out.display())?;
    Ok(0)
}

/// One field: the scenario, the oracle (cached as oracle.json) and the closed-loop run with
/// every file of `agv run`, into the run's directory.
fn field_run(
    study: &random_fields::Study,
    fmu: &Fmu,
    limits: &Limits,
    spec: &batch::RunSpec,
    ctx: &batch::RunContext,
) -> Result<batch::JobOutput> {
    use crate::oracle::{self, OracleSettings, Verdict};
    let seed = study.seed_of(spec.index);
    let setting = RunSetting { controller: study.controller, speed: study.speed, lidar_range: study.lidar_range };
    let sc = random::generate(seed, &study.field, &setting)?;
    let path = ctx.dir.join("scenario.toml");
    write(&path, random::to_toml(&sc)?)?;
    // The controller as `agv run --scenario scenario.toml` builds it, with the study's flags.
    let mut argv = vec!["agv-run".to_string(), "--scenario".into(), path.display().to_string()];
    if let Some(b) = study.solve_budget {
        argv.extend(["--solve-budget".into(), b.to_string()]);
    }
    let solver = study.nlp_solver.to_possible_value().map(|v| v.get_name().to_string()).unwrap_or_default();
    argv.extend(["--nlp-solver".into(), solver]);
    let args = RunArgsParser::try_parse_from(&argv).context("the run's settings")?.run;
    let mut cfg = closed_loop::RunConfig::new(sc.clone(), Some(study.speed), Some(study.lidar_range), limits);
    cfg.low_level = sc.low_level.unwrap_or_default();
    // The steering limit of the low-level mode, as `agv run` takes it.
    let limits = &limits.for_low_level(cfg.low_level);
    let (mut controller, mut os): (Box<dyn crate::control::Controller>, OracleSettings) = match study.controller {
        ControllerKind::VariableSpeed => {
            let c = super::run::variable_speed_controller(&args, &cfg, limits)?;
            // Drivable at all: the oracle at the controller's lowest speed with its own
            // steering and steering-rate bounds (6.12)-(6.14).
            let v = crate::mpc::variable_speed::Config::for_scenario(&sc, study.lidar_range, limits).ocp;
            let mut os = OracleSettings::new(v.u_min, limits);
            (os.delta_max, os.rate_max) = (v.delta_max, v.rate_max);
            (Box::new(c), os)
        }
        _ => {
            let c = super::run::constant_speed_controller(&args, &cfg, limits)?;
            let s = crate::mpc::constant_speed::Config::for_scenario(&sc, study.speed, study.lidar_range, limits).ocp;
            let mut os = OracleSettings::new(study.speed, limits);
            (os.delta_max, os.rate_max, os.sigma) = (s.delta_max, s.rate_max, cfg.sigma);
            (Box::new(c), os)
        }
    };
    cfg.validate()?;
    // The oracle first with the soft distance; a path that keeps it also avoids contact.
    os.clearance = cfg.soft_distance;
    let started = std::time::Instant::now();
    let soft = oracle::search(&sc, &os);
    let contact = if soft.verdict == Verdict::Path {
        soft.clone()
    } else {
        oracle::search(&sc, &OracleSettings { clearance: 0.0, ..os.clone() })
    };
    let oracle_wall = started.elapsed().as_secs_f64();
    write(
        &ctx.dir.join("oracle.json"),
        serde_json::to_vec_pretty(&serde_json::json!({ "contact": contact, "soft": soft, "wall_time": oracle_wall }))?,
    )?;
    let summary = random_fields::OracleSummary { speed: os.speed, contact: contact.verdict, soft: soft.verdict };
    let obstacles = sc.obstacles.len() - study.field.wall_obstacles().len();
    let remaining = ctx.deadline.saturating_duration_since(std::time::Instant::now()).as_secs_f64();
    cfg.wall_budget = Some(remaining);
    let res = match closed_loop::run(fmu, &cfg, controller.as_mut()) {
        Ok(res) => res,
        Err(e) => {
            let Some(over) = e.downcast_ref::<closed_loop::OverWallBudget>() else { return Err(e) };
            let data = random_fields::FieldRun {
                seed,
                obstacles,
                outcome: None,
                ended_by: None,
                sim_time: over.sim_time,
                time_to_target: None,
                min_clearance: None,
                min_tire_load: None,
                oracle: summary,
                account: None,
            };
            return Ok(batch::JobOutput { status: batch::Status::OverBudget, data: serde_json::to_value(data)? });
        }
    };
    results::write(&res, &cfg, ctx.dir)?;
    let s = &res.summary;
    // A contact failure's one question more: is there a way that keeps the planning margin
    // (l_SM less the body's half-width) between the body and every obstacle?
    use crate::sim::closed_loop::Outcome;
    let margin_path = match s.outcome {
        Outcome::Collision | Outcome::SoftCollision if contact.verdict == Verdict::NoPath => Some(Verdict::NoPath),
        Outcome::Collision | Outcome::SoftCollision => {
            let clearance = (sc.params.safety_margin - 0.5 * crate::sim::geometry::WIDTH).max(0.0);
            let m = oracle::search(&sc, &OracleSettings { clearance, ..os.clone() });
            write(&ctx.dir.join("oracle-margin.json"), serde_json::to_vec_pretty(&m)?)?;
            Some(m.verdict)
        }
        _ => None,
    };
    let (tx, ty, _) = sc.target_point();
    let mut account =
        crate::batch::failure::account(s.outcome, &res.samples, &res.plans, res.steering_limit, (tx, ty), margin_path);
    // A constant-speed collision: the contact oracle from the plant's state at each MPC step
    // before it, latest first, until one finds a way (at constant speed the question is the
    // oracle's own): where was the truck last not yet lost, and what did it plan there?
    if let Some(a) = account.as_mut().filter(|_| s.outcome == Outcome::Collision) {
        if study.controller == ControllerKind::ConstantSpeed {
            let settings = OracleSettings { clearance: 0.0, ..os.clone() };
            if let Some((t, kind, r)) =
                crate::batch::failure::last_escape(&sc, &settings, &res.plans, &res.samples, a.t)
            {
                (a.last_escape, a.last_escape_plan) = (Some(t), Some(kind));
                let escape = serde_json::json!({ "t": t, "search": r });
                write(&ctx.dir.join("oracle-escape.json"), serde_json::to_vec_pretty(&escape)?)?;
            }
        }
    }
    let name = |v: serde_json::Value| v.as_str().map(String::from);
    let data = random_fields::FieldRun {
        seed,
        obstacles,
        outcome: name(serde_json::to_value(s.outcome)?),
        ended_by: Some(s.ended_by.to_string()),
        sim_time: s.sim_time,
        time_to_target: s.time_to_target,
        min_clearance: Some(s.min_clearance),
        min_tire_load: Some(s.min_tire_load),
        oracle: summary,
        account,
    };
    Ok(batch::JobOutput { status: batch::Status::Done, data: serde_json::to_value(data)? })
}

/// `agv run`'s flags, parsed for the runs of a study (the same defaults and checks).
#[derive(clap::Parser)]
struct RunArgsParser {
    #[command(flatten)]
    run: RunArgs,
}

fn merge(args: MergeArgs) -> Result<u8> {
    let manifest = batch::read_manifest(&args.dirs[0])?;
    for d in &args.dirs[1..] {
        let m = batch::read_manifest(d)?;
        anyhow::ensure!(m == manifest, "{} holds another study than {}", d.display(), args.dirs[0].display());
    }
    if manifest.get("study").and_then(|s| s.as_str()) == Some(crate::batch::robustness::NAME) {
        return super::robustness::merge(&args.dirs, args.out.as_deref(), &manifest);
    }
    let study = random_fields::Study::from_manifest(&manifest)
        .with_context(|| format!("{}: the study of its study.json", args.dirs[0].display()))?;
    let found = batch::collect(&args.dirs)?;
    let out = args.out.clone().unwrap_or_else(|| args.dirs[0].clone());
    batch::ensure_manifest(&out, &manifest)?;
    let records: Vec<batch::Record> = found.iter().map(|r| r.0.clone()).collect();
    let t = random_fields::tables(&study, &records);
    write_tables(&out, &t)?;
    write_locations(&out, &found)?;
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{}", t.md)?;
    writeln!(
        stdout,
        "merged {} run(s) of {} from {} director(ies) into {}",
        records.len(),
        study.n,
        args.dirs.len(),
        out.display()
    )?;
    Ok(if records.len() == study.n { 0 } else { 9 })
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
        budget: args.solve_budget,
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
        no_prune: args.no_prune,
        reach_factor: args.reach_factor,
        budget: args.search_budget,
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

//! `agv run`: one closed-loop run of a controller on the plant FMU (the constant-speed NLMPC
//! of Ch. 5 by default).

use super::study;
use crate::characterize::Limits;
use crate::control::Controller;
use crate::control::ControllerKind;
use crate::fmu::Fmu;
use crate::mpc::{constant_speed, variable_speed};
use crate::scenario::checks;
use crate::scenario::Scenario;
use crate::sim::closed_loop::{self, LowLevel, Outcome};
use crate::sim::results;
use anyhow::{Context, Result};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `agv run`.
#[derive(Debug, Args)]
#[command(after_help = EXIT_CODES_HELP)]
pub struct RunArgs {
    /// Built-in scenario name (see `agv scenarios`) or a scenario TOML file.
    #[arg(long, default_value = "ch5-tc1")]
    pub scenario: String,
    /// Constant speed U_0 [m/s] [default: the scenario's].
    #[arg(long)]
    pub speed: Option<f64>,
    /// LIDAR range R_LIDAR [m] [default: the scenario's].
    #[arg(long)]
    pub lidar_range: Option<f64>,
    /// The plant FMU.
    #[arg(long, default_value = "target/fmu/agv_plant.fmu")]
    pub fmu: PathBuf,
    /// Vehicle limits file [default: the committed characterisation of the plant].
    #[arg(long)]
    pub limits: Option<PathBuf>,
    /// Output directory [default: results/run/<scenario>-<speed>ms-<range>m].
    #[arg(short, long)]
    pub out: Option<PathBuf>,
    /// Time-out [s] [default: 3 x straight-line time + 20 s].
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Maximum prediction horizon T_p,max [s] [default: R_LIDAR / U_0, eq. 5.27].
    #[arg(long)]
    pub horizon_max: Option<f64>,
    /// Minimum prediction horizon T_p,min [s] (eq. 5.8), at most T_p,max [default: 0.3 x
    /// T_p,max].
    #[arg(long)]
    pub horizon_min: Option<f64>,
    /// Execution horizon T_e [s] [default: T_p,max / 15, Table 5.2].
    #[arg(long)]
    pub execution: Option<f64>,
    /// Cost weights w_psi,w_cf,w_delta,w_dt [default: Table 5.1: 1,10,0.1,1e-4].
    #[arg(long, value_name = "W_PSI,W_CF,W_DELTA,W_DT")]
    pub weights: Option<String>,
    /// Wall-time budget of one OCP solve [s]; an over-budget solve falls back [default: 1].
    /// With the exhaustive search (map-a, map-b, map-c): the budget of one search step,
    /// which then takes the best leaf found so far [default: none].
    #[arg(long)]
    pub solve_budget: Option<f64>,
    /// Largest violation [m] of an infeasible OCP's plan that may be executed when no OCP
    /// solves and the previous plan has become unsafe; 0 turns it off [default: 0].
    #[arg(long)]
    pub least_violation_max: Option<f64>,
    /// Seed of the LIDAR range noise [default: the scenario's] (robustness runs over seeds).
    #[arg(long)]
    pub lidar_seed: Option<u64>,
    /// Smaller safety margins [m] to plan with, in order, when no OCP is feasible with the
    /// scenario's l_SM; "" turns the fall-back off [default: 2.0,1.4,1.2; the robust controller:
    /// 0.9 l_SM, 0.8 l_SM, then those below].
    #[arg(long, value_name = "M1,M2,...")]
    pub fallback_margins: Option<String>,
    /// Where the scenario's l_SM leaves only hypothetical openings but the scan shows an
    /// opening, plan to it first with the largest fall-back margin that opens it (on), or
    /// keep to the hypothetical openings (off) [default: on for the constant-speed
    /// controller, off for the variable-speed ones, which brake where no plan is safe].
    #[arg(long, value_name = "on|off", value_parser = clap::builder::BoolishValueParser::new())]
    pub seen_openings_first: Option<bool>,
    /// Half-width of the terminal box (5.21) the OCPs plan into [m], inside the acceptance
    /// box sigma = 5 m [default: 2.5].
    #[arg(long)]
    pub target_box: Option<f64>,
    /// Weight of the terminal heading term (psi(T_p) - psi_t)^2 while the target box is
    /// active; 0 is the thesis's formulation [default: 1].
    #[arg(long)]
    pub w_heading_box: Option<f64>,
    /// Predict with the thesis's axle loads (2.47)-(2.48) only, without the drag's load
    /// transfer.
    #[arg(long)]
    pub no_drag_load_transfer: bool,
    /// Lateral tire of the prediction model: pacejka (Ch. 5) or linear (the Ch. 3 variant).
    #[arg(long, value_enum, default_value_t = crate::models::LateralTire::Pacejka)]
    pub mpc_tire: crate::models::LateralTire,
    /// Predict with constant (static) axle loads (2.43)-(2.44) instead of the longitudinal
    /// load transfer (2.47)-(2.48) (the Ch. 3 variant).
    #[arg(long)]
    pub constant_axle_loads: bool,
    /// NLP solver of the OCPs [default: the controller's: ipm (docs/results/realtime.md, "The
    /// default solver"); ipm-sqp for the robust controller (docs/results/robustness.md)].
    #[arg(long, value_enum)]
    pub nlp_solver: Option<crate::nlp::NlpSolverKind>,
    /// Barrier update of the interior point (with --nlp-solver ipm or ipm-sqp): adaptive
    /// (IPOPT's free/monotone modes with Mehrotra's probing; the MPC's default) or monotone
    /// (Fiacco-McCormick, the solver's default elsewhere). The MPC's OCPs start from a guess,
    /// without multipliers, so this is the update they use.
    #[arg(long, value_enum)]
    pub ipm_barrier: Option<crate::nlp::MuStrategy>,
    /// The interior point's feasibility restoration phase where its line search finds no
    /// acceptable step (on), or end such an OCP `Infeasible` (off) [default: off in the MPC].
    #[arg(long, value_name = "on|off", value_parser = clap::builder::BoolishValueParser::new())]
    pub ipm_restoration: Option<bool>,
    /// The interior point ends an OCP `Infeasible` after this many iterations in a row whose
    /// steps only served a violation that barely decreased [default: 8 in the MPC]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub ipm_infeasible_iter: Option<u32>,
    /// With the interior point: where no OCP of a step's sequences gives a plan, solve them
    /// again with the SQP before falling back (on), or not (off) [default: on for the robust
    /// controller, off for the others].
    #[arg(long, value_name = "on|off", value_parser = clap::builder::BoolishValueParser::new())]
    pub sqp_rescue: Option<bool>,
    /// The controller [default: the one the scenario is written for]. Running a scenario
    /// with another controller is allowed when asked for here, and noted in the log.
    #[arg(long, value_enum)]
    pub controller: Option<ControllerKind>,
    /// How the plant's longitudinal inputs are made: torque (wheel torque, Ch. 3, 5) or pedal
    /// (throttle and brake through the plant's powertrain and brake, Ch. 6-7) [default: the
    /// scenario's `low_level`, else torque].
    #[arg(long, value_enum)]
    pub low_level: Option<LowLevel>,
    /// Variable speed: where the acceleration limits (6.17)-(6.18) come from, this plant's
    /// characterisation or the thesis's c1..c8.
    #[arg(long, value_enum, default_value_t = variable_speed::AccelLimits::Plant)]
    pub accel_limits: variable_speed::AccelLimits,
    /// Variable speed: U_threshold of (6.31), the highest speed at the end of every plan
    /// [m/s] [default: the scenario's start speed].
    #[arg(long)]
    pub u_threshold: Option<f64>,
    /// Pedal mode: the thesis's PI speed controller alone, without the feed-forward of the
    /// planned acceleration through the plant's acceleration limits.
    #[arg(long)]
    pub no_pedal_feed_forward: bool,
    /// Pedal mode: which planned acceleration is fed forward, the slope of the reference
    /// speed or the plan's a_x (variable-speed and robust controllers).
    #[arg(long, value_enum, default_value_t = closed_loop::FeedForwardSource::Slope)]
    pub feed_forward: closed_loop::FeedForwardSource,
    /// Variable speed: the initial U of every plan, from the previous plan (6.30) or measured.
    #[arg(long, value_enum, default_value_t = variable_speed::InitialSpeed::Plan)]
    pub initial_speed: variable_speed::InitialSpeed,
    /// Variable speed: F_z,threshold of (6.27), the lowest predicted rear wheel load [N]
    /// [default: 1000, Table 6.1].
    #[arg(long)]
    pub fz_threshold: Option<f64>,
    /// Variable speed: prediction margin [N] added to F_z,threshold in the OCP's rear-load
    /// constraint, for the plant's loads falling below the 3-DoF prediction; 0 is the thesis
    /// [default: 500; the robust controller: 0].
    #[arg(long)]
    pub fz_margin: Option<f64>,
    /// Start every OCP from the previous step's plan shifted by the time since then and mapped
    /// onto its sequence (on), or from the formulation's guess (off); a warm solve that fails
    /// is solved again cold [default: on for the variable-speed controllers, off for the
    /// constant-speed one].
    #[arg(long, value_name = "on|off", value_parser = clap::builder::BoolishValueParser::new())]
    pub warm_start: Option<bool>,
    /// Skip the OCPs whose objective's lower bound cannot beat the best objective already
    /// solved at the step (on), or solve every OCP (off) [default: on].
    #[arg(long, value_name = "on|off", value_parser = clap::builder::BoolishValueParser::new())]
    pub skip_bounded: Option<bool>,
    /// The time a controller step takes in the run: `measured` charges each step's wall time
    /// (not deterministic), SECONDS a fixed latency (deterministic). The plant keeps running
    /// the commands in force meanwhile; the new plan starts from the state predicted for the
    /// time it takes effect. A step charged more than T_e misses its deadline and keeps the
    /// plan in force [default: none, the plant pauses while the controller plans].
    #[arg(long, value_name = "measured|SECONDS", value_parser = parse_latency)]
    pub latency: Option<crate::control::Latency>,
    /// Robust controller: the formulation of Ch. 7, MPC0 (nominal), MPC1 (S1), MPC2 (S2),
    /// MPC3 (double worst case) or MPC4 (MPC3 with the load constraints on S1 too).
    #[arg(long, value_enum, default_value_t = crate::ocp::robust::RobustKind::Mpc4)]
    pub formulation: crate::ocp::robust::RobustKind,
    /// Robust controller: the "stiffest"-trajectory parameter set p_traj (a name S0-S6, twelve
    /// factors in Table 7.1's order separated by commas, or a .json file) [default: S1].
    #[arg(long, value_name = "SET")]
    pub traj_set: Option<crate::robust::ParamSet>,
    /// Robust controller: the smallest-load parameter set p_load [default: S2].
    #[arg(long, value_name = "SET")]
    pub load_set: Option<crate::robust::ParamSet>,
    /// The plant's uncertain parameters (Table 7.1) as a set: a name S0-S6, twelve factors
    /// separated by commas, or a .json file; applied through the FMU's parameters and
    /// recorded in summary.json [default: S0, the nominal plant].
    #[arg(long, value_name = "SET")]
    pub plant_set: Option<crate::robust::ParamSet>,
    /// Write every OCP the MPC solves as JSON into DIR (vehicle state, the region sequence's
    /// polygons, the initial guess, the result, the solver status and residuals).
    #[arg(long, value_name = "DIR")]
    pub dump_ocp: Option<PathBuf>,
}

/// The exit status of `agv run` per outcome (`EXIT_CODES_HELP` documents them; errors exit
/// with 1, usage errors with 2).
pub fn exit_code(outcome: Outcome) -> u8 {
    match outcome {
        Outcome::Success => 0,
        Outcome::Collision => 3,
        Outcome::WheelLiftOff => 4,
        Outcome::SoftCollision => 5,
        Outcome::SoftLiftOff => 6,
        Outcome::TaskIncomplete => 7,
        Outcome::Timeout => 8,
    }
}

/// The exit codes and the limits of the settings, shown by `agv run --help`.
pub const EXIT_CODES_HELP: &str = "\
Exit status (the results are written in every case that ran):
  0  success: target reached, collision free, no soft outcome
  1  error (bad scenario, setting out of range, FMU failure, ...)
  2  usage error (unknown flag, value that is not a number)
  3  collision (the body touched an obstacle)
  4  wheel lift-off
  5  soft collision (the body within 0.8 l_SM - 1.08 m of an obstacle, not touching)
  6  soft lift-off (a tire load below the characterisation's minimum)
  7  task incomplete (target missed, or reached with the wrong heading)
  8  time-out

Limits (file and flags alike): speed 5-40 m/s; LIDAR range 20-500 m; time limit up to
3600 s; target at most 5 km from the start, coordinates within 10 km; T_p,max 0.5-100 s;
T_e from 0.01 s to T_p,max; target box in (0, 5] m.";

/// What `agv run`'s flags set up: an NLMPC run, or the exhaustive-search controller's
/// (which `study::run_exhaustive` runs).
pub enum Setup {
    Mpc(Box<closed_loop::RunConfig>, Box<dyn Controller>),
    Exhaustive(Box<Scenario>, Box<Limits>),
}

impl RunArgs {
    /// `agv run`'s flags (without the program and subcommand names) parsed as the CLI parses
    /// them: for benchmarks and tests that run a closed loop exactly as `agv run` would.
    pub fn from_flags<I, S>(flags: I) -> Result<Self>
    where
        I: IntoIterator<Item = S>,
        S: Into<std::ffi::OsString> + Clone,
    {
        use clap::Parser;
        let argv = ["agv", "run"].into_iter().map(std::ffi::OsString::from).chain(flags.into_iter().map(Into::into));
        match super::Cli::try_parse_from(argv)?.command {
            super::Command::Run(args) => Ok(args),
            other => anyhow::bail!("not `agv run`: {other:?}"),
        }
    }
}

/// Run `agv run`; the exit status of its outcome ([`exit_code`]).
pub fn run(args: RunArgs) -> Result<u8> {
    let (cfg, mut controller) = match setup(&args)? {
        Setup::Exhaustive(scenario, limits) => return study::run_exhaustive(&args, *scenario, &limits),
        Setup::Mpc(cfg, controller) => (cfg, controller),
    };
    let fmu = Fmu::open(&args.fmu).with_context(|| super::fmu::open_plant_context(&args.fmu))?;
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!("results/run/{}-{}ms-{}m", cfg.scenario.name, cfg.speed, cfg.lidar_range))
    });
    let res = closed_loop::run(&fmu, &cfg, controller.as_mut())?;
    results::write(&res, &cfg, &out)?;
    report(&res.summary, &out)
}

/// The scenario, the run's configuration and the controller of `agv run`'s flags, every
/// setting checked (before any FMU is opened).
pub fn setup(args: &RunArgs) -> Result<Setup> {
    let mut scenario = Scenario::load(&args.scenario)?;
    if let Some(seed) = args.lidar_seed {
        scenario.lidar.seed = seed;
    }
    let limits = match &args.limits {
        Some(p) => Limits::read(p)?,
        None => Limits::default_hmmwv(),
    };
    // Every setting is checked before the FMU is opened (`scenario::checks`, shared with the
    // scenario file's keys).
    if let Some(v) = args.speed {
        checks::speed(v, "--speed")?;
    }
    if let Some(v) = args.lidar_range {
        checks::lidar_range(v, "--lidar-range")?;
    }
    let intended = scenario.intended_controller();
    let kind = args.controller.unwrap_or(intended);
    if kind != intended {
        log::info!(
            "scenario {} is written for the {} controller; running the {} controller as asked",
            scenario.name,
            intended.name(),
            kind.name()
        );
    }
    if kind == ControllerKind::ExhaustiveSearch {
        return Ok(Setup::Exhaustive(Box::new(scenario), Box::new(limits)));
    }
    let mut cfg = closed_loop::RunConfig::new(scenario, args.speed, args.lidar_range, &limits);
    cfg.low_level = args.low_level.or(cfg.scenario.low_level).unwrap_or_default();
    // The steering limit of the low-level mode the plant is driven in.
    let limits = limits.for_low_level(cfg.low_level);
    if args.no_pedal_feed_forward {
        cfg.pedal_feed_forward = None;
    }
    if let Some(m) = cfg.pedal_feed_forward.as_mut() {
        m.source = args.feed_forward;
    }
    if let Some(t) = args.time_limit {
        cfg.time_limit = checks::time_limit(t, "--time-limit")?;
    }
    cfg.latency = args.latency;
    if let Some(set) = &args.plant_set {
        cfg.plant_params = set.fmi_params();
    }
    if kind == ControllerKind::Robust {
        // Ch. 7 counts a plant load below F_z,threshold as a soft lift-off (Sec. 7.2).
        cfg.soft_load = args.fz_threshold.unwrap_or(crate::robust::manoeuvres::FZ_THRESHOLD);
    }
    let controller: Box<dyn Controller> = match kind {
        ControllerKind::ConstantSpeed => Box::new(constant_speed_controller(args, &cfg, &limits)?),
        ControllerKind::VariableSpeed => Box::new(variable_speed_controller(args, &cfg, &limits)?),
        ControllerKind::Robust => Box::new(robust_controller(args, &cfg, &limits)?),
        other => anyhow::bail!(
            "scenario {} is for the {} controller, which agv does not have yet; \
             `--controller constant-speed` runs the Chapter 5 NLMPC on it",
            cfg.scenario.name,
            other.name()
        ),
    };
    // The settings together (the scenario's safety margin against --lidar-range).
    cfg.validate()?;
    Ok(Setup::Mpc(Box::new(cfg), controller))
}

/// Print a run's summary line and where its files are; the exit status of its outcome.
fn report(s: &closed_loop::Summary, out: &std::path::Path) -> Result<u8> {
    // Written, not printed: a closed pipe (`agv run ... | head -1`) is an error `main` ignores,
    // not a panic.
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{}: {:?} ({}) after {:.2} s; min body clearance {:.2} m, min tire load {:.0} N; {} OCPs, median solve {:.1} ms, max {:.1} ms; {} fail-safe steps; {:.1}x real time",
        s.scenario, s.outcome, s.ended_by, s.sim_time, s.min_clearance, s.min_tire_load, s.ocp_count, s.median_solve_ms, s.max_solve_ms, s.failsafe_count, s.real_time_factor)?;
    if let (Some(mean), Some(max)) = (s.mean_latency, s.max_latency) {
        writeln!(
            stdout,
            "latency charged: mean {mean:.3} s, max {max:.3} s; {} steps missed their deadline",
            s.missed_deadlines
        )?;
    }
    writeln!(stdout, "results: {}", out.display())?;
    writeln!(stdout, "plot:    {}", out.join("plot.png").display())?;
    Ok(exit_code(s.outcome))
}

/// The constant-speed NLMPC (Ch. 5) with the flags applied.
pub(crate) fn constant_speed_controller(
    args: &RunArgs,
    cfg: &closed_loop::RunConfig,
    limits: &Limits,
) -> Result<crate::mpc::Nlmpc<constant_speed::ConstantSpeed>> {
    let mut mpc = constant_speed::Config::for_scenario(&cfg.scenario, cfg.speed, cfg.lidar_range, limits);
    if let Some(t) = args.horizon_max {
        mpc.set_horizon_max(checks::horizon_max(t, "--horizon-max")?);
    }
    if let Some(t) = args.horizon_min {
        mpc.ocp.horizon_min = checks::horizon_min(t, mpc.ocp.horizon_max, "--horizon-min")?;
    }
    if let Some(t) = args.execution {
        let t = checks::execution(t, mpc.ocp.horizon_max, "--execution")?;
        mpc.driver.execution = (t / 0.01).round() * 0.01;
    }
    if let Some(w) = &args.weights {
        let v: Vec<f64> = w
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("--weights {w}: expected four numbers"))?;
        anyhow::ensure!(v.len() == 4, "--weights {w}: expected four numbers w_psi,w_cf,w_delta,w_dt");
        for (x, name) in v.iter().zip(["w_psi", "w_cf", "w_delta", "w_dt"]) {
            checks::non_negative(*x, &format!("--weights {name}"), "")?;
        }
        (mpc.ocp.w_psi, mpc.ocp.w_cf, mpc.ocp.w_delta, mpc.ocp.w_dt) = (v[0], v[1], v[2], v[3]);
    }
    driver_flags(args, &mut mpc.driver)?;
    if let Some(b) = args.target_box {
        mpc.ocp.sigma_plan = checks::target_box(b, mpc.ocp.sigma, "--target-box")?;
    }
    mpc.ocp.drag_load_transfer = !args.no_drag_load_transfer;
    mpc.ocp.tire = args.mpc_tire;
    mpc.ocp.load_transfer = !args.constant_axle_loads;
    if let Some(w) = args.w_heading_box {
        mpc.ocp.w_heading_box = checks::non_negative(w, "--w-heading-box", "")?;
    }
    for (set, flag) in [
        (args.u_threshold.is_some(), "--u-threshold"),
        (args.fz_threshold.is_some(), "--fz-threshold"),
        (args.fz_margin.is_some(), "--fz-margin"),
        (args.initial_speed != Default::default(), "--initial-speed"),
        (args.accel_limits != Default::default(), "--accel-limits"),
    ] {
        anyhow::ensure!(!set, "{flag} is a setting of the variable-speed controller");
    }
    mpc.validate()?;
    log::info!(
        "running {} with the constant-speed NLMPC at {} m/s, R_LIDAR {} m, T_p,max {:.2} s, T_e {:.2} s",
        cfg.scenario.name,
        cfg.speed,
        cfg.lidar_range,
        mpc.ocp.horizon_max,
        mpc.driver.execution
    );
    Ok(mpc.controller(&cfg.scenario, cfg.lidar_range))
}

/// The robust NLMPC (Ch. 7) with the flags applied: the variable-speed controller's flags,
/// the formulation and its parameter sets.
pub(crate) fn robust_controller(
    args: &RunArgs,
    cfg: &closed_loop::RunConfig,
    limits: &Limits,
) -> Result<crate::mpc::Nlmpc<crate::mpc::robust::Robust>> {
    // The robust controller's own defaults (`robust::Config::base_for_scenario`), then the flags.
    let defaults = crate::mpc::robust::Config::base_for_scenario(&cfg.scenario, cfg.lidar_range, limits);
    let base = variable_speed_flags(args, cfg, limits, defaults)?;
    let mut rs = crate::mpc::robust::RobustSettings::thesis(args.formulation);
    if let Some(s) = args.traj_set {
        rs.traj_set = s;
    }
    if let Some(s) = args.load_set {
        rs.load_set = s;
    }
    let mpc = crate::mpc::robust::Config { base, robust: rs };
    mpc.validate()?;
    log::info!(
        "running {} with the robust NLMPC {} (p_traj {:?}, p_load {:?})",
        cfg.scenario.name,
        args.formulation.name(),
        mpc.robust.traj_set.factors,
        mpc.robust.load_set.factors
    );
    Ok(mpc.controller(&cfg.scenario, cfg.lidar_range))
}

/// The variable-speed NLMPC (Ch. 6) with the flags applied; the flags of the Ch. 5 cost and
/// model are refused.
pub(crate) fn variable_speed_controller(
    args: &RunArgs,
    cfg: &closed_loop::RunConfig,
    limits: &Limits,
) -> Result<crate::mpc::Nlmpc<variable_speed::VariableSpeed>> {
    let mpc = variable_speed_config(args, cfg, limits)?;
    log::info!(
        "running {} with the variable-speed NLMPC from {} m/s, U_threshold {} m/s, R_LIDAR {} m, T_p in [{:.2}, {:.2}] s, T_e {:.2} s",
        cfg.scenario.name,
        cfg.speed,
        mpc.ocp.u_threshold,
        cfg.lidar_range,
        mpc.ocp.horizon_min,
        mpc.ocp.horizon_max,
        mpc.driver.execution
    );
    Ok(mpc.controller(&cfg.scenario, cfg.lidar_range))
}

/// The variable-speed configuration with the flags applied (shared by the Ch. 6 and Ch. 7
/// controllers).
fn variable_speed_config(
    args: &RunArgs,
    cfg: &closed_loop::RunConfig,
    limits: &Limits,
) -> Result<variable_speed::Config> {
    let base = variable_speed::Config::for_scenario(&cfg.scenario, cfg.lidar_range, limits);
    variable_speed_flags(args, cfg, limits, base)
}

/// `base` with the variable-speed controller's flags applied.
fn variable_speed_flags(
    args: &RunArgs,
    cfg: &closed_loop::RunConfig,
    limits: &Limits,
    mut mpc: variable_speed::Config,
) -> Result<variable_speed::Config> {
    checks::variable_speed(cfg.speed, "start speed")?;
    for (set, flag) in [
        (args.weights.is_some(), "--weights"),
        (args.horizon_min.is_some(), "--horizon-min"),
        (args.mpc_tire != crate::models::LateralTire::Pacejka, "--mpc-tire"),
        (args.constant_axle_loads, "--constant-axle-loads"),
    ] {
        anyhow::ensure!(!set, "{flag} is a setting of the constant-speed controller");
    }
    if let Some(u) = args.u_threshold {
        mpc.ocp.u_threshold = checks::variable_speed(u, "--u-threshold")?;
    }
    mpc.ocp.set_accel_limits(args.accel_limits, limits);
    mpc.ocp.initial_speed = args.initial_speed;
    if let Some(w) = args.w_heading_box {
        mpc.ocp.w_heading_box = checks::non_negative(w, "--w-heading-box", "")?;
    }
    if let Some(f) = args.fz_threshold {
        mpc.ocp.fz_threshold = checks::non_negative(f, "--fz-threshold", "N")?;
    }
    if let Some(m) = args.fz_margin {
        mpc.ocp.fz_margin = checks::non_negative(m, "--fz-margin", "N")?;
    }
    if let Some(t) = args.horizon_max {
        mpc.ocp.horizon_max = checks::horizon_max(t, "--horizon-max")?;
    }
    if let Some(t) = args.execution {
        let t = checks::execution(t, mpc.ocp.horizon_max, "--execution")?;
        mpc.driver.execution = (t / 0.01).round() * 0.01;
    }
    driver_flags(args, &mut mpc.driver)?;
    if let Some(b) = args.target_box {
        mpc.ocp.sigma_plan = checks::target_box(b, mpc.ocp.sigma, "--target-box")?;
    }
    mpc.ocp.drag_load_transfer = !args.no_drag_load_transfer;
    mpc.validate()?;
    Ok(mpc)
}

/// The driver's flags, common to the NLMPCs: the solve budget, the NLP solver and its barrier
/// update, the fall-backs and the OCP dump.
fn driver_flags(args: &RunArgs, d: &mut crate::mpc::DriverSettings) -> Result<()> {
    if let Some(b) = args.solve_budget {
        let b = checks::solve_budget(b, "--solve-budget")?;
        d.nlp.sqp.time_limit = b;
        d.nlp.ipm.time_limit = b;
    }
    if let Some(solver) = args.nlp_solver {
        d.nlp.solver = solver;
    }
    if let Some(b) = args.ipm_barrier {
        d.nlp.ipm.mu_strategy = b;
    }
    if let Some(r) = args.ipm_restoration {
        d.nlp.ipm.restoration = r;
    }
    if let Some(n) = args.ipm_infeasible_iter {
        d.nlp.ipm.infeasible_iter = n as usize;
    }
    if let Some(r) = args.sqp_rescue {
        d.sqp_rescue = r;
    }
    if let Some(v) = args.least_violation_max {
        d.least_violation_max = checks::non_negative(v, "--least-violation-max", "m")?;
    }
    if let Some(m) = &args.fallback_margins {
        d.reduced_margins = parse_margins(m)?;
    }
    if let Some(v) = args.seen_openings_first {
        d.seen_openings_first = v;
    }
    d.dump_ocp = args.dump_ocp.clone();
    if let Some(w) = args.warm_start {
        d.warm_start = w;
    }
    if let Some(k) = args.skip_bounded {
        d.skip_bounded = k;
    }
    Ok(())
}

/// `--latency measured|SECONDS`.
fn parse_latency(s: &str) -> std::result::Result<crate::control::Latency, String> {
    if s == "measured" {
        return Ok(crate::control::Latency::Measured);
    }
    match s.parse::<f64>() {
        Ok(l) if l.is_finite() && (0.0..=10.0).contains(&l) => Ok(crate::control::Latency::Fixed(l)),
        _ => Err(format!("{s:?}: `measured` or a latency in [0, 10] s")),
    }
}

/// `--fallback-margins M1,M2,...` [m]; "" is none.
fn parse_margins(m: &str) -> Result<Vec<f64>> {
    let v: Vec<f64> = m
        .split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(str::parse::<f64>)
        .collect::<Result<_, _>>()
        .with_context(|| format!("--fallback-margins {m}: expected metres separated by commas"))?;
    for x in &v {
        checks::non_negative(*x, "--fallback-margins", "m")?;
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn driver(argv: &[&str]) -> serde_json::Value {
        let args = RunArgs::from_flags(argv).expect("flags");
        let Setup::Mpc(_, c) = setup(&args).expect("setup") else { panic!("an MPC") };
        c.settings()["driver"].clone()
    }

    fn margins(argv: &[&str]) -> Vec<f64> {
        serde_json::from_value(driver(argv)["reduced_margins"].clone()).expect("margins")
    }

    /// The robust controller's fall-back ladder starts at 0.9 and 0.8 l_SM and the SQP solves
    /// again where the interior point leaves a step without a plan; the variable-speed
    /// controller keeps the base ladder and no rescue; the flags override both.
    #[test]
    fn the_robust_controller_grades_its_margins_and_rescues_with_the_sqp_unless_told() {
        assert_eq!(margins(&["--scenario", "ch7"]), vec![2.7, 2.4, 2.0, 1.4, 1.2]);
        assert_eq!(margins(&["--scenario", "ch7", "--controller", "variable-speed"]), vec![2.0, 1.4, 1.2]);
        assert_eq!(margins(&["--scenario", "ch7", "--fallback-margins", "2.5"]), vec![2.5]);
        assert_eq!(driver(&["--scenario", "ch7"])["sqp_rescue"], true);
        assert_eq!(driver(&["--scenario", "ch7", "--sqp-rescue", "off"])["sqp_rescue"], false);
        assert_eq!(driver(&["--scenario", "ch7", "--controller", "variable-speed"])["sqp_rescue"], false);
    }

    /// The robust controller hands an OCP the interior point leaves unsolved to the SQP; the
    /// others use the interior point alone; the flag overrides both.
    #[test]
    fn the_robust_controller_solves_with_the_interior_point_then_the_sqp_unless_told() {
        let solver = |a: &[&str]| driver(a)["nlp"]["solver"].as_str().map(String::from);
        assert_eq!(solver(&["--scenario", "ch7"]).as_deref(), Some("ipmsqp"));
        assert_eq!(solver(&["--scenario", "ch7", "--nlp-solver", "ipm"]).as_deref(), Some("ipm"));
        assert_eq!(solver(&["--scenario", "ch7", "--controller", "variable-speed"]).as_deref(), Some("ipm"));
        assert_eq!(solver(&["--scenario", "ch5-tc1"]).as_deref(), Some("ipm"));
        assert_eq!(solver(&["--scenario", "ch5-tc1", "--nlp-solver", "sqp"]).as_deref(), Some("sqp"));
    }

    /// The variable-speed controller warm starts its OCPs; the robust one and the
    /// constant-speed one start cold; the flag overrides each.
    #[test]
    fn the_variable_speed_controller_warm_starts_unless_told() {
        assert_eq!(driver(&["--scenario", "ch6-tc2"])["warm_start"], true);
        assert_eq!(driver(&["--scenario", "ch6-tc2", "--warm-start", "off"])["warm_start"], false);
        assert_eq!(driver(&["--scenario", "ch7"])["warm_start"], false);
        assert_eq!(driver(&["--scenario", "ch5-tc1"])["warm_start"], false);
        assert_eq!(driver(&["--scenario", "ch5-tc1", "--warm-start", "on"])["warm_start"], true);
    }

    #[test]
    fn cli_run_exit_codes_are_distinct_and_clear_of_error_and_usage() {
        let all = [
            Outcome::Success,
            Outcome::Collision,
            Outcome::WheelLiftOff,
            Outcome::SoftCollision,
            Outcome::SoftLiftOff,
            Outcome::TaskIncomplete,
            Outcome::Timeout,
        ];
        let codes: Vec<u8> = all.iter().map(|&o| exit_code(o)).collect();
        assert_eq!(codes[0], 0);
        for (i, c) in codes.iter().enumerate() {
            assert!(i == 0 || ![0, 1, 2].contains(c), "{:?} exits with {c}", all[i]);
            assert_eq!(codes.iter().filter(|d| *d == c).count(), 1, "{c} is used twice");
            // Documented in the help with the outcome's name.
            let name = serde_json::to_value(all[i]).unwrap().as_str().unwrap().replace('_', " ");
            let line = EXIT_CODES_HELP.lines().find(|l| l.trim_start().starts_with(&format!("{c} "))).unwrap();
            let words = line.replace('-', " ").to_lowercase();
            assert!(words.contains(&name.replace("timeout", "time out")), "{line} for {name}");
        }
    }
}

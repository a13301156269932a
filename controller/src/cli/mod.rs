//! The `agv` command line: global options, logging set-up and one subcommand per file.
//!
//! To add a subcommand: a file `cli/<name>.rs` with its `clap::Args` struct and a
//! `run` function, a variant in [`Command`], and one arm in [`run`].

pub mod characterize;
pub mod fmu;
pub mod plot;
pub mod robust;
pub mod robustness;
pub mod run;
pub mod scan;
pub mod scenarios;
pub mod study;

use clap::{ArgAction, Parser, Subcommand};

/// NLMPC obstacle avoidance at the dynamic limits for a HMMWV-class truck.
#[derive(Debug, Parser)]
#[command(name = "agv", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// More log output (-v info, -vv debug, -vvv trace); RUST_LOG overrides per module.
    #[arg(short, long, action = ArgAction::Count, global = true)]
    pub verbose: u8,
    /// Only errors.
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    pub quiet: bool,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once per process
pub enum Command {
    /// Inspect and run FMI 2.0 Co-Simulation FMUs.
    Fmu(fmu::FmuArgs),
    /// Run the constant-speed NLMPC in closed loop with the plant FMU (Ch. 5).
    Run(run::RunArgs),
    /// Simulate one LIDAR scan and run the perception pipeline (Chapter 4).
    Scan(scan::ScanArgs),
    /// List the built-in scenarios.
    Scenarios(scenarios::ScenariosArgs),
    /// Scenario tools (`random`: a random obstacle field).
    Scenario(scenarios::ScenarioArgs),
    /// Characterise the plant FMU as the thesis does and write the vehicle limits.
    Characterize(characterize::CharacterizeArgs),
    /// Draw the standard figure of a time-series CSV as SVG.
    Plot(plot::PlotArgs),
    /// Run a study (`fidelity`: Ch. 3; `random-fields`; `merge`: the tables of sharded runs;
    /// `design`, `worst-case`: Ch. 7).
    Study(robust::StudyArgs),
}

/// Set up env_logger from the verbosity flags; RUST_LOG directives apply on top.
/// Calling it twice is harmless.
pub fn init_logging(verbose: u8, quiet: bool) {
    let level = if quiet {
        log::LevelFilter::Error
    } else {
        match verbose {
            0 => log::LevelFilter::Warn,
            1 => log::LevelFilter::Info,
            2 => log::LevelFilter::Debug,
            _ => log::LevelFilter::Trace,
        }
    };
    let mut b = env_logger::Builder::new();
    b.filter_level(level);
    if let Ok(spec) = std::env::var("RUST_LOG") {
        b.parse_filters(&spec);
    }
    let _ = b.format_timestamp(None).try_init();
}

/// Run a parsed command line; the process exit status on success (0, or the outcome of
/// `agv run`: [`run::exit_code`]). Errors exit with 1, usage errors (clap) with 2.
pub fn run(cli: Cli) -> anyhow::Result<u8> {
    init_logging(cli.verbose, cli.quiet);
    match cli.command {
        Command::Fmu(args) => fmu::run(args).map(|()| 0),
        Command::Plot(args) => plot::run(args).map(|()| 0),
        Command::Characterize(args) => characterize::run(args).map(|()| 0),
        Command::Scan(args) => scan::run(&args, cli.quiet).map(|()| 0),
        Command::Run(args) => run::run(args),
        Command::Scenarios(args) => scenarios::run(&args).map(|()| 0),
        Command::Scenario(args) => scenarios::run_scenario(&args).map(|()| 0),
        Command::Study(args) => robust::run(args, cli.quiet),
    }
}

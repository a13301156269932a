//! Command-line interface of `agv` (minimal skeleton on the perception branch; the
//! subcommand logic lives in one module per command).

pub mod scan;
pub mod scenarios;

use clap::{Parser, Subcommand};

/// NLMPC obstacle avoidance at the dynamic limits.
#[derive(Debug, Parser)]
#[command(name = "agv", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

// Parsed once per run: the size difference between the variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one LIDAR scan and run the perception pipeline (Chapter 4).
    Scan(scan::ScanArgs),
    /// List the built-in scenarios.
    Scenarios(scenarios::ScenariosArgs),
}

/// Run the parsed command line.
pub fn run(cli: &Cli) -> anyhow::Result<()> {
    match &cli.command {
        Command::Scan(a) => scan::run(a),
        Command::Scenarios(a) => scenarios::run(a),
    }
}

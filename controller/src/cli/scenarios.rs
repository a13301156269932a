//! `agv scenarios`: list the built-in scenarios (or print one as TOML); `agv scenario
//! random`: write a random field.

use crate::control::ControllerKind;
use crate::scenario::random::{self, FieldParams, RunSetting};
use crate::scenario::{Scenario, BUILTIN};
use anyhow::Context;
use clap::Args;
use std::io::Write;
use std::path::PathBuf;

#[derive(Debug, Clone, Args)]
pub struct ScenariosArgs {
    /// Print the TOML of this built-in scenario instead of the list.
    #[arg(long, value_name = "NAME")]
    pub show: Option<String>,
    /// Also print each scenario's derivation note.
    #[arg(long)]
    pub notes: bool,
}

pub fn run(args: &ScenariosArgs) -> anyhow::Result<()> {
    if let Some(name) = &args.show {
        let Some((_, text)) = BUILTIN.iter().find(|(n, _)| n == name) else {
            let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
            anyhow::bail!("no built-in scenario `{name}` (have: {})", names.join(", "));
        };
        print!("{text}");
        return Ok(());
    }
    println!("{:<8} {:>9} {:>7} {:>7} {:>6}  description", "name", "obstacles", "U0 m/s", "R m", "l_SM");
    for s in Scenario::builtins()? {
        println!(
            "{:<8} {:>9} {:>7.1} {:>7.1} {:>6.1}  {}",
            s.name,
            s.obstacles.len(),
            s.start.speed,
            s.lidar.range,
            s.params.safety_margin,
            s.description
        );
        if args.notes {
            for line in s.note.lines() {
                println!("         | {line}");
            }
        }
    }
    Ok(())
}

/// Arguments of `agv scenario`.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    #[command(subcommand)]
    pub command: ScenarioCommand,
}

/// Scenario tools.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum ScenarioCommand {
    /// Write a random obstacle field (convex obstacles in a walled corridor from the start at
    /// the origin, heading +y, to the target at (0, length)) as a scenario TOML.
    Random(RandomArgs),
}

/// The parameters of a random field; each unset one keeps its default (shown), documented
/// with its reason in `docs/random-fields.md`.
#[derive(Debug, Clone, Default, Args)]
pub struct FieldArgs {
    /// Obstacles to place [default: 10].
    #[arg(long)]
    pub obstacles: Option<usize>,
    /// Start-to-target distance [m] [default: 250].
    #[arg(long)]
    pub length: Option<f64>,
    /// Corridor width between the walls [m] [default: 40].
    #[arg(long)]
    pub width: Option<f64>,
    /// No walls along the corridor (an open field).
    #[arg(long)]
    pub no_walls: bool,
    /// Smallest obstacle extent [m] [default: 3].
    #[arg(long)]
    pub size_min: Option<f64>,
    /// Largest obstacle extent [m] [default: 12].
    #[arg(long)]
    pub size_max: Option<f64>,
    /// Share of rotated rectangles, the rest convex polygons [default: 0.5].
    #[arg(long)]
    pub rect_share: Option<f64>,
    /// Obstacle-free radius around the start [m] [default: 40].
    #[arg(long)]
    pub clear_start: Option<f64>,
    /// Obstacle-free radius around the target [m] [default: 20].
    #[arg(long)]
    pub clear_target: Option<f64>,
    /// Least gap between obstacles [m] [default: 0.5].
    #[arg(long)]
    pub min_gap: Option<f64>,
}

impl FieldArgs {
    /// The field parameters: the defaults with the given flags.
    pub fn params(&self) -> FieldParams {
        let d = FieldParams::default();
        FieldParams {
            obstacles: self.obstacles.unwrap_or(d.obstacles),
            length: self.length.unwrap_or(d.length),
            width: self.width.unwrap_or(d.width),
            walls: !self.no_walls,
            size_min: self.size_min.unwrap_or(d.size_min),
            size_max: self.size_max.unwrap_or(d.size_max),
            rect_share: self.rect_share.unwrap_or(d.rect_share),
            clear_start: self.clear_start.unwrap_or(d.clear_start),
            clear_target: self.clear_target.unwrap_or(d.clear_target),
            min_gap: self.min_gap.unwrap_or(d.min_gap),
            ..d
        }
    }
}

/// Arguments of `agv scenario random`.
#[derive(Debug, Clone, Args)]
pub struct RandomArgs {
    /// Seed of the field (the same seed gives the same file).
    #[arg(long)]
    pub seed: u64,
    #[command(flatten)]
    pub field: FieldArgs,
    /// The controller the field is written for (variable-speed: pedal mode, T_e 0.5 s).
    #[arg(long, value_enum, default_value_t = ControllerKind::ConstantSpeed)]
    pub controller: ControllerKind,
    /// Start speed [m/s].
    #[arg(long, default_value_t = 15.0)]
    pub speed: f64,
    /// LIDAR range [m].
    #[arg(long, default_value_t = 100.0)]
    pub lidar_range: f64,
    /// The scenario file to write ("-" for standard output).
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Run `agv scenario`.
pub fn run_scenario(args: &ScenarioArgs) -> anyhow::Result<()> {
    match &args.command {
        ScenarioCommand::Random(a) => {
            let run = RunSetting { controller: a.controller, speed: a.speed, lidar_range: a.lidar_range };
            let sc = random::generate(a.seed, &a.field.params(), &run)?;
            let text = random::to_toml(&sc)?;
            if a.output.as_os_str() == "-" {
                std::io::stdout().lock().write_all(text.as_bytes())?;
            } else {
                std::fs::write(&a.output, text).with_context(|| format!("cannot write {}", a.output.display()))?;
            }
            Ok(())
        }
    }
}

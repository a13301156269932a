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
    /// Ask the full-knowledge oracle whether a scenario can be driven at constant speed:
    /// prints the verdict, the expansions, and the path's duration and least body clearance.
    Oracle(OracleArgs),
}

/// Arguments of `agv scenario oracle`.
#[derive(Debug, Clone, Args)]
pub struct OracleArgs {
    /// Built-in scenario name or a scenario TOML file.
    #[arg(long)]
    pub scenario: String,
    /// Constant speed U [m/s] [default: the scenario's start speed].
    #[arg(long)]
    pub speed: Option<f64>,
    /// Least body clearance the path must keep [m] (0: no contact).
    #[arg(long, default_value_t = 0.0)]
    pub clearance: f64,
    /// Steering limit [deg] [default: delta_max(U) of the characterised plant].
    #[arg(long)]
    pub delta_max_deg: Option<f64>,
    /// Steering-rate limit [deg/s].
    #[arg(long, default_value_t = 10.0)]
    pub rate_max_deg: f64,
    /// Write the result with its path as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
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
        ScenarioCommand::Oracle(a) => {
            use crate::scenario::checks;
            let sc = Scenario::load(&a.scenario)?;
            let u = checks::speed(a.speed.unwrap_or(sc.start.speed), "--speed")?;
            let mut s = crate::oracle::OracleSettings::new(u, crate::characterize::Limits::hmmwv());
            s.clearance = checks::non_negative(a.clearance, "--clearance", "m")?;
            if let Some(d) = a.delta_max_deg {
                anyhow::ensure!(d > 0.0 && d <= 45.0, "--delta-max-deg {d}: must be in (0, 45] deg");
                s.delta_max = d.to_radians();
            }
            s.rate_max = checks::positive(a.rate_max_deg, "--rate-max-deg", "deg/s")?.to_radians();
            let r = crate::oracle::search(&sc, &s);
            let mut out = std::io::stdout().lock();
            writeln!(
                out,
                "{}: {:?} at {u} m/s (delta_max {:.2} deg, clearance {} m) after {} expansions{}",
                sc.name,
                r.verdict,
                s.delta_max.to_degrees(),
                s.clearance,
                r.expansions,
                match (r.path_time, r.path_clearance) {
                    (Some(t), Some(c)) => format!("; path of {t:.1} s, least body clearance {c:.2} m"),
                    _ => String::new(),
                }
            )?;
            if let Some(p) = &a.json {
                std::fs::write(p, serde_json::to_vec_pretty(&r)?)
                    .with_context(|| format!("cannot write {}", p.display()))?;
            }
            Ok(())
        }
    }
}

//! `agv scenarios`: list the built-in scenarios (or print one as TOML).

use crate::scenario::{Scenario, BUILTIN};
use clap::Args;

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

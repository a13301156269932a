//! `agv plot`: the standard figure (trajectory, speed, steering, accelerations, yaw rate,
//! tire loads) of a time-series CSV such as `agv fmu simulate` writes, as SVG and PNG.

use crate::report::timeseries::{plant_figure, Table};
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `agv plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Time-series CSV with a `time [s]` column and header cells `name [unit]`.
    pub csv: PathBuf,
    /// Output SVG file [default: the CSV's path with the extension .svg]; a PNG copy is
    /// written next to it.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// A second CSV (for example the input signal given to `agv fmu simulate --input`) whose
    /// columns are interpolated linearly onto the first CSV's time and drawn too.
    #[arg(long, value_name = "CSV")]
    pub inputs: Option<PathBuf>,
    /// Figure title [default: the CSV's file name].
    #[arg(long)]
    pub title: Option<String>,
}

/// Run `agv plot`.
pub fn run(args: PlotArgs) -> Result<()> {
    let mut table = Table::read(&args.csv)?;
    if let Some(extra) = &args.inputs {
        table.merge_interpolated(&Table::read(extra)?).with_context(|| format!("cannot merge {}", extra.display()))?;
    }
    let title = args.title.unwrap_or_else(|| args.csv.display().to_string());
    let svg = plant_figure(&table, &title).with_context(|| format!("cannot plot {}", args.csv.display()))?;
    let out = args.output.unwrap_or_else(|| args.csv.with_extension("svg"));
    std::fs::write(&out, &svg).with_context(|| format!("cannot write {}", out.display()))?;
    let png = out.with_extension("png");
    crate::report::png::write_png(&svg, &png)?;
    println!("{}", out.display());
    println!("{}", png.display());
    Ok(())
}

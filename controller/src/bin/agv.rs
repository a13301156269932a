//! The `agv` command-line tool.

use clap::Parser;

fn main() {
    let cli = agv::cli::Cli::parse();
    if let Err(e) = agv::cli::run(&cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

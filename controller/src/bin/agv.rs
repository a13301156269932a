//! The `agv` binary: parses the command line and runs it; errors are printed as
//! `error: ...` with their causes, exit code 1 (clap exits with 2 on usage errors).

use clap::Parser;

fn main() {
    let cli = agv::cli::Cli::parse();
    if let Err(e) = agv::cli::run(cli) {
        let mut printed = e.to_string();
        eprintln!("error: {printed}");
        for cause in e.chain().skip(1) {
            let text = cause.to_string();
            // Many errors already quote their source in their own message.
            if !printed.contains(&text) {
                eprintln!("  caused by: {text}");
            }
            printed = text;
        }
        std::process::exit(1);
    }
}

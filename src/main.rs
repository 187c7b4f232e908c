//! The `hydropos` command line.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = hydropos::cli::Cli::parse();
    match hydropos::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

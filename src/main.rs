//! The `hydropos` command line.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = hydropos::cli::Cli::parse();
    match hydropos::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // Echoed input (a scenario's name, a --set value) cannot drive the terminal.
            eprintln!(
                "error: {}",
                hydropos::cli::escape_controls(&format!("{e:#}"))
            );
            ExitCode::FAILURE
        }
    }
}

//! The `hydropos` command line.

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = hydropos::cli::Cli::parse();
    let result = hydropos::cli::run(cli);
    // The outputs' claims are removed before exit, whether the run succeeded or not.
    hydropos_core::outputs::release_claims();
    match result {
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

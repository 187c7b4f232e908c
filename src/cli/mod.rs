//! Command-line interface: argument parsing and one module per subcommand.

mod common;
mod record;
mod report;
mod simulate;

use clap::{Parser, Subcommand};

pub use common::ParamArgs;

/// hydropos: a hydraulic positional cylinder, simulated from the paper's bond-graph model.
#[derive(Debug, Parser)]
#[command(name = "hydropos", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate a scenario and print each move's quality factors.
    Simulate(simulate::SimulateArgs),
    /// Run the paper's two cases and print the quality factors beside the paper's.
    Report(report::ReportArgs),
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Report(a) => report::run(a),
    }
}

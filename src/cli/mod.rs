//! Command-line interface: argument parsing and one module per subcommand.

mod bode;
mod bondgraph;
mod common;
mod estimates;
mod fit;
mod fmu;
mod locus;
mod measured;
mod modes;
mod record;
pub mod render;
mod report;
mod simulate;
mod spectrum;
mod sweep;

use clap::{Parser, Subcommand};

pub use common::{escape_controls, ParamArgs};
pub use hydropos_core::limits;

/// hydropos: a hydraulic positional cylinder, simulated from the paper's bond-graph model.
#[derive(Debug, Parser)]
#[command(name = "hydropos", version, about, long_about = None)]
pub struct Cli {
    /// Without a subcommand, hydropos opens the interactive window.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Window only: save a screenshot of the window to this PNG file, then exit.
    #[arg(long, value_name = "FILE.png", requires = "quit_after_frames")]
    pub screenshot: Option<std::path::PathBuf>,
    /// Window only: exit after this many frames (with --screenshot: take it then).
    #[arg(long, value_name = "N")]
    pub quit_after_frames: Option<u64>,
    /// Window only: record the session from the start as a Rerun .rrd (default: a new file
    /// under recordings/); the Record button stops and starts it.
    #[arg(long, value_name = "FILE")]
    pub record: Option<Option<std::path::PathBuf>>,
    /// Window only: open with this scenario (TOML) loaded and playing.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<std::path::PathBuf>,
    /// Window only: play the scenario to this simulated time (s) and pause there, the
    /// timeline's cursor at it (needs --scenario).
    #[arg(long, value_name = "T", requires = "scenario")]
    pub at: Option<f64>,
    /// Window only: pin the paper's move without (A) and with (B) the damper as references.
    #[arg(long)]
    pub pin_paper_ab: bool,
    /// Window only: write what each frame costs (wall and CPU time, and its parts) to this
    /// CSV when the window closes, and print the averages.
    #[arg(long, value_name = "FILE.csv")]
    pub frame_stats: Option<std::path::PathBuf>,
    /// Window only: open the window at this inner size in points, e.g. 1920x1080.
    #[arg(long, value_name = "WxH")]
    pub window_size: Option<String>,
    /// Window only: start in presentation mode (full screen, large type, the cutaway beside
    /// the plot of z and p1 - p2, the caption line); F11 or Esc leaves it.
    #[arg(long)]
    pub present: bool,
    /// Window only: open with the bond-graph panel shown (B toggles it).
    #[arg(long)]
    pub bondgraph: bool,
    /// Window only: open with the Modes panel shown (O toggles it): the linearised modes at
    /// the time shown, the pole map, the modes along the run.
    #[arg(long)]
    pub modes: bool,
    /// Window only: load this measured CSV at the start (its points in the plots, its
    /// factors in the Measurement window).
    #[arg(long, value_name = "FILE.csv")]
    pub measured: Option<std::path::PathBuf>,
    /// Window only: open the Study panel with this study running (NAME=LO:HI:N[:log], SI
    /// units as sweep's --vary; the paper's move without the damper).
    // The doc comment is clap's help text, shown as written: its brackets are no links.
    #[allow(rustdoc::broken_intra_doc_links)]
    #[arg(long, value_name = "NAME=LO:HI:N")]
    pub study: Option<String>,
    #[command(flatten)]
    pub params: ParamArgs,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate a scenario and print each move's quality factors.
    Simulate(simulate::SimulateArgs),
    /// Run the paper's two cases and print the quality factors beside the paper's.
    Report(report::ReportArgs),
    /// Simulate a scenario and render the cutaway off-screen to PNG frames (no window).
    Render(render::RenderArgs),
    /// Draw the paper's bond graph with every bond's effort and flow at one instant (SVG, PNG, JSON).
    Bondgraph(bondgraph::BondgraphArgs),
    /// Run a scenario for every combination of parameter values, or for random draws (a
    /// tolerance study), on every core, and collect the quality factors.
    Sweep(sweep::SweepArgs),
    /// Fit parameters to a measurement (Levenberg–Marquardt) and write the fitted set.
    Fit(fit::FitArgs),
    /// The linearised modes at an instant of a scenario (eigenvalues, frequency, damping,
    /// participation), or along a row of instants, each mode tracked.
    Modes(modes::ModesArgs),
    /// The amplitude spectrum of a signal of a run or a measurement over a window, its peaks
    /// and the damped modes fitted to it (matrix pencil).
    Spectrum(spectrum::SpectrumArgs),
    /// Write the cylinder as an FMI 3.0 co-simulation FMU (for FMPy, OpenModelica, Simulink,
    /// Dymola, ...; docs/fmu_python.md).
    Fmu(fmu::FmuArgs),
    /// The frequency response of the linearisation at an instant, from an input (p0, a force
    /// on the piston, the sleeve angle) to an output (z, p1, p1 − p2), as CSV, JSON, a Bode plot.
    Bode(bode::BodeArgs),
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Simulate(a)) => simulate::run(a),
        Some(Command::Report(a)) => report::run(a),
        Some(Command::Render(a)) => render::run(a),
        Some(Command::Bondgraph(a)) => bondgraph::run(a),
        Some(Command::Sweep(a)) => sweep::run(a),
        Some(Command::Fit(a)) => fit::run(a),
        Some(Command::Modes(a)) => modes::run(a),
        Some(Command::Spectrum(a)) => spectrum::run(a),
        Some(Command::Fmu(a)) => fmu::run(a),
        Some(Command::Bode(a)) => bode::run(a),
        None => {
            let scenario = match &cli.scenario {
                Some(f) => Some(hydropos_core::scenario::Scenario::load(f)?),
                None => None,
            };
            if let (Some(sc), Some(t)) = (&scenario, cli.at) {
                hydropos_app::core::check_at(sc, t)?;
            }
            hydropos_app::run_window(hydropos_app::WindowOptions {
                params: Some(cli.params.load()?),
                screenshot: cli.screenshot,
                quit_after_frames: cli.quit_after_frames,
                record: cli.record,
                params_file: cli.params.params.clone(),
                scenario,
                scenario_file: cli.scenario,
                at: cli.at,
                pin_paper_ab: cli.pin_paper_ab,
                frame_stats: cli.frame_stats,
                window_size: match &cli.window_size {
                    Some(s) => Some(
                        render::parse_size(s)
                            .map_err(|_| {
                                anyhow::anyhow!(
                                    "--window-size `{s}` is not allowed: write WIDTHxHEIGHT \
                                     in points, each 1 to 8192, e.g. 1920x1080"
                                )
                            })?
                            .map(|v| v as f32),
                    ),
                    None => None,
                },
                present: cli.present,
                bondgraph: cli.bondgraph,
                modes: cli.modes,
                measured: cli.measured,
                study: cli.study,
            })
        }
    }
}

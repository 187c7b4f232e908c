//! Arguments shared by several subcommands.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

/// The moves of a run for the JSON (shared with the Python module).
pub use hydropos_core::export::json_moves;
use hydropos_core::limits;
use hydropos_core::model::Params;

/// The solver's settings, with their limits (one definition for every command that runs the
/// model).
#[derive(Debug, Clone, Args)]
pub struct SolverArgs {
    /// Relative tolerance of the solver (1e-10 to 1e-4).
    #[arg(
        long,
        value_name = "R",
        default_value_t = hydropos_core::sim::DEFAULT_RTOL,
        allow_negative_numbers = true
    )]
    pub rtol: f64,
    /// Smallest step the solver may take before the run fails [s] (0 to 1; 0 leaves it to
    /// the solver).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub h_min: f64,
}

impl SolverArgs {
    /// The settings, refused with what is allowed when they would run away.
    pub fn config(&self) -> anyhow::Result<hydropos_core::sim::SimConfig> {
        limits::rtol(self.rtol)?;
        if !(self.h_min.is_finite() && self.h_min >= 0.0 && self.h_min <= 1.0) {
            anyhow::bail!(
                "--h-min {} s is not allowed: it must be a finite number in [0, 1] s (the \
                 smallest step before the run is stopped; 0 leaves it to the solver)",
                self.h_min
            );
        }
        Ok(hydropos_core::sim::SimConfig {
            rtol: self.rtol,
            h_min: self.h_min,
            ..Default::default()
        })
    }
}

/// Which parameter set, and overrides.
#[derive(Debug, Clone, Args)]
pub struct ParamArgs {
    /// Parameter file (TOML, SI units); default: the paper's set, assets/params/paper.toml.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override a parameter by name, e.g. --set F_c=50 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl ParamArgs {
    /// The validated parameter set.
    pub fn load(&self) -> anyhow::Result<Params> {
        Ok(hydropos_core::export::load_params(
            self.params.as_deref(),
            &self.set,
        )?)
    }
}

/// On or off, for flags like --damper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Switch {
    On,
    Off,
}

/// Writes to stdout; a reader that went away (`| head`) ends the output quietly.
pub fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(e).context("writing to standard output")
        }
        _ => Ok(()),
    }
}

/// A progress bar on stderr, `what` saying what `{pos}/{len}` count (e.g.
/// `"simulating {pos}/{len} ms"`); hidden when stderr is not a terminal.
pub fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{{spinner}} {what} [{{bar:40}}] {{elapsed}} (eta {{eta}})"
    )) {
        pb.set_style(style.progress_chars("=> "));
    }
    pb
}

/// `s` with control characters (escape sequences, carriage returns, …) and bidirectional
/// controls (U+202E RIGHT-TO-LEFT OVERRIDE, the isolates, the marks) written as `\u{..}`
/// escapes, so that echoed input cannot move the cursor, recolour the terminal, or flip the
/// rest of a printed line (a scenario named "\u{202e}lmth.exe" would print reversed). Newlines
/// and tabs stay.
pub fn escape_controls(s: &str) -> String {
    let escaped = |c: char| {
        (c.is_control() && c != '\n' && c != '\t') || hydropos_core::text::is_bidi_control(c)
    };
    if !s.chars().any(escaped) {
        return s.to_string();
    }
    s.chars()
        .map(|c| {
            if escaped(c) {
                c.escape_unicode().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(escape_controls("plain\nline"), "plain\nline");
        assert_eq!(escape_controls("a\u{1b}[31mred"), "a\\u{1b}[31mred");
        assert_eq!(escape_controls("x\ry\u{7}"), "x\\u{d}y\\u{7}");
        assert_eq!(
            escape_controls("name \u{202e}txt.exe\u{2066}"),
            "name \\u{202e}txt.exe\\u{2066}"
        );
    }

    #[test]
    fn limits_name_the_argument_the_value_and_why() {
        let e = limits::rtol(1e-20).unwrap_err().to_string();
        assert!(
            e.contains("--rtol 1e-20") && e.contains("[1e-10, 1e-4]") && e.contains("because"),
            "{e}"
        );
        assert!(limits::rtol(1e-6).is_ok());
        assert!(limits::sample_dt(f64::NAN).is_err());
        let e = limits::rows("the CSV", 30.0, 1e-12, limits::MAX_ROWS)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--max-rows") && e.contains("TB"), "{e}");
        assert!(limits::rows("the CSV", 0.3, 1e-4, limits::MAX_ROWS).is_ok());
        assert!(limits::frames(10_001, 30.0, 0.05, 10_000).is_err());
    }
}

//! Arguments shared by several subcommands.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use crate::model::params::PAPER_TOML;
use crate::model::Params;

/// The solver's settings, with their limits (one definition for every command that runs the
/// model).
#[derive(Debug, Clone, Args)]
pub struct SolverArgs {
    /// Relative tolerance of the solver (1e-10 to 1e-4).
    #[arg(
        long,
        value_name = "R",
        default_value_t = crate::sim::DEFAULT_RTOL,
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
    pub fn config(&self) -> anyhow::Result<crate::sim::SimConfig> {
        limits::rtol(self.rtol)?;
        if !(self.h_min.is_finite() && self.h_min >= 0.0 && self.h_min <= 1.0) {
            anyhow::bail!(
                "--h-min {} s is not allowed: it must be a finite number in [0, 1] s (the \
                 smallest step before the run is stopped; 0 leaves it to the solver)",
                self.h_min
            );
        }
        Ok(crate::sim::SimConfig {
            rtol: self.rtol,
            h_min: self.h_min,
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
        let p = match &self.params {
            Some(path) => Params::load(path, &self.set)?,
            None => Params::from_toml_str(PAPER_TOML, "assets/params/paper.toml", &self.set)?,
        };
        Ok(p)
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

/// The limits on the command line's numbers, each with the reason it exists (the README's
/// "Limits" section lists them). A refusal names the argument, the value, what is allowed
/// and why.
pub mod limits {
    use anyhow::anyhow;

    use crate::model::params::show_number;

    /// `--rtol`: the solver's relative tolerance.
    pub const RTOL: (f64, f64) = (1e-10, 1e-4);
    const RTOL_WHY: &str = "coarser tolerances cost more, not less (at 1e-3 the stick-slip \
        events chatter and the paper's move takes 100 times as long) and let the error control \
        accept steps that run away (rtol 1 ends with the piston 570 m out of its 40 mm \
        stroke); finer ones ask for more digits than the solver's double-precision Newton \
        iteration holds and take minutes per move";

    /// `--sample-dt`: the interval of the CSV rows and recorded samples [s].
    pub const SAMPLE_DT: (f64, f64) = (1e-6, 1.0);
    const SAMPLE_DT_WHY: &str = "finer than 1 µs shows nothing new (the fastest of the \
        model's motions, the supply conduits', takes ~0.1 ms) and only fills the disk; \
        coarser than 1 s misses whole moves, which settle in ~0.1 s";

    /// Default cap on the samples of a CSV or a recording (`--max-rows`).
    pub const MAX_ROWS: u64 = 5_000_000;
    /// Bytes of one CSV row, for the estimate in the message.
    const CSV_ROW_BYTES: f64 = 230.0;

    /// Default cap on the frames of `render` (`--max-frames`).
    pub const MAX_FRAMES: u64 = 10_000;

    /// `render --time-scale`: simulated seconds per second of playback.
    pub const TIME_SCALE: (f64, f64) = (1e-4, 100.0);
    const TIME_SCALE_WHY: &str = "slower than 1/10000 draws frames closer than the solution \
        changes (3 µs apart at 30 fps) and plans millions of them; faster than 100 skips \
        whole moves between frames";

    fn in_range(
        arg: &str,
        v: f64,
        (lo, hi): (f64, f64),
        unit: &str,
        why: &str,
    ) -> anyhow::Result<()> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            Err(anyhow!(
                "{arg} {}{unit} is not allowed: it must lie in [{}, {}]{unit}, because {why}",
                show_number(v),
                show_number(lo),
                show_number(hi)
            ))
        }
    }

    pub fn rtol(v: f64) -> anyhow::Result<()> {
        in_range("--rtol", v, RTOL, "", RTOL_WHY)
    }

    pub fn sample_dt(v: f64) -> anyhow::Result<()> {
        in_range("--sample-dt", v, SAMPLE_DT, " s", SAMPLE_DT_WHY)
    }

    pub fn time_scale(v: f64) -> anyhow::Result<()> {
        in_range("--time-scale", v, TIME_SCALE, "", TIME_SCALE_WHY)
    }

    /// Refuses a CSV or recording of more than `max` samples (`what` says which outputs).
    pub fn rows(what: &str, duration: f64, dt: f64, max: u64) -> anyhow::Result<()> {
        let n = (duration / dt + 1e-9).floor() + 1.0;
        if n <= max as f64 {
            return Ok(());
        }
        Err(anyhow!(
            "{what} every --sample-dt {} s over {} s would hold {n:.3e} samples \
             (a CSV of about {}); at most {max} are written (about {} of CSV) unless you allow \
             more with --max-rows N, so that a slip of the sampling interval cannot fill the disk",
            show_number(dt),
            show_number(duration),
            bytes(n * CSV_ROW_BYTES),
            bytes(max as f64 * CSV_ROW_BYTES)
        ))
    }

    /// Refuses a render of more than `max` frames.
    pub fn frames(n: u64, fps: f64, time_scale: f64, max: u64) -> anyhow::Result<()> {
        if n <= max {
            return Ok(());
        }
        Err(anyhow!(
            "render would draw {n} frames ({fps} fps at --time-scale {time_scale}: {:.1} min of \
             playback); at most {max} are drawn unless you allow more with --max-frames N, so \
             that a slip of --time-scale or --fps cannot run for hours and fill the disk",
            n as f64 / fps / 60.0
        ))
    }

    fn bytes(b: f64) -> String {
        match b {
            b if b >= 1e12 => format!("{:.1} TB", b / 1e12),
            b if b >= 1e9 => format!("{:.1} GB", b / 1e9),
            b if b >= 1e6 => format!("{:.0} MB", b / 1e6),
            b => format!("{:.0} kB", b / 1e3),
        }
    }
}

/// `s` with control characters (escape sequences, carriage returns, …) written as `\u{..}`
/// escapes, so that echoed input cannot move the cursor or recolour the terminal. Newlines
/// and tabs stay.
pub fn escape_controls(s: &str) -> String {
    if !s.chars().any(|c| c.is_control() && c != '\n' && c != '\t') {
        return s.to_string();
    }
    s.chars()
        .map(|c| {
            if c.is_control() && c != '\n' && c != '\t' {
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

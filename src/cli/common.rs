//! Arguments shared by several subcommands.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use crate::model::params::PAPER_TOML;
use crate::model::Params;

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

/// Creates a file for writing, with a message that names it.
pub fn create_file(path: &std::path::Path, what: &str) -> anyhow::Result<std::fs::File> {
    std::fs::File::create(path).with_context(|| {
        format!(
            "cannot write the {what} file `{}`; choose a path in a writable folder",
            path.display()
        )
    })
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

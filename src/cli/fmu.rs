//! `hydropos fmu`: writes the cylinder as an FMI 3.0 co-simulation FMU (crates/fmu).

use std::path::PathBuf;

use anyhow::{anyhow, bail};
use clap::Args;

use super::common::{escape_controls, ParamArgs};
use hydropos_core::outputs::{self, Format, OutputPlan};
use hydropos_fmu::package;

#[derive(Debug, Args)]
pub struct FmuArgs {
    /// The FMU to write (FILE.fmu).
    #[arg(long, value_name = "FILE.fmu")]
    pub out: PathBuf,
    /// The parameters' start values (the FMU's parameters can still be set by its user).
    #[command(flatten)]
    pub params: ParamArgs,
}

pub fn run(a: FmuArgs) -> anyhow::Result<()> {
    if a.out.extension().and_then(|e| e.to_str()) != Some("fmu") {
        bail!(
            "--out `{}` is not allowed: an FMU's file name ends in .fmu (importers look for it), \
             e.g. --out cylinder.fmu",
            escape_controls(&a.out.display().to_string())
        );
    }
    // Every output is checked against the inputs before anything is read or made.
    let mut plan = OutputPlan::new();
    if let Some(p) = &a.params.params {
        plan.input("--params", p);
    }
    plan.output("--out", &a.out, Format::FMU);
    plan.check()?;
    let params = a.params.load()?;
    let lib = package::find_library().map_err(|e| anyhow!("{e}"))?;
    let library = std::fs::read(&lib).map_err(|e| {
        anyhow!(
            "cannot read the FMU's shared library `{}`: {e}",
            lib.display()
        )
    })?;
    let files = package::files(&params, &library);
    outputs::write_whole("--out", &a.out, |w| package::write_zip(w, &files))?;
    eprintln!(
        "FMU written to {} (FMI 3.0 co-simulation, {}; shared library {})",
        escape_controls(&a.out.display().to_string()),
        package::platform(),
        lib.display()
    );
    Ok(())
}

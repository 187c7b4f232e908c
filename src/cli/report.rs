//! `hydropos report`: the paper's two cases beside the paper's quality factors.

use std::path::PathBuf;

use anyhow::anyhow;
use clap::Args;

use super::common::{emit, ParamArgs};
use crate::analysis::paper::{PAPER_DAMPER, PAPER_NO_DAMPER, ROWS};
use crate::analysis::quality::QualityFactors;
use crate::model::Params;
use crate::plot::{write_paper_figure, CaseTrace};
use crate::scenario::builtin;
use crate::scenario::run::run_scenario;
use crate::sim::SimConfig;

#[derive(Debug, Args)]
pub struct ReportArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Print the table as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write a figure like the paper's Figs. 6 and 9 (p1 − p2, z, v_z; both cases) as PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

/// The model's factors for both cases, with their traces for the figure.
pub struct PaperCases {
    pub no_damper: (QualityFactors, CaseTrace),
    pub damper: (QualityFactors, CaseTrace),
}

/// Runs the paper's move without and with the damper.
pub fn run_paper_cases(params: &Params) -> anyhow::Result<PaperCases> {
    let case = |file: &str| -> anyhow::Result<(QualityFactors, CaseTrace)> {
        let sc = builtin(file).ok_or_else(|| anyhow!("the built-in scenario {file} is missing"))?;
        let mut trace = CaseTrace {
            label: sc.name.clone(),
            ..CaseTrace::default()
        };
        let res = run_scenario(params, &sc, SimConfig::default(), Some(1e-4), &mut |s| {
            trace.t.push(s.t);
            trace.dp.push(s.dp());
            trace.z.push(s.state.z);
            trace.v.push(s.state.v_z);
            Ok(())
        })
        .map_err(|f| anyhow!("{}: {}", sc.name, f.error))?;
        let q = res
            .moves
            .first()
            .map(|m| m.factors)
            .ok_or_else(|| anyhow!("{}: no move", sc.name))?;
        Ok((q, trace))
    };
    Ok(PaperCases {
        no_damper: case("paper_no_damper.toml")?,
        damper: case("paper_damper.toml")?,
    })
}

/// The side-by-side table as text, with a reason under each row that cannot match.
pub fn table_text(no_damper: &QualityFactors, damper: &QualityFactors) -> String {
    let mut s = String::new();
    s.push_str("Quality factors of the move 3 -> 1 (z0 = 40 mm): the paper beside this model\n\n");
    s.push_str(&format!(
        "{:<28} {:>12} {:>12} {:>12} {:>12}\n",
        "factor", "paper", "model", "paper", "model"
    ));
    s.push_str(&format!(
        "{:<28} {:>25} {:>25}\n",
        "", "-- no damper --", "-- damper --"
    ));
    for r in &ROWS {
        let label = format!("{} {}", r.symbol, r.label());
        s.push_str(&format!(
            "{:<28} {:>12.2} {:>12.2} {:>12.2} {:>12.2}\n",
            label,
            (r.get)(&PAPER_NO_DAMPER),
            (r.get)(no_damper),
            (r.get)(&PAPER_DAMPER),
            (r.get)(damper)
        ));
        if let Some(why) = r.reason_no_damper {
            s.push_str(&format!("    no damper: {why}\n"));
        }
        if let Some(why) = r.reason_damper {
            s.push_str(&format!("    damper: {why}\n"));
        }
    }
    s
}

pub fn run(a: ReportArgs) -> anyhow::Result<()> {
    let params = a.params.load()?;
    if let Some(p) = &a.plot {
        super::common::create_file(p, "plot")?;
    }
    let cases = run_paper_cases(&params)?;
    if a.json {
        let v = serde_json::json!({
            "no_damper": { "paper": PAPER_NO_DAMPER, "model": cases.no_damper.0 },
            "damper": { "paper": PAPER_DAMPER, "model": cases.damper.0 },
        });
        emit(&format!("{v}\n"))?;
    } else {
        emit(&table_text(&cases.no_damper.0, &cases.damper.0))?;
    }
    if let Some(p) = &a.plot {
        write_paper_figure(p, &cases.no_damper.1, &cases.damper.1)?;
        if !a.json {
            emit(&format!("\nfigure written to {}\n", p.display()))?;
        }
    }
    Ok(())
}

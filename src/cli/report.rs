//! `hydropos report`: the paper's two cases beside the paper's quality factors.

use std::path::PathBuf;

use anyhow::anyhow;
use clap::Args;

use super::common::{emit, ParamArgs};
use hydropos_core::analysis::paper::{PAPER_DAMPER, PAPER_NO_DAMPER, ROWS};
use hydropos_core::analysis::quality::QualityFactors;
use hydropos_core::model::Params;
use hydropos_core::run::{on_sample, run_scenario};
use hydropos_core::scenario::builtin;
use hydropos_core::scenario::moves::Move;
use hydropos_core::sim::SimConfig;
use hydropos_figures::plot::{write_cases_figure, CaseTrace, MeasuredTrace};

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
    /// A measurement of the move without the damper (CSV, the columns of `simulate --csv`,
    /// SI units): its points in the figure, its quality factors beside the model's.
    #[arg(long, value_name = "FILE.csv")]
    pub measured: Option<PathBuf>,
    /// The same for the move with the damper.
    #[arg(long, value_name = "FILE.csv")]
    pub measured_damper: Option<PathBuf>,
}

/// The model's factors for both cases, with their traces for the figure.
pub struct PaperCases {
    pub no_damper: (QualityFactors, CaseTrace),
    pub damper: (QualityFactors, CaseTrace),
    /// The move of each case (no damper, damper).
    pub moves: [Move; 2],
}

/// Runs the paper's move without and with the damper.
pub fn run_paper_cases(params: &Params) -> anyhow::Result<PaperCases> {
    let case = |file: &str| -> anyhow::Result<(QualityFactors, CaseTrace, Move)> {
        let sc = builtin(file).ok_or_else(|| anyhow!("the built-in scenario {file} is missing"))?;
        let mut trace = CaseTrace {
            label: sc.name.clone(),
            ..CaseTrace::default()
        };
        let mut sink = on_sample(|s| {
            trace.t.push(s.t);
            trace.dp.push(s.dp());
            trace.z.push(s.state.z);
            trace.v.push(s.state.v_z);
            Ok(())
        });
        let res = run_scenario(params, &sc, SimConfig::default(), Some(1e-4), &mut sink)
            .map_err(|f| anyhow!("{}: {}", sc.name, f.error))?;
        let m = res
            .moves
            .first()
            .copied()
            .ok_or_else(|| anyhow!("{}: no move", sc.name))?;
        Ok((m.factors, trace, m))
    };
    let (q0, t0, m0) = case("paper_no_damper.toml")?;
    let (q1, t1, m1) = case("paper_damper.toml")?;
    Ok(PaperCases {
        no_damper: (q0, t0),
        damper: (q1, t1),
        moves: [m0, m1],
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
    let measured = [
        super::measured::load(a.measured.as_deref())?,
        super::measured::load(a.measured_damper.as_deref())?,
    ];
    if let Some(p) = &a.plot {
        // Checked now (folder, inputs), written whole at the end: a failure leaves no file.
        let mut plan = hydropos_core::outputs::OutputPlan::new();
        for (flag, m) in [
            ("--measured", &a.measured),
            ("--measured-damper", &a.measured_damper),
            ("--params", &a.params.params),
        ] {
            if let Some(m) = m {
                plan.input(flag, m);
            }
        }
        plan.output("--plot", p, hydropos_core::outputs::Format::PNG)
            .check()?;
    }
    let cases = run_paper_cases(&params)?;
    if a.json {
        let mut v = serde_json::json!({
            "no_damper": { "paper": PAPER_NO_DAMPER, "model": cases.no_damper.0 },
            "damper": { "paper": PAPER_DAMPER, "model": cases.damper.0 },
        });
        for ((key, m), mv) in ["no_damper", "damper"]
            .iter()
            .zip(&measured)
            .zip(&cases.moves)
        {
            if let Some(m) = m {
                v[*key]["measured"] = super::measured::comparison_json(m, std::slice::from_ref(mv));
            }
        }
        emit(&format!("{v}\n"))?;
    } else {
        emit(&table_text(&cases.no_damper.0, &cases.damper.0))?;
        for ((what, m), mv) in ["without the damper", "with the damper"]
            .iter()
            .zip(&measured)
            .zip(&cases.moves)
        {
            if let Some(m) = m {
                emit(&format!("\nThe measurement of the move {what}:\n"))?;
                emit(&super::measured::comparison_text(
                    m,
                    std::slice::from_ref(mv),
                ))?;
            }
        }
    }
    if let Some(p) = &a.plot {
        let traces: Vec<Option<MeasuredTrace>> = measured
            .iter()
            .map(|m| m.as_ref().map(MeasuredTrace::of))
            .collect();
        write_cases_figure(
            p,
            "Positioning move 3 -> 1: without damper (Fig. 6) and with damper (Fig. 9)",
            &[&cases.no_damper.1, &cases.damper.1],
            &[traces[0].as_ref(), traces[1].as_ref()],
        )?;
        if !a.json {
            emit(&format!("\nfigure written to {}\n", p.display()))?;
        }
    }
    Ok(())
}

//! `hydropos sweep`: a parameter sweep or a tolerance study of a scenario, on every core.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use anyhow::anyhow;
use clap::Args;
use hydropos_core::limits;

use super::common::{emit, progress_bar, ParamArgs, SolverArgs, Switch};
use super::record;
use super::simulate::load_scenario;
use hydropos_core::analysis::paper::ROWS;
use hydropos_core::analysis::paper::{PAPER_DAMPER, PAPER_NO_DAMPER};
use hydropos_core::model::Params;
use hydropos_core::outputs::{self, Kept};
use hydropos_core::study::run::{run_study, CaseError, Row, Study, NOT_RUN};
use hydropos_core::study::spec::{shares, Share, Spec};
use hydropos_core::study::spread;
use hydropos_core::study::vary::{unit_of, Plan, PlanKind, Vary};
use hydropos_figures::study::{check_plottable, fmt_value, write_study_figure, Marks};

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Scenario file (TOML), e.g. assets/scenarios/paper_no_damper.toml.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// A parameter and its values: NAME=LO:HI:N, NAME=LO:HI:N:log, NAME=V1,V2,...,
    /// NAME=normal:MEAN:SD or NAME=uniform:LO:HI (SI units; repeatable).
    #[arg(long, value_name = "NAME=VALUES", required = true)]
    pub vary: Vec<String>,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Runs of a tolerance study (random variations).
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Seed of a tolerance study's draw (the same seed gives the same study).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 1,
        allow_negative_numbers = true
    )]
    pub seed: i64,
    /// A limit on a quality factor, e.g. "deviation_mm<=2": the share of runs within it is
    /// printed (repeatable).
    #[arg(long, value_name = "FACTOR<=X")]
    pub spec: Vec<String>,
    /// Threads (default: one per core; at most 4 per core).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub jobs: Option<i64>,
    /// Start with the damper connected or not (overrides the scenario's start).
    #[arg(long, value_name = "on|off")]
    pub damper: Option<Switch>,
    /// Simulated duration [s] (overrides the scenario's).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Print every run as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write one row per run and move as CSV.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write the figure: factors against the parameter (one), heat maps (two), histograms
    /// (a tolerance study).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub solver: SolverArgs,
}

pub fn run(a: SweepArgs) -> anyhow::Result<()> {
    let config = a.solver.config()?;
    let jobs = limits::jobs(a.jobs)?;
    let seed = limits::count("--seed", a.seed)?;
    let varies = a
        .vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<Result<Vec<_>, _>>()?;
    let specs = a
        .spec
        .iter()
        .map(|s| Spec::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    let plan = Plan::new(&varies, a.samples, seed)?;
    if a.plot.is_some() {
        check_plottable(&plan).map_err(|e| anyhow!("{e}"))?;
    }
    let base = a.params.load()?;
    let scenario = load_scenario(&a.scenario, a.damper, a.duration)?;
    let mut inputs: Vec<(&str, &std::path::Path)> = vec![("--scenario", a.scenario.as_path())];
    if let Some(p) = &a.params.params {
        inputs.push(("--params", p.as_path()));
    }
    let mut outs: Vec<(&str, &std::path::Path, outputs::Format)> = Vec::new();
    if let Some(p) = &a.csv {
        outs.push(("--csv", p.as_path(), outputs::Format::CSV));
    }
    if let Some(p) = &a.plot {
        outs.push(("--plot", p.as_path(), outputs::Format::PNG));
    }
    outputs::check_pairs(&inputs, &outs)?;

    let study = Study {
        base: base.clone(),
        scenario,
        config,
        plan,
    };
    let n = study.plan.points.len();
    record::catch_interrupt();
    let cancel = AtomicBool::new(false);
    let progress = progress_bar(n as u64, "runs {pos}/{len}");
    let rows = run_study(&study, jobs, Some(&cancel), &|_row| {
        if record::interrupted() {
            cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        progress.inc(1);
    })?;
    progress.finish_and_clear();
    let interrupted = rows
        .iter()
        .any(|r| matches!(r.outcome, Err(CaseError::NotRun)));
    let shares = shares(&specs, &rows);
    let failed_all = !interrupted && rows.iter().all(|r| r.outcome.is_err());

    // An interrupted study never replaces an existing CSV (its rows go beside it as
    // .incomplete), and neither it nor a study whose every run failed draws a figure.
    let mut said: Vec<String> = Vec::new();
    if let Some(p) = &a.csv {
        let text = csv_text(&study.plan, &rows);
        let kept = outputs::write_whole_or_incomplete("--csv", p, !interrupted, |w| {
            w.write_all(text.as_bytes())
        })?;
        if interrupted {
            said.push(match kept {
                Kept::AtTarget(k) => format!(
                    "the study's CSV is incomplete: `{}` holds the runs that were done",
                    k.display()
                ),
                Kept::Beside { target, kept } => format!(
                    "`{}` was left as it was; the incomplete study is in `{}`",
                    target.display(),
                    kept.display()
                ),
                Kept::Nothing => "no CSV was kept".to_string(),
            });
        }
    }
    let figure_written = match &a.plot {
        Some(p) if !interrupted && !failed_all => {
            let marks = marks(&study, &base, &rows, &specs, &shares, &a.scenario);
            write_study_figure(p, &study.plan, &rows, &marks)?;
            true
        }
        Some(p) => {
            said.push(format!("no figure was written to `{}`", p.display()));
            false
        }
        None => false,
    };
    if a.json {
        emit(&format!("{}\n", json_value(&study.plan, &rows, &shares)))?;
    } else {
        emit(&text(&study, &rows, &shares))?;
        if !interrupted {
            if let Some(p) = &a.csv {
                emit(&format!("CSV written to {}\n", p.display()))?;
            }
        }
        if figure_written {
            if let Some(p) = &a.plot {
                emit(&format!("figure written to {}\n", p.display()))?;
            }
        }
    }
    let said = if said.is_empty() {
        String::new()
    } else {
        format!("; {}", said.join("; "))
    };
    if interrupted {
        return Err(anyhow!(
            "{}: {} of {n} runs were not run; their rows say \"{NOT_RUN}\"{said}",
            hydropos_core::interrupt::INTERRUPTED,
            rows.iter()
                .filter(|r| matches!(r.outcome, Err(CaseError::NotRun)))
                .count()
        ));
    }
    if failed_all {
        let first = rows
            .iter()
            .find_map(|r| r.outcome.as_ref().err())
            .map_or(String::new(), |e| format!(" (the first: {e})"));
        return Err(anyhow!(
            "every one of the {n} runs failed{first}: the study has no results{said}"
        ));
    }
    Ok(())
}

/// What the figure marks: the nominal and the paper's values.
fn marks(
    study: &Study,
    base: &Params,
    rows: &[Row],
    specs: &[Spec],
    shares: &[Share],
    path: &std::path::Path,
) -> Marks {
    let paper = Params::paper().ok();
    let value = |p: &Params, name: &str| -> f64 {
        match name.strip_prefix("positions.") {
            Some("1") => p.positions.p1,
            Some("2") => p.positions.p2,
            Some("3") => p.positions.p3,
            Some("4") => p.positions.p4,
            _ => p.scalar(name).unwrap_or(f64::NAN),
        }
    };
    let first_move = rows
        .iter()
        .find_map(|r| r.outcome.as_ref().ok().and_then(|m| m.first().copied()));
    // The paper reports the move 3 -> 1 from rest, with or without the damper.
    let paper_factors = first_move
        .filter(|m| m.from == Some(3) && m.to == 1 && m.t_start == 0.0)
        .map(|_| {
            let damper_on = study.scenario.damper
                || study
                    .scenario
                    .events
                    .iter()
                    .any(|e| e.t == 0.0 && e.damper == Some(true));
            if damper_on {
                PAPER_DAMPER
            } else {
                PAPER_NO_DAMPER
            }
        });
    let what = match study.plan.kind {
        PlanKind::Random { samples, seed } => {
            format!("Tolerance study ({samples} runs, seed {seed})")
        }
        PlanKind::Grid { .. } => format!("Sweep of {}", study.plan.names.join(" and ")),
    };
    let mv = first_move.map_or(String::new(), |m| {
        format!(
            ", move {} -> {}",
            m.from.map_or("-".into(), |f| f.to_string()),
            m.to
        )
    });
    Marks {
        title: format!(
            "{what}: {}{mv}",
            path.file_name().map_or_else(
                || path.display().to_string(),
                |f| f.to_string_lossy().into()
            )
        ),
        nominal: study.plan.names.iter().map(|n| value(base, n)).collect(),
        paper_set: study
            .plan
            .names
            .iter()
            .map(|n| paper.as_ref().map_or(f64::NAN, |p| value(p, n)))
            .collect(),
        paper_factors,
        specs: specs.to_vec(),
        shares: shares.to_vec(),
    }
}

/// `{"runs": [{"params": {NAME: value}, "moves": [...], "error": null}]}`, with `"specs"`
/// when limits were given.
pub fn json_value(plan: &Plan, rows: &[Row], shares: &[Share]) -> serde_json::Value {
    let runs: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            let params: serde_json::Map<String, serde_json::Value> = plan
                .names
                .iter()
                .zip(&r.values)
                .map(|(n, v)| (n.clone(), serde_json::json!(v)))
                .collect();
            let (moves, error) = match &r.outcome {
                Ok(m) => (super::common::json_moves(m), None),
                Err(e) => (Vec::new(), Some(e.to_string())),
            };
            serde_json::json!({ "params": params, "moves": moves, "error": error })
        })
        .collect();
    let mut v = serde_json::json!({ "runs": runs });
    if !shares.is_empty() {
        v["specs"] = serde_json::json!(shares);
    }
    if let PlanKind::Random { samples, seed } = plan.kind {
        v["seed"] = serde_json::json!(seed);
        v["samples"] = serde_json::json!(samples);
    }
    v
}

/// One row per run and move (a failed run: one row with its error).
pub fn csv_text(plan: &Plan, rows: &[Row]) -> String {
    hydropos_core::export::sweep_csv(plan, rows)
}

/// The text table's column widths of the five factors, in the order of `ROWS`.
const FACTOR_WIDTHS: [usize; 5] = [9, 10, 9, 9, 10];

/// The text report: a table of the runs (a sweep) or the spread of the factors and the
/// shares within the limits (a tolerance study).
fn text(study: &Study, rows: &[Row], shares: &[Share]) -> String {
    let plan = &study.plan;
    let failed: Vec<&Row> = rows.iter().filter(|r| r.outcome.is_err()).collect();
    let mut out = format!(
        "{}: {} runs ({} failed)\n\n",
        study.scenario.name,
        rows.len(),
        failed.len()
    );
    let heads: Vec<String> = plan
        .names
        .iter()
        .map(|n| format!("{n} [{}]", unit_of(n).unwrap_or("-")))
        .collect();
    match plan.kind {
        PlanKind::Grid { .. } => {
            for h in &heads {
                out.push_str(&format!("{h:>16} "));
            }
            out.push_str(&format!(
                "{:>6} {:>9} {:>10} {:>9} {:>9} {:>10}\n",
                "move", "δp [%]", "t_p [ms]", "T [ms]", "δ0 [%]", "|Δz| [mm]"
            ));
            for r in rows {
                let vals: String = r
                    .values
                    .iter()
                    .map(|v| format!("{:>16} ", fmt_value(*v)))
                    .collect();
                match &r.outcome {
                    Ok(moves) => {
                        for m in moves {
                            // the paper's table's factors, each to its printed digits
                            let factors: String = ROWS
                                .iter()
                                .zip(FACTOR_WIDTHS)
                                .map(|(row, w)| match m.factor(row) {
                                    Some(v) => format!(" {v:>w$.d$}", d = row.decimals),
                                    None => format!(" {:>w$}", "—"),
                                })
                                .collect();
                            out.push_str(&format!(
                                "{vals}{:>6}{factors}\n",
                                format!(
                                    "{}>{}",
                                    m.from.map_or("-".into(), |f| f.to_string()),
                                    m.to
                                ),
                            ));
                        }
                        if moves.is_empty() {
                            out.push_str(&format!("{vals}  no move\n"));
                        }
                    }
                    Err(e) => out.push_str(&format!("{vals}  failed: {e}\n")),
                }
            }
        }
        PlanKind::Random { samples, seed } => {
            out.push_str(&format!(
                "tolerance study: {samples} runs drawn with seed {seed}: {}\n\n",
                study
                    .plan
                    .names
                    .iter()
                    .zip(&heads)
                    .map(|(_, h)| h.clone())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            out.push_str("spread of the first move's factors over the runs that ran:\n");
            out.push_str(&format!(
                "{:<22} {:>10} {:>10} {:>10} {:>10}\n",
                "factor", "mean", "sd", "min", "max"
            ));
            let ran: Vec<&Row> = rows.iter().collect();
            for row in &ROWS {
                let Some(sp) = spread::spread(&spread::values(&ran, row)) else {
                    continue;
                };
                out.push_str(&format!(
                    "{:<22} {:>10.3} {:>10.3} {:>10.3} {:>10.3}\n",
                    format!("{} [{}]", row.field, row.unit),
                    sp.mean,
                    sp.sd,
                    sp.min,
                    sp.max
                ));
            }
            for r in &failed {
                let vals: Vec<String> = plan
                    .names
                    .iter()
                    .zip(&r.values)
                    .map(|(n, v)| format!("{n} = {}", fmt_value(*v)))
                    .collect();
                out.push_str(&format!(
                    "run {} ({}) failed: {}\n",
                    r.index,
                    vals.join(", "),
                    r.outcome
                        .as_ref()
                        .err()
                        .map_or(String::new(), |e| e.to_string())
                ));
            }
        }
    }
    if !shares.is_empty() {
        out.push('\n');
        for s in shares {
            out.push_str(&s.line());
            out.push('\n');
        }
    }
    out
}

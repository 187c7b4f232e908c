//! `hydropos fit`: calibrate parameters against a measurement (Levenberg–Marquardt).

use std::path::PathBuf;

use clap::Args;
use hydropos_core::limits;

use super::common::{emit, ParamArgs, SolverArgs, Switch};
use super::simulate::load_scenario;
use hydropos_core::measured::Measurement;
use hydropos_core::outputs;
use hydropos_core::study::fit::{fit, parse_weights, FitResult, FitSpec};
use hydropos_core::study::vary::unit_of;
use hydropos_figures::study::fmt_value;

#[derive(Debug, Args)]
pub struct FitArgs {
    /// Scenario file (TOML): the commands the measured run was given.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// The measurement (CSV, the columns of `simulate --csv`, SI units).
    #[arg(long, value_name = "FILE.csv")]
    pub measured: PathBuf,
    /// The parameters to fit, e.g. R_th,F_c (they start from their current values).
    #[arg(
        long,
        value_name = "NAME[,NAME...]",
        value_delimiter = ',',
        required = true
    )]
    pub free: Vec<String>,
    /// Weight of each compared signal, per mm, MPa, m/s or L/min, e.g. z=1,p1=0.1 (default:
    /// every measured signal, weight 1).
    #[arg(long, value_name = "SIGNAL=W,...")]
    pub weights: Option<String>,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Write the fitted parameter set here (a file that --params takes).
    #[arg(long, value_name = "FILE.toml")]
    pub out: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Threads (default: one per core; at most 4 per core).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub jobs: Option<i64>,
    /// Start with the damper connected or not (overrides the scenario's start).
    #[arg(long, value_name = "on|off")]
    pub damper: Option<Switch>,
    #[command(flatten)]
    pub solver: SolverArgs,
}

pub fn run(a: FitArgs) -> anyhow::Result<()> {
    let config = a.solver.config()?;
    let jobs = limits::jobs(a.jobs)?;
    let weights = match &a.weights {
        Some(w) => parse_weights(w)?,
        None => Vec::new(),
    };
    let start = a.params.load()?;
    let scenario = load_scenario(&a.scenario, a.damper, None)?;
    let measured = Measurement::load(&a.measured)?;
    if let Some(out) = &a.out {
        let mut inputs: Vec<(&str, &std::path::Path)> = vec![
            ("--scenario", a.scenario.as_path()),
            ("--measured", a.measured.as_path()),
        ];
        if let Some(p) = &a.params.params {
            inputs.push(("--params", p.as_path()));
        }
        outputs::check_pairs(&inputs, &[("--out", out.as_path(), outputs::Format::TOML)])?;
    }
    let spec = FitSpec {
        free: a.free.iter().map(|s| s.trim().to_string()).collect(),
        weights,
        config,
        jobs,
    };
    let res = fit(&start, &scenario, &measured, &spec)?;
    if let Some(out) = &a.out {
        outputs::write_text("--out", out, &fitted_toml(&res, &a))?;
    }
    if a.json {
        emit(&format!("{}\n", json_value(&res)))?;
    } else {
        emit(&text(&res, &a))?;
    }
    for f in &res.fitted {
        if let Some(w) = &f.warning {
            eprintln!("warning: {}: {w}", f.name);
        }
    }
    if !res.converged {
        eprintln!(
            "warning: Levenberg–Marquardt stopped without converging ({}); the values are the best found",
            res.termination
        );
    }
    Ok(())
}

fn with_unit(name: &str) -> String {
    format!("[{}]", unit_of(name).unwrap_or("-"))
}

fn text(r: &FitResult, a: &FitArgs) -> String {
    let mut s = format!(
        "fit of {} to `{}` ({} samples compared, {} runs)\n\n",
        r.fitted
            .iter()
            .map(|f| f.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        a.measured.display(),
        r.residuals,
        r.runs
    );
    s.push_str(&format!(
        "{:<14} {:>14} {:>14} {:>14}  {}\n",
        "parameter", "start", "fitted", "±1σ", "unit"
    ));
    for f in &r.fitted {
        let sigma = match f.sigma {
            Some(x) => fmt_value(x),
            None => "not determined".into(),
        };
        s.push_str(&format!(
            "{:<14} {:>14} {:>14} {:>14}  {}\n",
            f.name,
            fmt_value(f.start),
            fmt_value(f.value),
            sigma,
            with_unit(&f.name)
        ));
        if let Some(w) = &f.warning {
            s.push_str(&format!("    {w}\n"));
        }
    }
    s.push_str(&format!(
        "\nRMS of the weighted residuals: {:.5} before, {:.5} after\n",
        r.rms_before, r.rms_after
    ));
    for (sig, b, af) in &r.rms_by_signal {
        s.push_str(&format!(
            "  {sig}: RMS {:.5} -> {:.5} {}\n",
            b,
            af,
            sig.signal().display.symbol
        ));
    }
    let n = r.fitted.len();
    for i in 0..n {
        for j in i + 1..n {
            let c = r.correlation[i][j];
            if c.abs() > 0.95 {
                s.push_str(&format!(
                    "warning: {} and {} are {:.3} correlated: the data hardly tell them apart\n",
                    r.fitted[i].name, r.fitted[j].name, c
                ));
            }
        }
    }
    if let Some(out) = &a.out {
        s.push_str(&format!(
            "\nfitted parameter set written to {} (use it with --params)\n",
            out.display()
        ));
    }
    s
}

/// `{"fitted": {NAME: {"value", "sigma"}}, "rms_before", "rms_after", "runs"}` and the
/// details (start, warning, per-signal RMS, correlation, termination).
pub fn json_value(r: &FitResult) -> serde_json::Value {
    let fitted: serde_json::Map<String, serde_json::Value> = r
        .fitted
        .iter()
        .map(|f| {
            (
                f.name.clone(),
                serde_json::json!({
                    "value": f.value,
                    "sigma": f.sigma,
                    "start": f.start,
                    "determined": f.sigma.is_some(),
                    "warning": f.warning,
                }),
            )
        })
        .collect();
    let by_signal: serde_json::Map<String, serde_json::Value> = r
        .rms_by_signal
        .iter()
        .map(|(s, b, a)| {
            (
                s.name().to_string(),
                serde_json::json!({"before": b, "after": a, "unit": s.signal().display.symbol}),
            )
        })
        .collect();
    serde_json::json!({
        "fitted": fitted,
        "rms_before": r.rms_before,
        "rms_after": r.rms_after,
        "runs": r.runs,
        "rms_by_signal": by_signal,
        "correlation": r.correlation,
        "samples": r.residuals,
        "converged": r.converged,
        "termination": r.termination,
    })
}

fn fitted_toml(r: &FitResult, a: &FitArgs) -> String {
    let mut s = format!(
        "# Fitted by `hydropos fit` to `{}` (scenario `{}`); SI units.\n",
        a.measured.display(),
        a.scenario.display()
    );
    for f in &r.fitted {
        let sigma = f
            .sigma
            .map_or("not determined by the data".to_string(), |x| {
                format!("± {x:e}")
            });
        s.push_str(&format!(
            "# {} = {:e} {sigma} {} (start {:e})\n",
            f.name,
            f.value,
            with_unit(&f.name),
            f.start
        ));
    }
    s.push_str(&format!(
        "# RMS of the weighted residuals: {:e} before, {:e} after\n",
        r.rms_before, r.rms_after
    ));
    // A value the data do not determine is no result (R_th = 6.857e42 was written): the
    // file keeps such a parameter at its start value and says so.
    let mut params = r.params.clone();
    for f in r.fitted.iter().filter(|f| f.sigma.is_none()) {
        if params.set_scalar(&f.name, f.start).is_ok() {
            s.push_str(&format!(
                "# {} is kept at its start value {:e}: the data do not determine it\n",
                f.name, f.start
            ));
        }
    }
    s.push('\n');
    s.push_str(&params.to_toml());
    s
}

//! `hydropos simulate`: run a scenario, print quality factors, optionally write CSV.

use std::io::{BufWriter, Write};
use std::path::PathBuf;

use anyhow::{anyhow, Context};
use clap::Args;

use super::common::{create_file, emit, progress_bar, ParamArgs, Switch};
use super::record::{self, RecordArgs};
use crate::scenario::moves::Move;
use crate::scenario::run::{run_scenario, RunResult};
use crate::scenario::Scenario;
use crate::sim::{SimConfig, Snapshot};

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scenario file (TOML), e.g. assets/scenarios/paper_no_damper.toml.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Start with the damper connected or not (overrides the scenario's start).
    #[arg(long, value_name = "on|off")]
    pub damper: Option<Switch>,
    /// Simulated duration [s] (overrides the scenario's).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Sample interval of the CSV and of the recording [s].
    #[arg(long, value_name = "S", default_value_t = 1e-4)]
    pub sample_dt: f64,
    /// Write the trajectory as CSV (SI units) to FILE.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Print the moves and their quality factors as JSON.
    #[arg(long)]
    pub json: bool,
    /// Relative tolerance of the solver.
    #[arg(long, value_name = "R", default_value_t = 1e-6)]
    pub rtol: f64,
    /// Smallest step the solver may take before the run fails [s].
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub h_min: f64,
    #[command(flatten)]
    pub rec: RecordArgs,
}

/// One CSV row of a snapshot: `t`, then the columns of [`crate::signals::csv_header`] (SI).
pub fn csv_row(s: &Snapshot) -> String {
    use std::fmt::Write as _;
    let mut row = fmt_t(s.t);
    for c in crate::signals::csv_columns() {
        // Writing to a String cannot fail.
        let _ = write!(row, ",{:.12e}", (c.read)(&s.state));
    }
    row
}

fn fmt_t(t: f64) -> String {
    // Grid times print without float noise (0.0001, not 0.00010000000000000002).
    let r = format!("{:.10}", t);
    let r = r.trim_end_matches('0').trim_end_matches('.');
    if r.is_empty() {
        "0".into()
    } else {
        r.to_string()
    }
}

fn check_positive(name: &str, v: f64) -> anyhow::Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(anyhow!(
            "{name} {v} is not allowed: it must be a finite number > 0"
        ))
    }
}

/// The scenario with the command line's overrides.
pub fn load_scenario(
    path: &std::path::Path,
    damper: Option<Switch>,
    duration: Option<f64>,
) -> anyhow::Result<Scenario> {
    let mut sc = Scenario::load(path)?;
    if let Some(d) = duration {
        sc = sc.with_duration(d, "--duration")?;
    }
    if let Some(d) = damper {
        sc.damper = d == Switch::On;
    }
    Ok(sc)
}

pub fn run(a: SimulateArgs) -> anyhow::Result<()> {
    check_positive("--sample-dt", a.sample_dt)?;
    check_positive("--rtol", a.rtol)?;
    if !(a.h_min.is_finite() && a.h_min >= 0.0) {
        return Err(anyhow!(
            "--h-min {} is not allowed: it must be a finite number >= 0",
            a.h_min
        ));
    }
    let params = a.params.load()?;
    let sc = load_scenario(&a.scenario, a.damper, a.duration)?;
    let mut csv = match &a.csv {
        Some(p) => {
            let mut w = BufWriter::new(create_file(p, "CSV")?);
            writeln!(w, "{}", crate::signals::csv_header())
                .with_context(|| format!("writing `{}`", p.display()))?;
            Some((w, p.clone()))
        }
        None => None,
    };
    let config = SimConfig {
        rtol: a.rtol,
        h_min: a.h_min,
    };
    let stem = a
        .scenario
        .file_stem()
        .map_or("session".into(), |s| s.to_string_lossy());
    let mut recorder = a.rec.start(&params, Some(&sc), &stem, None)?;
    let outputs = csv.is_some() || recorder.is_some();
    if outputs {
        record::catch_interrupt();
    }
    // Without outputs the samples only drive the progress bar.
    let sample_dt = if outputs { a.sample_dt } else { 1e-3 };
    let progress = progress_bar(
        crate::units::MS.from_si(sc.duration).round() as u64,
        "simulating {pos}/{len} ms",
    );
    // The scenario's control changes, logged as they are passed.
    let mut controls = crate::model::controls::Controls::holding(sc.start, sc.damper);
    let mut events = sc.events.iter().peekable();
    let result = run_scenario(&params, &sc, config, Some(sample_dt), &mut |s| {
        if record::interrupted() {
            return Err(anyhow!("interrupted (Ctrl-C)"));
        }
        progress.set_position(crate::units::MS.from_si(s.t).round() as u64);
        if let Some((w, p)) = csv.as_mut() {
            writeln!(w, "{}", csv_row(s)).with_context(|| format!("writing `{}`", p.display()))?;
        }
        if let Some(r) = recorder.as_mut() {
            while let Some(e) = events.next_if(|e| e.t <= s.t) {
                let after = e.applied_to(controls);
                r.control_change(e.t, &controls, &after, "scenario");
                controls = after;
            }
            r.sample(s);
        }
        Ok(())
    });
    progress.finish_and_clear();
    if let Some((w, p)) = csv.as_mut() {
        w.flush()
            .with_context(|| format!("writing `{}`", p.display()))?;
    }
    if let Some(mut r) = recorder {
        let done = match &result {
            Ok(res) => Some(res),
            Err(fail) => fail.partial.as_deref(),
        };
        for m in done.map_or(&[][..], |d| &d.moves[..]) {
            r.move_ended(m);
        }
        let t_sim = done.map_or(0.0, |d| d.last.t);
        record::report(&r.finish(), t_sim);
    }
    if record::interrupted() {
        return Err(anyhow!(
            "scenario `{}`: interrupted (Ctrl-C); the outputs hold the run up to the interruption",
            a.scenario.display()
        ));
    }
    match result {
        Ok(res) => {
            emit(&result_text(&sc, &res, a.json))?;
            Ok(())
        }
        Err(fail) => {
            if let Some(p) = &fail.partial {
                if !a.json {
                    emit(&result_text(&sc, p, false))?;
                }
            }
            let kept = a
                .csv
                .as_ref()
                .map(|p| {
                    format!(
                        " (the CSV rows up to the failure are kept in `{}`)",
                        p.display()
                    )
                })
                .unwrap_or_default();
            Err(anyhow!(
                "scenario `{}`: the run failed: {}{kept}",
                a.scenario.display(),
                fail.error
            ))
        }
    }
}

#[derive(serde::Serialize)]
struct JsonMove<'a> {
    from: Option<u8>,
    to: u8,
    t_start: f64,
    t_end: f64,
    factors: &'a crate::analysis::quality::QualityFactors,
}

fn result_text(sc: &Scenario, res: &RunResult, json: bool) -> String {
    if json {
        let moves: Vec<JsonMove> = res
            .moves
            .iter()
            .map(|m| JsonMove {
                from: m.from,
                to: m.to,
                t_start: m.t_start,
                t_end: m.t_end,
                factors: &m.factors,
            })
            .collect();
        return format!("{}\n", serde_json::json!({ "moves": moves }));
    }
    let mut out = format!(
        "{} ({} s, {} solver steps)\n",
        sc.name, sc.duration, res.sim_stats.steps
    );
    if res.moves.is_empty() {
        out.push_str("  no positioning move (the commanded target never changed)\n");
    }
    for m in &res.moves {
        out.push_str(&move_text(m));
    }
    out
}

fn move_text(m: &Move) -> String {
    let from = m.from.map_or("-".to_string(), |f| f.to_string());
    let mm = |z: f64| crate::units::MM.from_si(z);
    format!(
        "  move {from} -> {} at t = {:.4} s (z {:.2} -> {:.2} mm, target {:.2} mm)\n    {}\n",
        m.to,
        m.t_start,
        mm(m.z_start),
        mm(m.z_end),
        mm(m.z_target),
        crate::analysis::paper::factors_text(&m.factors, "  ")
    )
}

//! `hydropos simulate`: run a scenario, print quality factors, optionally write CSV.

use std::io::{BufWriter, Write};
use std::path::PathBuf;

use anyhow::{anyhow, Context};
use clap::Args;

use super::common::{create_file, emit, progress_bar, ParamArgs, Switch};
use super::record::{self, RecordArgs};
use crate::run::{run_scenario, Fanout, ModelEvent, RunResult, Sink, SinkError};
use crate::scenario::moves::Move;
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
    /// Print the moves and their quality factors, and the model's events, as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the model's events (valves, sleeve, stick/slip, holes covered, …) as CSV
    /// `t,kind,text` to FILE.
    #[arg(long, value_name = "FILE")]
    pub events: Option<PathBuf>,
    /// Relative tolerance of the solver.
    #[arg(long, value_name = "R", default_value_t = 1e-6)]
    pub rtol: f64,
    /// Smallest step the solver may take before the run fails [s].
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub h_min: f64,
    #[command(flatten)]
    pub rec: RecordArgs,
}

/// The CSV header (SI units).
pub const CSV_HEADER: &str = "t,z,v_z,p1,p2,p_l1,p_l2,Q_l1,Q_l2,y,v_y,p_a";

/// One CSV row of a snapshot.
pub fn csv_row(s: &Snapshot) -> String {
    let x = &s.state;
    format!(
        "{},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}",
        fmt_t(s.t),
        x.z,
        x.v_z,
        x.p1,
        x.p2,
        x.p_l1,
        x.p_l2,
        x.Q_l1,
        x.Q_l2,
        x.y,
        x.v_y,
        x.p_a
    )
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

/// Writes the CSV rows of a run.
struct CsvSink {
    w: BufWriter<std::fs::File>,
    path: PathBuf,
}

impl CsvSink {
    fn create(path: &std::path::Path) -> anyhow::Result<Self> {
        let mut w = BufWriter::new(create_file(path, "CSV")?);
        writeln!(w, "{CSV_HEADER}").with_context(|| format!("writing `{}`", path.display()))?;
        Ok(Self {
            w,
            path: path.to_path_buf(),
        })
    }

    fn flush(&mut self) -> anyhow::Result<()> {
        self.w
            .flush()
            .with_context(|| format!("writing `{}`", self.path.display()))
    }
}

impl Sink for CsvSink {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        writeln!(self.w, "{}", csv_row(s)).map_err(|source| SinkError::Write {
            path: self.path.clone(),
            source,
        })
    }
}

/// Moves the progress bar and stops the run on Ctrl-C.
struct Progress(indicatif::ProgressBar);

impl Sink for Progress {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        if record::interrupted() {
            return Err(SinkError::Interrupted);
        }
        self.0.set_position((s.t * 1e3).round() as u64);
        Ok(())
    }
}

/// Writes the model's events as `t,kind,text`.
fn write_events(path: &std::path::Path, events: &[ModelEvent]) -> anyhow::Result<()> {
    let what = || format!("writing the events file `{}`", path.display());
    let mut w = csv::Writer::from_writer(create_file(path, "events")?);
    w.write_record(["t", "kind", "text"]).with_context(what)?;
    for e in events {
        w.write_record([fmt_t(e.t).as_str(), e.kind.name(), e.text.as_str()])
            .with_context(what)?;
    }
    w.flush().with_context(what)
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
    let mut csv = a.csv.as_deref().map(CsvSink::create).transpose()?;
    let config = SimConfig {
        rtol: a.rtol,
        h_min: a.h_min,
    };
    let stem = a
        .scenario
        .file_stem()
        .map_or("session".into(), |s| s.to_string_lossy());
    let mut recorder = a.rec.start(&params, Some(&sc), &stem)?;
    let outputs = csv.is_some() || recorder.is_some();
    if outputs {
        record::catch_interrupt();
    }
    // Without outputs the samples only drive the progress bar.
    let sample_dt = if outputs { a.sample_dt } else { 1e-3 };
    let mut progress = Progress(progress_bar(
        (sc.duration * 1e3).round() as u64,
        "simulating {pos}/{len} ms",
    ));
    let result = {
        let mut sinks: [&mut dyn Sink; 3] =
            [&mut progress, &mut csv.as_mut(), &mut recorder.as_mut()];
        run_scenario(&params, &sc, config, Some(sample_dt), &mut Fanout(&mut sinks))
    };
    progress.0.finish_and_clear();
    if let Some(c) = csv.as_mut() {
        c.flush()?;
    }
    let done = match &result {
        Ok(res) => Some(res),
        Err(fail) => fail.partial.as_deref(),
    };
    if let Some(r) = recorder {
        record::report(&r.finish(), done.map_or(0.0, |d| d.last.t));
    }
    if let (Some(path), Some(d)) = (&a.events, done) {
        write_events(path, &d.events)?;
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
        return format!(
            "{}\n",
            serde_json::json!({ "moves": moves, "events": res.events })
        );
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
    let q = &m.factors;
    format!(
        "  move {from} -> {} at t = {:.4} s (z {:.2} -> {:.2} mm, target {:.2} mm)\n    overshoot {:.2} %  setting time {:.1} ms  time constant {:.1} ms  oscillation {:.1} %  deviation {:.3} mm\n",
        m.to,
        m.t_start,
        m.z_start * 1e3,
        m.z_end * 1e3,
        m.z_target * 1e3,
        q.overshoot_pct,
        q.setting_time_ms,
        q.time_constant_ms,
        q.oscillation_pct,
        q.deviation_mm
    )
}

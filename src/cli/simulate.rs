//! `hydropos simulate`: run a scenario, print quality factors, optionally write CSV.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};
use clap::Args;

use super::common::{emit, escape_controls, progress_bar, ParamArgs, SolverArgs, Switch};
use super::record::{self, RecordArgs};
use hydropos_core::limits;
use hydropos_core::outputs::{self, io_reason, Format, Kept, LineFile, OutputPlan, Staged};
use hydropos_core::run::{run_scenario, Fanout, ModelEvent, RunResult, Sink, SinkError};
use hydropos_core::scenario::moves::Move;
use hydropos_core::scenario::Scenario;
use hydropos_core::sim::Snapshot;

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
    /// Simulated duration [s] (overrides the scenario's; 1e-5 to 1e5).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Sample interval of the CSV and of the recording [s] (1e-6 to 1).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 1e-4,
        allow_negative_numbers = true
    )]
    pub sample_dt: f64,
    /// The most samples the CSV and the recording may hold (a guard against a slip of
    /// --sample-dt or --duration filling the disk).
    #[arg(long, value_name = "N", default_value_t = limits::MAX_ROWS as i64, allow_negative_numbers = true)]
    pub max_rows: i64,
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
    #[command(flatten)]
    pub solver: SolverArgs,
    #[command(flatten)]
    pub rec: RecordArgs,
    /// The recording's oil colours (with --record, --connect or --spawn), as `render
    /// --pressure-colours`: absolute (tank to supply on viridis) or difference (relative to
    /// the chambers' mean on a diverging map, ± a tenth of the supply pressure).
    #[arg(long, value_name = "NAME", default_value = "absolute")]
    pub pressure_colours: String,
    /// Write the run's p1 − p2, z and v_z against time as PNG (with --measured, its points
    /// over the curves).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// A measurement (CSV with the columns of --csv, SI units): its points go into --plot
    /// and the recording, its quality factors are printed beside the model's.
    #[arg(long, value_name = "FILE.csv")]
    pub measured: Option<PathBuf>,
}

pub use hydropos_core::export::{csv_row, fmt_t};

/// The scenario with the command line's overrides.
pub fn load_scenario(
    path: &std::path::Path,
    damper: Option<Switch>,
    duration: Option<f64>,
) -> anyhow::Result<Scenario> {
    Ok(hydropos_core::export::load_scenario(
        path,
        damper.map(|d| d == Switch::On),
        duration,
    )?)
}

/// The CSV being written: its rows go out in whole lines, and it is settled at the end.
struct Csv {
    out: LineFile,
    staged: Staged,
    path: PathBuf,
    error: Option<String>,
}

impl Csv {
    fn create(path: &Path) -> anyhow::Result<Self> {
        let (file, staged) = outputs::create("--csv", path)?;
        let mut out = LineFile::new(file);
        out.line(&hydropos_core::signals::csv_header(), None)
            .with_context(|| format!("writing `{}`", path.display()))?;
        Ok(Self {
            out,
            staged,
            path: path.to_path_buf(),
            error: None,
        })
    }

    /// Flushes and settles the file; returns a line saying what it holds when it is
    /// incomplete (the run failed or stopped, or the disk filled).
    fn close(mut self, complete: bool, duration: f64) -> Option<String> {
        if self.error.is_none() {
            if let Err(e) = self.out.flush() {
                self.error = Some(format!(
                    "writing `{}` failed: {}",
                    self.path.display(),
                    io_reason(&e)
                ));
            }
        }
        let shown = escape_controls(&self.path.display().to_string());
        let (rows, t_last) = self.out.written();
        // the header is the first line
        let rows = rows.saturating_sub(1);
        drop(self.out);
        if complete && self.error.is_none() {
            return match self.staged.commit() {
                Ok(_) => None,
                Err(e) => Some(e.to_string()),
            };
        }
        let why = self
            .error
            .as_ref()
            .map_or(String::new(), |e| format!("{e}; "));
        if rows == 0 {
            let left = if self.staged.replaces() {
                format!("`{shown}` was left as it was")
            } else {
                format!("no CSV was kept (`{shown}` would hold no rows)")
            };
            self.staged.discard();
            return Some(format!("{why}{left}"));
        }
        let span = format!(
            "{rows} rows, t = 0 .. {:.4} s of {duration} s",
            t_last.unwrap_or(0.0)
        );
        Some(match self.staged.keep_incomplete() {
            Ok(Kept::AtTarget(p)) => format!(
                "{why}the CSV is incomplete: `{}` holds {span}",
                escape_controls(&p.display().to_string())
            ),
            Ok(Kept::Beside { kept, .. }) => format!(
                "{why}`{shown}` was left as it was; the incomplete CSV ({span}) is in `{}`",
                escape_controls(&kept.display().to_string())
            ),
            Ok(Kept::Nothing) => format!("{why}no CSV was kept"),
            Err(e) => format!("{why}{e}"),
        })
    }
}

impl Sink for Csv {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        if let Err(source) = self.out.line(&csv_row(s), Some(s.t)) {
            self.error = Some(format!(
                "writing `{}` failed: {}",
                self.path.display(),
                io_reason(&source)
            ));
            return Err(SinkError::Write {
                path: self.path.clone(),
                source,
            });
        }
        Ok(())
    }
}

/// Moves the progress bar and stops the run on Ctrl-C; keeps the last sample's time (the
/// solver's own time may be a long step ahead).
struct Progress {
    bar: indicatif::ProgressBar,
    t_sampled: f64,
}

impl Sink for Progress {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        if record::interrupted() {
            return Err(SinkError::Interrupted);
        }
        self.t_sampled = s.t;
        self.bar.set_position((s.t * 1e3).round() as u64);
        Ok(())
    }
}

/// Writes the model's events as `t,kind,text`: a complete run's whole, over an existing file;
/// an interrupted or failed run's never over one (the partial list goes beside it as
/// `NAME.incomplete`). Returns what to say of an incomplete list.
fn write_events(
    path: &Path,
    events: &[ModelEvent],
    complete: bool,
    t_last: f64,
) -> anyhow::Result<Option<String>> {
    let kept = outputs::write_whole_or_incomplete("--events", path, complete, |w| {
        let mut w = csv::Writer::from_writer(w);
        w.write_record(["t", "kind", "text"])?;
        for e in events {
            w.write_record([fmt_t(e.t).as_str(), e.kind.name(), e.text.as_str()])?;
        }
        w.flush()
    })?;
    if complete {
        return Ok(None);
    }
    let shown = escape_controls(&path.display().to_string());
    let span = format!("{} events up to t = {t_last:.4} s", events.len());
    Ok(Some(match kept {
        Kept::AtTarget(p) => format!(
            "the event list is incomplete: `{}` holds {span}",
            escape_controls(&p.display().to_string())
        ),
        Kept::Beside { kept, .. } => format!(
            "`{shown}` was left as it was; the incomplete event list ({span}) is in `{}`",
            escape_controls(&kept.display().to_string())
        ),
        Kept::Nothing => "no event list was kept".to_string(),
    }))
}

pub fn run(a: SimulateArgs) -> anyhow::Result<()> {
    // Limits first: a value that would run away is refused before anything is read.
    limits::sample_dt(a.sample_dt)?;
    let colours = super::render::parse_pressure_colours(&a.pressure_colours)?;
    let config = a.solver.config()?;
    let params = a.params.load()?;
    let sc = load_scenario(&a.scenario, a.damper, a.duration)?;
    if a.csv.is_some() || a.rec.wanted() {
        let what = match (a.csv.is_some(), a.rec.wanted()) {
            (true, true) => "the CSV and the recording, sampled",
            (true, false) => "the CSV, sampled",
            _ => "the recording, sampled",
        };
        limits::rows(
            what,
            sc.duration,
            a.sample_dt,
            limits::count("--max-rows", a.max_rows)?,
        )?;
    }
    // Every output is checked against the inputs and each other before anything is made.
    let mut plan = OutputPlan::new();
    plan.input("--scenario", &a.scenario);
    if let Some(p) = &a.params.params {
        plan.input("--params", p);
    }
    if let Some(p) = &a.csv {
        plan.output("--csv", p, Format::CSV);
    }
    if let Some(p) = &a.measured {
        plan.input("--measured", p);
    }
    if let Some(p) = &a.events {
        plan.output("--events", p, Format::CSV);
    }
    if let Some(p) = &a.plot {
        plan.output("--plot", p, Format::PNG);
    }
    a.rec.plan(&mut plan);
    plan.check()?;
    let measured = super::measured::load(a.measured.as_deref())?;
    let mut figure = (a.plot.as_deref())
        .map(|p| super::measured::RunFigure::new(p, &sc.name, &[]))
        .transpose()?;
    // The CSV first: if the recorder then fails to start (no viewer), the CSV is dropped,
    // which removes the new file (or leaves the old one as it was).
    let mut csv = a.csv.as_deref().map(Csv::create).transpose()?;
    let stem = a
        .scenario
        .file_stem()
        .map_or("session".into(), |s| s.to_string_lossy());
    let outputs = csv.is_some() || a.rec.wanted() || figure.is_some();
    if outputs {
        // before the recorder starts: Ctrl-C while it waits for a viewer ends the run too
        record::catch_interrupt();
    }
    let mut recorder =
        a.rec
            .start_measured(&params, Some(&sc), &stem, None, measured.as_ref(), colours)?;
    // Without outputs the samples only drive the progress bar.
    let sample_dt = if outputs { a.sample_dt } else { 1e-3 };
    let mut progress = Progress {
        bar: progress_bar(
            hydropos_core::units::MS.from_si(sc.duration).round() as u64,
            "simulating {pos}/{len} ms",
        ),
        t_sampled: 0.0,
    };
    let result = {
        let mut sinks: [&mut dyn Sink; 4] = [
            &mut progress,
            &mut csv.as_mut(),
            &mut recorder.as_mut(),
            &mut figure.as_mut(),
        ];
        run_scenario(
            &params,
            &sc,
            config,
            Some(sample_dt),
            &mut Fanout(&mut sinks),
        )
    };
    progress.bar.finish_and_clear();
    let t_sampled = progress.t_sampled;
    let interrupted = record::interrupted();
    let complete = result.is_ok() && !interrupted;
    let done = match &result {
        Ok(res) => Some(res),
        Err(fail) => fail.partial.as_deref(),
    };
    let t_sim = done.map_or(0.0, |d| d.last.t);
    let mut problems: Vec<String> = Vec::new();
    problems.extend(csv.take().and_then(|c| c.close(complete, sc.duration)));
    if let Some(r) = recorder {
        problems.extend(record::close(r, complete, t_sim, sc.duration));
    }
    if let (Some(path), Some(d)) = (&a.events, done) {
        match write_events(path, &d.events, complete, t_sim) {
            Ok(said) => problems.extend(said),
            Err(e) => problems.push(format!("{e:#}")),
        }
    }
    if let Some(f) = figure {
        match f.write(measured.as_ref()) {
            Ok(p) if !a.json => eprintln!("figure written to {}", p.display()),
            Ok(_) => {}
            Err(e) => problems.push(format!("{e:#}")),
        }
    }
    let kept = if problems.is_empty() {
        String::new()
    } else {
        format!("; {}", problems.join("; "))
    };
    if interrupted {
        return Err(anyhow!(
            "scenario `{}`: {} at t = {t_sampled:.4} s{kept}",
            a.scenario.display(),
            hydropos_core::interrupt::INTERRUPTED
        ));
    }
    match result {
        Ok(res) => {
            emit(&result_text(&sc, &res, a.json, measured.as_ref()))?;
            if problems.is_empty() {
                Ok(())
            } else {
                Err(anyhow!(
                    "scenario `{}`: the run completed, but an output is incomplete{kept}",
                    a.scenario.display()
                ))
            }
        }
        Err(fail) => {
            if let Some(p) = &fail.partial {
                if !a.json {
                    emit(&result_text(&sc, p, false, measured.as_ref()))?;
                }
            }
            Err(anyhow!(
                "scenario `{}`: the run failed: {}{kept}",
                a.scenario.display(),
                fail.error
            ))
        }
    }
}

fn result_text(
    sc: &Scenario,
    res: &RunResult,
    json: bool,
    measured: Option<&hydropos_core::measured::Measurement>,
) -> String {
    if json {
        let moves = super::common::json_moves(&res.moves);
        let mut v = serde_json::json!({ "moves": moves, "events": res.events });
        if let Some(m) = measured {
            v["measured"] = super::measured::comparison_json(m, &res.moves);
        }
        return format!("{v}\n");
    }
    let mut out = format!(
        "{} ({} s, {} solver steps)\n",
        escape_controls(&sc.name),
        sc.duration,
        res.sim_stats.steps
    );
    if res.moves.is_empty() {
        out.push_str("  no positioning move (the commanded target never changed)\n");
    }
    for m in &res.moves {
        out.push_str(&move_text(m));
    }
    if let Some(m) = measured {
        out.push_str(&super::measured::comparison_text(m, &res.moves));
    }
    out
}

fn move_text(m: &Move) -> String {
    let from = m.from.map_or("-".to_string(), |f| f.to_string());
    let mm = |z: f64| hydropos_core::units::MM.from_si(z);
    format!(
        "  move {from} -> {} at t = {:.4} s (z {:.2} -> {:.2} mm, target {:.2} mm)\n    {}\n",
        m.to,
        m.t_start,
        mm(m.z_start),
        mm(m.z_end),
        mm(m.z_target),
        m.factors_text("  ")
    )
}

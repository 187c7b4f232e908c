//! `--record`, `--connect`, `--spawn`: where a run's Rerun recording goes, and Ctrl-C.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use clap::Args;

use super::common::escape_controls;
use hydropos_core::model::Params;
use hydropos_core::outputs::{Format, Kept, OutputPlan};
use hydropos_core::scenario::Scenario;
use hydropos_record::{self as record, RecordOptions, RecordStatus, Recorder};
use hydropos_scene::{PressureColours, SceneMeshes};

#[derive(Debug, Clone, Args)]
pub struct RecordArgs {
    /// Save the run as a Rerun recording; FILE defaults to
    /// recordings/<scenario>-<UTC time>.rrd.
    #[arg(long, value_name = "FILE")]
    pub record: Option<Option<PathBuf>>,
    /// Stream the run live to a running Rerun viewer (default 127.0.0.1:9876); it must answer
    /// a handshake within 3 s.
    #[arg(long, value_name = "ADDR")]
    pub connect: Option<Option<String>>,
    /// Start a Rerun viewer (from PATH; needs a display) listening on 127.0.0.1 only, and
    /// stream the run to it; the viewer keeps running after the run.
    #[arg(long)]
    pub spawn: bool,
}

impl RecordArgs {
    /// Whether any recording was asked for.
    pub fn wanted(&self) -> bool {
        self.record.is_some() || self.connect.is_some() || self.spawn
    }

    /// Adds the recording's file, if one was named, to the run's outputs (checked before
    /// anything is created).
    pub fn plan(&self, plan: &mut OutputPlan) {
        if let Some(Some(p)) = &self.record {
            plan.output("--record", p, Format::RRD);
        }
    }

    /// Starts the recorder (or none), reporting an unwritable file or a viewer that does not
    /// answer now. `stem` names the default file; `scene`: the meshes a renderer draws, if
    /// the run has one (else the recording builds them). Call after the outputs were checked.
    pub fn start(
        &self,
        params: &Params,
        scenario: Option<&Scenario>,
        stem: &str,
        scene: Option<Arc<SceneMeshes>>,
        colours: PressureColours,
    ) -> anyhow::Result<Option<Recorder>> {
        self.start_measured(params, scenario, stem, scene, None, colours)
    }

    /// [`RecordArgs::start`] with a measurement logged beside the run (`measured/*`).
    pub fn start_measured(
        &self,
        params: &Params,
        scenario: Option<&Scenario>,
        stem: &str,
        scene: Option<Arc<SceneMeshes>>,
        measured: Option<&hydropos_core::measured::Measurement>,
        colours: PressureColours,
    ) -> anyhow::Result<Option<Recorder>> {
        if !self.wanted() {
            return Ok(None);
        }
        let (file, stamped) = match &self.record {
            Some(Some(p)) => (Some(p.clone()), false),
            Some(None) => {
                let p = record::default_path(stem);
                record::check_folder(&p, true)?;
                (Some(p), true)
            }
            None => (None, false),
        };
        let opts = RecordOptions {
            file,
            stamped,
            connect: self.connect.as_ref().map(|c| {
                c.clone()
                    .unwrap_or_else(|| format!("127.0.0.1:{}", record::DEFAULT_PORT))
            }),
            spawn: self.spawn,
            name: scenario.map_or_else(|| "session".to_string(), |s| s.name.clone()),
            footer: true,
            lossless: true,
            measured: measured.cloned().map(std::sync::Arc::new),
            start_time: 0.0,
            colours,
        };
        let scene = scene.unwrap_or_else(|| Arc::new(SceneMeshes::build(params)));
        Ok(Some(Recorder::start(&opts, params, scenario, scene)?))
    }
}

/// Closes a recording: `complete` when the run reached its end (then a complete recording
/// takes its file's name), at most a second's wait after Ctrl-C. Prints what it holds and
/// returns, when the recording is incomplete, a line that says so (the run then fails).
pub fn close(mut r: Recorder, complete: bool, t_sim: f64, duration: f64) -> Option<String> {
    let limit = if interrupted() {
        // Ctrl-C: close with what was written, well within a second (the rest of the second
        // is the run's own stop and the process's exit, slower on a loaded machine)
        r.abandon_backlog(Duration::from_millis(150));
        Duration::from_millis(350)
    } else {
        record::FINISH_TIMEOUT
    };
    let st = r.finish_with(complete, limit);
    report(&st, t_sim, duration)
}

/// One line about a finished recording; when it is incomplete (a failure, dropped samples),
/// the line that says what it holds, for the run's error.
pub fn report(st: &RecordStatus, t_sim: f64, duration: f64) -> Option<String> {
    let t0 = st.t_first.unwrap_or(0.0);
    // after a failure only what the last good flush wrote is sure to be in the file
    let t_end = if st.error.is_some() {
        st.t_safe
    } else {
        st.t_last
    };
    let span = match t_end {
        Some(t1) => format!("t = {t0:.4} .. {t1:.4} s of {duration} s"),
        None => format!("no samples of the {duration} s run"),
    };
    if let Some(p) = &st.path {
        let shown = escape_controls(&p.display().to_string());
        let per_s = if st.span() > 0.0 {
            format!(
                ", {:.1} KiB per simulated second",
                st.bytes as f64 / 1024.0 / st.span()
            )
        } else {
            String::new()
        };
        eprintln!(
            "recording: `{shown}` ({:.1} KiB, {span}{per_s}); watch it with `rerun {shown}` (Rerun viewer {})",
            st.bytes as f64 / 1024.0,
            record::RERUN_VERSION
        );
    }
    if let Some(n) = st.index_dropped {
        eprintln!(
            "recording: past {n} chunks it went on without Rerun's index at its end (the \
             index's memory grows with the recording); the viewer reads it whole, and \
             `rerun rrd verify` says the footer is missing"
        );
    }
    if let Some(Kept::Beside { target, kept }) = &st.kept {
        eprintln!(
            "recording: `{}` was left as it was; this run's incomplete recording is in `{}`",
            escape_controls(&target.display().to_string()),
            escape_controls(&kept.display().to_string())
        );
    }
    if let Some(v) = &st.viewer {
        match st.spawned {
            _ if st.error.is_some() => {
                eprintln!("recording: streaming to the viewer at {v} stopped early (below)")
            }
            Some(pid) => eprintln!(
                "recording: streamed to the Rerun viewer started at {v}{}; it keeps running \
                 (listening on 127.0.0.1 only): close its window when done",
                pid.map_or(String::new(), |p| format!(" (process {p})"))
            ),
            None => eprintln!("recording: streamed to the viewer at {v}"),
        }
    }
    let mut problems = Vec::new();
    if st.dropped > 0 {
        problems.push(format!(
            "the recorder could not keep up and dropped {} of {} samples",
            st.dropped,
            st.dropped + st.samples
        ));
    }
    if let Some(e) = &st.error {
        problems.push(format!(
            "the recording stopped early: {e}; the simulation ran on to t = {t_sim:.4} s"
        ));
    }
    if problems.is_empty() {
        return None;
    }
    let kept = match &st.kept {
        Some(Kept::Nothing) => "nothing of it was kept".to_string(),
        Some(Kept::AtTarget(p)) | Some(Kept::Beside { kept: p, .. }) => format!(
            "`{}` holds {span}",
            escape_controls(&p.display().to_string())
        ),
        None if st.viewer.is_some() => format!("the viewer got {span} at most"),
        None => span,
    };
    Some(format!(
        "the recording is incomplete: {}; {kept}",
        problems.join("; ")
    ))
}

pub use hydropos_core::interrupt::{catch_interrupt, interrupted};

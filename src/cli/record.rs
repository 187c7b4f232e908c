//! `--record`, `--connect`, `--spawn`: where a run's Rerun recording goes, and Ctrl-C.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use clap::Args;

use crate::model::Params;
use crate::record::{self, RecordOptions, RecordStatus, Recorder};
use crate::scenario::Scenario;
use crate::scene::SceneMeshes;

#[derive(Debug, Clone, Args)]
pub struct RecordArgs {
    /// Save the run as a Rerun recording; FILE defaults to
    /// recordings/<scenario>-<UTC time>.rrd.
    #[arg(long, value_name = "FILE")]
    pub record: Option<Option<PathBuf>>,
    /// Stream the run live to a running Rerun viewer (default 127.0.0.1:9876).
    #[arg(long, value_name = "ADDR")]
    pub connect: Option<Option<String>>,
    /// Start a Rerun viewer (from PATH) and stream the run to it.
    #[arg(long)]
    pub spawn: bool,
}

impl RecordArgs {
    /// Whether any recording was asked for.
    pub fn wanted(&self) -> bool {
        self.record.is_some() || self.connect.is_some() || self.spawn
    }

    /// Starts the recorder (or none), reporting an unwritable file or an absent viewer now.
    /// `stem` names the default file; `scene`: the meshes a renderer draws, if the run has one
    /// (else the recording builds them).
    pub fn start(
        &self,
        params: &Params,
        scenario: Option<&Scenario>,
        stem: &str,
        scene: Option<Arc<SceneMeshes>>,
    ) -> anyhow::Result<Option<Recorder>> {
        if !self.wanted() {
            return Ok(None);
        }
        let file = match &self.record {
            Some(Some(p)) => {
                record::check_folder(p, false)?;
                Some(p.clone())
            }
            Some(None) => {
                let p = record::default_path(stem);
                record::check_folder(&p, true)?;
                Some(p)
            }
            None => None,
        };
        let opts = RecordOptions {
            file,
            connect: self.connect.as_ref().map(|c| {
                c.clone()
                    .unwrap_or_else(|| format!("127.0.0.1:{}", record::DEFAULT_PORT))
            }),
            spawn: self.spawn,
            name: scenario.map_or_else(|| "session".to_string(), |s| s.name.clone()),
            footer: true,
            lossless: true,
            start_time: 0.0,
        };
        let scene = scene.unwrap_or_else(|| Arc::new(SceneMeshes::build(params)));
        Ok(Some(Recorder::start(&opts, params, scenario, scene)?))
    }
}

/// One line about a finished recording, and a warning if it failed part way.
pub fn report(st: &RecordStatus, t_sim: f64) {
    if let Some(p) = &st.path {
        let per_s = if st.span() > 0.0 {
            format!(
                ", {:.1} KiB per simulated second",
                st.bytes as f64 / 1024.0 / st.span()
            )
        } else {
            String::new()
        };
        eprintln!(
            "recording: `{}` ({:.1} KiB, t = {:.4} .. {:.4} s{per_s}); watch it with `rerun {}` (Rerun viewer {})",
            p.display(),
            st.bytes as f64 / 1024.0,
            st.t_first.unwrap_or(0.0),
            st.t_last.unwrap_or(0.0),
            p.display(),
            record::RERUN_VERSION
        );
    }
    if let Some(v) = &st.viewer {
        eprintln!("recording: streamed to the viewer at {v}");
    }
    if st.dropped > 0 {
        eprintln!(
            "warning: the recorder could not keep up and dropped {} of {} samples",
            st.dropped,
            st.dropped + st.samples
        );
    }
    if let Some(e) = &st.error {
        eprintln!(
            "warning: the recording stopped early: {e}; the simulation ran on to t = {t_sim:.4} s"
        );
    }
}

/// Set by Ctrl-C once [`catch_interrupt`] is installed.
pub fn interrupted() -> bool {
    FLAG.get().is_some_and(|f| f.load(Ordering::Relaxed))
}

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// From now on Ctrl-C sets [`interrupted`] instead of killing the process; the run checks it
/// at every sample, so call this only for runs that sample.
pub fn catch_interrupt() {
    let flag = FLAG
        .get_or_init(|| Arc::new(AtomicBool::new(false)))
        .clone();
    // A second installation (tests run several commands in one process) keeps the first.
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
}

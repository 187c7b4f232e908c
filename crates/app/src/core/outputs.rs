//! The window's outputs: the recording (a sink of the run, started and stopped by the
//! Record button), and the files the user asks for (plots as PNG, samples as CSV), all in
//! the recordings folder.

use std::path::PathBuf;

use hydropos_core::model::Params;
use hydropos_core::run::{ControlChanged, ModelEvent, Runner, Sink, SinkError};
use hydropos_core::scenario::moves::Move;
use hydropos_core::sim::Snapshot;
use hydropos_record::{self as record, RecordOptions, RecordStatus, Recorder};
use hydropos_scene::PressureColours;

use super::run::Run;
use crate::history::History;

/// The recording and where the window's files go.
pub struct WindowOutputs {
    /// The recording in progress (the Record button).
    pub recorder: Option<Recorder>,
    /// Where the Record button, Save PNG and Export CSV put their files.
    pub record_dir: PathBuf,
    /// The file for the next recording instead of a new one in `record_dir` (`--record FILE`).
    pub record_file: Option<PathBuf>,
    /// What the last finished recording holds.
    pub last_recording: Option<RecordStatus>,
    /// The oil's colours a recording shows ([`Self::set_colours`]).
    colours: PressureColours,
}

impl Default for WindowOutputs {
    fn default() -> Self {
        Self {
            recorder: None,
            record_dir: PathBuf::from("recordings"),
            record_file: None,
            last_recording: None,
            colours: PressureColours::Absolute,
        }
    }
}

/// The outputs take what the run emits (the recording, when one is going).
impl Sink for WindowOutputs {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        self.recorder.as_mut().sample(s)
    }
    fn control_changed(&mut self, c: &ControlChanged) {
        self.recorder.as_mut().control_changed(c);
    }
    fn model_event(&mut self, e: &ModelEvent) {
        self.recorder.as_mut().model_event(e);
    }
    fn move_ended(&mut self, m: &Move) {
        self.recorder.as_mut().move_ended(m);
    }
    fn params_changed(&mut self, t: f64, before: &Params, after: &Params) {
        self.recorder.as_mut().params_changed(t, before, after);
    }
    fn branch(&mut self, t: f64, discarded_to: f64) {
        self.recorder.as_mut().branch(t, discarded_to);
    }
}

impl WindowOutputs {
    /// Once a frame: the recording hands its samples to its writer.
    pub fn tick(&mut self) {
        if let Some(r) = self.recorder.as_mut() {
            r.tick();
        }
    }

    /// The oil's colours from the run's time `t` \[s\] on (the side panel's choice): a
    /// recording going on is told, a new one starts in them.
    pub fn set_colours(&mut self, t: f64, colours: PressureColours) {
        if colours != self.colours {
            self.colours = colours;
            if let Some(r) = self.recorder.as_mut() {
                r.colours_changed(t, colours);
            }
        }
    }

    /// A spectrum the user made (the Modes panel, paused): recorded when a recording is going.
    pub fn spectrum_shown(&mut self, s: record::SpectrumShown) {
        if let Some(r) = self.recorder.as_mut() {
            r.spectrum_shown(s);
        }
    }

    /// Starts recording `run` from its present. Returns what to tell the user (Err: why not).
    pub fn start_recording(&mut self, run: &Run) -> Result<String, String> {
        if self.recorder.is_some() {
            return Err("already recording".into());
        }
        let file = match self.record_file.take() {
            Some(f) => f,
            None => {
                let f = record::stamped_path(&self.record_dir, "session", "rrd");
                // the recordings folder is made on first use
                record::check_folder(&f, true).map_err(|e| format!("cannot record: {e}"))?;
                f
            }
        };
        let runner: &Runner = &run.runner;
        let opts = RecordOptions {
            file: Some(file.clone()),
            name: "session".into(),
            // closed with a footer (Rerun's index of its chunks); the recorder holds its series
            // in long chunks and gives the footer up past its bound, so its memory stays
            // bounded however long the session; drop rather than stall the frame if the disk
            // is slow
            footer: true,
            lossless: false,
            start_time: runner.time(),
            colours: self.colours,
            ..Default::default()
        };
        let mut r = Recorder::start(&opts, run.params(), runner.scenario(), run.scene.clone())
            .map_err(|e| format!("cannot record: {e}"))?;
        r.sample(&runner.snapshot());
        self.recorder = Some(r);
        Ok(format!("recording to {}", file.display()))
    }

    /// Closes the recording, if one is going; `why` says what stopped it when it was not the
    /// user. Returns what to tell the user and whether it is an error.
    pub fn stop_recording(&mut self, why: Option<&str>) -> Option<(String, bool)> {
        let st = self.recorder.take()?.finish();
        let file = st
            .path
            .as_ref()
            .map_or("(no file)".into(), |p| p.display().to_string());
        let mut msg = format!(
            "recording saved: {file}, {:.3} s simulated, {} kB",
            st.span(),
            st.bytes / 1024
        );
        if let Some(w) = why {
            msg = format!("{w}; {msg}");
        }
        if let Some(n) = st.index_dropped {
            msg = format!(
                "{msg}; written without Rerun's index at its end (over {n} chunks): the viewer \
                 reads it whole"
            );
        }
        let failed = st.error.is_some();
        if let Some(e) = &st.error {
            msg = format!("{msg}; recording failed: {e}");
        }
        self.last_recording = Some(st);
        Some((msg, failed))
    }

    /// Writes the plots over `t0 .. t1` \[s\] (the run and its visible pins, `live`: the run's
    /// parameters and damper, for the pins' labels) as one PNG in the recordings folder.
    pub fn save_plots(
        &self,
        run: &Run,
        live: (&Params, bool),
        t0: f64,
        t1: f64,
    ) -> Result<String, String> {
        let dir = self.record_dir.clone();
        let path = record::stamped_path(&dir, "plots", "png");
        let labels = run.pins.labels(live);
        let refs: Vec<(String, &History)> = run
            .pins
            .pins
            .iter()
            .zip(labels)
            .filter(|(p, _)| p.visible)
            .map(|(p, l)| (l, &p.history))
            .collect();
        let panes = run.history.figure_panes(t0, t1, &refs);
        let title = format!(
            "hydropos, t = {t0:.4} .. {t1:.4} s{}",
            run.played()
                .map_or(String::new(), |s| format!(", scenario {}", s.name))
        );
        std::fs::create_dir_all(&dir)
            .map_err(|e| anyhow::anyhow!("cannot create the folder `{}`: {e}", dir.display()))
            .and_then(|()| {
                // over the range shown, even where no sample falls at its ends
                hydropos_figures::plot::write_panes_figure_over(
                    &path,
                    &title,
                    &panes,
                    Some((t0, t1)),
                )
            })
            .map(|()| format!("saved the plots to {}", path.display()))
            .map_err(|e| format!("the plots were not saved: {e:#}"))
    }

    /// Writes the plotted samples in `t0 ..= t1` \[s\] as CSV in the recordings folder.
    pub fn export_csv(&self, history: &History, t0: f64, t1: f64) -> Result<String, String> {
        crate::export::write_csv(history, &self.record_dir, t0, t1)
            .map_err(|e| format!("the CSV was not written: {e}"))
    }
}

//! Experiment logging with Rerun: a [`Recorder`] takes [`Snapshot`]s, control changes and the
//! moves' quality factors and logs them, on a `sim_time` timeline in seconds, to an `.rrd` file
//! and/or a live Rerun viewer.
//!
//! The simulation never waits for the recorder: samples are gathered into batches on the
//! caller's thread and handed to a worker thread, which holds the scalar series and writes
//! them as long columns (one chunk per series and 32768 samples, or 10 s of real time; every
//! batch when a viewer watches live) and flushes the file after each write (at least every
//! half second of real time when idle). If the
//! worker falls behind, batches wait in a bounded queue; past its bound samples are dropped
//! and counted. A failing sink (full disk, viewer gone) is reported once and ends the
//! recording, never the run.
//!
//! Here: the [`Recorder`] API and its types. `worker`: the thread that writes; `held`: the
//! series it holds until a chunk is due; `paths`:
//! file names and folders; `viewer`: viewer addresses, connecting and spawning;
//! `documents`: what is logged once and control changes in words; [`scene`], [`signals`],
//! `blueprint`: what the 3D view, the series and the layout hold; `sink`: the file.

mod blueprint;
mod documents;
pub mod handshake;
mod held;
mod measured;
// The modes along the run (issue 22).
pub mod modes;
mod paths;
pub mod readback;
mod run_sink;
pub mod scene;
pub mod signals;
mod sink;
mod viewer;
mod worker;

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rerun::sink::LogSink;

use hydropos_core::model::controls::Controls;
use hydropos_core::model::Params;
use hydropos_core::scenario::moves::Move;
use hydropos_core::scenario::Scenario;
use hydropos_core::sim::Snapshot;
use hydropos_scene::{PressureColours, SceneMeshes};

pub use documents::{describe_change, describe_params_change};
pub use paths::{check_folder, default_path, stamped_path};
pub use run_sink::{EVENTS_LOG, EVENT_MARKERS};
pub use sink::{FileHandle, SinkError, FOOTER_MAX_CHUNKS};
pub use viewer::{install_hint, parse_viewer_addr, probe_viewer, DEFAULT_PORT};
use worker::{Batch, Msg};

/// Where the spectra made in the window go: a bar chart per signal (`analysis/spectrum/<name>`,
/// the amplitude over the frequency in Hz) at the run's time at the end of its range.
pub const SPECTRA: &str = "analysis/spectrum";
/// A text entry per analysis made in the window (what, over which range, the peaks).
pub const ANALYSIS_LOG: &str = "analysis/log";

/// A spectrum the user made in the window (the Modes panel's spectrum view, paused).
#[derive(Debug, Clone, Default)]
pub struct SpectrumShown {
    /// The signal's name in the signal table (`signals/<name>`) and its label with its unit.
    pub signal: &'static str,
    pub label: String,
    /// The range it was taken over \[s\]; it is logged at `t1`.
    pub t0: f64,
    pub t1: f64,
    /// The amplitude spectrum: frequencies \[Hz\] and amplitudes \[the label's unit\].
    pub freq_hz: Vec<f64>,
    pub amplitude: Vec<f64>,
    /// Its largest peaks (f \[Hz\], amplitude), as the window lists them.
    pub peaks: Vec<(f64, f64)>,
}

/// What a recording's `controls/log` says of its oil colours.
fn colours_line(c: PressureColours) -> String {
    match c {
        PressureColours::Absolute => {
            "pressure colours: absolute (tank to supply pressure on viridis)".into()
        }
        PressureColours::Difference => "pressure colours: difference (Δp from the chambers' \
            mean on a diverging map, ± a tenth of the supply pressure; red above the mean)"
            .into(),
    }
}

/// The Rerun version whose viewer reads our recordings.
pub const RERUN_VERSION: &str = "0.36.3";

/// The application id the viewer groups recordings under.
pub const APP_ID: &str = "hydropos";

/// The timeline of every temporal value.
pub const TIMELINE: &str = "sim_time";

/// Where a recording goes.
#[derive(Debug, Clone, Default)]
pub struct RecordOptions {
    /// Save to this `.rrd` file (its folder must exist). A new name is created with
    /// `create_new`; an existing file is replaced only when the recording is complete (see
    /// [`hydropos_core::outputs`]).
    pub file: Option<PathBuf>,
    /// `file` is a default, stamped name: when it is taken, `-2`, `-3`, … are tried.
    pub stamped: bool,
    /// Stream to a viewer listening at this address (`HOST:PORT` or a `rerun+http://…/proxy` URL).
    pub connect: Option<String>,
    /// Start a viewer (from PATH) and stream to it.
    pub spawn: bool,
    /// Name shown for the recording in the viewer.
    pub name: String,
    /// Write the file's chunk index at its end (costs memory growing with the recording;
    /// turn off for long interactive sessions).
    pub footer: bool,
    /// When the worker falls behind, wait for it (up to 10 s at a time) instead of dropping
    /// samples: for batch runs, where a complete file matters more than the pace. Off for the
    /// interactive program, which must never wait.
    pub lossless: bool,
    /// A measurement to log beside the run (`measured/*`).
    pub measured: Option<Arc<hydropos_core::measured::Measurement>>,
    /// The run's simulated time when recording starts \[s\]: the parameter set and the meshes
    /// are logged there (a scenario starts at 0, the window records from wherever it is).
    pub start_time: f64,
    /// How the oil is coloured by its pressure from the start ([`Recorder::colours_changed`]
    /// for a change): the difference colours over the clips' fixed span (the chambers' mean
    /// ± a tenth of the supply), so one colour means one Δp all along the recording.
    pub colours: PressureColours,
}

/// A recorder that could not start.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot write the recording `{path}`: {reason}; choose a writable folder (e.g. --record FILE)")]
    File { path: PathBuf, reason: String },
    #[error("no Rerun viewer is listening at {addr}: {reason}; start one with `rerun`, or use --spawn. {hint}")]
    NotListening {
        addr: String,
        reason: String,
        hint: String,
    },
    #[error("`{0}` is not a viewer address: give HOST:PORT (e.g. 127.0.0.1:9876) or rerun+http://HOST:PORT/proxy")]
    BadAddress(String),
    #[error("cannot start the Rerun viewer: {reason}. {hint}")]
    Spawn { reason: String, hint: String },
    #[error("the recording could not be set up: {0}")]
    Rerun(String),
    #[error(transparent)]
    Output(#[from] hydropos_core::outputs::OutputError),
    #[error(
        "the environment variable RERUN={0} turns Rerun's logging off, so the recording would \
         stay empty; unset it (or set RERUN=on) to record"
    )]
    Disabled(String),
}

/// Why logging to a recording failed once it had started.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error(transparent)]
    Stream(#[from] rerun::RecordingStreamError),
    #[error(transparent)]
    Serialize(#[from] rerun::SerializationError),
    #[error("writing `{path}` failed: {source}")]
    Write { path: PathBuf, source: SinkError },
    #[error("closing `{path}` failed: {source}")]
    Close { path: PathBuf, source: SinkError },
    #[error("sending the recording failed: {0}")]
    Flush(#[from] rerun::sink::SinkFlushError),
}

/// What the recorder has done so far (for a status line) or in all (after [`Recorder::finish`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordStatus {
    /// The file being written, if any.
    pub path: Option<PathBuf>,
    /// The viewer address streamed to, if any.
    pub viewer: Option<String>,
    /// Simulated span written so far \[s\].
    pub t_first: Option<f64>,
    pub t_last: Option<f64>,
    /// Bytes written to the file.
    pub bytes: u64,
    /// Samples written and dropped (the worker could not keep up).
    pub samples: u64,
    pub dropped: u64,
    /// The first failure; after it nothing more is recorded.
    pub error: Option<String>,
    /// The viewer was started by `--spawn` (its process id, when Rerun knows it); it is left
    /// running when the run ends.
    pub spawned: Option<Option<u32>>,
    /// Simulated time up to which everything was written and flushed (the last flush that
    /// succeeded).
    pub t_safe: Option<f64>,
    /// The first and the newest sample the worker has taken (held to be written, or written)
    /// \[s\]: what a display of the recording's progress shows.
    pub taken: Option<(f64, f64)>,
    /// The file's footer was given up after this many chunks, to keep the recorder's memory
    /// bounded ([`FOOTER_MAX_CHUNKS`]): the viewer reads the file whole, and `rerun rrd
    /// verify` reports the missing footer.
    pub index_dropped: Option<u64>,
    /// After [`Recorder::finish`]: where the file's data ended up (at its name, beside an
    /// existing file that was left as it was, or nowhere).
    pub kept: Option<hydropos_core::outputs::Kept>,
}

impl RecordStatus {
    /// Simulated span taken so far \[s\] (in the file within the worker's hold, 10 s at most).
    pub fn span_taken(&self) -> f64 {
        self.taken.map_or(0.0, |(a, b)| b - a)
    }

    /// Recorded simulated span \[s\].
    pub fn span(&self) -> f64 {
        match (self.t_first, self.t_last) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }
}

/// Samples per batch before it is handed over, and the real time after which a smaller one is.
const BATCH_SAMPLES: usize = 8192;
const BATCH_AGE: Duration = Duration::from_millis(250);
/// The same for a lossless recording (the command line's, fed as fast as it is written). The
/// worker holds the series as columns until a long chunk is due (the file's footer indexes
/// every chunk in memory until the end), so the batches themselves are short: a snapshot is
/// 328 bytes, a held sample 208 (issue 23: ≤ 60 MB however long the run). Two batches are in
/// flight at once, so the run and the writing overlap.
const LOSSLESS_BATCH_SAMPLES: usize = 8192;
const LOSSLESS_BATCH_AGE: Duration = Duration::from_secs(1);
const LOSSLESS_IN_FLIGHT_SAMPLES: usize = 2 * LOSSLESS_BATCH_SAMPLES;
/// Batches that may wait for the worker, and the samples that may be on their way to it
/// (pending and queued together: 6.5 s simulated at the window's 1e-4 s grid; a snapshot is
/// 328 bytes, so 21 MB: the window never waits for its recorder, it drops past this).
const QUEUE_BATCHES: usize = 16;
const MAX_IN_FLIGHT_SAMPLES: usize = 1 << 16;
/// How long a lossless recorder waits for room before it drops samples after all.
const MAX_WAIT: Duration = Duration::from_secs(10);

/// Logs a run to Rerun. Create with [`Recorder::start`], feed with [`Recorder::sample`],
/// [`Recorder::control_change`] and [`Recorder::move_ended`], end with [`Recorder::finish`]
/// (dropping it finishes too).
pub struct Recorder {
    tx: Option<SyncSender<Msg>>,
    worker: Option<std::thread::JoinHandle<()>>,
    pending: Batch,
    since: Instant,
    dropped: u64,
    lossless: bool,
    /// Samples handed over and not yet written.
    in_flight: Arc<AtomicUsize>,
    failed: Arc<AtomicBool>,
    status: Arc<Mutex<RecordStatus>>,
    /// The file sink's handle, to settle the file when the recording ends.
    file: Option<FileHandle>,
    /// Set by the worker once the file is closed (what follows may wait on a viewer).
    closed: Arc<AtomicBool>,
    /// Set on an interrupt: batches still waiting for the worker after this moment are
    /// dropped.
    cutoff: Arc<Mutex<Option<Instant>>>,
    /// The piston's z in the last sample [m] (where an event's marker is drawn).
    last_z: f64,
}

impl Recorder {
    /// Opens the sinks (so an unwritable file, a viewer that does not answer or a logging
    /// switched off by the environment is reported now, before the run), logs the layout, the
    /// parameter set, the scenario and the scene (`scene`: the meshes the
    /// renderer draws, shared, not a copy), and starts the worker. The viewer is checked
    /// before the file is created, and a start that fails leaves no file behind (and an
    /// existing one as it was).
    pub fn start(
        opts: &RecordOptions,
        params: &Params,
        scenario: Option<&Scenario>,
        scene: Arc<SceneMeshes>,
    ) -> Result<Self, RecordError> {
        if let Some(v) = logging_disabled() {
            return Err(RecordError::Disabled(v));
        }
        let viewer = match &opts.connect {
            Some(addr) => Some(probe_viewer(addr)?),
            None => None,
        };
        let file = match &opts.file {
            Some(path) => Some(
                sink::RrdFileSink::create(path, opts.stamped, opts.footer).map_err(
                    |e| match e {
                        sink::CreateError::Output(e) => RecordError::Output(e),
                        sink::CreateError::Write { path, reason } => {
                            RecordError::File { path, reason }
                        }
                    },
                )?,
            ),
            None => None,
        };
        Self::start_with(opts, params, scenario, scene, file, viewer)
    }

    fn start_with(
        opts: &RecordOptions,
        params: &Params,
        scenario: Option<&Scenario>,
        scene: Arc<SceneMeshes>,
        file_sink: Option<(sink::RrdFileSink, FileHandle)>,
        connect: Option<(String, SocketAddr)>,
    ) -> Result<Self, RecordError> {
        let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
        let mut file = None;
        let mut viewer = None;
        let mut path = None;
        if let Some((s, h)) = file_sink {
            sinks.push(Box::new(s));
            path = Some(h.path.clone());
            file = Some(h);
        }
        if let Some((url, sock)) = connect {
            sinks.push(Box::new(viewer::grpc_sink(&url)?));
            viewer = Some(sock.to_string());
        }
        let mut spawned = None;
        if opts.spawn {
            let (url, sock, pid) = viewer::spawn_viewer()?;
            sinks.push(Box::new(viewer::grpc_sink(&url)?));
            viewer = Some(sock.to_string());
            spawned = Some(pid);
        }
        if sinks.is_empty() {
            return Err(RecordError::Rerun(
                "no destination: give a file, a viewer address or spawn".into(),
            ));
        }
        let live = viewer.is_some();
        let status = Arc::new(Mutex::new(RecordStatus {
            path,
            viewer,
            spawned,
            ..RecordStatus::default()
        }));
        let failed = Arc::new(AtomicBool::new(false));
        let closed = Arc::new(AtomicBool::new(false));
        let cutoff = Arc::new(Mutex::new(None));
        let in_flight = Arc::new(AtomicUsize::new(0));
        let (tx, rx) = sync_channel(QUEUE_BATCHES);
        let file_handle = file.clone();
        let setup = worker::Setup {
            name: opts.name.clone(),
            sinks,
            file,
            params: params.clone(),
            scene,
            t0: opts.start_time,
            scenario: scenario.cloned(),
            status: status.clone(),
            failed: failed.clone(),
            in_flight: in_flight.clone(),
            closed: closed.clone(),
            cutoff: cutoff.clone(),
            measured: opts.measured.clone(),
            live,
        };
        let worker = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || worker::run_thread(setup, &rx))
            .map_err(|e| RecordError::Rerun(e.to_string()))?;
        let mut pending = Batch::default();
        if opts.colours != PressureColours::Absolute {
            pending.colours_from(opts.start_time, opts.colours, colours_line(opts.colours));
        }
        Ok(Self {
            tx: Some(tx),
            worker: Some(worker),
            pending,
            since: Instant::now(),
            dropped: 0,
            lossless: opts.lossless,
            in_flight,
            failed,
            status,
            file: file_handle,
            closed,
            cutoff,
            last_z: 0.0,
        })
    }

    /// Records one sample. Never blocks.
    pub fn sample(&mut self, s: &Snapshot) {
        if self.failed.load(Ordering::Relaxed) {
            return;
        }
        if self.pending.samples.len() + self.in_flight.load(Ordering::Relaxed)
            >= self.in_flight_limit()
        {
            self.make_room();
        }
        self.last_z = s.state.z;
        if self.pending.samples.len() + self.in_flight.load(Ordering::Relaxed)
            >= self.in_flight_limit()
        {
            self.dropped += 1;
        } else {
            self.pending.samples.push(*s);
        }
        // The clock is read every 64 samples only: at the batch runner's pace a sample takes
        // a microsecond or two.
        let n = self.pending.samples.len();
        let (most, age) = if self.lossless {
            (LOSSLESS_BATCH_SAMPLES, LOSSLESS_BATCH_AGE)
        } else {
            (BATCH_SAMPLES, BATCH_AGE)
        };
        if n >= most || (n.is_multiple_of(64) && self.since.elapsed() >= age) {
            self.hand_over();
        }
    }

    /// Records a change of the controls at time `t` as a text entry (`source`: who made it,
    /// e.g. "scenario" or "operator").
    pub fn control_change(&mut self, t: f64, before: &Controls, after: &Controls, source: &str) {
        let what = describe_change(before, after);
        if what.is_empty() {
            return;
        }
        self.pending
            .texts
            .push((t, "controls/log".into(), format!("{source}: {what}")));
    }

    /// Records that the parameter set changed at `t` \[s\] from `before` to `after` (the
    /// window's parameter panel): the recording gets the new `docs/params`, the meshes rebuilt
    /// from it (on the worker, off the caller's thread) and a `controls/log` entry, all at `t`.
    pub fn params_changed(&mut self, t: f64, before: &Params, after: &Params) {
        let what = documents::describe_params_change(before, after);
        self.pending.texts.push((
            t,
            "controls/log".into(),
            format!("operator: parameters {what}"),
        ));
        self.pending.params.push(worker::ParamChange {
            t,
            params: after.clone(),
        });
    }

    /// Records that the window's operator went back to `t` \[s\] and runs on from there (a
    /// branch): a `controls/log` entry at `t`. What was recorded after `t` (up to
    /// `discarded_to`) stays in the file; the samples from `t` on are the branch's.
    pub fn branch(&mut self, t: f64, discarded_to: f64) {
        self.pending.branches.push((self.pending.samples.len(), t));
        self.pending.texts.push((
            t,
            "controls/log".into(),
            format!(
                "operator: branch: continue from t = {t:.6} s (the run recorded from there to t = {discarded_to:.6} s was discarded in the window)"
            ),
        ));
    }

    /// Records that the oil's colours changed to `colours` at `t` \[s\] (the window's choice):
    /// the parts are logged in them from the first pose at or after `t`, with a
    /// `controls/log` entry.
    pub fn colours_changed(&mut self, t: f64, colours: PressureColours) {
        let line = format!("operator: {}", colours_line(colours));
        self.pending.colours_from(t, colours, line);
    }

    /// Records a spectrum the user made in the window: its bars at `analysis/spectrum/<signal>`
    /// and a line in `analysis/log`, at the end of its range.
    pub fn spectrum_shown(&mut self, s: SpectrumShown) {
        let peaks: Vec<String> = s
            .peaks
            .iter()
            .map(|(f, a)| format!("{f:.1} Hz ({a:.4})"))
            .collect();
        self.pending.texts.push((
            s.t1,
            ANALYSIS_LOG.into(),
            format!(
                "spectrum of {} over {:.1} … {:.1} ms: peaks {}",
                s.label,
                s.t0 * 1e3,
                s.t1 * 1e3,
                if peaks.is_empty() {
                    "none".into()
                } else {
                    peaks.join(", ")
                }
            ),
        ));
        self.pending.spectra.push(s);
    }

    /// Records a finished move's quality factors at its end.
    pub fn move_ended(&mut self, m: &Move) {
        self.pending.moves.push(*m);
    }

    /// Hands over what is pending if it is old enough; call once per frame when idle.
    pub fn tick(&mut self) {
        if self.since.elapsed() >= BATCH_AGE {
            self.hand_over();
        }
    }

    /// The recorder's progress.
    pub fn status(&self) -> RecordStatus {
        let mut s = self.status.lock().map(|s| s.clone()).unwrap_or_default();
        s.dropped += self.dropped;
        s
    }

    /// The samples that may be on their way to the worker.
    fn in_flight_limit(&self) -> usize {
        if self.lossless {
            LOSSLESS_IN_FLIGHT_SAMPLES
        } else {
            MAX_IN_FLIGHT_SAMPLES
        }
    }

    /// A lossless recorder waits (bounded) for the worker to catch up.
    fn make_room(&mut self) {
        if !self.lossless {
            return;
        }
        let start = Instant::now();
        loop {
            self.hand_over();
            let used = self.pending.samples.len() + self.in_flight.load(Ordering::Relaxed);
            if used < self.in_flight_limit()
                || self.failed.load(Ordering::Relaxed)
                || start.elapsed() >= MAX_WAIT
            {
                return;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    fn hand_over(&mut self) {
        self.since = Instant::now();
        if self.pending.is_empty() {
            return;
        }
        let Some(tx) = &self.tx else { return };
        let batch = std::mem::take(&mut self.pending);
        let n = batch.samples.len();
        self.in_flight.fetch_add(n, Ordering::Relaxed);
        match tx.try_send(Msg::Batch(batch)) {
            Ok(()) => {}
            Err(TrySendError::Full(Msg::Batch(b))) => {
                self.in_flight.fetch_sub(n, Ordering::Relaxed);
                self.pending = b;
            }
            Err(_) => {
                self.in_flight.fetch_sub(n, Ordering::Relaxed);
            }
        }
    }

    /// Writes everything pending, closes the file (with its index) and returns the summary:
    /// the run ended as planned, so a complete recording takes its file's name (replacing a
    /// file there). Waits at most [`FINISH_TIMEOUT`] for the worker and the viewer.
    pub fn finish(self) -> RecordStatus {
        self.finish_with(true, FINISH_TIMEOUT)
    }

    /// The same for a run that stopped early (a failure, Ctrl-C): what was recorded is kept,
    /// but an existing file of that name is left as it was (the recording goes beside it, see
    /// [`hydropos_core::outputs::Staged::keep_incomplete`]). Waits at most `limit`.
    pub fn finish_with(mut self, complete: bool, limit: Duration) -> RecordStatus {
        self.finish_inner(complete, limit);
        self.status()
    }

    /// The run was interrupted: the worker goes on writing, in order, what it has for at most
    /// `within`, and drops the rest, so that [`Recorder::finish_with`] closes the file soon
    /// with the run up to some moment (no gaps).
    pub fn abandon_backlog(&mut self, within: Duration) {
        if let Ok(mut c) = self.cutoff.lock() {
            *c = Some(Instant::now() + within);
        }
    }

    fn finish_inner(&mut self, complete: bool, limit: Duration) {
        let deadline = Instant::now() + limit;
        let mut handed_over = true;
        if let Some(tx) = self.tx.take() {
            let batch = std::mem::take(&mut self.pending);
            let mut msgs = Vec::new();
            if !batch.is_empty() {
                self.in_flight
                    .fetch_add(batch.samples.len(), Ordering::Relaxed);
                msgs.push(Msg::Batch(batch));
            }
            msgs.push(Msg::Finish);
            // Never block on a worker that is stuck (on a viewer that stopped reading).
            for mut m in msgs {
                loop {
                    match tx.try_send(m) {
                        Ok(()) => break,
                        Err(TrySendError::Full(back)) if Instant::now() < deadline => {
                            m = back;
                            std::thread::sleep(Duration::from_millis(2));
                        }
                        Err(_) => {
                            handed_over = false;
                            break;
                        }
                    }
                }
            }
        }
        let mut finished = false;
        if let Some(w) = self.worker.take() {
            // The file is closed before the stream is dropped, and dropping a stream to a
            // viewer that does not answer blocks (Rerun's client flushes without a limit on
            // drop): wait for the file until the deadline, then a moment for the rest.
            while !self.closed.load(Ordering::Acquire)
                && !w.is_finished()
                && Instant::now() < deadline
            {
                std::thread::sleep(Duration::from_millis(2));
            }
            // Once the file is closed only a viewer still needs the stream (dropping it
            // delivers the last messages): without one, a moment is enough.
            let has_viewer = self.status.lock().is_ok_and(|s| s.viewer.is_some());
            let grace = Instant::now() + Duration::from_millis(if has_viewer { 500 } else { 100 });
            let until = if has_viewer {
                deadline.max(grace)
            } else {
                grace
            };
            while !w.is_finished() && Instant::now() < until {
                std::thread::sleep(Duration::from_millis(2));
            }
            if w.is_finished() {
                finished = true;
                if w.join().is_err() {
                    if let Ok(mut s) = self.status.lock() {
                        s.error
                            .get_or_insert_with(|| "the recorder panicked".into());
                    }
                }
            }
            // else: the worker is left to itself (it ends with the process).
        }
        let closed = self.closed.load(Ordering::Acquire);
        // A failure while recording stops all writing, so the file is incomplete too.
        let failed_before = self.failed.load(Ordering::Relaxed)
            || self.status.lock().map_or(true, |s| s.error.is_some());
        if let Ok(mut s) = self.status.lock() {
            if !closed || !handed_over {
                let viewer = s.viewer.as_ref().map_or(String::new(), |v| {
                    format!(" (the viewer at {v} stopped taking data)")
                });
                s.error.get_or_insert_with(|| {
                    format!(
                        "the recording could not be finished within {:.0} s{viewer}",
                        limit.as_secs_f64()
                    )
                });
            } else if !finished {
                if let Some(v) = &s.viewer {
                    let msg = format!(
                        "the viewer at {v} did not take the end of the recording within {:.0} s",
                        limit.as_secs_f64()
                    );
                    s.error.get_or_insert(msg);
                }
            }
        }
        if let Some(f) = self.file.take() {
            if let Ok(mut s) = self.status.lock() {
                // The file itself is complete when it was closed without a failure; a viewer
                // that fell behind does not make the file incomplete.
                let file_ok = closed && f.error().is_none() && !failed_before;
                match f.settle(complete && file_ok, s.t_first.is_some()) {
                    Ok(kept) => {
                        s.path = kept.path().map(Path::to_path_buf);
                        s.kept = Some(kept);
                    }
                    Err(e) => {
                        s.error.get_or_insert(e.to_string());
                    }
                }
            }
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // Dropped without finish: treated as a run that stopped early.
        self.finish_inner(false, FINISH_TIMEOUT);
    }
}

/// How long [`Recorder::finish`] waits for the last batches, the file's end and the viewer.
pub const FINISH_TIMEOUT: Duration = Duration::from_secs(5);

/// The value of `RERUN` when it switches Rerun's logging off (then every recording would stay
/// empty), else None.
fn logging_disabled() -> Option<String> {
    let v = std::env::var("RERUN").ok()?;
    // the values Rerun reads as off (re_sdk's get_rerun_env)
    match v.to_lowercase().as_str() {
        "0" | "false" | "off" => Some(v),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn scene(p: &Params) -> Arc<SceneMeshes> {
        Arc::new(SceneMeshes::build(p))
    }

    /// The paper's parameters and the piston at rest at target 3.
    fn at_rest() -> (Params, Snapshot) {
        let params = Params::paper().unwrap();
        let sim = hydropos_core::sim::Simulation::at_rest(
            params.clone(),
            hydropos_core::model::geometry::Target::T3,
            false,
            hydropos_core::sim::SimConfig::default(),
        )
        .unwrap();
        let snap = sim.snapshot();
        (params, snap)
    }

    /// A recorder to the file `path`, its footer indexing at most `cap` chunks.
    fn recording_to(path: &Path, cap: u64, lossless: bool, params: &Params) -> Recorder {
        let file = std::fs::File::create(path).unwrap();
        let sink = sink::RrdFileSink::with_writer(path, Box::new(file), Some(cap)).unwrap();
        let opts = RecordOptions {
            name: "held chunks".into(),
            lossless,
            ..RecordOptions::default()
        };
        Recorder::start_with(&opts, params, None, scene(params), Some(sink), None).unwrap()
    }

    /// A disk that is full once `full` is set.
    struct FillingDisk {
        full: Arc<AtomicBool>,
    }

    impl std::io::Write for FillingDisk {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.full.load(Ordering::Relaxed) {
                return Err(std::io::Error::from_raw_os_error(28)); // ENOSPC
            }
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_disk_filling_up_mid_run_ends_the_recording_not_the_run() {
        let (params, snap) = at_rest();
        let path = Path::new("filling.rrd");
        let full = Arc::new(AtomicBool::new(false));
        let sink = sink::RrdFileSink::with_writer(
            path,
            Box::new(FillingDisk { full: full.clone() }),
            Some(sink::FOOTER_MAX_CHUNKS),
        )
        .unwrap();
        let opts = RecordOptions {
            name: "filling disk".into(),
            lossless: true,
            ..RecordOptions::default()
        };
        let mut rec =
            Recorder::start_with(&opts, &params, None, scene(&params), Some(sink), None).unwrap();
        let started = Instant::now();
        // three chunks' worth of samples; the disk fills once the first chunk is written
        let n = 3 * held::CHUNK_SAMPLES;
        for k in 0..n {
            let s = Snapshot {
                t: k as f64 * 1e-4,
                ..snap
            };
            rec.sample(&s);
            if k == held::CHUNK_SAMPLES + 10 {
                while rec.status().t_safe.is_none() {
                    assert!(started.elapsed() < Duration::from_secs(60));
                    std::thread::sleep(Duration::from_millis(5));
                }
                full.store(true, Ordering::Relaxed);
            }
        }
        let st = rec.finish();
        let err = st.error.expect("the failure is reported");
        assert!(
            err.contains("writing `filling.rrd` failed") && err.contains("No space left on device"),
            "{err}"
        );
        // It failed part way: the message says up to where the file holds the run.
        let at = err
            .split("holds the run up to t = ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or_else(|| panic!("{err}"));
        let end = (n - 1) as f64 * 1e-4;
        assert!(at > 0.0 && at < end, "{err}");
        assert!(started.elapsed() < Duration::from_secs(60));
    }

    #[test]
    fn a_recording_past_its_index_bound_goes_on_without_a_footer() {
        let (params, snap) = at_rest();
        let dir = tempfile::tempdir().unwrap();
        let n = 2 * held::CHUNK_SAMPLES + 100;
        for (cap, kept) in [(FOOTER_MAX_CHUNKS, true), (12, false)] {
            let path = dir.path().join(format!("cap_{cap}.rrd"));
            let mut rec = recording_to(&path, cap, true, &params);
            for k in 0..n {
                let mut s = Snapshot {
                    t: k as f64 * 1e-4,
                    ..snap
                };
                s.state.z += 1e-6 * k as f64;
                rec.sample(&s);
            }
            let st = rec.finish();
            assert!(st.error.is_none() && st.dropped == 0, "{st:?}");
            let back = readback::read_rrd(&path).unwrap();
            assert!(back.truncated.is_none(), "{:?}", back.truncated);
            // every sample is there either way, in chunks of the held length
            assert_eq!(back.series("signals/z").len(), n, "cap {cap}");
            assert!(back.chunks > 3 * 26, "{}", back.chunks);
            // held and sent in chunks of the held length, not batch by batch (the index)
            let chunks = |e: &str| back.entity(e).map_or(0, |d| d.chunks);
            // (and one static chunk each: the series' name and unit, or the part's mesh)
            assert_eq!(chunks("signals/z"), 3 + 1);
            assert_eq!(chunks("signals_display/p1"), 3 + 1);
            for e in ["controls/valve_1", "scene/piston", "scene/oil/chamber1"] {
                assert!(
                    (1..=3 + 2).contains(&chunks(e)),
                    "{e}: {} chunks",
                    chunks(e)
                );
            }
            // a control that holds still still gets a point each batch (the viewer draws a
            // straight line between points far apart, through a step)
            let valve = back.series("controls/valve_1");
            let gap = valve
                .windows(2)
                .map(|w| w[1].0 - w[0].0)
                .fold(0.0, f64::max);
            assert!(
                valve.len() > 2 && gap <= LOSSLESS_BATCH_SAMPLES as f64 * 1e-4 + 1e-9,
                "{} points, largest gap {gap} s",
                valve.len()
            );
            if kept {
                assert_eq!(st.index_dropped, None);
                assert_eq!(
                    back.indexed,
                    Some(back.chunks),
                    "the footer indexes every chunk"
                );
            } else {
                assert_eq!(st.index_dropped, Some(12));
                assert_eq!(back.indexed, None, "no footer past the bound");
            }
        }
    }

    /// The window's recorder hands over short batches (8192 samples or a quarter second):
    /// written batch by batch, each series, the scene's parts and the logs made a chunk each
    /// time, and Rerun's footer holds a row for each until the file closes (issue 23).
    #[test]
    fn a_window_s_short_batches_are_written_in_long_chunks() {
        let (params, snap) = at_rest();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("window.rrd");
        let mut rec = recording_to(&path, FOOTER_MAX_CHUNKS, false, &params);
        let n = 3 * BATCH_SAMPLES;
        for k in 0..n {
            let mut s = Snapshot {
                t: k as f64 * 1e-4,
                ..snap
            };
            s.state.z += 1e-6 * k as f64;
            s.controls.valve_1 = k % 5000 < 2500;
            rec.sample(&s);
            if k % 3000 == 0 {
                rec.control_change(s.t, &snap.controls, &s.controls, "operator");
            }
        }
        let st = rec.finish();
        assert!(st.error.is_none() && st.dropped == 0, "{st:?}");
        let back = readback::read_rrd(&path).unwrap();
        assert_eq!(back.series("signals/z").len(), n);
        assert_eq!(back.indexed, Some(back.chunks), "closed with its footer");
        let chunks = |e: &str| back.entity(e).map_or(0, |d| d.chunks);
        // one chunk of samples (beside the static one of the name and unit, or the mesh)
        // where batch by batch made three
        for e in ["signals/z", "controls/valve_1", "controls/log"] {
            assert!(chunks(e) <= 2, "{e}: {} chunks", chunks(e));
        }
        // the mesh, then one chunk of poses and one of colours
        assert!(chunks("scene/piston") <= 3, "{}", chunks("scene/piston"));
    }

    /// A disk that takes 5 ms per write.
    struct SlowDisk;

    impl std::io::Write for SlowDisk {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            std::thread::sleep(Duration::from_millis(5));
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_slow_disk_never_holds_up_the_caller_and_memory_stays_bounded() {
        let (params, snap) = at_rest();
        let sink = sink::RrdFileSink::with_writer(Path::new("slow.rrd"), Box::new(SlowDisk), None)
            .unwrap();
        let opts = RecordOptions {
            name: "slow disk".into(),
            ..RecordOptions::default()
        };
        let mut rec =
            Recorder::start_with(&opts, &params, None, scene(&params), Some(sink), None).unwrap();
        let n = 3 * MAX_IN_FLIGHT_SAMPLES;
        let started = Instant::now();
        for k in 0..n {
            let s = Snapshot {
                t: k as f64 * 1e-4,
                ..snap
            };
            rec.sample(&s);
            assert!(
                rec.pending.samples.len() + rec.in_flight.load(Ordering::Relaxed)
                    <= MAX_IN_FLIGHT_SAMPLES
            );
        }
        let fed = started.elapsed();
        assert!(fed < Duration::from_secs(5), "feeding took {fed:?}");
        let st = rec.status();
        assert!(st.dropped > 0, "{st:?}");
        drop(rec);
    }
}

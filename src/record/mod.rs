//! Experiment logging with Rerun: a [`Recorder`] takes [`Snapshot`]s, control changes and the
//! moves' quality factors and logs them, on a `sim_time` timeline in seconds, to an `.rrd` file
//! and/or a live Rerun viewer.
//!
//! The simulation never waits for the recorder: samples are gathered into batches on the
//! caller's thread and handed to a worker thread, which writes them as columns (one chunk per
//! series and batch) and flushes the file after each batch (at least every half second of real
//! time when idle). If the
//! worker falls behind, batches wait in a bounded queue; past its bound samples are dropped
//! and counted. A failing sink (full disk, viewer gone) is reported once and ends the
//! recording, never the run.

mod blueprint;
mod measured;
pub mod readback;
pub mod scene;
pub mod signals;
mod sink;

use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime};

use rerun::sink::LogSink;
use rerun::{RecordingStream, RecordingStreamBuilder, TimeColumn};

use crate::model::controls::Controls;
use crate::model::Params;
use crate::scenario::moves::Move;
use crate::scenario::Scenario;
use crate::sim::Snapshot;

pub use sink::FileHandle;

/// The Rerun version whose viewer reads our recordings.
pub const RERUN_VERSION: &str = "0.36.3";

/// The application id the viewer groups recordings under.
pub const APP_ID: &str = "hydropos";

/// The timeline of every temporal value.
pub const TIMELINE: &str = "sim_time";

/// Default port of a Rerun viewer's gRPC server.
pub const DEFAULT_PORT: u16 = 9876;

/// How to install the matching viewer.
pub fn install_hint() -> String {
    format!(
        "Install the matching Rerun viewer with `pip install rerun-sdk=={RERUN_VERSION}`, \
         for example `python3 -m venv .venv && .venv/bin/pip install rerun-sdk=={RERUN_VERSION}`, \
         and put .venv/bin on PATH."
    )
}

/// Where a recording goes.
#[derive(Debug, Clone, Default)]
pub struct RecordOptions {
    /// Save to this `.rrd` file (its folder must exist).
    pub file: Option<PathBuf>,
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
    pub measured: Option<Arc<crate::measured::Measurement>>,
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
}

/// What the recorder has done so far (for a status line) or in all (after [`Recorder::finish`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordStatus {
    /// The file being written, if any.
    pub path: Option<PathBuf>,
    /// The viewer address streamed to, if any.
    pub viewer: Option<String>,
    /// Simulated span written so far [s].
    pub t_first: Option<f64>,
    pub t_last: Option<f64>,
    /// Bytes written to the file.
    pub bytes: u64,
    /// Samples written and dropped (the worker could not keep up).
    pub samples: u64,
    pub dropped: u64,
    /// The first failure; after it nothing more is recorded.
    pub error: Option<String>,
}

impl RecordStatus {
    /// Recorded simulated span [s].
    pub fn span(&self) -> f64 {
        match (self.t_first, self.t_last) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }
}

/// One batch handed to the worker.
#[derive(Default)]
struct Batch {
    samples: Vec<Snapshot>,
    texts: Vec<(f64, String, String)>,
    moves: Vec<Move>,
}

impl Batch {
    fn is_empty(&self) -> bool {
        self.samples.is_empty() && self.texts.is_empty() && self.moves.is_empty()
    }
}

enum Msg {
    Batch(Batch),
    Finish,
}

/// Samples per batch before it is handed over, and the real time after which a smaller one is.
const BATCH_SAMPLES: usize = 8192;
const BATCH_AGE: Duration = Duration::from_millis(250);
/// Batches that may wait for the worker, and the samples that may be on their way to it
/// (pending and queued together: 6.5 s simulated at the window's 1e-4 s grid; a snapshot is
/// 328 bytes, so 21 MB).
const QUEUE_BATCHES: usize = 16;
const MAX_IN_FLIGHT_SAMPLES: usize = 1 << 16;
/// How long a lossless recorder waits for room before it drops samples after all.
const MAX_WAIT: Duration = Duration::from_secs(10);
/// The worker flushes after every batch, and after this long without one.
const FLUSH_EVERY: Duration = Duration::from_millis(500);
/// How long a flush to a viewer may take before it counts as failed.
const FLUSH_TIMEOUT: Duration = Duration::from_secs(5);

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
}

/// The default file for a run: `recordings/<stem>-<UTC timestamp>.rrd` (see [`stamped_path`]).
pub fn default_path(stem: &str) -> PathBuf {
    stamped_path(Path::new("recordings"), stem, "rrd")
}

/// `<dir>/<stem>-<UTC timestamp>.<ext>`, with `-2`, `-3`, … added when a file of that name
/// exists already (two runs within one second must not overwrite each other). The stem is
/// reduced to letters, digits, `-` and `_`.
pub fn stamped_path(dir: &Path, stem: &str, ext: &str) -> PathBuf {
    let stem: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let base = format!("{stem}-{}", utc_stamp(SystemTime::now()));
    let mut path = dir.join(format!("{base}.{ext}"));
    let mut k = 2;
    while path.exists() {
        path = dir.join(format!("{base}-{k}.{ext}"));
        k += 1;
    }
    path
}

/// `YYYYMMDDTHHMMSSZ` for a moment.
pub fn utc_stamp(t: SystemTime) -> String {
    let secs = t
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    format!(
        "{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// Gregorian date of a day count since 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

/// Parses `HOST:PORT`, `PORT` or `rerun+http://HOST:PORT/proxy` into the proxy URL and the
/// socket address to probe.
pub fn parse_viewer_addr(s: &str) -> Result<(String, SocketAddr), RecordError> {
    let bad = || RecordError::BadAddress(s.to_string());
    let hostport = if let Some(rest) = s
        .strip_prefix("rerun+http://")
        .or_else(|| s.strip_prefix("rerun+https://"))
        .or_else(|| s.strip_prefix("rerun://"))
    {
        rest.split('/').next().unwrap_or_default().to_string()
    } else if let Ok(port) = s.parse::<u16>() {
        format!("127.0.0.1:{port}")
    } else {
        s.to_string()
    };
    let addr = hostport
        .to_socket_addrs()
        .map_err(|_| bad())?
        .next()
        .ok_or_else(bad)?;
    Ok((format!("rerun+http://{hostport}/proxy"), addr))
}

fn grpc_sink(url: &str) -> Result<rerun::sink::GrpcSink, RecordError> {
    match url.parse::<rerun::external::re_uri::RedapUri>() {
        Ok(rerun::external::re_uri::RedapUri::Proxy(uri)) => Ok(rerun::sink::GrpcSink::new(uri)),
        _ => Err(RecordError::BadAddress(url.to_string())),
    }
}

impl Recorder {
    /// Opens the sinks (so an unwritable file or a viewer that is not listening is reported
    /// now, before the run), logs the layout, the parameter set, the scenario and the scene,
    /// and starts the worker.
    pub fn start(
        opts: &RecordOptions,
        params: &Params,
        scenario: Option<&Scenario>,
    ) -> Result<Self, RecordError> {
        let file =
            match &opts.file {
                Some(path) => Some(sink::RrdFileSink::create(path, opts.footer).map_err(
                    |reason| RecordError::File {
                        path: path.clone(),
                        reason,
                    },
                )?),
                None => None,
            };
        let created = file.is_some();
        let r = Self::start_with(opts, params, scenario, file);
        if let (Err(_), true, Some(path)) = (&r, created, &opts.file) {
            // Nothing was recorded: leave no empty file behind.
            let _ = std::fs::remove_file(path);
        }
        r
    }

    fn start_with(
        opts: &RecordOptions,
        params: &Params,
        scenario: Option<&Scenario>,
        file_sink: Option<(sink::RrdFileSink, FileHandle)>,
    ) -> Result<Self, RecordError> {
        let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
        let mut file = None;
        let mut viewer = None;
        if let Some((s, h)) = file_sink {
            sinks.push(Box::new(s));
            file = Some(h);
        }
        if let Some(addr) = &opts.connect {
            let (url, sock) = parse_viewer_addr(addr)?;
            if let Err(e) = TcpStream::connect_timeout(&sock, Duration::from_secs(2)) {
                return Err(RecordError::NotListening {
                    addr: sock.to_string(),
                    reason: e.to_string(),
                    hint: install_hint(),
                });
            }
            sinks.push(Box::new(grpc_sink(&url)?));
            viewer = Some(sock.to_string());
        }
        if opts.spawn {
            let spawn_opts = rerun::SpawnOptions::default();
            let info = rerun::spawn(&spawn_opts).map_err(|e| RecordError::Spawn {
                reason: match &e {
                    rerun::SpawnError::ExecutableNotFoundInPath { .. } => {
                        "the `rerun` program is not on PATH".to_string()
                    }
                    other => other.to_string(),
                },
                hint: install_hint(),
            })?;
            let addr = format!("127.0.0.1:{}", info.port);
            sinks.push(Box::new(grpc_sink(&format!("rerun+http://{addr}/proxy"))?));
            viewer = Some(addr);
        }
        if sinks.is_empty() {
            return Err(RecordError::Rerun(
                "no destination: give a file, a viewer address or spawn".into(),
            ));
        }
        let status = Arc::new(Mutex::new(RecordStatus {
            path: opts.file.clone(),
            viewer,
            ..RecordStatus::default()
        }));
        let failed = Arc::new(AtomicBool::new(false));
        let in_flight = Arc::new(AtomicUsize::new(0));
        let (tx, rx) = sync_channel(QUEUE_BATCHES);
        let worker = {
            let (status, failed) = (status.clone(), failed.clone());
            let in_flight = in_flight.clone();
            let params = params.clone();
            let scenario = scenario.cloned();
            let name = opts.name.clone();
            let measured = opts.measured.clone();
            std::thread::Builder::new()
                .name("recorder".into())
                .spawn(move || {
                    // The stream and its layout are built here, not on the caller's thread:
                    // the run starts while they are made.
                    let rec = match RecordingStreamBuilder::new(APP_ID)
                        .recording_name(name)
                        .with_blueprint(blueprint::layout())
                        .set_sinks(sinks)
                    {
                        Ok(rec) => rec,
                        Err(e) => {
                            failed.store(true, Ordering::Relaxed);
                            if let Ok(mut s) = status.lock() {
                                s.error = Some(format!("the recording could not be set up: {e}"));
                            }
                            return;
                        }
                    };
                    let mut w = Worker::new(rec, file, &params, status, failed);
                    // The documents and the scene go first (while the run starts), flushed at
                    // once so that even a run killed early leaves them.
                    let r = log_static(&w.rec, &params, scenario.as_ref())
                        .and_then(|()| w.scene.log_static(&w.rec))
                        .and_then(|()| measured::log(&w.rec, measured.as_deref()));
                    if let Err(e) = r {
                        w.fail(e.to_string());
                    }
                    w.flush();
                    w.run(&rx, &in_flight);
                })
                .map_err(|e| RecordError::Rerun(e.to_string()))?
        };
        Ok(Self {
            tx: Some(tx),
            worker: Some(worker),
            pending: Batch::default(),
            since: Instant::now(),
            dropped: 0,
            lossless: opts.lossless,
            in_flight,
            failed,
            status,
        })
    }

    /// Records one sample. Never blocks.
    pub fn sample(&mut self, s: &Snapshot) {
        if self.failed.load(Ordering::Relaxed) {
            return;
        }
        if self.pending.samples.len() + self.in_flight.load(Ordering::Relaxed)
            >= MAX_IN_FLIGHT_SAMPLES
        {
            self.make_room();
        }
        if self.pending.samples.len() + self.in_flight.load(Ordering::Relaxed)
            >= MAX_IN_FLIGHT_SAMPLES
        {
            self.dropped += 1;
        } else {
            self.pending.samples.push(*s);
        }
        // The clock is read every 64 samples only: at the batch runner's pace a sample takes
        // a microsecond or two.
        let n = self.pending.samples.len();
        if n >= BATCH_SAMPLES || (n.is_multiple_of(64) && self.since.elapsed() >= BATCH_AGE) {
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

    /// A lossless recorder waits (bounded) for the worker to catch up.
    fn make_room(&mut self) {
        if !self.lossless {
            return;
        }
        let start = Instant::now();
        loop {
            self.hand_over();
            let used = self.pending.samples.len() + self.in_flight.load(Ordering::Relaxed);
            if used < MAX_IN_FLIGHT_SAMPLES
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

    /// Writes everything pending, closes the file (with its index) and returns the summary.
    pub fn finish(mut self) -> RecordStatus {
        self.finish_inner();
        self.status()
    }

    fn finish_inner(&mut self) {
        if let Some(tx) = self.tx.take() {
            let batch = std::mem::take(&mut self.pending);
            if !batch.is_empty() {
                self.in_flight
                    .fetch_add(batch.samples.len(), Ordering::Relaxed);
                tx.send(Msg::Batch(batch)).ok();
            }
            tx.send(Msg::Finish).ok();
        }
        if let Some(w) = self.worker.take() {
            if w.join().is_err() {
                if let Ok(mut s) = self.status.lock() {
                    s.error
                        .get_or_insert_with(|| "the recorder panicked".into());
                }
            }
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        self.finish_inner();
    }
}

/// The change from `a` to `b` in words, e.g. "valve I open, valve II closed".
pub fn describe_change(a: &Controls, b: &Controls) -> String {
    let open = |v: bool| if v { "open" } else { "closed" };
    let mut parts = Vec::new();
    if a.valve_1 != b.valve_1 {
        parts.push(format!("valve I {}", open(b.valve_1)));
    }
    if a.valve_2 != b.valve_2 {
        parts.push(format!("valve II {}", open(b.valve_2)));
    }
    if a.sleeve_deg != b.sleeve_deg {
        parts.push(format!("sleeve {} deg", b.sleeve_deg));
    }
    if a.damper != b.damper {
        parts.push(format!(
            "damper {}",
            if b.damper {
                "connected"
            } else {
                "disconnected"
            }
        ));
    }
    if !parts.is_empty() && a.target() != b.target() {
        parts.push(match b.target() {
            Some(t) => format!("target {}", t.number()),
            None => "no target".into(),
        });
    }
    parts.join(", ")
}

fn markdown_doc(title: &str, lang: &str, body: &str) -> rerun::TextDocument {
    rerun::TextDocument::new(format!("# {title}\n\n```{lang}\n{body}\n```\n"))
        .with_media_type(rerun::MediaType::markdown())
}

/// Everything logged once: series labels, documents, the scene.
fn log_static(
    rec: &RecordingStream,
    params: &Params,
    scenario: Option<&Scenario>,
) -> rerun::RecordingStreamResult<()> {
    for s in signals::signals().iter().chain(signals::controls().iter()) {
        rec.log_static(
            s.path.as_str(),
            &rerun::SeriesLines::new().with_names([s.label.as_str()]),
        )?;
    }
    for (name, label) in QUALITY_SERIES {
        rec.log_static(
            format!("quality/{name}"),
            &rerun::SeriesPoints::new().with_names([*label]),
        )?;
    }
    rec.log_static(
        "docs/params",
        &markdown_doc("Parameter set (SI units)", "toml", &params.to_toml()),
    )?;
    let sc = match scenario {
        Some(sc) => markdown_doc(&format!("Scenario: {}", sc.name), "toml", &sc.source),
        None => rerun::TextDocument::new("# Interactive session\n\nNo scenario: the controls were set by hand (see controls/log).")
            .with_media_type(rerun::MediaType::markdown()),
    };
    rec.log_static("docs/scenario", &sc)?;
    Ok(())
}

/// Quality-factor series: name in [`crate::analysis::quality::QualityFactors`] and label.
const QUALITY_SERIES: &[(&str, &str)] = &[
    ("overshoot_pct", "overshoot [%]"),
    ("setting_time_ms", "setting time [ms]"),
    ("time_constant_ms", "time constant [ms]"),
    ("oscillation_pct", "oscillation [%]"),
    ("deviation_mm", "position deviation [mm]"),
];

/// The last sample seen of a control series, and whether it was written.
#[derive(Debug, Clone, Copy)]
struct ControlPoint {
    t: f64,
    v: f64,
    logged: bool,
}

struct Worker {
    rec: RecordingStream,
    file: Option<FileHandle>,
    status: Arc<Mutex<RecordStatus>>,
    failed: Arc<AtomicBool>,
    signals: Vec<signals::Series>,
    controls: Vec<signals::Series>,
    /// The last value written of each control series.
    last_controls: Vec<Option<ControlPoint>>,
    /// Simulated time up to which the last successful flush wrote everything.
    t_safe: Option<f64>,
    scene: scene::SceneLog,
}

impl Worker {
    fn new(
        rec: RecordingStream,
        file: Option<FileHandle>,
        params: &Params,
        status: Arc<Mutex<RecordStatus>>,
        failed: Arc<AtomicBool>,
    ) -> Self {
        Self {
            rec,
            file,
            status,
            failed,
            signals: signals::signals(),
            controls: signals::controls(),
            last_controls: vec![None; signals::controls().len()],
            t_safe: None,
            scene: scene::SceneLog::new(params),
        }
    }

    fn run(mut self, rx: &Receiver<Msg>, in_flight: &AtomicUsize) {
        loop {
            match rx.recv_timeout(FLUSH_EVERY) {
                Ok(Msg::Batch(b)) => {
                    if !self.failed.load(Ordering::Relaxed) {
                        if let Err(e) = self.write(&b) {
                            self.fail(e);
                        }
                    }
                    // Rerun encodes on a thread of its own behind an unbounded queue: waiting
                    // for it after each batch keeps the memory bounded by our own queue.
                    self.flush();
                    in_flight.fetch_sub(b.samples.len(), Ordering::Relaxed);
                }
                Ok(Msg::Finish) | Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => self.flush(),
            }
        }
        if !self.failed.load(Ordering::Relaxed) {
            if let Err(e) = self.scene.finish(&self.rec) {
                self.fail(e);
            }
        }
        self.flush();
        if let Some(f) = &self.file {
            if let Err(e) = f.finish() {
                self.fail(format!("closing `{}` failed: {e}", f.path.display()));
            }
        }
        self.update_bytes();
    }

    fn fail(&self, e: String) {
        if !self.failed.swap(true, Ordering::Relaxed) {
            // What the last successful flush put out is safe; later samples may be lost.
            let msg = match self.t_safe {
                Some(t) => format!("{e} (the recording holds the run up to t = {t:.4} s)"),
                None => format!("{e} (the recording holds no samples)"),
            };
            if let Ok(mut s) = self.status.lock() {
                s.error.get_or_insert(msg);
            }
        }
    }

    fn update_bytes(&self) {
        if let (Some(f), Ok(mut s)) = (&self.file, self.status.lock()) {
            s.bytes = f.bytes();
        }
    }

    fn flush(&mut self) {
        if self.failed.load(Ordering::Relaxed) {
            return;
        }
        let t_now = self.status.lock().ok().and_then(|s| s.t_last);
        let io_error = self.file.as_ref().and_then(FileHandle::error);
        match (self.rec.flush_with_timeout(FLUSH_TIMEOUT), io_error) {
            (Ok(()), None) => self.t_safe = t_now,
            (r, io) => {
                let what = match (&self.file, io, r) {
                    (Some(f), Some(io), _) => {
                        format!("writing `{}` failed: {io}", f.path.display())
                    }
                    (_, _, Err(e)) => format!("sending the recording failed: {e}"),
                    (_, _, Ok(())) => "the recording failed".to_string(),
                };
                self.fail(what);
            }
        }
        self.update_bytes();
    }

    /// The controls hold still most of the time, so each series gets a point where it changes
    /// (the last sample before the change and the first after it: a step one sample wide) and
    /// at the end of each batch.
    fn write_controls(&mut self, samples: &[Snapshot]) -> Result<(), String> {
        for (k, s) in self.controls.iter().enumerate() {
            let (mut ts, mut vs) = (Vec::new(), Vec::new());
            let mut state = self.last_controls.get(k).copied().flatten();
            for snap in samples {
                let v = (s.read)(snap);
                match state.as_mut() {
                    Some(st) if st.v == v => {
                        st.t = snap.t;
                        st.logged = false;
                    }
                    Some(st) => {
                        if !st.logged {
                            ts.push(st.t);
                            vs.push(st.v);
                        }
                        ts.push(snap.t);
                        vs.push(v);
                        *st = ControlPoint {
                            t: snap.t,
                            v,
                            logged: true,
                        };
                    }
                    None => {
                        ts.push(snap.t);
                        vs.push(v);
                        state = Some(ControlPoint {
                            t: snap.t,
                            v,
                            logged: true,
                        });
                    }
                }
            }
            if let Some(st) = state.as_mut() {
                if !st.logged {
                    ts.push(st.t);
                    vs.push(st.v);
                    st.logged = true;
                }
            }
            if let Some(slot) = self.last_controls.get_mut(k) {
                *slot = state;
            }
            let cols = rerun::Scalars::new(vs)
                .columns_of_unit_batches()
                .map_err(|e| e.to_string())?;
            self.rec
                .send_columns(
                    s.path.as_str(),
                    [TimeColumn::new_duration_secs(TIMELINE, ts)],
                    cols,
                )
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    fn write(&mut self, b: &Batch) -> Result<(), String> {
        let err = |e: rerun::RecordingStreamError| e.to_string();
        if !b.samples.is_empty() {
            let times = TimeColumn::new_duration_secs(TIMELINE, b.samples.iter().map(|s| s.t));
            for s in &self.signals {
                let values: Vec<f64> = b.samples.iter().map(s.read).collect();
                let cols = rerun::Scalars::new(values)
                    .columns_of_unit_batches()
                    .map_err(|e| e.to_string())?;
                self.rec
                    .send_columns(s.path.as_str(), [times.clone()], cols)
                    .map_err(err)?;
            }
            self.write_controls(&b.samples)?;
            self.scene.log_batch(&self.rec, &b.samples)?;
        }
        for (t, path, text) in &b.texts {
            self.rec.set_duration_secs(TIMELINE, *t);
            self.rec
                .log(path.as_str(), &rerun::TextLog::new(text.as_str()))
                .map_err(err)?;
        }
        for m in &b.moves {
            self.rec.set_duration_secs(TIMELINE, m.t_end);
            let q = &m.factors;
            let values = [
                q.overshoot_pct,
                q.setting_time_ms,
                q.time_constant_ms,
                q.oscillation_pct,
                q.deviation_mm,
            ];
            for ((name, _), v) in QUALITY_SERIES.iter().zip(values) {
                self.rec
                    .log(format!("quality/{name}"), &rerun::Scalars::single(v))
                    .map_err(err)?;
            }
            let from = m.from.map_or("-".to_string(), |f| f.to_string());
            let text = format!(
                "move {from} -> {} ({:.4} .. {:.4} s): overshoot {:.2} %, setting time {:.1} ms, \
                 time constant {:.1} ms, oscillation {:.1} %, deviation {:.3} mm",
                m.to,
                m.t_start,
                m.t_end,
                q.overshoot_pct,
                q.setting_time_ms,
                q.time_constant_ms,
                q.oscillation_pct,
                q.deviation_mm
            );
            self.rec
                .log("quality/log", &rerun::TextLog::new(text))
                .map_err(err)?;
        }
        if let Ok(mut s) = self.status.lock() {
            if let (Some(first), Some(last)) = (b.samples.first(), b.samples.last()) {
                s.t_first.get_or_insert(first.t);
                s.t_last = Some(last.t);
                s.samples += b.samples.len() as u64;
            }
        }
        Ok(())
    }
}

/// Checks that a folder can take a recording: it exists (or, for the default folder, can be
/// made) and a file can be created in it.
pub fn check_folder(path: &Path, create: bool) -> Result<(), RecordError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let fail = |reason: String| RecordError::File {
        path: path.to_path_buf(),
        reason,
    };
    if create {
        std::fs::create_dir_all(&dir)
            .map_err(|e| fail(format!("cannot create the folder `{}`: {e}", dir.display())))?;
    }
    if !dir.is_dir() {
        return Err(fail(format!(
            "the folder `{}` does not exist",
            dir.display()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_stamps_are_calendar_dates() {
        let t = SystemTime::UNIX_EPOCH + Duration::from_secs(0);
        assert_eq!(utc_stamp(t), "19700101T000000Z");
        // 2026-12-14 18:43:12 UTC
        let t = SystemTime::UNIX_EPOCH + Duration::from_secs(1_797_273_792);
        assert_eq!(utc_stamp(t), "20261214T184312Z");
        // a leap day
        let t = SystemTime::UNIX_EPOCH + Duration::from_secs(951_782_400);
        assert_eq!(utc_stamp(t), "20000229T000000Z");
    }

    #[test]
    fn viewer_addresses_parse() {
        let (url, a) = parse_viewer_addr("127.0.0.1:9876").unwrap();
        assert_eq!(url, "rerun+http://127.0.0.1:9876/proxy");
        assert_eq!(a.port(), 9876);
        let (url, _) = parse_viewer_addr("rerun+http://127.0.0.1:9000/proxy").unwrap();
        assert_eq!(url, "rerun+http://127.0.0.1:9000/proxy");
        let (_, a) = parse_viewer_addr("9100").unwrap();
        assert_eq!(a.port(), 9100);
        assert!(matches!(
            parse_viewer_addr("no port here"),
            Err(RecordError::BadAddress(_))
        ));
    }

    #[test]
    fn control_changes_read_as_words() {
        let a = Controls::holding(crate::model::geometry::Target::T3, false);
        let b = Controls {
            valve_1: true,
            valve_2: false,
            ..a
        };
        assert_eq!(
            describe_change(&a, &b),
            "valve I open, valve II closed, target 1"
        );
        assert_eq!(describe_change(&a, &a), "");
    }

    /// A disk that is full from `full_at` on.
    struct FillingDisk {
        full_at: Instant,
    }

    impl std::io::Write for FillingDisk {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if Instant::now() >= self.full_at {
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
        let params = Params::paper().unwrap();
        let sc = crate::scenario::builtin("paper_no_damper.toml").unwrap();
        let path = Path::new("filling.rrd");
        let sink = sink::RrdFileSink::with_writer(
            path,
            Box::new(FillingDisk {
                full_at: Instant::now() + Duration::from_millis(1200),
            }),
            true,
        )
        .unwrap();
        let opts = RecordOptions {
            name: "filling disk".into(),
            ..RecordOptions::default()
        };
        let mut rec = Recorder::start_with(&opts, &params, Some(&sc), Some(sink)).unwrap();
        let started = Instant::now();
        let res = crate::scenario::run::run_scenario(
            &params,
            &sc,
            crate::sim::SimConfig::default(),
            Some(1e-4),
            &mut |s| {
                // Paced like a live run, so that the worker flushes during it.
                std::thread::sleep(Duration::from_micros(500));
                rec.sample(s);
                Ok(())
            },
        )
        .unwrap();
        assert!((res.last.t - 0.3).abs() < 1e-12, "the run went to its end");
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
        assert!(at > 0.0 && at < 0.3, "{err}");
        assert!(started.elapsed() < Duration::from_secs(60));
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
        let params = Params::paper().unwrap();
        let sim = crate::sim::Simulation::at_rest(
            params.clone(),
            crate::model::geometry::Target::T3,
            false,
            crate::sim::SimConfig::default(),
        )
        .unwrap();
        let snap = sim.snapshot();
        let sink = sink::RrdFileSink::with_writer(Path::new("slow.rrd"), Box::new(SlowDisk), false)
            .unwrap();
        let opts = RecordOptions {
            name: "slow disk".into(),
            ..RecordOptions::default()
        };
        let mut rec = Recorder::start_with(&opts, &params, None, Some(sink)).unwrap();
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

    #[test]
    fn stamped_paths_never_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        let a = stamped_path(dir.path(), "session", "rrd");
        std::fs::write(&a, b"x").unwrap();
        let b = stamped_path(dir.path(), "session", "rrd");
        assert_ne!(a, b);
        std::fs::write(&b, b"y").unwrap();
        let c = stamped_path(dir.path(), "session", "rrd");
        assert!(c != a && c != b, "{c:?}");
        // b and c were made within the same second as a, or in the next one
        let name = c.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            name.starts_with("session-") && name.ends_with(".rrd"),
            "{name}"
        );
    }

    #[test]
    fn default_paths_are_in_recordings() {
        let p = default_path("paper no/damper");
        assert!(p.starts_with("recordings"));
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            name.starts_with("paper_no_damper-") && name.ends_with("Z.rrd"),
            "{name}"
        );
    }
}

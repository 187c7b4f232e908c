//! The recorder's worker thread: it builds the recording stream, logs the documents and the
//! scene, then takes each batch: the scene, texts and events are logged at once, the scalar
//! series are held ([`super::held`]) and written as long columns.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::Receiver;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rerun::sink::LogSink;
use rerun::{RecordingStream, RecordingStreamBuilder, TimeColumn};

use super::documents::{log_params, log_static};
use super::held::{HeldSeries, HeldSignals, HeldTexts, HoldPolicy, CHUNK_SAMPLES};
use super::{
    blueprint, scene, signals, FileHandle, LogError, RecordStatus, SinkError, APP_ID, TIMELINE,
};
use hydropos_core::analysis::paper::ROWS;
use hydropos_core::model::Params;
use hydropos_core::scenario::moves::Move;
use hydropos_core::scenario::Scenario;
use hydropos_core::sim::Snapshot;
use hydropos_scene::SceneMeshes;

/// One batch handed to the worker.
#[derive(Default)]
pub(super) struct Batch {
    pub(super) samples: Vec<Snapshot>,
    pub(super) texts: Vec<(f64, String, String)>,
    /// The model's events as points `(t, z [mm])` of the marker series.
    pub(super) markers: Vec<(f64, f64)>,
    pub(super) moves: Vec<Move>,
    pub(super) params: Vec<ParamChange>,
    /// Branches: (the number of `samples` before it, the time the run goes on from \[s\]).
    pub(super) branches: Vec<(usize, f64)>,
    /// The oil's colours from `t` \[s\] on.
    pub(super) colours: Vec<(f64, hydropos_scene::PressureColours)>,
    /// Spectra made in the window.
    pub(super) spectra: Vec<super::SpectrumShown>,
}

impl Batch {
    /// The oil in `colours` from `t` \[s\] on, said in `controls/log` as `line`.
    pub(super) fn colours_from(
        &mut self,
        t: f64,
        colours: hydropos_scene::PressureColours,
        line: String,
    ) {
        self.texts.push((t, "controls/log".into(), line));
        self.colours.push((t, colours));
    }
}

/// A parameter set in use from `t` on (the worker builds its meshes).
pub(super) struct ParamChange {
    pub(super) t: f64,
    pub(super) params: Params,
}

impl Batch {
    pub(super) fn is_empty(&self) -> bool {
        self.samples.is_empty()
            && self.texts.is_empty()
            && self.markers.is_empty()
            && self.moves.is_empty()
            && self.params.is_empty()
            && self.branches.is_empty()
    }
}

pub(super) enum Msg {
    Batch(Batch),
    Finish,
}

/// The worker flushes after every batch, and after this long without one.
const FLUSH_EVERY: Duration = Duration::from_millis(500);
/// How long a flush to a viewer may take before it counts as failed.
const FLUSH_TIMEOUT: Duration = Duration::from_secs(5);

/// What the worker thread starts from.
pub(super) struct Setup {
    pub(super) name: String,
    pub(super) sinks: Vec<Box<dyn LogSink>>,
    pub(super) file: Option<FileHandle>,
    pub(super) params: Params,
    pub(super) scene: Arc<SceneMeshes>,
    /// The run's time when the recording starts [s].
    pub(super) t0: f64,
    pub(super) scenario: Option<Scenario>,
    pub(super) status: Arc<Mutex<RecordStatus>>,
    pub(super) failed: Arc<AtomicBool>,
    pub(super) in_flight: Arc<AtomicUsize>,
    /// Set once the file is closed (what follows may wait on a viewer).
    pub(super) closed: Arc<AtomicBool>,
    /// Batches still waiting after this moment are dropped (an interrupt).
    pub(super) cutoff: Arc<Mutex<Option<Instant>>>,
    /// A measurement logged beside the run.
    pub(super) measured: Option<Arc<hydropos_core::measured::Measurement>>,
    /// A viewer watches live (it gets each batch as it comes).
    pub(super) live: bool,
}

/// The worker thread's body.
pub(super) fn run_thread(setup: Setup, rx: &Receiver<Msg>) {
    let Setup {
        name,
        sinks,
        file,
        params,
        scene,
        t0,
        scenario,
        status,
        failed,
        in_flight,
        closed,
        cutoff,
        measured,
        live,
    } = setup;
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
            closed.store(true, Ordering::Release);
            return;
        }
    };
    // Everything is on `sim_time`; the wall clock Rerun adds to each logged row would only
    // grow the file and the footer's index, which is held in memory to the end.
    rec.set_log_time_enabled(false);
    let mut w = Worker::new(rec, file, scene, status, failed, &params);
    w.cutoff = cutoff;
    w.policy = HoldPolicy::for_sinks(live);
    // The documents and the scene go first (while the run starts), flushed at
    // once so that even a run killed early leaves them.
    let r = (|| -> Result<(), LogError> {
        log_static(&w.rec, scenario.as_ref())?;
        log_params(&w.rec, t0, &params)?;
        w.scene.log_static(&w.rec)?;
        w.scene.log_meshes(&w.rec, t0)?;
        super::measured::log(&w.rec, measured.as_deref())?;
        Ok(())
    })();
    if let Err(e) = r {
        w.fail(&e);
    }
    w.flush();
    w.run(rx, &in_flight, &closed);
}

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
    /// The modes along the run (issue 22).
    modes: super::modes::ModesLog,
    /// The signals, the controls' changes and the modes not yet written, and since when.
    held: HeldSignals,
    held_controls: HeldSeries,
    held_modes: HeldSeries,
    /// The event markers, and the logs (controls, events, analyses).
    held_markers: HeldSeries,
    held_texts: HeldTexts,
    held_since: Option<Instant>,
    policy: HoldPolicy,
    /// After this moment (an interrupt) nothing more is written, not even the rest of the
    /// batch being written: a long batch must not hold up the run's stop.
    cutoff: Arc<Mutex<Option<Instant>>>,
}

impl Worker {
    fn new(
        rec: RecordingStream,
        file: Option<FileHandle>,
        scene: Arc<SceneMeshes>,
        status: Arc<Mutex<RecordStatus>>,
        failed: Arc<AtomicBool>,
        params: &Params,
    ) -> Self {
        Self {
            rec,
            file,
            status,
            failed,
            held: HeldSignals::new(signals::signals().len()),
            held_controls: HeldSeries::default(),
            held_modes: HeldSeries::default(),
            held_markers: HeldSeries::default(),
            held_texts: HeldTexts::default(),
            held_since: None,
            policy: HoldPolicy::for_sinks(false),
            signals: signals::signals(),
            controls: signals::controls(),
            last_controls: vec![None; signals::controls().len()],
            t_safe: None,
            scene: scene::SceneLog::new(scene),
            modes: super::modes::ModesLog::new(params),
            cutoff: Arc::new(Mutex::new(None)),
        }
    }

    fn run(mut self, rx: &Receiver<Msg>, in_flight: &AtomicUsize, closed: &AtomicBool) {
        loop {
            match rx.recv_timeout(FLUSH_EVERY) {
                Ok(Msg::Batch(b)) if self.cut() => {
                    in_flight.fetch_sub(b.samples.len(), Ordering::Relaxed);
                }
                Ok(Msg::Batch(b)) => {
                    if !self.failed.load(Ordering::Relaxed) {
                        if let Err(e) = self.write(&b).and_then(|()| self.send_if_due()) {
                            self.fail(&e);
                        }
                    }
                    // Rerun encodes on a thread of its own behind an unbounded queue: waiting
                    // for it after each batch keeps the memory bounded by our own queue.
                    self.flush();
                    in_flight.fetch_sub(b.samples.len(), Ordering::Relaxed);
                }
                Ok(Msg::Finish) | Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    if let Err(e) = self.send_if_due() {
                        self.fail(&e);
                    }
                    self.flush();
                }
            }
        }
        if !self.failed.load(Ordering::Relaxed) {
            // after an interrupt's deadline what is held is dropped with the rest
            let r = (|| -> Result<(), LogError> {
                if !self.cut() {
                    self.modes.collect(&mut self.held_modes);
                    self.scene.hold_last();
                    self.send_held()?;
                }
                self.modes.pole_map(&self.rec)
            })();
            if let Err(e) = r {
                self.fail(&e);
            }
        }
        self.flush();
        if let Some(f) = &self.file {
            if let Err(e) = f.finish() {
                self.fail(&LogError::Close {
                    path: f.path.clone(),
                    source: e,
                });
            }
        }
        self.update_bytes();
        closed.store(true, Ordering::Release);
        // Dropping the stream now may wait on a viewer; the recorder does not wait for that
        // longer than its limit.
    }

    fn fail(&self, e: &dyn std::fmt::Display) {
        if !self.failed.swap(true, Ordering::Relaxed) {
            // What the last successful flush put out is safe; the batch being written when it
            // failed may be there in part (some series, not others).
            if let Ok(mut s) = self.status.lock() {
                let msg = match (self.t_safe, s.t_last) {
                    (Some(t), _) => format!("{e} (the recording holds the run up to t = {t:.4} s)"),
                    (None, Some(t)) => format!(
                        "{e} (no batch of samples was written whole: the file holds parts of the run \
                         up to t = {t:.4} s at most)"
                    ),
                    (None, None) => format!("{e} (the recording holds no samples)"),
                };
                s.error.get_or_insert(msg);
                s.t_safe = self.t_safe;
            }
        }
    }

    /// Whether an interrupt asked the worker to finish (its deadline may not have come yet).
    fn cut_asked(&self) -> bool {
        self.cutoff.lock().ok().is_some_and(|c| c.is_some())
    }

    /// Whether an interrupt's deadline has passed.
    fn cut(&self) -> bool {
        self.cutoff
            .lock()
            .ok()
            .and_then(|c| *c)
            .is_some_and(|c| Instant::now() >= c)
    }

    /// Waits for Rerun to encode what was sent; the file's own error says more than the
    /// stream's.
    fn drain(&self) -> Result<(), LogError> {
        let flushed = self.rec.flush_with_timeout(FLUSH_TIMEOUT);
        match (
            self.file.as_ref().and_then(|f| Some((f, f.error()?))),
            flushed,
        ) {
            (Some((f, io)), _) => Err(LogError::Write {
                path: f.path.clone(),
                source: SinkError::Write(io),
            }),
            (None, Err(e)) => Err(LogError::Flush(e)),
            (None, Ok(())) => Ok(()),
        }
    }

    fn update_bytes(&self) {
        if let (Some(f), Ok(mut s)) = (&self.file, self.status.lock()) {
            s.bytes = f.bytes();
            s.index_dropped = f.index_dropped();
        }
    }

    fn flush(&mut self) {
        if self.failed.load(Ordering::Relaxed) {
            return;
        }
        let t_now = self.status.lock().ok().and_then(|s| s.t_last);
        let flushed = self.rec.flush_with_timeout(FLUSH_TIMEOUT);
        // read after the flush: the write that failed may be this flush's own
        let io_error = self.file.as_ref().and_then(FileHandle::error);
        match (flushed, io_error, &self.file) {
            // The file's own error says more than the stream's.
            (_, Some(io), Some(f)) => self.fail(&LogError::Write {
                path: f.path.clone(),
                source: SinkError::Write(io),
            }),
            (Err(e), _, _) => self.fail(&LogError::Flush(e)),
            (Ok(()), _, _) => {
                self.t_safe = t_now;
                if let Ok(mut s) = self.status.lock() {
                    s.t_safe = t_now;
                }
            }
        }
        self.update_bytes();
    }

    /// The controls hold still most of the time, so each series gets a point where it changes
    /// (the last sample before the change and the first after it: a step one sample wide) and
    /// at the end of each batch, held until the signals are written.
    fn hold_controls(&mut self, samples: &[Snapshot]) {
        for (k, s) in self.controls.iter().enumerate() {
            let held = &mut self.held_controls;
            let mut push = |t: f64, v: f64| held.push(&s.path, t, v);
            let mut state = self.last_controls.get(k).copied().flatten();
            for snap in samples {
                let v = s.value(snap);
                match state.as_mut() {
                    Some(st) if st.v == v => {
                        st.t = snap.t;
                        st.logged = false;
                    }
                    Some(st) => {
                        if !st.logged {
                            push(st.t, st.v);
                        }
                        push(snap.t, v);
                        *st = ControlPoint {
                            t: snap.t,
                            v,
                            logged: true,
                        };
                    }
                    None => {
                        push(snap.t, v);
                        state = Some(ControlPoint {
                            t: snap.t,
                            v,
                            logged: true,
                        });
                    }
                }
            }
            // and its value at the batch's end: the viewer draws a straight line between
            // points far apart even where the value held (it averages the points that share
            // a pixel), so a held value gets a point each batch
            if let Some(st) = state.as_mut().filter(|st| !st.logged) {
                push(st.t, st.v);
                st.logged = true;
            }
            if let Some(slot) = self.last_controls.get_mut(k) {
                *slot = state;
            }
        }
    }

    /// Writes what is held if it is due: a full chunk, its age, a live viewer, an interrupt,
    /// too many sparse points.
    fn send_if_due(&mut self) -> Result<(), LogError> {
        // sparse series with many tracks (modes appearing and going) are bounded too
        let sparse =
            self.held_modes.points() + self.held_controls.points() + self.held_markers.points();
        if self.held_since.is_some()
            && (self.held.room() == 0
                || self.policy.due(self.held_since)
                || self.cut_asked()
                || sparse >= CHUNK_SAMPLES)
        {
            self.send_held()?;
        }
        Ok(())
    }

    /// Writes the held signals, one series at a time; whether all were written (an
    /// interrupt's deadline may cut the chunk, left part written: `t_last` stays at the last
    /// whole one).
    fn send_signals(&self) -> Result<bool, LogError> {
        let (ts, vs) = self.held.columns();
        let (Some(&first), Some(&last)) = (ts.first(), ts.last()) else {
            return Ok(true);
        };
        let times = TimeColumn::new_duration_secs(TIMELINE, ts.iter().copied());
        for (s, values) in self.signals.iter().zip(vs) {
            let cols = rerun::Scalars::new(values.iter().copied()).columns_of_unit_batches()?;
            self.rec
                .send_columns(s.path.as_str(), [times.clone()], cols)?;
            self.drain()?;
            if self.cut() {
                return Ok(false);
            }
        }
        if let Ok(mut s) = self.status.lock() {
            s.t_first.get_or_insert(first);
            s.t_last = Some(last);
            s.samples += ts.len() as u64;
        }
        Ok(true)
    }

    /// Writes the held signals (one series at a time through Rerun's unbounded queue: the
    /// columns are never held twice over, waiting to be encoded), then the controls, the
    /// modes, the events, the logs and the scene up to them.
    fn send_held(&mut self) -> Result<(), LogError> {
        self.held_since = None;
        let whole = self.send_signals();
        self.held.clear();
        if !whole? {
            return Ok(());
        }
        self.held_controls.send(&self.rec)?;
        self.held_modes.send(&self.rec)?;
        self.held_markers.send(&self.rec)?;
        self.held_texts.send(&self.rec)?;
        self.scene.send(&self.rec)
    }

    /// Feeds the batch's samples to the modes in their order, with its branches (by their
    /// place among the samples) and parameter changes (by time), and logs what they found.
    fn write_modes(&mut self, b: &Batch) -> Result<(), LogError> {
        let mut params = b.params.iter().peekable();
        let mut branches = b.branches.iter().peekable();
        for (i, s) in b.samples.iter().enumerate() {
            while let Some(&&(_, t)) = branches.peek().filter(|(k, _)| *k <= i) {
                self.modes.branch(t);
                branches.next();
            }
            while let Some(pc) = params.peek().filter(|pc| pc.t <= s.t) {
                self.modes.params(&pc.params);
                params.next();
            }
            self.modes.sample(s);
            // held as columns as they come, so a long batch does not hold its modes; an
            // interrupt stops the batch here too
            if self.modes.unlogged() >= 256 {
                self.modes.collect(&mut self.held_modes);
                if self.cut() {
                    return Ok(());
                }
            }
        }
        for &(_, t) in branches {
            self.modes.branch(t);
        }
        for pc in params {
            self.modes.params(&pc.params);
        }
        self.modes.collect(&mut self.held_modes);
        Ok(())
    }

    fn write(&mut self, b: &Batch) -> Result<(), LogError> {
        if !b.is_empty() {
            self.held_since.get_or_insert_with(Instant::now);
        }
        // chunks of exactly the held length: a batch may end one and start the next
        let mut rest = &b.samples[..];
        while !rest.is_empty() {
            if self.held.room() == 0 {
                self.send_held()?;
                if self.cut() {
                    return Ok(());
                }
                self.held_since = Some(Instant::now());
            }
            let (piece, after) = rest.split_at(self.held.room().min(rest.len()));
            for s in piece {
                self.held.push(s.t, self.signals.iter().map(|x| x.value(s)));
            }
            self.hold_controls(piece);
            rest = after;
        }
        if let (Some(first), Some(last), Ok(mut s)) =
            (b.samples.first(), b.samples.last(), self.status.lock())
        {
            let from = s.taken.map_or(first.t, |(a, _)| a);
            s.taken = Some((from, last.t));
        }
        self.write_others(b)
    }

    /// The scene, the modes, the texts and the events of a batch.
    fn write_others(&mut self, b: &Batch) -> Result<(), LogError> {
        if self.cut() {
            return Ok(());
        }
        for &(t, c) in &b.colours {
            self.scene.colours_from(t, c);
        }
        // The scene up to each parameter change with the meshes before it, then the new ones.
        let mut rest = &b.samples[..];
        for pc in &b.params {
            let k = rest.partition_point(|s| s.t < pc.t);
            let (before, after) = rest.split_at(k);
            self.scene.hold_batch(before);
            rest = after;
            self.scene
                .set_meshes(&self.rec, pc.t, Arc::new(SceneMeshes::build(&pc.params)))?;
            log_params(&self.rec, pc.t, &pc.params)?;
        }
        self.scene.hold_batch(rest);
        self.write_modes(b)?;
        for (t, path, text) in &b.texts {
            self.held_texts.push(path, *t, text.clone());
        }
        for s in &b.spectra {
            self.rec.set_duration_secs(TIMELINE, s.t1);
            self.rec.log(
                format!("{}/{}", super::SPECTRA, s.signal),
                &rerun::BarChart::new(s.amplitude.as_slice()).with_abscissa(s.freq_hz.as_slice()),
            )?;
        }
        for &(t, z_mm) in &b.markers {
            self.held_markers.push(super::EVENT_MARKERS, t, z_mm);
        }
        for m in &b.moves {
            self.rec.set_duration_secs(TIMELINE, m.t_end);
            // a factor that is not defined (the move did not settle or never travelled) is
            // left out of its series; the log says why
            for r in &ROWS {
                if let Some(v) = m.factor(r) {
                    self.rec
                        .log(format!("quality/{}", r.field), &rerun::Scalars::single(v))?;
                }
            }
            let from = m.from.map_or("-".to_string(), |f| f.to_string());
            let text = format!(
                "move {from} -> {} ({:.4} .. {:.4} s): {}",
                m.to,
                m.t_start,
                m.t_end,
                m.factors_text(", ")
            );
            self.rec.log("quality/log", &rerun::TextLog::new(text))?;
        }
        Ok(())
    }
}

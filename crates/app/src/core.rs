//! The interactive program's core, free of window and GPU: the simulation, the one queue of
//! commands the UI sends (applied between simulation steps), the time ladder, the plotted
//! history and the quality factors of each move.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use hydropos_core::analysis::quality::QualityFactors;
use hydropos_core::model::geometry::Target;
use hydropos_core::model::{Controls, Params};
use hydropos_core::run::{Fanout, Log, RunError, Runner, Sink};
use hydropos_core::scenario::moves::Move;
use hydropos_core::sim::{ControlChange, SimConfig, Simulation, Snapshot};
use hydropos_record::{self as record, RecordOptions, RecordStatus, Recorder};
use hydropos_scene::SceneMeshes;

use super::history::History;
use super::pins::Pins;
use super::probes::Probes;
use super::timeline::{Cursor, Timeline};

/// Time scales offered, simulated seconds per wall-clock second (a logarithmic ladder).
pub const TIME_SCALES: [f64; 10] = [1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001];
/// Default: 1/20, so the paper's 0.3 s move takes 6 s to watch.
pub const DEFAULT_SCALE_INDEX: usize = 4;
/// Interval of the plotted history \[s\].
pub const HISTORY_DT: f64 = 1e-4;
/// Simulated time of one "step 1 ms".
pub const STEP_MS: f64 = 1e-3;
pub use hydropos_core::run::SLEEVE_RATE_DEG_S;
/// How long a move's piston must stay stuck before its factors count as settled \[s\].
pub const SETTLE_HOLD: f64 = 0.02;
/// The longest wall time a frame may count (after a stall the simulation does not jump) \[s\].
pub const MAX_FRAME_DT: f64 = 0.1;

/// Writes a time scale as a fraction ("1×", "1/20×").
pub fn scale_label(s: f64) -> String {
    if s >= 1.0 {
        format!("{s:.0}×")
    } else {
        format!("1/{:.0}×", 1.0 / s)
    }
}

/// Everything the UI can ask for. The UI only pushes these; [`AppCore::frame`] applies them
/// in order between simulation steps, so no input is lost and none lands mid-step.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    Control(ControlChange),
    Play,
    Pause,
    TogglePlay,
    /// Advance by one frame's worth of simulated time (at the current scale).
    StepFrame,
    /// Advance by 1 ms of simulated time.
    StepMs,
    /// Back to the hydraulic steady state at a target (time restarts at 0).
    Reset(Target),
    SetTimeScale(usize),
    /// Load a shipped scenario by file name and play it.
    LoadScenario(String),
    /// Set a parameter (SI value); refused with the reason if the rule does not allow it.
    SetParam(hydropos_core::model::params::ParamId, f64),
    /// Start recording the run to a new `.rrd` in [`AppCore::record_dir`].
    StartRecording,
    /// Stop recording and close the file.
    StopRecording,
    /// Save the plots over `t0 .. t1` \[s\] as one PNG figure in [`AppCore::record_dir`].
    SavePlots {
        t0: f64,
        t1: f64,
    },
    /// Show the run's exact state at this time \[s\] (the nearest sample of the history; the
    /// present clears the cursor).
    SetCursor(f64),
    /// Move the cursor this many samples (paused; forward from the present runs the
    /// simulation one sample on).
    CursorStep(i64),
    /// The cursor to the first sample.
    CursorHome,
    /// Back to the present (the cursor cleared).
    CursorEnd,
    /// Discard the history after the cursor and run on from there (a branch).
    ContinueFromHere,
    /// Keep the run so far as a reference (drawn dashed over the live run).
    PinRun,
    /// Run the paper's move without and with the damper and pin both.
    PinPaperAB,
    /// Show or hide a pin.
    ShowPin(usize, bool),
    /// Remove a pin.
    RemovePin(usize),
    /// Write the plotted samples in `t0 ..= t1` \[s\] as CSV in [`AppCore::record_dir`]
    /// (infinite bounds: all of them).
    ExportCsv {
        t0: f64,
        t1: f64,
    },
    /// Use a whole parameter set (the panel's "reset all"), validated as one.
    SetParams(Box<Params>),
    /// Probe a bond of the bond graph by its id: its effort, flow and power in the plots.
    AddProbe(String),
    /// Stop probing the bond with this id.
    RemoveProbe(String),
}

/// A message for the user: text and whether it is an error.
#[derive(Debug, Clone, PartialEq)]
pub struct Notice {
    pub text: String,
    pub error: bool,
}

/// Measures the achieved real-time factor (simulated / wall seconds) over about half a second.
#[derive(Debug, Clone, Default)]
struct RtfMeter {
    sim: f64,
    wall: f64,
    value: Option<f64>,
}

impl RtfMeter {
    fn add(&mut self, sim: f64, wall: f64) {
        self.sim += sim;
        self.wall += wall;
        if self.wall >= 0.5 {
            self.value = Some(self.sim / self.wall);
            self.sim = 0.0;
            self.wall = 0.0;
        }
    }
}

/// The live simulation and what the program shows of it.
pub struct AppCore {
    pub params: Params,
    /// The run: the simulation, the scenario being played, the sampling and the moves.
    pub run: Runner,
    pub scene: Arc<SceneMeshes>,
    /// Bumped whenever `scene` is rebuilt, so the GPU copy follows.
    pub scene_generation: u64,
    pending: Vec<Command>,
    /// Every command applied so far, in order (shown nowhere; tests and logs read it).
    pub applied: Vec<Command>,
    pub playing: bool,
    pub scale_index: usize,
    /// The plotted samples (a sink of the run).
    pub history: History,
    /// Finished moves with their quality factors, the model's events and the control changes
    /// (a sink of the run).
    pub log: Log,
    pub notice: Option<Notice>,
    rtf: RtfMeter,
    /// The simulation could not keep up with the requested time scale in the last frame.
    pub lagging: bool,
    /// Compute budget of one frame's simulation.
    pub budget: Duration,
    last_frame_sim_dt: f64,
    /// The recording in progress (the Record button), a sink of the run.
    pub recorder: Option<Recorder>,
    /// Where the Record button puts its files.
    pub record_dir: PathBuf,
    /// The file for the next recording instead of a new one in `record_dir` (`--record FILE`).
    pub record_file: Option<PathBuf>,
    /// What the last finished recording holds.
    pub last_recording: Option<RecordStatus>,
    /// Checkpoints of the run, to show any past instant exactly.
    pub timeline: Timeline,
    /// The past instant shown instead of the present (paused, or replaying the history).
    pub cursor: Option<Cursor>,
    /// Reference runs drawn over this one.
    pub pins: Pins,
    /// The scenario's captions and pauses (a guided lesson, src/app/lesson.rs).
    pub lesson: super::lesson::Lesson,
    /// The scenario the history was started from: kept after the scenario ends and the
    /// operator takes over (the run's own scenario is gone then), for what names the
    /// history (pins, figures, the scenario list's choice) and for a study of it.
    played: Option<hydropos_core::scenario::Scenario>,
    /// The bond-graph probes (a sink of the run; `app::probes`).
    pub probes: Probes,
}

impl AppCore {
    /// At rest at `target` with the given parameters.
    pub fn new(params: Params, target: Target, damper: bool) -> anyhow::Result<Self> {
        let sim = Simulation::at_rest(params.clone(), target, damper, SimConfig::default())?;
        let scene = Arc::new(SceneMeshes::build(&params));
        let mut me = Self {
            params,
            run: Runner::new(sim, Some(HISTORY_DT)),
            scene,
            scene_generation: 1,
            pending: Vec::new(),
            applied: Vec::new(),
            playing: true,
            scale_index: DEFAULT_SCALE_INDEX,
            history: History::default(),
            log: Log::default(),
            notice: None,
            rtf: RtfMeter::default(),
            lagging: false,
            budget: Duration::from_millis(25),
            last_frame_sim_dt: TIME_SCALES[DEFAULT_SCALE_INDEX] / 60.0,
            recorder: None,
            record_dir: PathBuf::from("recordings"),
            record_file: None,
            last_recording: None,
            timeline: Timeline::default(),
            cursor: None,
            pins: Pins::default(),
            lesson: Default::default(),
            played: None,
            probes: Probes::default(),
        };
        me.advance(0.0, None);
        Ok(me)
    }

    /// Queues a command for the next frame.
    pub fn push(&mut self, c: Command) {
        self.pending.push(c);
    }

    /// Commands waiting for the next frame.
    pub fn pending(&self) -> &[Command] {
        &self.pending
    }

    pub fn time_scale(&self) -> f64 {
        TIME_SCALES[self.scale_index.min(TIME_SCALES.len() - 1)]
    }

    /// The achieved real-time factor, once measured.
    pub fn real_time_factor(&self) -> Option<f64> {
        self.rtf.value
    }

    /// Simulated time shown: the run's present \[s\].
    pub fn time(&self) -> f64 {
        self.run.time()
    }

    /// The controls now.
    pub fn controls(&self) -> Controls {
        *self.run.controls()
    }

    /// The state the window shows: at the cursor, or the run's present.
    pub fn snapshot(&self) -> Snapshot {
        match &self.cursor {
            Some(c) => c.snapshot(),
            None => self.run.snapshot(),
        }
    }

    /// The time the window shows: the cursor's, or the run's present \[s\].
    pub fn shown_time(&self) -> f64 {
        self.cursor.as_ref().map_or(self.time(), |c| c.time())
    }

    /// Whether the history is being replayed (playing with the cursor in the past).
    pub fn replaying(&self) -> bool {
        self.playing && self.cursor.is_some()
    }

    /// The active target (the sleeve at a detent and exactly one valve open).
    pub fn target(&self) -> Option<Target> {
        self.run.controls().target()
    }

    /// The angle the sleeve is turning to (the operator's last sleeve command) \[deg\].
    pub fn sleeve_goal(&self) -> Option<f64> {
        self.run.sleeve_goal()
    }

    /// The scenario being played, if any.
    pub fn scenario_name(&self) -> Option<&str> {
        self.run.scenario().map(|s| s.name.as_str())
    }

    /// The name of the scenario the history was started from, also after it has ended
    /// (None for a session started by hand).
    pub fn played_scenario_name(&self) -> Option<&str> {
        self.played_scenario().map(|s| s.name.as_str())
    }

    /// The scenario the history was started from, also after it has ended.
    pub fn played_scenario(&self) -> Option<&hydropos_core::scenario::Scenario> {
        self.played.as_ref()
    }

    /// The move in progress at the time shown: where it goes, when it started, and its
    /// factors so far.
    pub fn current_move(&self) -> Option<Move> {
        match &self.cursor {
            Some(c) => c.runner.current_move(),
            None => self.run.current_move(),
        }
    }

    fn say(&mut self, text: impl Into<String>, error: bool) {
        self.notice = Some(Notice {
            text: text.into(),
            error,
        });
    }

    /// Runs `f` on the run with every sink of the window (history, log, recorder).
    fn drive<R>(&mut self, f: impl FnOnce(&mut Runner, &mut dyn Sink) -> R) -> R {
        let mut rec = self.recorder.as_mut();
        self.probes.follow(self.run.model());
        let mut sinks: [&mut dyn Sink; 4] =
            [&mut self.history, &mut self.log, &mut rec, &mut self.probes];
        f(&mut self.run, &mut Fanout(&mut sinks))
    }

    /// One frame: applies the queued commands, then advances the simulation by the frame's
    /// wall time times the time scale, within the compute budget.
    pub fn frame(&mut self, wall_dt: f64) {
        let wall_dt = if wall_dt.is_finite() {
            wall_dt.max(0.0)
        } else {
            0.0
        };
        // After a stall the simulation does not jump, but the meter counts the real time.
        let sim_wall_dt = wall_dt.min(MAX_FRAME_DT);
        self.last_frame_sim_dt = if sim_wall_dt > 0.0 {
            sim_wall_dt * self.time_scale()
        } else {
            self.time_scale() / 60.0
        };
        let cmds = std::mem::take(&mut self.pending);
        for c in cmds {
            self.apply(c.clone());
            self.applied.push(c);
        }
        self.lesson_tick();
        if let Some(r) = self.recorder.as_mut() {
            r.tick();
        }
        if self.replaying() && sim_wall_dt > 0.0 {
            // Replay: the stored run served again from its checkpoints, no new simulation.
            let goal = self.shown_time() + sim_wall_dt * self.time_scale();
            let (goal, pause) = self.lesson_goal(self.shown_time(), goal);
            self.cursor_to(goal);
            self.lesson_reached(pause, self.shown_time());
            if self.cursor.is_none() {
                self.playing = false;
                self.say(
                    format!(
                        "the replay reached the present (t = {:.4} s); Play runs the simulation on",
                        self.time()
                    ),
                    false,
                );
            }
        } else if self.playing && sim_wall_dt > 0.0 {
            let t0 = self.time();
            let goal = t0 + sim_wall_dt * self.time_scale();
            let (goal, pause) = self.lesson_goal(t0, goal);
            let reached = self.advance(goal, Some(Instant::now() + self.budget));
            self.lagging = reached + 1e-12 < goal;
            self.rtf.add(reached - t0, wall_dt);
            self.lesson_reached(pause, reached);
        }
        self.sync_probes();
    }

    /// Advances towards `goal` [s] (within the deadline, if any), sampling the history and
    /// the recording on the way. Returns the time reached.
    fn advance(&mut self, goal: f64, deadline: Option<Instant>) -> f64 {
        // In pieces of at most CHECKPOINT_DT, each followed by a checkpoint, so any instant
        // is re-served from at most that far back.
        let mut r: Result<f64, RunError>;
        loop {
            let from = self.time();
            let piece = goal.min(from + super::timeline::CHECKPOINT_DT);
            r = self.drive(|run, sink| run.advance_to(piece, deadline, sink));
            self.timeline
                .maybe_push(&self.run, self.history.len(), &self.log);
            let reached = self.time();
            let stalled = reached <= from && piece > from;
            if r.is_err() || reached >= goal || stalled || self.run.finished() {
                break;
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                break;
            }
        }
        if let Err(e) = r {
            self.playing = false;
            self.say(
                format!("the simulation stopped: {e}. Press R to reset to the steady state"),
                true,
            );
        } else if self.run.finished() {
            let msg = format!(
                "scenario `{}` finished",
                self.scenario_name().unwrap_or_default()
            );
            self.run.release_plan();
            self.playing = false;
            self.say(msg, false);
        }
        self.time()
    }

    /// Advances to `goal` \[s\] at once, without the frame's compute budget, sampling the history
    /// (and the recording) on the way: for scripts, tests and benchmarks that need a long run.
    pub fn run_to(&mut self, goal: f64) -> f64 {
        self.advance(goal, None)
    }

    /// Refuses an operator action while a past instant is shown (it would land at the
    /// present, not at the instant on screen).
    fn refused_in_the_past(&mut self, what: &str) -> bool {
        let Some(t) = self.cursor.as_ref().map(|c| c.time()) else {
            return false;
        };
        self.say(
            format!(
                "{what} not applied: the window shows t = {t:.4} s of the history (the run is at {:.4} s). \
                 Press C (Continue from here) to run on from t = {t:.4} s, or End to go back to the present",
                self.time()
            ),
            true,
        );
        true
    }

    /// Keeps a checkpoint after an operator action (a clone would not make it itself).
    fn checkpoint(&mut self) {
        self.timeline.push(&self.run, self.history.len(), &self.log);
    }

    fn apply(&mut self, c: Command) {
        let operator = matches!(c, Command::Control(_) | Command::SetParam(..));
        if operator && self.refused_in_the_past("the change was") {
            return;
        }
        self.apply_now(c);
        if operator {
            self.checkpoint();
        }
    }

    fn apply_now(&mut self, c: Command) {
        match c {
            Command::SetCursor(t) => self.set_cursor(t),
            Command::AddProbe(id) => self.add_probe(&id),
            Command::RemoveProbe(id) => self.remove_probe(&id),
            Command::CursorStep(n) => self.step_cursor(n),
            Command::CursorHome => {
                if let Some(&t) = self.history.t.first() {
                    self.playing = false;
                    self.set_cursor(t);
                    if self.cursor.is_none() {
                        self.say("the history holds only the present", false);
                    }
                }
            }
            Command::CursorEnd => self.cursor = None,
            Command::ContinueFromHere => self.continue_from_here(),
            Command::PinRun => self.pin_run(),
            Command::PinPaperAB => self.pin_paper_ab(),
            Command::ShowPin(i, on) => {
                if let Some(p) = self.pins.pins.get_mut(i) {
                    p.visible = on;
                }
            }
            Command::RemovePin(i) => self.pins.remove(i),
            Command::Control(ch) => {
                let before = self.controls();
                let commanded = ch.applied_to(before);
                let turning = self.playing
                    && commanded.sleeve_deg.is_finite()
                    && commanded.sleeve_deg != before.sleeve_deg;
                // While running, the sleeve turns at SLEEVE_RATE_DEG_S through the angles in
                // between (the model takes any angle); paused, it is set at once.
                let r: Result<(), RunError> = if turning {
                    let now = Controls {
                        sleeve_deg: before.sleeve_deg,
                        ..commanded
                    };
                    self.drive(|run, sink| {
                        run.operate(now, sink)?;
                        run.turn_sleeve(commanded.sleeve_deg, sink)
                    })
                } else {
                    self.drive(|run, sink| run.operate(commanded, sink))
                };
                if let Err(e) = r {
                    self.say(format!("{e}"), true);
                }
            }
            Command::StartRecording => self.start_recording(),
            Command::StopRecording => self.stop_recording(None),
            Command::SavePlots { t0, t1 } => self.save_plots(t0, t1),
            Command::ExportCsv { t0, t1 } => {
                match super::export::write_csv(&self.history, &self.record_dir, t0, t1) {
                    Ok(text) => self.say(text, false),
                    Err(e) => self.say(format!("the CSV was not written: {e}"), true),
                }
            }
            Command::SetParams(p) => match p.validate() {
                Ok(()) => self.use_params(*p, "parameters reset to the paper's values".into()),
                Err(e) => self.say(format!("refused: {e}"), true),
            },
            Command::Play => self.playing = true,
            Command::Pause => self.playing = false,
            Command::TogglePlay => self.playing = !self.playing,
            Command::StepFrame | Command::StepMs => {
                self.playing = false;
                let dt = if c == Command::StepMs {
                    STEP_MS
                } else {
                    self.last_frame_sim_dt
                };
                if self.cursor.is_some() {
                    // in the history: the cursor moves on (up to the present)
                    self.cursor_to(self.shown_time() + dt);
                } else {
                    let goal = self.time() + dt;
                    self.advance(goal, None);
                }
            }
            Command::Reset(t) => {
                let damper = self.controls().damper;
                match Simulation::at_rest(self.params.clone(), t, damper, SimConfig::default()) {
                    Ok(sim) => {
                        self.restart(Runner::new(sim, Some(HISTORY_DT)));
                        self.say(format!("reset to the steady state at target {t}"), false);
                    }
                    Err(e) => self.say(format!("cannot reset to target {t}: {e}"), true),
                }
            }
            Command::SetTimeScale(i) => {
                self.scale_index = i.min(TIME_SCALES.len() - 1);
            }
            Command::LoadScenario(name) => match hydropos_core::scenario::builtin(&name) {
                Some(sc) => {
                    if let Err(e) = self.play_scenario(&sc) {
                        self.say(format!("scenario {name}: {e}"), true);
                    }
                }
                None => {
                    let names: Vec<&str> = hydropos_core::scenario::BUILTIN
                        .iter()
                        .map(|(n, _)| *n)
                        .collect();
                    self.say(
                        format!("no scenario named `{name}`; allowed: {}", names.join(", ")),
                        true,
                    );
                }
            },
            Command::SetParam(id, value) => {
                let mut p = self.params.clone();
                let name = id.name();
                match p.set_scalar(name, value) {
                    Ok(()) => self.use_params(p, format!("{name} set to {value}")),
                    Err(e) => self.say(format!("refused: {e}"), true),
                }
            }
        }
    }

    /// The run continues from the present state with the parameters `p`.
    fn use_params(&mut self, p: Params, msg: String) {
        self.run.set_params(p.clone());
        self.params = p;
        self.scene = Arc::new(SceneMeshes::build(&self.params));
        self.scene_generation += 1;
        let t = self.time();
        if let Some(r) = self.recorder.as_mut() {
            r.params_changed(t, &self.params, self.scene.clone());
        }
        self.say(msg, false);
    }

    fn start_recording(&mut self) {
        if self.recorder.is_some() {
            return;
        }
        let file = match self.record_file.take() {
            Some(f) => f,
            None => {
                let f = record::stamped_path(&self.record_dir, "session", "rrd");
                // the recordings folder is made on first use
                if let Err(e) = record::check_folder(&f, true) {
                    self.say(format!("cannot record: {e}"), true);
                    return;
                }
                f
            }
        };
        let opts = RecordOptions {
            file: Some(file.clone()),
            name: "session".into(),
            // a window session has no end to index: no footer, bounded memory; drop rather
            // than stall the frame if the disk is slow
            footer: false,
            lossless: false,
            start_time: self.time(),
            ..Default::default()
        };
        let scenario = self.run.scenario();
        match Recorder::start(&opts, &self.params, scenario, self.scene.clone()) {
            Ok(mut r) => {
                r.sample(&self.run.snapshot());
                self.recorder = Some(r);
                self.say(format!("recording to {}", file.display()), false);
            }
            Err(e) => self.say(format!("cannot record: {e}"), true),
        }
    }

    /// Writes the plots over `t0 .. t1` [s] as one PNG in the recordings folder and says
    /// where (or why not).
    fn save_plots(&mut self, t0: f64, t1: f64) {
        let dir = self.record_dir.clone();
        let path = record::stamped_path(&dir, "plots", "png");
        let labels = self.pins.labels((&self.params, self.controls().damper));
        let refs: Vec<(String, &History)> = self
            .pins
            .pins
            .iter()
            .zip(labels)
            .filter(|(p, _)| p.visible)
            .map(|(p, l)| (l, &p.history))
            .collect();
        let panes = self.history.figure_panes(t0, t1, &refs);
        let title = format!(
            "hydropos, t = {t0:.4} .. {t1:.4} s{}",
            self.played_scenario_name()
                .map_or(String::new(), |n| format!(", scenario {n}"))
        );
        let r = std::fs::create_dir_all(&dir)
            .map_err(|e| anyhow::anyhow!("cannot create the folder `{}`: {e}", dir.display()))
            .and_then(|()| hydropos_figures::plot::write_panes_figure(&path, &title, &panes));
        match r {
            Ok(()) => self.say(format!("saved the plots to {}", path.display()), false),
            Err(e) => self.say(format!("the plots were not saved: {e:#}"), true),
        }
    }

    /// Closes the recording in progress (the window is closing).
    pub fn finish_recording(&mut self) {
        self.stop_recording(Some("the window was closed"));
    }

    /// Closes the recording; `why` says what stopped it when it was not the user.
    fn stop_recording(&mut self, why: Option<&str>) {
        if let Some(r) = self.recorder.take() {
            let st = r.finish();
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
            let failed = st.error.is_some();
            if let Some(e) = &st.error {
                msg = format!("{msg}; recording failed: {e}");
            }
            self.last_recording = Some(st);
            self.say(msg, failed);
        }
    }

    fn restart(&mut self, run: Runner) {
        // A new run starts its own time line: the recording of the old one is closed.
        self.stop_recording(Some("the run was restarted"));
        self.run = run;
        self.history.clear();
        self.probes.clear_samples();
        self.log = Log::default();
        self.timeline.clear();
        self.cursor = None;
        self.lagging = false;
        self.lesson = Default::default();
        self.played = None;
        // the start's sample, and the scenario's events at t = 0
        self.advance(self.time(), None);
    }

    /// The quality factors of the latest finished move, or of the move in progress, at the
    /// time shown.
    pub fn latest_factors(&self) -> Option<(Move, bool)> {
        if let Some(m) = self.current_move() {
            return Some((m, false));
        }
        match &self.cursor {
            Some(c) => self
                .timeline
                .moves_at(&self.log, c)
                .last()
                .map(|m| (**m, true)),
            None => self.log.moves.last().map(|m| (*m, true)),
        }
    }

    /// Starts `sc` from its beginning (playing).
    pub fn play_scenario(&mut self, sc: &hydropos_core::scenario::Scenario) -> anyhow::Result<()> {
        let run = Runner::for_scenario(
            self.params.clone(),
            sc,
            SimConfig::default(),
            Some(HISTORY_DT),
        )?;
        self.restart(run);
        self.lesson = super::lesson::Lesson::of(sc);
        self.played = Some(sc.clone());
        self.playing = true;
        self.say(format!("playing scenario `{}`", sc.name), false);
        Ok(())
    }

    /// Opens at a moment: `sc` played to `t` \[s\] (within its duration) and paused there.
    pub fn start_at(
        &mut self,
        sc: &hydropos_core::scenario::Scenario,
        t: f64,
    ) -> anyhow::Result<()> {
        check_at(sc, t)?;
        self.play_scenario(sc)?;
        self.run_to(t);
        self.playing = false;
        if let Some(n) = self.notice.as_ref().filter(|n| n.error) {
            anyhow::bail!(
                "scenario `{}` stopped before t = {t} s: {}",
                sc.name,
                n.text
            );
        }
        self.say(
            format!(
                "scenario `{}` played to t = {:.4} s and paused",
                sc.name,
                self.time()
            ),
            false,
        );
        Ok(())
    }

    /// Pins the run so far (the whole history, whatever the cursor shows).
    fn pin_run(&mut self) {
        if self.history.len() < 2 {
            self.say("nothing to pin yet: run the simulation first", true);
            return;
        }
        let source = self.played_scenario_name().unwrap_or("session").to_string();
        let open = self.run.current_move();
        let controls = self.controls();
        let now = self.time();
        let p = self.pins.pin(
            &source,
            self.history.clone(),
            &self.log,
            &self.params,
            controls,
            open,
        );
        let msg = format!(
            "pinned the run as {} ({} samples, to t = {:.4} s)",
            p.name,
            p.history.len(),
            now
        );
        self.say(msg, false);
    }

    /// The paper's move without (A) and with (B) the damper, run as batches with the
    /// parameters in use, both pinned.
    fn pin_paper_ab(&mut self) {
        let mut names = Vec::new();
        for file in ["paper_no_damper.toml", "paper_damper.toml"] {
            match super::pins::batch_for_pin(&self.params, file) {
                Ok((name, history, log, controls)) => {
                    let p = self
                        .pins
                        .pin(&name, history, &log, &self.params, controls, None);
                    names.push(format!("{} ({name})", p.name));
                }
                Err(e) => {
                    self.say(format!("paper A/B: {e:#}"), true);
                    return;
                }
            }
        }
        self.say(
            format!("pinned the paper's move: {}", names.join(", ")),
            false,
        );
    }

    /// How far the factors shown can be trusted: "(finished)", "(settled …)" or
    /// "(provisional …)" — a move's factors are provisional until the piston has stayed stuck
    /// for [`SETTLE_HOLD`] (it can still slip, so T, t_p and the overshoot may change).
    pub fn factors_status(&self, done: bool) -> String {
        if done {
            return "(finished)".into();
        }
        let t = self.shown_time();
        let stuck = self.snapshot().friction == hydropos_core::model::piston::Friction::Stuck;
        let since = self
            .events_shown()
            .iter()
            .rev()
            .find(|e| {
                use hydropos_core::run::EventKind::*;
                matches!(e.kind, Slip | Stick | Turn | MoveStart)
            })
            .filter(|e| e.kind == hydropos_core::run::EventKind::Stick)
            .map(|e| t - e.t);
        match since {
            Some(held) if stuck && held >= SETTLE_HOLD => {
                format!("(settled: stuck for {:.0} ms)", held * 1e3)
            }
            _ => format!(
                "(provisional: until the piston has stayed stuck {:.0} ms)",
                SETTLE_HOLD * 1e3
            ),
        }
    }

    /// The model's events up to the time shown (all of them at the present).
    pub fn events_shown(&self) -> Vec<&hydropos_core::run::ModelEvent> {
        let t = self.shown_time();
        self.log.events.iter().filter(|e| e.t <= t).collect()
    }

    /// Shows the exact state at the history's sample nearest `t` (the present clears the
    /// cursor).
    fn set_cursor(&mut self, t: f64) {
        if !t.is_finite() {
            return;
        }
        let Some(i) = self.history.nearest(t) else {
            return;
        };
        if i + 1 >= self.history.len() {
            self.cursor = None;
            return;
        }
        let ts = self.history.t[i];
        self.cursor_to(ts);
    }

    /// The cursor to `t` exactly (at or past the present: the cursor is cleared).
    fn cursor_to(&mut self, t: f64) {
        if t >= self.time() {
            self.cursor = None;
            return;
        }
        let r = match self.cursor.as_mut() {
            Some(c) => self.timeline.advance_cursor(c, t),
            None => self.timeline.cursor_at(t).map(|c| {
                self.cursor = c;
            }),
        };
        if let Err(e) = r {
            self.cursor = None;
            self.say(format!("cannot show t = {t:.4} s: {e}"), true);
        }
    }

    /// `n` samples back (negative) or forward from the time shown.
    fn step_cursor(&mut self, n: i64) {
        self.playing = false;
        let len = self.history.len();
        if len == 0 || n == 0 {
            return;
        }
        let shown = self.shown_time();
        let i = match self.cursor {
            Some(_) => self.history.nearest(shown).unwrap_or(len - 1),
            None => len - 1,
        };
        if self.cursor.is_none() && n > 0 {
            // forward from the present: the simulation runs on by that many samples
            let goal = self.time() + n as f64 * HISTORY_DT;
            self.advance(goal, None);
            return;
        }
        let j = (i as i64 + n).clamp(0, len as i64 - 1) as usize;
        if j + 1 >= len {
            self.cursor = None;
        } else {
            let t = self.history.t[j];
            self.cursor_to(t);
        }
    }

    /// Discards the history after the cursor and makes the run go on from there: the
    /// checkpoint before the cursor is served again to it, into the history and the log cut
    /// back to that checkpoint (so they hold exactly what a run to the cursor emits).
    fn continue_from_here(&mut self) {
        let Some(c) = self.cursor.take() else {
            self.say("already at the present: nothing to discard", false);
            return;
        };
        let t = c.time();
        let discarded_to = self.time();
        let Some(i) = self.timeline.index_for(t) else {
            return;
        };
        let Some(ck) = self.timeline.get(i).cloned() else {
            return;
        };
        self.history.truncate(ck.history_len);
        self.probes.truncate(ck.history_len);
        self.probes.follow(ck.runner.model());
        self.log.events.truncate(ck.events);
        self.log.moves.truncate(ck.moves);
        self.log.changes.truncate(ck.changes);
        let mut sinks: [&mut dyn Sink; 3] = [&mut self.history, &mut self.log, &mut self.probes];
        match self.timeline.branch_at(t, &mut Fanout(&mut sinks)) {
            Ok(Some((run, _))) => self.run = run,
            Ok(None) => return,
            Err(e) => {
                self.say(format!("cannot continue from t = {t:.4} s: {e}"), true);
                return;
            }
        }
        self.playing = false;
        if self.run.params() != &self.params {
            // a parameter changed after the branch point is undone with the rest
            self.params = self.run.params().clone();
            self.scene = Arc::new(SceneMeshes::build(&self.params));
            self.scene_generation += 1;
        }
        self.checkpoint();
        if let Some(r) = self.recorder.as_mut() {
            r.branch(t, discarded_to);
        }
        self.say(
            format!(
                "continuing from t = {t:.4} s: the history after it (to {discarded_to:.4} s) was discarded; change the controls and press Play"
            ),
            false,
        );
    }
}

/// Refuses an `--at` time outside the scenario.
pub fn check_at(sc: &hydropos_core::scenario::Scenario, t: f64) -> anyhow::Result<()> {
    if !(t.is_finite() && (0.0..=sc.duration).contains(&t)) {
        anyhow::bail!(
            "--at {t}: the time must be a number of seconds within the scenario `{}`'s 0 .. {} s",
            sc.name,
            sc.duration
        );
    }
    Ok(())
}

/// The five quality factors as (label, value with unit) rows, from [`hydropos_core::analysis::paper::ROWS`].
pub fn factor_rows(f: &QualityFactors) -> Vec<(String, String)> {
    hydropos_core::analysis::paper::ROWS
        .iter()
        .map(|r| (format!("{} {}", r.symbol, r.name), r.value_text(f)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn core() -> AppCore {
        AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap()
    }

    #[test]
    fn commands_wait_for_the_frame_and_are_applied_in_order() {
        let mut c = core();
        c.push(Command::Control(ControlChange::ReverseValves));
        c.push(Command::Pause);
        assert!(c.controls().valve_2, "nothing happens before the frame");
        c.frame(1.0 / 60.0);
        assert!(c.controls().valve_1 && !c.controls().valve_2);
        assert!(!c.playing);
        assert_eq!(c.applied.len(), 2);
        assert_eq!(c.target(), Some(Target::T1));
    }

    #[test]
    fn the_paper_move_gives_the_papers_factors() {
        let mut c = core();
        c.push(Command::SetTimeScale(0));
        c.push(Command::Control(ControlChange::ReverseValves));
        c.budget = Duration::from_secs(10);
        for _ in 0..20 {
            c.frame(1.0 / 60.0);
        }
        assert!(c.time() > 0.3);
        let m = c.current_move().unwrap();
        assert_eq!((m.from, m.to), (Some(3), 1));
        assert!(
            (m.factors.overshoot_pct - 5.03).abs() < 0.3,
            "{:?}",
            m.factors
        );
        assert!(
            (m.factors.deviation_mm - 1.20).abs() < 0.05,
            "{:?}",
            m.factors
        );
        assert!(c.history.len() > 3000);
        // the next change closes the move
        c.push(Command::Control(ControlChange::ReverseValves));
        c.frame(1.0 / 60.0);
        assert_eq!(c.log.moves.len(), 1);
    }

    #[test]
    fn step_reset_scenario_and_parameters() {
        let mut c = core();
        c.push(Command::StepMs);
        c.frame(0.0);
        assert!((c.time() - 1e-3).abs() < 1e-12);
        assert!(!c.playing);
        c.push(Command::Reset(Target::T2));
        c.frame(0.0);
        assert_eq!(c.time(), 0.0);
        assert_eq!(c.target(), Some(Target::T2));
        assert!((c.snapshot().state.z - 0.01).abs() < 1e-9);

        c.push(Command::SetParam(
            hydropos_core::model::params::ParamId::F_c,
            -5.0,
        ));
        c.frame(0.0);
        let n = c.notice.clone().unwrap();
        assert!(n.error && n.text.contains("F_c"), "{n:?}");
        assert_eq!(c.params.F_c, 100.0);
        c.push(Command::SetParam(
            hydropos_core::model::params::ParamId::F_c,
            50.0,
        ));
        c.frame(0.0);
        assert_eq!(c.params.F_c, 50.0);
        assert_eq!(c.scene_generation, 2);

        c.push(Command::LoadScenario("nope.toml".into()));
        c.frame(0.0);
        assert!(c
            .notice
            .clone()
            .unwrap()
            .text
            .contains("paper_no_damper.toml"));
        c.push(Command::LoadScenario("paper_no_damper.toml".into()));
        c.frame(0.0);
        assert!(c.scenario_name().is_some());
        assert!(c.playing);
    }

    /// A scenario played to its end still names the history it made (the pin and the
    /// figure's title say which run it was); a reset forgets it.
    #[test]
    fn a_finished_scenario_still_names_its_history() {
        let mut c = core();
        let sc = hydropos_core::scenario::builtin("paper_damper.toml").unwrap();
        c.start_at(&sc, sc.duration).unwrap();
        // the run has let go of the finished scenario, the history has not
        assert_eq!(c.scenario_name(), None);
        assert_eq!(c.played_scenario_name(), Some(sc.name.as_str()));
        c.push(Command::PinRun);
        c.frame(0.0);
        assert_eq!(c.pins.pins.last().unwrap().source, sc.name);
        c.push(Command::Reset(Target::T3));
        c.frame(0.0);
        assert_eq!(c.played_scenario_name(), None);
    }

    #[test]
    fn a_tight_budget_lags_instead_of_freezing() {
        let mut c = core();
        c.push(Command::SetTimeScale(0));
        c.push(Command::Control(ControlChange::ReverseValves));
        c.budget = Duration::from_nanos(1);
        let t = Instant::now();
        c.frame(0.1);
        assert!(t.elapsed() < Duration::from_millis(500));
        assert!(c.lagging);
        assert!(c.time() < 0.1);
    }

    #[test]
    fn the_damper_joins_and_leaves_a_running_simulation() {
        let mut c = core();
        c.push(Command::SetTimeScale(0));
        c.push(Command::Control(ControlChange::Damper(true)));
        c.push(Command::Control(ControlChange::ReverseValves));
        c.budget = Duration::from_secs(10);
        for _ in 0..6 {
            c.frame(1.0 / 60.0);
        }
        assert!(c.controls().damper);
        assert!(c.notice.as_ref().is_none_or(|n| !n.error), "{:?}", c.notice);
        let st = hydropos_scene::SceneState::from_snapshot(&c.scene, &c.snapshot());
        assert!(st.part(hydropos_scene::Part::Accumulator).color[3] > 0.0);
        c.push(Command::Control(ControlChange::Damper(false)));
        c.frame(1.0 / 60.0);
        assert!(!c.controls().damper);
        assert!(c.time() > 0.1);
    }

    #[test]
    fn labels_of_the_ladder() {
        assert_eq!(scale_label(1.0), "1×");
        assert_eq!(scale_label(0.05), "1/20×");
        assert_eq!(scale_label(0.001), "1/1000×");
    }
}

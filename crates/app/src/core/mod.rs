//! The interactive program's core, free of window and GPU. Its state lives in a few owners
//! with one job each, and one queue of commands from the UI is applied at one sync point
//! (the start of [`AppCore::frame`]):
//!
//! - [`command`]: what the UI can ask ([`Command`]) and the time ladder;
//! - [`run`]: the run's owner ([`Run`]): the one runner and the one copy of the parameters,
//!   the history, log, probes, checkpoints, pins and the cutaway's meshes;
//! - [`playback`]: playing or paused, the ladder's rung, the cursor in the history;
//! - [`outputs`]: the recording and the files the user asks for, a sink of the run;
//! - `cursor`: showing a past instant, stepping, branching; `lesson`: the lesson's pauses in
//!   the frame; `probing`: adding and re-serving bond probes.

pub mod command;
mod cursor;
mod lesson;
pub mod outputs;
pub mod playback;
mod probing;
pub mod run;
#[cfg(test)]
mod tests;

use std::time::Instant;

use hydropos_core::model::geometry::Target;
use hydropos_core::model::{Controls, Params};
use hydropos_core::run::{RunError, Runner};
use hydropos_core::scenario::moves::Move;
use hydropos_core::scenario::Scenario;
use hydropos_core::sim::{SimConfig, Simulation, Snapshot};

pub use command::*;
pub use outputs::WindowOutputs;
pub use playback::Playback;
pub use run::Run;

/// The live simulation and what the program shows of it.
pub struct AppCore {
    /// The run and what it made.
    pub run: Run,
    /// How it is watched.
    pub playback: Playback,
    /// The recording and the window's files.
    pub outputs: WindowOutputs,
    /// The scenario's captions and pauses (a guided lesson, `app::lesson`).
    pub lesson: crate::lesson::Lesson,
    pending: Vec<Command>,
    /// Every command applied so far, in order (shown nowhere; tests and logs read it).
    pub applied: Vec<Command>,
    pub notice: Option<Notice>,
}

impl AppCore {
    /// At rest at `target` with the given parameters.
    pub fn new(params: Params, target: Target, damper: bool) -> anyhow::Result<Self> {
        let sim = Simulation::at_rest(params, target, damper, SimConfig::default())?;
        let mut me = Self {
            run: Run::new(Runner::new(sim, Some(HISTORY_DT))),
            playback: Playback::default(),
            outputs: WindowOutputs::default(),
            lesson: Default::default(),
            pending: Vec::new(),
            applied: Vec::new(),
            notice: None,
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

    /// The parameters in force.
    pub fn params(&self) -> &Params {
        self.run.params()
    }

    /// Simulated time shown: the run's present \[s\].
    pub fn time(&self) -> f64 {
        self.run.runner.time()
    }

    /// The controls now.
    pub fn controls(&self) -> Controls {
        *self.run.runner.controls()
    }

    /// The state the window shows: at the cursor, or the run's present.
    pub fn snapshot(&self) -> Snapshot {
        match &self.playback.cursor {
            Some(c) => c.snapshot(),
            None => self.run.runner.snapshot(),
        }
    }

    /// The time the window shows: the cursor's, or the run's present \[s\].
    pub fn shown_time(&self) -> f64 {
        self.playback
            .cursor
            .as_ref()
            .map_or(self.time(), |c| c.time())
    }

    /// The active target (the sleeve at a detent and exactly one valve open).
    pub fn target(&self) -> Option<Target> {
        self.run.runner.controls().target()
    }

    /// The angle the sleeve is turning to (the operator's last sleeve command) \[deg\].
    pub fn sleeve_goal(&self) -> Option<f64> {
        self.run.runner.sleeve_goal()
    }

    /// The scenario being played, if any.
    pub fn scenario_name(&self) -> Option<&str> {
        self.run.runner.scenario().map(|s| s.name.as_str())
    }

    /// The name of the scenario the history was started from, also after it has ended
    /// (None for a session started by hand).
    pub fn played_scenario_name(&self) -> Option<&str> {
        self.played_scenario().map(|s| s.name.as_str())
    }

    /// The scenario the history was started from, also after it has ended.
    pub fn played_scenario(&self) -> Option<&Scenario> {
        self.run.played()
    }

    /// The move in progress at the time shown: where it goes, when it started, and its
    /// factors so far.
    pub fn current_move(&self) -> Option<Move> {
        match &self.playback.cursor {
            Some(c) => c.runner.current_move(),
            None => self.run.runner.current_move(),
        }
    }

    pub(crate) fn say(&mut self, text: impl Into<String>, error: bool) {
        self.notice = Some(Notice {
            text: text.into(),
            error,
        });
    }

    fn tell(&mut self, r: Result<String, String>) {
        match r {
            Ok(m) => self.say(m, false),
            Err(m) => self.say(m, true),
        }
    }

    /// One frame: applies the queued commands (the one sync point), then advances the
    /// simulation (or the replay) by the frame's wall time times the time scale, within the
    /// compute budget.
    pub fn frame(&mut self, wall_dt: f64) {
        let wall_dt = if wall_dt.is_finite() {
            wall_dt.max(0.0)
        } else {
            0.0
        };
        // After a stall the simulation does not jump, but the meter counts the real time.
        let sim_wall_dt = wall_dt.min(MAX_FRAME_DT);
        let scale = self.playback.time_scale();
        self.playback.last_frame_sim_dt = if sim_wall_dt > 0.0 {
            sim_wall_dt * scale
        } else {
            scale / 60.0
        };
        for c in std::mem::take(&mut self.pending) {
            self.apply(c.clone());
            self.applied.push(c);
        }
        self.lesson_tick();
        self.outputs.tick();
        let step = sim_wall_dt * self.playback.time_scale();
        if self.playback.replaying() && sim_wall_dt > 0.0 {
            // Replay: the stored run served again from its checkpoints, no new simulation.
            let from = self.shown_time();
            let (goal, pause) = self.lesson_goal(from, from + step);
            self.cursor_to(goal);
            self.playback
                .count(self.shown_time() - from, wall_dt, false);
            self.lesson_reached(pause, self.shown_time());
            if self.playback.cursor.is_none() {
                self.playback.playing = false;
                self.say(
                    format!(
                        "the replay reached the present (t = {:.4} s); Play runs the simulation on",
                        self.time()
                    ),
                    false,
                );
            }
        } else if self.playback.playing && sim_wall_dt > 0.0 {
            let t0 = self.time();
            let (goal, pause) = self.lesson_goal(t0, t0 + step);
            let deadline = Instant::now() + self.playback.budget;
            let reached = self.advance(goal, Some(deadline));
            self.playback.lagging = reached + 1e-12 < goal;
            let behind = self.playback.lagging;
            self.playback.count(reached - t0, wall_dt, behind);
            self.lesson_reached(pause, reached);
        }
        self.sync_probes();
    }

    /// Advances towards `goal` \[s\] (within the deadline, if any), sampling the history and
    /// the recording on the way. Returns the time reached.
    fn advance(&mut self, goal: f64, deadline: Option<Instant>) -> f64 {
        // In pieces of at most CHECKPOINT_DT, each followed by a checkpoint, so any instant
        // is re-served from at most that far back.
        let mut r: Result<f64, RunError>;
        loop {
            let from = self.time();
            let piece = goal.min(from + crate::timeline::CHECKPOINT_DT);
            r = self.run.drive(&mut self.outputs, |run, sink| {
                run.advance_to(piece, deadline, sink)
            });
            self.run.maybe_checkpoint();
            let reached = self.time();
            let stalled = reached <= from && piece > from;
            if r.is_err() || reached >= goal || stalled || self.run.runner.finished() {
                break;
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                break;
            }
        }
        if let Err(e) = r {
            self.playback.playing = false;
            self.say(
                format!("the simulation stopped: {e}. Press R to reset to the steady state"),
                true,
            );
        } else if self.run.runner.finished() {
            let msg = format!(
                "scenario `{}` finished",
                self.scenario_name().unwrap_or_default()
            );
            self.run.runner.release_plan();
            self.playback.playing = false;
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
        let Some(t) = self.playback.cursor.as_ref().map(|c| c.time()) else {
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

    fn apply(&mut self, c: Command) {
        let operator = c.changes_the_run();
        if operator && self.refused_in_the_past("the change was") {
            return;
        }
        self.apply_now(c);
        if operator {
            self.run.checkpoint();
        }
    }

    fn apply_now(&mut self, c: Command) {
        match c {
            Command::SetCursor(t) => self.set_cursor(t),
            Command::AddProbe(id) => self.add_probe(&id),
            Command::RemoveProbe(id) => self.remove_probe(&id),
            Command::CursorStep(n) => self.step_cursor(n),
            Command::CursorHome => self.cursor_home(),
            Command::CursorEnd => self.playback.cursor = None,
            Command::ContinueFromHere => self.continue_from_here(),
            Command::PinRun => self.pin_run(),
            Command::PinPaperAB => self.pin_paper_ab(),
            Command::ShowPin(i, on) => {
                if let Some(p) = self.run.pins.pins.get_mut(i) {
                    p.visible = on;
                }
            }
            Command::RemovePin(i) => self.run.pins.remove(i),
            Command::Control(ch) => self.operate(ch),
            Command::StartRecording => {
                if self.outputs.recorder.is_none() {
                    let r = self.outputs.start_recording(&self.run);
                    self.tell(r);
                }
            }
            Command::StopRecording => self.stop_recording(None),
            Command::SavePlots { t0, t1 } => {
                let live = (self.params(), self.controls().damper);
                let r = self.outputs.save_plots(&self.run, live, t0, t1);
                self.tell(r);
            }
            Command::ExportCsv { t0, t1 } => {
                let r = self.outputs.export_csv(&self.run.history, t0, t1);
                self.tell(r);
            }
            Command::SetParams(p) => match p.validate() {
                Ok(()) => self.use_params(*p, "parameters reset to the paper's values".into()),
                Err(e) => self.say(format!("refused: {e}"), true),
            },
            Command::Play => self.playback.playing = true,
            Command::Pause => self.playback.playing = false,
            Command::TogglePlay => self.playback.playing = !self.playback.playing,
            Command::StepFrame | Command::StepMs => {
                self.playback.playing = false;
                let dt = if c == Command::StepMs {
                    STEP_MS
                } else {
                    self.playback.last_frame_sim_dt
                };
                if self.playback.cursor.is_some() {
                    // in the history: the cursor moves on (up to the present)
                    self.cursor_to(self.shown_time() + dt);
                } else {
                    let goal = self.time() + dt;
                    self.advance(goal, None);
                }
            }
            Command::Reset(t) => {
                let damper = self.controls().damper;
                match Simulation::at_rest(self.params().clone(), t, damper, SimConfig::default()) {
                    Ok(sim) => {
                        self.restart(Runner::new(sim, Some(HISTORY_DT)), None);
                        self.say(format!("reset to the steady state at target {t}"), false);
                    }
                    Err(e) => self.say(format!("cannot reset to target {t}: {e}"), true),
                }
            }
            Command::SetTimeScale(i) => {
                self.playback.scale_index = i.min(TIME_SCALES.len() - 1);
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
                let mut p = self.params().clone();
                let name = id.name();
                match p.set_scalar(name, value) {
                    Ok(()) => self.use_params(p, format!("{name} set to {value}")),
                    Err(e) => self.say(format!("refused: {e}"), true),
                }
            }
        }
    }

    /// The operator's change of the controls. While running, the sleeve turns at
    /// [`SLEEVE_RATE_DEG_S`] through the angles in between (the model takes any angle);
    /// paused, it is set at once.
    fn operate(&mut self, ch: hydropos_core::sim::ControlChange) {
        let before = self.controls();
        let commanded = ch.applied_to(before);
        let turning = self.playback.playing
            && commanded.sleeve_deg.is_finite()
            && commanded.sleeve_deg != before.sleeve_deg;
        let r: Result<(), RunError> = if turning {
            let now = Controls {
                sleeve_deg: before.sleeve_deg,
                ..commanded
            };
            self.run.drive(&mut self.outputs, |run, sink| {
                run.operate(now, sink)?;
                run.turn_sleeve(commanded.sleeve_deg, sink)
            })
        } else {
            self.run
                .drive(&mut self.outputs, |run, sink| run.operate(commanded, sink))
        };
        if let Err(e) = r {
            self.say(format!("{e}"), true);
        }
    }

    /// The run continues from the present state with the parameters `p`.
    fn use_params(&mut self, p: Params, msg: String) {
        self.run.set_params(p, &mut self.outputs);
        self.say(msg, false);
    }

    /// Closes the recording in progress (the window is closing).
    pub fn finish_recording(&mut self) {
        self.stop_recording(Some("the window was closed"));
    }

    /// Closes the recording; `why` says what stopped it when it was not the user.
    fn stop_recording(&mut self, why: Option<&str>) {
        if let Some((msg, failed)) = self.outputs.stop_recording(why) {
            self.say(msg, failed);
        }
    }

    /// A new run in place of this one (`played`: the scenario it plays).
    fn restart(&mut self, runner: Runner, played: Option<Scenario>) {
        // A new run starts its own time line: the recording of the old one is closed.
        self.stop_recording(Some("the run was restarted"));
        self.run.restart(runner, played);
        self.playback.cursor = None;
        self.playback.lagging = false;
        self.lesson = Default::default();
        // the start's sample, and the scenario's events at t = 0
        self.advance(self.time(), None);
    }

    /// The quality factors of the latest finished move, or of the move in progress, at the
    /// time shown.
    pub fn latest_factors(&self) -> Option<(Move, bool)> {
        if let Some(m) = self.current_move() {
            return Some((m, false));
        }
        match &self.playback.cursor {
            Some(c) => self
                .run
                .timeline
                .moves_at(&self.run.log, c)
                .last()
                .map(|m| (**m, true)),
            None => self.run.log.moves.last().map(|m| (*m, true)),
        }
    }

    /// Starts `sc` from its beginning (playing).
    pub fn play_scenario(&mut self, sc: &Scenario) -> anyhow::Result<()> {
        let runner = Runner::for_scenario(
            self.params().clone(),
            sc,
            SimConfig::default(),
            Some(HISTORY_DT),
        )?;
        self.restart(runner, Some(sc.clone()));
        self.lesson = crate::lesson::Lesson::of(sc);
        self.playback.playing = true;
        self.say(format!("playing scenario `{}`", sc.name), false);
        Ok(())
    }

    /// Opens at a moment: `sc` played to `t` \[s\] (within its duration) and paused there.
    pub fn start_at(&mut self, sc: &Scenario, t: f64) -> anyhow::Result<()> {
        check_at(sc, t)?;
        self.play_scenario(sc)?;
        self.run_to(t);
        self.playback.playing = false;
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
        if self.run.history.len() < 2 {
            self.say("nothing to pin yet: run the simulation first", true);
            return;
        }
        let source = self.played_scenario_name().unwrap_or("session").to_string();
        let open = self.run.runner.current_move();
        let controls = self.controls();
        let now = self.time();
        let run = &mut self.run;
        let p = run.pins.pin(
            &source,
            run.history.clone(),
            &run.log,
            run.modes.clone(),
            run.runner.params(),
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
            let run = &mut self.run;
            match crate::pins::batch_for_pin(run.runner.params(), file) {
                Ok(b) => {
                    let name = b.name;
                    let p = run.pins.pin(
                        &name,
                        b.history,
                        &b.log,
                        b.modes,
                        run.runner.params(),
                        b.controls,
                        None,
                    );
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
        self.run.log.events.iter().filter(|e| e.t <= t).collect()
    }
}

/// Refuses an `--at` time outside the scenario.
pub fn check_at(sc: &Scenario, t: f64) -> anyhow::Result<()> {
    if !(t.is_finite() && (0.0..=sc.duration).contains(&t)) {
        anyhow::bail!(
            "--at {t}: the time must be a number of seconds within the scenario `{}`'s 0 .. {} s",
            sc.name,
            sc.duration
        );
    }
    Ok(())
}

/// The five quality factors of `m` as (label, value with unit) rows, from
/// [`hydropos_core::analysis::paper::ROWS`]; a factor not defined yet is "— (in progress)"
/// while the move goes on (`done`: it has ended), and says why once it has ended.
pub fn factor_rows(m: &Move, done: bool) -> Vec<(String, String)> {
    hydropos_core::analysis::paper::ROWS
        .iter()
        .map(|r| {
            let v = match m.factor(r) {
                Some(v) => format!("{v:.*} {}", r.decimals, r.unit),
                None => not_defined(m, done).into(),
            };
            (format!("{} {}", r.symbol, r.name), v)
        })
        .collect()
}

/// What a factor that is not defined shows.
pub fn not_defined(m: &Move, done: bool) -> &'static str {
    use hydropos_core::scenario::moves::Outcome;
    match (done, m.outcome) {
        (_, Outcome::NoTravel) if done => "— (never left its start)",
        (false, _) => "— (in progress)",
        _ => "— (did not settle)",
    }
}

//! The run driver: the only code that advances a [`Simulation`].
//!
//! A [`Runner`] takes control changes from a scenario's events and from the operator in time
//! order, samples the run on its grid, follows the positioning moves, finds the model's
//! events, and hands all of it to [`Sink`]s (CSV writer, plotted history, recorder, move and
//! event lists, frame renderer). The window, `simulate`, `render` and the studies each build
//! one runner with their sinks.
//!
//! Why it steps the way it does: the solver's steps are never shortened to a frame's or a
//! sample's time, nor to the run's end. The runner steps freely and *serves* any time
//! inside the piece of trajectory in hand from its dense output; a control change at a time
//! inside that piece cuts it there. So a live run served in frames, a batch run and a
//! rendered run take the same steps and give the same samples, whatever the frame times.

pub mod batch;
pub mod captions;
pub mod events;
pub mod grid;
pub mod sink;

use std::collections::VecDeque;
use std::time::Instant;

use crate::model::controls::Controls;
use crate::model::{CylinderModel, Params};
use crate::scenario::moves::{Move, MoveTracker, FINE_DT};
use crate::scenario::Scenario;
use crate::sim::{SimConfig, SimError, Simulation, Snapshot};

pub use batch::{run_scenario, RunFailure, RunResult};
pub use events::{EventKind, ModelEvent};
pub use grid::GridSampler;
pub use sink::{on_sample, ControlChanged, Fanout, Log, OnSample, Sink, SinkError, Source};

use events::{control_events, friction_event, stop_event, PieceWatch};

/// How fast the operator's sleeve turns while the simulation runs [deg per simulated second]:
/// a quarter turn in 20 ms, so at the window's default 1/20× the turn takes 0.4 s to watch.
pub const SLEEVE_RATE_DEG_S: f64 = 4500.0;
/// Simulated time between two angles of a turning sleeve \[s\].
pub const SLEEVE_STEP_S: f64 = 5e-4;

/// Why a run stopped before its end.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Sink(#[from] SinkError),
}

/// The scenario's control changes still to come, and where the run ends.
#[derive(Debug, Clone, Default)]
struct Plan {
    scenario: Option<Scenario>,
    next: usize,
}

impl Plan {
    fn end(&self) -> Option<f64> {
        self.scenario.as_ref().map(|s| s.duration)
    }
    fn next_time(&self) -> f64 {
        self.scenario
            .as_ref()
            .and_then(|s| s.events.get(self.next))
            .map_or(f64::INFINITY, |e| e.t)
    }
}

/// A sleeve the operator is turning: from `from` to `goal` at [`SLEEVE_RATE_DEG_S`], one
/// angle every [`SLEEVE_STEP_S`] of simulated time from `t0` on.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SleeveTurn {
    from: f64,
    goal: f64,
    t0: f64,
    k: u64,
}

impl SleeveTurn {
    fn next_time(&self) -> f64 {
        self.t0 + (self.k + 1) as f64 * SLEEVE_STEP_S
    }
    fn next_angle(&self) -> f64 {
        let left = self.goal - self.from;
        let turned = SLEEVE_RATE_DEG_S * SLEEVE_STEP_S * (self.k + 1) as f64;
        if turned >= left.abs() - 1e-9 {
            self.goal
        } else {
            self.from + turned * left.signum()
        }
    }
}

/// A run in progress. `Clone` gives an exact checkpoint: a clone advanced to the same times
/// with the same control changes emits the same samples and events.
#[derive(Debug, Clone)]
pub struct Runner {
    sim: Simulation,
    /// Time up to which everything has been handed to the sinks [s] (≤ the simulation's time).
    served: f64,
    started: bool,
    plan: Plan,
    turn: Option<SleeveTurn>,
    sampler: Option<GridSampler>,
    tracker: MoveTracker,
    watch: PieceWatch,
    /// Events found in the piece in hand that lie after `served`.
    pending: VecDeque<ModelEvent>,
}

impl Runner {
    /// A free run from the simulation's present (the window), sampled every `sample_dt`.
    pub fn new(sim: Simulation, sample_dt: Option<f64>) -> Self {
        let t = sim.time();
        Self {
            served: t,
            started: false,
            plan: Plan::default(),
            turn: None,
            sampler: sample_dt.map(|dt| GridSampler::from_time(dt, t)),
            tracker: MoveTracker::new(sim.controls().target(), GridSampler::from_time(FINE_DT, t)),
            watch: PieceWatch::new(sim.params()),
            pending: VecDeque::new(),
            sim,
        }
    }

    /// A scenario from its start, sampled every `sample_dt` from 0 to its duration (both
    /// included).
    pub fn for_scenario(
        params: Params,
        scenario: &Scenario,
        config: SimConfig,
        sample_dt: Option<f64>,
    ) -> Result<Self, SimError> {
        let sim = Simulation::at_rest(params, scenario.start, scenario.damper, config)?;
        let mut r = Self::new(sim, None);
        r.sampler = sample_dt.map(|dt| GridSampler::new(dt, scenario.duration));
        r.tracker = MoveTracker::new(
            r.sim.controls().target(),
            GridSampler::new(FINE_DT, scenario.duration),
        );
        r.plan = Plan {
            scenario: Some(scenario.clone()),
            next: 0,
        };
        Ok(r)
    }

    /// The time served to the sinks: what the run shows as "now" \[s\].
    pub fn time(&self) -> f64 {
        self.served
    }
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }
    pub fn params(&self) -> &Params {
        self.sim.params()
    }
    pub fn model(&self) -> &CylinderModel {
        self.sim.model()
    }
    /// The controls now (a change lands at the served time, so these are the simulation's).
    pub fn controls(&self) -> &Controls {
        self.sim.controls()
    }
    /// The scenario being played, if any.
    pub fn scenario(&self) -> Option<&Scenario> {
        self.plan.scenario.as_ref()
    }
    /// Whether a scenario is being played and has reached its end with every event applied.
    pub fn finished(&self) -> bool {
        match &self.plan.scenario {
            Some(s) => self.next_change() == f64::INFINITY && self.served >= s.duration,
            None => false,
        }
    }
    /// The sleeve angle a turn in progress is heading for \[deg\].
    pub fn sleeve_goal(&self) -> Option<f64> {
        self.turn.map(|t| t.goal)
    }
    /// The move in progress with its factors so far.
    pub fn current_move(&self) -> Option<Move> {
        self.tracker.current(self.sim.params())
    }

    /// The state at the served time.
    pub fn snapshot(&self) -> Snapshot {
        match self.sim.last_piece() {
            Some(v) if self.served < self.sim.time() => Snapshot::new(
                self.sim.model(),
                self.served,
                v.state_at(self.served),
                *v.controls,
                v.friction,
            ),
            _ => self.sim.snapshot(),
        }
    }

    fn next_change(&self) -> f64 {
        let turn = self.turn.map_or(f64::INFINITY, |t| t.next_time());
        self.plan.next_time().min(turn)
    }

    /// The first sample (the state at the start).
    fn start(&mut self, sink: &mut dyn Sink) -> Result<(), RunError> {
        if self.started {
            return Ok(());
        }
        self.started = true;
        let mut err = None;
        if let Some(s) = self.sampler.as_mut() {
            let snap = self.sim.snapshot();
            s.at_start(self.served, &snap.state, &mut |t, _| {
                err = sink.sample(&Snapshot { t, ..snap }).err();
            });
        }
        err.map_or(Ok(()), |e| Err(e.into()))
    }

    /// Advances to `goal` (a scenario's run stops at its duration), applying the planned
    /// control changes on the way; with a `deadline`, stops when it has passed. Returns the
    /// time reached.
    pub fn advance_to(
        &mut self,
        goal: f64,
        deadline: Option<Instant>,
        sink: &mut dyn Sink,
    ) -> Result<f64, RunError> {
        // A scenario's events at the start come first: its first sample shows their controls.
        if !self.started {
            self.apply_due(sink)?;
        }
        self.start(sink)?;
        let goal = self.plan.end().map_or(goal, |e| goal.min(e));
        loop {
            self.apply_due(sink)?;
            let next = self.next_change();
            let hi = goal.min(next).min(self.sim.time());
            if hi > self.served {
                self.serve(hi, sink)?;
            }
            if self.served >= goal {
                // Changes due at the goal itself (a scenario's event at its duration) are
                // applied now: a run served to its end gets no later call that would.
                self.apply_due(sink)?;
                break;
            }
            if next <= self.served {
                continue;
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                break;
            }
            // Not even a scenario's end shortens a step: a run served to its end and one
            // served on past it take the same steps.
            if !self.step(f64::INFINITY)? {
                break;
            }
        }
        Ok(self.served)
    }

    /// One piece of trajectory, and the events inside it.
    fn step(&mut self, limit: f64) -> Result<bool, RunError> {
        if !self.sim.step_piece(limit)? {
            return Ok(false);
        }
        let mut found = Vec::new();
        if let Some(v) = self.sim.last_piece() {
            self.watch.detect(&v, &mut found);
        }
        self.friction_events(&mut found);
        found.sort_by(|a, b| a.t.total_cmp(&b.t));
        self.pending.extend(found);
        Ok(true)
    }

    fn friction_events(&mut self, out: &mut Vec<ModelEvent>) {
        let target = self
            .sim
            .controls()
            .target()
            .map(|t| (t.number(), t.position(self.sim.params())));
        for s in self.sim.take_switches() {
            out.extend(friction_event(&s, target));
        }
        let y_max = self.sim.params().y_max;
        for s in self.sim.take_stop_switches() {
            out.extend(stop_event(&s, y_max));
        }
    }

    /// Hands the sinks everything up to `hi` from the piece in hand.
    fn serve(&mut self, hi: f64, sink: &mut dyn Sink) -> Result<(), RunError> {
        let Some(view) = self.sim.last_piece() else {
            self.served = hi;
            return Ok(());
        };
        let model = self.sim.model();
        let pending = &mut self.pending;
        let mut err = None;
        if let Some(s) = self.sampler.as_mut() {
            s.feed_until(&view, hi, &mut |t, x| {
                if err.is_some() {
                    return;
                }
                while pending.front().is_some_and(|e| e.t <= t) {
                    if let Some(e) = pending.pop_front() {
                        sink.model_event(&e);
                    }
                }
                let snap =
                    Snapshot::with_sleeve(model, view.sleeve, t, *x, *view.controls, view.friction);
                err = sink.sample(&snap).err();
            });
        }
        self.tracker.feed_until(&view, hi);
        while pending.front().is_some_and(|e| e.t <= hi) {
            if let Some(e) = pending.pop_front() {
                sink.model_event(&e);
            }
        }
        self.served = hi;
        err.map_or(Ok(()), |e| Err(e.into()))
    }

    /// Applies the planned changes that are due at the served time.
    fn apply_due(&mut self, sink: &mut dyn Sink) -> Result<(), RunError> {
        loop {
            let due_event = self.plan.next_time() <= self.served;
            let due_turn = self.turn.is_some_and(|t| t.next_time() <= self.served);
            if due_event {
                let Some(e) = self
                    .plan
                    .scenario
                    .as_ref()
                    .and_then(|s| s.events.get(self.plan.next))
                    .copied()
                else {
                    break;
                };
                self.plan.next += 1;
                let after = e.applied_to(*self.sim.controls());
                self.apply(after, Source::Scenario, sink)?;
            } else if due_turn {
                let Some(mut turn) = self.turn else { break };
                let angle = turn.next_angle();
                turn.k += 1;
                self.turn = (angle != turn.goal).then_some(turn);
                let after = Controls {
                    sleeve_deg: angle,
                    ..*self.sim.controls()
                };
                self.apply(after, Source::SleeveTurn, sink)?;
                if angle == turn.goal {
                    let t = self.served;
                    sink.model_event(
                        &ModelEvent::new(
                            t,
                            EventKind::Sleeve,
                            format!("the sleeve is at {angle}°"),
                        )
                        .with(events::Detail::Sleeve {
                            deg: angle,
                            turning: false,
                        }),
                    );
                }
            } else {
                break;
            }
        }
        Ok(())
    }

    /// A change of the controls now, at the served time: the piece in hand is cut here, the
    /// sinks are told, and the commanded target's move is closed or opened.
    fn apply(
        &mut self,
        after: Controls,
        source: Source,
        sink: &mut dyn Sink,
    ) -> Result<(), RunError> {
        let before = *self.sim.controls();
        if after == before {
            return Ok(());
        }
        let t = self.served;
        self.sim.cut_at(t);
        self.pending.clear();
        self.sim.set_controls(after)?;
        sink.control_changed(&ControlChanged {
            t,
            before,
            after,
            source,
        });
        let mut evs = Vec::new();
        if source != Source::SleeveTurn {
            control_events(t, self.sim.state().z, &before, &after, &mut evs);
        }
        self.friction_events(&mut evs);
        let now = after.target();
        if now != self.tracker.commanded() {
            let z = self.sim.state().z;
            if let Some(m) = self.tracker.controls_changed(now, t, z, self.sim.params()) {
                sink.move_ended(&m);
                evs.push(move_end_event(&m));
            }
            if let Some(to) = now {
                let from = self
                    .tracker
                    .current(self.sim.params())
                    .and_then(|m| m.from)
                    .map_or("no target".to_string(), |f| format!("target {f}"));
                evs.push(
                    ModelEvent::new(
                        t,
                        EventKind::MoveStart,
                        format!(
                            "move from {from} to target {to} starts at z = {:.3} mm",
                            z * 1e3
                        ),
                    )
                    .with(events::Detail::MoveStart {
                        from: self.tracker.current(self.sim.params()).and_then(|m| m.from),
                        to: to.number(),
                        z,
                    }),
                );
            }
        }
        for e in &evs {
            sink.model_event(e);
        }
        Ok(())
    }

    /// The operator changes the controls now (taking over from a scenario: its remaining
    /// events are dropped and the run no longer ends at its duration).
    pub fn operate(&mut self, after: Controls, sink: &mut dyn Sink) -> Result<(), RunError> {
        self.start(sink)?;
        self.release_plan();
        self.turn = None;
        self.apply(after, Source::Operator, sink)
    }

    /// The operator turns the sleeve to `goal` \[deg\] at [`SLEEVE_RATE_DEG_S`] through the
    /// angles in between, as the simulation runs.
    pub fn turn_sleeve(&mut self, goal: f64, sink: &mut dyn Sink) -> Result<(), RunError> {
        self.start(sink)?;
        self.release_plan();
        if !goal.is_finite() {
            return Err(SimError::BadControl(format!(
                "sleeve angle {goal} deg must be a finite number"
            ))
            .into());
        }
        let from = self.sim.controls().sleeve_deg;
        self.turn = None;
        if goal == from {
            return Ok(());
        }
        let target = Controls {
            sleeve_deg: goal,
            ..*self.sim.controls()
        }
        .target()
        .map_or(String::new(), |t| format!(" (target {t})"));
        sink.model_event(
            &ModelEvent::new(
                self.served,
                EventKind::Sleeve,
                format!("the operator turns the sleeve from {from}° to {goal}°{target}"),
            )
            .with(events::Detail::Sleeve {
                deg: goal,
                turning: true,
            }),
        );
        self.turn = Some(SleeveTurn {
            from,
            goal,
            t0: self.served,
            k: 0,
        });
        Ok(())
    }

    /// The run continues past a scenario's end under the operator's control.
    pub fn release_plan(&mut self) {
        if self.plan.scenario.take().is_some() {
            self.plan.next = 0;
            if let Some(s) = self.sampler.as_mut() {
                *s = GridSampler::from_time(s.dt(), self.served + 0.5 * s.dt());
            }
            self.tracker.open_ended(self.served);
        }
    }

    /// New parameters from the served time on (the state carries over), told to `sink`.
    pub fn set_params(&mut self, params: Params, sink: &mut dyn Sink) {
        let before = self.sim.params().clone();
        self.sim.cut_at(self.served);
        self.pending.clear();
        let snap = self.snapshot();
        let config = self.sim.config();
        self.sim = Simulation::from_state(
            CylinderModel::new(params),
            snap.state,
            snap.controls,
            self.served,
            config,
        );
        self.watch = PieceWatch::new(self.sim.params());
        sink.params_changed(self.served, &before, self.sim.params());
    }

    /// Ends the run at the served time: the move in progress is closed (its factors go to
    /// the sinks).
    pub fn finish(&mut self, sink: &mut dyn Sink) {
        let t = self.served;
        let z = self.snapshot().state.z;
        if let Some(m) = self.tracker.finish(t, z, self.sim.params()) {
            sink.move_ended(&m);
            sink.model_event(&move_end_event(&m));
        }
    }
}

/// "move 3 → 1 ends: …" with its factors.
fn move_end_event(m: &Move) -> ModelEvent {
    let from = m
        .from
        .map_or("no target".to_string(), |f| format!("target {f}"));
    ModelEvent::new(
        m.t_end,
        EventKind::MoveEnd,
        format!(
            "move from {from} to target {} ends at z = {:.3} mm: {}",
            m.to,
            m.z_end * 1e3,
            m.factors_text(", ")
        ),
    )
    .with(events::Detail::MoveEnd(*m))
}

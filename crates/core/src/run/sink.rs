//! What a run emits, and the outputs that take it: every output (CSV, plotted history,
//! recorder, move list, frames) is a [`Sink`] fed by the one run driver.

use std::path::PathBuf;

use crate::model::controls::Controls;
use crate::model::Params;
use crate::scenario::moves::Move;
use crate::sim::Snapshot;

use super::events::ModelEvent;

/// Who changed the controls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Source {
    /// An event of the scenario being played.
    Scenario,
    /// The operator (the window's controls).
    Operator,
    /// One step of a sleeve the operator is turning (the turn itself is one operator action).
    SleeveTurn,
}

impl Source {
    pub fn name(self) -> &'static str {
        match self {
            Source::Scenario => "scenario",
            Source::Operator => "operator",
            Source::SleeveTurn => "operator (the sleeve turns)",
        }
    }
}

/// A change of the controls at time `t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlChanged {
    pub t: f64,
    pub before: Controls,
    pub after: Controls,
    pub source: Source,
}

/// A sink that cannot take more: the run stops and says why.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    #[error("writing `{}` failed: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}", crate::interrupt::INTERRUPTED)]
    Interrupted,
}

/// An output of a run. Everything arrives in time order; each method has a default that
/// ignores it, so a sink implements only what it takes.
pub trait Sink {
    /// A sample on the run's grid.
    fn sample(&mut self, _s: &Snapshot) -> Result<(), SinkError> {
        Ok(())
    }
    /// The controls changed (before the samples that follow it).
    fn control_changed(&mut self, _c: &ControlChanged) {}
    /// Something happened in the model (located by the solver).
    fn model_event(&mut self, _e: &ModelEvent) {}
    /// A positioning move ended, with its quality factors.
    fn move_ended(&mut self, _m: &Move) {}
    /// The parameter set changed at `t` \[s\] (the window's panel): `after` is in force from
    /// `t` on, the state carries over.
    fn params_changed(&mut self, _t: f64, _before: &Params, _after: &Params) {}
    /// The run went back to `t` \[s\] and goes on from there (the window's branch): what it
    /// emitted after `t`, up to `discarded_to`, is no longer the run's.
    fn branch(&mut self, _t: f64, _discarded_to: f64) {}
}

/// A sink made of a closure over the samples (see [`on_sample`]).
pub struct OnSample<F>(pub F);

/// A sink that calls `f` with every sample.
pub fn on_sample<F: FnMut(&Snapshot) -> Result<(), SinkError>>(f: F) -> OnSample<F> {
    OnSample(f)
}

impl<F: FnMut(&Snapshot) -> Result<(), SinkError>> Sink for OnSample<F> {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        (self.0)(s)
    }
}

/// Keeps what a run emits that is small: its events and its moves.
#[derive(Debug, Clone, Default)]
pub struct Log {
    pub events: Vec<ModelEvent>,
    pub moves: Vec<Move>,
    pub changes: Vec<ControlChanged>,
}

impl Sink for Log {
    fn control_changed(&mut self, c: &ControlChanged) {
        self.changes.push(*c);
    }
    fn model_event(&mut self, e: &ModelEvent) {
        self.events.push(e.clone());
    }
    fn move_ended(&mut self, m: &Move) {
        self.moves.push(*m);
    }
}

/// Several sinks fed as one, in order.
pub struct Fanout<'a, 'b>(pub &'a mut [&'b mut dyn Sink]);

impl Sink for Fanout<'_, '_> {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        for k in self.0.iter_mut() {
            k.sample(s)?;
        }
        Ok(())
    }
    fn control_changed(&mut self, c: &ControlChanged) {
        for k in self.0.iter_mut() {
            k.control_changed(c);
        }
    }
    fn model_event(&mut self, e: &ModelEvent) {
        for k in self.0.iter_mut() {
            k.model_event(e);
        }
    }
    fn move_ended(&mut self, m: &Move) {
        for k in self.0.iter_mut() {
            k.move_ended(m);
        }
    }
    fn params_changed(&mut self, t: f64, before: &Params, after: &Params) {
        for k in self.0.iter_mut() {
            k.params_changed(t, before, after);
        }
    }
    fn branch(&mut self, t: f64, discarded_to: f64) {
        for k in self.0.iter_mut() {
            k.branch(t, discarded_to);
        }
    }
}

impl<T: Sink + ?Sized> Sink for Option<&mut T> {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        match self {
            Some(k) => k.sample(s),
            None => Ok(()),
        }
    }
    fn control_changed(&mut self, c: &ControlChanged) {
        if let Some(k) = self {
            k.control_changed(c);
        }
    }
    fn model_event(&mut self, e: &ModelEvent) {
        if let Some(k) = self {
            k.model_event(e);
        }
    }
    fn move_ended(&mut self, m: &Move) {
        if let Some(k) = self {
            k.move_ended(m);
        }
    }
    fn params_changed(&mut self, t: f64, before: &Params, after: &Params) {
        if let Some(k) = self {
            k.params_changed(t, before, after);
        }
    }
    fn branch(&mut self, t: f64, discarded_to: f64) {
        if let Some(k) = self {
            k.branch(t, discarded_to);
        }
    }
}

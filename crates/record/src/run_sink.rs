//! The recorder as a sink of the run driver.

use hydropos_core::model::Params;
use hydropos_core::run::{ControlChanged, ModelEvent, Sink, SinkError, Source};
use hydropos_core::scenario::moves::Move;
use hydropos_core::sim::Snapshot;

use super::Recorder;

/// The entity the model's events are logged to (text entries).
pub const EVENTS_LOG: &str = "events/log";

/// The model's events as one series of points on the piston's z \[mm\] (in the z pane: each
/// marker sits on the curve where the event happened; its text is in [`EVENTS_LOG`]).
pub const EVENT_MARKERS: &str = "events/markers";

impl Sink for Recorder {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        // The recorder never stops a run: a failing file is reported when it finishes.
        Recorder::sample(self, s);
        Ok(())
    }

    fn control_changed(&mut self, c: &ControlChanged) {
        // A turning sleeve is one operator action (its event says so); its steps are in the
        // controls/sleeve_deg series.
        if c.source != Source::SleeveTurn {
            self.control_change(c.t, &c.before, &c.after, c.source.name());
        }
    }

    fn model_event(&mut self, e: &ModelEvent) {
        self.pending.texts.push((
            e.t,
            EVENTS_LOG.into(),
            format!("{}: {}", e.kind.name(), e.text),
        ));
        // at the last sample's z: within one sample step of the event
        self.pending
            .markers
            .push((e.t, hydropos_core::units::MM.from_si(self.last_z)));
    }

    fn move_ended(&mut self, m: &Move) {
        Recorder::move_ended(self, m);
    }

    fn params_changed(&mut self, t: f64, before: &Params, after: &Params) {
        Recorder::params_changed(self, t, before, after);
    }

    fn branch(&mut self, t: f64, discarded_to: f64) {
        Recorder::branch(self, t, discarded_to);
    }
}

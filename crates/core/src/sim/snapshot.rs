//! The snapshot of the simulation that every reader (renderer, plots, recorder) uses.

use crate::model::controls::Controls;
use crate::model::geometry::{SleeveAt, Target};
use crate::model::piston::Friction;
use crate::model::state::State;
use crate::model::system::{CylinderModel, Flows};

/// Everything a reader needs at one instant, in SI units. Readers never reach back into the
/// simulation; they get a copy of this.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapshot {
    /// Simulated time \[s\].
    pub t: f64,
    pub state: State,
    pub controls: Controls,
    pub friction: Friction,
    /// The commanded target, if the controls select one.
    pub target: Option<Target>,
    pub flows: Flows,
}

impl Snapshot {
    pub fn new(
        model: &CylinderModel,
        t: f64,
        state: State,
        controls: Controls,
        friction: Friction,
    ) -> Self {
        let at = model.sleeve.at(controls.sleeve_deg);
        Self::with_sleeve(model, &at, t, state, controls, friction)
    }

    /// [`Self::new`] with the sleeve at the controls' angle found already (the run driver
    /// keeps it from sample to sample).
    pub fn with_sleeve(
        model: &CylinderModel,
        at: &SleeveAt,
        t: f64,
        state: State,
        controls: Controls,
        friction: Friction,
    ) -> Self {
        let flows = model.flows_with_sleeve(&state, &controls, at);
        Self {
            t,
            state,
            controls,
            friction,
            target: controls.target(),
            flows,
        }
    }

    /// p1 − p2 \[Pa\].
    pub fn dp(&self) -> f64 {
        self.state.p1 - self.state.p2
    }
}

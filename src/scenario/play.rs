//! Playing a scenario live: advance a [`Simulation`] to any time, applying the scenario's
//! events on the way. Used by the renderer's frame loop and the interactive program.

use crate::sim::{SimError, Simulation, StepView};

use super::Scenario;

/// A scenario being played on a simulation.
#[derive(Debug, Clone)]
pub struct Player {
    pub scenario: Scenario,
    next: usize,
}

impl Player {
    /// Plays `scenario`; events at or before the simulation's time are applied on the first
    /// call to [`Player::advance_to`].
    pub fn new(scenario: Scenario) -> Self {
        Self { scenario, next: 0 }
    }

    /// The simulation at rest at the scenario's start.
    pub fn start(
        &self,
        params: crate::model::Params,
        config: crate::sim::SimConfig,
    ) -> Result<Simulation, SimError> {
        Simulation::at_rest(params, self.scenario.start, self.scenario.damper, config)
    }

    /// The next event not yet applied.
    pub fn next_event(&self) -> Option<&super::Event> {
        self.scenario.events.get(self.next)
    }

    /// Marks the next event as applied and returns it.
    pub fn pop_event(&mut self) -> Option<super::Event> {
        let e = self.scenario.events.get(self.next).copied();
        if e.is_some() {
            self.next += 1;
        }
        e
    }

    /// Whether every event has been applied and the duration reached at `t`.
    pub fn finished(&self, t: f64) -> bool {
        self.next >= self.scenario.events.len() && t >= self.scenario.duration
    }

    /// Advances to `t` (clamped to the duration), applying each event at its time.
    pub fn advance_to(
        &mut self,
        sim: &mut Simulation,
        t: f64,
        observer: &mut dyn FnMut(&StepView),
    ) -> Result<(), SimError> {
        let t = t.min(self.scenario.duration);
        while let Some(e) = self.scenario.events.get(self.next) {
            if e.t > t {
                break;
            }
            if e.t > sim.time() {
                sim.advance_to(e.t, observer)?;
            }
            sim.set_controls(e.applied_to(*sim.controls()))?;
            self.next += 1;
        }
        if t > sim.time() {
            sim.advance_to(t, observer)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;
    use crate::scenario::builtin;
    use crate::sim::SimConfig;

    #[test]
    fn events_are_applied_at_their_times() {
        let sc = builtin("two_moves.toml").unwrap();
        let mut pl = Player::new(sc);
        let mut sim = pl
            .start(Params::paper().unwrap(), SimConfig::default())
            .unwrap();
        assert!(sim.controls().valve_2);
        pl.advance_to(&mut sim, 0.1, &mut |_| {}).unwrap();
        assert!(sim.controls().valve_1 && !sim.controls().valve_2);
        assert!(sim.state().z < 0.01);
        pl.advance_to(&mut sim, 0.31, &mut |_| {}).unwrap();
        assert!(sim.controls().valve_2);
        pl.advance_to(&mut sim, 5.0, &mut |_| {}).unwrap();
        assert!((sim.time() - 0.6).abs() < 1e-12);
        assert!(pl.finished(sim.time()));
    }
}

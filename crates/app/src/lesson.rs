//! A scenario as a guided lesson in the window: the caption line at the time shown (the
//! model's events as teaching sentences, [`hydropos_core::run::captions`], replaced from their time
//! on by the scenario's own captions) and the scenario's pauses, which stop the playback at
//! their exact time (Space plays on). Batch runs know nothing of pauses.

use hydropos_core::scenario::{Cue, Scenario};

/// The lesson of the scenario being played.
#[derive(Debug, Clone, Default)]
pub struct Lesson {
    /// The scenario's captions and pauses, in time order.
    pub cues: Vec<Cue>,
    /// The run left the scenario's plan at this time (it finished, or the operator took
    /// over): the cues after it no longer apply.
    pub(crate) released_at: Option<f64>,
    /// A pause at this time does not stop the playback again: it stopped it already, or
    /// the playback was resumed there.
    pub(crate) passed: Option<f64>,
    /// Whether the core was playing at the last frame (a resume is seen as a change).
    pub(crate) was_playing: bool,
}

impl Lesson {
    /// The lesson of `sc`, about to play from its start (so a pause at t = 0 holds it).
    pub fn of(sc: &Scenario) -> Self {
        Self {
            cues: sc.cues.clone(),
            was_playing: true,
            ..Self::default()
        }
    }

    /// The cues that still apply (up to the time the run left the scenario).
    pub fn active(&self) -> &[Cue] {
        let n = match self.released_at {
            Some(t) => self.cues.partition_point(|c| c.t <= t),
            None => self.cues.len(),
        };
        &self.cues[..n]
    }

    /// The first pause that playing from `from` to `goal` [s] meets: from < T ≤ goal, or T
    /// = from when the playback did not start or resume there.
    pub(crate) fn pause_in(&self, from: f64, goal: f64) -> Option<f64> {
        self.active()
            .iter()
            .filter(|c| c.pause)
            .map(|c| c.t)
            .find(|&t| (from < t && t <= goal) || (t == from && self.passed != Some(t)))
    }
}

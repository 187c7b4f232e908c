//! The modes at a row of instants of one run, each followed by continuity ([`Tracker`]).
//!
//! The run is the run driver's ([`Runner`]): it is advanced to each instant in turn and
//! linearised at its snapshot there, the state after the events at that instant (as
//! `bondgraph --at`), so the modes along a run are those of the very run `simulate` prints.

use super::{modes_at, ModesAt, ModesError, Tracker};
use crate::run::{Log, Runner};

/// The modes at one instant with each mode's track id (in the order of `at.modes`).
#[derive(Debug, Clone, PartialEq)]
pub struct Tracked {
    pub at: ModesAt,
    pub tracks: Vec<usize>,
}

/// The instants from `from` to `to` (both included, to within a billionth of a step) every
/// `every` seconds: `from + k·every`, so that no rounding accumulates.
pub fn instants(from: f64, to: f64, every: f64) -> Vec<f64> {
    let n = ((to - from) / every + 1e-9).floor().max(0.0) as usize;
    (0..=n).map(|k| (from + k as f64 * every).min(to)).collect()
}

/// The modes of `runner`'s run at each of `times` (non-decreasing, from the runner's present
/// on), tracked from one to the next.
pub fn along(runner: &mut Runner, times: &[f64]) -> Result<Vec<Tracked>, ModesError> {
    let mut tracker = Tracker::new();
    let mut out = Vec::with_capacity(times.len());
    // no sink: only the state at each instant is read
    let mut none: Option<&mut Log> = None;
    for &t in times {
        runner.advance_to(t, None, &mut none)?;
        let at = modes_at(runner.model(), &runner.snapshot())?;
        let tracks = tracker.assign(&at.modes);
        out.push(Tracked { at, tracks });
    }
    Ok(out)
}

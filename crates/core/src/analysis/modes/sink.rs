//! The modes along a run as the run is made: a [`Sink`] of the run driver that linearises
//! the run every [`ModesAlong::every`] seconds of simulated time and tracks the modes from
//! one instant to the next (issue 22: the window's strip of the poles over the run, the
//! recording's mode series).
//!
//! It is fed by the one run driver like every other output, so the modes along a run are
//! those of the very samples the plots and the recording show; a branch cuts it back
//! ([`ModesAlong::truncate_after`]) and the tracks go on from the state they had there.

use super::{modes_at, ModesAt, Tracker};
use crate::model::{CylinderModel, Params};
use crate::run::{Sink, SinkError};
use crate::sim::Snapshot;

/// The interval between linearisations the window and the recording use \[s\]: the chamber
/// modes' frequencies change over millimetres of travel (tens of milliseconds), so 1 ms
/// draws them as smooth curves at a fraction of the cost of every sample.
pub const EVERY_S: f64 = 1e-3;

/// One linearisation of the run.
#[derive(Debug, Clone)]
pub struct Point {
    pub at: ModesAt,
    /// Each mode's track id (in the order of `at.modes`).
    pub tracks: Vec<usize>,
    /// The tracker after this point, so that a branch here goes on with the same ids.
    tracker: Tracker,
}

/// The tracked modes along a run, a sink of the run driver.
#[derive(Debug, Clone)]
pub struct ModesAlong {
    model: CylinderModel,
    every: f64,
    /// The next instant to linearise at \[s\].
    next: f64,
    tracker: Tracker,
    points: Vec<Point>,
    /// Whether points before the last were let go ([`ModesAlong::forget_logged`]).
    forgot: bool,
    /// The first instant whose modes could not be found, and why (kept, not fatal: the
    /// run and its other outputs go on).
    pub failed: Option<(f64, String)>,
}

impl ModesAlong {
    /// Linearises every `every` seconds (from the first sample on) with `model`'s parameters.
    pub fn new(model: CylinderModel, every: f64) -> Self {
        Self {
            model,
            every: if every.is_finite() && every > 0.0 {
                every
            } else {
                EVERY_S
            },
            next: f64::NEG_INFINITY,
            tracker: Tracker::new(),
            points: Vec::new(),
            forgot: false,
            failed: None,
        }
    }

    /// The interval between linearisations \[s\].
    pub fn every(&self) -> f64 {
        self.every
    }

    /// The linearisations so far, in time order.
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// The run's model from now on (a new run or a branch with other parameters).
    pub fn follow(&mut self, model: &CylinderModel) {
        if model.params != self.model.params {
            self.model = model.clone();
        }
    }

    /// A new run: nothing linearised yet.
    pub fn clear(&mut self) {
        self.points.clear();
        self.forgot = false;
        self.tracker = Tracker::new();
        self.next = f64::NEG_INFINITY;
        self.failed = None;
    }

    /// Keeps the points at or before `t` \[s\] (a branch discards the rest); the tracks go on
    /// from the last point kept.
    pub fn truncate_after(&mut self, t: f64) {
        let keep = self.points.partition_point(|p| p.at.t <= t);
        self.points.truncate(keep);
        match self.points.last() {
            Some(p) => {
                self.tracker = p.tracker.clone();
                self.next = p.at.t + self.every;
            }
            // the points to restore from were let go: the tracks go on from their newest
            // state, so the ids stay those of the run so far
            None if self.forgot => self.next = f64::NEG_INFINITY,
            None => {
                self.tracker = Tracker::new();
                self.next = f64::NEG_INFINITY;
            }
        }
        if self.failed.as_ref().is_some_and(|(tf, _)| *tf > t) {
            self.failed = None;
        }
    }
}

impl ModesAlong {
    /// Lets go of every point but the last, for an output that has written them (the
    /// recorder): its memory then stays bounded however long the run (issue 23). A later
    /// [`ModesAlong::truncate_after`] before the last point keeps the tracker's newest state
    /// rather than restoring an older one.
    pub fn forget_logged(&mut self) {
        let n = self.points.len();
        if n > 1 {
            self.points.drain(..n - 1);
            self.forgot = true;
        }
    }
}

impl Sink for ModesAlong {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        // a billionth of the interval: samples on the grid k·every count as on it
        if s.t < self.next - 1e-9 * self.every {
            return Ok(());
        }
        match modes_at(&self.model, s) {
            Ok(at) => {
                let tracks = self.tracker.assign(&at.modes);
                self.points.push(Point {
                    at,
                    tracks,
                    tracker: self.tracker.clone(),
                });
            }
            Err(e) => {
                if self.failed.is_none() {
                    self.failed = Some((s.t, e.to_string()));
                }
            }
        }
        // the next instant on the grid k·every after this sample
        self.next = ((s.t / self.every + 1e-9).floor() + 1.0) * self.every;
        Ok(())
    }

    fn params_changed(&mut self, _t: f64, _before: &Params, after: &Params) {
        self.model = CylinderModel::new(after.clone());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{Log, Runner};
    use crate::sim::SimConfig;

    fn runner() -> Runner {
        let sc = crate::scenario::builtin("paper_no_damper.toml").unwrap();
        Runner::for_scenario(
            Params::paper().unwrap(),
            &sc,
            SimConfig::default(),
            Some(1e-4),
        )
        .unwrap()
    }

    /// The sink's modes at its instants are those `modes_at` finds at the same instants of
    /// the same run, and a branch cut-back goes on with the same track ids as an uncut run.
    #[test]
    fn the_sink_linearises_on_its_grid_and_a_cut_back_continues_the_tracks() {
        let mut r = runner();
        let mut sink = ModesAlong::new(r.model().clone(), 1e-3);
        r.advance_to(0.02, None, &mut sink).unwrap();
        let ts: Vec<f64> = sink.points().iter().map(|p| p.at.t).collect();
        assert_eq!(ts.len(), 21, "{ts:?}");
        for (k, t) in ts.iter().enumerate() {
            assert!((t - k as f64 * 1e-3).abs() < 1e-9, "{t} at {k}");
        }
        let mut whole = sink.clone();
        let mut r2 = r.clone();
        r2.advance_to(0.03, None, &mut whole).unwrap();
        // the same as an independent linearisation at 10 ms
        let mut again = runner();
        let mut none = Log::default();
        again.advance_to(0.01, None, &mut none).unwrap();
        let direct = modes_at(again.model(), &again.snapshot()).unwrap();
        assert_eq!(sink.points()[10].at, direct);
        // cut back to 10 ms and run on: the same points and ids as the uncut run
        sink.truncate_after(0.0105);
        assert_eq!(sink.points().len(), 11);
        let mut r3 = runner();
        r3.advance_to(0.0105, None, &mut none).unwrap();
        r3.advance_to(0.03, None, &mut sink).unwrap();
        assert_eq!(sink.points().len(), whole.points().len());
        for (a, b) in sink.points().iter().zip(whole.points()) {
            assert_eq!(a.tracks, b.tracks, "at {}", a.at.t);
        }
    }

    /// A sink that lets go of what was written keeps one point, finds the same modes and
    /// ids as one that keeps all, and a cut back before that point goes on with the ids.
    #[test]
    fn forgetting_the_logged_points_keeps_the_modes_and_their_ids() {
        let mut r = runner();
        let (mut all, mut lean) = (
            ModesAlong::new(r.model().clone(), 1e-3),
            ModesAlong::new(r.model().clone(), 1e-3),
        );
        let mut last = Vec::new();
        for k in 1..=30 {
            let t = f64::from(k) * 1e-3;
            r.advance_to(t, None, &mut crate::run::Fanout(&mut [&mut all, &mut lean]))
                .unwrap();
            last.extend(
                lean.points()
                    .iter()
                    .map(|p| (p.at.clone(), p.tracks.clone())),
            );
            lean.forget_logged();
            assert!(lean.points().len() <= 1, "{}", lean.points().len());
        }
        let kept: Vec<_> = all
            .points()
            .iter()
            .map(|p| (p.at.clone(), p.tracks.clone()))
            .collect();
        last.dedup_by(|a, b| a.0.t == b.0.t);
        assert_eq!(last, kept);
        let ids = lean.points()[0].tracks.clone();
        lean.truncate_after(0.0105);
        assert!(lean.points().is_empty());
        let mut r2 = runner();
        let mut none = Log::default();
        r2.advance_to(0.0105, None, &mut none).unwrap();
        r2.advance_to(0.012, None, &mut lean).unwrap();
        let mut now = lean.points()[0].tracks.clone();
        let mut was = ids;
        now.sort_unstable();
        was.sort_unstable();
        assert_eq!(now, was, "the tracks go on with the ids they had");
    }
}

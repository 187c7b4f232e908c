//! Positioning moves: a change of the commanded target starts one, the next change (or the
//! run's end) ends it, and its quality factors come from z on the fine grid in between. The
//! batch runner, the window and `hydropos render` all follow moves with one [`MoveTracker`].

use crate::analysis::quality::{quality_factors, QualityFactors};
use crate::model::geometry::Target;
use crate::model::Params;
use crate::sim::StepView;

use crate::run::GridSampler;

/// One positioning move: from the commanded target's switch to the next change.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Move {
    /// The target commanded before the switch (None if none was).
    pub from: Option<u8>,
    pub to: u8,
    /// Switching instant and end of the move's window [s].
    pub t_start: f64,
    pub t_end: f64,
    pub z_start: f64,
    pub z_target: f64,
    pub z_end: f64,
    pub factors: QualityFactors,
}

/// Step of the fine grid on which quality factors are evaluated (SPEC §7: ≤ 2e-5 s) [s].
pub const FINE_DT: f64 = 1e-5;

/// A move in progress: its switch and the trajectory of z since then, on the fine grid.
#[derive(Debug, Clone)]
pub struct OpenMove {
    pub from: Option<Target>,
    pub to: Target,
    pub t_start: f64,
    pub z_start: f64,
    /// `(t, z)` from the switching instant on.
    pub trace: Vec<(f64, f64)>,
}

impl OpenMove {
    /// A move that starts now, at time `t` with the piston at `z`.
    pub fn start(from: Option<Target>, to: Target, t: f64, z: f64) -> Self {
        Self {
            from,
            to,
            t_start: t,
            z_start: z,
            trace: vec![(t, z)],
        }
    }

    /// The move with its quality factors over the trace so far; it ends at the last sample.
    pub fn so_far(&self, p: &Params) -> Move {
        let z_target = self.to.position(p);
        let (t_end, z_end) = self
            .trace
            .last()
            .copied()
            .unwrap_or((self.t_start, self.z_start));
        Move {
            from: self.from.map(Target::number),
            to: self.to.number(),
            t_start: self.t_start,
            t_end,
            z_start: self.z_start,
            z_target,
            z_end,
            factors: quality_factors(&self.trace, self.t_start, self.z_start, z_target),
        }
    }
}

/// Follows the commanded target through a run: tell it each change of the controls
/// ([`MoveTracker::controls_changed`]) and feed it every solver step ([`MoveTracker::feed`]);
/// it keeps the open move's z on the fine grid and hands back each move as it ends.
#[derive(Debug, Clone)]
pub struct MoveTracker {
    commanded: Option<Target>,
    /// The last target commanded (a move through a sleeve turn starts from it).
    last_target: Option<Target>,
    open: Option<OpenMove>,
    fine: GridSampler,
}

impl MoveTracker {
    /// A run whose controls command `commanded`; `fine` is its grid of [`FINE_DT`].
    pub fn new(commanded: Option<Target>, fine: GridSampler) -> Self {
        Self {
            commanded,
            last_target: commanded,
            open: None,
            fine,
        }
    }

    /// The target commanded now.
    pub fn commanded(&self) -> Option<Target> {
        self.commanded
    }

    /// The move in progress with its factors so far.
    pub fn current(&self, p: &Params) -> Option<Move> {
        self.open.as_ref().map(|m| m.so_far(p))
    }

    /// The controls now command `now` (at time `t`, piston at `z`): if that is another target,
    /// the move in progress ends here (and is returned) and a move to `now` starts, from the
    /// last target commanded (also when the controls commanded none in between, as while the
    /// sleeve turns).
    pub fn controls_changed(
        &mut self,
        now: Option<Target>,
        t: f64,
        z: f64,
        p: &Params,
    ) -> Option<Move> {
        if now == self.commanded {
            return None;
        }
        let ended = self.finish(t, z, p);
        self.open = now.map(|to| OpenMove::start(self.last_target, to, t, z));
        self.commanded = now;
        if now.is_some() {
            self.last_target = now;
        }
        ended
    }

    /// Records z on the fine grid up to `hi` from a piece of trajectory (for the move in
    /// progress).
    pub fn feed_until(&mut self, view: &StepView, hi: f64) {
        match self.open.as_mut() {
            Some(m) => self.fine.feed_until(view, hi, &mut |t, x| {
                if t > m.t_start {
                    m.trace.push((t, x.z));
                }
            }),
            None => self.fine.feed_until(view, hi, &mut |_, _| {}),
        }
    }

    /// From `t` on the fine grid has no end (a scenario's run continues under the operator).
    pub fn open_ended(&mut self, t: f64) {
        self.fine = GridSampler::from_time(self.fine.dt(), t + 0.5 * self.fine.dt());
    }

    /// Ends the move in progress at `t` (piston at `z`), e.g. when the run ends.
    pub fn finish(&mut self, t_end: f64, z_end: f64, p: &Params) -> Option<Move> {
        let mut m = self.open.take()?;
        if m.trace.last().is_none_or(|&(t, _)| t < t_end) {
            m.trace.push((t_end, z_end));
        }
        Some(Move {
            t_end,
            z_end,
            ..m.so_far(p)
        })
    }
}

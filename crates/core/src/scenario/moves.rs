//! Positioning moves: a change of the commanded target starts one, the next change (or the
//! run's end) ends it, and its quality factors come from z on the fine grid in between. The
//! batch runner, the window and `hydropos render` all follow moves with one [`MoveTracker`].

use crate::analysis::quality::{QualityFactors, QualityStream};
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
    /// Switching instant and end of the move's window \[s\].
    pub t_start: f64,
    pub t_end: f64,
    pub z_start: f64,
    pub z_target: f64,
    pub z_end: f64,
    pub factors: QualityFactors,
}

/// Step of the fine grid on which quality factors are evaluated (SPEC §7: ≤ 2e-5 s) \[s\].
pub const FINE_DT: f64 = 1e-5;

/// A move in progress: its switch and the trajectory of z since then, on the fine grid.
#[derive(Debug, Clone)]
pub struct OpenMove {
    pub from: Option<Target>,
    pub to: Target,
    pub t_start: f64,
    pub z_start: f64,
    /// z from the switching instant on, in memory that does not grow while the piston rests
    /// and with the factors the whole trace would give (see [`QualityStream`]).
    trace: QualityStream,
}

impl OpenMove {
    /// A move that starts now, at time `t` with the piston at `z`.
    pub fn start(from: Option<Target>, to: Target, t: f64, z: f64) -> Self {
        Self {
            from,
            to,
            t_start: t,
            z_start: z,
            trace: QualityStream::new(t, z),
        }
    }

    /// The move with its quality factors over the trace so far; it ends at the last sample.
    pub fn so_far(&self, p: &Params) -> Move {
        let z_target = self.to.position(p);
        let (t_end, z_end) = self.trace.last();
        Move {
            from: self.from.map(Target::number),
            to: self.to.number(),
            t_start: self.t_start,
            t_end,
            z_start: self.z_start,
            z_target,
            z_end,
            factors: self.trace.factors(z_target),
        }
    }
}

/// Follows the commanded target through a run: tell it each change of the controls
/// ([`MoveTracker::controls_changed`]) and feed it every solver step ([`MoveTracker::feed_until`]);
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
            // z only: this is 30 000 samples per paper move.
            Some(m) => self.fine.feed_z_until(view, hi, |t, z| {
                if t > m.t_start {
                    m.trace.push(t, z);
                }
            }),
            None => self.fine.skip_until(view, hi),
        }
    }

    /// From `t` on the fine grid has no end (a scenario's run continues under the operator).
    pub fn open_ended(&mut self, t: f64) {
        self.fine = GridSampler::from_time(self.fine.dt(), t + 0.5 * self.fine.dt());
    }

    /// Ends the move in progress at `t` (piston at `z`), e.g. when the run ends.
    pub fn finish(&mut self, t_end: f64, z_end: f64, p: &Params) -> Option<Move> {
        let mut m = self.open.take()?;
        if m.trace.last().0 < t_end {
            m.trace.push(t_end, z_end);
        }
        Some(Move {
            t_end,
            z_end,
            ..m.so_far(p)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::quality::quality_factors;
    use crate::run::{on_sample, run_scenario, Fanout, Log, Sink};
    use crate::scenario::{builtin, BUILTIN};
    use crate::sim::SimConfig;

    fn bits(q: &QualityFactors) -> [u64; 5] {
        [
            q.overshoot_pct.to_bits(),
            q.setting_time_ms.to_bits(),
            q.time_constant_ms.to_bits(),
            q.oscillation_pct.to_bits(),
            q.deviation_mm.to_bits(),
        ]
    }

    /// Every shipped scenario, two seconds longer (at rest, where a whole trace grows and the
    /// tracker's does not), sampled on the fine grid beside the run: each move's factors are
    /// those of the whole fine-grid trace, bit for bit.
    #[test]
    fn the_trackers_factors_are_those_of_the_whole_trace() {
        let params = Params::paper().unwrap();
        for (name, _) in BUILTIN {
            let sc = builtin(name).unwrap();
            let sc = sc.clone().with_duration(sc.duration + 2.0, "test").unwrap();
            let mut samples: Vec<(f64, f64)> = Vec::new();
            let mut log = Log::default();
            let mut grid = on_sample(|s| {
                samples.push((s.t, s.state.z));
                Ok(())
            });
            {
                let mut sinks: [&mut dyn Sink; 2] = [&mut grid, &mut log];
                run_scenario(
                    &params,
                    &sc,
                    SimConfig::default(),
                    Some(FINE_DT),
                    &mut Fanout(&mut sinks),
                )
                .unwrap();
            }
            assert!(!log.moves.is_empty(), "{name}: no move");
            for m in &log.moves {
                let mut trace = vec![(m.t_start, m.z_start)];
                trace.extend(
                    samples
                        .iter()
                        .filter(|&&(t, _)| t > m.t_start && t <= m.t_end),
                );
                if trace.last().is_some_and(|&(t, _)| t < m.t_end) {
                    trace.push((m.t_end, m.z_end));
                }
                let full = quality_factors(&trace, m.t_start, m.z_start, m.z_target);
                assert_eq!(bits(&m.factors), bits(&full), "{name}: {m:?} vs {full:?}");
            }
        }
    }
}

//! Going back in time: checkpoints of the run (clones of its [`Runner`]) and the state at any
//! instant of the history, re-served from the checkpoint before it.
//!
//! Why checkpoints and not stored states: a `Runner` clone advanced to the same times with the
//! same control changes takes the same solver steps and serves the same samples, so the state
//! at a past instant is *exactly* the run's (not interpolated from the plotted series), while
//! memory stays that of the plotted history. A checkpoint is taken every
//! [`CHECKPOINT_DT`] of simulated time and after every operator action, so between two
//! checkpoints the run has no control change a clone would not make itself.

use hydropos_core::run::{Log, RunError, Runner, Sink};
use hydropos_core::scenario::moves::Move;
use hydropos_core::sim::Snapshot;

/// Simulated time between two periodic checkpoints while the solver works \[s\]: re-serving at
/// most this much costs well under a millisecond (the paper's 0.3 s move takes ~3 ms).
pub const CHECKPOINT_DT: f64 = 0.02;
/// Solver steps that make a checkpoint worth its memory (~15 kB): a resting piston takes few
/// steps, so it is checkpointed every [`CHECKPOINT_MAX_DT`] only.
pub const CHECKPOINT_STEPS: usize = 50;
/// The longest simulated time between two checkpoints \[s\] (bounds the samples re-served).
pub const CHECKPOINT_MAX_DT: f64 = 0.5;

/// The run at one instant, and how much of the history and the log it had emitted then.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    pub runner: Runner,
    pub history_len: usize,
    pub events: usize,
    pub moves: usize,
    pub changes: usize,
    /// The solver's steps so far (how much work re-serving from here costs).
    pub steps: usize,
}

impl Checkpoint {
    pub fn time(&self) -> f64 {
        self.runner.time()
    }
}

/// The run's checkpoints, in time order.
#[derive(Debug, Clone, Default)]
pub struct Timeline {
    checkpoints: Vec<Checkpoint>,
}

/// The state shown at a past instant: a clone of the run served to `t`, and what it emitted
/// since its checkpoint (so the log at `t` is the run's log up to the checkpoint plus this).
#[derive(Debug, Clone)]
pub struct Cursor {
    pub runner: Runner,
    /// The index of the checkpoint the runner was cloned from.
    pub from: usize,
    /// What the clone emitted after the checkpoint, up to `t`.
    pub log: Log,
}

impl Cursor {
    pub fn time(&self) -> f64 {
        self.runner.time()
    }
    pub fn snapshot(&self) -> Snapshot {
        self.runner.snapshot()
    }
}

impl Timeline {
    pub fn clear(&mut self) {
        self.checkpoints.clear();
    }

    pub fn len(&self) -> usize {
        self.checkpoints.len()
    }

    pub fn is_empty(&self) -> bool {
        self.checkpoints.is_empty()
    }

    pub fn get(&self, i: usize) -> Option<&Checkpoint> {
        self.checkpoints.get(i)
    }

    /// Keeps a checkpoint of `run` (whose sinks hold `history_len` samples and `log`).
    pub fn push(&mut self, run: &Runner, history_len: usize, log: &Log) {
        self.checkpoints.push(Checkpoint {
            runner: run.clone(),
            history_len,
            events: log.events.len(),
            moves: log.moves.len(),
            changes: log.changes.len(),
            steps: run.simulation().stats().steps,
        });
    }

    /// Keeps a checkpoint when the last one is [`CHECKPOINT_DT`] old and the solver has
    /// worked since ([`CHECKPOINT_STEPS`]), or [`CHECKPOINT_MAX_DT`] old.
    pub fn maybe_push(&mut self, run: &Runner, history_len: usize, log: &Log) {
        let steps = run.simulation().stats().steps;
        let due = self.checkpoints.last().is_none_or(|c| {
            let dt = run.time() - c.time();
            // a new simulation (new parameters) counts its steps from 0
            let worked = steps < c.steps || steps - c.steps >= CHECKPOINT_STEPS;
            (dt >= CHECKPOINT_DT && worked) || dt >= CHECKPOINT_MAX_DT
        });
        if due {
            self.push(run, history_len, log);
        }
    }

    /// The checkpoint to serve `t` from: the last one before `t` (one taken *at* `t` follows
    /// an operator action there, and the history's sample at `t` came before it), or the
    /// first.
    pub fn index_for(&self, t: f64) -> Option<usize> {
        if self.checkpoints.is_empty() {
            return None;
        }
        let n = self.checkpoints.partition_point(|c| c.time() < t);
        Some(n.saturating_sub(1))
    }

    /// The run's state at `t` (clamped to the first checkpoint's time), served from the
    /// checkpoint before it.
    pub fn cursor_at(&self, t: f64) -> Result<Option<Cursor>, RunError> {
        let Some(i) = self.index_for(t) else {
            return Ok(None);
        };
        let mut c = Cursor {
            runner: self.checkpoints[i].runner.clone(),
            from: i,
            log: Log::default(),
        };
        if t > c.time() {
            c.runner.advance_to(t, None, &mut c.log)?;
        }
        Ok(Some(c))
    }

    /// Moves `cursor` on to `t` (replay): served on from where it is when no checkpoint lies
    /// between, otherwise from the checkpoint before `t` (an operator action lies between).
    pub fn advance_cursor(&self, cursor: &mut Cursor, t: f64) -> Result<(), RunError> {
        let i = self.index_for(t).unwrap_or(0);
        if i == cursor.from && t >= cursor.time() {
            cursor.runner.advance_to(t, None, &mut cursor.log)?;
        } else if let Some(c) = self.cursor_at(t)? {
            *cursor = c;
        }
        Ok(())
    }

    /// The run re-served from the checkpoint before `t` to `t`, emitting into `sink` (the
    /// window's history and log, cut back to the checkpoint's lengths by the caller); the
    /// checkpoints from `t` on are dropped (that future is discarded) and the returned
    /// runner carries on from `t`.
    pub fn branch_at(
        &mut self,
        t: f64,
        sink: &mut dyn Sink,
    ) -> Result<Option<(Runner, Checkpoint)>, RunError> {
        let Some(i) = self.index_for(t) else {
            return Ok(None);
        };
        let ck = self.checkpoints[i].clone();
        let mut run = ck.runner.clone();
        if t > run.time() {
            run.advance_to(t, None, sink)?;
        }
        self.checkpoints.truncate(i + 1);
        Ok(Some((run, ck)))
    }

    /// The moves finished by the cursor's time: the run's up to its checkpoint and the clone's.
    pub fn moves_at<'a>(&self, log: &'a Log, cursor: &'a Cursor) -> Vec<&'a Move> {
        let n = self.checkpoints.get(cursor.from).map_or(0, |c| c.moves);
        log.moves
            .iter()
            .take(n)
            .chain(cursor.log.moves.iter())
            .collect()
    }
}

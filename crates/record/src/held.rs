//! What the worker holds until a long chunk has gathered: the signals, the sparse series and
//! the logs (the scene's poses are held in [`super::scene::SceneLog`]). Rerun's footer keeps a
//! row of about 1.6 KB for every chunk of the file until it closes, and every `send_columns`
//! is a chunk: sent batch by batch, the window's quarter-second batches and the sparse series
//! (controls, modes) made most of a long recording's index (issue 23). Held here, each series
//! goes out in chunks of [`CHUNK_SAMPLES`] samples, or sooner when a viewer watches live or
//! the oldest held value is [`HOLD_AGE`] old.

use std::time::{Duration, Instant};

use rerun::{RecordingStream, TimeColumn};

use super::{LogError, TIMELINE};

/// Samples of every signal held before they are sent (26 signals × 8 bytes × this: 6.8 MB;
/// longer chunks make messages past the allocator's mmap threshold, and page faults cost
/// more than the footer's rows save).
pub(super) const CHUNK_SAMPLES: usize = 1 << 15;
/// A recording to a file only holds values at most this long in real time (a window killed
/// hard loses at most this much of its recording).
pub(super) const HOLD_AGE: Duration = Duration::from_secs(10);

/// The signals of consecutive samples, sharing one time column.
pub(super) struct HeldSignals {
    ts: Vec<f64>,
    /// Per signal, in the order of the worker's signal table.
    vs: Vec<Vec<f64>>,
}

impl HeldSignals {
    pub(super) fn new(signals: usize) -> Self {
        Self {
            ts: Vec::new(),
            vs: vec![Vec::new(); signals],
        }
    }

    /// Room left before the chunk is full.
    pub(super) fn room(&self) -> usize {
        CHUNK_SAMPLES.saturating_sub(self.ts.len())
    }

    /// Holds one sample: its time and each signal's value.
    pub(super) fn push(&mut self, t: f64, values: impl Iterator<Item = f64>) {
        if self.ts.capacity() == 0 {
            // the whole chunk at once: growing by doubling would hold up to twice as much
            self.ts.reserve_exact(CHUNK_SAMPLES);
            for v in &mut self.vs {
                v.reserve_exact(CHUNK_SAMPLES);
            }
        }
        self.ts.push(t);
        for (col, v) in self.vs.iter_mut().zip(values) {
            col.push(v);
        }
    }

    /// The held times and, per signal, its values.
    pub(super) fn columns(&self) -> (&[f64], &[Vec<f64>]) {
        (&self.ts, &self.vs)
    }

    /// Empties the columns and keeps their memory for the next chunk (a fresh 6.8 MB each
    /// chunk costs the kernel's page faults).
    pub(super) fn clear(&mut self) {
        self.ts.clear();
        for v in &mut self.vs {
            v.clear();
        }
    }
}

/// Sparse rows (a point where something changed, a log's entry), each entity with its own
/// times: scalar series ([`HeldSeries`]) or texts ([`HeldTexts`]).
pub(super) struct HeldRows<T> {
    /// entity → (times, values), in the order the entities first appear.
    series: Vec<(String, Vec<f64>, Vec<T>)>,
}

pub(super) type HeldSeries = HeldRows<f64>;
pub(super) type HeldTexts = HeldRows<String>;

impl<T> Default for HeldRows<T> {
    fn default() -> Self {
        Self { series: Vec::new() }
    }
}

impl<T> HeldRows<T> {
    pub(super) fn push(&mut self, entity: &str, t: f64, v: T) {
        match self.series.iter_mut().find(|(e, _, _)| e == entity) {
            Some((_, ts, vs)) => {
                ts.push(t);
                vs.push(v);
            }
            None => self.series.push((entity.to_string(), vec![t], vec![v])),
        }
    }

    pub(super) fn points(&self) -> usize {
        self.series.iter().map(|(_, ts, _)| ts.len()).sum()
    }

    /// Sends every entity held as one chunk each (`columns`: its values as Rerun's columns),
    /// and lets them go.
    fn send_with(
        &mut self,
        rec: &RecordingStream,
        columns: impl Fn(Vec<T>) -> rerun::SerializationResult<Vec<rerun::SerializedComponentColumn>>,
    ) -> Result<(), LogError> {
        for (entity, ts, vs) in std::mem::take(&mut self.series) {
            rec.send_columns(
                entity.as_str(),
                [TimeColumn::new_duration_secs(TIMELINE, ts)],
                columns(vs)?,
            )?;
        }
        Ok(())
    }
}

impl HeldSeries {
    pub(super) fn send(&mut self, rec: &RecordingStream) -> Result<(), LogError> {
        self.send_with(rec, |vs| {
            Ok(rerun::Scalars::new(vs).columns_of_unit_batches()?.collect())
        })
    }
}

impl HeldTexts {
    pub(super) fn send(&mut self, rec: &RecordingStream) -> Result<(), LogError> {
        self.send_with(rec, |texts| {
            Ok(rerun::TextLog::update_fields()
                .with_many_text(texts)
                .columns_of_unit_batches()?
                .collect())
        })
    }
}

/// When held values are sent: at [`CHUNK_SAMPLES`], and after `max_age` of real time.
#[derive(Debug, Clone, Copy)]
pub(super) struct HoldPolicy {
    pub(super) max_age: Duration,
}

impl HoldPolicy {
    /// A viewer watching live gets every batch as it comes; a file gets long chunks.
    pub(super) fn for_sinks(live: bool) -> Self {
        Self {
            max_age: if live { Duration::ZERO } else { HOLD_AGE },
        }
    }

    /// Whether values held since `since` are due.
    pub(super) fn due(&self, since: Option<Instant>) -> bool {
        since.is_some_and(|s| s.elapsed() >= self.max_age)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signals_are_held_in_order_until_cleared() {
        let mut h = HeldSignals::new(2);
        assert_eq!(h.room(), CHUNK_SAMPLES);
        for k in 0..3 {
            let t = f64::from(k);
            h.push(t, [t * 10.0, -t].into_iter());
        }
        assert_eq!(h.room(), CHUNK_SAMPLES - 3);
        let (ts, vs) = h.columns();
        assert_eq!(ts, [0.0, 1.0, 2.0]);
        assert_eq!(vs, [vec![0.0, 10.0, 20.0], vec![0.0, -1.0, -2.0]]);
        h.clear();
        assert_eq!(h.room(), CHUNK_SAMPLES);
        assert_eq!(h.columns().1.len(), 2);
    }

    #[test]
    fn sparse_series_keep_their_own_times() {
        let mut h = HeldSeries::default();
        h.push("a", 2.0, 1.0);
        h.push("b", 1.0, 5.0);
        h.push("a", 3.0, 0.0);
        assert_eq!(h.points(), 3);
        assert_eq!(h.series.len(), 2);
        assert_eq!(h.series[0].1, [2.0, 3.0]);
    }

    #[test]
    fn a_live_viewer_gets_everything_at_once_and_a_file_waits() {
        let now = Some(Instant::now());
        assert!(HoldPolicy::for_sinks(true).due(now));
        assert!(!HoldPolicy::for_sinks(false).due(now));
        assert!(!HoldPolicy::for_sinks(true).due(None));
    }
}

//! Quality factors of a positioning move (paper §3, SPEC §7).

use serde::{Deserialize, Serialize};

/// The paper's five quality factors of one move.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct QualityFactors {
    /// δp: overshoot, (max s − s_f)/s_f [%].
    pub overshoot_pct: f64,
    /// t_p: positional setting time, the last time |s − s_f| > 2 % of s_f \[ms\].
    pub setting_time_ms: f64,
    /// T: time constant, the first time s reaches 63.2 % of s_f \[ms\].
    pub time_constant_ms: f64,
    /// δ0: oscillation, A2/A1 (first undershoot after the first overshoot) [%].
    pub oscillation_pct: f64,
    /// |Δz|: position deviation, |z_end − z_target| \[mm\].
    pub deviation_mm: f64,
}

/// Quality factors from the piston's trajectory `(t, z)` over a move's window (first sample at
/// the switching instant `t_start`, last at the window's end), evaluated on that grid.
pub fn quality_factors(
    trace: &[(f64, f64)],
    t_start: f64,
    z_start: f64,
    z_target: f64,
) -> QualityFactors {
    let Some(&(_, z_end)) = trace.last() else {
        return QualityFactors::default();
    };
    let deviation_mm = (z_end - z_target).abs() * 1e3;
    let dir = if z_target >= z_start { 1.0 } else { -1.0 };
    let s: Vec<(f64, f64)> = trace
        .iter()
        .map(|&(t, z)| (t - t_start, (z - z_start) * dir))
        .collect();
    let s_f = s.last().map_or(0.0, |p| p.1);
    // A move that ends where it began has no travel to measure factors against.
    if s_f <= 1e-9 {
        return QualityFactors {
            deviation_mm,
            ..QualityFactors::default()
        };
    }
    factors_of(&s, |p| p.1, |p| p.0, |p| p.0, s_f, deviation_mm)
}

/// The paper's rules (§7) over a move's travel towards its target, given as pieces in time
/// order: each piece's travel `s` (from the start, towards the target), and the times of its
/// first and last sample after the move's start [s]. A sample is a piece of one instant; the
/// streamed factors' runs of equal z are pieces of many. The one place the rules are written.
fn factors_of<T>(
    pieces: &[T],
    s: impl Fn(&T) -> f64,
    t_first: impl Fn(&T) -> f64,
    t_last: impl Fn(&T) -> f64,
    s_f: f64,
    deviation_mm: f64,
) -> QualityFactors {
    let s_max = pieces.iter().map(&s).fold(f64::NEG_INFINITY, f64::max);
    let overshoot_pct = ((s_max - s_f) / s_f * 100.0).max(0.0);
    let band = 0.02 * s_f;
    // the last sample outside the band is the last of its piece
    let setting_time_ms = pieces
        .iter()
        .rev()
        .find(|p| (s(p) - s_f).abs() > band)
        .map_or(0.0, |p| t_last(p) * 1e3);
    // the first sample past 63.2 % is the first of its piece
    let time_constant_ms = pieces
        .iter()
        .find(|p| s(p) >= 0.632 * s_f)
        .map_or(f64::NAN, |p| t_first(p) * 1e3);
    // First excursion above s_f (A1), then the first excursion below it after that (A2).
    let mut i = 0;
    while i < pieces.len() && s(&pieces[i]) <= s_f {
        i += 1;
    }
    let mut a1: f64 = 0.0;
    while i < pieces.len() && s(&pieces[i]) > s_f {
        a1 = a1.max(s(&pieces[i]) - s_f);
        i += 1;
    }
    let mut a2: f64 = 0.0;
    while i < pieces.len() && s(&pieces[i]) < s_f {
        a2 = a2.max(s_f - s(&pieces[i]));
        i += 1;
    }
    let oscillation_pct = if a1 > 0.0 { a2 / a1 * 100.0 } else { 0.0 };
    QualityFactors {
        overshoot_pct,
        setting_time_ms,
        time_constant_ms,
        oscillation_pct,
        deviation_mm,
    }
}

/// The quality factors of a move, fed one sample at a time, in memory that does not grow with
/// the move's length while the piston stands still.
///
/// Every factor depends on the final position s_f, which is only known at the end, so the
/// trace cannot be reduced to a few running values without changing the result. What can be
/// dropped are repeats: a stuck piston's z is the same number, bit for bit, at every sample
/// (the friction model holds v_z = 0, so the solver's stages and its dense output keep z
/// exactly), and each factor reads a run of equal z only at its first sample (T), its last
/// sample (t_p) or by its value (δp, δ0). So runs of equal z are kept as one entry
/// `(t_first, t_last, z)`, and [`QualityStream::factors`] gives bit for bit what
/// [`quality_factors`] gives on the whole trace. Memory grows only with the samples at which
/// the piston moved: ~10⁴ entries (240 kB) for the paper's move, however long it then rests.
///
/// A piston that never comes to rest (a limit cycle, a drift) would still grow it, so the
/// entries are bounded by [`MAX_RUNS`]: when that is reached every other entry is dropped
/// (the first and the latest are kept) and from then on only every 2nd, 4th, … new entry is
/// kept. The factors are then those of the trace at the kept samples: the part that was
/// thinned is seen on a grid 2, 4, … times coarser, and they are no longer bit-identical to
/// the full trace's ([`QualityStream::thinned`] says so).
#[derive(Debug, Clone)]
pub struct QualityStream {
    t_start: f64,
    z_start: f64,
    /// Runs of equal z in time order; the last is the one being extended.
    runs: Vec<Run>,
    bound: usize,
    /// After thinning, one new run in `stride` is kept ...
    stride: u64,
    /// ... counted by this.
    seen: u64,
}

/// Samples of equal z (bit for bit), from `t_first` to `t_last`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Run {
    t_first: f64,
    t_last: f64,
    z: f64,
}

/// The most runs a [`QualityStream`] keeps (6 MB; 2.6 s of uninterrupted motion on the
/// 1e-5 s grid, 50 times the paper's move) before it thins them.
pub const MAX_RUNS: usize = 1 << 18;

/// Runs reserved when a move opens (0.33 s of motion on the 1e-5 s grid, 786 kB).
const RESERVED_RUNS: usize = 1 << 15;

impl QualityStream {
    /// A move switched at `t_start` with the piston at `z_start`; its first sample is
    /// `(t_start, z_start)`.
    pub fn new(t_start: f64, z_start: f64) -> Self {
        Self::with_bound(t_start, z_start, MAX_RUNS)
    }

    fn with_bound(t_start: f64, z_start: f64, bound: usize) -> Self {
        // Room for a move like the paper's (30 000 grid samples) from the start: growing by
        // doubling copied the runs over and over (3.7 % of a `simulate` process).
        // The memory is only reserved; the pages are touched as runs arrive.
        let mut runs = Vec::with_capacity(bound.clamp(4, RESERVED_RUNS));
        runs.push(Run {
            t_first: t_start,
            t_last: t_start,
            z: z_start,
        });
        Self {
            t_start,
            z_start,
            runs,
            bound: bound.max(4),
            stride: 1,
            seen: 0,
        }
    }

    /// Adds the sample `(t, z)` (times increasing).
    #[inline]
    pub fn push(&mut self, t: f64, z: f64) {
        if let Some(last) = self.runs.last_mut() {
            if last.z.to_bits() == z.to_bits() {
                last.t_last = t;
                return;
            }
        }
        if self.stride > 1 {
            // The run that ends now was the latest; keep it only if it is one in `stride`.
            self.seen += 1;
            if !self.seen.is_multiple_of(self.stride) && self.runs.len() > 1 {
                self.runs.pop();
            }
        }
        if self.runs.len() >= self.bound {
            self.thin();
        }
        self.runs.push(Run {
            t_first: t,
            t_last: t,
            z,
        });
    }

    /// Drops every other run but the first and the latest, and keeps fewer from now on.
    fn thin(&mut self) {
        let n = self.runs.len();
        let mut k = 0;
        self.runs.retain(|_| {
            let keep = k == 0 || k == n - 1 || k % 2 == 0;
            k += 1;
            keep
        });
        self.stride *= 2;
        self.seen = 0;
    }

    /// Whether the bound was reached and runs were dropped (the factors are then evaluated on
    /// a coarser grid for part of the move).
    pub fn thinned(&self) -> bool {
        self.stride > 1
    }

    /// How long z has stood still at its latest value (the piston stuck), up to the latest
    /// sample \[s\].
    pub fn rested_for(&self) -> f64 {
        self.runs.last().map_or(0.0, |r| r.t_last - r.t_first)
    }

    /// The latest sample.
    pub fn last(&self) -> (f64, f64) {
        self.runs
            .last()
            .map_or((self.t_start, self.z_start), |r| (r.t_last, r.z))
    }

    /// Entries held (for tests and memory figures).
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    /// Always false: the first sample is there from the start.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// The five factors over the samples so far, for a move towards `z_target`: the same
    /// arithmetic as [`quality_factors`], reading each run where that function would read one
    /// of its samples.
    pub fn factors(&self, z_target: f64) -> QualityFactors {
        let Some(last) = self.runs.last() else {
            return QualityFactors::default();
        };
        let (t_start, z_start) = (self.t_start, self.z_start);
        let deviation_mm = (last.z - z_target).abs() * 1e3;
        let dir = if z_target >= z_start { 1.0 } else { -1.0 };
        let s = |r: &Run| (r.z - z_start) * dir;
        let s_f = s(last);
        if s_f <= 1e-9 {
            return QualityFactors {
                deviation_mm,
                ..QualityFactors::default()
            };
        }
        factors_of(
            &self.runs,
            s,
            |r| r.t_first - t_start,
            |r| r.t_last - t_start,
            s_f,
            deviation_mm,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_order_step() {
        // A damped step from 0 to 1 with a known overshoot.
        let zeta: f64 = 0.3;
        let wn = 50.0;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let trace: Vec<(f64, f64)> = (0..=100_000)
            .map(|k| {
                let t = k as f64 * 1e-5;
                let y = 1.0
                    - (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin());
                (t, y)
            })
            .collect();
        let q = quality_factors(&trace, 0.0, 0.0, 1.0);
        let expect = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp() * 100.0;
        assert!((q.overshoot_pct - expect).abs() < 0.01, "{q:?}");
        // A2/A1 of a second-order loop is the same decay ratio again.
        assert!((q.oscillation_pct - expect).abs() < 0.05, "{q:?}");
        assert!(q.deviation_mm < 1e-3);
    }
}

#[cfg(test)]
mod stream_tests {
    use super::*;
    use proptest::prelude::*;

    fn bits(q: &QualityFactors) -> [u64; 5] {
        [
            q.overshoot_pct.to_bits(),
            q.setting_time_ms.to_bits(),
            q.time_constant_ms.to_bits(),
            q.oscillation_pct.to_bits(),
            q.deviation_mm.to_bits(),
        ]
    }

    fn streamed(trace: &[(f64, f64)], bound: usize) -> QualityStream {
        let (t0, z0) = trace[0];
        let mut q = QualityStream::with_bound(t0, z0, bound);
        for &(t, z) in &trace[1..] {
            q.push(t, z);
        }
        q
    }

    /// A trace on a 1e-5 s grid from `t0`: moving stretches (random steps, possibly through
    /// the target and back) and stuck stretches (z repeated exactly).
    fn trace_strategy() -> impl Strategy<Value = (Vec<(f64, f64)>, f64)> {
        let piece = (any::<bool>(), 1usize..300, -2e-3f64..2e-3);
        (
            0.0f64..500.0,
            -0.05f64..0.05,
            -0.05f64..0.05,
            prop::collection::vec(piece, 1..30),
        )
            .prop_map(|(t0, z0, z_target, pieces)| {
                let mut trace = vec![(t0, z0)];
                let mut z = z0;
                let mut k = 0u64;
                for (stuck, n, step) in pieces {
                    for j in 0..n {
                        k += 1;
                        if !stuck {
                            // a wobbly step, sometimes exactly zero
                            z += if j % 7 == 3 {
                                0.0
                            } else {
                                step * ((j % 5) as f64 - 1.5)
                            };
                        }
                        trace.push((t0 + k as f64 * 1e-5, z));
                    }
                }
                (trace, z_target)
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        #[test]
        fn the_stream_gives_the_full_traces_factors_bit_for_bit((trace, z_target) in trace_strategy()) {
            let q = streamed(&trace, MAX_RUNS);
            let (t0, z0) = trace[0];
            let full = quality_factors(&trace, t0, z0, z_target);
            prop_assert_eq!(bits(&q.factors(z_target)), bits(&full), "{:?} vs {:?}", q.factors(z_target), full);
            prop_assert_eq!(q.last(), *trace.last().unwrap());
            prop_assert!(!q.thinned());
        }

        #[test]
        fn past_the_bound_it_gives_the_factors_of_the_kept_samples((trace, z_target) in trace_strategy()) {
            let q = streamed(&trace, 16);
            prop_assert!(q.len() <= 16);
            // The kept samples: every sample of a kept run.
            let kept: Vec<(f64, f64)> = trace
                .iter()
                .copied()
                .filter(|&(t, z)| {
                    q.runs.iter().any(|r| r.z.to_bits() == z.to_bits() && r.t_first <= t && t <= r.t_last)
                })
                .collect();
            let (t0, z0) = trace[0];
            let expect = quality_factors(&kept, t0, z0, z_target);
            prop_assert_eq!(bits(&q.factors(z_target)), bits(&expect));
            prop_assert_eq!(q.last(), *trace.last().unwrap());
        }
    }

    #[test]
    fn a_stuck_piston_costs_no_memory() {
        let mut q = QualityStream::new(0.0, 0.04);
        // travel for 0.05 s, then stuck for 10^6 samples (10 s)
        for k in 1..=5000 {
            q.push(k as f64 * 1e-5, 0.04 * (1.0 - k as f64 / 5000.0) + 1.2e-3);
        }
        let moving = q.len();
        for k in 5001..1_005_000 {
            q.push(k as f64 * 1e-5, 1.2e-3);
        }
        assert_eq!(q.len(), moving, "the stuck stretch is one entry");
        let f = q.factors(0.0);
        assert!((f.deviation_mm - 1.2).abs() < 1e-9, "{f:?}");
        assert!(
            (f.setting_time_ms - 49.0).abs() < 1.0,
            "the last sample outside the band is before the stick: {f:?}"
        );
    }

    #[test]
    fn a_piston_that_never_rests_stays_within_the_bound() {
        let mut q = QualityStream::with_bound(0.0, 0.0, 1000);
        for k in 1..200_000u64 {
            let t = k as f64 * 1e-5;
            q.push(t, 0.01 + 1e-3 * (t * 300.0).sin());
        }
        assert!(q.len() <= 1000, "{}", q.len());
        assert!(q.thinned());
        let f = q.factors(0.01);
        assert!(f.setting_time_ms > 1900.0, "it never settles: {f:?}");
    }
}

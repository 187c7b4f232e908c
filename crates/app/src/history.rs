//! The plotted history: every sample kept, decimated only for drawing.

use super::minmax::MinMaxPyramid;
use hydropos_core::signals::{Signal, SignalId};

/// Interval of the plotted history \[s\].
pub const HISTORY_DT: f64 = 1e-4;

/// A plotted quantity (in [`Series::ALL`] order: `cols` relies on it). Stored in SI, drawn
/// in its signal's display unit (p1 − p2 in MPa, z and y in mm, v_z in m/s, p_a in MPa).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Series {
    /// p1 − p2.
    Dp,
    /// Piston position z.
    Z,
    /// Piston velocity v_z.
    Vz,
    /// Damper spool position y.
    Y,
    /// Accumulator pressure p_a.
    Pa,
}

impl Series {
    pub const ALL: [Series; 5] = [Series::Dp, Series::Z, Series::Vz, Series::Y, Series::Pa];

    /// Values the y axis always includes, so a flat line does not zoom into noise \[display
    /// unit\].
    pub fn min_y_span(self) -> [f64; 2] {
        match self {
            Series::Dp => [-0.5, 0.5],
            Series::Z => [0.0, 40.0],
            Series::Vz => [-0.1, 0.1],
            Series::Y => [0.0, 1.0],
            Series::Pa => [0.0, 15.0],
        }
    }

    /// The signal plotted, from the one table of signals.
    pub fn signal(self) -> &'static Signal {
        match self {
            Series::Dp => SignalId::P1MinusP2,
            Series::Z => SignalId::Z,
            Series::Vz => SignalId::VZ,
            Series::Y => SignalId::Y,
            Series::Pa => SignalId::PA,
        }
        .signal()
    }

    /// A stored value \[SI\] in the display unit.
    pub fn display(self, si: f64) -> f64 {
        self.signal().display.from_si(si)
    }

    /// The plot's title: the signal's label and display unit, e.g. "z \[mm\]".
    pub fn title(self) -> String {
        self.signal().display_label()
    }
}

/// Which samples a plot shows: all of `[lo, hi)`, or `[lo, hi)` decimated.
enum InView {
    Raw(usize, usize),
    Decimate(usize, usize),
}

/// Samples in SI, one vector per series, sorted by time (converted to display units only
/// where they are drawn: [`Self::decimated`]).
#[derive(Debug, Clone, Default)]
pub struct History {
    pub t: Vec<f64>,
    cols: [Vec<f64>; 5],
    /// Per series, the extremes of its blocks of samples, for drawing.
    pyramids: [MinMaxPyramid; 5],
}

impl History {
    pub fn len(&self) -> usize {
        self.t.len()
    }
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    pub fn clear(&mut self) {
        self.t.clear();
        for c in &mut self.cols {
            c.clear();
        }
        for p in &mut self.pyramids {
            p.clear();
        }
    }

    /// Keeps the first `n` samples (a branch discards the rest); the drawing pyramids are
    /// rebuilt over what is kept.
    pub fn truncate(&mut self, n: usize) {
        if n >= self.t.len() {
            return;
        }
        self.t.truncate(n);
        for (c, p) in self.cols.iter_mut().zip(&mut self.pyramids) {
            c.truncate(n);
            p.clear();
            for k in 1..=n {
                p.push(&c[..k]);
            }
        }
    }

    /// The index of the sample nearest to `t` (None when empty).
    pub fn nearest(&self, t: f64) -> Option<usize> {
        if self.t.is_empty() {
            return None;
        }
        let i = self.t.partition_point(|&s| s < t);
        if i == 0 {
            return Some(0);
        }
        if i >= self.t.len() {
            return Some(self.t.len() - 1);
        }
        Some(if t - self.t[i - 1] <= self.t[i] - t {
            i - 1
        } else {
            i
        })
    }

    /// Appends a sample.
    pub fn push_si(&mut self, t: f64, s: &hydropos_core::model::State) {
        if self.t.last().is_some_and(|&last| t <= last) {
            return;
        }
        self.t.push(t);
        for (c, series) in self.cols.iter_mut().zip(Series::ALL) {
            c.push((series.signal().read)(s));
        }
        for (p, c) in self.pyramids.iter_mut().zip(&self.cols) {
            p.push(c);
        }
    }

    /// The samples of `s` \[SI\].
    pub fn values(&self, s: Series) -> &[f64] {
        &self.cols[s as usize]
    }

    /// Points to draw for `s` over [t0, t1] \[s, display unit\]: the minimum and the maximum
    /// of each of `buckets` time buckets (in time order), so no peak is lost; all samples when
    /// they are few (see [`decimate`]). The display units are increasing linear maps of SI,
    /// so the extremes in SI are the extremes drawn.
    pub fn decimated(&self, s: Series, t0: f64, t1: f64, buckets: usize) -> Vec<[f64; 2]> {
        let mut pts = decimate(
            &self.t,
            self.values(s),
            &self.pyramids[s as usize],
            t0,
            t1,
            buckets,
        );
        to_display(s, &mut pts);
        pts
    }

    /// The five panes of the saved figure over [t0, t1], decimated to the figure's width,
    /// with `references` (legend, history: the window's pins) dashed under the run.
    pub fn figure_panes(
        &self,
        t0: f64,
        t1: f64,
        references: &[(String, &History)],
    ) -> Vec<hydropos_figures::plot::Pane> {
        Series::ALL
            .iter()
            .map(|&s| hydropos_figures::plot::Pane {
                title: s.title(),
                points: self.decimated(s, t0, t1, 1400),
                include_y: s.min_y_span().to_vec(),
                references: references
                    .iter()
                    .map(|(l, h)| (l.clone(), h.decimated(s, t0, t1, 1400)))
                    .collect(),
            })
            .collect()
    }

    /// The same by scanning every sample in view: the reference the tests hold
    /// [`Self::decimated`] to, and the benchmark's baseline.
    pub fn decimated_by_scan(&self, s: Series, t0: f64, t1: f64, buckets: usize) -> Vec<[f64; 2]> {
        let ys = self.values(s);
        let buckets = buckets.max(1);
        let (lo, hi) = match in_view(&self.t, t0, t1, buckets) {
            InView::Decimate(lo, hi) => (lo, hi),
            InView::Raw(lo, hi) => {
                let mut pts: Vec<[f64; 2]> = (lo..hi).map(|i| [self.t[i], ys[i]]).collect();
                to_display(s, &mut pts);
                return pts;
            }
        };
        let mut out = Vec::with_capacity(2 * buckets + 2);
        let span = (t1 - t0).max(f64::MIN_POSITIVE);
        let mut i = lo;
        while i < hi {
            let b = (((self.t[i] - t0) / span) * buckets as f64).floor();
            let mut j = i;
            let (mut imin, mut imax) = (i, i);
            while j < hi && (((self.t[j] - t0) / span) * buckets as f64).floor() == b {
                if ys[j] < ys[imin] {
                    imin = j;
                }
                if ys[j] > ys[imax] {
                    imax = j;
                }
                j += 1;
            }
            push_extremes(&self.t, &mut out, ys, imin, imax);
            i = j;
        }
        to_display(s, &mut out);
        out
    }
}

/// Points of `s` \[s, SI\] to its display unit.
fn to_display(s: Series, pts: &mut [[f64; 2]]) {
    for p in pts {
        p[1] = s.display(p[1]);
    }
}

/// The samples that draw [t0, t1] (one either side, so the line runs to the edges), and
/// whether there are too many for `buckets` to draw them all.
fn in_view(ts: &[f64], t0: f64, t1: f64, buckets: usize) -> InView {
    let lo = ts.partition_point(|&t| t < t0).saturating_sub(1);
    let hi = (ts.partition_point(|&t| t <= t1) + 1).min(ts.len());
    if hi <= lo || hi - lo <= 2 * buckets {
        InView::Raw(lo, hi.max(lo))
    } else {
        InView::Decimate(lo, hi)
    }
}

/// A bucket's minimum and maximum, in time order (one point when they coincide).
fn push_extremes(ts: &[f64], out: &mut Vec<[f64; 2]>, ys: &[f64], imin: usize, imax: usize) {
    let (a, c) = (imin.min(imax), imin.max(imax));
    out.push([ts[a], ys[a]]);
    if c != a {
        out.push([ts[c], ys[c]]);
    }
}

/// Points to draw of the series `ys` sampled at `ts` (with its min/max `pyramid`) over
/// [t0, t1]: the minimum and the maximum of each of `buckets` time buckets (in time order),
/// so no peak is lost; all samples when they are few. Each bucket's samples are found by
/// bisection and their extremes from the pyramid, so the cost grows with `buckets`, not with
/// the samples in view. The history's series and the bond-graph probes (`app::probes`) are
/// drawn through it.
pub fn decimate(
    ts: &[f64],
    ys: &[f64],
    pyramid: &MinMaxPyramid,
    t0: f64,
    t1: f64,
    buckets: usize,
) -> Vec<[f64; 2]> {
    let buckets = buckets.max(1);
    let (lo, hi) = match in_view(ts, t0, t1, buckets) {
        InView::Decimate(lo, hi) => (lo, hi),
        InView::Raw(lo, hi) => return (lo..hi).map(|i| [ts[i], ys[i]]).collect(),
    };
    let span = (t1 - t0).max(f64::MIN_POSITIVE);
    let bucket = |t: f64| (((t - t0) / span) * buckets as f64).floor();
    let tv = &ts[lo..hi];
    let mut out = Vec::with_capacity(2 * buckets + 4);
    let mut i = lo;
    while i < hi {
        // The samples of i's bucket: [i, j).
        let b = bucket(ts[i]);
        let j = i + tv[i - lo..].partition_point(|&t| bucket(t) <= b);
        let (imin, imax) = pyramid.extremes(ys, i, j.max(i + 1));
        push_extremes(ts, &mut out, ys, imin, imax);
        i = j.max(i + 1);
    }
    out
}

/// The history is a sink of the run: it keeps every sample.
impl hydropos_core::run::Sink for History {
    fn sample(
        &mut self,
        s: &hydropos_core::sim::Snapshot,
    ) -> Result<(), hydropos_core::run::SinkError> {
        self.push_si(s.t, &s.state);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hydropos_core::model::State;

    #[test]
    fn each_plot_shows_its_own_signal_in_display_units() {
        let titles: Vec<String> = Series::ALL.iter().map(|s| s.title()).collect();
        assert_eq!(
            titles,
            [
                "p1 − p2 [MPa]",
                "z [mm]",
                "v_z [m/s]",
                "spool y [mm]",
                "accumulator p_a [MPa]"
            ]
        );
        let mut h = History::default();
        let st = State {
            p1: 12e6,
            p2: 2e6,
            z: 0.04,
            v_z: 0.5,
            y: 1e-3,
            p_a: 3e6,
            ..State::default()
        };
        h.push_si(0.0, &st);
        // stored in SI ...
        let si: Vec<f64> = Series::ALL.iter().map(|&s| h.values(s)[0]).collect();
        assert_eq!(si, [10e6, 0.04, 0.5, 1e-3, 3e6]);
        // ... drawn in display units
        let v: Vec<f64> = Series::ALL
            .iter()
            .map(|&s| h.decimated(s, -1.0, 1.0, 10)[0][1])
            .collect();
        for (got, want) in v.iter().zip([10.0, 40.0, 0.5, 1.0, 3.0]) {
            assert!((got - want).abs() < 1e-12, "{v:?}");
        }
    }

    #[test]
    fn decimation_keeps_peaks_and_every_sample_is_kept() {
        let mut h = History::default();
        let n = 1_000_000;
        for k in 0..n {
            let t = k as f64 * 1e-4;
            let z = if k == 654_321 {
                0.5
            } else {
                (t * 3.0).sin() * 0.01
            };
            h.push_si(
                t,
                &State {
                    z,
                    ..State::default()
                },
            );
        }
        assert_eq!(h.len(), n);
        let pts = h.decimated(Series::Z, 0.0, 100.0, 800);
        assert!(pts.len() <= 1602, "{} points", pts.len());
        assert!(
            pts.iter().any(|p| (p[1] - 500.0).abs() < 1e-9),
            "the spike survives"
        );
        assert!(pts.windows(2).all(|w| w[0][0] <= w[1][0]));
        // a narrow window draws the raw samples
        let few = h.decimated(Series::Z, 10.0, 10.01, 800);
        assert!(few.len() >= 100 && few.len() <= 103);
    }

    #[test]
    fn decimation_equals_the_scan_at_every_zoom() {
        let mut h = History::default();
        for k in 0..200_000 {
            let t = k as f64 * 1e-4;
            let z = ((t * 7.0).sin() * 3.0).round() * 1e-3 + if k % 9973 == 0 { 0.02 } else { 0.0 };
            h.push_si(
                t,
                &State {
                    z,
                    ..State::default()
                },
            );
        }
        for (t0, t1, px) in [
            (0.0, 20.0, 1200),
            (0.0, 20.0, 7),
            (3.21, 3.9, 640),
            (-1.0, 25.0, 333),
            (19.5, 19.99995, 100),
            (7.0, 7.0001, 50),
        ] {
            assert_eq!(
                h.decimated(Series::Z, t0, t1, px),
                h.decimated_by_scan(Series::Z, t0, t1, px),
                "[{t0}, {t1}] at {px} px"
            );
        }
    }

    #[test]
    fn a_truncated_history_decimates_as_one_built_to_that_length() {
        let sample = |k: usize| State {
            z: ((k as f64) * 0.37).sin() * 1e-2,
            ..State::default()
        };
        let mut long = History::default();
        let mut short = History::default();
        for k in 0..50_000 {
            long.push_si(k as f64 * 1e-4, &sample(k));
            if k < 31_234 {
                short.push_si(k as f64 * 1e-4, &sample(k));
            }
        }
        long.truncate(31_234);
        assert_eq!(long.t, short.t);
        assert_eq!(
            long.decimated(Series::Z, 0.0, 5.0, 300),
            short.decimated(Series::Z, 0.0, 5.0, 300)
        );
        // and it grows on as the shorter one does
        long.push_si(4.0, &sample(1));
        short.push_si(4.0, &sample(1));
        assert_eq!(
            long.decimated(Series::Z, 0.0, 5.0, 300),
            short.decimated(Series::Z, 0.0, 5.0, 300)
        );
        assert_eq!(long.nearest(1.00004), Some(10_000));
        assert_eq!(long.nearest(-1.0), Some(0));
        assert_eq!(long.nearest(99.0), Some(long.len() - 1));
    }

    #[test]
    fn out_of_order_samples_are_refused() {
        let mut h = History::default();
        h.push_si(1.0, &State::default());
        h.push_si(0.5, &State::default());
        assert_eq!(h.len(), 1);
        assert!(h.decimated(Series::Dp, 2.0, 3.0, 10).len() <= 1);
    }
}

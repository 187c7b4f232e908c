//! A min/max pyramid over a growing series: the index of the smallest and of the largest value
//! of every block of 16, 64, 256, … samples, kept up to date as samples are appended. With it
//! the extremes of any index range cost O(log n) instead of a scan, so decimating 10^6 samples
//! for a plot costs a few microseconds per pixel column, every frame, at any zoom.
//!
//! Hand-written because the plotting crates decimate by scanning (or not at all), and this has
//! to keep the exact first-occurrence extremes the scan would find.

/// Samples per block of the lowest level.
const BASE: usize = 16;
/// Blocks of one level per block of the next.
const FAN: usize = 4;

/// `(argmin, argmax)` of a range.
pub type Extremes = (usize, usize);

/// The pyramid of one series (the samples themselves live with the caller).
#[derive(Debug, Clone, Default)]
pub struct MinMaxPyramid {
    /// `levels[k][j]`: extremes of samples `[j·b, (j+1)·b)` with `b = BASE·FAN^k`.
    levels: Vec<Vec<(u32, u32)>>,
}

/// The extremes of `a` and `b` (`a` before `b`), preferring the earlier on ties as a scan does.
fn merge(ys: &[f64], a: Extremes, b: Extremes) -> Extremes {
    (
        if ys[b.0] < ys[a.0] { b.0 } else { a.0 },
        if ys[b.1] > ys[a.1] { b.1 } else { a.1 },
    )
}

/// Extremes of `ys[lo..hi]` by a scan (`lo < hi`).
fn scan(ys: &[f64], lo: usize, hi: usize) -> Extremes {
    (lo + 1..hi).fold((lo, lo), |e, i| merge(ys, e, (i, i)))
}

impl MinMaxPyramid {
    pub fn clear(&mut self) {
        self.levels.clear();
    }

    fn block(k: usize) -> usize {
        BASE * FAN.pow(k as u32)
    }

    /// Call after each sample appended to `ys`.
    pub fn push(&mut self, ys: &[f64]) {
        let n = ys.len();
        if n == 0 || !n.is_multiple_of(BASE) {
            return;
        }
        let e = scan(ys, n - BASE, n);
        let mut entry = (e.0 as u32, e.1 as u32);
        let mut k = 0;
        loop {
            if self.levels.len() <= k {
                self.levels.push(Vec::new());
            }
            let level = &mut self.levels[k];
            level.push(entry);
            if !level.len().is_multiple_of(FAN) {
                return;
            }
            let last = &level[level.len() - FAN..];
            let e = last
                .iter()
                .skip(1)
                .fold((last[0].0 as usize, last[0].1 as usize), |e, &(a, b)| {
                    merge(ys, e, (a as usize, b as usize))
                });
            entry = (e.0 as u32, e.1 as u32);
            k += 1;
        }
    }

    /// Extremes of `ys[lo..hi]` (`lo < hi ≤ ys.len()`), equal to a scan's.
    pub fn extremes(&self, ys: &[f64], lo: usize, hi: usize) -> Extremes {
        debug_assert!(lo < hi && hi <= ys.len());
        let mut i = lo;
        let mut acc: Option<Extremes> = None;
        let add = |acc: &mut Option<Extremes>, e: Extremes| {
            *acc = Some(match *acc {
                Some(a) => merge(ys, a, e),
                None => e,
            });
        };
        while i < hi {
            // The largest whole block that starts at i and ends by hi.
            let mut best = None;
            for (k, level) in self.levels.iter().enumerate() {
                let b = Self::block(k);
                if !i.is_multiple_of(b) || i + b > hi || i / b >= level.len() {
                    break;
                }
                best = Some((b, level[i / b]));
            }
            match best {
                Some((b, (a, c))) => {
                    add(&mut acc, (a as usize, c as usize));
                    i += b;
                }
                None => {
                    // Raw samples up to the next block boundary (or hi).
                    let end = ((i / BASE + 1) * BASE).min(hi);
                    add(&mut acc, scan(ys, i, end));
                    i = end;
                }
            }
        }
        acc.unwrap_or((lo, lo))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extremes_equal_a_scan_for_every_range() {
        // Plateaus (ties) and a slow wave, so first-occurrence rules matter.
        let ys: Vec<f64> = (0..3000)
            .map(|i| ((i as f64 * 0.037).sin() * 4.0).round() + if i == 1777 { 9.0 } else { 0.0 })
            .collect();
        let mut p = MinMaxPyramid::default();
        for n in 1..=ys.len() {
            p.push(&ys[..n]);
        }
        let mut checked = 0;
        for lo in (0..ys.len()).step_by(7) {
            for hi in (lo + 1..=ys.len()).step_by(13) {
                assert_eq!(p.extremes(&ys, lo, hi), scan(&ys, lo, hi), "[{lo}, {hi})");
                checked += 1;
            }
        }
        assert!(checked > 40_000);
        assert_eq!(p.extremes(&ys, 0, ys.len()).1, 1777);
    }
}

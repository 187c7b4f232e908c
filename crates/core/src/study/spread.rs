//! A tolerance study's spread: each quality factor of the runs' first move, its mean, sample
//! standard deviation, range and histogram — what `hydropos sweep --samples` prints and the
//! window's Study panel draws, from one place.

use crate::analysis::paper::FactorRow;
use crate::study::run::Row;

/// The spread of one factor over the runs that ran.
#[derive(Debug, Clone, PartialEq)]
pub struct Spread {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    pub min: f64,
    pub max: f64,
    /// The histogram: each bin's left edge, its width and its count.
    pub bins: Vec<(f64, f64, usize)>,
}

/// The first move's `row` factor of every run that ran and has it defined.
pub fn values(rows: &[&Row], row: &FactorRow) -> Vec<f64> {
    rows.iter()
        .filter_map(|r| r.outcome.as_ref().ok())
        .filter_map(|m| m.first())
        .filter_map(|m| m.factor(row))
        .filter(|v| v.is_finite())
        .collect()
}

/// Mean, sample standard deviation (as `sweep` prints it), range and histogram of `v`:
/// Sturges' number of bins (5 to 20) over the range.
pub fn spread(v: &[f64]) -> Option<Spread> {
    if v.is_empty() {
        return None;
    }
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n.max(2) - 1) as f64).sqrt();
    let (min, max) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let k = ((n as f64).log2().ceil() as usize + 1).clamp(5, 20);
    let width = if max > min {
        (max - min) / k as f64
    } else {
        // every run the same: one bin a tenth of the value wide (or 1)
        (0.1 * max.abs()).max(1e-12)
    };
    let mut bins: Vec<(f64, f64, usize)> =
        (0..k).map(|i| (min + i as f64 * width, width, 0)).collect();
    for &x in v {
        let i = (((x - min) / width) as usize).min(k - 1);
        bins[i].2 += 1;
    }
    Some(Spread {
        n,
        mean,
        sd,
        min,
        max,
        bins,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The histogram holds every value once, over the range; the mean and sd are the
    /// sample's.
    #[test]
    fn the_histogram_counts_every_run_once() {
        let v: Vec<f64> = (0..50).map(|k| f64::from(k) * 0.1).collect();
        let s = spread(&v).unwrap();
        assert_eq!(s.bins.iter().map(|b| b.2).sum::<usize>(), 50);
        assert_eq!(s.bins.len(), 7, "Sturges: ceil(log2 50) + 1");
        assert!((s.mean - 2.45).abs() < 1e-12);
        assert!((s.min, s.max) == (0.0, 4.9));
        let same = spread(&[2.0, 2.0, 2.0]).unwrap();
        assert_eq!(same.bins.iter().map(|b| b.2).sum::<usize>(), 3);
        assert!(spread(&[]).is_none());
    }
}

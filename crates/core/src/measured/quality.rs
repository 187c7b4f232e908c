//! Quality factors of a measured move, by the model's rules, after a noise filter.
//!
//! The filter is a centred moving average of z over [`FILTER_WINDOW`] (5 ms), taken over
//! time, not samples, so uneven sampling works. Why this one: it is zero-phase (a centred
//! window shifts no edge, so T and t_p are not delayed as by a causal filter), it cuts white
//! noise by √(samples in 5 ms) (0.02 mm at 1 kHz becomes 0.009 mm), and 5 ms is short beside
//! the move's own time scales (T ≈ 30 ms, an overshoot bump of tens of ms), so the peak of the
//! overshoot loses well under 1 % of its height. Unfiltered, the overshoot (a maximum) and the
//! setting time (the last exit from a ±2 % band) are biased upwards by every noise spike. At
//! the ends of the record the window is cut to the samples there are (one-sided); the piston
//! is at rest at both ends of a move, where that costs nothing.

use crate::analysis::quality::{quality_factors, QualityFactors};
use crate::scenario::moves::Move;

use super::{interpolate, Measurement, SignalId};

/// Width of the centred moving average applied to measured z before its quality factors
/// are computed \[s\].
pub const FILTER_WINDOW: f64 = 5e-3;

/// The measurement's `(t, z)` after the centred moving average over [`FILTER_WINDOW`]
/// (None if z is not measured).
pub fn filtered_z(m: &Measurement) -> Option<Vec<(f64, f64)>> {
    let z = m.column(SignalId::Z)?;
    let t = &m.t;
    let half = FILTER_WINDOW / 2.0;
    let (mut lo, mut hi, mut sum) = (0usize, 0usize, 0.0f64);
    let mut out = Vec::with_capacity(t.len());
    for (i, &ti) in t.iter().enumerate() {
        // The window [ti − half, ti + half]: move its ends with two pointers (O(n)).
        while hi < t.len() && t[hi] <= ti + half * (1.0 + 1e-9) {
            sum += z[hi];
            hi += 1;
        }
        while lo < i && t[lo] < ti - half * (1.0 + 1e-9) {
            sum -= z[lo];
            lo += 1;
        }
        let n = (hi - lo).max(1) as f64;
        out.push((ti, sum / n));
    }
    Some(out)
}

/// A simulated move's window and the measurement's quality factors in it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MeasuredMove {
    pub from: Option<u8>,
    pub to: u8,
    pub t_start: f64,
    pub t_end: f64,
    /// Measured samples inside the window.
    pub samples: usize,
    /// None when the window holds fewer than 2 measured samples.
    pub factors: Option<QualityFactors>,
}

/// The measurement's quality factors over each move of a run: the move's window (from the
/// switching instant to the next change) and target, z filtered as [`filtered_z`] says, and
/// the rules of [`quality_factors`]. Empty if z is not measured.
pub fn move_factors(m: &Measurement, moves: &[Move]) -> Vec<MeasuredMove> {
    let Some(fz) = filtered_z(m) else {
        return Vec::new();
    };
    let (ts, zs): (Vec<f64>, Vec<f64>) = fz.iter().copied().unzip();
    moves
        .iter()
        .map(|mv| {
            let inside: Vec<(f64, f64)> = fz
                .iter()
                .copied()
                .filter(|&(t, _)| t >= mv.t_start - 1e-12 && t <= mv.t_end + 1e-12)
                .collect();
            let factors = if inside.len() >= 2 {
                // The position at the switch: the filtered signal there, or its first sample.
                let z_start = interpolate(&ts, &zs, mv.t_start).unwrap_or(inside[0].1);
                let mut trace = Vec::with_capacity(inside.len() + 1);
                if inside[0].0 > mv.t_start {
                    trace.push((mv.t_start, z_start));
                }
                trace.extend(inside.iter().copied());
                Some(quality_factors(&trace, mv.t_start, z_start, mv.z_target))
            } else {
                None
            };
            MeasuredMove {
                from: mv.from,
                to: mv.to,
                t_start: mv.t_start,
                t_end: mv.t_end,
                samples: inside.len(),
                factors,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_average_is_centred_and_cuts_noise() {
        // A ramp is kept exactly by a centred average (away from the ends).
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-3).collect();
        let z: Vec<f64> = t.iter().map(|t| 2.0 * t).collect();
        let m = Measurement {
            origin: "x".into(),
            t: t.clone(),
            columns: vec![super::super::Column {
                signal: SignalId::Z,
                values: z.clone(),
            }],
        };
        let f = filtered_z(&m).unwrap();
        for k in 3..97 {
            assert!((f[k].1 - z[k]).abs() < 1e-12, "{k}: {:?}", f[k]);
        }
        // Alternating ±1 noise averages to ±1/5 over five samples.
        let m2 = Measurement {
            columns: vec![super::super::Column {
                signal: SignalId::Z,
                values: (0..100)
                    .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
                    .collect(),
            }],
            ..m
        };
        let f2 = filtered_z(&m2).unwrap();
        assert!((f2[50].1.abs() - 0.2).abs() < 1e-12, "{:?}", f2[50]);
    }
}

//! Even resampling of a signal given at increasing times, by linear interpolation.

/// The values of the piecewise-linear signal (`t`, `y`) (t increasing) at `from + k·dt` for
/// every k with from + k·dt ≤ to, within the signal's span.
pub fn resample(t: &[f64], y: &[f64], from: f64, to: f64, dt: f64) -> Vec<f64> {
    let n = t.len().min(y.len());
    if n == 0 || dt.is_nan() || dt <= 0.0 {
        return Vec::new();
    }
    let (lo, hi) = (from.max(t[0]), to.min(t[n - 1]));
    if hi < lo {
        return Vec::new();
    }
    let count = ((hi - lo) / dt + 1e-9).floor() as usize + 1;
    let mut out = Vec::with_capacity(count);
    let mut j = 0;
    for k in 0..count {
        let tk = lo + k as f64 * dt;
        while j + 2 < n && t[j + 1] < tk {
            j += 1;
        }
        let (t0, t1) = (t[j], t[(j + 1).min(n - 1)]);
        let (y0, y1) = (y[j], y[(j + 1).min(n - 1)]);
        let v = if t1 > t0 {
            y0 + (y1 - y0) * ((tk - t0) / (t1 - t0)).clamp(0.0, 1.0)
        } else {
            y0
        };
        out.push(v);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uneven_samples_are_interpolated_onto_the_grid() {
        let t = [0.0, 0.1, 0.35, 1.0];
        let y = [0.0, 1.0, 3.5, 10.0];
        let r = resample(&t, &y, 0.0, 1.0, 0.25);
        assert_eq!(r.len(), 5);
        for (k, v) in r.iter().enumerate() {
            assert!((v - 2.5 * k as f64).abs() < 1e-12, "{r:?}");
        }
    }
}

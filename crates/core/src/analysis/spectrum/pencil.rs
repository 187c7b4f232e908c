//! Damped sinusoids fitted to a window of samples by the matrix pencil method (Hua and
//! Sarkar 1990): y_k ≈ Σ_i R_i·z_i^k with z_i = exp(λ_i·dt).
//!
//! The Hankel matrix of the samples (rows of L + 1 samples) is reduced to its M largest
//! singular vectors, where M is the number of singular values standing clearly above the
//! noise floor (the median singular value: white noise spreads its power evenly over all of
//! them, a damped sinusoid puts its own into two); the poles z_i are the eigenvalues of the
//! pencil of the reduced vectors shifted by one sample, the R_i a least-squares fit. Real
//! poles (a drift, an offset, a slow exponential) and poles above the Nyquist frequency's
//! 0.9 are no oscillation and are not reported; nor are pairs with less than
//! [`MIN_AMPLITUDE_SHARE`] of the largest pair's amplitude (the noise the order let in).

use nalgebra::{Complex, DMatrix, DVector};

/// The most samples the fit looks at: a longer window is decimated (block means, an FIR
/// filter, which changes the amplitudes a little but not the poles) down to this.
pub const MAX_FIT_SAMPLES: usize = 2048;
/// The largest pencil parameter L (the Hankel rows' length less one): N/3 is best for noise,
/// but the SVD's cost grows with L²; 100 leaves room for 40 modes.
pub const MAX_PENCIL: usize = 100;
/// A singular value counts as signal when it stands this many times above the median.
pub const NOISE_FACTOR: f64 = 6.0;
/// ... and above this share of the largest (what double precision resolves).
pub const MIN_SINGULAR: f64 = 1e-10;
/// The most poles the fit keeps.
pub const MAX_ORDER: usize = 40;
/// Pairs with less than this share of the largest pair's amplitude are not reported.
pub const MIN_AMPLITUDE_SHARE: f64 = 0.01;

/// A damped sinusoid A·e^(−ζω t)·cos(ω_d t + φ), t from the window's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FittedMode {
    /// The damped frequency ω_d / 2π \[Hz\].
    pub freq_hz: f64,
    /// The damping ratio ζ = −Re λ / |λ|.
    pub zeta: f64,
    /// A, in the signal's unit.
    pub amplitude: f64,
    /// φ \[rad\].
    pub phase: f64,
    /// λ = Re λ + i·ω_d \[1/s\].
    pub re: f64,
    pub im: f64,
}

/// What a fit found: the modes (largest amplitude first) and how many poles it used.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    pub modes: Vec<FittedMode>,
    /// The model order M chosen from the singular values.
    pub order: usize,
    /// The sample interval the fit worked at (after any decimation) \[s\].
    pub dt: f64,
}

/// `y` in block means of `q` samples (the last, partial block dropped).
fn decimate(y: &[f64], q: usize) -> Vec<f64> {
    y.chunks_exact(q)
        .map(|c| c.iter().sum::<f64>() / q as f64)
        .collect()
}

/// The damped sinusoids of `y` sampled every `dt` (detrend it first: a line is a double pole
/// at z = 1, which the pencil resolves poorly).
pub fn fit(y: &[f64], dt: f64) -> Fit {
    let q = y.len().div_ceil(MAX_FIT_SAMPLES).max(1);
    let (y, dt) = if q > 1 {
        (decimate(y, q), dt * q as f64)
    } else {
        (y.to_vec(), dt)
    };
    let n = y.len();
    let empty = Fit {
        modes: Vec::new(),
        order: 0,
        dt,
    };
    if n < 8 || y.iter().all(|v| *v == 0.0) || !y.iter().all(|v| v.is_finite()) {
        return empty;
    }
    let l = (n / 3).clamp(2, MAX_PENCIL);
    let rows = n - l;
    let h = DMatrix::from_fn(rows, l + 1, |i, j| y[i + j]);
    let svd = h.svd(false, true);
    let Some(vt) = svd.v_t else { return empty };
    let s = &svd.singular_values;
    let s0 = s.iter().copied().fold(0.0, f64::max);
    let mut sorted: Vec<f64> = s.iter().copied().collect();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let order = s
        .iter()
        .filter(|&&v| v > NOISE_FACTOR * median && v > MIN_SINGULAR * s0)
        .count()
        .min(MAX_ORDER)
        .min(l);
    if order == 0 {
        return empty;
    }
    // the M leading right singular vectors as columns, (L+1) × M; V1 drops the last row,
    // V2 the first: their pencil's eigenvalues are the poles
    let v = vt.rows(0, order).transpose();
    let v1 = v.rows(0, l).into_owned();
    let v2 = v.rows(1, l).into_owned();
    let Ok(pinv) = v1.pseudo_inverse(1e-12) else {
        return empty;
    };
    let poles: Vec<Complex<f64>> = (pinv * v2).complex_eigenvalues().iter().copied().collect();
    // amplitudes: least squares of the Vandermonde system y_k = Σ R_i z_i^k
    let vand = DMatrix::from_fn(n, poles.len(), |k, i| poles[i].powu(k as u32));
    let b = DVector::from_iterator(n, y.iter().map(|v| Complex::new(*v, 0.0)));
    let Ok(r) = vand.svd(true, true).solve(&b, 1e-12) else {
        return empty;
    };
    let nyquist = 0.5 / dt;
    let mut modes: Vec<FittedMode> = poles
        .iter()
        .zip(r.iter())
        .filter(|(z, _)| z.im > 0.0 && z.norm() > 0.0)
        .map(|(z, r)| {
            let lambda = z.ln() / dt;
            let mag = lambda.norm();
            FittedMode {
                freq_hz: lambda.im / std::f64::consts::TAU,
                zeta: if mag > 0.0 { -lambda.re / mag } else { 0.0 },
                amplitude: 2.0 * r.norm(),
                phase: r.arg(),
                re: lambda.re,
                im: lambda.im,
            }
        })
        .filter(|m| m.freq_hz < 0.9 * nyquist && m.amplitude.is_finite())
        .collect();
    modes.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    let big = modes.first().map_or(0.0, |m| m.amplitude);
    modes.retain(|m| m.amplitude >= MIN_AMPLITUDE_SHARE * big);
    Fit { modes, order, dt }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_clean_damped_sinusoid_comes_back_exactly() {
        let (dt, f, zeta, a, phi) = (1e-4, 300.0, 0.05, 2.0, 0.4);
        let w = std::f64::consts::TAU * f / (1.0f64 - zeta * zeta).sqrt();
        let y: Vec<f64> = (0..600)
            .map(|k| {
                let t = k as f64 * dt;
                a * (-zeta * w * t).exp() * ((w * (1.0 - zeta * zeta).sqrt()) * t + phi).cos()
            })
            .collect();
        let fit = fit(&y, dt);
        assert_eq!(fit.order, 2, "{fit:?}");
        let m = fit.modes[0];
        assert!((m.freq_hz - f).abs() < 1e-6 * f, "{m:?}");
        assert!((m.zeta - zeta).abs() < 1e-6 * zeta, "{m:?}");
        assert!((m.amplitude - a).abs() < 1e-6, "{m:?}");
        assert!((m.phase - phi).abs() < 1e-6, "{m:?}");
    }
}

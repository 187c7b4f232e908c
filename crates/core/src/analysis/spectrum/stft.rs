//! The short-time amplitude spectrum of a signal over a run (a spectrogram): the ringing's
//! frequency as it moves with the piston (issue 22, item 2).
//!
//! Each segment of `segment` samples, `hop` apart, is detrended, windowed and transformed as
//! [`super::amplitude_spectrum`] does one window ([`super::fft`]), so a sinusoid of amplitude
//! A on a bin shows A in every segment it fills. The segment's time is its centre.

use super::fft::{apply_window, detrend, Window};
use realfft::RealFftPlanner;

/// A spectrogram: `amplitude[k][j]` at time `t[k]` and frequency `freq_hz[j]`, in the
/// signal's unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrogram {
    /// Each segment's centre \[s\].
    pub t: Vec<f64>,
    pub freq_hz: Vec<f64>,
    pub amplitude: Vec<Vec<f64>>,
    /// The segment's length \[s\] (its frequency resolution is 1 / this).
    pub segment_s: f64,
}

/// The spectrogram of `y`, sampled every `dt` from `t0`, in segments of `segment` samples
/// (≥ 4) every `hop` samples (≥ 1), weighed by `window`. Empty when `y` is shorter than a
/// segment.
pub fn spectrogram(
    y: &[f64],
    dt: f64,
    t0: f64,
    segment: usize,
    hop: usize,
    window: Window,
) -> Spectrogram {
    let segment = segment.max(4);
    let hop = hop.max(1);
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(segment);
    let mut out = fft.make_output_vec();
    let mut buf = vec![0.0; segment];
    let df = 1.0 / (segment as f64 * dt);
    let freq_hz: Vec<f64> = (0..out.len()).map(|j| j as f64 * df).collect();
    let (mut t, mut amplitude) = (Vec::new(), Vec::new());
    let mut start = 0;
    while start + segment <= y.len() {
        buf.copy_from_slice(&y[start..start + segment]);
        detrend(&mut buf);
        let gain = apply_window(&mut buf, window);
        let ok = fft.process(&mut buf, &mut out).is_ok() && gain > 0.0;
        let row = out
            .iter()
            .enumerate()
            .map(|(j, c)| {
                let one_sided = if j == 0 || (segment.is_multiple_of(2) && j == segment / 2) {
                    1.0
                } else {
                    2.0
                };
                if ok {
                    one_sided * c.norm() / gain
                } else {
                    0.0
                }
            })
            .collect();
        t.push(t0 + (start as f64 + 0.5 * (segment - 1) as f64) * dt);
        amplitude.push(row);
        start += hop;
    }
    Spectrogram {
        t,
        freq_hz,
        amplitude,
        segment_s: segment as f64 * dt,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chirp_s_ridge_follows_its_frequency() {
        // f(t) = f0 + k·t from 200 Hz to 1200 Hz over 1 s, on a drift
        let (dt, n, f0, k) = (1e-4, 10_000, 200.0, 1000.0);
        let y: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                let phase = std::f64::consts::TAU * (f0 * t + 0.5 * k * t * t);
                2.0 * phase.sin() + 5.0 * t
            })
            .collect();
        let s = spectrogram(&y, dt, 0.0, 400, 100, Window::Hann);
        assert_eq!(s.t.len(), (n - 400) / 100 + 1);
        assert!((s.segment_s - 0.04).abs() < 1e-12);
        let df = s.freq_hz[1];
        for (t, row) in s.t.iter().zip(&s.amplitude) {
            let j = (1..row.len())
                .max_by(|a, b| row[*a].total_cmp(&row[*b]))
                .unwrap();
            let want = f0 + k * t;
            assert!(
                (s.freq_hz[j] - want).abs() <= df,
                "t {t}: ridge at {} Hz, the chirp at {want} Hz",
                s.freq_hz[j]
            );
            // the chirp moves 40 Hz in a segment, under two 25 Hz bins: most of its amplitude
            assert!(row[j] > 1.0 && row[j] < 2.1, "t {t}: {}", row[j]);
        }
        assert!(spectrogram(&y[..100], dt, 0.0, 400, 100, Window::Hann)
            .t
            .is_empty());
    }
}

//! The detrended, windowed amplitude spectrum of an evenly sampled signal, and its peaks.

use realfft::RealFftPlanner;

/// The window the samples are weighed with before the transform.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Window {
    /// von Hann: side lobes fall fast, so a small peak beside a large one stays visible.
    Hann,
    /// Rectangular: the narrowest main lobe, for a signal periodic in the window.
    Rect,
}

impl Window {
    /// The window's weight of sample k of n.
    pub fn weight(self, k: usize, n: usize) -> f64 {
        match self {
            Window::Rect => 1.0,
            Window::Hann if n > 1 => {
                0.5 - 0.5 * (std::f64::consts::TAU * k as f64 / (n - 1) as f64).cos()
            }
            Window::Hann => 1.0,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Window::Hann => "hann",
            Window::Rect => "rect",
        }
    }
}

/// The least-squares line a + b·k through the samples, subtracted in place (a drift and an
/// offset would otherwise leak into the low bins through the window).
pub fn detrend(y: &mut [f64]) {
    let n = y.len();
    if n < 2 {
        y.iter_mut().for_each(|v| *v = 0.0);
        return;
    }
    let nf = n as f64;
    let km = (nf - 1.0) / 2.0;
    let ym = y.iter().sum::<f64>() / nf;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, v) in y.iter().enumerate() {
        let dk = k as f64 - km;
        sxy += dk * (v - ym);
        sxx += dk * dk;
    }
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    for (k, v) in y.iter_mut().enumerate() {
        *v -= ym + b * (k as f64 - km);
    }
}

/// Weighs `x` by `window` in place; returns the window's coherent gain Σw.
pub fn apply_window(x: &mut [f64], window: Window) -> f64 {
    let n = x.len();
    match window {
        // a single sample has no window to fall off in (as `weight`)
        Window::Rect => n as f64,
        Window::Hann if n < 2 => n as f64,
        Window::Hann => {
            // cos(2πk/(n−1)) by rotation, re-seeded exactly every block: a million cos()
            // calls would cost as much as the transform itself
            let step = std::f64::consts::TAU / (n.max(2) - 1) as f64;
            let (ds, dc) = step.sin_cos();
            let mut gain = 0.0;
            for (b, block) in x.chunks_mut(1024).enumerate() {
                let (mut s, mut c) = ((b * 1024) as f64 * step).sin_cos();
                for v in block {
                    let w = 0.5 - 0.5 * c;
                    gain += w;
                    *v *= w;
                    (s, c) = (s * dc + c * ds, c * dc - s * ds);
                }
            }
            gain
        }
    }
}

/// An amplitude spectrum: bin frequencies and amplitudes in the signal's unit (a sinusoid of
/// amplitude A on a bin shows A there).
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    pub freq_hz: Vec<f64>,
    pub amplitude: Vec<f64>,
}

/// The one-sided amplitude spectrum of `y` (detrended here) sampled every `dt`, windowed by
/// `window`, scaled by the window's coherent gain Σw.
pub fn amplitude_spectrum(y: &[f64], dt: f64, window: Window) -> Spectrum {
    let mut x = y.to_vec();
    detrend(&mut x);
    spectrum_of_detrended(x, dt, window)
}

/// [`amplitude_spectrum`] of samples detrended already (taken over as the transform's buffer).
pub fn spectrum_of_detrended(mut x: Vec<f64>, dt: f64, window: Window) -> Spectrum {
    let n = x.len();
    if n == 0 {
        return Spectrum {
            freq_hz: Vec::new(),
            amplitude: Vec::new(),
        };
    }
    let gain = apply_window(&mut x, window);
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut out = fft.make_output_vec();
    // realfft fails only on buffers of the wrong length, which these are not
    let ok = fft.process(&mut x, &mut out).is_ok();
    let df = 1.0 / (n as f64 * dt);
    let freq_hz = (0..out.len()).map(|k| k as f64 * df).collect();
    let amplitude = out
        .iter()
        .enumerate()
        .map(|(k, c)| {
            // one-sided: every bin but DC and (even n) Nyquist holds half of the power
            let one_sided = if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
                1.0
            } else {
                2.0
            };
            if ok && gain > 0.0 {
                one_sided * c.norm() / gain
            } else {
                0.0
            }
        })
        .collect();
    Spectrum { freq_hz, amplitude }
}

/// A peak of a spectrum: its frequency refined by a parabola through the log amplitudes of
/// the bin and its neighbours, and the bin's amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    pub freq_hz: f64,
    pub amplitude: f64,
}

/// A local maximum counts as a peak when it reaches this share of the largest one.
pub const PEAK_SHARE: f64 = 0.01;

/// The spectrum's peaks, largest first, at most `max` of them (DC is no peak).
pub fn peaks(s: &Spectrum, max: usize) -> Vec<Peak> {
    let a = &s.amplitude;
    let top = a.iter().skip(1).copied().fold(0.0, f64::max);
    if a.len() < 3 || top <= 0.0 {
        return Vec::new();
    }
    let df = s.freq_hz.get(1).copied().unwrap_or(0.0);
    let mut out: Vec<Peak> = (1..a.len() - 1)
        .filter(|&k| a[k] > a[k - 1] && a[k] >= a[k + 1] && a[k] >= PEAK_SHARE * top)
        .map(|k| {
            let (l, c, r) = (a[k - 1].ln(), a[k].ln(), a[k + 1].ln());
            let den = l - 2.0 * c + r;
            let shift = if den.is_finite() && den < 0.0 {
                (0.5 * (l - r) / den).clamp(-0.5, 0.5)
            } else {
                0.0
            };
            Peak {
                freq_hz: s.freq_hz[k] + shift * df,
                amplitude: a[k],
            }
        })
        .collect();
    out.sort_by(|x, y| y.amplitude.total_cmp(&x.amplitude));
    out.truncate(max);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hann_weights_by_rotation_are_the_window_s() {
        for n in [1, 2, 7, 1024, 5000] {
            let mut x = vec![1.0; n];
            let gain = apply_window(&mut x, Window::Hann);
            let mut sum = 0.0;
            for (k, v) in x.iter().enumerate() {
                let w = Window::Hann.weight(k, n);
                sum += w;
                assert!((v - w).abs() < 1e-12, "n {n}, k {k}: {v} vs {w}");
            }
            assert!((gain - sum).abs() < 1e-9, "n {n}");
        }
    }

    #[test]
    fn a_sinusoid_on_a_bin_shows_its_amplitude_and_frequency() {
        let (n, dt) = (1000, 1e-3);
        // 50 Hz: 50 cycles in the 1 s window, on bin 50; with a drift the detrend removes
        let y: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                2.5 * (std::f64::consts::TAU * 50.0 * t).sin() + 3.0 + 7.0 * t
            })
            .collect();
        let s = amplitude_spectrum(&y, dt, Window::Rect);
        assert!((s.amplitude[50] - 2.5).abs() < 0.02, "{}", s.amplitude[50]);
        let p = peaks(&amplitude_spectrum(&y, dt, Window::Hann), 3);
        assert!((p[0].freq_hz - 50.0).abs() < 0.05, "{p:?}");
        assert!((p[0].amplitude - 2.5).abs() < 0.05, "{p:?}");
    }
}

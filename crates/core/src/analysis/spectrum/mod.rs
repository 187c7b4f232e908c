//! The spectrum and the damping of a signal, of a run or of a measurement (issue 22): the
//! detrended amplitude spectrum and its peaks ([`fft`]), and the damped sinusoids fitted to
//! the window by the matrix pencil ([`pencil`]); the short-time spectrum over a run
//! ([`stft`]). The samples are resampled evenly first
//! ([`mod@resample`]): a measurement's time stamps need not be.

pub mod fft;
pub mod pencil;
pub mod resample;
pub mod stft;

pub use fft::{amplitude_spectrum, detrend, peaks, Peak, Spectrum, Window};
pub use pencil::{fit, Fit, FittedMode};
pub use resample::resample;
pub use stft::{spectrogram, Spectrogram};

/// The fewest samples a window must hold for a spectrum and a fit.
pub const MIN_SAMPLES: usize = 16;

/// Everything `hydropos spectrum` reports of one window.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    pub spectrum: Spectrum,
    /// The largest peaks, largest first.
    pub peaks: Vec<Peak>,
    pub fit: Fit,
}

/// The spectrum, its peaks (at most `max_peaks`) and the fit of evenly sampled `y`.
pub fn analyse(y: &[f64], dt: f64, window: Window, max_peaks: usize) -> Analysis {
    let mut d = y.to_vec();
    detrend(&mut d);
    // the fit reads the detrended samples before the transform takes them over
    let fit = fit(&d, dt);
    let spectrum = fft::spectrum_of_detrended(d, dt, window);
    let peaks = peaks(&spectrum, max_peaks);
    Analysis {
        spectrum,
        peaks,
        fit,
    }
}

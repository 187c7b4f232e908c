//! The spectrum and the damped-sinusoid fit (issue 22): a synthetic signal of two damped
//! modes with noise and drift comes back within 1 % in frequency and 10 % in ζ, the drift and
//! the noise reported as no mode.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use hydropos_core::analysis::spectrum::{self, Window};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// (f [Hz], ζ, amplitude, phase) of the two modes.
const MODES: [(f64, f64, f64, f64); 2] = [(150.0, 0.03, 1.0, 0.3), (1200.0, 0.06, 0.6, -1.1)];

fn signal(seed: u64, noise: f64, n: usize, dt: f64) -> Vec<f64> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, noise).unwrap();
    (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            let modes: f64 = MODES
                .iter()
                .map(|&(f, z, a, phi)| {
                    let wd = std::f64::consts::TAU * f;
                    let w = wd / (1.0 - z * z).sqrt();
                    a * (-z * w * t).exp() * (wd * t + phi).cos()
                })
                .sum();
            // drift: an offset, a slope and a slow exponential (a piston creeping, a
            // pressure settling)
            let drift = 0.4 + 3.0 * t + 0.5 * (-t / 0.04).exp();
            modes + drift + normal.sample(&mut rng)
        })
        .collect()
}

#[test]
fn two_damped_modes_with_noise_and_drift_come_back() {
    let (n, dt) = (2000, 5e-5);
    for seed in 0..5 {
        // noise at 1 % of the larger mode's amplitude
        let y = signal(seed, 0.01, n, dt);
        let a = spectrum::analyse(&y, dt, Window::Hann, 8);
        assert_eq!(
            a.fit.modes.len(),
            2,
            "seed {seed}: {:?} (order {})",
            a.fit.modes,
            a.fit.order
        );
        for &(f, z, amp, _) in &MODES {
            let m = a
                .fit
                .modes
                .iter()
                .min_by(|x, y| (x.freq_hz - f).abs().total_cmp(&(y.freq_hz - f).abs()))
                .unwrap();
            eprintln!(
                "seed {seed}: {f} Hz ζ {z}: fitted {:.3} Hz ζ {:.4} A {:.3}",
                m.freq_hz, m.zeta, m.amplitude
            );
            assert!(
                (m.freq_hz - f).abs() < 0.01 * f,
                "seed {seed}: {m:?} for {f} Hz"
            );
            assert!((m.zeta - z).abs() < 0.1 * z, "seed {seed}: {m:?} for ζ {z}");
            assert!(
                (m.amplitude - amp).abs() < 0.2 * amp,
                "seed {seed}: {m:?} for A {amp}"
            );
        }
        // the spectrum's peaks lie at the two modes: with a rectangular window, since von
        // Hann's weighs the start, where the fast mode rings, down to nothing
        let rect = spectrum::analyse(&y, dt, Window::Rect, 8);
        assert_eq!(
            rect.fit, a.fit,
            "the fit does not depend on the spectrum's window"
        );
        for &(f, ..) in &MODES {
            assert!(
                rect.peaks
                    .iter()
                    .any(|p| (p.freq_hz - f).abs() < 2.0 / (n as f64 * dt)),
                "seed {seed}: no peak at {f} Hz: {:?}",
                rect.peaks
            );
        }
    }
}

#[test]
fn noise_and_drift_alone_are_no_mode() {
    let (n, dt) = (2000, 5e-5);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let normal = Normal::new(0.0, 0.01).unwrap();
    let y: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            0.4 + 3.0 * t + 0.5 * (-t / 0.04).exp() + normal.sample(&mut rng)
        })
        .collect();
    let a = spectrum::analyse(&y, dt, Window::Hann, 8);
    assert!(
        a.fit.modes.is_empty(),
        "{:?} (order {})",
        a.fit.modes,
        a.fit.order
    );
}

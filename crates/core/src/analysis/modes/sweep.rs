//! The frequency response measured on the nonlinear model by a simulated sine sweep (issue 22,
//! item 3; Hopsan's transfer-function analysis done right): at each frequency f the run is
//! continued from its state at T twice, once as it is and once with the input driven by
//! u(t) = a·sin(2πf(t − T)) ([`Excitation`], its amplitude ramped up over the first
//! [`RAMP_CYCLES`] cycles), the controls held at T's as the linearisation holds them. The output's **difference** between the two runs is the response to the input:
//! the move's own travel (the state at T is no equilibrium while the piston slides) cancels.
//!
//! Both runs are stepped at a relative tolerance of at most [`SWEEP_RTOL`]: the response is
//! the difference of two runs, a small one beside the state, and at the run's default of
//! 1e-5 the two runs' own errors (their steps differ) were a quarter of it at the chamber
//! mode; at 1e-7 and at 1e-9 the measured gains agree to 0.1 %.
//!
//! After `settle_cycles` cycles (the switch-on transient rings down) the difference is sampled
//! evenly from the solver's dense output at `samples_per_cycle` samples a cycle for `cycles`
//! cycles, detrended and Hann-windowed ([`crate::analysis::spectrum::fft`]), and its component
//! at f is divided by the input's, processed alike: H = Y/U. Two numbers say how far that is a
//! transfer function:
//!
//! - `coherence` γ² = |ΣY_i·Ū_i|² / (Σ|U_i|²·Σ|Y_i|²) over Welch segments of two cycles,
//!   overlapping by one: 1 where every segment sees the same gain and phase, less where the
//!   response drifts or beats (a stick that comes and goes, a transient not yet gone);
//! - `share`: the part of the output's variance (detrended, over whole cycles) that is the
//!   sinusoid at f: 1 for a linear response (0.994 for a pure sine over 10 cycles, detrended),
//!   less where friction or the orifices turn the input into harmonics, which the coherence
//!   at f alone does not see.

use faer::c64;

use super::bode::Output;
use crate::analysis::spectrum::fft::{apply_window, detrend, Window};
use crate::model::excitation::{Excitation, ExcitedInput};
use crate::sim::{SimError, Simulation};

/// How each frequency is measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepSettings {
    /// The sine's amplitude in the input's SI unit (N or Pa).
    pub amplitude: f64,
    /// Cycles analysed (at least [`MIN_CYCLES`]).
    pub cycles: usize,
    /// Cycles run before the analysis starts.
    pub settle_cycles: usize,
    /// Samples a cycle taken from the dense output.
    pub samples_per_cycle: usize,
}

/// The fewest analysed cycles: two Welch segments of two cycles.
pub const MIN_CYCLES: usize = 3;
/// The coarsest relative tolerance the sweep's runs are stepped at.
pub const SWEEP_RTOL: f64 = 1e-7;
/// The sine's amplitude rises over this many of the settling cycles.
pub const RAMP_CYCLES: f64 = 3.0;

impl Default for SweepSettings {
    fn default() -> Self {
        Self {
            amplitude: 10.0,
            cycles: 10,
            settle_cycles: 5,
            samples_per_cycle: 32,
        }
    }
}

/// The response measured at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    pub freq_hz: f64,
    /// H = Y/U in the output's SI unit per the input's.
    pub h: c64,
    /// γ² in [0, 1]; NaN where the output does not respond at all (0/0).
    pub coherence: f64,
    /// The sinusoid's share of the output's variance in [0, 1]; NaN where it does not respond.
    pub share: f64,
}

/// The component at f (one cycle = `spc` samples) of `x`, detrended and Hann-windowed,
/// phase relative to the first sample.
fn component(x: &[f64], spc: usize) -> c64 {
    let mut v = x.to_vec();
    detrend(&mut v);
    let gain = apply_window(&mut v, Window::Hann);
    let w = std::f64::consts::TAU / spc as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (k, y) in v.iter().enumerate() {
        let (s, c) = (w * k as f64).sin_cos();
        re += y * c;
        im -= y * s;
    }
    c64::new(2.0 * re / gain, 2.0 * im / gain)
}

/// The sinusoid at f's share of the variance of `x` (whole cycles, detrended).
fn share_at(x: &[f64], spc: usize) -> f64 {
    let mut v = x.to_vec();
    detrend(&mut v);
    let n = v.len() as f64;
    let w = std::f64::consts::TAU / spc as f64;
    let (mut a, mut b, mut var) = (0.0, 0.0, 0.0);
    for (k, y) in v.iter().enumerate() {
        let (s, c) = (w * k as f64).sin_cos();
        a += y * c;
        b += y * s;
        var += y * y;
    }
    let (a, b, var) = (2.0 * a / n, 2.0 * b / n, var / n);
    (0.5 * (a * a + b * b) / var).min(1.0)
}

/// The output sampled at `n` instants `t0 + settle + k·dt` of the run continued from `base`
/// with `excitation`.
fn sampled(
    base: &Simulation,
    excitation: Option<Excitation>,
    output: Output,
    grid: &[f64],
) -> Result<Vec<f64>, SimError> {
    let mut sim = base.clone();
    sim.set_rtol(sim.config().rtol.min(SWEEP_RTOL));
    sim.set_excitation(excitation);
    let mut out = Vec::with_capacity(grid.len());
    let Some(&end) = grid.last() else {
        return Ok(out);
    };
    while out.len() < grid.len() {
        if !sim.step_piece(end)? {
            break;
        }
        let t = sim.time();
        let Some(piece) = sim.last_piece() else {
            continue;
        };
        while let Some(&tk) = grid.get(out.len()) {
            if tk > t {
                break;
            }
            out.push(output.of(&piece.state_at(tk)));
        }
    }
    // the last instant is the run's end exactly
    while out.len() < grid.len() {
        out.push(output.of(sim.state()));
    }
    Ok(out)
}

/// Measures the response at `freq_hz` from `input` to `output` on the nonlinear model,
/// continuing `base` (the run at T) with its controls held.
pub fn measure(
    base: &Simulation,
    input: ExcitedInput,
    output: Output,
    freq_hz: f64,
    s: &SweepSettings,
) -> Result<Measured, SimError> {
    let t0 = base.time();
    let spc = s.samples_per_cycle.max(8);
    let period = 1.0 / freq_hz;
    let dt = period / spc as f64;
    let start = t0 + s.settle_cycles as f64 * period;
    let n = s.cycles * spc;
    let grid: Vec<f64> = (0..n).map(|k| start + k as f64 * dt).collect();
    let e = Excitation {
        input,
        amplitude: s.amplitude,
        freq_hz,
        t0,
        ramp_s: RAMP_CYCLES.min(s.settle_cycles as f64) * period,
    };
    let reference = sampled(base, None, output, &grid)?;
    let excited = sampled(base, Some(e), output, &grid)?;
    let y: Vec<f64> = excited.iter().zip(&reference).map(|(a, b)| a - b).collect();
    let u: Vec<f64> = grid.iter().map(|&t| e.at(t)).collect();
    let (yf, uf) = (component(&y, spc), component(&u, spc));
    let h = yf / uf;
    // Welch: segments of two cycles, hop one cycle
    let seg = 2 * spc;
    let (mut suy, mut suu, mut syy) = (c64::new(0.0, 0.0), 0.0, 0.0);
    let mut k = 0;
    while k + seg <= n {
        let (yi, ui) = (
            component(&y[k..k + seg], spc),
            component(&u[k..k + seg], spc),
        );
        suy += yi * ui.conj();
        suu += ui.norm_sqr();
        syy += yi.norm_sqr();
        k += spc;
    }
    let responds = y.iter().any(|v| *v != 0.0);
    let (coherence, share) = if responds && syy > 0.0 {
        ((suy.norm_sqr() / (suu * syy)).min(1.0), share_at(&y, spc))
    } else {
        (f64::NAN, f64::NAN)
    };
    Ok(Measured {
        freq_hz,
        h: if responds { h } else { c64::new(0.0, 0.0) },
        coherence,
        share,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sinusoid_s_component_and_share_are_read_back() {
        let spc = 32;
        let x: Vec<f64> = (0..10 * spc)
            .map(|k| {
                let t = k as f64 / spc as f64;
                3.0 * (std::f64::consts::TAU * t + 0.4).sin() + 0.5 + 0.01 * k as f64
            })
            .collect();
        let c = component(&x, spc);
        assert!((c.norm() - 3.0).abs() < 1e-3, "{c}");
        // sin(θ + 0.4) = cos(θ + 0.4 − π/2)
        let want = 0.4 - std::f64::consts::FRAC_PI_2;
        assert!((c.im.atan2(c.re) - want).abs() < 1e-3, "{c}");
        // 0.994, not 1: the line through whole cycles of a sine is not flat, and detrending
        // takes that part of it away (a bias of 0.6 % at 10 cycles, less at more)
        assert!(share_at(&x, spc) > 0.99);
        // a harmonic lowers the share, not the component at f
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(k, v)| v + 3.0 * (std::f64::consts::TAU * 2.0 * k as f64 / spc as f64).sin())
            .collect();
        assert!(
            (share_at(&y, spc) - 0.5).abs() < 0.01,
            "{}",
            share_at(&y, spc)
        );
        assert!((component(&y, spc).norm() - 3.0).abs() < 1e-2);
    }
}

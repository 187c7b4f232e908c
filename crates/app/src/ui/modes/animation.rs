//! Mode animation (issue 22): the cutaway swings about the state at the cursor along one
//! mode's (complex) eigenvector, slowed to [`SHOWN_HZ`] and exaggerated to a visible
//! amplitude, so that a student sees which parts ring and in which phase.
//!
//! The shown state is x₀ + α·Re(v·e^{iφ}), φ = 2π·[`SHOWN_HZ`]·(wall time since the start):
//! v is the mode's shape in SI ([`Mode::shape`]), α the one factor that brings the largest
//! visible part of the swing to its visible size ([`VISIBLE`]: the pressures' colours, the
//! piston and the spool). The mode's own decay is left out: a decaying swing would be gone
//! after one slowed cycle.

use hydropos_core::analysis::modes::{naming::SYMBOLS, Mode};
use hydropos_core::model::state::{ix, N_FULL};
use hydropos_core::model::{CylinderModel, State};
use hydropos_core::sim::Snapshot;
use hydropos_core::units::fixed;

/// The rate the animation is shown at \[Hz\]: one swing a second, slow enough to follow.
pub const SHOWN_HZ: f64 = 1.0;

/// The size each visible state swings by at most: pressures 2 MPa (a fifth of the colour
/// scale's span), the piston 3 mm, the spool 1 mm. The others (flows, velocities) show
/// through these (the flow arrows follow the pressures).
pub const VISIBLE: [(usize, f64); 7] = [
    (ix::P_L1, 2e6),
    (ix::P_L2, 2e6),
    (ix::P1, 2e6),
    (ix::P2, 2e6),
    (ix::P_A, 2e6),
    (ix::Z, 3e-3),
    (ix::Y, 1e-3),
];

/// A mode being animated about the state it was chosen at.
#[derive(Debug, Clone)]
pub struct ModeAnimation {
    pub mode: Mode,
    /// The state swung about (the cursor's when the mode was chosen).
    pub base: Snapshot,
    /// The wall time the swing started at \[s\].
    pub started: f64,
    /// The factor α of the shape (see the module's text).
    pub gain: f64,
    /// Each of the shape's entries' index into the full state.
    slots: Vec<usize>,
}

impl ModeAnimation {
    /// Animates `mode` about `base` from wall time `started`.
    pub fn new(mode: Mode, base: Snapshot, started: f64) -> Self {
        let slots: Vec<usize> = mode
            .participation
            .iter()
            .map(|(sym, _)| SYMBOLS.iter().position(|s| s == sym).unwrap_or(N_FULL))
            .collect();
        // α: the largest visible entry of the shape reaches its visible size
        let gain = slots
            .iter()
            .zip(&mode.shape)
            .filter_map(|(&j, v)| {
                let size = VISIBLE.iter().find(|(k, _)| *k == j)?.1;
                let a = v.norm();
                (a > 0.0).then(|| size / a)
            })
            .fold(f64::INFINITY, f64::min);
        let gain = if gain.is_finite() { gain } else { 0.0 };
        Self {
            mode,
            base,
            started,
            gain,
            slots,
        }
    }

    /// The phase φ of the swing at wall time `now` \[rad\].
    pub fn phase(&self, now: f64) -> f64 {
        std::f64::consts::TAU * SHOWN_HZ * (now - self.started)
    }

    /// The state shown at wall time `now`: the base swung along the shape (pressures kept
    /// at or above 0, the piston and the spool within their travel as the drawing clamps).
    pub fn state(&self, now: f64) -> State {
        let (c, s) = (self.phase(now).cos(), self.phase(now).sin());
        let mut x = self.base.state.to_array();
        for (&j, v) in self.slots.iter().zip(&self.mode.shape) {
            if j < N_FULL {
                // Re(v·e^{iφ}) = re·cos φ − im·sin φ
                x[j] += self.gain * (v.re * c - v.im * s);
            }
        }
        for j in [ix::P_L1, ix::P_L2, ix::P1, ix::P2, ix::P_A] {
            x[j] = x[j].max(0.0);
        }
        State::from_slice(&x, &self.base.state)
    }

    /// The snapshot shown at wall time `now` (its flows from the swung state).
    pub fn snapshot(&self, model: &CylinderModel, now: f64) -> Snapshot {
        let b = &self.base;
        Snapshot::new(model, b.t, self.state(now), b.controls, b.friction)
    }

    /// How many times slower than the mode's own frequency it is shown (real modes: none).
    pub fn slowed(&self) -> Option<f64> {
        (self.mode.freq_hz > 0.0).then(|| self.mode.freq_hz / SHOWN_HZ)
    }

    /// The caption over the cutaway: which mode, how fast it really rings, how it is shown.
    pub fn caption(&self) -> String {
        let m = &self.mode;
        let at = format!("at t = {} ms", fixed(self.base.t * 1e3, 1));
        match self.slowed() {
            Some(k) => format!(
                "{} mode, {}, ζ {} — shown {}× slower, amplitude exaggerated ({at})",
                m.name,
                fmt_hz(m.freq_hz),
                fixed(m.zeta, 3),
                fmt_count(k),
            ),
            None => format!(
                "{} mode, real, τ = {} — its shape swung at 1 Hz, amplitude exaggerated ({at})",
                m.name,
                fmt_tau(m.tau_s),
            ),
        }
    }
}

/// A frequency as a person reads it: "1.69 kHz", "118 Hz", "2.4 Hz".
pub fn fmt_hz(f: f64) -> String {
    if f >= 1e3 {
        format!("{} kHz", fixed(f / 1e3, 2))
    } else if f >= 100.0 {
        format!("{} Hz", fixed(f, 0))
    } else {
        format!("{} Hz", fixed(f, 1))
    }
}

/// A time constant: "3.2 ms", "0.80 s", "∞" for a mode that neither grows nor decays.
pub fn fmt_tau(tau: f64) -> String {
    if !tau.is_finite() {
        "∞".into()
    } else if tau.abs() < 1e-3 {
        format!("{} µs", fixed(tau * 1e6, 1))
    } else if tau.abs() < 1.0 {
        format!("{} ms", fixed(tau * 1e3, 1))
    } else {
        format!("{} s", fixed(tau, 2))
    }
}

/// A slow-down factor, rounded to two significant digits: 1700, 120, 2.4.
fn fmt_count(k: f64) -> String {
    if k >= 10.0 {
        let p = 10f64.powi(k.log10().floor() as i32 - 1);
        format!("{}", (k / p).round() * p)
    } else {
        fixed(k, 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hydropos_core::analysis::modes::modes_at;
    use hydropos_core::model::Params;
    use hydropos_core::run::{Log, Runner};
    use hydropos_core::sim::SimConfig;

    fn mid_move() -> (CylinderModel, Snapshot) {
        let sc = hydropos_core::scenario::builtin("paper_no_damper.toml").unwrap();
        let mut r = Runner::for_scenario(Params::paper().unwrap(), &sc, SimConfig::default(), None)
            .unwrap();
        r.advance_to(0.05, None, &mut Log::default()).unwrap();
        (r.model().clone(), r.snapshot())
    }

    /// The swing returns after one shown period, is opposite after half of one, and its
    /// largest visible part is the visible size.
    #[test]
    fn the_swing_has_the_shown_period_and_the_visible_size() {
        let (model, snap) = mid_move();
        let at = modes_at(&model, &snap).unwrap();
        let m = at
            .modes
            .iter()
            .find(|m| m.freq_hz > 500.0)
            .expect("a chamber mode")
            .clone();
        let a = ModeAnimation::new(m, snap, 10.0);
        let x0 = snap.state.to_array();
        let d = |now: f64| {
            let x = a.state(now).to_array();
            [x[ix::P1] - x0[ix::P1], x[ix::Z] - x0[ix::Z]]
        };
        let (p, half, again) = (d(10.25), d(10.75), d(11.25));
        assert!(
            (p[0] + half[0]).abs() < 1e-6 * p[0].abs().max(1.0),
            "{p:?} {half:?}"
        );
        assert!((p[0] - again[0]).abs() < 1e-6 * p[0].abs().max(1.0));
        let biggest = (0..200)
            .map(|k| {
                let x = a.state(10.0 + k as f64 / 200.0).to_array();
                VISIBLE
                    .iter()
                    .map(|&(j, s)| (x[j] - x0[j]).abs() / s)
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        assert!((0.9..=1.0 + 1e-9).contains(&biggest), "{biggest}");
        assert!(a.caption().contains("slower"), "{}", a.caption());
    }

    #[test]
    fn factors_and_frequencies_read_plainly() {
        assert_eq!(fmt_count(1693.0), "1700");
        assert_eq!(fmt_count(118.4), "120");
        assert_eq!(fmt_count(2.43), "2.4");
        assert_eq!(fmt_hz(1693.0), "1.69 kHz");
        assert_eq!(fmt_hz(118.4), "118 Hz");
        assert_eq!(fmt_tau(0.0032), "3.2 ms");
    }
}

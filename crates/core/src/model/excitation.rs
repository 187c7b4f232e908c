//! An optional sinusoidal excitation of the model (issue 22, item 3): the simulated sine sweep
//! that measures the nonlinear model's frequency response drives one input with
//! u(t) = amplitude·w(t)·sin(2π·freq_hz·(t − t0)) on top of the model's own value, w rising
//! from 0 to 1 as a half cosine over `ramp_s` (a sine switched on at full amplitude gives the
//! piston a net push, A/(m·ω) of velocity, that the positioning loop then slowly takes back,
//! and rings every mode up; the ramp does neither).
//!
//! It is carried by the run driver ([`crate::sim::Simulation::set_excitation`]), not by the
//! parameters or the controls: none is the default, and without one every equation is evaluated
//! exactly as before (the paper's runs are bit-identical; `tests/oscillations.rs` holds
//! `simulate --csv` to the stored reference).

/// Which input the excitation drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExcitedInput {
    /// An external force on the piston along +z \[N\]: it joins the force balance,
    /// m·dv_z/dt = A·(p1 − p2) − R_v·v_z − F_c·s + F_ext (eq. 2.8), and the stick/slip test,
    /// |A·(p1 − p2) + F_ext| > F_c.
    Force,
    /// The supply pressure \[Pa\] (pump ripple): p0 + u in both throttles' flows (eq. 2.3).
    P0,
}

/// u(t) = amplitude·w(t)·sin(2π·freq_hz·(t − t0)), in the input's SI unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excitation {
    pub input: ExcitedInput,
    /// \[N\] or \[Pa\].
    pub amplitude: f64,
    pub freq_hz: f64,
    /// The global time at which the sine starts from zero \[s\].
    pub t0: f64,
    /// How long its amplitude takes to rise to `amplitude` \[s\] (0: at once).
    pub ramp_s: f64,
}

impl Excitation {
    /// Its value at global time `t`.
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        let s = t - self.t0;
        let w = if s >= self.ramp_s {
            1.0
        } else if s <= 0.0 {
            0.0
        } else {
            0.5 - 0.5 * (std::f64::consts::PI * s / self.ramp_s).cos()
        };
        self.amplitude * w * (std::f64::consts::TAU * self.freq_hz * s).sin()
    }

    /// The external force on the piston at `t` \[N\] (zero when the excitation is p0's).
    #[inline]
    pub fn force_at(&self, t: f64) -> f64 {
        match self.input {
            ExcitedInput::Force => self.at(t),
            ExcitedInput::P0 => 0.0,
        }
    }
}

//! The piston with viscous and hybrid stick/slip Coulomb friction (paper eqs. 2.8–2.9, SPEC §4).

use super::params::Params;

/// The friction regime of the piston. Coulomb friction is hybrid: while sliding its sign is
/// fixed for the segment; a stuck piston has v = 0 and z frozen until |A·(p1 − p2)| exceeds F_c.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Friction {
    Stuck,
    /// Sliding towards +z (chamber 2).
    SlidingPos,
    /// Sliding towards −z (chamber 1).
    SlidingNeg,
}

impl Friction {
    /// The sliding direction s = ±1, or 0 when stuck.
    pub fn sign(self) -> f64 {
        match self {
            Friction::Stuck => 0.0,
            Friction::SlidingPos => 1.0,
            Friction::SlidingNeg => -1.0,
        }
    }

    /// The code used in the reference JSON (0 stuck, ±1 sliding).
    pub fn code(self) -> i8 {
        self.sign() as i8
    }

    /// Sliding in the direction of a force.
    pub fn sliding_along(force: f64) -> Friction {
        if force >= 0.0 {
            Friction::SlidingPos
        } else {
            Friction::SlidingNeg
        }
    }
}

/// Hydraulic force on the piston, A·(p1 − p2) \[N\].
#[inline]
pub fn pressure_force(p: &Params, p1: f64, p2: f64) -> f64 {
    p.A * (p1 - p2)
}

/// m·dv_z/dt = A·(p1 − p2) − R_v·v_z − F_c·s (eq. 2.8); zero when stuck.
#[inline]
pub fn acceleration(p: &Params, r_v: f64, mode: Friction, p1: f64, p2: f64, v: f64) -> f64 {
    match mode {
        Friction::Stuck => 0.0,
        _ => (pressure_force(p, p1, p2) - r_v * v - p.F_c * mode.sign()) / p.m,
    }
}

/// The regime after the piston's velocity has reached zero, or while it is stuck: it sticks
/// if the pressure force does not overcome F_c, else it slides along the force (SPEC §4).
pub fn regime_at_rest(p: &Params, p1: f64, p2: f64) -> Friction {
    regime_under(p, pressure_force(p, p1, p2))
}

/// [`regime_at_rest`] under the total force `f` on the piston (the pressure force and an
/// external one, [`super::excitation`]).
pub fn regime_under(p: &Params, f: f64) -> Friction {
    if f.abs() <= p.F_c {
        Friction::Stuck
    } else {
        Friction::sliding_along(f)
    }
}

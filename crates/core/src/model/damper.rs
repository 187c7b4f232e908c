//! The damper: spool valve with a check-valve bridge between chamber 2 and the accumulator,
//! the bypass between the chambers and the accumulator (paper eqs. 3.1–3.5, SPEC §5, §9).
//!
//! Only [`super::system`] calls into this module; the renderer and the recorder read the
//! damper's state from the simulation's snapshot.

use super::hydraulics::{sqrtr, Derived};
use super::params::Params;

/// The damper's flows and forces at one state.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DamperFlows {
    /// Bypass flow from chamber 2 to chamber 1 through the spool, R_ty [m³/s].
    pub Q_ty: f64,
    /// Damping-passage flow from chamber 2 into the accumulator, (p2 − p_a)/R_td [m³/s].
    pub Q_td: f64,
    /// Spool-displacement flow through the bridge, A_t·v_y·sgn(p2 − p_a) [m³/s].
    pub Q_sp: f64,
    /// Accumulator outflow to tank through the plug, (p_a − p_z)/R_a [m³/s].
    pub Q_a: f64,
    /// Bypass open area A_y \[m²\].
    pub A_y: f64,
    /// Bridge pressure difference |p2 − p_a| (smoothed, eq. 3.1) \[Pa\].
    pub dp_bridge: f64,
    /// Smoothed sgn(p2 − p_a).
    pub sgn: f64,
    /// Flow force on the spool F_th \[N\].
    pub F_th: f64,
    /// End-stop force F_stop \[N\].
    pub F_stop: f64,
}

/// Where the spool is against its end stops: the penalty force F_stop (SPEC §9) has another
/// form on each side of a stop, and its damping term c_stop·v_y jumps there. The simulation
/// integrates one form at a time and locates the crossing of a stop as an event (as it does
/// the friction switches), so the solver never steps across the jump.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum SpoolStop {
    /// Between the stops (0 ≤ y ≤ y_max): no stop force.
    #[default]
    Free,
    /// Beyond the lower stop (y < 0).
    Low,
    /// Beyond the upper stop (y > y_max).
    High,
}

impl SpoolStop {
    /// The side of the stops that y lies on (SPEC §9's case split).
    #[inline]
    pub fn of(p: &Params, y: f64) -> Self {
        if y < 0.0 {
            SpoolStop::Low
        } else if y > p.y_max {
            SpoolStop::High
        } else {
            SpoolStop::Free
        }
    }

    /// F_stop in this form (SPEC §9): −k_stop·y − c_stop·v_y below, −k_stop·(y − y_max) −
    /// c_stop·v_y above, 0 between the stops \[N\].
    #[inline]
    pub fn force(self, p: &Params, y: f64, v_y: f64) -> f64 {
        match self {
            SpoolStop::Free => 0.0,
            SpoolStop::Low => -p.k_stop * y - p.c_stop * v_y,
            SpoolStop::High => -p.k_stop * (y - p.y_max) - p.c_stop * v_y,
        }
    }

    /// A function of y that is positive while y lies on this form's side and changes sign
    /// where the spool crosses a stop \[m\].
    #[inline]
    pub fn margin(self, p: &Params, y: f64) -> f64 {
        match self {
            SpoolStop::Free => y.min(p.y_max - y),
            SpoolStop::Low => -y,
            SpoolStop::High => y - p.y_max,
        }
    }

    /// The form after the spool crossed out of this one at y (the stop nearer to y).
    pub fn crossed(self, p: &Params, y: f64) -> Self {
        match self {
            SpoolStop::Free if y < 0.5 * p.y_max => SpoolStop::Low,
            SpoolStop::Free => SpoolStop::High,
            SpoolStop::Low | SpoolStop::High => SpoolStop::Free,
        }
    }

    /// The position of the stop between this form and `next` (a neighbour) \[m\].
    pub fn boundary(self, next: SpoolStop, p: &Params) -> f64 {
        if self == SpoolStop::High || next == SpoolStop::High {
            p.y_max
        } else {
            0.0
        }
    }
}

/// Flows and forces of the damper (eqs. 3.1, 3.5 and the bypass).
pub fn flows(p: &Params, d: &Derived, p1: f64, p2: f64, y: f64, v_y: f64, p_a: f64) -> DamperFlows {
    flows_in(p, d, p1, p2, y, v_y, p_a, SpoolStop::of(p, y))
}

/// [`flows`] with the end stops' force in the form `stop` whatever y is: on `stop`'s own
/// side the same numbers; across a stop its smooth continuation (for the solver, which
/// switches forms at the located crossing).
#[allow(clippy::too_many_arguments)]
pub fn flows_in(
    p: &Params,
    d: &Derived,
    p1: f64,
    p2: f64,
    y: f64,
    v_y: f64,
    p_a: f64,
    stop: SpoolStop,
) -> DamperFlows {
    let dd = p2 - p_a;
    // (3.1) the bridge rectifies p2 − p_a; |·| and sgn are smoothed over p_sg.
    let dp_bridge = (dd * dd + p.p_sg * p.p_sg).sqrt() - p.p_sg;
    let sgn = smooth_sign(dd / p.p_sg);
    let a_y = p.w_y * (y - p.y_ov).max(0.0);
    let f_stop = stop.force(p, y, v_y);
    DamperFlows {
        Q_ty: if a_y > 0.0 {
            d.k_qy * a_y * sqrtr(p2 - p1, p.p_tr)
        } else {
            0.0
        },
        Q_td: dd / p.R_td,
        Q_sp: p.A_t * v_y * sgn,
        Q_a: (p_a - p.p_z) / p.R_a,
        A_y: a_y,
        dp_bridge,
        sgn,
        F_th: d.k_th * a_y * (p2 - p1).abs(),
        F_stop: f_stop,
    }
}

/// tanh(x) as (1 − e^(−2|x|)) / (1 + e^(−2|x|)) with x's sign: libm's `tanh` goes through
/// `expm1` and was a fifth of the damper's right-hand side. The two agree to 4e-16 (two ulp)
/// in absolute terms (`tests` below); only the relative error of tiny |x| is larger, where
/// the sign multiplies a flow that is zero to that accuracy anyway.
#[inline]
fn smooth_sign(x: f64) -> f64 {
    let a = x.abs();
    // tanh(19) = 1 − 6e-17: 1 in f64.
    let t = if a >= 19.0 {
        1.0
    } else {
        let e = (-2.0 * a).exp();
        (1.0 - e) / (1.0 + e)
    };
    t.copysign(x)
}

/// Spring force F_s = y/C_s + F_s0 (eq. 3.4) \[N\].
#[inline]
pub fn spring_force(p: &Params, y: f64) -> f64 {
    y / p.C_s + p.F_s0
}

/// Spool acceleration: m_t·dv_y/dt = A_t·|p2 − p_a| − R_tv·v_y − F_s − F_th + F_stop (3.2–3.4).
#[inline]
pub fn spool_acceleration(p: &Params, f: &DamperFlows, y: f64, v_y: f64) -> f64 {
    (p.A_t * f.dp_bridge - p.R_tv * v_y - spring_force(p, y) - f.F_th + f.F_stop) / p.m_t
}

/// Accumulator: C_a·dp_a/dt = (p2 − p_a)/R_td + A_t·v_y·sgn(p2 − p_a) − (p_a − p_z)/R_a (3.5).
#[inline]
pub fn accumulator_dp(p: &Params, f: &DamperFlows) -> f64 {
    (f.Q_td + f.Q_sp - f.Q_a) / p.C_a
}

#[cfg(test)]
mod tests {
    use super::smooth_sign;

    #[test]
    fn smooth_sign_is_tanh() {
        let mut x = -40.0;
        while x <= 40.0 {
            let (got, want) = (smooth_sign(x), x.tanh());
            assert!((got - want).abs() <= 4e-16, "x = {x}: {got} vs {want}");
            assert_eq!(got.signum(), want.signum(), "x = {x}");
            x += 0.001_3;
        }
        for x in [0.0, 1e-300, -1e-12, 1e-6, 19.0, -19.0, 1e300, f64::INFINITY] {
            let (got, want) = (smooth_sign(x), x.tanh());
            assert!((got - want).abs() <= 4e-16, "x = {x}: {got} vs {want}");
        }
        assert!(smooth_sign(f64::NAN).is_nan());
    }
}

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
    /// Bypass open area A_y [m²].
    pub A_y: f64,
    /// Bridge pressure difference |p2 − p_a| (smoothed, eq. 3.1) [Pa].
    pub dp_bridge: f64,
    /// Smoothed sgn(p2 − p_a).
    pub sgn: f64,
    /// Flow force on the spool F_th [N].
    pub F_th: f64,
    /// End-stop force F_stop [N].
    pub F_stop: f64,
}

/// Flows and forces of the damper (eqs. 3.1, 3.5 and the bypass).
pub fn flows(p: &Params, d: &Derived, p1: f64, p2: f64, y: f64, v_y: f64, p_a: f64) -> DamperFlows {
    let dd = p2 - p_a;
    // (3.1) the bridge rectifies p2 − p_a; |·| and sgn are smoothed over p_sg.
    let dp_bridge = (dd * dd + p.p_sg * p.p_sg).sqrt() - p.p_sg;
    let sgn = (dd / p.p_sg).tanh();
    let a_y = p.w_y * (y - p.y_ov).max(0.0);
    let f_stop = if y < 0.0 {
        -p.k_stop * y - p.c_stop * v_y
    } else if y > p.y_max {
        -p.k_stop * (y - p.y_max) - p.c_stop * v_y
    } else {
        0.0
    };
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

/// Spring force F_s = y/C_s + F_s0 (eq. 3.4) [N].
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

//! Volume and power bookkeeping of the bond graph, for checking a trajectory.
//!
//! Given a state and the trajectory's time derivative there (from the solver's dense output,
//! not from the model's right-hand side), these give the rates whose integrals must balance:
//! inflow − outflow = stored by compressibility + swept volume, and
//! supplied power = stored (capacitive + kinetic/spring) + dissipated.

use super::controls::Controls;
use super::damper;
use super::piston::Friction;
use super::state::{ix, State, N_FULL};
use super::system::CylinderModel;

/// Volume rates [m³/s].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VolumeRates {
    /// From the supply through the throttles.
    pub inflow: f64,
    /// To tank through the slots and the accumulator plug.
    pub outflow: f64,
    /// Stored by compressibility, Σ C_i·dp_i/dt (conduits, chambers, accumulator).
    pub stored: f64,
    /// Swept by the piston in chamber 1 (+A·v_z) and chamber 2 (−A·v_z).
    pub swept: [f64; 2],
}

/// Power rates \[W\].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PowerRates {
    /// Delivered by the supply minus that returned to tank at p_z.
    pub supplied: f64,
    /// Into the capacitances, Σ p_i·C_i·dp_i/dt.
    pub capacitive: f64,
    /// In every resistive element (throttles, conduits, slots, leaks, friction, damper).
    pub dissipated: f64,
}

/// Volume rates at `x` with trajectory derivative `xdot` (11 entries, SI).
pub fn volume_rates(
    model: &CylinderModel,
    x: &State,
    xdot: &[f64; N_FULL],
    c: &Controls,
    mode: Friction,
) -> VolumeRates {
    let p = &model.params;
    let f = model.flows(x, c);
    let v = if mode == Friction::Stuck { 0.0 } else { x.v_z };
    let mut stored =
        p.C_l * (xdot[ix::P_L1] + xdot[ix::P_L2]) + f.C1 * xdot[ix::P1] + f.C2 * xdot[ix::P2];
    let mut outflow = f.Q_out1 + f.Q_out2;
    if c.damper {
        stored += p.C_a * xdot[ix::P_A];
        outflow += f.damper.Q_a;
    }
    VolumeRates {
        inflow: f.Q_th[0] + f.Q_th[1],
        outflow,
        stored,
        swept: [p.A * v, -p.A * v],
    }
}

/// Power rates at `x` with trajectory derivative `xdot`.
pub fn power_rates(
    model: &CylinderModel,
    x: &State,
    xdot: &[f64; N_FULL],
    c: &Controls,
    mode: Friction,
) -> PowerRates {
    let p = &model.params;
    let f = model.flows(x, c);
    let v = if mode == Friction::Stuck { 0.0 } else { x.v_z };
    let supplied_in = p.p0 * (f.Q_th[0] + f.Q_th[1]);
    let mut to_tank = f.Q_out1 + f.Q_out2;
    let mut capacitive = x.p_l1 * p.C_l * xdot[ix::P_L1]
        + x.p_l2 * p.C_l * xdot[ix::P_L2]
        + x.p1 * f.C1 * xdot[ix::P1]
        + x.p2 * f.C2 * xdot[ix::P2];
    let mut dissipated = (p.p0 - x.p_l1) * f.Q_th[0]
        + (p.p0 - x.p_l2) * f.Q_th[1]
        + p.R_l * (x.Q_l1 * x.Q_l1 + x.Q_l2 * x.Q_l2)
        + (x.p1 - p.p_z) * f.Q_out1
        + (x.p2 - p.p_z) * f.Q_out2
        + (x.p2 - x.p1) * f.Q_x
        + model.derived.r_v * v * v
        + p.F_c * mode.sign() * v;
    if c.damper {
        let d = &f.damper;
        let dd = x.p2 - x.p_a;
        capacitive += x.p_a * p.C_a * xdot[ix::P_A];
        to_tank += d.Q_a;
        let stop_damping = if x.y < 0.0 || x.y > p.y_max {
            p.c_stop * x.v_y * x.v_y
        } else {
            0.0
        };
        dissipated += (x.p2 - x.p1) * d.Q_ty
            + dd * d.Q_td
            + (x.p_a - p.p_z) * d.Q_a
            + p.R_tv * x.v_y * x.v_y
            + stop_damping
            + d.F_th * x.v_y
            + (dd * d.Q_sp - p.A_t * d.dp_bridge * x.v_y);
    }
    PowerRates {
        supplied: supplied_in - p.p_z * to_tank,
        capacitive,
        dissipated,
    }
}

/// Energy held in the state's inertances and springs \[J\]: ½mv² + ½I_l·Q_l² per conduit, and with
/// the damper ½m_t·v_y², the spring and the end-stop penalty springs.
pub fn stored_energy(model: &CylinderModel, x: &State, c: &Controls) -> f64 {
    let p = &model.params;
    let mut e = 0.5 * p.m * x.v_z * x.v_z + 0.5 * p.I_l * (x.Q_l1 * x.Q_l1 + x.Q_l2 * x.Q_l2);
    if c.damper {
        let pen = if x.y < 0.0 {
            x.y
        } else if x.y > p.y_max {
            x.y - p.y_max
        } else {
            0.0
        };
        e += 0.5 * p.m_t * x.v_y * x.v_y
            + 0.5 * x.y * x.y / p.C_s
            + p.F_s0 * x.y
            + 0.5 * p.k_stop * pen * pen;
        let _ = damper::spring_force;
    }
    e
}

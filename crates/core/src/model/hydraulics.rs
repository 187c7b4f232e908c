//! Throttle valves, supply conduits, orifices and chambers (paper eqs. 2.1–2.7, SPEC §3, §9).

use super::params::{Params, ThrottleLaw};

/// Smooth signed square root, sqrtr(Δp) = Δp / (Δp² + p_tr²)^(1/4) (SPEC §3): the orifice
/// law, linear for |Δp| ≪ p_tr so its derivative stays finite at Δp = 0.
#[inline]
pub fn sqrtr(dp: f64, p_tr: f64) -> f64 {
    dp / (dp * dp + p_tr * p_tr).sqrt().sqrt()
}

/// Flow through a throttle valve from supply p0 to the conduit at p_l (eq. 2.3) [m³/s].
#[inline]
pub fn throttle_flow(p: &Params, p_l: f64) -> f64 {
    throttle_flow_from(p, p.p0, p_l)
}

/// [`throttle_flow`] from a supply at `p0` instead of the parameters' (a supply driven by a
/// sine sweep, [`super::excitation`]).
#[inline]
pub fn throttle_flow_from(p: &Params, p0: f64, p_l: f64) -> f64 {
    match p.throttle_law {
        ThrottleLaw::Sqrt => sqrtr(p0 - p_l, p.p_tr) / p.R_th,
        ThrottleLaw::Linear => (p0 - p_l) / p.R_1,
    }
}

/// The conduit's flow derivative, dQ_l/dt = (p_l − R_l·Q_l − p)/I_l (eqs. 2.4, 2.6).
#[inline]
pub fn conduit_dq(p: &Params, p_l: f64, q_l: f64, p_chamber: f64) -> f64 {
    (p_l - p.R_l * q_l - p_chamber) / p.I_l
}

/// Flow through an orifice of area `area` under Δp, k_q·a·sqrtr(Δp), k_q = μ·sqrt(2/ρ) (eq. 2.1).
#[inline]
pub fn orifice_flow(k_q: f64, area: f64, dp: f64, p_tr: f64) -> f64 {
    if area > 0.0 {
        k_q * area * sqrtr(dp, p_tr)
    } else {
        0.0
    }
}

/// Chamber capacitances C1, C2 at piston position z (eq. 2.7, SPEC §9) [m³/Pa].
#[inline]
pub fn chamber_capacitances(p: &Params, d: &Derived, z: f64) -> (f64, f64) {
    if p.variable_C {
        let floor = 0.2 * d.v_dead;
        let v1 = (d.v_dead + p.A * (z - d.z_lo)).max(floor);
        let v2 = (d.v_dead + p.A * (d.z_hi - z)).max(floor);
        (v1 / p.E_c, v2 / p.E_c)
    } else {
        (p.C_max, p.C_max)
    }
}

/// Quantities derived once from the parameters (SPEC §9).
#[derive(Debug, Clone, Copy)]
pub struct Derived {
    /// Piston land length L_p \[m\].
    pub l_p: f64,
    /// Viscous friction coefficient R_v = η·π·D·L_p/h + R_v_extra [N s/m].
    pub r_v: f64,
    /// Dead volume V_d = C_min·E_c \[m³\].
    pub v_dead: f64,
    /// Orifice coefficient of slots and holes, μ·sqrt(2/ρ) [m^1.5/kg^0.5].
    pub k_q: f64,
    /// Orifice coefficient of the damper bypass, μ_y·sqrt(2/ρ).
    pub k_qy: f64,
    /// Flow-force coefficient 2·μ_y·cos(θ_jet) [-].
    pub k_th: f64,
    /// Stroke ends: the smallest and largest target positions \[m\].
    pub z_lo: f64,
    pub z_hi: f64,
}

impl Derived {
    /// The piston's physical stroke: where both chambers still hold oil, i.e. the target range
    /// widened by the dead volume's length V_d/A on each side \[m\].
    pub fn stroke(&self, p: &Params) -> (f64, f64) {
        let extra = self.v_dead / p.A;
        (self.z_lo - extra, self.z_hi + extra)
    }

    pub fn new(p: &Params) -> Self {
        let l_p = super::geometry::land_length(p);
        let pos = [
            p.positions.p1,
            p.positions.p2,
            p.positions.p3,
            p.positions.p4,
        ];
        Self {
            l_p,
            r_v: p.eta * std::f64::consts::PI * p.D_bore * l_p / p.h_gap + p.R_v_extra,
            v_dead: p.C_min * p.E_c,
            k_q: p.mu * (2.0 / p.rho).sqrt(),
            k_qy: p.mu_y * (2.0 / p.rho).sqrt(),
            k_th: 2.0 * p.mu_y * p.theta_jet.to_radians().cos(),
            z_lo: pos.iter().copied().fold(f64::INFINITY, f64::min),
            z_hi: pos.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

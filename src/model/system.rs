//! The assembled model: flows of the whole circuit and the state derivatives (SPEC §3).

use super::controls::Controls;
use super::damper::{self, DamperFlows};
use super::geometry::{Group, Sleeve};
use super::hydraulics::{
    chamber_capacitances, conduit_dq, orifice_flow, sqrtr, throttle_flow, Derived,
};
use super::params::Params;
use super::piston::{self, Friction};
use super::state::{ix, State, N_BASE, N_FULL};

/// Flows through one valve group's openings.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GroupFlows {
    /// Open areas towards chamber 1 and chamber 2 [m²].
    pub area: [f64; 2],
    /// Flow from chamber 1 and chamber 2 to tank (open valve) [m³/s].
    pub to_tank: [f64; 2],
    /// Cross-leak from chamber 2 to chamber 1 through the dead-ended channel (closed valve).
    pub cross: f64,
}

/// Every flow of the circuit at one state [m³/s] (names after the paper's symbols).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Flows {
    /// Throttle flows from the supply into conduits 1 and 2 (eq. 2.3).
    pub Q_th: [f64; 2],
    /// Valve I's group (targets 1 and 2) and valve II's group (targets 3 and 4).
    pub left: GroupFlows,
    pub right: GroupFlows,
    /// Total outflow of chambers 1 and 2 to tank through the slots (eq. 2.1).
    pub Q_out1: f64,
    pub Q_out2: f64,
    /// Total cross-leak from chamber 2 to chamber 1.
    pub Q_x: f64,
    /// The damper's flows (zero when it is off).
    pub damper: DamperFlows,
    /// Chamber capacitances C1, C2 [m³/Pa].
    pub C1: f64,
    pub C2: f64,
}

/// The cylinder model with everything derived from the parameters computed once.
#[derive(Debug, Clone)]
pub struct CylinderModel {
    pub params: Params,
    pub derived: Derived,
    pub sleeve: Sleeve,
}

impl CylinderModel {
    pub fn new(params: Params) -> Self {
        let derived = Derived::new(&params);
        let sleeve = Sleeve::new(&params);
        Self {
            params,
            derived,
            sleeve,
        }
    }

    /// Number of solver states: 8, or 11 with the damper.
    pub fn dim(damper: bool) -> usize {
        if damper {
            N_FULL
        } else {
            N_BASE
        }
    }

    fn group_flows(&self, group: Group, x: &State, c: &Controls) -> GroupFlows {
        let p = &self.params;
        let (a1, a2) = self.sleeve.group_areas(group, x.z, c.sleeve_deg);
        let k_q = self.derived.k_q;
        if c.valve_open(group) {
            // eq. 2.1: each chamber drains through its open slots to tank.
            GroupFlows {
                area: [a1, a2],
                to_tank: [
                    orifice_flow(k_q, a1, x.p1 - p.p_z, p.p_tr),
                    orifice_flow(k_q, a2, x.p2 - p.p_z, p.p_tr),
                ],
                cross: 0.0,
            }
        } else {
            // A dead-ended channel touching both chambers: the two openings in series.
            let cross = if a1 > 0.0 && a2 > 0.0 {
                let a_eff = a1 * a2 / (a1 * a1 + a2 * a2).sqrt();
                k_q * a_eff * sqrtr(x.p2 - x.p1, p.p_tr)
            } else {
                0.0
            };
            GroupFlows {
                area: [a1, a2],
                to_tank: [0.0; 2],
                cross,
            }
        }
    }

    /// All flows of the circuit at a state.
    pub fn flows(&self, x: &State, c: &Controls) -> Flows {
        let p = &self.params;
        let left = self.group_flows(Group::Left, x, c);
        let right = self.group_flows(Group::Right, x, c);
        let (c1, c2) = chamber_capacitances(p, &self.derived, x.z);
        let damper = if c.damper {
            damper::flows(p, &self.derived, x.p1, x.p2, x.y, x.v_y, x.p_a)
        } else {
            DamperFlows::default()
        };
        Flows {
            Q_th: [throttle_flow(p, x.p_l1), throttle_flow(p, x.p_l2)],
            Q_out1: left.to_tank[0] + right.to_tank[0],
            Q_out2: left.to_tank[1] + right.to_tank[1],
            Q_x: left.cross + right.cross,
            left,
            right,
            damper,
            C1: c1,
            C2: c2,
        }
    }

    /// The state derivatives into `dx` (length 8, or 11 with the damper); returns the flows.
    pub fn derivatives(&self, x: &State, c: &Controls, mode: Friction, dx: &mut [f64]) -> Flows {
        let p = &self.params;
        let f = self.flows(x, c);
        let v = if mode == Friction::Stuck { 0.0 } else { x.v_z };
        // (2.4–2.6) supply conduits
        dx[ix::P_L1] = (f.Q_th[0] - x.Q_l1) / p.C_l;
        dx[ix::P_L2] = (f.Q_th[1] - x.Q_l2) / p.C_l;
        dx[ix::Q_L1] = conduit_dq(p, x.p_l1, x.Q_l1, x.p1);
        dx[ix::Q_L2] = conduit_dq(p, x.p_l2, x.Q_l2, x.p2);
        // (2.7) chambers; chamber 2 shrinks as chamber 1 grows (+A·v, SPEC §3).
        let d = &f.damper;
        dx[ix::P1] = (x.Q_l1 - p.A * v - f.Q_out1 + f.Q_x + d.Q_ty) / f.C1;
        dx[ix::P2] = (x.Q_l2 + p.A * v - f.Q_out2 - f.Q_x - d.Q_ty - d.Q_td - d.Q_sp) / f.C2;
        // (2.8–2.9) piston
        dx[ix::V_Z] = piston::acceleration(p, self.derived.r_v, mode, x.p1, x.p2, v);
        dx[ix::Z] = v;
        // (3.2–3.5) damper
        if c.damper && dx.len() >= N_FULL {
            dx[ix::Y] = x.v_y;
            dx[ix::V_Y] = damper::spool_acceleration(p, d, x.y, x.v_y);
            dx[ix::P_A] = damper::accumulator_dp(p, d);
        }
        f
    }
}

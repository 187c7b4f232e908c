//! The assembled model: flows of the whole circuit and the state derivatives (SPEC §3).

use super::controls::Controls;
use super::damper::{self, DamperFlows, SpoolStop};
use super::geometry::{Group, Sleeve, SleeveAt};
use super::hydraulics::{
    chamber_capacitances, conduit_dq, orifice_flow, sqrtr, throttle_flow, Derived,
};
use super::params::Params;
use super::piston::{self, Friction};
use super::state::{ix, State, N_BASE, N_FULL};

/// Flows through one valve group's openings.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GroupFlows {
    /// Open areas towards chamber 1 and chamber 2 \[m²\].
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

/// Which derivatives each state enters (bit i of entry j: dx_i may depend on x_j), read off
/// [`CylinderModel::derivatives`] below; the solver's finite-difference Jacobian uses it to
/// perturb several states at once. `tests` below checks it against a dense Jacobian.
pub const SPARSITY: [u64; N_FULL] = {
    const fn rows(r: &[usize]) -> u64 {
        let mut m = 0;
        let mut k = 0;
        while k < r.len() {
            m |= 1 << r[k];
            k += 1;
        }
        m
    }
    use ix::*;
    [
        // p_l1: its throttle, its conduit.
        rows(&[P_L1, Q_L1]),
        rows(&[P_L2, Q_L2]),
        // Q_l1: conduit 1 and chamber 1.
        rows(&[P_L1, Q_L1, P1]),
        rows(&[P_L2, Q_L2, P2]),
        // p1, p2: conduits, both chambers (slots, cross-leak, bypass), piston, spool.
        rows(&[Q_L1, P1, P2, V_Z, V_Y]),
        rows(&[Q_L2, P1, P2, V_Z, V_Y, P_A]),
        // v_z: displacement flows, z.
        rows(&[P1, P2, V_Z, Z]),
        // z: slot areas and capacitances.
        rows(&[P1, P2]),
        // y: the bypass area, the spool's spring, stops and flow force.
        rows(&[P1, P2, V_Y]),
        // v_y: displacement flow, y, stops, damping.
        rows(&[P2, Y, V_Y, P_A]),
        // p_a: damping passage, bridge, spool force.
        rows(&[P2, V_Y, P_A]),
    ]
};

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

    fn group_flows(&self, group: Group, x: &State, c: &Controls, at: &SleeveAt) -> GroupFlows {
        let p = &self.params;
        let (a1, a2) = at.group_areas(group, x.z);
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
        self.flows_with_sleeve(x, c, &self.sleeve.at(c.sleeve_deg))
    }

    /// [`Self::flows`] with the sleeve at the controls' angle found already (`at`: the run
    /// driver keeps it from sample to sample).
    pub fn flows_with_sleeve(&self, x: &State, c: &Controls, at: &SleeveAt) -> Flows {
        self.flows_at(x, c, at, SpoolStop::of(&self.params, x.y))
    }

    /// [`Self::flows_with_sleeve`] with the spool's end-stop force in the form `stop` (see
    /// [`SpoolStop`]).
    pub fn flows_at(&self, x: &State, c: &Controls, at: &SleeveAt, stop: SpoolStop) -> Flows {
        let p = &self.params;
        let left = self.group_flows(Group::Left, x, c, at);
        let right = self.group_flows(Group::Right, x, c, at);
        let (c1, c2) = chamber_capacitances(p, &self.derived, x.z);
        let damper = if c.damper {
            damper::flows_in(p, &self.derived, x.p1, x.p2, x.y, x.v_y, x.p_a, stop)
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
        self.derivatives_in(x, c, mode, SpoolStop::of(&self.params, x.y), dx)
    }

    /// [`Self::derivatives`] with the spool's end-stop force in the form `stop`, as the
    /// friction is in the form `mode`: the simulation holds both for a piece of trajectory
    /// and switches them at located events.
    pub fn derivatives_in(
        &self,
        x: &State,
        c: &Controls,
        mode: Friction,
        stop: SpoolStop,
        dx: &mut [f64],
    ) -> Flows {
        self.derivatives_at(x, c, &self.sleeve.at(c.sleeve_deg), mode, stop, dx)
    }

    /// [`Self::derivatives_in`] with the sleeve at the controls' angle found already (`at`):
    /// the simulation finds it when the angle changes, not at each evaluation.
    pub fn derivatives_at(
        &self,
        x: &State,
        c: &Controls,
        at: &SleeveAt,
        mode: Friction,
        stop: SpoolStop,
        dx: &mut [f64],
    ) -> Flows {
        let p = &self.params;
        let f = self.flows_at(x, c, at, stop);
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

#[cfg(test)]
mod tests {
    use super::*;
    /// Every entry of a dense finite-difference Jacobian that is not zero lies inside
    /// [`SPARSITY`], over states spread across the stroke, both valve settings, the sleeve
    /// between detents, each friction regime, the spool inside, past its overlap and at its
    /// stops.
    #[test]
    fn sparsity_covers_every_dependence() {
        let model = CylinderModel::new(Params::paper().unwrap());
        let p = &model.params;
        let (z_lo, z_hi) = model.derived.stroke(p);
        let mut found = [0u64; N_FULL];
        for (k, z) in (0..=40)
            .map(|k| z_lo + (z_hi - z_lo) * k as f64 / 40.0)
            .enumerate()
        {
            for (valves, sleeve) in [
                ((true, false), 0.0),
                ((false, true), 90.0),
                ((true, true), 30.0),
                ((false, false), 45.0),
            ] {
                for mode in [Friction::Stuck, Friction::SlidingPos, Friction::SlidingNeg] {
                    let y_spool = [-1e-4, 0.5 * p.y_ov, 2.0 * p.y_ov + 1e-4, p.y_max + 1e-4][k % 4];
                    let x = State {
                        p_l1: 0.4 * p.p0 + 1e4 * k as f64,
                        p_l2: 0.3 * p.p0,
                        Q_l1: 1e-5,
                        Q_l2: -2e-5,
                        p1: 0.35 * p.p0 - 3e3 * k as f64,
                        p2: 0.25 * p.p0,
                        v_z: 0.1,
                        z,
                        y: y_spool,
                        v_y: 0.05,
                        p_a: 0.1 * p.p0,
                    };
                    let c = Controls {
                        valve_1: valves.0,
                        valve_2: valves.1,
                        sleeve_deg: sleeve,
                        damper: true,
                    };
                    let mut f0 = [0.0; N_FULL];
                    model.derivatives(&x, &c, mode, &mut f0);
                    let y0 = x.to_array();
                    for j in 0..N_FULL {
                        let mut y = y0;
                        y[j] += 1e-6 * y[j].abs().max(super::super::state::SCALES[j] * 1e-3);
                        let mut f = [0.0; N_FULL];
                        model.derivatives(&State::from_slice(&y, &x), &c, mode, &mut f);
                        for i in 0..N_FULL {
                            if f[i] != f0[i] {
                                found[j] |= 1 << i;
                            }
                        }
                    }
                }
            }
        }
        for j in 0..N_FULL {
            assert_eq!(
                found[j] & !SPARSITY[j],
                0,
                "column {j}: rows {:011b} not declared",
                found[j] & !SPARSITY[j]
            );
        }
        // The pattern is not wider than needed: each declared entry was seen.
        assert_eq!(found, SPARSITY);
    }
}

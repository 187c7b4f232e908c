//! The state vector, in the order of the reference solution (SPEC §9).

/// Number of states without the damper: p_l1, p_l2, Q_l1, Q_l2, p1, p2, v_z, z.
pub const N_BASE: usize = 8;
/// Number of states with the damper: the base states and y, v_y, p_a.
pub const N_FULL: usize = 11;

/// Index of each state in the solver's vector.
pub mod ix {
    pub const P_L1: usize = 0;
    pub const P_L2: usize = 1;
    pub const Q_L1: usize = 2;
    pub const Q_L2: usize = 3;
    pub const P1: usize = 4;
    pub const P2: usize = 5;
    pub const V_Z: usize = 6;
    pub const Z: usize = 7;
    pub const Y: usize = 8;
    pub const V_Y: usize = 9;
    pub const P_A: usize = 10;
}

/// Typical magnitude of each state, used for tolerances and finite-difference steps:
/// pressures 1e8 Pa, flows 1e-3 m³/s, velocities 1 m/s, positions 1e-2 m.
pub const SCALES: [f64; N_FULL] = [1e8, 1e8, 1e-3, 1e-3, 1e8, 1e8, 1.0, 1e-2, 1e-2, 1.0, 1e8];

/// The full state of the cylinder (SI units).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct State {
    pub p_l1: f64,
    pub p_l2: f64,
    pub Q_l1: f64,
    pub Q_l2: f64,
    pub p1: f64,
    pub p2: f64,
    pub v_z: f64,
    pub z: f64,
    pub y: f64,
    pub v_y: f64,
    pub p_a: f64,
}

impl State {
    pub fn to_array(&self) -> [f64; N_FULL] {
        [
            self.p_l1, self.p_l2, self.Q_l1, self.Q_l2, self.p1, self.p2, self.v_z, self.z, self.y,
            self.v_y, self.p_a,
        ]
    }

    /// Builds a state from the first 8 or all 11 entries; missing damper states come from
    /// `rest`.
    pub fn from_slice(x: &[f64], rest: &State) -> State {
        let g = |i: usize, d: f64| x.get(i).copied().unwrap_or(d);
        State {
            p_l1: g(ix::P_L1, rest.p_l1),
            p_l2: g(ix::P_L2, rest.p_l2),
            Q_l1: g(ix::Q_L1, rest.Q_l1),
            Q_l2: g(ix::Q_L2, rest.Q_l2),
            p1: g(ix::P1, rest.p1),
            p2: g(ix::P2, rest.p2),
            v_z: g(ix::V_Z, rest.v_z),
            z: g(ix::Z, rest.z),
            y: g(ix::Y, rest.y),
            v_y: g(ix::V_Y, rest.v_y),
            p_a: g(ix::P_A, rest.p_a),
        }
    }

    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}

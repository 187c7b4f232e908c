//! The Jacobian of the model's right-hand side (eqs. 2.3–2.9, 3.2–3.5, assembled in
//! [`CylinderModel::derivatives_at`]) at one state, in the friction regime the piston is in,
//! by central differences.
//!
//! The hybrid simulation holds v_z = 0 and z while the piston is stuck (SPEC §4): their
//! derivatives are zero whatever the state, so they are no dynamics of the stuck system and
//! are dropped; sliding, the regime's sign of the Coulomb force is held, as the solver holds
//! it over a piece. The spool's end-stop form is the one of y ([`SpoolStop::of`]).
//!
//! Why central differences and not an analytic Jacobian: the right-hand side is one function
//! shared with the solver, so the linearisation cannot drift from the model; central
//! differences are accurate to O(h²), and the orifices' square roots are smoothed below
//! p_tr (SPEC §3), so the derivative is defined everywhere but at the slot edges.
//!
//! The steps: a pressure moves by a thousandth of p_tr (1 Pa for the paper's set). At rest
//! the throttles and the closed group's cross-leak pass no flow, Δp ≈ 0, where sqrtr bends
//! over a width of p_tr: a step relative to the pressure itself (50 Pa at 5 MPa) or to its
//! typical size would straddle the bend and give the fastest real modes 40 % off (found by
//! `crates/core/tests/modes.rs`'s independent computation). Every other state moves by
//! [`REL_STEP`] of max(|x_j|, its typical size).

use crate::model::damper::SpoolStop;
use crate::model::state::{ix, State, N_FULL, SCALES};
use crate::model::{Controls, CylinderModel, Friction};

/// The relative step of the central differences, in units of each state's size
/// (max(|x_j|, its typical size)): near ε^(1/3) for double precision, where truncation and
/// rounding errors balance.
pub const REL_STEP: f64 = 1e-5;
/// A pressure's step in units of the laminar transition p_tr of the square-root laws.
pub const PRESSURE_STEP: f64 = 1e-3;

/// A linearisation dx/dt ≈ A·(x − x0) in scaled states ξ_j = x_j / s_j.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearisation {
    /// The kept states' indices in the model's state vector ([`ix`]).
    pub states: Vec<usize>,
    /// Each kept state's typical size s_j (SI), the scaling of ξ.
    pub scales: Vec<f64>,
    /// A in the scaled states, row-major, n × n: A_ij = (∂f_i/∂x_j)·s_j/s_i.
    pub a: Vec<f64>,
}

impl Linearisation {
    pub fn dim(&self) -> usize {
        self.states.len()
    }
    /// A_ij in SI units (∂f_i/∂x_j).
    pub fn si(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.dim() + j] * self.scales[i] / self.scales[j]
    }
}

/// The states the dynamics has in a regime: 8 or 11 (damper), less v_z and z when stuck.
pub fn kept_states(damper: bool, friction: Friction) -> Vec<usize> {
    let n = CylinderModel::dim(damper);
    (0..n)
        .filter(|&j| friction != Friction::Stuck || (j != ix::V_Z && j != ix::Z))
        .collect()
}

/// The central-difference step of state `j` (an index of [`ix`]) at value `x` (see the
/// module's text).
pub fn step(model: &CylinderModel, j: usize, x: f64) -> f64 {
    match j {
        ix::P_L1 | ix::P_L2 | ix::P1 | ix::P2 | ix::P_A => PRESSURE_STEP * model.params.p_tr,
        _ => REL_STEP * x.abs().max(SCALES[j]),
    }
}

/// A central-difference Jacobian of `f` (n_out = n_in = `x.len()`) at `x` with steps
/// `steps`, in states scaled by `scales`. Row-major.
pub fn central_differences(
    x: &[f64],
    steps: &[f64],
    scales: &[f64],
    mut f: impl FnMut(&[f64], &mut [f64]),
) -> Vec<f64> {
    let n = x.len();
    let mut a = vec![0.0; n * n];
    let (mut xp, mut fp, mut fm) = (x.to_vec(), vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let h = steps[j];
        xp[j] = x[j] + h;
        f(&xp, &mut fp);
        xp[j] = x[j] - h;
        f(&xp, &mut fm);
        xp[j] = x[j];
        // the step actually taken (x ± h rounded), scaled: ∂f_i/∂ξ_j / s_i
        let dx = (x[j] + h) - (x[j] - h);
        for i in 0..n {
            a[i * n + j] = (fp[i] - fm[i]) / dx * scales[j] / scales[i];
        }
    }
    a
}

/// The model linearised at state `x` with controls `c`, in regime `friction`.
pub fn linearise(
    model: &CylinderModel,
    x: &State,
    c: &Controls,
    friction: Friction,
) -> Linearisation {
    let states = kept_states(c.damper, friction);
    let scales: Vec<f64> = states.iter().map(|&j| SCALES[j]).collect();
    let full = x.to_array();
    let x0: Vec<f64> = states.iter().map(|&j| full[j]).collect();
    let steps: Vec<f64> = states.iter().map(|&j| step(model, j, full[j])).collect();
    let at = model.sleeve.at(c.sleeve_deg);
    let stop = SpoolStop::of(&model.params, x.y);
    let n_model = CylinderModel::dim(c.damper);
    let mut y = full;
    let mut dy = [0.0; N_FULL];
    let a = central_differences(&x0, &steps, &scales, |xi, out| {
        for (k, &j) in states.iter().enumerate() {
            y[j] = xi[k];
        }
        model.derivatives_at(
            &State::from_slice(&y, x),
            c,
            &at,
            friction,
            stop,
            &mut dy[..n_model],
        );
        for (k, &j) in states.iter().enumerate() {
            out[k] = dy[j];
        }
    });
    Linearisation { states, scales, a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn central_differences_of_a_linear_map_are_exact() {
        // f(x) = M x with M = [[1, 2], [3, 4]] in states of sizes 1 and 1e3
        let m = [1.0, 2.0, 3.0, 4.0];
        let s = [1.0, 1e3];
        let a = central_differences(&[0.5, 200.0], &[1e-5, 1e-2], &s, |x, f| {
            f[0] = m[0] * x[0] + m[1] * x[1];
            f[1] = m[2] * x[0] + m[3] * x[1];
        });
        // scaled: A_ij = M_ij s_j / s_i; exact but for rounding, ε·|f|/h ≈ 1e-16·400/1e-5
        let want = [1.0, 2e3, 3e-3, 4.0];
        for (g, w) in a.iter().zip(want) {
            assert!((g - w).abs() <= 1e-8 * w.abs(), "{g} vs {w}");
        }
    }

    #[test]
    fn stuck_drops_the_piston() {
        assert_eq!(kept_states(false, Friction::Stuck), vec![0, 1, 2, 3, 4, 5]);
        assert_eq!(kept_states(true, Friction::SlidingPos).len(), 11);
        assert_eq!(kept_states(true, Friction::Stuck).len(), 9);
    }
}

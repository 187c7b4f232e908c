//! The frequency response of the linearisation at one instant (issue 22, item 3): from an
//! input — the supply pressure p0 (pump ripple), an external force on the piston, the sleeve
//! angle — to an output (z, p1, p1 − p2), H(jω) = C·(jωI − A)⁻¹·B.
//!
//! A is [`super::linearise`]'s, in the scaled states ξ_j = x_j / s_j; B is the derivative of
//! the right-hand side with respect to the input, by central differences as A's columns are
//! (p0 through the parameters, the sleeve angle through the sleeve's openings), or exactly for
//! the force (it enters m·dv_z/dt = … + F, eq. 2.8, as 1/m). While the piston is stuck v_z and
//! z are no states: a force below the friction's margin moves nothing and z does not respond
//! (H = 0), as the hybrid model holds it.

use faer::c64;

use super::Linearisation;
use crate::model::damper::SpoolStop;
use crate::model::state::{ix, State, N_FULL};
use crate::model::{Controls, CylinderModel, Friction};

/// An input of the frequency response.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// The supply pressure p0 \[Pa\].
    P0,
    /// An external force on the piston, along +z \[N\].
    Force,
    /// The sleeve angle \[deg\].
    Sleeve,
}

impl Input {
    pub const ALL: [Input; 3] = [Input::P0, Input::Force, Input::Sleeve];
    pub fn name(self) -> &'static str {
        match self {
            Input::P0 => "p0",
            Input::Force => "force",
            Input::Sleeve => "sleeve",
        }
    }
    pub fn unit(self) -> &'static str {
        match self {
            Input::P0 => "Pa",
            Input::Force => "N",
            Input::Sleeve => "deg",
        }
    }
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|i| i.name() == s)
    }
}

/// An output of the frequency response.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// The piston position z \[m\].
    Z,
    /// The chamber 1 pressure \[Pa\].
    P1,
    /// The pressure difference p1 − p2 \[Pa\].
    P1MinusP2,
}

impl Output {
    pub const ALL: [Output; 3] = [Output::Z, Output::P1, Output::P1MinusP2];
    pub fn name(self) -> &'static str {
        match self {
            Output::Z => "z",
            Output::P1 => "p1",
            Output::P1MinusP2 => "p1-p2",
        }
    }
    pub fn unit(self) -> &'static str {
        match self {
            Output::Z => "m",
            Output::P1 | Output::P1MinusP2 => "Pa",
        }
    }
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|o| o.name() == s)
    }
    /// Its value at a state (SI).
    pub fn of(self, x: &State) -> f64 {
        match self {
            Output::Z => x.z,
            Output::P1 => x.p1,
            Output::P1MinusP2 => x.p1 - x.p2,
        }
    }
    /// Its weight on each full state (the row of C in SI).
    fn weight(self, j: usize) -> f64 {
        match (self, j) {
            (Output::Z, ix::Z) | (Output::P1 | Output::P1MinusP2, ix::P1) => 1.0,
            (Output::P1MinusP2, ix::P2) => -1.0,
            _ => 0.0,
        }
    }
}

/// The input column B in SI (∂f_i/∂u for the kept states `lin.states`).
pub fn input_column(
    model: &CylinderModel,
    x: &State,
    c: &Controls,
    friction: Friction,
    lin: &Linearisation,
    input: Input,
) -> Vec<f64> {
    let n_model = CylinderModel::dim(c.damper);
    let stop = SpoolStop::of(&model.params, x.y);
    let rhs = |m: &CylinderModel, deg: f64| {
        let mut dy = [0.0; N_FULL];
        let at = m.sleeve.at(deg);
        m.derivatives_at(x, c, &at, friction, stop, &mut dy[..n_model]);
        dy
    };
    let pick = |d: [f64; N_FULL]| -> Vec<f64> { lin.states.iter().map(|&j| d[j]).collect() };
    match input {
        Input::Force => lin
            .states
            .iter()
            .map(|&j| {
                if j == ix::V_Z {
                    1.0 / model.params.m
                } else {
                    0.0
                }
            })
            .collect(),
        Input::P0 => {
            let h = 1e-6 * model.params.p0;
            let with = |p0: f64| {
                let mut p = model.params.clone();
                p.p0 = p0;
                rhs(&CylinderModel::new(p), c.sleeve_deg)
            };
            let (fp, fm) = (
                pick(with(model.params.p0 + h)),
                pick(with(model.params.p0 - h)),
            );
            fp.iter()
                .zip(&fm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        }
        Input::Sleeve => {
            let h = 1e-4;
            let (fp, fm) = (
                pick(rhs(model, c.sleeve_deg + h)),
                pick(rhs(model, c.sleeve_deg - h)),
            );
            fp.iter()
                .zip(&fm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        }
    }
}

/// H(j·2πf) at each of `freq_hz`, the output per unit of the input (SI).
pub fn response(lin: &Linearisation, b_si: &[f64], output: Output, freq_hz: &[f64]) -> Vec<c64> {
    let n = lin.dim();
    // scaled: dξ/dt = A ξ + (B/s) u, y = (C∘s) ξ
    let b: Vec<f64> = b_si.iter().zip(&lin.scales).map(|(b, s)| b / s).collect();
    let cw: Vec<f64> = lin
        .states
        .iter()
        .zip(&lin.scales)
        .map(|(&j, s)| output.weight(j) * s)
        .collect();
    freq_hz
        .iter()
        .map(|&f| {
            let w = std::f64::consts::TAU * f;
            // (jωI − A) ξ = b
            let mut m: Vec<c64> = (0..n * n)
                .map(|k| {
                    let (i, j) = (k / n, k % n);
                    let d = if i == j {
                        c64::new(0.0, w)
                    } else {
                        c64::new(0.0, 0.0)
                    };
                    d - c64::new(lin.a[k], 0.0)
                })
                .collect();
            let mut r: Vec<c64> = b.iter().map(|&v| c64::new(v, 0.0)).collect();
            match solve(&mut m, &mut r, n) {
                true => r.iter().zip(&cw).fold(c64::new(0.0, 0.0), |acc, (x, c)| {
                    acc + *x * c64::new(*c, 0.0)
                }),
                false => c64::new(f64::NAN, f64::NAN),
            }
        })
        .collect()
}

/// Solves m·x = r in place (x in r) by Gaussian elimination with partial pivoting; false
/// when m is singular (ω on an undamped eigenvalue).
fn solve(m: &mut [c64], r: &mut [c64], n: usize) -> bool {
    for col in 0..n {
        let Some(piv) =
            (col..n).max_by(|&a, &b| m[a * n + col].norm().total_cmp(&m[b * n + col].norm()))
        else {
            return false;
        };
        if m[piv * n + col].norm() == 0.0 {
            return false;
        }
        if piv != col {
            for k in 0..n {
                m.swap(col * n + k, piv * n + k);
            }
            r.swap(col, piv);
        }
        let d = m[col * n + col];
        for row in col + 1..n {
            let f = m[row * n + col] / d;
            if f.norm() == 0.0 {
                continue;
            }
            for k in col..n {
                let v = m[col * n + k];
                m[row * n + k] -= f * v;
            }
            let v = r[col];
            r[row] -= f * v;
        }
    }
    for row in (0..n).rev() {
        let mut s = r[row];
        for k in row + 1..n {
            s -= m[row * n + k] * r[k];
        }
        r[row] = s / m[row * n + row];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mass_spring_damper_responds_as_its_transfer_function() {
        // x'' + 2ζω0 x' + ω0² x = F/m: states (v, x), output x, input F
        let (w0, zeta, m) = (2.0 * std::f64::consts::PI * 50.0, 0.1, 2.0);
        let lin = Linearisation {
            states: vec![ix::V_Z, ix::Z],
            scales: vec![0.1, 1e-3],
            a: vec![-2.0 * zeta * w0, -w0 * w0 * 1e-3 / 0.1, 0.1 / 1e-3, 0.0],
        };
        let b = vec![1.0 / m, 0.0];
        let f = [1.0, 50.0, 500.0];
        let h = response(&lin, &b, Output::Z, &f);
        for (f, h) in f.iter().zip(h) {
            let w = std::f64::consts::TAU * f;
            let want = c64::new(1.0 / m, 0.0) / c64::new(w0 * w0 - w * w, 2.0 * zeta * w0 * w);
            assert!(
                (h - want).norm() < 1e-9 * want.norm(),
                "{f} Hz: {h} vs {want}"
            );
        }
    }
}

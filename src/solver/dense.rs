//! One accepted step and its collocation polynomial (the dense output).

use super::radau::C;

/// An accepted step from t0 to t0 + h. The collocation polynomial through
/// (0, y0), (c1, y0 + Z1), (c2, y0 + Z2), (1, y0 + Z3) gives the solution anywhere inside it
/// (order 3, continuous across steps).
#[derive(Debug, Clone, Default)]
pub struct Step {
    pub t0: f64,
    pub h: f64,
    pub y0: Vec<f64>,
    /// Stage increments Z1, Z2, Z3, each of length n, one after the other.
    pub z: Vec<f64>,
}

/// Lagrange basis on the nodes {0, c1, c2, 1} for the nodes c1, c2, 1 (the increments), and
/// their derivatives, at θ.
fn basis(theta: f64) -> ([f64; 3], [f64; 3]) {
    let nodes = [0.0, C[0], C[1], C[2]];
    let mut l = [0.0; 3];
    let mut dl = [0.0; 3];
    for k in 0..3 {
        // The three nodes other than node k + 1.
        let mut o = [0.0; 3];
        let mut m = 0;
        for (j, &x) in nodes.iter().enumerate() {
            if j != k + 1 {
                o[m] = x;
                m += 1;
            }
        }
        let xk = nodes[k + 1];
        let den = (xk - o[0]) * (xk - o[1]) * (xk - o[2]);
        let (a, b, c) = (theta - o[0], theta - o[1], theta - o[2]);
        l[k] = a * b * c / den;
        dl[k] = (b * c + a * c + a * b) / den;
    }
    (l, dl)
}

impl Step {
    pub(crate) fn set(&mut self, t0: f64, h: f64, y0: &[f64], z: &[f64]) {
        self.t0 = t0;
        self.h = h;
        self.y0.clear();
        self.y0.extend_from_slice(y0);
        self.z.clear();
        self.z.extend_from_slice(z);
    }

    pub fn n(&self) -> usize {
        self.y0.len()
    }

    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    /// The state at the end of the step.
    pub fn y1(&self) -> Vec<f64> {
        let n = self.n();
        (0..n).map(|i| self.y0[i] + self.z[2 * n + i]).collect()
    }

    /// The solution at time t (inside the step; outside it extrapolates).
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        let n = self.n();
        let (l, _) = basis((t - self.t0) / self.h);
        for i in 0..n {
            out[i] =
                self.y0[i] + l[0] * self.z[i] + l[1] * self.z[n + i] + l[2] * self.z[2 * n + i];
        }
    }

    /// The time derivative of the collocation polynomial at t.
    pub fn derivative(&self, t: f64, out: &mut [f64]) {
        let n = self.n();
        let (_, dl) = basis((t - self.t0) / self.h);
        for i in 0..n {
            out[i] =
                (dl[0] * self.z[i] + dl[1] * self.z[n + i] + dl[2] * self.z[2 * n + i]) / self.h;
        }
    }

    /// The step restricted to [t0, t_cut]: the same polynomial, re-parametrised.
    pub fn truncated(&self, t_cut: f64) -> Step {
        let n = self.n();
        let h = t_cut - self.t0;
        let mut z = vec![0.0; 3 * n];
        let mut y = vec![0.0; n];
        for s in 0..3 {
            self.interpolate(self.t0 + C[s] * h, &mut y);
            for i in 0..n {
                z[s * n + i] = y[i] - self.y0[i];
            }
        }
        Step {
            t0: self.t0,
            h,
            y0: self.y0.clone(),
            z,
        }
    }
}

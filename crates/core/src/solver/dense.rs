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

/// The Lagrange basis of the nodes {0, c1, c2, 1} for the nodes c1, c2, 1 (the increments)
/// as cubics θ·(c + b·θ + a·θ²), coefficients [a, b, c] computed once: every sample of a
/// run (30 000 per paper move on the factors' fine grid) evaluates them.
const BASIS: [[f64; 3]; 3] = {
    let nodes = [0.0, C[0], C[1], C[2]];
    let mut out = [[0.0; 3]; 3];
    let mut k = 0;
    while k < 3 {
        // The two nodes other than 0 and node k + 1.
        let (o1, o2) = match k {
            0 => (nodes[2], nodes[3]),
            1 => (nodes[1], nodes[3]),
            _ => (nodes[1], nodes[2]),
        };
        let xk = nodes[k + 1];
        let den = xk * (xk - o1) * (xk - o2);
        out[k] = [1.0 / den, -(o1 + o2) / den, o1 * o2 / den];
        k += 1;
    }
    out
};

/// The basis and its derivatives at θ.
#[inline]
fn basis(theta: f64) -> ([f64; 3], [f64; 3]) {
    let mut l = [0.0; 3];
    let mut dl = [0.0; 3];
    for k in 0..3 {
        let [a, b, c] = BASIS[k];
        l[k] = theta * (c + theta * (b + theta * a));
        dl[k] = c + theta * (2.0 * b + theta * 3.0 * a);
    }
    (l, dl)
}

/// One state's collocation polynomial ([`Step::component`]): what the factors' fine grid
/// reads 30 000 times a move, in registers instead of behind the step's vectors.
#[derive(Debug, Clone, Copy)]
pub struct Component {
    t0: f64,
    h: f64,
    y0: f64,
    z: [f64; 3],
}

impl Component {
    /// The value when the polynomial is constant in floating point, as z's is while the
    /// piston sticks (its increments are then zero or Newton's ~1e-30 residue): [`Self::at`]
    /// returns y0 at every t in the step, bit for bit. Why that holds: each term l_k·Z_k is
    /// below 2·|Z_k| (|l_k| ≤ 1.61 on the step), and |Z_k| < |y0|·ε/8 keeps 2·|Z_k| under
    /// half the spacing of the floats next to y0 (which is at least |y0|·ε/4 on either side),
    /// so every partial sum y0 + l_k·Z_k rounds back to y0. y0 = ±0 is left out (the sum
    /// could flip its sign).
    #[inline]
    pub fn constant(&self) -> Option<f64> {
        let bound = self.y0.abs() * (f64::EPSILON / 8.0);
        (self.y0.is_finite() && self.y0 != 0.0 && self.z.iter().all(|v| v.abs() < bound))
            .then_some(self.y0)
    }

    /// The state at t: [`Step::interpolate`]'s arithmetic for this state, bit for bit.
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        let (l, _) = basis((t - self.t0) / self.h);
        self.y0 + l[0] * self.z[0] + l[1] * self.z[1] + l[2] * self.z[2]
    }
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
        let mut out = vec![0.0; self.n()];
        self.y1_into(&mut out);
        out
    }

    /// [`Self::y1`] into `out` (length n), without allocating.
    pub fn y1_into(&self, out: &mut [f64]) {
        // The last node is c3 = 1.
        self.node_into(C.len() - 1, out);
    }

    /// The solution at the k-th collocation node t0 + c_k·h: y0 + Z_k, the polynomial's value
    /// there by construction (into `out`, length n).
    pub fn node_into(&self, k: usize, out: &mut [f64]) {
        let n = self.n();
        for ((o, &y), &zk) in out[..n]
            .iter_mut()
            .zip(&self.y0)
            .zip(&self.z[k * n..(k + 1) * n])
        {
            *o = y + zk;
        }
    }

    /// The solution at time t (inside the step; outside it extrapolates).
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        let n = self.n();
        let (l, _) = basis((t - self.t0) / self.h);
        // Zipped slices (no bounds checks): this runs for every sample of every reader.
        let (z1, rest) = self.z.split_at(n);
        let (z2, z3) = rest.split_at(n);
        for ((((o, &y), &a), &b), &c) in out[..n].iter_mut().zip(&self.y0).zip(z1).zip(z2).zip(z3) {
            *o = y + l[0] * a + l[1] * b + l[2] * c;
        }
    }

    /// Component `i` of the solution at time t: the same numbers as [`Self::interpolate`]'s,
    /// for a reader of one state (the quality factors' fine grid reads z only).
    #[inline]
    pub fn interpolate_one(&self, t: f64, i: usize) -> f64 {
        self.component(i).at(t)
    }

    /// State `i`'s polynomial copied out, for a reader that evaluates it many times.
    #[inline]
    pub fn component(&self, i: usize) -> Component {
        let n = self.n();
        Component {
            t0: self.t0,
            h: self.h,
            y0: self.y0[i],
            z: [self.z[i], self.z[n + i], self.z[2 * n + i]],
        }
    }

    /// A bound on |y_i(t) − y0_i| over the step: the polynomial is Σ l_k(θ)·Z_k, and
    /// Σ |l_k(θ)| ≤ 1.61 on θ ∈ [0, 1] (Radau's nodes; 2 leaves room for rounding).
    pub fn reach(&self, i: usize) -> f64 {
        let n = self.n();
        2.0 * (0..3).map(|k| self.z[k * n + i].abs()).fold(0.0, f64::max)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A polynomial with zero increments is constant, and `at` says so bit for bit; a
    /// nonzero increment, or y0 = ±0, is not taken for a constant.
    #[test]
    fn a_constant_component_is_its_value_everywhere() {
        let mut step = Step::default();
        step.set(
            0.25,
            1e-3,
            &[1.5, -0.0125],
            &[1e-9, 0.0, 0.0, 0.0, -2e-9, 0.0],
        );
        let z = step.component(1);
        assert_eq!(z.constant(), Some(-0.0125));
        for k in 0..=20 {
            let t = 0.25 + 1e-3 * k as f64 / 20.0;
            assert_eq!(z.at(t).to_bits(), (-0.0125f64).to_bits(), "t = {t}");
        }
        assert_eq!(step.component(0).constant(), None);
        // Newton's residue on a stuck piston: far below z's last bit.
        for y0 in [0.0125, 0.015625, -0.015625, 3.0e-3] {
            let tiny = y0 * f64::EPSILON / 8.5;
            step.set(0.25, 1e-3, &[y0], &[tiny, -tiny, tiny]);
            let z = step.component(0);
            assert_eq!(z.constant(), Some(y0));
            for k in 0..=20 {
                let t = 0.25 + 1e-3 * k as f64 / 20.0;
                assert_eq!(z.at(t).to_bits(), y0.to_bits(), "y0 = {y0}, t = {t}");
            }
            step.set(0.25, 1e-3, &[y0], &[tiny, 4.0 * tiny, tiny]);
            assert_eq!(step.component(0).constant(), None);
        }
        // Random magnitudes and increments just inside the bound.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let y0 = (uniform() - 0.5) * 10f64.powf(6.0 * uniform() - 4.0);
            let b = y0.abs() * f64::EPSILON / 8.0;
            let z: Vec<f64> = (0..3)
                .map(|_| (2.0 * uniform() - 1.0) * b * 0.999)
                .collect();
            step.set(0.0, 1e-3, &[y0], &z);
            let c = step.component(0);
            assert_eq!(c.constant(), Some(y0));
            for k in 0..=16 {
                let t = 1e-3 * k as f64 / 16.0;
                assert_eq!(
                    c.at(t).to_bits(),
                    y0.to_bits(),
                    "y0 = {y0}, z = {z:?}, t = {t}"
                );
            }
        }
        step.set(0.25, 1e-3, &[0.0, -0.0], &[0.0; 6]);
        assert_eq!(step.component(0).constant(), None);
        assert_eq!(step.component(1).constant(), None);
    }

    /// The basis interpolates: l_k is 1 at its node, 0 at the others (and at 0), and its
    /// derivative is the difference quotient's limit.
    #[test]
    fn the_basis_is_lagrange_on_the_nodes() {
        let nodes = [0.0, C[0], C[1], C[2]];
        for (m, &x) in nodes.iter().enumerate() {
            let (l, _) = basis(x);
            for k in 0..3 {
                let want = if m == k + 1 { 1.0 } else { 0.0 };
                assert!((l[k] - want).abs() < 1e-13, "l_{k}({x}) = {}", l[k]);
            }
        }
        for theta in [0.1, 0.5, 0.9, 1.3] {
            let (_, dl) = basis(theta);
            let d = 1e-6;
            let (lp, _) = basis(theta + d);
            let (lm, _) = basis(theta - d);
            for k in 0..3 {
                assert!((dl[k] - (lp[k] - lm[k]) / (2.0 * d)).abs() < 1e-7);
            }
        }
    }
}

//! Eigenvalues, right and left eigenvectors and participation factors of a real matrix.
//!
//! faer's `eigen` (the real Schur form by the QR algorithm, then back-substitution) gives the
//! right eigenvectors R; the left ones are the rows of R⁻¹, normalised so that l_k·r_k = 1.
//! The participation of state i in mode k is then p_ik = r_ik·l_ki (Pérez-Arriaga, Verghese
//! and Schweppe 1982): unit-free, unchanged by any scaling of the states, Σ_i p_ik = 1. The
//! shares reported are |p_ik| / Σ_i |p_ik|, in [0, 1] and summing to 1 also for complex
//! modes. Where R is singular (a defective matrix: two modes merging) the shares fall back to
//! the right eigenvector's scaled magnitudes |r_ik|² / Σ_i |r_ik|², the other measure of a
//! mode's make-up the issue allows.

use faer::c64 as Complex64;
use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;

/// One eigenvalue with its right eigenvector and participation shares.
#[derive(Debug, Clone, PartialEq)]
pub struct EigenPair {
    /// λ \[1/s\].
    pub lambda: Complex64,
    /// The right eigenvector, in the matrix's (scaled) states, largest entry 1.
    pub vector: Vec<Complex64>,
    /// Each state's share of the mode, summing to 1.
    pub shares: Vec<f64>,
}

/// Why no eigen-decomposition came back.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EigenError {
    #[error("the linearisation has a non-finite entry (row {row}, column {col})")]
    NotFinite { row: usize, col: usize },
    #[error("the eigenvalue iteration did not converge")]
    NoConvergence,
    #[error("a matrix of {len} entries is not {n} × {n}")]
    NotSquare { len: usize, n: usize },
}

/// Every eigenvalue of the n × n row-major `a` with im ≥ 0 (a complex pair once), ordered by
/// |λ|, slowest first.
pub fn eigen_pairs(a: &[f64], n: usize) -> Result<Vec<EigenPair>, EigenError> {
    if a.len() != n * n {
        return Err(EigenError::NotSquare { len: a.len(), n });
    }
    if let Some(k) = a.iter().position(|v| !v.is_finite()) {
        return Err(EigenError::NotFinite {
            row: k / n.max(1),
            col: k % n.max(1),
        });
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let m = Mat::<f64>::from_fn(n, n, |i, j| a[i * n + j]);
    let evd = m.eigen().map_err(|_| EigenError::NoConvergence)?;
    let s = evd.S().column_vector();
    let r = evd.U();
    let l = r.partial_piv_lu().inverse();
    let invertible =
        (0..n).all(|i| (0..n).all(|j| l[(i, j)].re.is_finite() && l[(i, j)].im.is_finite()));
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let lambda = s[k];
        // a conjugate pair once: the real Schur form gives real eigenvalues an im of exactly 0
        if lambda.im < 0.0 {
            continue;
        }
        let mut p: Vec<f64> = (0..n)
            .map(|i| {
                if invertible {
                    (r[(i, k)] * l[(k, i)]).norm()
                } else {
                    r[(i, k)].norm_sqr()
                }
            })
            .collect();
        let sum: f64 = p.iter().sum();
        if sum > 0.0 && sum.is_finite() {
            p.iter_mut().for_each(|v| *v /= sum);
        }
        let big = (0..n)
            .map(|i| r[(i, k)])
            .max_by(|x, y| x.norm().total_cmp(&y.norm()))
            .unwrap_or(Complex64::new(1.0, 0.0));
        let vector = (0..n)
            .map(|i| {
                if big.norm() > 0.0 {
                    r[(i, k)] / big
                } else {
                    r[(i, k)]
                }
            })
            .collect();
        out.push(EigenPair {
            lambda,
            vector,
            shares: p,
        });
    }
    out.sort_by(|x, y| {
        x.lambda
            .norm()
            .total_cmp(&y.lambda.norm())
            .then(x.lambda.im.total_cmp(&y.lambda.im))
    });
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotation_with_decay_gives_one_pair() {
        // [[-1, -10], [10, -1]]: λ = −1 ± 10i
        let e = eigen_pairs(&[-1.0, -10.0, 10.0, -1.0], 2).unwrap();
        assert_eq!(e.len(), 1);
        assert!((e[0].lambda - Complex64::new(-1.0, 10.0)).norm() < 1e-12);
        assert!((e[0].shares[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_triangular_matrix_has_its_diagonal_and_shares_sum_to_one() {
        let e = eigen_pairs(&[-1.0, 5.0, 0.0, -3.0], 2).unwrap();
        assert_eq!(e.len(), 2);
        assert!((e[0].lambda.re + 1.0).abs() < 1e-12);
        assert!((e[1].lambda.re + 3.0).abs() < 1e-12);
        for m in &e {
            assert!((m.shares.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        // λ = −1 belongs to state 0 alone (its column of A is [−1, 0])
        assert!((e[0].shares[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_non_finite_entry_is_refused() {
        assert!(matches!(
            eigen_pairs(&[1.0, f64::NAN, 0.0, 1.0], 2),
            Err(EigenError::NotFinite { row: 0, col: 1 })
        ));
    }
}

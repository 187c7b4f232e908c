//! Eigenvalues, right and left eigenvectors and participation factors of a real matrix.
//!
//! The participation of state i in mode k is p_ik = r_ik·l_ki (Pérez-Arriaga, Verghese and
//! Schweppe 1982), r_k the right and l_k the left eigenvector (a row with l_k·A = λ_k·l_k)
//! normalised so that l_k·r_k = 1: unit-free, unchanged by any scaling of the states,
//! Σ_i p_ik = 1. The shares reported are |p_ik| / Σ_i |p_ik|, in [0, 1] and summing to 1
//! also for complex modes; the normalisation of l_k cancels in them, so they are
//! |r_ik|·|l_ki| / Σ_i |r_ik|·|l_ki| for any scaling of l_k. Where the left and right
//! vectors give no finite share (a defective matrix: two modes merging) the shares fall back
//! to the right eigenvector's scaled magnitudes |r_ik|² / Σ_i |r_ik|², the other measure of a
//! mode's make-up the issue allows.
//!
//! **How.** nalgebra's real Schur decomposition A = Q·T·Qᵀ (Francis double-shift QR), then
//! each eigenvector of the quasi-triangular T by substitution — right ones T·x = λx upwards
//! from the eigenvalue's block, left ones Tᵀ·z = λz downwards — as LAPACK's dtrevc does
//! (1×1 and 2×2 diagonal blocks, complex arithmetic for a complex λ, a pivot below
//! ε·‖T‖ raised to it), and r = Q·x, l = Q·z. Written here because at n = 11 faer's
//! `eigen` took 18.1 µs and the complex inverse of its eigenvectors 4.0 µs, most of the
//! modes' 24 µs an instant against the 16.6 µs of issue 22's goal; nalgebra's Schur with Q
//! takes 6.0 µs but gives no eigenvectors. Where the QR iteration does not converge or a
//! vector is not finite, faer's path (`faer_pairs`, the earlier code) answers instead.
//! The tests hold the two against each other on the paper's Jacobians along the move and on
//! random and near-defective matrices.

use faer::c64 as Complex64;
use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;
use nalgebra::DMatrix;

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
    let schur = nalgebra::linalg::Schur::try_new(
        DMatrix::from_row_slice(n, n, a),
        f64::EPSILON,
        30 * n.max(10),
    );
    let mut out = match schur.and_then(|s| from_schur(s, n)) {
        Some(out) => out,
        None => faer_pairs(a, n)?,
    };
    sort(&mut out);
    Ok(out)
}

/// Slowest first; of equal |λ|, the lower im first.
fn sort(out: &mut [EigenPair]) {
    out.sort_by(|x, y| {
        x.lambda
            .norm()
            .total_cmp(&y.lambda.norm())
            .then(x.lambda.im.total_cmp(&y.lambda.im))
    });
}

/// The diagonal blocks (start, size) of the upper quasi-triangular `t`: 2 where the
/// subdiagonal entry below the start is not zero.
fn blocks(t: impl Fn(usize, usize) -> f64, n: usize) -> Vec<(usize, usize)> {
    let mut b = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        let size = if k + 1 < n && t(k + 1, k) != 0.0 {
            2
        } else {
            1
        };
        b.push((k, size));
        k += size;
    }
    b
}

/// The eigenvalues of a 2 × 2 block [[a, b], [c, d]], the one of im ≥ 0 (or the larger real
/// one) first.
fn eig22(a: f64, b: f64, c: f64, d: f64) -> [Complex64; 2] {
    let (half, p) = ((a + d) / 2.0, (a - d) / 2.0);
    let discr = p * p + b * c;
    if discr < 0.0 {
        let im = (-discr).sqrt();
        [Complex64::new(half, im), Complex64::new(half, -im)]
    } else {
        // real: the root of the larger magnitude without cancellation, the other by the product
        let s = discr.sqrt();
        let big = half + if half >= 0.0 { s } else { -s };
        let small = if big != 0.0 {
            (a * d - b * c) / big
        } else {
            0.0
        };
        [Complex64::new(big, 0.0), Complex64::new(small, 0.0)]
    }
}

/// x with T·x = λx of the upper quasi-triangular `t` (`blocks` its diagonal blocks), for the
/// eigenvalue λ of block `k`: zero below the block, by substitution upwards; a pivot below
/// `smin` is raised to it (a defective or near-defective T), as LAPACK's dtrevc.
fn upper_vector(
    t: impl Fn(usize, usize) -> f64,
    blocks: &[(usize, usize)],
    k: usize,
    lambda: Complex64,
    smin: f64,
    x: &mut [Complex64],
) {
    let zero = Complex64::new(0.0, 0.0);
    x.fill(zero);
    let (s, size) = blocks[k];
    let end = s + size;
    if size == 1 {
        x[s] = Complex64::new(1.0, 0.0);
    } else {
        // (B − λ)x = 0 of the block B = [[a, b], [c, d]]: the larger of two proportional forms
        let (a, b, c, d) = (t(s, s), t(s, s + 1), t(s + 1, s), t(s + 1, s + 1));
        let u = [Complex64::new(b, 0.0), lambda - a];
        let w = [lambda - d, Complex64::new(c, 0.0)];
        let pick = if u[0].l1_norm() + u[1].l1_norm() >= w[0].l1_norm() + w[1].l1_norm() {
            u
        } else {
            w
        };
        x[s] = pick[0];
        x[s + 1] = pick[1];
    }
    for &(i, sz) in blocks[..k].iter().rev() {
        let rhs = |r: usize| -> Complex64 {
            let mut acc = zero;
            for (j, &xj) in x.iter().enumerate().take(end).skip(i + sz) {
                acc -= xj * t(r, j);
            }
            acc
        };
        if sz == 1 {
            let mut den = Complex64::new(t(i, i), 0.0) - lambda;
            if den.l1_norm() < smin {
                den = Complex64::new(smin, 0.0);
            }
            x[i] = rhs(i) / den;
        } else {
            let m = [
                [
                    Complex64::new(t(i, i), 0.0) - lambda,
                    Complex64::new(t(i, i + 1), 0.0),
                ],
                [
                    Complex64::new(t(i + 1, i), 0.0),
                    Complex64::new(t(i + 1, i + 1), 0.0) - lambda,
                ],
            ];
            let r = [rhs(i), rhs(i + 1)];
            let y = solve22(m, r, smin);
            x[i] = y[0];
            x[i + 1] = y[1];
        }
    }
}

/// The 2 × 2 complex system m·y = r by elimination with complete pivoting, pivots below
/// `smin` (in |re| + |im|) raised to it (LAPACK's dlaln2).
fn solve22(m: [[Complex64; 2]; 2], r: [Complex64; 2], smin: f64) -> [Complex64; 2] {
    let mut piv = (0, 0);
    for (i, row) in m.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            if v.l1_norm() > m[piv.0][piv.1].l1_norm() {
                piv = (i, j);
            }
        }
    }
    let (pi, pj) = piv;
    if m[pi][pj].l1_norm() < smin {
        return [r[0] / smin, r[1] / smin];
    }
    let (oi, oj) = (1 - pi, 1 - pj);
    let l = m[oi][pj] / m[pi][pj];
    let mut u = m[oi][oj] - l * m[pi][oj];
    if u.l1_norm() < smin {
        u = Complex64::new(smin, 0.0);
    }
    let mut y = [Complex64::new(0.0, 0.0); 2];
    y[oj] = (r[oi] - l * r[pi]) / u;
    y[pj] = (r[pi] - m[pi][oj] * y[oj]) / m[pi][pj];
    y
}

/// The pairs from A = Q·T·Qᵀ; `None` where a vector is not finite.
fn from_schur(
    schur: nalgebra::linalg::Schur<f64, nalgebra::Dyn>,
    n: usize,
) -> Option<Vec<EigenPair>> {
    let (q, t) = schur.unpack();
    // column-major, as nalgebra stores them
    let (q, t) = (q.as_slice(), t.as_slice());
    let tt = |i: usize, j: usize| t[i + j * n];
    // Tᵀ with rows and columns reversed: upper quasi-triangular again, so the left vectors
    // come by the same substitution
    let tr = |i: usize, j: usize| t[(n - 1 - j) + (n - 1 - i) * n];
    let bl = blocks(tt, n);
    let br: Vec<(usize, usize)> = bl.iter().rev().map(|&(s, sz)| (n - s - sz, sz)).collect();
    let mut norm = 0.0;
    for j in 0..n {
        for i in 0..(j + 2).min(n) {
            norm += tt(i, j).abs();
        }
    }
    let smin = (f64::EPSILON * norm).max(f64::MIN_POSITIVE);
    let zero = Complex64::new(0.0, 0.0);
    let (mut x, mut z) = (vec![zero; n], vec![zero; n]);
    let mut out = Vec::with_capacity(n);
    for (k, &(s, size)) in bl.iter().enumerate() {
        let lambdas = if size == 1 {
            [Complex64::new(tt(s, s), 0.0); 2]
        } else {
            eig22(tt(s, s), tt(s, s + 1), tt(s + 1, s), tt(s + 1, s + 1))
        };
        let count = if size == 2 && lambdas[0].im == 0.0 {
            2
        } else {
            1
        };
        for &lambda in &lambdas[..count] {
            upper_vector(tt, &bl, k, lambda, smin, &mut x);
            upper_vector(tr, &br, bl.len() - 1 - k, lambda, smin, &mut z);
            z.reverse();
            let end = s + size;
            // r = Q·x (x is zero below the block), l = Q·z (z zero above it)
            let mut r = vec![zero; n];
            let mut l = vec![zero; n];
            for (j, col) in q.chunks_exact(n).enumerate() {
                if j < end {
                    r.iter_mut().zip(col).for_each(|(r, &q)| *r += x[j] * q);
                }
                if j >= s {
                    l.iter_mut().zip(col).for_each(|(l, &q)| *l += z[j] * q);
                }
            }
            // |r|·|l| by one root (hypot is the slower)
            let mut p: Vec<f64> = r
                .iter()
                .zip(&l)
                .map(|(r, l)| (r.norm_sqr() * l.norm_sqr()).sqrt())
                .collect();
            let sum: f64 = p.iter().sum();
            if !(sum > 0.0 && sum.is_finite()) {
                p = r.iter().map(|v| v.norm_sqr()).collect();
            }
            let sum: f64 = p.iter().sum();
            if !(sum > 0.0 && sum.is_finite()) {
                return None;
            }
            p.iter_mut().for_each(|v| *v /= sum);
            out.push(EigenPair {
                lambda,
                vector: scaled(r),
                shares: p,
            });
        }
    }
    Some(out)
}

/// `v` over its largest entry (the last of equal ones).
fn scaled(mut v: Vec<Complex64>) -> Vec<Complex64> {
    let mut big = (0.0, Complex64::new(1.0, 0.0));
    for &e in &v {
        let m = e.norm_sqr();
        if m >= big.0 {
            big = (m, e);
        }
    }
    if big.0 > 0.0 {
        v.iter_mut().for_each(|e| *e /= big.1);
    }
    v
}

/// The same pairs by faer's `eigen` and the complex inverse of its eigenvectors (the earlier
/// code, 22 µs at n = 11): where nalgebra's QR iteration does not converge.
fn faer_pairs(a: &[f64], n: usize) -> Result<Vec<EigenPair>, EigenError> {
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
    sort(&mut out);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The largest differences of `eigen_pairs` from faer's path (the earlier code) on `a`:
    /// eigenvalue (relative to |λ|, with a floor of 1e-3 of ‖A‖ for λ near 0), share, and
    /// vector up to a complex scale (relative), these two weighted by the eigenvalue's gap.
    fn differences(a: &[f64], n: usize) -> (f64, f64, f64) {
        let new = eigen_pairs(a, n).unwrap();
        let old = faer_pairs(a, n).unwrap();
        assert_eq!(new.len(), old.len(), "{a:?}");
        let norm = a.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let mut taken = vec![false; old.len()];
        let (mut dl, mut ds, mut dv) = (0.0f64, 0.0f64, 0.0f64);
        for p in &new {
            let k = (0..old.len())
                .filter(|&k| !taken[k])
                .min_by(|&x, &y| {
                    (old[x].lambda - p.lambda)
                        .norm()
                        .total_cmp(&(old[y].lambda - p.lambda).norm())
                })
                .unwrap();
            taken[k] = true;
            let o = &old[k];
            // an eigenvector is determined to ε over its eigenvalue's relative gap to the
            // others: where two nearly coincide (the two conduits at rest, 1e-12 apart) either
            // solver's vectors of the two are any mix of them, so the tolerance of vectors and
            // shares grows as 1e-6 / gap below a gap of 1e-6
            let gap = old
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .flat_map(|(_, x)| [x.lambda, x.lambda.conj()])
                .chain((o.lambda.im != 0.0).then(|| o.lambda.conj()))
                .map(|x| (x - o.lambda).norm() / o.lambda.norm().max(1e-3 * norm))
                .fold(f64::INFINITY, f64::min);
            let weight = gap.min(1e-6) / 1e-6;
            dl = dl.max((o.lambda - p.lambda).norm() / o.lambda.norm().max(1e-3 * norm));
            for (x, y) in p.shares.iter().zip(&o.shares) {
                ds = ds.max((x - y).abs() * weight);
            }
            let dot = |u: &[Complex64], v: &[Complex64]| {
                u.iter()
                    .zip(v)
                    .fold(Complex64::new(0.0, 0.0), |acc, (x, y)| acc + x.conj() * y)
            };
            let c = dot(&o.vector, &p.vector) / dot(&o.vector, &o.vector);
            let res: f64 = p
                .vector
                .iter()
                .zip(&o.vector)
                .map(|(x, y)| (x - c * y).norm_sqr())
                .sum();
            let size: f64 = p.vector.iter().map(|x| x.norm_sqr()).sum();
            dv = dv.max((res / size).sqrt() * weight);
        }
        (dl, ds, dv)
    }

    fn assert_close(a: &[f64], n: usize, what: &str) {
        // by nalgebra's Schur form, not the fallback
        let schur = nalgebra::linalg::Schur::try_new(
            DMatrix::from_row_slice(n, n, a),
            f64::EPSILON,
            30 * n.max(10),
        );
        assert!(
            schur.and_then(|s| from_schur(s, n)).is_some(),
            "{what}: fell back"
        );
        let (dl, ds, dv) = differences(a, n);
        assert!(
            dl <= 1e-10 && ds <= 1e-8 && dv <= 1e-8,
            "{what}: eigenvalue {dl:e}, share {ds:e}, vector {dv:e}: {:?}",
            eigen_pairs(a, n)
                .unwrap()
                .iter()
                .map(|p| p.lambda)
                .collect::<Vec<_>>()
        );
    }

    #[test]
    fn the_paper_jacobians_along_the_move_match_faer() {
        use crate::model::{Friction, Params};
        use crate::run::{on_sample, Runner};
        use crate::scenario::builtin;
        use crate::sim::SimConfig;
        let mut count = 0;
        for sc in ["paper_damper.toml", "paper_no_damper.toml"] {
            let sc = builtin(sc).unwrap();
            let mut r = Runner::for_scenario(
                Params::paper().unwrap(),
                &sc,
                SimConfig::default(),
                Some(3e-3),
            )
            .unwrap();
            let mut snaps = Vec::new();
            r.advance_to(
                0.3,
                None,
                &mut on_sample(|s| {
                    snaps.push(*s);
                    Ok(())
                }),
            )
            .unwrap();
            let model = r.model().clone();
            for s in &snaps {
                // the regime of the instant and the others at the same state
                for f in [Friction::Stuck, Friction::SlidingPos, Friction::SlidingNeg] {
                    let lin = crate::analysis::modes::linearise(&model, &s.state, &s.controls, f);
                    assert_close(&lin.a, lin.dim(), &format!("t = {} {f:?}", s.t));
                    count += 1;
                }
            }
        }
        assert!(count > 500, "{count} Jacobians");
    }

    #[test]
    fn random_matrices_match_faer() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for case in 0..600 {
            let n = 2 + case % 12;
            // entries over a few decades, as the scaled Jacobians' (and plain uniform ones)
            let a: Vec<f64> = (0..n * n)
                .map(|_| {
                    let v = rng.random::<f64>() * 2.0 - 1.0;
                    if case % 2 == 0 {
                        v
                    } else {
                        v * 10f64.powf(rng.random::<f64>() * 4.0)
                    }
                })
                .collect();
            assert_close(&a, n, &format!("case {case}"));
        }
    }

    /// S·B·S⁻¹ of a block-diagonal B of the given 1 × 1 and 2 × 2 blocks, S random.
    fn similar(blocks: &[&[f64]], rng: &mut impl Rng) -> (Vec<f64>, usize) {
        let n: usize = blocks
            .iter()
            .map(|b| if b.len() == 1 { 1 } else { 2 })
            .sum();
        let mut b = DMatrix::<f64>::zeros(n, n);
        let mut k = 0;
        for bl in blocks {
            if bl.len() == 1 {
                b[(k, k)] = bl[0];
                k += 1;
            } else {
                b[(k, k)] = bl[0];
                b[(k, k + 1)] = bl[1];
                b[(k + 1, k)] = bl[2];
                b[(k + 1, k + 1)] = bl[3];
                k += 2;
            }
        }
        let s = DMatrix::<f64>::from_fn(n, n, |i, j| {
            f64::from(u8::from(i == j)) * 2.0 + rng.random::<f64>() - 0.5
        });
        let a = &s * b * s.clone().try_inverse().unwrap();
        (a.transpose().as_slice().to_vec(), n)
    }

    #[test]
    fn near_equal_eigenvalues_match_faer() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for gap in [1e-2, 1e-4, 1e-6] {
            for _ in 0..20 {
                // two complex pairs and two real modes close to each other, as the two sides'
                // chamber modes at mid-stroke
                let (a, n) = similar(
                    &[
                        &[-1.0, 30.0, -30.0, -1.0],
                        &[-1.0, 30.0 * (1.0 + gap), -30.0 * (1.0 + gap), -1.0],
                        &[-5.0],
                        &[-5.0 * (1.0 + gap)],
                        &[-0.2],
                    ],
                    &mut rng,
                );
                let (dl, ds, dv) = differences(&a, n);
                // an eigenvector's error grows as ε / gap: the tolerance of the shares and
                // vectors with it
                let tol = 1e-8f64.max(1e-14 / gap);
                assert!(
                    dl <= 1e-10 && ds <= tol && dv <= tol,
                    "gap {gap}: {dl:e} {ds:e} {dv:e}"
                );
            }
        }
    }

    #[test]
    fn a_defective_matrix_gives_finite_modes_near_faer() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        // a Jordan block of −3 beside a pair and a real mode; the exact triangular form too
        let jordan = [-3.0, 1.0, 0.0, -3.0];
        let (a, n) = similar(&[&jordan, &[-1.0, 4.0, -4.0, -1.0], &[-7.0]], &mut rng);
        for (a, n) in [(a, n), (jordan.to_vec(), 2)] {
            let new = eigen_pairs(&a, n).unwrap();
            let old = faer_pairs(&a, n).unwrap();
            // the merged pair may split into two real modes or a complex pair, by √ε
            let near = |x: Complex64, of: &[EigenPair]| {
                of.iter()
                    .any(|o| (o.lambda - x).norm() < 1e-6 || (o.lambda.conj() - x).norm() < 1e-6)
            };
            for p in &new {
                assert!(near(p.lambda, &old), "{p:?} {old:?}");
            }
            for o in &old {
                assert!(near(o.lambda, &new), "{o:?} {new:?}");
            }
            for p in &new {
                assert!((p.shares.iter().sum::<f64>() - 1.0).abs() < 1e-12);
                assert!(p
                    .shares
                    .iter()
                    .chain(p.vector.iter().map(|v| &v.re))
                    .all(|v| v.is_finite()));
            }
        }
    }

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

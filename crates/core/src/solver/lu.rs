//! LU factorisation with partial pivoting of the small dense Newton matrices, real and
//! complex, in buffers the stepper owns.
//!
//! Why hand-written: Radau IIA factors two n×n matrices (n = 8 or 11 here) whenever the
//! step size or the Jacobian changes, and solves with them ~4 times per step. nalgebra's
//! `DMatrix::lu` allocates the matrix and its permutation on every factorisation and goes
//! through its generic storage on every solve; at n ≤ 11 that overhead is as large as the
//! arithmetic. This is the textbook algorithm (Golub & Van Loan, Alg. 3.4.1: row pivoting
//! on the largest modulus) on one flat row-major buffer reused from step to step; the solves
//! run down the factors' columns with the pivots' reciprocals kept (Alg. 3.1.3's column
//! form), and the model's two sizes have loops of fixed length (see [`Lu::solve`]). The
//! Newton matrices are sparse (the model's Jacobian pattern plus little fill-in), so the
//! row updates and the complex solves visit only nonzeros — what a general dense LU does
//! not, and a sparse solver's symbolic analysis would cost more than it saves at n = 11.
//! The tests below check it against nalgebra's LU on random and on singular matrices.

use nalgebra::Complex;

/// The scalar operations the factorisation needs, for `f64` and `Complex<f64>`.
pub trait Scalar:
    Copy
    + Default
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::SubAssign
{
    /// A cheap modulus for choosing pivots (|x|, or |re| + |im|).
    fn modulus(self) -> f64;
    fn is_zero(self) -> bool;
    fn one() -> Self;
    /// Whether the solves visit only the factors' nonzeros (see [`Lu::solve`]).
    const SPARSE_SOLVES: bool;
}

impl Scalar for f64 {
    const SPARSE_SOLVES: bool = false;
    #[inline]
    fn modulus(self) -> f64 {
        self.abs()
    }
    #[inline]
    fn is_zero(self) -> bool {
        self == 0.0
    }
    #[inline]
    fn one() -> Self {
        1.0
    }
}

impl Scalar for Complex<f64> {
    const SPARSE_SOLVES: bool = true;
    #[inline]
    fn modulus(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    #[inline]
    fn is_zero(self) -> bool {
        self.re == 0.0 && self.im == 0.0
    }
    #[inline]
    fn one() -> Self {
        Complex::new(1.0, 0.0)
    }
}

/// One nonzero of a triangular factor: row `i`, column `j`, value `v`.
#[derive(Debug, Clone, Copy, Default)]
struct Entry<T> {
    i: u32,
    j: u32,
    v: T,
}

impl<T> Entry<T> {
    fn new(i: usize, j: usize, v: T) -> Self {
        // n is 8 or 11 here (a few dozen at most anywhere): far inside u32.
        Self {
            i: i as u32,
            j: j as u32,
            v,
        }
    }
}

/// P·A = L·U of an n×n matrix, L unit lower and U upper triangular, both in `a`.
#[derive(Debug, Clone, Default)]
pub struct Lu<T> {
    n: usize,
    /// Row-major n×n: U on and above the diagonal, L's multipliers below.
    a: Vec<T>,
    /// The factors by column (column k at `cols[k·n..]`), for the solves, which go down
    /// the columns: each unknown found updates every later right-hand side at once, so the
    /// updates are independent of each other instead of one dependent chain per row.
    cols: Vec<T>,
    /// For [`Scalar::SPARSE_SOLVES`]: L's nonzeros below the diagonal column by column, then
    /// U's above it divided by their row's pivot (D⁻¹U has a unit diagonal) from the last
    /// column back; `split` entries belong to L. The model's Newton matrices stay sparse
    /// when factored (n = 11: 13–18 of L's 55 entries and 22–27 of U's are nonzero).
    entries: Vec<Entry<T>>,
    split: usize,
    used: usize,
    /// 1 / U_kk: the solves multiply (a division, complex above all, costs several).
    inv_diag: Vec<T>,
    /// Row k of the factors is row `perm[k]` of A.
    perm: Vec<usize>,
    /// Scratch of the factorisation: column indices.
    nz: Vec<usize>,
    /// A zero pivot was met: solves fail.
    singular: bool,
}

impl<T: Scalar> Lu<T> {
    pub fn new(n: usize) -> Self {
        Self {
            n,
            a: vec![T::default(); n * n],
            cols: vec![T::default(); if T::SPARSE_SOLVES { 0 } else { n * n }],
            entries: vec![Entry::default(); if T::SPARSE_SOLVES { n * n } else { 0 }],
            split: 0,
            used: 0,
            inv_diag: vec![T::default(); n],
            perm: (0..n).collect(),
            nz: vec![0; n],
            singular: false,
        }
    }

    /// The matrix to factor, row-major, to be filled before [`Self::factor`].
    pub fn matrix_mut(&mut self) -> &mut [T] {
        &mut self.a
    }

    /// Factors the matrix in place; returns false if it is singular.
    pub fn factor(&mut self) -> bool {
        // Fixed sizes unrolled, as in [`Self::solve`].
        match self.n {
            8 => self.factor_n::<8>(),
            11 => self.factor_n::<11>(),
            _ => self.factor_n::<0>(),
        }
    }

    fn factor_n<const N: usize>(&mut self) -> bool {
        let n = if N == 0 { self.n } else { N };
        let a = &mut self.a;
        for (k, p) in self.perm.iter_mut().enumerate() {
            *p = k;
        }
        self.singular = false;
        for k in 0..n {
            let mut piv = k;
            let mut best = a[k * n + k].modulus();
            for i in k + 1..n {
                let m = a[i * n + k].modulus();
                if m > best {
                    best = m;
                    piv = i;
                }
            }
            if piv != k {
                for j in 0..n {
                    a.swap(k * n + j, piv * n + j);
                }
                self.perm.swap(k, piv);
            }
            let d = a[k * n + k];
            if d.is_zero() {
                self.singular = true;
                continue;
            }
            // One division per pivot, not per row (complex ones cost two real divisions).
            let inv = T::one() / d;
            self.inv_diag[k] = inv;
            let (top, rest) = a.split_at_mut((k + 1) * n);
            let u_k = &top[k * n..(k + 1) * n];
            // The nonzero columns of U's row k right of the diagonal (written branch-free, as
            // the entries below): the Newton matrices stay sparse, so a row update touches a
            // few of them, not all n − k − 1.
            let mut m = 0;
            for j in k + 1..n {
                self.nz[m] = j;
                m += usize::from(!u_k[j].is_zero());
            }
            let nz = &self.nz[..m];
            for row in rest.chunks_exact_mut(n) {
                let l = row[k] * inv;
                row[k] = l;
                if !l.is_zero() {
                    for &j in nz {
                        row[j] -= l * u_k[j];
                    }
                }
            }
        }
        if T::SPARSE_SOLVES {
            // Every entry is written and the count moves on only past a nonzero: a branch
            // on each entry's zero test would be mispredicted at every third one.
            let mut m = 0;
            for j in 0..n {
                for i in j + 1..n {
                    let v = a[i * n + j];
                    self.entries[m] = Entry::new(i, j, v);
                    m += usize::from(!v.is_zero());
                }
            }
            self.split = m;
            for j in (0..n).rev() {
                for i in 0..j {
                    let v = a[i * n + j];
                    self.entries[m] = Entry::new(i, j, v * self.inv_diag[i]);
                    m += usize::from(!v.is_zero());
                }
            }
            self.used = m;
        } else {
            for k in 0..n {
                for i in 0..n {
                    self.cols[k * n + i] = a[i * n + k];
                }
            }
        }
        !self.singular
    }

    /// Solves A·x = b in place (`b` becomes x, `tmp` is scratch of length n); false if A is
    /// singular.
    pub fn solve(&self, b: &mut [T], tmp: &mut [T]) -> bool {
        if self.singular {
            return false;
        }
        // The model's two sizes get loops of fixed length, which the compiler unrolls: at
        // n ≤ 11 the loops' own branches (a new trip count for every column) cost as much
        // as their arithmetic.
        match self.n {
            _ if T::SPARSE_SOLVES => self.solve_sparse(b, tmp),
            8 => self.solve_fixed::<8>(b),
            11 => self.solve_fixed::<11>(b),
            _ => self.solve_any(b, tmp),
        }
        true
    }

    /// The solves over the factors' nonzeros only. For complex factors (four
    /// multiplications an entry) this takes half the time of the unrolled dense loops; for
    /// real ones it is slower than they are (docs/speed-notebook.md, fourth round).
    fn solve_sparse(&self, b: &mut [T], tmp: &mut [T]) {
        let n = self.n;
        let (b, t) = (&mut b[..n], &mut tmp[..n]);
        for (t, &p) in t.iter_mut().zip(&self.perm) {
            *t = b[p];
        }
        let (lower, upper) = self.entries[..self.used].split_at(self.split);
        // L·c = P·b (unit diagonal), down the columns: the entries of column j come after
        // those of the columns before j, which finish c_j.
        for e in lower {
            let c = t[e.j as usize];
            t[e.i as usize] -= e.v * c;
        }
        // D⁻¹U·x = D⁻¹c (unit diagonal), from the last column back, likewise.
        for (t, &d) in t.iter_mut().zip(&self.inv_diag) {
            *t = *t * d;
        }
        for e in upper {
            let x = t[e.j as usize];
            t[e.i as usize] -= e.v * x;
        }
        b.copy_from_slice(t);
    }

    fn solve_fixed<const N: usize>(&self, b: &mut [T]) {
        let cols = &self.cols[..N * N];
        let b = &mut b[..N];
        let mut t = [T::default(); N];
        for k in 0..N {
            t[k] = b[self.perm[k]];
        }
        for k in 0..N {
            let c = t[k];
            for i in k + 1..N {
                t[i] -= cols[k * N + i] * c;
            }
        }
        for k in (0..N).rev() {
            let x = t[k] * self.inv_diag[k];
            b[k] = x;
            for i in 0..k {
                t[i] -= cols[k * N + i] * x;
            }
        }
    }

    fn solve_any(&self, b: &mut [T], tmp: &mut [T]) {
        let n = self.n;
        let (b, tmp) = (&mut b[..n], &mut tmp[..n]);
        for (t, &p) in tmp.iter_mut().zip(&self.perm) {
            *t = b[p];
        }
        // L·c = P·b (unit diagonal), column by column; c_k is final once the columns
        // before k are subtracted.
        for (k, col) in self.cols.chunks_exact(n).enumerate() {
            let c = tmp[k];
            for (t, &l) in tmp[k + 1..].iter_mut().zip(&col[k + 1..]) {
                *t -= l * c;
            }
        }
        // U·x = c, from the last column back.
        for (k, col) in self.cols.chunks_exact(n).enumerate().rev() {
            let x = tmp[k] * self.inv_diag[k];
            b[k] = x;
            for (t, &u) in tmp[..k].iter_mut().zip(&col[..k]) {
                *t -= u * x;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// A reproducible sequence in [-1, 1).
    fn numbers(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    #[test]
    fn real_solves_agree_with_nalgebra() {
        let mut r = numbers(7);
        for n in [1, 2, 5, 8, 11] {
            let m = DMatrix::from_fn(n, n, |_, _| r());
            let b: Vec<f64> = (0..n).map(|_| r()).collect();
            let mut lu = Lu::<f64>::new(n);
            for i in 0..n {
                for j in 0..n {
                    lu.matrix_mut()[i * n + j] = m[(i, j)];
                }
            }
            assert!(lu.factor());
            let mut x = b.clone();
            let mut tmp = vec![0.0; n];
            assert!(lu.solve(&mut x, &mut tmp));
            let want = m
                .clone()
                .lu()
                .solve(&nalgebra::DVector::from_vec(b))
                .unwrap();
            for i in 0..n {
                assert!(
                    (x[i] - want[i]).abs() < 1e-10 * want.amax().max(1.0),
                    "n {n}"
                );
            }
        }
    }

    #[test]
    fn complex_solves_agree_with_nalgebra() {
        let mut r = numbers(11);
        for n in [1, 3, 8, 11] {
            let m = DMatrix::from_fn(n, n, |_, _| Complex::new(r(), r()));
            let b: Vec<Complex<f64>> = (0..n).map(|_| Complex::new(r(), r())).collect();
            let mut lu = Lu::<Complex<f64>>::new(n);
            for i in 0..n {
                for j in 0..n {
                    lu.matrix_mut()[i * n + j] = m[(i, j)];
                }
            }
            assert!(lu.factor());
            let mut x = b.clone();
            let mut tmp = vec![Complex::default(); n];
            assert!(lu.solve(&mut x, &mut tmp));
            let want = m
                .clone()
                .lu()
                .solve(&nalgebra::DVector::from_vec(b))
                .unwrap();
            for i in 0..n {
                assert!((x[i] - want[i]).norm() < 1e-10, "n {n}");
            }
        }
    }

    /// Matrices with the Newton matrices' kind of sparsity (a diagonal and a few entries off
    /// it, pivoting needed): the zero-skipping row updates and the complex solves over the
    /// nonzeros agree with nalgebra's dense LU.
    #[test]
    fn sparse_matrices_agree_with_nalgebra() {
        let mut r = numbers(5);
        for n in [3, 8, 11] {
            for _ in 0..20 {
                let (m, b) = loop {
                    let m = DMatrix::from_fn(n, n, |i, j| {
                        let (a, c) = (r(), r());
                        // ~30 % of the off-diagonal entries, a weak diagonal: rows swap.
                        if i == j || a.abs() < 0.3 {
                            Complex::new(if i == j { 0.1 * c } else { a / 0.3 }, r())
                        } else {
                            Complex::default()
                        }
                    });
                    if m.clone().lu().determinant().norm() > 1e-6 {
                        let b: Vec<Complex<f64>> = (0..n).map(|_| Complex::new(r(), r())).collect();
                        break (m, b);
                    }
                };
                let want = m
                    .clone()
                    .lu()
                    .solve(&nalgebra::DVector::from_vec(b.clone()))
                    .unwrap();
                let mut lu = Lu::<Complex<f64>>::new(n);
                let mut lu_re = Lu::<f64>::new(n);
                for i in 0..n {
                    for j in 0..n {
                        lu.matrix_mut()[i * n + j] = m[(i, j)];
                        lu_re.matrix_mut()[i * n + j] = m[(i, j)].re;
                    }
                }
                assert!(lu.factor());
                let mut x = b.clone();
                assert!(lu.solve(&mut x, &mut vec![Complex::default(); n]));
                let size = want.iter().map(|v| v.norm()).fold(1.0, f64::max);
                for i in 0..n {
                    assert!((x[i] - want[i]).norm() < 1e-8 * size, "n {n}");
                }
                // The real part alone, through the real (dense-solve) path.
                let m_re = m.map(|v| v.re);
                let b_re: Vec<f64> = b.iter().map(|v| v.re).collect();
                if let Some(want) = m_re
                    .clone()
                    .lu()
                    .solve(&nalgebra::DVector::from_vec(b_re.clone()))
                    .filter(|_| m_re.clone().lu().determinant().abs() > 1e-6)
                {
                    assert!(lu_re.factor());
                    let mut x = b_re;
                    assert!(lu_re.solve(&mut x, &mut vec![0.0; n]));
                    for i in 0..n {
                        assert!(
                            (x[i] - want[i]).abs() < 1e-8 * want.amax().max(1.0),
                            "n {n}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn singular_matrices_refuse_to_solve() {
        let n = 3;
        let mut lu = Lu::<f64>::new(n);
        // The middle column is zero: the second pivot is exactly 0.
        lu.matrix_mut()
            .copy_from_slice(&[1.0, 0.0, 3.0, 4.0, 0.0, 6.0, 7.0, 0.0, 9.0]);
        assert!(!lu.factor());
        let mut b = vec![1.0; n];
        assert!(!lu.solve(&mut b, &mut [0.0; 3]));
        // A later factorisation of a regular matrix works again.
        lu.matrix_mut()
            .copy_from_slice(&[2.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 8.0]);
        assert!(lu.factor());
        let mut b = vec![2.0, 4.0, 8.0];
        assert!(lu.solve(&mut b, &mut [0.0; 3]));
        assert_eq!(b, vec![1.0, 1.0, 1.0]);
    }
}

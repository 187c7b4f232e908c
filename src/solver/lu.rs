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
//! tests below check it against nalgebra's LU on random and on singular matrices.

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
}

impl Scalar for f64 {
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
    /// 1 / U_kk: the solves multiply (a division, complex above all, costs several).
    inv_diag: Vec<T>,
    /// Row k of the factors is row `perm[k]` of A.
    perm: Vec<usize>,
    /// A zero pivot was met: solves fail.
    singular: bool,
}

impl<T: Scalar> Lu<T> {
    pub fn new(n: usize) -> Self {
        Self {
            n,
            a: vec![T::default(); n * n],
            cols: vec![T::default(); n * n],
            inv_diag: vec![T::default(); n],
            perm: (0..n).collect(),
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
            let (top, rest) = a.split_at_mut((k + 1) * n);
            let u_k = &top[k * n + k + 1..(k + 1) * n];
            for row in rest.chunks_exact_mut(n) {
                let l = row[k] / d;
                row[k] = l;
                if !l.is_zero() {
                    for (r, &u) in row[k + 1..].iter_mut().zip(u_k) {
                        *r -= l * u;
                    }
                }
            }
        }
        for k in 0..n {
            for i in 0..n {
                self.cols[k * n + i] = a[i * n + k];
            }
            self.inv_diag[k] = T::one() / a[k * n + k];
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
            8 => self.solve_fixed::<8>(b),
            11 => self.solve_fixed::<11>(b),
            _ => self.solve_any(b, tmp),
        }
        true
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

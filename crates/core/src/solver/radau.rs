//! Radau IIA of order 5: an adaptive, L-stable implicit Runge–Kutta method for stiff ODEs.
//!
//! Why hand-written: the cylinder is a *hybrid* system (stick/slip friction changes the
//! equations, valves switch instantly) that the program advances in two ways, as one batch run
//! and one frame at a time with control changes between any two calls. That needs a stepper
//! that can (a) hand out each accepted step with its collocation polynomial, so the caller can
//! locate events and sample at any time, (b) be cut back to an event and restarted with another
//! right-hand side, and (c) continue a live run without restarting at every frame. The Rust
//! crates looked at (diffsol, ode_solvers, russell) either lack Radau's dense output with
//! caller-side event handling or bring a large dependency for an 8–11 state system, whose
//! dense n×n LUs nalgebra already does well.
//!
//! The algorithm follows Hairer & Wanner (Solving ODEs II, §IV.8) as implemented in SciPy's
//! `Radau`: simplified Newton in the eigenbasis of A⁻¹ (one real and one complex n×n LU per
//! step size), with a Jacobian kept between steps while Newton converges fast,
//! the embedded error estimate of order 3 with its stiff filter (I − hγ0J)⁻¹, and the
//! predictive step-size controller. `tests/solver.rs` checks the order of convergence.

use nalgebra::Complex;

use super::dense::Step;
use super::lu::Lu;
use super::{OdeSystem, SolverError, SolverStats, Tolerances};

const SQ6: f64 = 2.449_489_742_783_178;
/// Collocation nodes c_i.
pub const C: [f64; 3] = [(4.0 - SQ6) / 10.0, (4.0 + SQ6) / 10.0, 1.0];
/// Butcher matrix of Radau IIA (s = 3).
const A: [[f64; 3]; 3] = [
    [
        (88.0 - 7.0 * SQ6) / 360.0,
        (296.0 - 169.0 * SQ6) / 1800.0,
        (-2.0 + 3.0 * SQ6) / 225.0,
    ],
    [
        (296.0 + 169.0 * SQ6) / 1800.0,
        (88.0 + 7.0 * SQ6) / 360.0,
        (-2.0 - 3.0 * SQ6) / 225.0,
    ],
    [(16.0 - SQ6) / 36.0, (16.0 + SQ6) / 36.0, 1.0 / 9.0],
];
/// Weights b (= last row of A: the method is stiffly accurate).
pub const B: [f64; 3] = A[2];
/// Error-estimate coefficients applied to the stage increments.
const E: [f64; 3] = [
    (-13.0 - 7.0 * SQ6) / 3.0,
    (-13.0 + 7.0 * SQ6) / 3.0,
    -1.0 / 3.0,
];
/// Eigenvalues of A⁻¹: the real one γ = 3 + 3^(2/3) − 3^(1/3) and the pair α ± iβ.
const MU_REAL: f64 = 3.637_834_252_744_496;
const MU_ALPHA: f64 = 2.681_082_873_627_752_3;
const MU_BETA: f64 = 3.050_430_199_247_411;
/// A⁻¹ = T·Λ·T⁻¹ with Λ = [[γ, 0, 0], [0, α, −β], [0, β, α]] (checked in the tests below). In
/// W = T⁻¹Z the Newton system splits into one real and one complex n×n system (Hairer &
/// Wanner IV.8), instead of one real 3n×3n system.
const T: [[f64; 3]; 3] = [
    [
        0.094_438_762_488_975_29,
        -0.141_255_295_020_954_27,
        -0.030_029_194_105_147_407,
    ],
    [
        0.250_213_122_965_333_4,
        0.204_129_352_293_799_97,
        0.382_942_112_757_261_9,
    ],
    [1.0, 1.0, 0.0],
];
const TI: [[f64; 3]; 3] = [
    [
        4.178_718_591_551_902_5,
        0.327_682_820_761_062_03,
        0.523_376_445_499_449_6,
    ],
    [
        -4.178_718_591_551_902_5,
        -0.327_682_820_761_062_03,
        0.476_623_554_500_550_33,
    ],
    [
        -0.502_872_634_945_786_9,
        2.571_926_949_855_605,
        -0.596_039_204_828_225,
    ],
];

type RealLu = Lu<f64>;
type ComplexLu = Lu<Complex<f64>>;

const NEWTON_MAXITER: usize = 6;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// Step-size factors for which the next step keeps h and with it the LUs. Measured on the
/// paper's damper move (docs/speed-notebook.md): [1, 1.2] refactored at 3 steps in 4 and rejected 1
/// try in 9; [0.5, 1.5] refactors at 2 in 5 and rejects 1 in 8, for 6 % fewer instructions
/// (11 % without the damper).
/// An accepted step's error is below the tolerance, so a step kept at a factor of 0.5..1
/// risks a rejection, which the error control then handles as any other.
const KEEP_H: std::ops::RangeInclusive<f64> = 0.5..=1.5;

/// Buffers reused from step to step (the hot path allocates nothing).
#[derive(Debug, Clone, Default)]
struct Work {
    f0: Vec<f64>,
    sc: Vec<f64>,
    z: Vec<f64>,
    f: Vec<f64>,
    ys: Vec<f64>,
    y_new: Vec<f64>,
    ze: Vec<f64>,
    w: Vec<f64>,
    err: Vec<f64>,
    gr: Vec<f64>,
    gc: Vec<Complex<f64>>,
    /// Scratch of the triangular solves.
    tr: Vec<f64>,
    tc: Vec<Complex<f64>>,
    /// The finite-difference Jacobian's perturbed state and right-hand side.
    yp: Vec<f64>,
    fp: Vec<f64>,
    /// The Newton matrices γ/h·I − J and (α + iβ)/h·I − J and their LUs.
    lu_r: RealLu,
    lu_c: ComplexLu,
}

impl Work {
    fn new(n: usize) -> Self {
        Self {
            f0: vec![0.0; n],
            sc: vec![0.0; n],
            z: vec![0.0; 3 * n],
            f: vec![0.0; 3 * n],
            ys: vec![0.0; n],
            y_new: vec![0.0; n],
            ze: vec![0.0; n],
            w: vec![0.0; 3 * n],
            err: vec![0.0; n],
            gr: vec![0.0; n],
            gc: vec![Complex::default(); n],
            tr: vec![0.0; n],
            tc: vec![Complex::default(); n],
            yp: vec![0.0; n],
            fp: vec![0.0; n],
            lu_r: Lu::new(n),
            lu_c: Lu::new(n),
        }
    }
}

/// The Radau IIA stepper. It keeps the step size, the Jacobian and the last step between calls.
/// It is `Clone`, so a run can be checkpointed and resumed exactly.
#[derive(Clone)]
pub struct Radau5 {
    n: usize,
    tol: Tolerances,
    /// Finite-difference step scale per state.
    typical: Vec<f64>,
    /// Proposed size of the next step (0 = choose one).
    h: f64,
    h_old: Option<f64>,
    err_old: Option<f64>,
    /// Smallest step allowed before the run fails.
    pub h_min: f64,
    /// Take steps of exactly this size without error control (for order-of-convergence tests).
    pub fixed_step: Option<f64>,
    /// The Jacobian ∂f/∂y, row-major n×n.
    jac: Vec<f64>,
    jac_current: bool,
    jac_valid: bool,
    /// Last accepted step, used for Newton's starting values (None after a restart).
    last: Option<Step>,
    /// Boxed, so a step takes it out and puts it back by moving a pointer, not ~700 bytes
    /// twice (2 % of a move). None only while a step runs.
    work: Option<Box<Work>>,
    /// The step size the LUs in `work` were made for with the current Jacobian (None: stale).
    lu_h: Option<f64>,
    pub stats: SolverStats,
}

impl Radau5 {
    /// A stepper for `n` states; `typical` is each state's magnitude for finite differences.
    pub fn new(n: usize, tol: Tolerances, typical: &[f64]) -> Self {
        Self {
            n,
            tol,
            typical: typical[..n].to_vec(),
            h: 0.0,
            h_old: None,
            err_old: None,
            h_min: 0.0,
            fixed_step: None,
            jac: vec![0.0; n * n],
            jac_current: false,
            jac_valid: false,
            last: None,
            work: Some(Box::new(Work::new(n))),
            lu_h: None,
            stats: SolverStats::default(),
        }
    }

    pub fn dim(&self) -> usize {
        self.n
    }

    pub fn tolerances(&self) -> &Tolerances {
        &self.tol
    }

    /// Forget history after a discontinuity (event, control change): the next step chooses its
    /// size afresh and recomputes the Jacobian.
    pub fn restart(&mut self) {
        self.h = 0.0;
        self.h_old = None;
        self.err_old = None;
        self.jac_valid = false;
        self.last = None;
    }

    /// [`Self::restart`], trying `h` as the first step \[s\] instead of estimating one: after a
    /// discontinuity that the steps before it resolved well (a spool stop), the step size they
    /// had is a better start than the estimate from f alone, which overshoots there.
    pub fn restart_with_step(&mut self, h: f64) {
        self.restart();
        if h.is_finite() && h > 0.0 {
            self.h = h;
        }
    }

    /// Whether the stepper has no history (new, or just restarted): its next step depends
    /// only on the state, not on where time is counted from.
    pub fn is_fresh(&self) -> bool {
        self.last.is_none()
    }

    /// Moves the origin of time `dt` later (the system is autonomous): the caller then counts
    /// its time from the new origin, so the resolution of time never degrades as a run grows.
    pub fn shift_time(&mut self, dt: f64) {
        if let Some(last) = self.last.as_mut() {
            last.t0 -= dt;
        }
    }

    /// The size of the next step the stepper will try (0: it will choose one) \[s\].
    pub fn proposed_step(&self) -> f64 {
        self.h
    }

    fn scale(&self, y: &[f64], out: &mut [f64]) {
        for i in 0..self.n {
            out[i] = self.tol.atol[i] + self.tol.rtol * y[i].abs();
        }
    }

    fn rms(v: &[f64], sc: &[f64]) -> f64 {
        let s: f64 = v.iter().zip(sc).map(|(a, s)| (a / s).powi(2)).sum();
        (s / v.len() as f64).sqrt()
    }

    /// The Jacobian by forward differences (`yp`, `fp`: scratch of length n).
    fn jacobian<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        f0: &[f64],
        (yp, fp): (&mut [f64], &mut [f64]),
    ) {
        let n = self.n;
        let step = |j: usize| f64::EPSILON.sqrt() * y[j].abs().max(self.typical[j] * 1e-3);
        yp.copy_from_slice(y);
        match sys
            .sparsity()
            .filter(|p| p.len() >= n && (1..=64).contains(&n))
        {
            None => {
                for j in 0..n {
                    let dj = step(j);
                    yp[j] = y[j] + dj;
                    sys.rhs(t, yp, fp);
                    for i in 0..n {
                        self.jac[i * n + j] = (fp[i] - f0[i]) / dj;
                    }
                    yp[j] = y[j];
                }
                self.stats.rhs_evals += n;
            }
            Some(pattern) => {
                // Each f_i changes with at most one column of a group, so its difference
                // quotient is that column's entry, bit for bit as if perturbed alone.
                let rows = |j: usize| pattern[j] & (u64::MAX >> (64 - n));
                let mut done = 0u64;
                self.jac.iter_mut().for_each(|v| *v = 0.0);
                while done.count_ones() < n as u32 {
                    let (mut group, mut touched) = (0u64, 0u64);
                    for j in 0..n {
                        if done >> j & 1 == 0 && rows(j) & touched == 0 {
                            group |= 1 << j;
                            touched |= rows(j);
                            yp[j] = y[j] + step(j);
                        }
                    }
                    sys.rhs(t, yp, fp);
                    self.stats.rhs_evals += 1;
                    for j in (0..n).filter(|j| group >> j & 1 == 1) {
                        let dj = step(j);
                        for i in (0..n).filter(|i| rows(j) >> i & 1 == 1) {
                            self.jac[i * n + j] = (fp[i] - f0[i]) / dj;
                        }
                        yp[j] = y[j];
                    }
                    done |= group;
                }
            }
        }
        self.stats.jacobians += 1;
        self.jac_current = true;
        self.jac_valid = true;
        self.lu_h = None;
    }

    /// Initial step size (Hairer, Nørsett & Wanner I, §II.4, as in SciPy).
    fn initial_step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        f0: &[f64],
        h_max: f64,
    ) -> f64 {
        let n = self.n;
        let mut sc = vec![0.0; n];
        self.scale(y, &mut sc);
        let d0 = Self::rms(y, &sc);
        let d1 = Self::rms(f0, &sc);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let h0 = h0.min(h_max);
        let y1: Vec<f64> = y.iter().zip(f0).map(|(a, b)| a + h0 * b).collect();
        let mut f1 = vec![0.0; n];
        sys.rhs(t + h0, &y1, &mut f1);
        self.stats.rhs_evals += 1;
        let df: Vec<f64> = f1.iter().zip(f0).map(|(a, b)| a - b).collect();
        let d2 = Self::rms(&df, &sc) / h0;
        let h1 = if d1 <= 1e-15 && d2 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / 4.0)
        };
        (100.0 * h0).min(h1).min(h_max)
    }

    /// Takes one accepted step from (t, y), not beyond `t_end`, and writes it to `out`.
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        t_end: f64,
        out: &mut Step,
    ) -> Result<(), SolverError> {
        let mut work = self
            .work
            .take()
            .unwrap_or_else(|| Box::new(Work::new(self.n)));
        // The model's two sizes get their own copies with n a constant: the compiler then
        // unrolls the short per-state loops, whose branches (n = 8 or 11 trips) cost as much
        // as their arithmetic. `0` is the copy for any n (the tests' small systems).
        let r = match self.n {
            8 => self.step_with::<S, 8>(sys, t, y, t_end, out, &mut work),
            11 => self.step_with::<S, 11>(sys, t, y, t_end, out, &mut work),
            _ => self.step_with::<S, 0>(sys, t, y, t_end, out, &mut work),
        };
        self.work = Some(work);
        r
    }

    fn step_with<S: OdeSystem + ?Sized, const N: usize>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        t_end: f64,
        out: &mut Step,
        wk: &mut Work,
    ) -> Result<(), SolverError> {
        let n = if N == 0 { self.n } else { N };
        let y = &y[..n];
        let Work {
            f0,
            sc,
            z,
            f: fst,
            ys,
            y_new,
            ze,
            w,
            err,
            gr,
            gc,
            tr,
            tc,
            yp,
            fp,
            lu_r,
            lu_c,
        } = wk;
        let (f0, y_new, ze, err) = (&mut f0[..n], &mut y_new[..n], &mut ze[..n], &mut err[..n]);
        let span = t_end - t;
        if span <= 0.0 {
            return Err(SolverError::BadInterval { t, t_end });
        }
        if y.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite { t });
        }
        sys.rhs(t, y, f0);
        self.stats.rhs_evals += 1;
        if f0.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite { t });
        }
        if self.h <= 0.0 {
            self.h = self.initial_step(sys, t, y, f0, span);
        }
        if !self.jac_valid {
            self.jacobian(sys, t, y, f0, (yp, fp));
        }
        let min_step = (10.0 * (next_up(t) - t)).max(self.h_min);
        let mut rejected = false;
        if let Some(hf) = self.fixed_step {
            self.h = hf;
        }
        loop {
            let mut h = self.h;
            let clipped = h >= span;
            if clipped {
                h = span;
            }
            if h < min_step {
                return Err(SolverError::StepSizeUnderflow { t, h });
            }
            // The two Newton matrices γ/h·I − J and (α + iβ)/h·I − J, factored once per
            // Jacobian and step size.
            if self.lu_h != Some(h) {
                let (mr, mc) = (MU_REAL / h, Complex::new(MU_ALPHA / h, MU_BETA / h));
                let (er, ec) = (lu_r.matrix_mut(), lu_c.matrix_mut());
                for (k, &v) in self.jac.iter().enumerate() {
                    er[k] = -v;
                    ec[k] = Complex::new(-v, 0.0);
                }
                for i in 0..n {
                    er[i * n + i] += mr;
                    ec[i * n + i] += mc;
                }
                // A singular matrix fails Newton's solves, which shrinks the step.
                lu_r.factor();
                lu_c.factor();
                self.lu_h = Some(h);
                self.stats.factorizations += 1;
            }

            // Starting values from the last step's collocation polynomial.
            match &self.last {
                Some(prev) => {
                    for s in 0..3 {
                        prev.interpolate(t + C[s] * h, ys);
                        for i in 0..n {
                            z[s * n + i] = ys[i] - y[i];
                        }
                    }
                }
                None => z.iter_mut().for_each(|v| *v = 0.0),
            }
            self.scale(y, sc);
            let newton_tol =
                (10.0 * f64::EPSILON / self.tol.rtol).max(0.03f64.min(self.tol.rtol.sqrt()));
            let (converged, iters, rate) = self.newton::<S, N>(
                sys,
                t,
                y,
                h,
                (lu_r, lu_c),
                newton_tol,
                NewtonWork {
                    sc,
                    z,
                    f: fst,
                    ys,
                    w,
                    gr,
                    gc,
                    tr,
                    tc,
                },
            );
            self.stats.newton_iters += iters;
            if !converged {
                if !self.jac_current {
                    self.jacobian(sys, t, y, f0, (yp, fp));
                } else {
                    self.h = h * 0.5;
                    self.h_old = None;
                    self.err_old = None;
                    self.stats.rejected += 1;
                }
                continue;
            }
            // y_new = y + Z_3 (stiffly accurate)
            for i in 0..n {
                y_new[i] = y[i] + z[2 * n + i];
            }
            for i in 0..n {
                sc[i] = self.tol.atol[i] + self.tol.rtol * y[i].abs().max(y_new[i].abs());
            }
            // Error estimate: (μ/h·I − J)⁻¹ (f0 + Σ e_i Z_i / h)
            for i in 0..n {
                ze[i] = (E[0] * z[i] + E[1] * z[n + i] + E[2] * z[2 * n + i]) / h;
                err[i] = f0[i] + ze[i];
            }
            lu_r.solve(err, tr);
            let mut err_norm = Self::rms(err, sc);
            if rejected && err_norm > 1.0 {
                for i in 0..n {
                    ys[i] = y[i] + err[i];
                }
                sys.rhs(t, ys, gr);
                self.stats.rhs_evals += 1;
                for i in 0..n {
                    err[i] = gr[i] + ze[i];
                }
                lu_r.solve(err, tr);
                err_norm = Self::rms(err, sc);
            }
            let err_norm = if err_norm.is_finite() {
                err_norm
            } else {
                f64::INFINITY
            };
            // Fixed steps (order tests) skip the error control.
            let err_norm = if self.fixed_step.is_some() {
                0.0
            } else {
                err_norm
            };
            let safety =
                0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + iters) as f64;
            if err_norm > 1.0 {
                let factor = self.predict_factor(h, err_norm);
                self.h = h * MIN_FACTOR.max(safety * factor);
                self.h_old = None;
                self.err_old = None;
                rejected = true;
                self.stats.rejected += 1;
                continue;
            }
            // Accepted.
            let factor = if err_norm == 0.0 {
                MAX_FACTOR
            } else {
                MAX_FACTOR.min(safety * self.predict_factor(h, err_norm))
            };
            let factor = if rejected { factor.min(1.0) } else { factor };
            let recompute_jac = iters > 2 && rate > 1e-3;
            self.h_old = Some(h);
            self.err_old = Some(err_norm);
            // Keep h for a factor in KEEP_H, so the LUs are
            // reused (Hairer's radau5 keeps h for a factor in [1, 1.2], SciPy's for any
            // factor below 1.2). A step clipped to t_end does not shrink the proposal.
            let factor = if !recompute_jac && KEEP_H.contains(&factor) {
                1.0
            } else {
                factor
            };
            let h_next = h * factor;
            self.h = if clipped {
                h_next.max(self.h.min(h * MAX_FACTOR))
            } else {
                h_next
            };
            if clipped {
                self.h_old = None;
                self.err_old = None;
            }
            out.set(t, h, y, z);
            match self.last.as_mut() {
                Some(last) => last.set(t, h, y, z),
                None => self.last = Some(out.clone()),
            }
            self.stats.steps += 1;
            if recompute_jac {
                sys.rhs(t + h, y_new, f0);
                self.stats.rhs_evals += 1;
                self.jacobian(sys, t + h, y_new, f0, (yp, fp));
            }
            self.jac_current = false;
            return Ok(());
        }
    }

    fn predict_factor(&self, h: f64, err: f64) -> f64 {
        // x^(1/4) as two square roots: `powf` was 1.4 % of a move, for a factor that only
        // needs a few digits.
        let fourth_root = |x: f64| x.sqrt().sqrt();
        let multiplier = match (self.h_old, self.err_old) {
            (Some(ho), Some(eo)) if err > 0.0 => h / ho * fourth_root(eo / err),
            _ => 1.0,
        };
        multiplier.min(1.0) / fourth_root(err)
    }
}

/// The buffers Newton works in, borrowed from [`Work`].
struct NewtonWork<'a> {
    sc: &'a [f64],
    z: &'a mut [f64],
    f: &'a mut [f64],
    ys: &'a mut [f64],
    w: &'a mut [f64],
    gr: &'a mut [f64],
    gc: &'a mut [Complex<f64>],
    tr: &'a mut [f64],
    tc: &'a mut [Complex<f64>],
}

impl Radau5 {
    /// Simplified Newton on the collocation system in transformed variables W = T⁻¹Z.
    #[allow(clippy::too_many_arguments)]
    fn newton<S: OdeSystem + ?Sized, const N: usize>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        h: f64,
        (lu_r, lu_c): (&RealLu, &ComplexLu),
        tol: f64,
        NewtonWork {
            sc,
            z,
            f,
            ys,
            w,
            gr,
            gc,
            tr,
            tc,
        }: NewtonWork,
    ) -> (bool, usize, f64) {
        let n = if N == 0 { self.n } else { N };
        let (y, sc, z, f, ys, w) = (
            &y[..n],
            &sc[..n],
            &mut z[..3 * n],
            &mut f[..3 * n],
            &mut ys[..n],
            &mut w[..3 * n],
        );
        let (gr, gc) = (&mut gr[..n], &mut gc[..n]);
        for s in 0..3 {
            for i in 0..n {
                w[s * n + i] = (0..3).map(|k| TI[s][k] * z[k * n + i]).sum();
            }
        }
        let mut dz_old: Option<f64> = None;
        let mut rate = f64::NAN;
        let (mr, mc) = (MU_REAL / h, Complex::new(MU_ALPHA / h, MU_BETA / h));
        for k in 0..NEWTON_MAXITER {
            for s in 0..3 {
                for i in 0..n {
                    ys[i] = y[i] + z[s * n + i];
                }
                sys.rhs(t + C[s] * h, ys, &mut f[s * n..(s + 1) * n]);
            }
            self.stats.rhs_evals += 3;
            if f.iter().any(|v| !v.is_finite()) {
                return (false, k + 1, rate);
            }
            for i in 0..n {
                let fi = [f[i], f[n + i], f[2 * n + i]];
                let tf = |r: usize| TI[r][0] * fi[0] + TI[r][1] * fi[1] + TI[r][2] * fi[2];
                gr[i] = tf(0) - mr * w[i];
                gc[i] = Complex::new(tf(1), tf(2)) - mc * Complex::new(w[n + i], w[2 * n + i]);
            }
            if !lu_r.solve(gr, tr) || !lu_c.solve(gc, tc) {
                return (false, k + 1, rate);
            }
            let mut s2 = 0.0;
            for i in 0..n {
                let r = 1.0 / sc[i];
                s2 += (gr[i] * r).powi(2) + (gc[i].re * r).powi(2) + (gc[i].im * r).powi(2);
            }
            let dz = (s2 / (3 * n) as f64).sqrt();
            if let Some(old) = dz_old {
                rate = dz / old;
            }
            if rate.is_finite()
                && (rate >= 1.0 || rate.powi((NEWTON_MAXITER - k) as i32) / (1.0 - rate) * dz > tol)
            {
                return (false, k + 1, rate);
            }
            for i in 0..n {
                w[i] += gr[i];
                w[n + i] += gc[i].re;
                w[2 * n + i] += gc[i].im;
            }
            for s in 0..3 {
                for i in 0..n {
                    z[s * n + i] = T[s][0] * w[i] + T[s][1] * w[n + i] + T[s][2] * w[2 * n + i];
                }
            }
            if dz == 0.0 || (rate.is_finite() && rate / (1.0 - rate) * dz < tol) {
                return (true, k + 1, rate);
            }
            dz_old = Some(dz);
        }
        (false, NEWTON_MAXITER, rate)
    }
}

/// The next representable f64 above x.
fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        return x;
    }
    let bits = x.to_bits();
    let next = if x == 0.0 {
        1
    } else if x > 0.0 {
        bits + 1
    } else {
        bits - 1
    };
    f64::from_bits(next)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_diagonalises_the_inverse_butcher_matrix() {
        let a = nalgebra::Matrix3::from_fn(|i, j| A[i][j]);
        let ainv = a.try_inverse().unwrap();
        let t = nalgebra::Matrix3::from_fn(|i, j| T[i][j]);
        let ti = nalgebra::Matrix3::from_fn(|i, j| TI[i][j]);
        let l = nalgebra::Matrix3::new(
            MU_REAL, 0.0, 0.0, 0.0, MU_ALPHA, -MU_BETA, 0.0, MU_BETA, MU_ALPHA,
        );
        assert!((ainv * t - t * l).abs().max() < 1e-12);
        assert!((t * ti - nalgebra::Matrix3::identity()).abs().max() < 1e-12);
    }

    #[test]
    fn error_coefficients_vanish_on_low_degree_polynomials() {
        // y' = 1, 2t, 3t²: the embedded estimate is exact, f0 + Σ e_i Z_i/h = 0 for h = 1.
        for deg in 1..=3 {
            let f0 = if deg == 1 { 1.0 } else { 0.0 };
            let ze: f64 = (0..3).map(|i| E[i] * C[i].powi(deg)).sum();
            assert!((f0 + ze).abs() < 1e-12, "degree {deg}");
        }
    }
}

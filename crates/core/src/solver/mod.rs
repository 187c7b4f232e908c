//! The stiff ODE solver: Radau IIA (order 5) with dense output, and event location on it.
//!
//! The kernels index vectors by state and stage, as the equations in the literature do.
#![allow(clippy::needless_range_loop)]

pub mod dense;
pub mod events;
pub mod lu;
pub mod radau;

pub use dense::Step;
pub use radau::Radau5;

/// A system of ODEs y' = f(t, y).
pub trait OdeSystem {
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]);

    /// Which components of f each state can change: bit i of entry j is set when f_i may
    /// depend on y_j (a superset is fine; n ≤ 64). With it the finite-difference Jacobian
    /// perturbs columns that share no row together (Curtis, Powell & Reid 1974), and gets
    /// the same numbers from fewer evaluations of f. None: every f_i may depend on every y_j.
    fn sparsity(&self) -> Option<&[u64]> {
        None
    }
}

/// Relative tolerance and per-state absolute tolerances.
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    pub rtol: f64,
    pub atol: Vec<f64>,
}

impl Tolerances {
    /// atol_i = rtol · scale_i: the same relative accuracy on each state's typical magnitude.
    pub fn relative_to(rtol: f64, scales: &[f64]) -> Self {
        Self {
            rtol,
            atol: scales.iter().map(|s| rtol * s).collect(),
        }
    }
}

/// Counters of the work done.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct SolverStats {
    pub steps: usize,
    pub rejected: usize,
    pub rhs_evals: usize,
    pub jacobians: usize,
    pub factorizations: usize,
    pub newton_iters: usize,
}

impl std::ops::AddAssign for SolverStats {
    /// Adds another stepper's counters (a simulation counts the work of every stepper it had).
    fn add_assign(&mut self, o: Self) {
        self.steps += o.steps;
        self.rejected += o.rejected;
        self.rhs_evals += o.rhs_evals;
        self.jacobians += o.jacobians;
        self.factorizations += o.factorizations;
        self.newton_iters += o.newton_iters;
    }
}

/// Why the solver stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    #[error("the step size fell to {h:.3e} s at t = {t:.9} s, below the smallest allowed step (the equations are too stiff or discontinuous there; loosen --h-min or check the parameters)")]
    StepSizeUnderflow { t: f64, h: f64 },
    #[error("the state or its derivative became non-finite (NaN or infinite) at t = {t:.9} s (check the parameters for non-physical values)")]
    NonFinite { t: f64 },
    #[error("cannot step from t = {t} s to t = {t_end} s")]
    BadInterval { t: f64, t_end: f64 },
}

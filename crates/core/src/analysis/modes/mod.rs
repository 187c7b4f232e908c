//! The linearised modes of the model at any instant of a run: eigenvalues, damping, time
//! constants, participation of each state and a plain name (issue 22).
//!
//! - [`jacobian`]: the Jacobian of the right-hand side (central differences) in the friction
//!   regime of the instant, states scaled by their typical sizes;
//! - [`eigen`]: eigenvalues, eigenvectors, participation factors;
//! - [`naming`]: the states' symbols and a mode's name from its participation;
//! - [`track`]: following the modes from instant to instant;
//! - [`mod@along`]: the modes at a row of instants of a run, tracked;
//! - [`sink`]: the same as a sink of the run driver, as the run is made (the window, the
//!   recording).
//! - [`mod@locus`]: the root locus, the modes at one state as one parameter varies;
//! - [`bode`]: the frequency response of the linearisation from an input to an output;
//! - [`sweep`]: the same response measured on the nonlinear model by a simulated sine sweep.
//!
//! **Why nalgebra's Schur form and eigenvectors of our own, faer behind.** nalgebra's Schur
//! decomposition gives Q and T but no eigenvectors, which the modes' make-up needs; faer's
//! `eigen` gives them (its 32 small crates cost 43 s of a debug build on the 2-core machine)
//! and was the first choice over inverse iteration of our own. At n = 11 it took 18.1 µs and
//! the inverse of its complex eigenvectors 4.0 µs, most of an instant's 24 µs against issue
//! 22's 16.6 µs goal; nalgebra's Schur with Q takes 6.0 µs. So [`eigen`] finds the right and
//! left eigenvectors of nalgebra's T by substitution (LAPACK's dtrevc, a few dozen lines,
//! held to 1e-10 in eigenvalues and 1e-8 in vectors and shares against faer's results by its
//! tests), and faer answers where nalgebra's iteration does not converge.
//!
//! **Scaling.** Neither solver balances the matrix, and the states span fourteen decades
//! (pressures of 1e7 Pa beside positions of 1e-2 m): the Jacobian is taken in states scaled
//! by their typical sizes ([`crate::model::state::SCALES`]), a similarity transform that
//! leaves the eigenvalues and the participation factors unchanged and the matrix's entries
//! within a few decades.

pub mod along;
pub mod bode;
pub mod eigen;
pub mod jacobian;
pub mod locus;
pub mod naming;
pub mod sink;
pub mod sweep;
pub mod track;

pub use along::{along, instants, Tracked};
pub use eigen::EigenError;
pub use jacobian::{linearise, Linearisation};
pub use locus::{locus, LocusPoint, Varied};
pub use sink::ModesAlong;
pub use track::Tracker;

use crate::model::{CylinderModel, Friction};
use crate::sim::Snapshot;
use faer::c64;

/// Why the modes at an instant could not be found.
#[derive(Debug, thiserror::Error)]
pub enum ModesError {
    /// The run did not reach the instant.
    #[error(transparent)]
    Run(#[from] crate::run::RunError),
    #[error(transparent)]
    Eigen(#[from] EigenError),
}

/// One mode: an eigenvalue λ = re + i·im of the linearisation (a complex pair once, im ≥ 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Re λ \[1/s\].
    pub re: f64,
    /// Im λ \[1/s\] (≥ 0).
    pub im: f64,
    /// |Im λ| / 2π \[Hz\] (0 for a real mode).
    pub freq_hz: f64,
    /// The damping ratio −Re λ / |λ| (1 for a decaying real mode, negative when it grows).
    pub zeta: f64,
    /// The time constant −1 / Re λ \[s\] (negative when the mode grows, infinite at Re λ = 0).
    pub tau_s: f64,
    /// Each state's share of the mode (symbol, share), in the state order; the shares sum to 1.
    pub participation: Vec<(&'static str, f64)>,
    /// A plain name from the dominant states ([`naming::name`]).
    pub name: String,
    /// The mode's shape: the right eigenvector in SI units, in the order of `participation`,
    /// its largest scaled entry 1 (the amplitudes are relative).
    pub shape: Vec<c64>,
}

impl Mode {
    /// The mode of eigenvalue `lambda` with participation `shares` of states `symbols`.
    pub fn new(lambda: c64, symbols: &[&'static str], shares: &[f64], shape: Vec<c64>) -> Self {
        let name = naming::Parts::of(symbols).name(shares);
        Self::named(lambda, symbols, shares, shape, name)
    }

    /// The same with its name given (made from `symbols`' [`naming::Parts`], looked up once
    /// for all the modes of an instant).
    pub fn named(
        lambda: c64,
        symbols: &[&'static str],
        shares: &[f64],
        shape: Vec<c64>,
        name: String,
    ) -> Self {
        let (re, im) = (lambda.re, lambda.im.abs());
        let mag = re.hypot(im);
        let participation: Vec<(&'static str, f64)> = symbols
            .iter()
            .copied()
            .zip(shares.iter().copied())
            .collect();
        Self {
            re,
            im,
            freq_hz: im / std::f64::consts::TAU,
            zeta: if mag > 0.0 { -re / mag } else { 0.0 },
            tau_s: -1.0 / re,
            name,
            participation,
            shape,
        }
    }

    /// The state with the largest share.
    pub fn dominant(&self) -> Option<&'static str> {
        self.participation
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|p| p.0)
    }
}

/// The modes at one instant of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct ModesAt {
    /// Simulated time \[s\].
    pub t: f64,
    /// The friction regime the linearisation holds (stuck: v_z and z dropped).
    pub friction: Friction,
    pub damper: bool,
    /// Every eigenvalue (complex pairs once), slowest first.
    pub modes: Vec<Mode>,
}

/// The modes of a linearisation whose states are called `symbols`.
pub fn modes_of(lin: &Linearisation, symbols: &[&'static str]) -> Result<Vec<Mode>, EigenError> {
    let pairs = eigen::eigen_pairs(&lin.a, lin.dim())?;
    let parts = naming::Parts::of(symbols);
    Ok(pairs
        .into_iter()
        .map(|p| {
            let mut shape = p.vector;
            shape
                .iter_mut()
                .zip(&lin.scales)
                .for_each(|(v, s)| *v *= *s);
            let name = parts.name(&p.shares);
            Mode::named(p.lambda, symbols, &p.shares, shape, name)
        })
        .collect())
}

/// The model's modes at a snapshot of a run, in the snapshot's friction regime.
pub fn modes_at(model: &CylinderModel, snap: &Snapshot) -> Result<ModesAt, EigenError> {
    let lin = linearise(model, &snap.state, &snap.controls, snap.friction);
    let symbols: Vec<&'static str> = lin.states.iter().map(|&j| naming::SYMBOLS[j]).collect();
    Ok(ModesAt {
        t: snap.t,
        friction: snap.friction,
        damper: snap.controls.damper,
        modes: modes_of(&lin, &symbols)?,
    })
}

/// symlog(v) = sign(v)·log10(1 + |v|): the pole map's coordinate in the window and in
/// recordings (linear near zero, decades beyond ten), so the loop at a few 1/s and the
/// conduits at 10⁶ 1/s read off one picture.
pub fn symlog(v: f64) -> f64 {
    v.signum() * (1.0 + v.abs()).log10()
}

/// The inverse of [`symlog`].
pub fn unsymlog(u: f64) -> f64 {
    u.signum() * (10f64.powf(u.abs()) - 1.0)
}

/// The name of a friction regime as the command line prints it.
pub fn friction_name(f: Friction) -> &'static str {
    match f {
        Friction::Stuck => "stuck",
        Friction::SlidingPos => "sliding+",
        Friction::SlidingNeg => "sliding-",
    }
}

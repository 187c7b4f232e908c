//! Parameter studies: sweeps over a grid, tolerance studies drawn at random, and calibration
//! against a measurement.
//!
//! - [`vary`]: what a study varies (`--vary` specifications) and the [`vary::Plan`] of runs;
//! - [`run`]: [`run::run_case`], the one place studies run the model, and [`run::run_study`],
//!   which runs a plan on every core and reports each finished run through a callback (a
//!   progress bar, or a panel filling in its curves);
//! - [`spec`]: limits on the quality factors and the share of runs within them;
//! - [`spread`]: a tolerance study's spread of each factor (mean, sd, range, histogram);
//! - [`fit`]: Levenberg–Marquardt on the trajectory error, with ±1σ;
//!
//! A study's PNG figures (factor curves, heat maps, histograms) are drawn by the figures
//! crate (`hydropos_figures::study`), which is where plotting may live.
//!
//! Every run's parameters are the study's base set with the varied values applied by the
//! `--set` machinery ([`crate::model::Params::from_toml_str`]): a value the parameter rules
//! refuse makes that run's row an error, never the study's.

pub mod fit;
pub mod run;
pub mod spec;
pub mod spread;
pub mod vary;

/// A study that cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// A bad argument: which one, and what is allowed.
    #[error("{origin}: {message}")]
    Arg { origin: String, message: String },
    /// The thread pool could not be made.
    #[error("cannot start the study's threads: {0}")]
    Threads(String),
    /// A run the study cannot do without.
    #[error("{0}")]
    Run(String),
}

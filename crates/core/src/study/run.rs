//! Running a study: one function runs one case ([`run_case`], the only place studies and fits
//! call the simulation), and [`run_study`] runs a plan's cases on a pool of threads.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use crate::model::state::State;
use crate::model::Params;
use crate::run::{on_sample, run_scenario};
use crate::scenario::moves::Move;
use crate::scenario::Scenario;
use crate::sim::SimConfig;

use super::vary::Plan;
use super::StudyError;

/// Why one case of a study has no moves. The messages are those of `--set` and of a failed
/// `simulate`, so a sweep's row says what a single run would.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CaseError {
    /// The parameter rules refused a value.
    #[error("{0}")]
    Refused(String),
    /// The run failed (what failed and where it stopped).
    #[error("{0}")]
    Failed(String),
    /// The study was interrupted before this case ran.
    #[error("{NOT_RUN}")]
    NotRun,
}

/// What one case gave: its moves, and the states on the sampling grid if one was asked for.
#[derive(Debug, Clone, Default)]
pub struct CaseRun {
    pub moves: Vec<Move>,
    /// `(t, state)` every `sample_dt` from 0 to the duration (empty without sampling).
    pub samples: Vec<(f64, State)>,
}

/// Runs one case of a study: the scenario with these parameters, sampled every `sample_dt`
/// if given. Every study, sweep and fit runs the model through here. A failed run is its
/// error message (what failed and where it stopped).
pub fn run_case(
    params: &Params,
    scenario: &Scenario,
    config: SimConfig,
    sample_dt: Option<f64>,
) -> Result<CaseRun, CaseError> {
    let mut samples = Vec::new();
    let res = run_scenario(
        params,
        scenario,
        config,
        sample_dt,
        &mut on_sample(|s| {
            samples.push((s.t, s.state));
            Ok(())
        }),
    );
    match res {
        Ok(r) => Ok(CaseRun {
            moves: r.moves,
            samples,
        }),
        Err(f) => Err(CaseError::Failed(f.error.to_string())),
    }
}

/// The parameter set of one run: `base` with `overrides` (`KEY=VALUE`), validated as
/// `--set` validates (the same code: a study's run and `simulate --set` with the same values
/// get the same parameters, bit for bit).
pub fn params_with(base_toml: &str, overrides: &[String]) -> Result<Params, CaseError> {
    Params::from_toml_str(base_toml, "study", overrides).map_err(|e| CaseError::Refused(e.message))
}

/// One finished (or failed) run of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Its index in the plan.
    pub index: usize,
    /// The varied parameters' values, in the plan's order.
    pub values: Vec<f64>,
    /// Its moves, or why it has none: the parameter rules refused a value, the run failed,
    /// or it was never run (cancelled).
    pub outcome: Result<Vec<Move>, CaseError>,
}

/// A study: the parameters everything else keeps, the scenario and the solver settings, and
/// the plan of runs.
#[derive(Debug, Clone)]
pub struct Study {
    pub base: Params,
    pub scenario: Scenario,
    pub config: SimConfig,
    pub plan: Plan,
}

impl Study {
    /// Runs one of the plan's cases.
    pub fn run_one(&self, base_toml: &str, k: usize) -> Row {
        let values = self.plan.points.get(k).cloned().unwrap_or_default();
        let outcome = params_with(base_toml, &self.plan.overrides(k))
            .and_then(|p| run_case(&p, &self.scenario, self.config, None).map(|r| r.moves));
        Row {
            index: k,
            values,
            outcome,
        }
    }
}

/// Runs every case of the study on `jobs` threads (None: one per core) and returns the rows
/// in the plan's order, whatever the order they finished in. `on_done` is called with each
/// row as it finishes, from the worker threads (a progress bar, a panel filling in its curves
/// through a channel). Once `cancel` is set, the runs not yet started are not run: their rows
/// say so.
pub fn run_study(
    study: &Study,
    jobs: Option<usize>,
    cancel: Option<&AtomicBool>,
    on_done: &(dyn Fn(&Row) + Sync),
) -> Result<Vec<Row>, StudyError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .thread_name(|i| format!("study-{i}"))
        .build()
        .map_err(|e| StudyError::Threads(e.to_string()))?;
    let base_toml = study.base.to_toml();
    let n = study.plan.points.len();
    let rows = pool.install(|| {
        (0..n)
            .into_par_iter()
            .map(|k| {
                let row = if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                    Row {
                        index: k,
                        values: study.plan.points.get(k).cloned().unwrap_or_default(),
                        outcome: Err(CaseError::NotRun),
                    }
                } else {
                    study.run_one(&base_toml, k)
                };
                on_done(&row);
                row
            })
            .collect()
    });
    Ok(rows)
}

/// The error of a row that was never run.
pub const NOT_RUN: &str = "not run: the study was interrupted";

/// Runs `f` on each item on `jobs` threads (None: one per core), results in order.
pub fn par_map<T: Sync, R: Send>(
    jobs: Option<usize>,
    items: &[T],
    f: &(dyn Fn(&T) -> R + Sync),
) -> Result<Vec<R>, StudyError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| StudyError::Threads(e.to_string()))?;
    Ok(pool.install(|| items.par_iter().map(f).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parameter_file_round_trips_bit_for_bit() {
        let p = Params::paper().unwrap();
        let again = params_with(&p.to_toml(), &[]).unwrap();
        assert_eq!(p, again);
        let q = params_with(&p.to_toml(), &["F_c=80.123456789".into()]).unwrap();
        let direct = Params::from_toml_str(
            crate::model::params::PAPER_TOML,
            "x",
            &["F_c=80.123456789".into()],
        )
        .unwrap();
        assert_eq!(q, direct);
    }
}

//! A scenario run as a batch: one [`Runner`] from the start to the duration.

use crate::model::Params;
use crate::scenario::moves::Move;
use crate::scenario::Scenario;
use crate::sim::{Segment, SimConfig, Snapshot};
use crate::solver::SolverStats;

use super::{Fanout, Log, ModelEvent, RunError, Runner, Sink};

/// What a finished (or failed) run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub moves: Vec<Move>,
    pub events: Vec<ModelEvent>,
    pub last: Snapshot,
    pub sim_stats: SolverStats,
    pub segments: Vec<Segment>,
}

/// A run that failed part way: the error and everything up to the failure.
#[derive(Debug)]
pub struct RunFailure {
    pub error: RunError,
    pub partial: Option<Box<RunResult>>,
}

/// Runs a scenario from its start to its duration; `sink` gets every sample (every
/// `sample_dt`, from 0 to the duration, both included), control change, event and move.
/// An error a sink returns stops the run.
pub fn run_scenario(
    params: &Params,
    scenario: &Scenario,
    config: SimConfig,
    sample_dt: Option<f64>,
    sink: &mut dyn Sink,
) -> Result<RunResult, RunFailure> {
    let mut runner =
        Runner::for_scenario(params.clone(), scenario, config, sample_dt).map_err(|e| {
            RunFailure {
                error: e.into(),
                partial: None,
            }
        })?;
    let mut log = Log::default();
    let mut sinks: [&mut dyn Sink; 2] = [sink, &mut log];
    let mut all = Fanout(&mut sinks);
    let reached = runner.advance_to(scenario.duration, None, &mut all);
    runner.finish(&mut all);
    let result = RunResult {
        moves: log.moves,
        events: log.events,
        last: runner.snapshot(),
        sim_stats: runner.simulation().stats(),
        segments: served_segments(runner.simulation().segments(), runner.time()),
    };
    match reached {
        Ok(_) => Ok(result),
        Err(error) => Err(RunFailure {
            error,
            partial: Some(Box::new(result)),
        }),
    }
}

/// The friction segments up to `t` (the solver may have stepped past the run's end).
fn served_segments(all: &[Segment], t: f64) -> Vec<Segment> {
    all.iter()
        .filter(|s| s.t0 <= t)
        .map(|s| Segment {
            t1: s.t1.min(t),
            ..*s
        })
        .collect()
}

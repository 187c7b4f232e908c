//! Running a scenario as a batch: events applied at their times, samples on a grid, moves
//! and their quality factors.

use crate::model::state::State;
use crate::model::Params;
use crate::sim::{SimConfig, SimError, Simulation, Snapshot, StepView};

use super::moves::{Move, MoveTracker, FINE_DT};
use super::Scenario;

/// What a finished (or failed) run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub moves: Vec<Move>,
    pub last: Snapshot,
    pub sim_stats: crate::solver::SolverStats,
    pub segments: Vec<crate::sim::Segment>,
}

/// A run that failed part way: the error and everything up to the failure.
#[derive(Debug)]
pub struct RunFailure {
    pub error: SimError,
    pub partial: Option<Box<RunResult>>,
}

/// Emits samples on the grid k·dt within each piece of trajectory.
#[derive(Debug, Clone)]
pub struct GridSampler {
    dt: f64,
    next: u64,
    end: f64,
}

impl GridSampler {
    pub fn new(dt: f64, end: f64) -> Self {
        Self { dt, next: 0, end }
    }

    /// An open-ended grid whose first sample is the first grid time at or after `t`.
    pub fn from_time(dt: f64, t: f64) -> Self {
        Self {
            dt,
            next: (t / dt - 1e-9).ceil().max(0.0) as u64,
            end: f64::INFINITY,
        }
    }

    /// Calls `f(t, state)` for every grid time in (t0, t1] (and t = 0 on the first piece),
    /// and for `end` itself if it is not on the grid.
    pub fn feed(&mut self, view: &StepView, f: &mut dyn FnMut(f64, &State)) {
        self.feed_while(view, &mut |t, x| {
            f(t, x);
            true
        });
    }

    /// The same, but stops at the first grid time for which `f` returns false (a failed
    /// output, Ctrl-C): one solver step of a resting piston can span seconds, and
    /// interpolating its remaining grid times would keep the run going long after.
    pub fn feed_while(&mut self, view: &StepView, f: &mut dyn FnMut(f64, &State) -> bool) {
        let t1 = view.t1();
        let slack = 1e-9 * self.dt;
        loop {
            let t = self.next as f64 * self.dt;
            if t > self.end + slack || t > t1 + slack {
                break;
            }
            let go_on = f(t.min(self.end), &view.state_at(t.min(t1)));
            self.next += 1;
            if !go_on {
                return;
            }
        }
        let last_grid = (self.next as f64 - 1.0) * self.dt;
        if (t1 - self.end).abs() <= slack
            && (self.end - last_grid).abs() > slack
            && self.next as f64 * self.dt > self.end + slack
        {
            f(self.end, &view.state_at(t1));
            self.next = u64::MAX / 2;
        }
    }
}

/// Runs a scenario. `on_sample(t, snapshot)` is called every `sample_dt` from 0 to the
/// duration (both included); an error it returns stops the run.
pub fn run_scenario(
    params: &Params,
    scenario: &Scenario,
    config: SimConfig,
    sample_dt: Option<f64>,
    on_sample: &mut dyn FnMut(&Snapshot) -> anyhow::Result<()>,
) -> Result<RunResult, RunFailure> {
    let mut sim = Simulation::at_rest(params.clone(), scenario.start, scenario.damper, config)
        .map_err(|error| RunFailure {
            error,
            partial: None,
        })?;
    let mut moves: Vec<Move> = Vec::new();
    let mut tracker = MoveTracker::new(
        sim.controls().target(),
        GridSampler::new(FINE_DT, scenario.duration),
    );
    let mut sampler = sample_dt.map(|dt| GridSampler::new(dt, scenario.duration));
    let mut sample_error: Option<anyhow::Error> = None;

    let mut events = scenario.events.iter().peekable();
    let model = sim.model().clone();
    loop {
        // Apply every event due now.
        while let Some(e) = events.next_if(|e| e.t <= sim.time()) {
            let c = e.applied_to(*sim.controls());
            if let Err(error) = sim.set_controls(c) {
                return Err(RunFailure {
                    error,
                    partial: None,
                });
            }
            let (t, z) = (sim.time(), sim.state().z);
            moves.extend(tracker.controls_changed(sim.controls().target(), t, z, params));
        }
        let t_next = events.peek().map_or(scenario.duration, |e| e.t);
        if sim.time() >= scenario.duration && t_next >= scenario.duration {
            break;
        }
        // A sample that fails (a full disk, Ctrl-C) ends the run after the step in progress.
        let failed = std::cell::Cell::new(false);
        let res = sim.advance_to_unless(
            t_next,
            &mut |view| {
                if let Some(s) = sampler.as_mut() {
                    if sample_error.is_none() {
                        s.feed_while(view, &mut |t, x| {
                            let snap = Snapshot::new(&model, t, *x, *view.controls, view.friction);
                            match on_sample(&snap) {
                                Ok(()) => true,
                                Err(e) => {
                                    sample_error = Some(e);
                                    failed.set(true);
                                    false
                                }
                            }
                        });
                    }
                }
                // after a failed sample the run ends here: no more interpolating
                if !failed.get() {
                    tracker.feed(view);
                }
            },
            &|| failed.get(),
        );
        let partial = |sim: &Simulation, moves: &Vec<Move>| RunResult {
            moves: moves.clone(),
            last: sim.snapshot(),
            sim_stats: sim.stats(),
            segments: sim.segments().to_vec(),
        };
        if let Some(e) = sample_error.take() {
            return Err(RunFailure {
                error: SimError::Output(format!("{e:#}")),
                partial: Some(Box::new(partial(&sim, &moves))),
            });
        }
        if let Err(error) = res {
            let (t, z) = (sim.time(), sim.state().z);
            moves.extend(tracker.finish(t, z, params));
            return Err(RunFailure {
                error,
                partial: Some(Box::new(partial(&sim, &moves))),
            });
        }
        if events.peek().is_none() && sim.time() >= scenario.duration {
            break;
        }
    }
    let (t, z) = (sim.time(), sim.state().z);
    moves.extend(tracker.finish(t, z, params));
    Ok(RunResult {
        moves,
        last: sim.snapshot(),
        sim_stats: sim.stats(),
        segments: sim.segments().to_vec(),
    })
}

//! Running a scenario as a batch: events applied at their times, samples on a grid, moves
//! and their quality factors.

use crate::analysis::quality::{quality_factors, QualityFactors};
use crate::model::geometry::Target;
use crate::model::state::State;
use crate::model::Params;
use crate::sim::{SimConfig, SimError, Simulation, Snapshot, StepView};

use super::Scenario;

/// One positioning move: from the commanded target's switch to the next change.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Move {
    /// The target commanded before the switch (None if none was).
    pub from: Option<u8>,
    pub to: u8,
    /// Switching instant and end of the move's window [s].
    pub t_start: f64,
    pub t_end: f64,
    pub z_start: f64,
    pub z_target: f64,
    pub z_end: f64,
    pub factors: QualityFactors,
}

/// Step of the fine grid on which quality factors are evaluated (SPEC §7: ≤ 2e-5 s) [s].
pub const FINE_DT: f64 = 1e-5;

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

/// A move in progress: its switch and the trajectory of z since then, on the fine grid.
#[derive(Debug, Clone)]
pub struct OpenMove {
    pub from: Option<Target>,
    pub to: Target,
    pub t_start: f64,
    pub z_start: f64,
    /// `(t, z)` from the switching instant on.
    pub trace: Vec<(f64, f64)>,
}

impl OpenMove {
    /// A move that starts now, at time `t` with the piston at `z`.
    pub fn start(from: Option<Target>, to: Target, t: f64, z: f64) -> Self {
        Self {
            from,
            to,
            t_start: t,
            z_start: z,
            trace: vec![(t, z)],
        }
    }

    /// The move with its quality factors over the trace so far; it ends at the last sample.
    pub fn so_far(&self, p: &Params) -> Move {
        let z_target = self.to.position(p);
        let (t_end, z_end) = self
            .trace
            .last()
            .copied()
            .unwrap_or((self.t_start, self.z_start));
        Move {
            from: self.from.map(Target::number),
            to: self.to.number(),
            t_start: self.t_start,
            t_end,
            z_start: self.z_start,
            z_target,
            z_end,
            factors: quality_factors(&self.trace, self.t_start, self.z_start, z_target),
        }
    }
}

/// Emits samples on the grid k·dt within each piece of trajectory.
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
        let t1 = view.t1();
        let slack = 1e-9 * self.dt;
        loop {
            let t = self.next as f64 * self.dt;
            if t > self.end + slack || t > t1 + slack {
                break;
            }
            f(t.min(self.end), &view.state_at(t.min(t1)));
            self.next += 1;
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
    let mut open: Option<OpenMove> = None;
    let mut commanded = sim.controls().target();
    let mut sampler = sample_dt.map(|dt| GridSampler::new(dt, scenario.duration));
    let mut fine = GridSampler::new(FINE_DT, scenario.duration);
    let mut sample_error: Option<anyhow::Error> = None;

    let close =
        |open: &mut Option<OpenMove>, moves: &mut Vec<Move>, t_end: f64, z_end: f64, p: &Params| {
            if let Some(mut m) = open.take() {
                if m.trace.last().is_none_or(|&(t, _)| t < t_end) {
                    m.trace.push((t_end, z_end));
                }
                moves.push(Move {
                    t_end,
                    z_end,
                    ..m.so_far(p)
                });
            }
        };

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
            let now = sim.controls().target();
            if now != commanded {
                let (t, z) = (sim.time(), sim.state().z);
                close(&mut open, &mut moves, t, z, sim.params());
                if let Some(to) = now {
                    open = Some(OpenMove::start(commanded, to, t, z));
                }
                commanded = now;
            }
        }
        let t_next = events.peek().map_or(scenario.duration, |e| e.t);
        if sim.time() >= scenario.duration && t_next >= scenario.duration {
            break;
        }
        let res = sim.advance_to(t_next, &mut |view| {
            if let Some(s) = sampler.as_mut() {
                if sample_error.is_none() {
                    s.feed(view, &mut |t, x| {
                        if sample_error.is_none() {
                            let snap = Snapshot::new(&model, t, *x, *view.controls, view.friction);
                            if let Err(e) = on_sample(&snap) {
                                sample_error = Some(e);
                            }
                        }
                    });
                }
            }
            if let Some(m) = open.as_mut() {
                fine.feed(view, &mut |t, x| {
                    if t > m.t_start {
                        m.trace.push((t, x.z));
                    }
                });
            } else {
                fine.feed(view, &mut |_, _| {});
            }
        });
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
            close(&mut open, &mut moves, t, z, sim.params());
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
    close(&mut open, &mut moves, t, z, sim.params());
    Ok(RunResult {
        moves,
        last: sim.snapshot(),
        sim_stats: sim.stats(),
        segments: sim.segments().to_vec(),
    })
}

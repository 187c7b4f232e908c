//! The hybrid simulation: the model integrated by Radau IIA, with stick/slip switches located
//! as events and control changes applied between any two calls.
//!
//! One code path serves both uses: a batch run is `advance_to(event time)`, `set_controls`,
//! … `advance_to(duration)`; the live program calls `advance_to(t)` once per frame. The
//! stepper's step size carries over between calls, so slicing a run into frames does not
//! change its trajectory beyond the tolerance.

mod snapshot;

pub use snapshot::Snapshot;

use crate::model::controls::Controls;
use crate::model::geometry::Target;
use crate::model::piston::{pressure_force, regime_at_rest, Friction};
use crate::model::state::{ix, State, SCALES};
use crate::model::steady::{steady_state, SteadyError};
use crate::model::system::CylinderModel;
use crate::model::Params;
use crate::solver::{events, OdeSystem, Radau5, SolverError, SolverStats, Step, Tolerances};

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Relative tolerance; absolute tolerances are rtol times each state's typical magnitude.
    pub rtol: f64,
    /// The smallest step before the run fails [s].
    pub h_min: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            h_min: 0.0,
        }
    }
}

/// One change of the operator's controls.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ControlChange {
    Valve1(bool),
    Valve2(bool),
    SleeveDeg(f64),
    Damper(bool),
    /// Sleeve to the target's detent and its valve open, the other closed.
    Target(Target),
    /// Swap the two valves (the paper's experiment).
    ReverseValves,
}

impl ControlChange {
    /// The controls after this change.
    pub fn applied_to(self, c: Controls) -> Controls {
        match self {
            ControlChange::Valve1(v) => Controls { valve_1: v, ..c },
            ControlChange::Valve2(v) => Controls { valve_2: v, ..c },
            ControlChange::SleeveDeg(d) => Controls { sleeve_deg: d, ..c },
            ControlChange::Damper(d) => Controls { damper: d, ..c },
            ControlChange::Target(t) => Controls {
                damper: c.damper,
                ..Controls::holding(t, c.damper)
            },
            ControlChange::ReverseValves => Controls {
                valve_1: c.valve_2,
                valve_2: c.valve_1,
                ..c
            },
        }
    }
}

/// Why a simulation could not go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Steady(#[from] SteadyError),
    #[error(
        "{source}; stopped at t = {t:.9} s with z = {z:.6} m, v_z = {v_z:.4} m/s, p1 = {p1:.0} Pa, p2 = {p2:.0} Pa"
    )]
    Solver {
        source: SolverError,
        t: f64,
        z: f64,
        v_z: f64,
        p1: f64,
        p2: f64,
    },
    #[error("writing the run's output failed: {0}")]
    Output(String),
    #[error("a control value is not allowed: {0}")]
    BadControl(String),
}

/// A friction segment: [t0, t1] in one regime.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Segment {
    pub t0: f64,
    pub t1: f64,
    pub friction: Friction,
}

/// What an observer sees of each piece of trajectory: a step (possibly cut at an event) with
/// the regime and controls that held during it.
pub struct StepView<'a> {
    pub step: &'a Step,
    pub friction: Friction,
    pub controls: &'a Controls,
    /// Values of the states the solver does not carry (the damper's, while it is off).
    pub rest: &'a State,
}

impl StepView<'_> {
    pub fn t0(&self) -> f64 {
        self.step.t0
    }
    pub fn t1(&self) -> f64 {
        self.step.t1()
    }
    /// The full state at t in [t0, t1].
    pub fn state_at(&self, t: f64) -> State {
        // On the stack: this runs for every sample of every reader.
        let mut y = [0.0; crate::model::state::N_FULL];
        let y = &mut y[..self.step.n().min(crate::model::state::N_FULL)];
        self.step.interpolate(t, y);
        let mut s = State::from_slice(y, self.rest);
        if self.friction == Friction::Stuck {
            s.v_z = 0.0;
        }
        s
    }
}

struct Rhs<'a> {
    model: &'a CylinderModel,
    controls: Controls,
    friction: Friction,
    rest: State,
}

impl OdeSystem for Rhs<'_> {
    fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let x = State::from_slice(y, &self.rest);
        self.model
            .derivatives(&x, &self.controls, self.friction, dy);
    }
}

/// The running simulation.
pub struct Simulation {
    model: CylinderModel,
    controls: Controls,
    friction: Friction,
    t: f64,
    x: State,
    solver: Radau5,
    step: Step,
    config: SimConfig,
    segments: Vec<Segment>,
    stats: SolverStats,
}

impl Simulation {
    /// At rest in the hydraulic steady state at `target`, held by its valve and detent; the
    /// piston is released at once (it stays stuck until the pressures overcome friction).
    pub fn at_rest(
        params: Params,
        target: Target,
        damper: bool,
        config: SimConfig,
    ) -> Result<Self, SimError> {
        let model = CylinderModel::new(params);
        let controls = Controls::holding(target, damper);
        let z = target.position(&model.params);
        let x = steady_state(&model, &controls, z)?;
        Ok(Self::from_state(model, x, controls, 0.0, config))
    }

    /// From any state (the piston starts stuck if v_z = 0 and friction holds it).
    pub fn from_state(
        model: CylinderModel,
        x: State,
        controls: Controls,
        t: f64,
        config: SimConfig,
    ) -> Self {
        let solver = Self::new_solver(&controls, &config);
        let friction = if x.v_z == 0.0 {
            regime_at_rest(&model.params, x.p1, x.p2)
        } else {
            Friction::sliding_along(x.v_z)
        };
        let mut s = Self {
            model,
            controls,
            friction,
            t,
            x,
            solver,
            step: Step::default(),
            config,
            segments: vec![Segment {
                t0: t,
                t1: t,
                friction,
            }],
            stats: SolverStats::default(),
        };
        s.solver.h_min = config.h_min;
        s
    }

    fn new_solver(controls: &Controls, config: &SimConfig) -> Radau5 {
        let n = CylinderModel::dim(controls.damper);
        let mut s = Radau5::new(
            n,
            Tolerances::relative_to(config.rtol, &SCALES[..n]),
            &SCALES[..n],
        );
        s.h_min = config.h_min;
        s
    }

    pub fn time(&self) -> f64 {
        self.t
    }
    pub fn state(&self) -> &State {
        &self.x
    }
    pub fn controls(&self) -> &Controls {
        &self.controls
    }
    pub fn friction(&self) -> Friction {
        self.friction
    }
    pub fn model(&self) -> &CylinderModel {
        &self.model
    }
    pub fn params(&self) -> &Params {
        &self.model.params
    }
    /// The friction segments so far (the last one is open).
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }
    /// Work done by the solver so far.
    pub fn stats(&self) -> SolverStats {
        let s = self.solver.stats;
        SolverStats {
            steps: self.stats.steps + s.steps,
            rejected: self.stats.rejected + s.rejected,
            rhs_evals: self.stats.rhs_evals + s.rhs_evals,
            jacobians: self.stats.jacobians + s.jacobians,
            factorizations: self.stats.factorizations + s.factorizations,
            newton_iters: self.stats.newton_iters + s.newton_iters,
        }
    }

    /// What the renderer, plots and recorder read.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot::new(&self.model, self.t, self.x, self.controls, self.friction)
    }

    /// Applies one control change now.
    pub fn apply(&mut self, change: ControlChange) -> Result<(), SimError> {
        self.set_controls(change.applied_to(self.controls))
    }

    /// Sets all controls now; a change is a discontinuity, so the stepper restarts.
    pub fn set_controls(&mut self, c: Controls) -> Result<(), SimError> {
        if !c.sleeve_deg.is_finite() {
            return Err(SimError::BadControl(format!(
                "sleeve angle {} deg must be a finite number",
                c.sleeve_deg
            )));
        }
        if c == self.controls {
            return Ok(());
        }
        let old = std::mem::replace(&mut self.controls, c);
        if old.damper != c.damper {
            self.retire_solver();
            self.solver = Self::new_solver(&c, &self.config);
        } else {
            self.solver.restart();
        }
        self.recheck_friction();
        Ok(())
    }

    fn retire_solver(&mut self) {
        let s = self.solver.stats;
        self.stats.steps += s.steps;
        self.stats.rejected += s.rejected;
        self.stats.rhs_evals += s.rhs_evals;
        self.stats.jacobians += s.jacobians;
        self.stats.factorizations += s.factorizations;
        self.stats.newton_iters += s.newton_iters;
    }

    /// A stuck piston whose pressure force now exceeds friction starts sliding.
    fn recheck_friction(&mut self) {
        if self.friction == Friction::Stuck {
            let f = regime_at_rest(&self.model.params, self.x.p1, self.x.p2);
            if f != Friction::Stuck {
                self.switch_friction(f);
            }
        }
    }

    fn switch_friction(&mut self, f: Friction) {
        if let Some(last) = self.segments.last_mut() {
            last.t1 = self.t;
        }
        self.segments.push(Segment {
            t0: self.t,
            t1: self.t,
            friction: f,
        });
        self.friction = f;
        if f == Friction::Stuck {
            self.x.v_z = 0.0;
        }
    }

    /// The event function of the current regime: it changes sign when the regime ends.
    fn event_value(&self, y: &[f64]) -> f64 {
        match self.friction {
            Friction::Stuck => {
                pressure_force(&self.model.params, y[ix::P1], y[ix::P2]).abs()
                    - self.model.params.F_c
            }
            f => f.sign() * y[ix::V_Z],
        }
    }

    /// Integrates to `t_end`, handing every piece of trajectory to `observer`.
    pub fn advance_to(
        &mut self,
        t_end: f64,
        observer: &mut dyn FnMut(&StepView),
    ) -> Result<(), SimError> {
        self.advance_to_unless(t_end, observer, &|| false)
    }

    /// The same, but ends early (after the step in progress) once `stop()` is true: an
    /// observer whose output failed, or Ctrl-C, ends the run at once instead of after the
    /// rest of the interval. The steps taken are those of [`Simulation::advance_to`].
    pub fn advance_to_unless(
        &mut self,
        t_end: f64,
        observer: &mut dyn FnMut(&StepView),
        stop: &dyn Fn() -> bool,
    ) -> Result<(), SimError> {
        let n = self.solver.dim();
        while t_end - self.t > 4.0 * f64::EPSILON * t_end.abs().max(1e-3) && !stop() {
            let y: Vec<f64> = self.x.to_array()[..n].to_vec();
            if self.friction == Friction::Stuck && self.event_value(&y) > 0.0 {
                self.switch_friction(Friction::sliding_along(pressure_force(
                    &self.model.params,
                    self.x.p1,
                    self.x.p2,
                )));
                self.solver.restart();
            }
            let sys = Rhs {
                model: &self.model,
                controls: self.controls,
                friction: self.friction,
                rest: self.x,
            };
            if let Err(source) = self.solver.step(&sys, self.t, &y, t_end, &mut self.step) {
                let x = self.x;
                return Err(SimError::Solver {
                    source,
                    t: self.t,
                    z: x.z,
                    v_z: x.v_z,
                    p1: x.p1,
                    p2: x.p2,
                });
            }
            let g0 = self.event_value(&y);
            let t_tol = 1e-13 * self.t.abs().max(1e-3);
            let hit = events::locate(&self.step, g0, |yy| self.event_value(yy), t_tol);
            match hit {
                Some(te) => {
                    let cut = self.step.truncated(te);
                    observer(&StepView {
                        step: &cut,
                        friction: self.friction,
                        controls: &self.controls,
                        rest: &self.x,
                    });
                    self.x = State::from_slice(&cut.y1(), &self.x);
                    self.t = te;
                    // Leaving a stick phase the piston slides along the force; a sliding piston
                    // whose velocity reached zero sticks or reverses.
                    let next = match self.friction {
                        Friction::Stuck => Friction::sliding_along(pressure_force(
                            &self.model.params,
                            self.x.p1,
                            self.x.p2,
                        )),
                        _ => regime_at_rest(&self.model.params, self.x.p1, self.x.p2),
                    };
                    self.x.v_z = 0.0;
                    self.switch_friction(next);
                    self.solver.restart();
                }
                None => {
                    observer(&StepView {
                        step: &self.step,
                        friction: self.friction,
                        controls: &self.controls,
                        rest: &self.x,
                    });
                    let t1 = self.step.t1();
                    self.x = State::from_slice(&self.step.y1(), &self.x);
                    self.t = if (t_end - t1).abs() <= 4.0 * f64::EPSILON * t_end.abs() {
                        t_end
                    } else {
                        t1
                    };
                }
            }
            if self.friction == Friction::Stuck {
                self.x.v_z = 0.0;
            }
        }
        if let Some(last) = self.segments.last_mut() {
            last.t1 = self.t;
        }
        Ok(())
    }
}

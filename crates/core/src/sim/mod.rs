//! The hybrid simulation: the model integrated by Radau IIA, with stick/slip switches and the
//! damper spool's end stops located as events and control changes applied between any two
//! calls.
//!
//! It is stepped one piece at a time ([`Simulation::step_piece`]) by the one run driver,
//! [`crate::run::Runner`], for batch runs and the live window alike. The stepper's step size
//! carries over between calls, so slicing a run into frames does not change its trajectory
//! beyond the tolerance.

mod snapshot;

pub use snapshot::Snapshot;

use crate::model::controls::Controls;
use crate::model::damper::SpoolStop;
use crate::model::excitation::{Excitation, ExcitedInput};
use crate::model::geometry::{SleeveAt, Target};
use crate::model::hydraulics::throttle_flow_from;
use crate::model::piston::{pressure_force, regime_under, Friction};
use crate::model::state::{ix, State, SCALES};
use crate::model::steady::{steady_state, SteadyError};
use crate::model::system::CylinderModel;
use crate::model::Params;
use crate::solver::dense::Component;
use crate::solver::{events, OdeSystem, Radau5, SolverError, SolverStats, Step, Tolerances};

/// The solver's relative tolerance unless a run asks for another (`--rtol`). With the friction
/// switches and spool stops located on finer steps ([`SimConfig::locate_switches`]), 1e-5
/// keeps every model event of the shipped scenarios and of `crates/core/tests/accuracy.rs`'s
/// set within 5 µs of an rtol-1e-9 run (within 3 µs as measured) and z within 5e-5 mm (within
/// 3.5e-5 mm), in 0.6 of the steps 1e-6 takes (docs/solver.md).
pub const DEFAULT_RTOL: f64 = 1e-5;

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Relative tolerance; absolute tolerances are rtol times each state's typical magnitude.
    pub rtol: f64,
    /// The smallest step before the run fails \[s\].
    pub h_min: f64,
    /// Locate the piston's stick, turn and slip and the spool's end stops on steps at a
    /// thousandth of `rtol` (the approach to rest and the step that holds a switch), so that
    /// an event's time does not depend on the tolerance. On by default; off only to measure
    /// what it costs (`crates/core/benches/simulation.rs`).
    pub locate_switches: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            rtol: DEFAULT_RTOL,
            h_min: 0.0,
            locate_switches: true,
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
    /// The state left the physical range: a wrong answer is refused rather than printed.
    #[error(
        "the state left the physical range at t = {t:.9} s: {what}; stopped with z = {z:.6} m, v_z = {v_z:.4} m/s, p1 = {p1:.0} Pa, p2 = {p2:.0} Pa (a loose tolerance such as --rtol near 1, or non-physical parameters, do this)"
    )]
    OutOfRange {
        what: String,
        t: f64,
        z: f64,
        v_z: f64,
        p1: f64,
        p2: f64,
    },
    #[error("a control value is not allowed: {0}")]
    BadControl(String),
    /// Pieces of trajectory that do not advance time, one after another: the friction
    /// switches back and forth at one instant (chattering) and the run would never end.
    #[error(
        "no progress: {pieces} pieces of trajectory in a row at t = {t:.9} s advanced time by \
         less than {STALL_DT:e} s in all (the friction switches back and forth at one instant); \
         stopped with z = {z:.6} m, v_z = {v_z:.4} m/s (a finer --rtol, or friction parameters \
         F_c and F_s that the pressures can resolve, avoid this)"
    )]
    NoProgress {
        pieces: u32,
        t: f64,
        z: f64,
        v_z: f64,
    },
}

/// How many pieces in a row may advance time by less than [`STALL_DT`] before a run counts as
/// stuck: a stick-slip switch takes a few, a chattering one never ends.
pub const STALL_PIECES: u32 = 10_000;
/// What "advancing time" means for [`STALL_PIECES`] \[s\].
pub const STALL_DT: f64 = 1e-12;

/// Watches that a run advances: [`Simulation::step_piece`] reports each piece's times.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ProgressGuard {
    /// Pieces since time last advanced by [`STALL_DT`] and where that was.
    pieces: u32,
    since: f64,
}

impl ProgressGuard {
    /// A piece ended at `t`; returns how many pieces have not advanced time when that is
    /// [`STALL_PIECES`] or more.
    pub fn note(&mut self, t: f64) -> Option<u32> {
        if t - self.since > STALL_DT || self.pieces == 0 {
            self.since = t;
            self.pieces = 1;
            return None;
        }
        self.pieces += 1;
        (self.pieces >= STALL_PIECES).then_some(self.pieces)
    }
}

impl SimError {
    fn at(state: &State, t: f64, what: impl FnOnce(f64, f64, f64, f64, f64) -> SimError) -> Self {
        what(t, state.z, state.v_z, state.p1, state.p2)
    }

    /// The state at `t` left the physical range (`what`, from [`Bounds::violation`]).
    fn out_of_range(state: &State, t: f64, what: String) -> Self {
        Self::at(state, t, |t, z, v_z, p1, p2| SimError::OutOfRange {
            what,
            t,
            z,
            v_z,
            p1,
            p2,
        })
    }
}

/// A friction segment: [t0, t1] in one regime.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Segment {
    pub t0: f64,
    pub t1: f64,
    pub friction: Friction,
}

/// A change of the friction regime at the time the solver located it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionSwitch {
    pub t: f64,
    pub from: Friction,
    pub to: Friction,
    /// Piston position at the switch \[m\].
    pub z: f64,
}

/// The damper spool crossing one of its end stops, at the time the solver located it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopSwitch {
    pub t: f64,
    pub from: SpoolStop,
    pub to: SpoolStop,
}

/// What an observer sees of each piece of trajectory: a step (possibly cut at an event) with
/// the regime and controls that held during it. Times are global (seconds since the run
/// began); inside, the step counts time from a recent origin.
pub struct StepView<'a> {
    step: &'a Step,
    /// Global time of the step's local zero [s].
    origin: f64,
    pub friction: Friction,
    /// The form of the spool's end-stop force during the piece.
    pub stop: SpoolStop,
    pub controls: &'a Controls,
    /// The sleeve at the piece's angle, the one the solver integrated it with.
    pub sleeve: &'a SleeveAt,
    /// Values of the states the solver does not carry (the damper's, while it is off).
    pub rest: &'a State,
}

impl StepView<'_> {
    pub fn t0(&self) -> f64 {
        self.origin + self.step.t0
    }
    pub fn t1(&self) -> f64 {
        self.origin + self.step.t1()
    }
    /// Number of states the solver carries (8, or 11 with the damper).
    pub fn dim(&self) -> usize {
        self.step.n()
    }
    /// The step in its own time (local = global − [`Self::origin`]), for event location.
    pub fn local_step(&self) -> &Step {
        self.step
    }
    /// Global time of the local step's zero \[s\].
    pub fn origin(&self) -> f64 {
        self.origin
    }
    /// The full state at t in [t0, t1].
    pub fn state_at(&self, t: f64) -> State {
        // On the stack: this runs for every sample of every reader.
        let mut y = [0.0; crate::model::state::N_FULL];
        let y = &mut y[..self.step.n().min(crate::model::state::N_FULL)];
        self.step.interpolate(t - self.origin, y);
        let mut s = State::from_slice(y, self.rest);
        if self.friction == Friction::Stuck {
            s.v_z = 0.0;
        }
        s
    }
    /// The piston position at t in [t0, t1]: `state_at(t).z` without the other states.
    #[inline]
    pub fn z_at(&self, t: f64) -> f64 {
        self.step.interpolate_one(t - self.origin, ix::Z)
    }
    /// z's polynomial of this piece, in the piece's local time (global t − [`Self::origin`]):
    /// `z_component().at(t - origin)` is [`Self::z_at`]`(t)` bit for bit.
    #[inline]
    pub fn z_component(&self) -> Component {
        self.step.component(ix::Z)
    }
    /// The time derivative of the carried states at t (the collocation polynomial's).
    pub fn derivative_at(&self, t: f64, out: &mut [f64]) {
        self.step.derivative(t - self.origin, out);
    }
}

struct Rhs<'a> {
    model: &'a CylinderModel,
    controls: Controls,
    sleeve: &'a SleeveAt,
    friction: Friction,
    stop: SpoolStop,
    rest: State,
    excitation: Option<Excitation>,
    /// Global time of the solver's local zero \[s\] (the excitation runs on global time).
    origin: f64,
}

impl OdeSystem for Rhs<'_> {
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        let x = State::from_slice(y, &self.rest);
        self.model.derivatives_at(
            &x,
            &self.controls,
            self.sleeve,
            self.friction,
            self.stop,
            dy,
        );
        // Without an excitation nothing below runs: the paper's runs are as before.
        if let Some(e) = &self.excitation {
            let p = &self.model.params;
            let u = e.at(self.origin + t);
            match e.input {
                // eq. 2.8: m·dv_z/dt = A·(p1 − p2) − R_v·v_z − F_c·s + F_ext (stuck: held)
                ExcitedInput::Force => {
                    if self.friction != Friction::Stuck {
                        dy[ix::V_Z] += u / p.m;
                    }
                }
                // eq. 2.3 with the supply at p0 + u, then eq. 2.4 as in derivatives_at
                ExcitedInput::P0 => {
                    dy[ix::P_L1] = (throttle_flow_from(p, p.p0 + u, x.p_l1) - x.Q_l1) / p.C_l;
                    dy[ix::P_L2] = (throttle_flow_from(p, p.p0 + u, x.p_l2) - x.Q_l2) / p.C_l;
                }
            }
        }
    }
    fn sparsity(&self) -> Option<&[u64]> {
        Some(&crate::model::system::SPARSITY)
    }
}

/// The piece of trajectory last handed out, kept so that the run driver can serve any time
/// inside it and cut it where a control changes.
#[derive(Debug, Clone)]
struct Piece {
    step: Step,
    origin: f64,
    friction: Friction,
    /// The end stops' form during the piece (restored if the piece is cut).
    stop: SpoolStop,
    controls: Controls,
    rest: State,
    /// The regime before a switch located at the piece's end (undone if the piece is cut).
    switched_from: Option<Friction>,
}

/// A switch is located with the run's tolerance times this (see [`Simulation::step_piece`]) ...
const LOCATE_RTOL_FACTOR: f64 = 1e-3;
/// ... but never finer than this, where double precision's Newton iteration runs out.
const LOCATE_RTOL_MIN: f64 = 1e-9;

/// The piston's approach to rest is stepped at the locating tolerance once it would stop
/// within this many of the run's own steps.
const APPROACH_STEPS: f64 = 3.0;

/// After this much local time the origin moves up to the present, even without a restart [s].
const REBASE_AFTER: f64 = 1.0;

/// The running simulation. It is `Clone`: a copy is an exact checkpoint.
#[derive(Clone)]
pub struct Simulation {
    model: CylinderModel,
    controls: Controls,
    /// The sleeve at the controls' angle, found again when the angle changes.
    sleeve: SleeveAt,
    friction: Friction,
    /// The form of the spool's end-stop force the solver integrates (the damper's).
    stop: SpoolStop,
    /// Global time of the state [s].
    t: f64,
    /// Global time of the solver's local zero [s]: the solver counts time from here, so steps
    /// as small as the stiff switches need stay representable however long the run (a step
    /// must exceed 10 ulp of the solver's time).
    origin: f64,
    x: State,
    solver: Radau5,
    /// While a switch is being located on finer steps: the run's own stepper, parked, and
    /// the time by which the finer steps hand back to it ([`Self::step_piece`]).
    parked: Option<(Radau5, f64)>,
    step: Step,
    piece: Option<Piece>,
    config: SimConfig,
    segments: Vec<Segment>,
    switches: Vec<FrictionSwitch>,
    stop_switches: Vec<StopSwitch>,
    stats: SolverStats,
    /// The physical range the state must stay in (the stroke, a pressure band).
    bounds: Bounds,
    progress: ProgressGuard,
    /// A sine on one input (a sine sweep's, [`Self::set_excitation`]); None in every run but
    /// the sweep's.
    excitation: Option<Excitation>,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("t", &self.t)
            .field("controls", &self.controls)
            .field("friction", &self.friction)
            .finish_non_exhaustive()
    }
}

/// Where the state is physical: z inside the stroke (both chambers hold oil), every pressure
/// within a band around the supply's range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub z: (f64, f64),
    pub p: (f64, f64),
}

impl Bounds {
    /// The stroke of the model, and pressures in [−max(1 MPa, 0.1·p0), 2·p0 + 1 MPa]: below
    /// the lower end the oil would have cavitated long before, above the upper one no part
    /// of the circuit can be driven by a supply of p0.
    pub fn of(model: &CylinderModel) -> Self {
        let p0 = model.params.p0.abs();
        Self {
            z: model.derived.stroke(&model.params),
            p: (-(1e6f64.max(0.1 * p0)), 2.0 * p0 + 1e6),
        }
    }

    /// What is outside the range, in words, or None.
    pub fn violation(&self, x: &State) -> Option<String> {
        if !x.is_finite() {
            let bad: Vec<String> = crate::signals::SIGNALS
                .iter()
                .filter(|s| s.csv && !(s.read)(x).is_finite())
                .map(|s| format!("{} = {}", s.name, (s.read)(x)))
                .collect();
            return Some(format!("a state is not finite ({})", bad.join(", ")));
        }
        if !(self.z.0..=self.z.1).contains(&x.z) {
            let f = |v: f64| crate::units::fixed(v, 6);
            return Some(format!(
                "z = {} m is outside the stroke [{}, {}] m",
                f(x.z),
                f(self.z.0),
                f(self.z.1)
            ));
        }
        for (name, p) in [
            ("p1", x.p1),
            ("p2", x.p2),
            ("p_l1", x.p_l1),
            ("p_l2", x.p_l2),
            ("p_a", x.p_a),
        ] {
            if !(self.p.0..=self.p.1).contains(&p) {
                return Some(format!(
                    "{name} = {p:.0} Pa is outside [{:.0}, {:.0}] Pa",
                    self.p.0, self.p.1
                ));
            }
        }
        None
    }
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
        // A rest state outside the physical range (a parameter set that passes its rules but
        // makes no physical cylinder) is refused before the first step, not printed as "z inf".
        if let Some(what) = Bounds::of(&model).violation(&x) {
            return Err(SimError::out_of_range(&x, 0.0, what));
        }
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
            crate::model::piston::regime_at_rest(&model.params, x.p1, x.p2)
        } else {
            Friction::sliding_along(x.v_z)
        };
        let bounds = Bounds::of(&model);
        let stop = SpoolStop::of(&model.params, x.y);
        Self {
            progress: ProgressGuard::default(),
            sleeve: model.sleeve.at(controls.sleeve_deg),
            model,
            controls,
            friction,
            stop,
            t,
            origin: t,
            x,
            solver,
            parked: None,
            step: Step::default(),
            piece: None,
            config,
            segments: vec![Segment {
                t0: t,
                t1: t,
                friction,
            }],
            switches: Vec::new(),
            stop_switches: Vec::new(),
            stats: SolverStats::default(),
            bounds,
            excitation: None,
        }
    }

    fn new_solver(controls: &Controls, config: &SimConfig) -> Radau5 {
        Self::solver_at(controls, config, config.rtol)
    }

    fn solver_at(controls: &Controls, config: &SimConfig, rtol: f64) -> Radau5 {
        let n = CylinderModel::dim(controls.damper);
        let mut s = Radau5::new(n, Tolerances::relative_to(rtol, &SCALES[..n]), &SCALES[..n]);
        s.h_min = config.h_min;
        s
    }

    /// The tolerance a switch is located with when the run's own is coarser (None: the run's
    /// own is fine enough). See [`Self::step_piece`].
    fn locating_rtol(&self) -> Option<f64> {
        let fine = (self.config.rtol * LOCATE_RTOL_FACTOR).max(LOCATE_RTOL_MIN);
        (self.config.locate_switches && fine < self.config.rtol).then_some(fine)
    }

    /// When the sliding piston decelerates towards v_z = 0 so that it would stop within a few
    /// of the run's steps: the time until which the approach is stepped at the locating
    /// tolerance. The stick (or turn) there is the crossing of a nearly flat v_z, so its time
    /// is only as good as the state the steps before it leave (a finer search in the last
    /// step alone left the paper's stick 4–15 µs off the rtol-1e-9 run's).
    fn approaching_rest(&self) -> Option<f64> {
        if self.friction == Friction::Stuck {
            return None;
        }
        let p = self.piece.as_ref()?;
        if p.friction != self.friction {
            return None;
        }
        let mut d = [0.0; crate::model::state::N_FULL];
        p.step.derivative(p.step.t1(), &mut d[..p.step.n()]);
        let (v, a) = (self.x.v_z, d[ix::V_Z]);
        let h = self.solver.proposed_step();
        // decelerating (a NaN is not), with a step to compare with
        let decelerating = v * a < 0.0;
        if !decelerating || h.is_nan() || h <= 0.0 {
            return None;
        }
        let to_rest = -v / a;
        (to_rest < APPROACH_STEPS * h).then_some(self.t + 2.0 * to_rest)
    }

    /// Parks the run's own stepper and steps at the locating tolerance until `until` or the next
    /// switch; false when the run's tolerance is fine enough already (nothing changes).
    fn park(&mut self, until: f64) -> bool {
        let Some(fine) = self.locating_rtol() else {
            return false;
        };
        let finer = Self::solver_at(&self.controls, &self.config, fine);
        let own = std::mem::replace(&mut self.solver, finer);
        self.parked = Some((own, until));
        true
    }

    /// Hands the stepping back to the run's own stepper after a switch was located on finer
    /// steps (or when a control change or a cut ends the search); it restarts from the state
    /// there.
    fn unpark(&mut self) {
        if let Some((own, _)) = self.parked.take() {
            self.retire_solver();
            self.solver = own;
            self.solver.restart();
        }
    }

    /// Global time of the state: how far the simulation has integrated \[s\].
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
    pub fn config(&self) -> SimConfig {
        self.config
    }
    /// The physical range the run is held to.
    pub fn bounds(&self) -> Bounds {
        self.bounds
    }
    /// The friction segments so far (the last one is open).
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }
    /// The friction switches located since the last call (in time order).
    pub fn take_switches(&mut self) -> Vec<FrictionSwitch> {
        std::mem::take(&mut self.switches)
    }
    /// The spool's end-stop crossings located since the last call (in time order).
    pub fn take_stop_switches(&mut self) -> Vec<StopSwitch> {
        std::mem::take(&mut self.stop_switches)
    }
    /// The form of the spool's end-stop force the solver integrates now.
    pub fn spool_stop(&self) -> SpoolStop {
        self.stop
    }
    /// Work done by the solver so far.
    pub fn stats(&self) -> SolverStats {
        let mut s = self.stats;
        s += self.solver.stats;
        if let Some((own, _)) = &self.parked {
            s += own.stats;
        }
        s
    }

    /// What the renderer, plots and recorder read.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot::new(&self.model, self.t, self.x, self.controls, self.friction)
    }

    /// The piece of trajectory handed out last (None before the first step and after a
    /// control change).
    pub fn last_piece(&self) -> Option<StepView<'_>> {
        // A piece lives from the step that made it to the next control change (which drops
        // it) or step, and the sleeve is found again only at the start of a step: so it is
        // still the piece's.
        self.piece.as_ref().map(|p| {
            debug_assert_eq!(self.sleeve.deg().to_bits(), p.controls.sleeve_deg.to_bits());
            StepView {
                step: &p.step,
                origin: p.origin,
                friction: p.friction,
                stop: p.stop,
                controls: &p.controls,
                sleeve: &self.sleeve,
                rest: &p.rest,
            }
        })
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
        self.unpark();
        let old = std::mem::replace(&mut self.controls, c);
        if old.damper != c.damper {
            self.retire_solver();
            self.solver = Self::new_solver(&c, &self.config);
            self.stop = SpoolStop::of(&self.model.params, self.x.y);
        } else {
            self.solver.restart();
        }
        self.piece = None;
        self.recheck_friction();
        Ok(())
    }

    /// Drives one input with a sine from now on (None: stops it). The sine sweep of
    /// [`crate::analysis::modes::sweep`] sets it on a copy of a run; the run driver never does.
    pub fn set_excitation(&mut self, e: Option<Excitation>) {
        if e == self.excitation {
            return;
        }
        self.unpark();
        self.excitation = e;
        self.solver.restart();
        self.piece = None;
        self.recheck_friction();
    }

    /// Goes on at relative tolerance `rtol` (a fresh stepper from the present state): the
    /// sine sweep's runs are stepped finer than the run they continue.
    pub fn set_rtol(&mut self, rtol: f64) {
        if rtol == self.config.rtol {
            return;
        }
        self.unpark();
        self.retire_solver();
        self.config.rtol = rtol;
        self.solver = Self::new_solver(&self.controls, &self.config);
        self.piece = None;
    }

    /// The excitation driving an input, if any.
    pub fn excitation(&self) -> Option<&Excitation> {
        self.excitation.as_ref()
    }

    /// The force on the piston at global time `t` besides friction: A·(p1 − p2), and the
    /// external force of an excitation (eq. 2.8).
    fn piston_force(&self, t: f64, p1: f64, p2: f64) -> f64 {
        let f = pressure_force(&self.model.params, p1, p2);
        match &self.excitation {
            Some(e) if e.input == ExcitedInput::Force => f + e.force_at(t),
            _ => f,
        }
    }

    /// Cuts the last piece at `t` (inside it) and continues from the state there, as if the
    /// piece had ended at `t`: the run driver does this before a control change at a time the
    /// solver has already stepped past, so a change lands exactly where it was made.
    pub fn cut_at(&mut self, t: f64) {
        let Some(p) = self.piece.as_ref() else { return };
        let tl = t - p.origin;
        if !(tl > p.step.t0 && tl < p.step.t1()) {
            return;
        }
        // a cut ends a search for a switch: the state at t is taken as it is
        self.unpark();
        let Some(p) = self.piece.as_mut() else { return };
        p.step = p.step.truncated(tl);
        let mut x = State::from_slice(&p.step.y1(), &p.rest);
        if p.friction == Friction::Stuck {
            x.v_z = 0.0;
        }
        if p.switched_from.take().is_some() {
            // the switch at the old end never happened
            self.segments.pop();
        }
        self.friction = p.friction;
        self.stop = p.stop;
        self.x = x;
        self.t = t;
        if let Some(last) = self.segments.last_mut() {
            last.t1 = t;
        }
        self.solver.restart();
    }

    fn retire_solver(&mut self) {
        self.stats += self.solver.stats;
    }

    /// A stuck piston whose pressure force now exceeds friction starts sliding.
    fn recheck_friction(&mut self) {
        if self.friction == Friction::Stuck {
            let f = regime_under(
                &self.model.params,
                self.piston_force(self.t, self.x.p1, self.x.p2),
            );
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
        self.switches.push(FrictionSwitch {
            t: self.t,
            from: self.friction,
            to: f,
            z: self.x.z,
        });
        self.friction = f;
        if f == Friction::Stuck {
            self.x.v_z = 0.0;
        }
    }

    /// The event function of the current regime at global time `t`: it changes sign when the
    /// regime ends.
    fn event_value(&self, t: f64, y: &[f64]) -> f64 {
        match self.friction {
            Friction::Stuck => {
                self.piston_force(t, y[ix::P1], y[ix::P2]).abs() - self.model.params.F_c
            }
            f => f.sign() * y[ix::V_Z],
        }
    }

    /// Whether the solver carries the spool (the damper is connected).
    fn carries_spool(&self) -> bool {
        self.solver.dim() > ix::Y
    }

    /// The spool crossed a stop: the state there lies on the stop exactly (it was located
    /// to within rounding), the force takes the form of the other side, the stepper restarts.
    fn switch_stop(&mut self, to: SpoolStop) {
        let from = self.stop;
        self.x.y = from.boundary(to, &self.model.params);
        self.stop_switches.push(StopSwitch {
            t: self.t,
            from,
            to,
        });
        self.stop = to;
        // The step that reached the stop had the size the trajectory needs here.
        self.solver.restart_with_step(self.step.h);
    }

    /// Counts time from the present when the stepper has no history (or has run long).
    fn rebase(&mut self) {
        let tau = self.t - self.origin;
        if tau == 0.0 {
            return;
        }
        if self.solver.is_fresh() {
            self.origin = self.t;
        } else if tau > REBASE_AFTER {
            self.solver.shift_time(tau);
            self.origin = self.t;
        }
    }

    fn error_here(&self, source: SolverError) -> SimError {
        SimError::at(&self.x, self.t, |t, z, v_z, p1, p2| SimError::Solver {
            source,
            t,
            z,
            v_z,
            p1,
            p2,
        })
    }

    /// Takes one step of the solver towards `t_limit` (never past it), cut at a friction
    /// switch if one lies inside, and keeps it as the last piece ([`Self::last_piece`]).
    /// Returns false when `t_limit` is already reached.
    pub fn step_piece(&mut self, t_limit: f64) -> Result<bool, SimError> {
        let scale = if t_limit.is_finite() { t_limit } else { self.t };
        // (also stops on a NaN limit)
        let room = t_limit - self.t > 4.0 * f64::EPSILON * scale.abs().max(1e-3);
        if !room {
            return Ok(false);
        }
        let n = self.solver.dim();
        let mut y = [0.0; crate::model::state::N_FULL];
        y[..n].copy_from_slice(&self.x.to_array()[..n]);
        let y = &y[..n];
        if self.friction == Friction::Stuck && self.event_value(self.t, y) > 0.0 {
            self.switch_friction(Friction::sliding_along(
                self.piston_force(self.t, self.x.p1, self.x.p2),
            ));
            self.solver.restart();
        }
        // A spool on the far side of its form's stop (reached at the very end of a step, or
        // by a control change) takes the form of its side before the step.
        if self.carries_spool() && self.stop.margin(&self.model.params, self.x.y) < 0.0 {
            let to = SpoolStop::of(&self.model.params, self.x.y);
            let from = self.stop;
            self.stop_switches.push(StopSwitch {
                t: self.t,
                from,
                to,
            });
            self.stop = to;
            self.solver.restart();
        }
        if self.parked.is_none() {
            if let Some(until) = self.approaching_rest() {
                self.park(until);
            }
        }
        self.rebase();
        if self.sleeve.deg().to_bits() != self.controls.sleeve_deg.to_bits() {
            self.sleeve = self.model.sleeve.at(self.controls.sleeve_deg);
        }
        let tau = self.t - self.origin;
        let limit = t_limit - self.origin;
        let sys = Rhs {
            model: &self.model,
            controls: self.controls,
            sleeve: &self.sleeve,
            friction: self.friction,
            stop: self.stop,
            rest: self.x,
            excitation: self.excitation,
            origin: self.origin,
        };
        if let Err(source) = self.solver.step(&sys, tau, y, limit, &mut self.step) {
            return Err(self.error_here(source));
        }
        let g0 = self.event_value(self.t, y);
        let t_tol = 1e-13 * tau.abs().max(1e-3);
        let origin = self.origin;
        let hit = events::locate_t(
            &self.step,
            g0,
            |tl, yy| self.event_value(origin + tl, yy),
            t_tol,
        );
        // The spool's end stops: located like the friction switches, so no step spans the
        // jump of the stop's damping force.
        let stop_hit = if self.carries_spool() {
            let p = &self.model.params;
            let stop = self.stop;
            let g0 = stop.margin(p, y[ix::Y]);
            events::locate(&self.step, g0, |yy| stop.margin(p, yy[ix::Y]), t_tol)
        } else {
            None
        };
        // A switch inside a step of the run's own tolerance is located again on finer steps:
        // where the piston decelerates slowly towards v_z = 0 (or the pressure force creeps
        // up to F_c) the switch's time is the crossing of a nearly flat function, and a
        // coarse step's polynomial puts it tens of µs off. The step is dropped (the state
        // stays where it was), a stepper at the locating tolerance takes over until it has
        // found the switch or passed the dropped step's end, then the run's own stepper goes
        // on from there. It costs a few steps per switch, not a finer tolerance everywhere.
        if (hit.is_some() || stop_hit.is_some())
            && self.parked.is_none()
            && self.park(self.origin + self.step.t1())
        {
            return self.step_piece(t_limit);
        }
        // The last piece's buffers are reused: this runs at every step.
        let mut piece = Piece {
            step: self.piece.take().map(|p| p.step).unwrap_or_default(),
            origin: self.origin,
            friction: self.friction,
            stop: self.stop,
            controls: self.controls,
            rest: self.x,
            switched_from: None,
        };
        match (hit, stop_hit) {
            // The stop first (a friction switch at the same instant follows from there).
            (_, Some(ts)) if hit.is_none_or(|tf| ts < tf) => {
                piece.step = self.step.truncated(ts);
                self.x = State::from_slice(&piece.step.y1(), &self.x);
                self.t = self.origin + ts;
                let to = self.stop.crossed(&self.model.params, self.x.y);
                self.switch_stop(to);
            }
            (Some(te), _) => {
                piece.step = self.step.truncated(te);
                self.x = State::from_slice(&piece.step.y1(), &self.x);
                self.t = self.origin + te;
                // Leaving a stick phase the piston slides along the force; a sliding piston
                // whose velocity reached zero sticks or reverses.
                let force = self.piston_force(self.t, self.x.p1, self.x.p2);
                let next = match self.friction {
                    Friction::Stuck => Friction::sliding_along(force),
                    _ => regime_under(&self.model.params, force),
                };
                self.x.v_z = 0.0;
                piece.switched_from = Some(self.friction);
                self.switch_friction(next);
                self.solver.restart();
            }
            _ => {
                piece.step.clone_from(&self.step);
                let mut y1 = [0.0; crate::model::state::N_FULL];
                self.step.y1_into(&mut y1[..n]);
                self.x = State::from_slice(&y1[..n], &self.x);
                let t1 = self.origin + self.step.t1();
                self.t = if t_limit.is_finite()
                    && (t_limit - t1).abs() <= 4.0 * f64::EPSILON * t_limit.abs()
                {
                    t_limit
                } else {
                    t1
                };
            }
        }
        if self.friction == Friction::Stuck {
            self.x.v_z = 0.0;
        }
        // The search ends at the switch, or past the end of the step that saw it.
        let found = hit.is_some() || stop_hit.is_some();
        if self
            .parked
            .as_ref()
            .is_some_and(|(_, until)| found || self.t >= *until)
        {
            self.unpark();
        }
        if let Some(last) = self.segments.last_mut() {
            last.t1 = self.t;
        }
        self.piece = Some(piece);
        if let Some(pieces) = self.progress.note(self.t) {
            return Err(SimError::NoProgress {
                pieces,
                t: self.t,
                z: self.x.z,
                v_z: self.x.v_z,
            });
        }
        if let Some(what) = self.bounds.violation(&self.x) {
            return Err(SimError::out_of_range(&self.x, self.t, what));
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_progress_guard_stops_pieces_that_do_not_advance() {
        let mut g = ProgressGuard::default();
        // a normal run: every piece advances
        for k in 0..100_000 {
            assert_eq!(g.note(f64::from(k) * 1e-6), None);
        }
        // a stick-slip switch: a few pieces at one instant, then time goes on
        for _ in 0..10 {
            assert_eq!(g.note(1.0), None);
        }
        assert_eq!(g.note(1.0 + 1e-6), None);
        // chattering: pieces without end at one instant
        let stuck = (0..2 * STALL_PIECES).find_map(|_| g.note(2.0));
        assert_eq!(stuck, Some(STALL_PIECES));
    }

    /// A piece's view hands out the sleeve at the piece's own angle: after an angle change
    /// the old piece is gone, and the next one comes with the new sleeve.
    #[test]
    fn a_piece_comes_with_the_sleeve_it_was_integrated_with() {
        use crate::model::geometry::Group;
        let p = Params::paper().unwrap();
        let mut sim = Simulation::at_rest(p, Target::T3, true, SimConfig::default()).unwrap();
        sim.apply(ControlChange::ReverseValves).unwrap();
        for deg in [0.0, 90.0, 37.5, 270.0] {
            sim.apply(ControlChange::SleeveDeg(deg)).unwrap();
            assert!(sim.last_piece().is_none());
            for _ in 0..5 {
                assert!(sim.step_piece(f64::INFINITY).unwrap());
                let v = sim.last_piece().unwrap();
                assert_eq!(v.sleeve.deg(), deg);
                let fresh = sim.model().sleeve.at(deg);
                for k in 0..=40 {
                    let z = 1e-3 * f64::from(k);
                    for g in [Group::Left, Group::Right] {
                        assert_eq!(v.sleeve.group_areas(g, z), fresh.group_areas(g, z));
                    }
                }
            }
        }
    }
}

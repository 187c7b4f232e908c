//! One instance of the FMU: its variables' values, its mode, and the run driver it steps.
//!
//! The instance drives a [`Runner`] exactly as `simulate` does (the one run driver of the
//! project): the piston starts at rest at `start_position` as a scenario's `[start]` does, an
//! input changed at a communication point is applied at that instant as a scenario's event
//! is, and the model's events (stick, slip, holes, the spool's stops) are found inside the
//! step by the runner. The runner never shortens a solver step to a communication point: it
//! serves the point from the step's dense output, so the FMU stepped at any communication
//! step takes the solver steps of `simulate` and gives its values.

use hydropos_core::limits;
use hydropos_core::model::controls::{ControlKind, Controls, CONTROL_SPECS};
use hydropos_core::model::geometry::Target;
use hydropos_core::model::Params;
use hydropos_core::run::{ModelEvent, Runner, Sink};
use hydropos_core::sim::{SimConfig, Simulation, Snapshot};

use crate::variables::{self, set_param, start_value, table, Causality, Kind, Value, Var};

/// Where an instance is in the FMI state machine (FMI 3.0, section 4.2.1, co-simulation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Instantiated,
    Initialization,
    Step,
    Terminated,
    /// A step or the initialisation failed: only getters, reset and free are allowed.
    Failed,
}

/// Takes the model's events of a step for the log.
#[derive(Default)]
struct Events(Vec<ModelEvent>);

impl Sink for Events {
    fn model_event(&mut self, e: &ModelEvent) {
        self.0.push(e.clone());
    }
}

/// An instance's values and its run: everything `fmi3GetFMUState` copies.
#[derive(Clone)]
pub struct Instance {
    /// The parameter set shipped in the FMU (`resources/params.toml`): the parameters' start
    /// values.
    base: Params,
    /// Each variable's value, by value reference (outputs: unused, read from the run).
    values: Vec<Value>,
    /// Whether the master set each input (one per row of [`CONTROL_SPECS`]); an input never
    /// set keeps the control that holds the piston at `start_position`.
    inputs_set: [bool; CONTROL_SPECS.len()],
    pub mode: Mode,
    /// The relative tolerance the master asked for at initialisation.
    tolerance: Option<f64>,
    runner: Option<Runner>,
    /// The state at rest before the run starts (outputs read in initialisation mode).
    preview: Option<Snapshot>,
}

impl Instance {
    /// A new instance with the shipped parameter set's values.
    pub fn new(base: Params) -> Self {
        let values = table()
            .iter()
            .map(|v| match start_value(v, &base) {
                Some(s) => s,
                None => match v.kind {
                    Kind::Int32 => Value::I(0),
                    Kind::Boolean => Value::B(false),
                    Kind::String => Value::S(String::new()),
                    Kind::Float64 => Value::F(0.0),
                },
            })
            .collect();
        Self {
            base,
            values,
            inputs_set: [false; CONTROL_SPECS.len()],
            mode: Mode::Instantiated,
            tolerance: None,
            runner: None,
            preview: None,
        }
    }

    /// Back to the state after instantiation.
    pub fn reset(&mut self) {
        *self = Self::new(self.base.clone());
    }

    pub fn enter_initialization(&mut self, tolerance: Option<f64>) -> Result<(), String> {
        if self.mode != Mode::Instantiated {
            return Err(format!(
                "fmi3EnterInitializationMode is not allowed in {:?} mode",
                self.mode
            ));
        }
        if let Some(t) = tolerance {
            limits::rtol(t)
                .map_err(|e| format!("the tolerance of fmi3EnterInitializationMode: {e}"))?;
        }
        self.tolerance = tolerance;
        self.mode = Mode::Initialization;
        Ok(())
    }

    /// The parameter set of the values set, validated with the command line's messages.
    pub fn params(&self) -> Result<Params, String> {
        let mut p = self.base.clone();
        for v in table()
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
        {
            set_param(v, &mut p, &self.values[v.vr as usize])?;
        }
        p.validate().map_err(|e| e.message)?;
        Ok(p)
    }

    fn start_target(&self) -> Result<Target, String> {
        let n = self.int_of(Var::StartPosition);
        u8::try_from(n)
            .ok()
            .and_then(Target::from_number)
            .ok_or_else(|| {
                format!("`start_position` = {n} is not a target: it must be 1, 2, 3 or 4")
            })
    }

    fn int_of(&self, var: Var) -> i32 {
        match table()
            .iter()
            .find(|v| v.var == var)
            .map(|v| &self.values[v.vr as usize])
        {
            Some(Value::I(i)) => *i,
            _ => 0,
        }
    }

    /// The controls the inputs give, over those that hold the piston at `start`.
    fn controls(&self, held: Controls) -> Controls {
        let mut c = held;
        for (k, spec) in CONTROL_SPECS.iter().enumerate() {
            if !self.inputs_set[k] {
                continue;
            }
            let Some(v) = table().iter().find(|v| v.var == Var::Input(k)) else {
                continue;
            };
            let x = match &self.values[v.vr as usize] {
                Value::B(b) => f64::from(u8::from(*b)),
                Value::F(f) => *f,
                _ => continue,
            };
            (spec.write)(&mut c, x);
        }
        c
    }

    /// Writes the controls into the inputs' values (what a getter of an input returns).
    fn show_controls(&mut self, c: &Controls) {
        for (k, spec) in CONTROL_SPECS.iter().enumerate() {
            if let Some(v) = table().iter().find(|v| v.var == Var::Input(k)) {
                let x = (spec.read)(c);
                self.values[v.vr as usize] = match spec.kind {
                    ControlKind::Switch => Value::B(x != 0.0),
                    ControlKind::AngleDeg => Value::F(x),
                };
            }
        }
    }

    /// The simulation at rest at the start position, with the damper as its input says.
    fn at_rest(&self) -> Result<(Simulation, Controls), String> {
        let params = self.params()?;
        let target = self.start_target()?;
        let mut config = SimConfig::default();
        if let Some(t) = self.tolerance {
            config.rtol = t;
        }
        let held = Controls::holding(target, false);
        let damper = self.controls(held).damper;
        let sim = Simulation::at_rest(params, target, damper, config)
            .map_err(|e| format!("the start at rest at target {target}: {e}"))?;
        let held = *sim.controls();
        Ok((sim, held))
    }

    /// Leaves initialisation: the run starts at rest, and the inputs set act at t = 0 (as a
    /// scenario's events at t = 0 do). Returns the events of the start for the log.
    pub fn exit_initialization(&mut self) -> Result<Vec<ModelEvent>, String> {
        if self.mode != Mode::Initialization {
            return Err(format!(
                "fmi3ExitInitializationMode is not allowed in {:?} mode",
                self.mode
            ));
        }
        let (sim, held) = self.at_rest().inspect_err(|_| self.mode = Mode::Failed)?;
        let mut runner = Runner::new(sim, None);
        let controls = self.controls(held);
        let mut events = Events::default();
        runner.operate(controls, &mut events).map_err(|e| {
            self.mode = Mode::Failed;
            format!("the inputs at t = 0: {e}")
        })?;
        self.show_controls(&controls);
        self.runner = Some(runner);
        self.preview = None;
        self.mode = Mode::Step;
        Ok(events.0)
    }

    /// One communication step from `t` to `t + h`: the inputs changed since the last step act
    /// from `t`. Returns the model's events inside the step.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Vec<ModelEvent>, String> {
        if self.mode != Mode::Step {
            return Err(format!("fmi3DoStep is not allowed in {:?} mode", self.mode));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "communicationStepSize = {h} s is not allowed: it must be a finite number > 0"
            ));
        }
        let Some(runner) = self.runner.as_ref() else {
            return Err("the instance has no run".into());
        };
        let now = runner.time();
        if !t.is_finite() || (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            return Err(format!(
                "currentCommunicationPoint = {t} s is not the time the FMU has reached, {now} s"
            ));
        }
        let held = *runner.controls();
        let controls = self.controls(held);
        let mut events = Events::default();
        let result = (|| {
            let runner = self.runner.as_mut().ok_or("the instance has no run")?;
            if controls != held {
                runner
                    .operate(controls, &mut events)
                    .map_err(|e| format!("the inputs at t = {t} s: {e}"))?;
            }
            let goal = t + h;
            let reached = runner
                .advance_to(goal, None, &mut events)
                .map_err(|e| format!("the step from t = {t} s to {goal} s failed: {e}"))?;
            if reached < goal - 1e-12 * goal.abs().max(1.0) {
                return Err(format!(
                    "the step from t = {t} s to {goal} s stopped at t = {reached} s"
                ));
            }
            Ok::<(), String>(())
        })();
        if let Err(e) = result {
            self.mode = Mode::Failed;
            return Err(e);
        }
        self.show_controls(&controls);
        Ok(events.0)
    }

    pub fn terminate(&mut self) {
        if let Some(r) = self.runner.as_mut() {
            r.finish(&mut Events::default());
        }
        self.mode = Mode::Terminated;
    }

    /// The time of the run \[s\].
    pub fn time(&self) -> f64 {
        self.runner.as_ref().map_or(0.0, Runner::time)
    }

    fn snapshot(&mut self) -> Result<Snapshot, String> {
        if let Some(r) = &self.runner {
            return Ok(r.snapshot());
        }
        if let Some(s) = self.preview {
            return Ok(s);
        }
        let (sim, _) = self.at_rest()?;
        let s = sim.snapshot();
        self.preview = Some(s);
        Ok(s)
    }

    /// The value of a variable now.
    pub fn get(&mut self, vr: u32, kind: Kind) -> Result<Value, String> {
        let v = variables::by_vr(vr).ok_or_else(|| unknown(vr))?;
        if v.kind != kind {
            return Err(wrong_kind(&v.name, v.kind, kind));
        }
        Ok(match v.var {
            Var::Time => Value::F(self.time()),
            Var::Signal(s) => Value::F(s.read(&self.snapshot()?.state)),
            Var::Friction => Value::I(i32::from(self.snapshot()?.friction.code())),
            _ => self.values[vr as usize].clone(),
        })
    }

    /// Sets a parameter (before the run starts) or an input.
    pub fn set(&mut self, vr: u32, value: Value) -> Result<(), String> {
        let v = variables::by_vr(vr).ok_or_else(|| unknown(vr))?;
        let kind = match value {
            Value::F(_) => Kind::Float64,
            Value::I(_) => Kind::Int32,
            Value::B(_) => Kind::Boolean,
            Value::S(_) => Kind::String,
        };
        if v.kind != kind {
            return Err(wrong_kind(&v.name, v.kind, kind));
        }
        match v.causality {
            Causality::Parameter => {
                if !matches!(self.mode, Mode::Instantiated | Mode::Initialization) {
                    return Err(format!(
                        "`{}` is a fixed parameter: it is set before the run starts (in \
                         instantiated or initialisation mode), not in {:?} mode",
                        v.name, self.mode
                    ));
                }
                self.preview = None;
            }
            Causality::Input => {
                if let (Var::Input(k), Value::F(x)) = (v.var, &value) {
                    if !x.is_finite() {
                        return Err(format!(
                            "`{}` = {x} deg is not allowed: it must be a finite angle",
                            CONTROL_SPECS[k].name
                        ));
                    }
                }
                if let Var::Input(k) = v.var {
                    self.inputs_set[k] = true;
                }
                if self.mode == Mode::Initialization || self.mode == Mode::Instantiated {
                    self.preview = None;
                }
            }
            Causality::Output | Causality::Independent => {
                return Err(format!(
                    "`{}` is an {}: it cannot be set",
                    v.name,
                    v.causality.name()
                ))
            }
        }
        self.values[vr as usize] = value;
        Ok(())
    }
}

fn unknown(vr: u32) -> String {
    format!(
        "value reference {vr} is not a variable of this FMU (0 to {})",
        table().len().saturating_sub(1)
    )
}

fn wrong_kind(name: &str, is: Kind, asked: Kind) -> String {
    format!(
        "`{name}` is a {} variable, not {}",
        is.element(),
        asked.element()
    )
}

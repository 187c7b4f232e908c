//! The FMU's variables, generated from the project's tables: the parameters from
//! [`PARAM_SPECS`] (and the non-scalar fields of [`Params`]), the inputs from
//! [`CONTROL_SPECS`], the outputs from [`SIGNALS`]. Nothing here lists a parameter or a signal
//! by hand: a row added to a table is a variable of the next FMU.

use std::sync::OnceLock;

use hydropos_core::model::controls::{ControlKind, CONTROL_SPECS};
use hydropos_core::model::params::{ParamId, ThrottleLaw, PARAM_SPECS};
use hydropos_core::model::Params;
use hydropos_core::signals::{SignalId, SIGNALS};

/// The FMI type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Float64,
    Int32,
    Boolean,
    String,
}

impl Kind {
    /// The element name in modelDescription.xml.
    pub fn element(self) -> &'static str {
        match self {
            Kind::Float64 => "Float64",
            Kind::Int32 => "Int32",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
        }
    }
}

/// The FMI causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Independent,
    Parameter,
    Input,
    Output,
}

impl Causality {
    pub fn name(self) -> &'static str {
        match self {
            Causality::Independent => "independent",
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// A target position's slot in [`Params::positions`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    P1,
    P2,
    P3,
    P4,
}

impl Slot {
    const ALL: [(Slot, &'static str); 4] = [
        (Slot::P1, "1"),
        (Slot::P2, "2"),
        (Slot::P4, "4"),
        (Slot::P3, "3"),
    ];
    fn get(self, p: &Params) -> f64 {
        match self {
            Slot::P1 => p.positions.p1,
            Slot::P2 => p.positions.p2,
            Slot::P3 => p.positions.p3,
            Slot::P4 => p.positions.p4,
        }
    }
    fn set(self, p: &mut Params, v: f64) {
        match self {
            Slot::P1 => p.positions.p1 = v,
            Slot::P2 => p.positions.p2 = v,
            Slot::P3 => p.positions.p3 = v,
            Slot::P4 => p.positions.p4 = v,
        }
    }
}

/// What a variable stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Var {
    /// The independent variable.
    Time,
    /// A scalar parameter (a row of [`PARAM_SPECS`]).
    Param(ParamId),
    /// `positions.N`.
    Position(Slot),
    ThrottleLaw,
    HolesBothSides,
    VariableC,
    /// The target the piston rests at when the run starts (a scenario's `[start] position`).
    StartPosition,
    /// A control (a row of [`CONTROL_SPECS`], by index).
    Input(usize),
    /// A simulated signal.
    Signal(SignalId),
    /// The piston's friction state.
    Friction,
}

/// One variable of the FMU.
#[derive(Debug, Clone)]
pub struct Variable {
    /// Its value reference: its index in [`table`].
    pub vr: u32,
    pub name: String,
    pub var: Var,
    pub kind: Kind,
    pub causality: Causality,
    /// FMI variability: fixed, discrete or continuous.
    pub variability: &'static str,
    /// Its SI unit (None: dimensionless or not a number).
    pub unit: Option<&'static str>,
    pub description: String,
}

/// The start position when the master sets none: the paper's experiment starts at target 3.
pub const DEFAULT_START_POSITION: i32 = 3;

/// A value of a variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    F(f64),
    I(i32),
    B(bool),
    S(String),
}

impl Value {
    /// As written in the XML's `start` attribute.
    pub fn start_text(&self) -> String {
        match self {
            // Rust's Display of f64 is the shortest text that reads back as the same number
            Value::F(v) => format!("{v}"),
            Value::I(v) => v.to_string(),
            Value::B(v) => v.to_string(),
            Value::S(v) => v.clone(),
        }
    }
}

fn unit_of(symbol: &'static str) -> Option<&'static str> {
    // "-" marks a dimensionless parameter in the table; FMI leaves the unit out for it
    (symbol != "-").then_some(symbol)
}

fn build() -> Vec<Variable> {
    let mut out: Vec<Variable> = Vec::new();
    let mut push = |name: String,
                    var: Var,
                    kind: Kind,
                    causality: Causality,
                    variability: &'static str,
                    unit: Option<&'static str>,
                    description: String| {
        let vr = out.len() as u32;
        out.push(Variable {
            vr,
            name,
            var,
            kind,
            causality,
            variability,
            unit,
            description,
        });
    };
    push(
        "time".into(),
        Var::Time,
        Kind::Float64,
        Causality::Independent,
        "continuous",
        Some("s"),
        "Simulated time.".into(),
    );
    for spec in PARAM_SPECS {
        let Some(id) = ParamId::from_name(spec.name) else {
            continue;
        };
        push(
            spec.name.into(),
            Var::Param(id),
            Kind::Float64,
            Causality::Parameter,
            "fixed",
            unit_of(spec.unit),
            spec.what.into(),
        );
    }
    for (slot, n) in Slot::ALL {
        push(
            format!("positions.{n}"),
            Var::Position(slot),
            Kind::Float64,
            Causality::Parameter,
            "fixed",
            Some("m"),
            format!("Target position {n} of the piston centre (1 < 2 < 4 < 3 along the stroke)."),
        );
    }
    push(
        "throttle_law".into(),
        Var::ThrottleLaw,
        Kind::String,
        Causality::Parameter,
        "fixed",
        None,
        "Law of the throttle valves (eq. 2.3): sqrt (Q = sqrt(dp)/R_th) or linear (Q = dp/R_1)."
            .into(),
    );
    push(
        "holes_both_sides".into(),
        Var::HolesBothSides,
        Kind::Boolean,
        Causality::Parameter,
        "fixed",
        None,
        "Travel holes on both sides of each target instead of the approach side only.".into(),
    );
    push(
        "variable_C".into(),
        Var::VariableC,
        Kind::Boolean,
        Causality::Parameter,
        "fixed",
        None,
        "Chamber capacitance varies with the piston position (C_i = V_i / E_c, eq. 2.7).".into(),
    );
    push(
        "start_position".into(),
        Var::StartPosition,
        Kind::Int32,
        Causality::Parameter,
        "fixed",
        None,
        "The target (1-4) the piston rests at when the run starts, in the hydraulic steady \
         state with that target's valve open and the sleeve at its detent (a scenario's \
         [start] position); inputs the master never sets keep those controls."
            .into(),
    );
    for (k, c) in CONTROL_SPECS.iter().enumerate() {
        let (kind, variability, unit) = match c.kind {
            ControlKind::Switch => (Kind::Boolean, "discrete", None),
            ControlKind::AngleDeg => (Kind::Float64, "discrete", Some("deg")),
        };
        push(
            c.name.into(),
            Var::Input(k),
            kind,
            Causality::Input,
            variability,
            unit,
            c.what.into(),
        );
    }
    for s in &SIGNALS {
        push(
            s.name.into(),
            Var::Signal(s.id),
            Kind::Float64,
            Causality::Output,
            "continuous",
            Some(s.si.symbol),
            format!("{} ({})", s.what, s.label),
        );
    }
    push(
        "friction".into(),
        Var::Friction,
        Kind::Int32,
        Causality::Output,
        "discrete",
        None,
        "Friction state of the piston (eq. 2.8): 0 stuck, 1 sliding towards +z (chamber 2), \
         -1 sliding towards -z (chamber 1)."
            .into(),
    );
    out
}

/// Every variable, in value-reference order.
pub fn table() -> &'static [Variable] {
    static TABLE: OnceLock<Vec<Variable>> = OnceLock::new();
    TABLE.get_or_init(build)
}

/// The variable of a value reference.
pub fn by_vr(vr: u32) -> Option<&'static Variable> {
    table().get(vr as usize)
}

/// The variable of a name.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    table().iter().find(|v| v.name == name)
}

/// The start value of a parameter or input in a parameter set (inputs: the controls that
/// hold the piston at the default start position; outputs and time: None).
pub fn start_value(v: &Variable, p: &Params) -> Option<Value> {
    use hydropos_core::model::controls::Controls;
    use hydropos_core::model::geometry::Target;
    Some(match v.var {
        Var::Time | Var::Signal(_) | Var::Friction => return None,
        Var::Param(id) => Value::F(p.get(id)),
        Var::Position(s) => Value::F(s.get(p)),
        Var::ThrottleLaw => Value::S(throttle_name(p.throttle_law).into()),
        Var::HolesBothSides => Value::B(p.holes_both_sides),
        Var::VariableC => Value::B(p.variable_C),
        Var::StartPosition => Value::I(DEFAULT_START_POSITION),
        Var::Input(k) => {
            let target = Target::from_number(DEFAULT_START_POSITION as u8)?;
            let c = Controls::holding(target, false);
            let x = (CONTROL_SPECS[k].read)(&c);
            match CONTROL_SPECS[k].kind {
                ControlKind::Switch => Value::B(x != 0.0),
                ControlKind::AngleDeg => Value::F(x),
            }
        }
    })
}

/// The throttle law's name in files (`throttle_law = "sqrt"`).
pub fn throttle_name(t: ThrottleLaw) -> &'static str {
    match t {
        ThrottleLaw::Sqrt => "sqrt",
        ThrottleLaw::Linear => "linear",
    }
}

/// Writes a parameter's value into a set (no checks: [`Params::validate`] follows). Returns
/// a message when the value is not one the parameter takes at all.
pub fn set_param(v: &Variable, p: &mut Params, value: &Value) -> Result<(), String> {
    match (v.var, value) {
        (Var::Param(id), Value::F(x)) => p.set_unchecked(id, *x),
        (Var::Position(s), Value::F(x)) => s.set(p, *x),
        (Var::ThrottleLaw, Value::S(s)) => {
            p.throttle_law = match s.as_str() {
                "sqrt" => ThrottleLaw::Sqrt,
                "linear" => ThrottleLaw::Linear,
                _ => {
                    return Err(format!(
                        "`throttle_law` = \"{s}\" is not allowed: it must be \"sqrt\" or \"linear\""
                    ))
                }
            }
        }
        (Var::HolesBothSides, Value::B(b)) => p.holes_both_sides = *b,
        (Var::VariableC, Value::B(b)) => p.variable_C = *b,
        _ => {}
    }
    Ok(())
}

/// A short hash of the variable table (names, types, causalities, value references): the
/// FMU's instantiation token, so that a library built from other sources than the
/// modelDescription.xml it is shipped with is refused at instantiation.
pub fn token() -> String {
    // FNV-1a, 64 bits: no dependency, stable across builds and platforms
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |s: &str| {
        for b in s.bytes().chain(std::iter::once(0)) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    eat(env!("CARGO_PKG_VERSION"));
    for v in table() {
        eat(&v.name);
        eat(v.kind.element());
        eat(v.causality.name());
        eat(v.variability);
        eat(&v.vr.to_string());
    }
    format!("{{hydropos-{h:016x}}}")
}

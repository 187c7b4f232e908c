//! The parameter set of the cylinder model, loaded from TOML and validated.
//!
//! Every field is in SI units and named after the paper's symbol (or, for the completed parts,
//! after `shared/model/params.json`). [`PARAM_SPECS`] holds the unit and the allowed range of
//! each scalar, so the file loader, `--set` and the UI validate the same way.

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::units::{self, Unit};

/// The paper's parameter set as shipped in `assets/params/paper.toml`.
pub const PAPER_TOML: &str = include_str!("../../../../assets/params/paper.toml");

/// What a scalar parameter may be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// Strictly greater than zero.
    Positive,
    /// Zero or greater.
    NonNegative,
    /// Inside the closed interval.
    Range(f64, f64),
    /// Inside (lo, hi].
    AboveUpTo(f64, f64),
}

impl Rule {
    pub fn allows(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Rule::Positive => v > 0.0,
                Rule::NonNegative => v >= 0.0,
                Rule::Range(lo, hi) => (lo..=hi).contains(&v),
                Rule::AboveUpTo(lo, hi) => v > lo && v <= hi,
            }
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rule::Positive => write!(f, "a finite number > 0"),
            Rule::NonNegative => write!(f, "a finite number >= 0"),
            Rule::Range(lo, hi) => write!(f, "a finite number in [{lo}, {hi}]"),
            Rule::AboveUpTo(lo, hi) => write!(f, "a finite number in ({lo}, {hi}]"),
        }
    }
}

/// Name, unit, allowed values and meaning of one scalar parameter.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    pub name: &'static str,
    pub unit: &'static str,
    pub rule: Rule,
    pub what: &'static str,
}

macro_rules! params {
    ($( $name:ident : $unit:literal, $rule:expr, $what:literal; )*) => {
        /// The complete parameter set (SI units). Field names follow the paper's symbols.
        #[allow(non_snake_case)]
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct Params {
            $( #[doc = $what] #[doc = concat!(" \\[", $unit, "\\]")] pub $name: f64, )*
            /// Law of the throttle valves (eq. 2.3).
            pub throttle_law: ThrottleLaw,
            /// Travel holes on both sides of each target instead of the approach side only.
            pub holes_both_sides: bool,
            /// Chamber capacitance varies with the piston position (C_i = V_i / E_c).
            pub variable_C: bool,
            /// Target positions of the piston centre \[m\].
            pub positions: Positions,
        }

        /// Every scalar parameter with unit, rule and meaning, in file order.
        pub const PARAM_SPECS: &[ParamSpec] = &[
            $( ParamSpec { name: stringify!($name), unit: $unit, rule: $rule, what: $what }, )*
        ];

        /// A scalar parameter by name: one variant per row of [`PARAM_SPECS`], in its order,
        /// so that the window's commands and panels name a parameter the compiler knows.
        #[allow(non_camel_case_types)]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum ParamId {
            $( #[doc = $what] $name, )*
        }

        impl ParamId {
            /// Every scalar parameter, in the table's order.
            pub const ALL: [ParamId; [$(ParamId::$name),*].len()] = [$(ParamId::$name),*];
        }

        impl Params {
            /// The value of a scalar parameter by name.
            pub fn scalar(&self, name: &str) -> Option<f64> {
                ParamId::from_name(name).map(|id| self.get(id))
            }
            fn scalar_mut(&mut self, name: &str) -> Option<&mut f64> {
                ParamId::from_name(name).map(|id| self.get_mut(id))
            }
            /// A scalar parameter's value (SI).
            pub fn get(&self, id: ParamId) -> f64 {
                match id { $( ParamId::$name => self.$name, )* }
            }
            /// Sets a scalar parameter without checking it: for a caller that sets several
            /// and then calls [`Params::validate`] once (the FMU's parameters, whose relations,
            /// like p_z < p0, hold only for the whole set).
            pub fn set_unchecked(&mut self, id: ParamId, v: f64) {
                *self.get_mut(id) = v;
            }
            fn get_mut(&mut self, id: ParamId) -> &mut f64 {
                match id { $( ParamId::$name => &mut self.$name, )* }
            }
        }
    };
}

params! {
    A: "m^2", Rule::Positive, "Piston area (eqs. 2.7, 2.8).";
    m: "kg", Rule::Positive, "Moving mass of piston and load, the paper's inertance I (eq. 2.8).";
    F_c: "N", Rule::NonNegative, "Coulomb friction force, the paper's SE_c (eq. 2.8).";
    p0: "Pa", Rule::Positive, "Supply pressure.";
    p_z: "Pa", Rule::NonNegative, "Tank pressure.";
    z0: "m", Rule::Positive, "Length of the paper's positioning move.";
    E_c: "Pa", Rule::Positive, "Bulk modulus of the oil (eq. 2.7).";
    C_min: "m^3/Pa", Rule::Positive, "Chamber capacitance at the smallest volume (eq. 2.7).";
    C_max: "m^3/Pa", Rule::Positive, "Chamber capacitance at the largest volume (eq. 2.7).";
    rho: "kg/m^3", Rule::Positive, "Oil density (eq. 2.1).";
    R_th: "Pa^0.5 s/m^3", Rule::Positive, "Throttle coefficient, Q = sqrt(dp)/R_th (eq. 2.3).";
    R_1: "Pa s/m^3", Rule::Positive, "Linear throttle resistance, used with throttle_law = \"linear\" (eq. 2.3).";
    I_l: "Pa s^2/m^3", Rule::Positive, "Inertance of each supply conduit (eq. 2.4).";
    C_l: "m^3/Pa", Rule::Positive, "Capacitance of each supply conduit (eq. 2.5).";
    R_l: "Pa s/m^3", Rule::NonNegative, "Resistance of each supply conduit (eq. 2.6).";
    mu: "-", Rule::AboveUpTo(0.0, 1.0), "Discharge coefficient of the slots and holes (eq. 2.1).";
    l: "m", Rule::Positive, "Circumferential length of a metering slot (eq. 2.2).";
    b: "m", Rule::Positive, "Axial width of a metering slot (eq. 2.2).";
    x0: "m", Rule::NonNegative, "Initial opening of the metering slots at the null (Fig. 3).";
    a: "m", Rule::Positive, "Land between the slot-1 and slot-2 openings (Fig. 3).";
    l_h: "m", Rule::NonNegative, "Circumferential length of a travel hole (0 disables it).";
    b_h: "m", Rule::NonNegative, "Axial width of a travel hole.";
    x_h: "m", Rule::NonNegative, "Distance from the target at which the travel hole is covered.";
    eta: "Pa s", Rule::Positive, "Dynamic viscosity of the oil (R_v, eq. 2.8).";
    D_bore: "m", Rule::Positive, "Bore diameter for the Couette friction term.";
    h_gap: "m", Rule::Positive, "Radial clearance between piston and sleeve.";
    R_v_extra: "N s/m", Rule::NonNegative, "Additional viscous friction (seals).";
    p_tr: "Pa", Rule::Positive, "Laminar transition of all square-root laws.";
    A_t: "m^2", Rule::Positive, "Damper spool area (eq. 3.2).";
    m_t: "kg", Rule::Positive, "Damper spool mass, the paper's I_t (eq. 3.2).";
    C_s: "m/N", Rule::Positive, "Damper spring compliance (eq. 3.4).";
    F_s0: "N", Rule::NonNegative, "Damper spring preload.";
    R_tv: "N s/m", Rule::NonNegative, "Spool viscous friction (eq. 3.2).";
    y_ov: "m", Rule::NonNegative, "Spool overlap: the bypass is shut for y < y_ov.";
    y_max: "m", Rule::Positive, "Spool stroke limit.";
    w_y: "m", Rule::NonNegative, "Bypass port width (R_ty).";
    mu_y: "-", Rule::AboveUpTo(0.0, 1.0), "Bypass discharge coefficient.";
    theta_jet: "deg", Rule::Range(0.0, 90.0), "Jet angle of the spool flow force (F_th).";
    R_td: "Pa s/m^3", Rule::Positive, "Damping passage in the spool (eq. 3.5).";
    C_a: "m^3/Pa", Rule::Positive, "Accumulator capacitance (eq. 3.5).";
    R_a: "Pa s/m^3", Rule::Positive, "Accumulator orifice plug to tank (eq. 3.5).";
    k_stop: "N/m", Rule::NonNegative, "Penalty stiffness of the spool end stops.";
    c_stop: "N s/m", Rule::NonNegative, "Penalty damping of the spool end stops.";
    p_sg: "Pa", Rule::Positive, "Smoothing of |p2 - p_a| and sign(p2 - p_a) in the check-valve bridge.";
}

/// Throttle law of eq. 2.3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ThrottleLaw {
    /// Q = sqrt(dp)/R_th, the form of eq. 2.3 (default).
    Sqrt,
    /// Q = dp/R_1, the printed resistance read literally.
    Linear,
}

/// Every scalar parameter, in the window's groups, with the unit it is shown in (a test holds
/// that each parameter is in exactly one group).
pub const PARAM_GROUPS: &[(&str, &[(ParamId, Unit)])] = &[
    (
        "Supply and throttles",
        &[
            (ParamId::p0, units::MPA),
            (ParamId::p_z, units::MPA),
            (ParamId::R_th, units::R_TH),
            (ParamId::R_1, units::R_L),
            (ParamId::p_tr, units::PA),
        ],
    ),
    (
        "Conduits",
        &[
            (ParamId::I_l, units::INERTANCE),
            (ParamId::C_l, units::CAPACITANCE),
            (ParamId::R_l, units::R_L),
        ],
    ),
    (
        "Chambers and oil",
        &[
            (ParamId::E_c, units::MPA),
            (ParamId::C_min, units::CAPACITANCE),
            (ParamId::C_max, units::CAPACITANCE),
            (ParamId::rho, units::KG_M3),
        ],
    ),
    (
        "Piston and friction",
        &[
            (ParamId::A, units::CM2),
            (ParamId::m, units::KG),
            (ParamId::F_c, units::N),
            (ParamId::z0, units::MM),
            (ParamId::eta, units::PA_S),
            (ParamId::D_bore, units::MM),
            (ParamId::h_gap, units::MM),
            (ParamId::R_v_extra, units::N_S_M),
        ],
    ),
    (
        "Slots and holes",
        &[
            (ParamId::mu, units::ONE),
            (ParamId::l, units::MM),
            (ParamId::b, units::MM),
            (ParamId::x0, units::MM),
            (ParamId::a, units::MM),
            (ParamId::l_h, units::MM),
            (ParamId::b_h, units::MM),
            (ParamId::x_h, units::MM),
        ],
    ),
    (
        "Damper",
        &[
            (ParamId::A_t, units::CM2),
            (ParamId::m_t, units::KG),
            (ParamId::C_s, units::M_N),
            (ParamId::F_s0, units::N),
            (ParamId::R_tv, units::N_S_M),
            (ParamId::y_ov, units::MM),
            (ParamId::y_max, units::MM),
            (ParamId::w_y, units::MM),
            (ParamId::mu_y, units::ONE),
            (ParamId::theta_jet, units::DEG),
            (ParamId::R_td, units::R_L),
            (ParamId::C_a, units::CAPACITANCE),
            (ParamId::R_a, units::R_L),
            (ParamId::k_stop, units::N_M),
            (ParamId::c_stop, units::N_S_M),
            (ParamId::p_sg, units::PA),
        ],
    ),
];

/// Target positions of the piston centre \[m\]; targets 1 and 2 form the left group (valve I),
/// 4 and 3 the right group (valve II).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Positions {
    #[serde(rename = "1")]
    pub p1: f64,
    #[serde(rename = "2")]
    pub p2: f64,
    #[serde(rename = "4")]
    pub p4: f64,
    #[serde(rename = "3")]
    pub p3: f64,
}

/// A parameter set that could not be loaded: where, which key, and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: {message}")]
pub struct ParamError {
    /// The file (and line) or the `--set` argument the bad value came from.
    pub origin: String,
    /// The key, when one is to blame.
    pub key: Option<String>,
    pub message: String,
}

impl Params {
    /// The paper's parameter set (the shipped `assets/params/paper.toml`).
    pub fn paper() -> Result<Self, ParamError> {
        Self::from_toml_str(PAPER_TOML, "assets/params/paper.toml", &[])
    }

    /// Loads and validates a parameter file, then applies `KEY=VALUE` overrides.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Self, ParamError> {
        let text = std::fs::read_to_string(path).map_err(|e| ParamError {
            origin: path.display().to_string(),
            key: None,
            message: format!("cannot read the parameter file: {e}"),
        })?;
        Self::from_toml_str(&text, &path.display().to_string(), overrides)
    }

    /// Parses TOML text (named `origin` in messages), applies overrides and validates.
    pub fn from_toml_str(
        text: &str,
        origin: &str,
        overrides: &[String],
    ) -> Result<Self, ParamError> {
        let mut table: toml::Table = toml::from_str(text).map_err(|e| ParamError {
            origin: at_span(text, origin, e.span()),
            key: None,
            message: one_line(e.message()),
        })?;
        for ov in overrides {
            apply_override(&mut table, ov)?;
        }
        let params: Params = match toml::Value::Table(table).try_into() {
            Ok(p) => p,
            Err(e) => return Err(type_error(text, origin, overrides, &e)),
        };
        params.validate().map_err(|mut err| {
            let key = err.key.clone().unwrap_or_default();
            // `positions` (their order) is to blame on `--set positions.2=…` too
            let blames = |o: &&String| {
                let k = o.split('=').next().unwrap_or_default().trim();
                k == key || k.starts_with(&format!("{key}.")) || key.starts_with(&format!("{k}."))
            };
            err.origin = match overrides.iter().rev().find(blames) {
                Some(o) => format!("--set {o}"),
                None => match line_of(text, &key) {
                    Some(n) => format!("{origin}, line {n}"),
                    None => origin.to_string(),
                },
            };
            err
        })?;
        Ok(params)
    }

    /// Sets one scalar parameter, refusing values its rule does not allow.
    pub fn set_scalar(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let spec = spec_of(name).ok_or_else(|| unknown_key(name, "set"))?;
        let mut trial = self.clone();
        if let Some(slot) = trial.scalar_mut(name) {
            *slot = value;
        }
        trial.validate().map_err(|mut e| {
            e.origin = format!("{name} = {value} {}", spec.unit);
            e
        })?;
        *self = trial;
        Ok(())
    }

    /// Checks every value against its rule and the relations between values.
    pub fn validate(&self) -> Result<(), ParamError> {
        for spec in PARAM_SPECS {
            let v = self.scalar(spec.name).unwrap_or(f64::NAN);
            if !spec.rule.allows(v) {
                return Err(bad(
                    spec.name,
                    format!(
                        "`{}` = {v} {} is not allowed: it must be {} ({})",
                        spec.name,
                        spec.unit,
                        spec.rule,
                        spec.what.trim_end_matches('.')
                    ),
                ));
            }
        }
        if self.p_z >= self.p0 {
            return Err(bad(
                "p_z",
                format!(
                    "`p_z` = {} Pa must be below the supply pressure p0 = {} Pa",
                    self.p_z, self.p0
                ),
            ));
        }
        if self.x0 >= self.b {
            return Err(bad(
                "x0",
                format!(
                    "`x0` = {} m must be smaller than the slot width b = {} m",
                    self.x0, self.b
                ),
            ));
        }
        if self.C_max < self.C_min {
            return Err(bad(
                "C_max",
                format!(
                    "`C_max` = {} m^3/Pa must be >= C_min = {} m^3/Pa",
                    self.C_max, self.C_min
                ),
            ));
        }
        if self.y_ov >= self.y_max {
            return Err(bad(
                "y_ov",
                format!(
                    "`y_ov` = {} m must be below the spool stroke y_max = {} m",
                    self.y_ov, self.y_max
                ),
            ));
        }
        let p = &self.positions;
        for (k, v) in [("1", p.p1), ("2", p.p2), ("4", p.p4), ("3", p.p3)] {
            if !v.is_finite() {
                return Err(bad(
                    &format!("positions.{k}"),
                    format!("`positions.{k}` = {v} m must be a finite number"),
                ));
            }
            // The targets span the stroke (the paper's is 40 mm); far beyond a metre the
            // chambers' volumes and the solver's scales lose their meaning.
            if v.abs() > MAX_POSITION {
                let v = if v.abs() < 1e6 {
                    format!("{v}")
                } else {
                    format!("{v:e}")
                };
                return Err(bad(
                    &format!("positions.{k}"),
                    format!(
                        "`positions.{k}` = {v} m is not allowed: a target must lie within \
                         [-{MAX_POSITION}, {MAX_POSITION}] m (the paper's stroke is 0 to 0.04 m)"
                    ),
                ));
            }
        }
        if !(p.p1 < p.p2 && p.p2 < p.p4 && p.p4 < p.p3) {
            return Err(bad("positions", format!(
                "positions must be ordered 1 < 2 < 4 < 3 along the stroke (left group 1, 2; right group 4, 3); got 1 = {}, 2 = {}, 4 = {}, 3 = {} m",
                p.p1, p.p2, p.p4, p.p3
            )));
        }
        Ok(())
    }

    /// Writes the set as TOML (for recordings and reports).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }
}

/// The largest |position| of a target [m].
const MAX_POSITION: f64 = 1.0;

/// `origin, line N` for an error at `span` of `text`, or `origin` alone.
fn at_span(text: &str, origin: &str, span: Option<std::ops::Range<usize>>) -> String {
    match span {
        Some(s) => format!(
            "{origin}, line {}",
            text[..s.start.min(text.len())].matches('\n').count() + 1
        ),
        None => origin.to_string(),
    }
}

/// A value of the wrong type (a string for a number, an unknown throttle law, a missing key):
/// blamed on the file's line when the file alone has it (read again with positions), else on
/// the first `--set` that brings it in.
fn type_error(text: &str, origin: &str, overrides: &[String], e: &toml::de::Error) -> ParamError {
    if let Err(fe) = toml::from_str::<Params>(text) {
        return ParamError {
            origin: at_span(text, origin, fe.span()),
            key: None,
            message: one_line(fe.message()),
        };
    }
    if let Ok(mut table) = toml::from_str::<toml::Table>(text) {
        for ov in overrides {
            if apply_override(&mut table, ov).is_err() {
                break;
            }
            if let Err(oe) = toml::Value::Table(table.clone()).try_into::<Params>() {
                return ParamError {
                    origin: format!("--set {ov}"),
                    key: ov.split('=').next().map(|k| k.trim().to_string()),
                    message: one_line(oe.message()),
                };
            }
        }
    }
    ParamError {
        origin: origin.to_string(),
        key: None,
        message: one_line(&e.to_string()),
    }
}

/// The spec of a scalar parameter by name.
pub fn spec_of(name: &str) -> Option<&'static ParamSpec> {
    ParamId::from_name(name).map(ParamId::spec)
}

impl ParamId {
    /// Its row of [`PARAM_SPECS`]: name, SI unit, rule, meaning.
    pub fn spec(self) -> &'static ParamSpec {
        &PARAM_SPECS[self as usize]
    }

    /// Its name (the paper's symbol, the TOML key, `--set`'s name).
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The parameter of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The unit it is shown in, from its group of [`PARAM_GROUPS`] (a test holds that every
    /// parameter is in one).
    pub fn display_unit(self) -> Option<Unit> {
        PARAM_GROUPS
            .iter()
            .flat_map(|(_, rows)| rows.iter())
            .find(|(id, _)| *id == self)
            .map(|(_, u)| *u)
    }
}

impl fmt::Display for ParamId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

fn bad(key: &str, message: String) -> ParamError {
    ParamError {
        origin: String::new(),
        key: Some(key.to_string()),
        message,
    }
}

fn unknown_key(name: &str, origin: &str) -> ParamError {
    let mut names: Vec<&str> = PARAM_SPECS.iter().map(|s| s.name).collect();
    names.extend([
        "throttle_law",
        "holes_both_sides",
        "variable_C",
        "positions.1",
        "positions.2",
        "positions.3",
        "positions.4",
    ]);
    ParamError {
        origin: origin.to_string(),
        key: Some(name.to_string()),
        message: format!(
            "unknown parameter `{name}`; known parameters: {}",
            names.join(", ")
        ),
    }
}

/// Applies one `KEY=VALUE` override to the raw table, typed like the value it replaces.
fn apply_override(table: &mut toml::Table, ov: &str) -> Result<(), ParamError> {
    let origin = format!("--set {ov}");
    let Some((key, raw)) = ov.split_once('=') else {
        return Err(ParamError {
            origin,
            key: None,
            message: "expected KEY=VALUE, e.g. --set F_c=50".into(),
        });
    };
    let (key, raw) = (key.trim(), raw.trim());
    let mut parts = key.split('.');
    let head = parts.next().unwrap_or_default();
    let slot = match (table.get_mut(head), parts.next()) {
        (Some(toml::Value::Table(sub)), Some(inner)) if parts.next().is_none() => {
            sub.get_mut(inner)
        }
        (Some(v), None) if !v.is_table() => Some(v),
        _ => None,
    };
    let Some(slot) = slot else {
        let mut e = unknown_key(key, &origin);
        e.origin = origin;
        return Err(e);
    };
    let unit = spec_of(key).map(|s| s.unit).unwrap_or("m");
    *slot = match slot {
        toml::Value::Boolean(_) => toml::Value::Boolean(raw.parse().map_err(|_| ParamError {
            origin: origin.clone(),
            key: Some(key.into()),
            message: format!("`{raw}` is not allowed for `{key}`: it takes true or false"),
        })?),
        toml::Value::String(_) => toml::Value::String(raw.trim_matches('"').to_string()),
        _ => toml::Value::Float(raw.parse::<f64>().map_err(|_| ParamError {
            origin: origin.clone(),
            key: Some(key.into()),
            message: format!("`{raw}` is not a number; `{key}` takes a number in {unit}"),
        })?),
    };
    Ok(())
}

/// The 1-based line on which `key = ...` stands, for messages.
pub(crate) fn line_of(text: &str, key: &str) -> Option<usize> {
    let key = key.rsplit('.').next().unwrap_or(key);
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}

/// A number for a message: plain when it reads well (0.3, 600), in e-notation when it is very
/// small or large (1e-300, 1e9), never a line of zeros.
pub fn show_number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// toml's messages span several lines with a source excerpt; keep them on one line.
pub(crate) fn one_line(msg: &str) -> String {
    msg.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('|') && *l != "^")
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_is_in_exactly_one_group_shown_in_its_si_dimension() {
        let listed: Vec<ParamId> = PARAM_GROUPS
            .iter()
            .flat_map(|(_, ps)| ps.iter().map(|(id, _)| *id))
            .collect();
        let mut sorted = listed.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), listed.len(), "a parameter listed twice");
        assert_eq!(sorted, ParamId::ALL.to_vec(), "every parameter in a group");
        for id in ParamId::ALL {
            assert_eq!(ParamId::from_name(id.name()), Some(id));
            assert_eq!(spec_of(id.name()).map(|s| s.name), Some(id.name()));
        }
    }

    #[test]
    fn paper_set_loads() {
        let p = Params::paper().expect("shipped parameters");
        assert_eq!(p.A, 0.00077);
        assert_eq!(p.positions.p3, 0.04);
        assert_eq!(p.throttle_law, ThrottleLaw::Sqrt);
    }

    #[test]
    fn type_errors_name_the_line_or_the_set_argument() {
        let text = PAPER_TOML.replace("F_c = 100.0", "F_c = \"heavy\"");
        let e = Params::from_toml_str(&text, "p.toml", &[]).unwrap_err();
        let line = line_of(&text, "F_c").unwrap();
        assert_eq!(e.origin, format!("p.toml, line {line}"), "{e}");
        let e = Params::from_toml_str(PAPER_TOML, "paper.toml", &["throttle_law=cubic".into()])
            .unwrap_err();
        assert_eq!(e.origin, "--set throttle_law=cubic", "{e}");
        assert!(
            e.message.contains("cubic") && e.message.contains("sqrt"),
            "{e}"
        );
        let e = Params::from_toml_str(PAPER_TOML, "paper.toml", &["positions.2=0.05".into()])
            .unwrap_err();
        assert_eq!(e.origin, "--set positions.2=0.05", "{e}");
    }

    #[test]
    fn override_is_typed() {
        let p = Params::from_toml_str(
            PAPER_TOML,
            "x",
            &["F_c=50".into(), "positions.2=0.011".into()],
        )
        .unwrap();
        assert_eq!(p.F_c, 50.0);
        assert_eq!(p.positions.p2, 0.011);
    }
}

//! Scenario files: a start position and a list of timed control events (TOML).
//!
//! ```toml
//! name = "Paper experiment: position 3 to 1"
//! duration = 0.3            # s
//! [start]
//! position = 3              # at rest in the hydraulic steady state at target 1..4
//! damper = false
//! [[events]]
//! t = 0.0                   # s
//! valve_1 = true
//! valve_2 = false
//! # sleeve_deg = 90.0       # optional, any angle
//! # damper = true           # optional
//! ```

pub mod moves;

use std::path::Path;

use serde::Deserialize;

use crate::model::controls::Controls;
use crate::model::geometry::Target;
use crate::model::params::{one_line, show_number};

/// The shortest run allowed [s]: one step of the grid the quality factors are evaluated on
/// ([`moves::FINE_DT`]); a shorter one has nothing to show or measure, and a duration like
/// 1e-300 s is a typing slip, not an experiment.
pub const MIN_DURATION: f64 = 1e-5;

/// The longest run allowed [s]: a little over a day of simulated time. Every simulated second
/// costs solver work (and output, if asked for); a day is longer than the window is left
/// running in a lecture, and a run that needs more is better split into scenarios.
pub const MAX_DURATION: f64 = 1e5;

/// Why a duration is refused, or None.
fn duration_problem(d: f64) -> Option<String> {
    if d.is_finite() && (MIN_DURATION..=MAX_DURATION).contains(&d) {
        return None;
    }
    Some(format!(
        "{} s is not allowed: it must lie in [{MIN_DURATION:e}, {MAX_DURATION:e}] s (from one step \
         of the 1e-5 s grid the quality factors are evaluated on, to a little over a day: longer \
         runs are better split into scenarios)",
        show_number(d)
    ))
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    /// Simulated duration [s].
    pub duration: f64,
    pub start: Target,
    pub damper: bool,
    /// Events sorted by time.
    pub events: Vec<Event>,
    /// The TOML text the scenario was read from (for reports and recordings).
    pub source: String,
}

/// Control changes at one instant; fields left out keep their value.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    /// Time [s].
    pub t: f64,
    pub valve_1: Option<bool>,
    pub valve_2: Option<bool>,
    /// Sleeve angle [deg].
    pub sleeve_deg: Option<f64>,
    pub damper: Option<bool>,
}

impl Event {
    /// The controls after this event.
    pub fn applied_to(&self, c: Controls) -> Controls {
        Controls {
            valve_1: self.valve_1.unwrap_or(c.valve_1),
            valve_2: self.valve_2.unwrap_or(c.valve_2),
            sleeve_deg: self.sleeve_deg.unwrap_or(c.sleeve_deg),
            damper: self.damper.unwrap_or(c.damper),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: String,
    #[serde(default)]
    description: Option<String>,
    duration: f64,
    start: RawStart,
    #[serde(default)]
    events: Vec<Event>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStart {
    position: i64,
    #[serde(default)]
    damper: bool,
}

/// A scenario that could not be loaded: where and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: {message}")]
pub struct ScenarioError {
    pub origin: String,
    pub message: String,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            origin: path.display().to_string(),
            message: format!("cannot read the scenario file: {e}"),
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses and validates scenario text; `origin` names it in messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let raw: RawScenario = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            ScenarioError {
                origin: match line {
                    Some(l) => format!("{origin}, line {l}"),
                    None => origin.to_string(),
                },
                message: one_line(e.message()),
            }
        })?;
        let _ = raw.description;
        let at_line = |needle: &dyn Fn(&str) -> bool| -> String {
            match text.lines().position(|l| needle(l.trim_start())) {
                Some(i) => format!("{origin}, line {}", i + 1),
                None => origin.to_string(),
            }
        };
        let err = |o: String, m: String| ScenarioError {
            origin: o,
            message: m,
        };
        if let Some(why) = duration_problem(raw.duration) {
            return Err(err(
                at_line(&|l| l.starts_with("duration")),
                format!("`duration` = {why}"),
            ));
        }
        let start = u8::try_from(raw.start.position)
            .ok()
            .and_then(Target::from_number)
            .ok_or_else(|| {
                err(
                    at_line(&|l| l.starts_with("position")),
                    format!(
                        "`start.position` = {} is not a target: it must be 1, 2, 3 or 4",
                        raw.start.position
                    ),
                )
            })?;
        let event_line = |k: usize| -> String {
            match text
                .lines()
                .enumerate()
                .filter(|(_, l)| l.trim_start().starts_with("[[events]]"))
                .nth(k)
            {
                Some((i, _)) => format!("{origin}, line {} (event {})", i + 1, k + 1),
                None => format!("{origin} (event {})", k + 1),
            }
        };
        for (k, e) in raw.events.iter().enumerate() {
            if !(e.t.is_finite() && (0.0..=raw.duration).contains(&e.t)) {
                return Err(err(
                    event_line(k),
                    format!(
                        "event time `t` = {} s is outside the run: it must lie in [0, duration = {}] s",
                        e.t, raw.duration
                    ),
                ));
            }
            if let Some(d) = e.sleeve_deg {
                if !d.is_finite() {
                    return Err(err(
                        event_line(k),
                        format!("`sleeve_deg` = {d} must be a finite angle in degrees"),
                    ));
                }
            }
        }
        let mut events = raw.events;
        events.sort_by(|a, b| a.t.total_cmp(&b.t));
        Ok(Scenario {
            name: raw.name,
            duration: raw.duration,
            start,
            damper: raw.start.damper,
            events,
            source: text.to_string(),
        })
    }

    /// The same scenario with another duration, validated again.
    pub fn with_duration(mut self, duration: f64, origin: &str) -> Result<Self, ScenarioError> {
        if let Some(why) = duration_problem(duration) {
            return Err(ScenarioError {
                origin: origin.into(),
                message: why,
            });
        }
        if let Some(e) = self.events.iter().find(|e| e.t > duration) {
            return Err(ScenarioError {
                origin: origin.into(),
                message: format!(
                    "--duration {duration} s ends the run before the event at t = {} s; allowed: at least {} s",
                    e.t, e.t
                ),
            });
        }
        self.duration = duration;
        Ok(self)
    }
}

/// The scenarios shipped with the program, by file name.
pub const BUILTIN: &[(&str, &str)] = &[
    (
        "paper_no_damper.toml",
        include_str!("../../assets/scenarios/paper_no_damper.toml"),
    ),
    (
        "paper_damper.toml",
        include_str!("../../assets/scenarios/paper_damper.toml"),
    ),
    (
        "reverse_1_to_3.toml",
        include_str!("../../assets/scenarios/reverse_1_to_3.toml"),
    ),
    (
        "move_3_to_2.toml",
        include_str!("../../assets/scenarios/move_3_to_2.toml"),
    ),
    (
        "two_moves.toml",
        include_str!("../../assets/scenarios/two_moves.toml"),
    ),
    (
        "tour_all_positions.toml",
        include_str!("../../assets/scenarios/tour_all_positions.toml"),
    ),
];

/// A shipped scenario by file name.
pub fn builtin(name: &str) -> Option<Scenario> {
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .and_then(|(n, text)| Scenario::from_toml_str(text, &format!("assets/scenarios/{n}")).ok())
}

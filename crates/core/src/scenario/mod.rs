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
//! # caption = "valve I opens: watch chamber 1 drain"   # optional: the caption line from t on
//! # pause = true            # optional: the window pauses here (batch runs ignore it)
//! # show_modes = true       # optional, with a pause: the window opens its Modes panel
//! # animate_mode = "p2"     # optional, with a pause: and animates the mode p2 rings in most
//! ```
//!
//! An event may carry only a caption and/or a pause (no control change): a guided lesson.

pub mod moves;

use std::path::Path;

use serde::Deserialize;

use crate::model::controls::Controls;
use crate::model::geometry::Target;
use crate::model::params::{one_line, show_number};

/// The shortest run allowed \[s\]: one step of the grid the quality factors are evaluated on
/// ([`moves::FINE_DT`]); a shorter one has nothing to show or measure, and a duration like
/// 1e-300 s is a typing slip, not an experiment.
pub const MIN_DURATION: f64 = 1e-5;

/// The longest run allowed \[s\]: a little over a day of simulated time. Every simulated second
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
    /// Simulated duration \[s\].
    pub duration: f64,
    pub start: Target,
    pub damper: bool,
    /// Events sorted by time.
    pub events: Vec<Event>,
    /// The lesson's captions and pauses, sorted by time (events that carry them).
    pub cues: Vec<Cue>,
    /// The TOML text the scenario was read from (for reports and recordings).
    pub source: String,
}

/// Control changes at one instant; fields left out keep their value.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    /// Time \[s\].
    pub t: f64,
    pub valve_1: Option<bool>,
    pub valve_2: Option<bool>,
    /// Sleeve angle \[deg\].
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

/// What a lesson says or does at an event's time: a caption for the caption line (it
/// replaces the caption derived from the model's events from `t` on) and/or a pause of the
/// window's playback.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Cue {
    /// Time \[s\].
    pub t: f64,
    pub caption: Option<String>,
    pub pause: bool,
    /// At the pause the window opens its Modes panel (issue 22).
    pub show_modes: bool,
    /// At the pause the window animates the oscillating mode in which this state (a symbol
    /// of `analysis::modes::naming::SYMBOLS`, "p2") or this family of states (of `FAMILIES`,
    /// "damper spool") takes the largest share.
    pub animate_mode: Option<String>,
}

/// The longest caption allowed \[characters\]: a caption is read from the back of a room, at
/// most two lines under the window's cutaway (a clip's overlay shows about 110 characters of
/// it at 1280 px and cuts the rest with "…").
pub const MAX_CAPTION_CHARS: usize = 160;

/// Why a caption is refused, or None.
fn caption_problem(c: &str) -> Option<String> {
    if c.trim().is_empty() {
        return Some("is empty: write the sentence to show, or leave `caption` out".into());
    }
    if c.chars().any(char::is_control) {
        return Some(
            "holds a line break or another control character: a caption is one line of text".into(),
        );
    }
    if let Some(b) = c.chars().find(|&ch| crate::text::is_bidi_control(ch)) {
        return Some(format!(
            "holds the bidirectional control U+{:04X}: it would reorder the caption (and the \
             line it is printed on); write the text in reading order",
            u32::from(b)
        ));
    }
    // in characters as a reader counts them: "é" written as e + a combining accent is one
    let n = crate::text::characters(c);
    (n > MAX_CAPTION_CHARS).then(|| {
        format!(
            "has {n} characters: at most {MAX_CAPTION_CHARS} are allowed (one caption line, read from the back of a room); split it over two events"
        )
    })
}

/// An event as written: the control changes and the lesson's cue.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEvent {
    t: f64,
    valve_1: Option<bool>,
    valve_2: Option<bool>,
    sleeve_deg: Option<f64>,
    damper: Option<bool>,
    caption: Option<String>,
    #[serde(default)]
    pause: bool,
    #[serde(default)]
    show_modes: bool,
    animate_mode: Option<String>,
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
    events: Vec<RawEvent>,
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
            if let Some(why) = e.caption.as_deref().and_then(caption_problem) {
                return Err(err(event_line(k), format!("`caption` {why}")));
            }
            if let Some(f) = &e.animate_mode {
                use crate::analysis::modes::naming::{FAMILIES, SYMBOLS};
                if !SYMBOLS.contains(&f.as_str()) && !FAMILIES.contains(&f.as_str()) {
                    let quoted = |v: &[&str]| {
                        v.iter()
                            .map(|f| format!("{f:?}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    };
                    return Err(err(
                        event_line(k),
                        format!(
                            "`animate_mode` = {f:?} is neither a state nor a family of modes: a state ({}) or a family ({})",
                            quoted(&SYMBOLS),
                            quoted(&FAMILIES)
                        ),
                    ));
                }
            }
            if (e.show_modes || e.animate_mode.is_some()) && !e.pause {
                return Err(err(
                    event_line(k),
                    "`show_modes` and `animate_mode` need `pause = true`: the Modes panel shows the paused instant".into(),
                ));
            }
        }
        // stable sorts: events at one instant keep their file order
        let mut cues: Vec<Cue> = raw
            .events
            .iter()
            .filter(|e| e.caption.is_some() || e.pause)
            .map(|e| Cue {
                t: e.t,
                caption: e.caption.as_ref().map(|c| c.trim().to_string()),
                pause: e.pause,
                show_modes: e.show_modes || e.animate_mode.is_some(),
                animate_mode: e.animate_mode.clone(),
            })
            .collect();
        cues.sort_by(|a, b| a.t.total_cmp(&b.t));
        let mut events: Vec<Event> = raw
            .events
            .iter()
            .map(|e| Event {
                t: e.t,
                valve_1: e.valve_1,
                valve_2: e.valve_2,
                sleeve_deg: e.sleeve_deg,
                damper: e.damper,
            })
            .collect();
        events.sort_by(|a, b| a.t.total_cmp(&b.t));
        Ok(Scenario {
            name: raw.name,
            duration: raw.duration,
            start,
            damper: raw.start.damper,
            events,
            cues,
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
        include_str!("../../../../assets/scenarios/paper_no_damper.toml"),
    ),
    (
        "paper_damper.toml",
        include_str!("../../../../assets/scenarios/paper_damper.toml"),
    ),
    (
        "reverse_1_to_3.toml",
        include_str!("../../../../assets/scenarios/reverse_1_to_3.toml"),
    ),
    (
        "move_3_to_2.toml",
        include_str!("../../../../assets/scenarios/move_3_to_2.toml"),
    ),
    (
        "two_moves.toml",
        include_str!("../../../../assets/scenarios/two_moves.toml"),
    ),
    (
        "tour_all_positions.toml",
        include_str!("../../../../assets/scenarios/tour_all_positions.toml"),
    ),
    (
        "lesson_paper.toml",
        include_str!("../../../../assets/scenarios/lesson_paper.toml"),
    ),
    (
        "lesson_ringing.toml",
        include_str!("../../../../assets/scenarios/lesson_ringing.toml"),
    ),
];

/// A shipped scenario by file name.
pub fn builtin(name: &str) -> Option<Scenario> {
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .and_then(|(n, text)| Scenario::from_toml_str(text, &format!("assets/scenarios/{n}")).ok())
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "name = \"l\"\nduration = 0.5\n[start]\nposition = 3\n";

    fn parse(events: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str(&format!("{HEAD}{events}"), "l.toml")
    }

    #[test]
    fn captions_and_pauses_become_cues_in_time_order() {
        let sc = parse(
            "[[events]]\nt = 0.2\ncaption = \"  watch the overshoot \"\npause = true\n\
             [[events]]\nt = 0.0\nvalve_1 = true\nvalve_2 = false\ncaption = \"go\"\n\
             [[events]]\nt = 0.1\npause = true\n",
        )
        .unwrap();
        let cues: Vec<(f64, Option<&str>, bool)> = sc
            .cues
            .iter()
            .map(|c| (c.t, c.caption.as_deref(), c.pause))
            .collect();
        assert_eq!(
            cues,
            [
                (0.0, Some("go"), false),
                (0.1, None, true),
                (0.2, Some("watch the overshoot"), true)
            ]
        );
        // every event stays a (possibly empty) control change, in time order
        assert_eq!(sc.events.len(), 3);
        assert_eq!(sc.events[0].valve_1, Some(true));
        let held = Controls::holding(Target::T3, false);
        assert_eq!(sc.events[1].applied_to(held), held);
    }

    #[test]
    fn a_scenario_without_cues_has_none() {
        let sc = parse("[[events]]\nt = 0.0\nvalve_1 = true\n").unwrap();
        assert!(sc.cues.is_empty());
    }

    #[test]
    fn bad_captions_and_pauses_are_refused_with_the_field_and_line() {
        let e = parse("[[events]]\nt = 0.1\ncaption = \"  \"\n").unwrap_err();
        assert_eq!(e.origin, "l.toml, line 5 (event 1)");
        assert!(e.message.contains("`caption` is empty"), "{}", e.message);
        let e =
            parse("[[events]]\nt = 0.1\n[[events]]\nt = 0.2\ncaption = \"a\\nb\"\n").unwrap_err();
        assert_eq!(e.origin, "l.toml, line 7 (event 2)");
        assert!(e.message.contains("one line"), "{}", e.message);
        let long = "x".repeat(MAX_CAPTION_CHARS + 1);
        let e = parse(&format!("[[events]]\nt = 0.1\ncaption = \"{long}\"\n")).unwrap_err();
        assert!(
            e.message.contains("161 characters") && e.message.contains("at most 160"),
            "{}",
            e.message
        );
        let e = parse("[[events]]\nt = 0.1\npause = \"yes\"\n").unwrap_err();
        assert_eq!(e.origin, "l.toml, line 7");
        assert!(e.message.contains("bool"), "{}", e.message);
        let e = parse("[[events]]\nt = 0.1\ncaption = 3\n").unwrap_err();
        assert!(e.message.contains("string"), "{}", e.message);
        let e = parse("[[events]]\nt = 0.1\ncation = \"typo\"\n").unwrap_err();
        assert!(
            e.message.contains("cation") && e.message.contains("caption"),
            "{}",
            e.message
        );
    }
}

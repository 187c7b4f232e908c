//! The caption line: each model event as a teaching sentence (one table, [`caption`]), and
//! the caption shown at a time, where a lesson's own captions ([`Cue`]) replace the derived
//! ones from their time on. The window's presentation mode and `render --overlay` both read
//! it, so a lecture and its clips say the same thing.

use crate::model::geometry::{detent_weight, land_length, openings_of, OpeningKind, Target};
use crate::model::piston::Friction;
use crate::model::Params;
use crate::scenario::Cue;

use super::events::{Detail, EventKind, ModelEvent};

/// Which valve drains a target's group: I the left group (targets 1, 2), II the right (3, 4).
fn valve_of(target: u8) -> &'static str {
    if target <= 2 {
        "I"
    } else {
        "II"
    }
}

/// "slot 1", "the travel hole", … of an opening kind.
fn opening_name(kind: OpeningKind) -> &'static str {
    match kind {
        OpeningKind::Slot1 => "slot 1",
        OpeningKind::Slot2 => "slot 2",
        OpeningKind::HoleLeft | OpeningKind::HoleRight => "the travel hole",
    }
}

/// The chamber an opening meets as the land's edge crosses it at `z` [m]: 1 or 2 (the side
/// whose exposure is nearer zero there).
fn chamber_at_edge(kind: OpeningKind, target: u8, z: f64, p: &Params) -> u8 {
    let l_p = land_length(p);
    let opening = Target::from_number(target)
        .map(|t| openings_of(t, p))
        .unwrap_or_default()
        .into_iter()
        .find(|o| o.kind == kind);
    match opening {
        Some(o) => {
            let to_1 = o.s1.min(z - 0.5 * l_p) - o.s0;
            let to_2 = o.s1 - o.s0.max(z + 0.5 * l_p);
            if to_1 >= to_2 {
                1
            } else {
                2
            }
        }
        None => match kind {
            OpeningKind::Slot1 | OpeningKind::HoleLeft => 1,
            OpeningKind::Slot2 | OpeningKind::HoleRight => 2,
        },
    }
}

/// "a, b and c".
fn list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [a] => a.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

/// The targets whose openings face the drain channels at a sleeve angle (fully, or in part
/// between the detents).
fn facing(sleeve_deg: f64) -> (Vec<u8>, bool) {
    let full: Vec<u8> = Target::ALL
        .iter()
        .filter(|t| detent_weight(**t, sleeve_deg) > 1.0 - 1e-9)
        .map(|t| t.number())
        .collect();
    if !full.is_empty() {
        return (full, true);
    }
    let part = Target::ALL
        .iter()
        .filter(|t| detent_weight(**t, sleeve_deg) > 0.0)
        .map(|t| t.number())
        .collect();
    (part, false)
}

fn targets_text(ts: &[u8]) -> String {
    let names: Vec<String> = ts.iter().map(|t| t.to_string()).collect();
    match names.len() {
        0 => "no target".into(),
        1 => format!("target {}", names[0]),
        _ => format!("targets {}", list(&names)),
    }
}

/// What a valve that opened drains, with the piston at `z` and the sleeve at `sleeve_deg`:
/// "chamber 1 drains through slot 1 and the travel hole of target 1".
fn valve_opened(valve: &str, z: f64, sleeve_deg: f64, p: &Params) -> String {
    let l_p = land_length(p);
    let group: Vec<Target> = Target::ALL
        .into_iter()
        .filter(|t| valve_of(t.number()) == valve && detent_weight(*t, sleeve_deg) > 0.0)
        .collect();
    let Some(&target) = group.first() else {
        return format!(
            "valve {valve} opened: at the sleeve's {sleeve_deg}° none of its openings faces a drain"
        );
    };
    let mut to = [Vec::new(), Vec::new()];
    for o in openings_of(target, p) {
        for (k, area) in [o.area_ch1(z, l_p), o.area_ch2(z, l_p)]
            .into_iter()
            .enumerate()
        {
            let name = opening_name(o.kind).to_string();
            if area > 0.0 && !to[k].contains(&name) {
                to[k].push(name);
            }
        }
    }
    let n = target.number();
    let drains = |k: usize| format!("chamber {} drains through {}", k + 1, list(&to[k]));
    match (to[0].is_empty(), to[1].is_empty()) {
        (false, true) => format!(
            "valve {valve} opened: {} of target {n}; p2 pushes the piston there",
            drains(0)
        ),
        (true, false) => format!(
            "valve {valve} opened: {} of target {n}; p1 pushes the piston there",
            drains(1)
        ),
        (false, false) => format!(
            "valve {valve} opened: both chambers drain through the slots of target {n}, which hold the piston there"
        ),
        (true, true) => format!(
            "valve {valve} opened: the land covers every opening of target {n}, nothing drains yet"
        ),
    }
}

/// "1.20 mm".
fn mm(x: f64) -> String {
    format!("{:.2} mm", (x * 1e3).abs())
}

/// The direction a friction regime slides in: +1, −1 or 0 (stuck).
fn sign(f: Friction) -> f64 {
    match f {
        Friction::SlidingPos => 1.0,
        Friction::SlidingNeg => -1.0,
        Friction::Stuck => 0.0,
    }
}

/// "short of target 1" or "past target 1" for a piston at `z` that was sliding in direction
/// `dir` towards (or away from) the target at `zt` [m].
fn short_or_past(z: f64, zt: f64, dir: f64, n: u8) -> String {
    if (zt - z) * dir > 0.0 {
        format!("{} short of target {n}", mm(z - zt))
    } else {
        format!("{} past target {n}", mm(z - zt))
    }
}

/// The teaching sentence of an event: the one table of the caption line. Events without
/// their numbers (read back from a file) fall back to their terse text.
pub fn caption(e: &ModelEvent, p: &Params) -> String {
    let d = e.detail;
    match (e.kind, d) {
        (EventKind::Valve1 | EventKind::Valve2, Detail::Switch { on, z, sleeve_deg }) => {
            let valve = if e.kind == EventKind::Valve1 {
                "I"
            } else {
                "II"
            };
            if on {
                valve_opened(valve, z, sleeve_deg, p)
            } else {
                let (ts, _) = facing(sleeve_deg);
                let mine: Vec<u8> = ts.into_iter().filter(|t| valve_of(*t) == valve).collect();
                format!(
                    "valve {valve} closed: the openings of {} are a dead end now",
                    targets_text(&mine)
                )
            }
        }
        (EventKind::Sleeve, Detail::Sleeve { deg, turning }) => {
            let (ts, full) = facing(deg);
            let faces = if full {
                format!("the openings of {} face the drains", targets_text(&ts))
            } else {
                format!(
                    "between the detents, the openings of {} face the drains in part",
                    targets_text(&ts)
                )
            };
            if turning {
                format!("the sleeve turns to {deg}°; there {faces}")
            } else {
                format!("the sleeve is at {deg}°: {faces}")
            }
        }
        (EventKind::Damper, Detail::Switch { on: true, .. }) => {
            "damper connected: its spool opens a bypass 2 → 1 when p2 peaks, and the accumulator takes up oil".into()
        }
        (EventKind::Damper, Detail::Switch { on: false, .. }) => {
            "damper isolated: only the slots and friction brake the piston".into()
        }
        (EventKind::MoveStart, Detail::MoveStart { from, to, z }) => {
            let from = from.map_or("no target".into(), |f| format!("target {f}"));
            let travel = Target::from_number(to).map(|t| mm(t.position(p) - z));
            match travel {
                Some(s) => format!("the move from {from} to target {to} begins: {s} to travel"),
                None => format!("the move from {from} to target {to} begins"),
            }
        }
        (EventKind::MoveEnd, Detail::MoveEnd(m)) => {
            let from = m.from.map_or("–".into(), |f| f.to_string());
            let f = m.factors;
            match m.settled_factors() {
                Some(f) => format!(
                    "move {from} → {} over: {:.1} % overshoot, settled in {:.0} ms, {:.2} mm from the target",
                    m.to, f.overshoot_pct, f.setting_time_ms, f.deviation_mm
                ),
                None => format!(
                    "move {from} → {} over: {}, {:.2} mm from the target",
                    m.to,
                    m.outcome.why_no_factors(),
                    f.deviation_mm
                ),
            }
        }
        (EventKind::Slip, Detail::Friction { to, .. }) => {
            let side = if sign(to) > 0.0 {
                "towards chamber 2 (+z)"
            } else {
                "towards chamber 1 (−z)"
            };
            format!("the piston breaks free: A·(p1 − p2) beats friction, it slides {side}")
        }
        (EventKind::Turn, Detail::Friction { from, z, target, .. }) => match target {
            Some((n, zt)) => format!(
                "the piston turns {}: its speed passes zero, the pressures push it back",
                short_or_past(z, zt, sign(from), n)
            ),
            None => "the piston turns: its speed passes zero, the pressures push it back".into(),
        },
        (EventKind::Stick, Detail::Friction { from, z, target, .. }) => match target {
            Some((n, zt)) => format!(
                "the piston sticks: friction holds it {}",
                short_or_past(z, zt, sign(from), n)
            ),
            None => "the piston sticks: friction holds it where it stopped".into(),
        },
        (
            EventKind::HoleCovered | EventKind::HoleUncovered,
            Detail::Opening {
                kind,
                target,
                z,
                valve_open,
            },
        ) => {
            let what = format!("{} of target {target}", opening_name(kind));
            let ch = chamber_at_edge(kind, target, z, p);
            let valve = valve_of(target);
            let hole = matches!(kind, OpeningKind::HoleLeft | OpeningKind::HoleRight);
            match (e.kind == EventKind::HoleCovered, valve_open) {
                (true, true) if hole => format!(
                    "the land covers {what}: only the slots drain chamber {ch} now, the piston brakes"
                ),
                (true, true) => {
                    format!("the land covers {what}: chamber {ch} stops draining through it")
                }
                (false, true) => format!(
                    "the land uncovers {what}: chamber {ch} drains through it (valve {valve} is open)"
                ),
                (true, false) => {
                    format!("the land covers {what} (valve {valve} is closed: a dead end)")
                }
                (false, false) => format!(
                    "the land uncovers {what} to chamber {ch}; valve {valve} is closed, nothing drains"
                ),
            }
        }
        (EventKind::BypassOpen, _) => {
            "the damper's bypass opens: chamber 2 feeds chamber 1, the force driving the piston falls".into()
        }
        (EventKind::BypassClosed, _) => {
            "the spool is back inside its overlap: the bypass is shut".into()
        }
        (EventKind::SpoolStop, Detail::SpoolStop { upper }) => {
            if upper {
                "the damper spool hits its upper end stop: the bypass is fully open".into()
            } else {
                "the damper spool is back on its lower end stop".into()
            }
        }
        _ => e.text.clone(),
    }
}

/// One caption of the caption line: from when, the sentence, and whether the lesson wrote it.
#[derive(Debug, Clone, PartialEq)]
pub struct Caption {
    /// From when it is shown \[s\].
    pub t: f64,
    pub text: String,
    /// Written by the scenario (a lesson's `caption`), not derived from an event.
    pub from_scenario: bool,
}

/// Times this close count as one instant \[s\]: the sampled grid's rounding (k·1e-4 s is not
/// always the decimal written in a scenario).
pub const SAME_INSTANT: f64 = 1e-9;

/// How long a caption holds against lesser news [s of simulated time]: 0.4 s at the default
/// 1/20×. Without it the sentence that matters (valve I opened, and where the oil goes) would
/// be replaced within microseconds by the piston's slip and the slots it uncovers.
pub const HOLD: f64 = 0.02;

/// How much an event matters to the story of a move: 3 what the operator did and the turns
/// of the move (a valve opened, the sleeve, the damper, the travel hole shut before the
/// target, the bypass opening, the overshoot's peak, the stick), 2 what follows from it (a
/// valve closed, a slot of the draining group, the move's summary, the spool's upper stop),
/// 1 the rest. A lesson's own caption outranks them all.
pub fn rank(e: &ModelEvent) -> u8 {
    match (e.kind, e.detail) {
        (EventKind::Valve1 | EventKind::Valve2, Detail::Switch { on, .. }) => {
            if on {
                3
            } else {
                2
            }
        }
        (EventKind::Sleeve | EventKind::Damper, _) => 3,
        (EventKind::Turn | EventKind::Stick | EventKind::BypassOpen, _) => 3,
        (
            EventKind::HoleCovered,
            Detail::Opening {
                kind: OpeningKind::HoleLeft | OpeningKind::HoleRight,
                valve_open: true,
                ..
            },
        ) => 3,
        (
            EventKind::HoleCovered | EventKind::HoleUncovered,
            Detail::Opening {
                valve_open: true, ..
            },
        ) => 2,
        (EventKind::MoveEnd, _) => 2,
        (EventKind::SpoolStop, Detail::SpoolStop { upper: true }) => 2,
        _ => 1,
    }
}

/// Whether event `i` is left out of the caption line: an event that matters more, or a
/// lesson's caption, came less than [`HOLD`] before it (or at its instant).
fn held_over(events: &[ModelEvent], cues: &[Cue], i: usize) -> bool {
    let e = &events[i];
    let r = rank(e);
    let recent = |t: f64| t <= e.t + SAME_INSTANT && t > e.t - HOLD;
    let by_event = events
        .iter()
        .take_while(|f| f.t <= e.t + SAME_INSTANT)
        .skip_while(|f| f.t <= e.t - HOLD)
        .any(|f| recent(f.t) && rank(f) > r);
    by_event || cues.iter().any(|c| c.caption.is_some() && recent(c.t))
}

/// The caption shown at `t` \[s\]: the latest of the lesson's captions and the events' (those
/// not held over by a weightier one, [`HOLD`]) at or before it; a lesson's caption wins at
/// its instant. `events` and `cues` are in time order.
pub fn caption_at(events: &[ModelEvent], cues: &[Cue], p: &Params, t: f64) -> Option<Caption> {
    let upto = events.partition_point(|e| e.t <= t + SAME_INSTANT);
    let ev = (0..upto)
        .rev()
        .find(|&i| !held_over(events, cues, i))
        .map(|i| &events[i]);
    let cue = cues
        .iter()
        .rev()
        .filter(|c| c.t <= t + SAME_INSTANT)
        .find_map(|c| c.caption.as_ref().map(|text| (c.t, text)));
    match (ev, cue) {
        (Some(e), Some((tc, _))) if e.t > tc + SAME_INSTANT => Some(derived(e, p)),
        (_, Some((tc, text))) => Some(Caption {
            t: tc,
            text: text.clone(),
            from_scenario: true,
        }),
        (Some(e), None) => Some(derived(e, p)),
        (None, None) => None,
    }
}

fn derived(e: &ModelEvent, p: &Params) -> Caption {
    Caption {
        t: e.t,
        text: caption(e, p),
        from_scenario: false,
    }
}

/// Every caption of a run in time order, each shown until the next (what `render --overlay`
/// draws): the same choice as [`caption_at`] at every instant.
pub fn all_captions(events: &[ModelEvent], cues: &[Cue], p: &Params) -> Vec<Caption> {
    let mut out: Vec<Caption> = (0..events.len())
        .filter(|&i| !held_over(events, cues, i))
        .map(|i| derived(&events[i], p))
        .collect();
    out.extend(cues.iter().filter_map(|c| {
        c.caption.as_ref().map(|text| Caption {
            t: c.t,
            text: text.clone(),
            from_scenario: true,
        })
    }));
    // stable: at one instant the events' captions come first, the lesson's last (it wins)
    out.sort_by(|a, b| {
        a.t.total_cmp(&b.t)
            .then(a.from_scenario.cmp(&b.from_scenario))
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(t: f64, kind: EventKind) -> ModelEvent {
        ModelEvent::new(t, kind, kind.name())
    }

    #[test]
    fn lists_read_as_english() {
        let s = |v: &[&str]| list(&v.iter().map(|x| x.to_string()).collect::<Vec<_>>());
        assert_eq!(s(&["slot 1"]), "slot 1");
        assert_eq!(
            s(&["slot 1", "the travel hole"]),
            "slot 1 and the travel hole"
        );
        assert_eq!(s(&["a", "b", "c"]), "a, b and c");
        assert_eq!(targets_text(&[2, 4]), "targets 2 and 4");
    }

    #[test]
    fn a_weightier_caption_or_a_lessons_holds_over_lesser_news() {
        let p = Params::paper().unwrap_or_else(|e| panic!("{e}"));
        let events = [
            ev(0.0, EventKind::Turn),
            ev(0.005, EventKind::Slip),
            ev(0.01, EventKind::Stick),
            ev(0.05, EventKind::Slip),
        ];
        let at = |cues: &[Cue], t: f64| caption_at(&events, cues, &p, t).map(|c| c.text);
        assert_eq!(
            at(&[], 0.007).as_deref(),
            Some("turn"),
            "the slip is held over"
        );
        assert_eq!(
            at(&[], 0.02).as_deref(),
            Some("stick"),
            "equal weight replaces"
        );
        assert_eq!(
            at(&[], 0.06).as_deref(),
            Some("slip"),
            "after HOLD it shows"
        );
        let cues = [Cue {
            t: 0.045,
            caption: Some("look".into()),
            pause: false,
            show_modes: false,
            animate_mode: None,
        }];
        assert_eq!(at(&cues, 0.06).as_deref(), Some("look"));
        assert_eq!(at(&cues, 0.045).as_deref(), Some("look"));
        assert_eq!(at(&cues, 0.044).as_deref(), Some("stick"));
        let all: Vec<f64> = all_captions(&events, &cues, &p)
            .iter()
            .map(|c| c.t)
            .collect();
        assert_eq!(all, [0.0, 0.01, 0.045]);
    }
}

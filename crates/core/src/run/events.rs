//! The model's events as a stream: what happened, when (located on the solver's dense output,
//! not sampled), in words.

use crate::model::controls::Controls;
use crate::model::damper::SpoolStop;
use crate::model::geometry::{Opening, OpeningKind};
use crate::model::piston::Friction;
use crate::model::state::{ix, N_FULL};
use crate::model::Params;
use crate::scenario::moves::Move;
use crate::sim::{FrictionSwitch, StepView, StopSwitch};
use crate::solver::events::locate;

/// What kind of thing happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum EventKind {
    #[serde(rename = "valve_1")]
    Valve1,
    #[serde(rename = "valve_2")]
    Valve2,
    #[serde(rename = "sleeve")]
    Sleeve,
    #[serde(rename = "damper")]
    Damper,
    #[serde(rename = "move_start")]
    MoveStart,
    #[serde(rename = "move_end")]
    MoveEnd,
    /// The stuck piston starts sliding.
    #[serde(rename = "slip")]
    Slip,
    /// The sliding piston's velocity passes zero and it slides on the other way (the peak of
    /// an overshoot).
    #[serde(rename = "turn")]
    Turn,
    /// The sliding piston stops and friction holds it.
    #[serde(rename = "stick")]
    Stick,
    /// A travel hole or metering slot is covered by the piston land.
    #[serde(rename = "hole_covered")]
    HoleCovered,
    #[serde(rename = "hole_uncovered")]
    HoleUncovered,
    /// The damper spool opens or closes the bypass between the chambers.
    #[serde(rename = "bypass_open")]
    BypassOpen,
    #[serde(rename = "bypass_closed")]
    BypassClosed,
    /// The damper spool reaches an end of its stroke.
    #[serde(rename = "spool_stop")]
    SpoolStop,
}

impl EventKind {
    pub const ALL: [EventKind; 14] = [
        EventKind::Valve1,
        EventKind::Valve2,
        EventKind::Sleeve,
        EventKind::Damper,
        EventKind::MoveStart,
        EventKind::MoveEnd,
        EventKind::Slip,
        EventKind::Turn,
        EventKind::Stick,
        EventKind::HoleCovered,
        EventKind::HoleUncovered,
        EventKind::BypassOpen,
        EventKind::BypassClosed,
        EventKind::SpoolStop,
    ];

    /// The name used in JSON and CSV (`valve_1`, `stick`, …).
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Valve1 => "valve_1",
            EventKind::Valve2 => "valve_2",
            EventKind::Sleeve => "sleeve",
            EventKind::Damper => "damper",
            EventKind::MoveStart => "move_start",
            EventKind::MoveEnd => "move_end",
            EventKind::Slip => "slip",
            EventKind::Turn => "turn",
            EventKind::Stick => "stick",
            EventKind::HoleCovered => "hole_covered",
            EventKind::HoleUncovered => "hole_uncovered",
            EventKind::BypassOpen => "bypass_open",
            EventKind::BypassClosed => "bypass_closed",
            EventKind::SpoolStop => "spool_stop",
        }
    }
}

/// What an event is about, in numbers: the teaching captions ([`super::captions`]) are
/// written from it. Not part of the JSON or CSV (those carry `text`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Detail {
    /// Nothing beyond the kind.
    #[default]
    None,
    /// A valve or the damper switched `on` (open / connected) with the piston at `z` \[m\]
    /// and the sleeve at `sleeve_deg`.
    Switch { on: bool, z: f64, sleeve_deg: f64 },
    /// The sleeve is at `deg` (`turning`: the operator starts a turn to it).
    Sleeve { deg: f64, turning: bool },
    /// A move to target `to` starts at `z` \[m\] (`from`: the target before, if any).
    MoveStart { from: Option<u8>, to: u8, z: f64 },
    /// A move ended with its factors.
    MoveEnd(Move),
    /// A friction switch at `z` \[m\]; `target`: the one commanded (number, position \[m\]).
    Friction {
        from: Friction,
        to: Friction,
        z: f64,
        target: Option<(u8, f64)>,
    },
    /// An opening crossed by the land's edge at `z` \[m\]; `valve_open`: its group's valve is
    /// open (it drains to tank), else it is a dead end.
    Opening {
        kind: OpeningKind,
        target: u8,
        z: f64,
        valve_open: bool,
    },
    /// The damper spool at an end stop (`upper`: y = y_max).
    SpoolStop { upper: bool },
}

/// One event of a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModelEvent {
    /// When \[s\].
    pub t: f64,
    pub kind: EventKind,
    /// What happened, in words (values in display units).
    pub text: String,
    /// The same in numbers, for the captions.
    #[serde(skip)]
    pub detail: Detail,
}

impl ModelEvent {
    pub fn new(t: f64, kind: EventKind, text: impl Into<String>) -> Self {
        Self {
            t,
            kind,
            text: text.into(),
            detail: Detail::None,
        }
    }

    /// The event with its numbers.
    pub fn with(mut self, detail: Detail) -> Self {
        self.detail = detail;
        self
    }
}

fn mm(z: f64) -> String {
    format!("{:.3} mm", z * 1e3)
}

/// The events of a change of the controls (valves, sleeve, damper), the piston at `z` \[m\].
pub fn control_events(
    t: f64,
    z: f64,
    before: &Controls,
    after: &Controls,
    out: &mut Vec<ModelEvent>,
) {
    let valve = |open: bool| if open { "opened" } else { "closed" };
    let switch = |on: bool| Detail::Switch {
        on,
        z,
        sleeve_deg: after.sleeve_deg,
    };
    if before.valve_1 != after.valve_1 {
        out.push(
            ModelEvent::new(
                t,
                EventKind::Valve1,
                format!("valve I {}", valve(after.valve_1)),
            )
            .with(switch(after.valve_1)),
        );
    }
    if before.valve_2 != after.valve_2 {
        out.push(
            ModelEvent::new(
                t,
                EventKind::Valve2,
                format!("valve II {}", valve(after.valve_2)),
            )
            .with(switch(after.valve_2)),
        );
    }
    if before.sleeve_deg != after.sleeve_deg {
        out.push(
            ModelEvent::new(
                t,
                EventKind::Sleeve,
                format!("sleeve turned to {}°", after.sleeve_deg),
            )
            .with(Detail::Sleeve {
                deg: after.sleeve_deg,
                turning: false,
            }),
        );
    }
    if before.damper != after.damper {
        out.push(
            ModelEvent::new(
                t,
                EventKind::Damper,
                if after.damper {
                    "damper connected"
                } else {
                    "damper isolated"
                },
            )
            .with(switch(after.damper)),
        );
    }
}

fn towards(f: Friction) -> &'static str {
    match f {
        Friction::SlidingPos => "towards chamber 2 (+z)",
        _ => "towards chamber 1 (−z)",
    }
}

/// The event of a friction switch located by the solver; `target` is the commanded one \[m\].
/// None when the regime did not change (a sliding piston that stops and at once slides on the
/// same way, which only rounding can produce).
pub fn friction_event(s: &FrictionSwitch, target: Option<(u8, f64)>) -> Option<ModelEvent> {
    if s.from == s.to {
        return None;
    }
    let detail = Detail::Friction {
        from: s.from,
        to: s.to,
        z: s.z,
        target,
    };
    Some(
        match (s.from, s.to) {
            (Friction::Stuck, to) => ModelEvent::new(
                s.t,
                EventKind::Slip,
                format!("piston slips {} at z = {}", towards(to), mm(s.z)),
            ),
            (_, Friction::Stuck) => {
                let short = match target {
                    Some((n, zt)) => format!(
                        ": friction holds it {} from target {n}",
                        mm((s.z - zt).abs())
                    ),
                    None => String::new(),
                };
                ModelEvent::new(
                    s.t,
                    EventKind::Stick,
                    format!("piston sticks at z = {}{short}", mm(s.z)),
                )
            }
            (_, to) => ModelEvent::new(
                s.t,
                EventKind::Turn,
                format!(
                    "piston turns at z = {} and slides back {}",
                    mm(s.z),
                    towards(to)
                ),
            ),
        }
        .with(detail),
    )
}

/// The event of the spool reaching an end stop, located by the simulation (which switches
/// the stop force's form there); None when it leaves one.
pub fn stop_event(s: &StopSwitch, y_max: f64) -> Option<ModelEvent> {
    let text = match s.to {
        SpoolStop::Low => "damper spool reaches its lower end stop (y = 0)".to_string(),
        SpoolStop::High => format!(
            "damper spool reaches its upper end stop (y = {})",
            mm(y_max)
        ),
        SpoolStop::Free => return None,
    };
    let upper = matches!(s.to, SpoolStop::High);
    Some(ModelEvent::new(s.t, EventKind::SpoolStop, text).with(Detail::SpoolStop { upper }))
}

/// A watched threshold of the state inside a piece: `g` changes sign when the event happens.
#[derive(Debug, Clone)]
enum Watch {
    /// An opening of the sleeve: g > 0 while the land leaves part of it open.
    Opening(Opening),
    /// Bypass opening: g = y − y_ov.
    Bypass,
}

/// Finds, inside each piece of trajectory, the crossings of the sleeve's openings and the
/// bypass edge (the spool's end stops are the simulation's own events: [`stop_event`]).
#[derive(Debug, Clone)]
pub struct PieceWatch {
    y_ov: f64,
}

fn opening_name(o: &Opening) -> String {
    let what = match o.kind {
        OpeningKind::Slot1 => "slot 1 (chamber 1 side)",
        OpeningKind::Slot2 => "slot 2 (chamber 2 side)",
        OpeningKind::HoleLeft => "travel hole (chamber 1 side)",
        OpeningKind::HoleRight => "travel hole (chamber 2 side)",
    };
    format!("{what} of target {}", o.target)
}

/// The terse event of the land's edge crossing an opening.
fn opening_event(o: &Opening, t: f64, z: f64, entering: bool) -> ModelEvent {
    if entering {
        ModelEvent::new(
            t,
            EventKind::HoleCovered,
            format!("{} covered by the land at z = {}", opening_name(o), mm(z)),
        )
    } else {
        ModelEvent::new(
            t,
            EventKind::HoleUncovered,
            format!("{} uncovered at z = {}", opening_name(o), mm(z)),
        )
    }
}

impl PieceWatch {
    pub fn new(p: &Params) -> Self {
        Self { y_ov: p.y_ov }
    }

    fn value(&self, w: &Watch, y: &[f64], land_length: f64) -> f64 {
        match w {
            Watch::Opening(o) => o.exposure(y[ix::Z], land_length),
            Watch::Bypass => y[ix::Y] - self.y_ov,
        }
    }

    /// The events inside `view`, in time order, appended to `out`.
    pub fn detect(&self, view: &StepView, out: &mut Vec<ModelEvent>) {
        // Runs for every piece: nothing allocated unless an event is found.
        let step = view.local_step();
        let n = step.n().min(N_FULL);
        let l_p = view.sleeve.land_length();
        // only openings that face the drain channels at this sleeve angle matter
        let openings = view.sleeve.openings().map(|o| Watch::Opening(*o));
        let bypass = (view.controls.damper && n > ix::Y).then_some(Watch::Bypass);
        let first = out.len();
        let mut y1 = [0.0; N_FULL];
        let y1 = &mut y1[..n];
        step.y1_into(y1);
        let t_tol = 1e-13 * step.t1().abs().max(1e-3);
        // How far z can get from its start within the step: an opening's exposure changes
        // by at most as much as z does (its slopes are 0 and ±1), so only an opening closer
        // to its edge than this can cross and come back between the step's ends.
        let z_reach = step.reach(ix::Z);
        for w in openings.chain(bypass) {
            let w = &w;
            let g0 = self.value(w, &step.y0, l_p);
            let g1 = self.value(w, y1, l_p);
            // A quick look at the ends first: most watches do not cross in most steps.
            let maybe =
                (g0 > 0.0) != (g1 > 0.0) || matches!(w, Watch::Opening(_)) && g0.abs() <= z_reach;
            if !maybe {
                continue;
            }
            let Some(tl) = locate(step, g0, |yy| self.value(w, yy, l_p), t_tol) else {
                continue;
            };
            let t = view.origin() + tl;
            let z = view.state_at(t).z;
            let entering = g0 > 0.0; // g falls through zero
            let ev = match w {
                Watch::Opening(o) => {
                    let n = o.target.number();
                    let valve_open = if n <= 2 {
                        view.controls.valve_1
                    } else {
                        view.controls.valve_2
                    };
                    let detail = Detail::Opening {
                        kind: o.kind,
                        target: n,
                        z,
                        valve_open,
                    };
                    opening_event(o, t, z, entering).with(detail)
                }
                Watch::Bypass if !entering => ModelEvent::new(
                    t,
                    EventKind::BypassOpen,
                    "damper bypass opens: the spool passes its overlap, chamber 2 feeds chamber 1",
                ),
                Watch::Bypass => ModelEvent::new(
                    t,
                    EventKind::BypassClosed,
                    "damper bypass closes: the spool is back inside its overlap",
                ),
            };
            out.push(ev);
        }
        out[first..].sort_by(|a, b| a.t.total_cmp(&b.t));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_have_the_names_of_the_json() {
        for k in EventKind::ALL {
            let j = serde_json::to_string(&k).unwrap_or_default();
            assert_eq!(j, format!("\"{}\"", k.name()));
        }
    }

    #[test]
    fn an_opening_is_exposed_until_the_land_covers_it() {
        let p = Params::paper().unwrap_or_else(|e| panic!("{e}"));
        let s = crate::model::geometry::Sleeve::new(&p);
        let l_p = s.land_length;
        for o in &s.openings {
            // far left of the opening the land leaves its chamber-2 side open, far right
            // its chamber-1 side; centred on it, a land longer than the opening covers it
            let mid = 0.5 * (o.s0 + o.s1);
            assert!(o.exposure(mid - l_p, l_p) > 0.0);
            assert!(o.exposure(mid + l_p, l_p) > 0.0);
            assert!(o.exposure(mid, l_p) <= 0.0, "{o:?}");
        }
    }
}

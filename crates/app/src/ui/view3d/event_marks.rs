//! The model's events on the drawing (issue 25, item 4): each event marks its part for a
//! moment — a ring round the piston where it sticks, slips or turns back, round the opening a
//! land covers or uncovers, round the damper spool at the bypass or its stop, round a valve
//! that switches — with a few words beside it, in the colour of the event's ticks on the plots
//! and the timeline. Shown with labels on or off, in normal and presentation mode alike.
//!
//! "A moment" is [`SHOWN_WALL_S`] of wall time at the playing speed; paused, the same span of
//! simulated time before the cursor, so that a pause on an event shows its mark.

use eframe::egui::{self, Align2, FontId, Pos2, Rect, Stroke};

use hydropos_core::model::geometry::OpeningKind;
use hydropos_core::run::events::Detail;
use hydropos_core::run::{EventKind, ModelEvent};
use hydropos_core::sim::Snapshot;
use hydropos_palette::ui as colors;
use hydropos_scene::labels::{self, Label};
use hydropos_scene::{Camera, SceneMeshes};

use crate::ui::timeline::event_color;

/// How long a mark stays, in wall time at the playing speed \[s\].
pub const SHOWN_WALL_S: f64 = 1.5;
/// The most marks shown at once (the newest): a burst of events stays readable.
const MOST: usize = 3;

/// One mark as drawn (for tests and tools).
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// The event's time \[s\].
    pub t: f64,
    pub kind: EventKind,
    pub words: String,
    /// The marked part on the screen, and the ring round it.
    pub at: Pos2,
    pub ring: Rect,
    /// The box of the words (none when the view has no free place for them).
    pub caption: Option<Rect>,
}

fn marks_id() -> egui::Id {
    egui::Id::unique("hydropos.event_marks")
}

/// What the last frame marked.
pub fn marks(ctx: &egui::Context) -> Vec<Mark> {
    ctx.data(|d| d.get_temp::<Vec<Mark>>(marks_id()))
        .unwrap_or_default()
}

/// The events to mark at time `t` \[s\]: the newest three in `(t − span, t]`, oldest first.
pub fn due<'a>(events: &[&'a ModelEvent], t: f64, span: f64) -> Vec<&'a ModelEvent> {
    let mut due: Vec<&ModelEvent> = events
        .iter()
        .copied()
        .filter(|e| e.t <= t && e.t > t - span)
        .collect();
    let skip = due.len().saturating_sub(MOST);
    due.drain(..skip);
    due
}

/// The event in a few words.
pub fn words(e: &ModelEvent) -> String {
    let switched = |name: &str, opens: &str, closes: &str| match e.detail {
        Detail::Switch { on, .. } => format!("{name} {}", if on { opens } else { closes }),
        _ => format!("{name} switched"),
    };
    match e.kind {
        EventKind::Valve1 => switched("valve I", "opens", "closes"),
        EventKind::Valve2 => switched("valve II", "opens", "closes"),
        EventKind::Damper => switched("damper", "connected", "disconnected"),
        EventKind::Sleeve => match e.detail {
            Detail::Sleeve { deg, turning: true } => format!("sleeve turns to {deg:.0}°"),
            Detail::Sleeve { deg, .. } => format!("sleeve at {deg:.0}°"),
            _ => "sleeve turns".into(),
        },
        EventKind::MoveStart => match e.detail {
            Detail::MoveStart { to, .. } => format!("move to target {to} starts"),
            _ => "move starts".into(),
        },
        EventKind::MoveEnd => "move ends".into(),
        EventKind::Slip => "piston slips".into(),
        EventKind::Turn => "piston turns back".into(),
        EventKind::Stick => "piston sticks".into(),
        EventKind::HoleCovered | EventKind::HoleUncovered => {
            let what = match e.detail {
                Detail::Opening {
                    kind: OpeningKind::Slot1 | OpeningKind::Slot2,
                    ..
                } => "slot",
                _ => "hole",
            };
            let done = if e.kind == EventKind::HoleCovered {
                "covered"
            } else {
                "uncovered"
            };
            format!("{what} {done}")
        }
        EventKind::BypassOpen => "bypass opens".into(),
        EventKind::BypassClosed => "bypass closes".into(),
        EventKind::SpoolStop => "spool at its stop".into(),
    }
}

/// Where the event's part is now \[m\], in the scene's coordinates.
fn anchor(e: &ModelEvent, scene: &SceneMeshes, s: &Snapshot) -> [f64; 3] {
    let l = &scene.layout;
    let part = match e.kind {
        EventKind::Valve1 => Label::Valve1,
        EventKind::Valve2 => Label::Valve2,
        EventKind::Sleeve => Label::Sleeve,
        EventKind::Damper
        | EventKind::BypassOpen
        | EventKind::BypassClosed
        | EventKind::SpoolStop => Label::Spool,
        EventKind::MoveStart
        | EventKind::MoveEnd
        | EventKind::Slip
        | EventKind::Turn
        | EventKind::Stick => Label::Piston,
        EventKind::HoleCovered | EventKind::HoleUncovered => {
            if let Detail::Opening { kind, target, .. } = e.detail {
                if let Some(p) = labels::opening_anchor(l, kind, target, s) {
                    return p;
                }
            }
            Label::TravelHole
        }
    };
    labels::anchor(part, l, s)
}

/// Draws the marks of `events` due at `t` over the view `rect` (`span`: the simulated time a
/// mark stays), keeping the words inside the view and off `avoid` (the keys) and each other.
#[allow(clippy::too_many_arguments)]
pub fn marks_ui(
    ctx: &egui::Context,
    painter: &egui::Painter,
    rect: Rect,
    scene: &SceneMeshes,
    camera: &Camera,
    s: &Snapshot,
    events: &[&ModelEvent],
    span: f64,
    avoid: &[Rect],
) {
    let view = [rect.width() as f64, rect.height() as f64];
    let size = (rect.height() / 30.0).clamp(15.0, 26.0);
    let font = FontId::proportional(size);
    let mut out: Vec<Mark> = Vec::new();
    for e in due(events, s.t, span) {
        let Some(q) = labels::project(camera, view, anchor(e, scene, s)) else {
            continue;
        };
        let at = rect.min + egui::vec2(q[0] as f32, q[1] as f32);
        if !rect.contains(at) {
            continue;
        }
        // fades as it ages, never below a third
        let age = ((s.t - e.t) / span.max(1e-12)).clamp(0.0, 1.0) as f32;
        let c = event_color(e.kind).gamma_multiply(1.0 - 0.66 * age);
        let r = size * 1.1;
        painter.circle_stroke(at, r, Stroke::new(3.0, c));
        let text = words(e);
        let galley = painter.layout_no_wrap(text.clone(), font.clone(), colors::LABEL_TEXT);
        let b = place(
            at,
            r,
            galley.size() + egui::vec2(12.0, 6.0),
            rect,
            avoid,
            &out,
        );
        // no room for the words: the ring alone (the plots' tick and the event list say it)
        if let Some(b) = b {
            painter.line_segment(
                [at + (b.center() - at).normalized() * r, b.center()],
                Stroke::new(2.0, c),
            );
            painter.rect_filled(b, 4.0, colors::LABEL_BACKGROUND);
            painter.rect_stroke(b, 4.0, Stroke::new(2.0, c), egui::StrokeKind::Inside);
            painter.galley(b.min + egui::vec2(6.0, 3.0), galley, colors::LABEL_TEXT);
        }
        out.push(Mark {
            t: e.t,
            kind: e.kind,
            words: text,
            at,
            ring: Rect::from_center_size(at, egui::Vec2::splat(2.0 * r + 4.0)),
            caption: b,
        });
    }
    ctx.data_mut(|d| d.insert_temp(marks_id(), out));
}

/// The words' box beside the ring: up and to the right first, then the other corners, then
/// stepped away from the ring, the first place inside the view that covers nothing in
/// `avoid` (the keys, the labels' boxes, gauge, note and marks) and no earlier mark's words;
/// none if there is no such place.
fn place(
    at: Pos2,
    r: f32,
    size: egui::Vec2,
    view: Rect,
    avoid: &[Rect],
    placed: &[Mark],
) -> Option<Rect> {
    let gap = r + 6.0;
    let corners = [
        (Align2::LEFT_BOTTOM, egui::vec2(gap, -gap)),
        (Align2::RIGHT_BOTTOM, egui::vec2(-gap, -gap)),
        (Align2::LEFT_TOP, egui::vec2(gap, gap)),
        (Align2::RIGHT_TOP, egui::vec2(-gap, gap)),
    ];
    let fits = |b: &Rect| {
        view.shrink(2.0).contains_rect(*b)
            && !avoid.iter().any(|a| a.intersects(*b))
            && !placed
                .iter()
                .filter_map(|m| m.caption)
                .any(|c| c.expand(2.0).intersects(*b))
    };
    (0..12).find_map(|step| {
        corners.into_iter().find_map(|(align, off)| {
            let away = egui::vec2(0.0, step as f32 * (size.y + 4.0));
            let sign = if off.y < 0.0 { -1.0 } else { 1.0 };
            Some(align.anchor_size(at + off + sign * away, size)).filter(|b| fits(b))
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(t: f64, kind: EventKind) -> ModelEvent {
        ModelEvent::new(t, kind, "")
    }

    /// The marks due are the newest three of the span before `t`; none after the span.
    #[test]
    fn the_newest_events_of_the_span_are_marked() {
        let all: Vec<ModelEvent> = (0..6)
            .map(|k| ev(f64::from(k) * 0.01, EventKind::Turn))
            .collect();
        let refs: Vec<&ModelEvent> = all.iter().collect();
        let d = due(&refs, 0.05, 0.1);
        assert_eq!(
            d.iter().map(|e| e.t).collect::<Vec<_>>(),
            vec![0.03, 0.04, 0.05]
        );
        assert!(due(&refs, 0.2, 0.1).is_empty());
        assert_eq!(due(&refs, 0.025, 0.01).len(), 1);
    }

    /// Each kind has its few words.
    #[test]
    fn every_event_has_words() {
        for k in EventKind::ALL {
            assert!(!words(&ev(0.0, k)).is_empty(), "{k:?}");
        }
        let open = ev(0.0, EventKind::Valve1).with(Detail::Switch {
            on: true,
            z: 0.0,
            sleeve_deg: 0.0,
        });
        assert_eq!(words(&open), "valve I opens");
    }

    /// No place free of the keys: no words (the ring alone), never words over a key.
    #[test]
    fn no_room_means_no_words() {
        let view = Rect::from_min_size(Pos2::ZERO, egui::vec2(200.0, 100.0));
        let key = view.shrink(20.0);
        let b = place(
            view.center(),
            10.0,
            egui::vec2(150.0, 60.0),
            view,
            &[key],
            &[],
        );
        assert_eq!(b, None);
    }

    /// The words keep inside the view and off the keys and each other.
    #[test]
    fn the_words_keep_clear() {
        let view = Rect::from_min_size(Pos2::ZERO, egui::vec2(400.0, 300.0));
        let key = Rect::from_min_size(egui::pos2(330.0, 0.0), egui::vec2(70.0, 300.0));
        let size = egui::vec2(120.0, 24.0);
        let mut placed: Vec<Mark> = Vec::new();
        for k in 0..3 {
            // near the top right corner, by the key
            let b = place(egui::pos2(320.0, 20.0), 16.0, size, view, &[key], &placed)
                .expect("room in the view");
            assert!(view.contains_rect(b), "{b:?}");
            assert!(!b.intersects(key), "{b:?}");
            assert!(
                placed
                    .iter()
                    .flat_map(|m| m.caption)
                    .all(|c| !c.intersects(b)),
                "{k}: {b:?}"
            );
            placed.push(Mark {
                t: 0.0,
                kind: EventKind::Turn,
                words: String::new(),
                at: Pos2::ZERO,
                ring: Rect::NOTHING,
                caption: Some(b),
            });
        }
    }
}

//! What the instrument draws into every plot pane: the time cursor, the model's events as
//! ticks along the time axis (hover: their text), and the pinned reference runs (dashed).
//! `plots.rs` calls [`Overlay::draw`] inside each pane and [`Overlay::after`] on its response.

use eframe::egui;
use egui_plot::{Line, LineStyle, PlotPoint, PlotPoints, PlotUi, VLine};

use super::plots::{Pane, Targets};
use super::timeline::{event_color, event_line};
use super::HydroUi;
use crate::core::Command;
use crate::history::Series;
use hydropos_palette::ui as colors;

/// The share of a pane's height an event tick takes (from the bottom).
const TICK_SHARE: f64 = 0.14;
/// How near the pointer must be to an event tick to show its text [points].
const HOVER_PX: f32 = 4.0;

/// An event tick on the time axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub t: f64,
    pub kind: hydropos_core::run::EventKind,
    pub color: egui::Color32,
    /// The hover text.
    pub text: String,
}

/// An event's word beside its tick on the plots (where there is room for it).
pub fn tick_word(k: hydropos_core::run::EventKind) -> &'static str {
    use hydropos_core::run::EventKind::*;
    match k {
        Valve1 => "valve I",
        Valve2 => "valve II",
        Sleeve => "sleeve",
        Damper => "damper",
        MoveStart => "move",
        MoveEnd => "end",
        Slip => "slip",
        Turn => "turn",
        Stick => "stick",
        HoleCovered => "covered",
        HoleUncovered => "uncovered",
        BypassOpen => "bypass",
        BypassClosed => "bypass shut",
        SpoolStop => "spool stop",
    }
}

/// The type size of the ticks' words [points], and the room a word takes (a proportional
/// font's mean advance is about 0.55 of its size, a space either side).
const TICK_WORD_SIZE: f32 = 12.0;
fn word_width(w: &str) -> f32 {
    (w.chars().count() as f32 + 2.0) * 0.55 * TICK_WORD_SIZE
}

/// Which ticks at screen x `xs` (in time order) get their word, right of the tick: each
/// whose word clears the word before it, the next tick and the pane's right edge `right`.
pub fn words_with_room(xs: &[f32], words: &[&str], right: f32) -> Vec<bool> {
    let mut free = f32::NEG_INFINITY;
    xs.iter()
        .zip(words)
        .enumerate()
        .map(|(i, (&x, w))| {
            let end = x + word_width(w);
            let next = xs.get(i + 1).copied().unwrap_or(f32::INFINITY);
            let fits = x >= free && end <= right && next >= end;
            if fits {
                free = end;
            }
            fits
        })
        .collect()
}

/// The ticks every pane draws over `[a, b]`: one per event of the run, in time order.
pub fn event_markers(events: &[hydropos_core::run::ModelEvent], a: f64, b: f64) -> Vec<Marker> {
    events
        .iter()
        .filter(|e| e.t >= a && e.t <= b)
        .map(|e| Marker {
            t: e.t,
            kind: e.kind,
            color: event_color(e.kind),
            text: event_line(e),
        })
        .collect()
}

/// Everything the panes draw over the run, borrowed from the window for one frame.
pub struct Overlay<'a> {
    pub cursor: Option<f64>,
    pub events: &'a [hydropos_core::run::ModelEvent],
    /// The visible pins with their legends.
    pub pins: Vec<(&'a crate::pins::Pin, String)>,
    /// A loaded measurement (its points in the panes of the signals it holds) and the theme.
    pub measured: Option<(&'a hydropos_core::measured::Measurement, bool)>,
}

/// What a pane's pointer did with the overlay.
#[derive(Default)]
pub struct OverlayResult {
    /// The text of the event under the pointer.
    pub hovered: Option<String>,
    /// The pane was clicked at this time [s].
    pub clicked: Option<f64>,
}

impl HydroUi {
    /// The overlay of this frame.
    pub(super) fn overlay(&self) -> Overlay<'_> {
        Overlay {
            cursor: self.core.playback.cursor.as_ref().map(|c| c.time()),
            events: &self.core.run.log.events,
            pins: {
                let c = &self.core;
                c.run
                    .pins
                    .visible_labelled((c.params(), c.controls().damper))
            },
            measured: self.measured.loaded.as_deref().map(|m| (m, self.dark)),
        }
    }

    /// A click on a pane shows that instant (paused).
    pub(super) fn overlay_clicked(&mut self, clicked: Option<f64>) {
        if let Some(t) = clicked {
            self.push(Command::Pause);
            self.push(Command::SetCursor(t));
        }
    }
}

impl Overlay<'_> {
    /// The loaded measurement's points in `pane` over `[a, b]` (in z − z_target against the
    /// live run's `targets`: a measurement is laid over the run of its scenario): drawn
    /// before the model's curve, so the curve stays visible over the dots.
    pub fn draw_under(&self, pui: &mut PlotUi<'_>, pane: Pane, targets: &Targets, a: f64, b: f64) {
        let Some((m, dark)) = self.measured else {
            return;
        };
        match (pane, pane.series()) {
            (Pane::Error, _) => super::measured::draw_measured_error(pui, m, targets, a, b, dark),
            (_, Some(s)) => super::measured::draw_measured(pui, m, s, a, b, dark),
            _ => {}
        }
    }

    /// Draws into `pane` over the visible time range `[a, b]`, decimated to `width_px`.
    pub fn draw(
        &self,
        pui: &mut PlotUi<'_>,
        pane: Pane,
        a: f64,
        b: f64,
        width_px: usize,
        data_y: Option<(f64, f64)>,
    ) -> OverlayResult {
        let mut out = OverlayResult::default();
        // a pin in the panes of a stored series, and in z − z_target against its own targets
        for (pin, label) in &self.pins {
            let pts = match (pane, pane.series()) {
                (Pane::Error, _) => {
                    Targets::of_pin(pin).error_mm(pin.history.decimated(Series::Z, a, b, width_px))
                }
                (Pane::Probe(_), _) | (_, None) => continue,
                (_, Some(s)) => pin.history.decimated(s, a, b, width_px),
            };
            pui.line(
                Line::new(label.as_str(), PlotPoints::from(pts))
                    .color(pin.color)
                    .style(LineStyle::dashed_loose())
                    .width(1.5),
            );
        }
        // The ticks stand on the data's own range (None: no data shown, no ticks): drawn from
        // the plot's bounds they would widen an auto-bounded axis by its margin every frame.
        if let Some(range) = data_y {
            out.hovered = self.draw_event_ticks(pui, a, b, range);
        }
        if let Some(t) = self.cursor {
            pui.vline(VLine::new("", t).color(colors::CURSOR).width(2.0));
        }
        if pui.response().clicked() {
            out.clicked = pui.pointer_coordinate().map(|p| p.x);
        }
        out
    }

    /// The events in `[a, b]` as ticks at the foot of the values' range `(y0, y1)`; the text
    /// of the one under the pointer, if any.
    fn draw_event_ticks(
        &self,
        pui: &mut PlotUi<'_>,
        a: f64,
        b: f64,
        (y0, y1): (f64, f64),
    ) -> Option<String> {
        let tick = (y1 - y0) * TICK_SHARE;
        let pointer = pui
            .pointer_coordinate()
            .filter(|_| pui.response().hovered());
        let mut hovered = None;
        let markers = event_markers(self.events, a, b);
        let xs: Vec<f32> = markers
            .iter()
            .map(|e| pui.screen_from_plot(PlotPoint::new(e.t, y0)).x)
            .collect();
        let words: Vec<&str> = markers.iter().map(|e| tick_word(e.kind)).collect();
        let right = pui.screen_from_plot(PlotPoint::new(b, y0)).x;
        let room = words_with_room(&xs, &words, right);
        // the plot's own background behind a word: a curve or the target line at the pane's
        // foot runs behind it, not through it
        let backing = pui
            .ctx()
            .global_style()
            .visuals
            .extreme_bg_color
            .gamma_multiply(0.85);
        for ((e, word), labelled) in markers.iter().zip(&words).zip(room) {
            pui.line(
                Line::new("", PlotPoints::from(vec![[e.t, y0], [e.t, y0 + tick]]))
                    .color(e.color)
                    .width(2.0)
                    .allow_hover(false),
            );
            if labelled {
                // just right of the tick, so its backing never hides the tick
                let top = pui.screen_from_plot(PlotPoint::new(e.t, y0 + tick));
                let at = pui.plot_from_screen(top + egui::vec2(3.0, 0.0));
                pui.text(
                    egui_plot::Text::new(
                        "",
                        at,
                        egui::RichText::new(format!(" {word} "))
                            .size(TICK_WORD_SIZE)
                            .background_color(backing),
                    )
                    .color(e.color)
                    .anchor(egui::Align2::LEFT_TOP)
                    .allow_hover(false),
                );
            }
            if let Some(p) = pointer {
                let at = pui.screen_from_plot(PlotPoint::new(e.t, p.y));
                let here = pui.screen_from_plot(p);
                if (at.x - here.x).abs() <= HOVER_PX {
                    hovered = Some(e.text.clone());
                }
            }
        }
        hovered
    }

    /// After the pane is shown: the hovered event's text as its tooltip.
    pub fn after(r: &OverlayResult, resp: &egui::Response) {
        if let Some(text) = &r.hovered {
            resp.clone().on_hover_text_at_pointer(text);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tick gets its word where the word clears the one before it and the pane's edge; a
    /// burst of ticks gets one word.
    #[test]
    fn tick_words_where_there_is_room() {
        let w = ["stick"; 5];
        // a burst 5 px apart: only its last tick has room; the last runs off the right edge
        let room = words_with_room(&[0.0, 5.0, 200.0, 205.0, 395.0], &w, 400.0);
        assert_eq!(room, vec![false, true, false, true, false]);
        assert!(word_width("stick") < 200.0);
    }
}

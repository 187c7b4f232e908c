//! The timeline (shown while paused or replaying): the whole history as one strip with the
//! model's events on it and the cursor; dragging or clicking it shows that instant. Beside
//! it the sample steps, Home / End, "Continue from here", and the event list (E).

use eframe::egui::{self, Sense};

use super::HydroUi;
use crate::core::Command;
use hydropos_core::run::{EventKind, ModelEvent};
use hydropos_palette::ui as colors;

/// The colour of an event's marker, by family.
pub fn event_color(k: EventKind) -> egui::Color32 {
    use EventKind::*;
    match k {
        Valve1 | Valve2 | Sleeve | Damper => colors::EVENT_CONTROL,
        MoveStart | MoveEnd => colors::EVENT_MOVE,
        Slip | Turn | Stick => colors::EVENT_FRICTION,
        HoleCovered | HoleUncovered => colors::EVENT_OPENING,
        BypassOpen | BypassClosed | SpoolStop => colors::EVENT_SPOOL,
    }
}

/// "stick at 0.172569 s: piston sticks …": an event as one line of text.
pub fn event_line(e: &ModelEvent) -> String {
    format!("{} at {:.6} s: {}", e.kind.name(), e.t, e.text)
}

/// The timeline strip's height [points].
const STRIP_H: f32 = 26.0;

impl HydroUi {
    /// Whether the timeline is shown: paused, or replaying the history.
    pub(super) fn timeline_shown(&self) -> bool {
        !self.core.playback.playing || self.core.playback.cursor.is_some()
    }

    /// The bar under the plots: Pin, paper A/B, the event list; while paused or replaying,
    /// the timeline.
    pub(super) fn instrument_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Pin run")
                .on_hover_text("K: keep the run so far as a reference, drawn dashed over the live run in every pane")
                .clicked()
            {
                self.core.push(Command::PinRun);
            }
            if ui
                .button("Paper A/B")
                .on_hover_text("run the paper's move without (A) and with (B) the damper and pin both")
                .clicked()
            {
                self.core.push(Command::PinPaperAB);
            }
            ui.toggle_value(&mut self.show_events, "Events (E)")
                .on_hover_text("the list of the model's events; click one to put the cursor there");
            // issue 12: the Study panel and the Measurement window
            self.study_buttons(ui);
            if !self.timeline_shown() {
                ui.weak("pause (Space) to go back in time: timeline, ← / →, Home / End");
            }
        });
        if self.timeline_shown() {
            self.timeline_ui(ui);
        }
    }

    fn timeline_ui(&mut self, ui: &mut egui::Ui) {
        let c = &self.core;
        let end = c.time();
        let start = c.run.history.t.first().copied().unwrap_or(0.0);
        let what = match (&c.playback.cursor, c.playback.playing) {
            (Some(_), true) => "replaying the history",
            (Some(_), false) => "a past instant",
            (None, _) => "the present",
        };
        let shown = c.shown_time();
        ui.horizontal_wrapped(|ui| {
            ui.strong(format!("t = {shown:.4} s"))
                .on_hover_text("the time shown by the 3D view, the values and the factors");
            ui.label(format!("({what}; history {start:.3} … {end:.4} s)"));
            ui.separator();
            if ui.button("|◀ Home").on_hover_text("the first sample (Home)").clicked() {
                self.core.push(Command::CursorHome);
            }
            if ui.button("◀ sample").on_hover_text("one sample back (←)").clicked() {
                self.core.push(Command::CursorStep(-1));
            }
            if ui
                .button("sample ▶")
                .on_hover_text("one sample forward (→ while paused); at the present the simulation runs one sample on")
                .clicked()
            {
                self.core.push(Command::CursorStep(1));
            }
            if ui.button("End ▶|").on_hover_text("back to the present (End)").clicked() {
                self.core.push(Command::CursorEnd);
            }
            ui.separator();
            let can_branch = self.core.playback.cursor.is_some();
            if ui
                .add_enabled(can_branch, egui::Button::new("Continue from here"))
                .on_hover_text("C: discard the history after the cursor and run on from it with the controls you change (a branch; logged in a recording)")
                .clicked()
            {
                self.core.push(Command::ContinueFromHere);
            }
        });
        self.timeline_strip(ui, start, end);
    }

    /// The strip: the history's span, the events as ticks, the cursor as a handle.
    fn timeline_strip(&mut self, ui: &mut egui::Ui, start: f64, end: f64) {
        let w = ui.available_width().max(50.0);
        let (rect, resp) = ui.allocate_exact_size(egui::vec2(w, STRIP_H), Sense::click_and_drag());
        let span = (end - start).max(1e-9);
        let x_of = |t: f64| rect.left() + ((t - start) / span) as f32 * rect.width();
        let t_of = |x: f32| start + ((x - rect.left()) / rect.width()) as f64 * span;
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 3.0, colors::TIMELINE_TRACK);
        let bar = egui::Rect::from_min_max(
            egui::pos2(rect.left(), rect.center().y - 3.0),
            egui::pos2(rect.right(), rect.center().y + 3.0),
        );
        painter.rect_filled(bar, 2.0, colors::TIMELINE_HISTORY);
        let mut hovered: Option<String> = None;
        let pointer = resp.hover_pos();
        for e in &self.core.run.log.events {
            let x = x_of(e.t);
            let col = event_color(e.kind);
            painter.line_segment(
                [
                    egui::pos2(x, rect.top() + 2.0),
                    egui::pos2(x, rect.top() + 10.0),
                ],
                egui::Stroke::new(2.0, col),
            );
            if pointer.is_some_and(|p| (p.x - x).abs() <= 3.0) {
                hovered = Some(event_line(e));
            }
        }
        let tc = self.core.shown_time();
        let xc = x_of(tc);
        painter.line_segment(
            [egui::pos2(xc, rect.top()), egui::pos2(xc, rect.bottom())],
            egui::Stroke::new(2.5, colors::CURSOR),
        );
        painter.circle_filled(egui::pos2(xc, rect.center().y), 6.0, colors::CURSOR);
        if let Some(p) = resp.interact_pointer_pos() {
            if resp.dragged() || resp.clicked() {
                let t = t_of(p.x).clamp(start, end);
                self.core.push(Command::Pause);
                self.core.push(Command::SetCursor(t));
            }
        }
        let resp = resp.on_hover_text(hovered.unwrap_or_else(|| {
            "drag or click: show that instant exactly (3D view, values, factors)".into()
        }));
        resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Slider, true, "timeline"));
    }

    /// The event list (E): time, kind and text of each event; a click puts the cursor there.
    pub(super) fn events_window(&mut self, ctx: &egui::Context) {
        if !self.show_events {
            return;
        }
        let mut open = true;
        let mut jump = None;
        egui::Window::new("Events — the model's events (click: show that instant)")
            .open(&mut open)
            .default_size([520.0, 300.0])
            // at the right, over the plots, clear of the cutaway's middle (issue 25)
            .default_pos(super::popup_pos(ctx, 520.0))
            .show(ctx, |ui| {
                let shown = self.core.shown_time();
                let n = self.core.run.log.events.len();
                ui.label(format!(
                    "{n} events; those after t = {shown:.4} s are greyed"
                ));
                egui::ScrollArea::vertical().show(ui, |ui| {
                    egui::Grid::new("event list").striped(true).show(ui, |ui| {
                        for e in &self.core.run.log.events {
                            let later = e.t > shown + 1e-12;
                            let mut time = egui::RichText::new(format!("{:.6} s", e.t));
                            let mut kind =
                                egui::RichText::new(e.kind.name()).color(event_color(e.kind));
                            if later {
                                time = time.weak();
                                kind = kind.weak();
                            }
                            if ui.link(time).clicked() {
                                jump = Some(e.t);
                            }
                            ui.label(kind);
                            ui.label(&e.text);
                            ui.end_row();
                        }
                    });
                });
            });
        self.show_events = open;
        if let Some(t) = jump {
            self.core.push(Command::Pause);
            self.core.push(Command::SetCursor(t));
        }
    }
}

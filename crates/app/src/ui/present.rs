//! Presentation mode (F11, Esc leaves): full screen, large type, the cutaway beside the plot
//! of z and p1 − p2, a few controls (play/pause, targets, valves, damper) and the caption
//! line under them ([`AppCore::caption`]: what is happening, or the lesson's own words).
//! Also the interface's scale (Ctrl+= / Ctrl+−, egui's zoom keys), remembered between runs,
//! with a scale of its own while presenting.

use eframe::egui::{self, RichText};

use super::{HydroUi, Pane};
use crate::core::{scale_label, AppCore, Command};
use hydropos_core::model::geometry::Target;
use hydropos_core::sim::ControlChange;
use hydropos_palette::ui as colors;

/// The interface's scale while presenting, on a first start (the user's own otherwise).
pub const PRESENT_ZOOM: f32 = 1.5;
/// The panes shown while presenting, in their order.
pub const PRESENT_PANES: [Pane; 2] = [Pane::Dp, Pane::Z];
/// The scales allowed (egui's zoom keys step by 0.1 within 0.2 … 5).
const ZOOM_RANGE: std::ops::RangeInclusive<f32> = 0.5..=3.0;
/// Type size of the caption line and of the presentation bar [points, before the scale].
const CAPTION_SIZE: f32 = 24.0;
const BAR_SIZE: f32 = 18.0;

/// The presentation mode's state and the interface's scales.
#[derive(Debug, Clone, PartialEq)]
pub struct Present {
    pub on: bool,
    /// The scale outside presentation mode and while presenting (Ctrl+= / Ctrl+− change
    /// the one in use).
    pub ui_zoom: f32,
    pub present_zoom: f32,
    /// The scale last set on (or seen in) the context: a different one was set by egui's
    /// zoom keys.
    applied: Option<f32>,
    /// The panes chosen (and the one maximised) before presenting, given back on leaving.
    kept: Option<(Vec<Pane>, Option<Pane>)>,
}

impl Default for Present {
    fn default() -> Self {
        Self {
            on: false,
            ui_zoom: 1.0,
            present_zoom: PRESENT_ZOOM,
            applied: None,
            kept: None,
        }
    }
}

/// A remembered scale, or the default for a value out of range.
pub fn clamp_zoom(z: f32, default: f32) -> f32 {
    if z.is_finite() && ZOOM_RANGE.contains(&z) {
        z
    } else {
        default
    }
}

impl HydroUi {
    /// Enters or leaves presentation mode: full screen, its scale and its panes (the user's
    /// panes come back on leaving).
    pub fn set_presenting(&mut self, ctx: &egui::Context, on: bool) {
        if on == self.present.on {
            return;
        }
        self.present.on = on;
        if on {
            self.present.kept = Some((self.panes.clone(), self.maximised));
            self.panes = PRESENT_PANES.to_vec();
            self.maximised = None;
        } else if let Some((panes, max)) = self.present.kept.take() {
            self.panes = panes;
            self.maximised = max;
        }
        ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(on));
        ctx.request_repaint();
    }

    /// The panes to remember between runs: the user's, not presentation mode's.
    pub(super) fn panes_to_keep(&self) -> Vec<Pane> {
        match &self.present.kept {
            Some((panes, _)) => panes.clone(),
            None => self.panes.clone(),
        }
    }

    /// Keeps the context's scale at the one of the mode in use, and takes over a scale set
    /// by egui's zoom keys (Ctrl+= / Ctrl+−, Ctrl+0) as that mode's.
    fn apply_zoom(&mut self, ctx: &egui::Context) {
        let now = ctx.zoom_factor();
        let p = &mut self.present;
        let slot = if p.on {
            &mut p.present_zoom
        } else {
            &mut p.ui_zoom
        };
        if p.applied.is_some_and(|a| (a - now).abs() > 1e-4) {
            *slot = clamp_zoom(now, *slot);
        }
        if (now - *slot).abs() > 1e-4 {
            ctx.set_zoom_factor(*slot);
        }
        p.applied = Some(*slot);
    }

    /// The whole frame in presentation mode; false (nothing drawn) when not presenting.
    pub(super) fn present_ui(&mut self, ui: &mut egui::Ui) -> bool {
        self.apply_zoom(ui.ctx());
        if !self.present.on {
            return false;
        }
        egui::Panel::top("present bar").show(ui, |ui| self.present_bar_ui(ui));
        egui::Panel::bottom("caption line").show(ui, |ui| caption_ui(ui, &self.core));
        let width = ui.available_width();
        if self.modes.open {
            // the Modes panel (a lesson's pause may open it) takes the plots' side: the
            // cutaway keeps the rest, large enough to see a mode swing from the back
            self.modes_panel(ui);
            self.follow_animation();
        } else {
            egui::Panel::right("present plots")
                .resizable(false)
                .exact_size((0.45 * width).max(200.0))
                .show(ui, |ui| self.plots_ui(ui));
        }
        egui::CentralPanel::default().show(ui, |ui| self.view_ui(ui));
        self.events_window(ui.ctx());
        super::help::help_window(ui.ctx(), &mut self.show_help);
        if self.core.playback.playing || self.modes.animation.is_some() {
            ui.ctx().request_repaint();
        }
        true
    }

    /// The few controls of presentation mode, in large type.
    fn present_bar_ui(&mut self, ui: &mut egui::Ui) {
        let big = |s: &str| RichText::new(s).size(BAR_SIZE);
        ui.horizontal_wrapped(|ui| {
            if ui
                .button(big("Leave"))
                .on_hover_text("leave presentation mode (F11 or Esc)")
                .clicked()
            {
                let ctx = ui.ctx().clone();
                self.set_presenting(&ctx, false);
            }
            ui.separator();
            let play = if self.core.playback.playing {
                "Pause"
            } else {
                "Play"
            };
            if ui.button(big(play)).on_hover_text("Space").clicked() {
                self.push(Command::TogglePlay);
            }
            ui.label(big(&format!(
                "t = {:.1} ms · {}",
                self.core.shown_time() * 1e3,
                scale_label(self.core.playback.time_scale())
            )));
            ui.separator();
            ui.label(big("target"));
            let active = self.core.target();
            for t in Target::ALL {
                let r = ui
                    .selectable_label(active == Some(t), big(&t.to_string()))
                    .on_hover_text(format!("key {t}: sleeve detent and valve of target {t}"));
                if r.clicked() {
                    self.push(Command::Control(ControlChange::Target(t)));
                    self.sleeve_slider = t.detent_deg();
                }
            }
            ui.separator();
            let c = self.core.controls();
            let mut v1 = c.valve_1;
            if ui.checkbox(&mut v1, big("Valve I")).changed() {
                self.push(Command::Control(ControlChange::Valve1(v1)));
            }
            let mut v2 = c.valve_2;
            if ui.checkbox(&mut v2, big("Valve II")).changed() {
                self.push(Command::Control(ControlChange::Valve2(v2)));
            }
            let mut damper = c.damper;
            if ui.checkbox(&mut damper, big("Damper")).changed() {
                self.push(Command::Control(ControlChange::Damper(damper)));
            }
            if let Some(name) = self.core.scenario_name() {
                ui.separator();
                ui.label(big(name));
            }
        });
    }
}

/// The caption line: the latest caption at the time shown, in large type, and under it
/// what to press while a lesson's pause holds the playback (or the latest message).
fn caption_ui(ui: &mut egui::Ui, core: &AppCore) {
    ui.add_space(4.0);
    let line_h = CAPTION_SIZE * 1.3;
    ui.set_min_height(2.0 * line_h + 28.0);
    match core.caption() {
        Some(c) => {
            // the lesson's own words stand out from the derived sentences
            let text = RichText::new(&c.text).size(CAPTION_SIZE).strong();
            let text = if c.from_scenario {
                text.color(colors::CURSOR)
            } else {
                text
            };
            ui.add(egui::Label::new(text).wrap());
        }
        None => {
            ui.label(
                RichText::new("press Space to play")
                    .size(CAPTION_SIZE)
                    .weak(),
            );
        }
    }
    if let Some(t) = core.lesson_paused_at() {
        ui.label(
            RichText::new(format!("paused at t = {:.1} ms: Space goes on", t * 1e3)).size(18.0),
        );
    } else if let Some(n) = core.notice.as_ref().filter(|n| n.error) {
        ui.colored_label(colors::ERROR, RichText::new(&n.text).size(16.0));
    }
    ui.add_space(4.0);
}

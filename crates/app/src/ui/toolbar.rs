//! The toolbar: play/pause and stepping, the time ladder, reset, scenarios, recording, theme,
//! help; and the status line under it.

use eframe::egui;

use super::HydroUi;
use crate::core::{scale_label, Command, TIME_SCALES};
use hydropos_core::model::geometry::Target;
use hydropos_palette::ui as colors;

impl HydroUi {
    /// The Record button and, while recording, the file, the recorded span and its size.
    fn record_ui(&mut self, ui: &mut egui::Ui) {
        match self.core.outputs.recorder.as_ref().map(|r| r.status()) {
            None => {
                if ui
                    .button("Record")
                    .on_hover_text("save the run as a Rerun .rrd under recordings/")
                    .clicked()
                {
                    self.push(Command::StartRecording);
                }
            }
            Some(st) => {
                if ui.button("Stop recording").clicked() {
                    self.push(Command::StopRecording);
                }
                let file = st
                    .path
                    .as_ref()
                    .and_then(|p| p.file_name())
                    .map_or("".into(), |f| f.to_string_lossy());
                // the span taken (the file gets it in chunks, at most 10 s of real time later)
                let text = format!(
                    "recording {file}: {:.3} s, {:.1} MB",
                    st.span_taken(),
                    hydropos_core::units::MB.from_si(st.bytes as f64)
                );
                match &st.error {
                    Some(e) => ui.colored_label(colors::ERROR, format!("{text} — failed: {e}")),
                    None => ui.colored_label(colors::RECORDING, text),
                };
            }
        }
    }

    pub(super) fn toolbar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let play = if self.core.playback.playing { "Pause" } else { "Play" };
            if ui.button(play).on_hover_text("Space").clicked() {
                self.push(Command::TogglePlay);
            }
            if ui.button("Step frame").on_hover_text("→").clicked() {
                self.push(Command::StepFrame);
            }
            if ui.button("Step 1 ms").on_hover_text("↑").clicked() {
                self.push(Command::StepMs);
            }
            ui.separator();
            let mut idx = self.core.playback.scale_index;
            egui::ComboBox::new("time scale", "speed")
                .selected_text(scale_label(self.core.playback.time_scale()))
                .show_ui(ui, |ui| {
                    for (i, s) in TIME_SCALES.iter().enumerate() {
                        ui.selectable_value(&mut idx, i, scale_label(*s));
                    }
                });
            if idx != self.core.playback.scale_index {
                self.push(Command::SetTimeScale(idx));
            }
            ui.separator();
            egui::ComboBox::new("reset target", "reset at")
                .selected_text(format!("target {}", self.toolbar.reset_target))
                .show_ui(ui, |ui| {
                    for t in Target::ALL {
                        ui.selectable_value(&mut self.toolbar.reset_target, t, format!("target {t}"));
                    }
                });
            if ui
                .button("Reset")
                .on_hover_text(
                    "back to the steady state at the chosen target (R: at the active target)",
                )
                .clicked()
            {
                self.push(Command::Reset(self.toolbar.reset_target));
            }
            ui.separator();
            let chosen = self
                .toolbar
                .scenarios
                .iter()
                .find(|(file, _)| *file == self.toolbar.scenario_choice)
                .map_or(self.toolbar.scenario_choice.clone(), |(_, name)| name.clone());
            egui::ComboBox::new("scenario", "scenario")
                .selected_text(chosen)
                .show_ui(ui, |ui| {
                    for (file, name) in &self.toolbar.scenarios {
                        ui.selectable_value(&mut self.toolbar.scenario_choice, file.clone(), name)
                            .on_hover_text(format!("assets/scenarios/{file}"));
                    }
                });
            if ui.button("Play scenario").clicked() {
                self.push(Command::LoadScenario(self.toolbar.scenario_choice.clone()));
            }
            ui.separator();
            self.record_ui(ui);
            ui.separator();
            let theme = if self.dark {
                "Light theme"
            } else {
                "Dark theme"
            };
            if ui.button(theme).clicked() {
                self.dark = !self.dark;
            }
            if ui.button("Help (F1)").clicked() {
                self.show_help = !self.show_help;
            }
            if ui
                .button("Present (F11)")
                .on_hover_text("presentation mode: full screen, large type, the cutaway beside z and p1 − p2, the caption line")
                .clicked()
            {
                let ctx = ui.ctx().clone();
                self.set_presenting(&ctx, true);
            }
            ui.toggle_value(&mut self.bondgraph.open, "Bond graph")
                .on_hover_text("B: the live bond graph (hover: equations; click a bond: plot it)");
            ui.toggle_value(&mut self.modes.open, "Modes")
                .on_hover_text("O: the linearised modes at the time shown; ▶ animates one in the cutaway");
        });
        // One line whatever is said: the whole line is one text cut with "…" (all of it on
        // hover) rather than wrapped, so that nothing under the toolbar moves when a message
        // comes or goes (issue 25: a wrapped line pushed the UI down under the pointer). The
        // message comes before the lasting facts, which the cut reaches first.
        let c = &self.core;
        let style = ui.style().clone();
        let font = egui::TextStyle::Body.resolve(&style);
        let plain = style.visuals.text_color();
        let weak = style.visuals.weak_text_color();
        let mut job = egui::text::LayoutJob::default();
        let mut add = |text: &str, color: egui::Color32| {
            if !job.text.is_empty() {
                job.append("  |  ", 0.0, egui::TextFormat::simple(font.clone(), weak));
            }
            job.append(text, 0.0, egui::TextFormat::simple(font.clone(), color));
        };
        add(&format!("t = {:.4} s", c.shown_time()), plain);
        let (text, warn) = c.playback.status();
        add(&text, if warn { colors::WARNING } else { plain });
        if let Some(n) = &c.notice {
            add(&n.text, if n.error { colors::ERROR } else { plain });
        }
        match c.target() {
            Some(t) => add(&format!("active target {t}"), plain),
            None => add(
                "no active target (sleeve between detents or valves not one-open)",
                plain,
            ),
        }
        if let Some(name) = c.scenario_name() {
            add(&format!("scenario: {name}"), plain);
        }
        if let Some(r) = &self.renderer {
            add(r, weak);
        }
        let whole = job.text.replace("  |  ", "\n");
        job.wrap = egui::text::TextWrapping::truncate_at_width(ui.available_width());
        ui.add(egui::Label::new(job).truncate())
            .on_hover_text(format!(
            "{whole}\n(the real-time factor and frame rate are measured over the last half second)"
        ));
    }
}

/// The toolbar's own state: the choices it offers and what is chosen in them.
#[derive(Debug, Clone)]
pub struct Toolbar {
    /// The shipped scenarios: file and the scenario's own name.
    pub scenarios: Vec<(String, String)>,
    /// The file chosen in the scenario list.
    pub scenario_choice: String,
    /// The target "Reset" goes to.
    pub reset_target: Target,
}

impl Toolbar {
    /// `loaded`: the name of the scenario the window opened with.
    pub fn new(loaded: Option<&str>) -> Self {
        let scenarios = scenario_names();
        Self {
            scenario_choice: initial_choice(&scenarios, loaded),
            scenarios,
            reset_target: Target::T3,
        }
    }
}

/// The scenario list's first choice: the shipped scenario the window was opened with (by its
/// name, so `--scenario assets/scenarios/paper_damper.toml` shows it), else the paper's move
/// without the damper.
fn initial_choice(shipped: &[(String, String)], loaded: Option<&str>) -> String {
    loaded
        .and_then(|name| shipped.iter().find(|(_, n)| n == name))
        .map_or("paper_no_damper.toml".into(), |(file, _)| file.clone())
}

/// The shipped scenarios: file name and the scenario's own name, as the list shows them.
fn scenario_names() -> Vec<(String, String)> {
    hydropos_core::scenario::BUILTIN
        .iter()
        .map(|(file, _)| {
            let name = hydropos_core::scenario::builtin(file).map_or(file.to_string(), |s| s.name);
            (file.to_string(), name)
        })
        .collect()
}

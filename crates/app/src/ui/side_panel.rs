//! The side panel: valves, sleeve, damper, camera presets, the quality factors of the
//! current move; the parameters are drawn by `params_panel`.

use eframe::egui;

use super::HydroUi;
use crate::core::{factor_rows, Command};
use hydropos_core::sim::ControlChange;
use hydropos_scene::CameraPreset;

impl HydroUi {
    pub(super) fn controls_ui(&mut self, ui: &mut egui::Ui) {
        let c = self.core.controls();
        ui.heading("Valves");
        let mut v1 = c.valve_1;
        if ui.checkbox(&mut v1, "Valve I").changed() {
            self.push(Command::Control(ControlChange::Valve1(v1)));
        }
        let mut v2 = c.valve_2;
        if ui.checkbox(&mut v2, "Valve II").changed() {
            self.push(Command::Control(ControlChange::Valve2(v2)));
        }
        if ui
            .button("Reverse valves")
            .on_hover_text("V: swap valves I and II (the paper's experiment)")
            .clicked()
        {
            self.push(Command::Control(ControlChange::ReverseValves));
        }
        ui.separator();
        ui.heading("Sleeve");
        ui.horizontal(|ui| {
            for d in [0.0, 90.0, 180.0, 270.0] {
                if ui
                    .selectable_label((c.sleeve_deg - d).abs() < 1e-9, format!("{d:.0}°"))
                    .clicked()
                {
                    self.sleeve_slider = d;
                    self.push(Command::Control(ControlChange::SleeveDeg(d)));
                }
            }
        });
        if !self.sleeve_dragging {
            // the angle in force (or being turned to): a refused change does not stay shown
            self.sleeve_slider = self.core.sleeve_goal().unwrap_or(c.sleeve_deg);
        }
        let r = ui.add(
            egui::Slider::new(&mut self.sleeve_slider, 0.0..=360.0)
                .suffix("°")
                .text("angle"),
        );
        self.sleeve_dragging = r.dragged() || r.has_focus();
        if r.changed() {
            self.push(Command::Control(ControlChange::SleeveDeg(
                self.sleeve_slider,
            )));
        }
        ui.separator();
        let mut damper = c.damper;
        if ui.checkbox(&mut damper, "Damper").changed() {
            self.push(Command::Control(ControlChange::Damper(damper)));
        }
        ui.separator();
        ui.heading("Camera");
        ui.horizontal_wrapped(|ui| {
            for p in CameraPreset::ALL {
                if ui.selectable_label(self.preset == p, p.name()).clicked() {
                    self.frame_preset(p);
                }
            }
            if ui.button("reset view").clicked() {
                self.frame_preset(self.preset);
            }
        });
        ui.label("drag: orbit · right/middle drag: pan · wheel: zoom · double-click: reset");
        ui.horizontal_wrapped(|ui| {
            ui.label("Pressure colours:");
            for c in hydropos_scene::PressureColours::ALL {
                ui.selectable_value(&mut self.pressure_colours, c, c.name())
                    .on_hover_text(match c {
                        hydropos_scene::PressureColours::Absolute => {
                            "tank to supply pressure, 0 to 15 MPa on the paper's circuit"
                        }
                        hydropos_scene::PressureColours::Difference => {
                            "relative to the chambers' mean: red above it, blue below, so p1 > p2 reads at a glance"
                        }
                    });
            }
        });
        ui.separator();
        self.factors_ui(ui);
        ui.separator();
        egui::CollapsingHeader::new("Parameters")
            .default_open(false)
            .show(ui, |ui| {
                let out = self.params_panel.ui(
                    ui,
                    self.core.params(),
                    self.core.run.scene_generation,
                    self.core.notice.as_ref(),
                );
                for c in out.commands {
                    self.push(c);
                }
                if let Some(n) = out.notice {
                    self.core.notice = Some(n);
                }
            });
    }

    fn factors_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Quality factors");
        match self.core.latest_factors() {
            Some((m, done)) => {
                ui.label(format!(
                    "{} {}",
                    move_label(&m),
                    self.core.factors_status(done)
                ));
                egui::Grid::new("factors").striped(true).show(ui, |ui| {
                    for (k, v) in factor_rows(&m, done) {
                        ui.label(k);
                        ui.label(v);
                        ui.end_row();
                    }
                });
            }
            None => {
                ui.label("no move yet: reverse the valves (V) or choose a target (1–4)");
            }
        }
        if self.core.run.log.moves.len() > 1 {
            ui.label(format!("{} finished moves", self.core.run.log.moves.len()));
        }
    }
}

/// "move 3 → 1", or "move from no target → 2" when none was commanded before (the
/// sleeve was between detents or no single valve was open).
pub fn move_label(m: &hydropos_core::scenario::moves::Move) -> String {
    match m.from {
        Some(f) => format!("move {f} → {}", m.to),
        None => format!("move from no target → {}", m.to),
    }
}

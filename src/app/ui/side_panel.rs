//! The side panel: valves, sleeve, damper, camera presets, the quality factors of the
//! current move and the parameter panel.

use eframe::egui::{self, Key};

use super::HydroUi;
use crate::app::core::{factor_rows, Command};
use crate::model::params::spec_of;
use crate::scene::CameraPreset;
use crate::sim::ControlChange;
use crate::units::{self, Unit};

/// Parameters offered in the panel: name and display unit.
pub const PANEL_PARAMS: &[(&str, Unit)] = &[
    ("p0", units::MPA),
    ("F_c", units::N),
    ("m", units::KG),
    ("A", units::CM2),
    ("E_c", units::MPA),
    ("R_th", units::R_TH),
    ("R_l", units::R_L),
    ("x0", units::MM),
    ("b", units::MM),
    ("l", units::MM),
    ("l_h", units::MM),
    ("x_h", units::MM),
    ("eta", units::PA_S),
];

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
        let r = ui.add(
            egui::Slider::new(&mut self.sleeve_slider, 0.0..=360.0)
                .suffix("°")
                .text("angle"),
        );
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
                    self.preset = p;
                    self.camera = self.core.scene.camera(p);
                }
            }
            if ui.button("reset view").clicked() {
                self.camera = self.core.scene.camera(self.preset);
            }
        });
        ui.label("drag: orbit · right/middle drag: pan · wheel: zoom · double-click: reset");
        ui.separator();
        self.factors_ui(ui);
        ui.separator();
        egui::CollapsingHeader::new("Parameters")
            .default_open(false)
            .show(ui, |ui| self.params_ui(ui));
    }

    fn factors_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Quality factors");
        match self.core.latest_factors() {
            Some((m, done)) => {
                ui.label(format!(
                    "move {} → {} {}",
                    m.from.map_or("-".into(), |f| f.to_string()),
                    m.to,
                    self.core.factors_status(done)
                ));
                egui::Grid::new("factors").striped(true).show(ui, |ui| {
                    for (k, v) in factor_rows(&m.factors) {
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
        if self.core.log.moves.len() > 1 {
            ui.label(format!("{} finished moves", self.core.log.moves.len()));
        }
    }

    fn params_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Enter a value and press Enter; invalid values are refused with the reason.");
        let mut sets = Vec::new();
        egui::Grid::new("params").show(ui, |ui| {
            for (k, (name, unit)) in PANEL_PARAMS.iter().enumerate() {
                let hover =
                    spec_of(name).map_or(String::new(), |s| format!("{} ({})", s.what, s.rule));
                ui.label(unit.label(name)).on_hover_text(hover);
                let r = ui.add(
                    egui::TextEdit::singleline(&mut self.param_text[k])
                        .desired_width(90.0)
                        .id_salt(("param", *name)),
                );
                if r.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter)) {
                    sets.push((k, *name, *unit));
                }
                ui.end_row();
            }
        });
        for (k, name, unit) in sets {
            match self.param_text[k].trim().parse::<f64>() {
                Ok(v) => self.push(Command::SetParam(name.to_string(), unit.to_si(v))),
                Err(_) => {
                    self.core.notice = Some(crate::app::core::Notice {
                        text: format!(
                            "refused: `{}` is not a number for {name}; write a decimal number such as 1.5",
                            self.param_text[k]
                        ),
                        error: true,
                    });
                }
            }
        }
        if ui.button("Show the values in use").clicked() {
            self.param_text = param_texts(&self.core.params);
        }
    }
}

pub(super) fn param_texts(p: &crate::model::Params) -> Vec<String> {
    PANEL_PARAMS
        .iter()
        .map(|(n, u)| {
            p.scalar(n)
                .map_or(String::new(), |v| format!("{}", u.from_si(v)))
        })
        .collect()
}

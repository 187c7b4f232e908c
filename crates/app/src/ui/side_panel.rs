//! The side panel: valves, sleeve, damper, camera presets, the quality factors of the
//! current move and the parameter panel.

use eframe::egui::{self, Key};

use super::HydroUi;
use crate::core::{factor_rows, Command};
use hydropos_core::model::params::show_number;
use hydropos_core::model::params::ParamId;
use hydropos_core::sim::ControlChange;
use hydropos_core::units::Unit;
use hydropos_palette::ui as colors;
use hydropos_scene::CameraPreset;

pub use hydropos_core::model::params::PARAM_GROUPS;

/// Every parameter of the panel, in its order, and its display unit.
pub fn panel_params() -> impl Iterator<Item = (ParamId, Unit)> {
    PARAM_GROUPS.iter().flat_map(|(_, ps)| ps.iter().copied())
}

/// Where a parameter's value comes from, from the comment above it in the shipped
/// `assets/params/paper.toml`: the short form ("paper text", "assumed/calibrated") and the
/// whole comment.
pub fn param_source(name: &str) -> Option<(String, String)> {
    let mut comment: Option<&str> = None;
    for line in hydropos_core::model::params::PAPER_TOML.lines() {
        let line = line.trim();
        if let Some(c) = line.strip_prefix('#') {
            comment = Some(c.trim());
            continue;
        }
        let key = line.split('=').next().map(str::trim);
        if key == Some(name) {
            let c = comment?;
            // "[unit] source: why"
            let rest = c.split_once("] ").map_or(c, |(_, r)| r);
            let short = rest.split_once(':').map_or(rest, |(s, _)| s).trim();
            return Some((short.to_string(), rest.to_string()));
        }
        if !line.is_empty() {
            comment = None;
        }
    }
    None
}

/// A parameter's value as the panel writes it: in full, without float noise.
pub fn param_value_text(v: f64) -> String {
    let s = show_number(v);
    if s.len() <= 10 {
        return s;
    }
    format!("{v:.9e}").parse::<f64>().map_or(s, show_number)
}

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
                    "{} {}",
                    move_label(&m),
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
        if self.param_generation != self.core.scene_generation {
            // the parameters changed (here or by a command): show the values in use
            self.param_text = param_texts(&self.core.params);
            self.param_generation = self.core.scene_generation;
        }
        ui.label("Enter a value and press Enter; invalid values are refused with the reason. Orange: changed from the paper's value.");
        ui.horizontal(|ui| {
            let l = ui.label("Filter");
            ui.add(
                egui::TextEdit::singleline(&mut self.param_filter)
                    .hint_text("name, description or group")
                    .desired_width(150.0),
            )
            .labelled_by(l.id);
            if !self.param_filter.is_empty() && ui.button("clear").clicked() {
                self.param_filter.clear();
            }
        });
        let paper = self.paper_params.clone();
        let changed = |id: ParamId, p: &hydropos_core::model::Params| match &paper {
            Some(paper) => p.get(id) != paper.get(id),
            None => false,
        };
        let n_changed = panel_params()
            .filter(|(id, _)| changed(*id, &self.core.params))
            .count();
        if n_changed > 0 {
            if let Some(paper) = &paper {
                if ui
                    .button(format!("Reset all {n_changed} to the paper's values"))
                    .clicked()
                {
                    self.push(Command::SetParams(Box::new(paper.clone())));
                }
            }
        }
        let filter = self.param_filter.trim().to_lowercase();
        let mut sets = Vec::new();
        let mut k = 0;
        for (group, params) in PARAM_GROUPS {
            let rows: Vec<(usize, ParamId, Unit)> = params
                .iter()
                .enumerate()
                .map(|(j, (id, u))| (k + j, *id, *u))
                .filter(|(_, id, _)| {
                    filter.is_empty()
                        || id.name().to_lowercase().contains(&filter)
                        || group.to_lowercase().contains(&filter)
                        || id.spec().what.to_lowercase().contains(&filter)
                })
                .collect();
            k += params.len();
            if rows.is_empty() {
                continue;
            }
            let mut header = egui::CollapsingHeader::new(*group).default_open(false);
            if !filter.is_empty() {
                header = header.open(Some(true));
            }
            header.show(ui, |ui| {
                egui::Grid::new(("params", *group))
                    .num_columns(4)
                    .show(ui, |ui| {
                        for (i, id, unit) in rows {
                            let name = id.name();
                            let is_changed = changed(id, &self.core.params);
                            let spec = id.spec();
                            let mut hover = format!("{} ({})", spec.what, spec.rule);
                            let source = param_source(name);
                            if let Some((_, whole)) = &source {
                                hover = format!("{hover}\nsource: {whole}");
                            }
                            let paper_v = paper.as_ref().map(|p| p.get(id));
                            if let Some(v) = paper_v {
                                hover = format!(
                                    "{hover}\nthe paper's set: {} {}",
                                    param_value_text(unit.from_si(v)),
                                    unit.symbol
                                );
                            }
                            let text = egui::RichText::new(unit.label(name));
                            let text = if is_changed {
                                text.color(colors::CHANGED).strong()
                            } else {
                                text
                            };
                            ui.label(text).on_hover_text(hover);
                            // wide enough for the whole value ("5.639e12", "0.0005279")
                            let r = ui.add_sized(
                                [96.0, ui.spacing().interact_size.y],
                                egui::TextEdit::singleline(&mut self.param_text[i])
                                    .id_salt(("param", name)),
                            );
                            if r.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter)) {
                                sets.push((i, id, unit));
                            }
                            ui.weak(source.map_or("-".into(), |(s, _)| s));
                            if is_changed {
                                if let Some(v) = paper_v {
                                    if ui
                                        .small_button("reset")
                                        .on_hover_text(format!(
                                            "back to the paper's {} {}",
                                            param_value_text(unit.from_si(v)),
                                            unit.symbol
                                        ))
                                        .clicked()
                                    {
                                        self.push(Command::SetParam(id, v));
                                    }
                                }
                            } else {
                                ui.label("");
                            }
                            ui.end_row();
                        }
                    });
            });
        }
        for (k, id, unit) in sets {
            match self.param_text[k].trim().parse::<f64>() {
                Ok(v) => self.push(Command::SetParam(id, unit.to_si(v))),
                Err(_) => {
                    self.core.notice = Some(crate::core::Notice {
                        text: format!(
                            "refused: `{}` is not a number for {id}; write a decimal number such as 1.5",
                            self.param_text[k]
                        ),
                        error: true,
                    });
                }
            }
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

pub(super) fn param_texts(p: &hydropos_core::model::Params) -> Vec<String> {
    panel_params()
        .map(|(id, u)| param_value_text(u.from_si(p.get(id))))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_is_in_one_group_with_its_source() {
        let mut names: Vec<&str> = panel_params().map(|(id, _)| id.name()).collect();
        let n = names.len();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), n, "a parameter in two groups");
        let mut all: Vec<&str> = hydropos_core::model::params::PARAM_SPECS
            .iter()
            .map(|s| s.name)
            .collect();
        all.sort_unstable();
        assert_eq!(names, all);
        for name in all {
            let (short, _) = param_source(name).unwrap_or_else(|| panic!("{name}: no source"));
            assert!(
                short.starts_with("paper") || short.starts_with("assumed"),
                "{name}: {short}"
            );
        }
    }

    #[test]
    fn values_are_written_whole_and_without_noise() {
        assert_eq!(
            param_value_text(hydropos_core::units::MM.from_si(0.0005279)),
            "0.5279"
        );
        assert_eq!(param_value_text(360200.0), "360200");
        assert_eq!(param_value_text(1.28e9), "1.28e9");
        assert_eq!(param_value_text(8.5e-15), "8.5e-15");
    }
}

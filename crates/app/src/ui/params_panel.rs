//! The parameter panel: every model parameter by group, with its unit, source and the
//! paper's value; a filter; values entered and refused with the reason. It owns its texts
//! and returns the commands it wants (the core applies them at the frame's sync point).

use eframe::egui::{self, Key};

use crate::core::{Command, Notice};
use hydropos_core::model::params::{show_number, ParamId, PARAM_GROUPS};
use hydropos_core::model::Params;
use hydropos_core::units::Unit;
use hydropos_palette::ui as colors;

/// How many parameters the panel shows.
const PARAM_COUNT: usize = {
    let mut n = 0;
    let mut i = 0;
    while i < PARAM_GROUPS.len() {
        n += PARAM_GROUPS[i].1.len();
        i += 1;
    }
    n
};

/// The panel's own state.
#[derive(Debug, Clone)]
pub struct ParamsPanel {
    /// The filter's text.
    pub filter: String,
    /// The scene generation the texts were written for.
    generation: Option<u64>,
    /// The paper's set (what "changed" and "reset" refer to).
    paper: Option<Params>,
    /// The text of each parameter's field, in [`panel_params`] order.
    text: Vec<String>,
    /// A field entered in the last frame and the parameters' generation then: if it has not
    /// changed by the next frame, the core refused the value.
    submitted: Option<(usize, u64)>,
    /// A field whose value was refused, and why (shown under it; the field is back at the
    /// value in force).
    refused: Option<(usize, String)>,
}

impl Default for ParamsPanel {
    fn default() -> Self {
        Self {
            filter: String::new(),
            generation: None,
            paper: Params::paper().ok(),
            text: Vec::new(),
            submitted: None,
            refused: None,
        }
    }
}

/// What the panel asks for in a frame.
#[derive(Debug, Default)]
pub struct PanelOut {
    pub commands: Vec<Command>,
    /// A refusal of the panel's own (a field that is not a number).
    pub notice: Option<Notice>,
}

impl ParamsPanel {
    /// The text in the field of `id` (what the user sees).
    pub fn text_of(&self, id: ParamId) -> Option<&str> {
        let k = panel_params().position(|(p, _)| p == id)?;
        self.text.get(k).map(String::as_str)
    }

    /// Draws the panel for the parameters in force (`generation`: the run's scene
    /// generation, which changes with them; `notice`: the core's last message, the reason
    /// of a refusal) and returns what the user asked for.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        params: &Params,
        generation: u64,
        notice: Option<&Notice>,
    ) -> PanelOut {
        let mut out = PanelOut::default();
        if let Some((k, g)) = self.submitted.take() {
            self.refused = (g == generation).then(|| {
                // not applied: the field goes back to the value in force, the reason beside it
                let why = notice
                    .filter(|n| n.error)
                    .map_or("not applied".to_string(), |n| n.text.clone());
                (k, why)
            });
            if g == generation {
                self.text = param_texts(params);
            }
        }
        if self.generation != Some(generation) || self.text.len() != PARAM_COUNT {
            // the parameters changed (here or by a command): show the values in use
            self.text = param_texts(params);
            self.generation = Some(generation);
        }
        ui.label("Enter a value and press Enter; invalid values are refused with the reason. Orange: changed from the paper's value.");
        ui.horizontal(|ui| {
            let l = ui.label("Filter");
            ui.add(
                egui::TextEdit::singleline(&mut self.filter)
                    .hint_text("name, description or group")
                    .desired_width(150.0),
            )
            .labelled_by(l.id);
            if !self.filter.is_empty() && ui.button("clear").clicked() {
                self.filter.clear();
            }
        });
        let paper = self.paper.clone();
        let changed = |id: ParamId, p: &Params| match &paper {
            Some(paper) => p.get(id) != paper.get(id),
            None => false,
        };
        let n_changed = panel_params()
            .filter(|(id, _)| changed(*id, params))
            .count();
        if n_changed > 0 {
            if let Some(paper) = &paper {
                if ui
                    .button(format!("Reset all {n_changed} to the paper's values"))
                    .clicked()
                {
                    out.commands
                        .push(Command::SetParams(Box::new(paper.clone())));
                }
            }
        }
        let filter = self.filter.trim().to_lowercase();
        let mut sets = Vec::new();
        let mut k = 0;
        for (group, members) in PARAM_GROUPS {
            let rows: Vec<(usize, ParamId, Unit)> = members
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
            k += members.len();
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
                            let is_changed = changed(id, params);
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
                                egui::TextEdit::singleline(&mut self.text[i])
                                    .id_salt(("param", name)),
                            );
                            if r.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter)) {
                                sets.push((i, id, unit));
                            }
                            if r.changed() {
                                self.refused.take_if(|(k, _)| *k == i);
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
                                        out.commands.push(Command::SetParam(id, v));
                                    }
                                }
                            } else {
                                ui.label("");
                            }
                            ui.end_row();
                            if let Some((_, why)) = self.refused.as_ref().filter(|(k, _)| *k == i) {
                                ui.label("");
                                ui.colored_label(colors::ERROR, why);
                                ui.end_row();
                            }
                        }
                    });
            });
        }
        for (k, id, unit) in sets {
            match self.text[k].trim().parse::<f64>() {
                Ok(v) => {
                    out.commands.push(Command::SetParam(id, unit.to_si(v)));
                    self.submitted = Some((k, generation));
                }
                Err(_) => {
                    let text = format!(
                        "refused: `{}` is not a number for {id}; write a decimal number such as 1.5",
                        self.text[k]
                    );
                    self.text = param_texts(params);
                    self.refused = Some((k, text.clone()));
                    out.notice = Some(Notice { text, error: true });
                }
            }
        }
        out
    }
}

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

fn param_texts(p: &Params) -> Vec<String> {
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

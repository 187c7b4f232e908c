//! The root locus in the Modes panel (issue 22): choose a parameter and a span about its
//! value, and the pole map draws each mode's path as the parameter goes over the span
//! (`analysis::modes::locus`, at the state shown); drag the slider and the poles at that
//! value are ringed on their paths. Nothing here changes the run: the parameter panel does
//! that.

use eframe::egui;

use hydropos_core::analysis::modes::locus::{locus, modes_with, LocusPoint, Varied};
use hydropos_core::analysis::modes::ModesAt;
use hydropos_core::model::params::{show_number, ParamId, PARAM_SPECS};
use hydropos_core::model::CylinderModel;
use hydropos_core::sim::Snapshot;

use super::pole_map::symlog;

/// How many values a path is drawn through.
pub const POINTS: usize = 25;

/// The locus section's choices and what was found for them.
pub struct LocusPanel {
    /// The parameter varied (None: no locus drawn).
    pub param: Option<ParamId>,
    /// The span: from value / span to value · span (log-spaced).
    pub span: f64,
    /// The slider's value as a factor of the run's value (1: the run's).
    pub factor: f64,
    found: Option<Found>,
}

impl Default for LocusPanel {
    fn default() -> Self {
        Self {
            param: None,
            span: 4.0,
            factor: 1.0,
            found: None,
        }
    }
}

/// A locus found for (parameter, span, instant, the run's value).
struct Found {
    key: (ParamId, u64, u64, u64),
    paths: Result<Vec<LocusPoint>, String>,
    /// The poles at the slider's value, and the factor they were found for.
    at: Option<(u64, Result<ModesAt, String>)>,
}

/// What the pole map draws of the locus: each track's path (symlog coordinates) and the
/// poles at the slider's value.
#[derive(Default)]
pub struct Overlay {
    pub paths: Vec<Vec<[f64; 2]>>,
    pub at: Vec<[f64; 2]>,
}

impl LocusPanel {
    /// The section's controls; finds the locus when its choices or the instant changed.
    pub fn ui(&mut self, ui: &mut egui::Ui, model: &CylinderModel, snap: &Snapshot) {
        ui.horizontal_wrapped(|ui| {
            let label = ui.label("Root locus of");
            let shown = self.param.map_or("(none)", |p| p.name());
            egui::ComboBox::from_id_salt("locus_param")
                .selected_text(shown)
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.param, None, "(none)");
                    for s in PARAM_SPECS {
                        let Some(id) = ParamId::from_name(s.name) else {
                            continue;
                        };
                        // a log span about the value needs a positive value
                        if model.params.get(id) > 0.0 {
                            ui.selectable_value(&mut self.param, Some(id), s.name)
                                .on_hover_text(s.what);
                        }
                    }
                })
                .response
                .labelled_by(label.id);
            let over = ui.label("over ×1/");
            ui.add(
                egui::DragValue::new(&mut self.span)
                    .range(1.5..=100.0)
                    .speed(0.05),
            )
            .labelled_by(over.id);
            ui.label("… ×");
            ui.label(show_number(self.span));
        });
        let Some(id) = self.param else {
            self.found = None;
            return;
        };
        let v0 = model.params.get(id);
        let unit = id.spec().unit;
        let text = format!(
            "{} = {} {unit} (the run's: {} {unit})",
            id.name(),
            show_number(v0 * self.factor),
            show_number(v0)
        );
        self.factor = self.factor.clamp(1.0 / self.span, self.span);
        ui.horizontal_wrapped(|ui| {
            let l = ui.label("drag:");
            ui.add(
                egui::Slider::new(&mut self.factor, 1.0 / self.span..=self.span)
                    .logarithmic(true)
                    .show_value(false),
            )
            .labelled_by(l.id);
        });
        // the value on its own line: it wraps in the panel's width
        ui.label(text);
        self.find(model, snap, id);
        match self.found.as_ref().map(|f| &f.paths) {
            Some(Err(e)) => {
                ui.colored_label(hydropos_palette::ui::ERROR, e);
            }
            Some(Ok(_)) => {
                ui.label(
                    "grey: each mode's path over the span; ringed: the poles at the slider's value",
                );
            }
            None => {}
        }
    }

    fn find(&mut self, model: &CylinderModel, snap: &Snapshot, id: ParamId) {
        let v0 = model.params.get(id);
        let key = (id, self.span.to_bits(), snap.t.to_bits(), v0.to_bits());
        if self.found.as_ref().is_none_or(|f| f.key != key) {
            let rule = id.spec().rule;
            let values: Vec<f64> = (0..POINTS)
                .map(|k| {
                    let u = -1.0 + 2.0 * k as f64 / (POINTS - 1) as f64;
                    v0 * self.span.powf(u)
                })
                .filter(|v| rule.allows(*v))
                .collect();
            let paths = locus(model, snap, Varied::Param(id), &values).map_err(|e| e.to_string());
            self.found = Some(Found {
                key,
                paths,
                at: None,
            });
        }
        let Some(f) = self.found.as_mut() else {
            return;
        };
        let factor = self.factor.to_bits();
        if f.at.as_ref().is_none_or(|(k, _)| *k != factor) {
            let at = modes_with(model, snap, Varied::Param(id), v0 * self.factor)
                .map_err(|e| e.to_string());
            f.at = Some((factor, at));
        }
    }

    /// What the pole map draws (empty without a locus).
    pub fn overlay(&self) -> Overlay {
        let Some(f) = &self.found else {
            return Overlay::default();
        };
        let mut paths: std::collections::BTreeMap<usize, Vec<[f64; 2]>> = Default::default();
        if let Ok(points) = &f.paths {
            for p in points {
                for (m, &id) in p.at.modes.iter().zip(&p.tracks) {
                    paths
                        .entry(id)
                        .or_default()
                        .push([symlog(m.re), symlog(m.freq_hz)]);
                }
            }
        }
        let at = match &f.at {
            Some((_, Ok(at))) => at
                .modes
                .iter()
                .map(|m| [symlog(m.re), symlog(m.freq_hz)])
                .collect(),
            _ => Vec::new(),
        };
        Overlay {
            paths: paths.into_values().collect(),
            at,
        }
    }

    /// The modes at the slider's value, if found.
    pub fn modes_at_slider(&self) -> Option<&ModesAt> {
        match &self.found.as_ref()?.at {
            Some((_, Ok(at))) => Some(at),
            _ => None,
        }
    }
}

//! The comparison panel (shown while runs are pinned): each pin with its colour, legend,
//! show/hide and remove; the quality factors of every pin, of the run shown, and B − A.

use eframe::egui::{self, RichText};

use super::HydroUi;
use crate::core::Command;
use hydropos_core::analysis::paper::ROWS;
use hydropos_core::scenario::moves::Move;

impl HydroUi {
    pub(super) fn compare_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Compare runs");
        let c = &self.core;
        let labels = c.run.pins.labels((c.params(), c.controls().damper));
        let mut cmds = Vec::new();
        for (i, (p, label)) in c.run.pins.pins.iter().zip(&labels).enumerate() {
            ui.horizontal(|ui| {
                let mut on = p.visible;
                if ui
                    .checkbox(&mut on, RichText::new(label).color(p.color))
                    .on_hover_text(format!(
                        "{}: {} samples to t = {:.4} s, {} events; dashed in every pane",
                        p.source,
                        p.history.len(),
                        p.history.t.last().copied().unwrap_or(0.0),
                        p.events.len()
                    ))
                    .changed()
                {
                    cmds.push(Command::ShowPin(i, on));
                }
                if ui
                    .small_button("×")
                    .on_hover_text("remove this pin")
                    .clicked()
                {
                    cmds.push(Command::RemovePin(i));
                }
            });
        }
        let live_diff = c.run.pins.pins.last().map(|p| {
            crate::pins::differences((&p.params, p.damper()), (c.params(), c.controls().damper))
        });
        if let (Some(p), Some(d)) = (c.run.pins.pins.last(), live_diff) {
            let d = if d.is_empty() {
                "the same parameters and damper".into()
            } else {
                d
            };
            ui.label(format!("{} → the run shown: {d}", p.name))
                .on_hover_text(
                    "what differs from the last pin to the run shown (parameters, damper)",
                );
        }
        ui.add_space(4.0);
        // The columns: each pin, the run shown, and B − A (the first two pins; with one pin,
        // the run shown − A).
        // (name, move, whether it has ended: a pin's run is over, the run shown may be mid-move)
        let mut cols: Vec<(String, Option<Move>, bool)> = c
            .run
            .pins
            .pins
            .iter()
            .map(|p| (p.name.clone(), p.factors(), true))
            .collect();
        let latest = c.latest_factors();
        let shown = latest.map(|(m, _)| m);
        let shown_done = latest.is_some_and(|(_, done)| done);
        cols.push(("shown".into(), shown, shown_done));
        // issue 12: a loaded measurement's factors over the move shown
        if let Some(m) = self.measured.loaded.as_deref() {
            cols.push((
                "measured".into(),
                super::measured::measured_move(m, shown),
                shown_done,
            ));
        }
        let pins = &c.run.pins.pins;
        let (diff_name, a, b) = match pins.len() {
            0 => (String::new(), None, None),
            1 => (
                format!("shown − {}", pins[0].name),
                pins[0].factors(),
                shown,
            ),
            _ => (
                format!("{} − {}", pins[1].name, pins[0].name),
                pins[0].factors(),
                pins[1].factors(),
            ),
        };
        let mut undefined: Vec<String> = Vec::new();
        egui::Grid::new("pin factors").striped(true).show(ui, |ui| {
            ui.label("");
            for (name, _, _) in &cols {
                ui.strong(name);
            }
            if !diff_name.is_empty() {
                ui.strong(&diff_name);
            }
            ui.end_row();
            for r in &ROWS {
                ui.label(format!("{} [{}]", r.symbol, r.unit))
                    .on_hover_text(r.name);
                for (name, m, done) in &cols {
                    match m.map(|m| (m, m.factor(r))) {
                        None => {
                            ui.label("–");
                        }
                        Some((_, Some(v))) => {
                            ui.label(format!("{v:.*}", r.decimals));
                        }
                        Some((m, None)) => {
                            // short in the table (it keeps its width), said below it
                            let why = crate::core::not_defined(&m, *done);
                            ui.label("—").on_hover_text(why);
                            let note = format!("{name} {}", why.trim_start_matches("— "));
                            if !undefined.contains(&note) {
                                undefined.push(note);
                            }
                        }
                    }
                }
                if !diff_name.is_empty() {
                    ui.label(
                        match (a.and_then(|a| a.factor(r)), b.and_then(|b| b.factor(r))) {
                            (Some(a), Some(b)) => format!("{:+.*}", r.decimals, b - a),
                            _ => "–".into(),
                        },
                    );
                }
                ui.end_row();
            }
        });
        if !undefined.is_empty() {
            ui.weak(format!("— not defined yet: {}", undefined.join(", ")));
        }
        ui.weak("each pin's last finished move (else the move it ended in)");
        for cmd in cmds {
            self.push(cmd);
        }
    }
}

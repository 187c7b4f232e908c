//! A tolerance study's results in the Study panel (issue 25, item 8): for each quality factor
//! of the runs' first move, its histogram with the limit on it drawn, its mean, standard
//! deviation and range; and the share of runs within each limit — the figures and the lines
//! `hydropos sweep --samples N --spec …` prints, from the same rows.

use eframe::egui::{self, RichText};
use egui_plot::{Bar, BarChart, Plot, VLine};

use crate::study::job::Job;
use hydropos_core::analysis::paper::ROWS;
use hydropos_core::study::run::{CaseError, Row};
use hydropos_core::study::spec::{self, Spec};
use hydropos_core::study::spread::{spread, values};
use hydropos_palette::ui as colors;

/// The results of the tolerance study `job` with its limits `specs`.
pub fn tolerance_results(ui: &mut egui::Ui, job: &Job, specs: &[Spec]) {
    let rows: Vec<&Row> = job
        .rows
        .iter()
        .flatten()
        .filter(|r| !matches!(r.outcome, Err(CaseError::NotRun)))
        .collect();
    for s in spec::shares(specs, &rows) {
        ui.label(RichText::new(s.line()).strong().size(16.0));
    }
    if specs.is_empty() {
        ui.weak(
            "no limit given: write one (e.g. deviation_mm<=2) to see the share of runs within it",
        );
    }
    egui::ScrollArea::vertical()
        .id_salt("tolerance histograms")
        .show(ui, |ui| {
            for row in &ROWS {
                let Some(sp) = spread(&values(&rows, row)) else {
                    continue;
                };
                ui.label(format!(
                    "{}: mean {:.3}, sd {:.3}, min {:.3}, max {:.3} ({} runs)",
                    row.label(),
                    sp.mean,
                    sp.sd,
                    sp.min,
                    sp.max,
                    sp.n
                ));
                let bars: Vec<Bar> = sp
                    .bins
                    .iter()
                    .map(|&(x, w, c)| Bar::new(x + 0.5 * w, c as f64).width(w * 0.95))
                    .collect();
                let limits: Vec<f64> = specs
                    .iter()
                    .filter(|s| s.factor == row.field)
                    .map(|s| s.bound)
                    .collect();
                Plot::new(("tolerance", row.field))
                    .height(110.0)
                    .allow_scroll(false)
                    .allow_zoom(false)
                    .allow_drag(false)
                    .y_axis_label("runs")
                    .x_axis_label(format!("{} [{}]", row.symbol, row.unit))
                    .include_y(0.0)
                    .show(ui, |pui| {
                        pui.bar_chart(BarChart::new(row.field, bars).color(colors::STUDY_CURRENT));
                        for b in limits {
                            pui.vline(VLine::new("limit", b).color(colors::ERROR).width(2.0));
                        }
                    });
            }
        });
}

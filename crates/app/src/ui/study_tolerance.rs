//! A tolerance study's results in the Study panel (issue 25, item 8): for each quality factor
//! of the runs' first move, its histogram with the limit on it drawn, its mean, standard
//! deviation and range; and the share of runs within each limit — the figures and the lines
//! `hydropos sweep --samples N --spec …` prints, from the same rows.

use eframe::egui::{self, RichText};
use egui_plot::{Bar, BarChart, Plot, VLine};

use crate::study::job::Job;
use hydropos_core::analysis::paper::{FactorRow, ROWS};
use hydropos_core::study::run::{CaseError, Row};
use hydropos_core::study::spec::{self, Spec};
use hydropos_palette::ui as colors;

/// The spread of one factor over the runs that ran.
#[derive(Debug, Clone, PartialEq)]
pub struct Spread {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    pub min: f64,
    pub max: f64,
    /// The histogram: each bin's left edge, its width and its count.
    pub bins: Vec<(f64, f64, usize)>,
}

/// The first move's `row` factor of every run that ran and has it defined.
pub fn values(rows: &[&Row], row: &FactorRow) -> Vec<f64> {
    rows.iter()
        .filter_map(|r| r.outcome.as_ref().ok())
        .filter_map(|m| m.first())
        .filter_map(|m| m.factor(row))
        .filter(|v| v.is_finite())
        .collect()
}

/// Mean, sample standard deviation (as `sweep` prints it), range and histogram of `v`:
/// Sturges' number of bins (5 to 20) over the range.
pub fn spread(v: &[f64]) -> Option<Spread> {
    if v.is_empty() {
        return None;
    }
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n.max(2) - 1) as f64).sqrt();
    let (min, max) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let k = ((n as f64).log2().ceil() as usize + 1).clamp(5, 20);
    let width = if max > min {
        (max - min) / k as f64
    } else {
        // every run the same: one bin a tenth of the value wide (or 1)
        (0.1 * max.abs()).max(1e-12)
    };
    let mut bins: Vec<(f64, f64, usize)> =
        (0..k).map(|i| (min + i as f64 * width, width, 0)).collect();
    for &x in v {
        let i = (((x - min) / width) as usize).min(k - 1);
        bins[i].2 += 1;
    }
    Some(Spread {
        n,
        mean,
        sd,
        min,
        max,
        bins,
    })
}

/// The line of a share, as `sweep` prints it.
pub fn share_line(s: &spec::Share) -> String {
    format!(
        "within {}: {} of {} runs ({:.1} %){}",
        s.spec,
        s.within,
        s.runs,
        100.0 * s.share,
        if s.failed > 0 {
            format!("; the {} failed runs count as outside", s.failed)
        } else {
            String::new()
        }
    )
}

/// The results of the tolerance study `job` with its limits `specs`.
pub fn tolerance_results(ui: &mut egui::Ui, job: &Job, specs: &[Spec]) {
    let rows: Vec<&Row> = job
        .rows
        .iter()
        .flatten()
        .filter(|r| !matches!(r.outcome, Err(CaseError::NotRun)))
        .collect();
    let owned: Vec<Row> = rows.iter().map(|r| (*r).clone()).collect();
    for s in spec::shares(specs, &owned) {
        ui.label(RichText::new(share_line(&s)).strong().size(16.0));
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The histogram holds every value once, over the range; the mean and sd are the
    /// sample's.
    #[test]
    fn the_histogram_counts_every_run_once() {
        let v: Vec<f64> = (0..50).map(|k| f64::from(k) * 0.1).collect();
        let s = spread(&v).unwrap();
        assert_eq!(s.bins.iter().map(|b| b.2).sum::<usize>(), 50);
        assert_eq!(s.bins.len(), 7, "Sturges: ceil(log2 50) + 1");
        assert!((s.mean - 2.45).abs() < 1e-12);
        assert!((s.min, s.max) == (0.0, 4.9));
        let same = spread(&[2.0, 2.0, 2.0]).unwrap();
        assert_eq!(same.bins.iter().map(|b| b.2).sum::<usize>(), 3);
        assert!(spread(&[]).is_none());
    }
}

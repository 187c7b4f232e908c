//! The strip of the modes along the run: each tracked oscillating mode's frequency (log
//! axis) and damping ratio over the run's time, with the time shown as the cursor line; a
//! click shows that instant. The points are the run's own (`Run::modes`, a sink of the run
//! driver, one linearisation a millisecond).

use std::collections::BTreeMap;

use eframe::egui;
use egui_plot::{AxisHints, Line, Plot, PlotPoints, VLine};

use super::pole_map::{decade_label, symlog, unsymlog};
use hydropos_core::analysis::modes::{naming, ModesAlong};
use hydropos_palette::ui as colors;

/// One track's points: (t [ms], f [Hz], ζ) and its family (of its first point).
struct Track {
    family: usize,
    points: Vec<[f64; 3]>,
}

impl Track {
    /// Its line in the strip's pane `col` (1: symlog f, 2: ζ) over t \[ms\].
    fn line(&self, col: usize) -> PlotPoints<'static> {
        let pts: Vec<[f64; 2]> = self
            .points
            .iter()
            .map(|p| [p[0], if col == 1 { symlog(p[1]) } else { p[2] }])
            .collect();
        PlotPoints::from(pts)
    }
}

fn tracks(modes: &ModesAlong) -> BTreeMap<usize, Track> {
    let mut out: BTreeMap<usize, Track> = BTreeMap::new();
    for p in modes.points() {
        for (m, &id) in p.at.modes.iter().zip(&p.tracks) {
            if m.freq_hz <= 0.0 {
                continue;
            }
            out.entry(id)
                .or_insert_with(|| Track {
                    family: m.dominant().map_or(1, naming::family),
                    points: Vec::new(),
                })
                .points
                .push([p.at.t * 1e3, m.freq_hz, m.zeta]);
        }
    }
    out
}

/// Draws the strip (the pinned runs' modes dashed in their colours); returns the time
/// clicked \[s\], if any.
pub fn strip(
    ui: &mut egui::Ui,
    modes: &ModesAlong,
    pins: &[(egui::Color32, &ModesAlong)],
    shown_t: f64,
) -> Option<f64> {
    let tracks = tracks(modes);
    let pinned: Vec<(egui::Color32, BTreeMap<usize, Track>)> =
        pins.iter().map(|(c, m)| (*c, self::tracks(m))).collect();
    if tracks.is_empty() {
        ui.label("No oscillating mode yet: the run has not been linearised (play it).");
        return None;
    }
    let mut clicked = None;
    let link = egui::Id::unique("hydropos.modes_strip_x");
    for (what, col) in [("f [Hz]", 1usize), ("ζ", 2)] {
        let mut plot = Plot::new(("modes_strip", col))
            .height(if col == 1 { 100.0 } else { 110.0 })
            .link_axis(link, [true, false])
            .link_cursor(link, [true, false])
            .allow_drag([true, false])
            .allow_zoom([true, false])
            .allow_scroll(false)
            .show_x(true)
            .show_y(true)
            .custom_x_axes(vec![AxisHints::new_x().label(if col == 2 {
                "t [ms]"
            } else {
                ""
            })])
            .custom_y_axes(vec![AxisHints::new_y()
                .label(what)
                .min_thickness(44.0)
                .formatter(move |m, _| {
                    if col == 1 {
                        decade_label(unsymlog(m.value))
                    } else {
                        format!("{:.2}", m.value)
                    }
                })]);
        if col == 1 {
            plot = plot.y_grid_spacer(Box::new(|input: egui_plot::GridInput| {
                let (a, b) = (
                    input.bounds.0.min(input.bounds.1),
                    input.bounds.0.max(input.bounds.1),
                );
                let mut marks = Vec::new();
                for k in 0..=6 {
                    for d in [1.0, 2.0, 5.0] {
                        let u = symlog(d * 10f64.powi(k));
                        if u >= a && u <= b {
                            marks.push(egui_plot::GridMark {
                                value: u,
                                step_size: if d == 1.0 { 1.0 } else { 0.3 },
                            });
                        }
                    }
                }
                marks
            }));
        } else {
            plot = plot.include_y(0.0).include_y(0.5);
        }
        let resp = super::unfilled::show(plot, ui, |pui| {
            for (color, tracks) in &pinned {
                for t in tracks.values() {
                    pui.line(
                        Line::new("", t.line(col))
                            .color(*color)
                            .style(egui_plot::LineStyle::dashed_loose())
                            .width(1.5),
                    );
                }
            }
            for t in tracks.values() {
                pui.line(
                    Line::new("", t.line(col))
                        .color(colors::MODE_FAMILIES[t.family])
                        .width(2.0),
                );
            }
            pui.vline(
                VLine::new("", shown_t * 1e3)
                    .color(colors::CURSOR)
                    .width(2.0),
            );
            if pui.response().clicked() {
                pui.pointer_coordinate().map(|p| p.x * 1e-3)
            } else {
                None
            }
        });
        clicked = clicked.or(resp.inner);
    }
    clicked
}

//! A measurement in the window (issue 12): the Measurement window (a path, the CSV files
//! under recordings/ and tests/data to pick from, Load, Clear), the refusal of a bad file
//! with its line and column, the measured points drawn in the plot panes that show a
//! measured signal, and the measurement's quality factors beside the model's.
//!
//! The file is only read ([`Measurement::load`]); nothing in the window writes to it.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use eframe::egui::{self, RichText};
use egui_plot::{PlotPoints, PlotUi, Points};

use super::HydroUi;
use crate::history::Series;
use hydropos_core::analysis::paper::ROWS;
use hydropos_core::measured::{move_factors, MeasuredError, Measurement, SignalId, FILTER_WINDOW};
use hydropos_core::scenario::moves::Move;
use hydropos_palette::ui as colors;

/// Where the pick list looks for measurement files (relative to the working folder).
pub const SEARCH_DIRS: [&str; 2] = ["recordings", "tests/data"];

/// The most points one pane draws of a measurement (thinned evenly beyond it).
const MAX_POINTS: usize = 4000;

/// The Measurement window's state and the measurement loaded.
#[derive(Default)]
pub struct MeasuredPanel {
    pub open: bool,
    /// The path typed or picked.
    pub path: String,
    pub loaded: Option<Arc<Measurement>>,
    /// The last file refused, with its line and column.
    pub error: Option<MeasuredError>,
    /// The CSV files found under [`SEARCH_DIRS`].
    pub files: Vec<PathBuf>,
}

/// The CSV files directly under each of `dirs`, sorted.
pub fn csv_files(dirs: &[&Path]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for d in dirs {
        let Ok(rd) = std::fs::read_dir(d) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_file() && p.extension().is_some_and(|x| x.eq_ignore_ascii_case("csv")) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

impl MeasuredPanel {
    /// Reads `path` (replacing the measurement shown only if it is good).
    pub fn load(&mut self, path: &Path) -> Result<(), MeasuredError> {
        self.path = path.display().to_string();
        match Measurement::load(path) {
            Ok(m) => {
                self.loaded = Some(Arc::new(m));
                self.error = None;
                Ok(())
            }
            Err(e) => {
                self.error = Some(e.clone());
                Err(e)
            }
        }
    }

    pub fn clear(&mut self) {
        self.loaded = None;
        self.error = None;
    }

    fn refresh(&mut self) {
        let dirs: Vec<&Path> = SEARCH_DIRS.iter().map(Path::new).collect();
        self.files = csv_files(&dirs);
    }
}

/// The measured signal a plot series shows (p1 − p2 from both pressures).
fn measured_points(m: &Measurement, s: Series) -> Option<Vec<(f64, f64)>> {
    match s {
        Series::Dp => m.dp_points(),
        Series::Z => m.points(SignalId::Z),
        Series::Vz => m.points(SignalId::VZ),
        Series::Y => m.points(SignalId::Y),
        Series::Pa => m.points(SignalId::PA),
    }
}

/// The points of `m` a pane of series `s` draws over `[a, b]` \[s\], in the pane's display
/// unit (at most `MAX_POINTS`, thinned evenly).
pub fn pane_points(m: &Measurement, s: Series, a: f64, b: f64) -> Vec<[f64; 2]> {
    let Some(pts) = measured_points(m, s) else {
        return Vec::new();
    };
    let unit = s.signal().display;
    let inside: Vec<(f64, f64)> = pts.into_iter().filter(|p| p.0 >= a && p.0 <= b).collect();
    let step = inside.len().div_ceil(MAX_POINTS).max(1);
    inside
        .into_iter()
        .step_by(step)
        .map(|(t, v)| [t, unit.from_si(v)])
        .collect()
}

/// Draws the measured points of `m` into a pane of series `s` over `[a, b]`.
pub fn draw_measured(pui: &mut PlotUi<'_>, m: &Measurement, s: Series, a: f64, b: f64, dark: bool) {
    draw_points(pui, m, pane_points(m, s, a, b), dark);
}

fn draw_points(pui: &mut PlotUi<'_>, m: &Measurement, pts: Vec<[f64; 2]>, dark: bool) {
    if pts.is_empty() {
        return;
    }
    let color = if dark {
        colors::MEASURED_DARK
    } else {
        colors::MEASURED_LIGHT
    };
    pui.points(
        Points::new(format!("measured: {}", m.label()), PlotPoints::from(pts))
            .color(color)
            .radius(2.6),
    );
}

/// Draws the measured z of `m` as z − z_target against `targets` over `[a, b]`.
pub(super) fn draw_measured_error(
    pui: &mut PlotUi<'_>,
    m: &Measurement,
    targets: &super::plots::Targets,
    a: f64,
    b: f64,
    dark: bool,
) {
    let pts = targets.error_mm(pane_points(m, Series::Z, a, b));
    draw_points(pui, m, pts, dark);
}

/// The move `shown` with the measurement's factors over its window instead of the model's
/// (None without a measured z or samples in it): the Compare panel's "measured" column.
pub fn measured_move(m: &Measurement, shown: Option<Move>) -> Option<Move> {
    let mv = shown?;
    let q = move_factors(m, &[mv]).first()?.factors?;
    Some(Move { factors: q, ..mv })
}

impl HydroUi {
    /// The Measurement window (toolbar "Measurement").
    pub(super) fn measured_window(&mut self, ctx: &egui::Context) {
        if !self.measured.open {
            return;
        }
        if self.measured.files.is_empty() {
            self.measured.refresh();
        }
        let mut open = true;
        egui::Window::new("Measurement")
            .open(&mut open)
            .default_pos(super::popup_pos(ctx, 520.0))
            .default_width(520.0)
            .show(ctx, |ui| self.measured_ui(ui));
        self.measured.open = open;
    }

    fn measured_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("A CSV file of a rig's signals: t and any of z, v_z, p1, p2, … in SI units (docs/studies.md, \"Measured data\"). The file is only read.");
        let mut load = None;
        ui.horizontal(|ui| {
            ui.label("file");
            let r = ui.add(
                egui::TextEdit::singleline(&mut self.measured.path)
                    .desired_width(300.0)
                    .hint_text("path/to/measurement.csv"),
            );
            if r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                load = Some(PathBuf::from(self.measured.path.trim()));
            }
            if ui.button("Load").clicked() {
                load = Some(PathBuf::from(self.measured.path.trim()));
            }
            if ui
                .add_enabled(self.measured.loaded.is_some(), egui::Button::new("Clear"))
                .on_hover_text("remove the measurement from the plots")
                .clicked()
            {
                self.measured.clear();
            }
        });
        ui.horizontal(|ui| {
            let files = self.measured.files.clone();
            egui::ComboBox::new("measurement files", "")
                .selected_text(format!(
                    "files found under {} ({})",
                    SEARCH_DIRS.join(", "),
                    files.len()
                ))
                .width(330.0)
                .show_ui(ui, |ui| {
                    for f in &files {
                        if ui
                            .selectable_label(false, f.display().to_string())
                            .clicked()
                        {
                            load = Some(f.clone());
                        }
                    }
                });
            if ui.small_button("⟳").on_hover_text("look again").clicked() {
                self.measured.refresh();
            }
        });
        if let Some(p) = load {
            if p.as_os_str().is_empty() {
                self.measured.error = Some(MeasuredError {
                    origin: "file".into(),
                    line: None,
                    column: None,
                    message: "give the path of a measurement file".into(),
                });
            } else {
                // a refusal is shown below; the measurement shown (if any) stays
                let _ = self.measured.load(&p);
            }
        }
        if let Some(e) = &self.measured.error {
            ui.colored_label(colors::ERROR, format!("refused: {e}"));
        }
        ui.separator();
        let Some(m) = self.measured.loaded.clone() else {
            ui.weak("no measurement loaded");
            return;
        };
        let signals: Vec<&str> = m.signals().iter().map(|s| s.name()).collect();
        ui.label(format!(
            "{}: {} samples, t = {:.4} … {:.4} s; {}",
            m.label(),
            m.t.len(),
            m.t.first().copied().unwrap_or(0.0),
            m.t.last().copied().unwrap_or(0.0),
            signals.join(", ")
        ))
        .on_hover_text(&m.origin);
        ui.weak("drawn as grey dots in the panes of z, p1 − p2 (both pressures measured), v_z, y and p_a");
        self.measured_factors_ui(ui, &m);
    }

    /// The measurement's factors beside the model's, for each finished move of the run shown.
    fn measured_factors_ui(&self, ui: &mut egui::Ui, m: &Measurement) {
        ui.add_space(4.0);
        ui.strong("Quality factors: model (the run shown) and measurement");
        if m.column(SignalId::Z).is_none() {
            ui.weak("no z column: the measurement has no quality factors");
            return;
        }
        // the finished moves, and the one in progress (its factors so far)
        let mut moves = self.core.run.log.moves.clone();
        let open = self.core.run.runner.current_move();
        moves.extend(open);
        if moves.is_empty() {
            ui.weak("no move yet: play the scenario the measurement was taken with (e.g. the paper's move) to compare");
            return;
        }
        let mm = move_factors(m, &moves);
        let last = moves.len() - 1;
        for (i, (mv, x)) in moves.iter().zip(&mm).enumerate().rev().take(3) {
            let from = mv.from.map_or("-".to_string(), |f| f.to_string());
            let in_progress = open.is_some() && i == last;
            let so_far = if in_progress {
                ", in progress: the model's factors so far"
            } else {
                ""
            };
            ui.label(format!(
                "move {from} → {} ({:.4} … {:.4} s, {} measured samples{so_far})",
                mv.to, mv.t_start, mv.t_end, x.samples
            ));
            egui::Grid::new(("measured factors", mv.t_start.to_bits()))
                .striped(true)
                .show(ui, |ui| {
                    for h in ["", "model", "measured", "measured − model"] {
                        ui.strong(h);
                    }
                    ui.end_row();
                    for r in &ROWS {
                        ui.label(format!("{} [{}]", r.symbol, r.unit))
                            .on_hover_text(r.name);
                        // the model's factor once its move has settled; else why not, as
                        // the Quality factors panel says it
                        let model = mv.factor(r);
                        ui.label(model.map_or_else(
                            || crate::core::not_defined(mv, !in_progress).to_string(),
                            |v| format!("{v:.*}", r.decimals),
                        ));
                        match &x.factors {
                            Some(q) => {
                                let v = (r.get)(q);
                                ui.label(RichText::new(format!("{v:.*}", r.decimals)).strong());
                                ui.label(model.map_or("–".into(), |m| {
                                    format!("{:+.*}", r.decimals, v - m)
                                }));
                            }
                            None => {
                                ui.label("–");
                                ui.label("–");
                            }
                        }
                        ui.end_row();
                    }
                });
            if x.factors.is_none() {
                ui.weak("fewer than 2 measured samples in this move: no measured factors");
            }
        }
        ui.weak(format!(
            "measured z filtered by a centred {:.0} ms moving average before its factors are taken (the rules of the model's factors)",
            FILTER_WINDOW * 1e3
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join("tests/data")
            .join(name)
    }

    #[test]
    fn a_good_file_gives_points_in_display_units_and_a_bad_one_its_place() {
        let mut p = MeasuredPanel::default();
        p.load(&data("rig_no_damper.csv")).unwrap();
        let m = p.loaded.clone().unwrap();
        let z = pane_points(&m, Series::Z, f64::NEG_INFINITY, f64::INFINITY);
        assert_eq!(z.len(), m.t.len());
        // z in mm
        assert!((z[0][1] - m.column(SignalId::Z).unwrap()[0] * 1e3).abs() < 1e-12);
        assert!(pane_points(&m, Series::Y, 0.0, 1.0).is_empty());
        // a refused file keeps the measurement shown and says where
        let e = p.load(&data("bad_nan.csv")).unwrap_err();
        assert!(e.line.is_some() && e.column.is_some(), "{e}");
        assert!(p.loaded.is_some());
        assert!(p.error.is_some());
        let files = csv_files(&[&data("")]);
        assert!(files.iter().any(|f| f.ends_with("rig_no_damper.csv")));
    }
}

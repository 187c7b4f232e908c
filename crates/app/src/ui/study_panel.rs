//! The Study panel (S, toolbar "Study"): a parameter, a range and N, linear or log, the
//! scenario; Run / Cancel. The study runs behind the window ([`crate::study::job`]) and
//! its points fill the curves of the quality factors chosen as they finish, with the paper's
//! value and the current one marked, failed runs drawn as such with their error, and a
//! progress bar. Clicking a point runs it again with the window's sampling and pins it.

use eframe::egui::{self, RichText};
use egui_plot::{
    AxisHints, GridMark, HLine, Line, LineStyle, MarkerShape, Plot, PlotPoint, PlotPoints, Points,
    VLine,
};

use super::HydroUi;
use crate::core::Notice;
use crate::study::job::{threads, Job, Wake};
use crate::study::pin::PinJob;
use crate::study::setup::{fmt_display, unit_of, Kind, ScenarioChoice, Setup, MAX_N};
use hydropos_core::analysis::paper::{FactorRow, PAPER_DAMPER, PAPER_NO_DAMPER, ROWS};
use hydropos_core::analysis::quality::QualityFactors;
use hydropos_core::study::run::{CaseError, Row};
use hydropos_palette::ui as colors;

/// How near the pointer must be to a point to hover or click it [points].
const PICK_PX: f32 = 10.0;

/// The Study panel's state.
pub struct StudyPanel {
    pub open: bool,
    pub setup: Setup,
    /// The study running or last run.
    pub job: Option<Job>,
    /// Why the form was refused, or what the last click did.
    pub message: Option<Notice>,
    /// Which of [`ROWS`] are plotted.
    pub factors_on: [bool; ROWS.len()],
    /// A point being run to be pinned.
    pub pin_job: Option<PinJob>,
    /// Threads a study gets (default: every core but one).
    pub threads: usize,
    /// Where each finished point was drawn in the last frame, in the first plot: (plan
    /// index, screen position) — what a click picks from (tests click there too).
    pub point_positions: Vec<(usize, egui::Pos2)>,
    /// Each factor plot's data area in the last frame, top to bottom.
    pub plot_frames: Vec<egui::Rect>,
    /// The names of the paper's two scenarios (their factors are marked).
    paper_names: [String; 2],
    /// The limits of the tolerance study running or last run.
    pub specs: Vec<hydropos_core::study::spec::Spec>,
}

impl Default for StudyPanel {
    fn default() -> Self {
        Self {
            open: false,
            setup: Setup::default(),
            job: None,
            message: None,
            factors_on: [true; ROWS.len()],
            pin_job: None,
            threads: threads(),
            point_positions: Vec::new(),
            plot_frames: Vec::new(),
            paper_names: [
                paper_name(ScenarioChoice::PaperNoDamper),
                paper_name(ScenarioChoice::PaperDamper),
            ],
            specs: Vec::new(),
        }
    }
}

/// The first move's factors of a row, or why it has none.
pub fn row_factors(row: &Row) -> Result<QualityFactors, String> {
    match &row.outcome {
        Ok(moves) => match moves.first() {
            Some(m) => m
                .settled_factors()
                .copied()
                .ok_or_else(|| format!("no factors: {}", m.outcome.why_no_factors())),
            None => Err("the run made no move (the scenario commands none)".into()),
        },
        Err(e) => Err(e.to_string()),
    }
}

/// A plot axis's grid marks.
type Spacer = Box<dyn Fn(egui_plot::GridInput) -> Vec<GridMark>>;

/// The height of the parameter's axis title under the last factor pane [points].
const X_TITLE_H: f32 = 18.0;

/// A grid of round steps (1, 2, 2.5, 5 × 10^k) with about `labels` labelled marks across
/// the axis, and fifths between them: an engineer reads a value off between two labels.
fn round_spacer(labels: f64) -> Spacer {
    egui_plot::uniform_grid_spacer(move |input: egui_plot::GridInput| {
        let span = (input.bounds.1 - input.bounds.0).abs().max(1e-300);
        let raw = span / labels;
        let p = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 2.5, 5.0, 10.0]
            .into_iter()
            .map(|m| m * p)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * p);
        [step / 5.0, step, step * 5.0]
    })
}

/// Marks of a log axis (the values are log10 of the parameter): 1, 2 and 5 of each decade
/// labelled, the other digits as grid lines.
fn log_spacer() -> Spacer {
    Box::new(|input: egui_plot::GridInput| {
        let (a, b) = (
            input.bounds.0.min(input.bounds.1),
            input.bounds.0.max(input.bounds.1),
        );
        let mut marks = Vec::new();
        let (k0, k1) = (a.floor() as i32 - 1, b.ceil() as i32 + 1);
        for k in k0.clamp(-320, 320)..=k1.clamp(-320, 320) {
            for d in 1..=9 {
                let x = k as f64 + (d as f64).log10();
                if x >= a && x <= b {
                    // the step size decides which marks get a label (wider: labelled first)
                    let step_size = match d {
                        1 => 1.0,
                        2 | 5 => 0.3,
                        _ => 0.05,
                    };
                    marks.push(GridMark {
                        value: x,
                        step_size,
                    });
                }
            }
        }
        marks
    })
}

/// A value for an axis tick or a tooltip, with up to 4 significant digits.
fn fmt_tick(v: f64) -> String {
    if v.abs() < 1e-300 {
        "0".into()
    } else {
        fmt_display(v)
    }
}

impl HydroUi {
    /// The instrument bar's toggles of the Study panel and the Measurement window.
    pub(super) fn study_buttons(&mut self, ui: &mut egui::Ui) {
        let (mut study, mut measured) = (self.study.open, self.measured.open);
        ui.toggle_value(&mut study, "Study (S)").on_hover_text(
            "a quality factor against a parameter, run in the background; click a point to pin its run",
        );
        ui.toggle_value(&mut measured, "Measurement").on_hover_text(
            "load a measured CSV: its points in the plots, its factors beside the model's",
        );
        self.study.open = study;
        self.measured.open = measured;
    }

    /// Opens or closes the panel (S).
    pub fn toggle_study(&mut self) {
        self.study.open = !self.study.open;
    }

    /// Starts the study the form describes (the current one is cancelled), or says why not.
    pub fn start_study(&mut self, wake: Option<Wake>) {
        let current = self.core.played_scenario().cloned();
        match self.study.setup.build(self.core.params(), current.as_ref()) {
            Ok(study) => {
                self.study.message = None;
                self.study.specs = self.study.setup.specs().unwrap_or_default();
                self.study.job = Some(Job::start(study, self.study.threads, wake));
            }
            Err(e) => {
                self.study.message = Some(Notice {
                    text: e,
                    error: true,
                });
            }
        }
    }

    /// Takes in what the study and a point's run have finished (never waits).
    fn poll_study(&mut self, ctx: &egui::Context) {
        if let Some(job) = self.study.job.as_mut() {
            job.poll();
            if job.running() {
                // rows also wake the window; this keeps the progress bar's clock moving
                ctx.request_repaint_after(std::time::Duration::from_millis(200));
            }
        }
        let Some(pj) = self.study.pin_job.as_ref() else {
            return;
        };
        match pj.poll() {
            None => ctx.request_repaint_after(std::time::Duration::from_millis(50)),
            Some(Ok(run)) => {
                self.study.pin_job = None;
                let p = self.core.run.pins.pin(
                    &run.source,
                    run.history,
                    &run.log,
                    run.modes,
                    &run.params,
                    run.controls,
                    None,
                );
                let text = format!("pinned {} as {}: dashed in every pane", run.source, p.name);
                self.study.message = Some(Notice {
                    text: text.clone(),
                    error: false,
                });
                self.core.notice = Some(Notice { text, error: false });
            }
            Some(Err(e)) => {
                self.study.pin_job = None;
                self.study.message = Some(Notice {
                    text: format!("the point could not be pinned: {e}"),
                    error: true,
                });
            }
        }
    }

    /// Runs point `k` of the study shown again with the window's sampling and pins it.
    pub fn pin_study_point(&mut self, k: usize) {
        let Some(job) = self.study.job.as_ref() else {
            return;
        };
        let name = &job.study.plan.names[0];
        let u = unit_of(name);
        let Some(v) = job.study.plan.points.get(k).and_then(|p| p.first()) else {
            return;
        };
        let what = format!("{name} = {} {}", fmt_tick(u.from_si(*v)), u.symbol);
        self.study.message = Some(Notice {
            text: format!("running {what} to pin it …"),
            error: false,
        });
        self.study.pin_job = Some(PinJob::start(&job.study, k, what));
    }

    /// The panel, if open.
    pub(super) fn study_window(&mut self, ctx: &egui::Context) {
        self.poll_study(ctx);
        if !self.study.open {
            return;
        }
        let mut open = true;
        egui::Window::new("Study (S)")
            .open(&mut open)
            .default_pos(super::popup_pos(ctx, 640.0))
            .default_size([640.0, 640.0])
            .resizable(true)
            .show(ctx, |ui| {
                self.study_form_ui(ui);
                ui.separator();
                self.study_results_ui(ui);
            });
        self.study.open = open;
    }

    fn study_form_ui(&mut self, ui: &mut egui::Ui) {
        let params = self.core.params().clone();
        let before = self.study.setup.name.clone();
        let mut run = false;
        ui.horizontal_wrapped(|ui| {
            let s = &mut self.study.setup;
            ui.selectable_value(&mut s.kind, Kind::Sweep, "Sweep")
                .on_hover_text("the factors over a range of one parameter (sweep --vary NAME=LO:HI:N)");
            ui.selectable_value(&mut s.kind, Kind::Tolerance, "Tolerance study")
                .on_hover_text("runs with the parameter drawn about its value: the factors' spread and the share within a limit (sweep --samples)");
            ui.separator();
            ui.label("vary");
            egui::ComboBox::new("study parameter", "")
                .selected_text(&s.name)
                .height(420.0)
                .show_ui(ui, |ui| {
                    for (group, ps) in super::PARAM_GROUPS {
                        ui.label(RichText::new(*group).weak());
                        for (id, u) in ps.iter() {
                            ui.selectable_value(
                                &mut s.name,
                                id.name().to_string(),
                                u.label(id.name()),
                            )
                            .on_hover_text(id.spec().what);
                        }
                    }
                });
            let unit = s.unit().symbol;
            if s.kind == Kind::Tolerance {
                let value = params
                    .scalar(&s.name)
                    .map_or("?".to_string(), |v| fmt_display(s.unit().from_si(v)));
                ui.label(format!("normal about {value} {unit}, SD"));
                ui.add(egui::TextEdit::singleline(&mut s.sd).desired_width(60.0))
                    .on_hover_text(format!("the standard deviation [{unit}]"));
                ui.label(unit);
                ui.label("runs");
                ui.add(egui::DragValue::new(&mut s.runs).range(2..=MAX_N));
                ui.label("seed");
                ui.add(egui::DragValue::new(&mut s.seed))
                    .on_hover_text("the same seed draws the same values");
                ui.label("limit");
                ui.add(egui::TextEdit::singleline(&mut s.spec).desired_width(130.0))
                    .on_hover_text("e.g. deviation_mm<=2, overshoot_pct<=5 (comma separated; as sweep --spec)");
                return;
            }
            ui.label("from");
            ui.add(egui::TextEdit::singleline(&mut s.lo).desired_width(70.0))
                .on_hover_text(format!("LO [{unit}]"));
            ui.label("to");
            ui.add(egui::TextEdit::singleline(&mut s.hi).desired_width(70.0))
                .on_hover_text(format!("HI [{unit}]"));
            ui.label(unit);
            ui.label("values");
            ui.add(egui::DragValue::new(&mut s.n).range(2..=MAX_N))
                .on_hover_text("values, LO and HI included");
            ui.checkbox(&mut s.log, "log")
                .on_hover_text("spaced evenly in log (LO, HI > 0)");
        });
        if self.study.setup.name != before {
            self.study.setup.around(&params);
        }
        ui.horizontal_wrapped(|ui| {
            let has_current = self.core.played_scenario().is_some();
            ui.label("scenario");
            let s = &mut self.study.setup;
            egui::ComboBox::new("study scenario", "")
                .selected_text(s.scenario.label())
                .show_ui(ui, |ui| {
                    for c in ScenarioChoice::ALL {
                        let text = match (c, has_current) {
                            (ScenarioChoice::Current, true) => format!(
                                "{} ({})",
                                c.label(),
                                self.core.played_scenario_name().unwrap_or("")
                            ),
                            _ => c.label().to_string(),
                        };
                        ui.add_enabled_ui(c != ScenarioChoice::Current || has_current, |ui| {
                            ui.selectable_value(&mut s.scenario, c, text);
                        })
                        .response
                        .on_disabled_hover_text("no scenario was played since the last reset");
                    }
                });
            let running = self.study.job.as_ref().is_some_and(|j| j.running());
            if ui
                .add_enabled(!running, egui::Button::new(RichText::new("Run").strong()))
                .on_hover_text("run the study on background threads (the window goes on)")
                .clicked()
            {
                run = true;
            }
            if ui
                .add_enabled(running, egui::Button::new("Cancel"))
                .on_hover_text("start no more runs; those running finish")
                .clicked()
            {
                if let Some(j) = &self.study.job {
                    j.cancel();
                }
            }
            let t = self.study.threads;
            ui.weak(format!("{t} thread{}", if t == 1 { "" } else { "s" }))
                .on_hover_text("every core but one: the window keeps one for the live run");
        });
        if run {
            let ctx = ui.ctx().clone();
            let wake: Wake = std::sync::Arc::new(move || ctx.request_repaint());
            self.start_study(Some(wake));
        }
        if let Some(m) = &self.study.message {
            if m.error {
                ui.colored_label(colors::ERROR, &m.text);
            } else {
                ui.label(&m.text);
            }
        }
    }

    fn study_results_ui(&mut self, ui: &mut egui::Ui) {
        let Some(job) = self.study.job.as_ref() else {
            ui.weak("choose a parameter and a range, then Run; each point is one run of the scenario (its first move's quality factors); click a point to pin its run");
            return;
        };
        let total = job.total().max(1);
        let (done, failed) = (job.done(), job.failed());
        let state = if job.running() {
            if job.cancelled() {
                "cancelling"
            } else {
                "running"
            }
        } else if job.cancelled() {
            "cancelled"
        } else {
            "done"
        };
        ui.add(
            egui::ProgressBar::new(done as f32 / total as f32).text(format!(
                "{state}: {done} of {total} runs, {failed} failed, {:.1} s",
                job.elapsed()
            )),
        );
        if let Some(e) = &job.error {
            ui.colored_label(colors::ERROR, e);
        }
        if matches!(
            job.study.plan.kind,
            hydropos_core::study::vary::PlanKind::Random { .. }
        ) {
            super::study_tolerance::tolerance_results(ui, job, &self.study.specs);
            return;
        }
        let name = job.study.plan.names.first().cloned().unwrap_or_default();
        ui.horizontal_wrapped(|ui| {
            for (on, r) in self.study.factors_on.iter_mut().zip(&ROWS) {
                ui.checkbox(on, r.symbol).on_hover_text(r.label());
            }
            ui.separator();
            ui.colored_label(colors::STUDY_PAPER, "┃ paper's value");
            let same = self.paper_params.as_ref().and_then(|p| p.scalar(&name))
                == self.core.params().scalar(&name);
            if same {
                ui.colored_label(colors::STUDY_PAPER, "(current = paper's)");
            } else {
                ui.colored_label(colors::STUDY_CURRENT, "┃ current");
            }
            ui.colored_label(colors::ERROR, "┃ failed run");
            if self.study.paper_names.contains(&job.study.scenario.name) {
                ui.colored_label(colors::STUDY_PAPER, "╌ paper's factor");
            }
        });
        let chosen: Vec<&FactorRow> = ROWS
            .iter()
            .zip(self.study.factors_on)
            .filter(|(_, on)| *on)
            .map(|(r, _)| r)
            .collect();
        let failures: Vec<(f64, String)> = job
            .rows
            .iter()
            .flatten()
            .filter(|r| !matches!(r.outcome, Err(CaseError::NotRun)))
            .filter_map(|r| row_factors(r).err().map(|e| (r.values[0], e)))
            .collect();
        let list_h = if failures.is_empty() { 0.0 } else { 70.0 };
        let avail = ui.available_height() - list_h - 8.0;
        let n = chosen.len().max(1) as f32;
        // every plot's data area (the last one is taller by the parameter's axis title)
        let h = ((avail - X_TITLE_H) / n - ui.spacing().item_spacing.y).clamp(80.0, 220.0);
        let mut clicked = None;
        let mut positions = Vec::new();
        let mut frames = Vec::new();
        egui::ScrollArea::vertical()
            .id_salt("study plots")
            .max_height(avail.max(100.0))
            .show(ui, |ui| {
                for (i, r) in chosen.iter().enumerate() {
                    let last = i + 1 == chosen.len();
                    let (c, pos, frame) = self.factor_plot(ui, r, h, last);
                    frames.push(frame);
                    clicked = clicked.or(c);
                    if i == 0 {
                        positions = pos;
                    }
                }
            });
        self.study.point_positions = positions;
        self.study.plot_frames = frames;
        if !failures.is_empty() {
            let u = unit_of(&name);
            egui::ScrollArea::vertical()
                .id_salt("study failures")
                .max_height(list_h)
                .show(ui, |ui| {
                    for (v, e) in &failures {
                        ui.colored_label(
                            colors::ERROR,
                            format!("{name} = {} {}: {e}", fmt_tick(u.from_si(*v)), u.symbol),
                        );
                    }
                });
        }
        if let Some(k) = clicked {
            self.pin_study_point(k);
        }
    }

    /// One factor against the parameter, its data area `height` tall (the last plot also
    /// carries the parameter's axis title, and is taller by it, so that every plot gets the
    /// same value labels); the point clicked, where the points are, and the data area.
    fn factor_plot(
        &self,
        ui: &mut egui::Ui,
        r: &FactorRow,
        height: f32,
        last: bool,
    ) -> (Option<usize>, Vec<(usize, egui::Pos2)>, egui::Rect) {
        let Some(job) = self.study.job.as_ref() else {
            return (None, Vec::new(), egui::Rect::NOTHING);
        };
        let study = &job.study;
        let name = study.plan.names.first().cloned().unwrap_or_default();
        let u = unit_of(&name);
        let log = matches!(&study.plan.kind, hydropos_core::study::vary::PlanKind::Grid { log, .. } if log.first() == Some(&true));
        let x_of = |si: f64| {
            let v = u.from_si(si);
            if log {
                v.log10()
            } else {
                v
            }
        };
        // every planned value bounds the axis, so it does not jump as points come in
        let xs: Vec<f64> = study.plan.points.iter().map(|p| x_of(p[0])).collect();
        let (x0, x1) = xs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let pts: Vec<(usize, [f64; 2])> = job
            .rows
            .iter()
            .flatten()
            .filter_map(|row| {
                row_factors(row)
                    .ok()
                    .map(|q| (row.index, [x_of(row.values[0]), (r.get)(&q)]))
            })
            .collect();
        let failed: Vec<f64> = job
            .rows
            .iter()
            .flatten()
            .filter(|row| {
                !matches!(row.outcome, Err(CaseError::NotRun)) && row_factors(row).is_err()
            })
            .map(|row| x_of(row.values[0]))
            .collect();
        let paper = self.paper_params.as_ref().and_then(|p| p.scalar(&name));
        let current = self.core.params().scalar(&name);
        let paper_factor = if study.scenario.name == self.study.paper_names[0] {
            Some((r.get)(&PAPER_NO_DAMPER))
        } else if study.scenario.name == self.study.paper_names[1] {
            Some((r.get)(&PAPER_DAMPER))
        } else {
            None
        };
        let curve = if self.dark {
            colors::CURVE_DARK
        } else {
            colors::CURVE
        };
        let x_title = if log {
            format!("{name} [{}], log scale", u.symbol)
        } else {
            format!("{name} [{}]", u.symbol)
        };
        let x_label = move |m: GridMark, _: &std::ops::RangeInclusive<f64>| {
            fmt_tick(if log { 10f64.powf(m.value) } else { m.value })
        };
        let pad = 0.04 * (x1 - x0).abs().max(1e-12);
        let plot = Plot::new(("study", r.field))
            .height(if last { height + X_TITLE_H } else { height })
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .allow_boxed_zoom(false)
            .allow_double_click_reset(false)
            .show_x(false)
            .show_y(false)
            .include_x(x0 - pad)
            .include_x(x1 + pad)
            .x_grid_spacer(if log { log_spacer() } else { round_spacer(6.0) })
            .y_grid_spacer(round_spacer((height / 25.0).clamp(3.0, 8.0) as f64))
            .custom_x_axes(vec![AxisHints::new_x().formatter(x_label).label(if last {
                x_title
            } else {
                String::new()
            })])
            .custom_y_axes(vec![AxisHints::new_y()
                .formatter(|m, _| fmt_tick(m.value))
                .label(format!("{} [{}]", r.symbol, r.unit))
                .min_thickness(64.0)]);
        let line_pts: Vec<[f64; 2]> = pts.iter().map(|p| p.1).collect();
        let resp = plot.show(ui, |pui| {
            for x in &failed {
                pui.vline(VLine::new("failed run", *x).color(colors::ERROR).width(1.5));
            }
            if let Some(v) = paper {
                pui.vline(
                    VLine::new("paper's value", x_of(v))
                        .color(colors::STUDY_PAPER)
                        .width(1.5),
                );
            }
            if let Some(v) = current.filter(|c| Some(*c) != paper) {
                pui.vline(
                    VLine::new("current", x_of(v))
                        .color(colors::STUDY_CURRENT)
                        .width(1.5),
                );
            }
            if let Some(y) = paper_factor {
                pui.hline(
                    HLine::new("paper's factor", y)
                        .color(colors::STUDY_PAPER)
                        .style(LineStyle::dashed_loose()),
                );
            }
            if line_pts.len() >= 2 {
                pui.line(
                    Line::new(r.symbol, PlotPoints::from(line_pts.clone()))
                        .color(curve)
                        .width(1.5),
                );
            }
            pui.points(
                Points::new(r.symbol, PlotPoints::from(line_pts.clone()))
                    .color(curve)
                    .shape(MarkerShape::Circle)
                    .filled(true)
                    .radius(4.0),
            );
        });
        let positions: Vec<(usize, egui::Pos2)> = pts
            .iter()
            .map(|(k, p)| {
                (
                    *k,
                    resp.transform
                        .position_from_point(&PlotPoint::new(p[0], p[1])),
                )
            })
            .collect();
        let near = resp.response.hover_pos().and_then(|pos| {
            positions
                .iter()
                .map(|(k, q)| (*k, q.distance(pos)))
                .filter(|(_, d)| *d <= PICK_PX)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(k, _)| k)
        });
        let mut clicked = None;
        if let Some(k) = near {
            if let Some((_, p)) = pts.iter().find(|(i, _)| *i == k) {
                let v = study.plan.points[k][0];
                let text = format!(
                    "{name} = {} {}: {} = {:.*} {}\nclick: pin this run",
                    fmt_tick(u.from_si(v)),
                    u.symbol,
                    r.symbol,
                    r.decimals,
                    p[1],
                    r.unit
                );
                let resp2 = resp.response.clone().on_hover_text_at_pointer(text);
                if resp2.clicked() {
                    clicked = Some(k);
                }
            }
        }
        let frame = *resp.transform.frame();
        (clicked, positions, frame)
    }
}

/// The scenario name of a paper's move (to mark the paper's factors).
fn paper_name(c: ScenarioChoice) -> String {
    c.file()
        .and_then(hydropos_core::scenario::builtin)
        .map(|s| s.name)
        .unwrap_or_default()
}

//! The program's egui interface: toolbar, controls, parameter panel, the 3D view, the plot
//! panes and the help overlay. It only reads the [`AppCore`] and pushes [`Command`]s.

use eframe::egui::{self, Color32, Key, RichText, Sense};
use egui_plot::{HLine, Line, Plot, PlotPoints, VLine};

use super::core::{factor_rows, scale_label, AppCore, Command, TIME_SCALES};
use super::history::Series;
use crate::model::geometry::Target;
use crate::model::params::spec_of;
use crate::render::callback::SceneCallback;
use crate::render::RenderStyle;
use crate::scene::{colormap, Camera, CameraPreset, SceneState};
use crate::sim::ControlChange;

/// Parameters offered in the panel: name, display unit, factor from display unit to SI.
pub const PANEL_PARAMS: &[(&str, &str, f64)] = &[
    ("p0", "MPa", 1e6),
    ("F_c", "N", 1.0),
    ("m", "kg", 1.0),
    ("A", "cm²", 1e-4),
    ("E_c", "MPa", 1e6),
    ("R_th", "Pa^0.5 s/m³", 1.0),
    ("R_l", "Pa s/m³", 1.0),
    ("x0", "mm", 1e-3),
    ("b", "mm", 1e-3),
    ("l", "mm", 1e-3),
    ("l_h", "mm", 1e-3),
    ("x_h", "mm", 1e-3),
    ("eta", "Pa s", 1.0),
];

/// How the plots choose their time range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PlotRange {
    /// The last few seconds of simulated time.
    Follow,
    /// Everything since the start.
    Full,
    /// Wherever the user zoomed or dragged.
    Free,
}

/// What is remembered between runs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Persisted {
    pub camera: Camera,
    pub preset: CameraPreset,
    pub dark: bool,
    pub range: PlotRange,
    pub follow_window_s: f64,
    pub scale_index: usize,
    pub damper: bool,
}

/// The interface state around the core.
pub struct HydroUi {
    pub core: AppCore,
    pub camera: Camera,
    pub preset: CameraPreset,
    pub dark: bool,
    pub range: PlotRange,
    pub follow_window_s: f64,
    pub show_help: bool,
    /// Whether the window's GPU resources for the 3D view are installed.
    pub gpu_ready: bool,
    /// What draws the 3D view (adapter and multisampling), shown in the status line.
    pub renderer: Option<String>,
    /// P was pressed: save the plots at the end of this frame's plot pane.
    save_plots_requested: bool,
    sleeve_slider: f64,
    param_text: Vec<String>,
    scenario_choice: String,
    reset_target: Target,
    theme_applied: Option<bool>,
}

impl HydroUi {
    pub fn new(core: AppCore) -> Self {
        let camera = core.scene.camera(CameraPreset::Section);
        let param_text = param_texts(&core.params);
        Self {
            sleeve_slider: core.controls().sleeve_deg,
            core,
            camera,
            preset: CameraPreset::Section,
            dark: true,
            range: PlotRange::Follow,
            follow_window_s: 0.5,
            show_help: false,
            gpu_ready: false,
            renderer: None,
            save_plots_requested: false,
            param_text,
            scenario_choice: "paper_no_damper.toml".into(),
            reset_target: Target::T3,
            theme_applied: None,
        }
    }

    pub fn persisted(&self) -> Persisted {
        Persisted {
            camera: self.camera,
            preset: self.preset,
            dark: self.dark,
            range: self.range,
            follow_window_s: self.follow_window_s,
            scale_index: self.core.scale_index,
            damper: self.core.controls().damper,
        }
    }

    pub fn restore(&mut self, p: &Persisted) {
        self.camera = p.camera;
        self.preset = p.preset;
        self.dark = p.dark;
        self.range = p.range;
        self.follow_window_s = p.follow_window_s.clamp(0.01, 100.0);
        self.core.push(Command::SetTimeScale(p.scale_index));
        if p.damper {
            self.core
                .push(Command::Control(ControlChange::Damper(true)));
        }
    }

    fn push(&mut self, c: Command) {
        self.core.push(c);
    }

    /// One frame of the whole interface.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let dt = ui.input(|i| i.stable_dt) as f64;
        self.core.frame(dt);
        if self.theme_applied.is_none() {
            install_fonts(ui.ctx());
        }
        if self.theme_applied != Some(self.dark) {
            ui.ctx().set_visuals(if self.dark {
                egui::Visuals::dark()
            } else {
                egui::Visuals::light()
            });
            self.theme_applied = Some(self.dark);
        }
        self.keys(ui);
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar_ui(ui));
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(250.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls_ui(ui));
            });
        egui::Panel::bottom("plots")
            .resizable(true)
            .default_size(330.0)
            .show(ui, |ui| self.plots_ui(ui));
        egui::CentralPanel::default().show(ui, |ui| self.view_ui(ui));
        if self.show_help {
            let mut open = true;
            egui::Window::new("Help — keyboard shortcuts (F1)")
                .open(&mut open)
                .collapsible(false)
                .show(ui.ctx(), help_ui);
            self.show_help = open;
        }
        if self.core.playing {
            ui.ctx().request_repaint();
        }
    }

    fn keys(&mut self, ui: &egui::Ui) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        let pressed = |k: Key| ui.input(|i| i.key_pressed(k));
        if pressed(Key::Space) {
            self.push(Command::TogglePlay);
        }
        if pressed(Key::ArrowRight) {
            self.push(Command::StepFrame);
        }
        if pressed(Key::ArrowUp) {
            self.push(Command::StepMs);
        }
        for (k, t) in [
            (Key::Num1, Target::T1),
            (Key::Num2, Target::T2),
            (Key::Num3, Target::T3),
            (Key::Num4, Target::T4),
        ] {
            if pressed(k) {
                self.push(Command::Control(ControlChange::Target(t)));
                self.sleeve_slider = t.detent_deg();
            }
        }
        if pressed(Key::V) {
            self.push(Command::Control(ControlChange::ReverseValves));
        }
        if pressed(Key::R) {
            let t = self.core.target().unwrap_or(self.reset_target);
            self.push(Command::Reset(t));
        }
        if pressed(Key::Minus) {
            let i = (self.core.scale_index + 1).min(TIME_SCALES.len() - 1);
            self.push(Command::SetTimeScale(i));
        }
        if pressed(Key::Plus) || pressed(Key::Equals) {
            self.push(Command::SetTimeScale(
                self.core.scale_index.saturating_sub(1),
            ));
        }
        if pressed(Key::F1) {
            self.show_help = !self.show_help;
        }
        if pressed(Key::P) {
            self.save_plots_requested = true;
        }
    }

    /// The Record button and, while recording, the file, the recorded span and its size.
    fn record_ui(&mut self, ui: &mut egui::Ui) {
        match self.core.recorder.as_ref().map(|r| r.status()) {
            None => {
                if ui
                    .button("Record")
                    .on_hover_text("save the run as a Rerun .rrd under recordings/")
                    .clicked()
                {
                    self.push(Command::StartRecording);
                }
            }
            Some(st) => {
                if ui.button("Stop recording").clicked() {
                    self.push(Command::StopRecording);
                }
                let file = st
                    .path
                    .as_ref()
                    .and_then(|p| p.file_name())
                    .map_or("".into(), |f| f.to_string_lossy());
                let text = format!(
                    "recording {file}: {:.3} s, {:.1} MB",
                    st.span(),
                    st.bytes as f64 / 1e6
                );
                match &st.error {
                    Some(e) => ui.colored_label(
                        Color32::from_rgb(220, 60, 60),
                        format!("{text} — failed: {e}"),
                    ),
                    None => ui.colored_label(Color32::from_rgb(220, 60, 60), text),
                };
            }
        }
    }

    fn toolbar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let play = if self.core.playing { "Pause" } else { "Play" };
            if ui.button(play).on_hover_text("Space").clicked() {
                self.push(Command::TogglePlay);
            }
            if ui.button("Step frame").on_hover_text("→").clicked() {
                self.push(Command::StepFrame);
            }
            if ui.button("Step 1 ms").on_hover_text("↑").clicked() {
                self.push(Command::StepMs);
            }
            ui.separator();
            let mut idx = self.core.scale_index;
            egui::ComboBox::new("time scale", "speed")
                .selected_text(scale_label(self.core.time_scale()))
                .show_ui(ui, |ui| {
                    for (i, s) in TIME_SCALES.iter().enumerate() {
                        ui.selectable_value(&mut idx, i, scale_label(*s));
                    }
                });
            if idx != self.core.scale_index {
                self.push(Command::SetTimeScale(idx));
            }
            ui.separator();
            egui::ComboBox::new("reset target", "reset at")
                .selected_text(format!("target {}", self.reset_target))
                .show_ui(ui, |ui| {
                    for t in Target::ALL {
                        ui.selectable_value(&mut self.reset_target, t, format!("target {t}"));
                    }
                });
            if ui
                .button("Reset")
                .on_hover_text(
                    "back to the steady state at the chosen target (R: at the active target)",
                )
                .clicked()
            {
                self.push(Command::Reset(self.reset_target));
            }
            ui.separator();
            egui::ComboBox::new("scenario", "scenario")
                .selected_text(self.scenario_choice.clone())
                .show_ui(ui, |ui| {
                    for (name, _) in crate::scenario::BUILTIN {
                        ui.selectable_value(&mut self.scenario_choice, name.to_string(), *name);
                    }
                });
            if ui.button("Play scenario").clicked() {
                self.push(Command::LoadScenario(self.scenario_choice.clone()));
            }
            ui.separator();
            self.record_ui(ui);
            ui.separator();
            let theme = if self.dark {
                "Light theme"
            } else {
                "Dark theme"
            };
            if ui.button(theme).clicked() {
                self.dark = !self.dark;
            }
            if ui.button("Help (F1)").clicked() {
                self.show_help = !self.show_help;
            }
        });
        ui.horizontal_wrapped(|ui| {
            let c = &self.core;
            ui.label(format!("t = {:.4} s", c.time()));
            ui.separator();
            let want = c.time_scale();
            match c.real_time_factor() {
                Some(r) if c.playing => {
                    let text = format!(
                        "real-time factor {} (asked {})",
                        fmt_factor(r),
                        scale_label(want)
                    );
                    if c.lagging || r < 0.9 * want {
                        ui.colored_label(
                            Color32::from_rgb(230, 120, 40),
                            format!("{text}: the simulation cannot keep up"),
                        );
                    } else {
                        ui.label(text);
                    }
                }
                _ => {
                    ui.label(format!(
                        "{} at {}",
                        if c.playing { "playing" } else { "paused" },
                        scale_label(want)
                    ));
                }
            }
            ui.separator();
            match c.target() {
                Some(t) => ui.label(format!("active target {t}")),
                None => {
                    ui.label("no active target (sleeve between detents or valves not one-open)")
                }
            };
            if let Some(name) = c.scenario_name() {
                ui.separator();
                ui.label(format!("scenario: {name}"));
            }
            if let Some(r) = &self.renderer {
                ui.separator();
                ui.weak(r);
            }
            if let Some(n) = &c.notice {
                ui.separator();
                if n.error {
                    ui.colored_label(Color32::from_rgb(235, 80, 80), &n.text);
                } else {
                    ui.label(&n.text);
                }
            }
        });
    }

    fn controls_ui(&mut self, ui: &mut egui::Ui) {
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
                    if done { "(finished)" } else { "(so far)" }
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
            for (k, (name, unit, factor)) in PANEL_PARAMS.iter().enumerate() {
                let hover =
                    spec_of(name).map_or(String::new(), |s| format!("{} ({})", s.what, s.rule));
                ui.label(format!("{name} [{unit}]")).on_hover_text(hover);
                let r = ui.add(
                    egui::TextEdit::singleline(&mut self.param_text[k])
                        .desired_width(90.0)
                        .id_salt(("param", *name)),
                );
                if r.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter)) {
                    sets.push((k, *name, *factor));
                }
                ui.end_row();
            }
        });
        for (k, name, factor) in sets {
            match self.param_text[k].trim().parse::<f64>() {
                Ok(v) => self.push(Command::SetParam(name.to_string(), v * factor)),
                Err(_) => {
                    self.core.notice = Some(super::core::Notice {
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

    fn plots_ui(&mut self, ui: &mut egui::Ui) {
        let mut save = std::mem::take(&mut self.save_plots_requested);
        ui.horizontal(|ui| {
            ui.label("Time axis:");
            ui.selectable_value(&mut self.range, PlotRange::Follow, "follow");
            ui.selectable_value(&mut self.range, PlotRange::Full, "full history");
            ui.selectable_value(&mut self.range, PlotRange::Free, "free (zoom/drag)");
            if self.range == PlotRange::Follow {
                ui.add(
                    egui::DragValue::new(&mut self.follow_window_s)
                        .range(0.01..=100.0)
                        .speed(0.01)
                        .suffix(" s window"),
                );
            }
            ui.label(format!("{} samples", self.core.history.len()));
            if ui
                .button("Save PNG")
                .on_hover_text("the five plots over the time range shown, as one PNG figure in the recordings folder")
                .clicked()
            {
                save = true;
            }
        });
        let now = self.core.time();
        let (t0, t1) = match self.range {
            PlotRange::Follow => {
                let t0 = (now - self.follow_window_s).max(0.0);
                (t0, now.max(t0 + 1e-3))
            }
            PlotRange::Full | PlotRange::Free => (0.0, now.max(1e-3)),
        };
        let latest = self.core.latest_factors();
        let link = egui::Id::unique("time axis");
        let n = Series::ALL.len() as f32;
        let h = ((ui.available_height() - 8.0 * n) / n).max(40.0);
        let width_px = ui.available_width().max(50.0) as usize;
        // The time range the plots show (the free view's comes from the plots themselves).
        let mut shown = (t0, t1);
        for s in Series::ALL {
            let mut plot = Plot::new(s.title())
                .height(h)
                .link_axis(link, [true, false])
                .link_cursor(link, [true, false])
                .legend(egui_plot::Legend::default())
                .allow_scroll(false)
                .auto_bounds([false, true]);
            for y in s.min_y_span() {
                plot = plot.include_y(y);
            }
            if s != Series::Pa {
                plot = plot.show_axes([false, true]);
            }
            let range = self.range;
            let (vis0, vis1) = (t0, t1);
            let history = &self.core.history;
            let shown = &mut shown;
            plot.show(ui, |pui| {
                let (a, b) = if range == PlotRange::Free {
                    let r = pui.plot_bounds().range_x();
                    (*r.start(), *r.end())
                } else {
                    pui.set_plot_bounds_x(vis0..=vis1);
                    (vis0, vis1)
                };
                *shown = (a, b);
                let pts = history.decimated(s, a, b, width_px);
                pui.line(Line::new(s.title(), PlotPoints::from(pts)).width(1.5));
                if s == Series::Z {
                    if let Some((m, _)) = latest {
                        let zt = m.z_target * 1e3;
                        let travel = (m.z_end - m.z_start).abs() * 1e3;
                        let band = 0.02 * travel;
                        let zf = m.z_end * 1e3;
                        pui.hline(HLine::new("target", zt).color(Color32::from_rgb(120, 200, 120)));
                        pui.hline(HLine::new("2 % band", zf + band).color(Color32::GRAY));
                        pui.hline(HLine::new("2 % band", zf - band).color(Color32::GRAY));
                        let f = m.factors;
                        if f.time_constant_ms.is_finite() {
                            pui.vline(
                                VLine::new("T", m.t_start + f.time_constant_ms * 1e-3)
                                    .color(Color32::from_rgb(230, 170, 60)),
                            );
                        }
                        if f.setting_time_ms > 0.0 {
                            pui.vline(
                                VLine::new("t_p", m.t_start + f.setting_time_ms * 1e-3)
                                    .color(Color32::from_rgb(200, 120, 220)),
                            );
                        }
                        if f.overshoot_pct > 0.0 {
                            let dir = (m.z_target - m.z_start).signum();
                            let peak = zf + dir * f.overshoot_pct * 1e-2 * travel;
                            pui.hline(
                                HLine::new("overshoot", peak).color(Color32::from_rgb(230, 90, 90)),
                            );
                        }
                    }
                }
            });
        }
        if save {
            self.save_plots(shown);
        }
    }

    /// Writes the five plots over `range` [s] as one PNG in the recordings folder and says
    /// where (or why not).
    fn save_plots(&mut self, (t0, t1): (f64, f64)) {
        let dir = self.core.record_dir.clone();
        let path = crate::record::stamped_path(&dir, "plots", "png");
        let panes: Vec<crate::plot::Pane> = Series::ALL
            .iter()
            .map(|&s| crate::plot::Pane {
                title: s.title().to_string(),
                points: self.core.history.decimated(s, t0, t1, 1400),
                include_y: s.min_y_span().to_vec(),
            })
            .collect();
        let title = format!(
            "hydropos, t = {t0:.4} .. {t1:.4} s{}",
            self.core
                .scenario_name()
                .map_or(String::new(), |n| format!(", scenario {n}"))
        );
        let r = std::fs::create_dir_all(&dir)
            .map_err(|e| anyhow::anyhow!("cannot create the folder `{}`: {e}", dir.display()))
            .and_then(|()| crate::plot::write_panes_figure(&path, &title, &panes));
        let error = r.is_err();
        self.core.notice = Some(super::core::Notice {
            text: match r {
                Ok(()) => format!("saved the plots to {}", path.display()),
                Err(e) => format!("the plots were not saved: {e:#}"),
            },
            error,
        });
    }

    fn view_ui(&mut self, ui: &mut egui::Ui) {
        let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        if resp.dragged_by(egui::PointerButton::Primary) {
            let d = resp.drag_delta();
            self.camera.orbit(-d.x as f64 * 0.01, d.y as f64 * 0.01);
        }
        if resp.dragged_by(egui::PointerButton::Secondary)
            || resp.dragged_by(egui::PointerButton::Middle)
        {
            let d = resp.drag_delta();
            let hgt = rect.height().max(1.0) as f64;
            self.camera.pan(d.x as f64 / hgt, d.y as f64 / hgt);
        }
        if resp.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y) as f64;
            if scroll != 0.0 {
                self.camera.zoom((-scroll * 0.003).exp());
            }
        }
        if resp.double_clicked() {
            self.camera = self.core.scene.camera(self.preset);
        }
        let snap = self.core.snapshot();
        let state = SceneState::from_snapshot(&self.core.scene, &snap);
        let painter = ui.painter_at(rect);
        if self.gpu_ready {
            let ppp = ui.ctx().pixels_per_point();
            let cb = SceneCallback {
                state: state.clone(),
                camera: self.camera,
                style: if self.dark {
                    RenderStyle::dark()
                } else {
                    RenderStyle::light()
                },
                size_px: [
                    (rect.width() * ppp).round().max(1.0) as u32,
                    (rect.height() * ppp).round().max(1.0) as u32,
                ],
                scene: self.core.scene.clone(),
                generation: self.core.scene_generation,
            };
            painter.add(eframe::egui_wgpu::Callback::new_paint_callback(rect, cb));
        } else {
            painter.rect_filled(rect, 0.0, Color32::from_gray(30));
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "the 3D view needs the wgpu renderer (start the program with a window)",
                egui::FontId::proportional(14.0),
                Color32::LIGHT_GRAY,
            );
        }
        legend_ui(&painter, rect, &state, self.core.controls().damper);
    }
}

/// Adds DejaVu Sans (shipped in assets/fonts) behind egui's fonts for the symbols the
/// interface uses (→ ↑ − δ Δ ° ² ³ ×).
pub fn install_fonts(ctx: &egui::Context) {
    let mut defs = egui::FontDefinitions::default();
    defs.font_data.insert(
        "dejavu".into(),
        std::sync::Arc::new(egui::FontData::from_static(include_bytes!(
            "../../assets/fonts/DejaVuSans.ttf"
        ))),
    );
    for fam in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        defs.families.entry(fam).or_default().push("dejavu".into());
    }
    ctx.set_fonts(defs);
}

fn fmt_factor(r: f64) -> String {
    if r >= 0.95 {
        format!("{r:.2}×")
    } else {
        format!("1/{:.0}×", 1.0 / r.max(1e-9))
    }
}

fn param_texts(p: &crate::model::Params) -> Vec<String> {
    PANEL_PARAMS
        .iter()
        .map(|(n, _, f)| p.scalar(n).map_or(String::new(), |v| format!("{}", v / f)))
        .collect()
}

/// The pressure colour bar (MPa), the spool magnification and the arrow scale, over the view.
fn legend_ui(painter: &egui::Painter, rect: egui::Rect, state: &SceneState, damper: bool) {
    let map = state.pressure_map;
    let bar = egui::Rect::from_min_size(
        egui::pos2(rect.right() - 70.0, rect.top() + 30.0),
        egui::vec2(16.0, (rect.height() - 90.0).clamp(40.0, 260.0)),
    );
    let steps = 48;
    let text = Color32::from_gray(220);
    let bg = Color32::from_black_alpha(140);
    painter.rect_filled(
        egui::Rect::from_min_max(
            egui::pos2(bar.left() - 6.0, bar.top() - 24.0),
            egui::pos2(rect.right() - 4.0, bar.bottom() + 8.0),
        ),
        4.0,
        bg,
    );
    for k in 0..steps {
        let u0 = k as f32 / steps as f32;
        let u1 = (k + 1) as f32 / steps as f32;
        let c = colormap::viridis_srgb(1.0 - (u0 as f64 + 0.5 / steps as f64));
        let r = egui::Rect::from_min_max(
            egui::pos2(bar.left(), bar.top() + u0 * bar.height()),
            egui::pos2(bar.right(), bar.top() + u1 * bar.height()),
        );
        painter.rect_filled(
            r,
            0.0,
            Color32::from_rgb(
                (c[0] * 255.0) as u8,
                (c[1] * 255.0) as u8,
                (c[2] * 255.0) as u8,
            ),
        );
    }
    painter.text(
        egui::pos2(bar.left() - 2.0, bar.top() - 20.0),
        egui::Align2::LEFT_TOP,
        "p [MPa]",
        egui::FontId::proportional(12.0),
        text,
    );
    for (mpa, u) in map.legend_ticks_mpa() {
        let y = bar.bottom() - u as f32 * bar.height();
        painter.text(
            egui::pos2(bar.right() + 4.0, y),
            egui::Align2::LEFT_CENTER,
            format!("{mpa:.1}"),
            egui::FontId::proportional(11.0),
            text,
        );
    }
    let mut lines = vec![
        "section plane z = 0 (front half cut away)".to_string(),
        format!(
            "flow arrows: length grows with log |Q|, {:.0e} to {:.0e} m³/s",
            crate::scene::ARROW_Q_MIN,
            crate::scene::ARROW_Q_MAX
        ),
    ];
    if damper {
        lines.push(format!(
            "spool travel drawn ×{:.0}",
            state.spool_magnification
        ));
    } else {
        lines.push("damper off (grey)".into());
    }
    painter.text(
        egui::pos2(rect.left() + 8.0, rect.bottom() - 8.0),
        egui::Align2::LEFT_BOTTOM,
        lines.join("\n"),
        egui::FontId::proportional(12.0),
        text,
    );
}

/// Every shortcut, as shown by F1.
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space", "play / pause"),
    ("→", "step one frame (pauses)"),
    ("↑", "step 1 ms of simulated time (pauses)"),
    ("1 – 4", "choose a target: sleeve detent and its valve"),
    ("V", "reverse valves I and II"),
    ("R", "reset to the steady state at the active target"),
    ("− / +", "slower / faster on the time ladder"),
    (
        "P",
        "save the plots as a PNG figure (in the recordings folder)",
    ),
    ("F1", "this help"),
    ("mouse drag", "orbit the camera"),
    ("right or middle drag", "pan"),
    ("wheel", "zoom"),
    ("double-click", "reset the camera to its preset"),
];

fn help_ui(ui: &mut egui::Ui) {
    egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
        for (k, what) in SHORTCUTS {
            ui.label(RichText::new(*k).strong());
            ui.label(*what);
            ui.end_row();
        }
    });
    ui.separator();
    ui.label("Speed: the simulation advances by the frame's wall time × the time scale; when it cannot keep up, the real-time factor turns orange.");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn persisted_state_round_trips_through_json() {
        let core = AppCore::new(crate::model::Params::paper().unwrap(), Target::T3, false).unwrap();
        let mut ui = HydroUi::new(core);
        ui.dark = false;
        ui.range = PlotRange::Full;
        ui.camera.orbit(0.4, 0.2);
        let p = ui.persisted();
        let text = serde_json::to_string(&p).unwrap();
        let back: Persisted = serde_json::from_str(&text).unwrap();
        assert_eq!(back, p);
        let core = AppCore::new(crate::model::Params::paper().unwrap(), Target::T3, false).unwrap();
        let mut fresh = HydroUi::new(core);
        fresh.restore(&back);
        assert!(!fresh.dark);
        assert_eq!(fresh.camera, ui.camera);
        assert_eq!(fresh.range, PlotRange::Full);
    }
}

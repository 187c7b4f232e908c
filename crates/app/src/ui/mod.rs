//! The program's egui interface: toolbar, controls, parameter panel, the 3D view, the plot
//! panes and the help overlay. It only reads the [`AppCore`] and pushes [`Command`]s.
//!
//! - `toolbar`: the buttons along the top and the status line;
//! - `side_panel`: valves, sleeve, damper, camera, quality factors; `params_panel`: the
//!   parameters (a panel that owns its state and returns the commands it wants);
//! - `plots`: the plot panes beside the 3D view (a draggable split, remembered as a fraction
//!   of the width);
//! - `view3d`: the 3D cutaway and its legend;
//! - `help`: the shortcut overlay; `keys`: the shortcuts themselves;
//! - `timeline`: the history strip, the cursor and the event list; `plot_overlays`: the
//!   cursor, event ticks and pinned runs in the plots; `pins`: the comparison panel;
//! - `bondgraph`: the live bond graph panel (B), its hover texts and the probes' toggles;
//! - `modes`: the Modes panel (O): pole map, mode table, the modes along the run, and the
//!   mode animation in the cutaway.

mod bondgraph;
mod clip;
mod help;
mod keys;
// The Modes panel and the mode animation (issue 22).
pub mod modes;
// A measurement in the window (issue 12).
pub mod measured;
mod pins;
mod plot_overlays;
mod plots;
// Presentation mode (issue 11): its layout, keys' targets and the interface's scale.
mod present;
// The parameter panel: its own state, returning commands.
mod params_panel;
mod side_panel;
// The Study panel (issue 12).
pub mod study_panel;
pub mod study_tolerance;
mod timeline;
mod toolbar;
mod view3d;

use eframe::egui;

use super::core::{AppCore, Command};
use hydropos_core::sim::ControlChange;
use hydropos_scene::{Camera, CameraPreset, PressureColours};

pub use bondgraph::{BondPanel, Painted, PaintedText, View as BondView, MIN_TEXT as MIN_BOND_TEXT};
pub use help::SHORTCUTS;
pub use hydropos_core::model::params::PARAM_GROUPS;
pub use params_panel::{panel_params, param_source, ParamsPanel};
pub use plot_overlays::{event_markers, Marker};
pub use plots::{fmt_value, Hover, Pane, PlotState};
pub use present::{Present, PRESENT_PANES, PRESENT_ZOOM};
pub use side_panel::move_label;

/// The share of the width beside the controls the plots get on a first start: they stand at
/// the right of the 3D view, which keeps the drawing's near-square shape and gets over half
/// the window (issue 25: the cutaway is the centrepiece, readable from the back of a hall).
pub const DEFAULT_PLOT_FRACTION: f32 = 0.26;
/// The plots' narrowest width while the window has room for it \[points\]: three tick labels
/// and the pane titles fit.
pub const PLOTS_MIN_WIDTH: f32 = 260.0;
/// The controls panel's width on a first start \[points\].
pub const CONTROLS_WIDTH: f32 = 220.0;

const TOOLBAR_RECT_ID: &str = "hydropos.toolbar.rect";

/// Where the last frame drew the toolbar (with the status line) \[points\].
/// Where a pop-up window `width` wide first opens: at the window's right edge under the
/// toolbar, over the plots, so that it hides the cutaway's middle the least (issue 25: the
/// event list and the Study and Measurement windows opened over the drawing). It can be
/// dragged anywhere; egui remembers where.
pub fn popup_pos(ctx: &egui::Context, width: f32) -> egui::Pos2 {
    let screen = ctx.content_rect();
    egui::pos2(
        (screen.right() - width - 16.0).max(screen.left()),
        screen.top() + 80.0,
    )
}

/// The theme's visuals, dark or light: one place, so the window's clear colour is the panels'.
pub fn theme_visuals(dark: bool) -> egui::Visuals {
    if dark {
        egui::Visuals::dark()
    } else {
        egui::Visuals::light()
    }
}

pub fn toolbar_rect(ctx: &egui::Context) -> Option<egui::Rect> {
    ctx.data(|d| d.get_temp(egui::Id::unique(TOOLBAR_RECT_ID)))
}

/// A source of wall-clock time \[s\], for the real-time factor (tests give a slow one).
pub type WallClock = Box<dyn FnMut() -> f64>;
// The labelled cutaway (issue 11).
pub use view3d::{event_marks, ghost, legend_rects, view_rect};
pub use view3d::{labels_on, laid_out, set_labels_on, LaidOut};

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
    /// The camera is the preset's, framed to the view (refitted at every resize), not one
    /// the user turned (absent in older files: their camera is kept as it was).
    #[serde(default)]
    pub camera_framed: bool,
    pub preset: CameraPreset,
    pub dark: bool,
    pub range: PlotRange,
    pub follow_window_s: f64,
    pub scale_index: usize,
    pub damper: bool,
    /// The panes chosen (absent in files of older versions: the default ones).
    #[serde(default = "default_panes")]
    pub panes: Vec<Pane>,
    /// The plots' share of the width beside the controls (files of older versions had
    /// `plot_fraction`, a share of the height with the plots below: ignored, so they load
    /// with the plots beside the view at their default share).
    #[serde(default = "default_fraction")]
    pub plot_width: f32,
    /// The interface's scale (Ctrl+= / Ctrl+−), and the one while presenting.
    #[serde(default = "default_zoom")]
    pub ui_zoom: f32,
    #[serde(default = "default_present_zoom")]
    pub present_zoom: f32,
    /// The oil's colours: absolute or relative to the chambers' mean (absent in older
    /// files: absolute).
    #[serde(default)]
    pub pressure_colours: PressureColours,
}

fn default_zoom() -> f32 {
    1.0
}

fn default_present_zoom() -> f32 {
    present::PRESENT_ZOOM
}

fn default_panes() -> Vec<Pane> {
    Pane::DEFAULT.to_vec()
}

fn default_fraction() -> f32 {
    DEFAULT_PLOT_FRACTION
}

/// The interface state around the core.
pub struct HydroUi {
    pub core: AppCore,
    pub camera: Camera,
    pub preset: CameraPreset,
    /// The camera follows the preset's framing of the view (until the user turns, pans or
    /// zooms it), and what it was last framed for: the view's size and margins, the scene.
    pub camera_framed: bool,
    framed_for: Option<([u32; 2], [u32; 4], u64)>,
    pub dark: bool,
    /// The panels are not filled: the frame is cleared to their colour instead
    /// (`HydroApp::clear_color`, the real window; kittest clears to transparent, so there they
    /// are filled). On a software rasteriser every painted pixel runs egui's shader, and the
    /// panels' fills were a whole window of them, 40 % of its raster time
    /// (docs/speed-notebook.md).
    pub panels_on_clear: bool,
    /// How the oil is coloured by its pressure (the side panel's choice).
    pub pressure_colours: PressureColours,
    pub range: PlotRange,
    pub follow_window_s: f64,
    pub show_help: bool,
    /// Whether the window's GPU resources for the 3D view are installed.
    pub gpu_ready: bool,
    /// What draws the 3D view (adapter and multisampling), shown in the status line.
    pub renderer: Option<String>,
    /// The plot panes chosen, and the one maximised (if any).
    pub panes: Vec<Pane>,
    pub maximised: Option<Pane>,
    /// The plots' zoom, cursor and the like.
    pub plots: plots::PlotState,
    /// The plots' share of the width beside the controls (the split's position).
    pub plot_fraction: f32,
    /// The width the split was last laid out for: when the window changes size the split
    /// keeps its fraction.
    split_width: Option<f32>,
    /// Where the frame's wall time comes from: egui's clock unless a test sets one.
    pub wall_clock: Option<WallClock>,
    last_wall: Option<f64>,
    /// P was pressed: save the plots at the end of this frame's plot pane.
    save_plots_requested: bool,
    /// The parameter panel.
    pub params_panel: params_panel::ParamsPanel,
    /// The paper's parameter set (the Study panel's "paper" marks).
    paper_params: Option<hydropos_core::model::Params>,
    sleeve_slider: f64,
    /// The sleeve slider was dragged or edited in the last frame (it then shows the user's
    /// angle, else the one in force).
    sleeve_dragging: bool,
    /// The toolbar's own choices.
    pub toolbar: toolbar::Toolbar,
    theme_applied: Option<bool>,
    /// The event list window (E).
    pub show_events: bool,
    timeline_was_shown: bool,
    /// The "Export clip" dialog and the clip being made.
    pub clip: clip::ClipDialog,
    /// What this frame's parts cost (`--frame-stats`; measured always, it is cheap).
    pub frame_parts: crate::frame_stats::FrameParts,
    /// Where this frame painted the Modes panel's contents, if it is open: the window paints
    /// them from a picture while they stay the same (`crate::retained`).
    pub modes_region: Option<crate::retained::Region>,
    /// Presentation mode and the interface's scales (ui/present.rs).
    pub present: present::Present,
    /// The bond-graph panel (B).
    pub bondgraph: BondPanel,
    /// The Study panel (S) and the loaded measurement (issue 12).
    pub study: study_panel::StudyPanel,
    pub measured: measured::MeasuredPanel,
    /// The Modes panel (O) and the mode animated in the cutaway (issue 22).
    pub modes: modes::ModesPanel,
}

impl HydroUi {
    /// The angle the sleeve slider shows \[deg\].
    pub fn sleeve_slider(&self) -> f64 {
        self.sleeve_slider
    }

    pub fn new(core: AppCore) -> Self {
        let camera = core.run.scene.camera(CameraPreset::Section);
        let loaded = core.played_scenario_name().map(str::to_string);
        Self {
            sleeve_slider: core.controls().sleeve_deg,
            sleeve_dragging: false,
            core,
            camera,
            preset: CameraPreset::Section,
            camera_framed: true,
            framed_for: None,
            dark: true,
            panels_on_clear: false,
            pressure_colours: PressureColours::Absolute,
            range: PlotRange::Follow,
            follow_window_s: 0.5,
            show_help: false,
            gpu_ready: false,
            renderer: None,
            panes: Pane::DEFAULT.to_vec(),
            maximised: None,
            plots: plots::PlotState::default(),
            plot_fraction: DEFAULT_PLOT_FRACTION,
            split_width: None,
            wall_clock: None,
            last_wall: None,
            save_plots_requested: false,
            params_panel: Default::default(),
            paper_params: hydropos_core::model::Params::paper().ok(),
            toolbar: toolbar::Toolbar::new(loaded.as_deref()),
            theme_applied: None,
            show_events: false,
            timeline_was_shown: false,
            clip: clip::ClipDialog::default(),
            frame_parts: Default::default(),
            modes_region: None,
            present: Default::default(),
            bondgraph: BondPanel::default(),
            study: Default::default(),
            measured: Default::default(),
            modes: Default::default(),
        }
    }

    pub fn persisted(&self) -> Persisted {
        Persisted {
            camera: self.camera,
            camera_framed: self.camera_framed,
            preset: self.preset,
            dark: self.dark,
            range: self.range,
            follow_window_s: self.follow_window_s,
            scale_index: self.core.playback.scale_index,
            damper: self.core.controls().damper,
            // a probe's panes go with the probe (probes are not remembered)
            panes: self
                .panes_to_keep()
                .into_iter()
                .filter(|p| !matches!(p, Pane::Probe(_)))
                .collect(),
            plot_width: self.plot_fraction,
            ui_zoom: self.present.ui_zoom,
            present_zoom: self.present.present_zoom,
            pressure_colours: self.pressure_colours,
        }
    }

    pub fn restore(&mut self, p: &Persisted) {
        self.camera = p.camera;
        self.camera_framed = p.camera_framed;
        self.framed_for = None;
        self.preset = p.preset;
        self.dark = p.dark;
        self.pressure_colours = p.pressure_colours;
        self.range = p.range;
        self.follow_window_s = p.follow_window_s.clamp(0.01, 100.0);
        self.panes = p.panes.clone();
        self.plot_fraction = clamp_fraction(p.plot_width);
        self.present.ui_zoom = present::clamp_zoom(p.ui_zoom, 1.0);
        self.present.present_zoom = present::clamp_zoom(p.present_zoom, present::PRESENT_ZOOM);
        self.core.push(Command::SetTimeScale(p.scale_index));
        if p.damper {
            self.core
                .push(Command::Control(ControlChange::Damper(true)));
        }
    }

    /// Shows the preset `p`, framed to the view from the next frame on.
    pub fn frame_preset(&mut self, p: CameraPreset) {
        self.preset = p;
        self.camera = self.core.run.scene.camera(p);
        self.camera_framed = true;
        self.framed_for = None;
    }

    fn push(&mut self, c: Command) {
        self.core.push(c);
    }

    /// The wall time of this frame \[s\] (the clock [`Self::ui`] read).
    pub fn wall_now(&self) -> f64 {
        self.last_wall.unwrap_or(0.0)
    }

    /// A mode animation ends when the run plays on or another instant is shown: it swings
    /// about the state it was chosen at.
    pub(super) fn follow_animation(&mut self) {
        let shown = self.core.shown_time();
        if self
            .modes
            .animation
            .as_ref()
            .is_some_and(|a| self.core.playback.playing || a.base.t != shown)
        {
            self.modes.stop();
        }
    }

    /// One frame of the whole interface.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        // The wall time since the last frame, uncapped: the core caps what the simulation
        // advances after a stall, but the real-time factor is measured against this.
        let now = match self.wall_clock.as_mut() {
            Some(clock) => clock(),
            None => ui.input(|i| i.time),
        };
        let dt = self.last_wall.map_or(0.0, |t| now - t);
        self.last_wall = Some(now);
        self.modes_region = None;
        let started = crate::frame_stats::thread_cpu();
        // the recording shows the oil in the colours the side panel chose
        let t = self.core.run.runner.time();
        self.core.outputs.set_colours(t, self.pressure_colours);
        crate::frame_stats::timed(&mut self.frame_parts.sim, || self.core.frame(dt));
        self.lesson_modes();
        if self.theme_applied.is_none() {
            install_fonts(ui.ctx());
        }
        if self.theme_applied != Some(self.dark) {
            let mut visuals = theme_visuals(self.dark);
            if self.panels_on_clear {
                visuals.panel_fill = hydropos_palette::ui::PANEL_ON_CLEAR;
            }
            ui.ctx().set_visuals(visuals);
            self.theme_applied = Some(self.dark);
        }
        self.keys(ui);
        if self.present_ui(ui) {
            return;
        }
        let bar = egui::Panel::top("toolbar").show(ui, |ui| self.toolbar_ui(ui));
        ui.ctx()
            .data_mut(|d| d.insert_temp(egui::Id::unique(TOOLBAR_RECT_ID), bar.response.rect));
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(CONTROLS_WIDTH)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls_ui(ui));
            });
        // the instrument bar: pins, events, and while paused the timeline
        egui::Panel::bottom("timeline").show(ui, |ui| self.instrument_ui(ui));
        if self.timeline_shown() != self.timeline_was_shown {
            // the bar changes height: lay it out again at once, not at the next input
            self.timeline_was_shown = self.timeline_shown();
            ui.ctx().request_repaint();
        }
        if !self.core.run.pins.is_empty() {
            egui::Panel::right("compare")
                .resizable(true)
                .default_size(250.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| self.compare_ui(ui));
                });
        }
        self.modes_panel(ui);
        self.follow_animation();
        // The plots' split: dragged by the user, kept as a fraction of the width so a
        // bigger window gives the plots their share of it.
        let total = ui.available_width().max(1.0);
        // with the Modes or Compare panel open the share alone would leave the plots a sliver:
        // they keep a readable width while the view keeps more than half of what is left
        let size =
            (clamp_fraction(self.plot_fraction) * total).max(PLOTS_MIN_WIDTH.min(0.45 * total));
        let mut panel = egui::Panel::right("plots")
            .resizable(true)
            .size_range(160.0_f32.min(total)..=(total - 160.0).max(160.0_f32.min(total)))
            .default_size(size);
        if self.split_width != Some(total) {
            panel = panel.exact_size(size);
        }
        let shown = panel.show(ui, |ui| {
            let mut spent = 0.0;
            crate::frame_stats::timed(&mut spent, || self.plots_ui(ui));
            self.frame_parts.plots = spent;
        });
        if self.split_width == Some(total) {
            self.plot_fraction = clamp_fraction(shown.response.rect.width() / total);
        }
        self.split_width = Some(total);
        egui::CentralPanel::default().show(ui, |ui| self.view_ui(ui));
        self.events_window(ui.ctx());
        self.clip_window(ui.ctx());
        self.bondgraph_window(ui.ctx());
        self.study_window(ui.ctx());
        self.measured_window(ui.ctx());
        help::help_window(ui.ctx(), &mut self.show_help);
        if self.core.playback.playing || self.modes.animation.is_some() {
            ui.ctx().request_repaint();
        }
        self.frame_parts.ui = crate::frame_stats::thread_cpu() - started;
    }
}

/// A plot fraction that leaves room for the 3D view and for the plots.
fn clamp_fraction(f: f32) -> f32 {
    if f.is_finite() {
        f.clamp(0.15, 0.75)
    } else {
        DEFAULT_PLOT_FRACTION
    }
}

/// Adds DejaVu Sans (shipped in assets/fonts) behind egui's fonts for the symbols the
/// interface uses (→ ↑ − δ Δ ° ² ³ ×).
pub fn install_fonts(ctx: &egui::Context) {
    let mut defs = egui::FontDefinitions::default();
    defs.font_data.insert(
        "dejavu".into(),
        std::sync::Arc::new(egui::FontData::from_static(include_bytes!(
            "../../../../assets/fonts/DejaVuSans.ttf"
        ))),
    );
    for fam in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        defs.families.entry(fam).or_default().push("dejavu".into());
    }
    ctx.set_fonts(defs);
}

#[cfg(test)]
mod tests {
    use super::*;
    use hydropos_core::model::geometry::Target;

    /// A window opened on a shipped scenario at its end (`--scenario F --at END`) lists that
    /// scenario as the choice, not the default one.
    #[test]
    fn the_scenario_list_shows_the_scenario_played_to_its_end() {
        let mut core = AppCore::new(
            hydropos_core::model::Params::paper().unwrap(),
            Target::T3,
            false,
        )
        .unwrap();
        let sc = hydropos_core::scenario::builtin("paper_damper.toml").unwrap();
        core.start_at(&sc, sc.duration).unwrap();
        assert_eq!(
            HydroUi::new(core).toolbar.scenario_choice,
            "paper_damper.toml"
        );
    }

    #[test]
    fn persisted_state_round_trips_through_json() {
        let core = AppCore::new(
            hydropos_core::model::Params::paper().unwrap(),
            Target::T3,
            false,
        )
        .unwrap();
        let mut ui = HydroUi::new(core);
        ui.dark = false;
        ui.pressure_colours = PressureColours::Difference;
        ui.range = PlotRange::Full;
        ui.camera.orbit(0.4, 0.2);
        let p = ui.persisted();
        let text = serde_json::to_string(&p).unwrap();
        let back: Persisted = serde_json::from_str(&text).unwrap();
        assert_eq!(back, p);
        let core = AppCore::new(
            hydropos_core::model::Params::paper().unwrap(),
            Target::T3,
            false,
        )
        .unwrap();
        let mut fresh = HydroUi::new(core);
        fresh.restore(&back);
        assert!(!fresh.dark);
        assert_eq!(fresh.camera, ui.camera);
        assert_eq!(fresh.range, PlotRange::Full);
        assert_eq!(fresh.pressure_colours, PressureColours::Difference);
    }

    /// A file of an older version (the plots below the view, `plot_fraction` a share of the
    /// height) loads, with the plots beside the view at their default share.
    #[test]
    fn an_older_persisted_file_loads_with_the_plots_beside() {
        let core = AppCore::new(
            hydropos_core::model::Params::paper().unwrap(),
            Target::T3,
            false,
        )
        .unwrap();
        let mut v = serde_json::to_value(HydroUi::new(core).persisted()).unwrap();
        let o = v.as_object_mut().unwrap();
        o.remove("plot_width");
        o.remove("pressure_colours");
        o.insert("plot_fraction".into(), serde_json::json!(0.66));
        let back: Persisted = serde_json::from_value(v).unwrap();
        assert_eq!(back.plot_width, DEFAULT_PLOT_FRACTION);
        assert_eq!(back.pressure_colours, PressureColours::Absolute);
    }
}

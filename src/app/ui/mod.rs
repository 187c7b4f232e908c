//! The program's egui interface: toolbar, controls, parameter panel, the 3D view, the plot
//! panes and the help overlay. It only reads the [`AppCore`] and pushes [`Command`]s.
//!
//! - `toolbar`: the buttons along the top and the status line;
//! - `side_panel`: valves, sleeve, damper, camera, quality factors, parameters;
//! - `plots`: the plot panes along the bottom;
//! - `view3d`: the 3D cutaway and its legend;
//! - `help`: the shortcut overlay; `keys`: the shortcuts themselves.

mod help;
mod keys;
mod plots;
mod side_panel;
mod toolbar;
mod view3d;

use eframe::egui;

use super::core::{AppCore, Command};
use crate::model::geometry::Target;
use crate::scene::{Camera, CameraPreset};
use crate::sim::ControlChange;

pub use help::SHORTCUTS;
pub use side_panel::PANEL_PARAMS;
// The labelled cutaway (issue 11).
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
        let param_text = side_panel::param_texts(&core.params);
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
                .show(ui.ctx(), help::help_ui);
            self.show_help = open;
        }
        if self.core.playing {
            ui.ctx().request_repaint();
        }
    }
}

/// Adds DejaVu Sans (shipped in assets/fonts) behind egui's fonts for the symbols the
/// interface uses (→ ↑ − δ Δ ° ² ³ ×).
pub fn install_fonts(ctx: &egui::Context) {
    let mut defs = egui::FontDefinitions::default();
    defs.font_data.insert(
        "dejavu".into(),
        std::sync::Arc::new(egui::FontData::from_static(include_bytes!(
            "../../../assets/fonts/DejaVuSans.ttf"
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

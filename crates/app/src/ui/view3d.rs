//! The central panel: the 3D cutaway (drawn by the wgpu callback), the camera's mouse
//! controls, and the legend over the view.

use eframe::egui::{self, Sense};

// The labelled cutaway (issue 11): its own module, hooked in below.
mod labels;
pub use labels::{labels_on, laid_out, set_labels_on, LaidOut};
// The pinned runs' ghosts (issue 10, item 4).
pub mod ghost;

use super::HydroUi;
use hydropos_palette::ui as colors;
use hydropos_render::callback::SceneCallback;
use hydropos_render::RenderStyle;
use hydropos_scene::{colormap, SceneState};

const VIEW_RECT_ID: &str = "hydropos.view3d.rect";

/// Where the last frame drew the 3D view (points), for tests and tools.
pub fn view_rect(ctx: &egui::Context) -> Option<egui::Rect> {
    ctx.data(|d| d.get_temp(egui::Id::unique(VIEW_RECT_ID)))
}

impl HydroUi {
    /// The state the cutaway draws: the one shown, or a mode's swing about it (issue 22).
    pub fn drawn_snapshot(&self) -> hydropos_core::sim::Snapshot {
        match &self.modes.animation {
            Some(a) => a.snapshot(super::bondgraph::shown_model(&self.core), self.wall_now()),
            None => self.core.snapshot(),
        }
    }

    pub(super) fn view_ui(&mut self, ui: &mut egui::Ui) {
        let mut spent = 0.0;
        crate::frame_stats::timed(&mut spent, || self.view_inner(ui));
        self.frame_parts.view = spent;
    }

    fn view_inner(&mut self, ui: &mut egui::Ui) {
        let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        ui.ctx()
            .data_mut(|d| d.insert_temp(egui::Id::unique(VIEW_RECT_ID), rect));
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
            self.camera = self.core.run.scene.camera(self.preset);
        }
        let snap = self.drawn_snapshot();
        let mut state = SceneState::from_snapshot(&self.core.run.scene, &snap);
        let ghosts = ghost::add_ghosts(&self.core, &mut state);
        let painter = ui.painter_at(rect);
        let ppp = ui.ctx().pixels_per_point();
        let size_px = [
            (rect.width() * ppp).round().max(1.0) as u32,
            (rect.height() * ppp).round().max(1.0) as u32,
        ];
        self.frame_parts.view_px = size_px;
        if self.gpu_ready {
            let cb = SceneCallback {
                state: state.clone(),
                camera: self.camera,
                style: if self.dark {
                    RenderStyle::dark()
                } else {
                    RenderStyle::light()
                },
                size_px,
                scene: self.core.run.scene.clone(),
                generation: self.core.run.scene_generation,
                moving: self.core.playback.playing,
            };
            painter.add(eframe::egui_wgpu::Callback::new_paint_callback(rect, cb));
        } else {
            painter.rect_filled(rect, 0.0, colors::NO_VIEW_BACKGROUND);
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "the 3D view needs the wgpu renderer (start the program with a window)",
                egui::FontId::proportional(14.0),
                colors::NO_VIEW_TEXT,
            );
        }
        legend_ui(&painter, rect, &state, self.core.controls().damper, &ghosts);
        // The labelled cutaway (issue 11): labels, target marks, valve badges, the gauge.
        labels::labels_ui(
            ui,
            &painter,
            rect,
            &self.core.run.scene,
            &self.camera,
            &snap,
        );
        labels::toggle_ui(ui, rect);
        if let Some(a) = &self.modes.animation {
            caption_ui(&painter, rect, &a.caption());
        }
    }
}

/// The animated mode's caption under the labels' toggle in large type (read from the back
/// of a lecture hall), wrapped clear of the colour bar.
fn caption_ui(painter: &egui::Painter, rect: egui::Rect, text: &str) {
    let galley = painter.layout(
        text.to_string(),
        egui::FontId::proportional(18.0),
        colors::LEGEND_TEXT,
        // clear of the colour bar at the right
        (rect.width() - 130.0).max(100.0),
    );
    let pos = egui::pos2(rect.left() + 12.0, rect.top() + 40.0);
    let back = egui::Rect::from_min_size(pos, galley.size()).expand(6.0);
    painter.rect_filled(back, 4.0, colors::LEGEND_BACKGROUND);
    painter.galley(pos, galley, colors::LEGEND_TEXT);
}

/// The pressure colour bar (MPa), the spool magnification, the arrow scale and the pinned
/// runs' ghosts (each in its colour), over the view.
fn legend_ui(
    painter: &egui::Painter,
    rect: egui::Rect,
    state: &SceneState,
    damper: bool,
    ghosts: &[(String, egui::Color32)],
) {
    let map = state.pressure_map;
    let bar = egui::Rect::from_min_size(
        egui::pos2(rect.right() - 70.0, rect.top() + 30.0),
        egui::vec2(16.0, (rect.height() - 90.0).clamp(40.0, 260.0)),
    );
    let steps = 48;
    let text = colors::LEGEND_TEXT;
    let bg = colors::LEGEND_BACKGROUND;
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
        painter.rect_filled(r, 0.0, colors::color32(c));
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
            hydropos_scene::ARROW_Q_MIN,
            hydropos_scene::ARROW_Q_MAX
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
    // on the same dark backing as the colour bar, so it reads on both themes' backgrounds
    let galley = painter.layout_job(ghost::legend_job(&lines, text, ghosts));
    let at = egui::pos2(rect.left() + 8.0, rect.bottom() - 8.0 - galley.size().y);
    painter.rect_filled(
        egui::Rect::from_min_size(at, galley.size()).expand(4.0),
        4.0,
        bg,
    );
    painter.galley(at, galley, text);
}

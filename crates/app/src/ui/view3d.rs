//! The central panel: the 3D cutaway (drawn by the wgpu callback), the camera's mouse
//! controls, and the legend over the view.

use eframe::egui::{self, Sense};

// The labelled cutaway (issue 11): its own module, hooked in below.
pub mod event_marks;
mod labels;
pub use labels::{labels_on, laid_out, set_labels_on, LaidOut};
// The pinned runs' ghosts (issue 10, item 4).
pub mod ghost;

use super::HydroUi;
use hydropos_palette::ui as colors;
use hydropos_render::callback::SceneCallback;
use hydropos_render::RenderStyle;
use hydropos_scene::SceneState;

const VIEW_RECT_ID: &str = "hydropos.view3d.rect";
const LEGEND_RECTS_ID: &str = "hydropos.view3d.legends";

/// The labels' toggle at the view's top left [points]: the top margin the framing keeps.
const TOP_MARGIN: f32 = 44.0;
/// The labels' toggle's width with its gap [points].
const TOGGLE_W: f32 = 136.0;

/// Where the last frame drew the keys over the 3D view (the colour bar's and the info box's
/// backings, the labels' toggle) \[points\]: the framing keeps the drawing clear of them.
pub fn legend_rects(ctx: &egui::Context) -> Vec<egui::Rect> {
    ctx.data(|d| d.get_temp(egui::Id::unique(LEGEND_RECTS_ID)))
        .unwrap_or_default()
}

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
        // the user's own view from the first turn, pan or zoom on: no refitting then
        if resp.dragged_by(egui::PointerButton::Primary) {
            let d = resp.drag_delta();
            self.camera.orbit(-d.x as f64 * 0.01, d.y as f64 * 0.01);
            self.camera_framed &= d == egui::Vec2::ZERO;
        }
        if resp.dragged_by(egui::PointerButton::Secondary)
            || resp.dragged_by(egui::PointerButton::Middle)
        {
            let d = resp.drag_delta();
            let hgt = rect.height().max(1.0) as f64;
            self.camera.pan(d.x as f64 / hgt, d.y as f64 / hgt);
            self.camera_framed &= d == egui::Vec2::ZERO;
        }
        if resp.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y) as f64;
            if scroll != 0.0 {
                self.camera.zoom((-scroll * 0.003).exp());
                self.camera_framed = false;
            }
        }
        if resp.double_clicked() {
            self.frame_preset(self.preset);
        }
        let snap = self.drawn_snapshot();
        let mut state =
            SceneState::in_colours(&self.core.run.scene, &snap, self.pressure_colours, false);
        let ghosts = ghost::add_ghosts(&self.core, &mut state);
        let painter = ui.painter_at(rect);
        let legend = Legend::lay_out(&painter, rect, &state, self.core.controls().damper, &ghosts);
        ui.ctx()
            .data_mut(|d| d.insert_temp(egui::Id::unique(LEGEND_RECTS_ID), legend.rects.clone()));
        self.frame_camera(rect, &legend);
        // the pixels egui-wgpu gives the callback (its rounded corners), so the picture is
        // drawn at that size and shown 1:1, never resampled by a pixel's difference
        let ppp = ui.ctx().pixels_per_point();
        let px = |a: f32, b: f32| ((b * ppp).round() - (a * ppp).round()).max(1.0) as u32;
        let size_px = [px(rect.min.x, rect.max.x), px(rect.min.y, rect.max.y)];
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
        legend.paint(&painter, &state);
        // The labelled cutaway (issue 11): labels, target marks, valve badges, the gauge.
        labels::labels_ui(
            ui,
            &painter,
            rect,
            &legend.rects,
            &self.core.run.scene,
            &self.camera,
            &snap,
        );
        labels::toggle_ui(ui, rect);
        // the model's events on the drawing, clear of the keys and the labels
        let mut avoid = legend.rects.clone();
        avoid.extend(labels::laid_out(ui.ctx()).occupied());
        let span = event_marks::SHOWN_WALL_S * self.core.playback.time_scale();
        event_marks::marks_ui(
            ui.ctx(),
            &painter,
            rect,
            &self.core.run.scene,
            &self.camera,
            &snap,
            &self.core.events_shown(),
            span,
            &avoid,
        );
        if let Some(a) = &self.modes.animation {
            caption_ui(&painter, rect, &legend.rects, &a.caption());
        }
    }
}

/// The animated mode's caption in large type (read from the back of a lecture hall), at the
/// view's top left under the keys there (the labels' toggle, the info box: `keys`), wrapped
/// clear of the colour bar.
fn caption_ui(painter: &egui::Painter, rect: egui::Rect, keys: &[egui::Rect], text: &str) {
    let galley = painter.layout(
        text.to_string(),
        egui::FontId::proportional(18.0),
        colors::LEGEND_TEXT,
        // clear of the colour bar at the right
        (rect.width() - 130.0).max(100.0),
    );
    let pos = caption_at(rect, keys, galley.size());
    let back = egui::Rect::from_min_size(pos, galley.size()).expand(6.0);
    painter.rect_filled(back, 4.0, colors::LEGEND_BACKGROUND);
    painter.galley(pos, galley, colors::LEGEND_TEXT);
}

/// Where a caption of `size` goes in the view `rect`: 12 points in from its left, under
/// every key of the view's upper half that it would cover (and at least 40 points down, under
/// the labels' toggle).
fn caption_at(rect: egui::Rect, keys: &[egui::Rect], size: egui::Vec2) -> egui::Pos2 {
    let left = rect.left() + 12.0;
    let below = keys
        .iter()
        .filter(|k| k.left() < left + size.x && k.right() > left && k.top() < rect.center().y)
        .map(|k| k.bottom() + 10.0)
        .fold(rect.top() + 40.0, f32::max);
    egui::pos2(left, below)
}

/// The keys over the view, laid out before the drawing is framed so the framing keeps clear
/// of them: the pressure colour bar (MPa) at the right; the spool
/// magnification, the arrow scale and the pinned runs' ghosts (each in its colour) at the top.
struct Legend {
    bar: egui::Rect,
    info_at: egui::Pos2,
    info: std::sync::Arc<egui::Galley>,
    /// The backings of the bar and the info box, and the labels' toggle.
    rects: Vec<egui::Rect>,
}

impl Legend {
    fn lay_out(
        painter: &egui::Painter,
        rect: egui::Rect,
        state: &SceneState,
        damper: bool,
        ghosts: &[(String, egui::Color32)],
    ) -> Self {
        let bar = egui::Rect::from_min_size(
            egui::pos2(rect.right() - 70.0, rect.top() + 30.0),
            egui::vec2(16.0, (rect.height() - 90.0).clamp(40.0, 260.0)),
        );
        let bar_back = egui::Rect::from_min_max(
            egui::pos2(bar.left() - 6.0, bar.top() - 24.0),
            egui::pos2(rect.right() - 4.0, bar.bottom() + 8.0),
        );
        let map = state.pressure_map;
        let mpa = hydropos_core::units::MPA;
        let mut lines = Vec::new();
        // the absolute colours' range is the bar's; the difference colours' mean is not on it
        if map.colours == hydropos_scene::PressureColours::Difference {
            lines.push(format!(
                "pressure colours: difference Δp from the chambers' mean {:.2} MPa, ±{:.2} MPa (red above, blue below)",
                mpa.from_si(map.centre()),
                mpa.from_si(0.5 * (map.p_max - map.p_min))
            ));
        }
        lines.extend([
            "section plane z = 0 (front half cut away)".to_string(),
            format!(
                "flow arrows: length grows with log |Q|, {:.0e} to {:.0e} m³/s",
                hydropos_scene::ARROW_Q_MIN,
                hydropos_scene::ARROW_Q_MAX
            ),
        ]);
        if damper {
            lines.push(format!(
                "spool travel drawn ×{:.0}",
                state.spool_magnification
            ));
        } else {
            lines.push("damper off (grey)".into());
        }
        // at the top, right of the labels' toggle and left of the colour bar: the drawing
        // is wider than the free corners the box could share, so a band it keeps clear of
        let info_at = egui::pos2(rect.left() + TOGGLE_W + 8.0, rect.top() + 8.0);
        let mut job = ghost::legend_job(&lines, colors::LEGEND_TEXT, ghosts);
        job.wrap.max_width = (bar_back.left() - 12.0 - info_at.x).max(120.0);
        let info = painter.layout_job(job);
        let info_back = egui::Rect::from_min_size(info_at, info.size()).expand(4.0);
        let toggle = egui::Rect::from_min_size(rect.min, egui::vec2(TOGGLE_W, TOP_MARGIN - 4.0));
        Self {
            bar,
            info_at,
            info,
            rects: vec![bar_back, info_back, toggle],
        }
    }

    /// The margins [left, top, right, bottom] of `rect` the keys take \[points\]: the drawing
    /// is framed inside the rest.
    fn margins(&self, rect: egui::Rect) -> [f64; 4] {
        let [bar_back, info_back, _] = [self.rects[0], self.rects[1], self.rects[2]];
        [
            4.0,
            TOP_MARGIN.max(info_back.bottom() - rect.top() + 4.0),
            (rect.right() - bar_back.left() + 4.0),
            4.0,
        ]
        .map(f64::from)
    }

    fn paint(&self, painter: &egui::Painter, state: &SceneState) {
        let map = state.pressure_map;
        let bar = self.bar;
        let steps = 48;
        let text = colors::LEGEND_TEXT;
        let bg = colors::LEGEND_BACKGROUND;
        painter.rect_filled(self.rects[0], 4.0, bg);
        for k in 0..steps {
            let u0 = k as f32 / steps as f32;
            let u1 = (k + 1) as f32 / steps as f32;
            let c = map.bar_srgb(1.0 - (u0 as f64 + 0.5 / steps as f64));
            let r = egui::Rect::from_min_max(
                egui::pos2(bar.left(), bar.top() + u0 * bar.height()),
                egui::pos2(bar.right(), bar.top() + u1 * bar.height()),
            );
            painter.rect_filled(r, 0.0, colors::color32(c));
        }
        painter.text(
            egui::pos2(bar.left() - 2.0, bar.top() - 20.0),
            egui::Align2::LEFT_TOP,
            map.legend_title(),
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
        // on the same dark backing as the colour bar, so it reads on both themes' backgrounds
        painter.rect_filled(self.rects[1], 4.0, bg);
        painter.galley(self.info_at, self.info.clone(), text);
    }
}

impl HydroUi {
    /// Frames the preset's drawing to fill the view clear of the keys, again whenever the
    /// view's size, the keys or the scene change (while the camera is the preset's).
    fn frame_camera(&mut self, rect: egui::Rect, legend: &Legend) {
        if !self.camera_framed {
            return;
        }
        let size = [rect.width() as f64, rect.height() as f64];
        let margins = legend.margins(rect);
        let key = (
            size.map(|v| v.round() as u32),
            margins.map(|v| v.round() as u32),
            self.core.run.scene_generation,
        );
        if self.framed_for == Some(key) {
            return;
        }
        self.framed_for = Some(key);
        self.camera = self.core.run.scene.framed_camera(
            self.preset,
            &hydropos_scene::camera::Frame {
                size,
                margins,
                fill: 0.94,
            },
        );
    }
}

#[cfg(test)]
mod caption_tests {
    use super::*;

    #[test]
    fn the_mode_caption_goes_under_the_info_box_it_would_cover() {
        let view = egui::Rect::from_min_size(egui::pos2(240.0, 70.0), egui::vec2(400.0, 650.0));
        let size = egui::vec2(360.0, 44.0);
        // the info box at the top, four lines tall at 1280×800; the colour bar at the right
        let info = egui::Rect::from_min_max(egui::pos2(385.0, 76.0), egui::pos2(550.0, 178.0));
        let bar = egui::Rect::from_min_max(egui::pos2(560.0, 76.0), egui::pos2(636.0, 370.0));
        let at = caption_at(view, &[info, bar], size);
        let caption = egui::Rect::from_min_size(at, size).expand(6.0);
        assert!(
            !caption.intersects(info),
            "{caption:?} over the info box {info:?}"
        );
        assert_eq!(at.x, 252.0);
        // a key beside it, or in the lower half, leaves it where it was
        let low = egui::Rect::from_min_size(egui::pos2(250.0, 500.0), egui::vec2(80.0, 30.0));
        assert_eq!(caption_at(view, &[low], size), egui::pos2(252.0, 110.0));
    }
}

//! The bond-graph panel (B, or the toolbar's *Bond graph*): the paper's Fig. 8 (Fig. 5 without
//! the damper) with every bond's effort and flow at the time shown — the running state, or the
//! cursor's exact state while paused or scrubbing. The same picture as `hydropos bondgraph`:
//! the layout and the display list of [`hydropos_core::bondgraph`], painted by `paint`. Hover an
//! element or a bond for its equation, parameters and values (`hover`); click a bond (or an
//! element: its bond) to probe it, i.e. plot its effort, flow and power over the history
//! ([`crate::probes`]).
//!
//! The picture fits the panel and scales with it (text never below [`paint::MIN_TEXT`]); the
//! wheel zooms around the pointer, a drag pans, a double-click fits it again.

mod hover;
mod paint;

use eframe::egui::{self, Pos2, Rect, Sense};

pub use paint::{PaintedText, View, MIN_TEXT};

use super::{HydroUi, Pane};
use crate::core::{AppCore, Command};
use crate::probes::{self, ProbePane, Quantity};
use hydropos_core::bondgraph::draw::{draw, DrawOptions, Drawing, Tag};
use hydropos_core::bondgraph::{BondGraph, BondValues, Layout};
use hydropos_core::model::CylinderModel;

/// The panel's state.
#[derive(Debug, Clone)]
pub struct BondPanel {
    pub open: bool,
    /// The panel covers the whole window (for a lecture hall).
    pub fill: bool,
    /// Zoom on the fitted picture (1: fitted) and pan [points].
    zoom: f32,
    pan: egui::Vec2,
    /// What the last frame painted (hover, clicks, tests).
    pub last: Option<Painted>,
}

impl Default for BondPanel {
    fn default() -> Self {
        Self {
            open: false,
            fill: false,
            zoom: 1.0,
            pan: egui::Vec2::ZERO,
            last: None,
        }
    }
}

/// One frame of the panel: the values drawn, the picture and where it went on the screen.
#[derive(Debug, Clone)]
pub struct Painted {
    /// Every bond's values at the time shown (the graph of `damper`).
    pub values: BondValues,
    pub damper: bool,
    pub drawing: Drawing,
    pub view: View,
    /// The picture's area on the screen.
    pub canvas: Rect,
    /// Every text painted, with its rectangle and what it belongs to.
    pub texts: Vec<PaintedText>,
    /// What the pointer was over.
    pub hovered: Option<Tag>,
}

impl Painted {
    /// The graph drawn.
    pub fn graph(&self) -> &'static BondGraph {
        probes::graph(self.damper)
    }

    /// Where element `id`'s label was painted.
    pub fn element_rect(&self, id: &str) -> Option<Rect> {
        let i = self.graph().elements.iter().position(|e| e.id == id)?;
        self.texts
            .iter()
            .find(|t| t.tag == Tag::Element(i))
            .map(|t| t.rect)
    }

    /// A point on bond `id`'s line (to point at it or click it).
    pub fn bond_point(&self, id: &str) -> Option<Pos2> {
        let b = self.graph().bond_index(id)?;
        paint::bond_point(&self.view, &self.drawing, b)
    }
}

/// The model whose state the window shows: the cursor's run or the present's.
pub(in crate::ui) fn shown_model(core: &AppCore) -> &CylinderModel {
    match &core.playback.cursor {
        Some(c) => c.runner.model(),
        None => core.run.runner.model(),
    }
}

/// The layouts of the two graphs (made once).
fn layout(damper: bool) -> &'static Layout {
    static L: std::sync::OnceLock<[Layout; 2]> = std::sync::OnceLock::new();
    &L.get_or_init(|| {
        [
            Layout::new(probes::graph(false)),
            Layout::new(probes::graph(true)),
        ]
    })[usize::from(damper)]
}

impl HydroUi {
    /// The panel's window, when open.
    pub(super) fn bondgraph_window(&mut self, ctx: &egui::Context) {
        if !self.bondgraph.open {
            self.bondgraph.last = None;
            return;
        }
        let screen = ctx.content_rect();
        let mut open = true;
        let mut win = egui::Window::new("Bond graph (B)")
            .open(&mut open)
            .collapsible(false)
            .resizable(true)
            .min_size([360.0, 240.0]);
        if self.bondgraph.fill {
            win = win.fixed_rect(screen.shrink(2.0));
        } else {
            // beside the controls, over the cutaway and the top of the plots
            let left = (screen.left() + 0.24 * screen.width()).min(screen.left() + 310.0);
            let w = screen.right() - 8.0 - left;
            let h = (w / 1.7 + 48.0).min(screen.height() - 120.0);
            win = win.default_rect(Rect::from_min_size(
                egui::pos2(left, screen.top() + 62.0),
                egui::vec2(w, h),
            ));
        }
        win.show(ctx, |ui| self.bondgraph_ui(ui));
        self.bondgraph.open = open;
    }

    fn bondgraph_ui(&mut self, ui: &mut egui::Ui) {
        let snap = self.core.snapshot();
        let graph = probes::graph(snap.controls.damper);
        let values = match graph.evaluate(shown_model(&self.core), &snap) {
            Ok(v) => v,
            Err(e) => {
                ui.colored_label(hydropos_palette::ui::ERROR, e.to_string());
                self.bondgraph.last = None;
                return;
            }
        };
        ui.horizontal_wrapped(|ui| {
            let when = match (&self.core.playback.cursor, self.core.playback.playing) {
                (Some(_), true) => "replaying the history",
                (Some(_), false) => "paused: the exact state at the cursor",
                (None, true) => "running",
                (None, false) => "paused",
            };
            ui.strong(format!("t = {:.5} s", values.t));
            ui.label(when);
            ui.separator();
            if ui
                .button("Fit")
                .on_hover_text("the whole graph in the panel (double-click it)")
                .clicked()
            {
                self.bondgraph.zoom = 1.0;
                self.bondgraph.pan = egui::Vec2::ZERO;
            }
            ui.toggle_value(&mut self.bondgraph.fill, "Fill window")
                .on_hover_text("the panel over the whole window, for a lecture hall");
            ui.weak("hover: equation and values · click a bond: plot it · wheel: zoom · drag: pan");
        });
        let title = format!(
            "{} ({})",
            self.core.scenario_name().unwrap_or("live session"),
            if snap.controls.damper {
                "damper connected"
            } else {
                "damper not connected"
            }
        );
        let drawing = draw(
            graph,
            layout(snap.controls.damper),
            &values,
            &DrawOptions {
                width: hydropos_core::bondgraph::layout::DESIGN_WIDTH,
                title,
            },
        );
        let (canvas, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        let view = self.bondgraph_view(ui, canvas, &resp, drawing.size);
        let painter = ui.painter_at(canvas);
        let hovered_before = self.bondgraph.last.as_ref().and_then(|p| p.hovered);
        let probed: Vec<usize> = self
            .core
            .run
            .probes
            .probes
            .iter()
            .map(|p| p.bond as usize)
            .collect();
        let texts = paint::paint(&painter, &view, &drawing, hovered_before, &probed);
        let hovered = resp
            .hover_pos()
            .and_then(|pos| paint::hit(&view, &drawing, &texts, pos));
        if hovered != hovered_before {
            ui.ctx().request_repaint();
        }
        let mut resp = resp;
        if let Some(tag) = hovered.filter(|t| *t != Tag::Decoration) {
            let params = shown_model(&self.core).params.clone();
            resp = resp.on_hover_ui_at_pointer(|ui| {
                hover::tooltip_ui(ui, graph, &values, &params, tag);
            });
        }
        if resp.clicked() {
            let bond = match hovered {
                Some(Tag::Bond(b)) => Some(b),
                Some(Tag::Element(i)) => graph.element_bonds(i).first().copied(),
                _ => None,
            };
            if let Some(b) = bond.and_then(|b| graph.bonds.get(b)) {
                let id = b.id.clone();
                self.toggle_probe(&id);
            }
        }
        self.bondgraph.last = Some(Painted {
            values,
            damper: snap.controls.damper,
            drawing,
            view,
            canvas,
            texts,
            hovered,
        });
    }

    /// The view of a picture of `size` design px in `canvas`, after this frame's wheel and
    /// drag.
    fn bondgraph_view(
        &mut self,
        ui: &egui::Ui,
        canvas: Rect,
        resp: &egui::Response,
        size: [f32; 2],
    ) -> View {
        let p = &mut self.bondgraph;
        let fit = (canvas.width() / size[0])
            .min(canvas.height() / size[1])
            .max(1e-3);
        let origin_of = |zoom: f32, pan: egui::Vec2| {
            canvas.center() - egui::vec2(size[0], size[1]) * (0.5 * fit * zoom) + pan
        };
        if resp.double_clicked() {
            p.zoom = 1.0;
            p.pan = egui::Vec2::ZERO;
        } else if resp.dragged() {
            p.pan += resp.drag_delta();
        }
        if let Some(ptr) = resp.hover_pos() {
            let (wheel, pinch) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            let f = (wheel * 0.003).exp() * pinch;
            if (f - 1.0).abs() > 1e-4 {
                let zoom = (p.zoom * f).clamp(0.5, 10.0);
                let f = zoom / p.zoom;
                let origin = origin_of(p.zoom, p.pan);
                let new_origin = ptr - (ptr - origin) * f;
                p.zoom = zoom;
                p.pan = new_origin - origin_of(zoom, egui::Vec2::ZERO);
            }
        }
        View {
            origin: origin_of(p.zoom, p.pan),
            scale: fit * p.zoom,
        }
    }

    /// Probes bond `id`, or stops probing it when it is probed.
    pub fn toggle_probe(&mut self, id: &str) {
        let Some(b) = probes::full_graph()
            .bond_index(id)
            .and_then(|b| u8::try_from(b).ok())
        else {
            return;
        };
        if self.core.run.probes.get(b).is_some() {
            self.push(Command::RemoveProbe(id.to_string()));
            self.panes
                .retain(|p| !matches!(p, Pane::Probe(q) if q.bond == b));
        } else {
            self.push(Command::AddProbe(id.to_string()));
            for q in Quantity::ALL {
                let pane = Pane::Probe(ProbePane { bond: b, q });
                if !self.panes.contains(&pane) {
                    self.panes.push(pane);
                }
            }
            self.maximised = None;
        }
    }

    /// The probe panes chosen whose probe exists, in the order they were added.
    pub(super) fn probe_panes(&self) -> Vec<Pane> {
        self.panes
            .iter()
            .copied()
            .filter(|p| matches!(p, Pane::Probe(q) if self.core.run.probes.get(q.bond).is_some()))
            .collect()
    }

    /// In the plots' header: per probe, the toggles of its e, f and P panes and ✕ to remove it.
    pub(super) fn probe_toggles_ui(&mut self, ui: &mut egui::Ui) {
        // the panes of a probe the core refused or removed go
        let probes = &self.core.run.probes;
        self.panes
            .retain(|p| !matches!(p, Pane::Probe(q) if probes.get(q.bond).is_none()));
        let bonds: Vec<u8> = probes.probes.iter().map(|p| p.bond).collect();
        for b in bonds {
            ui.separator();
            let name = probes::bond_name(b.into());
            ui.label(format!("probe {name}:"));
            for q in Quantity::ALL {
                let pane = Pane::Probe(ProbePane { bond: b, q });
                let mut on = self.panes.contains(&pane);
                if ui
                    .toggle_value(&mut on, q.symbol())
                    .on_hover_text(format!("show or hide the {} pane", pane.title()))
                    .changed()
                {
                    if on {
                        self.panes.push(pane);
                    } else {
                        self.panes.retain(|&p| p != pane);
                    }
                    self.maximised = None;
                }
            }
            let id = probes::full_graph()
                .bonds
                .get(usize::from(b))
                .map(|x| x.id.clone());
            if ui
                .small_button("✕")
                .on_hover_text(format!("remove the probe on {name}"))
                .clicked()
            {
                if let Some(id) = id {
                    self.toggle_probe(&id);
                }
            }
        }
    }
}

//! The plot panes under the 3D view, one quantity each (p1 − p2, z, z − z_target, v_z,
//! spool y, p_a), on one time axis they share. Each pane is drawn by [`HydroUi::pane_ui`];
//! what is laid over a pane's data (the move's markers and bands; anything else shown at a
//! time, such as a cursor, events or reference runs) goes through [`draw_marks`], which gets
//! the pane's `PlotUi` and the time range shown.
//!
//! Interaction: the wheel zooms time around the pointer, Shift+wheel the pane's values; left
//! drag pans; right drag zooms to a box; dragging an axis zooms that axis alone; double-click
//! goes back to the time mode chosen before zooming and to automatic values; M over a pane
//! (or its right-click menu) maximises it. The pointer over any pane shows the time and the
//! value of every pane at that instant (a vertical line across the panes).

use eframe::egui;
use egui_plot::{
    AxisHints, HLine, Line, Plot, PlotPoint, PlotPoints, PlotTransform, PlotUi, Points, Span, Text,
    VLine,
};

use super::plot_overlays::Overlay;
use super::{HydroUi, PlotRange};
use crate::core::{AppCore, Command};
use crate::history::Series;
use crate::probes::ProbePane;
use hydropos_core::model::geometry::Target;
use hydropos_core::scenario::moves::Move;
use hydropos_core::units;
use hydropos_palette::ui as colors;

/// A pane of the plot area, in the order they are stacked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Pane {
    Dp,
    Z,
    /// z − z_target \[mm\]: the overshoot and the friction dead band at a readable scale.
    Error,
    Vz,
    Y,
    Pa,
    /// A probed bond's effort, flow or power (the bond-graph panel; `app::probes`).
    Probe(ProbePane),
}

impl Pane {
    pub const ALL: [Pane; 6] = [Pane::Dp, Pane::Z, Pane::Error, Pane::Vz, Pane::Y, Pane::Pa];
    /// Shown on a first start: three panes are ≥ 110 px tall at 1280×800.
    pub const DEFAULT: [Pane; 3] = [Pane::Dp, Pane::Z, Pane::Error];

    /// The history's series behind the pane (the error pane is computed from z).
    pub fn series(self) -> Option<Series> {
        match self {
            Pane::Dp => Some(Series::Dp),
            Pane::Z => Some(Series::Z),
            Pane::Vz => Some(Series::Vz),
            Pane::Y => Some(Series::Y),
            Pane::Pa => Some(Series::Pa),
            Pane::Error | Pane::Probe(_) => None,
        }
    }

    /// What the pane shows, without the unit ("z", "z − z_target").
    pub fn label(self) -> &'static str {
        if let Pane::Probe(p) = self {
            return p.label();
        }
        match self.series() {
            Some(s) => s.signal().label,
            None => "z − z_target",
        }
    }

    /// The pane's name on its toggle.
    pub fn short(self) -> &'static str {
        match self {
            Pane::Dp => "p1 − p2",
            Pane::Z => "z",
            Pane::Error => "z − z_t",
            Pane::Vz => "v_z",
            Pane::Y => "y",
            Pane::Pa => "p_a",
            Pane::Probe(p) => p.q.symbol(),
        }
    }

    /// The display unit's symbol.
    pub fn unit(self) -> &'static str {
        if let Pane::Probe(p) = self {
            return p.unit().symbol;
        }
        match self.series() {
            Some(s) => s.signal().display.symbol,
            None => units::MM.symbol,
        }
    }

    /// The y axis title: label and unit, e.g. "z − z_target \[mm\]".
    pub fn title(self) -> String {
        format!("{} [{}]", self.label(), self.unit())
    }

    /// The y axis title for a pane `height` tall \[points\]: the full title where it fits along
    /// the axis, else the short name and unit ("p_a \[MPa\]"), so that the rotated titles of
    /// stacked panes never run into each other.
    pub fn axis_title(self, height: f32) -> String {
        let full = self.title();
        // ~6 points a character at the axis' type size, with room for the ends
        if 6.0 * full.chars().count() as f32 + 8.0 <= height {
            full
        } else {
            format!("{} [{}]", self.short(), self.unit())
        }
    }

    /// The smallest span of values the pane shows, so that a resting signal is a flat line
    /// rather than magnified noise [display unit].
    fn min_span(self) -> f64 {
        match self {
            Pane::Dp => 1.0,
            Pane::Z => 2.0,
            Pane::Error => 0.2,
            Pane::Vz => 0.02,
            Pane::Y => 0.2,
            Pane::Pa => 1.0,
            Pane::Probe(p) => p.min_span(),
        }
    }
}

/// Where the pointer is over a pane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hover {
    pub pane: Pane,
    /// The time under the pointer \[s\] and the pane's value there [display unit].
    pub t: f64,
    pub y: f64,
}

/// What the friction dead band depends on: the scene generation (the parameters), the
/// target and whether the damper is on.
type DeadBandKey = (u64, u8, bool);

/// The plot area's view state (not remembered between runs).
#[derive(Debug, Clone)]
pub struct PlotState {
    /// The time range zoomed or panned to, shown in [`PlotRange::Free`] [s].
    free_x: Option<(f64, f64)>,
    /// The time mode chosen before zooming: a double-click goes back to it.
    zoom_from: PlotRange,
    /// The user zoomed the error pane's values: its automatic range is off until reset.
    error_y_user: bool,
    /// Last frame's panes and their transforms (to place the pointer before drawing).
    frames: Vec<(Pane, PlotTransform)>,
    /// The pointer over a pane, if it is.
    pub hover: Option<Hover>,
    /// The time range shown \[s\].
    pub shown: (f64, f64),
    /// The panes chosen but folded for want of room in the last frame.
    pub folded: Vec<Pane>,
    /// The friction dead band around a target [m], cached for (scene generation, target,
    /// damper): finding it takes a few hundred steady-state solutions.
    dead_band: Option<(DeadBandKey, Option<(f64, f64)>)>,
}

impl Default for PlotState {
    fn default() -> Self {
        Self {
            free_x: None,
            zoom_from: PlotRange::Follow,
            error_y_user: false,
            frames: Vec::new(),
            hover: None,
            shown: (0.0, 1e-3),
            folded: Vec::new(),
            dead_band: None,
        }
    }
}

/// The target the piston was sent to at each time: the steps of z_target [m].
pub struct Targets {
    steps: Vec<(f64, f64)>,
}

impl Targets {
    pub fn of(core: &AppCore) -> Self {
        let moves: Vec<Move> = core
            .run
            .log
            .moves
            .iter()
            .copied()
            .chain(core.current_move())
            .collect();
        Self::of_moves(core.params(), &moves, core.target())
    }

    /// The targets of a run that made `moves` (in time order) and was held at `held` when
    /// it made none.
    pub fn of_moves(
        p: &hydropos_core::model::Params,
        moves: &[Move],
        held: Option<Target>,
    ) -> Self {
        let before = match moves.first() {
            Some(m) => m.from.and_then(Target::from_number),
            None => held,
        };
        let mut steps: Vec<(f64, f64)> = before
            .map(|t| (f64::NEG_INFINITY, t.position(p)))
            .into_iter()
            .collect();
        steps.extend(moves.iter().map(|m| (m.t_start, m.z_target)));
        Self { steps }
    }

    /// The targets of a pinned run.
    pub fn of_pin(pin: &crate::pins::Pin) -> Self {
        let moves: Vec<Move> = pin.moves.iter().copied().chain(pin.open_move).collect();
        Self::of_moves(&pin.params, &moves, pin.controls.target())
    }

    /// z − z_target [mm] at each of `pts` ([t, z in mm]) that has a target.
    pub fn error_mm(&self, pts: impl IntoIterator<Item = [f64; 2]>) -> Vec<[f64; 2]> {
        pts.into_iter()
            .filter_map(|[t, z]| self.at(t).map(|zt| [t, z - units::MM.from_si(zt)]))
            .collect()
    }

    /// z_target at time `t` [m], if a target was commanded then.
    pub fn at(&self, t: f64) -> Option<f64> {
        let k = self.steps.partition_point(|&(t0, _)| t0 <= t);
        k.checked_sub(1).map(|k| self.steps[k].1)
    }
}

/// The index of the sample nearest to `t`.
fn nearest(ts: &[f64], t: f64) -> Option<usize> {
    let k = ts.partition_point(|&x| x < t);
    match (k.checked_sub(1), ts.get(k)) {
        (Some(a), Some(&b)) => Some(if t - ts[a] <= b - t { a } else { k }),
        (Some(a), None) => Some(a),
        (None, Some(_)) => Some(k),
        (None, None) => None,
    }
}

/// A pane's value at sample `i` [display unit].
pub fn value_at(core: &AppCore, targets: &Targets, pane: Pane, i: usize) -> Option<f64> {
    let h = &core.run.history;
    if let Pane::Probe(p) = pane {
        return core.run.probes.value(p, i);
    }
    match pane.series() {
        Some(s) => h.values(s).get(i).map(|&v| s.display(v)),
        None => {
            let t = *h.t.get(i)?;
            let z = *h.values(Series::Z).get(i)?;
            targets.at(t).map(|zt| units::MM.from_si(z - zt))
        }
    }
}

/// A value with four significant digits (no exponent for the ranges the panes show).
pub fn fmt_value(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 7) as usize;
    format!("{v:.digits$}")
}

/// What the marks of a pane are drawn from: the latest move and the bands around its target.
pub struct Marks {
    latest: Option<Move>,
    /// Whether the latest move has ended (its final position is known).
    done: bool,
    /// The friction dead band around the move's target [m].
    dead_band: Option<(f64, f64)>,
}

impl Marks {
    /// Half the ±2 % band, the position it is centred on and the target of the latest
    /// move [mm]: around the final position once the move has ended, around the target (2 %
    /// of the commanded travel) while it goes on.
    fn band(&self) -> Option<(f64, f64, f64)> {
        self.latest.map(|m| {
            let end = if self.done { m.z_end } else { m.z_target };
            let travel = units::MM.from_si((end - m.z_start).abs());
            (
                0.02 * travel,
                units::MM.from_si(end),
                units::MM.from_si(m.z_target),
            )
        })
    }

    /// The overshoot's peak [mm], when the move has ended and overshot.
    fn peak(&self) -> Option<f64> {
        let m = self.latest.filter(|_| self.done)?;
        let f = *m.settled_factors()?;
        (f.overshoot_pct > 0.0).then(|| {
            let travel = units::MM.from_si((m.z_end - m.z_start).abs());
            let dir = (m.z_target - m.z_start).signum();
            units::MM.from_si(m.z_end) + dir * f.overshoot_pct * 1e-2 * travel
        })
    }

    /// The error pane's automatic range: ± the largest of the ±2 % band, the friction dead
    /// band, the final deviation and how far the piston went beyond the target in the points
    /// `pts` of the error since the move began (the overshoot), with a margin [mm]. The
    /// approach from the other side runs off the pane.
    fn error_range(&self, pts: &[[f64; 2]]) -> f64 {
        let mut r: f64 = 0.1;
        if let (Some(m), Some((band, zf, zt))) = (self.latest, self.band()) {
            r = r.max((zf - zt).abs() + band);
            if let Some((lo, hi)) = self.dead_band {
                r = r.max((units::MM.from_si(lo) - zt).abs());
                r = r.max((units::MM.from_si(hi) - zt).abs());
            }
            let dir = (m.z_target - m.z_start).signum();
            let beyond = pts
                .iter()
                .filter(|p| p[0] >= m.t_start)
                .map(|p| p[1] * dir)
                .fold(0.0, f64::max);
            r = r.max(beyond);
        }
        1.3 * r
    }
}

/// What a pane's drawing reports back.
struct PaneOut {
    transform: PlotTransform,
    /// The time range after the user's pan or zoom in this pane, if they changed it.
    x_changed: Option<(f64, f64)>,
    reset: bool,
    maximise: bool,
    hide: bool,
    /// instrument: the pane was clicked at this time [s] (the cursor goes there).
    clicked: Option<f64>,
}

/// The least height of a pane [points]: below it the panes that do not fit are folded.
pub const MIN_PANE_H: f32 = 88.0;
/// The line listing the folded panes [points].
const FOLDED_LINE_H: f32 = 24.0;

/// The panes shown (`keep` of them, in their stacking order) and those folded: the probes'
/// panes are kept first, then the others in their order.
fn fold_panes(panes: &[Pane], keep: usize) -> (Vec<Pane>, Vec<Pane>) {
    let mut by_priority: Vec<Pane> = panes
        .iter()
        .copied()
        .filter(|p| matches!(p, Pane::Probe(_)))
        .collect();
    by_priority.extend(
        panes
            .iter()
            .copied()
            .filter(|p| !matches!(p, Pane::Probe(_))),
    );
    let kept = &by_priority[..keep.min(by_priority.len())];
    panes.iter().partition(|p| kept.contains(p))
}

/// Height of the bottom pane's time axis and its title [points].
const X_AXIS_H: f32 = 40.0;
/// Width of every pane's value axis, so the time axes line up [points].
const Y_AXIS_W: f32 = 78.0;

impl HydroUi {
    /// The panes drawn now: the maximised one, or those chosen, in their order.
    pub fn visible_panes(&self) -> Vec<Pane> {
        match self.maximised {
            Some(p) => vec![p],
            None => Pane::ALL
                .into_iter()
                .filter(|p| self.panes.contains(p))
                .chain(self.probe_panes())
                .collect(),
        }
    }

    /// The time range the mode shows [s].
    fn mode_range(&self, now: f64) -> (f64, f64) {
        match (self.range, self.plots.free_x) {
            (PlotRange::Follow, _) => {
                let t0 = (now - self.follow_window_s).max(0.0);
                (t0, now.max(t0 + 1e-3))
            }
            (PlotRange::Free, Some(x)) => x,
            (PlotRange::Full | PlotRange::Free, _) => (0.0, now.max(1e-3)),
        }
    }

    /// The friction dead band around the latest move's target (or the active one) [m].
    fn dead_band(&mut self, latest: Option<&Move>) -> Option<(f64, f64)> {
        let target = latest
            .and_then(|m| Target::from_number(m.to))
            .or_else(|| self.core.target())?;
        let damper = self.core.controls().damper;
        let key = (self.core.run.scene_generation, target.number(), damper);
        if let Some((k, band)) = self.plots.dead_band {
            if k == key {
                return band;
            }
        }
        let model = hydropos_core::model::system::CylinderModel::new(self.core.params().clone());
        let controls = hydropos_core::model::controls::Controls::holding(target, damper);
        let band = hydropos_core::model::steady::dead_band(&model, &controls).ok();
        self.plots.dead_band = Some((key, band));
        band
    }

    fn plot_header_ui(&mut self, ui: &mut egui::Ui, save: &mut bool, csv: &mut Option<bool>) {
        ui.horizontal_wrapped(|ui| {
            ui.label("Time axis:");
            let before = self.range;
            ui.selectable_value(&mut self.range, PlotRange::Follow, "follow");
            ui.selectable_value(&mut self.range, PlotRange::Full, "full history");
            ui.selectable_value(&mut self.range, PlotRange::Free, "free")
                .on_hover_text("wheel: zoom time · Shift+wheel: zoom values · drag: pan · right drag: zoom to a box · drag an axis: zoom it · double-click: reset");
            if self.range != before && self.range != PlotRange::Free {
                self.plots.free_x = None;
            }
            if self.range == PlotRange::Follow {
                ui.add(
                    egui::DragValue::new(&mut self.follow_window_s)
                        .range(0.01..=100.0)
                        .speed(0.01)
                        .suffix(" s window"),
                );
            }
            ui.separator();
            ui.label("Panes:");
            for p in Pane::ALL {
                let mut on = self.panes.contains(&p);
                let r = ui
                    .toggle_value(&mut on, p.short())
                    .on_hover_text(format!("show or hide the {} pane", p.title()));
                if r.changed() {
                    if on {
                        self.panes.push(p);
                    } else {
                        self.panes.retain(|&q| q != p);
                    }
                    self.maximised = None;
                }
            }
            self.probe_toggles_ui(ui);
            if let Some(m) = self.maximised {
                if ui
                    .button(format!("Restore panes ({} maximised)", m.label()))
                    .on_hover_text("M over the pane also restores them")
                    .clicked()
                {
                    self.maximised = None;
                }
            }
            ui.separator();
            if ui
                .button("Save PNG")
                .on_hover_text("P: the five plots over the time range shown, as one PNG figure in the recordings folder")
                .clicked()
            {
                *save = true;
            }
            if ui
                .button("Export CSV")
                .on_hover_text("the plotted signals over the time range shown, as CSV (SI units) in the recordings folder")
                .clicked()
            {
                *csv = Some(false);
            }
            if ui
                .button("CSV (all)")
                .on_hover_text("every plotted sample since the start, as CSV (SI units)")
                .clicked()
            {
                *csv = Some(true);
            }
            if ui
                .button("Export clip")
                .on_hover_text("the history shown as a GIF, MP4 or WebM video (rendered in the background)")
                .clicked()
            {
                self.clip.open = true;
            }
        });
    }

    /// One line under the header: the time and every shown pane's value at the cursor, or
    /// the key to the marks (outside the data, so no legend covers a curve).
    fn readout_ui(&self, ui: &mut egui::Ui, panes: &[Pane], targets: &Targets) {
        ui.horizontal_wrapped(|ui| {
            let sample = self
                .plots
                .hover
                .and_then(|h| nearest(&self.core.run.history.t, h.t));
            match sample {
                Some(i) => {
                    let t = self.core.run.history.t[i];
                    ui.strong(format!("cursor t = {t:.5} s"));
                    for &p in panes {
                        ui.separator();
                        let v =
                            value_at(&self.core, targets, p, i).map_or("–".to_string(), fmt_value);
                        ui.label(format!("{} = {v} {}", p.label(), p.unit()));
                    }
                }
                None => {
                    ui.weak(format!(
                        "{} samples · point at a plot for the values ·",
                        self.core.run.history.len()
                    ));
                    for (text, color) in [
                        ("target", colors::TARGET),
                        ("2 % band", colors::BAND),
                        ("friction dead band", colors::DEAD_BAND),
                        ("overshoot", colors::OVERSHOOT),
                        ("T time constant", colors::TIME_CONSTANT),
                        ("t_p setting time", colors::SETTING_TIME),
                    ] {
                        ui.colored_label(color, format!("— {text}"));
                    }
                }
            }
        });
    }

    pub(super) fn plots_ui(&mut self, ui: &mut egui::Ui) {
        // the panes fill the panel (a panel shrinks to what its content uses)
        ui.set_min_height(ui.available_height());
        let mut save = std::mem::take(&mut self.save_plots_requested);
        let mut csv = None;
        if !self.present.on {
            self.plot_header_ui(ui, &mut save, &mut csv);
        }
        // The pointer, placed with last frame's panes (the same as this frame's until a
        // pane moves).
        // (not through a window over the plots, such as the bond graph's)
        let layer = ui.layer_id();
        let on_top = |pos: egui::Pos2| ui.ctx().layer_id_at(pos).is_none_or(|l| l == layer);
        let pointer = ui.input(|i| i.pointer.hover_pos()).filter(|&p| on_top(p));
        self.plots.hover = pointer.and_then(|pos| {
            self.plots
                .frames
                .iter()
                .find(|(_, tr)| tr.frame().contains(pos))
                .map(|(pane, tr)| {
                    let v = tr.value_from_position(pos);
                    Hover {
                        pane: *pane,
                        t: v.x,
                        y: v.y,
                    }
                })
        });
        let panes = self.visible_panes();
        let targets = Targets::of(&self.core);
        self.readout_ui(ui, &panes, &targets);
        let now = self.core.time();
        let mut x = self.mode_range(now);
        let latest = self.core.latest_factors();
        let done = latest.is_some_and(|(_, done)| done);
        let latest = latest.map(|(m, _)| m);
        let marks = Marks {
            latest,
            done,
            dead_band: self.dead_band(latest.as_ref()),
        };
        if panes.is_empty() {
            ui.weak("no pane chosen: switch one on above");
        }
        // Every pane at least MIN_PANE_H tall (readable ticks and titles): those that do not
        // fit are folded into a line of buttons, the probes' panes (asked for last) kept.
        let gap = ui.spacing().item_spacing.y;
        let room = ui.available_height() - X_AXIS_H;
        let fits = |room: f32| ((room + gap) / (MIN_PANE_H + gap)).floor().max(1.0) as usize;
        let keep = if fits(room) >= panes.len() {
            panes.len()
        } else {
            fits(room - FOLDED_LINE_H)
        };
        let (panes, folded) = fold_panes(&panes, keep);
        self.plots.folded = folded.clone();
        if !folded.is_empty() {
            ui.horizontal_wrapped(|ui| {
                ui.weak("folded for room:");
                for &p in &folded {
                    if ui
                        .small_button(p.short())
                        .on_hover_text(format!(
                            "show the {} pane alone (M restores); a wider plot column or fewer panes unfold it",
                            p.title()
                        ))
                        .clicked()
                    {
                        self.maximised = Some(p);
                    }
                }
            });
        }
        let n = panes.len().max(1) as f32;
        let h = ((ui.available_height() - X_AXIS_H - gap * n) / n).max(40.0);
        let width_px = ui.available_width().max(50.0) as usize;
        let mut frames = Vec::with_capacity(panes.len());
        let mut clicked = None;
        for (k, &pane) in panes.iter().enumerate() {
            let last = k + 1 == panes.len();
            let height = if last { h + X_AXIS_H } else { h };
            let out = self.pane_ui(ui, pane, x, height, last, width_px, &targets, &marks);
            if let Some(nx) = out.x_changed {
                if self.range != PlotRange::Free {
                    self.plots.zoom_from = self.range;
                    self.range = PlotRange::Free;
                }
                self.plots.free_x = Some(nx);
                x = nx;
            }
            if out.reset {
                self.range = self.plots.zoom_from;
                self.plots.free_x = None;
                self.plots.error_y_user = false;
                x = self.mode_range(now);
            }
            if out.maximise {
                self.toggle_maximised(pane);
            }
            if out.hide {
                self.panes.retain(|&q| q != pane);
                self.maximised = None;
            }
            clicked = clicked.or(out.clicked);
            frames.push((pane, out.transform));
        }
        self.overlay_clicked(clicked);
        self.plots.frames = frames;
        self.plots.shown = x;
        if self.plots.hover.is_some() {
            // the readout follows the pointer even while the simulation is paused
            ui.ctx().request_repaint();
        }
        if save {
            self.push(Command::SavePlots { t0: x.0, t1: x.1 });
        }
        if let Some(all) = csv {
            let (t0, t1) = if all {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                x
            };
            self.push(Command::ExportCsv { t0, t1 });
        }
    }

    /// Where each pane's data area was drawn in the last frame.
    pub fn pane_rects(&self) -> Vec<(Pane, egui::Rect)> {
        self.plots
            .frames
            .iter()
            .map(|(p, tr)| (*p, *tr.frame()))
            .collect()
    }

    /// The values' range each pane showed in the last frame [display unit].
    pub fn pane_value_ranges(&self) -> Vec<(Pane, (f64, f64))> {
        self.plots
            .frames
            .iter()
            .map(|(p, tr)| (*p, (tr.bounds().min()[1], tr.bounds().max()[1])))
            .collect()
    }

    /// Maximises `pane`, or restores every chosen pane when it is maximised.
    pub(super) fn toggle_maximised(&mut self, pane: Pane) {
        self.maximised = if self.maximised == Some(pane) {
            None
        } else {
            Some(pane)
        };
    }

    /// One pane over the time range `x`; `last` carries the time axis.
    #[allow(clippy::too_many_arguments)]
    fn pane_ui(
        &mut self,
        ui: &mut egui::Ui,
        pane: Pane,
        x: (f64, f64),
        height: f32,
        last: bool,
        width_px: usize,
        targets: &Targets,
        marks: &Marks,
    ) -> PaneOut {
        // The wheel over this pane: time (x) zoom around the pointer, values with Shift.
        let hover = self.plots.hover.filter(|h| h.pane == pane);
        let (wheel, zoom, shift) = ui.input(|i| {
            (
                i.smooth_scroll_delta.x + i.smooth_scroll_delta.y,
                i.zoom_delta(),
                i.modifiers.shift,
            )
        });
        let factor = (wheel as f64 * 0.003).exp() * zoom as f64;
        let mut x_set = x;
        let mut y_zoom = None;
        if let Some(h) = hover {
            if (factor - 1.0).abs() > 1e-9 {
                if shift {
                    y_zoom = Some((h.y, factor));
                } else {
                    let span = ((x.1 - x.0) / factor).max(1e-5);
                    let u = ((h.t - x.0) / (x.1 - x.0)).clamp(0.0, 1.0);
                    x_set = (h.t - u * span, h.t + (1.0 - u) * span);
                }
            }
        }
        let error_auto = pane == Pane::Error && !self.plots.error_y_user;
        let dark = self.dark;
        let core = &self.core;
        let series_pts: Vec<[f64; 2]> = match (pane, pane.series()) {
            (Pane::Probe(p), _) => core.run.probes.decimated(p, x_set.0, x_set.1, width_px),
            (_, Some(s)) => core.run.history.decimated(s, x_set.0, x_set.1, width_px),
            (_, None) => targets.error_mm(core.run.history.decimated(
                Series::Z,
                x_set.0,
                x_set.1,
                width_px,
            )),
        };
        let error_r = marks.error_range(&series_pts);
        let (lo, hi) = series_pts
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p[1]), b.max(p[1]))
            });
        let cursor = hover
            .or(self.plots.hover)
            .and_then(|h| nearest(&core.run.history.t, h.t))
            .filter(|&i| {
                let t = core.run.history.t[i];
                t >= x_set.0 && t <= x_set.1
            })
            .and_then(|i| Some((core.run.history.t[i], value_at(core, targets, pane, i)?)));

        let mut plot = Plot::new(("pane", pane))
            .height(height)
            .allow_scroll(false)
            .allow_zoom(false)
            .allow_boxed_zoom(true)
            .allow_axis_zoom_drag(true)
            .allow_double_click_reset(true)
            .show_x(false)
            .show_y(false)
            .auto_bounds([false, !error_auto])
            .y_grid_spacer(nice_spacer(10.0, 22.0))
            // labels 50 points apart: three or more in the narrow column beside the 3D view
            .x_grid_spacer(nice_spacer(16.0, 50.0))
            .custom_y_axes(vec![AxisHints::new_y()
                .formatter(tick_label)
                .label(pane.axis_title(height))
                .min_thickness(Y_AXIS_W)
                .label_spacing(18.0..=30.0)])
            .custom_x_axes(vec![AxisHints::new_x()
                .formatter(tick_label)
                .label("t [s]")
                // three labels or more in a narrow column beside the 3D view
                .label_spacing(45.0..=70.0)])
            .show_axes([last, true]);
        // The values the pane shows: the error pane's own range, else the data's, widened to
        // the pane's smallest span (a single sample or a resting signal included).
        let data_y = if error_auto {
            Some((-error_r, error_r))
        } else {
            shown_range(lo, hi, pane.min_span())
        };
        if let Some((a, b)) = data_y.filter(|_| !error_auto) {
            plot = plot.include_y(a).include_y(b);
        }
        let curve = if dark {
            colors::CURVE_DARK
        } else {
            colors::CURVE
        };
        // instrument: cursor, event ticks, pins (ui/plot_overlays.rs)
        let overlay = self.overlay();
        let resp = plot.show(ui, |pui| {
            pui.set_plot_bounds_x(x_set.0..=x_set.1);
            if error_auto {
                pui.set_plot_bounds_y(-error_r..=error_r);
            }
            if let Some((c, f)) = y_zoom {
                let r = pui.plot_bounds().range_y();
                let (a, b) = (*r.start(), *r.end());
                pui.set_plot_bounds_y((c - (c - a) / f)..=(c + (b - c) / f));
            }
            overlay.draw_under(pui, pane, targets, x_set.0, x_set.1);
            pui.line(
                Line::new(pane.title(), PlotPoints::from(series_pts))
                    .color(curve)
                    .width(2.0),
            );
            draw_marks(pui, pane, x_set, marks);
            if let Some((t, v)) = cursor {
                draw_cursor(pui, x_set, t, v, pane);
            }
            overlay.draw(pui, pane, x_set.0, x_set.1, width_px, data_y)
        });
        Overlay::after(&resp.inner, &resp.response);
        let clicked = resp.inner.clicked;
        let r = resp.transform.bounds().range_x();
        let (a, b) = (*r.start(), *r.end());
        let tol = 1e-9 * (x_set.1 - x_set.0).abs().max(1e-9);
        let x_changed = if (a - x_set.0).abs() > tol || (b - x_set.1).abs() > tol || x_set != x {
            Some((a, b))
        } else {
            None
        };
        if error_auto {
            let ry = resp.transform.bounds().range_y();
            if (ry.start() + error_r).abs() > 1e-9 || (ry.end() - error_r).abs() > 1e-9 {
                self.plots.error_y_user = true;
            }
        }
        let response = resp.response;
        let reset = response.double_clicked();
        let mut maximise = false;
        let mut hide = false;
        let maximised = self.maximised == Some(pane);
        response.context_menu(|ui| {
            let text = if maximised {
                "Restore all panes (M)"
            } else {
                "Maximise this pane (M)"
            };
            if ui.button(text).clicked() {
                maximise = true;
                ui.close();
            }
            if ui.button("Hide this pane").clicked() {
                hide = true;
                ui.close();
            }
        });
        PaneOut {
            transform: resp.transform,
            x_changed,
            reset,
            maximise,
            hide,
            clicked,
        }
    }
}

/// The values' range a pane shows for data in `[lo, hi]` (None: no data): at least
/// `min_span` wide, around the data's middle.
fn shown_range(lo: f64, hi: f64, min_span: f64) -> Option<(f64, f64)> {
    if !(lo.is_finite() && hi.is_finite()) {
        return None;
    }
    if hi - lo >= min_span {
        return Some((lo, hi));
    }
    let mid = 0.5 * (lo + hi);
    Some((mid - 0.5 * min_span, mid + 0.5 * min_span))
}

/// A tick label with the decimals its step needs (0.005 s steps: "0.015", not "0.01").
fn tick_label(mark: egui_plot::GridMark, _range: &std::ops::RangeInclusive<f64>) -> String {
    let decimals = (-mark.step_size.abs().log10() - 1e-9)
        .ceil()
        .clamp(0.0, 9.0) as usize;
    let v = if mark.value.abs() < 1e-12 * mark.step_size.abs() {
        0.0
    } else {
        mark.value
    };
    format!("{v:.decimals$}")
}

/// The smallest of 1, 2, 5 × 10ⁿ at least `x` (> 0).
fn nice_step(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= x * (1.0 - 1e-9))
        .unwrap_or(10.0 * p)
}

/// Grid lines on 1-2-5 steps: minor ones at least `minor_px` apart, labelled ones at least
/// `label_px` (so tick labels never crowd or overlap, whatever the pane's size).
fn nice_spacer(
    minor_px: f64,
    label_px: f64,
) -> impl Fn(egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    egui_plot::uniform_grid_spacer(move |input: egui_plot::GridInput| {
        // the input's base step spans the plot's minimum grid spacing, 8 points
        let per_px = (input.base_step_size / 8.0).abs().max(f64::MIN_POSITIVE);
        let major = nice_step(per_px * label_px);
        [nice_step(per_px * minor_px).min(major), major, 10.0 * major]
    })
}

/// What is drawn over a pane's data at times in `x` (the time range shown): the latest
/// move's target, ±2 % band, T, t_p and overshoot on z; on z − z_target the target (0), the
/// band and the friction dead band.
fn draw_marks(pui: &mut PlotUi, pane: Pane, x: (f64, f64), marks: &Marks) {
    let Some(m) = marks.latest.filter(|m| m.t_start <= x.1) else {
        return;
    };
    let Some((band, zf, zt)) = marks.band() else {
        return;
    };
    // T and t_p only once they are defined (the move settled)
    let f = m.settled_factors().copied();
    let time_marks = |pui: &mut PlotUi| {
        let Some(f) = f else { return };
        if f.time_constant_ms.is_finite() {
            pui.vline(
                VLine::new("T", m.t_start + units::MS.to_si(f.time_constant_ms))
                    .color(colors::TIME_CONSTANT),
            );
        }
        if f.setting_time_ms > 0.0 {
            pui.vline(
                VLine::new("t_p", m.t_start + units::MS.to_si(f.setting_time_ms))
                    .color(colors::SETTING_TIME),
            );
        }
    };
    match pane {
        Pane::Z => {
            pui.hline(HLine::new("target", zt).color(colors::TARGET));
            pui.hline(HLine::new("2 % band", zf + band).color(colors::BAND));
            pui.hline(HLine::new("2 % band", zf - band).color(colors::BAND));
            time_marks(pui);
            if let Some(peak) = marks.peak() {
                pui.hline(HLine::new("overshoot", peak).color(colors::OVERSHOOT));
            }
        }
        Pane::Error => {
            if let Some((lo, hi)) = marks.dead_band {
                let (lo, hi) = (units::MM.from_si(lo) - zt, units::MM.from_si(hi) - zt);
                // unnamed: the key over the panes names it (a span writes its name inside)
                pui.span(
                    Span::new("", lo..=hi)
                        .axis(egui_plot::Axis::Y)
                        .fill(colors::DEAD_BAND_FILL)
                        .border_color(colors::DEAD_BAND),
                );
            }
            for edge in [zf - zt - band, zf - zt + band] {
                pui.hline(
                    HLine::new("2 % band", edge)
                        .color(colors::BAND)
                        .style(egui_plot::LineStyle::dashed_loose()),
                );
            }
            pui.hline(HLine::new("target", 0.0).color(colors::TARGET));
            if let Some(peak) = marks.peak() {
                pui.hline(HLine::new("overshoot", peak - zt).color(colors::OVERSHOOT));
            }
            time_marks(pui);
        }
        _ => {}
    }
}

/// The cursor in a pane: a vertical line at `t` and the pane's value `v` beside a dot.
fn draw_cursor(pui: &mut PlotUi, x: (f64, f64), t: f64, v: f64, pane: Pane) {
    pui.vline(VLine::new("", t).color(colors::CURSOR_MARK).width(1.0));
    pui.points(
        Points::new("", vec![[t, v]])
            .radius(3.5)
            .color(colors::CURSOR_MARK),
    );
    let r = pui.plot_bounds().range_y();
    let anchor = cursor_anchor(t, v, x, (*r.start(), *r.end()));
    pui.text(
        Text::new(
            "",
            PlotPoint::new(t, v),
            egui::RichText::new(format!(" {} {} ", fmt_value(v), pane.unit()))
                .size(14.0)
                .strong(),
        )
        .color(colors::CURSOR_MARK)
        .anchor(anchor),
    );
}

/// Where the cursor's value label hangs from its point: towards the middle of the pane on
/// both axes, so that it stays inside the pane (issue 25: a value near a pane's top was cut
/// off above it).
fn cursor_anchor(t: f64, v: f64, x: (f64, f64), y: (f64, f64)) -> egui::Align2 {
    let right_half = t > 0.5 * (x.0 + x.1);
    let upper_half = v > 0.5 * (y.0 + y.1);
    match (right_half, upper_half) {
        (true, true) => egui::Align2::RIGHT_TOP,
        (true, false) => egui::Align2::RIGHT_BOTTOM,
        (false, true) => egui::Align2::LEFT_TOP,
        (false, false) => egui::Align2::LEFT_BOTTOM,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The label hangs from its point towards the pane's middle: below a point near the top,
    /// above one near the bottom, left of one near the right edge.
    #[test]
    fn the_cursor_s_value_hangs_into_the_pane() {
        let (x, y) = ((0.0, 1.0), (-2.0, 2.0));
        let a = cursor_anchor(0.9, 1.9, x, y);
        assert_eq!(
            a,
            egui::Align2::RIGHT_TOP,
            "near the top right: left of and below it"
        );
        assert_eq!(cursor_anchor(0.1, -1.9, x, y), egui::Align2::LEFT_BOTTOM);
        assert_eq!(cursor_anchor(0.1, 1.9, x, y), egui::Align2::LEFT_TOP);
        assert_eq!(cursor_anchor(0.9, -1.9, x, y), egui::Align2::RIGHT_BOTTOM);
    }

    #[test]
    fn a_pane_shows_at_least_its_smallest_span() {
        assert_eq!(shown_range(40.0, 40.0, 2.0), Some((39.0, 41.0)));
        assert_eq!(shown_range(0.0, 0.5, 2.0), Some((-0.75, 1.25)));
        assert_eq!(shown_range(-3.0, 40.0, 2.0), Some((-3.0, 40.0)));
        assert_eq!(shown_range(f64::INFINITY, f64::NEG_INFINITY, 2.0), None);
    }

    #[test]
    fn nearest_sample_and_values() {
        let ts = [0.0, 1.0, 2.0];
        assert_eq!(nearest(&ts, -5.0), Some(0));
        assert_eq!(nearest(&ts, 0.4), Some(0));
        assert_eq!(nearest(&ts, 0.6), Some(1));
        assert_eq!(nearest(&ts, 9.0), Some(2));
        assert_eq!(nearest(&[], 1.0), None);
        assert_eq!(fmt_value(12.3456), "12.35");
        assert_eq!(fmt_value(-0.0012345), "-0.001234");
        assert_eq!(fmt_value(1234.4), "1234");
    }

    /// Issue 25: a short pane's axis title is short enough not to run into its neighbours'.
    #[test]
    fn short_panes_get_short_axis_titles() {
        for p in Pane::ALL {
            let t = p.axis_title(MIN_PANE_H);
            assert!(
                6.0 * t.chars().count() as f32 + 8.0 <= MIN_PANE_H,
                "{t} in a pane of {MIN_PANE_H}"
            );
            assert!(t.ends_with(&format!("[{}]", p.unit())));
        }
        assert_eq!(Pane::Pa.axis_title(400.0), "accumulator p_a [MPa]");
        assert_eq!(Pane::Pa.axis_title(MIN_PANE_H), "p_a [MPa]");
    }

    #[test]
    fn every_pane_has_a_title_with_its_unit() {
        let titles: Vec<String> = Pane::ALL.iter().map(|p| p.title()).collect();
        assert_eq!(
            titles,
            [
                "p1 − p2 [MPa]",
                "z [mm]",
                "z − z_target [mm]",
                "v_z [m/s]",
                "spool y [mm]",
                "accumulator p_a [MPa]"
            ]
        );
    }
}

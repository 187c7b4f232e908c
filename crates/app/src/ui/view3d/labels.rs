//! The labelled cutaway (toggled with `L` or the view's **Labels** button): each part's name
//! in a box with a leader line to it, the targets' marks along the stroke (the active one
//! highlighted), valve badges OPEN / CLOSED, a magnified gauge of z − z_target, and the name
//! and live values of the part under the pointer. Positions come from
//! [`hydropos_scene::labels`] (the scene's layout projected with the view's camera), so a label
//! cannot drift from its part.

use eframe::egui::{self, Align2, FontId, Key, Pos2, Rect, Stroke};

use hydropos_core::sim::Snapshot;
use hydropos_core::units;
use hydropos_palette::ui as colors;
use hydropos_scene::labels::{self, Label};
use hydropos_scene::{Camera, SceneMeshes};

/// Where the window keeps whether labels are on (egui's persisted memory).
fn on_id() -> egui::Id {
    egui::Id::unique("hydropos.labels_on")
}

/// Whether the cutaway's labels are on (off until `L` or the button turns them on; the
/// choice is remembered between runs).
pub fn labels_on(ctx: &egui::Context) -> bool {
    ctx.data_mut(|d| *d.get_persisted_mut_or(on_id(), false))
}

pub fn set_labels_on(ctx: &egui::Context, on: bool) {
    ctx.data_mut(|d| d.insert_persisted(on_id(), on));
}

/// What the last frame laid out: each label's name and box (for tests and tools).
#[derive(Debug, Clone, Default)]
pub struct LaidOut {
    pub labels: Vec<(&'static str, Rect)>,
    pub badges: Vec<String>,
    /// Every box drawn (names and badges), and each one's leader line (box, anchor).
    pub boxes: Vec<Rect>,
    pub leaders: Vec<(Pos2, Pos2)>,
    pub gauge: Option<String>,
    pub gauge_rect: Option<Rect>,
    /// The targets' marks (their discs).
    pub targets: Vec<Rect>,
    /// Labels left out for room, and the note that says so.
    pub hidden: usize,
    pub note: Option<Rect>,
    pub hovered: Option<String>,
}

impl LaidOut {
    /// Everything placed on the drawing: the boxes (names and badges), the gauge, its note
    /// and the targets' marks — what other words over the view must keep clear of.
    pub fn occupied(&self) -> Vec<Rect> {
        let mut v = self.boxes.clone();
        v.extend(self.gauge_rect);
        v.extend(self.note);
        v.extend(self.targets.iter().copied());
        v
    }
}

pub fn laid_out(ctx: &egui::Context) -> LaidOut {
    ctx.data(|d| d.get_temp::<LaidOut>(egui::Id::unique("hydropos.labels_laid_out")))
        .unwrap_or_default()
}

/// The `L` key and the toggle button in the view's top left corner.
pub fn toggle_ui(ui: &mut egui::Ui, rect: Rect) {
    let ctx = ui.ctx().clone();
    let mut on = labels_on(&ctx);
    if !ctx.egui_wants_keyboard_input() && ui.input(|i| i.key_pressed(Key::L)) {
        on = !on;
    }
    let button = Rect::from_min_size(rect.min + egui::vec2(8.0, 8.0), egui::vec2(120.0, 28.0));
    let resp = ui.put(
        button,
        egui::Button::selectable(on, egui::RichText::new("Labels (L)").size(16.0)),
    );
    if resp.clicked() {
        on = !on;
    }
    set_labels_on(&ctx, on);
}

/// Draws the labels over the view `rect` for the snapshot `s` seen through `camera`, clear of
/// `keys` (the colour bar, the info box, the toggle).
pub fn labels_ui(
    ui: &egui::Ui,
    painter: &egui::Painter,
    rect: Rect,
    keys: &[Rect],
    scene: &SceneMeshes,
    camera: &Camera,
    s: &Snapshot,
) {
    let ctx = ui.ctx();
    let mut out = LaidOut::default();
    if !labels_on(ctx) {
        ctx.data_mut(|d| d.insert_temp(egui::Id::unique("hydropos.labels_laid_out"), out));
        return;
    }
    let l = &scene.layout;
    let view = [rect.width() as f64, rect.height() as f64];
    let to_screen = |p: [f64; 3]| {
        labels::project(camera, view, p).map(|q| rect.min + egui::vec2(q[0] as f32, q[1] as f32))
    };
    // Text large enough for the back of a lecture hall at 1280×800 and up.
    let size = (rect.height() / 28.0).clamp(16.0, 28.0);
    let font = FontId::proportional(size);
    let box_h = (size * 1.5) as f64;

    // Targets 1–4 along the stroke, the active one highlighted; a mark that would touch its
    // neighbour along the stroke stands higher on a longer stem (targets 3 and 4 are 10 mm
    // apart: their discs overlapped).
    let mut marks: Vec<(usize, Pos2, bool, f32)> = (0..l.targets.len())
        .filter_map(|k| {
            let p = to_screen(labels::target_mark(l, k))?;
            let active = s.target.map(|t| t.number() as usize) == Some(k + 1);
            let r = if active { size * 0.75 } else { size * 0.55 };
            Some((k, p, active, r))
        })
        .collect();
    marks.sort_by(|a, b| a.1.x.total_cmp(&b.1.x));
    let mut raised = vec![0.0f32; marks.len()];
    for i in 1..marks.len() {
        let (a, b) = (&marks[i - 1], &marks[i]);
        if b.1.x - a.1.x < a.3 + b.3 + 2.0 && raised[i - 1] == 0.0 {
            // b's disc centre a clear gap above a's (the centres stand 2.2 r over the stroke)
            raised[i] = 2.2 * (a.3 - b.3) + a.3 + b.3 + 4.0;
        }
    }
    for ((k, p, active, r), up) in marks.into_iter().zip(raised) {
        let c = if active {
            colors::TARGET_ACTIVE
        } else {
            colors::TARGET_MARK
        };
        painter.line_segment([p, p - egui::vec2(0.0, r * 1.2 + up)], Stroke::new(3.0, c));
        let centre = p - egui::vec2(0.0, r * 2.2 + up);
        painter.circle_filled(centre, r, c);
        out.targets
            .push(Rect::from_center_size(centre, egui::Vec2::splat(2.0 * r)));
        painter.text(
            centre,
            Align2::CENTER_CENTER,
            format!("{}", k + 1),
            FontId::proportional(r * 1.4),
            colors::MARK_NUMBER,
        );
    }

    // One row of boxes above the drawing and one below it, the valves' badges in the top row
    // with the parts' names: each row keeps its anchors' order, so no two leaders cross. The
    // rows keep clear of the keys over the view (the colour bar bounds them at the right, the
    // info box and the toggle push the top row down); what has no room is left out, said.
    let anchors: Vec<(Label, [f64; 2])> = labels::shown(s)
        .filter_map(|lb| {
            to_screen(labels::anchor(lb, l, s))
                .filter(|p| rect.contains(*p))
                .map(|p| (lb, [(p.x - rect.left()) as f64, (p.y - rect.top()) as f64]))
        })
        .collect();
    let axis_y = labels::project(camera, view, [0.0, 0.0, 0.0]).map_or(view[1] / 2.0, |p| p[1]);
    let big = FontId::proportional(size * 1.1);
    let badge_text = |lb: Label| {
        let (open, name) = match lb {
            Label::Valve1 => (s.controls.valve_1, "I"),
            _ => (s.controls.valve_2, "II"),
        };
        (
            open,
            format!("valve {name}: {}", if open { "OPEN" } else { "CLOSED" }),
        )
    };
    let is_valve = |lb: Label| matches!(lb, Label::Valve1 | Label::Valve2);
    let width_of = |lb: Label| {
        let (text, f) = if is_valve(lb) {
            (badge_text(lb).1, big.clone())
        } else {
            (lb.name().to_string(), font.clone())
        };
        painter.layout_no_wrap(text, f, colors::LABEL_TEXT).size().x as f64 + 0.8 * size as f64
    };
    let bar = keys.iter().max_by(|a, b| a.left().total_cmp(&b.left()));
    let right = bar.map_or(rect.right(), |b| b.left()) - rect.left() - 8.0;
    let top = keys
        .iter()
        .filter(|k| Some(*k) != bar)
        .map(|k| k.bottom() - rect.top() + 6.0)
        .fold(44.0f32, f32::max) as f64;
    let lowest = anchors
        .iter()
        .filter(|(_, a)| a[1] > axis_y)
        .map(|(_, a)| a[1])
        .fold(axis_y, f64::max);
    let rows = [top, (lowest + 0.6 * box_h).min(view[1] - box_h - 4.0)];
    let (placed, hidden) = labels::place(
        &anchors,
        [8.0, right as f64],
        box_h,
        rows,
        axis_y,
        &width_of,
    );
    out.hidden = hidden.len();
    // the gauge under the top row at the left, drawn before the leaders so they stay seen
    let gauge_top = rect.top() + (top + box_h) as f32 + 10.0;
    let (gauge, gauge_rect) = gauge_ui(painter, rect, gauge_top, s, &l.targets, size);
    out.gauge = Some(gauge);
    out.gauge_rect = Some(gauge_rect);
    if !hidden.is_empty() {
        let note = format!(
            "{} label{} left out for room: point at a part for its name",
            hidden.len(),
            if hidden.len() == 1 { "" } else { "s" }
        );
        let g = painter.layout_no_wrap(note, FontId::proportional(size * 0.7), colors::LEGEND_TEXT);
        // under the gauge, in the corner the drawing leaves free
        let b = Rect::from_min_size(
            Pos2::new(gauge_rect.left(), gauge_rect.bottom() + 4.0),
            g.size() + egui::vec2(8.0, 4.0),
        );
        painter.rect_filled(b, 3.0, colors::LABEL_BACKGROUND);
        painter.galley(b.min + egui::vec2(4.0, 2.0), g, colors::LEGEND_TEXT);
        out.note = Some(b);
    }
    for p in placed {
        let b = Rect::from_min_size(
            rect.min + egui::vec2(p.at[0] as f32, p.at[1] as f32),
            egui::vec2(p.size[0] as f32, p.size[1] as f32),
        );
        let a = rect.min + egui::vec2(p.anchor[0] as f32, p.anchor[1] as f32);
        let from = if a.y < b.top() {
            b.center_top()
        } else {
            b.center_bottom()
        };
        if matches!(p.label, Label::Valve1 | Label::Valve2) {
            let (open, text) = badge_text(p.label);
            let fill = if open {
                colors::BADGE_OPEN
            } else {
                colors::BADGE_CLOSED
            };
            painter.line_segment([from, a], Stroke::new(2.0, fill));
            out.leaders.push((from, a));
            out.boxes.push(b);
            painter.rect_filled(b, 5.0, fill);
            painter.text(
                b.center(),
                Align2::CENTER_CENTER,
                &text,
                big.clone(),
                colors::BADGE_TEXT,
            );
            out.badges.push(text);
            continue;
        }
        painter.line_segment([from, a], Stroke::new(2.0, colors::LEADER));
        out.leaders.push((from, a));
        out.boxes.push(b);
        painter.circle_filled(a, 3.5, colors::LEADER);
        painter.rect_filled(b, 4.0, colors::LABEL_BACKGROUND);
        painter.text(
            b.center(),
            Align2::CENTER_CENTER,
            p.label.name(),
            font.clone(),
            colors::LABEL_TEXT,
        );
        out.labels.push((p.label.name(), b));
    }

    // The part under the pointer: its name and live values.
    if let Some(pointer) = ui.ctx().pointer_hover_pos().filter(|p| rect.contains(*p)) {
        let near = labels::shown(s)
            .filter_map(|lb| to_screen(labels::anchor(lb, l, s)).map(|p| (lb, p)))
            .map(|(lb, p)| (lb, p.distance(pointer)))
            .filter(|(_, d)| *d < 2.0 * size)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let on_box = out
            .labels
            .iter()
            .find(|(_, b)| b.contains(pointer))
            .and_then(|(n, _)| Label::ALL.into_iter().find(|lb| lb.name() == *n));
        if let Some(lb) = on_box.or(near.map(|n| n.0)) {
            let text = format!("{}\n{}", lb.name(), lb.values(s));
            let g = painter.layout_no_wrap(text.clone(), font.clone(), colors::LABEL_TEXT);
            let mut b = Rect::from_min_size(
                pointer + egui::vec2(16.0, 16.0),
                g.size() + egui::vec2(16.0, 10.0),
            );
            if b.right() > rect.right() {
                b = b.translate(egui::vec2(-b.width() - 32.0, 0.0));
            }
            if b.bottom() > rect.bottom() {
                b = b.translate(egui::vec2(0.0, -b.height() - 32.0));
            }
            painter.rect_filled(b, 5.0, colors::LABEL_BACKGROUND);
            painter.text(
                b.min + egui::vec2(8.0, 5.0),
                Align2::LEFT_TOP,
                &text,
                font.clone(),
                colors::LABEL_TEXT,
            );
            out.hovered = Some(text);
        }
    }
    ctx.data_mut(|d| d.insert_temp(egui::Id::unique("hydropos.labels_laid_out"), out));
}

fn gauge_height(size: f32) -> f32 {
    size * 3.6
}

/// The magnified gauge of z − z_target (top left): ±2 mm across (±10 mm when further off), so the
/// 1.2 mm a stuck piston stays short of its target is a needle well off the centre.
fn gauge_ui(
    painter: &egui::Painter,
    rect: Rect,
    top: f32,
    s: &Snapshot,
    targets: &[f64; 4],
    size: f32,
) -> (String, Rect) {
    let w = (size * 16.0).min(rect.width() * 0.45);
    let h = gauge_height(size);
    // Top left, under the row of labels (the drawing is centred, the corner is free).
    let b = Rect::from_min_size(Pos2::new(rect.left() + 8.0, top), egui::vec2(w, h));
    painter.rect_filled(b, 5.0, colors::LABEL_BACKGROUND);
    let Some(target) = s.target else {
        let text = "z − z_target: no target selected".to_string();
        painter.text(
            b.center(),
            Align2::CENTER_CENTER,
            &text,
            FontId::proportional(size),
            colors::LABEL_TEXT,
        );
        return (text, b);
    };
    let dz = s.state.z - targets[target.number() as usize - 1];
    let dz_mm = units::MM.from_si(dz);
    let span = if dz_mm.abs() <= 2.0 { 2.0 } else { 10.0 };
    let text = format!("z − z_target {} = {dz_mm:+.3} mm", target.number());
    painter.text(
        b.center_top() + egui::vec2(0.0, 4.0),
        Align2::CENTER_TOP,
        &text,
        FontId::proportional(size),
        colors::LABEL_TEXT,
    );
    let y = b.bottom() - size * 1.0;
    let (x0, x1) = (b.left() + size, b.right() - size);
    let x_of = |v: f64| x0 + (x1 - x0) * ((v / span).clamp(-1.0, 1.0) as f32 * 0.5 + 0.5);
    painter.line_segment(
        [Pos2::new(x0, y), Pos2::new(x1, y)],
        Stroke::new(2.0, colors::LEADER),
    );
    for k in -4..=4 {
        let v = span * k as f64 / 4.0;
        let tall = if k % 2 == 0 { size * 0.5 } else { size * 0.25 };
        let x = x_of(v);
        painter.line_segment(
            [Pos2::new(x, y - tall), Pos2::new(x, y)],
            Stroke::new(if k == 0 { 3.0 } else { 1.5 }, colors::LEADER),
        );
        if k % 2 == 0 {
            painter.text(
                Pos2::new(x, y + 2.0),
                Align2::CENTER_TOP,
                format!("{v:+}"),
                FontId::proportional(size * 0.6),
                colors::LEGEND_TEXT,
            );
        }
    }
    let x = x_of(dz_mm);
    painter.line_segment(
        [Pos2::new(x, y - size * 1.1), Pos2::new(x, y + size * 0.2)],
        Stroke::new(4.0, colors::NEEDLE),
    );
    (text, b)
}

//! The bond graph's display list ([`hydropos_core::bondgraph::draw`]) painted with egui's painter:
//! the same shapes as the SVG, mapped from design px to the screen by one scale and offset,
//! and the hit-testing of what the pointer is over.

use eframe::egui::{self, Align, Color32, FontId, Pos2, Rect, Stroke};
use egui::text::{LayoutJob, TextFormat};

use hydropos_core::bondgraph::draw::{Anchor, Drawing, Group, Shape, Tag};
use hydropos_palette::bondgraph as colors;

/// Text is never painted smaller than this \[points\], however small the picture is scaled:
/// below it the values cannot be read. The layout has room for it from about half the
/// design size (a picture 960 points wide).
pub const MIN_TEXT: f32 = 10.5;
/// The same for the title and the legend, which have less room to grow (the legend's lines
/// end near the right edge) and are read once.
const MIN_NOTE: f32 = 8.0;

/// Design px → screen points: `origin + p·scale`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    pub origin: Pos2,
    pub scale: f32,
}

impl View {
    pub fn to_screen(&self, p: [f32; 2]) -> Pos2 {
        self.origin + egui::vec2(p[0], p[1]) * self.scale
    }
}

/// A text as painted: its characters, where it is on the screen and what it shows.
#[derive(Debug, Clone, PartialEq)]
pub struct PaintedText {
    pub text: String,
    pub rect: Rect,
    pub tag: Tag,
}

fn text_job(
    spans: &[hydropos_core::bondgraph::draw::Span],
    size: f32,
    color: Color32,
) -> LayoutJob {
    let mut job = LayoutJob::default();
    for s in spans {
        let (sz, valign) = if s.sub {
            (size * 0.7, Align::BOTTOM)
        } else {
            (size, Align::Center)
        };
        job.append(
            &s.text,
            0.0,
            TextFormat {
                font_id: FontId::proportional(sz),
                color,
                valign,
                ..Default::default()
            },
        );
    }
    job
}

/// The baseline's distance from the top of a galley (its first glyph's), else 0.8 em.
fn baseline(galley: &egui::Galley, size: f32) -> f32 {
    galley
        .rows
        .first()
        .and_then(|r| r.row.glyphs.first().map(|g| r.pos.y + g.pos.y))
        .unwrap_or(0.8 * size)
}

/// Paints one text shape; returns its rectangle.
#[allow(clippy::too_many_arguments)]
fn paint_text(
    painter: &egui::Painter,
    view: &View,
    pos: [f32; 2],
    spans: &[hydropos_core::bondgraph::draw::Span],
    size: f32,
    color: Color32,
    anchor: Anchor,
    bold: bool,
    halo: bool,
    floor: f32,
) -> Rect {
    let px = (size * view.scale).max(floor);
    let galley = painter.layout_job(text_job(spans, px, color));
    let w = galley.size().x;
    let p = view.to_screen(pos);
    let x = match anchor {
        Anchor::Start => p.x,
        Anchor::Middle => p.x - 0.5 * w,
        Anchor::End => p.x - w,
    };
    let top = p.y - baseline(&galley, px);
    // the glyphs' box: cap height above the baseline, a little below it
    let glyphs = Rect::from_min_max(
        egui::pos2(x - 1.0, p.y - 0.78 * px),
        egui::pos2(x + w + 1.0, p.y + 0.24 * px),
    );
    if halo {
        painter.rect_filled(glyphs, 2.0, colors::egui(colors::BACKGROUND));
    }
    let at = egui::pos2(x, top);
    if bold {
        // the font has no bold face: the text twice, a hair apart (as the SVG's outline)
        painter.galley(at + egui::vec2(0.045 * px, 0.0), galley.clone(), color);
    }
    painter.galley(at, galley, color);
    glyphs
}

/// Paints `shape`; returns the rectangle of a text.
fn paint_shape(painter: &egui::Painter, view: &View, shape: &Shape, floor: f32) -> Option<Rect> {
    match shape {
        Shape::Line {
            points,
            width,
            color,
        } => {
            let pts: Vec<Pos2> = points.iter().map(|&p| view.to_screen(p)).collect();
            let stroke = Stroke::new((width * view.scale).max(1.0), colors::egui(*color));
            painter.add(egui::Shape::line(pts, stroke));
            None
        }
        Shape::Rect {
            min,
            max,
            fill,
            stroke,
        } => {
            let r = Rect::from_min_max(view.to_screen(*min), view.to_screen(*max));
            painter.rect_filled(r, 6.0 * view.scale, colors::egui(*fill));
            if let Some((c, w)) = stroke {
                painter.rect_stroke(
                    r,
                    6.0 * view.scale,
                    Stroke::new((w * view.scale).max(1.0), colors::egui(*c)),
                    egui::StrokeKind::Inside,
                );
            }
            None
        }
        Shape::Text {
            pos,
            spans,
            size,
            color,
            anchor,
            bold,
            halo,
        } => Some(paint_text(
            painter,
            view,
            *pos,
            spans,
            *size,
            colors::egui(*color),
            *anchor,
            *bold,
            *halo,
            floor,
        )),
    }
}

/// A group's shapes in a highlight colour, wider, under the picture (hovered or probed).
fn paint_highlight(painter: &egui::Painter, view: &View, g: &Group, color: Color32) {
    for s in &g.shapes {
        if let Shape::Line { points, width, .. } = s {
            let pts: Vec<Pos2> = points.iter().map(|&p| view.to_screen(p)).collect();
            let w = (width * view.scale).max(1.0) + 8.0;
            painter.add(egui::Shape::line(pts, Stroke::new(w, color)));
        }
    }
}

/// Paints the whole drawing; the bonds in `probed` and the `hovered` group are highlighted.
/// Returns every text painted, with its rectangle and group.
pub fn paint(
    painter: &egui::Painter,
    view: &View,
    d: &Drawing,
    hovered: Option<Tag>,
    probed: &[usize],
) -> Vec<PaintedText> {
    let full = Rect::from_min_max(view.to_screen([0.0, 0.0]), view.to_screen(d.size));
    painter.rect_filled(full, 0.0, colors::egui(d.background));
    for g in &d.groups {
        if let Tag::Bond(b) = g.tag {
            if probed.contains(&b) {
                paint_highlight(painter, view, g, colors::egui(colors::PROBED));
            }
        }
        if Some(g.tag) == hovered && g.tag != Tag::Decoration {
            paint_highlight(painter, view, g, colors::egui(colors::HOVER));
        }
    }
    let mut texts = Vec::new();
    for g in &d.groups {
        let floor = if g.tag == Tag::Decoration {
            MIN_NOTE
        } else {
            MIN_TEXT
        };
        for s in &g.shapes {
            if let Some(rect) = paint_shape(painter, view, s, floor) {
                if let Shape::Text { spans, .. } = s {
                    texts.push(PaintedText {
                        text: spans.iter().map(|s| s.text.as_str()).collect(),
                        rect,
                        tag: g.tag,
                    });
                }
            }
        }
    }
    texts
}

/// Distance from `p` to the segment `a`–`b`.
fn segment_distance(p: Pos2, a: Pos2, b: Pos2) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_sq().max(1e-9)).clamp(0.0, 1.0);
    (a + ab * t - p).length()
}

/// What is under the pointer at `pos`: an element's or junction's label, a bond's values, or
/// (nearest within a few points) a bond's line.
pub fn hit(view: &View, d: &Drawing, texts: &[PaintedText], pos: Pos2) -> Option<Tag> {
    let on = |tag: &Tag| {
        texts
            .iter()
            .any(|t| t.tag == *tag && t.rect.expand(2.0).contains(pos))
    };
    let kinds: [fn(&Tag) -> bool; 2] = [
        |t| matches!(t, Tag::Element(_) | Tag::Junction(_)),
        |t| matches!(t, Tag::Bond(_)),
    ];
    for want in kinds {
        if let Some(t) = d.groups.iter().map(|g| g.tag).find(|t| want(t) && on(t)) {
            return Some(t);
        }
    }
    let mut best: Option<(f32, Tag)> = None;
    for g in d.groups.iter().filter(|g| matches!(g.tag, Tag::Bond(_))) {
        // the bond's own line is its first shape
        if let Some(Shape::Line { points, width, .. }) = g.shapes.first() {
            let reach = 0.5 * width * view.scale + 5.0;
            for w in points.windows(2) {
                let dist = segment_distance(pos, view.to_screen(w[0]), view.to_screen(w[1]));
                if dist <= reach && best.is_none_or(|(b, _)| dist < b) {
                    best = Some((dist, g.tag));
                }
            }
        }
    }
    best.map(|(_, t)| t)
}

/// A point on bond `b`'s line in the middle of its path (to click it).
pub fn bond_point(view: &View, d: &Drawing, b: usize) -> Option<Pos2> {
    let g = d.groups.iter().find(|g| g.tag == Tag::Bond(b))?;
    match g.shapes.first()? {
        Shape::Line { points, .. } if points.len() >= 2 => {
            let k = points.len() / 2;
            let (a, c) = (points[k - 1], points[k]);
            Some(view.to_screen([0.5 * (a[0] + c[0]), 0.5 * (a[1] + c[1])]))
        }
        _ => None,
    }
}

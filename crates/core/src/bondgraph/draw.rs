//! The picture of an evaluated bond graph as a display list: lines, texts and boxes in canvas
//! pixels, each tagged with the element, junction or bond it shows, so the SVG writer and a
//! window panel (painting and hit-testing) draw the same thing.
//!
//! This is the display edge: values are converted here, and only here, from SI to MPa/kPa,
//! L/min, N and m/s. It is also the one place for the bond graph's colours. A bond's colour
//! and width grow with log |e·f| from 10 mW to 10 kW; its half-arrow points where the power
//! goes (at the `to` end, flipped to the `from` end when e·f < 0); the causal stroke sits
//! at the end that receives the effort.

use super::graph::{BondGraph, BondValues, Domain, End, Node};
use super::layout::{LabelPlace, Layout, Side, DESIGN_WIDTH};
use crate::model::piston::Friction;

/// An sRGB colour (named with every other colour in the palette).
pub use hydropos_palette::Rgb;

/// The bond graph's colours (named in the palette, with every other colour).
pub use hydropos_palette::bondgraph as colors;

/// Smallest and largest |power| of the colour and width scale \[W\].
pub const POWER_RANGE: (f64, f64) = (1e-2, 1e4);

/// Where a text is anchored horizontally.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

/// A run of text, set as a subscript or not.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    pub text: String,
    pub sub: bool,
}

/// One drawing primitive, in canvas pixels (y down).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// An open polyline.
    Line {
        points: Vec<[f32; 2]>,
        width: f32,
        color: Rgb,
    },
    /// Text whose baseline starts (or is centred, or ends) at `pos`; `halo` paints a
    /// background-coloured outline under it so it reads over lines.
    Text {
        pos: [f32; 2],
        spans: Vec<Span>,
        size: f32,
        color: Rgb,
        anchor: Anchor,
        bold: bool,
        halo: bool,
    },
    /// A filled rectangle with an optional outline.
    Rect {
        min: [f32; 2],
        max: [f32; 2],
        fill: Rgb,
        stroke: Option<(Rgb, f32)>,
    },
}

/// What a group of shapes shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Tag {
    Element(usize),
    Junction(usize),
    Bond(usize),
    /// Title, legend, frame.
    Decoration,
}

/// Shapes that show one thing, with the text a viewer shows on hover.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub tag: Tag,
    /// A stable id: the element, junction or bond id (`decoration` otherwise).
    pub id: String,
    pub tooltip: String,
    pub shapes: Vec<Shape>,
}

/// The whole picture.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    /// Canvas size \[px\].
    pub size: [f32; 2],
    pub background: Rgb,
    /// Painted in order.
    pub groups: Vec<Group>,
}

/// What the caller adds to the picture.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawOptions {
    /// Canvas width \[px\]; the height follows the layout's aspect.
    pub width: f32,
    /// First title line (e.g. the scenario).
    pub title: String,
}

/// Splits `R_11` into `R` and subscript `11`; a subscript runs to the next space or
/// punctuation.
pub fn spans(text: &str) -> Vec<Span> {
    let mut out: Vec<Span> = Vec::new();
    let mut cur = String::new();
    let mut sub = false;
    let push = |out: &mut Vec<Span>, cur: &mut String, sub: bool| {
        if !cur.is_empty() {
            out.push(Span {
                text: std::mem::take(cur),
                sub,
            });
        }
    };
    for ch in text.chars() {
        if ch == '_' && !sub {
            push(&mut out, &mut cur, false);
            sub = true;
        } else if sub && !(ch.is_alphanumeric()) {
            push(&mut out, &mut cur, true);
            sub = false;
            cur.push(ch);
        } else {
            cur.push(ch);
        }
    }
    push(&mut out, &mut cur, sub);
    out
}

/// Estimated width of text in DejaVu Sans \[px\] (mean advance 0.6 em; subscripts at 70 %).
pub fn text_width(spans: &[Span], size: f32) -> f32 {
    spans
        .iter()
        .map(|s| s.text.chars().count() as f32 * 0.6 * size * if s.sub { 0.7 } else { 1.0 })
        .sum()
}

/// A number with about three significant figures, `0` below what is shown.
fn sig(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() {
        return "?".into();
    }
    if a < 5e-4 {
        return "0".into();
    }
    let digits = (2 - a.log10().floor() as i32).clamp(0, 3) as usize;
    let s = format!("{v:.digits$}");
    // "-0.000" and the like read as 0
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// A pressure or pressure difference for display: MPa down to 0.1 MPa, then kPa, then Pa.
pub fn fmt_pressure(pa: f64) -> String {
    let a = pa.abs();
    if a >= 1e6 {
        format!("{} MPa", fixed(pa * 1e-6, 3))
    } else if a >= 1e5 {
        format!("{} MPa", sig(pa * 1e-6))
    } else if a >= 100.0 {
        format!("{} kPa", sig(pa * 1e-3))
    } else {
        format!("{} Pa", sig(pa))
    }
}

/// A volume flow for display: L/min, mL/min below 0.1 L/min.
pub fn fmt_flow(m3s: f64) -> String {
    let lpm = m3s * 6e4;
    if lpm.abs() >= 0.1 {
        format!("{} L/min", sig(lpm))
    } else {
        format!("{} mL/min", sig(lpm * 1e3))
    }
}

/// A force for display: N, kN from 1000 N.
pub fn fmt_force(n: f64) -> String {
    if n.abs() >= 1e3 {
        format!("{} kN", sig(n * 1e-3))
    } else {
        format!("{} N", sig(n))
    }
}

/// A velocity for display: m/s, mm/s below 0.1 m/s.
pub fn fmt_velocity(v: f64) -> String {
    if v.abs() >= 0.1 {
        format!("{} m/s", sig(v))
    } else {
        format!("{} mm/s", sig(v * 1e3))
    }
}

/// A power for display.
pub fn fmt_power(w: f64) -> String {
    let a = w.abs();
    if a >= 1e3 {
        format!("{} kW", sig(w * 1e-3))
    } else if !(5e-7..1.0).contains(&a) {
        format!("{} W", sig(w))
    } else {
        format!("{} mW", sig(w * 1e3))
    }
}

fn fixed(v: f64, digits: usize) -> String {
    format!("{v:.digits$}").replace('-', "\u{2212}")
}

/// Effort and flow of a bond for display.
pub fn fmt_bond(domain: Domain, effort: f64, flow: f64) -> (String, String) {
    match domain {
        Domain::Hydraulic => (fmt_pressure(effort), fmt_flow(flow)),
        Domain::Mechanical => (fmt_force(effort), fmt_velocity(flow)),
    }
}

/// Position of |power| on the scale, 0..1.
pub fn power_fraction(w: f64) -> f64 {
    let (lo, hi) = POWER_RANGE;
    let a = w.abs();
    if a.is_nan() || a <= lo {
        return 0.0;
    }
    ((a.log10() - lo.log10()) / (hi.log10() - lo.log10())).clamp(0.0, 1.0)
}

/// The bond colour for |power| `w`.
pub fn power_color(w: f64) -> Rgb {
    let u = power_fraction(w) * (colors::POWER.len() - 1) as f64;
    let i = (u.floor() as usize).min(colors::POWER.len() - 2);
    let t = u - i as f64;
    let (a, b) = (colors::POWER[i], colors::POWER[i + 1]);
    let mix = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * t).round() as u8;
    Rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The bond width for |power| `w`, in design px.
pub fn power_width(w: f64) -> f32 {
    1.6 + 6.4 * power_fraction(w) as f32
}

// Design sizes [design px], scaled with the canvas.
const ELEMENT_FONT: f32 = 23.0;
const JUNCTION_FONT: f32 = 28.0;
const VALUE_FONT: f32 = 17.0;
const TITLE_FONT: f32 = 28.0;
const NOTE_FONT: f32 = 18.0;
const ARROW_LEN: f32 = 16.0;
const ARROW_W: f32 = 9.0;
const STROKE_HALF: f32 = 10.0;

/// Half extents of a node's label box [design px], for trimming bonds.
fn node_half(graph: &BondGraph, values: &BondValues, node: Node) -> [f32; 2] {
    match node {
        Node::Junction(_) => [JUNCTION_FONT * 0.45, JUNCTION_FONT * 0.55],
        Node::Element(i) => {
            let w = text_width(&element_spans(graph, values, i), ELEMENT_FONT);
            [w * 0.5 + 5.0, ELEMENT_FONT * 0.6]
        }
    }
}

/// For the elements drawn with a note (the friction's regime, a valve's state): whether the
/// note goes above their label (they sit above their junction) or below it.
fn note_above(graph: &BondGraph, layout: &Layout, id: &str) -> Option<bool> {
    if !matches!(id, "SE_c" | "V_I" | "V_II") {
        return None;
    }
    let k = graph.element_bond(id)?;
    let b = &graph.bonds[k];
    let other = if b.to == id { b.from } else { b.to };
    let (e, j) = (
        layout.position(graph.node(id)?),
        layout.position(graph.node(other)?),
    );
    Some(j[1] - e[1] > (j[0] - e[0]).abs() / layout.aspect)
}

fn element_spans(graph: &BondGraph, values: &BondValues, i: usize) -> Vec<Span> {
    let kind = values
        .kinds
        .get(i)
        .copied()
        .unwrap_or(graph.elements[i].kind);
    let mut s = vec![Span {
        text: format!("{} : ", kind.as_str()),
        sub: false,
    }];
    s.extend(spans(graph.elements[i].label));
    s
}

fn sub(a: [f32; 2], b: [f32; 2]) -> [f32; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
fn add(a: [f32; 2], b: [f32; 2]) -> [f32; 2] {
    [a[0] + b[0], a[1] + b[1]]
}
fn scale(a: [f32; 2], k: f32) -> [f32; 2] {
    [a[0] * k, a[1] * k]
}
fn norm(a: [f32; 2]) -> [f32; 2] {
    let l = (a[0] * a[0] + a[1] * a[1]).sqrt().max(1e-6);
    [a[0] / l, a[1] / l]
}

/// Moves `p` from the centre of a box of half extents `h` along `dir` to the box's edge.
fn exit_box(p: [f32; 2], dir: [f32; 2], h: [f32; 2]) -> [f32; 2] {
    let tx = if dir[0].abs() > 1e-6 {
        h[0] / dir[0].abs()
    } else {
        f32::INFINITY
    };
    let ty = if dir[1].abs() > 1e-6 {
        h[1] / dir[1].abs()
    } else {
        f32::INFINITY
    };
    add(p, scale(dir, tx.min(ty) + 3.0))
}

/// The point at fraction `t` of a polyline's length and the direction there.
fn along(points: &[[f32; 2]], t: f32) -> ([f32; 2], [f32; 2]) {
    let lens: Vec<f32> = points
        .windows(2)
        .map(|w| {
            let d = sub(w[1], w[0]);
            (d[0] * d[0] + d[1] * d[1]).sqrt()
        })
        .collect();
    let total: f32 = lens.iter().sum();
    let mut goal = t.clamp(0.0, 1.0) * total;
    for (k, l) in lens.iter().enumerate() {
        if goal <= *l || k + 1 == lens.len() {
            let d = norm(sub(points[k + 1], points[k]));
            let f = if *l > 0.0 { goal / l } else { 0.0 };
            return (add(points[k], scale(sub(points[k + 1], points[k]), f)), d);
        }
        goal -= l;
    }
    (points[0], [1.0, 0.0])
}

fn text(pos: [f32; 2], s: Vec<Span>, size: f32, color: Rgb, anchor: Anchor, bold: bool) -> Shape {
    Shape::Text {
        pos,
        spans: s,
        size,
        color,
        anchor,
        bold,
        halo: true,
    }
}

fn plain(s: &str) -> Vec<Span> {
    vec![Span {
        text: s.to_string(),
        sub: false,
    }]
}

/// The picture of `graph` with `values`, laid out by `layout`.
pub fn draw(
    graph: &BondGraph,
    layout: &Layout,
    values: &BondValues,
    opts: &DrawOptions,
) -> Drawing {
    let k = opts.width / DESIGN_WIDTH;
    let design_h = DESIGN_WIDTH / layout.aspect;
    let size = [opts.width, design_h * k];
    // Everything is laid out in design px and scaled by k at the end.
    let px = |u: [f32; 2]| [u[0] * DESIGN_WIDTH, u[1] * design_h];
    let mut groups: Vec<Group> = Vec::new();

    // The damper's part on a light panel, so it reads as one unit.
    if let Some([lo, hi]) = layout.damper_panel {
        let (lo, hi) = (px(lo), px(hi));
        groups.push(Group {
            tag: Tag::Decoration,
            id: "damper-panel".into(),
            tooltip: "the damper (paper Fig. 8, part 4): spool valve, check-valve bridge and accumulator; its bypass R_ty sits between the chambers".into(),
            shapes: vec![
                Shape::Rect {
                    min: lo,
                    max: hi,
                    fill: colors::DAMPER_BOX,
                    stroke: Some((colors::DAMPER_EDGE, 1.5)),
                },
                text([hi[0] - 12.0, hi[1] - 12.0], spans("the damper (its bypass R_ty sits between the chambers)"), NOTE_FONT, colors::DAMPER, Anchor::End, false),
            ],
        });
    }

    // Bonds first, so node labels paint over their ends.
    for (bi, b) in graph.bonds.iter().enumerate() {
        let (Some(nf), Some(nt)) = (graph.node(b.from), graph.node(b.to)) else {
            continue;
        };
        // values and layout made for another graph: draw what matches
        let (Some(&v), Some(route)) = (values.bonds.get(bi), layout.routes.get(bi)) else {
            continue;
        };
        let mut pts: Vec<[f32; 2]> = vec![px(layout.position(nf))];
        pts.extend(route.via.iter().map(|&u| px(u)));
        pts.push(px(layout.position(nt)));
        let n = pts.len();
        let d0 = norm(sub(pts[1], pts[0]));
        let d1 = norm(sub(pts[n - 1], pts[n - 2]));
        pts[0] = exit_box(pts[0], d0, node_half(graph, values, nf));
        pts[n - 1] = exit_box(pts[n - 1], scale(d1, -1.0), node_half(graph, values, nt));
        let power = v.power();
        let color = power_color(power);
        let width = power_width(power);
        let mut shapes = vec![Shape::Line {
            points: pts.clone(),
            width,
            color,
        }];
        // Half-arrow: a barb on the left of the direction of travel, at the end the power
        // reaches.
        let (tip, dir) = if power < 0.0 {
            (pts[0], scale(d0, -1.0))
        } else {
            (pts[n - 1], d1)
        };
        let left = [dir[1], -dir[0]];
        let barb = add(
            sub(tip, scale(dir, ARROW_LEN + width * 0.5)),
            scale(left, ARROW_W + width * 0.5),
        );
        shapes.push(Shape::Line {
            points: vec![tip, barb],
            width: width.max(2.0),
            color,
        });
        // Causal stroke across the bond at the end that receives the effort.
        let (end, dir_end) = match v.stroke {
            End::To => (pts[n - 1], d1),
            End::From => (pts[0], d0),
        };
        let perp = [dir_end[1], -dir_end[0]];
        let half = STROKE_HALF + width * 0.5;
        shapes.push(Shape::Line {
            points: vec![add(end, scale(perp, half)), sub(end, scale(perp, half))],
            width: 2.4,
            color: colors::STROKE,
        });
        // Value labels: effort over flow.
        let (e_txt, f_txt) = fmt_bond(b.domain, v.effort, v.flow);
        let lh = VALUE_FONT * 1.15;
        let (anchor_pt, side, gap) = match route.label {
            LabelPlace::Along { t, side } => (along(&pts, t).0, side, [7.0 + width * 0.5; 2]),
            LabelPlace::AtElement(side) => {
                let (el, node) = if matches!(nt, Node::Element(_)) {
                    (b.to, nt)
                } else {
                    (b.from, nf)
                };
                let h = node_half(graph, values, node);
                // beyond an element's note, on the note's side
                let p = px(layout.position(node));
                let note = match note_above(graph, layout, el) {
                    Some(above) if above == (side == Side::Above) => NOTE_FONT * 1.15,
                    _ => 0.0,
                };
                (
                    p,
                    side,
                    [
                        h[0] + 4.0,
                        if matches!(side, Side::Above | Side::Below) {
                            h[1] + note
                        } else {
                            h[1] - 2.0
                        },
                    ],
                )
            }
        };
        let m = anchor_pt;
        let (p_e, p_f, anchor) = match side {
            Side::Above => (
                [m[0], m[1] - gap[1] - lh - 3.0],
                [m[0], m[1] - gap[1] - 3.0],
                Anchor::Middle,
            ),
            Side::Below => (
                [m[0], m[1] + gap[1] + VALUE_FONT],
                [m[0], m[1] + gap[1] + VALUE_FONT + lh],
                Anchor::Middle,
            ),
            Side::Left => (
                [m[0] - gap[0], m[1] - 2.0],
                [m[0] - gap[0], m[1] - 2.0 + lh],
                Anchor::End,
            ),
            Side::Right => (
                [m[0] + gap[0], m[1] - 2.0],
                [m[0] + gap[0], m[1] - 2.0 + lh],
                Anchor::Start,
            ),
        };
        shapes.push(text(
            p_e,
            plain(&e_txt),
            VALUE_FONT,
            colors::VALUE,
            anchor,
            false,
        ));
        shapes.push(text(
            p_f,
            plain(&f_txt),
            VALUE_FONT,
            colors::VALUE,
            anchor,
            false,
        ));
        let (eu, fu) = b.domain.units();
        groups.push(Group {
            tag: Tag::Bond(bi),
            id: b.id.clone(),
            tooltip: format!(
                "bond {} → {}: e = {} ({:.6e} {eu}), f = {} ({:.6e} {fu}), P = {}",
                b.from,
                b.to,
                e_txt,
                v.effort,
                f_txt,
                v.flow,
                fmt_power(power)
            ),
            shapes,
        });
    }

    // Junctions.
    for (ji, j) in graph.junctions.iter().enumerate() {
        let p = px(layout.position(Node::Junction(ji)));
        groups.push(Group {
            tag: Tag::Junction(ji),
            id: j.id.to_string(),
            tooltip: format!("{}-junction: {}", j.kind.as_str(), j.name),
            shapes: vec![text(
                [p[0], p[1] + JUNCTION_FONT * 0.36],
                plain(j.kind.as_str()),
                JUNCTION_FONT,
                colors::JUNCTION,
                Anchor::Middle,
                true,
            )],
        });
    }

    // Elements.
    for (ei, e) in graph.elements.iter().enumerate() {
        let p = px(layout.position(Node::Element(ei)));
        let kind = values.kinds.get(ei).copied().unwrap_or(e.kind);
        let above = note_above(graph, layout, e.id) == Some(true);
        let note_y = |p: [f32; 2]| {
            if above {
                p[1] - ELEMENT_FONT * 0.75
            } else {
                p[1] + ELEMENT_FONT * 1.3
            }
        };
        let mut shapes = vec![text(
            [p[0], p[1] + ELEMENT_FONT * 0.36],
            element_spans(graph, values, ei),
            ELEMENT_FONT,
            if graph.is_damper_element(ei) {
                colors::DAMPER
            } else {
                colors::TEXT
            },
            Anchor::Middle,
            false,
        )];
        if e.id == "SE_c" {
            let (note, color) = match values.friction {
                Friction::Stuck => ("stuck: holds v_z = 0", colors::STUCK),
                Friction::SlidingPos => ("sliding, v_z > 0", colors::MUTED),
                Friction::SlidingNeg => ("sliding, v_z < 0", colors::MUTED),
            };
            shapes.push(text(
                [p[0], note_y(p)],
                spans(note),
                NOTE_FONT * 0.9,
                color,
                Anchor::Middle,
                false,
            ));
        }
        if e.id == "V_I" || e.id == "V_II" {
            let open = if e.id == "V_I" {
                values.controls.valve_1
            } else {
                values.controls.valve_2
            };
            shapes.push(text(
                [p[0], note_y(p)],
                plain(if open { "open" } else { "closed" }),
                NOTE_FONT * 0.9,
                if open { colors::MUTED } else { colors::STUCK },
                Anchor::Middle,
                true,
            ));
        }
        let ports: Vec<String> = graph
            .element_bonds(ei)
            .iter()
            .filter_map(|&bi| {
                let (b, v) = (graph.bonds.get(bi)?, values.bonds.get(bi)?);
                let (et, ft) = fmt_bond(b.domain, v.effort, v.flow);
                Some(format!(
                    "{}: e = {et}, f = {ft}, P = {}",
                    b.id,
                    fmt_power(v.power())
                ))
            })
            .collect();
        groups.push(Group {
            tag: Tag::Element(ei),
            id: e.id.to_string(),
            tooltip: format!(
                "{} ({}): {}\n{}\nparameters: {}\n{}",
                e.label,
                kind.as_str(),
                e.name,
                e.equation,
                if e.params.is_empty() {
                    "none (a control)".to_string()
                } else {
                    e.params.join(", ")
                },
                ports.join("\n")
            ),
            shapes,
        });
    }

    groups.push(title_and_legend(graph, values, opts));

    // Scale design px to the canvas.
    if (k - 1.0).abs() > f32::EPSILON {
        for g in &mut groups {
            for s in &mut g.shapes {
                scale_shape(s, k);
            }
        }
    }
    Drawing {
        size,
        background: colors::BACKGROUND,
        groups,
    }
}

fn scale_shape(s: &mut Shape, k: f32) {
    match s {
        Shape::Line { points, width, .. } => {
            for p in points.iter_mut() {
                *p = scale(*p, k);
            }
            *width *= k;
        }
        Shape::Text { pos, size, .. } => {
            *pos = scale(*pos, k);
            *size *= k;
        }
        Shape::Rect {
            min, max, stroke, ..
        } => {
            *min = scale(*min, k);
            *max = scale(*max, k);
            if let Some((_, w)) = stroke {
                *w *= k;
            }
        }
    }
}

fn title_and_legend(graph: &BondGraph, values: &BondValues, opts: &DrawOptions) -> Group {
    let c = &values.controls;
    let valve = |open: bool| if open { "open" } else { "closed" };
    let piston = match values.friction {
        Friction::Stuck => "piston stuck",
        Friction::SlidingPos => "piston sliding towards chamber 2",
        Friction::SlidingNeg => "piston sliding towards chamber 1",
    };
    let figure = if graph.damper {
        "Fig. 8, with the damper"
    } else {
        "Fig. 5, without the damper"
    };
    let mut shapes = vec![
        text(
            [30.0, 42.0],
            plain(&format!(
                "Bond graph (paper {figure}) at t = {:.4} s",
                values.t
            )),
            TITLE_FONT,
            colors::TEXT,
            Anchor::Start,
            true,
        ),
        text(
            [30.0, 74.0],
            plain(&opts.title),
            NOTE_FONT,
            colors::MUTED,
            Anchor::Start,
            false,
        ),
        text(
            [30.0, 100.0],
            plain(&format!(
                "{piston} · valve I {}, valve II {} · sleeve {:.0}°",
                valve(c.valve_1),
                valve(c.valve_2),
                c.sleeve_deg
            )),
            NOTE_FONT,
            if values.friction == Friction::Stuck {
                colors::STUCK
            } else {
                colors::MUTED
            },
            Anchor::Start,
            false,
        ),
    ];
    // Power scale: a short bond of each width and colour.
    let x0 = 1160.0;
    shapes.push(text(
        [x0, 30.0],
        plain("|e·f|"),
        NOTE_FONT,
        colors::TEXT,
        Anchor::Start,
        false,
    ));
    let steps = [1e-2, 1e-1, 1.0, 1e1, 1e2, 1e3, 1e4];
    for (i, w) in steps.iter().enumerate() {
        let x = x0 + 60.0 + i as f32 * 95.0;
        shapes.push(Shape::Line {
            points: vec![[x, 24.0], [x + 70.0, 24.0]],
            width: power_width(*w),
            color: power_color(*w),
        });
        shapes.push(text(
            [x + 35.0, 50.0],
            plain(&fmt_power(*w)),
            NOTE_FONT * 0.85,
            colors::MUTED,
            Anchor::Middle,
            false,
        ));
    }
    // Half-arrow and causal stroke, drawn as on the bonds.
    let y = 80.0;
    let (ax, bx) = (x0, x0 + 50.0);
    shapes.push(Shape::Line {
        points: vec![[ax, y], [bx, y]],
        width: 2.5,
        color: colors::POWER[2],
    });
    shapes.push(Shape::Line {
        points: vec![[bx, y], [bx - ARROW_LEN, y - ARROW_W]],
        width: 2.5,
        color: colors::POWER[2],
    });
    shapes.push(Shape::Line {
        points: vec![[bx, y - STROKE_HALF], [bx, y + STROKE_HALF]],
        width: 2.4,
        color: colors::STROKE,
    });
    let legend = [
        (
            y + 6.0,
            "half-arrow: where the power goes; stroke |: the end that receives the effort",
        ),
        (
            y + 30.0,
            "labels: effort over flow, signed along the bond (supply to tank, chamber 1 to 2)",
        ),
    ];
    for (yy, line) in legend {
        shapes.push(text(
            [bx + 14.0, yy],
            plain(line),
            NOTE_FONT * 0.85,
            colors::MUTED,
            Anchor::Start,
            false,
        ));
    }
    Group {
        tag: Tag::Decoration,
        id: "legend".into(),
        tooltip: String::new(),
        shapes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subscripts_and_numbers() {
        let s = spans("R_11");
        assert_eq!(s.len(), 2);
        assert!(s[1].sub && s[1].text == "11");
        let s = spans("p_t1 - p_t2");
        assert_eq!(s.iter().filter(|s| s.sub).count(), 2);
        assert_eq!(fmt_pressure(14.964e6), "14.964 MPa");
        assert_eq!(fmt_pressure(-322.0), "\u{2212}0.322 kPa");
        assert_eq!(fmt_flow(2.83e-5), "1.70 L/min");
        assert_eq!(fmt_flow(1e-15), "0 mL/min");
        assert_eq!(fmt_force(770.0), "770 N");
        assert_eq!(fmt_velocity(0.452), "0.452 m/s");
        assert_eq!(fmt_velocity(-0.0123), "\u{2212}12.3 mm/s");
        assert!(power_fraction(1e4) == 1.0 && power_fraction(0.0) == 0.0);
        assert_eq!(power_color(0.0), colors::POWER[0]);
        assert_eq!(power_color(1e9), colors::POWER[4]);
    }
}

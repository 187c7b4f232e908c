//! The bond-graph drawing as an SVG document: one `<g>` per element, junction and bond (its
//! `id` the graph's id, its `<title>` the hover text), subscripts as `<tspan>`s, text in
//! DejaVu Sans (the font the PNG is rasterised with).

use std::fmt::Write;

use super::draw::{Anchor, Drawing, Shape, Tag};

/// Escapes text for XML content and attributes.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

fn class_of(tag: Tag) -> &'static str {
    match tag {
        Tag::Element(_) => "element",
        Tag::Junction(_) => "junction",
        Tag::Bond(_) => "bond",
        Tag::Decoration => "decoration",
    }
}

/// Writes the drawing as a standalone SVG document.
pub fn to_svg(d: &Drawing) -> String {
    let [w, h] = d.size;
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.2} {h:.2}" font-family="DejaVu Sans, Verdana, sans-serif">"#
    );
    let _ = writeln!(
        s,
        r#"<rect x="0" y="0" width="{w:.2}" height="{h:.2}" fill="{}"/>"#,
        d.background.hex()
    );
    for g in &d.groups {
        let _ = write!(
            s,
            r#"<g id="{}" class="{}">"#,
            escape(&g.id),
            class_of(g.tag)
        );
        if !g.tooltip.is_empty() {
            let _ = write!(s, "<title>{}</title>", escape(&g.tooltip));
        }
        s.push('\n');
        for shape in &g.shapes {
            write_shape(&mut s, shape, d);
        }
        s.push_str("</g>\n");
    }
    s.push_str("</svg>\n");
    s
}

fn write_shape(s: &mut String, shape: &Shape, d: &Drawing) {
    match shape {
        Shape::Line {
            points,
            width,
            color,
        } => {
            let pts: Vec<String> = points
                .iter()
                .map(|p| format!("{:.2},{:.2}", p[0], p[1]))
                .collect();
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="{width:.2}" stroke-linecap="round" stroke-linejoin="round"/>"#,
                pts.join(" "),
                color.hex()
            );
        }
        Shape::Rect {
            min,
            max,
            fill,
            stroke,
        } => {
            let st = stroke.map_or(String::new(), |(c, w)| {
                format!(r#" stroke="{}" stroke-width="{w:.2}""#, c.hex())
            });
            let _ = writeln!(
                s,
                r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" rx="6" fill="{}"{st}/>"#,
                min[0],
                min[1],
                max[0] - min[0],
                max[1] - min[1],
                fill.hex()
            );
        }
        Shape::Text {
            pos,
            spans,
            size,
            color,
            anchor,
            bold,
            halo,
        } => {
            let anchor = match anchor {
                Anchor::Start => "start",
                Anchor::Middle => "middle",
                Anchor::End => "end",
            };
            // Bold is an outline in the text's own colour: the bundled font has no bold face,
            // and this looks the same in the PNG and in a browser.
            let weight = if *bold {
                format!(
                    r#" stroke="{}" stroke-width="{:.2}" stroke-linejoin="round""#,
                    color.hex(),
                    size * 0.045
                )
            } else {
                String::new()
            };
            // A halo in the background colour keeps text readable where it crosses a bond.
            let halo = if *halo && !*bold {
                format!(
                    r#" stroke="{}" stroke-width="{:.2}" stroke-linejoin="round" paint-order="stroke""#,
                    d.background.hex(),
                    size * 0.22
                )
            } else {
                String::new()
            };
            let _ = write!(
                s,
                r#"<text x="{:.2}" y="{:.2}" font-size="{size:.2}" fill="{}" text-anchor="{anchor}"{weight}{halo}>"#,
                pos[0],
                pos[1],
                color.hex()
            );
            for sp in spans {
                if sp.sub {
                    let _ = write!(
                        s,
                        r#"<tspan font-size="{:.2}" baseline-shift="{:.2}">{}</tspan>"#,
                        size * 0.7,
                        -size * 0.22,
                        escape(&sp.text),
                    );
                } else {
                    s.push_str(&escape(&sp.text));
                }
            }
            s.push_str("</text>\n");
        }
    }
}

//! Report figures as PNG (plotters, drawing with the bundled DejaVu Sans font).

use std::path::Path;

use anyhow::anyhow;
use plotters::prelude::*;

use hydropos_core::units;
use hydropos_palette::figure as palette;

/// The sampled signals of one case for the figure (SI units).
#[derive(Debug, Clone, Default)]
pub struct CaseTrace {
    pub label: String,
    pub t: Vec<f64>,
    pub dp: Vec<f64>,
    pub z: Vec<f64>,
    pub v: Vec<f64>,
}

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// The bundled font, for messages.
pub const FONT_NAME: &str = "DejaVu Sans";

/// The characters of `text` the bundled font has no glyph for (each once, in order), which a
/// figure or overlay would draw as an empty box; whitespace and controls are not drawn, so
/// not listed.
pub fn undrawable(text: &str) -> Vec<char> {
    static FACE: std::sync::OnceLock<Option<ttf_parser::Face<'static>>> =
        std::sync::OnceLock::new();
    let Some(face) = FACE
        .get_or_init(|| ttf_parser::Face::parse(FONT, 0).ok())
        .as_ref()
    else {
        return Vec::new();
    };
    let mut missing = Vec::new();
    for c in text.chars() {
        if !c.is_whitespace()
            && !c.is_control()
            && face.glyph_index(c).is_none()
            && !missing.contains(&c)
        {
            missing.push(c);
        }
    }
    missing
}

pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Measured points drawn over a case's curves: `(t [s], value [SI])` of each signal the
/// measurement holds (empty where it does not).
#[derive(Debug, Clone, Default)]
pub struct MeasuredTrace {
    /// The legend, e.g. the file name.
    pub label: String,
    pub dp: Vec<(f64, f64)>,
    pub z: Vec<(f64, f64)>,
    pub v: Vec<(f64, f64)>,
}

impl MeasuredTrace {
    /// The points of a measurement (p1 − p2 only when both pressures are measured).
    pub fn of(m: &hydropos_core::measured::Measurement) -> Self {
        use hydropos_core::measured::SignalId;
        Self {
            label: m.label(),
            dp: m.dp_points().unwrap_or_default(),
            z: m.points(SignalId::Z).unwrap_or_default(),
            v: m.points(SignalId::VZ).unwrap_or_default(),
        }
    }
}

/// Writes p1 − p2 \[MPa\], z \[mm\] and v_z [m/s] against time \[ms\] of each case in a column of
/// its own (1400 × 1000 px; one case: 900 px wide), with the measured points of a case drawn
/// over its curves.
pub fn write_cases_figure(
    path: &Path,
    title: &str,
    cases: &[&CaseTrace],
    measured: &[Option<&MeasuredTrace>],
) -> anyhow::Result<()> {
    register_font();
    let width = if cases.len() == 1 { 900 } else { 1400 };
    // Drawn in memory, then written whole (hydropos_core::outputs): a failure leaves no partial file.
    let size = (width, 1000u32);
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        let err =
            |e: &dyn std::fmt::Display| anyhow!("drawing the figure `{}`: {e}", path.display());
        root.fill(&palette::BACKGROUND).map_err(|e| err(&e))?;
        let root = root
            .titled(title, ("sans-serif", 26))
            .map_err(|e| err(&e))?;
        let cols = root.split_evenly((3, cases.len().max(1)));
        type Getter = fn(&CaseTrace) -> (&Vec<f64>, f64);
        type MGetter = fn(&MeasuredTrace) -> &Vec<(f64, f64)>;
        let rows: [(&str, Getter, MGetter); 3] = [
            (
                "p1 - p2 [MPa]",
                |c| (&c.dp, units::MPA.from_si(1.0)),
                |m| &m.dp,
            ),
            ("z [mm]", |c| (&c.z, units::MM.from_si(1.0)), |m| &m.z),
            ("v_z [m/s]", |c| (&c.v, 1.0), |m| &m.v),
        ];
        for (r, (ylabel, get, mget)) in rows.iter().enumerate() {
            // Same y range in all cases of a row so they compare at a glance.
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for (ci, c) in cases.iter().enumerate() {
                let (v, k) = get(c);
                let mpts = measured.get(ci).copied().flatten().map(mget);
                for x in v
                    .iter()
                    .map(|x| x * k)
                    .chain(mpts.into_iter().flatten().map(|p| p.1 * k))
                {
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
            }
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(anyhow!("nothing to plot"));
            }
            let pad = 0.05 * (hi - lo).max(1e-9);
            for (ci, case) in cases.iter().enumerate() {
                let area = &cols[r * cases.len() + ci];
                let t_end = case.t.last().copied().unwrap_or(0.3) * 1e3;
                let mut chart = ChartBuilder::on(area)
                    .margin(12)
                    .caption(
                        if r == 0 { case.label.as_str() } else { "" },
                        ("sans-serif", 18),
                    )
                    .x_label_area_size(36)
                    .y_label_area_size(64)
                    .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))
                    .map_err(|e| err(&e))?;
                chart
                    .configure_mesh()
                    .x_desc("t [ms]")
                    .y_desc(*ylabel)
                    .label_style(("sans-serif", 14))
                    .draw()
                    .map_err(|e| err(&e))?;
                let (v, k) = get(case);
                let color = if ci == 0 {
                    palette::LINE
                } else {
                    palette::SECOND_LINE
                };
                let m = measured.get(ci).copied().flatten();
                let mpts = m.map(mget).filter(|p| !p.is_empty());
                if let (Some(m), Some(pts)) = (m, mpts) {
                    // Measured points under the model's line; a legend says which is which.
                    chart
                        .draw_series(pts.iter().filter(|p| p.0 * 1e3 <= t_end).map(|p| {
                            Circle::new((p.0 * 1e3, p.1 * k), 2, palette::INK.mix(0.55).filled())
                        }))
                        .map_err(|e| err(&e))?
                        .label(format!("measured: {}", m.label))
                        .legend(|(x, y)| {
                            Circle::new((x + 10, y), 3, palette::INK.mix(0.55).filled())
                        });
                }
                let model = chart
                    .draw_series(LineSeries::new(
                        case.t.iter().zip(v).map(|(t, y)| (t * 1e3, y * k)),
                        color.stroke_width(2),
                    ))
                    .map_err(|e| err(&e))?;
                if mpts.is_some() {
                    model.label("model").legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                    });
                    chart
                        .configure_series_labels()
                        .background_style(palette::BACKGROUND.mix(0.85))
                        .border_style(palette::INK)
                        .label_font(("sans-serif", 14))
                        .position(SeriesLabelPosition::UpperRight)
                        .draw()
                        .map_err(|e| err(&e))?;
                }
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    hydropos_core::outputs::write_whole("the figure", path, |w| {
        hydropos_core::outputs::encode_png_rgb(w, &pixels, [size.0, size.1])
    })?;
    Ok(())
}

/// One pane of a stacked figure: its title (with the unit) and `[t [s], value]` points.
#[derive(Debug, Clone, Default)]
pub struct Pane {
    pub title: String,
    pub points: Vec<[f64; 2]>,
    /// Values the y axis always includes, so that a flat line does not zoom into noise.
    pub include_y: Vec<f64>,
    /// Reference runs drawn dashed under the line (the window's pins): legend and points.
    pub references: Vec<(String, Vec<[f64; 2]>)>,
}

/// Writes `panes` stacked over one time axis \[s\] as a PNG (1400 px wide, 200 px per pane): the
/// window's plots as a figure for a report.
pub fn write_panes_figure(path: &Path, title: &str, panes: &[Pane]) -> anyhow::Result<()> {
    write_panes_figure_over(path, title, panes, None)
}

/// The time range a figure of `panes` shows \[s\]: `over` (the window's zoomed range), or
/// the points' own; None when there is nothing to plot.
pub fn figure_time_range(panes: &[Pane], over: Option<(f64, f64)>) -> Option<(f64, f64)> {
    let over = over.filter(|(a, b)| a.is_finite() && b.is_finite());
    let (t0, t1) = over.unwrap_or_else(|| {
        panes
            .iter()
            .flat_map(|p| p.points.iter())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p[0]), b.max(p[0]))
            })
    });
    let any = panes.iter().any(|p| !p.points.is_empty());
    (any && t0.is_finite() && t1.is_finite()).then_some((t0, if t1 > t0 { t1 } else { t0 + 1e-3 }))
}

/// A pane's values' range over `t0 ..= t1` \[display unit\]: the points and references in
/// it (not those just outside, which a decimated history carries for the line's ends) and
/// the values it always includes.
pub fn pane_value_range(pane: &Pane, t0: f64, t1: f64) -> (f64, f64) {
    let inside = |p: &&[f64; 2]| p[0] >= t0 && p[0] <= t1;
    let (lo, hi) = pane
        .points
        .iter()
        .filter(inside)
        .map(|p| p[1])
        .chain(
            pane.references
                .iter()
                .flat_map(|r| r.1.iter().filter(inside).map(|p| p[1])),
        )
        .chain(pane.include_y.iter().copied())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}

/// A tick label with as many decimals as the axis's `span` needs, never "-0.0".
pub fn tick_label(v: f64, span: f64) -> String {
    let digits = (2 - span.abs().max(1e-12).log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// [`write_panes_figure`] over the time range `over` \[s\] when given (the window's Save PNG
/// while zoomed: the figure shows what the plots show, its values' range included).
pub fn write_panes_figure_over(
    path: &Path,
    title: &str,
    panes: &[Pane],
    over: Option<(f64, f64)>,
) -> anyhow::Result<()> {
    register_font();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing the figure `{}`: {e}", path.display());
    let Some((t0, t1)) = figure_time_range(panes, over) else {
        return Err(anyhow!("nothing to plot yet: run the simulation first"));
    };
    let height = 60 + 200 * panes.len() as u32;
    let size = (1400u32, height);
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&palette::BACKGROUND).map_err(|e| err(&e))?;
        let root = root
            .titled(title, ("sans-serif", 24))
            .map_err(|e| err(&e))?;
        let areas = root.split_evenly((panes.len(), 1));
        for (pane, area) in panes.iter().zip(&areas) {
            let (lo, hi) = pane_value_range(pane, t0, t1);
            let pad = 0.05 * (hi - lo).max(1e-9);
            let (x_span, y_span) = (t1 - t0, hi - lo + 2.0 * pad);
            let x_fmt = |v: &f64| tick_label(*v, x_span);
            let y_fmt = |v: &f64| tick_label(*v, y_span);
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(32)
                .y_label_area_size(80)
                .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("t [s]")
                .y_desc(pane.title.as_str())
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt)
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(|e| err(&e))?;
            for (k, (label, pts)) in pane.references.iter().enumerate() {
                let color = palette::REFERENCES[k % palette::REFERENCES.len()];
                chart
                    .draw_series(DashedLineSeries::new(
                        pts.iter()
                            .filter(|p| p[0] >= t0 && p[0] <= t1)
                            .map(|p| (p[0], p[1])),
                        8,
                        5,
                        color.stroke_width(2),
                    ))
                    .map_err(|e| err(&e))?
                    .label(label.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
            let line = chart
                .draw_series(LineSeries::new(
                    pane.points
                        .iter()
                        .filter(|p| p[0] >= t0 && p[0] <= t1)
                        .map(|p| (p[0], p[1])),
                    palette::LINE.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
            if !pane.references.is_empty() {
                line.label("run").legend(|(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], palette::LINE.stroke_width(2))
                });
                chart
                    .configure_series_labels()
                    .background_style(palette::BACKGROUND.mix(0.85))
                    .border_style(palette::INK)
                    .label_font(("sans-serif", 14))
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    hydropos_core::outputs::write_whole("the figure", path, |w| {
        hydropos_core::outputs::encode_png_rgb(w, &pixels, [size.0, size.1])
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 25: a figure saved while the window is zoomed shows the zoomed time range and
    /// the values in it, not the points just outside it (nor the whole run's), and its tick
    /// labels never read "-0.0".
    #[test]
    fn a_figure_saved_zoomed_has_the_zoomed_range() {
        let pane = Pane {
            title: "z [mm]".into(),
            // a decimated history's points: one before and one after the range shown
            points: vec![
                [0.0, 40.0],
                [0.021, 1.0],
                [0.03, -1.0],
                [0.039, 0.5],
                [0.1, -30.0],
            ],
            include_y: vec![],
            references: vec![],
        };
        let panes = [pane];
        assert_eq!(
            figure_time_range(&panes, Some((0.02, 0.04))),
            Some((0.02, 0.04))
        );
        assert_eq!(figure_time_range(&panes, None), Some((0.0, 0.1)));
        assert_eq!(pane_value_range(&panes[0], 0.02, 0.04), (-1.0, 1.0));
        let dir = std::env::temp_dir().join(format!("hydropos-fig-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("zoomed.png");
        write_panes_figure_over(&path, "zoomed", &panes, Some((0.02, 0.04))).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 1000);
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(tick_label(-0.0001, 2.0), "0.00");
        assert_eq!(tick_label(-0.5, 2.0), "-0.50");
        assert_eq!(tick_label(0.025, 0.02), "0.0250");
    }
}

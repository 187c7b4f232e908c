//! A study's figure as PNG (plotters, in the house style of [`crate::plot`]): each quality
//! factor of the scenario's first move against the varied parameter (one parameter), as a
//! heat map (two), or as histograms (a tolerance study). Failed runs are marked, not left out.

use std::path::Path;

use plotters::prelude::*;

use hydropos_core::analysis::quality::QualityFactors;

use hydropos_core::analysis::paper::ROWS;
use hydropos_core::study::run::Row;
use hydropos_core::study::spec::{Share, Spec};
use hydropos_core::study::vary::{unit_of, Plan, PlanKind};

/// A figure that could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("drawing the figure `{path}`: {message}")]
pub struct FigureError {
    pub path: String,
    pub message: String,
}

/// What the figure shows besides the runs.
#[derive(Debug, Clone, Default)]
pub struct Marks {
    /// The title's first line (what was varied, in which scenario).
    pub title: String,
    /// Each varied parameter's value in the study's base set (the nominal).
    pub nominal: Vec<f64>,
    /// Each varied parameter's value in the paper's set.
    pub paper_set: Vec<f64>,
    /// The paper's reported factors, when the first move is the paper's.
    pub paper_factors: Option<QualityFactors>,
    /// Limits of a tolerance study and their shares.
    pub specs: Vec<Spec>,
    pub shares: Vec<Share>,
}

/// Whether a plan can be drawn: one or two grid parameters, or any random study.
pub fn check_plottable(plan: &Plan) -> Result<(), String> {
    match plan.kind {
        PlanKind::Grid { .. } if plan.names.len() > 2 => Err(format!(
            "--plot draws a sweep of one parameter (curves) or two (heat maps); this one varies {} ({})",
            plan.names.len(),
            plan.names.join(", ")
        )),
        _ => Ok(()),
    }
}

fn label(name: &str) -> String {
    format!("{name} [{}]", unit_of(name).unwrap_or("-"))
}

/// The first move's factors of each row (None: the run failed or has no move; NaN: a factor
/// that is not defined, the move did not settle or never travelled).
fn first_factors(rows: &[Row]) -> Vec<Option<QualityFactors>> {
    rows.iter()
        .map(|r| {
            r.outcome
                .as_ref()
                .ok()
                .and_then(|m| m.first())
                .map(|m| m.defined_factors())
        })
        .collect()
}

/// A row without factors: the run failed, or its move did not settle (t_p is defined exactly
/// when the overshoot, T and δ0 are).
fn undefined(f: &Option<QualityFactors>) -> bool {
    f.is_none_or(|f| f.setting_time_ms.is_nan())
}

use hydropos_palette::figure::{Colour, BACKGROUND, FAILED, INK, MODEL, NOTE, NO_VALUE, PAPER};

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Writes the study's figure.
pub fn write_study_figure(
    path: &Path,
    plan: &Plan,
    rows: &[Row],
    marks: &Marks,
) -> Result<(), FigureError> {
    crate::plot::register_font();
    let err = |e: &dyn std::fmt::Display| FigureError {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    check_plottable(plan).map_err(|e| err(&e))?;
    // Drawn in memory, then written whole (hydropos_core::outputs): a failure leaves no partial file.
    let size = (1500u32, 1000u32);
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    draw_study(&mut pixels, size, plan, rows, marks).map_err(|e| err(&e))?;
    hydropos_core::outputs::write_whole("--plot", path, |w| {
        hydropos_core::outputs::encode_png_rgb(w, &pixels, [size.0, size.1])
    })
    .map_err(|e| err(&e))?;
    Ok(())
}

/// Draws the study's figure into an RGB buffer of `size`.
fn draw_study(
    pixels: &mut [u8],
    size: (u32, u32),
    plan: &Plan,
    rows: &[Row],
    marks: &Marks,
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let root = BitMapBackend::with_buffer(pixels, size).into_drawing_area();
    root.fill(&BACKGROUND).map_err(|e| err(&e))?;
    let failed = rows.iter().filter(|r| r.outcome.is_err()).count();
    let sub = format!(
        "{} runs{}; the factors of the scenario's first move",
        rows.len(),
        if failed > 0 {
            format!(", {failed} failed (marked x)")
        } else {
            String::new()
        }
    );
    let root = root
        .titled(&marks.title, ("sans-serif", 26))
        .map_err(|e| err(&e))?;
    root.draw(&Text::new(
        sub,
        (14, 0),
        ("sans-serif", 16).into_font().color(&NOTE),
    ))
    .map_err(|e| err(&e))?;
    let (_, body) = root.split_vertically(24);
    let panels = body.split_evenly((2, 3));
    let q = first_factors(rows);
    let r = match &plan.kind {
        PlanKind::Grid { axes, log } if plan.names.len() == 1 => {
            curves(&panels, plan, axes, log, &q, marks)
        }
        PlanKind::Grid { axes, .. } => heat_maps(&panels, plan, axes, &q, marks),
        PlanKind::Random { .. } => histograms(&panels, &q, marks),
    };
    r.map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

fn finite_range(vals: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.08 * span
    } else {
        0.5 * lo.abs().max(1e-3)
    };
    (lo - pad, hi + pad)
}

/// Lines of text in the sixth panel.
fn notes(area: &Area, lines: &[(String, Colour)]) -> Result<(), String> {
    for (i, (l, c)) in lines.iter().enumerate() {
        area.draw(&Text::new(
            l.clone(),
            (30, 30 + 26 * i as i32),
            ("sans-serif", 17).into_font().color(c),
        ))
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn curves(
    panels: &[Area],
    plan: &Plan,
    axes: &[Vec<f64>],
    log: &[bool],
    q: &[Option<QualityFactors>],
    marks: &Marks,
) -> Result<(), String> {
    let xs = &axes[0];
    let name = &plan.names[0];
    let nominal = marks.nominal.first().copied();
    let paper = marks.paper_set.first().copied();
    let (xlo, xhi) =
        finite_range(xs.iter().copied().chain(nominal).chain(paper)).ok_or("no values to plot")?;
    let is_log = log.first().copied().unwrap_or(false);
    // One vertical line where the nominal is the paper's value.
    let same = nominal == paper;
    let (lxlo, lxhi) = if is_log { (xlo, xhi) } else { padded(xlo, xhi) };
    for (k, (_, _, get)) in ROWS.iter().map(|r| (r.field, r.unit, r.get)).enumerate() {
        let area = &panels[k];
        let ys: Vec<Option<f64>> = q.iter().map(|f| f.map(|f| get(&f))).collect();
        let paper_y = marks.paper_factors.map(|p| get(&p));
        let (ylo, yhi) = padded_or_unit(finite_range(ys.iter().flatten().copied().chain(paper_y)));
        let caption = factor_label(k);
        let mut b = ChartBuilder::on(area);
        b.margin(12)
            .caption(caption.as_str(), ("sans-serif", 18))
            .x_label_area_size(40)
            .y_label_area_size(64);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(label(name))
                    .label_style(("sans-serif", 14))
                    .x_labels(6)
                    .draw()
                    .map_err(|e| e.to_string())?;
                let pts: Vec<(f64, f64)> = xs
                    .iter()
                    .zip(&ys)
                    .filter_map(|(x, y)| y.filter(|y| y.is_finite()).map(|y| (*x, y)))
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), MODEL.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 4, MODEL.filled())))
                    .map_err(|e| e.to_string())?;
                // Failed runs and moves without the factor: a cross on the bottom edge.
                chart
                    .draw_series(
                        xs.iter()
                            .zip(&ys)
                            .filter(|(_, y)| y.is_none_or(|y| !y.is_finite()))
                            .map(|(x, _)| {
                                Cross::new(
                                    (*x, ylo + 0.04 * (yhi - ylo)),
                                    6,
                                    FAILED.stroke_width(2),
                                )
                            }),
                    )
                    .map_err(|e| e.to_string())?;
                if let Some(py) = paper_y {
                    chart
                        .draw_series(DashedLineSeries::new(
                            [(lxlo, py), (lxhi, py)],
                            8,
                            6,
                            PAPER.stroke_width(2),
                        ))
                        .map_err(|e| e.to_string())?;
                }
                for (x, c) in [(paper, PAPER), (nominal.filter(|_| !same), NOTE)] {
                    if let Some(x) = x {
                        chart
                            .draw_series(DashedLineSeries::new(
                                [(x, ylo), (x, yhi)],
                                8,
                                6,
                                c.stroke_width(2),
                            ))
                            .map_err(|e| e.to_string())?;
                    }
                }
            }};
        }
        if is_log {
            draw!(b
                .build_cartesian_2d((xlo..xhi).log_scale(), ylo..yhi)
                .map_err(|e| e.to_string())?);
        } else {
            let (a, z) = padded(xlo, xhi);
            draw!(b
                .build_cartesian_2d(a..z, ylo..yhi)
                .map_err(|e| e.to_string())?);
        }
    }
    let mut lines = vec![
        ("blue: the model, one point per run".to_string(), MODEL),
        (
            format!(
                "orange dashed, vertical: the paper's set, {name} = {}",
                fmt_value(paper.unwrap_or(f64::NAN))
            ),
            PAPER,
        ),
    ];
    if marks.paper_factors.is_some() {
        lines.push((
            "orange dashed, horizontal: the paper's reported factor".into(),
            PAPER,
        ));
    }
    if same {
        lines.push((
            "(the nominal, this study's base set, is the paper's set)".into(),
            NOTE,
        ));
    } else {
        lines.push((
            format!(
                "grey dashed: the nominal (this study's base set), {name} = {}",
                fmt_value(nominal.unwrap_or(f64::NAN))
            ),
            NOTE,
        ));
    }
    if q.iter().any(undefined) {
        lines.push((
            "red x: a run that failed or was refused, or a move that did not settle".into(),
            FAILED,
        ));
    }
    notes(&panels[5], &lines)
}

/// A factor's title: the paper's symbol and name, the unit, and its JSON name.
fn factor_label(k: usize) -> String {
    let r = &ROWS[k];
    format!("{} {} [{}] ({})", r.symbol, r.name, r.unit, ROWS[k].field)
}

fn padded_or_unit(r: Option<(f64, f64)>) -> (f64, f64) {
    match r {
        Some((lo, hi)) => padded(lo, hi),
        None => (0.0, 1.0),
    }
}

/// A short number for labels: four significant digits, exponent outside 0.01 .. 1e5.
pub fn fmt_value(v: f64) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e5).contains(&a) {
        return format!("{v:.3e}");
    }
    let decimals = if a == 0.0 {
        0
    } else {
        (3 - a.log10().floor() as i32).max(0) as usize
    };
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn heat_maps(
    panels: &[Area],
    plan: &Plan,
    axes: &[Vec<f64>],
    q: &[Option<QualityFactors>],
    marks: &Marks,
) -> Result<(), String> {
    let (nx, ny) = (axes[0].len(), axes[1].len());
    for (k, (_, _, get)) in ROWS.iter().map(|r| (r.field, r.unit, r.get)).enumerate() {
        let area = &panels[k];
        // Row-major plan: the first --vary is the outer loop (x), the second the inner (y).
        let cell = |i: usize, j: usize| {
            q.get(i * ny + j)
                .copied()
                .flatten()
                .map(|f| get(&f))
                .filter(|v| v.is_finite())
        };
        let (lo, hi) = finite_range((0..nx).flat_map(|i| (0..ny).filter_map(move |j| cell(i, j))))
            .unwrap_or((0.0, 1.0));
        let r = &ROWS[k];
        let caption = format!(
            "{} [{}]: {} (dark) to {} (yellow)",
            r.symbol,
            r.unit,
            fmt_value(lo),
            fmt_value(hi)
        );
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .caption(caption.as_str(), ("sans-serif", 17))
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(
                (0..nx as i32).into_segmented(),
                (0..ny as i32).into_segmented(),
            )
            .map_err(|e| e.to_string())?;
        let fx = |v: &SegmentValue<i32>| seg_label(v, &axes[0]);
        let fy = |v: &SegmentValue<i32>| seg_label(v, &axes[1]);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(label(&plan.names[0]))
            .y_desc(label(&plan.names[1]))
            .x_labels(nx.min(8))
            .y_labels(ny.min(8))
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
        let (w, _) = area.dim_in_pixel();
        let show_text = (w as usize).saturating_sub(110) / nx.max(1) >= 48;
        for i in 0..nx {
            for j in 0..ny {
                let (x0, x1) = (
                    SegmentValue::Exact(i as i32),
                    SegmentValue::Exact(i as i32 + 1),
                );
                let (y0, y1) = (
                    SegmentValue::Exact(j as i32),
                    SegmentValue::Exact(j as i32 + 1),
                );
                let (fill, text) = match cell(i, j) {
                    Some(v) if v.is_finite() => {
                        let u = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                        let c = hydropos_scene::colormap::viridis_srgb(u);
                        let rgb = hydropos_palette::figure::srgb(c);
                        let ink = if u > 0.6 { INK } else { BACKGROUND };
                        (rgb, Some((fmt_value(v), ink)))
                    }
                    _ => (NO_VALUE, Some(("x".to_string(), FAILED))),
                };
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0.clone(), y0.clone()), (x1, y1)],
                        fill.filled(),
                    )))
                    .map_err(|e| e.to_string())?;
                if let Some((t, ink)) = text.filter(|(t, _)| show_text || t == "x") {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            t,
                            (
                                SegmentValue::CenterOf(i as i32),
                                SegmentValue::CenterOf(j as i32),
                            ),
                            ("sans-serif", 12).into_font().color(&ink).pos(
                                plotters::style::text_anchor::Pos::new(
                                    plotters::style::text_anchor::HPos::Center,
                                    plotters::style::text_anchor::VPos::Center,
                                ),
                            ),
                        )))
                        .map_err(|e| e.to_string())?;
                }
            }
        }
    }
    let n0 = marks.nominal.first().copied().unwrap_or(f64::NAN);
    let n1 = marks.nominal.get(1).copied().unwrap_or(f64::NAN);
    let mut lines = vec![
        (
            "each cell: one run; colour: the factor (viridis)".to_string(),
            INK,
        ),
        (
            format!(
                "nominal: {} = {}, {} = {}",
                plan.names[0],
                fmt_value(n0),
                plan.names[1],
                fmt_value(n1)
            ),
            NOTE,
        ),
    ];
    if q.iter().any(undefined) {
        lines.push((
            "grey cell with a red x: a run that failed or was refused, or a move that did not settle".into(),
            FAILED,
        ));
    }
    notes(&panels[5], &lines)
}

fn seg_label(v: &SegmentValue<i32>, axis: &[f64]) -> String {
    match v {
        SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => axis
            .get(*i as usize)
            .map_or(String::new(), |x| fmt_value(*x)),
        SegmentValue::Last => String::new(),
    }
}

fn histograms(panels: &[Area], q: &[Option<QualityFactors>], marks: &Marks) -> Result<(), String> {
    let ran = q.iter().filter(|f| f.is_some()).count();
    let bins = ((ran as f64).sqrt().ceil() as usize).clamp(8, 40);
    for (k, (fname, unit, get)) in ROWS.iter().map(|r| (r.field, r.unit, r.get)).enumerate() {
        let area = &panels[k];
        let vals: Vec<f64> = q
            .iter()
            .flatten()
            .map(get)
            .filter(|v| v.is_finite())
            .collect();
        let limits: Vec<&Spec> = marks.specs.iter().filter(|s| s.factor == fname).collect();
        let (lo, hi) = finite_range(vals.iter().copied()).unwrap_or((0.0, 1.0));
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            (lo - 0.5 * lo.abs().max(1e-3), hi + 0.5 * hi.abs().max(1e-3))
        };
        let width = (hi - lo) / bins as f64;
        let mut counts = vec![0u32; bins];
        for v in &vals {
            let b = (((v - lo) / width) as usize).min(bins - 1);
            counts[b] += 1;
        }
        let top = counts.iter().copied().max().unwrap_or(1).max(1);
        let (xlo, xhi) = finite_range([lo, hi].into_iter().chain(limits.iter().map(|s| s.bound)))
            .unwrap_or((lo, hi));
        let (xlo, xhi) = padded(xlo, xhi);
        let mut caption = factor_label(k);
        for s in &limits {
            if let Some(sh) = marks.shares.iter().find(|sh| sh.spec == s.text) {
                caption.push_str(&format!("; {}: {:.1} % within", s.text, 100.0 * sh.share));
            }
        }
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .caption(caption.as_str(), ("sans-serif", 16))
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(xlo..xhi, 0.0..f64::from(top) * 1.1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(format!("{fname} [{unit}]"))
            .y_desc("runs")
            .x_labels(6)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(counts.iter().enumerate().map(|(b, &c)| {
                let x0 = lo + b as f64 * width;
                Rectangle::new(
                    [(x0, 0.0), (x0 + width, f64::from(c))],
                    MODEL.mix(0.75).filled(),
                )
            }))
            .map_err(|e| e.to_string())?;
        for s in &limits {
            chart
                .draw_series(DashedLineSeries::new(
                    [(s.bound, 0.0), (s.bound, f64::from(top) * 1.1)],
                    8,
                    6,
                    FAILED.stroke_width(3),
                ))
                .map_err(|e| e.to_string())?;
        }
    }
    let mut lines = vec![(
        format!(
            "{} runs, {} failed or refused (counted outside every limit)",
            q.len(),
            q.len() - ran
        ),
        INK,
    )];
    for sh in &marks.shares {
        lines.push((
            format!(
                "{}: {} of {} runs within ({:.1} %)",
                sh.spec,
                sh.within,
                sh.runs,
                100.0 * sh.share
            ),
            FAILED,
        ));
    }
    if !marks.specs.is_empty() {
        lines.push(("red dashed: the limit".into(), FAILED));
    }
    notes(&panels[5], &lines)
}

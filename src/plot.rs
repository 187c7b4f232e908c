//! Report figures as PNG (plotters, drawing with the bundled DejaVu Sans font).

use std::path::Path;

use anyhow::{anyhow, Context};
use plotters::prelude::*;

/// The sampled signals of one case for the figure (SI units).
#[derive(Debug, Clone, Default)]
pub struct CaseTrace {
    pub label: String,
    pub t: Vec<f64>,
    pub dp: Vec<f64>,
    pub z: Vec<f64>,
    pub v: Vec<f64>,
}

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Writes the paper's Figs. 6 and 9 as one PNG: p1 − p2 [MPa], z [mm] and v_z [m/s] against
/// time [ms], without the damper (left) and with it (right).
pub fn write_paper_figure(
    path: &Path,
    no_damper: &CaseTrace,
    damper: &CaseTrace,
) -> anyhow::Result<()> {
    register_font();
    let root = BitMapBackend::new(path, (1400, 1000)).into_drawing_area();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing the figure `{}`: {e}", path.display());
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(
            "Positioning move 3 -> 1: without damper (Fig. 6) and with damper (Fig. 9)",
            ("sans-serif", 26),
        )
        .map_err(|e| err(&e))?;
    let cols = root.split_evenly((3, 2));
    type Getter = fn(&CaseTrace) -> (&Vec<f64>, f64);
    let rows: [(&str, Getter); 3] = [
        ("p1 - p2 [MPa]", |c| (&c.dp, 1e-6)),
        ("z [mm]", |c| (&c.z, 1e3)),
        ("v_z [m/s]", |c| (&c.v, 1.0)),
    ];
    for (r, (ylabel, get)) in rows.iter().enumerate() {
        // Same y range in both cases of a row so they compare at a glance.
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for c in [no_damper, damper] {
            let (v, k) = get(c);
            for x in v {
                lo = lo.min(x * k);
                hi = hi.max(x * k);
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(anyhow!("nothing to plot"));
        }
        let pad = 0.05 * (hi - lo).max(1e-9);
        for (ci, case) in [no_damper, damper].iter().enumerate() {
            let area = &cols[r * 2 + ci];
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
                RGBColor(31, 119, 180)
            } else {
                RGBColor(214, 39, 40)
            };
            chart
                .draw_series(LineSeries::new(
                    case.t.iter().zip(v).map(|(t, y)| (t * 1e3, y * k)),
                    color.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
        }
    }
    root.present()
        .map_err(|e| err(&e))
        .with_context(|| format!("saving `{}`", path.display()))?;
    Ok(())
}

//! The Bode plot of the linearisation as a PNG (`hydropos bode --plot`): magnitude in dB and
//! phase in degrees over a log-frequency axis, the oscillating modes' frequencies dashed, and
//! the response measured on the nonlinear model by a sine sweep as points (filled where the
//! coherence is at least [`COHERENT`], hollow where it is not).

use std::path::Path;

use anyhow::anyhow;
use plotters::prelude::*;

use hydropos_palette::figure as palette;

/// What the figure shows.
#[derive(Debug, Clone, Default)]
pub struct BodeFigure {
    pub title: String,
    /// The magnitude's unit, "m/N" (0 dB = 1 of it).
    pub unit: String,
    pub freq_hz: Vec<f64>,
    /// |H| in `unit`.
    pub magnitude: Vec<f64>,
    pub phase_deg: Vec<f64>,
    /// The oscillating modes: frequency \[Hz\] and a label.
    pub modes: Vec<(f64, String)>,
    /// The sine sweep's points (none without one) and the key's line for them.
    pub measured: Vec<MeasuredPoint>,
    pub measured_label: String,
}

/// One frequency the sine sweep measured.
#[derive(Debug, Clone, Copy, Default)]
pub struct MeasuredPoint {
    pub freq_hz: f64,
    /// |H| in the figure's unit.
    pub magnitude: f64,
    pub phase_deg: f64,
    /// γ² (NaN: no response).
    pub coherence: f64,
}

/// A measured point is drawn filled from this coherence on.
pub const COHERENT: f64 = 0.9;

fn range(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    (lo <= hi).then(|| {
        let pad = ((hi - lo) * 0.08).max(1.0);
        (lo - pad, hi + pad)
    })
}

/// Writes the figure (1400 × 900 px) to `path` through the output protocol.
pub fn write_bode_figure(path: &Path, fig: &BodeFigure) -> anyhow::Result<()> {
    super::plot::register_font();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing the figure `{}`: {e}", path.display());
    let db: Vec<f64> = fig
        .magnitude
        .iter()
        .map(|m| if *m > 0.0 { 20.0 * m.log10() } else { f64::NAN })
        .collect();
    let (Some(&f0), Some(&f1)) = (fig.freq_hz.first(), fig.freq_hz.last()) else {
        return Err(anyhow!("nothing to plot: no frequencies"));
    };
    let db_of = |m: f64| if m > 0.0 { 20.0 * m.log10() } else { f64::NAN };
    let (Some(dbr), Some(phr)) = (
        range(
            db.iter()
                .copied()
                .chain(fig.measured.iter().map(|p| db_of(p.magnitude))),
        ),
        range(
            fig.phase_deg
                .iter()
                .copied()
                .chain(fig.measured.iter().map(|p| p.phase_deg)),
        ),
    ) else {
        return Err(anyhow!(
            "nothing to plot: the response is zero at every frequency (the input does not \
             reach the output in this friction regime)"
        ));
    };
    let size = (1400u32, 900u32);
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&palette::BACKGROUND).map_err(|e| err(&e))?;
        let root = root
            .titled(&fig.title, ("sans-serif", 22))
            .map_err(|e| err(&e))?;
        let panes = root.split_evenly((2, 1));
        let curves: [(&str, &[f64], (f64, f64)); 2] = [
            ("|H| [dB re 1 UNIT]", &db, dbr),
            ("phase [deg]", &fig.phase_deg, phr),
        ];
        for (k, (pane, (label, ys, yr))) in panes.iter().zip(curves).enumerate() {
            let label = label.replace("UNIT", &fig.unit);
            let mut chart = ChartBuilder::on(pane)
                .margin(12)
                .margin_right(40)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d((f0..f1).log_scale(), yr.0..yr.1)
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("f [Hz]")
                .y_desc(label.as_str())
                .label_style(("sans-serif", 16))
                .x_label_formatter(&|v| super::spectrum::tick(*v))
                .y_label_formatter(&|v| super::spectrum::tick(v.round()))
                .draw()
                .map_err(|e| err(&e))?;
            for (i, (f, name)) in fig.modes.iter().enumerate() {
                if !(f0..=f1).contains(f) {
                    continue;
                }
                chart
                    .draw_series(DashedLineSeries::new(
                        [(*f, yr.0), (*f, yr.1)],
                        8,
                        5,
                        palette::PAPER.stroke_width(2),
                    ))
                    .map_err(|e| err(&e))?;
                if k == 0 {
                    let y = yr.1 - (0.06 + 0.07 * (i % 4) as f64) * (yr.1 - yr.0);
                    chart
                        .draw_series(std::iter::once(Text::new(
                            name.clone(),
                            // right of the line, or left of it near the axis's end
                            (if *f < f1 / 8.0 { *f * 1.04 } else { *f / 7.0 }, y),
                            ("sans-serif", 15).into_font().color(&palette::NOTE),
                        )))
                        .map_err(|e| err(&e))?;
                }
            }
            // a NaN (ω on an undamped eigenvalue) breaks the line rather than drawing it
            let mut piece: Vec<(f64, f64)> = Vec::new();
            for (f, y) in fig.freq_hz.iter().zip(ys.iter()) {
                if y.is_finite() {
                    piece.push((*f, *y));
                } else if !piece.is_empty() {
                    chart
                        .draw_series(LineSeries::new(
                            std::mem::take(&mut piece),
                            palette::LINE.stroke_width(2),
                        ))
                        .map_err(|e| err(&e))?;
                }
            }
            chart
                .draw_series(LineSeries::new(piece, palette::LINE.stroke_width(2)))
                .map_err(|e| err(&e))?;
            // the sine sweep's points over the linear curve
            let pts: Vec<(f64, f64, bool)> = fig
                .measured
                .iter()
                .map(|p| {
                    let y = if k == 0 {
                        db_of(p.magnitude)
                    } else {
                        p.phase_deg
                    };
                    (p.freq_hz, y, p.coherence >= COHERENT)
                })
                .filter(|(f, y, _)| y.is_finite() && (f0..=f1).contains(f))
                .collect();
            chart
                .draw_series(pts.iter().map(|&(f, y, filled)| {
                    let style = if filled {
                        palette::SECOND_LINE.filled()
                    } else {
                        palette::SECOND_LINE.stroke_width(2)
                    };
                    Circle::new((f, y), 6, style)
                }))
                .map_err(|e| err(&e))?;
            if k == 0 && !fig.measured.is_empty() {
                let key = format!(
                    "line: linearisation;  ● {} (○: coherence below {COHERENT})",
                    fig.measured_label
                );
                chart
                    .draw_series(std::iter::once(Text::new(
                        key,
                        (f0 * 1.1, dbr.0 + 0.06 * (dbr.1 - dbr.0)),
                        ("sans-serif", 16).into_font().color(&palette::INK),
                    )))
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    hydropos_core::outputs::write_whole("--plot", path, |w| {
        hydropos_core::outputs::encode_png_rgb(w, &pixels, [size.0, size.1])
    })?;
    Ok(())
}

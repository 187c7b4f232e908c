//! The spectrogram of a signal as a PNG (`hydropos spectrum --spectrogram`): time on x,
//! frequency on y, the amplitude's level in dB as colour (viridis), the model's tracked
//! mode frequencies along the run drawn over it.

use std::path::Path;

use anyhow::anyhow;
use plotters::prelude::*;

use hydropos_palette::figure as palette;

/// The figure's size \[px\].
pub const SIZE: (u32, u32) = (1400, 700);
/// The colour scale's span below the largest amplitude \[dB\].
pub const RANGE_DB: f64 = 60.0;

/// One of the model's modes along the run: a label and its (t \[s\], f \[Hz\]) points.
pub type ModeLine = (String, Vec<(f64, f64)>);

/// What the figure shows (display units: s, Hz, the signal's unit).
#[derive(Debug, Clone, Default)]
pub struct SpectrogramFigure {
    pub title: String,
    /// The amplitude's unit, "MPa".
    pub unit: String,
    /// Each segment's centre \[s\].
    pub t: Vec<f64>,
    pub freq_hz: Vec<f64>,
    /// `amplitude[k][j]` at `t[k]`, `freq_hz[j]`.
    pub amplitude: Vec<Vec<f64>>,
    /// The frequency axis's top \[Hz\].
    pub f_max: f64,
    /// The model's modes along the run: each a label and its (t, f) points.
    pub modes: Vec<ModeLine>,
}

/// The rendered picture: RGB pixels, and the heat map's pixel rectangle (left, top, right,
/// bottom) with the time and frequency it spans, so a test can read a value back.
pub struct Rendered {
    pub pixels: Vec<u8>,
    pub plot: (i32, i32, i32, i32),
    pub t_range: (f64, f64),
    pub f_range: (f64, f64),
}

/// The colour of level `db` (0 at the largest amplitude, −[`RANGE_DB`] at the floor).
fn colour(db: f64) -> palette::Colour {
    let u = (db + RANGE_DB) / RANGE_DB;
    palette::srgb(hydropos_scene::colormap::viridis_srgb(u))
}

/// Draws the figure into pixels.
pub fn render(fig: &SpectrogramFigure) -> anyhow::Result<Rendered> {
    super::plot::register_font();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing the spectrogram: {e}");
    let (Some(&t_first), Some(&t_last)) = (fig.t.first(), fig.t.last()) else {
        return Err(anyhow!(
            "nothing to plot: the run is shorter than one segment of the spectrogram"
        ));
    };
    let df = fig.freq_hz.get(1).copied().unwrap_or(1.0);
    let dt = if fig.t.len() > 1 {
        fig.t[1] - fig.t[0]
    } else {
        1.0
    };
    let (t0, t1) = (t_first - 0.5 * dt, t_last + 0.5 * dt);
    let f_max = fig.f_max.max(df);
    let top = fig
        .amplitude
        .iter()
        .flat_map(|r| r.iter().zip(&fig.freq_hz).filter(|(_, f)| **f <= f_max))
        .map(|(a, _)| *a)
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let mut pixels = vec![0u8; SIZE.0 as usize * SIZE.1 as usize * 3];
    let rect;
    {
        let root = BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area();
        root.fill(&palette::BACKGROUND).map_err(|e| err(&e))?;
        let root = root
            .titled(&fig.title, ("sans-serif", 24))
            .map_err(|e| err(&e))?;
        let (plot, bar) = root.split_horizontally(SIZE.0 - 170);
        let mut chart = ChartBuilder::on(&plot)
            .margin(14)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, 0.0..f_max)
            .map_err(|e| err(&e))?;
        // the cells first, the mesh's labels after
        for (k, row) in fig.amplitude.iter().enumerate() {
            let t = fig.t[k];
            for (j, a) in row.iter().enumerate() {
                let f = fig.freq_hz[j];
                if f - 0.5 * df > f_max {
                    break;
                }
                let db = 20.0 * (a.max(f64::MIN_POSITIVE) / top).log10();
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [
                            (t - 0.5 * dt, (f - 0.5 * df).max(0.0)),
                            (t + 0.5 * dt, (f + 0.5 * df).min(f_max)),
                        ],
                        colour(db.max(-RANGE_DB)).filled(),
                    )))
                    .map_err(|e| err(&e))?;
            }
        }
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("t [s]")
            .y_desc("f [Hz]")
            .label_style(("sans-serif", 17))
            .axis_desc_style(("sans-serif", 18))
            .x_label_formatter(&|v| super::spectrum::tick(*v))
            .y_label_formatter(&|v| super::spectrum::tick(*v))
            .draw()
            .map_err(|e| err(&e))?;
        for (k, (label, pts)) in fig.modes.iter().enumerate() {
            let pts: Vec<(f64, f64)> = pts
                .iter()
                .copied()
                .filter(|p| p.1 > 0.0 && p.1 <= f_max && p.0 >= t0 && p.0 <= t1)
                .collect();
            // the label above the line, past the middle of the run where the modes settle
            let tl = t0 + (0.45 + 0.12 * (k % 3) as f64) * (t1 - t0);
            let Some(&at) = pts
                .iter()
                .min_by(|a, b| (a.0 - tl).abs().total_cmp(&(b.0 - tl).abs()))
            else {
                continue;
            };
            chart
                .draw_series(DashedLineSeries::new(
                    pts,
                    6,
                    4,
                    palette::PAPER.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{label} ({:.2} kHz here)", at.1 / 1e3),
                    (at.0, at.1 + 0.05 * f_max),
                    ("sans-serif", 16).into_font().color(&palette::PAPER),
                )))
                .map_err(|e| err(&e))?;
        }
        let ((l, r), (tp, b)) = {
            let (x, y) = chart.plotting_area().get_pixel_range();
            ((x.start, x.end), (y.start, y.end))
        };
        rect = (l, tp, r, b);
        // the colour scale
        let (bx, by0, by1) = (30i32, tp - 24, b - 24);
        let n = 120;
        for s in 0..n {
            let u = s as f64 / n as f64;
            let y = by1 - ((by1 - by0) as f64 * (u + 1.0 / n as f64)) as i32;
            let h = ((by1 - by0) as f64 / n as f64).ceil() as i32 + 1;
            bar.draw(&Rectangle::new(
                [(bx, y), (bx + 26, y + h)],
                colour(-RANGE_DB + u * RANGE_DB).filled(),
            ))
            .map_err(|e| err(&e))?;
        }
        let style = ("sans-serif", 16).into_font().color(&palette::INK);
        for db in [0, -20, -40, -60] {
            let u = (f64::from(db) + RANGE_DB) / RANGE_DB;
            let y = by1 - ((by1 - by0) as f64 * u) as i32;
            bar.draw(&Text::new(
                format!("{db} dB"),
                (bx + 32, y - 8),
                style.clone(),
            ))
            .map_err(|e| err(&e))?;
        }
        bar.draw(&Text::new(
            format!("0 dB = {}", super::locus::fmt_value(top)),
            (4, by1 + 14),
            style.clone(),
        ))
        .map_err(|e| err(&e))?;
        bar.draw(&Text::new(fig.unit.clone(), (4, by1 + 34), style.clone()))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    // the title area shifts the plot: the rectangle is in the picture's pixels already
    Ok(Rendered {
        pixels,
        plot: rect,
        t_range: (t0, t1),
        f_range: (0.0, f_max),
    })
}

/// Writes the figure ([`SIZE`]) to `path` through the output protocol.
pub fn write_spectrogram_figure(path: &Path, fig: &SpectrogramFigure) -> anyhow::Result<()> {
    let r = render(fig).map_err(|e| anyhow!("--spectrogram `{}`: {e}", path.display()))?;
    hydropos_core::outputs::write_whole("--spectrogram", path, |w| {
        hydropos_core::outputs::encode_png_rgb(w, &r.pixels, [SIZE.0, SIZE.1])
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_brightest_row_of_a_column_is_the_ridge_s_frequency_on_the_axis() {
        // a ridge at 300 + 1000·t Hz, t from 0 to 1 s, every 10 ms; bins every 20 Hz
        let t: Vec<f64> = (0..100).map(|k| 0.005 + 0.01 * k as f64).collect();
        let freq_hz: Vec<f64> = (0..100).map(|j| 20.0 * j as f64).collect();
        let ridge = |t: f64| 300.0 + 1000.0 * t;
        let amplitude = t
            .iter()
            .map(|&t| {
                freq_hz
                    .iter()
                    .map(|f| 1e-3 + (-((f - ridge(t)) / 30.0).powi(2)).exp())
                    .collect()
            })
            .collect();
        let fig = SpectrogramFigure {
            title: "test".into(),
            unit: "MPa".into(),
            t,
            freq_hz,
            amplitude,
            f_max: 1800.0,
            modes: Vec::new(),
        };
        let r = render(&fig).unwrap();
        let (l, tp, rt, b) = r.plot;
        assert!(l > 0 && rt > l + 800 && b > tp + 400, "{:?}", r.plot);
        let lum = |x: i32, y: i32| {
            let i = (y as usize * SIZE.0 as usize + x as usize) * 3;
            r.pixels[i] as u32 * 3 + r.pixels[i + 1] as u32 * 6 + r.pixels[i + 2] as u32
        };
        for tq in [0.2, 0.5, 0.9] {
            let x = l + ((tq - r.t_range.0) / (r.t_range.1 - r.t_range.0) * (rt - l) as f64) as i32;
            let y = (tp + 1..b - 1).max_by_key(|&y| lum(x, y)).unwrap();
            let f = r.f_range.1 - (y - tp) as f64 / (b - tp) as f64 * (r.f_range.1 - r.f_range.0);
            assert!(
                (f - ridge(tq)).abs() < 25.0,
                "t {tq}: brightest at {f} Hz, the ridge at {}",
                ridge(tq)
            );
        }
    }
}

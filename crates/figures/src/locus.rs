//! The root locus as a PNG (`hydropos modes --vary … --plot`): the poles of the linearisation
//! in the complex plane, one colour per value of the varied parameter, each mode's poles
//! joined along the values, the poles at the paper's value ringed.
//!
//! **Axes.** The poles span seven decades (the positioning loop at tens of 1/s, the conduit
//! pressures at 10⁶ 1/s): both axes are symmetric-log, u = asinh(x / 2) / ln 10, which is
//! ≈ ±log₁₀|x| beyond 10 and linear through 0, so the slow and the fast modes are both read
//! off one picture and the imaginary axis (Re λ = 0, the stability limit) stays where it is.
//! A tick labelled 10^k lies at 10^k − 10^−k, 1 % low at 10 and exact to the eye beyond.

use std::path::Path;

use anyhow::anyhow;
use plotters::prelude::*;

use hydropos_palette::figure as palette;

/// One pole of the locus, in SI (1/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocusPole {
    /// The index of its value in [`LocusFigure::values`].
    pub value: usize,
    pub track: usize,
    pub re: f64,
    pub im: f64,
}

/// What the figure shows.
#[derive(Debug, Clone, Default)]
pub struct LocusFigure {
    pub title: String,
    /// The varied parameter with its display unit, "R_td [Pa s/m³]".
    pub param_label: String,
    /// The values in the display unit, in the order of the poles' `value`.
    pub values: Vec<f64>,
    pub poles: Vec<LocusPole>,
    /// Names of the values for the key ("off", "on"); empty: the values' numbers.
    pub value_labels: Vec<String>,
    /// The values are spaced evenly in log (the colour scale says so).
    pub log: bool,
    /// The poles at the paper's value (re, im \[1/s\], and a label for an oscillating one).
    pub paper: Vec<(f64, f64, Option<String>)>,
    /// What the ringed poles are, "paper's value R_td = 1.648e9 Pa s/m³".
    pub paper_label: String,
}

/// The symmetric-log coordinate of x.
pub fn symlog(x: f64) -> f64 {
    (x / 2.0).asinh() / std::f64::consts::LN_10
}

/// x at symmetric-log coordinate u (the inverse of [`symlog`]).
pub fn symexp(u: f64) -> f64 {
    2.0 * (u * std::f64::consts::LN_10).sinh()
}

/// A decade tick's label at u = k: "0", "10", "-100", "1e4", "-1e6".
fn decade_label(u: f64) -> String {
    let k = u.round();
    if (u - k).abs() > 1e-6 {
        return String::new();
    }
    if k == 0.0 {
        return "0".into();
    }
    let sign = if k < 0.0 { "-" } else { "" };
    let e = k.abs() as i32;
    if e <= 3 {
        format!("{sign}{}", 10f64.powi(e))
    } else {
        format!("{sign}1e{e}")
    }
}

/// The colour of value `k` of `n` (viridis, stopped short of its yellow, which a white
/// background would swallow).
fn value_colour(k: usize, n: usize) -> palette::Colour {
    let u = if n > 1 {
        k as f64 / (n - 1) as f64
    } else {
        0.0
    };
    palette::srgb(hydropos_scene::colormap::viridis_srgb(0.88 * u))
}

/// The decades from `lo` to `hi` (symlog units), widened to whole ones.
fn decades(lo: f64, hi: f64) -> (f64, f64, Vec<f64>) {
    let (a, b) = (lo.floor(), hi.ceil());
    let keys = (a as i32..=b as i32).map(f64::from).collect();
    (a, b, keys)
}

/// Writes the figure (1400 × 900 px) to `path` through the output protocol.
pub fn write_locus_figure(path: &Path, fig: &LocusFigure) -> anyhow::Result<()> {
    super::plot::register_font();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing the figure `{}`: {e}", path.display());
    if fig.poles.is_empty() || fig.values.is_empty() {
        return Err(anyhow!("nothing to plot: the locus has no poles"));
    }
    let all = fig
        .poles
        .iter()
        .map(|p| (p.re, p.im))
        .chain(fig.paper.iter().map(|p| (p.0, p.1)));
    let (mut x0, mut x1, mut y1) = (0.0f64, 0.0f64, 0.0f64);
    for (re, im) in all {
        x0 = x0.min(symlog(re));
        x1 = x1.max(symlog(re));
        y1 = y1.max(symlog(im));
    }
    // room right of the imaginary axis and above the fastest pair for the labels
    let (x0, x1, xk) = decades(x0 - 0.2, x1 + 1.0);
    let (_, y1, yk) = decades(0.0, y1 + 0.6);
    let size = (1400u32, 900u32);
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&palette::BACKGROUND).map_err(|e| err(&e))?;
        let root = root
            .titled(&fig.title, ("sans-serif", 24))
            .map_err(|e| err(&e))?;
        let (plot, key) = root.split_vertically(size.1 - 150);
        let mut chart = ChartBuilder::on(&plot)
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, -0.3..y1)
            .map_err(|e| err(&e))?;
        // the decades' grid and labels by hand: plotters' own ticks fall between decades
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(0)
            .y_labels(0)
            .x_desc("Re λ [1/s]  (symmetric-log axis)")
            .y_desc("Im λ [1/s]  (symmetric-log axis)")
            .axis_desc_style(("sans-serif", 18))
            .draw()
            .map_err(|e| err(&e))?;
        let base = plot.get_base_pixel();
        let tick_style = ("sans-serif", 17).into_font().color(&palette::INK);
        for &u in &xk {
            chart
                .draw_series(LineSeries::new(
                    [(u, -0.3), (u, y1)],
                    palette::NO_VALUE.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
            let (px, py) = chart.backend_coord(&(u, -0.3));
            let label = decade_label(u);
            plot.draw(&Text::new(
                label.clone(),
                (px - base.0 - 4 * label.len() as i32, py - base.1 + 8),
                tick_style.clone(),
            ))
            .map_err(|e| err(&e))?;
        }
        for &u in &yk {
            chart
                .draw_series(LineSeries::new(
                    [(x0, u), (x1, u)],
                    palette::NO_VALUE.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
            let (px, py) = chart.backend_coord(&(x0, u));
            let label = decade_label(u);
            plot.draw(&Text::new(
                label.clone(),
                (px - base.0 - 12 - 9 * label.len() as i32, py - base.1 - 9),
                tick_style.clone(),
            ))
            .map_err(|e| err(&e))?;
        }
        // the stability limit
        chart
            .draw_series(LineSeries::new(
                [(0.0, -0.3), (0.0, y1)],
                palette::INK.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        // each mode's poles joined along the values
        let mut tracks: Vec<usize> = fig.poles.iter().map(|p| p.track).collect();
        tracks.sort_unstable();
        tracks.dedup();
        for t in tracks {
            let mut pts: Vec<&LocusPole> = fig.poles.iter().filter(|p| p.track == t).collect();
            pts.sort_by_key(|p| p.value);
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (symlog(p.re), symlog(p.im))),
                    palette::NOTE.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
        }
        let n = fig.values.len();
        chart
            .draw_series(fig.poles.iter().map(|p| {
                Circle::new(
                    (symlog(p.re), symlog(p.im)),
                    5,
                    value_colour(p.value, n).filled(),
                )
            }))
            .map_err(|e| err(&e))?;
        // the paper's value: ringed, the oscillating modes labelled
        chart
            .draw_series(fig.paper.iter().map(|p| {
                Circle::new(
                    (symlog(p.0), symlog(p.1)),
                    10,
                    palette::PAPER.stroke_width(3),
                )
            }))
            .map_err(|e| err(&e))?;
        for (re, im, label) in &fig.paper {
            if let Some(l) = label {
                chart
                    .draw_series(std::iter::once(Text::new(
                        l.clone(),
                        (symlog(*re) + 0.08, symlog(*im) + 0.12),
                        ("sans-serif", 16).into_font().color(&palette::INK),
                    )))
                    .map_err(|e| err(&e))?;
            }
        }
        // the key: the colour scale of the values, the paper's ring
        let (w, _) = key.dim_in_pixel();
        let (bar_x0, bar_x1, bar_y) = (120i32, w as i32 - 420, 40i32);
        let steps = 200;
        for s in 0..steps {
            let u = s as f64 / (steps - 1) as f64;
            let x = bar_x0 + ((bar_x1 - bar_x0) as f64 * u) as i32;
            let c = palette::srgb(hydropos_scene::colormap::viridis_srgb(0.88 * u));
            key.draw(&Rectangle::new(
                [(x, bar_y), (x + 4, bar_y + 24)],
                c.filled(),
            ))
            .map_err(|e| err(&e))?;
        }
        let style = ("sans-serif", 17).into_font().color(&palette::INK);
        let name = |k: usize| {
            fig.value_labels
                .get(k)
                .cloned()
                .unwrap_or_else(|| fmt_value(fig.values[k]))
        };
        key.draw(&Text::new(
            format!("{} = {}", fig.param_label, name(0)),
            (bar_x0, bar_y + 32),
            style.clone(),
        ))
        .map_err(|e| err(&e))?;
        key.draw(&Text::new(
            name(n - 1),
            (bar_x1 - 60, bar_y + 32),
            style.clone(),
        ))
        .map_err(|e| err(&e))?;
        key.draw(&Text::new(
            format!(
                "colour: the value of {} ({n} values, spaced evenly{})",
                fig.param_label,
                if fig.log { " in log" } else { "" }
            ),
            (bar_x0, bar_y - 26),
            style.clone(),
        ))
        .map_err(|e| err(&e))?;
        key.draw(&Circle::new(
            (bar_x1 + 60, bar_y + 12),
            10,
            palette::PAPER.stroke_width(3),
        ))
        .map_err(|e| err(&e))?;
        key.draw(&Text::new(
            fig.paper_label.clone(),
            (bar_x1 + 80, bar_y + 2),
            style.clone(),
        ))
        .map_err(|e| err(&e))?;
        key.draw(&Text::new(
            "grey lines join a mode's poles along the values",
            (bar_x1 + 80, bar_y + 26),
            ("sans-serif", 15).into_font().color(&palette::NOTE),
        ))
        .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    hydropos_core::outputs::write_whole("--plot", path, |w| {
        hydropos_core::outputs::encode_png_rgb(w, &pixels, [size.0, size.1])
    })?;
    Ok(())
}

/// A value for the key: 4 significant digits, "1.648e9", "12", "0.25".
pub fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
            None => s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symlog_is_log_beyond_ten_and_inverts() {
        assert!((symlog(1e4) - 4.0).abs() < 1e-6);
        assert!((symlog(-1e6) + 6.0).abs() < 1e-9);
        assert_eq!(symlog(0.0), 0.0);
        for x in [-2e6, -50.0, -0.3, 0.0, 7.0, 1.2e4] {
            assert!((symexp(symlog(x)) - x).abs() <= 1e-9 * x.abs().max(1.0));
        }
        assert_eq!(decade_label(-6.0), "-1e6");
        assert_eq!(decade_label(2.0), "100");
        assert_eq!(decade_label(0.5), "");
        assert_eq!(fmt_value(1.648e9), "1.648e9");
        assert_eq!(fmt_value(12.0), "12");
    }
}

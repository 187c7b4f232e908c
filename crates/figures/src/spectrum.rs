//! The amplitude spectrum of a signal as a PNG (`hydropos spectrum --plot`): the spectrum on
//! a log-frequency axis, the fitted modes' and the model's linearised modes' frequencies
//! marked.

use std::path::Path;

use anyhow::anyhow;
use plotters::prelude::*;

use hydropos_palette::figure as palette;

/// What the figure shows.
#[derive(Debug, Clone, Default)]
pub struct SpectrumFigure {
    pub title: String,
    /// The amplitude axis's label, with the unit.
    pub y_label: String,
    pub freq_hz: Vec<f64>,
    pub amplitude: Vec<f64>,
    /// Frequencies of the fitted damped modes \[Hz\] (solid marks).
    pub fitted: Vec<f64>,
    /// The model's linearised modes: frequency \[Hz\] and a label (dashed marks).
    pub model: Vec<(f64, String)>,
}

/// Writes the figure (1400 × 600 px) to `path` through the output protocol.
pub fn write_spectrum_figure(path: &Path, fig: &SpectrumFigure) -> anyhow::Result<()> {
    super::plot::register_font();
    let err = |e: &dyn std::fmt::Display| anyhow!("drawing the figure `{}`: {e}", path.display());
    // a log axis starts at the first bin above DC
    let pts: Vec<(f64, f64)> = fig
        .freq_hz
        .iter()
        .zip(&fig.amplitude)
        .filter(|(f, a)| **f > 0.0 && a.is_finite())
        .map(|(f, a)| (*f, *a))
        .collect();
    let (Some(first), Some(last)) = (pts.first(), pts.last()) else {
        return Err(anyhow!(
            "nothing to plot: the spectrum has no bin above 0 Hz"
        ));
    };
    let (f0, f1) = (first.0, last.0.max(first.0 * 10.0));
    let top = pts
        .iter()
        .map(|p| p.1)
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let size = (1400u32, 600u32);
    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&palette::BACKGROUND).map_err(|e| err(&e))?;
        let root = root
            .titled(&fig.title, ("sans-serif", 24))
            .map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .margin(14)
            .x_label_area_size(40)
            .y_label_area_size(90)
            .build_cartesian_2d((f0..f1).log_scale(), 0.0..top * 1.1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("f [Hz]")
            .y_desc(fig.y_label.as_str())
            .label_style(("sans-serif", 16))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(|e| err(&e))?;
        for (f, label) in &fig.model {
            if !(f0..=f1).contains(f) {
                continue;
            }
            chart
                .draw_series(DashedLineSeries::new(
                    [(*f, 0.0), (*f, top * 1.1)],
                    8,
                    5,
                    palette::PAPER.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{label} {f:.0} Hz"),
                    (*f, top * 1.05),
                    ("sans-serif", 14).into_font().color(&palette::NOTE),
                )))
                .map_err(|e| err(&e))?;
        }
        for f in fig.fitted.iter().filter(|f| (f0..=f1).contains(*f)) {
            chart
                .draw_series(LineSeries::new(
                    [(*f, 0.0), (*f, top * 0.95)],
                    palette::SECOND_LINE.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("fit {f:.0} Hz"),
                    (*f, top * 0.97),
                    ("sans-serif", 14).into_font().color(&palette::SECOND_LINE),
                )))
                .map_err(|e| err(&e))?;
        }
        // what the marks are
        let key = [
            (
                palette::PAPER,
                "dashed: the model's linearised modes at the window's start",
            ),
            (
                palette::SECOND_LINE,
                "solid: the damped modes fitted to the signal",
            ),
        ];
        for (k, (colour, text)) in key.iter().enumerate() {
            if (k == 0 && fig.model.is_empty()) || (k == 1 && fig.fitted.is_empty()) {
                continue;
            }
            root.draw(&Text::new(
                *text,
                (size.0 as i32 - 520, 48 + 20 * k as i32),
                ("sans-serif", 15).into_font().color(colour),
            ))
            .map_err(|e| err(&e))?;
        }
        chart
            .draw_series(LineSeries::new(pts, palette::LINE.stroke_width(2)))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    hydropos_core::outputs::write_whole("--plot", path, |w| {
        hydropos_core::outputs::encode_png_rgb(w, &pixels, [size.0, size.1])
    })?;
    Ok(())
}

/// A tick's label: no trailing ".0", thousands without an exponent ("1000", "0.25", "2e-5").
pub(crate) fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn ticks_read_plainly() {
        assert_eq!(super::tick(1000.0), "1000");
        assert_eq!(super::tick(350000.0), "350000");
        assert_eq!(super::tick(0.25), "0.25");
        assert_eq!(super::tick(0.0), "0");
        assert_eq!(super::tick(2e-5), "2e-5");
    }
}

//! What `render --overlay` draws over a frame: the scenario's name, the simulated time and
//! the playback speed, the pressure legend, the caption (what just happened), and a strip of
//! z and p1 − p2 over the whole run with a cursor at the frame's time. Drawn on the CPU
//! (plotters, the bundled DejaVu Sans) into the frame's RGB pixels, sized from its height so
//! a 1920×1080 clip reads like a 1280×720 one.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::palette::overlay as pal;
use crate::scene::colormap::{viridis_srgb, PressureMap};
use crate::units;

/// One sample of the strip: (t [s], z [m], p1 − p2 [Pa]).
pub type StripSample = (f64, f64, f64);

/// Everything the overlay needs, known before the first frame (the run is simulated once
/// ahead for the strip, so the curves are whole from the first frame on).
#[derive(Debug, Clone)]
pub struct Overlay {
    pub title: String,
    /// Simulated seconds per second of playback.
    pub time_scale: f64,
    /// The strip's end [s] (it starts at its first sample).
    pub duration: f64,
    pub pressure_map: PressureMap,
    pub strip: Vec<StripSample>,
    /// Captions in time order: (t [s], text); the last one at or before a frame's time is
    /// shown.
    pub captions: Vec<(f64, String)>,
}

/// How a playback speed reads: "1/20× slow motion", "real time", "2× fast".
pub fn speed_label(time_scale: f64) -> String {
    if (time_scale - 1.0).abs() < 1e-9 {
        "real time".into()
    } else if time_scale < 1.0 {
        format!(
            "1/{}× slow motion",
            crate::model::params::show_number((1.0 / time_scale * 1e3).round() / 1e3)
        )
    } else {
        format!("{}× fast", crate::model::params::show_number(time_scale))
    }
}

impl Overlay {
    /// The caption shown at `t`, with its time.
    pub fn caption_at(&self, t: f64) -> Option<&(f64, String)> {
        self.captions.iter().rev().find(|(tc, _)| *tc <= t + 1e-12)
    }

    /// Draws the overlay for simulated time `t` over an RGB picture of `size` pixels.
    pub fn draw(&self, rgb: &mut [u8], size: [u32; 2], t: f64) -> Result<(), String> {
        crate::plot::register_font();
        let root = BitMapBackend::with_buffer(rgb, (size[0], size[1])).into_drawing_area();
        self.draw_on(&root, size, t)
            .map_err(|e| format!("drawing the overlay: {e}"))?;
        root.present()
            .map_err(|e| format!("drawing the overlay: {e}"))
    }

    fn draw_on(
        &self,
        root: &DrawingArea<BitMapBackend, Shift>,
        [w, h]: [u32; 2],
        t: f64,
    ) -> Result<(), Box<dyn std::error::Error>> {
        // One unit: 1 px at 720 px of height.
        let s = h as f64 / 720.0;
        let px = |v: f64| (v * s).round() as i32;
        let font = |size: f64| ("sans-serif", size * s).into_font();
        let (w, h) = (w as i32, h as i32);

        // Top left: what and when.
        let head = format!(
            "t = {:.1} ms   ·   playback {}",
            units::MS.from_si(t),
            speed_label(self.time_scale)
        );
        root.draw(&Rectangle::new(
            [
                (px(10.0), px(10.0)),
                (px(10.0) + px(620.0).min(w - px(20.0)), px(78.0)),
            ],
            pal::PANEL.filled(),
        ))?;
        root.draw(&Text::new(
            self.title.clone(),
            (px(20.0), px(18.0)),
            font(24.0).color(&pal::TEXT),
        ))?;
        root.draw(&Text::new(
            head,
            (px(20.0), px(48.0)),
            font(21.0).color(&pal::TEXT),
        ))?;

        // Top right: the pressure legend.
        let bar_h = px(200.0);
        let (bx, by) = (w - px(92.0), px(46.0));
        root.draw(&Rectangle::new(
            [
                (bx - px(12.0), px(10.0)),
                (w - px(10.0), by + bar_h + px(14.0)),
            ],
            pal::PANEL.filled(),
        ))?;
        root.draw(&Text::new(
            "p [MPa]",
            (bx - px(4.0), px(16.0)),
            font(18.0).color(&pal::TEXT),
        ))?;
        let steps = 60;
        for k in 0..steps {
            let u0 = k as f64 / steps as f64;
            let u1 = (k + 1) as f64 / steps as f64;
            let c = pal::srgb(viridis_srgb(1.0 - (u0 + u1) / 2.0));
            root.draw(&Rectangle::new(
                [
                    (bx, by + (u0 * bar_h as f64) as i32),
                    (bx + px(18.0), by + (u1 * bar_h as f64).ceil() as i32),
                ],
                c.filled(),
            ))?;
        }
        for (mpa, u) in self.pressure_map.legend_ticks_mpa() {
            let y = by + bar_h - (u * bar_h as f64) as i32;
            root.draw(&Text::new(
                format!("{mpa:.1}"),
                (bx + px(24.0), y - px(8.0)),
                font(16.0).color(&pal::TEXT),
            ))?;
        }

        // Bottom: the strip, and the caption above it.
        let strip_h = px(150.0);
        let strip_top = h - strip_h - px(10.0);
        if let Some((tc, text)) = self.caption_at(t) {
            let cap_h = px(38.0);
            root.draw(&Rectangle::new(
                [
                    (px(10.0), strip_top - cap_h - px(6.0)),
                    (w - px(10.0), strip_top - px(6.0)),
                ],
                pal::PANEL.filled(),
            ))?;
            let style = font(22.0).color(&pal::CAPTION);
            let line = fit(
                root,
                &format!("{:.1} ms: {text}", units::MS.from_si(*tc)),
                &style,
                (w - px(40.0)).max(1) as u32,
            );
            root.draw(&Text::new(
                line,
                (px(20.0), strip_top - cap_h + px(2.0)),
                style,
            ))?;
        }
        root.draw(&Rectangle::new(
            [(px(10.0), strip_top), (w - px(10.0), h - px(10.0))],
            pal::PANEL.filled(),
        ))?;
        let strip = root.clone().shrink(
            (px(14.0), strip_top + px(4.0)),
            ((w - px(28.0)).max(2), (strip_h - px(8.0)).max(2)),
        );
        let halves = strip.split_evenly((1, 2));
        let z: Vec<(f64, f64)> = self
            .strip
            .iter()
            .map(|&(t, z, _)| (units::MS.from_si(t), units::MM.from_si(z)))
            .collect();
        let dp: Vec<(f64, f64)> = self
            .strip
            .iter()
            .map(|&(t, _, dp)| (units::MS.from_si(t), units::MPA.from_si(dp)))
            .collect();
        self.chart(&halves[0], "z [mm]", &z, pal::Z, t, s)?;
        self.chart(&halves[1], "p1 − p2 [MPa]", &dp, pal::DP, t, s)?;
        Ok(())
    }

    /// One pane of the strip: the whole run's curve, the cursor at `t` and a dot on the curve.
    fn chart(
        &self,
        area: &DrawingArea<BitMapBackend, Shift>,
        label: &str,
        points: &[(f64, f64)],
        colour: pal::Colour,
        t: f64,
        s: f64,
    ) -> Result<(), Box<dyn std::error::Error>> {
        // The strip spans the run from its first sample (0 for `render`, the range shown for
        // the window's "Export clip").
        let t_start = points.first().map_or(0.0, |p| p.0);
        let t_end = units::MS.from_si(self.duration).max(t_start + 1e-9);
        let (mut lo, mut hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            });
        if !(lo.is_finite() && hi.is_finite()) {
            (lo, hi) = (0.0, 1.0);
        }
        let pad = ((hi - lo) * 0.08).max(1e-6);
        let (lo, hi) = (lo - pad, hi + pad);
        let px = |v: f64| (v * s).round() as u32;
        let tick = ("sans-serif", 15.0 * s).into_font().color(&pal::DIM);
        let mut chart = ChartBuilder::on(area)
            .margin_right(px(14.0))
            .margin_top(px(6.0))
            .x_label_area_size(px(30.0))
            .y_label_area_size(px(56.0))
            .caption(label, ("sans-serif", 17.0 * s).into_font().color(&colour))
            .build_cartesian_2d(t_start..t_end, lo..hi)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(6)
            .y_labels(4)
            .x_desc("t [ms]")
            .axis_style(pal::DIM)
            .label_style(tick.clone())
            .axis_desc_style(tick)
            .draw()?;
        chart.draw_series(LineSeries::new(
            points.iter().copied(),
            colour.stroke_width(px(2.0).max(1)),
        ))?;
        let tm = units::MS.from_si(t);
        chart.draw_series(LineSeries::new(
            [(tm, lo), (tm, hi)],
            pal::CURSOR.stroke_width(px(1.5).max(1)),
        ))?;
        if let Some(&(_, v)) = points.iter().rev().find(|p| p.0 <= tm + 1e-9) {
            chart.draw_series([Circle::new((tm, v), px(5.0), colour.filled())])?;
        }
        Ok(())
    }
}

/// `text` cut at a word and ended with "…" where it is wider than `width` pixels.
fn fit(
    root: &DrawingArea<BitMapBackend, Shift>,
    text: &str,
    style: &TextStyle,
    width: u32,
) -> String {
    let wide = |t: &str| root.estimate_text_size(t, style).map_or(0, |s| s.0) > width;
    if !wide(text) {
        return text.to_string();
    }
    let mut words: Vec<&str> = text.split(' ').collect();
    while words.len() > 1 {
        words.pop();
        let t = format!("{} …", words.join(" "));
        if !wide(&t) {
            return t;
        }
    }
    "…".to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_read_as_words() {
        assert_eq!(speed_label(0.05), "1/20× slow motion");
        assert_eq!(speed_label(1.0), "real time");
        assert_eq!(speed_label(2.0), "2× fast");
    }

    #[test]
    fn the_latest_caption_is_shown() {
        let o = Overlay {
            title: "x".into(),
            time_scale: 0.05,
            duration: 0.3,
            pressure_map: PressureMap::for_supply(0.0, 15e6),
            strip: vec![(0.0, 0.0, 0.0), (0.3, 0.01, 1e6)],
            captions: vec![(0.0, "a".into()), (0.1, "b".into())],
        };
        assert_eq!(o.caption_at(0.05).map(|c| c.1.as_str()), Some("a"));
        assert_eq!(o.caption_at(0.2).map(|c| c.1.as_str()), Some("b"));
        let mut px = vec![0u8; 640 * 360 * 3];
        o.draw(&mut px, [640, 360], 0.15).unwrap();
        assert!(
            px.iter().any(|&b| b > 200),
            "the overlay draws something light"
        );
    }
}

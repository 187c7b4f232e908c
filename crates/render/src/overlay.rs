//! What `render --overlay` draws over a frame: the scenario's name, the simulated time and
//! the playback speed, the pressure legend, the caption (what just happened), and a strip of
//! z and p1 − p2 over the whole run with a cursor at the frame's time. Drawn on the CPU
//! (plotters, the bundled DejaVu Sans) into the frame's RGB pixels, sized from its height so
//! a 1920×1080 clip reads like a 1280×720 one.
//!
//! The caption and the strip lie in a band at the bottom of the frame and the cutaway is
//! rendered in the rows above it ([`frame`], [`frame_layout`]), so they never cover the
//! model; the title and the legend sit in the top corners, where the framed model leaves room.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use hydropos_core::units;
use hydropos_palette::overlay as pal;
use hydropos_scene::colormap::PressureMap;
use hydropos_scene::{Camera, SceneState};

use crate::{Headless, RenderError, RenderStyle};

/// One sample of the strip: (t \[s\], z \[m\], p1 − p2 \[Pa\]).
pub type StripSample = (f64, f64, f64);

/// Everything the overlay needs, known before the first frame (the run is simulated once
/// ahead for the strip, so the curves are whole from the first frame on).
#[derive(Debug, Clone)]
pub struct Overlay {
    pub title: String,
    /// Simulated seconds per second of playback.
    pub time_scale: f64,
    /// The strip's end \[s\] (it starts at its first sample).
    pub duration: f64,
    pub pressure_map: PressureMap,
    pub strip: Vec<StripSample>,
    /// Captions in time order: (t \[s\], text); the last one at or before a frame's time is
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
            hydropos_core::model::params::show_number((1.0 / time_scale * 1e3).round() / 1e3)
        )
    } else {
        format!(
            "{}× fast",
            hydropos_core::model::params::show_number(time_scale)
        )
    }
}

/// A rectangle of a frame in pixels: left, top, right, bottom (right and bottom outside it).
pub type PixelRect = [i32; 4];

/// Where a frame with the overlay has each thing, for a picture size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameLayout {
    /// Where the cutaway is rendered: the whole width, the rows above the band.
    pub scene: PixelRect,
    /// The title, time and speed (top left, over the cutaway's view).
    pub title: PixelRect,
    /// The pressure legend (top right, over the cutaway's view).
    pub legend: PixelRect,
    /// The caption line, at the top of the band.
    pub caption: PixelRect,
    /// The strip of z and p1 − p2, at the bottom of the band.
    pub strip: PixelRect,
}

/// The layout of a frame of `size` with the overlay.
pub fn frame_layout(size: [u32; 2]) -> FrameLayout {
    Geometry::new(size).layout
}

/// Why a frame could not be made.
#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error("{0}")]
    Overlay(String),
}

/// One frame of `size` at simulated time `t`, as `render` and the window's "Export clip"
/// make them. Without an overlay the cutaway fills the frame. With one, the cutaway is
/// rendered in the rows above the overlay's band (the camera frames the model in that
/// shorter view), the band gets the style's background, and the overlay is drawn: the
/// caption and the strip below the model, never over it.
pub fn frame(
    gpu: &mut Headless,
    state: &SceneState,
    camera: &Camera,
    size: [u32; 2],
    style: &RenderStyle,
    overlay: Option<&mut Painter>,
    t: f64,
) -> Result<image::RgbImage, FrameError> {
    let Some(painter) = overlay else {
        let img = gpu.render(state, camera, size, style)?;
        return Ok(image::DynamicImage::ImageRgba8(img).into_rgb8());
    };
    let rows = frame_layout(size).scene[3].clamp(1, size[1] as i32) as u32;
    let view = gpu.render(state, camera, [size[0], rows], style)?;
    let view = image::DynamicImage::ImageRgba8(view).into_rgb8();
    // the renderer clears to the style's linear background; the band gets the same sRGB
    let bg = style
        .background
        .map(|c| (hydropos_palette::linear_to_srgb(c) * 255.0).round() as u8);
    let mut rgb = image::RgbImage::from_pixel(size[0], size[1], image::Rgb(bg));
    // the same width: the view's pixels are the frame's first rows
    let top = view.as_raw();
    rgb.as_mut()[..top.len()].copy_from_slice(top);
    painter
        .draw(rgb.as_mut(), size, t)
        .map_err(FrameError::Overlay)?;
    Ok(rgb)
}

impl Overlay {
    /// The caption shown at `t`, with its time.
    pub fn caption_at(&self, t: f64) -> Option<&(f64, String)> {
        self.captions.iter().rev().find(|(tc, _)| *tc <= t + 1e-12)
    }

    /// Draws the overlay for simulated time `t` over an RGB picture of `size` pixels (all of
    /// it; a clip draws through a [`Painter`], which draws the unchanging parts once).
    pub fn draw(&self, rgb: &mut [u8], size: [u32; 2], t: f64) -> Result<(), String> {
        hydropos_figures::plot::register_font();
        let root = BitMapBackend::with_buffer(rgb, (size[0], size[1])).into_drawing_area();
        self.draw_static(&root, size)
            .and_then(|charts| self.draw_moving(&root, size, t, &charts))
            .map_err(|e| format!("drawing the overlay: {e}"))?;
        root.present()
            .map_err(|e| format!("drawing the overlay: {e}"))
    }

    /// A painter for a clip's frames.
    pub fn painter(self) -> Painter {
        Painter {
            overlay: self,
            layer: None,
        }
    }

    /// What stays the same all through a clip: the panels, the title, the legend and the
    /// strip's curves; returns where the strip's charts lie, for [`Self::draw_moving`].
    fn draw_static(
        &self,
        root: &DrawingArea<BitMapBackend, Shift>,
        [w, h]: [u32; 2],
    ) -> Result<[ChartPlace; 2], Box<dyn std::error::Error>> {
        let g = Geometry::new([w, h]);
        let (s, px) = (g.s, |v: f64| g.px(v));
        let font = |size: f64| ("sans-serif", size * s).into_font();
        let w = w as i32;
        let l = &g.layout;

        // Top left: what (and, drawn with the moving parts, when).
        root.draw(&Rectangle::new(
            [(l.title[0], l.title[1]), (l.title[2], l.title[3])],
            pal::PANEL.filled(),
        ))?;
        root.draw(&Text::new(
            self.title.clone(),
            (px(20.0), px(18.0)),
            font(24.0).color(&pal::TEXT),
        ))?;

        // Top right: the pressure legend.
        let bar_h = px(200.0);
        let (bx, by) = (w - px(92.0), px(46.0));
        root.draw(&Rectangle::new(
            [(l.legend[0], l.legend[1]), (l.legend[2], l.legend[3])],
            pal::PANEL.filled(),
        ))?;
        root.draw(&Text::new(
            self.pressure_map.legend_title(),
            (bx - px(4.0), px(16.0)),
            font(18.0).color(&pal::TEXT),
        ))?;
        let steps = 60;
        for k in 0..steps {
            let u0 = k as f64 / steps as f64;
            let u1 = (k + 1) as f64 / steps as f64;
            let c = pal::srgb(self.pressure_map.bar_srgb(1.0 - (u0 + u1) / 2.0));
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

        // Bottom: the strip (the caption above it moves).
        let st = l.strip;
        root.draw(&Rectangle::new(
            [(st[0], st[1]), (st[2], st[3])],
            pal::PANEL.filled(),
        ))?;
        let strip = root.clone().shrink(
            (st[0] + px(4.0), st[1] + px(4.0)),
            (
                (st[2] - st[0] - px(8.0)).max(2),
                (st[3] - st[1] - px(8.0)).max(2),
            ),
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
        Ok([
            self.chart(&halves[0], "z [mm]", z, pal::Z, s)?,
            self.chart(&halves[1], "p1 − p2 [MPa]", dp, pal::DP, s)?,
        ])
    }

    /// What changes from frame to frame: the time, the caption, the strip's cursors.
    fn draw_moving(
        &self,
        root: &DrawingArea<BitMapBackend, Shift>,
        [w, h]: [u32; 2],
        t: f64,
        charts: &[ChartPlace; 2],
    ) -> Result<(), Box<dyn std::error::Error>> {
        let g = Geometry::new([w, h]);
        let (s, px) = (g.s, |v: f64| g.px(v));
        let font = |size: f64| ("sans-serif", size * s).into_font();
        let w = w as i32;
        let head = format!(
            "t = {:.1} ms   ·   playback {}",
            units::MS.from_si(t),
            speed_label(self.time_scale)
        );
        root.draw(&Text::new(
            head,
            (px(20.0), px(48.0)),
            font(21.0).color(&pal::TEXT),
        ))?;
        if let Some((tc, text)) = self.caption_at(t) {
            let c = g.layout.caption;
            root.draw(&Rectangle::new(
                [(c[0], c[1]), (c[2], c[3])],
                pal::PANEL.filled(),
            ))?;
            let style = font(22.0).color(&pal::CAPTION);
            let line = fit(
                root,
                &format!("{:.1} ms: {text}", units::MS.from_si(*tc)),
                &style,
                (w - px(40.0)).max(1) as u32,
            );
            root.draw(&Text::new(line, (px(20.0), c[1] + px(8.0)), style))?;
        }
        // The cursor and a dot on each curve, through the very mapping the curve was drawn
        // with (a mapping rebuilt from the plotting area's pixels put the values' axis
        // upside down: plotters counts a chart's rows from the bottom); the dot sits on the
        // last sample at or before t (the strip is in time order).
        let tm = units::MS.from_si(t);
        let k = self
            .strip
            .partition_point(|p| units::MS.from_si(p.0) <= tm + 1e-9);
        let dot = k
            .checked_sub(1)
            .map(|k| self.strip[k])
            .map(|(_, z, dp)| [units::MM.from_si(z), units::MPA.from_si(dp)]);
        let names = [("z", "mm"), ("p1 − p2", "MPa")];
        for (i, (chart, colour)) in charts.iter().zip([pal::Z, pal::DP]).enumerate() {
            let area = root.apply_coord_spec(chart.coord.clone());
            area.draw(&PathElement::new(
                [(tm, chart.v.0), (tm, chart.v.1)],
                pal::CURSOR.stroke_width(px(1.5).max(1) as u32),
            ))?;
            if let Some(v) = dot {
                area.draw(&Circle::new((tm, v[i]), px(5.0) as u32, colour.filled()))?;
                // the value itself, in the pane's title row: the axis alone gives it to a
                // few millimetres at best
                let (name, unit) = names[i];
                root.draw(&Text::new(
                    format!("{name} = {} {unit}", two_decimals(v[i])),
                    chart.header,
                    font(19.0)
                        .color(&colour)
                        .pos(Pos::new(HPos::Right, VPos::Top)),
                ))?;
            }
        }
        Ok(())
    }

    /// One pane of the strip: the whole run's curve; returns where it lies.
    fn chart(
        &self,
        area: &DrawingArea<BitMapBackend, Shift>,
        label: &str,
        points: Vec<(f64, f64)>,
        colour: pal::Colour,
        s: f64,
    ) -> Result<ChartPlace, Box<dyn std::error::Error>> {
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
            .margin_right(px(28.0))
            .margin_top(px(4.0))
            .x_label_area_size(px(20.0))
            .y_label_area_size(px(56.0))
            .caption(label, ("sans-serif", 17.0 * s).into_font().color(&colour))
            .build_cartesian_2d(t_start..t_end, lo..hi)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(6)
            .y_labels(5)
            // the time's unit on its ticks rather than under them: the rows it frees go to
            // the curves, which then have room for five value ticks
            .x_label_formatter(&|t| format!("{} ms", tick_label(t)))
            .y_label_formatter(&tick_label)
            .axis_style(pal::DIM)
            .label_style(tick.clone())
            .axis_desc_style(tick)
            .draw()?;
        chart.draw_series(LineSeries::new(points, colour.stroke_width(px(2.0).max(1))))?;
        let (xs, _) = chart.plotting_area().get_pixel_range();
        Ok(ChartPlace {
            coord: chart.as_coord_spec().clone(),
            v: (lo, hi),
            header: (xs.end, area.get_pixel_range().1.start + px(4.0) as i32),
        })
    }
}

/// Where a chart of the strip lies: the chart's own mapping from (time [ms], value) to the
/// frame's pixels, which drew its curve, and the values' range it shows.
#[derive(Clone)]
struct ChartPlace {
    coord: Cartesian2d<RangedCoordf64, RangedCoordf64>,
    /// The value, in the chart's unit: bottom and top of the plotting area.
    v: (f64, f64),
    /// The top right of the pane's title row, where the value at the cursor is written.
    header: (i32, i32),
}

/// A value with two decimals, never "-0.00".
fn two_decimals(v: f64) -> String {
    let r = (v * 100.0).round() / 100.0;
    format!("{:.2}", if r == 0.0 { 0.0 } else { r })
}

/// A tick label: no decimals where the tick is whole ("40", not "40.0"), never "-0".
fn tick_label(v: &f64) -> String {
    let r = (v * 10.0).round() / 10.0;
    let r = if r == 0.0 { 0.0 } else { r };
    if r.fract() == 0.0 {
        format!("{r:.0}")
    } else {
        format!("{r:.1}")
    }
}

/// The overlay's sizes for a picture: one unit is 1 px at 720 px of height.
struct Geometry {
    s: f64,
    layout: FrameLayout,
}

impl Geometry {
    fn new([w, h]: [u32; 2]) -> Self {
        let s = h as f64 / 720.0;
        let px = |v: f64| (v * s).round() as i32;
        let (w, h) = (w as i32, h as i32);
        let strip_top = h - px(150.0) - px(10.0);
        let caption_top = strip_top - px(6.0) - px(38.0);
        Self {
            s,
            layout: FrameLayout {
                scene: [0, 0, w, caption_top - px(6.0)],
                title: [
                    px(10.0),
                    px(10.0),
                    px(10.0) + px(620.0).min(w - px(20.0)),
                    px(78.0),
                ],
                legend: [
                    w - px(92.0) - px(12.0),
                    px(10.0),
                    w - px(10.0),
                    px(46.0) + px(200.0) + px(14.0),
                ],
                caption: [px(10.0), caption_top, w - px(10.0), strip_top - px(6.0)],
                strip: [px(10.0), strip_top, w - px(10.0), h - px(10.0)],
            },
        }
    }

    fn px(&self, v: f64) -> i32 {
        (v * self.s).round() as i32
    }
}

/// Draws a clip's overlay frame after frame: the unchanging parts are drawn once per
/// picture size (over black and over white, which gives each pixel's colour and how much
/// of the picture shows through it) and laid over each frame; only the time, the caption
/// and the cursors are drawn anew.
pub struct Painter {
    overlay: Overlay,
    layer: Option<Layer>,
}

struct Layer {
    size: [u32; 2],
    /// The unchanging parts drawn over black: their colour, weighted by their cover.
    over_black: Vec<u8>,
    /// Over white minus over black: how much of the picture shows through (0..=255).
    through: Vec<u8>,
    charts: [ChartPlace; 2],
}

impl Layer {
    /// Draws `overlay`'s unchanging parts for pictures of `size`: once over black, once over
    /// white.
    fn draw(overlay: &Overlay, size: [u32; 2]) -> Result<Self, Box<dyn std::error::Error>> {
        let over = |fill: u8| -> Result<(Vec<u8>, [ChartPlace; 2]), Box<dyn std::error::Error>> {
            let mut buf = vec![fill; size[0] as usize * size[1] as usize * 3];
            let charts = {
                let root =
                    BitMapBackend::with_buffer(&mut buf, (size[0], size[1])).into_drawing_area();
                let charts = overlay.draw_static(&root, size)?;
                root.present()?;
                charts
            };
            Ok((buf, charts))
        };
        let (over_black, charts) = over(0)?;
        let (over_white, _) = over(255)?;
        let through = over_white
            .iter()
            .zip(&over_black)
            .map(|(w, b)| w.saturating_sub(*b))
            .collect();
        Ok(Self {
            size,
            over_black,
            through,
            charts,
        })
    }
}

impl Painter {
    /// Draws the overlay for time `t` over an RGB picture of `size` pixels.
    pub fn draw(&mut self, rgb: &mut [u8], size: [u32; 2], t: f64) -> Result<(), String> {
        let err = |e: Box<dyn std::error::Error>| format!("drawing the overlay: {e}");
        if rgb.len() != size[0] as usize * size[1] as usize * 3 {
            return Err("drawing the overlay: the picture's size is wrong".into());
        }
        hydropos_figures::plot::register_font();
        let layer = match &mut self.layer {
            Some(l) if l.size == size => l,
            slot => slot.insert(Layer::draw(&self.overlay, size).map_err(err)?),
        };
        // picture × how much shows through + the parts' own colour (alpha compositing)
        for ((p, &b), &k) in rgb.iter_mut().zip(&layer.over_black).zip(&layer.through) {
            if k != 255 {
                *p = (b as u32 + (*p as u32 * k as u32 + 127) / 255).min(255) as u8;
            }
        }
        let root = BitMapBackend::with_buffer(rgb, (size[0], size[1])).into_drawing_area();
        self.overlay
            .draw_moving(&root, size, t, &layer.charts)
            .map_err(err)?;
        root.present().map_err(|e| err(e.into()))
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
    fn values_and_ticks_read_plainly() {
        assert_eq!(two_decimals(-1.6437), "-1.64");
        assert_eq!(two_decimals(-0.001), "0.00", "never -0.00");
        assert_eq!(tick_label(&40.0), "40");
        assert_eq!(tick_label(&-0.0), "0");
        assert_eq!(tick_label(&2.5), "2.5");
    }

    #[test]
    fn the_band_lies_below_the_view_at_every_size() {
        for size in [[320, 180], [1280, 720], [1920, 1080], [1280, 800]] {
            let l = frame_layout(size);
            assert!(l.scene[3] > size[1] as i32 / 2, "{size:?}: {l:?}");
            assert!(
                l.caption[1] >= l.scene[3] && l.strip[1] >= l.caption[3],
                "{l:?}"
            );
            assert!(l.strip[3] <= size[1] as i32, "{l:?}");
        }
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

    #[test]
    fn the_painter_draws_what_the_whole_drawing_does() {
        let o = Overlay {
            title: "paper's move".into(),
            time_scale: 0.05,
            duration: 0.3,
            pressure_map: PressureMap::for_supply(0.0, 15e6),
            strip: (0..=300)
                .map(|k| {
                    let t = k as f64 * 1e-3;
                    (t, 0.04 * (1.0 - t / 0.3), 1e6 * (40.0 * t).sin())
                })
                .collect(),
            captions: vec![(0.0, "a caption".into()), (0.1, "another one".into())],
        };
        let size = [640u32, 360u32];
        // a picture with every level in it, so the compositing is checked everywhere
        let picture: Vec<u8> = (0..size[0] * size[1] * 3)
            .map(|i| ((i * 7) % 251) as u8)
            .collect();
        let mut painter = o.clone().painter();
        for t in [0.05, 0.15, 0.25] {
            let mut whole = picture.clone();
            o.draw(&mut whole, size, t).unwrap();
            let mut layered = picture.clone();
            painter.draw(&mut layered, size, t).unwrap();
            let worst = whole
                .iter()
                .zip(&layered)
                .map(|(a, b)| (*a as i32 - *b as i32).abs())
                .max()
                .unwrap_or(0);
            assert!(worst <= 2, "t = {t}: a channel differs by {worst}");
            assert_ne!(whole, picture, "the overlay draws something");
        }
    }
}

//! The pole map: every eigenvalue in the complex plane, on symmetric log axes, so that the
//! positioning loop at a few 1/s and the conduits' real modes at 10⁷ 1/s are both read off
//! one picture (a linear plane would put every slow mode on the origin).
//!
//! x = symlog(Re λ) \[1/s\], y = symlog(f) \[Hz\] with symlog(v) = sign(v)·log10(1 + |v|):
//! near zero it is linear, beyond ten it counts decades.

use eframe::egui;
use egui_plot::{AxisHints, GridMark, Line, MarkerShape, Plot, PlotPoints, Points, VLine};

use super::locus::Overlay;

use hydropos_core::analysis::modes::{naming, Mode};
use hydropos_palette::ui as colors;

pub use hydropos_core::analysis::modes::{symlog, unsymlog};

/// A decade's value as a tick label: 0, 10, 100, 1k, 10k, 1e5 … with the sign as "−".
pub fn decade_label(v: f64) -> String {
    let a = v.abs();
    let body = if a < 0.5 {
        return "0".into();
    } else if a < 999.5 {
        format!("{a:.0}")
    } else if a < 99_999.5 {
        format!("{:.0}k", a / 1e3)
    } else {
        format!("1e{:.0}", a.log10())
    };
    if v < 0.0 {
        format!("−{body}")
    } else {
        body
    }
}

/// Grid marks at 0 and ±10^k on a symlog axis, every decade labelled (the labels thin out
/// by themselves where the axis is short).
fn decade_marks(input: egui_plot::GridInput) -> Vec<GridMark> {
    let (a, b) = (
        input.bounds.0.min(input.bounds.1),
        input.bounds.0.max(input.bounds.1),
    );
    let mut marks = vec![];
    // the even decades carry the labels where the axis is short (egui_plot labels the
    // marks of the larger step first)
    for k in 0..=9 {
        for sign in [-1.0, 1.0] {
            let u = symlog(sign * 10f64.powi(k));
            if u >= a && u <= b {
                marks.push(GridMark {
                    value: u,
                    step_size: if k % 2 == 0 { 2.0 } else { 1.0 },
                });
            }
        }
    }
    if a <= 0.0 && b >= 0.0 {
        marks.push(GridMark {
            value: 0.0,
            step_size: 2.0,
        });
    }
    marks
}

/// A pinned run's poles at the time shown: its legend, its colour and its modes.
pub struct PinPoles<'a> {
    pub label: String,
    pub color: egui::Color32,
    pub modes: &'a [Mode],
}

/// Draws the pole map of `modes`; the animated mode (an index) ringed; a root locus's paths
/// and its poles at the slider's value under them; the pinned runs' poles as diamonds.
pub fn pole_map(
    ui: &mut egui::Ui,
    modes: &[Mode],
    animated: Option<usize>,
    locus: &Overlay,
    pins: &[PinPoles],
) {
    let plot = Plot::new("pole_map")
        .height(190.0)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .allow_boxed_zoom(false)
        .show_x(false)
        .show_y(false)
        .include_x(symlog(-1e7))
        .include_x(symlog(10.0))
        .include_y(0.0)
        .include_y(symlog(3e3))
        .x_grid_spacer(Box::new(decade_marks))
        .y_grid_spacer(Box::new(decade_marks))
        .legend(
            egui_plot::Legend::default()
                .position(egui_plot::Corner::LeftTop)
                .background_alpha(0.0),
        )
        .custom_x_axes(vec![AxisHints::new_x()
            .formatter(|m, _| decade_label(unsymlog(m.value)))
            .label("Re λ [1/s]  (decays ← | → grows)")])
        .custom_y_axes(vec![AxisHints::new_y()
            .formatter(|m, _| decade_label(unsymlog(m.value)))
            .label("f = Im λ / 2π [Hz]")
            .min_thickness(44.0)]);
    super::unfilled::show(plot, ui, |pui| {
        pui.vline(VLine::new("", 0.0).color(colors::BAND).width(1.0));
        for path in &locus.paths {
            pui.line(
                Line::new("", PlotPoints::from(path.clone()))
                    .color(colors::LOCUS_PATH)
                    .width(1.5),
            );
        }
        if !locus.at.is_empty() {
            pui.points(
                Points::new("at the slider's value", PlotPoints::from(locus.at.clone()))
                    .radius(7.0)
                    .filled(false)
                    .shape(MarkerShape::Circle)
                    .color(colors::LOCUS_AT),
            );
        }
        for (fam, name) in naming::FAMILIES.iter().enumerate() {
            let pts: Vec<[f64; 2]> = modes
                .iter()
                .filter(|m| m.dominant().map_or(1, naming::family) == fam)
                .map(|m| [symlog(m.re), symlog(m.freq_hz)])
                .collect();
            if pts.is_empty() {
                continue;
            }
            pui.points(
                Points::new(*name, PlotPoints::from(pts))
                    .radius(5.0)
                    .shape(MarkerShape::Cross)
                    .color(colors::MODE_FAMILIES[fam]),
            );
        }
        for p in pins {
            let pts: Vec<[f64; 2]> = p
                .modes
                .iter()
                .map(|m| [symlog(m.re), symlog(m.freq_hz)])
                .collect();
            pui.points(
                Points::new(p.label.as_str(), PlotPoints::from(pts))
                    .radius(6.0)
                    .filled(false)
                    .shape(MarkerShape::Diamond)
                    .color(p.color),
            );
        }
        if let Some(m) = animated.and_then(|i| modes.get(i)) {
            pui.points(
                Points::new(
                    "animated",
                    PlotPoints::from(vec![[symlog(m.re), symlog(m.freq_hz)]]),
                )
                .radius(9.0)
                .filled(false)
                .shape(MarkerShape::Circle)
                .color(colors::MODE_ANIMATED),
            );
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symlog_is_linear_near_zero_counts_decades_and_inverts() {
        for v in [-1e7, -1234.5, -3.0, 0.0, 0.2, 9.0, 1.7e3] {
            assert!(
                (unsymlog(symlog(v)) - v).abs() <= 1e-9 * v.abs().max(1.0),
                "{v}"
            );
        }
        assert!((symlog(999.0) - 3.0).abs() < 1e-12);
        assert_eq!(decade_label(-1e4), "−10k");
        assert_eq!(decade_label(1e6), "1e6");
        assert_eq!(decade_label(100.0), "100");
        assert_eq!(decade_label(0.0), "0");
    }
}

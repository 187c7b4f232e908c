//! The spectrum view of the Modes panel (issue 22): the amplitude spectrum of a plotted
//! signal over the plots' time range (`analysis::spectrum`, as `hydropos spectrum`: resampled
//! evenly, detrended, Hann window), on a log-frequency axis, with the model's oscillating
//! modes at the time shown marked, so "the 1.6 kHz peak is chamber 2's mode" is read off.

use eframe::egui;
use egui_plot::{AxisHints, Line, Plot, PlotPoints, VLine};

use super::mode_colour;
use crate::history::{History, Series, HISTORY_DT};
use hydropos_core::analysis::modes::Mode;
use hydropos_core::analysis::spectrum::{
    amplitude_spectrum, peaks, resample, Spectrum, Window, MIN_SAMPLES,
};
use hydropos_core::units::fixed;
use hydropos_palette::ui as colors;

/// The spectrum section's choice and what was found for it.
pub struct SpectrumView {
    pub series: Series,
    found: Option<Found>,
    /// The spectrum last handed to the recording ([`Self::to_record`]).
    recorded: Option<SpectrumKey>,
}

impl Default for SpectrumView {
    fn default() -> Self {
        Self {
            series: Series::Dp,
            found: None,
            recorded: None,
        }
    }
}

/// What a spectrum was found for: the signal, its range \[s, as bits\], the samples held.
type SpectrumKey = (Series, u64, u64, usize);

/// A spectrum as the view draws it.
pub struct Found {
    key: SpectrumKey,
    /// The range \[s\].
    t0: f64,
    t1: f64,
    /// The spectrum: frequencies \[Hz\] and amplitudes \[display unit\].
    spectrum: Spectrum,
    /// The largest peaks (f \[Hz\], amplitude \[display unit\]).
    pub peaks: Vec<(f64, f64)>,
    /// The samples in the range.
    pub samples: usize,
}

impl SpectrumView {
    /// The section: the signal's choice, the spectrum over [t0, t1] \[s\] of `history`, the
    /// oscillating `modes` marked.
    pub fn ui(&mut self, ui: &mut egui::Ui, history: &History, t0: f64, t1: f64, modes: &[Mode]) {
        ui.horizontal_wrapped(|ui| {
            let l = ui.label("Spectrum of");
            egui::ComboBox::from_id_salt("spectrum_series")
                .selected_text(self.series.title())
                .show_ui(ui, |ui| {
                    for s in Series::ALL {
                        ui.selectable_value(&mut self.series, s, s.title());
                    }
                })
                .response
                .labelled_by(l.id);
            ui.label(format!(
                "over the plots' range, {} … {} ms",
                fixed(t0 * 1e3, 1),
                fixed(t1 * 1e3, 1)
            ));
        });
        let key = (self.series, t0.to_bits(), t1.to_bits(), history.len());
        if self.found.as_ref().is_none_or(|f| f.key != key) {
            self.found = Some(Self::of(history, self.series, t0, t1));
        }
        let Some(f) = &self.found else { return };
        if f.samples < MIN_SAMPLES {
            ui.label(format!(
                "{} samples in the range: a spectrum needs at least {MIN_SAMPLES} (play on or widen the plots' range)",
                f.samples
            ));
            return;
        }
        let unit = self.series.signal().display.symbol;
        let plot = Plot::new("modes_spectrum")
            .height(130.0)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .include_y(0.0)
            .x_grid_spacer(Box::new(log_marks))
            .custom_x_axes(vec![AxisHints::new_x()
                .formatter(|m, _| super::pole_map::decade_label(10f64.powf(m.value)))
                .label("f [Hz] (log)")])
            .custom_y_axes(vec![AxisHints::new_y()
                .label(format!("amplitude [{unit}]"))
                .min_thickness(44.0)]);
        super::unfilled::show(plot, ui, |pui| {
            for m in modes.iter().filter(|m| m.freq_hz > 0.0) {
                pui.vline(
                    VLine::new("", m.freq_hz.log10())
                        .color(mode_colour(m))
                        .style(egui_plot::LineStyle::dashed_dense())
                        .width(1.5),
                );
            }
            // on the log-frequency axis: (log10 f, amplitude), the f = 0 bin left out
            let points: Vec<[f64; 2]> = f
                .spectrum
                .freq_hz
                .iter()
                .zip(&f.spectrum.amplitude)
                .filter(|(fr, _)| **fr > 0.0)
                .map(|(fr, a)| [fr.log10(), *a])
                .collect();
            pui.line(
                Line::new("", PlotPoints::from(points))
                    .color(colors::CURVE_DARK)
                    .width(1.5),
            );
        });
        let text: Vec<String> = f
            .peaks
            .iter()
            .map(|(fr, a)| {
                format!(
                    "{} ({} {unit})",
                    super::animation::fmt_hz(*fr),
                    fixed(*a, 3)
                )
            })
            .collect();
        ui.label(format!(
            "peaks: {}; dashed: the modes at the time shown",
            if text.is_empty() {
                "none".into()
            } else {
                text.join(", ")
            }
        ));
    }

    /// The spectrum of `series` of `history` over [t0, t1] \[s\].
    pub fn of(history: &History, series: Series, t0: f64, t1: f64) -> Found {
        let key = (series, t0.to_bits(), t1.to_bits(), history.len());
        let y_si = resample(&history.t, history.values(series), t0, t1, HISTORY_DT);
        let samples = y_si.len();
        let y: Vec<f64> = y_si.iter().map(|v| series.display(*v)).collect();
        let s = amplitude_spectrum(&y, HISTORY_DT, Window::Hann);
        let peaks = peaks(&s, 3)
            .iter()
            .map(|p| (p.freq_hz, p.amplitude))
            .collect();
        Found {
            key,
            t0,
            t1,
            spectrum: s,
            peaks,
            samples,
        }
    }

    /// The spectrum shown, once, for the recording: a spectrum the user stopped on (the
    /// caller asks only while paused), not every one of a playing run's frames.
    pub fn to_record(&mut self) -> Option<hydropos_record::SpectrumShown> {
        let f = self.found.as_ref().filter(|f| f.samples >= MIN_SAMPLES)?;
        if self.recorded == Some(f.key) {
            return None;
        }
        self.recorded = Some(f.key);
        let signal = self.series.signal();
        Some(hydropos_record::SpectrumShown {
            signal: signal.name,
            label: self.series.title(),
            t0: f.t0,
            t1: f.t1,
            freq_hz: f.spectrum.freq_hz.clone(),
            amplitude: f.spectrum.amplitude.clone(),
            peaks: f.peaks.clone(),
        })
    }
}

/// Marks at 1, 2 and 5 of each decade on a log10 axis, the decades labelled first.
fn log_marks(input: egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    let (a, b) = (
        input.bounds.0.min(input.bounds.1),
        input.bounds.0.max(input.bounds.1),
    );
    let mut marks = Vec::new();
    for k in (a.floor() as i32 - 1).clamp(-3, 8)..=(b.ceil() as i32).clamp(-3, 8) {
        for (d, step) in [(1.0, 1.0), (2.0, 0.3), (5.0, 0.3)] {
            let x = k as f64 + f64::log10(d);
            if x >= a && x <= b {
                marks.push(egui_plot::GridMark {
                    value: x,
                    step_size: step,
                });
            }
        }
    }
    marks
}

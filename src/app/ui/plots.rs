//! The plot panes along the bottom: linked time axes, the move's markers on the z plot, and
//! the Save PNG button (P), which asks the core for the figure of the range shown.

use eframe::egui;
use egui_plot::{HLine, Line, Plot, PlotPoints, VLine};

use super::plot_overlays::Overlay;
use super::{HydroUi, PlotRange};
use crate::app::core::Command;
use crate::app::history::Series;
use crate::palette::ui as colors;
use crate::units;

impl HydroUi {
    pub(super) fn plots_ui(&mut self, ui: &mut egui::Ui) {
        let mut save = std::mem::take(&mut self.save_plots_requested);
        ui.horizontal(|ui| {
            ui.label("Time axis:");
            ui.selectable_value(&mut self.range, PlotRange::Follow, "follow");
            ui.selectable_value(&mut self.range, PlotRange::Full, "full history");
            ui.selectable_value(&mut self.range, PlotRange::Free, "free (zoom/drag)");
            if self.range == PlotRange::Follow {
                ui.add(
                    egui::DragValue::new(&mut self.follow_window_s)
                        .range(0.01..=100.0)
                        .speed(0.01)
                        .suffix(" s window"),
                );
            }
            ui.label(format!("{} samples", self.core.history.len()));
            if ui
                .button("Save PNG")
                .on_hover_text("the five plots over the time range shown, as one PNG figure in the recordings folder")
                .clicked()
            {
                save = true;
            }
        });
        let now = self.core.time();
        let (t0, t1) = match self.range {
            PlotRange::Follow => {
                let t0 = (now - self.follow_window_s).max(0.0);
                (t0, now.max(t0 + 1e-3))
            }
            PlotRange::Full | PlotRange::Free => (0.0, now.max(1e-3)),
        };
        let latest = self.core.latest_factors();
        let link = egui::Id::unique("time axis");
        let n = Series::ALL.len() as f32;
        let h = ((ui.available_height() - 8.0 * n) / n).max(40.0);
        let width_px = ui.available_width().max(50.0) as usize;
        // The time range the plots show (the free view's comes from the plots themselves).
        let mut shown = (t0, t1);
        // instrument: cursor, event ticks, pins (ui/plot_overlays.rs)
        let overlay = self.overlay();
        let mut clicked = None;
        for s in Series::ALL {
            let mut plot = Plot::new(s.title())
                .height(h)
                .link_axis(link, [true, false])
                .link_cursor(link, [true, false])
                .legend(egui_plot::Legend::default())
                .allow_scroll(false)
                .auto_bounds([false, true]);
            for y in s.min_y_span() {
                plot = plot.include_y(y);
            }
            if s != Series::Pa {
                plot = plot.show_axes([false, true]);
            }
            let range = self.range;
            let (vis0, vis1) = (t0, t1);
            let history = &self.core.history;
            let shown = &mut shown;
            let overlay = &overlay;
            let res = plot.show(ui, |pui| {
                let (a, b) = if range == PlotRange::Free {
                    let r = pui.plot_bounds().range_x();
                    (*r.start(), *r.end())
                } else {
                    pui.set_plot_bounds_x(vis0..=vis1);
                    (vis0, vis1)
                };
                *shown = (a, b);
                let pts = history.decimated(s, a, b, width_px);
                pui.line(Line::new(s.title(), PlotPoints::from(pts)).width(1.5));
                if s == Series::Z {
                    if let Some((m, _)) = latest {
                        let zt = units::MM.from_si(m.z_target);
                        let travel = units::MM.from_si((m.z_end - m.z_start).abs());
                        let band = 0.02 * travel;
                        let zf = units::MM.from_si(m.z_end);
                        pui.hline(HLine::new("target", zt).color(colors::TARGET));
                        pui.hline(HLine::new("2 % band", zf + band).color(colors::BAND));
                        pui.hline(HLine::new("2 % band", zf - band).color(colors::BAND));
                        let f = m.factors;
                        if f.time_constant_ms.is_finite() {
                            pui.vline(
                                VLine::new("T", m.t_start + units::MS.to_si(f.time_constant_ms))
                                    .color(colors::TIME_CONSTANT),
                            );
                        }
                        if f.setting_time_ms > 0.0 {
                            pui.vline(
                                VLine::new("t_p", m.t_start + units::MS.to_si(f.setting_time_ms))
                                    .color(colors::SETTING_TIME),
                            );
                        }
                        if f.overshoot_pct > 0.0 {
                            let dir = (m.z_target - m.z_start).signum();
                            let peak = zf + dir * f.overshoot_pct * 1e-2 * travel;
                            pui.hline(HLine::new("overshoot", peak).color(colors::OVERSHOOT));
                        }
                    }
                }
                overlay.draw(pui, s, a, b, width_px)
            });
            Overlay::after(&res.inner, &res.response);
            clicked = clicked.or(res.inner.clicked);
        }
        drop(overlay);
        self.overlay_clicked(clicked);
        if save {
            self.push(Command::SavePlots {
                t0: shown.0,
                t1: shown.1,
            });
        }
    }
}

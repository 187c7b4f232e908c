//! The panel's plots on the panel's own colour, framed by a hairline. egui_plot's filled
//! background would repaint most of the panel's plots every frame, and a software rasteriser
//! (llvmpipe, the renderer of a machine without a GPU) pays for every pixel filled: the
//! panel's backgrounds and the table's stripes were half of what it cost a frame there
//! (issue 22's frame-time goal; docs/speed.md).

use eframe::egui;
use egui_plot::{Plot, PlotResponse, PlotUi};

/// Shows `plot` without its filled background, its plot area framed by a hairline.
pub fn show<'a, R>(
    plot: Plot<'a>,
    ui: &mut egui::Ui,
    build: impl FnOnce(&mut PlotUi<'a>) -> R + 'a,
) -> PlotResponse<R> {
    let resp = plot.show_background(false).show(ui, build);
    ui.painter().rect_stroke(
        *resp.transform.frame(),
        2.0,
        ui.visuals().widgets.noninteractive.bg_stroke,
        egui::StrokeKind::Inside,
    );
    resp
}

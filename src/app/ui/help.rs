//! The help overlay (F1): every shortcut.

use eframe::egui::{self, RichText};

/// Every shortcut, as shown by F1.
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space", "play / pause"),
    ("→", "step one frame (pauses)"),
    ("↑", "step 1 ms of simulated time (pauses)"),
    ("1 – 4", "choose a target: sleeve detent and its valve"),
    ("V", "reverse valves I and II"),
    ("R", "reset to the steady state at the active target"),
    ("− / +", "slower / faster on the time ladder"),
    (
        "P",
        "save the plots as a PNG figure (in the recordings folder)",
    ),
    ("F1", "this help"),
    // The labelled cutaway (issue 11).
    (
        "L",
        "labels on the cutaway: parts, targets 1–4, valve badges, z − z_target gauge",
    ),
    ("mouse drag", "orbit the camera"),
    ("right or middle drag", "pan"),
    ("wheel", "zoom"),
    ("double-click", "reset the camera to its preset"),
];

pub(super) fn help_ui(ui: &mut egui::Ui) {
    egui::Grid::new("shortcuts").striped(true).show(ui, |ui| {
        for (k, what) in SHORTCUTS {
            ui.label(RichText::new(*k).strong());
            ui.label(*what);
            ui.end_row();
        }
    });
    ui.separator();
    ui.label("Speed: the simulation advances by the frame's wall time × the time scale; when it cannot keep up, the real-time factor turns orange.");
}

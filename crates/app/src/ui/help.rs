//! The help overlay (F1): every shortcut.

use eframe::egui::{self, RichText};

/// Every shortcut, as shown by F1.
pub const SHORTCUTS: &[(&str, &str)] = &[
    ("Space", "play / pause"),
    (
        "→",
        "playing: step one frame (pauses); paused: one sample forward",
    ),
    ("←", "one sample back in the history (pauses)"),
    ("Home / End", "the first sample / back to the present"),
    (
        "C",
        "continue from here: discard the history after the cursor and run on from it",
    ),
    (
        "E",
        "the list of the model's events (click one: show that instant)",
    ),
    (
        "K",
        "pin the run so far as a reference (dashed in every pane)",
    ),
    (
        "click a plot / drag the timeline",
        "show that instant exactly (pauses)",
    ),
    ("↑", "step 1 ms of simulated time (pauses)"),
    ("1 – 4", "choose a target: sleeve detent and its valve"),
    ("V", "reverse valves I and II"),
    ("R", "reset to the steady state at the active target"),
    ("− / +", "slower / faster on the time ladder"),
    (
        "Ctrl + / Ctrl −",
        "bigger / smaller interface (the time ladder stays as it is)",
    ),
    (
        "P",
        "save the plots as a PNG figure (in the recordings folder)",
    ),
    (
        "M",
        "over a plot: maximise that pane; again: restore every pane",
    ),
    ("F1", "this help"),
    // Presentation mode (issue 11).
    (
        "F11",
        "presentation mode: full screen, large type, the cutaway beside z and p1 − p2, the caption line",
    ),
    ("Esc", "leave presentation mode"),
    (
        "B",
        "the bond graph panel: live efforts and flows; hover: equation and values; click a bond: plot it (probe)",
    ),
    // The labelled cutaway (issue 11).
    (
        "L",
        "labels on the cutaway: parts, targets 1–4, valve badges, z − z_target gauge",
    ),
    // The Modes panel (issue 22).
    (
        "O",
        "the Modes panel: the linearised modes at the time shown (pole map, table, the modes along the run); ▶ animates a mode in the cutaway",
    ),
    // The Study panel (issue 12).
    (
        "S",
        "the Study panel: a quality factor against a parameter, run in the background (click a point: pin its run)",
    ),
    ("3D view: drag", "orbit the camera"),
    ("3D view: right or middle drag", "pan"),
    ("3D view: wheel", "zoom"),
    ("3D view: double-click", "reset the camera to its preset"),
    (
        "plots: point",
        "the time and every pane's value at the cursor",
    ),
    ("plots: wheel", "zoom the time axis around the pointer"),
    ("plots: Shift + wheel", "zoom the pane's values"),
    ("plots: drag", "pan"),
    ("plots: right drag", "zoom to the box drawn"),
    ("plots: drag an axis", "zoom that axis alone"),
    (
        "plots: double-click",
        "reset the zoom (back to follow or full history)",
    ),
    ("plots: right-click", "maximise or hide the pane"),
];

/// The help overlay (F1) while `show` holds; its close button clears it. Never taller than
/// the window: the list scrolls where the window is short (1280×800, presentation type).
pub(super) fn help_window(ctx: &egui::Context, show: &mut bool) {
    if !*show {
        return;
    }
    let mut open = true;
    let room = (ctx.content_rect().height() - 60.0).max(120.0);
    egui::Window::new("Help — keyboard shortcuts (F1)")
        .open(&mut open)
        .collapsible(false)
        .default_height(room)
        .max_height(room)
        .show(ctx, |ui| {
            egui::ScrollArea::vertical()
                .max_height(room)
                .show(ui, help_ui);
        });
    *show = open;
}

fn help_ui(ui: &mut egui::Ui) {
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

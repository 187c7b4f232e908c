//! The keyboard shortcuts (listed for the user in [`super::help::SHORTCUTS`]).

use eframe::egui::{self, Key};

use super::HydroUi;
use crate::core::{Command, TIME_SCALES};
use hydropos_core::model::geometry::Target;
use hydropos_core::sim::ControlChange;

impl HydroUi {
    pub(super) fn keys(&mut self, ui: &egui::Ui) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        // With Ctrl (or Cmd, Alt) held a key belongs to egui (Ctrl+plus/minus zoom the
        // interface) or to the system: none of these shortcuts reacts to it. What counts is
        // the key event's own modifiers, not the frame's: the frame's are the state after
        // all its events, and a quick Ctrl+− within one slow frame (80 ms at 12 frames/s)
        // ends with Ctrl up, while egui zooms only at the end of the pass, after this has
        // seen the key (it stepped the time ladder so).
        let pressed = |k: Key| {
            ui.input(|i| {
                i.events.iter().any(|e| {
                    matches!(e, egui::Event::Key { key, pressed: true, modifiers, .. }
                        if *key == k
                            && !(modifiers.command
                                || modifiers.ctrl
                                || modifiers.mac_cmd
                                || modifiers.alt))
                })
            })
        };
        if pressed(Key::Space) {
            self.push(Command::TogglePlay);
        }
        // instrument: while paused ← / → step one sample through the history
        if pressed(Key::ArrowRight) {
            if self.core.playback.playing {
                self.push(Command::StepFrame);
            } else {
                self.push(Command::CursorStep(1));
            }
        }
        if pressed(Key::ArrowLeft) {
            self.push(Command::CursorStep(-1));
        }
        if pressed(Key::Home) {
            self.push(Command::CursorHome);
        }
        if pressed(Key::End) {
            self.push(Command::CursorEnd);
        }
        if pressed(Key::C) {
            self.push(Command::ContinueFromHere);
        }
        if pressed(Key::E) {
            self.show_events = !self.show_events;
        }
        if pressed(Key::B) {
            self.bondgraph.open = !self.bondgraph.open;
        }
        if pressed(Key::O) {
            self.modes.open = !self.modes.open;
        }
        if pressed(Key::S) {
            self.toggle_study();
        }
        if pressed(Key::K) {
            self.push(Command::PinRun);
        }
        if pressed(Key::ArrowUp) {
            self.push(Command::StepMs);
        }
        for (k, t) in [
            (Key::Num1, Target::T1),
            (Key::Num2, Target::T2),
            (Key::Num3, Target::T3),
            (Key::Num4, Target::T4),
        ] {
            if pressed(k) {
                self.push(Command::Control(ControlChange::Target(t)));
                self.sleeve_slider = t.detent_deg();
            }
        }
        if pressed(Key::V) {
            self.push(Command::Control(ControlChange::ReverseValves));
        }
        if pressed(Key::R) {
            let t = self.core.target().unwrap_or(self.toolbar.reset_target);
            self.push(Command::Reset(t));
        }
        if pressed(Key::Minus) {
            let i = (self.core.playback.scale_index + 1).min(TIME_SCALES.len() - 1);
            self.push(Command::SetTimeScale(i));
        }
        if pressed(Key::Plus) || pressed(Key::Equals) {
            self.push(Command::SetTimeScale(
                self.core.playback.scale_index.saturating_sub(1),
            ));
        }
        if pressed(Key::F1) {
            self.show_help = !self.show_help;
        }
        if pressed(Key::F11) {
            let on = !self.present.on;
            self.set_presenting(ui.ctx(), on);
        }
        if pressed(Key::Escape) && self.present.on {
            self.set_presenting(ui.ctx(), false);
        }
        if pressed(Key::P) {
            self.save_plots_requested = true;
        }
        if pressed(Key::M) {
            match (self.plots.hover, self.maximised) {
                (Some(h), _) => self.toggle_maximised(h.pane),
                (None, Some(_)) => self.maximised = None,
                (None, None) => {}
            }
        }
    }
}

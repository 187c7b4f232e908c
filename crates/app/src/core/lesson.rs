//! The lesson's hooks in the frame: captions at the time shown, pauses met by the playback,
//! a resume past a pause (the lesson itself, its cues and state, is `crate::lesson`).

use hydropos_core::run::captions::{caption_at, Caption};

use super::{AppCore, Notice};

impl AppCore {
    /// The caption line at the time shown: the latest caption at or before it.
    pub fn caption(&self) -> Option<Caption> {
        caption_at(
            &self.run.log.events,
            self.lesson.active(),
            self.params(),
            self.shown_time(),
        )
    }

    /// Once per frame, after the commands: notes a resume (Space plays on past a pause at
    /// the time shown) and whether the run still follows the scenario.
    pub(super) fn lesson_tick(&mut self) {
        let shown = self.shown_time();
        let l = &mut self.lesson;
        if self.playback.playing && !l.was_playing {
            l.passed = Some(shown);
        }
        l.was_playing = self.playback.playing;
        if self.run.runner.scenario().is_some() {
            l.released_at = None;
        } else if l.released_at.is_none() {
            l.released_at = Some(self.run.runner.time());
        }
    }

    /// The goal of this frame's playback from `from` [s], cut at the lesson's next pause
    /// (returned beside it) when the frame would pass it.
    pub(super) fn lesson_goal(&self, from: f64, goal: f64) -> (f64, Option<f64>) {
        match self.lesson.pause_in(from, goal) {
            Some(t) => (t, Some(t)),
            None => (goal, None),
        }
    }

    /// After the frame's playback reached `reached` [s]: at the pause's time it stops.
    pub(super) fn lesson_reached(&mut self, pause: Option<f64>, reached: f64) {
        let Some(t) = pause else { return };
        if reached + 1e-12 < t {
            return; // the frame's compute ran out before it: the next frame goes on to it
        }
        self.playback.playing = false;
        self.lesson.passed = Some(t);
        self.lesson.was_playing = false;
        self.notice = Some(Notice {
            text: format!("the lesson pauses at t = {t:.4} s: press Space to go on"),
            error: false,
        });
    }

    /// The time of the pause the playback stands at, if it was stopped by one and has not
    /// moved since.
    pub fn lesson_paused_at(&self) -> Option<f64> {
        let t = self.lesson.passed?;
        let here = (self.shown_time() - t).abs() <= 1e-12 * t.abs().max(1.0);
        (!self.playback.playing && here && self.lesson.active().iter().any(|c| c.pause && c.t == t))
            .then_some(t)
    }
}

//! The cursor in the history: showing a past instant exactly (re-served from the checkpoint
//! before it), stepping through the samples, and branching from it.

use super::command::HISTORY_DT;
use super::AppCore;

impl AppCore {
    /// Shows the exact state at the history's sample nearest `t` (the present clears the
    /// cursor).
    pub(super) fn set_cursor(&mut self, t: f64) {
        if !t.is_finite() {
            return;
        }
        let h = &self.run.history;
        let Some(i) = h.nearest(t) else {
            return;
        };
        if i + 1 >= h.len() {
            self.playback.cursor = None;
            return;
        }
        let ts = h.t[i];
        self.cursor_to(ts);
    }

    /// The cursor to `t` exactly (at or past the present: the cursor is cleared).
    pub(super) fn cursor_to(&mut self, t: f64) {
        if t >= self.time() {
            self.playback.cursor = None;
            return;
        }
        let timeline = &self.run.timeline;
        let r = match self.playback.cursor.as_mut() {
            Some(c) => timeline.advance_cursor(c, t),
            None => timeline.cursor_at(t).map(|c| {
                self.playback.cursor = c;
            }),
        };
        if let Err(e) = r {
            self.playback.cursor = None;
            self.say(format!("cannot show t = {t:.4} s: {e}"), true);
        }
    }

    /// The cursor to the first sample.
    pub(super) fn cursor_home(&mut self) {
        if let Some(&t) = self.run.history.t.first() {
            self.playback.playing = false;
            self.set_cursor(t);
            if self.playback.cursor.is_none() {
                self.say("the history holds only the present", false);
            }
        }
    }

    /// `n` samples back (negative) or forward from the time shown.
    pub(super) fn step_cursor(&mut self, n: i64) {
        self.playback.playing = false;
        let len = self.run.history.len();
        if len == 0 || n == 0 {
            return;
        }
        let shown = self.shown_time();
        let i = match self.playback.cursor {
            Some(_) => self.run.history.nearest(shown).unwrap_or(len - 1),
            None => len - 1,
        };
        if self.playback.cursor.is_none() && n > 0 {
            // forward from the present: the simulation runs on by that many samples
            let goal = self.time() + n as f64 * HISTORY_DT;
            self.advance(goal, None);
            return;
        }
        let j = (i as i64 + n).clamp(0, len as i64 - 1) as usize;
        if j + 1 >= len {
            self.playback.cursor = None;
        } else {
            let t = self.run.history.t[j];
            self.cursor_to(t);
        }
    }

    /// Discards the history after the cursor and makes the run go on from there (a branch,
    /// [`super::run::Run::branch_at`]), paused.
    pub(super) fn continue_from_here(&mut self) {
        let Some(c) = self.playback.cursor.take() else {
            self.say("already at the present: nothing to discard", false);
            return;
        };
        let t = c.time();
        let discarded_to = self.time();
        match self.run.branch_at(t, &mut self.outputs) {
            Ok(true) => {}
            Ok(false) => return,
            Err(e) => {
                self.say(format!("cannot continue from t = {t:.4} s: {e}"), true);
                return;
            }
        }
        self.playback.playing = false;
        self.say(
            format!(
                "continuing from t = {t:.4} s: the history after it (to {discarded_to:.4} s) was discarded; change the controls and press Play"
            ),
            false,
        );
    }
}

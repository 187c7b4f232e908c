//! How the run is watched: playing or paused, the time ladder, the cursor in the history, and
//! whether the simulation keeps up. It owns no run; the core moves it.

use std::time::Duration;

use super::command::{scale_label, DEFAULT_SCALE_INDEX, MAX_FRAME_DT, TIME_SCALES};
use crate::timeline::Cursor;

/// Measures the achieved real-time factor (simulated / wall seconds), the frame rate and
/// whether the simulation fell behind, over about half a second.
#[derive(Debug, Clone, Default)]
struct RtfMeter {
    sim: f64,
    wall: f64,
    frames: u32,
    behind: bool,
    value: Option<Measured>,
}

/// One half second's measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Simulated over wall-clock seconds.
    pub factor: f64,
    /// Frames a second.
    pub fps: f64,
    /// A frame ran out of its compute budget (the simulation, not the frame rate, held the
    /// playback back).
    pub behind: bool,
}

impl RtfMeter {
    fn add(&mut self, sim: f64, wall: f64, behind: bool) {
        self.sim += sim;
        self.wall += wall;
        self.frames += 1;
        self.behind |= behind;
        if self.wall >= 0.5 {
            self.value = Some(Measured {
                factor: self.sim / self.wall,
                fps: f64::from(self.frames) / self.wall,
                behind: self.behind,
            });
            *self = Self {
                value: self.value,
                ..Self::default()
            };
        }
    }
}

/// The playback of the run.
#[derive(Debug, Clone)]
pub struct Playback {
    pub playing: bool,
    /// The rung of [`TIME_SCALES`] played at.
    pub scale_index: usize,
    /// The past instant shown instead of the present (paused, or replaying the history).
    pub cursor: Option<Cursor>,
    rtf: RtfMeter,
    /// The simulation could not keep up with the requested time scale in the last frame.
    pub lagging: bool,
    /// Compute budget of one frame's simulation.
    pub budget: Duration,
    /// The simulated time of the last frame (one "step a frame") \[s\].
    pub(super) last_frame_sim_dt: f64,
}

impl Default for Playback {
    fn default() -> Self {
        Self {
            playing: true,
            scale_index: DEFAULT_SCALE_INDEX,
            cursor: None,
            rtf: RtfMeter::default(),
            lagging: false,
            budget: Duration::from_millis(25),
            last_frame_sim_dt: TIME_SCALES[DEFAULT_SCALE_INDEX] / 60.0,
        }
    }
}

impl Playback {
    pub fn time_scale(&self) -> f64 {
        TIME_SCALES[self.scale_index.min(TIME_SCALES.len() - 1)]
    }

    /// The achieved real-time factor, once measured.
    pub fn real_time_factor(&self) -> Option<f64> {
        self.rtf.value.map(|m| m.factor)
    }

    /// The last half second's measurement.
    pub fn measured(&self) -> Option<Measured> {
        self.rtf.value
    }

    /// The status line's word on the playback, and whether it is a warning: the achieved
    /// factor and what limits it (the simulation's compute, or the frame rate, which moves
    /// the run at most [`MAX_FRAME_DT`] of wall time a frame); quiet when paused, and when the
    /// playback keeps up.
    pub fn status(&self) -> (String, bool) {
        let want = self.time_scale();
        let what = if self.replaying() {
            "replaying"
        } else if self.playing {
            "playing"
        } else {
            "paused"
        };
        let quiet = (format!("{what} at {}", scale_label(want)), false);
        let Some(m) = self.rtf.value.filter(|_| self.playing) else {
            return quiet;
        };
        let achieved = format!(
            "{what} at {} (asked {})",
            fmt_factor(m.factor),
            scale_label(want)
        );
        if m.behind || self.lagging {
            (format!("{achieved}: the simulation cannot keep up"), true)
        } else if m.factor < 0.95 * want {
            (
                format!(
                    "{achieved}: the frame rate limits it ({:.1} frames/s; a frame moves the run by at most {:.1} s of wall time)",
                    m.fps, MAX_FRAME_DT
                ),
                false,
            )
        } else {
            quiet
        }
    }

    /// Whether the history is being replayed (playing with the cursor in the past).
    pub fn replaying(&self) -> bool {
        self.playing && self.cursor.is_some()
    }

    /// Counts `sim` simulated seconds reached in `wall` seconds of the frame (`behind`: it
    /// ran out of its compute budget).
    pub(super) fn count(&mut self, sim: f64, wall: f64, behind: bool) {
        self.rtf.add(sim, wall, behind);
    }
}

/// A real-time factor: "0.56×" down to 0.3, "1/37×" below (as the ladder writes them).
pub fn fmt_factor(r: f64) -> String {
    if r >= 0.3 {
        format!("{r:.2}×")
    } else if r > 0.0 {
        format!("1/{:.0}×", 1.0 / r)
    } else {
        "0×".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measured(p: &mut Playback, frames: u32, wall_dt: f64, sim_dt: f64, behind: bool) {
        for _ in 0..frames {
            p.count(sim_dt, wall_dt, behind);
        }
    }

    /// The status line blames what holds the playback back: at 4 frames/s with a cheap
    /// simulation it is the frame rate (not a warning); a frame out of compute is the
    /// simulation (a warning); keeping up, and paused, it only says the rung.
    #[test]
    fn the_status_says_what_limits_the_playback() {
        let mut p = Playback::default();
        assert_eq!(p.status(), ("playing at 1/20×".into(), false));
        // 4 frames/s, each frame moving the run 0.1 s × 1/20
        measured(&mut p, 4, 0.25, 0.1 * 0.05, false);
        let (text, warn) = p.status();
        assert!(!warn, "{text}");
        assert_eq!(
            text,
            "playing at 1/50× (asked 1/20×): the frame rate limits it (4.0 frames/s; a frame moves the run by at most 0.1 s of wall time)"
        );
        // the compute budget ran out
        measured(&mut p, 4, 0.125, 0.0001, true);
        let (text, warn) = p.status();
        assert!(
            warn && text.ends_with("the simulation cannot keep up"),
            "{text}"
        );
        // keeping up: quiet
        measured(&mut p, 4, 0.125, 0.05 * 0.125, false);
        assert_eq!(p.status(), ("playing at 1/20×".into(), false));
        // paused: quiet, whatever was measured
        measured(&mut p, 4, 0.25, 0.0, true);
        p.playing = false;
        assert_eq!(p.status(), ("paused at 1/20×".into(), false));
    }
}

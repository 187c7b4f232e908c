//! How the run is watched: playing or paused, the time ladder, the cursor in the history, and
//! whether the simulation keeps up. It owns no run; the core moves it.

use std::time::Duration;

use super::command::{DEFAULT_SCALE_INDEX, TIME_SCALES};
use crate::timeline::Cursor;

/// Measures the achieved real-time factor (simulated / wall seconds) over about half a second.
#[derive(Debug, Clone, Default)]
struct RtfMeter {
    sim: f64,
    wall: f64,
    value: Option<f64>,
}

impl RtfMeter {
    fn add(&mut self, sim: f64, wall: f64) {
        self.sim += sim;
        self.wall += wall;
        if self.wall >= 0.5 {
            self.value = Some(self.sim / self.wall);
            self.sim = 0.0;
            self.wall = 0.0;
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
        self.rtf.value
    }

    /// Whether the history is being replayed (playing with the cursor in the past).
    pub fn replaying(&self) -> bool {
        self.playing && self.cursor.is_some()
    }

    /// Counts `sim` simulated seconds reached in `wall` seconds of the frame.
    pub(super) fn count(&mut self, sim: f64, wall: f64) {
        self.rtf.add(sim, wall);
    }
}

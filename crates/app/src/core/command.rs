//! What the UI can ask of the core, and the time ladder it plays at.

use hydropos_core::model::geometry::Target;
use hydropos_core::model::params::ParamId;
use hydropos_core::model::Params;
use hydropos_core::sim::ControlChange;

/// Time scales offered, simulated seconds per wall-clock second (a logarithmic ladder).
pub const TIME_SCALES: [f64; 10] = [1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001];
/// Default: 1/20, so the paper's 0.3 s move takes 6 s to watch.
pub const DEFAULT_SCALE_INDEX: usize = 4;
pub use crate::history::HISTORY_DT;
/// Simulated time of one "step 1 ms".
pub const STEP_MS: f64 = 1e-3;
pub use hydropos_core::run::SLEEVE_RATE_DEG_S;
pub use hydropos_core::scenario::moves::SETTLE_HOLD;
/// The longest wall time a frame may count (after a stall the simulation does not jump) \[s\].
pub const MAX_FRAME_DT: f64 = 0.1;

/// Writes a time scale as a fraction ("1×", "1/20×").
pub fn scale_label(s: f64) -> String {
    if s >= 1.0 {
        format!("{s:.0}×")
    } else {
        format!("1/{:.0}×", 1.0 / s)
    }
}

/// Everything the UI can ask for. The UI only pushes these; [`super::AppCore::frame`] applies
/// them in order between simulation steps (the one sync point, as MuJoCo's `simulate` applies
/// its queued edits), so no input is lost and none lands mid-step.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    Control(ControlChange),
    Play,
    Pause,
    TogglePlay,
    /// Advance by one frame's worth of simulated time (at the current scale).
    StepFrame,
    /// Advance by 1 ms of simulated time.
    StepMs,
    /// Back to the hydraulic steady state at a target (time restarts at 0).
    Reset(Target),
    SetTimeScale(usize),
    /// Load a shipped scenario by file name and play it.
    LoadScenario(String),
    /// Set a parameter (SI value); refused with the reason if the rule does not allow it.
    SetParam(ParamId, f64),
    /// Start recording the run to a new `.rrd` in the recordings folder
    /// ([`super::WindowOutputs::record_dir`]).
    StartRecording,
    /// Stop recording and close the file.
    StopRecording,
    /// Save the plots over `t0 .. t1` \[s\] as one PNG figure in the recordings folder.
    SavePlots {
        t0: f64,
        t1: f64,
    },
    /// Show the run's exact state at this time \[s\] (the nearest sample of the history; the
    /// present clears the cursor).
    SetCursor(f64),
    /// Move the cursor this many samples (paused; forward from the present runs the
    /// simulation one sample on).
    CursorStep(i64),
    /// The cursor to the first sample.
    CursorHome,
    /// Back to the present (the cursor cleared).
    CursorEnd,
    /// Discard the history after the cursor and run on from there (a branch).
    ContinueFromHere,
    /// Keep the run so far as a reference (drawn dashed over the live run).
    PinRun,
    /// Run the paper's move without and with the damper and pin both.
    PinPaperAB,
    /// Show or hide a pin.
    ShowPin(usize, bool),
    /// Remove a pin.
    RemovePin(usize),
    /// Write the plotted samples in `t0 ..= t1` \[s\] as CSV in the recordings folder
    /// (infinite bounds: all of them).
    ExportCsv {
        t0: f64,
        t1: f64,
    },
    /// Use a whole parameter set (the panel's "reset all"), validated as one.
    SetParams(Box<Params>),
    /// Probe a bond of the bond graph by its id: its effort, flow and power in the plots.
    AddProbe(String),
    /// Stop probing the bond with this id.
    RemoveProbe(String),
}

impl Command {
    /// An operator's change of the run (refused while a past instant is shown: it would land
    /// at the present, not at the instant on screen; followed by a checkpoint, since a clone
    /// of the run would not make it itself).
    pub fn changes_the_run(&self) -> bool {
        matches!(
            self,
            Command::Control(_) | Command::SetParam(..) | Command::SetParams(_)
        )
    }
}

/// A message for the user: text and whether it is an error.
#[derive(Debug, Clone, PartialEq)]
pub struct Notice {
    pub text: String,
    pub error: bool,
}

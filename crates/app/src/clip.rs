//! "Export clip" in the window: the history shown, rendered off-screen on a thread of its own
//! into a GIF, MP4 or WebM under a new name in the recordings folder, with progress and
//! cancel.
//!
//! Each frame is the run's *exact* state at its time, served from the timeline's
//! checkpoints (the same way the window's cursor is), not interpolated from the plotted
//! series; the overlay's strip is the plotted history, its captions the presentation mode's, and the visible pins are drawn as
//! ghosts as in the 3D view. The renderer is the one `hydropos
//! render` uses, with a device of its own, so the window keeps drawing while the clip is made.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Arc};
use std::time::SystemTime;

use anyhow::{bail, Context};

use hydropos_render::overlay::{self, Overlay};
use hydropos_render::video::{self, VideoEncoder, VideoFormat};
use hydropos_render::{Headless, RenderStyle};
use hydropos_scene::colormap::PressureMap;
use hydropos_scene::{Camera, SceneMeshes, SceneState};

use super::core::AppCore;
use super::history::Series;
use super::timeline::Timeline;

/// The picture sizes offered (16:9; the clip's width × height in pixels).
pub const SIZES: [[u32; 2]; 3] = [[640, 360], [1280, 720], [1920, 1080]];
/// Frames per second of playback (as `hydropos render`'s default).
pub const FPS: f64 = 30.0;
/// The most samples the overlay's strip keeps (finer than a pixel of a 1920 px strip).
const STRIP_POINTS: usize = 4000;

/// What the user asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipRequest {
    pub format: VideoFormat,
    /// The simulated time range \[s\].
    pub t0: f64,
    pub t1: f64,
    /// Simulated seconds per second of playback.
    pub time_scale: f64,
    pub size: [u32; 2],
    pub overlay: bool,
    pub dark: bool,
    pub camera: Camera,
    /// The oil's colours (the difference colours with a range fixed for the clip).
    pub pressure_colours: hydropos_scene::PressureColours,
}

impl ClipRequest {
    /// Frames over `t0 ..= t1`, one every `time_scale / FPS` simulated seconds.
    pub fn frames(&self) -> u64 {
        video::frame_count(self.t1 - self.t0, self.time_scale / FPS)
    }

    /// Why the request cannot be made, in words the dialog shows, or None.
    pub fn problem(&self) -> Option<String> {
        let max = hydropos_core::limits::MAX_FRAMES;
        // (a NaN bound counts as empty too)
        if self.t1.partial_cmp(&self.t0) != Some(std::cmp::Ordering::Greater) {
            return Some("the time range shown is empty: run the simulation first".into());
        }
        let n = self.frames();
        if n > max {
            return Some(format!(
                "{n} frames is more than {max}: choose a faster playback speed or a shorter time range \
                 (zoom the plots to it)"
            ));
        }
        if self.format.needs_ffmpeg() {
            if let Err(e) = video::check_ffmpeg() {
                return Some(e);
            }
        }
        None
    }
}

/// A clip being made.
pub struct ClipJob {
    pub request: ClipRequest,
    pub total: u64,
    started: std::time::Instant,
    done: Arc<AtomicU64>,
    cancel: Arc<AtomicBool>,
    result: mpsc::Receiver<Result<String, String>>,
}

impl ClipJob {
    /// Starts the clip of `core`'s history over the request's range on a new thread.
    pub fn start(core: &AppCore, request: ClipRequest, dir: PathBuf) -> anyhow::Result<Self> {
        if let Some(p) = request.problem() {
            bail!("{p}");
        }
        let input = ClipInput::of(core, &request);
        let total = request.frames();
        let done = Arc::new(AtomicU64::new(0));
        let cancel = Arc::new(AtomicBool::new(false));
        let (tx, result) = mpsc::channel();
        let (d, c) = (done.clone(), cancel.clone());
        std::thread::Builder::new()
            .name("hydropos clip".into())
            .spawn(move || {
                let r = make_clip(&input, &request, &dir, &d, &c).map_err(|e| format!("{e:#}"));
                let _ = tx.send(r);
            })
            .context("starting the clip's thread")?;
        Ok(Self {
            request,
            total,
            started: std::time::Instant::now(),
            done,
            cancel,
            result,
        })
    }

    /// Frames drawn so far.
    pub fn done(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }

    /// Seconds left at the pace so far (None before the first frame).
    pub fn eta_s(&self) -> Option<f64> {
        let n = self.done();
        (n > 0).then(|| {
            self.started.elapsed().as_secs_f64() / n as f64 * self.total.saturating_sub(n) as f64
        })
    }

    /// Asks the thread to stop after the frame it is drawing (no file is written).
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// The outcome once the thread has ended: what was written, or why nothing was.
    pub fn poll(&self) -> Option<Result<String, String>> {
        match self.result.try_recv() {
            Ok(r) => Some(r),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => {
                Some(Err("the clip's thread ended without a result".into()))
            }
        }
    }
}

/// What the thread needs, copied out of the window's state when the clip starts (later
/// changes in the window do not reach it).
struct ClipInput {
    timeline: Timeline,
    scene: Arc<SceneMeshes>,
    overlay: Overlay,
    /// Per frame: the visible pins' ghosts (z, y [m] and colour), as the 3D view draws them.
    ghosts: Vec<Vec<GhostPose>>,
}

type GhostPose = (f64, Option<f64>, [f32; 4]);

impl ClipInput {
    fn of(core: &AppCore, r: &ClipRequest) -> Self {
        let h = &core.run.history;
        let lo = h.t.partition_point(|&t| t < r.t0);
        let hi = h.t.partition_point(|&t| t <= r.t1);
        let step = ((hi - lo) / STRIP_POINTS).max(1);
        let strip = (lo..hi)
            .step_by(step)
            .map(|i| (h.t[i], h.values(Series::Z)[i], h.values(Series::Dp)[i]))
            .collect();
        // the presentation mode's caption line: the events' teaching sentences and the
        // lesson's own captions
        let captions = hydropos_core::run::captions::all_captions(
            &core.run.log.events,
            core.lesson.active(),
            core.params(),
        )
        .into_iter()
        .filter(|c| c.t <= r.t1)
        .map(|c| (c.t, c.text))
        .collect();
        let title = core
            .scenario_name()
            .map_or_else(|| "hydropos session".to_string(), str::to_string);
        let scene = core.run.scene.clone();
        let dt = r.time_scale / FPS;
        let ghosts = (0..r.frames().min(hydropos_core::limits::MAX_FRAMES))
            .map(|k| {
                let t = (r.t0 + k as f64 * dt).min(r.t1);
                core.run
                    .pins
                    .pins
                    .iter()
                    .filter(|p| p.visible)
                    .filter_map(|p| {
                        let (z, y) = super::ui::ghost::pose_at(p, t)?;
                        Some((z, y, hydropos_palette::ui::ghost_linear(p.color)))
                    })
                    .collect()
            })
            .collect();
        Self {
            ghosts,
            timeline: core.run.timeline.clone(),
            overlay: Overlay {
                title,
                time_scale: r.time_scale,
                duration: r.t1,
                pressure_map: match r.pressure_colours {
                    hydropos_scene::PressureColours::Absolute => {
                        PressureMap::for_supply(scene.layout.p_z, scene.layout.p0)
                    }
                    // the legend counts from the mean: which mean does not matter
                    hydropos_scene::PressureColours::Difference => {
                        PressureMap::clip_difference(scene.layout.p_z, scene.layout.p0, 0.0, 0.0)
                    }
                },
                strip,
                captions,
            },
            scene,
        }
    }
}

/// Draws every frame and writes the clip whole under a new stamped name in `dir`.
fn make_clip(
    input: &ClipInput,
    r: &ClipRequest,
    dir: &std::path::Path,
    done: &AtomicU64,
    cancel: &AtomicBool,
) -> anyhow::Result<String> {
    let mut gpu = Headless::for_sequence(&input.scene)?;
    let style = if r.dark {
        RenderStyle::dark()
    } else {
        RenderStyle::light()
    };
    let frames = r.frames();
    let dt = r.time_scale / FPS;
    // The clip is encoded in its folder (not $TMPDIR) and renamed to its stamped name.
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the folder `{}`", dir.display()))?;
    let base = format!(
        "clip-{}",
        hydropos_core::outputs::utc_stamp(SystemTime::now())
    );
    let temp = hydropos_core::outputs::temp_in("Export clip", dir, &base)?;
    let mut enc = VideoEncoder::start(r.format, r.size, FPS, temp)
        .with_context(|| format!("starting the {} encoder", r.format.name()))?;
    let mut cursor = None;
    let mut painter = r.overlay.then(|| input.overlay.clone().painter());
    for k in 0..frames {
        if cancel.load(Ordering::Relaxed) {
            bail!("cancelled after {k} of {frames} frames; no clip was written");
        }
        let t = (r.t0 + k as f64 * dt).min(r.t1);
        match cursor.as_mut() {
            None => cursor = input.timeline.cursor_at(t)?,
            Some(c) => input.timeline.advance_cursor(c, t)?,
        }
        let Some(c) = cursor.as_ref() else {
            bail!("the run has no history to draw yet");
        };
        let mut state =
            SceneState::in_colours(&input.scene, &c.snapshot(), r.pressure_colours, true);
        for &(z, y, colour) in input.ghosts.get(k as usize).into_iter().flatten() {
            state.add_ghost(&input.scene, z, y, colour);
        }
        let rgb = overlay::frame(
            &mut gpu,
            &state,
            &r.camera,
            r.size,
            &style,
            painter.as_mut(),
            c.time(),
        )?;
        enc.push(rgb)
            .with_context(|| format!("encoding the {} clip", r.format.name()))?;
        done.store(k + 1, Ordering::Relaxed);
    }
    let tmp = enc
        .finish()
        .with_context(|| format!("finishing the {} clip", r.format.name()))?;
    let path =
        hydropos_core::outputs::commit_stamped("Export clip", dir, &base, r.format.ext(), tmp)?;
    Ok(format!(
        "wrote {} ({}, {frames} frames, t = {:.4} .. {:.4} s at {}, {}x{})",
        path.display(),
        r.format.name(),
        r.t0,
        r.t1,
        hydropos_render::overlay::speed_label(r.time_scale),
        r.size[0],
        r.size[1]
    ))
}

//! The window's "Export clip": the history shown rendered off-screen in the background into
//! a clip under a new name; each frame the run's exact state at its time; a cancelled or
//! refused clip writes nothing.
// A test that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{gif_frames, mean_diff};

use std::path::Path;
use std::time::{Duration, Instant};

use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

use hydropos::app::clip::{ClipJob, ClipRequest};
use hydropos::app::{AppCore, HydroUi};
use hydropos::model::geometry::Target;
use hydropos::model::Params;
use hydropos::render::video::VideoFormat;
use hydropos::render::{Headless, RenderStyle};
use hydropos::scenario::Scenario;
use hydropos::scene::{CameraPreset, SceneState};

const SIZE: [u32; 2] = [320, 180];

/// The paper's move played to 0.1 s in the window's core.
fn played() -> AppCore {
    let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    let sc = Scenario::load(Path::new("assets/scenarios/paper_no_damper.toml")).unwrap();
    core.play_scenario(&sc).unwrap();
    core.run_to(0.1);
    core
}

/// 0 .. 0.1 s at 1× and 30 fps: 4 frames (t = 0, 1/30, 2/30, 3/30 s).
fn request(core: &AppCore) -> ClipRequest {
    ClipRequest {
        format: VideoFormat::Gif,
        t0: 0.0,
        t1: 0.1,
        time_scale: 1.0,
        size: SIZE,
        overlay: false,
        dark: true,
        camera: core.run.scene.camera(CameraPreset::Section),
        pressure_colours: hydropos::scene::PressureColours::Absolute,
    }
}

fn wait(job: &ClipJob) -> Result<String, String> {
    let start = Instant::now();
    loop {
        if let Some(r) = job.poll() {
            return r;
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "the clip did not finish"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn files(dir: &Path) -> Vec<std::path::PathBuf> {
    match std::fs::read_dir(dir) {
        Ok(d) => d.map(|e| e.unwrap().path()).collect(),
        Err(_) => Vec::new(),
    }
}

/// The scene at the run's exact state at `t` (from the timeline), rendered as the clip does.
fn picture_at(core: &AppCore, gpu: &mut Headless, r: &ClipRequest, t: f64) -> image::RgbImage {
    let c = core.run.timeline.cursor_at(t).unwrap().unwrap();
    assert!((c.time() - t).abs() < 1e-12);
    let state = SceneState::from_snapshot(&core.run.scene, &c.snapshot());
    let img = gpu
        .render(&state, &r.camera, r.size, &RenderStyle::dark())
        .unwrap();
    image::DynamicImage::ImageRgba8(img).into_rgb8()
}

#[test]
fn a_clip_of_the_history_has_every_frame_at_its_exact_state() {
    let core = played();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("recordings");
    let r = request(&core);
    assert_eq!(r.frames(), 4);
    let job = ClipJob::start(&core, r, out.clone()).unwrap();
    let text = wait(&job).unwrap();
    assert_eq!(job.done(), 4);
    let written = files(&out);
    assert_eq!(written.len(), 1, "{written:?}");
    let name = written[0]
        .file_name()
        .unwrap()
        .to_string_lossy()
        .to_string();
    assert!(
        name.starts_with("clip-") && name.ends_with(".gif"),
        "{name}"
    );
    assert!(text.contains(&name) && text.contains("4 frames"), "{text}");
    let frames = gif_frames(&written[0]);
    assert_eq!(frames.len(), 4);
    assert_eq!(frames[0].dimensions(), (SIZE[0], SIZE[1]));
    // The piston moved: the first and last frames differ.
    assert!(mean_diff(&frames[0], &frames[3]) > 0.5);
    // Frame 2 is the run's state at t = 2/30 s (up to the GIF's 256 colours), and closer to
    // it than to the state 5 ms later.
    let mut gpu = Headless::new(&core.run.scene).unwrap();
    let exact = picture_at(&core, &mut gpu, &r, 2.0 / 30.0);
    let later = picture_at(&core, &mut gpu, &r, 2.0 / 30.0 + 0.005);
    let d = mean_diff(&frames[2], &exact);
    assert!(d < 2.5, "frame 2 differs from the state at its time by {d}");
    assert!(
        mean_diff(&frames[2], &later) > d,
        "frame 2 is closer to 5 ms later than to its own time"
    );
}

#[test]
fn a_second_clip_gets_a_new_name_and_the_overlay_is_drawn() {
    let core = played();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_path_buf();
    let mut r = request(&core);
    r.t1 = 0.0;
    // a single frame (t0 = t1) is refused: the range is empty
    assert!(r.problem().unwrap().contains("empty"));
    assert!(ClipJob::start(&core, r, out.clone()).is_err());
    let mut r = request(&core);
    r.t1 = 1.0 / 30.0;
    wait(&ClipJob::start(&core, r, out.clone()).unwrap()).unwrap();
    r.overlay = true;
    wait(&ClipJob::start(&core, r, out.clone()).unwrap()).unwrap();
    let mut written = files(&out);
    written.sort();
    assert_eq!(written.len(), 2, "{written:?}");
    let (a, b) = (gif_frames(&written[0]), gif_frames(&written[1]));
    assert_eq!((a.len(), b.len()), (2, 2));
    // the overlay (its panels, the strip) changes the picture
    let d = mean_diff(&a[1], &b[1]);
    assert!(d > 3.0, "the overlay's clip looks like the bare one ({d})");
}

#[test]
fn too_many_frames_are_refused_before_anything_is_drawn() {
    let core = played();
    let mut r = request(&core);
    r.time_scale = 0.001;
    r.t1 = 0.5;
    let p = r.problem().unwrap();
    assert!(p.contains("15001 frames") && p.contains("10000"), "{p}");
}

#[test]
fn a_cancelled_clip_writes_nothing() {
    let core = played();
    let dir = tempfile::tempdir().unwrap();
    let mut r = request(&core);
    r.time_scale = 0.02; // 151 frames
    let job = ClipJob::start(&core, r, dir.path().to_path_buf()).unwrap();
    job.cancel();
    let e = wait(&job).unwrap_err();
    assert!(
        e.contains("cancelled") && e.contains("no clip was written"),
        "{e}"
    );
    assert!(job.done() < 151);
    assert!(files(dir.path()).is_empty(), "{:?}", files(dir.path()));
}

#[test]
fn an_unwritable_folder_is_named_and_the_window_goes_on() {
    let core = played();
    let dir = tempfile::tempdir().unwrap();
    // a file where the folder should be
    let blocker = dir.path().join("recordings");
    std::fs::write(&blocker, "not a folder").unwrap();
    let mut r = request(&core);
    r.t1 = 1.0 / 30.0;
    let e = wait(&ClipJob::start(&core, r, blocker.clone()).unwrap()).unwrap_err();
    assert!(e.contains("recordings"), "{e}");
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "not a folder");
}

#[test]
fn the_export_clip_button_renders_in_the_background_and_says_what_it_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    core.outputs.record_dir = dir.path().join("clips");
    let mut h = Harness::builder()
        .with_size([1280.0, 800.0])
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core));
    h.get_by_label("Reverse valves").click();
    h.run_steps(20);
    h.state_mut().core.playback.playing = false;
    h.run_steps(2);
    h.get_by_label("Export clip").click();
    h.run_steps(2);
    // the dialog: the whole history at the window's speed (1/20×) in 640×360
    h.get_by_label("the whole history").click();
    h.get_by_label("640×360").click();
    h.run_steps(2);
    let r = h.state().clip_request();
    assert_eq!(r.size, [640, 360]);
    assert!(r.t1 > 0.0 && r.t0 == 0.0, "{r:?}");
    h.get_by_label("Export").click();
    h.run_steps(2);
    assert!(h.state().clip.job.is_some(), "{:?}", h.state().clip.last);
    // frames keep coming while the clip is drawn; the status line says what was written
    let start = Instant::now();
    while h.state().clip.job.is_some() {
        h.run_steps(1);
        assert!(start.elapsed() < Duration::from_secs(300));
        std::thread::sleep(Duration::from_millis(20));
    }
    let notice = h.state().core.notice.clone().unwrap();
    assert!(!notice.error, "{}", notice.text);
    let written = files(&dir.path().join("clips"));
    assert_eq!(written.len(), 1, "{written:?}");
    assert!(
        notice
            .text
            .contains(&*written[0].file_name().unwrap().to_string_lossy()),
        "{}",
        notice.text
    );
}

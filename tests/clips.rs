//! `hydropos render --video`: clips decoded back (frames, size, content), the overlay, the
//! ffmpeg formats probed with ffprobe, and a clip that fails or is interrupted leaving no
//! file and an existing one as it was.
// A test that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{gif_frames, hydropos, mean_diff};

use std::path::Path;
use std::process::Command;

const SCENARIO: &str = "assets/scenarios/paper_no_damper.toml";

/// The paper's move at 0.1 s of simulated time per frame: t = 0, 0.1, 0.2, 0.3.
fn clip_args<'a>(video: &'a str, size: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "render",
        "--scenario",
        SCENARIO,
        "--size",
        size,
        "--fps",
        "10",
        "--time-scale",
        "1",
        "--video",
        video,
    ];
    v.extend_from_slice(extra);
    v
}

fn still(out: &Path, t: &str, size: &str, overlay: bool) -> image::RgbImage {
    let mut args = vec![
        "render",
        "--scenario",
        SCENARIO,
        "--at",
        t,
        "--size",
        size,
        "--out",
        out.to_str().unwrap(),
    ];
    if overlay {
        args.push("--overlay");
    }
    let (code, err) = hydropos(&args);
    assert_eq!(code, 0, "{err}");
    image::open(out).unwrap().into_rgb8()
}

/// Needs ffmpeg and ffprobe: missing ones fail the test (it is ignored unless asked for).
fn need_ffmpeg() {
    for tool in ["ffmpeg", "ffprobe"] {
        common::require_tool(tool, "apt-get install ffmpeg");
    }
}

#[test]
fn a_gif_has_every_frame_and_equals_the_stills() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("move.gif");
    let (code, err) = hydropos(&clip_args(gif.to_str().unwrap(), "320x180", &[]));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("4 frames"), "{err}");
    let frames = gif_frames(&gif);
    assert_eq!(frames.len(), 4, "t = 0, 0.1, 0.2, 0.3 s");
    assert_eq!(frames[0].dimensions(), (320, 180));
    // The piston travelled 40 mm: the first and last pictures differ.
    assert!(
        mean_diff(&frames[0], &frames[3]) > 0.5,
        "first and last frames look alike"
    );
    // Each frame is the still of its time (up to the GIF's 256 colours).
    let s = still(&dir.path().join("s.png"), "0.1", "320x180", false);
    let d = mean_diff(&frames[1], &s);
    assert!(d < 2.5, "frame 1 differs from `render --at 0.1` by {d}");
    assert!(
        mean_diff(&frames[0], &s) > d,
        "frame 1 is closer to t = 0.1 than frame 0"
    );
    // No temporary file is left beside the clip.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn the_overlay_is_drawn_on_clips_and_stills_alike() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("overlay.gif");
    let (code, err) = hydropos(&clip_args(gif.to_str().unwrap(), "640x360", &["--overlay"]));
    assert_eq!(code, 0, "{err}");
    let frames = gif_frames(&gif);
    assert_eq!(frames.len(), 4);
    let bare = still(&dir.path().join("bare.png"), "0.2", "640x360", false);
    let with = still(&dir.path().join("with.png"), "0.2", "640x360", true);
    assert!(mean_diff(&bare, &with) > 3.0, "the overlay draws something");
    let d = mean_diff(&frames[2], &with);
    assert!(
        d < 3.0,
        "frame 2 differs from `render --at 0.2 --overlay` by {d}"
    );
    // The time and the strip's cursor move: consecutive overlaid frames differ.
    assert!(mean_diff(&frames[2], &frames[3]) > 0.2);
}

#[test]
#[ignore = "needs ffmpeg"]
fn mp4_and_webm_are_probed() {
    need_ffmpeg();
    let dir = tempfile::tempdir().unwrap();
    for (name, codec) in [("move.mp4", "h264"), ("move.webm", "vp9")] {
        let path = dir.path().join(name);
        // An odd side is padded to an even one for 4:2:0 chroma.
        let (code, err) = hydropos(&clip_args(
            path.to_str().unwrap(),
            "320x180",
            &["--overlay"],
        ));
        assert_eq!(code, 0, "{name}: {err}");
        let probe = Command::new("ffprobe")
            .args([
                "-v",
                "error",
                "-count_frames",
                "-select_streams",
                "v:0",
                "-show_entries",
                "stream=codec_name,width,height,nb_read_frames",
                "-of",
                "csv=p=0",
            ])
            .arg(&path)
            .output()
            .unwrap();
        let said = String::from_utf8_lossy(&probe.stdout).trim().to_string();
        assert_eq!(said, format!("{codec},320,180,4"), "{name}");
        // A decoded frame looks like the still of its time.
        let png = dir.path().join(format!("{name}-2.png"));
        let ok = Command::new("ffmpeg")
            .args(["-v", "error", "-i"])
            .arg(&path)
            .args(["-vf", "select=eq(n\\,2)", "-frames:v", "1"])
            .arg(&png)
            .status()
            .unwrap();
        assert!(ok.success());
        let frame = image::open(&png).unwrap().into_rgb8();
        let with = still(&dir.path().join("with.png"), "0.2", "320x180", true);
        let d = mean_diff(&frame, &with);
        assert!(d < 8.0, "{name}: frame 2 differs from the still by {d}");
    }
}

#[test]
fn without_ffmpeg_mp4_is_refused_naming_the_package() {
    let empty = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_hydropos"))
        .args(clip_args("x.mp4", "64x36", &[]))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("PATH", empty.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("apt-get install ffmpeg"), "{err}");
    assert!(err.contains("--video"), "{err}");
    assert!(!Path::new(env!("CARGO_MANIFEST_DIR")).join("x.mp4").exists());
}

#[test]
fn bad_clip_arguments_are_refused() {
    let (code, err) = hydropos(&clip_args("clip.avi", "64x36", &[]));
    assert_eq!(code, 1, "{err}");
    assert!(err.contains(".gif, .mp4 or .webm"), "{err}");
    let (code, err) = hydropos(&[
        "render",
        "--scenario",
        SCENARIO,
        "--video",
        "a.gif",
        "--out",
        "b",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("--out"), "{err}");
    let (code, err) = hydropos(&["render", "--scenario", SCENARIO]);
    assert_ne!(code, 0);
    assert!(err.contains("--out") || err.contains("--video"), "{err}");
}

#[test]
fn an_interrupted_clip_leaves_the_old_file_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("talk.gif");
    std::fs::write(&gif, b"the clip of last year's lecture").unwrap();
    // Long enough to interrupt: 3001 frames. The encoder's temporary file (under TMPDIR)
    // shows that the run has started drawing and catches Ctrl-C.
    let tmp = tempfile::tempdir().unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_hydropos"))
        .args([
            "render",
            "--scenario",
            SCENARIO,
            "--size",
            "160x90",
            "--fps",
            "10",
            "--time-scale",
            "1e-3",
            "--video",
            gif.to_str().unwrap(),
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("TMPDIR", tmp.path())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while std::fs::read_dir(tmp.path()).unwrap().count() == 0 {
        assert!(t0.elapsed().as_secs() < 120, "the clip never started");
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    std::thread::sleep(std::time::Duration::from_secs(1));
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(err.contains("was not written"), "{err}");
    assert!(err.contains("as it was"), "{err}");
    assert_eq!(
        std::fs::read(&gif).unwrap(),
        b"the clip of last year's lecture"
    );
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1, "nothing else is left in the folder");
    let temps: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(
        temps.is_empty(),
        "the encoder's temporary file is removed: {temps:?}"
    );
}

#[test]
fn a_clip_says_how_it_was_drawn_and_takes_the_samples_asked() {
    // A clip is drawn as the window draws: without multisampling on a software rasteriser
    // (where 4× triples a frame's cost), with 4× on a GPU; --samples picks either.
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("a.gif");
    let (code, err) = hydropos(&clip_args(gif.to_str().unwrap(), "160x90", &[]));
    assert_eq!(code, 0, "{err}");
    let software = err.contains("llvmpipe") || err.contains("lavapipe") || err.contains("softpipe");
    let expected = if software {
        "no multisampling"
    } else {
        "4× multisampling"
    };
    assert!(err.contains(expected), "{err}");
    let auto = gif_frames(&gif);
    let forced = dir.path().join("b.gif");
    let (code, err) = hydropos(&clip_args(
        forced.to_str().unwrap(),
        "160x90",
        &["--samples", "4"],
    ));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("4× multisampling"), "{err}");
    let smooth = gif_frames(&forced);
    assert_eq!(auto.len(), smooth.len());
    // the same picture, up to the edges
    assert!(mean_diff(&auto[2], &smooth[2]) < 2.0);
    if software {
        assert_ne!(auto[2], smooth[2], "the edges differ");
    }
}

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
    // Long enough to interrupt: 3001 frames. The encoder's temporary file (beside the clip,
    // not under TMPDIR) shows that the run has started drawing and catches Ctrl-C.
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
    while std::fs::read_dir(dir.path()).unwrap().count() < 2 {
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
        "nothing is written under TMPDIR: {temps:?}"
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

/// Pixels of the overlay colour `c` (±`tol` a channel) in `a` that are not of it in `b`,
/// among `cols` and the bottom quarter's rows (where the strip is): their mean column and
/// row, and how many. Two stills of one run at two times differ only in what moves, so
/// this finds a cursor or a dot without knowing how the overlay is laid out.
fn moved(
    a: &image::RgbImage,
    b: &image::RgbImage,
    c: [u8; 3],
    cols: std::ops::Range<u32>,
) -> (f64, f64, usize) {
    let is = |p: &image::Rgb<u8>| (0..3).all(|k| p[k].abs_diff(c[k]) <= 12);
    let (mut x, mut y, mut n) = (0.0, 0.0, 0);
    for row in a.height() * 3 / 4..a.height() {
        for col in cols.clone() {
            if is(a.get_pixel(col, row)) && !is(b.get_pixel(col, row)) {
                x += col as f64;
                y += row as f64;
                n += 1;
            }
        }
    }
    assert!(
        n > 0,
        "nothing of the colour {c:?} moved in columns {cols:?}"
    );
    (x / n as f64, y / n as f64, n)
}

/// The mean row of the colour `c` in column `col` (and its neighbours) of the bottom quarter:
/// of its lowest run of rows, as the pane's title row (the value, in the curve's colour) lies
/// above its curve.
fn curve_row(img: &image::RgbImage, c: [u8; 3], col: f64) -> f64 {
    let is = |p: &image::Rgb<u8>| (0..3).all(|k| p[k].abs_diff(c[k]) <= 12);
    let col = col.round() as u32;
    let mut rows: Vec<u32> = (img.height() * 3 / 4..img.height())
        .filter(|&r| (col - 1..=col + 1).any(|x| is(img.get_pixel(x, r))))
        .collect();
    assert!(
        !rows.is_empty(),
        "no curve of the colour {c:?} in column {col}"
    );
    if let Some(k) = rows.windows(2).rposition(|w| w[1] > w[0] + 1) {
        rows.drain(..=k);
    }
    rows.iter().sum::<u32>() as f64 / rows.len() as f64
}

/// Issue 25: the strip's cursor dots sit on their curves at the frame's time. Read back from
/// `render --at --overlay` stills of the paper's move: the dot's row (what moved between the
/// stills at 100 and 200 ms) is the curve's row in that column (read from the other still,
/// where no dot covers it), and for z it is the row the run's own z(100 ms) has on the
/// curve's scale, found from the curve's rows where z is flat (at 0 and 250 ms).
#[test]
fn the_strips_dots_sit_on_their_curves() {
    use hydropos::palette::overlay as pal;
    let rgb = |c: hydropos::palette::overlay::Colour| [c.0, c.1, c.2];
    let (_, run) = common::run_sampled(
        &common::paper(),
        &common::scenario("paper_no_damper.toml"),
        hydropos::sim::SimConfig::default(),
        1e-4,
    );
    let z_at = |t: f64| {
        run.iter()
            .rev()
            .find(|s| s.t <= t + 1e-9)
            .map(|s| s.state.z)
            .unwrap()
    };
    let dir = tempfile::tempdir().unwrap();
    for size in ["1280x720", "1920x1080"] {
        let a = still(&dir.path().join("a.png"), "0.1", size, true);
        let b = still(&dir.path().join("b.png"), "0.2", size, true);
        let half = a.width() / 2;
        // The cursors at 100 and 200 ms give each half's time axis.
        let col = |cols: std::ops::Range<u32>| {
            let c1 = moved(&a, &b, rgb(pal::CURSOR), cols.clone()).0;
            let c2 = moved(&b, &a, rgb(pal::CURSOR), cols).0;
            move |t: f64| c1 + (t - 0.1) / 0.1 * (c2 - c1)
        };
        for (colour, cols) in [(pal::Z, 0..half), (pal::DP, half..a.width())] {
            let x = col(cols);
            // around the cursor only: elsewhere the other still's cursor covers the curve
            let reach = a.height() / 60;
            let near = x(0.1).round() as u32 - reach..x(0.1).round() as u32 + reach + 1;
            let (dot_col, dot_row, n) = moved(&a, &b, rgb(colour), near);
            let curve = curve_row(&b, rgb(colour), x(0.1));
            assert!(n > 20, "{size}: the dot has {n} pixels");
            assert!(
                (dot_col - x(0.1)).abs() < 2.0,
                "{size}: the dot is at column {dot_col:.1}, the cursor at {:.1}",
                x(0.1)
            );
            assert!(
                (dot_row - curve).abs() < 2.5,
                "{size}, {colour:?}: the dot is at row {dot_row:.1}, the curve at 100 ms at row {curve:.1}"
            );
            if colour == pal::Z {
                // rows of the curve where z is flat: its scale, as the picture shows it
                let (r0, r1) = (
                    curve_row(&a, rgb(colour), x(0.0) + 1.0),
                    curve_row(&a, rgb(colour), x(0.25)),
                );
                let (z0, z1) = (z_at(0.0), z_at(0.25));
                let want = r0 + (z_at(0.1) - z0) / (z1 - z0) * (r1 - r0);
                assert!(
                    (dot_row - want).abs() < 2.5,
                    "{size}: the z dot is at row {dot_row:.1}; z(100 ms) = {:.2} mm is at row {want:.1} \
                     (z = {:.2} mm at row {r0:.1}, {:.2} mm at row {r1:.1})",
                    z_at(0.1) * 1e3,
                    z0 * 1e3,
                    z1 * 1e3
                );
            }
        }
    }
}

/// Whether a triangle and a rectangle (left, top, right, bottom) share a point: no axis
/// (x, y, the triangle's edges' normals) separates them.
fn triangle_meets_rect(t: [[f64; 2]; 3], r: [f64; 4]) -> bool {
    let corners = [[r[0], r[1]], [r[2], r[1]], [r[2], r[3]], [r[0], r[3]]];
    let mut axes = vec![[1.0, 0.0], [0.0, 1.0]];
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        axes.push([b[1] - a[1], a[0] - b[0]]);
    }
    axes.iter().all(|n| {
        let span = |ps: &[[f64; 2]]| {
            ps.iter()
                .map(|p| p[0] * n[0] + p[1] * n[1])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
                    (lo.min(d), hi.max(d))
                })
        };
        let (a, b) = (span(&t), span(&corners));
        a.0 <= b.1 && b.0 <= a.1
    })
}

/// Issue 25: with the overlay, the cutaway is rendered above the caption and the strip, so
/// they never cover it: every triangle of the drawing (the static parts, which hold the
/// moving ones), projected with the camera `render` frames it with into the view the
/// overlay leaves, lies inside that view and off the caption's and the strip's rectangles,
/// and in the section and isometric views off the title's and the legend's too (the damper
/// preset is a close-up that fills its view by design).
#[test]
fn the_overlay_leaves_the_cutaway_uncovered() {
    use hydropos::render::overlay::frame_layout;
    use hydropos::scene::{labels, CameraPreset, Part, SceneMeshes};
    let scene = SceneMeshes::build(&common::paper());
    for size in [[640, 360], [1280, 720], [1920, 1080]] {
        let l = frame_layout(size);
        let view = [
            (l.scene[2] - l.scene[0]) as f64,
            (l.scene[3] - l.scene[1]) as f64,
        ];
        let rect = |r: [i32; 4]| r.map(|v| v as f64);
        let shown = rect(l.scene);
        for preset in CameraPreset::ALL {
            let cam = scene.camera(preset);
            let name = format!("{}x{} {}", size[0], size[1], preset.name());
            let close_up = preset == CameraPreset::Damper;
            let panels = if close_up {
                // it runs out of its view, which the renderer clips it to: the view itself
                // must end above the band
                for r in [l.caption, l.strip] {
                    assert!(
                        r[1] >= l.scene[3],
                        "{name}: {r:?} lies in the view {:?}",
                        l.scene
                    );
                }
                vec![]
            } else {
                vec![
                    ("caption", l.caption),
                    ("strip", l.strip),
                    ("title", l.title),
                    ("legend", l.legend),
                ]
            };
            let mut triangles = 0;
            for pm in &scene.parts {
                if matches!(pm.part, Part::Piston | Part::Chamber1 | Part::Chamber2) {
                    continue;
                }
                let at = |i: u32| {
                    let p = pm.mesh.positions[i as usize];
                    let [x, y] =
                        labels::project(&cam, view, [p[0] as f64, p[1] as f64, p[2] as f64])
                            .unwrap();
                    [x + shown[0], y + shown[1]]
                };
                for tri in pm.mesh.indices.chunks_exact(3) {
                    let t = [at(tri[0]), at(tri[1]), at(tri[2])];
                    triangles += 1;
                    if !close_up {
                        assert!(
                            t.iter().all(|p| p[0] >= shown[0]
                                && p[0] <= shown[2]
                                && p[1] >= shown[1]
                                && p[1] <= shown[3]),
                            "{name}: {:?} of the drawing runs out of its view {shown:?}",
                            pm.part
                        );
                    }
                    for (what, r) in &panels {
                        assert!(
                            !triangle_meets_rect(t, rect(*r)),
                            "{name}: the {what} {r:?} covers {:?} at {t:?}",
                            pm.part
                        );
                    }
                }
            }
            assert!(triangles > 1000, "{name}: {triangles} triangles");
        }
    }
}

/// A GIF stores its frame delay in hundredths of a second: at --fps 1000 it plays at 100 fps,
/// and the summary says so instead of claiming 1000.
#[test]
fn a_gif_faster_than_gif_can_store_says_what_it_plays_at() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("fast.gif");
    let (code, err) = hydropos(&[
        "render",
        "--scenario",
        SCENARIO,
        "--size",
        "160x90",
        "--fps",
        "1000",
        "--time-scale",
        "100",
        "--video",
        gif.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(
            "at 100 fps (asked 1000: a GIF's frame delay is whole hundredths of a second)"
        ),
        "{err}"
    );
    // and the file's delays are 1 cs
    let file = std::fs::File::open(&gif).unwrap();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(file).unwrap();
    let f = d.read_next_frame().unwrap().unwrap();
    assert_eq!(f.delay, 1);
}

/// An `ffmpeg` on PATH that is this shell script, for the clip to meet.
fn fake_ffmpeg(dir: &Path, script: &str) -> String {
    use std::os::unix::fs::PermissionsExt;
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let f = bin.join("ffmpeg");
    std::fs::write(&f, format!("#!/bin/sh\n{script}\n")).unwrap();
    std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o755)).unwrap();
    format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    )
}

/// Every outside encoder is bounded: an ffmpeg whose `-version` hangs, one that stops reading
/// its frames, and one that exits 0 writing nothing each end the clip with the reason, in
/// about the timeout, leaving no file.
#[test]
fn a_hung_stalled_or_lying_ffmpeg_ends_the_clip_with_the_reason() {
    let cases = [
        ("sleep 30", "`ffmpeg -version` did not answer within 1 s"),
        (
            "[ \"$1\" = -version ] && exit 0\nsleep 30",
            "was stopped (HYDROPOS_FFMPEG_TIMEOUT_S",
        ),
        (
            "[ \"$1\" = -version ] && exit 0\ncat > /dev/null\nexit 0",
            "wrote nothing (not a valid MP4",
        ),
    ];
    for (script, want) in cases {
        let dir = tempfile::tempdir().unwrap();
        let path = fake_ffmpeg(dir.path(), script);
        let clip = dir.path().join("move.mp4");
        let started = std::time::Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_hydropos"))
            .args(clip_args(clip.to_str().unwrap(), "160x90", &[]))
            .env("PATH", path)
            .env("HYDROPOS_FFMPEG_TIMEOUT_S", "1")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{script}: {err}");
        assert!(err.contains(want), "{script}: {err}");
        assert!(
            started.elapsed().as_secs_f64() < 20.0,
            "{script}: took {:?}",
            started.elapsed()
        );
        assert!(!clip.exists(), "{script}: no clip is left");
    }
}

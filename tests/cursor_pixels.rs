//! Issue 10, "Done when": with the window paused at t (the timeline's cursor, kittest with
//! its wgpu renderer on whatever adapter wgpu finds), the 3D view's pixels are those of
//! `hydropos render --at t` of the same scenario, with the same camera and size — and a
//! state 5 ms off is told apart.
//!
//! How the two are made comparable: the window's view rect (from `view_rect`) is cropped
//! out of the window's picture and `render` is asked for exactly its size, so the camera's
//! aspect and framing are the same (both use the section preset framed on the scene), with
//! the window's multisampling (`--samples 1` where the window draws on a software
//! rasteriser, 4 on a GPU). The window's legends and buttons over the view are left out,
//! and 4×4-pixel block means are compared, so a rounding in the window's blit or an edge
//! sampled a little differently does not count, while a part moved by a pixel does.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::process::Command as Process;

use image::RgbaImage;

use hydropos::app::{Command, HydroUi};

const SCENARIO: &str = "paper_no_damper.toml";
/// A block's mean differs by more than this (0–255, any channel): the block differs.
const BLOCK_LEVELS: f64 = 8.0;
/// The share of the compared blocks that may differ for "the same state".
const TOLERANCE: f64 = 0.0003;

fn scenario_file() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenarios")
        .join(SCENARIO)
}

/// The window (1280×800, the 3D view made tall) after the paper's move, paused with the
/// cursor at `t`; its picture, the 3D view's rect in pixels, its multisampling and where the
/// window marks the model's events over the drawing (pixels, in the view).
fn window_at(t: f64) -> (RgbaImage, [u32; 4], u32, Vec<[u32; 4]>) {
    let mut app = HydroUi::new(common::window::core_played(SCENARIO));
    // the plots at their smallest: a big 3D view to compare
    app.plot_fraction = 0.2;
    // the camera `render` uses (the window's own frames the drawing to its view's shape)
    app.camera = app
        .core
        .run
        .scene
        .camera(hydropos::scene::CameraPreset::Section);
    app.camera_framed = false;
    let (mut h, samples) = common::window::harness_3d_and_samples(app, [1280.0, 800.0]);
    h.run_steps(2);
    h.state_mut().core.push(Command::SetCursor(t));
    h.run_steps(3);
    let shown = h.state().core.shown_time();
    assert!(
        (shown - t).abs() < 1e-9,
        "the cursor is at {shown}, not {t}"
    );
    let ppp = h.ctx.pixels_per_point();
    let r = hydropos::app::ui::view_rect(&h.ctx).expect("the 3D view was laid out");
    let px = |v: f32| (v * ppp).round() as u32;
    let rect = [
        px(r.left()),
        px(r.top()),
        px(r.right()) - px(r.left()),
        px(r.bottom()) - px(r.top()),
    ];
    // each event mark's ring, leader and words: painted over the drawing, not rendered
    let marks = hydropos::app::ui::event_marks::marks(&h.ctx)
        .iter()
        .map(|m| {
            let b = m.caption.map_or(m.ring, |c| m.ring.union(c)).expand(2.0);
            let rel = |v: f32, o: f32| ((v - o).max(0.0) * ppp).round() as u32;
            [
                rel(b.left(), r.left()),
                rel(b.top(), r.top()),
                rel(b.right(), r.left()),
                rel(b.bottom(), r.top()),
            ]
        })
        .collect();
    (h.render().unwrap(), rect, samples, marks)
}

/// `hydropos render --at t --size WxH` of the scenario.
fn rendered_at(t: f64, size: [u32; 2], samples: u32, dir: &std::path::Path) -> RgbaImage {
    let out = dir.join(format!("at_{t}.png"));
    let o = Process::new(env!("CARGO_BIN_EXE_hydropos"))
        .args(["render", "--scenario"])
        .arg(scenario_file())
        .args(["--at", &t.to_string(), "--size"])
        .arg(format!("{}x{}", size[0], size[1]))
        .args(["--samples", &samples.to_string()])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    image::open(&out).unwrap().to_rgba8()
}

/// The share of 4×4 blocks whose mean colour differs by more than [`BLOCK_LEVELS`] between
/// `a` (the window's picture, the view at `at`) and `b` (a `render` picture of the view's
/// size), leaving out the corners where the window draws its legends and buttons, and
/// `marks` (the events marked over the drawing).
fn differing_blocks(a: &RgbaImage, at: [u32; 4], b: &RgbaImage, marks: &[[u32; 4]]) -> f64 {
    let [x0, y0, w, h] = at;
    assert_eq!([b.width(), b.height()], [w, h]);
    const B: u32 = 4;
    let (mut n, mut differ) = (0u32, 0u32);
    for by in 0..h / B {
        for bx in 0..w / B {
            let (x, y) = (bx * B, by * B);
            // the labels button and the legend (top left), the pressure bar (right)
            let legend = (y < 90 && x < 620) || (x + 90 > w && y < 320);
            let marked = marks
                .iter()
                .any(|m| x + B > m[0] && x < m[2] && y + B > m[1] && y < m[3]);
            if legend || marked {
                continue;
            }
            let mut d = [0.0f64; 3];
            for dy in 0..B {
                for dx in 0..B {
                    let p = a.get_pixel(x0 + x + dx, y0 + y + dy).0;
                    let q = b.get_pixel(x + dx, y + dy).0;
                    for c in 0..3 {
                        d[c] += f64::from(p[c]) - f64::from(q[c]);
                    }
                }
            }
            n += 1;
            if d.iter()
                .any(|v| (v / f64::from(B * B)).abs() > BLOCK_LEVELS)
            {
                differ += 1;
            }
        }
    }
    assert!(n > 1000, "only {n} blocks compared");
    f64::from(differ) / f64::from(n)
}

#[test]
fn the_paused_windows_3d_view_is_the_render_at_that_time() {
    let dir = tempfile::tempdir().unwrap();
    // mid-move: the piston runs at about 0.2 m/s, the chambers' pressures change fast
    let t = 0.06;
    let (win, rect, samples, marks) = window_at(t);
    let size = [rect[2], rect[3]];
    let render = |t: f64| rendered_at(t, size, samples, dir.path());
    let same = differing_blocks(&win, rect, &render(t), &marks);
    let later = differing_blocks(&win, rect, &render(t + 0.005), &marks);
    let earlier = differing_blocks(&win, rect, &render(t - 0.005), &marks);
    eprintln!(
        "3D view {}x{} px: blocks differing from render --at {t}: {:.3} %, at t + 5 ms: {:.3} %, \
         at t − 5 ms: {:.3} % (tolerance {:.3} %)",
        size[0],
        size[1],
        100.0 * same,
        100.0 * later,
        100.0 * earlier,
        100.0 * TOLERANCE
    );
    assert!(
        same <= TOLERANCE,
        "the window's view at t = {t} s differs from `render --at {t}` in {:.3} % of its blocks",
        100.0 * same
    );
    for (off, d) in [("+ 5 ms", later), ("− 5 ms", earlier)] {
        assert!(
            d > 2.0 * TOLERANCE,
            "a state 5 ms off ({off}) is not told apart: {:.3} % of blocks differ",
            100.0 * d
        );
    }
}

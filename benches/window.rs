//! The real window's frame rate and what each part of a frame costs, under a virtual display
//! (Xvfb; on a machine without a GPU the 3D view and egui are drawn by llvmpipe/lavapipe).
//! Runs `hydropos --frame-stats` for `WINDOW_FRAMES` frames (default 60) at 1280×800 and
//! 1920×1080, playing the paper's damper move (plots live) and paused at t = 0.1 s, each
//! with and without the Modes panel (paused, also with the panel painted live every frame,
//! `HYDROPOS_RETAINED=0`), `WINDOW_RUNS` runs of each case taken in turn (default 3), and
//! prints the median frame time, its CPU time (every thread), egui's raster and the 3D pass;
//! then the frame rate as a user gets it, without the timing (which waits for each 3D pass
//! to time it).
//! Run with `cargo bench --bench window` (needs `xvfb-run`; skipped without it);
//! `WINDOW_BIN=PATH` measures another build the same way (a before/after on one machine).
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

fn main() {
    // `cargo test --all-targets` runs benches once as tests: this one takes minutes of frames
    if !std::env::args().any(|a| a == "--bench") {
        println!("window benchmark: run it with `cargo bench --bench window`");
        return;
    }
    if Command::new("xvfb-run").arg("--help").output().is_err() {
        eprintln!("skipping the window benchmark: no xvfb-run (apt-get install xvfb xauth)");
        return;
    }
    let frames: u64 = std::env::var("WINDOW_FRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(60);
    let only = std::env::var("WINDOW_CASES").unwrap_or_default();
    // WINDOW_BIN: another build to measure, e.g. the one before a change, on the same machine
    let bin = std::env::var_os("WINDOW_BIN").map_or_else(
        || env!("CARGO_BIN_EXE_hydropos").into(),
        std::path::PathBuf::from,
    );
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/paper_damper.toml");
    let dir = tempfile::tempdir().unwrap();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "window benchmark of {}: {frames} frames a case, load average {}",
        bin.display(),
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    let runs: usize = std::env::var("WINDOW_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    println!(
        "medians over each run's frames after the first {SETTLE}, then over {runs} runs taken \
         in turn (a wall-clock mean moves with the present's stalls under Xvfb)"
    );
    for size in ["1280x800", "1920x1080"] {
        // the Modes panel (issue 22) must not cost more than 2 ms a frame: its cases beside
        // the same ones without it
        let cases: Vec<(&str, &[&str], bool)> = [
            ("playing (plots live)", &[][..], false),
            ("playing, Modes panel open", &["--modes"][..], false),
            ("paused at t = 0.1 s", &["--at", "0.1"][..], false),
            (
                "paused at t = 0.1 s, Modes panel open",
                &["--at", "0.1", "--modes"][..],
                false,
            ),
            // the panel painted every frame, as before its picture (`HYDROPOS_RETAINED=0`)
            (
                "paused at t = 0.1 s, Modes panel open, painted live",
                &["--at", "0.1", "--modes"][..],
                true,
            ),
        ]
        .into_iter()
        .filter(|(case, _, _)| {
            let name = format!("{size} {case}");
            only.is_empty() || only.split(',').any(|o| name.contains(o))
        })
        .collect();
        let xdg = dir.path().join("xdg");
        std::fs::create_dir_all(&xdg).unwrap();
        // the window for `n` frames of a case under its own virtual display
        let window = |extra: &[&str], live: bool, n: u64| {
            let mut c = Command::new("xvfb-run");
            c.args(["-a", "-s", &format!("-screen 0 {size}x24")])
                .arg(&bin)
                .arg("--scenario")
                .arg(&scenario)
                .args(extra)
                .args(["--window-size", size, "--quit-after-frames"])
                .arg(n.to_string())
                .env("XDG_RUNTIME_DIR", &xdg)
                .env("HOME", dir.path())
                .env("HYDROPOS_RETAINED", if live { "0" } else { "1" });
            c
        };
        // each run's medians, case by case: [frame, cpu, egui's raster, 3D pass] [ms]
        let mut medians: Vec<Vec<[f64; 4]>> = vec![Vec::new(); cases.len()];
        let mut pictures = vec![0usize; cases.len()];
        for _ in 0..runs {
            for (k, (case, extra, live)) in cases.iter().enumerate() {
                let csv = dir.path().join(format!("{size}-{k}.csv"));
                let out = window(extra, *live, frames)
                    .arg("--frame-stats")
                    .arg(&csv)
                    .output()
                    .unwrap();
                if !out.status.success() {
                    let err = String::from_utf8_lossy(&out.stderr);
                    println!("{size} {case}: failed ({}): {err}", out.status);
                    continue;
                }
                let (m, from_picture) = frame_medians(&csv);
                medians[k].push(m);
                pictures[k] = from_picture;
            }
        }
        for (k, (case, extra, live)) in cases.iter().enumerate() {
            let runs_of = |j: usize| median(medians[k].iter().map(|m| m[j]).collect());
            println!(
                "{size} {case}: {:.1} ms a frame (wall; {:.1} frames/s), CPU {:.1} ms (every \
                 thread), egui's pass rasterised {:.1} ms, 3D pass {:.1} ms; the Modes panel \
                 from its picture in {} of the last run's frames",
                runs_of(0),
                1e3 / runs_of(0),
                runs_of(1),
                runs_of(2),
                runs_of(3),
                pictures[k],
            );
            // --frame-stats waits for the 3D pass to time it, which the window does not do:
            // the frame rate as a user gets it is the wall time of `frames` more frames
            let wall = |n: u64| {
                let t0 = std::time::Instant::now();
                let ok = window(extra, *live, n).output().unwrap().status.success();
                ok.then(|| t0.elapsed().as_secs_f64())
            };
            match (wall(20), wall(20 + frames)) {
                (Some(a), Some(b)) if b > a => println!(
                    "{size} {case}: {:.1} frames/s untimed ({frames} frames in {:.2} s, the \
                     start and 20 frames taken off)",
                    frames as f64 / (b - a),
                    b - a
                ),
                _ => println!("{size} {case}: the untimed runs failed"),
            }
        }
    }
}

/// The frames a run takes to settle (the first layout passes, the 3D view's first picture).
const SETTLE: usize = 10;

/// A `--frame-stats` file's medians after its first frames: [frame, cpu, egui's raster,
/// 3D pass] \[ms\], and how many of those frames showed the Modes panel from its picture.
fn frame_medians(csv: &std::path::Path) -> ([f64; 4], usize) {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let rows: Vec<Vec<&str>> = lines.skip(SETTLE).map(|l| l.split(',').collect()).collect();
    let of = |name: &str| -> f64 {
        let c = col(name).unwrap();
        median(rows.iter().map(|r| r[c].parse().unwrap()).collect())
    };
    let from_picture =
        col("panel_from_picture").map_or(0, |c| rows.iter().filter(|r| r[c] == "1").count());
    (
        [
            of("frame_ms"),
            of("cpu_ms"),
            of("raster_ms"),
            of("scene3d_ms"),
        ],
        from_picture,
    )
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

//! The real window's frame rate and what each part of a frame costs, under a virtual display
//! (Xvfb; on a machine without a GPU the 3D view and egui are drawn by llvmpipe/lavapipe).
//! Runs `hydropos --frame-stats` for `WINDOW_FRAMES` frames (default 60) at 1280×800 and
//! 1920×1080, playing the paper's damper move (plots live) and paused at t = 0.1 s, each
//! with and without the Modes panel, and
//! prints frames/s, the CPU time per frame (every thread) and the breakdown; then the frame
//! rate as a user gets it, without the timing (which waits for each 3D pass to time it).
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
    for size in ["1280x800", "1920x1080"] {
        // the Modes panel (issue 22) must not cost more than 2 ms a frame: its cases beside
        // the same ones without it
        for (case, extra) in [
            ("playing (plots live)", &[][..]),
            ("playing, Modes panel open", &["--modes"][..]),
            ("paused at t = 0.1 s", &["--at", "0.1"][..]),
            (
                "paused at t = 0.1 s, Modes panel open",
                &["--at", "0.1", "--modes"][..],
            ),
        ] {
            let name = format!("{size} {case}");
            if !only.is_empty() && !only.split(',').any(|o| name.contains(o)) {
                continue;
            }
            let csv = dir.path().join(format!("{size}-{}.csv", extra.join("_")));
            let xdg = dir.path().join("xdg");
            std::fs::create_dir_all(&xdg).unwrap();
            // the window for `n` frames of this case under its own virtual display
            let window = |n: u64| {
                let mut c = Command::new("xvfb-run");
                c.args(["-a", "-s", &format!("-screen 0 {size}x24")])
                    .arg(&bin)
                    .arg("--scenario")
                    .arg(&scenario)
                    .args(extra)
                    .args(["--window-size", size, "--quit-after-frames"])
                    .arg(n.to_string())
                    .env("XDG_RUNTIME_DIR", &xdg)
                    .env("HOME", dir.path());
                c
            };
            let out = window(frames)
                .arg("--frame-stats")
                .arg(&csv)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            match err.lines().find_map(|l| l.strip_prefix("frame stats: ")) {
                Some(summary) if out.status.success() => println!("{name}: {summary}"),
                _ => println!("{name}: failed ({}): {err}", out.status),
            }
            // --frame-stats waits for the 3D pass to time it, which the window does not do:
            // the frame rate as a user gets it is the wall time of `frames` more frames
            let wall = |n: u64| {
                let t0 = std::time::Instant::now();
                let ok = window(n).output().unwrap().status.success();
                ok.then(|| t0.elapsed().as_secs_f64())
            };
            match (wall(20), wall(20 + frames)) {
                (Some(a), Some(b)) if b > a => println!(
                    "{name}: {:.1} frames/s untimed ({frames} frames in {:.2} s, the start \
                     and 20 frames taken off)",
                    frames as f64 / (b - a),
                    b - a
                ),
                _ => println!("{name}: the untimed runs failed"),
            }
        }
    }
}

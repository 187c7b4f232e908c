//! `hydropos render` from the command line: stills, frame sequences and refused input.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::hydropos;

use std::process::Command;

/// Renders the paper's move as 64x36 frames, 0.1 s of simulated time apart, into `out`
/// (with `extra` arguments); returns stderr.
fn render_paper_frames(out: &std::path::Path, extra: &[&str]) -> String {
    let mut args = vec![
        "render",
        "--scenario",
        "assets/scenarios/paper_no_damper.toml",
        "--size",
        "64x36",
        "--fps",
        "10",
        "--time-scale",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let (code, err) = hydropos(&args);
    assert_eq!(code, 0, "{err}");
    err
}

#[test]
fn a_still_and_a_frame_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let still = dir.path().join("still.png");
    let (code, err) = hydropos(&[
        "render",
        "--scenario",
        "assets/scenarios/paper_no_damper.toml",
        "--at",
        "0.05",
        "--size",
        "160x90",
        "--camera",
        "isometric",
        "--out",
        still.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let img = image::open(&still).unwrap();
    assert_eq!((img.width(), img.height()), (160, 90));

    let frames = dir.path().join("frames");
    let err = render_paper_frames(&frames, &[]);
    // 0.3 s at 0.1 s per frame: t = 0, 0.1, 0.2, 0.3
    let n = std::fs::read_dir(&frames).unwrap().count();
    assert_eq!(n, 4, "{err}");
    assert!(frames.join("frame_00003.png").is_file());
}

#[test]
fn bad_input_is_refused_with_what_is_allowed() {
    let (code, err) = hydropos(&[
        "render",
        "--scenario",
        "assets/scenarios/paper_no_damper.toml",
        "--size",
        "big",
        "--out",
        "x.png",
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("--size") && err.contains("WIDTHxHEIGHT"),
        "{err}"
    );
    let (code, err) = hydropos(&[
        "render",
        "--scenario",
        "assets/scenarios/paper_no_damper.toml",
        "--camera",
        "top",
        "--out",
        "x.png",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("section, isometric, damper"), "{err}");
    let (code, err) = hydropos(&[
        "render",
        "--scenario",
        "assets/scenarios/paper_no_damper.toml",
        "--at",
        "5",
        "--out",
        "x.png",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("--at 5") && err.contains("[0, 0.3]"), "{err}");
    let (code, err) = hydropos(&["render", "--scenario", "no/such.toml", "--out", "x.png"]);
    assert_eq!(code, 1);
    assert!(err.contains("no/such.toml"), "{err}");
}

// WGPU_BACKEND=metal leaves wgpu no backend on Linux: the same path as a machine without
// any GPU driver (elsewhere metal may be there, so the test is Linux's)
#[cfg(target_os = "linux")]
#[test]
fn without_an_adapter_the_message_names_the_package() {
    let out = Command::new(env!("CARGO_BIN_EXE_hydropos"))
        .args([
            "render",
            "--scenario",
            "assets/scenarios/paper_no_damper.toml",
            "--at",
            "0",
            "--out",
            "never.png",
        ])
        .env("WGPU_BACKEND", "metal")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run hydropos");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("no usable GPU adapter"), "{err}");
    assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn render_record_saves_the_same_run_as_a_recording() {
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames");
    let rrd = dir.path().join("render.rrd");
    render_paper_frames(&frames, &["--record", rrd.to_str().unwrap()]);
    let rb = hydropos::record::readback::read_rrd(&rrd).unwrap();
    let z = rb.series("signals/z");
    // every 1e-4 s from 0 to 0.3 s, whatever the frame rate
    assert_eq!(
        z.len(),
        3001,
        "entities {:?}",
        rb.entities.keys().collect::<Vec<_>>()
    );
    assert!((z[0].1 - 0.04).abs() < 1e-12);
    assert!(
        z[3000].1.abs() < 2e-3,
        "the piston reached target 1: {}",
        z[3000].1
    );
    let log: Vec<&String> = rb.entities.values().flat_map(|e| e.texts.iter()).collect();
    assert!(log.iter().any(|t| t.contains("valve I open")), "{log:?}");

    // The move's quality factors at its end, as the batch runner finds them (one run driver
    // for both: the frames do not change the solver's steps).
    let params = hydropos::model::Params::paper().unwrap();
    let sc = hydropos::scenario::builtin("paper_no_damper.toml").unwrap();
    let batch = hydropos::run::run_scenario(
        &params,
        &sc,
        hydropos::sim::SimConfig::default(),
        None,
        &mut hydropos::run::Log::default(),
    )
    .unwrap();
    let f = &batch.moves[0].factors;
    for (name, expect, tol) in [
        ("overshoot_pct", f.overshoot_pct, 0.01),
        ("setting_time_ms", f.setting_time_ms, 0.05),
        ("time_constant_ms", f.time_constant_ms, 0.05),
        ("deviation_mm", f.deviation_mm, 1e-3),
    ] {
        let s = rb.series(&format!("quality/{name}"));
        assert_eq!(s.len(), 1, "quality/{name}");
        assert!((s[0].0 - 0.3).abs() < 1e-9, "logged at the move's end");
        assert!(
            (s[0].1 - expect).abs() <= tol,
            "quality/{name}: {} vs {expect}",
            s[0].1
        );
    }
}

#[test]
fn ctrl_c_ends_a_frame_sequence_with_its_frames_and_recording_intact() {
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames");
    let rrd = dir.path().join("render.rrd");
    // 0.3 s at 1/100x and 30 fps: 901 frames, far more than are drawn before the signal.
    let child = Command::new(env!("CARGO_BIN_EXE_hydropos"))
        .args([
            "render",
            "--scenario",
            "assets/scenarios/paper_no_damper.toml",
            "--size",
            "32x18",
            "--time-scale",
            "0.01",
            "--out",
            frames.to_str().unwrap(),
            "--record",
            rrd.to_str().unwrap(),
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let count = || std::fs::read_dir(&frames).map_or(0, |d| d.count());
    while count() < 5 {
        assert!(start.elapsed().as_secs() < 120, "no frames appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let written = count();
    assert!(
        err.contains(&format!(
            "interrupted (Ctrl-C or SIGTERM) after {written} of 901 frames"
        )),
        "{written} frames: {err}"
    );
    assert!(frames
        .join(format!("frame_{:05}.png", written - 1))
        .is_file());
    // The recording was flushed and closed: complete up to where the frames stopped.
    let rb = hydropos::record::readback::read_rrd(&rrd).unwrap();
    assert!(rb.truncated.is_none(), "{:?}", rb.truncated);
    let z = rb.series("signals/z");
    let t_last = z.last().unwrap().0;
    assert!(t_last > 0.0 && t_last < 0.3, "t_last {t_last}");
}

/// A render without XDG_RUNTIME_DIR (CI, ssh, containers) says only what it wrote: the
/// Wayland probe's "XDG_RUNTIME_DIR is invalid or not set" was printed twice on every render.
#[test]
fn a_render_without_a_runtime_dir_prints_no_wayland_noise() {
    let dir = tempfile::tempdir().unwrap();
    let still = dir.path().join("still.png");
    let o = Command::new(env!("CARGO_BIN_EXE_hydropos"))
        .args([
            "render",
            "--scenario",
            "assets/scenarios/paper_no_damper.toml",
            "--at",
            "0.1",
            "--size",
            "64x36",
            "--out",
            still.to_str().unwrap(),
        ])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
    assert_eq!(err.lines().count(), 1, "one line, what was written: {err}");
    assert!(err.starts_with("wrote "), "{err}");
}

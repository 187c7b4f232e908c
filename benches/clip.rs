//! Clips: frames per second of `hydropos render --video` for the paper's damper move (181
//! frames at 1280×720), GIF and MP4, without and with `--overlay`, drawn as clips are by
//! default (no multisampling on a software rasteriser, 4× on a GPU) and with `--samples 4`
//! (the default before: 4× everywhere). Each figure is the program's own last line (frames
//! over the clip's wall time, encoding included). Run with `cargo bench --bench clip`; MP4
//! rows need `ffmpeg` on PATH.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

fn main() {
    // `cargo test --all-targets` runs benches once as tests: this one takes minutes
    if !std::env::args().any(|a| a == "--bench") {
        println!("clip benchmark: run it with `cargo bench --bench clip`");
        return;
    }
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/paper_damper.toml");
    let dir = tempfile::tempdir().unwrap();
    let ffmpeg = Command::new("ffmpeg").arg("-version").output().is_ok();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "clip benchmark: paper's damper move, 1280x720, load average {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    for (ext, overlay, samples) in [
        ("gif", false, None),
        ("gif", true, None),
        ("mp4", false, None),
        ("mp4", true, None),
        ("gif", false, Some("4")),
        ("gif", true, Some("4")),
        ("mp4", false, Some("4")),
        ("mp4", true, Some("4")),
    ] {
        let name = format!(
            "{ext}{}{}",
            if overlay { " --overlay" } else { "" },
            samples.map_or(String::new(), |s| format!(" --samples {s}"))
        );
        if ext == "mp4" && !ffmpeg {
            println!("{name}: skipped (no ffmpeg on PATH)");
            continue;
        }
        let out = dir.path().join(format!("clip.{ext}"));
        let _ = std::fs::remove_file(&out);
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_hydropos"));
        cmd.arg("render")
            .arg("--scenario")
            .arg(&scenario)
            .args(["--size", "1280x720", "--video"])
            .arg(&out);
        if overlay {
            cmd.arg("--overlay");
        }
        if let Some(s) = samples {
            cmd.args(["--samples", s]);
        }
        let o = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        match err
            .lines()
            .rev()
            .find_map(|l| l.split("MB; ").nth(1).map(|s| s.trim_end_matches(')')))
        {
            Some(figure) if o.status.success() => println!("{name}: {figure}"),
            _ => println!("{name}: failed ({}): {err}", o.status),
        }
    }
}

//! Benchmark: `hydropos simulate` of the paper's move with and without `--record`.
//! Run with `cargo bench --bench record` (or `cargo bench --profile dev --bench record` to skip
//! the long release build); it prints the wall times (median of 5 runs each), their ratio
//! against the goal of at most 1.2 and the file size per simulated second, and the peak memory
//! of recording the tour over 30, 300 and 1000 simulated seconds. Under `cargo test`
//! it does nothing: speed is reported, never asserted.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;
use std::time::{Duration, Instant};

fn time_run(extra: &[&str]) -> Duration {
    time_scenario("assets/scenarios/paper_no_damper.toml", extra)
}

fn time_scenario(scenario: &str, extra: &[&str]) -> Duration {
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_hydropos"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["simulate", "--scenario", scenario])
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    start.elapsed()
}

/// Resident memory of this process [MB].
fn rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1)?.parse::<f64>().ok())
        .map_or(f64::NAN, |pages| pages * 4096.0 / 1e6)
}

/// A long recording fed as fast as the recorder takes it (lossless, no footer, every sample
/// moving the piston and changing a pressure): the memory it holds as it goes.
fn long_recording_memory(path: &std::path::Path) {
    use hydropos::model::geometry::Target;
    use hydropos::model::Params;
    use hydropos::record::{RecordOptions, Recorder};
    use hydropos::sim::{SimConfig, Simulation, Snapshot};
    let params = Params::paper().unwrap();
    let sim = Simulation::at_rest(params.clone(), Target::T3, false, SimConfig::default()).unwrap();
    let base = sim.snapshot();
    let opts = RecordOptions {
        file: Some(path.to_path_buf()),
        name: "memory".into(),
        footer: false,
        lossless: true,
        ..RecordOptions::default()
    };
    let before = rss_mb();
    let scene = std::sync::Arc::new(hydropos::scene::SceneMeshes::build(&params));
    let mut rec = Recorder::start(&opts, &params, None, scene).unwrap();
    let start = Instant::now();
    let mut line = Vec::new();
    for k in 0..=600_000u32 {
        let t = f64::from(k) * 1e-4;
        let mut s = Snapshot { t, ..base };
        s.state.z += 1e-3 * (t * 10.0).sin();
        s.state.p1 += 1e5 * (t * 3.0).sin();
        rec.sample(&s);
        if k % 100_000 == 0 && k > 0 {
            line.push(format!("{:.0} MB at {t:.0} s", rss_mb() - before));
        }
    }
    let st = rec.finish();
    println!(
        "memory: 60 s simulated (6e5 samples) recorded in {:.1} s: {} above the start; \
         {:.1} MB written, {} dropped",
        start.elapsed().as_secs_f64(),
        line.join(", "),
        st.bytes as f64 / 1e6,
        st.dropped
    );
}

/// Peak resident memory [MB] and wall time of one `hydropos simulate` of the tour over
/// `duration` seconds with `--record` (issue 23: at most 60 MB however long the run), and the
/// file's size [bytes]. The peak is the child's own (`wait4`'s `ru_maxrss`).
fn recording_peak(dir: &std::path::Path, duration: &str) -> (f64, Duration, u64) {
    let rrd = dir.join(format!("long_{duration}.rrd"));
    let start = Instant::now();
    // reaped by `wait4` below, for its resource usage (std's wait does not give it)
    #[allow(clippy::zombie_processes)]
    let child = Command::new(env!("CARGO_BIN_EXE_hydropos"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "simulate",
            "--scenario",
            "assets/scenarios/tour_all_positions.toml",
        ])
        .args(["--duration", duration, "--max-rows", "20000000", "--record"])
        .arg(&rrd)
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let pid = i32::try_from(child.id()).unwrap();
    let mut status = 0;
    // SAFETY: zeroed rusage is a valid value, and the pointers live across the call.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall = start.elapsed();
    assert_eq!(r, pid, "wait4: {}", std::io::Error::last_os_error());
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "status {status}"
    );
    let bytes = std::fs::metadata(&rrd).unwrap().len();
    std::fs::remove_file(&rrd).unwrap();
    // ru_maxrss is in KiB on Linux
    (usage.ru_maxrss as f64 * 1024.0 / 1e6, wall, bytes)
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    if !std::env::args().any(|a| a == "--bench") {
        println!("record benchmark: run it with `cargo bench --bench record`");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("bench.rrd");
    let rrd_s = rrd.to_str().unwrap().to_string();
    let csv = dir.path().join("bench.csv");
    let csv_s = csv.to_str().unwrap().to_string();
    // Without --record the run samples nothing; the fair baseline samples the same grid into
    // a CSV, so both are shown.
    let (mut bare, mut with_csv, mut rec) = (vec![], vec![], vec![]);
    for _ in 0..5 {
        bare.push(time_run(&[]));
        with_csv.push(time_run(&["--csv", &csv_s]));
        rec.push(time_run(&["--record", &rrd_s]));
    }
    let (bare, with_csv, rec) = (median(bare), median(with_csv), median(rec));
    let bytes = std::fs::metadata(&rrd).unwrap().len();
    // The fixed part (meshes, documents, layout: a run of one sample) and the part per
    // simulated second (a 10 s tour of the four targets).
    let tiny = median(
        (0..3)
            .map(|_| time_run(&["--duration", "0.0001", "--record", &rrd_s]))
            .collect(),
    );
    let tiny_bytes = std::fs::metadata(&rrd).unwrap().len();
    let tour = "assets/scenarios/tour_all_positions.toml";
    let long = |extra: &[&str]| {
        let args: Vec<&str> = ["--duration", "10"].iter().chain(extra).copied().collect();
        median((0..3).map(|_| time_scenario(tour, &args)).collect())
    };
    let (long_bare, long_csv, long_rec) = (
        long(&[]),
        long(&["--csv", &csv_s]),
        long(&["--record", &rrd_s]),
    );
    let long_bytes = std::fs::metadata(&rrd).unwrap().len();
    println!(
        "fixed: {:.3} s and {} bytes for a one-sample run; 10 s tour of the four targets: {:.3} s without, \
         {:.3} s with --csv, {:.3} s with --record (ratios {:.2} and {:.2} against the bare run, \
         {:.2} against --csv), {:.1} KiB per simulated second beyond the fixed part",
        tiny.as_secs_f64(),
        tiny_bytes,
        long_bare.as_secs_f64(),
        long_csv.as_secs_f64(),
        long_rec.as_secs_f64(),
        long_csv.as_secs_f64() / long_bare.as_secs_f64(),
        long_rec.as_secs_f64() / long_bare.as_secs_f64(),
        long_rec.as_secs_f64() / long_csv.as_secs_f64(),
        (long_bytes - tiny_bytes) as f64 / 1024.0 / 10.0
    );
    let ratio = rec.as_secs_f64() / bare.as_secs_f64();
    println!(
        "paper move (0.3 s simulated, samples every 1e-4 s): without --record {:.3} s, \
         with --csv {:.3} s, with --record {:.3} s, ratio {:.3} (against --csv {:.3}); \
         file {} bytes = {:.1} KiB per simulated second",
        bare.as_secs_f64(),
        with_csv.as_secs_f64(),
        rec.as_secs_f64(),
        ratio,
        rec.as_secs_f64() / with_csv.as_secs_f64(),
        bytes,
        bytes as f64 / 1024.0 / 0.3
    );
    println!(
        "goal: ratio at most 1.2 -> {}",
        if ratio <= 1.2 { "met" } else { "not met" }
    );
    long_recording_memory(&dir.path().join("memory.rrd"));
    for duration in ["30", "300", "1000"] {
        let (mb, wall, bytes) = recording_peak(dir.path(), duration);
        println!(
            "simulate --record of the tour over {duration} s simulated: peak resident memory \
             {mb:.1} MB (goal at most 60 MB -> {}), {:.1} s wall, file {:.1} MB = {:.2} MB per \
             simulated second",
            if mb <= 60.0 { "met" } else { "not met" },
            wall.as_secs_f64(),
            bytes as f64 / 1e6,
            bytes as f64 / 1e6 / duration.parse::<f64>().unwrap()
        );
    }
}

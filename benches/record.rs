//! Benchmark: `hydropos simulate` of the paper's move with and without `--record`.
//! Run with `cargo bench --bench record` (or `cargo bench --profile dev --bench record` to skip
//! the long release build); it prints the wall times (median of 5 runs each), their ratio
//! against the goal of at most 1.2 and the file size per simulated second. Under `cargo test`
//! it does nothing: speed is reported, never asserted.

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
    let long_bare = time_scenario(tour, &["--duration", "10"]);
    let long_rec = time_scenario(tour, &["--duration", "10", "--record", &rrd_s]);
    let long_bytes = std::fs::metadata(&rrd).unwrap().len();
    println!(
        "fixed: {:.3} s and {} bytes for a one-sample run; 10 s tour: {:.3} s without, {:.3} s with --record \
         ({:.3} s of recording per simulated second), {:.1} KiB per simulated second beyond the fixed part",
        tiny.as_secs_f64(),
        tiny_bytes,
        long_bare.as_secs_f64(),
        long_rec.as_secs_f64(),
        (long_rec.as_secs_f64() - long_bare.as_secs_f64()) / 10.0,
        (long_bytes - tiny_bytes) as f64 / 1024.0 / 10.0
    );
    let ratio = rec.as_secs_f64() / bare.as_secs_f64();
    println!(
        "paper move (0.3 s simulated, samples every 1e-4 s): without --record {:.3} s, \
         with --csv {:.3} s, with --record {:.3} s, ratio {:.3}; file {} bytes = {:.1} KiB per simulated second",
        bare.as_secs_f64(),
        with_csv.as_secs_f64(),
        rec.as_secs_f64(),
        ratio,
        bytes,
        bytes as f64 / 1024.0 / 0.3
    );
    println!(
        "goal: ratio at most 1.2 -> {}",
        if ratio <= 1.2 { "met" } else { "not met" }
    );
}

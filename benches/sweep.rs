//! Benchmark: `hydropos sweep` of the paper's damper move on one thread and on every core,
//! and one whole `hydropos simulate` process of the same move.
//!
//! Run with `cargo bench --bench sweep` (or `cargo bench --profile dev --bench sweep` to skip
//! the long release build). It prints the wall time of a sweep of `RUNS` runs (default 1000,
//! `SWEEP_RUNS=N` to change) with `--jobs 1` and without `--jobs` (every core), the runs per
//! second and per core, the speed-up, and the median wall time of 21 `simulate` processes.
//! Under `cargo test` it does nothing: speed is reported, never asserted.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;
use std::time::{Duration, Instant};

const SCENARIO: &str = "assets/scenarios/paper_damper.toml";

fn hydropos(args: &[&str]) -> Duration {
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_hydropos"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap();
    let took = start.elapsed();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    took
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    if !std::env::args().any(|a| a == "--bench") {
        println!("sweep benchmark: run it with `cargo bench --bench sweep`");
        return;
    }
    let runs: usize = std::env::var("SWEEP_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // F_c over ±20 %: every run a different move, none failing.
    let vary = format!("F_c=80:120:{runs}");
    let sweep = |jobs: Option<&str>| {
        let mut args = vec![
            "sweep",
            "--scenario",
            SCENARIO,
            "--vary",
            vary.as_str(),
            "--json",
        ];
        if let Some(j) = jobs {
            args.extend(["--jobs", j]);
        }
        hydropos(&args)
    };
    let one = sweep(Some("1"));
    let all = sweep(None);
    let rate = |d: Duration| runs as f64 / d.as_secs_f64();
    println!("sweep of {runs} runs of {SCENARIO} (F_c = 80..120 N):");
    println!(
        "  --jobs 1:          {:8.3} s  {:7.0} runs/s",
        one.as_secs_f64(),
        rate(one)
    );
    println!(
        "  every core ({cores}):  {:8.3} s  {:7.0} runs/s  {:6.0} runs/s per core",
        all.as_secs_f64(),
        rate(all),
        rate(all) / cores as f64
    );
    println!(
        "  speed-up:          {:8.2}x on {cores} cores",
        one.as_secs_f64() / all.as_secs_f64()
    );
    let simulate = median(
        (0..21)
            .map(|_| hydropos(&["simulate", "--scenario", SCENARIO]))
            .collect(),
    );
    let version = median((0..21).map(|_| hydropos(&["--version"])).collect());
    println!(
        "one `hydropos simulate` process of the move: {:.2} ms wall (median of 21); `hydropos --version`: {:.2} ms",
        simulate.as_secs_f64() * 1e3,
        version.as_secs_f64() * 1e3
    );
}

//! `hydropos modes` and `hydropos spectrum` (issue 22): their outputs, and each class of bad
//! input refused clearly with a non-zero exit and no panic.
// A test that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{run, stderr, text};

use std::process::Output;

const DAMPER: &str = "assets/scenarios/paper_damper.toml";

fn fails_with(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "expected exit 1; stderr: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "message lacks {n:?}: {err}");
    }
}

fn ok_json(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_str(&text(&o.stdout)).unwrap()
}

#[test]
fn modes_at_an_instant_as_json_and_as_a_table() {
    let v = ok_json(&["modes", "--scenario", DAMPER, "--at", "0.05", "--json"]);
    assert_eq!(v["t"], 0.05);
    assert_eq!(v["friction"], "sliding-");
    assert_eq!(v["damper"], true);
    let modes = v["modes"].as_array().unwrap();
    // 11 states, sliding: every eigenvalue once, pairs counted twice
    let n: usize = modes
        .iter()
        .map(|m| {
            if m["im"].as_f64().unwrap() > 0.0 {
                2
            } else {
                1
            }
        })
        .sum();
    assert_eq!(n, 11);
    for m in modes {
        for k in ["re", "im", "freq_hz", "zeta", "tau_s", "name"] {
            assert!(!m[k].is_null(), "{k} missing in {m}");
        }
        let sum: f64 = m["participation"]
            .as_object()
            .unwrap()
            .values()
            .map(|s| s.as_f64().unwrap())
            .sum();
        assert!((sum - 1.0).abs() < 1e-9, "{m}");
    }
    assert!(modes
        .iter()
        .any(|m| m["name"] == "damper spool"
            && (100.0..140.0).contains(&m["freq_hz"].as_f64().unwrap())));
    let o = run(&["modes", "--scenario", DAMPER, "--at", "0.05"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = text(&o.stdout);
    assert!(
        t.contains("sliding-") && t.contains("damper spool") && t.contains("zeta"),
        "{t}"
    );
}

#[test]
fn modes_along_a_run_are_tracked() {
    let o = run(&[
        "modes",
        "--scenario",
        DAMPER,
        "--from",
        "0.04",
        "--to",
        "0.06",
        "--every",
        "0.005",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = text(&o.stdout);
    let mut lines = t.lines();
    assert_eq!(
        lines.next(),
        Some("t,track,friction,damper,re,im,freq_hz,zeta,tau_s,dominant,name")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let instants: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(instants.len(), 5, "{t}");
    // the spool's mode keeps its track along the sliding piece
    let spool: std::collections::BTreeSet<&str> = rows
        .iter()
        .filter(|r| r[10] == "damper spool")
        .map(|r| r[1])
        .collect();
    assert_eq!(spool.len(), 1, "{t}");
    let v = ok_json(&[
        "modes",
        "--scenario",
        DAMPER,
        "--from",
        "0",
        "--to",
        "0.002",
        "--every",
        "0.001",
        "--json",
    ]);
    assert_eq!(v["instants"].as_array().unwrap().len(), 3);
    assert!(v["instants"][0]["modes"][0]["track"].is_u64());
}

#[test]
fn modes_refuse_instants_outside_the_run_and_bad_rows() {
    fails_with(
        &run(&["modes", "--scenario", DAMPER, "--at", "0.5"]),
        &["--at 0.5 s is not allowed", "[0, 0.3] s"],
    );
    fails_with(
        &run(&["modes", "--scenario", DAMPER, "--at", "-1"]),
        &["--at -1 s is not allowed"],
    );
    fails_with(
        &run(&["modes", "--scenario", DAMPER]),
        &["--at T", "--from T0 --to T1 --every DT"],
    );
    for every in ["0", "-0.001", "nan"] {
        fails_with(
            &run(&[
                "modes",
                "--scenario",
                DAMPER,
                "--from",
                "0",
                "--to",
                "0.1",
                "--every",
                every,
            ]),
            &["--every", "not allowed", "positive interval"],
        );
    }
    fails_with(
        &run(&[
            "modes",
            "--scenario",
            DAMPER,
            "--from",
            "0",
            "--to",
            "0.3",
            "--every",
            "1e-9",
        ]),
        &["--every 0.000000001 s is not allowed", "at most 100000"],
    );
    fails_with(
        &run(&[
            "modes",
            "--scenario",
            DAMPER,
            "--from",
            "0.2",
            "--to",
            "0.1",
            "--every",
            "0.01",
        ]),
        &["--to 0.1 s is not allowed", "before --from"],
    );
}

#[test]
fn spectrum_of_a_run_has_the_model_s_modes_beside_the_fitted_ones() {
    let v = ok_json(&[
        "spectrum",
        "--scenario",
        DAMPER,
        "--signal",
        "p1_minus_p2",
        "--from",
        "0.25",
        "--to",
        "0.3",
        "--json",
    ]);
    assert_eq!(v["signal"], "p1_minus_p2");
    assert_eq!(v["unit"], "Pa");
    assert_eq!(v["sample_dt"], 1e-5);
    let f = v["freq_hz"].as_array().unwrap();
    assert_eq!(f.len(), v["amplitude"].as_array().unwrap().len());
    assert!(v["peaks"].is_array() && v["modes"].is_array());
    assert_eq!(v["model_modes"]["t"], 0.25);
    assert!(!v["model_modes"]["modes"].as_array().unwrap().is_empty());
}

#[test]
fn spectrum_refuses_unknown_signals_short_windows_and_missing_columns() {
    fails_with(
        &run(&["spectrum", "--scenario", DAMPER, "--signal", "pq"]),
        &["--signal `pq` is not allowed", "p1_minus_p2", "v_z"],
    );
    fails_with(
        &run(&[
            "spectrum",
            "--scenario",
            DAMPER,
            "--signal",
            "p1",
            "--from",
            "0.1",
            "--to",
            "0.1001",
        ]),
        &["holds 11 samples", "at least 16"],
    );
    fails_with(
        &run(&[
            "spectrum",
            "--scenario",
            DAMPER,
            "--signal",
            "p1",
            "--from",
            "0.1",
            "--to",
            "0.5",
        ]),
        &["--to 0.5 s is not allowed", "[0, 0.3] s"],
    );
    fails_with(
        &run(&[
            "spectrum",
            "--measured",
            "tests/data/rig_no_damper.csv",
            "--signal",
            "y",
        ]),
        &["--signal y", "has no such column", "it has t and"],
    );
    // a missing source is clap's usage error (exit 2), naming both choices
    let o = run(&["spectrum", "--signal", "p1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("<--scenario <FILE>|--measured <FILE.csv>>"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn spectrum_of_a_measurement() {
    let v = ok_json(&[
        "spectrum",
        "--measured",
        "tests/data/rig_no_damper.csv",
        "--signal",
        "z",
        "--json",
    ]);
    assert_eq!(v["signal"], "z");
    assert!(v["model_modes"].is_null());
    assert!(
        (v["sample_dt"].as_f64().unwrap() - 1e-3).abs() < 1e-9,
        "{}",
        v["sample_dt"]
    );
}

#[test]
fn spectrum_plot_is_a_png_and_an_unwritable_one_is_refused_first() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("s.png");
    let o = run(&[
        "spectrum",
        "--scenario",
        DAMPER,
        "--signal",
        "p1_minus_p2",
        "--from",
        "0",
        "--to",
        "0.02",
        "--window",
        "rect",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (1400, 600));
    let bad = dir.path().join("no/such/folder/s.png");
    fails_with(
        &run(&[
            "spectrum",
            "--scenario",
            DAMPER,
            "--signal",
            "p1",
            "--plot",
            bad.to_str().unwrap(),
        ]),
        &["--plot"],
    );
}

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

/// The oscillating mode whose name starts with `name` in a JSON mode list.
fn freq_of(modes: &serde_json::Value, name: &str) -> f64 {
    modes
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["im"].as_f64().unwrap() > 0.0 && m["name"].as_str().unwrap().starts_with(name))
        .unwrap_or_else(|| panic!("no oscillating {name} mode in {modes}"))["freq_hz"]
        .as_f64()
        .unwrap()
}

#[test]
fn the_root_locus_holds_the_modes_at_the_given_value_and_moves_them_as_physics_says() {
    const NO_DAMPER: &str = "assets/scenarios/paper_no_damper.toml";
    let at = ok_json(&["modes", "--scenario", NO_DAMPER, "--at", "0.05", "--json"]);
    // the paper's m = 12 kg is the second of 6, 12, 18, 24
    let v = ok_json(&[
        "modes",
        "--scenario",
        NO_DAMPER,
        "--at",
        "0.05",
        "--vary",
        "m=6:24:4",
        "--json",
    ]);
    assert_eq!(v["t"], 0.05);
    assert_eq!(v["vary"]["name"], "m");
    assert_eq!(v["vary"]["unit"], "kg");
    assert_eq!(v["paper_value"], 12.0);
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    assert_eq!(points[1]["value"], 12.0);
    for (got, want) in [
        (&points[1]["modes"], &at["modes"]),
        (&v["paper"], &at["modes"]),
    ] {
        let (g, w) = (got.as_array().unwrap(), want.as_array().unwrap());
        assert_eq!(g.len(), w.len());
        for (a, b) in g.iter().zip(w) {
            for k in ["re", "im", "freq_hz", "zeta", "name"] {
                assert_eq!(a[k], b[k], "{k}: {a} vs {b}");
            }
        }
    }
    // a heavier piston lowers the chamber 1 + conduit mode (the piston's share of its
    // stiffness falls) and the positioning loop's
    let f: Vec<f64> = points
        .iter()
        .map(|p| freq_of(&p["modes"], "chamber pressure p1"))
        .collect();
    assert!(f.windows(2).all(|w| w[1] < w[0]), "{f:?}");
    // the conduit's oil column on chamber 2: ω ≈ 1/√(I_l·C2), so 4× I_l about halves it
    let v = ok_json(&[
        "modes",
        "--scenario",
        NO_DAMPER,
        "--at",
        "0.05",
        "--vary",
        "I_l=1e8:4e8:2",
        "--json",
    ]);
    let f: Vec<f64> = v["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| freq_of(&p["modes"], "chamber pressure p2"))
        .collect();
    let ratio = f[0] / f[1];
    assert!((1.7..2.3).contains(&ratio), "{f:?}: ratio {ratio}");
    // damper off and on: the spool's mode appears
    let v = ok_json(&[
        "modes",
        "--scenario",
        DAMPER,
        "--at",
        "0.05",
        "--vary",
        "damper",
        "--json",
    ]);
    let p = v["points"].as_array().unwrap();
    assert_eq!(
        (p[0]["damper"].clone(), p[1]["damper"].clone()),
        (false.into(), true.into())
    );
    let named = |k: usize| {
        p[k]["modes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m["name"] == "damper spool")
    };
    assert!(!named(0) && named(1), "{v}");
}

#[test]
fn the_root_locus_draws_a_pole_map_and_refuses_bad_ranges() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("locus.png");
    let o = run(&[
        "modes",
        "--scenario",
        DAMPER,
        "--at",
        "0.05",
        "--vary",
        "R_td=1e8:1e11:7:log",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = text(&o.stdout);
    assert!(t.starts_with("R_td,track,friction,damper,re,im"), "{t}");
    // 11 eigenvalues per value, a complex pair on one line
    let values: std::collections::BTreeSet<&str> = t
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(values.len(), 7, "{t}");
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (1400, 900));
    // a second run refuses to overwrite nothing but an input; the scenario is an input
    fails_with(
        &run(&[
            "modes",
            "--scenario",
            DAMPER,
            "--at",
            "0.05",
            "--vary",
            "m=1:2:2",
            "--plot",
            DAMPER,
        ]),
        &["--plot"],
    );
    for (arg, needles) in [
        (
            "foo=1:2:3",
            &["--vary foo=1:2:3", "unknown parameter `foo`", "R_td"][..],
        ),
        ("m=3:1:3", &["LO = 3 must be below HI = 1"][..]),
        ("m=1:3:1", &["N = 1 is not allowed", "2 to 1000"][..]),
        ("m=1:3:x", &["N `x`"][..]),
        ("m=-1:3:4", &["`m` = -1 kg is not allowed", "> 0"][..]),
        ("m=0:3:4:log", &["a log range needs LO > 0"][..]),
        ("m", &["no range"][..]),
        ("damper=on:off", &["`damper` (off, then on)"][..]),
    ] {
        fails_with(
            &run(&["modes", "--scenario", DAMPER, "--at", "0.05", "--vary", arg]),
            needles,
        );
    }
    // --vary needs --at
    let o = run(&["modes", "--scenario", DAMPER, "--vary", "m=1:2:2"]);
    assert!(!o.status.success());
}

#[test]
fn four_estimates_of_the_main_mode_agree_where_they_should_and_say_why_not() {
    let v = ok_json(&[
        "modes",
        "--scenario",
        DAMPER,
        "--at",
        "0",
        "--estimates",
        "--json",
    ]);
    let f = |k: &str| {
        v[k]["freq_hz"]
            .as_f64()
            .unwrap_or_else(|| panic!("{k}: {v}"))
    };
    let (wh, eig, peak, dec) = (
        f("hydraulic_natural"),
        f("eigenvalue"),
        f("spectrum_peak"),
        f("log_decrement"),
    );
    // the chamber 1 + conduit mode rings above the closed-chamber ω_h, by less than 3×
    assert!((1.0..3.0).contains(&(eig / wh)), "{v}");
    // the run rings at the linearised mode: the peak and the log decrement within 10 %
    assert!((peak / eig - 1.0).abs() < 0.1, "{v}");
    assert!((dec / eig - 1.0).abs() < 0.1, "{v}");
    let zeta = v["log_decrement"]["zeta"].as_f64().unwrap();
    assert!((0.15..0.5).contains(&zeta), "{v}");
    // V2 at target 3 (z = 40 mm) is chamber 2's dead volume C_min·E_c
    let v2 = v["hydraulic_natural"]["v2"].as_f64().unwrap();
    assert!((v2 / (8.5e-15 * 8.95e8) - 1.0).abs() < 1e-9, "{v2}");
    assert!(v["differences"].as_str().unwrap().contains("ω_h"), "{v}");
    assert_eq!(v["positioning_loop"]["oscillates"], false);
    assert!(v["stick_slip"].is_null(), "{v}");
    // the table says the same in words
    let o = run(&["modes", "--scenario", DAMPER, "--at", "0", "--estimates"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = text(&o.stdout);
    for needle in [
        "textbook ω_h",
        "two-chamber form",
        "log decrement",
        "where and why",
        "positioning loop: z does not oscillate",
    ] {
        assert!(t.contains(needle), "{needle}: {t}");
    }
    fails_with(
        &run(&["modes", "--scenario", DAMPER, "--at", "0.3", "--estimates"]),
        &["--window", "fewer than 16 samples"],
    );
    fails_with(
        &run(&[
            "modes",
            "--scenario",
            DAMPER,
            "--at",
            "0",
            "--estimates",
            "--signal",
            "nope",
        ]),
        &["--signal `nope` is not allowed", "p1_minus_p2"],
    );
}

#[test]
fn a_stick_slip_limit_cycle_is_found_in_the_events_and_none_in_the_paper_s_move() {
    // a small viscous friction and a large Coulomb force: the piston sticks and slips again
    // and again short of target 1
    let v = ok_json(&[
        "modes",
        "--scenario",
        "assets/scenarios/paper_no_damper.toml",
        "--at",
        "0.05",
        "--estimates",
        "--set",
        "F_c=200",
        "--set",
        "eta=0.002",
        "--json",
    ]);
    let c = &v["stick_slip"];
    assert_eq!(c["limit_cycle"], true, "{v}");
    assert!(c["sticks"].as_u64().unwrap() >= 3, "{v}");
    assert!(c["period_s"].as_f64().unwrap() > 0.0, "{v}");
    let v = ok_json(&[
        "modes",
        "--scenario",
        "assets/scenarios/paper_no_damper.toml",
        "--at",
        "0.05",
        "--estimates",
        "--json",
    ]);
    assert!(v["stick_slip"].is_null(), "{v}");
}

#[test]
fn the_spectrogram_is_a_png_of_its_size_and_bad_segments_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    // a measured chirp, 200 Hz to 1200 Hz over 1 s, in p1 [Pa]
    let csv = dir.path().join("chirp.csv");
    let mut s = String::from("t,p1\n");
    for k in 0..10_000 {
        let t = k as f64 * 1e-4;
        let p = 1e5 * (std::f64::consts::TAU * (200.0 * t + 500.0 * t * t)).sin() + 5e6;
        s.push_str(&format!("{t},{p}\n"));
    }
    std::fs::write(&csv, s).unwrap();
    let png = dir.path().join("sg.png");
    let o = run(&[
        "spectrum",
        "--measured",
        csv.to_str().unwrap(),
        "--signal",
        "p1",
        "--spectrogram",
        png.to_str().unwrap(),
        "--segment",
        "0.04",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (1400, 700));
    // a run: the model's modes drawn over it
    let png2 = dir.path().join("run.png");
    let o = run(&[
        "spectrum",
        "--scenario",
        DAMPER,
        "--signal",
        "p1_minus_p2",
        "--to",
        "0.1",
        "--spectrogram",
        png2.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(png2.exists());
    for (flag, value, needle) in [
        ("--segment", "2", "--segment 2 s is not allowed"),
        ("--segment", "0.0001", "between 16 samples"),
        ("--overlap", "0.99", "--overlap 0.99 is not allowed"),
        ("--max-freq", "-5", "--max-freq -5 Hz is not allowed"),
    ] {
        let bad = dir.path().join("bad.png");
        let o = run(&[
            "spectrum",
            "--measured",
            csv.to_str().unwrap(),
            "--signal",
            "p1",
            "--spectrogram",
            bad.to_str().unwrap(),
            flag,
            value,
        ]);
        fails_with(&o, &[needle]);
        assert!(!bad.exists(), "{flag} {value} left a file");
    }
    // the output is checked before anything runs: never onto an input
    fails_with(
        &run(&[
            "spectrum",
            "--measured",
            csv.to_str().unwrap(),
            "--signal",
            "p1",
            "--spectrogram",
            csv.to_str().unwrap(),
        ]),
        &["--spectrogram"],
    );
}

#[test]
fn the_bode_plot_peaks_at_the_chamber_mode_and_bad_arguments_are_refused() {
    let v = ok_json(&[
        "bode",
        "--scenario",
        DAMPER,
        "--at",
        "0.05",
        "--input",
        "p0",
        "--output",
        "p1-p2",
        "--f-min",
        "100",
        "--f-max",
        "5000",
        "--points",
        "600",
        "--json",
    ]);
    assert_eq!(v["unit"], "Pa/Pa");
    let f: Vec<f64> = v["freq_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let m: Vec<f64> = v["magnitude"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!((f.len(), m.len()), (600, 600));
    let k = (0..m.len()).max_by(|a, b| m[*a].total_cmp(&m[*b])).unwrap();
    // the supply's ripple reaches p1 − p2 most at chamber 1's conduit–chamber mode
    let modes = ok_json(&["modes", "--scenario", DAMPER, "--at", "0.05", "--json"]);
    let fm = freq_of(&modes["modes"], "chamber pressure p1");
    assert!(
        (f[k] / fm - 1.0).abs() < 0.05,
        "peak at {} Hz, the mode at {fm} Hz",
        f[k]
    );
    // a force on the sliding piston: z falls as 1/(m ω²) far above the loop (−40 dB/decade)
    let v = ok_json(&[
        "bode",
        "--scenario",
        DAMPER,
        "--at",
        "0.05",
        "--input",
        "force",
        "--output",
        "z",
        "--f-min",
        "200",
        "--f-max",
        "400",
        "--points",
        "2",
        "--json",
    ]);
    let m: Vec<f64> = v["magnitude"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let slope = (m[1] / m[0]).log10() / 2f64.log10();
    assert!((-2.3..-1.7).contains(&slope), "{m:?}: slope {slope}");
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("bode.png");
    let o = run(&[
        "bode",
        "--scenario",
        DAMPER,
        "--at",
        "0.05",
        "--input",
        "force",
        "--output",
        "p1",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(text(&o.stdout).starts_with("freq_hz,magnitude [Pa/N],phase_deg\n"));
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (1400, 900));
    for (args, needle) in [
        (
            &["--input", "foo", "--output", "z"][..],
            "--input `foo` is not allowed: one of p0, force, sleeve",
        ),
        (
            &["--input", "p0", "--output", "bar"][..],
            "--output `bar` is not allowed: one of z, p1, p1-p2",
        ),
        (
            &["--input", "p0", "--output", "z", "--f-min", "0"][..],
            "--f-min 0 Hz is not allowed",
        ),
        (
            &["--input", "p0", "--output", "z", "--f-max", "0.5"][..],
            "above --f-min",
        ),
        (
            &["--input", "p0", "--output", "z", "--points", "1"][..],
            "--points 1 is not allowed",
        ),
    ] {
        let mut a = vec!["bode", "--scenario", DAMPER, "--at", "0.05"];
        a.extend_from_slice(args);
        fails_with(&run(&a), &[needle]);
    }
    // at a detent a small turn of the sleeve changes no opening: nothing to draw, said so
    let none = dir.path().join("none.png");
    let o = run(&[
        "bode",
        "--scenario",
        DAMPER,
        "--at",
        "0.05",
        "--input",
        "sleeve",
        "--output",
        "z",
        "--plot",
        none.to_str().unwrap(),
    ]);
    fails_with(&o, &["the response is zero at every frequency"]);
    fails_with(
        &run(&[
            "bode",
            "--scenario",
            DAMPER,
            "--at",
            "1",
            "--input",
            "p0",
            "--output",
            "z",
        ]),
        &["--at 1 s is not allowed", "[0, 0.3] s"],
    );
}

/// `bode --sweep`: the response measured on the nonlinear model by a sine sweep beside the
/// linearisation's (issue 22, item 3), in JSON, CSV and on the plot; bad sweep arguments are
/// refused naming them.
#[test]
fn the_sine_sweep_measures_what_the_linearisation_says_near_the_chamber_mode() {
    let args = [
        "bode",
        "--scenario",
        DAMPER,
        "--at",
        "0.088",
        "--input",
        "force",
        "--output",
        "p1-p2",
        "--f-min",
        "1200",
        "--f-max",
        "2500",
        "--sweep",
        "--sweep-points",
        "4",
        "--amplitude",
        "5",
    ];
    let mut j = args.to_vec();
    j.push("--json");
    let v = ok_json(&j);
    let sw = &v["sweep"];
    assert_eq!(sw["amplitude"], 5.0);
    assert_eq!(sw["amplitude_unit"], "N");
    assert_eq!(sw["cycles"], 10);
    let pts = sw["points"].as_array().unwrap();
    assert_eq!(pts.len(), 4);
    for p in pts {
        let (m, l) = (
            p["magnitude"].as_f64().unwrap(),
            p["linear_magnitude"].as_f64().unwrap(),
        );
        assert!((m / l - 1.0).abs() < 0.2, "{p}");
        let dphi = p["phase_deg"].as_f64().unwrap() - p["linear_phase_deg"].as_f64().unwrap();
        assert!(dphi.abs() < 20.0, "{p}");
        assert!(p["coherence"].as_f64().unwrap() > 0.9, "{p}");
        assert!(p["t_end"].as_f64().unwrap() > 0.088, "{p}");
    }
    // the CSV: one row per swept frequency
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = text(&o.stdout);
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "freq_hz,magnitude [Pa/N],phase_deg,linear_magnitude [Pa/N],linear_phase_deg,\
         coherence,share"
    );
    assert_eq!(lines.count(), 4);
    // stuck: z does not respond to the force, no coherence to give
    let v = ok_json(&[
        "bode",
        "--scenario",
        DAMPER,
        "--at",
        "0.2",
        "--input",
        "force",
        "--output",
        "z",
        "--f-min",
        "1000",
        "--f-max",
        "2000",
        "--sweep",
        "--sweep-points",
        "2",
        "--json",
    ]);
    for p in v["sweep"]["points"].as_array().unwrap() {
        assert_eq!(p["magnitude"], 0.0, "{p}");
        assert!(p["coherence"].is_null() && p["share"].is_null(), "{p}");
    }
    // the plot carries the points
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("sweep.png");
    let mut a = args.to_vec();
    a.extend_from_slice(&["--plot", png.to_str().unwrap()]);
    let o = run(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (1400, 900));
    for (extra, needle) in [
        (
            &["--input", "sleeve", "--output", "z", "--sweep"][..],
            "--sweep is not allowed with --input sleeve",
        ),
        (
            &[
                "--input",
                "force",
                "--output",
                "z",
                "--sweep",
                "--amplitude",
                "0",
            ][..],
            "--amplitude 0 N is not allowed: a positive amplitude",
        ),
        (
            &[
                "--input",
                "p0",
                "--output",
                "z",
                "--sweep",
                "--amplitude",
                "-3",
            ][..],
            "--amplitude -3 Pa is not allowed",
        ),
        (
            &[
                "--input",
                "force",
                "--output",
                "z",
                "--sweep",
                "--amplitude",
                "inf",
            ][..],
            "--amplitude inf N is not allowed",
        ),
        (
            &[
                "--input", "force", "--output", "z", "--sweep", "--cycles", "2",
            ][..],
            "--cycles 2 is not allowed: 3 to 1000",
        ),
        (
            &[
                "--input",
                "force",
                "--output",
                "z",
                "--sweep",
                "--sweep-points",
                "1",
            ][..],
            "--sweep-points 1 is not allowed: 2 to 200",
        ),
        (
            &["--input", "force", "--output", "z", "--amplitude", "5"][..],
            "--amplitude is not allowed without --sweep",
        ),
        (
            &["--input", "force", "--output", "z", "--cycles", "5"][..],
            "--cycles is not allowed without --sweep",
        ),
    ] {
        let mut a = vec!["bode", "--scenario", DAMPER, "--at", "0.088"];
        a.extend_from_slice(extra);
        fails_with(&run(&a), &[needle]);
    }
}

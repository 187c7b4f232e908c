//! Sweeps, tolerance studies and fits from the command line.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{root, run, text};

use std::path::Path;
use std::process::Output;

use serde_json::Value;

const PAPER: &str = "assets/scenarios/paper_no_damper.toml";

fn json_of(o: &Output) -> Value {
    assert!(o.status.success(), "{}", text(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&o.stdout)))
}

fn fails_with(o: &Output, needles: &[&str]) {
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "lacks {n:?}: {err}");
    }
}

/// A sweep's rows carry the same moves, factors bit for bit, as single `simulate --json`
/// runs with the same `--set`; a refused value is its row's error and the rest complete;
/// the rows are the same with one thread and with several.
#[test]
fn sweep_rows_equal_single_runs_and_a_refused_value_is_its_rows_error() {
    let args = [
        "sweep",
        "--scenario",
        PAPER,
        "--vary",
        "F_c=60,-5,100.5",
        "--set",
        "R_l=1.3e9",
        "--json",
    ];
    let v = json_of(&run(&args));
    let rows = v["runs"].as_array().expect("runs");
    assert_eq!(rows.len(), 3);
    for r in rows {
        let f_c = r["params"]["F_c"].as_f64().unwrap();
        if f_c < 0.0 {
            let e = r["error"].as_str().expect("an error");
            assert!(e.contains("`F_c` = -5 N is not allowed"), "{e}");
            assert_eq!(r["moves"], Value::Array(vec![]));
            continue;
        }
        assert!(r["error"].is_null(), "{r}");
        let set = format!("F_c={f_c}");
        let single = json_of(&run(&[
            "simulate",
            "--scenario",
            PAPER,
            "--set",
            "R_l=1.3e9",
            "--set",
            &set,
            "--json",
        ]));
        assert_eq!(r["moves"], single["moves"], "F_c = {f_c}");
    }
    let mut one = args.to_vec();
    one.extend(["--jobs", "1"]);
    assert_eq!(json_of(&run(&one)), v, "--jobs 1 gives the same rows");
}

/// A run that the solver cannot finish, or whose values break a relation between
/// parameters, is reported in its row; the others complete; CSV has a row per run and move.
#[test]
fn failed_combinations_are_reported_and_the_rest_complete() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    let o = run(&[
        "sweep",
        "--scenario",
        "assets/scenarios/two_moves.toml",
        "--vary",
        "x0=4e-4,0.009",
        "--vary",
        "F_c=80,120",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
    ]);
    let v = json_of(&o);
    let rows = v["runs"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    // x0 = 9 mm is wider than the slot (b = 8 mm): refused by the parameter rules.
    for r in &rows[2..] {
        assert!(
            r["error"]
                .as_str()
                .unwrap()
                .contains("smaller than the slot width"),
            "{r}"
        );
    }
    for r in &rows[..2] {
        assert!(r["error"].is_null());
        assert_eq!(r["moves"].as_array().unwrap().len(), 2, "two moves");
    }
    let text_csv = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text_csv.lines().collect();
    assert_eq!(
        lines[0],
        "run,x0,F_c,move,from,to,t_start,t_end,overshoot_pct,setting_time_ms,time_constant_ms,oscillation_pct,deviation_mm,error"
    );
    assert_eq!(lines.len(), 1 + 2 * 2 + 2, "{text_csv}");
    assert!(lines[1].starts_with("0,0.0004,80,1,3,1,"), "{}", lines[1]);
    assert!(
        lines[5].contains("smaller than the slot width"),
        "{}",
        lines[5]
    );
    // A solver failure (a smallest step no run can keep) is a row's error too; a study whose
    // every run failed still lists them, and exits 1 saying so.
    let o = run(&[
        "sweep",
        "--scenario",
        PAPER,
        "--vary",
        "F_c=90,110",
        "--h-min",
        "0.01",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("every one of the 2 runs failed"));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    for r in v["runs"].as_array().unwrap() {
        assert!(
            r["error"].as_str().unwrap().contains("stopped at t ="),
            "{r}"
        );
    }
}

/// The same seed gives the same tolerance study with any number of threads; another seed
/// another; the share within a limit is printed and in the JSON.
#[test]
fn the_same_seed_gives_the_same_study() {
    let study = |seed: &str, jobs: &str| {
        json_of(&run(&[
            "sweep",
            "--scenario",
            PAPER,
            "--vary",
            "l=normal:5.279e-4:1e-5",
            "--vary",
            "x_h=uniform:4.8e-4:5.0e-4",
            "--samples",
            "8",
            "--seed",
            seed,
            "--jobs",
            jobs,
            "--spec",
            "deviation_mm<=1.25",
            "--spec",
            "overshoot_pct<5",
            "--json",
        ]))
    };
    let a = study("7", "1");
    let b = study("7", "2");
    assert_eq!(a, b);
    let c = study("8", "2");
    assert_ne!(a["runs"], c["runs"]);
    assert_eq!(a["seed"], 7);
    let specs = a["specs"].as_array().unwrap();
    assert_eq!(specs.len(), 3, "two limits and all of them");
    assert_eq!(specs[0]["spec"], "deviation_mm<=1.25");
    assert_eq!(specs[2]["spec"], "all");
    let within = a["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["moves"][0]["factors"]["deviation_mm"].as_f64().unwrap() <= 1.25)
        .count();
    assert_eq!(specs[0]["within"], within);
    assert_eq!(specs[0]["runs"], 8);
    // The text report prints the shares.
    let o = run(&[
        "sweep",
        "--scenario",
        PAPER,
        "--vary",
        "l=normal:5.279e-4:1e-5",
        "--samples",
        "4",
        "--spec",
        "deviation_mm<=1.25",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(out.contains("within deviation_mm<=1.25:"), "{out}");
    assert!(out.contains("mean"), "{out}");
}

fn dark_pixels(p: &Path) -> (u32, u32, usize) {
    let img = image::open(p).expect("a PNG").to_rgb8();
    let dark = img
        .pixels()
        .filter(|px| px.0.iter().all(|&c| c < 160))
        .count();
    (img.width(), img.height(), dark)
}

#[test]
fn figures_of_one_and_two_parameters_and_of_a_tolerance_study() {
    let dir = tempfile::tempdir().unwrap();
    for (name, vary, extra) in [
        ("one.png", vec!["--vary", "F_c=60:140:4"], vec![]),
        (
            "two.png",
            vec!["--vary", "F_c=60,100,140", "--vary", "R_th=3e5:4.2e5:3:log"],
            vec![],
        ),
        (
            "tol.png",
            vec!["--vary", "F_c=normal:100:10"],
            vec!["--samples", "10", "--spec", "deviation_mm<=1.2"],
        ),
    ] {
        let fig = dir.path().join(name);
        let mut args = vec![
            "sweep",
            "--scenario",
            PAPER,
            "--plot",
            fig.to_str().unwrap(),
        ];
        args.extend(vary);
        args.extend(extra);
        let o = run(&args);
        assert!(o.status.success(), "{name}: {}", text(&o.stderr));
        assert!(text(&o.stdout).contains("figure written to"), "{name}");
        let (w, h, dark) = dark_pixels(&fig);
        assert_eq!((w, h), (1500, 1000), "{name}");
        assert!(dark > 3000, "{name}: {dark} dark pixels");
    }
}

#[test]
fn bad_sweeps_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    fails_with(
        &run(&["sweep", "--scenario", PAPER, "--vary", "nope=1,2"]),
        &["--vary nope=1,2", "unknown parameter `nope`", "F_c"],
    );
    fails_with(
        &run(&["sweep", "--scenario", PAPER, "--vary", "F_c=1:2:1"]),
        &["N = 1 must be >= 2"],
    );
    fails_with(
        &run(&["sweep", "--scenario", PAPER, "--vary", "F_c=normal:100:5"]),
        &["--samples"],
    );
    fails_with(
        &run(&[
            "sweep",
            "--scenario",
            PAPER,
            "--vary",
            "F_c=1,2",
            "--vary",
            "m=1,2",
            "--vary",
            "A=1e-3,2e-3",
            "--plot",
            "x.png",
        ]),
        &["one parameter (curves) or two (heat maps)"],
    );
    fails_with(
        &run(&[
            "sweep",
            "--scenario",
            PAPER,
            "--vary",
            "F_c=1,2",
            "--spec",
            "speed<3",
        ]),
        &["unknown factor `speed`"],
    );
    // An output over an input is refused and the input stays as it was.
    let sc = dir.path().join("s.toml");
    std::fs::copy(root().join(PAPER), &sc).unwrap();
    let before = std::fs::read(&sc).unwrap();
    fails_with(
        &run(&[
            "sweep",
            "--scenario",
            sc.to_str().unwrap(),
            "--vary",
            "F_c=1,2",
            "--csv",
            sc.to_str().unwrap(),
        ]),
        &["is the --scenario file"],
    );
    assert_eq!(std::fs::read(&sc).unwrap(), before);
    fails_with(
        &run(&[
            "sweep",
            "--scenario",
            PAPER,
            "--vary",
            "F_c=1,2",
            "--csv",
            "/no/such/dir/x.csv",
        ]),
        &["/no/such/dir", "does not exist"],
    );
}

fn fit(extra: &[&str]) -> Output {
    let rig = root().join("tests/data/rig_no_damper.csv");
    let mut args = vec![
        "fit",
        "--scenario",
        PAPER,
        "--measured",
        rig.to_str().unwrap(),
    ];
    args.extend(extra);
    run(&args)
}

/// The synthetic rig (the model with R_th × 1.1 and F_c = 80 N, 0.02 mm of noise on z at
/// 1 kHz, seeded: see tests/measured.rs) is fitted back from the paper's values: both within
/// 2 % and inside ±2σ; the fitted file is a parameter file `--params` takes.
#[test]
fn a_fit_recovers_known_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fitted.toml");
    let v = json_of(&fit(&[
        "--free",
        "R_th,F_c",
        "--weights",
        "z=1",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]));
    for (name, truth) in [("R_th", 360200.0 * 1.1), ("F_c", 80.0)] {
        let f = &v["fitted"][name];
        let (value, sigma) = (f["value"].as_f64().unwrap(), f["sigma"].as_f64().unwrap());
        assert!(
            ((value - truth) / truth).abs() < 0.02,
            "{name}: {value} vs {truth}"
        );
        assert!(
            (value - truth).abs() < 2.0 * sigma,
            "{name}: {value} ± {sigma} vs {truth}"
        );
        assert!(sigma < 0.02 * truth, "{name}: σ = {sigma}");
    }
    let (before, after) = (
        v["rms_before"].as_f64().unwrap(),
        v["rms_after"].as_f64().unwrap(),
    );
    // After the fit what is left is the noise (0.02 mm).
    assert!(after < 0.03 && after < before / 3.0, "{before} -> {after}");
    assert!(v["runs"].as_u64().unwrap() > 5);
    let o = run(&[
        "simulate",
        "--scenario",
        PAPER,
        "--params",
        out.to_str().unwrap(),
        "--json",
    ]);
    let s = json_of(&o);
    let dev = s["moves"][0]["factors"]["deviation_mm"].as_f64().unwrap();
    assert!(dev < 1.1, "the fitted friction leaves less offset: {dev}");
    // Never over an input.
    let rig = root().join("tests/data/rig_no_damper.csv");
    fails_with(
        &fit(&["--free", "F_c", "--out", rig.to_str().unwrap()]),
        &["is the --measured file"],
    );
}

/// The damper's spool area does nothing to a run without the damper: the fit says the data
/// do not determine it, with no σ, instead of a confident number.
#[test]
fn a_fit_says_when_the_data_cannot_determine_a_parameter() {
    let o = fit(&["--free", "F_c,A_t", "--weights", "z=1", "--json"]);
    let v = json_of(&o);
    let a_t = &v["fitted"]["A_t"];
    assert!(a_t["sigma"].is_null(), "{a_t}");
    assert_eq!(a_t["determined"], false);
    assert!(
        a_t["warning"].as_str().unwrap().contains("not determined"),
        "{a_t}"
    );
    assert!(v["fitted"]["F_c"]["sigma"].is_number());
    assert!(
        text(&o.stderr).contains("A_t: not determined"),
        "{}",
        text(&o.stderr)
    );
    let o = fit(&["--free", "F_c,A_t", "--weights", "z=1"]);
    assert!(o.status.success());
    assert!(
        text(&o.stdout).contains("not determined"),
        "{}",
        text(&o.stdout)
    );
    // --out keeps an undetermined parameter at its start value and says so
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fitted.toml");
    let o = fit(&[
        "--free",
        "F_c,A_t",
        "--weights",
        "z=1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let written = std::fs::read_to_string(&out).unwrap();
    let paper_a_t = hydropos::model::Params::paper().unwrap().A_t;
    let p = hydropos::model::Params::load(&out, &[]).unwrap();
    assert_eq!(p.A_t, paper_a_t, "{written}");
    assert_ne!(p.F_c, 100.0, "the determined one is fitted");
    assert!(
        written.contains("# A_t is kept at its start value")
            && written.contains("the data do not determine it"),
        "{written}"
    );
    fails_with(
        &fit(&["--free", "F_c", "--weights", "v_z=1"]),
        &["does not measure it"],
    );
    fails_with(&fit(&["--free", "nope"]), &["unknown parameter `nope`"]);
}

/// A study whose every run fails says so and exits 1, without an empty figure (issue 23).
#[test]
fn a_study_whose_every_run_fails_exits_non_zero_without_a_figure() {
    let dir = tempfile::tempdir().unwrap();
    let fig = dir.path().join("f.png");
    let o = common::run(&[
        "sweep",
        "--scenario",
        "assets/scenarios/paper_no_damper.toml",
        "--vary",
        "F_c=-3,-2",
        "--plot",
        fig.to_str().unwrap(),
    ]);
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("every one of the 2 runs failed"), "{err}");
    assert!(err.contains("no figure was written"), "{err}");
    assert!(!fig.exists());
}

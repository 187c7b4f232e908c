//! The command line: outputs, and one test per class of bad input (clear message, non-zero
//! exit, no panic).
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{root, run, stderr};

use std::path::{Path, PathBuf};
use std::process::Output;

/// Fails unless the command failed cleanly with a message containing every `needle`.
fn fails_with(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(1),
        "expected exit 1, got {:?}; stderr: {err}",
        o.status
    );
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in needles {
        assert!(err.contains(n), "message lacks {n:?}: {err}");
    }
}

fn paper_params_with(edit: impl Fn(String) -> String) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("assets/params/paper.toml")).unwrap();
    let path = dir.path().join("p.toml");
    std::fs::write(&path, edit(text)).unwrap();
    (dir, path)
}

/// Runs the paper's scenario with an edited copy of the paper's parameter file.
fn simulate_with_params(edit: impl Fn(String) -> String) -> Output {
    let (_dir, p) = paper_params_with(edit);
    simulate_paper(&["--params", p.to_str().unwrap()])
}

fn scenario_file(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("s.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `simulate` of a scenario file holding `text` fails, saying each of `needles`.
fn scenario_fails(text: &str, needles: &[&str]) {
    let d = tempfile::tempdir().unwrap();
    let s = scenario_file(d.path(), text);
    fails_with(
        &run(&["simulate", "--scenario", s.to_str().unwrap()]),
        needles,
    );
}

const PAPER: &str = "assets/scenarios/paper_no_damper.toml";

/// `hydropos simulate --scenario PAPER` with `extra` arguments.
fn simulate_paper(extra: &[&str]) -> Output {
    let mut args = vec!["simulate", "--scenario", PAPER];
    args.extend_from_slice(extra);
    run(&args)
}

#[test]
fn simulate_writes_csv_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let o = simulate_paper(&["--csv", csv.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &v["moves"][0];
    assert_eq!(m["from"], 3);
    assert_eq!(m["to"], 1);
    assert_eq!(m["t_start"], 0.0);
    for k in [
        "overshoot_pct",
        "setting_time_ms",
        "time_constant_ms",
        "oscillation_pct",
        "deviation_mm",
    ] {
        assert!(m["factors"][k].is_number(), "{k} missing in {m}");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,z,v_z,p1,p2,p_l1,p_l2,Q_l1,Q_l2,y,v_y,p_a");
    assert_eq!(
        lines.len(),
        1 + 3001,
        "rows every 1e-4 s from 0 to 0.3 s, both included"
    );
    assert!(lines[1].starts_with("0,"));
    assert!(lines.last().unwrap().starts_with("0.3,"));
}

#[test]
fn report_prints_the_table_json_and_figure() {
    let o = run(&["report"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "overshoot",
        "setting time",
        "time constant",
        "oscillation",
        "position deviation",
        "no damper:",
        "damper:",
    ] {
        assert!(text.contains(needle), "{needle} missing:\n{text}");
    }
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("fig.png");
    let o = run(&["report", "--json", "--plot", png.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["no_damper"]["paper"]["overshoot_pct"], 5.0);
    assert_eq!(v["damper"]["paper"]["time_constant_ms"], 26.0);
    let dz = v["no_damper"]["model"]["deviation_mm"].as_f64().unwrap();
    assert!((dz - 1.2).abs() < 0.05, "{dz}");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    assert!(bytes.len() > 20_000, "figure too small to hold the curves");
}

#[test]
fn set_overrides_change_the_result() {
    let o = run(&["simulate", "--scenario", PAPER, "--json", "--set", "F_c=50"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let dz = v["moves"][0]["factors"]["deviation_mm"].as_f64().unwrap();
    assert!(
        dz < 1.0,
        "halving friction shrinks the stuck offset, got {dz} mm"
    );
}

#[test]
fn params_unknown_key() {
    fails_with(
        &simulate_with_params(|t| t.replace("F_c = 100.0", "F_c = 100.0\nF_cc = 3.0")),
        &["p.toml", "F_cc"],
    );
}

#[test]
fn params_missing_key() {
    fails_with(
        &simulate_with_params(|t| t.replace("\nm = 12.0", "\n")),
        &["p.toml", "missing field `m`"],
    );
}

#[test]
fn params_non_finite_value() {
    fails_with(
        &simulate_with_params(|t| t.replace("E_c = 895000000.0", "E_c = nan")),
        &["p.toml, line", "`E_c`", "finite number > 0"],
    );
}

#[test]
fn params_negative_value() {
    fails_with(
        &simulate_with_params(|t| t.replace("F_c = 100.0", "F_c = -5.0")),
        &["p.toml, line 13", "`F_c` = -5 N", ">= 0"],
    );
}

#[test]
fn params_out_of_range_value() {
    fails_with(
        &simulate_with_params(|t| t.replace("mu = 0.61", "mu = 1.5")),
        &["`mu` = 1.5", "(0, 1]"],
    );
}

#[test]
fn set_unknown_name_and_non_number() {
    fails_with(
        &run(&["simulate", "--scenario", PAPER, "--set", "Fc=50"]),
        &["--set Fc=50", "unknown parameter `Fc`", "F_c"],
    );
    fails_with(
        &run(&["simulate", "--scenario", PAPER, "--set", "F_c=fifty"]),
        &["--set F_c=fifty", "not a number", "N"],
    );
    fails_with(
        &run(&["report", "--set", "m=-1"]),
        &["--set m=-1", "`m`", "> 0"],
    );
}

#[test]
fn scenario_syntax_error() {
    scenario_fails(
        "name = \"x\"\nduration = 0.3\n[start\nposition = 3\n",
        &["s.toml, line 3"],
    );
}

#[test]
fn scenario_unknown_field() {
    scenario_fails(
        "name = \"x\"\nduration = 0.3\n[start]\nposition = 3\n[[events]]\nt = 0.0\nvalve_3 = true\n",
        &["s.toml, line 7", "unknown field `valve_3`"],
    );
}

#[test]
fn scenario_event_time_outside_the_run() {
    scenario_fails(
        "name = \"x\"\nduration = 0.3\n[start]\nposition = 3\n[[events]]\nt = 0.5\nvalve_1 = true\n",
        &[
            "s.toml, line 5 (event 1)",
            "t` = 0.5",
            "[0, duration = 0.3]",
        ],
    );
    fails_with(
        &run(&["simulate", "--scenario", PAPER, "--duration=-1"]),
        &["--duration", "[1e-5, 1e5] s"],
    );
}

#[test]
fn scenario_position_outside_1_to_4() {
    scenario_fails(
        "name = \"x\"\nduration = 0.3\n[start]\nposition = 5\n",
        &["s.toml, line 4", "1, 2, 3 or 4"],
    );
}

#[test]
fn missing_scenario_file() {
    fails_with(
        &run(&["simulate", "--scenario", "no/such/file.toml"]),
        &["no/such/file.toml", "cannot read"],
    );
}

#[test]
fn unwritable_csv_path() {
    fails_with(
        &simulate_paper(&["--csv", "/proc/hydropos/run.csv"]),
        &["/proc/hydropos/run.csv", "writable"],
    );
}

#[test]
fn solver_failure_keeps_the_rows_written_so_far() {
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("part.csv");
    // The valve switch needs steps far below 1e-5 s: the run must stop there.
    let o = simulate_paper(&["--csv", csv.to_str().unwrap(), "--h-min", "1e-5"]);
    fails_with(
        &o,
        &["step size", "stopped at t =", "z =", "p1 =", "part.csv"],
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("t,z,"));
    assert!(
        text.lines().count() >= 2,
        "the rows before the failure are kept"
    );
}

/// Thread counts are bounded and negative numbers reach the range checks (issue 23): each
/// refusal names the argument, the value and what is allowed, before any run.
#[test]
fn jobs_seeds_and_row_caps_are_checked_with_their_allowed_range() {
    let sc = "assets/scenarios/paper_no_damper.toml";
    let sweep = ["sweep", "--scenario", sc, "--vary", "F_c=50:150:3"];
    let fit = [
        "fit",
        "--scenario",
        sc,
        "--measured",
        "tests/data/rig_no_damper.csv",
        "--free",
        "F_c",
    ];
    for (command, v) in [
        (&sweep[..], "100000"),
        (&sweep[..], "-1"),
        (&sweep[..], "0"),
        (&fit[..], "100000"),
    ] {
        let args: Vec<&str> = command.iter().copied().chain(["--jobs", v]).collect();
        fails_with(
            &run(&args),
            &[
                &format!("--jobs {v} is not allowed"),
                "a whole number of threads in [1, ",
            ],
        );
    }
    let tolerance = ["--vary", "l=normal:5.279e-4:1e-5", "--samples", "3"];
    let args: Vec<&str> = sweep[..3]
        .iter()
        .chain(&tolerance)
        .copied()
        .chain(["--seed", "-1"])
        .collect();
    fails_with(
        &run(&args),
        &["--seed -1 is not allowed: a whole number >= 0"],
    );
    fails_with(
        &run(&[
            "simulate",
            "--scenario",
            sc,
            "--csv",
            "/dev/null",
            "--max-rows",
            "-1",
        ]),
        &["--max-rows -1 is not allowed: a whole number >= 0"],
    );
}

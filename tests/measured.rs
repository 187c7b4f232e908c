//! Measured data: good and bad files, the measurement's quality factors, and the measured
//! points in `simulate --plot`, `report --plot`, `simulate --json` and recordings.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{root, run, text};

use std::path::{Path, PathBuf};

use hydropos::measured::{move_factors, Measurement, SignalId};
use hydropos::model::Params;
use hydropos::record::readback::read_rrd;
use hydropos::scenario::builtin;
use hydropos::sim::SimConfig;
use hydropos::study::run::run_case;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

fn data(name: &str) -> PathBuf {
    root().join("tests/data").join(name)
}

const PAPER: &str = "assets/scenarios/paper_no_damper.toml";

#[test]
fn a_good_file_with_comments_a_unit_row_and_spaces_loads() {
    let m = Measurement::load(&data("measured_ok.csv")).expect("loads");
    assert_eq!(m.t, vec![0.0, 0.001, 0.002, 0.003]);
    assert_eq!(m.signals(), vec![SignalId::Z, SignalId::P1, SignalId::P2]);
    assert_eq!(m.column(SignalId::Z).unwrap()[1], 0.03998);
    let dp = m.dp_points().unwrap();
    assert!((dp[1].1 - 2.9e6).abs() < 1e-6);
}

/// Each bad file is refused, by the library and by `simulate --measured`, naming the file,
/// the line and (where one is to blame) the column.
/// A bad file: its name, the line and column (with the column's name) to blame, and the words
/// the message must hold.
type BadCase<'a> = (&'a str, Option<usize>, Option<(usize, &'a str)>, &'a str);

#[test]
fn bad_files_are_refused_with_line_and_column() {
    let cases: [BadCase; 6] = [
        ("bad_missing_t.csv", Some(2), None, "no `t` column"),
        (
            "bad_unsorted_t.csv",
            Some(4),
            Some((1, "t")),
            "not after the previous row",
        ),
        ("bad_nan.csv", Some(3), Some((2, "z")), "finite number"),
        (
            "bad_unknown_column.csv",
            Some(1),
            Some((3, "pressure")),
            "unknown column `pressure`",
        ),
        (
            "bad_ragged.csv",
            Some(3),
            None,
            "2 fields, but the header (line 1) names 3",
        ),
        ("bad_units.csv", Some(2), Some((2, "z")), "SI units"),
    ];
    for (file, line, column, why) in cases {
        let e = Measurement::load(&data(file)).expect_err(file);
        assert_eq!(e.line, line, "{file}: {e}");
        assert_eq!(
            e.column,
            column.map(|(c, n)| (c, n.to_string())),
            "{file}: {e}"
        );
        assert!(e.to_string().contains(why), "{file}: {e}");
        let path = data(file);
        let o = run(&[
            "simulate",
            "--scenario",
            PAPER,
            "--measured",
            path.to_str().unwrap(),
        ]);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{file}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains(file), "{file}: {err}");
        if let Some(l) = line {
            assert!(err.contains(&format!("line {l}")), "{file}: {err}");
        }
        assert!(err.contains(why), "{file}: {err}");
    }
    let o = run(&["simulate", "--scenario", PAPER, "--measured", "no/such.csv"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("no/such.csv"));
}

/// The synthetic rig measurement of docs/studies.md and the fit test: the model's own move 3 -> 1
/// with R_th × 1.1 and F_c = 80 N, sampled at 1 kHz, with seeded Gaussian noise of 0.02 mm
/// on z and 0.05 MPa on p1 and p2. Made at rtol 1e-8 (the reference's tolerance) so that the
/// "rig" does not move when the program's default tolerance does.
fn synthetic_rig() -> String {
    let mut p = Params::paper().unwrap();
    p.set_scalar("R_th", p.R_th * 1.1).unwrap();
    p.set_scalar("F_c", 80.0).unwrap();
    let sc = builtin("paper_no_damper.toml").unwrap();
    let fine = SimConfig {
        rtol: 1e-8,
        ..SimConfig::default()
    };
    let run = run_case(&p, &sc, fine, Some(1e-3)).expect("runs");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let nz = Normal::new(0.0, 0.02e-3).unwrap();
    let np = Normal::new(0.0, 0.05e6).unwrap();
    let mut s = String::from(
        "# Synthetic rig measurement (tests/measured.rs, synthetic_rig): the model's move 3 -> 1\n\
         # without the damper, R_th = 1.1 x 360200, F_c = 80 N, sampled at 1 kHz; seeded noise\n\
         # (ChaCha8, seed 2026): 0.02 mm on z, 0.05 MPa on p1 and p2.\n\
         t,z,p1,p2\ns,m,Pa,Pa\n",
    );
    for (t, x) in &run.samples {
        s.push_str(&format!(
            "{},{:.9e},{:.6e},{:.6e}\n",
            (t * 1e3).round() / 1e3,
            x.z + nz.sample(&mut rng),
            x.p1 + np.sample(&mut rng),
            x.p2 + np.sample(&mut rng)
        ));
    }
    s
}

/// The committed `tests/data/rig_no_damper.csv` is what [`synthetic_rig`] makes (to the
/// printed digits); `UPDATE_DATA=1` writes it again.
#[test]
fn the_synthetic_rig_file_is_reproducible() {
    let path = data("rig_no_damper.csv");
    let made = synthetic_rig();
    if std::env::var_os("UPDATE_DATA").is_some() {
        std::fs::write(&path, &made).unwrap();
    }
    let a = Measurement::from_csv_str(&made, "made").unwrap();
    let b = Measurement::load(&path).expect("the committed file loads");
    assert_eq!(a.t, b.t);
    for s in [SignalId::Z, SignalId::P1, SignalId::P2] {
        let (x, y) = (a.column(s).unwrap(), b.column(s).unwrap());
        for (u, v) in x.iter().zip(y) {
            assert!((u - v).abs() <= 1e-9 * u.abs().max(1.0), "{s}: {u} vs {v}");
        }
    }
    assert_eq!(a.t.len(), 301);
}

/// The measurement's factors follow the model's rules: the model's own noise-free output at
/// 1 kHz gives the model's factors (to the 1 ms grid), and with 0.02 mm of noise the filter
/// keeps them close.
#[test]
fn measured_factors_follow_the_models_rules() {
    let p = Params::paper().unwrap();
    let sc = builtin("paper_no_damper.toml").unwrap();
    let run = run_case(&p, &sc, SimConfig::default(), Some(1e-3)).unwrap();
    let model = run.moves[0].factors;
    let mut csv = String::from("t,z\n");
    for (t, x) in &run.samples {
        csv.push_str(&format!("{t},{}\n", x.z));
    }
    let m = Measurement::from_csv_str(&csv, "clean").unwrap();
    let q = move_factors(&m, &run.moves)[0].factors.expect("factors");
    assert!(
        (q.overshoot_pct - model.overshoot_pct).abs() < 0.1,
        "{q:?} {model:?}"
    );
    assert!(
        (q.time_constant_ms - model.time_constant_ms).abs() <= 1.5,
        "{q:?} {model:?}"
    );
    assert!(
        (q.setting_time_ms - model.setting_time_ms).abs() <= 2.5,
        "{q:?} {model:?}"
    );
    assert!(
        (q.deviation_mm - model.deviation_mm).abs() < 0.01,
        "{q:?} {model:?}"
    );
    let noisy = Measurement::load(&data("rig_no_damper.csv")).unwrap();
    let q = move_factors(&noisy, &run.moves)[0]
        .factors
        .expect("factors");
    // F_c = 80 N leaves a smaller stuck offset than the paper's 100 N.
    assert!(q.deviation_mm < model.deviation_mm, "{q:?}");
    assert!(q.overshoot_pct > 1.0 && q.overshoot_pct < 15.0, "{q:?}");
}

fn png_size(p: &Path) -> (u32, u32, usize) {
    let img = image::open(p).expect("a PNG").to_rgb8();
    let dark = img
        .pixels()
        .filter(|px| px.0.iter().all(|&c| c < 160))
        .count();
    (img.width(), img.height(), dark)
}

#[test]
fn simulate_plot_and_json_carry_the_measurement() {
    let dir = tempfile::tempdir().unwrap();
    let fig = dir.path().join("run.png");
    let rig = data("rig_no_damper.csv");
    let o = run(&[
        "simulate",
        "--scenario",
        PAPER,
        "--set",
        "F_c=80",
        "--measured",
        rig.to_str().unwrap(),
        "--plot",
        fig.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert!(v["moves"][0]["factors"]["deviation_mm"].is_number(), "{v}");
    let mm = &v["measured"]["moves"][0];
    assert_eq!(mm["to"], 1);
    assert!(mm["samples"].as_u64().unwrap() > 290, "{v}");
    let dev = mm["factors"]["deviation_mm"].as_f64().unwrap();
    let model_dev = v["moves"][0]["factors"]["deviation_mm"].as_f64().unwrap();
    assert!((dev - model_dev).abs() < 0.05, "{dev} vs {model_dev}");
    assert!(v["measured"]["filter"].as_str().unwrap().contains("5 ms"));
    let (w, h, dark) = png_size(&fig);
    assert_eq!((w, h), (900, 1000));
    assert!(dark > 2000, "{dark} dark pixels");
    // Text output: the measured factors beside the model's.
    let o = run(&[
        "simulate",
        "--scenario",
        PAPER,
        "--measured",
        rig.to_str().unwrap(),
    ]);
    let out = text(&o.stdout);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(out.contains("measured `"), "{out}");
    assert!(out.contains("moving average"), "{out}");
}

#[test]
fn report_plot_overlays_the_measurement() {
    let dir = tempfile::tempdir().unwrap();
    let fig = dir.path().join("paper.png");
    let rig = data("rig_no_damper.csv");
    let o = run(&[
        "report",
        "--measured",
        rig.to_str().unwrap(),
        "--plot",
        fig.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.contains("The measurement of the move without the damper"),
        "{out}"
    );
    let (w, h, _) = png_size(&fig);
    assert_eq!((w, h), (1400, 1000));
    // The plot is never written over an input.
    let o = run(&[
        "report",
        "--measured",
        rig.to_str().unwrap(),
        "--plot",
        rig.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("is the --measured file"),
        "{}",
        text(&o.stderr)
    );
    assert!(Measurement::load(&rig).is_ok(), "the input is intact");
}

#[test]
fn a_recording_holds_the_measured_series() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("m.rrd");
    let rig = data("rig_no_damper.csv");
    let o = run(&[
        "simulate",
        "--scenario",
        PAPER,
        "--duration",
        "0.05",
        "--measured",
        rig.to_str().unwrap(),
        "--record",
        rrd.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let rb = read_rrd(&rrd).expect("readable");
    let m = Measurement::load(&rig).unwrap();
    let z = rb.series("measured/z");
    assert_eq!(z.len(), m.t.len(), "every measured sample");
    for ((t, v), (tm, vm)) in z.iter().zip(m.t.iter().zip(m.column(SignalId::Z).unwrap())) {
        assert!((t - tm).abs() < 1e-9 && v == vm, "{t} {v} vs {tm} {vm}");
    }
    assert_eq!(rb.series("measured/p1_minus_p2").len(), m.t.len());
    assert!(
        !rb.series("signals/z").is_empty(),
        "the run itself is there too"
    );
}

/// The window's Export CSV (`t,p1_minus_p2,z,v_z,y,p_a`, SI) loads back as a measurement:
/// every column is the table's signal, p1 − p2 is read as itself, and `simulate --measured`
/// takes the file and finds the move the window played.
#[test]
fn a_csv_exported_from_the_window_loads_back_as_a_measurement() {
    let core = common::window::core_played("paper_no_damper.toml");
    let dir = tempfile::tempdir().unwrap();
    let said = hydropos::app::export::write_csv(&core.run.history, dir.path(), 0.0, f64::INFINITY)
        .unwrap();
    let file = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "csv"))
        .unwrap_or_else(|| panic!("no CSV written: {said}"));
    let m = Measurement::load(&file).expect("the exported CSV loads");
    assert_eq!(
        m.signals(),
        vec![
            SignalId::P1MinusP2,
            SignalId::Z,
            SignalId::VZ,
            SignalId::Y,
            SignalId::PA
        ]
    );
    // the values are the history's, in SI
    let i = m.t.partition_point(|&t| t < 0.1);
    let z = core.run.history.values(hydropos::app::history::Series::Z)[i];
    assert_eq!(m.column(SignalId::Z).unwrap()[i], z);
    let dp = m.dp_points().unwrap();
    assert_eq!(dp.len(), m.t.len());
    assert_eq!(dp[i].1, m.column(SignalId::P1MinusP2).unwrap()[i]);
    // and the command line takes it: the measured move's factors beside the model's
    let o = run(&[
        "simulate",
        "--scenario",
        PAPER,
        "--measured",
        file.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["measured"].is_object(), "{v}");
}

/// A spreadsheet's CSV loads: Excel's byte-order mark and quoted header and unit names
/// (issue 23; the BOM was refused with an invisible character in the message).
#[test]
fn a_spreadsheets_csv_with_a_bom_and_quoted_names_loads() {
    let text = "\u{feff}\"t\",\"z\",\"p1\"\n\"s\",\"m\",\"Pa\"\n0,0.04,7.5e6\n0.001,0.0399,9.1e6\n";
    let m = Measurement::from_csv_str(text, "excel.csv").expect("loads");
    assert_eq!(m.signals(), vec![SignalId::Z, SignalId::P1]);
    assert_eq!(m.column(SignalId::Z).unwrap(), &[0.04, 0.0399]);
}

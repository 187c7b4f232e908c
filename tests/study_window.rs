//! The Study panel and the measurement in the window (egui_kittest, no display): a study
//! runs on background threads while frames keep coming, its points are `hydropos sweep`'s
//! rows bit for bit, a failed value shows its error while the rest complete, clicking a point
//! pins that run, and a measurement is drawn in the panes (a bad one is refused with its
//! file, line and column).
// A test that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command as Process;
use std::time::{Duration, Instant};

use eframe::egui;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

use hydropos::analysis::paper::ROWS;
use hydropos::app::study::setup::{ScenarioChoice, Setup};
use hydropos::app::ui::study_panel::row_factors;
use hydropos::app::{AppCore, HydroUi};
use hydropos::model::geometry::Target;
use hydropos::model::Params;
use hydropos::study::run::{params_with, run_case};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn data(name: &str) -> PathBuf {
    root().join("tests/data").join(name)
}

fn window() -> Harness<'static, HydroUi> {
    window_of(AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap())
}

/// The window around `core`, 1280×800.
fn window_of(core: AppCore) -> Harness<'static, HydroUi> {
    Harness::builder()
        .with_size([1280.0, 800.0])
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core))
}

/// The window drawn by kittest's wgpu renderer (for pictures and pixel checks), with the
/// paper's move played to its end and paused.
fn drawn_window() -> Harness<'static, HydroUi> {
    let core = common::window::core_played("paper_no_damper.toml");
    Harness::builder()
        .with_size([1280.0, 800.0])
        .with_step_dt(1.0 / 60.0)
        .wgpu()
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core))
}

/// Opens the panel with S, fills the form and clicks Run.
fn run_study(h: &mut Harness<'static, HydroUi>, setup: Setup) {
    h.run_steps(2);
    h.key_press(egui::Key::S);
    h.run_steps(2);
    assert!(h.state().study.open, "S opens the Study panel");
    h.state_mut().study.setup = setup;
    h.run_steps(1);
    h.get_by_label("Run").click();
    h.run_steps(1);
    assert!(h.state().study.job.is_some(), "Run starts the study");
}

/// Steps frames until the study is done; how many frames ran while it was in flight.
fn finish(h: &mut Harness<'static, HydroUi>) -> usize {
    let t0 = Instant::now();
    let mut in_flight = 0;
    loop {
        let running = h.state().study.job.as_ref().unwrap().running();
        if !running {
            break;
        }
        h.step();
        in_flight += 1;
        assert!(
            t0.elapsed() < Duration::from_secs(900),
            "the study did not finish"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    h.run_steps(2);
    in_flight
}

fn f_c_study(n: usize) -> Setup {
    Setup {
        name: "F_c".into(),
        lo: "60".into(),
        hi: "140".into(),
        n,
        log: false,
        scenario: ScenarioChoice::PaperNoDamper,
        ..Setup::default()
    }
}

#[test]
fn a_study_fills_in_while_frames_come_and_equals_the_sweep_bit_for_bit() {
    let mut h = window();
    // enough runs that the study outlasts a few frames, also on a loaded machine (30 runs of
    // the optimised model were done within one frame while a build shared the cores)
    let setup = f_c_study(200);
    run_study(&mut h, setup.clone());
    let t_live = h.state().core.time();
    // frames keep coming while the runs are in flight, and rows come in between them
    let mut frames_with_partial = 0;
    let t0 = Instant::now();
    let mut in_flight = 0;
    while h.state().study.job.as_ref().unwrap().running() {
        let f0 = Instant::now();
        h.step();
        let took = f0.elapsed();
        in_flight += 1;
        let job = h.state().study.job.as_ref().unwrap();
        if job.done() > 0 && job.done() < job.total() {
            frames_with_partial += 1;
        }
        // a frame never waits for a run (a debug run of the move takes far longer)
        assert!(took < Duration::from_secs(2), "a frame took {took:?}");
        assert!(
            t0.elapsed() < Duration::from_secs(900),
            "the study did not finish"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        in_flight >= 3,
        "only {in_flight} frames while the study ran"
    );
    assert!(
        frames_with_partial >= 1,
        "the points did not fill in one by one"
    );
    assert!(h.state().core.time() > t_live, "the live run stood still");
    h.run_steps(2);

    let ui = h.state();
    let job = ui.study.job.as_ref().unwrap();
    assert_eq!(job.done(), 200);
    assert_eq!(job.failed(), 0);
    // the same as run_case with the same --set, bit for bit
    let base = Params::paper().unwrap().to_toml();
    let sc = hydropos::scenario::builtin("paper_no_damper.toml").unwrap();
    for (k, row) in job.rows.iter().enumerate() {
        let row = row.as_ref().unwrap();
        let p = params_with(&base, &job.study.plan.overrides(k)).unwrap();
        let direct = run_case(&p, &sc, Default::default(), None).unwrap();
        let q = row_factors(row).unwrap();
        for r in &ROWS {
            assert_eq!(
                (r.get)(&q).to_bits(),
                (r.get)(&direct.moves[0].factors).to_bits(),
                "{} of run {k}",
                r.field
            );
        }
    }
    // ... and as `hydropos sweep --json` with the panel's --vary
    let arg = setup.vary_arg(ui.core.params()).unwrap();
    let out = Process::new(env!("CARGO_BIN_EXE_hydropos"))
        .args(["sweep", "--scenario"])
        .arg(root().join("assets/scenarios/paper_no_damper.toml"))
        .args(["--vary", &arg, "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // compared as the JSON's text: serde_json's parse of a number is not always the nearest
    // double, its printing (ryu, shortest round trip) is exact
    let text = String::from_utf8(out.stdout).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["runs"].as_array().unwrap().len(), 200);
    // a run's keys are in order (error, moves, params): its factors lie between the previous
    // run's params and its own
    let mut from = 0;
    for (k, row) in job.rows.iter().enumerate() {
        let row = row.as_ref().unwrap();
        let q = serde_json::to_value(row_factors(row).unwrap()).unwrap();
        let factors = format!("\"factors\":{q}");
        let params = format!("\"params\":{}", serde_json::json!({ "F_c": row.values[0] }));
        let f = from
            + text[from..]
                .find(&factors)
                .unwrap_or_else(|| panic!("run {k}: the sweep has not the panel's {factors}"));
        let p = f + text[f..]
            .find(&params)
            .unwrap_or_else(|| panic!("run {k}: no {params} after its factors"));
        assert!(
            !text[f..p].contains("\"params\""),
            "run {k}: the panel's factors are another run's"
        );
        from = p + params.len();
    }
}

#[test]
fn a_refused_value_shows_its_error_and_the_rest_complete() {
    let mut h = window();
    // C_max must be >= C_min = 8.5e-15 m^3/Pa: the first value is refused, not the study
    run_study(
        &mut h,
        Setup {
            name: "C_max".into(),
            lo: "4e-15".into(),
            hi: "4.2e-14".into(),
            n: 3,
            log: false,
            scenario: ScenarioChoice::PaperNoDamper,
            ..Setup::default()
        },
    );
    finish(&mut h);
    let job = h.state().study.job.as_ref().unwrap();
    assert_eq!(job.done(), 3);
    assert_eq!(job.failed(), 1);
    assert!(row_factors(job.rows[0].as_ref().unwrap()).is_err());
    assert!(row_factors(job.rows[1].as_ref().unwrap()).is_ok());
    assert!(row_factors(job.rows[2].as_ref().unwrap()).is_ok());
    // the error is on screen with the value
    let shown = h.query_by_label_contains("C_max = 4e-15 m³/Pa: `C_max`");
    assert!(shown.is_some(), "the failed value's error is not shown");
    assert!(h.query_by_label_contains("must be >= C_min").is_some());
    assert!(h.query_by_label_contains("1 failed").is_some());
}

#[test]
fn a_range_the_rule_refuses_is_not_started_and_says_why() {
    let mut h = window();
    h.run_steps(2);
    h.key_press(egui::Key::S);
    h.run_steps(2);
    h.state_mut().study.setup = Setup {
        lo: "-5".into(),
        ..f_c_study(3)
    };
    h.run_steps(1);
    h.get_by_label("Run").click();
    h.run_steps(2);
    assert!(h.state().study.job.is_none());
    assert!(h
        .query_by_label_contains("LO = -5 N: `F_c` = -5 N is not allowed")
        .is_some());
}

#[test]
fn clicking_a_point_pins_that_run() {
    let mut h = window();
    run_study(&mut h, f_c_study(3));
    finish(&mut h);
    let positions = h.state().study.point_positions.clone();
    assert_eq!(positions.len(), 3, "every point is drawn");
    let (k, pos) = positions[2];
    h.hover_at(pos);
    h.run_steps(1);
    h.event(egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: Default::default(),
    });
    h.event(egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: Default::default(),
    });
    h.run_steps(2);
    let t0 = Instant::now();
    while h.state().study.pin_job.is_some() {
        h.step();
        assert!(
            t0.elapsed() < Duration::from_secs(300),
            "the pin never came"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    h.run_steps(2);
    let ui = h.state();
    let job = ui.study.job.as_ref().unwrap();
    let value = job.study.plan.points[k][0];
    assert_eq!(ui.core.run.pins.len(), 1, "{:?}", ui.study.message);
    let pin = &ui.core.run.pins.pins[0];
    assert_eq!(pin.params.F_c.to_bits(), value.to_bits());
    assert!(pin.history.len() > 100);
    // the pin's move is the point's (the window's sampling does not change the run)
    let q = row_factors(job.rows[k].as_ref().unwrap()).unwrap();
    assert_eq!(pin.factors().unwrap().factors, q);
    assert!(
        h.query_by_label_contains("F_c 140 N").is_some(),
        "the compare panel names it"
    );
}

/// Pixels of the measured points' colour inside the z pane.
fn measured_pixels(h: &mut Harness<'static, HydroUi>) -> usize {
    measured_pixels_in(h, hydropos::app::ui::Pane::Z)
}

/// Pixels of the measured points' colour inside `pane`.
fn measured_pixels_in(h: &mut Harness<'static, HydroUi>, pane: hydropos::app::ui::Pane) -> usize {
    let img = h.render().unwrap();
    let rect = common::window::pane_rect(h, pane);
    let c = hydropos::palette::ui::MEASURED_DARK;
    let ppp = h.ctx.pixels_per_point();
    let mut n = 0;
    for y in (rect.top() * ppp) as u32..(rect.bottom() * ppp) as u32 {
        for x in (rect.left() * ppp) as u32..(rect.right() * ppp) as u32 {
            let p = img.get_pixel(x.min(img.width() - 1), y.min(img.height() - 1));
            if p[0].abs_diff(c.r()) < 8 && p[1].abs_diff(c.g()) < 8 && p[2].abs_diff(c.b()) < 8 {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn a_good_measurement_is_drawn_in_the_panes_with_its_factors() {
    let mut h = drawn_window();
    h.run_steps(3);
    let before = measured_pixels(&mut h);
    let before_error = measured_pixels_in(&mut h, hydropos::app::ui::Pane::Error);
    h.get_by_label("Measurement").click();
    h.run_steps(2);
    let file = data("rig_no_damper.csv");
    let bytes = std::fs::read(&file).unwrap();
    h.state_mut().measured.path = file.display().to_string();
    h.run_steps(1);
    h.get_by_label("Load").click();
    h.run_steps(3);
    assert!(
        h.state().measured.loaded.is_some(),
        "{:?}",
        h.state().measured.error
    );
    let after = measured_pixels(&mut h);
    assert!(
        after > before + 100,
        "the measured points are not drawn in the z pane ({before} -> {after} pixels)"
    );
    // and as z − z_target in the error pane, against the run's targets
    let after_error = measured_pixels_in(&mut h, hydropos::app::ui::Pane::Error);
    assert!(
        after_error > before_error + 50,
        "the measured points are not drawn in the z − z_target pane \
         ({before_error} -> {after_error} pixels)"
    );
    // the factors beside the model's
    assert!(h.query_by_label("measured − model").is_some());
    assert!(h.query_by_label_contains("301 samples").is_some());
    // the file is only read
    assert_eq!(std::fs::read(&file).unwrap(), bytes);
    h.get_by_label("Clear").click();
    h.run_steps(2);
    assert!(h.state().measured.loaded.is_none());
}

#[test]
fn a_bad_measurement_shows_its_file_line_and_column() {
    let mut h = window();
    h.run_steps(2);
    h.get_by_label("Measurement").click();
    h.run_steps(2);
    for bad in [
        "bad_nan.csv",
        "bad_unsorted_t.csv",
        "bad_unknown_column.csv",
    ] {
        let file = data(bad);
        let expected = hydropos::measured::Measurement::load(&file).unwrap_err();
        h.state_mut().measured.path = file.display().to_string();
        h.run_steps(1);
        h.get_by_label("Load").click();
        h.run_steps(2);
        let text = format!("refused: {expected}");
        assert!(text.contains(bad) && text.contains(", line "), "{text}");
        assert!(
            h.query_by_label(&text).is_some(),
            "`{text}` is not on screen"
        );
        assert!(h.state().measured.loaded.is_none());
    }
    // the window goes on
    let t = h.state().core.time();
    h.run_steps(3);
    assert!(h.state().core.time() > t);
}

/// A scenario played to its end can still be studied ("the scenario played"): the study
/// runs that scenario, not the paper's move, and the choice is not greyed.
#[test]
fn a_finished_scenario_can_be_studied() {
    let core = common::window::core_played("paper_damper.toml");
    assert!(
        core.run.runner.scenario().is_none(),
        "the run let go of it at its end"
    );
    let mut h = window_of(core);
    run_study(
        &mut h,
        Setup {
            scenario: ScenarioChoice::Current,
            ..f_c_study(3)
        },
    );
    finish(&mut h);
    let job = h.state().study.job.as_ref().unwrap();
    let damper = hydropos::scenario::builtin("paper_damper.toml").unwrap();
    assert_eq!(job.study.scenario.name, damper.name);
    assert_eq!(job.done(), 3);
}

/// Every factor plot gets the same data area, the last one's axis title included, so each
/// has its value labels (the last, |Δz|, once had a shorter one and no labels at 1280×800).
#[test]
fn the_factor_plots_have_equal_data_areas() {
    let mut h = window();
    run_study(&mut h, f_c_study(5));
    finish(&mut h);
    let frames = h.state().study.plot_frames.clone();
    assert_eq!(frames.len(), 5, "five factors, five plots: {frames:?}");
    let (lo, hi) = frames.iter().fold((f32::INFINITY, 0.0f32), |(a, b), r| {
        (a.min(r.height()), b.max(r.height()))
    });
    assert!(hi - lo < 1.0, "the plots' data areas differ: {frames:?}");
}

#[test]
fn snapshot_of_the_study_panel_with_its_curves() {
    let mut h = drawn_window();
    run_study(&mut h, f_c_study(11));
    finish(&mut h);
    h.run_steps(3);
    h.snapshot_options(
        "study_panel",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(500),
    );
}

/// Issue 25, item 8: a tolerance study from the panel — the parameter drawn about its value —
/// shows the share of runs within the limit and the factors' spread exactly as `hydropos
/// sweep --vary NAME=normal:VALUE:SD --samples N --seed S --spec LIMIT` prints them, and a
/// histogram of each factor holding every run that ran.
#[test]
fn a_tolerance_study_in_the_panel_is_the_sweeps() {
    use hydropos::app::study::setup::Kind;
    let mut h = window();
    run_study(
        &mut h,
        Setup {
            kind: Kind::Tolerance,
            name: "F_c".into(),
            sd: "15".into(),
            runs: 12,
            seed: 7,
            spec: "deviation_mm<=1.5".into(),
            scenario: ScenarioChoice::PaperNoDamper,
            ..Setup::default()
        },
    );
    finish(&mut h);
    h.run_steps(2);
    let out = Process::new(env!("CARGO_BIN_EXE_hydropos"))
        .args(["sweep", "--scenario"])
        .arg(root().join("assets/scenarios/paper_no_damper.toml"))
        .args([
            "--vary",
            "F_c=normal:100:15",
            "--samples",
            "12",
            "--seed",
            "7",
        ])
        .args(["--spec", "deviation_mm<=1.5", "--jobs", "1"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed = String::from_utf8(out.stdout).unwrap();
    let within = printed
        .lines()
        .find(|l| l.starts_with("within deviation_mm<=1.5"))
        .unwrap_or_else(|| panic!("no share in:\n{printed}"));
    assert!(
        h.query_by_label(within).is_some(),
        "the panel lacks `{within}`; sweep printed:\n{printed}"
    );
    // each factor's spread: sweep's mean, sd, min and max to the printed digits
    let job = h.state().study.job.as_ref().unwrap();
    let rows: Vec<&hydropos::study::run::Row> = job.rows.iter().flatten().collect();
    for row in &ROWS {
        let v = hydropos::study::spread::values(&rows, row);
        let Some(sp) = hydropos::study::spread::spread(&v) else {
            continue;
        };
        assert_eq!(
            sp.bins.iter().map(|b| b.2).sum::<usize>(),
            v.len(),
            "{}",
            row.field
        );
        let line = format!(
            "{:<22} {:>10.3} {:>10.3} {:>10.3} {:>10.3}",
            format!("{} [{}]", row.field, row.unit),
            sp.mean,
            sp.sd,
            sp.min,
            sp.max
        );
        assert!(
            printed.contains(&line),
            "sweep did not print `{line}`:\n{printed}"
        );
    }
}

//! The window as an instrument (egui_kittest, no display): the timeline and the cursor show
//! the run's exact state at a past instant, ← / → step one sample, "continue from here"
//! branches, the model's events are on screen, and pinned runs are drawn and compared.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::process::Command as Process;

use eframe::egui;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

use hydropos::app::history::Series;
use hydropos::app::{AppCore, Command, HydroUi};
use hydropos::model::geometry::Target;
use hydropos::model::Params;
use hydropos::run::{run_scenario, Fanout, Log, Sink};
use hydropos::scene::{Part, SceneState};
use hydropos::sim::{ControlChange, SimConfig};

const SCENARIO: &str = "paper_no_damper.toml";

fn scenario_file() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/paper_no_damper.toml")
}

/// The window with the paper's move played to its end (paused there).
fn played() -> Harness<'static, HydroUi> {
    let core = common::window::core_played(SCENARIO);
    Harness::builder()
        .with_size([1280.0, 800.0])
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core))
}

fn settle(h: &mut Harness<'static, HydroUi>) {
    h.run_steps(2);
}

/// `hydropos simulate --csv` of the paper's move: (t, z [m]) per row.
fn csv_z() -> Vec<(f64, f64)> {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let out = Process::new(env!("CARGO_BIN_EXE_hydropos"))
        .args(["simulate", "--scenario"])
        .arg(scenario_file())
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let iz = head.iter().position(|h| *h == "z").unwrap();
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[iz])
        })
        .collect()
}

fn z_at(rows: &[(f64, f64)], t: f64) -> f64 {
    rows.iter()
        .find(|r| (r.0 - t).abs() < 1e-9)
        .unwrap_or_else(|| panic!("no CSV row at t = {t}"))
        .1
}

/// The piston's position in the 3D scene [m] (its transform's translation along the axis).
fn scene_z(h: &Harness<'static, HydroUi>) -> f64 {
    let core = &h.state().core;
    let st = SceneState::from_snapshot(&core.run.scene, &core.snapshot());
    st.part(Part::Piston).transform[3][0] as f64
}

#[test]
fn dragging_the_timeline_shows_the_simulations_state_at_that_time() {
    let rows = csv_z();
    let mut h = played();
    settle(&mut h);
    // the layout settled (the panels take their sizes over the first frames)
    h.run_steps(6);
    let strip = h.get_by_label("timeline").rect();
    let end = h.state().core.time();
    // press at 20 % of the strip, drag to 40 % (of the strip as it is then: the controls at
    // its left may widen for the factors at the cursor, moving the strip's left end)
    let at =
        |strip: egui::Rect, u: f32| egui::pos2(strip.left() + u * strip.width(), strip.center().y);
    h.drag_at(at(strip, 0.2));
    settle(&mut h);
    // the strip may move again as the cursor's factors change the controls' width: the
    // pointer follows it to 40 % of the strip as it is drawn, as a user's hand would
    let mut strip = h.get_by_label("timeline").rect();
    for _ in 0..4 {
        h.hover_at(at(strip, 0.4));
        settle(&mut h);
        let now = h.get_by_label("timeline").rect();
        if now == strip {
            break;
        }
        strip = now;
    }
    h.drop_at(at(strip, 0.4));
    settle(&mut h);
    let core = &h.state().core;
    let t = core.shown_time();
    assert!(core.playback.cursor.is_some(), "the cursor is set");
    assert!(
        (t - 0.4 * end).abs() < 0.01 * end,
        "cursor at {t} s, dragged to {}",
        0.4 * end
    );
    // on a sample of the history, and the state there is the batch run's
    assert!(core.run.history.t.contains(&t), "{t} is a sample time");
    let want = z_at(&rows, t);
    let snap = core.snapshot();
    assert!(
        (snap.state.z - want).abs() < 1e-9,
        "z {} vs CSV {want}",
        snap.state.z
    );
    // the scene draws the piston there (f32)
    assert!(
        (scene_z(&h) - want).abs() < 1e-6,
        "{} vs {want}",
        scene_z(&h)
    );
    // the 3D view now differs from the end's state
    assert!((snap.state.z - h.state().core.run.runner.snapshot().state.z).abs() > 1e-4);
}

#[test]
fn arrows_step_one_sample_home_and_end() {
    let rows = csv_z();
    let mut h = played();
    settle(&mut h);
    h.state_mut().core.push(Command::SetCursor(0.05));
    settle(&mut h);
    let t0 = h.state().core.shown_time();
    let ts = h.state().core.run.history.t.clone();
    let i = ts.iter().position(|&t| t == t0).expect("a sample");
    h.key_press(egui::Key::ArrowLeft);
    settle(&mut h);
    assert_eq!(h.state().core.shown_time(), ts[i - 1]);
    assert!((h.state().core.snapshot().state.z - z_at(&rows, ts[i - 1])).abs() < 1e-9);
    h.key_press(egui::Key::ArrowRight);
    settle(&mut h);
    assert_eq!(h.state().core.shown_time(), ts[i]);
    h.key_press(egui::Key::ArrowRight);
    settle(&mut h);
    assert_eq!(h.state().core.shown_time(), ts[i + 1]);
    assert!((h.state().core.snapshot().state.z - z_at(&rows, ts[i + 1])).abs() < 1e-9);
    h.key_press(egui::Key::Home);
    settle(&mut h);
    assert_eq!(h.state().core.shown_time(), ts[0]);
    h.key_press(egui::Key::End);
    settle(&mut h);
    assert!(h.state().core.playback.cursor.is_none());
    assert_eq!(h.state().core.shown_time(), h.state().core.time());
}

#[test]
fn the_cursor_state_equals_every_sample_and_replay_runs_through_the_history() {
    let mut h = played();
    settle(&mut h);
    let core = &mut h.state_mut().core;
    // every 97th sample: the cursor's state is the history's sample, bit for bit
    let ts = core.run.history.t.clone();
    let zs = core.run.history.values(Series::Z).to_vec();
    for k in (0..ts.len() - 1).step_by(97) {
        core.push(Command::SetCursor(ts[k]));
        core.frame(0.0);
        let z = core.snapshot().state.z;
        assert_eq!(core.shown_time(), ts[k]);
        assert_eq!(z, zs[k], "sample {k} at t = {}", ts[k]);
    }
    // replay from 0.1 s at 1/20×: one frame of 1/60 s moves the cursor by 1/1200 s, with no
    // new simulation (the run's time stays)
    let end = core.time();
    core.push(Command::SetCursor(0.1));
    core.push(Command::Play);
    core.frame(0.0);
    let t = core.shown_time();
    core.frame(1.0 / 60.0);
    assert!(core.playback.replaying());
    assert!((core.shown_time() - t - 0.05 / 60.0).abs() < 1e-12);
    assert_eq!(core.time(), end);
    // at 1×, half a second of frames reaches the present and stops there
    core.push(Command::SetTimeScale(0));
    for _ in 0..40 {
        core.frame(1.0 / 60.0);
    }
    assert!(core.playback.cursor.is_none() && !core.playback.playing);
    assert_eq!(core.time(), end);
}

#[test]
fn continue_from_here_with_a_reversal_equals_the_branched_batch_run() {
    let mut h = played();
    settle(&mut h);
    let core = &mut h.state_mut().core;
    core.push(Command::SetCursor(0.1));
    core.frame(0.0);
    let tb = core.shown_time();
    let before = core.controls();
    core.push(Command::ContinueFromHere);
    core.push(Command::Control(ControlChange::ReverseValves));
    core.frame(0.0);
    assert!(core.playback.cursor.is_none());
    assert_eq!(core.time(), tb);
    let t_end = 0.25;
    core.run_to(t_end);

    // The same branch as a scenario: the paper's events before tb and the reversal at tb.
    let mut sc = hydropos::scenario::builtin(SCENARIO).unwrap();
    sc.events.retain(|e| e.t < tb);
    sc.events.push(hydropos::scenario::Event {
        t: tb,
        valve_1: Some(before.valve_2),
        valve_2: Some(before.valve_1),
        sleeve_deg: None,
        damper: None,
    });
    sc.duration = t_end;
    let mut hist = hydropos::app::history::History::default();
    let mut log = Log::default();
    let mut sinks: [&mut dyn Sink; 2] = [&mut hist, &mut log];
    run_scenario(
        &Params::paper().unwrap(),
        &sc,
        SimConfig::default(),
        Some(hydropos::app::core::HISTORY_DT),
        &mut Fanout(&mut sinks),
    )
    .unwrap();
    let core = &h.state().core;
    assert_eq!(core.run.history.t, hist.t, "the same sample times");
    for s in Series::ALL {
        let (a, b) = (core.run.history.values(s), hist.values(s));
        let worst = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        // SI (m, Pa, m/s): 1e-12 m, 1e-3 Pa or better
        assert!(
            worst
                <= if matches!(s, Series::Dp | Series::Pa) {
                    1e-3
                } else {
                    1e-12
                },
            "{:?}: max difference {worst}",
            s
        );
    }
    // the log too: the events of the branch are the batch run's
    let kinds = |l: &[hydropos::run::ModelEvent]| -> Vec<(String, f64)> {
        l.iter()
            .filter(|e| e.t < t_end)
            .map(|e| (e.kind.name().to_string(), e.t))
            .collect()
    };
    let (a, b) = (kinds(&core.run.log.events), kinds(&log.events));
    assert_eq!(a.len(), b.len(), "{a:?}\nvs\n{b:?}");
    for (x, y) in a.iter().zip(&b) {
        assert!(x.0 == y.0 && (x.1 - y.1).abs() < 1e-9, "{x:?} vs {y:?}");
    }
    assert!(a.iter().any(|e| e.0 == "move_start" && e.1 == tb), "{a:?}");
}

#[test]
fn the_event_markers_and_the_list_are_the_json_event_list() {
    let out = Process::new(env!("CARGO_BIN_EXE_hydropos"))
        .args(["simulate", "--json", "--scenario"])
        .arg(scenario_file())
        .output()
        .unwrap();
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let want: Vec<(String, f64, String)> = json["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["kind"].as_str().unwrap().to_string(),
                e["t"].as_f64().unwrap(),
                e["text"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert!(want.len() >= 4, "{want:?}");
    let mut h = played();
    settle(&mut h);
    let end = h.state().core.time();
    let markers = hydropos::app::ui::event_markers(&h.state().core.run.log.events, 0.0, end);
    // the window played the scenario to its end: the same events (the batch adds the move's
    // end at the duration, the window closes the move only when the next begins)
    let got: Vec<(String, f64)> = markers
        .iter()
        .map(|m| (m.kind.name().to_string(), m.t))
        .collect();
    let want_kt: Vec<(String, f64)> = want
        .iter()
        .filter(|e| e.0 != "move_end")
        .map(|e| (e.0.clone(), e.1))
        .collect();
    assert_eq!(got.len(), want_kt.len(), "{got:?}\nvs\n{want_kt:?}");
    for (g, w) in got.iter().zip(&want_kt) {
        assert!(g.0 == w.0 && (g.1 - w.1).abs() < 1e-6, "{g:?} vs {w:?}");
    }
    // the list (E) shows each event's text; clicking one's time shows that instant
    h.key_press(egui::Key::E);
    h.run_steps(5);
    let stick = want.iter().find(|e| e.0 == "stick").unwrap();
    assert!(h.query_by_label_contains(&stick.2).is_some(), "{}", stick.2);
    // (through AccessKit: kittest's pointer click lands on a new window before it takes clicks)
    h.get_by_label(&format!("{:.6} s", stick.1))
        .click_accesskit();
    settle(&mut h);
    let t = h.state().core.shown_time();
    assert!((t - stick.1).abs() <= 0.5e-4 + 1e-12, "{t} vs {}", stick.1);
}

#[test]
fn factors_are_provisional_until_the_piston_has_settled() {
    let mut h = played();
    settle(&mut h);
    let core = &mut h.state_mut().core;
    core.push(Command::SetCursor(0.01));
    core.frame(0.0);
    assert!(core.factors_status(false).starts_with("(provisional"));
    core.push(Command::CursorEnd);
    core.frame(0.0);
    assert!(
        core.factors_status(false).starts_with("(settled"),
        "{}",
        core.factors_status(false)
    );
}

#[test]
fn a_pinned_run_is_drawn_and_its_factors_shown() {
    // the plots wide (their default column beside the 3D view is narrow): the pin's line
    // has pixels enough to count
    let core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    let mut app = HydroUi::new(core);
    app.plot_fraction = 0.7;
    let mut h = common::window::harness_3d(app, [1280.0, 800.0]);
    settle(&mut h);
    h.get_by_label("Paper A/B").click();
    settle(&mut h);
    assert_eq!(
        h.state().core.run.pins.len(),
        2,
        "{:?}",
        h.state().core.notice
    );
    assert!(h.query_all_by_label_contains("A: damper off").count() >= 1);
    assert!(h.query_all_by_label_contains("B: damper on").count() >= 1);
    assert!(h.query_by_label("B − A").is_some());
    // the factors of each pin in the table: A's overshoot (about 5 %) as written there
    let a = h.state().core.run.pins.pins[0].factors().unwrap();
    let ov = format!("{:.2}", a.factors.overshoot_pct);
    assert!(h.query_all_by_label(&ov).count() >= 1, "{ov}");
    h.state_mut().range = hydropos::app::ui::PlotRange::Full;
    h.state_mut().core.push(Command::SetTimeScale(0));
    h.run_steps(30);
    let orange = |img: &image::RgbaImage| {
        img.pixels()
            .filter(|p| {
                let c = hydropos::palette::ui::PINS[0];
                (p[0] as i32 - c.r() as i32).abs() < 30
                    && (p[1] as i32 - c.g() as i32).abs() < 30
                    && (p[2] as i32 - c.b() as i32).abs() < 30
            })
            .count()
    };
    let error_pane = |h: &Harness<'static, HydroUi>| {
        common::window::pane_rect(h, hydropos::app::ui::Pane::Error)
    };
    let in_rect = |img: &image::RgbaImage, r: egui::Rect, ppp: f32| {
        let mut part = image::RgbaImage::new(img.width(), img.height());
        for y in (r.top() * ppp) as u32..((r.bottom() * ppp) as u32).min(img.height()) {
            for x in (r.left() * ppp) as u32..((r.right() * ppp) as u32).min(img.width()) {
                part.put_pixel(x, y, *img.get_pixel(x, y));
            }
        }
        part
    };
    let ppp = h.ctx.pixels_per_point();
    let img = h.render().unwrap();
    let shown = orange(&img);
    // in z − z_target too, against the pin's own targets
    let shown_error = orange(&in_rect(&img, error_pane(&h), ppp));
    h.state_mut().core.push(Command::ShowPin(0, false));
    h.run_steps(2);
    let img = h.render().unwrap();
    let hidden = orange(&img);
    let hidden_error = orange(&in_rect(&img, error_pane(&h), ppp));
    assert!(
        shown > hidden + 200,
        "pin A's pixels: {shown} shown, {hidden} hidden"
    );
    assert!(
        // (the error pane's share of the pin's line: a narrower column than before issue 25)
        shown_error > hidden_error + 25,
        "pin A's pixels in z − z_target: {shown_error} shown, {hidden_error} hidden"
    );
}

/// The harness with kittest's wgpu renderer and the 3D view installed (as tests/ui.rs).
fn harness_with_3d() -> Harness<'static, HydroUi> {
    harness_with_3d_sized([1280.0, 800.0])
}

fn harness_with_3d_sized(size: [f32; 2]) -> Harness<'static, HydroUi> {
    let core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    common::window::harness_3d(HydroUi::new(core), size)
}

#[test]
fn snapshot_mid_move_with_a_pinned_reference() {
    let mut h = harness_with_3d();
    settle(&mut h);
    h.state_mut().core.push(Command::PinPaperAB);
    settle(&mut h);
    h.state_mut().core.push(Command::ShowPin(1, false));
    h.get_by_label("Reverse valves").click();
    h.run_steps(40);
    h.get_by_label("Pause").click();
    settle(&mut h);
    h.state_mut().core.push(Command::CursorStep(-200));
    settle(&mut h);
    h.snapshot_options(
        "hydropos_window_pinned",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(500),
    );
}

#[test]
fn snapshot_at_1920_of_a_past_instant_with_the_event_list() {
    let mut h = harness_with_3d_sized([1920.0, 1080.0]);
    settle(&mut h);
    let sc = hydropos::scenario::builtin(SCENARIO).unwrap();
    h.state_mut().core.play_scenario(&sc).unwrap();
    h.state_mut().core.run_to(sc.duration);
    h.state_mut().core.push(Command::PinRun);
    h.state_mut().range = hydropos::app::ui::PlotRange::Full;
    h.state_mut().show_events = true;
    h.state_mut().core.push(Command::SetCursor(0.06));
    h.run_steps(3);
    h.snapshot_options(
        "hydropos_window_1920_cursor_events",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(1500),
    );
}

#[test]
fn a_past_instant_refuses_controls_until_continue() {
    let mut h = played();
    settle(&mut h);
    let core = &mut h.state_mut().core;
    core.push(Command::SetCursor(0.1));
    core.push(Command::Control(ControlChange::ReverseValves));
    core.frame(0.0);
    let n = core.notice.clone().unwrap();
    assert!(
        n.error && n.text.contains("Continue from here"),
        "{}",
        n.text
    );
    assert!(core.playback.cursor.is_some());
}

/// `hydropos` with `args`, its exit code and its output (stderr then stdout).
fn window_cli(args: &[&str], display: bool, dir: &std::path::Path) -> (i32, String) {
    let mut cmd = if display {
        let runtime = dir.join("xdg");
        std::fs::create_dir_all(&runtime).unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
        let mut c = Process::new("xvfb-run");
        c.args(["-a", "-s", "-screen 0 1280x800x24"])
            .arg(env!("CARGO_BIN_EXE_hydropos"))
            .env("XDG_RUNTIME_DIR", &runtime)
            .env("HOME", dir);
        c
    } else {
        let mut c = Process::new(env!("CARGO_BIN_EXE_hydropos"));
        c.env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("WAYLAND_SOCKET");
        c
    };
    let out = cmd.args(args).output().unwrap();
    let text =
        String::from_utf8_lossy(&out.stderr).to_string() + &String::from_utf8_lossy(&out.stdout);
    (out.status.code().unwrap_or(-1), text)
}

#[test]
fn a_moment_outside_the_scenario_is_refused_before_the_window_opens() {
    let dir = tempfile::tempdir().unwrap();
    let file = scenario_file();
    let file = file.to_str().unwrap();
    let (code, text) = window_cli(&["--scenario", file, "--at", "7"], false, dir.path());
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("--at 7") && text.contains("0 .. "), "{text}");
    assert!(!text.contains("panicked"), "{text}");
    let (code, text) = window_cli(&["--at", "0.1"], false, dir.path());
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--scenario"), "{text}");
    let (code, text) = window_cli(&["--scenario", "nope.toml"], false, dir.path());
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("nope.toml"), "{text}");
}

#[test]
#[ignore = "needs Xvfb"]
fn the_window_opens_at_a_moment_with_the_paper_pinned() {
    common::require_tool("xvfb-run", "apt-get install xvfb xauth");
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("at.png");
    let file = scenario_file();
    let args = [
        "--scenario",
        file.to_str().unwrap(),
        "--at",
        "0.05",
        "--pin-paper-ab",
        "--screenshot",
        shot.to_str().unwrap(),
        "--quit-after-frames",
        "6",
    ];
    let (code, text) = window_cli(&args, true, dir.path());
    assert_eq!(code, 0, "{text}");
    let img = image::open(&shot).unwrap().to_rgb8();
    assert_eq!((img.width(), img.height()), (1280, 800));
    // pin A's dashed curves (its colour) are in the plots
    let c = hydropos::palette::ui::PINS[0];
    let n = img
        .pixels()
        .filter(|p| {
            (p[0] as i32 - c.r() as i32).abs() < 30
                && (p[1] as i32 - c.g() as i32).abs() < 30
                && (p[2] as i32 - c.b() as i32).abs() < 30
        })
        .count();
    assert!(n > 200, "{n} pixels of pin A's colour");
}

/// The played scenario with the Record button pressed, recording into a folder of its own
/// (kept while the harness is used).
fn recording_a_played_run() -> (tempfile::TempDir, Harness<'static, HydroUi>) {
    let dir = tempfile::tempdir().unwrap();
    let mut h = played();
    h.state_mut().core.outputs.record_dir = dir.path().to_path_buf();
    settle(&mut h);
    h.get_by_label("Record").click();
    settle(&mut h);
    assert!(
        h.state().core.outputs.recorder.is_some(),
        "{:?}",
        h.state().core.notice
    );
    (dir, h)
}

#[test]
fn a_branch_is_logged_in_the_recording() {
    let (_dir, mut h) = recording_a_played_run();
    let core = &mut h.state_mut().core;
    core.push(Command::SetCursor(0.1));
    core.push(Command::ContinueFromHere);
    core.push(Command::Control(ControlChange::ReverseValves));
    core.frame(0.0);
    let tb = core.time();
    core.run_to(tb + 0.01);
    h.get_by_label("Stop recording").click();
    settle(&mut h);
    let st = h.state().core.outputs.last_recording.clone().unwrap();
    assert!(st.error.is_none(), "{st:?}");
    let rb = hydropos::record::readback::read_rrd(&st.path.unwrap()).unwrap();
    let log = &rb.entity("controls/log").expect("controls/log").texts;
    let want = format!("operator: branch: continue from t = {tb:.6} s");
    assert!(
        log.iter().any(|l| l.starts_with(&want)),
        "{want} in {log:?}"
    );
    assert!(
        log.iter().any(|l| l.contains("operator: valve I closed")),
        "{log:?}"
    );
}

/// A branch back over a parameter change undoes it in the window (one copy of the parameters,
/// the runner's; the cutaway rebuilt) and says so in the recording, whose parameter document
/// goes back to the set in force at the branch point.
#[test]
fn a_branch_back_over_a_parameter_change_undoes_it_in_the_window_and_the_recording() {
    let (_dir, mut h) = recording_a_played_run();
    let core = &mut h.state_mut().core;
    let paper_fc = core.params().F_c;
    core.push(Command::SetParam(
        hydropos::model::params::ParamId::F_c,
        60.0,
    ));
    core.frame(0.0);
    assert_eq!(core.params().F_c, 60.0);
    let generation = core.run.scene_generation;
    let t_change = core.time();
    core.run_to(t_change + 0.01);
    core.push(Command::SetCursor(t_change - 0.01));
    core.push(Command::ContinueFromHere);
    core.frame(0.0);
    assert_eq!(core.params().F_c, paper_fc, "{:?}", core.notice);
    assert_eq!(core.run.runner.params().F_c, paper_fc);
    assert_eq!(
        core.run.scene_generation,
        generation + 1,
        "the cutaway rebuilt"
    );
    h.get_by_label("Stop recording").click();
    settle(&mut h);
    let st = h.state().core.outputs.last_recording.clone().unwrap();
    assert!(st.error.is_none(), "{st:?}");
    let rb = hydropos::record::readback::read_rrd(&st.path.unwrap()).unwrap();
    let docs = &rb.entity("docs/params").unwrap().texts;
    assert_eq!(
        docs.len(),
        3,
        "the start, the change and its undoing: {docs:?}"
    );
    assert_eq!(docs[2], docs[0], "back to the set the run started with");
    assert_ne!(docs[1], docs[0]);
    let log = &rb.entity("controls/log").unwrap().texts;
    let n = log
        .iter()
        .filter(|l| l.starts_with("operator: parameters F_c = "))
        .count();
    assert_eq!(n, 2, "{log:?}");
}

#[test]
fn save_png_draws_the_pins() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = played();
    h.state_mut().core.outputs.record_dir = dir.path().to_path_buf();
    h.state_mut().core.push(Command::PinPaperAB);
    settle(&mut h);
    let core = &mut h.state_mut().core;
    core.push(Command::SavePlots { t0: 0.0, t1: 0.3 });
    core.frame(0.0);
    let n = core.notice.clone().unwrap();
    assert!(!n.error, "{}", n.text);
    let file = std::fs::read_dir(dir.path())
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let img = image::open(&file).unwrap().to_rgb8();
    let count = |c: (u8, u8, u8)| {
        img.pixels()
            .filter(|p| {
                (p[0] as i32 - c.0 as i32).abs() < 25
                    && (p[1] as i32 - c.1 as i32).abs() < 25
                    && (p[2] as i32 - c.2 as i32).abs() < 25
            })
            .count()
    };
    let [a, b, ..] = hydropos::palette::figure::REFERENCES;
    let (na, nb) = (count((a.0, a.1, a.2)), count((b.0, b.1, b.2)));
    assert!(na > 300 && nb > 300, "pin pixels: A {na}, B {nb}");
}

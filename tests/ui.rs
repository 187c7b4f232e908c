//! UI tests with egui_kittest: clicks and keys on the real interface change what the
//! simulation is told. No display is needed; the snapshot renders with wgpu off-screen.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use eframe::egui;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

use hydropos::app::{AppCore, Command, HydroUi};
use hydropos::model::geometry::Target;
use hydropos::model::Params;
use hydropos::sim::ControlChange;

fn harness() -> Harness<'static, HydroUi> {
    let core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    Harness::builder()
        .with_size([1280.0, 800.0])
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core))
}

/// Two frames: the click is seen in the first, the command applied at the start of the next.
fn settle(h: &mut Harness<'static, HydroUi>) {
    h.run_steps(2);
}

fn applied_since(h: &Harness<'static, HydroUi>, n: usize) -> Vec<Command> {
    h.state().core.applied[n..].to_vec()
}

#[test]
fn valve_i_checkbox_opens_valve_i() {
    let mut h = harness();
    settle(&mut h);
    assert!(!h.state().core.controls().valve_1);
    let n = h.state().core.applied.len();
    h.get_by_label("Valve I").click();
    settle(&mut h);
    assert!(h.state().core.controls().valve_1);
    assert_eq!(
        applied_since(&h, n),
        vec![Command::Control(ControlChange::Valve1(true))]
    );
}

#[test]
fn sleeve_buttons_turn_the_sleeve() {
    let mut h = harness();
    settle(&mut h);
    h.get_by_label("90°").click();
    settle(&mut h);
    // running, the sleeve turns through the angles in between
    let mid = h.state().core.controls().sleeve_deg;
    assert!(
        mid > 0.0 && mid < 90.0,
        "sleeve at {mid}° after the first frames"
    );
    assert_eq!(h.state().core.sleeve_goal(), Some(90.0));
    h.run_steps(60);
    assert_eq!(h.state().core.controls().sleeve_deg, 90.0);
    assert_eq!(h.state().core.sleeve_goal(), None);
    // valve II open at 90 degrees: target 4
    assert_eq!(h.state().core.target(), Some(Target::T4));
    h.get_by_label("270°").click();
    h.run_steps(100);
    assert_eq!(h.state().core.controls().sleeve_deg, 270.0);
    h.get_by_label("0°").click();
    h.run_steps(160);
    assert_eq!(h.state().core.controls().sleeve_deg, 0.0);
    assert_eq!(h.state().core.target(), Some(Target::T3));
}

#[test]
fn reverse_valves_starts_the_papers_move() {
    let mut h = harness();
    settle(&mut h);
    h.get_by_label("Reverse valves").click();
    settle(&mut h);
    let c = h.state().core.controls();
    assert!(c.valve_1 && !c.valve_2);
    assert_eq!(h.state().core.target(), Some(Target::T1));
    // a few frames later the piston has started towards target 1
    h.run_steps(10);
    assert!(h.state().core.snapshot().state.z < 0.04);
    assert!(h.state().core.current_move().is_some());
}

#[test]
fn pause_play_and_reset() {
    let mut h = harness();
    settle(&mut h);
    assert!(h.state().core.playback.playing);
    h.get_by_label("Pause").click();
    settle(&mut h);
    assert!(!h.state().core.playback.playing);
    let t = h.state().core.time();
    h.run_steps(5);
    assert_eq!(h.state().core.time(), t, "paused: time stands still");
    h.get_by_label("Step 1 ms").click();
    settle(&mut h);
    assert!((h.state().core.time() - t - 1e-3).abs() < 1e-9);
    h.get_by_label("Play").click();
    settle(&mut h);
    assert!(h.state().core.playback.playing);
    h.get_by_label("Reverse valves").click();
    h.run_steps(6);
    assert!(h.state().core.time() > 0.0);
    h.get_by_label("Reset").click();
    settle(&mut h);
    assert!(h.state().core.time() < 0.01);
    assert_eq!(h.state().core.target(), Some(Target::T3));
    assert!(h.state().core.applied.contains(&Command::Reset(Target::T3)));
}

#[test]
fn keyboard_shortcuts_and_help() {
    let mut h = harness();
    settle(&mut h);
    h.key_press(egui::Key::Space);
    settle(&mut h);
    assert!(!h.state().core.playback.playing);
    h.key_press(egui::Key::Num2);
    settle(&mut h);
    assert_eq!(h.state().core.target(), Some(Target::T2));
    h.key_press(egui::Key::V);
    settle(&mut h);
    assert!(h.state().core.controls().valve_2);
    h.key_press(egui::Key::F1);
    settle(&mut h);
    assert!(h.state().show_help);
    assert!(h
        .query_by_label_contains("reverse valves I and II")
        .is_some());
}

/// The help overlay's every shortcut can be read at 1280×800: the list is taller than the
/// window there and scrolls inside it (it once ran off the bottom, its last rows out of
/// reach). Presentation type was looked at in the real window (kittest's zoom differs).
#[test]
fn the_help_scrolls_to_its_last_shortcut_inside_the_window() {
    let mut h = harness();
    settle(&mut h);
    h.key_press(egui::Key::F1);
    h.run_steps(4);
    assert!(h.state().show_help);
    let screen = h.ctx.content_rect();
    let (first, _) = hydropos::app::ui::SHORTCUTS[0];
    let (last, _) = hydropos::app::ui::SHORTCUTS.last().unwrap();
    for _ in 0..10 {
        h.get_by_label(first).hover();
        h.event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: egui::vec2(0.0, -200.0),
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Unknown,
            modifiers: egui::Modifiers::NONE,
        });
        h.run_steps(2);
    }
    // the help window's node carries its title, and its rect is the whole window
    let help = h.get_by_label("Help — keyboard shortcuts (F1)").rect();
    let rect = h.get_by_label(last).rect();
    assert!(
        screen.contains_rect(help) && help.contains_rect(rect),
        "`{last}` at {rect:?}, the help at {help:?}, the window {screen:?}"
    );
}

#[test]
fn an_invalid_parameter_is_refused_with_the_reason() {
    let mut h = harness();
    settle(&mut h);
    h.state_mut().core.push(Command::SetParam(
        hydropos::model::params::ParamId::F_c,
        -1.0,
    ));
    settle(&mut h);
    let n = h.state().core.notice.clone().unwrap();
    assert!(n.error && n.text.contains("F_c"));
    assert!(h.query_by_label_contains("refused").is_some());
    // the run goes on
    let t = h.state().core.time();
    h.run_steps(3);
    assert!(h.state().core.time() > t);
}

/// The harness with kittest's wgpu renderer, with the 3D view's resources installed in it,
/// so the snapshot shows the cutaway drawn by the same paint callback as the window.
fn harness_with_3d() -> Harness<'static, HydroUi> {
    let core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    common::window::harness_3d(HydroUi::new(core), [1280.0, 800.0])
}

#[test]
fn snapshot_of_the_whole_window() {
    let mut h = harness_with_3d();
    settle(&mut h);
    h.get_by_label("Reverse valves").click();
    h.run_steps(20);
    h.get_by_label("Pause").click();
    settle(&mut h);
    // lavapipe (Vulkan) made the baseline; llvmpipe (GL) differs in ~170 edge pixels of the
    // cutaway, so allow 500 of the 1 024 000 pixels to differ beyond the default threshold
    h.snapshot_options(
        "hydropos_window",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(500),
    );
}

/// A window whose Record button has been clicked, recording into `dir`.
fn recording_harness(dir: &std::path::Path) -> Harness<'static, HydroUi> {
    let mut h = harness();
    h.state_mut().core.outputs.record_dir = dir.to_path_buf();
    settle(&mut h);
    h.get_by_label("Record").click();
    settle(&mut h);
    h
}

/// Stops the window's recording and reads its file back; it must have ended without error.
fn stop_and_read_back(h: &mut Harness<'static, HydroUi>) -> hydropos::record::readback::Readback {
    h.get_by_label("Stop recording").click();
    settle(h);
    let status = h.state().core.outputs.last_recording.clone().unwrap();
    assert!(status.error.is_none(), "{status:?}");
    let rb = hydropos::record::readback::read_rrd(&status.path.unwrap()).unwrap();
    // issue 23: the window's recording is closed with a footer that indexes every chunk
    assert_eq!(
        rb.indexed,
        Some(rb.chunks),
        "the window's recording has no whole footer"
    );
    rb
}

/// Issue 25, item 3: the window's recording shows the oil in the colours the side panel
/// chose — from its start, and again from a change made while it records (in `controls/log`
/// and in the chambers' colours).
#[test]
fn the_window_s_recording_keeps_the_pressure_colours_chosen() {
    use hydropos::scene::PressureColours;
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness();
    h.state_mut().core.outputs.record_dir = dir.path().to_path_buf();
    h.state_mut().pressure_colours = PressureColours::Difference;
    settle(&mut h);
    h.get_by_label("Record").click();
    settle(&mut h);
    h.get_by_label("Reverse valves").click();
    h.run_steps(30);
    // the toolbar shows the span taken, though the file gets it in chunks (issue 23)
    let st = h.state().core.outputs.recorder.as_ref().unwrap().status();
    assert!(st.span_taken() > 0.0, "{st:?}");
    assert!(h.query_by_label_contains("recording session").is_some());
    assert!(
        h.query_by_label_contains(": 0.000 s").is_none(),
        "the toolbar shows no span yet"
    );
    h.state_mut().pressure_colours = PressureColours::Absolute;
    h.run_steps(30);
    let rb = stop_and_read_back(&mut h);
    let log = &rb.entity("controls/log").expect("a controls log").texts;
    let at = |what: &str| log.iter().position(|t| t.contains(what));
    let (diff, abs) = (
        at("pressure colours: difference"),
        at("operator: pressure colours: absolute"),
    );
    assert!(
        diff.is_some() && abs.is_some() && diff < abs,
        "the recording starts in the difference colours, then the absolute: {log:?}"
    );
    let chamber = rb.entity("scene/oil/chamber1").expect("chamber 1 recorded");
    let colours = chamber
        .component_times
        .get("Mesh3D:albedo_factor")
        .map_or(0, Vec::len);
    assert!(
        colours >= 2,
        "chamber 1's colour changed: {colours} colours"
    );
}

/// Issue 22, item 6: a spectrum the user stops on in the Modes panel goes into the recording
/// once — its bars at `analysis/spectrum/<signal>` (amplitude over f in Hz) and a line with
/// its range and peaks in `analysis/log` — and not the spectra of a playing run's frames.
#[test]
fn a_spectrum_stopped_on_while_recording_is_recorded_once() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = recording_harness(dir.path());
    h.state_mut().modes.open = true;
    h.get_by_label("Reverse valves").click();
    h.run_steps(40);
    h.state_mut().core.push(Command::Pause);
    h.run_steps(10);
    let rb = stop_and_read_back(&mut h);
    let bars = rb
        .entity("analysis/spectrum/p1_minus_p2")
        .unwrap_or_else(|| panic!("no spectrum: {:?}", rb.entities.keys().collect::<Vec<_>>()));
    assert!(
        bars.components.iter().any(|c| c == "BarChart:values")
            && bars.components.iter().any(|c| c == "BarChart:abscissa"),
        "{:?}",
        bars.components
    );
    assert_eq!(bars.rows, 1, "one spectrum, the one stopped on");
    let log = &rb.entity("analysis/log").expect("an analysis log").texts;
    assert!(
        log.len() == 1 && log[0].starts_with("spectrum of p1 − p2 [MPa] over"),
        "{log:?}"
    );
}

#[test]
fn record_button_writes_a_readable_recording() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = recording_harness(dir.path());
    assert!(
        h.state().core.outputs.recorder.is_some(),
        "{:?}",
        h.state().core.notice
    );
    // The operator reverses the valves during the recording.
    h.get_by_label("Reverse valves").click();
    h.run_steps(30);
    h.get_by_label("Stop recording").click();
    settle(&mut h);
    assert!(h.state().core.outputs.recorder.is_none());
    let status = h
        .state()
        .core
        .outputs
        .last_recording
        .clone()
        .expect("a finished recording");
    assert!(status.error.is_none(), "{status:?}");
    let path = status.path.expect("a file");
    let rb = hydropos::record::readback::read_rrd(&path).unwrap();
    let z = rb.series("/signals/z");
    let z = if z.is_empty() {
        rb.series("signals/z")
    } else {
        z
    };
    assert!(
        z.len() > 10,
        "z series: {} samples; entities {:?}",
        z.len(),
        rb.entities.keys().collect::<Vec<_>>()
    );
    assert!(
        z.first().unwrap().1 > z.last().unwrap().1,
        "the piston moved towards target 1"
    );
    let log: Vec<&String> = rb.entities.values().flat_map(|e| e.texts.iter()).collect();
    assert!(
        log.iter().any(|t| t.contains("valve I open")),
        "control change logged: {log:?}"
    );
}

#[test]
fn a_parameter_changed_while_recording_is_logged_at_its_time() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = recording_harness(dir.path());
    h.run_steps(10);
    let before = h.state().core.run.scene.clone();
    let area = h.state().core.params().A;
    // Applied at the start of the next frame, before the simulation advances: at this time.
    let t = h.state().core.time();
    h.state_mut().core.push(Command::SetParam(
        hydropos::model::params::ParamId::A,
        1.25 * area,
    ));
    h.run_steps(10);
    let after = h.state().core.run.scene.clone();
    assert!(
        !std::sync::Arc::ptr_eq(&before, &after),
        "the scene was rebuilt"
    );
    h.get_by_label("Stop recording").click();
    settle(&mut h);
    let status = h.state().core.outputs.last_recording.clone().unwrap();
    assert!(status.error.is_none(), "{status:?}");
    let t0 = status.t_first.unwrap();
    assert!(t0 < t);
    let rb = hydropos::record::readback::read_rrd(&status.path.unwrap()).unwrap();

    // The new parameter document, from t on.
    let docs = rb.entity("docs/params").unwrap();
    // times in the recording have a resolution of 1 ns
    let close =
        |a: &[f64], b: [f64; 2]| a.len() == 2 && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 2e-9);
    assert!(
        close(&docs.component_times["TextDocument:text"], [t0, t]),
        "{:?} vs {:?}",
        docs.component_times["TextDocument:text"],
        [t0, t]
    );
    let new_a = format!("A = {}", 1.25 * area);
    assert!(
        !docs.texts[0].contains(&new_a) && docs.texts[1].contains(&new_a),
        "{new_a}"
    );
    // The rebuilt meshes of every part, from t on.
    for part in ["piston", "body", "oil/chamber1", "damper/spool"] {
        let e = rb.entity(&format!("scene/{part}")).unwrap();
        let times = &e.component_times["Mesh3D:vertex_positions"];
        assert!(close(times, [t0, t]), "{part}: {times:?}");
    }
    // And a line in the control log.
    let log = &rb.entity("controls/log").unwrap().texts;
    assert!(
        log.iter()
            .any(|l| l.starts_with("operator: parameters A = ")),
        "{log:?}"
    );
}

#[test]
fn save_png_writes_the_plots_as_a_figure() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = harness();
    h.state_mut().core.outputs.record_dir = dir.path().join("figures");
    h.get_by_label("Reverse valves").click();
    h.run_steps(20);
    h.get_by_label("Save PNG").click();
    settle(&mut h);
    let notice = h.state().core.notice.clone().expect("a notice");
    assert!(!notice.error, "{}", notice.text);
    let files: Vec<_> = std::fs::read_dir(dir.path().join("figures"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    let name = files[0].file_name().unwrap().to_string_lossy().to_string();
    assert!(
        name.starts_with("plots-") && name.ends_with(".png"),
        "{name}"
    );
    assert!(notice.text.contains(&name), "{}", notice.text);
    let img = image::open(&files[0]).unwrap().to_rgb8();
    assert_eq!((img.width(), img.height()), (1400, 60 + 5 * 200));
    // Each pane has its curve: pixels of the line colour in every fifth of the height.
    for k in 0..5 {
        let band = (60 + k * 200)..(60 + (k + 1) * 200);
        let blue = band
            .flat_map(|y| (0..1400).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = img.get_pixel(x, y).0;
                p[2] > 150 && p[0] < 90 && p[1] > 90 && p[1] < 150
            })
            .count();
        assert!(blue > 300, "pane {k}: {blue} line pixels");
    }

    // P does the same: a second figure beside the first, even within the same second.
    h.key_press(egui::Key::P);
    settle(&mut h);
    let n = std::fs::read_dir(dir.path().join("figures"))
        .unwrap()
        .count();
    assert_eq!(n, 2, "{:?}", h.state().core.notice);

    // An unwritable folder is refused with the reason, and the window goes on.
    h.state_mut().core.outputs.record_dir = "/proc/hydropos-figures".into();
    h.get_by_label("Save PNG").click();
    settle(&mut h);
    let notice = h.state().core.notice.clone().expect("a notice");
    assert!(
        notice.error && notice.text.contains("/proc/hydropos-figures"),
        "{}",
        notice.text
    );
}

#[test]
fn a_recorded_sleeve_turn_is_one_log_entry_and_a_continuous_series() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = recording_harness(dir.path());
    h.get_by_label("90°").click();
    h.run_steps(60);
    assert_eq!(h.state().core.controls().sleeve_deg, 90.0);
    h.get_by_label("Stop recording").click();
    settle(&mut h);
    let path = h
        .state()
        .core
        .outputs
        .last_recording
        .clone()
        .unwrap()
        .path
        .unwrap();
    let rb = hydropos::record::readback::read_rrd(&path).unwrap();
    assert!(
        rb.entity("controls/log").is_none_or(|e| e.texts.is_empty()),
        "no control-log entry per step of the turn"
    );
    let log: Vec<String> = rb
        .entity("events/log")
        .expect("events/log")
        .texts
        .iter()
        .filter(|t| t.starts_with("sleeve:"))
        .cloned()
        .collect();
    assert_eq!(
        log,
        vec![
            "sleeve: the operator turns the sleeve from 0° to 90° (target 4)".to_string(),
            "sleeve: the sleeve is at 90°".to_string()
        ],
        "one entry for the command and one for its end, none per step of the turn"
    );
    let angles = rb.series("controls/sleeve_deg");
    assert!(
        angles.iter().any(|&(_, a)| a > 0.0 && a < 90.0),
        "the series passes through the angles in between: {angles:?}"
    );
    assert_eq!(angles.last().unwrap().1, 90.0);
}

/// A window after the paper's move has run for a while, paused.
fn paused_mid_move() -> Harness<'static, HydroUi> {
    let mut h = harness();
    settle(&mut h);
    h.get_by_label("Reverse valves").click();
    h.run_steps(40);
    h.get_by_label("Pause").click();
    settle(&mut h);
    h
}

use common::window::pane_rect;

#[test]
fn hovering_a_plot_shows_the_time_and_every_panes_value() {
    use hydropos::app::ui::{fmt_value, Pane};
    let mut h = paused_mid_move();
    // the default panes: readable at 1280×800
    let rects = h.state().pane_rects();
    assert_eq!(
        rects.iter().map(|(p, _)| *p).collect::<Vec<_>>(),
        [Pane::Dp, Pane::Z, Pane::Error]
    );
    for (p, r) in &rects {
        assert!(r.height() >= 110.0, "{p:?} is {} px tall", r.height());
    }
    let z = pane_rect(&h, Pane::Z);
    h.hover_at(z.center());
    h.run_steps(3);
    let hover = h
        .state()
        .plots
        .hover
        .expect("the pointer is over the z pane");
    assert_eq!(hover.pane, Pane::Z);
    let core = &h.state().core;
    let i = core
        .run
        .history
        .t
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - hover.t).abs().total_cmp(&(b.1 - hover.t).abs()))
        .unwrap()
        .0;
    let t = core.run.history.t[i];
    // the history holds SI; the hover shows mm and MPa
    let zv = core.run.history.values(hydropos::app::history::Series::Z)[i] * 1e3;
    let dp = core.run.history.values(hydropos::app::history::Series::Dp)[i] * 1e-6;
    let zt = hydropos::model::geometry::Target::T1.position(core.params()) * 1e3;
    let want = [
        format!("cursor t = {t:.5} s"),
        format!("z = {} mm", fmt_value(zv)),
        format!("p1 − p2 = {} MPa", fmt_value(dp)),
        format!("z − z_target = {} mm", fmt_value(zv - zt)),
    ];
    for w in want {
        assert!(h.query_by_label(&w).is_some(), "no label `{w}`");
    }
    // the same line in the other panes: the value beside the cursor in each
    assert!(h
        .query_by_label_contains(&format!("{} MPa", fmt_value(dp)))
        .is_some());
}

#[test]
fn m_over_a_pane_maximises_it_and_m_restores() {
    use hydropos::app::ui::Pane;
    let mut h = paused_mid_move();
    let e = pane_rect(&h, Pane::Error);
    let tall = e.height();
    h.hover_at(e.center());
    h.run_steps(2);
    h.key_press(egui::Key::M);
    h.run_steps(2);
    assert_eq!(h.state().visible_panes(), [Pane::Error]);
    let r = pane_rect(&h, Pane::Error);
    assert!(r.height() > 2.3 * tall, "{} px, was {tall} px", r.height());
    h.hover_at(r.center());
    h.run_steps(2);
    h.key_press(egui::Key::M);
    h.run_steps(2);
    assert_eq!(h.state().visible_panes().len(), 3);
}

#[test]
fn the_real_time_factor_is_the_achieved_one_under_a_slow_clock() {
    let mut h = harness();
    // a renderer that manages 4 frames a second: each frame takes 0.25 s of wall time
    let mut now = 0.0;
    h.state_mut().wall_clock = Some(Box::new(move || {
        now += 0.25;
        now
    }));
    h.run_steps(12);
    let r = h
        .state()
        .core
        .playback
        .real_time_factor()
        .expect("measured");
    // a frame advances at most 0.1 s × 1/20 of simulated time: 1/50 of the wall clock
    assert!((r - 0.02).abs() < 1e-6, "{r}");
    // the frame rate holds it back, not the simulation: said so, and not as a warning
    assert!(
        h.query_by_label_contains(
            "  |  playing at 1/50× (asked 1/20×): the frame rate limits it (4.0 frames/s; a frame moves the run by at most 0.1 s of wall time)  |  "
        )
        .is_some(),
        "the status line shows the achieved factor and what limits it"
    );
}

#[test]
fn zoom_keys_leave_the_time_ladder_alone() {
    let mut h = harness();
    settle(&mut h);
    let i = h.state().core.playback.scale_index;
    for k in [egui::Key::Plus, egui::Key::Equals, egui::Key::Minus] {
        h.key_press_modifiers(egui::Modifiers::COMMAND, k);
        settle(&mut h);
        assert_eq!(h.state().core.playback.scale_index, i, "Ctrl {k:?}");
    }
    // without Ctrl the keys step the ladder
    h.key_press(egui::Key::Plus);
    settle(&mut h);
    assert_eq!(h.state().core.playback.scale_index, i - 1);
}

/// One frame's worth of a key press: the real window gets a quick Ctrl+− as one frame's
/// events (Ctrl down, the key down and up, Ctrl up; at 12 frames/s on a software rasteriser a
/// frame is 80 ms long), where kittest's `key_press_modifiers` gives each event a frame.
fn press_in_one_frame(
    h: &mut Harness<'static, HydroUi>,
    modifiers: egui::Modifiers,
    key: egui::Key,
) {
    let k = |pressed| egui::Event::Key {
        key,
        pressed,
        modifiers,
        repeat: false,
        physical_key: None,
    };
    h.input_mut().events.extend([
        egui::Event::ModifiersChanged(modifiers),
        k(true),
        k(false),
        egui::Event::ModifiersChanged(egui::Modifiers::NONE),
    ]);
    h.step();
    settle(h);
}

/// Issue 25: a Ctrl+− or Ctrl+= that the window gets within one frame zooms the interface
/// and leaves the time ladder alone. The frame's modifiers end with Ctrl up and egui zooms
/// at the end of the pass, after the shortcuts have seen the key, so only the key's own
/// modifiers tell: (it stepped the ladder, 1/20× ↔ 1/50×, in the real window).
#[test]
fn a_quick_ctrl_minus_zooms_and_leaves_the_time_ladder_alone() {
    let mut h = harness();
    settle(&mut h);
    let i = h.state().core.playback.scale_index;
    // Ctrl on Linux and Windows is egui's command too; Cmd on a Mac is command alone
    let ctrl = egui::Modifiers {
        ctrl: true,
        command: true,
        ..Default::default()
    };
    let cmd = egui::Modifiers {
        mac_cmd: true,
        command: true,
        ..Default::default()
    };
    for (mods, key) in [
        (ctrl, egui::Key::Minus),
        (ctrl, egui::Key::Equals),
        (ctrl, egui::Key::Plus),
        (cmd, egui::Key::Minus),
        (cmd, egui::Key::Equals),
    ] {
        let zoom = h.ctx.zoom_factor();
        press_in_one_frame(&mut h, mods, key);
        assert_ne!(
            h.ctx.zoom_factor(),
            zoom,
            "{mods:?} {key:?} zooms the interface"
        );
        assert_eq!(
            h.state().core.playback.scale_index,
            i,
            "{mods:?} {key:?} stepped the time ladder"
        );
    }
    // the plain keys still step it, one rung a press
    let none = egui::Modifiers::NONE;
    press_in_one_frame(&mut h, none, egui::Key::Minus);
    assert_eq!(
        h.state().core.playback.scale_index,
        i + 1,
        "− is one rung slower"
    );
    press_in_one_frame(&mut h, none, egui::Key::Equals);
    assert_eq!(
        h.state().core.playback.scale_index,
        i,
        "= is one rung faster"
    );
    press_in_one_frame(&mut h, none, egui::Key::Plus);
    assert_eq!(
        h.state().core.playback.scale_index,
        i - 1,
        "+ is one rung faster"
    );
}

fn csv_files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    v.retain(|p| p.extension().is_some_and(|e| e == "csv"));
    v.sort();
    v
}

#[test]
fn export_csv_writes_the_range_shown() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = paused_mid_move();
    h.state_mut().core.outputs.record_dir = dir.path().to_path_buf();
    h.state_mut().follow_window_s = 0.01;
    h.run_steps(2);
    let (t0, t1) = h.state().plots.shown;
    assert!((t1 - t0 - 0.01).abs() < 1e-9, "{t0} .. {t1}");
    h.get_by_label("Export CSV").click();
    settle(&mut h);
    let notice = h.state().core.notice.clone().unwrap();
    assert!(!notice.error, "{}", notice.text);
    let files = csv_files(dir.path());
    assert_eq!(files.len(), 1, "{files:?}");
    let text = std::fs::read_to_string(&files[0]).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,p1_minus_p2,z,v_z,y,p_a"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let core = &h.state().core;
    let want: Vec<f64> = core
        .run
        .history
        .t
        .iter()
        .copied()
        .filter(|&t| t >= t0 && t <= t1)
        .collect();
    assert_eq!(rows.iter().map(|r| r[0]).collect::<Vec<_>>(), want);
    assert!(want.len() >= 99, "{} samples", want.len());
    // z in metres, exactly as the history holds it
    let k = core
        .run
        .history
        .t
        .iter()
        .position(|&t| t == want[0])
        .unwrap();
    let z = core.run.history.values(hydropos::app::history::Series::Z)[k];
    assert_eq!(rows[0][2], z);
    assert!(notice
        .text
        .contains(&format!("wrote {} samples", want.len())));

    // and every sample
    h.get_by_label("CSV (all)").click();
    settle(&mut h);
    let files = csv_files(dir.path());
    assert_eq!(files.len(), 2, "{files:?}");
    let n = h.state().core.run.history.len();
    let all = files
        .iter()
        .map(|f| std::fs::read_to_string(f).unwrap().lines().count() - 1)
        .max()
        .unwrap();
    assert_eq!(all, n);
}

#[test]
fn the_parameter_filter_and_reset_to_the_papers_values() {
    let mut h = harness();
    settle(&mut h);
    h.get_by_label("Parameters").click();
    settle(&mut h);
    let filter = h.get_by_label("Filter");
    filter.click();
    filter.type_text("accumulator");
    h.run_steps(3);
    assert!(
        h.query_by_label("C_a [m³/Pa]").is_some(),
        "C_a is in the panel"
    );
    assert!(h.query_by_label("F_c [N]").is_none(), "F_c is filtered out");
    h.state_mut().params_panel.filter = "friction".into();
    h.run_steps(2);
    assert!(h.query_by_label("F_c [N]").is_some());
    assert!(h.query_by_label("C_a [m³/Pa]").is_none());

    // a changed value: highlighted with a reset button back to the paper's
    h.state_mut().core.push(Command::SetParam(
        hydropos::model::params::ParamId::F_c,
        50.0,
    ));
    h.run_steps(3);
    assert_eq!(h.state().core.params().F_c, 50.0);
    h.get_by_label("reset").click();
    h.run_steps(3);
    assert_eq!(h.state().core.params().F_c, 100.0);

    // reset all
    h.state_mut().params_panel.filter.clear();
    h.state_mut().core.push(Command::SetParam(
        hydropos::model::params::ParamId::F_c,
        60.0,
    ));
    h.state_mut().core.push(Command::SetParam(
        hydropos::model::params::ParamId::C_a,
        1e-11,
    ));
    h.run_steps(3);
    h.get_by_label("Reset all 2 to the paper's values").click();
    h.run_steps(3);
    assert_eq!(h.state().core.params(), &Params::paper().unwrap());
}

/// The labelled cutaway (issue 11): `L` and the view's button turn the labels on; every part
/// is named inside the view, the valve badges say OPEN / CLOSED as the controls do, the gauge
/// shows z − z_target, and the part under the pointer shows its live values.
#[test]
fn labels_name_the_parts_and_follow_the_controls() {
    let mut h = harness();
    settle(&mut h);
    assert!(!hydropos::app::ui::labels_on(&h.ctx));
    assert!(hydropos::app::ui::laid_out(&h.ctx).labels.is_empty());
    h.key_press(egui::Key::L);
    settle(&mut h);
    assert!(hydropos::app::ui::labels_on(&h.ctx));
    let out = hydropos::app::ui::laid_out(&h.ctx);
    let names: Vec<&str> = out.labels.iter().map(|l| l.0).collect();
    // every part (the damper's are not shown while it is off) is named, or counted among
    // those left out for room and said so (issue 25: the rows ran out of the view), the
    // most important first
    let parts = [
        "chamber 1",
        "chamber 2",
        "piston",
        "sleeve",
        "slot 1",
        "slot 2",
        "travel hole",
        "drain channels",
        "throttle 1",
        "throttle 2",
        "conduit 1",
        "conduit 2",
    ];
    assert_eq!(
        names.len() + out.hidden,
        parts.len(),
        "{names:?} and {} left out",
        out.hidden
    );
    assert_eq!(out.note.is_some(), out.hidden > 0);
    for part in ["chamber 1", "piston"] {
        assert!(names.contains(&part), "{part} is not labelled: {names:?}");
    }
    // no two label boxes overlap
    for (i, a) in out.labels.iter().enumerate() {
        for b in &out.labels[i + 1..] {
            assert!(!a.1.intersects(b.1), "{} and {} overlap", a.0, b.0);
        }
    }
    // at rest at target 3: valve II open, valve I closed
    assert_eq!(out.badges, ["valve I: CLOSED", "valve II: OPEN"]);
    assert!(out.gauge.as_deref().unwrap().contains("z − z_target 3"));
    // the pointer on a label's box shows the part's live values
    let piston = out.labels.iter().find(|l| l.0 == "piston").unwrap().1;
    h.hover_at(piston.center());
    settle(&mut h);
    let hovered = hydropos::app::ui::laid_out(&h.ctx).hovered.unwrap();
    assert!(hovered.starts_with("piston\nz = "), "{hovered}");
    // the badges follow the valves
    h.key_press(egui::Key::V);
    settle(&mut h);
    assert_eq!(
        hydropos::app::ui::laid_out(&h.ctx).badges,
        ["valve I: OPEN", "valve II: CLOSED"]
    );
    // the button turns them off again
    h.get_by_label("Labels (L)").click();
    settle(&mut h);
    assert!(!hydropos::app::ui::labels_on(&h.ctx));
}

#[test]
fn the_scenario_list_shows_the_scenario_the_window_opened_with() {
    // the list's shown choice: the combo box's value
    let shown = |h: &Harness<'static, HydroUi>| -> Vec<String> {
        h.query_all_by_label("scenario")
            .filter_map(|n| n.value())
            .collect()
    };
    // opened on the paper's damper move: the list offers that one (not the first in it)
    let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    let sc = hydropos::scenario::builtin("paper_damper.toml").unwrap();
    core.play_scenario(&sc).unwrap();
    let mut h = Harness::builder()
        .with_size([1280.0, 800.0])
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core));
    settle(&mut h);
    assert_eq!(
        shown(&h),
        ["Paper experiment: position 3 to 1, with damper"]
    );
    // without a scenario: the paper's move without the damper, first in the list
    let mut h = harness();
    settle(&mut h);
    assert_eq!(shown(&h), ["Paper experiment: position 3 to 1, no damper"]);
}

/// The labelled cutaway mid-move at 1280×800 (issue 11's snapshot; looked at).
#[test]
fn snapshot_of_the_labelled_cutaway() {
    let mut h = harness_with_3d();
    settle(&mut h);
    h.key_press(egui::Key::L);
    h.get_by_label("Reverse valves").click();
    h.run_steps(20);
    h.get_by_label("Pause").click();
    settle(&mut h);
    assert!(hydropos::app::ui::labels_on(&h.ctx));
    // as the whole window's snapshot: a few hundred edge pixels differ between rasterisers
    h.snapshot_options(
        "hydropos_window_labels",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(500),
    );
}

/// A refused value does not stay in its field: the field goes back to the value in force and
/// the reason is written under it (besides the status line, far away).
#[test]
fn a_refused_parameter_goes_back_with_the_reason_beside_it() {
    let mut h = harness();
    settle(&mut h);
    h.get_by_label("Parameters").click();
    settle(&mut h);
    h.state_mut().params_panel.filter = "friction".into();
    h.run_steps(2);
    let id = hydropos::model::params::ParamId::F_c;
    assert_eq!(h.state().params_panel.text_of(id), Some("100"));
    // F_c's field: the "100" on F_c's row
    let row = h.get_by_label("F_c [N]").rect().center().y;
    h.get_all_by_value("100")
        .min_by(|a, b| {
            let d = |n: &egui_kittest::Node<'_>| (n.rect().center().y - row).abs();
            d(a).total_cmp(&d(b))
        })
        .unwrap()
        .click();
    h.run_steps(1);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.run_steps(1);
    h.event(egui::Event::Text("-5".into()));
    h.run_steps(1);
    assert_eq!(h.state().params_panel.text_of(id), Some("-5"));
    h.key_press(egui::Key::Enter);
    h.run_steps(4);
    assert_eq!(h.state().core.params().F_c, 100.0, "refused");
    assert_eq!(
        h.state().params_panel.text_of(id),
        Some("100"),
        "the field shows the value in force"
    );
    let reasons = h.query_all_by_label_contains("refused: F_c").count();
    assert_eq!(reasons, 2, "under the field and in the status line");
}

/// A sleeve change refused while a past instant is shown leaves the slider at the angle in
/// force, not at the one asked for.
#[test]
fn a_refused_sleeve_turn_leaves_the_slider_at_the_angle_in_force() {
    let mut h = harness();
    h.get_by_label("Reverse valves").click();
    h.run_steps(30);
    h.state_mut().core.push(Command::SetCursor(0.0005));
    settle(&mut h);
    assert!(h.state().core.playback.cursor.is_some());
    h.get_by_label("90°").click();
    h.run_steps(3);
    let n = h.state().core.notice.clone().unwrap();
    assert!(n.error && n.text.contains("not applied"), "{n:?}");
    assert_eq!(h.state().core.controls().sleeve_deg, 0.0);
    assert_eq!(
        h.state().sleeve_slider(),
        0.0,
        "the slider shows the angle in force"
    );
}

/// The window at `size` on a first start (a move played, paused), laid out.
fn first_start(size: [f32; 2]) -> Harness<'static, HydroUi> {
    let core = common::window::core_played("paper_damper.toml");
    let mut h = Harness::builder()
        .with_size(size)
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core));
    h.run_steps(4);
    h
}

/// Issue 25, item 1: on a first start the 3D view takes at least half the window under the
/// toolbar, the camera frames the drawing to ≥ 60 % of the view's width inside it, and no
/// key over the view (colour bar, info box, labels' toggle) covers the drawing's outline — at
/// 1280×800 and 1920×1080, in every camera preset.
#[test]
fn the_cutaway_fills_half_the_window_and_the_keys_keep_clear_of_it() {
    for size in [[1280.0, 800.0], [1920.0, 1080.0]] {
        let mut h = first_start(size);
        let view = hydropos::app::ui::view_rect(&h.ctx).expect("the 3D view was laid out");
        let toolbar_bottom = hydropos::app::ui::toolbar_rect(&h.ctx)
            .expect("the toolbar was laid out")
            .bottom();
        let below = size[0] * (size[1] - toolbar_bottom);
        let share = view.area() / below;
        assert!(
            share >= 0.5,
            "at {size:?} the 3D view {view:?} is {:.0} % of the window under the toolbar",
            100.0 * share
        );
        for preset in hydropos::scene::CameraPreset::ALL {
            h.state_mut().frame_preset(preset);
            h.run_steps(2);
            let app = h.state();
            let view = hydropos::app::ui::view_rect(&h.ctx).unwrap();
            let b = app
                .camera
                .projected_box(
                    [view.width() as f64, view.height() as f64],
                    &app.core.run.scene.framed_points(preset),
                )
                .expect("the drawing is in front of the camera");
            let outline = egui::Rect::from_min_max(
                view.min + egui::vec2(b[0] as f32, b[1] as f32),
                view.min + egui::vec2(b[2] as f32, b[3] as f32),
            );
            let what = format!(
                "{} at {size:?}: outline {outline:?} in {view:?}",
                preset.name()
            );
            assert!(outline.width() >= 0.6 * view.width(), "too small: {what}");
            assert!(
                view.expand(0.5).contains_rect(outline),
                "outside the view: {what}"
            );
            let keys = hydropos::app::ui::legend_rects(&h.ctx);
            assert_eq!(keys.len(), 3, "the colour bar, the info box, the toggle");
            for k in keys {
                assert!(
                    !k.intersects(outline),
                    "the key {k:?} covers the drawing: {what}"
                );
            }
        }
    }
}

/// Issue 25, item 3: "Pressure colours: difference" in the side panel colours the oil
/// and is remembered.
#[test]
fn the_difference_colours_are_chosen_in_the_side_panel() {
    let mut h = first_start([1280.0, 800.0]);
    assert_eq!(
        h.state().pressure_colours,
        hydropos::scene::PressureColours::Absolute
    );
    h.get_by_label("difference").click();
    h.run_steps(2);
    assert_eq!(
        h.state().pressure_colours,
        hydropos::scene::PressureColours::Difference
    );
    assert_eq!(
        h.state().persisted().pressure_colours,
        hydropos::scene::PressureColours::Difference
    );
}

/// Issue 25, item 7: with all six panes and a probe's three at 1280×800 and 1920×1080,
/// every pane shown is at least 80 px tall; those that do not fit are folded (listed, not
/// squeezed), and all are shown or folded.
#[test]
fn every_pane_is_80_px_tall_or_folded() {
    use hydropos::app::ui::Pane;
    for size in [[1280.0, 800.0], [1920.0, 1080.0]] {
        let mut h = first_start(size);
        h.state_mut().panes = Pane::ALL.to_vec();
        h.state_mut().toggle_probe("1_A-TF_A");
        h.run_steps(4);
        let app = h.state();
        let chosen = app.visible_panes();
        assert_eq!(chosen.len(), 9, "six panes and a probe's three: {chosen:?}");
        let rects = app.pane_rects();
        for (p, r) in &rects {
            assert!(
                r.height() >= 80.0,
                "at {size:?} the {} pane is {:.0} px tall",
                p.title(),
                r.height()
            );
        }
        let folded = &app.plots.folded;
        for p in &chosen {
            let shown = rects.iter().any(|(q, _)| q == p);
            assert!(
                shown != folded.contains(p),
                "{p:?}: shown {shown}, folded {folded:?}"
            );
        }
        // the probe asked for last is what stays
        assert!(rects.iter().any(|(p, _)| matches!(p, Pane::Probe(_))));
    }
}

/// Issue 25, item 3: the window in the difference colours mid-move (p1 > p2 or the other way
/// round, the chambers on opposite sides of the neutral grey), with its legend.
#[test]
fn snapshot_of_the_difference_colours() {
    let mut app = HydroUi::new(common::window::core_played("paper_damper.toml"));
    app.pressure_colours = hydropos::scene::PressureColours::Difference;
    let mut h = common::window::harness_3d(app, [1280.0, 800.0]);
    h.run_steps(2);
    h.state_mut().core.push(Command::SetCursor(0.02));
    h.run_steps(3);
    h.snapshot_options(
        "hydropos_window_difference_colours",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(500),
    );
}

/// Issue 25, item 6: a message in the status line never moves the layout — a long one is
/// cut to the line (its whole text on hover), so the 3D view and the timeline stay where the
/// pointer expects them, at both window sizes, for a plain message and an error.
#[test]
fn a_long_status_message_moves_nothing_under_the_toolbar() {
    for size in [[1280.0, 800.0], [1920.0, 1080.0]] {
        let mut h = first_start(size);
        let view = hydropos::app::ui::view_rect(&h.ctx).unwrap();
        let toolbar = hydropos::app::ui::toolbar_rect(&h.ctx).unwrap();
        let strip = h.get_by_label("timeline").rect();
        for error in [false, true] {
            let text = format!(
                "{} the end of a message longer than any window is wide",
                "a long message, ".repeat(40)
            );
            h.state_mut().core.notice = Some(hydropos::app::core::Notice { text, error });
            h.run_steps(3);
            let what = format!("at {size:?} with a long message (error: {error})");
            assert_eq!(
                hydropos::app::ui::toolbar_rect(&h.ctx).unwrap(),
                toolbar,
                "the toolbar grew {what}"
            );
            assert_eq!(
                hydropos::app::ui::view_rect(&h.ctx).unwrap(),
                view,
                "the 3D view moved {what}"
            );
            assert_eq!(
                h.get_by_label("timeline").rect(),
                strip,
                "the timeline moved {what}"
            );
        }
    }
}

/// Issue 25, item 4: a pause on a model event shows it on the drawing — a ring round the
/// part (the piston where it sticks) at the part's place on the screen, and its words beside
/// it inside the view, clear of the keys — at both sizes; a moment later the mark is gone.
#[test]
fn a_pause_on_an_event_marks_its_part_on_the_drawing() {
    let sc = hydropos::scenario::builtin("paper_no_damper.toml").unwrap();
    let stick = {
        let core = common::window::core_played("paper_no_damper.toml");
        core.run
            .log
            .events
            .iter()
            .find(|e| e.kind == hydropos::run::EventKind::Stick)
            .expect("the paper's move sticks")
            .t
    };
    for size in [[1280.0, 800.0], [1920.0, 1080.0]] {
        let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
        core.start_at(&sc, stick).unwrap();
        let mut h = Harness::builder()
            .with_size(size)
            .with_step_dt(1.0 / 60.0)
            .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core));
        h.run_steps(4);
        let marks = hydropos::app::ui::event_marks::marks(&h.ctx);
        let m = marks
            .iter()
            .find(|m| m.kind == hydropos::run::EventKind::Stick)
            .unwrap_or_else(|| panic!("no mark of the stick at {size:?}: {marks:?}"));
        assert_eq!(m.words, "piston sticks");
        let view = hydropos::app::ui::view_rect(&h.ctx).unwrap();
        let app = h.state();
        let s = app.core.snapshot();
        let q = hydropos::scene::labels::project(
            &app.camera,
            [view.width() as f64, view.height() as f64],
            hydropos::scene::labels::anchor(
                hydropos::scene::labels::Label::Piston,
                &app.core.run.scene.layout,
                &s,
            ),
        )
        .unwrap();
        let piston = view.min + egui::vec2(q[0] as f32, q[1] as f32);
        assert!(
            m.at.distance(piston) < 0.5,
            "{:?} is not at the piston {piston:?}",
            m.at
        );
        let caption = m.caption.expect("room for the stick's words");
        assert!(view.contains_rect(caption), "{caption:?} outside {view:?}");
        for key in hydropos::app::ui::legend_rects(&h.ctx) {
            assert!(
                !key.intersects(caption),
                "{caption:?} covers the key {key:?}"
            );
        }
        // a moment later (more than the mark's span of simulated time) it is gone
        let span =
            hydropos::app::ui::event_marks::SHOWN_WALL_S * h.state().core.playback.time_scale();
        let mut later = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
        later.start_at(&sc, stick + 1.5 * span).unwrap();
        let mut h = Harness::builder()
            .with_size(size)
            .with_step_dt(1.0 / 60.0)
            .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(later));
        h.run_steps(4);
        assert!(
            hydropos::app::ui::event_marks::marks(&h.ctx)
                .iter()
                .all(|m| m.t != stick),
            "the stick is still marked {} s after it",
            1.5 * span
        );
    }
}

/// Whether segments a–b and c–d cross (touching ends do not count).
fn segments_cross(a: egui::Pos2, b: egui::Pos2, c: egui::Pos2, d: egui::Pos2) -> bool {
    let side = |p: egui::Pos2, q: egui::Pos2, r: egui::Pos2| {
        ((q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x)) as f64
    };
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    d1 * d2 < -1e-6 && d3 * d4 < -1e-6
}

/// Issue 25, item 2: with labels on, at 1280×800 and 1920×1080, in normal and presentation
/// mode, mid-move with the damper on (every label wanted): every box is inside the view, off
/// every other box, the gauge, the note and the keys over the view; no two leader lines cross;
/// and what had no room is counted and said.
#[test]
fn labels_never_collide_and_their_leaders_never_cross() {
    for size in [[1280.0, 800.0], [1920.0, 1080.0]] {
        for present in [false, true] {
            let core = common::window::core_played("paper_damper.toml");
            let h = labelled_window(core, size, present, Some(0.03));
            let what = format!("at {size:?} (presenting: {present})");
            let view = hydropos::app::ui::view_rect(&h.ctx).unwrap();
            let out = hydropos::app::ui::laid_out(&h.ctx);
            let keys = hydropos::app::ui::legend_rects(&h.ctx);
            assert!(
                out.boxes.len() >= 6,
                "only {} boxes {what}",
                out.boxes.len()
            );
            assert_eq!(out.badges.len(), 2, "both valves' badges {what}");
            let gauge = out.gauge_rect.expect("the gauge");
            for (i, b) in out.boxes.iter().enumerate() {
                assert!(
                    view.contains_rect(*b),
                    "{b:?} outside the view {view:?} {what}"
                );
                for c in &out.boxes[i + 1..] {
                    assert!(!b.intersects(*c), "{b:?} and {c:?} overlap {what}");
                }
                assert!(
                    !b.intersects(gauge),
                    "{b:?} under the gauge {gauge:?} {what}"
                );
                if let Some(n) = out.note {
                    assert!(!b.intersects(n), "{b:?} under the note {n:?} {what}");
                }
                for k in &keys {
                    assert!(!b.intersects(*k), "{b:?} over the key {k:?} {what}");
                }
            }
            for k in &keys {
                assert!(!gauge.intersects(*k), "the gauge over the key {k:?} {what}");
            }
            if let Some(n) = out.note {
                assert!(
                    view.contains_rect(n),
                    "the note {n:?} outside {view:?} {what}"
                );
                assert!(!n.intersects(gauge), "the note {n:?} over the gauge {what}");
            }
            for (i, l) in out.leaders.iter().enumerate() {
                for m in &out.leaders[i + 1..] {
                    assert!(
                        !segments_cross(l.0, l.1, m.0, m.1),
                        "leaders {l:?} and {m:?} cross {what}"
                    );
                }
            }
            assert_eq!(out.note.is_some(), out.hidden > 0, "{what}");
            assert_eq!(out.targets.len(), 4, "the four targets' marks {what}");
            for (i, a) in out.targets.iter().enumerate() {
                for b in &out.targets[i + 1..] {
                    assert!(
                        !a.intersects(*b),
                        "target marks {a:?} and {b:?} touch {what}"
                    );
                }
            }
            eprintln!("{what}: {} boxes, {} left out", out.boxes.len(), out.hidden);
        }
    }
}

/// Issue 25, item 1: the event list, the Study panel and the Measurement window first open
/// over the plots at the right, clear of the middle of the 3D view, at both sizes.
#[test]
fn pop_up_windows_open_clear_of_the_cutaway_s_middle() {
    for size in [[1280.0, 800.0], [1920.0, 1080.0]] {
        for which in 0..3 {
            let mut h = first_start(size);
            let view = hydropos::app::ui::view_rect(&h.ctx).unwrap();
            let title = match which {
                0 => {
                    h.state_mut().show_events = true;
                    "Events — the model's events (click: show that instant)"
                }
                1 => {
                    h.state_mut().study.open = true;
                    "Study (S)"
                }
                _ => {
                    h.state_mut().measured.open = true;
                    "Measurement"
                }
            };
            h.run_steps(3);
            // the window's title bar (the highest of the nodes so named: the Study button
            // under the plots has the title's name too): the window starts right of the
            // view's middle
            let r = h
                .get_all_by_label(title)
                .map(|n| n.rect())
                .min_by(|a, b| a.top().total_cmp(&b.top()))
                .unwrap();
            assert!(
                r.left() > view.center().x,
                "{title} opens at {r:?}, over the middle of the 3D view {view:?} at {size:?}"
            );
        }
    }
}

/// Issue 25, item 9: on a software rasteriser every pixel egui paints runs its shader, and
/// the panels' fills were a whole window of them. The real window clears the frame to the
/// panels' colour and paints no fill over it (`panels_on_clear`): egui's painted area falls
/// from about 1.9 windows to about 1 at 1280×800 and 1920×1080, playing the paper's move.
#[test]
fn the_real_window_paints_no_panel_fill_over_its_clear_colour() {
    for size in [[1280.0, 800.0], [1920.0, 1080.0]] {
        let painted = |on_clear: bool| {
            let mut core = common::window::core_played("paper_damper.toml");
            core.play_scenario(&hydropos::scenario::builtin("paper_damper.toml").unwrap())
                .unwrap();
            let mut app = HydroUi::new(core);
            app.panels_on_clear = on_clear;
            let mut h = Harness::builder()
                .with_size(size)
                .with_step_dt(1.0 / 60.0)
                .build_ui_state(
                    |ui, (app, painted): &mut (HydroUi, f64)| {
                        app.ui(ui);
                        *painted = hydropos::app::frame_stats::painted_windows(ui.ctx());
                    },
                    (app, 0.0),
                );
            h.run_steps(6);
            h.state().1
        };
        let (filled, on_clear) = (painted(false), painted(true));
        eprintln!("{size:?}: painted {filled:.2} windows filled, {on_clear:.2} on the clear");
        assert!(
            on_clear <= 1.1 && on_clear <= filled - 0.7,
            "at {size:?} egui paints {on_clear:.2} windows of pixels on the clear colour, \
             {filled:.2} with the panels filled"
        );
    }
}

/// Issue 25, items 2 and 4: with the labels on, the events' captions on the drawing keep
/// clear of everything the labels placed (names, badges, the gauge, its note, the targets'
/// marks), of the keys and of each other — at both sizes, in both modes, at the paper's
/// damper move 50 ms in (the bypass opens, slots covered and uncovered).
#[test]
fn event_captions_keep_clear_of_the_labels() {
    for size in [[1280.0, 800.0], [1920.0, 1080.0]] {
        for present in [false, true] {
            let sc = hydropos::scenario::builtin("paper_damper.toml").unwrap();
            let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
            core.start_at(&sc, 0.05).unwrap();
            let h = labelled_window(core, size, present, None);
            let what = format!("at {size:?} (presenting: {present})");
            let marks = hydropos::app::ui::event_marks::marks(&h.ctx);
            assert!(
                marks.iter().any(|m| m.caption.is_some()),
                "no event's words on the drawing {what}: {marks:?}"
            );
            let out = hydropos::app::ui::laid_out(&h.ctx);
            let mut taken: Vec<egui::Rect> = out.boxes.clone();
            taken.extend(out.gauge_rect);
            taken.extend(out.note);
            taken.extend(out.targets.iter().copied());
            taken.extend(hydropos::app::ui::legend_rects(&h.ctx));
            let view = hydropos::app::ui::view_rect(&h.ctx).unwrap();
            for (i, m) in marks.iter().enumerate() {
                // words with no free place are left out (the ring stays)
                let Some(c) = m.caption else { continue };
                assert!(view.contains_rect(c), "{c:?} outside {view:?} {what}");
                for r in &taken {
                    assert!(!c.intersects(*r), "`{}` {c:?} covers {r:?} {what}", m.words);
                }
                for o in marks[i + 1..].iter().filter(|o| o.caption.is_some()) {
                    assert!(
                        !o.caption.is_some_and(|oc| c.intersects(oc)),
                        "`{}` and `{}` {what}",
                        m.words,
                        o.words
                    );
                }
            }
        }
    }
}

/// The window at `size` on `core` with the labels on, in presentation mode if `present`, the
/// cursor put at `cursor` if given; laid out.
fn labelled_window(
    core: AppCore,
    size: [f32; 2],
    present: bool,
    cursor: Option<f64>,
) -> Harness<'static, HydroUi> {
    let mut h = Harness::builder()
        .with_size(size)
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core));
    h.run_steps(2);
    if let Some(t) = cursor {
        h.state_mut().core.push(Command::SetCursor(t));
    }
    hydropos::app::ui::set_labels_on(&h.ctx, true);
    if present {
        let ctx = h.ctx.clone();
        h.state_mut().set_presenting(&ctx, true);
    }
    h.run_steps(4);
    h
}

//! The Modes panel (O) and the mode animation in the window (issue 22), under egui_kittest:
//! the panel lists what `hydropos modes --at t` lists, the strip follows the run, and the
//! animation swings the drawn piston at the shown rate.
// A test that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{run, stderr, text};

use std::cell::Cell;
use std::rc::Rc;

use eframe::egui;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use hydropos::app::ui::modes::{freq_text, is_fast, table_order};
use hydropos::app::{AppCore, HydroUi};
use hydropos::model::geometry::Target;
use hydropos::model::Params;

const FILE: &str = "paper_no_damper.toml";

/// The window played to `t` of `FILE` and paused there (as `--at t`), its wall clock in the
/// test's hands.
fn paused_at(t: f64) -> (Harness<'static, HydroUi>, Rc<Cell<f64>>) {
    let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    core.start_at(&hydropos::scenario::builtin(FILE).unwrap(), t)
        .unwrap();
    let mut app = HydroUi::new(core);
    let clock = Rc::new(Cell::new(100.0));
    let c = clock.clone();
    app.wall_clock = Some(Box::new(move || c.get()));
    let h = Harness::builder()
        .with_size([1280.0, 800.0])
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), app);
    (h, clock)
}

fn open_panel(h: &mut Harness<'static, HydroUi>) {
    h.run_steps(2);
    h.key_press(egui::Key::O);
    h.run_steps(3);
    assert!(h.state().modes.open, "O opens the panel");
}

#[test]
fn the_panel_at_t_lists_what_modes_at_t_lists() {
    let t = 0.05;
    let o = run(&[
        "modes",
        "--scenario",
        &format!("assets/scenarios/{FILE}"),
        "--at",
        "0.05",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cli: serde_json::Value = serde_json::from_str(&text(&o.stdout)).unwrap();
    let cli_modes = cli["modes"].as_array().unwrap();

    let (mut h, _) = paused_at(t);
    open_panel(&mut h);
    let shown = h.state().modes.modes().expect("modes shown").clone();
    assert!((shown.t - t).abs() < 1e-12);
    assert_eq!(cli["friction"], "sliding-");
    assert_eq!(shown.modes.len(), cli_modes.len(), "every eigenvalue");
    for (m, c) in shown.modes.iter().zip(cli_modes) {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-9);
        assert!(close(m.re, c["re"].as_f64().unwrap()), "{} vs {c}", m.re);
        assert!(close(m.im, c["im"].as_f64().unwrap()), "{} vs {c}", m.im);
        assert_eq!(m.name, c["name"].as_str().unwrap());
    }
    // each mode's row: its name and frequency are on screen; the fast real ones in a line
    for i in table_order(&shown.modes) {
        let m = &shown.modes[i];
        if is_fast(m) {
            continue;
        }
        assert!(
            h.query_by_label(&freq_text(m)).is_some(),
            "no row shows {}",
            freq_text(m)
        );
        assert!(
            h.query_by_label(&m.name).is_some(),
            "no row names {}",
            m.name
        );
    }
    assert!(h.query_by_label("Modes at t = 50.0 ms").is_some());
    // the strip holds the run's linearisations up to t, one a millisecond
    let along = &h.state().core.run.modes;
    assert_eq!(along.points().len(), 51, "0 … 50 ms");
    assert!((along.points().last().unwrap().at.t - t).abs() < 1e-9);
}

#[test]
fn the_mode_animation_swings_the_drawn_piston_at_the_shown_rate() {
    let (mut h, clock) = paused_at(0.05);
    open_panel(&mut h);
    let z0 = h.state().core.snapshot().state.z;
    // the positioning loop's row: its ▶ button is the one left of its name
    let shown = h.state().modes.modes().unwrap().clone();
    let (k, loop_mode) = table_order(&shown.modes)
        .into_iter()
        .filter(|&i| !is_fast(&shown.modes[i]))
        .enumerate()
        .find(|(_, i)| shown.modes[*i].name.starts_with("positioning loop"))
        .map(|(k, i)| (k, shown.modes[i].clone()))
        .expect("the positioning loop's mode mid-move");
    let buttons: Vec<_> = h.query_all_by_label("▶").collect();
    buttons[k].click();
    h.run_steps(2);
    let a = h.state().modes.animation.as_ref().expect("animating");
    assert_eq!(a.mode.im, loop_mode.im);
    let started = a.started;
    let caption = a.caption();
    assert!(
        caption.contains("positioning loop") && caption.contains("slower"),
        "the caption says which mode and how it is shown: {caption}"
    );
    let z_at = |h: &mut Harness<'static, HydroUi>, wall: f64| {
        clock.set(started + wall);
        h.run_steps(1);
        h.state().drawn_snapshot().state.z - z0
    };
    let (d0, d1, d2, d3, d4) = (
        z_at(&mut h, 0.0),
        z_at(&mut h, 0.25),
        z_at(&mut h, 0.5),
        z_at(&mut h, 0.75),
        z_at(&mut h, 1.25),
    );
    // one swing a second: opposite after half a second, back after a whole one
    let amplitude = d0.hypot(d1);
    assert!(amplitude > 1e-3, "the piston swings visibly: {amplitude} m");
    assert!(
        (d0 + d2).abs() < 1e-9 && (d1 + d3).abs() < 1e-9,
        "{d0} {d1} {d2} {d3}"
    );
    assert!((d1 - d4).abs() < 1e-9, "{d1} {d4}");
    // the run itself stays where it was
    assert_eq!(h.state().core.snapshot().state.z, z0);
    assert!(!h.state().core.playback.playing);
    // playing on ends the animation
    h.key_press(egui::Key::Space);
    h.run_steps(2);
    assert!(h.state().modes.animation.is_none());
}

/// The oscillating mode `modes --at` finds at `t` of the ringing lesson whose name starts
/// with `name`: (f [Hz], ζ).
fn lesson_mode(t: f64, name: &str) -> (f64, f64) {
    let o = run(&[
        "modes",
        "--scenario",
        "assets/scenarios/lesson_ringing.toml",
        "--at",
        &t.to_string(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&text(&o.stdout)).unwrap();
    let m = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"].as_str().unwrap().starts_with(name))
        .unwrap_or_else(|| panic!("no {name} mode at {t}: {v}"));
    (m["freq_hz"].as_f64().unwrap(), m["zeta"].as_f64().unwrap())
}

/// "Why does the pressure ring?" (issue 22, item 7): its pauses open the Modes panel and
/// animate the mode they talk about, and its captions say the modes' own numbers.
#[test]
fn the_ringing_lesson_shows_the_modes_it_talks_about() {
    let sc = hydropos::scenario::builtin("lesson_ringing.toml").unwrap();
    let said = |t: f64| -> String {
        sc.cues
            .iter()
            .find(|c| c.t == t && c.caption.is_some())
            .and_then(|c| c.caption.clone())
            .unwrap()
    };
    for c in sc.cues.iter().filter_map(|c| c.caption.as_ref()) {
        assert!(c.chars().count() <= 110, "fits a clip's caption line: {c}");
    }
    // the captions' numbers are the model's
    let (f2, z2) = lesson_mode(0.003, "chamber pressure p2");
    assert!(said(0.003).contains(&format!("{:.2} kHz, ζ {:.3}", f2 / 1e3, z2)));
    let (f1, _) = lesson_mode(0.05, "chamber pressure p1");
    let (fl, _) = lesson_mode(0.05, "positioning loop");
    assert!(said(0.05).contains(&format!("{:.2} kHz", f1 / 1e3)), "{f1}");
    assert!(said(0.05).contains(&format!("{fl:.1} Hz")), "{fl}");
    let (fs, _) = lesson_mode(0.653, "damper spool");
    assert!(said(0.653).contains(&format!("{fs:.0} Hz")), "{fs}");

    let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    core.play_scenario(&sc).unwrap();
    core.push(hydropos::app::Command::SetTimeScale(2));
    let mut app = HydroUi::new(core);
    let clock = Rc::new(Cell::new(0.0));
    let c = clock.clone();
    app.wall_clock = Some(Box::new(move || {
        c.set(c.get() + 1.0 / 60.0);
        c.get()
    }));
    let mut h = common::window::harness_3d(app, [1280.0, 800.0]);
    let shots = std::env::var_os("HYDROPOS_SHOTS").map(std::path::PathBuf::from);
    // plays from pause to pause (Space goes on), noting what each shows
    let mut seen = Vec::new();
    for _ in 0..3000 {
        h.run_steps(1);
        let s = h.state();
        if let Some(t) = s.core.lesson_paused_at() {
            let animated = s.modes.animation.as_ref().map(|a| a.mode.name.clone());
            seen.push((t, s.modes.open, animated));
            if let Some(dir) = &shots {
                // the pause as the lecture hall sees it: presentation mode, half a swing on
                let name = format!("lesson_ringing_{:.0}ms", t * 1e3);
                h.render()
                    .unwrap()
                    .save(dir.join(format!("{name}.png")))
                    .unwrap();
                h.state_mut().present.on = true;
                h.run_steps(3);
                h.render()
                    .unwrap()
                    .save(dir.join(format!("{name}_present.png")))
                    .unwrap();
                h.state_mut().present.on = false;
                h.run_steps(2);
            }
            if t >= 0.653 {
                break;
            }
            h.key_press(egui::Key::Space);
        }
    }
    let at = |t: f64| {
        seen.iter()
            .find(|(u, _, _)| (u - t).abs() < 1e-12)
            .unwrap_or_else(|| panic!("no pause at {t}: {seen:?}"))
            .clone()
    };
    assert!(!at(0.0).1, "the panel stays shut until the lesson asks");
    let (_, open, animated) = at(0.003);
    assert!(open);
    assert!(
        animated
            .as_deref()
            .unwrap()
            .starts_with("chamber pressure p2"),
        "{animated:?}"
    );
    let (_, open, animated) = at(0.05);
    assert!(
        open && animated.is_none(),
        "a pause that shows the panel only"
    );
    let (_, _, animated) = at(0.653);
    assert_eq!(animated.as_deref(), Some("damper spool"));
}

/// The root locus in the panel: at the run's value the poles are the panel's own; four times
/// the conduits' inertance (I_l × 4) halves the chamber modes' frequency about (the oil
/// column rings on the chamber's compliance); the paths are drawn. With
/// `HYDROPOS_SHOTS=DIR` the window is rendered there at 1280×800 and 1920×1080.
#[test]
fn the_root_locus_moves_the_poles_as_the_parameter_does() {
    use hydropos::model::params::ParamId;
    let (mut h, _) = paused_at(0.05);
    open_panel(&mut h);
    let shown = h.state().modes.modes().unwrap().clone();
    h.state_mut().modes.locus.param = ParamId::from_name("I_l");
    h.run_steps(2);
    let at_run = h.state().modes.locus.modes_at_slider().unwrap().clone();
    for (a, b) in at_run.modes.iter().zip(&shown.modes) {
        assert!(
            (a.re - b.re).abs() <= 1e-9 * a.re.abs().max(1.0),
            "{} {}",
            a.re,
            b.re
        );
        assert!((a.im - b.im).abs() <= 1e-9 * a.im.abs().max(1.0));
    }
    assert!(h.state().modes.locus.overlay().paths.len() >= shown.modes.len());
    h.state_mut().modes.locus.factor = 4.0;
    h.run_steps(2);
    let stiff = h.state().modes.locus.modes_at_slider().unwrap().clone();
    let chamber = |m: &[hydropos::analysis::modes::Mode]| -> f64 {
        m.iter()
            .filter(|m| m.name.starts_with("chamber pressure p1"))
            .map(|m| m.freq_hz)
            .next()
            .unwrap()
    };
    let ratio = chamber(&stiff.modes) / chamber(&shown.modes);
    assert!((0.4..0.65).contains(&ratio), "I_l × 4 gives f × {ratio}");
    if let Some(dir) = std::env::var_os("HYDROPOS_SHOTS") {
        for size in [[1280.0, 800.0], [1920.0, 1080.0]] {
            let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
            core.start_at(&hydropos::scenario::builtin(FILE).unwrap(), 0.05)
                .unwrap();
            let mut app = HydroUi::new(core);
            app.modes.open = true;
            app.modes.locus.param = ParamId::from_name("I_l");
            app.modes.locus.factor = 4.0;
            let mut h = common::window::harness_3d(app, size);
            h.run_steps(4);
            let img = h.render().unwrap();
            let p = std::path::Path::new(&dir).join(format!("modes_locus_{}.png", size[0]));
            img.save(&p).unwrap();
        }
    }
}

/// Pinned runs show their modes (A/B: where the damper puts the poles): with the paper's
/// A/B pinned, the panel at 3 ms lists A's lightly damped chamber-2 mode and B's damper
/// spool, as `modes --at` finds them in those scenarios.
#[test]
fn pinned_runs_show_their_modes_beside_the_live_one() {
    let (mut h, _) = paused_at(0.003);
    h.state_mut().core.push(hydropos::app::Command::PinPaperAB);
    h.run_steps(2);
    open_panel(&mut h);
    let pins = h.state().pins_at(0.003);
    assert_eq!(pins.len(), 2, "A and B");
    let spool = |at: &hydropos::analysis::modes::ModesAt| {
        at.modes
            .iter()
            .any(|m| m.name == "damper spool" && m.freq_hz > 0.0)
    };
    assert!(
        !spool(&pins[0].2) && spool(&pins[1].2),
        "the damper's mode in B only"
    );
    let (f_b, _) = {
        let o = run(&[
            "modes",
            "--scenario",
            "assets/scenarios/paper_damper.toml",
            "--at",
            "0.003",
            "--json",
        ]);
        let v: serde_json::Value = serde_json::from_str(&text(&o.stdout)).unwrap();
        let m = v["modes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["name"] == "damper spool")
            .unwrap()
            .clone();
        (m["freq_hz"].as_f64().unwrap(), m["zeta"].as_f64().unwrap())
    };
    let shown = pins[1]
        .2
        .modes
        .iter()
        .find(|m| m.name == "damper spool")
        .unwrap();
    assert!(
        (shown.freq_hz - f_b).abs() <= 1e-9 * f_b,
        "{} vs {f_b}",
        shown.freq_hz
    );
    let line = format!("{} ζ", freq_text(shown));
    assert!(
        h.query_by_label_contains(&line).is_some(),
        "B's line lists {line}"
    );
}

/// The spectrum view: the spectrum of p1 − p2 the panel draws over a range is the one
/// `hydropos spectrum` gives of the same run and range (its largest peak at the same
/// frequency and amplitude, in MPa), and the view shows its peaks.
#[test]
fn the_spectrum_view_is_the_spectrum_command_s() {
    use hydropos::app::ui::modes::spectrum::SpectrumView;
    let (mut h, _) = paused_at(0.05);
    open_panel(&mut h);
    assert!(
        h.query_by_label_contains("peaks: ").is_some(),
        "the view lists its peaks"
    );
    let found = SpectrumView::of(
        &h.state().core.run.history,
        hydropos::app::history::Series::Dp,
        0.0,
        0.02,
    );
    let o = run(&[
        "spectrum",
        "--scenario",
        &format!("assets/scenarios/{FILE}"),
        "--signal",
        "p1_minus_p2",
        "--from",
        "0",
        "--to",
        "0.02",
        "--sample-dt",
        "1e-4",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&text(&o.stdout)).unwrap();
    let p = &v["peaks"][0];
    let (f, a) = found.peaks[0];
    let df = 1.0 / 0.02;
    assert!(
        (f - p["freq_hz"].as_f64().unwrap()).abs() <= df,
        "{f} Hz vs {p}"
    );
    // the JSON in SI (Pa), the view in the display unit (MPa)
    let a_cli = p["amplitude"].as_f64().unwrap() / 1e6;
    assert!(
        (a - a_cli).abs() <= 1e-9 * a_cli.abs(),
        "{a} MPa vs {a_cli} MPa"
    );
}

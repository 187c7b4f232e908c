//! Presentation mode, the caption line and the guided lesson (issue 11, item 3): the caption
//! table covers every event kind and says what the run did (with the run's own numbers), the
//! shipped lesson plays through in the window's core and in the real interface (its captions
//! shown at their times, its pauses stopping the playback at their exact time until Space),
//! and a snapshot of presentation mode mid-move.
// A test that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use eframe::egui;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

use hydropos::app::core::TIME_SCALES;
use hydropos::app::ui::PRESENT_PANES;
use hydropos::app::{AppCore, Command, HydroUi};
use hydropos::model::geometry::{OpeningKind, Target};
use hydropos::model::piston::Friction;
use hydropos::run::captions::{all_captions, caption, caption_at};
use hydropos::run::events::Detail;
use hydropos::run::{run_scenario, EventKind, Log, ModelEvent};
use hydropos::scenario::{builtin, Scenario};
use hydropos::sim::SimConfig;

use common::paper;

const LESSON: &str = "lesson_paper.toml";

/// The piston's z [m] an event of friction happened at.
trait DetailZ {
    fn detail_z(&self) -> f64;
}

impl DetailZ for ModelEvent {
    fn detail_z(&self) -> f64 {
        match self.detail {
            Detail::Friction { z, .. } => z,
            _ => panic!("{self:?} is not a friction event"),
        }
    }
}

fn lesson() -> Scenario {
    builtin(LESSON).expect("the lesson is shipped")
}

/// A run's log.
fn log_of(sc: &Scenario) -> Log {
    let mut log = Log::default();
    run_scenario(&paper(), sc, SimConfig::default(), None, &mut log)
        .map_err(|f| f.error)
        .unwrap();
    log
}

/// An event of every kind with the numbers its caption is written from.
fn one_of_each() -> Vec<ModelEvent> {
    EventKind::ALL
        .iter()
        .map(|&k| {
            let detail = match k {
                EventKind::Valve1 | EventKind::Valve2 | EventKind::Damper => Detail::Switch {
                    on: true,
                    z: 0.04,
                    sleeve_deg: 0.0,
                },
                EventKind::Sleeve => Detail::Sleeve {
                    deg: 90.0,
                    turning: true,
                },
                EventKind::MoveStart => Detail::MoveStart {
                    from: Some(3),
                    to: 1,
                    z: 0.04,
                },
                EventKind::MoveEnd => {
                    let sc = builtin("paper_no_damper.toml").unwrap();
                    Detail::MoveEnd(log_of(&sc).moves[0])
                }
                EventKind::Slip | EventKind::Turn | EventKind::Stick => Detail::Friction {
                    from: Friction::SlidingNeg,
                    to: match k {
                        EventKind::Slip => Friction::SlidingNeg,
                        EventKind::Turn => Friction::SlidingPos,
                        _ => Friction::Stuck,
                    },
                    z: -0.0012,
                    target: Some((1, 0.0)),
                },
                EventKind::HoleCovered | EventKind::HoleUncovered => Detail::Opening {
                    kind: OpeningKind::HoleLeft,
                    target: 1,
                    z: 0.001,
                    valve_open: true,
                },
                EventKind::SpoolStop => Detail::SpoolStop { upper: true },
                EventKind::BypassOpen | EventKind::BypassClosed => Detail::None,
            };
            ModelEvent::new(0.0, k, format!("terse {}", k.name())).with(detail)
        })
        .collect()
}

#[test]
fn the_caption_table_covers_every_event_kind() {
    let p = paper();
    let texts: Vec<String> = one_of_each().iter().map(|e| caption(e, &p)).collect();
    for (e, text) in one_of_each().iter().zip(&texts) {
        assert!(
            !text.is_empty() && !text.starts_with("terse"),
            "{:?} has no teaching sentence: {text}",
            e.kind
        );
        // one line, short enough for a clip's overlay at 1280 px
        assert!(text.chars().count() <= 110, "{:?}: {text}", e.kind);
    }
    let unique: std::collections::HashSet<&String> = texts.iter().collect();
    assert_eq!(unique.len(), texts.len(), "{texts:#?}");
    // an event read back from a file (no numbers) keeps its terse text
    let bare = ModelEvent::new(0.1, EventKind::Stick, "piston sticks at z = 1 mm");
    assert_eq!(caption(&bare, &p), "piston sticks at z = 1 mm");
}

#[test]
fn the_papers_move_is_told_with_the_runs_numbers() {
    let p = paper();
    let sc = builtin("paper_no_damper.toml").unwrap();
    let log = log_of(&sc);
    let of = |k: EventKind| -> Vec<String> {
        log.events
            .iter()
            .filter(|e| e.kind == k)
            .map(|e| caption(e, &p))
            .collect()
    };
    assert_eq!(
        of(EventKind::Valve1),
        ["valve I opened: chamber 1 drains through slot 1 and the travel hole of target 1; p2 pushes the piston there"]
    );
    assert_eq!(
        of(EventKind::Valve2),
        ["valve II closed: the openings of target 3 are a dead end now"]
    );
    assert_eq!(
        of(EventKind::MoveStart),
        ["the move from target 3 to target 1 begins: 40.00 mm to travel"]
    );
    // the overshoot's peak, past target 1, with the run's own numbers
    let turn = log
        .events
        .iter()
        .find(|e| e.kind == EventKind::Turn)
        .unwrap();
    let Detail::Friction { z, .. } = turn.detail else {
        panic!("{turn:?}")
    };
    assert_eq!(
        caption(turn, &p),
        format!(
            "the piston turns {:.2} mm past target 1: its speed passes zero, the pressures push it back",
            -z * 1e3
        )
    );
    // friction holds it short of the target as it slides back: the move's |Δz|
    let stick = log
        .events
        .iter()
        .rfind(|e| e.kind == EventKind::Stick)
        .unwrap();
    let dz = log.moves[0].factors.deviation_mm;
    assert!((dz - 1.2).abs() < 0.05, "{dz}");
    assert_eq!(
        caption(stick, &p),
        format!("the piston sticks: friction holds it {dz:.2} mm short of target 1")
    );
    // the travel hole of target 1 is covered just before the target: the piston brakes
    assert!(
        of(EventKind::HoleCovered).iter().any(|c| c
            == "the land covers the travel hole of target 1: only the slots drain chamber 1 now, the piston brakes"),
        "{:?}",
        of(EventKind::HoleCovered)
    );
}

#[test]
fn the_caption_line_tells_the_move_and_holds_what_matters() {
    let p = paper();
    let sc = builtin("paper_no_damper.toml").unwrap();
    let log = log_of(&sc);
    let at = |t: f64| caption_at(&log.events, &[], &p, t).unwrap().text;
    // the valve's sentence holds over the slip and the slots of the closed group just after
    assert!(
        at(0.0).starts_with("valve I opened: chamber 1 drains"),
        "{}",
        at(0.0)
    );
    assert!(
        at(0.03).starts_with("valve I opened: chamber 1 drains"),
        "{}",
        at(0.03)
    );
    assert!(
        at(0.055).starts_with("the land covers the travel hole of target 1"),
        "{}",
        at(0.055)
    );
    assert!(at(0.1).starts_with("the piston turns"), "{}", at(0.1));
    assert!(at(0.25).starts_with("the piston sticks"), "{}", at(0.25));
}

#[test]
fn a_lesson_caption_replaces_the_derived_one_from_its_time_on() {
    let p = paper();
    let sc = lesson();
    let log = log_of(&sc);
    let all = all_captions(&log.events, &sc.cues, &p);
    // render --overlay picks the last caption at or before a frame's time: the window's
    for k in 0..=2000 {
        let t = k as f64 * 0.5e-3;
        let window = caption_at(&log.events, &sc.cues, &p, t).unwrap();
        let clip = all.iter().rev().find(|c| c.t <= t + 1e-9).unwrap();
        assert_eq!(&window, clip, "at t = {t}");
    }
    for c in sc.cues.iter().filter(|c| c.caption.is_some()) {
        let want = c.caption.as_deref().unwrap();
        // at its instant the cue wins over the events there (the valves at t = 0)
        let at = caption_at(&log.events, &sc.cues, &p, c.t).unwrap();
        assert_eq!(at.text, want);
        assert!(at.from_scenario);
        // until the next event that is not held over by it
        let next = all.iter().find(|x| x.t > c.t + 1e-9).unwrap();
        assert!(
            next.t >= c.t + hydropos::run::captions::HOLD || next.from_scenario || {
                let e = log
                    .events
                    .iter()
                    .find(|e| (e.t - next.t).abs() < 1e-12)
                    .unwrap();
                hydropos::run::captions::rank(e) == 3
            }
        );
        let mid = 0.5 * (c.t + next.t);
        assert_eq!(
            caption_at(&log.events, &sc.cues, &p, mid).unwrap().text,
            want
        );
        assert_eq!(
            caption_at(&log.events, &sc.cues, &p, next.t).unwrap(),
            *next
        );
    }
}

#[test]
fn the_shipped_lesson_pauses_where_it_says_and_goes_on() {
    let sc = lesson();
    let pauses: Vec<f64> = sc.cues.iter().filter(|c| c.pause).map(|c| c.t).collect();
    assert!(pauses.len() >= 3, "{pauses:?}");
    // batch runs ignore the pauses: the whole lesson runs, three moves
    let log = log_of(&sc);
    let moves: Vec<(Option<u8>, u8)> = log.moves.iter().map(|m| (m.from, m.to)).collect();
    assert_eq!(moves, [(Some(3), 1), (Some(1), 3), (Some(3), 1)]);
    // what the lesson's captions say is what the model does
    let (a, b) = (log.moves[0].factors, log.moves[2].factors);
    let said = format!(
        "Without the damper |Δz| {:.2} mm, t_p {:.0} ms; with it |Δz| {:.2} mm, t_p {:.0} ms; the overshoot is {:.0} % in both",
        a.deviation_mm, a.setting_time_ms, b.deviation_mm, b.setting_time_ms, a.overshoot_pct
    );
    assert_eq!(
        format!("{:.0}", b.overshoot_pct),
        format!("{:.0}", a.overshoot_pct)
    );
    assert!(
        sc.cues
            .iter()
            .any(|c| c.caption.as_deref() == Some(said.as_str())),
        "{said}"
    );
    for c in sc.cues.iter().filter_map(|c| c.caption.as_ref()) {
        assert!(c.chars().count() <= 110, "fits a clip's caption line: {c}");
    }
    let turn = log
        .events
        .iter()
        .find(|e| e.kind == EventKind::Turn)
        .unwrap();
    let past = format!("ran {:.2} mm past target 1", -turn.detail_z() * 1e3);
    assert!(
        sc.cues
            .iter()
            .any(|c| c.caption.as_ref().is_some_and(|t| t.contains(&past))),
        "{past}"
    );
    // each pause comes just after what it talks about
    let first = |k: EventKind, after: f64| {
        log.events
            .iter()
            .find(|e| e.kind == k && e.t > after)
            .unwrap()
            .t
    };
    for (k, after, pause) in [
        (EventKind::Turn, 0.0, 0.0608),
        (EventKind::Stick, 0.0, 0.18),
        (EventKind::BypassOpen, 0.6, 0.653),
        (EventKind::Stick, 0.6, 0.76),
    ] {
        let t = first(k, after);
        assert!(
            t < pause && pause - t < 0.01,
            "{k:?} at {t}, pause at {pause}"
        );
        assert!(pauses.contains(&pause));
    }

    let mut core = AppCore::new(paper(), Target::T3, false).unwrap();
    core.playback.budget = std::time::Duration::from_secs(10);
    core.push(Command::SetTimeScale(2)); // 1/5×: a frame is 3.3 ms of the run
    core.play_scenario(&sc).unwrap();
    let mut stopped = Vec::new();
    for _ in 0..10_000 {
        core.frame(1.0 / 60.0);
        if core
            .notice
            .as_ref()
            .is_some_and(|n| n.text.contains("finished"))
        {
            break;
        }
        if !core.playback.playing {
            let t = core.time();
            stopped.push(t);
            assert_eq!(core.lesson_paused_at(), Some(t));
            // the caption of the pause's event (or what happened just then) is shown
            let cue = sc.cues.iter().find(|c| c.t == t).unwrap();
            let shown = core.caption().unwrap();
            if let Some(want) = &cue.caption {
                assert_eq!(&shown.text, want, "at t = {t}");
            }
            // the state is the run's exact state at the pause: the batch run's sample there
            let mut batch =
                hydropos::run::Runner::for_scenario(paper(), &sc, SimConfig::default(), None)
                    .unwrap();
            batch.advance_to(t, None, &mut Log::default()).unwrap();
            assert_eq!(core.snapshot().state, batch.snapshot().state, "at t = {t}");
            // a frame later it still stands there; Space goes on
            core.frame(1.0 / 60.0);
            assert_eq!(core.time(), t);
            core.push(Command::TogglePlay);
            core.frame(1.0 / 60.0);
            assert!(core.time() > t, "Space plays on from the pause at {t}");
        }
    }
    assert_eq!(
        stopped, pauses,
        "the playback stops at every pause, exactly"
    );
    assert!((core.time() - sc.duration).abs() < 1e-12);
    // the window's log holds the batch run's events (the batch also closes the last move)
    let kinds = |l: &[ModelEvent]| l.iter().map(|e| (e.kind, e.t)).collect::<Vec<_>>();
    let batch = kinds(&log.events);
    assert_eq!(kinds(&core.run.log.events), batch[..batch.len() - 1]);
    assert_eq!(log.events.last().unwrap().kind, EventKind::MoveEnd);
    // after the lesson ended its captions still show at their times (the cursor)
    let c = sc.cues.iter().rfind(|c| c.caption.is_some()).unwrap();
    core.push(Command::SetCursor(c.t));
    core.frame(0.0);
    assert_eq!(core.caption().unwrap().text, *c.caption.as_ref().unwrap());
}

#[test]
fn an_operator_change_ends_the_lesson_pauses() {
    let sc = lesson();
    let mut core = AppCore::new(paper(), Target::T3, false).unwrap();
    core.playback.budget = std::time::Duration::from_secs(10);
    core.push(Command::SetTimeScale(0));
    core.play_scenario(&sc).unwrap();
    core.frame(1.0 / 60.0);
    assert!(!core.playback.playing, "the lesson opens paused at t = 0");
    core.push(Command::Play);
    core.push(Command::Control(hydropos::sim::ControlChange::Target(
        Target::T2,
    )));
    for _ in 0..120 {
        core.frame(1.0 / 60.0);
    }
    assert!(
        core.playback.playing,
        "no pause of the lesson after the operator took over"
    );
    assert!(core.time() > 1.0);
    assert!(core.caption().is_some_and(|c| !c.from_scenario));
}

fn harness() -> Harness<'static, HydroUi> {
    let core = AppCore::new(paper(), Target::T3, false).unwrap();
    Harness::builder()
        .with_size([1280.0, 800.0])
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core))
}

#[test]
fn the_lesson_in_presentation_mode_captions_pauses_and_space() {
    let mut h = harness();
    h.run_steps(2);
    let panes = h.state().panes.clone();
    h.key_press(egui::Key::F11);
    h.run_steps(2);
    assert!(h.state().present.on);
    assert_eq!(h.state().panes, PRESENT_PANES);
    h.state_mut()
        .core
        .push(Command::LoadScenario(LESSON.into()));
    h.run_steps(3);
    let sc = lesson();
    let first = &sc.cues[0];
    assert!(first.pause && first.t == 0.0);
    assert!(!h.state().core.playback.playing);
    assert!(
        h.query_by_label(first.caption.as_deref().unwrap())
            .is_some(),
        "the lesson's first caption is on the caption line"
    );
    assert!(h
        .query_by_label("paused at t = 0.0 ms: Space goes on")
        .is_some());
    h.key_press(egui::Key::Space);
    h.run_steps(3);
    assert!(h.state().core.playback.playing && h.state().core.time() > 0.0);
    // on to the next pause: the playback stops at its time
    let next = sc.cues.iter().filter(|c| c.pause).nth(1).unwrap();
    h.state_mut().core.push(Command::SetTimeScale(0));
    for _ in 0..400 {
        h.run_steps(1);
        if !h.state().core.playback.playing {
            break;
        }
    }
    assert_eq!(h.state().core.time(), next.t);
    if let Some(text) = &next.caption {
        assert!(h.query_by_label(text).is_some(), "{text}");
    }
    // Esc leaves presentation mode: the user's panes and the normal window come back
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    assert!(!h.state().present.on);
    assert_eq!(h.state().panes, panes);
    assert!(h.query_by_label("Reverse valves").is_some());
}

#[test]
fn the_interface_scale_is_its_own_in_each_mode_and_remembered() {
    let mut h = harness();
    h.run_steps(2);
    assert_eq!(h.ctx.zoom_factor(), 1.0);
    let ladder = h.state().core.playback.scale_index;
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Equals);
    h.run_steps(2);
    assert!((h.ctx.zoom_factor() - 1.1).abs() < 1e-6);
    assert!((h.state().present.ui_zoom - 1.1).abs() < 1e-6);
    assert_eq!(
        h.state().core.playback.scale_index,
        ladder,
        "the ladder stays"
    );
    h.key_press(egui::Key::F11);
    h.run_steps(2);
    assert!(
        (h.ctx.zoom_factor() - 1.5).abs() < 1e-6,
        "large type presenting"
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Minus);
    h.run_steps(2);
    assert!((h.state().present.present_zoom - 1.4).abs() < 1e-6);
    assert_eq!(h.state().core.playback.scale_index, ladder);
    h.key_press(egui::Key::F11);
    h.run_steps(2);
    assert!(
        (h.ctx.zoom_factor() - 1.1).abs() < 1e-6,
        "restored on leaving"
    );
    // remembered between runs
    let p = h.state().persisted();
    let back: hydropos::app::ui::Persisted =
        serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
    let mut fresh = harness();
    fresh.state_mut().restore(&back);
    fresh.run_steps(2);
    assert!((fresh.ctx.zoom_factor() - 1.1).abs() < 1e-6);
    assert!((fresh.state().present.present_zoom - 1.4).abs() < 1e-6);
    // older files without the scales: the defaults
    let mut old = serde_json::to_value(&p).unwrap();
    old.as_object_mut().unwrap().remove("ui_zoom");
    old.as_object_mut().unwrap().remove("present_zoom");
    let back: hydropos::app::ui::Persisted = serde_json::from_value(old).unwrap();
    assert_eq!((back.ui_zoom, back.present_zoom), (1.0, 1.5));
    let _ = TIME_SCALES;
}

/// The harness with kittest's wgpu renderer and the 3D view installed (as tests/ui.rs).
fn harness_with_3d() -> Harness<'static, HydroUi> {
    let core = AppCore::new(paper(), Target::T3, false).unwrap();
    common::window::harness_3d(HydroUi::new(core), [1280.0, 800.0])
}

#[test]
fn snapshot_of_presentation_mode_mid_move() {
    let mut h = harness_with_3d();
    h.run_steps(2);
    let sc = lesson();
    h.state_mut().core.start_at(&sc, 0.05).unwrap();
    h.key_press(egui::Key::F11);
    h.run_steps(4);
    assert!(h.state().present.on);
    h.snapshot_options(
        "hydropos_presentation",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(500),
    );
}

/// Held at t = 0 by the lesson's first pause (one sample, events at t = 0), every pane keeps
/// its range from frame to frame: the event ticks once stood on the plot's own bounds there,
/// and an auto-bounded axis grew by its margin every frame (z ran out to −2000 mm).
#[test]
fn a_pane_paused_on_its_first_sample_keeps_its_range() {
    let mut h = harness();
    h.state_mut()
        .core
        .push(Command::LoadScenario(LESSON.into()));
    h.run_steps(60);
    assert!(!h.state().core.playback.playing && h.state().core.time() == 0.0);
    assert!(!h.state().core.run.log.events.is_empty(), "events at t = 0");
    let before = h.state().pane_value_ranges();
    h.run_steps(120);
    let after = h.state().pane_value_ranges();
    assert_eq!(before, after, "the panes' ranges moved while paused");
    let z = after
        .iter()
        .find(|(p, _)| *p == hydropos::app::ui::Pane::Z)
        .expect("the z pane is shown")
        .1;
    // z = 40 mm at rest and the target line at 0 mm, with egui_plot's margins
    assert!(z.0 > -5.0 && z.1 < 45.0, "z pane shows {z:?} mm");
}

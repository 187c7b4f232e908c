//! The core without a window: commands, the ladder, steps, resets, scenarios, parameters.

use super::*;
use hydropos_core::sim::ControlChange;
use std::time::Duration;

fn core() -> AppCore {
    AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap()
}

#[test]
fn commands_wait_for_the_frame_and_are_applied_in_order() {
    let mut c = core();
    c.push(Command::Control(ControlChange::ReverseValves));
    c.push(Command::Pause);
    assert!(c.controls().valve_2, "nothing happens before the frame");
    c.frame(1.0 / 60.0);
    assert!(c.controls().valve_1 && !c.controls().valve_2);
    assert!(!c.playback.playing);
    assert_eq!(c.applied.len(), 2);
    assert_eq!(c.target(), Some(Target::T1));
}

#[test]
fn the_paper_move_gives_the_papers_factors() {
    let mut c = core();
    c.push(Command::SetTimeScale(0));
    c.push(Command::Control(ControlChange::ReverseValves));
    c.playback.budget = Duration::from_secs(10);
    for _ in 0..20 {
        c.frame(1.0 / 60.0);
    }
    assert!(c.time() > 0.3);
    let m = c.current_move().unwrap();
    assert_eq!((m.from, m.to), (Some(3), 1));
    assert!(
        (m.factors.overshoot_pct - 5.03).abs() < 0.3,
        "{:?}",
        m.factors
    );
    assert!(
        (m.factors.deviation_mm - 1.20).abs() < 0.05,
        "{:?}",
        m.factors
    );
    assert!(c.run.history.len() > 3000);
    // the next change closes the move
    c.push(Command::Control(ControlChange::ReverseValves));
    c.frame(1.0 / 60.0);
    assert_eq!(c.run.log.moves.len(), 1);
}

#[test]
fn step_reset_scenario_and_parameters() {
    let mut c = core();
    c.push(Command::StepMs);
    c.frame(0.0);
    assert!((c.time() - 1e-3).abs() < 1e-12);
    assert!(!c.playback.playing);
    c.push(Command::Reset(Target::T2));
    c.frame(0.0);
    assert_eq!(c.time(), 0.0);
    assert_eq!(c.target(), Some(Target::T2));
    assert!((c.snapshot().state.z - 0.01).abs() < 1e-9);

    c.push(Command::SetParam(
        hydropos_core::model::params::ParamId::F_c,
        -5.0,
    ));
    c.frame(0.0);
    let n = c.notice.clone().unwrap();
    assert!(n.error && n.text.contains("F_c"), "{n:?}");
    assert_eq!(c.params().F_c, 100.0);
    c.push(Command::SetParam(
        hydropos_core::model::params::ParamId::F_c,
        50.0,
    ));
    c.frame(0.0);
    assert_eq!(c.params().F_c, 50.0);
    assert_eq!(c.run.scene_generation, 2);

    c.push(Command::LoadScenario("nope.toml".into()));
    c.frame(0.0);
    assert!(c
        .notice
        .clone()
        .unwrap()
        .text
        .contains("paper_no_damper.toml"));
    c.push(Command::LoadScenario("paper_no_damper.toml".into()));
    c.frame(0.0);
    assert!(c.scenario_name().is_some());
    assert!(c.playback.playing);
}

/// A scenario played to its end still names the history it made (the pin and the
/// figure's title say which run it was); a reset forgets it.
#[test]
fn a_finished_scenario_still_names_its_history() {
    let mut c = core();
    let sc = hydropos_core::scenario::builtin("paper_damper.toml").unwrap();
    c.start_at(&sc, sc.duration).unwrap();
    // the run has let go of the finished scenario, the history has not
    assert_eq!(c.scenario_name(), None);
    assert_eq!(c.played_scenario_name(), Some(sc.name.as_str()));
    c.push(Command::PinRun);
    c.frame(0.0);
    assert_eq!(c.run.pins.pins.last().unwrap().source, sc.name);
    c.push(Command::Reset(Target::T3));
    c.frame(0.0);
    assert_eq!(c.played_scenario_name(), None);
}

#[test]
fn a_tight_budget_lags_instead_of_freezing() {
    let mut c = core();
    c.push(Command::SetTimeScale(0));
    c.push(Command::Control(ControlChange::ReverseValves));
    c.playback.budget = Duration::from_nanos(1);
    let t = Instant::now();
    c.frame(0.1);
    assert!(t.elapsed() < Duration::from_millis(500));
    assert!(c.playback.lagging);
    assert!(c.time() < 0.1);
}

#[test]
fn the_damper_joins_and_leaves_a_running_simulation() {
    let mut c = core();
    c.push(Command::SetTimeScale(0));
    c.push(Command::Control(ControlChange::Damper(true)));
    c.push(Command::Control(ControlChange::ReverseValves));
    c.playback.budget = Duration::from_secs(10);
    for _ in 0..6 {
        c.frame(1.0 / 60.0);
    }
    assert!(c.controls().damper);
    assert!(c.notice.as_ref().is_none_or(|n| !n.error), "{:?}", c.notice);
    let st = hydropos_scene::SceneState::from_snapshot(&c.run.scene, &c.snapshot());
    assert!(st.part(hydropos_scene::Part::Accumulator).color[3] > 0.0);
    c.push(Command::Control(ControlChange::Damper(false)));
    c.frame(1.0 / 60.0);
    assert!(!c.controls().damper);
    assert!(c.time() > 0.1);
}

#[test]
fn labels_of_the_ladder() {
    assert_eq!(scale_label(1.0), "1×");
    assert_eq!(scale_label(0.05), "1/20×");
    assert_eq!(scale_label(0.001), "1/1000×");
}

/// Mid-move the factors that are not defined yet read "— (in progress)", not numbers (the
/// overshoot was "0.00 %" at its peak); once the piston has rested they are the move's.
#[test]
fn factors_not_yet_defined_read_in_progress() {
    let mut c = core();
    c.push(Command::SetTimeScale(0));
    c.push(Command::Control(ControlChange::ReverseValves));
    c.frame(0.0);
    c.run_to(0.01);
    let (m, done) = c.latest_factors().unwrap();
    assert!(!done);
    let rows = factor_rows(&m, done);
    assert_eq!(rows.len(), 5);
    for (label, value) in &rows[..4] {
        assert_eq!(value, "— (in progress)", "{label}");
    }
    assert!(
        rows[4].1.ends_with(" mm"),
        "|Δz| as it stands: {:?}",
        rows[4]
    );
    c.run_to(0.3);
    let (m, done) = c.latest_factors().unwrap();
    assert!(!done, "still the move in progress, settled");
    let rows = factor_rows(&m, done);
    assert!(rows.iter().all(|(_, v)| !v.starts_with('—')), "{rows:?}");
    assert!(rows[0].1.ends_with(" %"), "{rows:?}");
}

/// A lesson's pause at one of its events shows the state after the event: at 0.6 s of the
/// paper lesson ("Part 2: the damper is connected") the damper is in, as the caption says.
#[test]
fn a_lesson_pause_at_an_event_shows_the_state_after_it() {
    let mut c = core();
    let sc = hydropos_core::scenario::builtin("lesson_paper.toml").unwrap();
    c.play_scenario(&sc).unwrap();
    c.push(Command::SetTimeScale(0));
    c.playback.budget = Duration::from_secs(10);
    let mut paused_at = Vec::new();
    for _ in 0..2000 {
        c.frame(1.0 / 60.0);
        if let Some(t) = c.lesson_paused_at() {
            if paused_at.last() != Some(&t) {
                paused_at.push(t);
            }
            if t == 0.6 {
                break;
            }
            c.push(Command::Play);
        }
    }
    assert_eq!(paused_at.last(), Some(&0.6), "{paused_at:?}");
    assert_eq!(c.shown_time(), 0.6);
    assert!(c.controls().damper, "the damper is connected at the pause");
    assert!(c.snapshot().controls.damper);
    let caption = c.caption().unwrap();
    assert!(caption.text.starts_with("Part 2"), "{}", caption.text);
}

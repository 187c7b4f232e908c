//! The run driver: one scenario through the batch path, the live frame path and the render
//! path gives the same samples and the same events; the model's events are where the solver
//! located them; long runs keep their time resolution.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use hydropos::model::{Controls, Target};
use hydropos::run::{
    on_sample, run_scenario, EventKind, Fanout, Log, ModelEvent, Runner, Sink, SinkError,
};
use hydropos::scenario::Scenario;
use hydropos::sim::{SimConfig, Simulation, Snapshot};

/// Samples and the log of one run.
#[derive(Default)]
struct Collect {
    samples: Vec<Snapshot>,
    log: Log,
}

impl Sink for Collect {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        self.samples.push(*s);
        Ok(())
    }
    fn control_changed(&mut self, c: &hydropos::run::ControlChanged) {
        self.log.control_changed(c);
    }
    fn model_event(&mut self, e: &ModelEvent) {
        self.log.model_event(e);
    }
    fn move_ended(&mut self, m: &hydropos::scenario::moves::Move) {
        self.log.move_ended(m);
    }
}

const DT: f64 = 1e-4;

fn batch(sc: &Scenario) -> Collect {
    let mut c = Collect::default();
    run_scenario(&paper(), sc, SimConfig::default(), Some(DT), &mut c)
        .unwrap_or_else(|f| panic!("{}", f.error));
    c
}

/// The window's path: a free run in frames of `frame` simulated seconds, the scenario's events
/// made by the operator between frames.
fn live(sc: &Scenario, frame: f64) -> Collect {
    let mut c = Collect::default();
    let sim = Simulation::at_rest(paper(), sc.start, sc.damper, SimConfig::default()).unwrap();
    let mut r = Runner::new(sim, Some(DT));
    let mut events = sc.events.iter().peekable();
    let mut k = 0u64;
    loop {
        k += 1;
        let t = (k as f64 * frame).min(sc.duration);
        while let Some(e) = events.next_if(|e| e.t <= t) {
            r.advance_to(e.t, None, &mut c).unwrap();
            let after = e.applied_to(*r.controls());
            r.operate(after, &mut c).unwrap();
        }
        r.advance_to(t, None, &mut c).unwrap();
        if t >= sc.duration {
            break;
        }
    }
    r.finish(&mut c);
    c
}

/// `hydropos render`'s path: the scenario played to each frame's time.
fn rendered(sc: &Scenario, fps: f64, time_scale: f64) -> Collect {
    let mut c = Collect::default();
    let mut r = Runner::for_scenario(paper(), sc, SimConfig::default(), Some(DT)).unwrap();
    let dt = time_scale / fps;
    let frames = (sc.duration / dt + 1e-9).floor() as u64 + 1;
    for k in 0..frames {
        r.advance_to((k as f64 * dt).min(sc.duration), None, &mut c)
            .unwrap();
    }
    r.finish(&mut c);
    c
}

fn same_samples(a: &[Snapshot], b: &[Snapshot], what: &str) {
    // The live path ends on the last grid time; the batch path adds the end when it is off it.
    assert_eq!(a.len(), b.len(), "{what}: sample counts");
    for (x, y) in a.iter().zip(b) {
        assert!((x.t - y.t).abs() <= 1e-12, "{what}: t {} vs {}", x.t, y.t);
        let (u, v) = (x.state.to_array(), y.state.to_array());
        for (i, (p, q)) in u.iter().zip(&v).enumerate() {
            let scale = hydropos::model::state::SCALES[i];
            assert!(
                (p - q).abs() <= 1e-9 * p.abs().max(q.abs()).max(1e-6 * scale),
                "{what}: state {i} at t = {}: {p} vs {q}",
                x.t
            );
        }
    }
}

fn same_events(a: &[ModelEvent], b: &[ModelEvent], what: &str) {
    let kinds = |v: &[ModelEvent]| v.iter().map(|e| e.kind).collect::<Vec<_>>();
    assert_eq!(kinds(a), kinds(b), "{what}: event kinds");
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x.t - y.t).abs() <= 1e-9,
            "{what}: {:?} at {} vs {}",
            x.kind,
            x.t,
            y.t
        );
    }
}

#[test]
fn batch_live_and_render_paths_give_the_same_run() {
    for name in ["two_moves.toml", "paper_damper.toml"] {
        let sc = scenario(name);
        let b = batch(&sc);
        let l = live(&sc, 1.0 / 60.0);
        let r = rendered(&sc, 30.0, 0.05);
        same_samples(&b.samples, &r.samples, &format!("{name} render"));
        same_events(&b.log.events, &r.log.events, &format!("{name} render"));
        same_samples(&b.samples, &l.samples, &format!("{name} live"));
        same_events(&b.log.events, &l.log.events, &format!("{name} live"));
        assert_eq!(b.log.moves.len(), l.log.moves.len());
        for (m, n) in b.log.moves.iter().zip(&l.log.moves) {
            assert_eq!(m.factors, n.factors, "{name}: the same factors");
        }
        assert!(b.log.events.iter().any(|e| e.kind == EventKind::Stick));
    }
}

#[test]
fn the_paper_moves_stick_where_the_dense_output_says() {
    for name in ["paper_no_damper.toml", "paper_damper.toml"] {
        let sc = scenario(name);
        let res = run_scenario(
            &paper(),
            &sc,
            SimConfig::default(),
            None,
            &mut Log::default(),
        )
        .unwrap_or_else(|f| panic!("{}", f.error));
        let sticks: Vec<f64> = res
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Stick)
            .map(|e| e.t)
            .collect();
        assert!(!sticks.is_empty(), "{name}: the piston sticks");
        // Independently: the same run's pieces, and a bisection of v_z = 0 on the one that
        // ends at each stick.
        let mut sim =
            Simulation::at_rest(paper(), sc.start, sc.damper, SimConfig::default()).unwrap();
        for e in &sc.events {
            pieces_to(&mut sim, e.t, &mut |_| {}).unwrap();
            sim.set_controls(e.applied_to(*sim.controls())).unwrap();
        }
        let mut roots = Vec::new();
        pieces_to(&mut sim, sc.duration, &mut |v| {
            let s = v.friction.sign();
            let g = |t: f64| s * v.state_at(t).v_z;
            // (the end of a piece cut at an event is the root to rounding, either side)
            if s == 0.0 || g(v.t1()) > 1e-12 {
                return;
            }
            // the last of a few interior points where the piston still slides
            let Some(mut a) = (1..64)
                .rev()
                .map(|k| v.t0() + (v.t1() - v.t0()) * k as f64 / 64.0)
                .find(|&t| g(t) > 0.0)
            else {
                return;
            };
            let mut b = v.t1();
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if g(m) > 0.0 {
                    a = m;
                } else {
                    b = m;
                }
            }
            roots.push(0.5 * (a + b));
        })
        .unwrap();
        for t in &sticks {
            let d = roots
                .iter()
                .map(|r| (r - t).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= 1e-9,
                "{name}: stick at {t} s is {d:e} s from a root of v_z"
            );
            // not on the sampling grid by accident
            assert!(((t / 1e-4) - (t / 1e-4).round()).abs() > 1e-6);
        }
    }
}

#[test]
fn the_model_events_of_the_paper_move_tell_its_story() {
    let sc = scenario("paper_no_damper.toml");
    let res = run_scenario(
        &paper(),
        &sc,
        SimConfig::default(),
        None,
        &mut Log::default(),
    )
    .unwrap_or_else(|f| panic!("{}", f.error));
    let kinds: Vec<EventKind> = res.events.iter().map(|e| e.kind).collect();
    for k in [
        EventKind::Valve1,
        EventKind::Valve2,
        EventKind::MoveStart,
        EventKind::Slip,
        EventKind::HoleCovered,
        EventKind::Stick,
        EventKind::MoveEnd,
    ] {
        assert!(kinds.contains(&k), "{k:?} missing from {kinds:?}");
    }
    assert!(
        res.events.windows(2).all(|w| w[0].t <= w[1].t),
        "in time order"
    );
    let stick = res
        .events
        .iter()
        .rfind(|e| e.kind == EventKind::Stick)
        .unwrap();
    assert!(stick.text.contains("from target 1"), "{}", stick.text);
    let damper = run_scenario(
        &paper(),
        &scenario("paper_damper.toml"),
        SimConfig::default(),
        None,
        &mut Log::default(),
    )
    .unwrap_or_else(|f| panic!("{}", f.error));
    assert!(
        damper
            .events
            .iter()
            .any(|e| e.kind == EventKind::BypassOpen),
        "{:?}",
        damper.events
    );
}

/// A scenario of `n` reversals, one every `every` seconds.
fn shuttle(n: usize, every: f64) -> Scenario {
    let mut text = format!(
        "name = \"shuttle\"\nduration = {}\n[start]\nposition = 3\n",
        n as f64 * every
    );
    for k in 0..n {
        let to_1 = k % 2 == 0;
        text.push_str(&format!(
            "[[events]]\nt = {}\nvalve_1 = {to_1}\nvalve_2 = {}\n",
            k as f64 * every,
            !to_1
        ));
    }
    Scenario::from_toml_str(&text, "shuttle").unwrap()
}

#[test]
fn a_run_of_1000_moves_over_600_s_completes() {
    let sc = shuttle(1000, 0.6);
    let res = run_scenario(
        &paper(),
        &sc,
        SimConfig::default(),
        None,
        &mut Log::default(),
    )
    .unwrap_or_else(|f| panic!("{}", f.error));
    assert_eq!(res.moves.len(), 1000);
    assert!((res.last.t - 600.0).abs() < 1e-9);
    for m in &res.moves {
        assert!(m.factors.deviation_mm < 1.3, "{m:?}");
    }
    // With a tighter tolerance the smallest steps are smaller still (it failed at 32.7 s).
    let sc = shuttle(200, 0.3);
    let tight = SimConfig {
        rtol: 1e-7,
        ..SimConfig::default()
    };
    let res = run_scenario(&paper(), &sc, tight, None, &mut Log::default())
        .unwrap_or_else(|f| panic!("{}", f.error));
    assert_eq!(res.moves.len(), 200);
}

#[test]
fn a_loose_tolerance_is_stopped_instead_of_printing_nonsense() {
    let sc = scenario("paper_no_damper.toml");
    let loose = SimConfig {
        rtol: 1.0,
        ..SimConfig::default()
    };
    let mut samples = 0;
    let r = run_scenario(
        &paper(),
        &sc,
        loose,
        Some(1e-4),
        &mut on_sample(|_| {
            samples += 1;
            Ok(())
        }),
    );
    match r {
        Err(f) => {
            let msg = f.error.to_string();
            assert!(msg.contains("physical range"), "{msg}");
        }
        Ok(res) => {
            // if it stays physical it must still reach the target
            assert!(res.moves[0].factors.deviation_mm < 2.0, "{:?}", res.moves);
        }
    }
}

#[test]
fn the_operator_turns_the_sleeve_through_the_angles_in_between() {
    let sim = Simulation::at_rest(paper(), Target::T3, false, SimConfig::default()).unwrap();
    let mut r = Runner::new(sim, Some(DT));
    let mut c = Collect::default();
    let mut sinks: [&mut dyn Sink; 1] = [&mut c];
    let mut all = Fanout(&mut sinks);
    r.advance_to(0.01, None, &mut all).unwrap();
    r.turn_sleeve(90.0, &mut all).unwrap();
    r.advance_to(0.02, None, &mut all).unwrap();
    let mid = r.controls().sleeve_deg;
    assert!(mid > 0.0 && mid < 90.0, "turning: {mid}");
    r.advance_to(0.05, None, &mut all).unwrap();
    assert_eq!(r.controls().sleeve_deg, 90.0);
    assert_eq!(
        *r.controls(),
        Controls {
            sleeve_deg: 90.0,
            ..Controls::holding(Target::T3, false)
        }
    );
    let sleeve: Vec<&ModelEvent> = c
        .log
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Sleeve)
        .collect();
    assert_eq!(sleeve.len(), 2, "the command and the arrival: {sleeve:?}");
}

/// A short scenario with events at its start, in between, and at its very end (two at once).
fn ends_with_events() -> Scenario {
    Scenario::from_toml_str(
        r#"
name = "events at 0, in between and at the end"
duration = 0.02
[start]
position = 3
damper = false
[[events]]
t = 0.0
valve_1 = true
valve_2 = false
[[events]]
t = 0.01
damper = true
[[events]]
t = 0.02
valve_1 = false
valve_2 = true
[[events]]
t = 0.02
sleeve_deg = 90.0
"#,
        "ends_with_events.toml",
    )
    .unwrap()
}

fn kinds_at(log: &Log, t: f64) -> Vec<EventKind> {
    log.events
        .iter()
        .filter(|e| e.t == t)
        .map(|e| e.kind)
        .collect()
}

/// A scenario's events are applied and listed wherever they fall in the run: at 0, at the
/// duration itself, and two at one instant — at the default tolerance and finer ones.
#[test]
fn a_scenarios_events_at_its_start_and_at_its_end_are_applied_and_listed() {
    let sc = ends_with_events();
    for rtol in [1e-5, 1e-6, 1e-8] {
        let mut c = Collect::default();
        let cfg = SimConfig {
            rtol,
            ..SimConfig::default()
        };
        run_scenario(&paper(), &sc, cfg, Some(DT), &mut c)
            .unwrap_or_else(|f| panic!("{}", f.error));
        let at = |t: f64| {
            c.log
                .changes
                .iter()
                .filter(|ch| ch.t == t)
                .map(|ch| ch.after)
                .collect::<Vec<_>>()
        };
        assert_eq!(at(0.0).len(), 1, "rtol {rtol}: the start's valve change");
        assert_eq!(at(0.01).len(), 1, "rtol {rtol}: the damper");
        let end = at(0.02);
        assert_eq!(
            end.len(),
            2,
            "rtol {rtol}: both changes at the end: {:?}",
            c.log.changes
        );
        let last = end[1];
        assert!(
            !last.valve_1 && last.valve_2 && last.sleeve_deg == 90.0,
            "{last:?}"
        );
        let kinds = kinds_at(&c.log, 0.02);
        for k in [EventKind::Valve1, EventKind::Valve2, EventKind::Sleeve] {
            assert!(
                kinds.contains(&k),
                "rtol {rtol}: {k:?} at the end: {kinds:?}"
            );
        }
        assert!(kinds_at(&c.log, 0.0).contains(&EventKind::Valve1));
        assert!(kinds_at(&c.log, 0.01).contains(&EventKind::Damper));
        // the last sample is still the end's, after the change
        assert_eq!(c.samples.last().map(|s| s.t), Some(0.02));
    }
}

/// The command line lists the end's events too: `--json` and `--events`.
#[test]
fn the_command_line_lists_the_events_at_the_end() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("end.toml");
    std::fs::write(
        &file,
        std::fs::read_to_string(root().join("assets/scenarios/paper_no_damper.toml")).unwrap()
            + "\n[[events]]\nt = 0.3\nsleeve_deg = 90.0\n",
    )
    .unwrap();
    let events = dir.path().join("events.csv");
    let o = run(&[
        "simulate",
        "--scenario",
        file.to_str().unwrap(),
        "--json",
        "--events",
        events.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let listed = v["events"].as_array().unwrap();
    assert!(
        listed
            .iter()
            .any(|e| e["kind"] == "sleeve" && e["t"] == 0.3),
        "no sleeve event at the end: {listed:?}"
    );
    let csv = std::fs::read_to_string(&events).unwrap();
    assert!(csv.lines().any(|l| l.starts_with("0.3,sleeve")), "{csv}");
}

/// The window's core plays a scenario to its end through the same driver: the end's changes
/// are in its log and in force when it stops.
#[test]
fn the_window_applies_and_lists_the_events_at_the_scenarios_end() {
    let sc = ends_with_events();
    let mut core = hydropos::app::AppCore::new(paper(), Target::T3, false).unwrap();
    core.play_scenario(&sc).unwrap();
    core.run_to(sc.duration);
    let kinds = kinds_at(&core.run.log, 0.02);
    for k in [EventKind::Valve1, EventKind::Valve2, EventKind::Sleeve] {
        assert!(kinds.contains(&k), "{k:?} at the end: {kinds:?}");
    }
    let c = core.run.runner.simulation().controls();
    assert!(!c.valve_1 && c.valve_2 && c.sleeve_deg == 90.0, "{c:?}");
}

/// A parameter change is an event of the run like a sample: the runner tells every sink
/// when, from what and to what (the recorder and the window's outputs take it from there).
#[test]
fn a_parameter_change_reaches_the_sinks_at_the_served_time() {
    #[derive(Default)]
    struct Changes(Vec<(f64, f64, f64)>);
    impl Sink for Changes {
        fn params_changed(
            &mut self,
            t: f64,
            before: &hydropos::model::Params,
            after: &hydropos::model::Params,
        ) {
            self.0.push((t, before.F_c, after.F_c));
        }
    }
    let sim = Simulation::at_rest(paper(), Target::T3, false, SimConfig::default()).unwrap();
    let mut r = Runner::new(sim, Some(DT));
    let mut ch = Changes::default();
    let mut log = Log::default();
    {
        let mut sinks: [&mut dyn Sink; 2] = [&mut log, &mut ch];
        let mut fan = Fanout(&mut sinks);
        r.advance_to(0.0123, None, &mut fan).unwrap();
        let mut p = paper();
        p.F_c = 55.0;
        r.set_params(p, &mut fan);
    }
    assert_eq!(ch.0, [(r.time(), paper().F_c, 55.0)]);
    assert!((r.time() - 0.0123).abs() < 1e-12);
    assert_eq!(r.params().F_c, 55.0);
}

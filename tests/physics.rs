//! Physics of the model: steady states, moves into the dead band, volume and power balance.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use hydropos::model::balance::{power_rates, stored_energy, volume_rates};
use hydropos::model::damper::SpoolStop;
use hydropos::model::state::N_FULL;
use hydropos::model::steady::dead_band;
use hydropos::model::{Controls, Friction, Target};
use hydropos::sim::{ControlChange, SimConfig, Simulation, StepView};
use hydropos::solver::radau::{B, C};

#[test]
fn steady_state_at_each_target_holds_still() {
    for target in Target::ALL {
        let sim = Simulation::at_rest(paper(), target, false, SimConfig::default()).unwrap();
        let x0 = *sim.state();
        assert!(
            (x0.p1 - x0.p2).abs() < 1e3,
            "target {target}: p1 - p2 = {} Pa",
            x0.p1 - x0.p2
        );
        assert_eq!(x0.z, target.position(sim.params()));
        let sim = run_to(sim, 1.0);
        let x1 = sim.state();
        assert_eq!(x1.z, x0.z, "target {target}: the piston moved");
        assert_eq!(sim.friction(), Friction::Stuck);
        for (a, b) in x0.to_array().iter().zip(x1.to_array()).take(6) {
            assert!(
                (a - b).abs() <= 1e-6 * a.abs().max(1.0) + 1e-12,
                "target {target}: state drifted from {a} to {b}"
            );
        }
    }
}

/// Runs a move from `from` to `to` and returns the final state and the dead band of `to`.
fn move_between(from: Target, to: Target, damper: bool) -> (f64, (f64, f64), Friction) {
    let mut sim = Simulation::at_rest(paper(), from, damper, SimConfig::default()).unwrap();
    sim.apply(ControlChange::Target(to)).unwrap();
    let sim = run_to(sim, 0.4);
    let band = dead_band(sim.model(), &Controls::holding(to, damper)).unwrap();
    (sim.state().z, band, sim.friction())
}

#[test]
fn every_move_between_the_groups_ends_stuck_in_its_dead_band() {
    // Sleeve 0°: 1 <-> 3; sleeve 90°: 2 <-> 4; and the crossings 1 <-> 4, 2 <-> 3.
    let pairs = [
        (3, 1),
        (1, 3),
        (4, 2),
        (2, 4),
        (1, 4),
        (4, 1),
        (2, 3),
        (3, 2),
    ];
    for (a, b) in pairs {
        let (from, to) = (
            Target::from_number(a).unwrap(),
            Target::from_number(b).unwrap(),
        );
        let (z, (lo, hi), friction) = move_between(from, to, false);
        eprintln!(
            "{a} -> {b}: z = {:.3} mm, dead band [{:.3}, {:.3}] mm",
            z * 1e3,
            lo * 1e3,
            hi * 1e3
        );
        assert_eq!(friction, Friction::Stuck, "{a} -> {b} did not stop");
        assert!(
            lo <= z && z <= hi,
            "{a} -> {b}: z = {z} outside the dead band [{lo}, {hi}]"
        );
        assert!(hi - lo < 5e-3, "dead band suspiciously wide");
    }
}

#[test]
fn paper_move_with_damper_ends_in_its_dead_band() {
    let (z, (lo, hi), friction) = move_between(Target::T3, Target::T1, true);
    assert_eq!(friction, Friction::Stuck);
    assert!(lo <= z && z <= hi, "z = {z} outside [{lo}, {hi}]");
}

/// The spool's end stops are events the simulation locates (SPEC §9's penalty force jumps by
/// c_stop·v_y there): in the paper's damper move the spool reaches its lower stop and leaves
/// it; each crossing is a switch of the force's form with the spool on the stop exactly; inside
/// every piece y stays on its form's side; and no step away from an event is as short as
/// those the solver took when it met the jump unannounced (3e-8 s, with 20 rejections).
#[test]
fn the_spools_end_stops_are_located_events() {
    let p = paper();
    let mut sim = Simulation::at_rest(p.clone(), Target::T3, true, SimConfig::default()).unwrap();
    sim.apply(ControlChange::ReverseValves).unwrap();
    let (mut into, mut out_of) = (0, 0);
    let mut shortest = f64::INFINITY;
    while sim.step_piece(0.3).unwrap() {
        let v = sim.last_piece().unwrap();
        let (t0, t1, form) = (v.t0(), v.t1(), v.stop);
        for k in 0..=20 {
            let y = v.state_at(t0 + (t1 - t0) * f64::from(k) / 20.0).y;
            assert!(
                form.margin(&p, y) >= -1e-12,
                "y = {y} m in a piece of form {form:?} at t = {t0}"
            );
        }
        let stops = sim.take_stop_switches();
        let switched = !sim.take_switches().is_empty() || !stops.is_empty();
        for s in &stops {
            assert_eq!(s.t, sim.time());
            assert_eq!(sim.state().y, 0.0, "{s:?}");
            match (s.from, s.to) {
                (SpoolStop::Free, SpoolStop::Low) => into += 1,
                (SpoolStop::Low, SpoolStop::Free) => out_of += 1,
                other => panic!("unexpected crossing {other:?} at t = {}", s.t),
            }
        }
        if !switched && t1 < 0.3 {
            shortest = shortest.min(t1 - t0);
        }
    }
    assert!(into >= 1 && out_of >= 1, "into {into}, out of {out_of}");
    // No step crawls through a stop. (The steps that locate a switch at a thousandth of the
    // tolerance start afresh, from about 0.5 µs; a stop stepped through takes steps of
    // nanoseconds.)
    assert!(shortest > 1e-7, "a step of {shortest:e} s");
}

#[derive(Default, Debug)]
struct Books {
    inflow: f64,
    outflow: f64,
    stored: f64,
    swept: f64,
    supplied: f64,
    capacitive: f64,
    dissipated: f64,
}

/// Integrates the balance rates with the Radau quadrature on each step's collocation nodes.
fn book(books: &mut Books, sim_model: &hydropos::model::CylinderModel, v: &StepView) {
    let h = v.local_step().h;
    let n = v.dim();
    for (c, b) in C.iter().zip(B) {
        let t = v.t0() + c * h;
        let x = v.state_at(t);
        let mut d = vec![0.0; n];
        v.derivative_at(t, &mut d);
        let mut xdot = [0.0; N_FULL];
        xdot[..n].copy_from_slice(&d);
        let vr = volume_rates(sim_model, &x, &xdot, v.controls, v.friction);
        let pr = power_rates(sim_model, &x, &xdot, v.controls, v.friction);
        books.inflow += h * b * vr.inflow;
        books.outflow += h * b * vr.outflow;
        books.stored += h * b * vr.stored;
        books.swept += h * b * (vr.swept[0] + vr.swept[1]);
        books.supplied += h * b * pr.supplied;
        books.capacitive += h * b * pr.capacitive;
        books.dissipated += h * b * pr.dissipated;
    }
}

#[test]
fn volume_and_power_balance_close_over_a_move() {
    for damper in [false, true] {
        let mut sim = Simulation::at_rest(
            paper(),
            Target::T3,
            damper,
            SimConfig {
                rtol: 1e-8,
                ..SimConfig::default()
            },
        )
        .unwrap();
        let model = sim.model().clone();
        let e0 = stored_energy(&model, sim.state(), sim.controls());
        sim.apply(ControlChange::ReverseValves).unwrap();
        let mut books = Books::default();
        pieces_to(&mut sim, 0.3, &mut |v| book(&mut books, &model, v)).unwrap();
        let e1 = stored_energy(&model, sim.state(), sim.controls());
        let vol = (books.inflow - books.outflow - books.stored - books.swept) / books.inflow;
        let pow =
            (books.supplied - books.capacitive - (e1 - e0) - books.dissipated) / books.supplied;
        eprintln!(
            "damper {damper}: {books:?}, dE = {:.4} J; volume residual {vol:.2e}, power residual {pow:.2e}",
            e1 - e0
        );
        assert!(vol.abs() < 1e-6, "volume balance off by {vol:e} (relative)");
        assert!(pow.abs() < 1e-4, "power balance off by {pow:e} (relative)");
    }
}

//! The stiff solver: order of convergence, stiff accuracy, tolerance sensitivity, and the live
//! stepping path against a batch run.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use hydropos::model::Controls;
use hydropos::model::Target;
use hydropos::run::{on_sample, Runner};
use hydropos::sim::{SimConfig, Simulation};
use hydropos::solver::{OdeSystem, Radau5, SolverError, Step, Tolerances};

struct Oscillator;
impl OdeSystem for Oscillator {
    fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }
}

fn integrate<S: OdeSystem>(
    sys: &S,
    solver: &mut Radau5,
    y0: &[f64],
    t_end: f64,
) -> Result<Vec<f64>, SolverError> {
    let (mut t, mut y) = (0.0, y0.to_vec());
    let mut step = Step::default();
    while t < t_end - 1e-14 {
        solver.step(sys, t, &y, t_end, &mut step)?;
        t = step.t1();
        y = step.y1();
    }
    Ok(y)
}

#[test]
fn radau_iia_converges_with_order_five() {
    let mut errors = Vec::new();
    for h in [0.2, 0.1, 0.05] {
        let mut s = Radau5::new(
            2,
            Tolerances {
                rtol: 1e-10,
                atol: vec![1e-10; 2],
            },
            &[1.0, 1.0],
        );
        s.fixed_step = Some(h);
        let y = integrate(&Oscillator, &mut s, &[1.0, 0.0], 2.0).unwrap();
        errors.push(((y[0] - 2f64.cos()).powi(2) + (y[1] + 2f64.sin()).powi(2)).sqrt());
    }
    let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("errors {errors:?}, observed orders {orders:?}");
    for p in orders {
        assert!((p - 5.0).abs() < 0.3, "observed order {p}");
    }
}

/// Prothero–Robinson: y' = λ(y − g) + g' with λ = −1e6, a test of stiff accuracy.
struct Prothero;
impl OdeSystem for Prothero {
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = -1e6 * (y[0] - t.sin()) + t.cos();
    }
}

#[test]
fn stiff_problem_is_solved_to_tolerance_in_few_steps() {
    let mut s = Radau5::new(
        1,
        Tolerances {
            rtol: 1e-8,
            atol: vec![1e-10],
        },
        &[1.0],
    );
    let y = integrate(&Prothero, &mut s, &[0.0], 10.0).unwrap();
    assert!((y[0] - 10f64.sin()).abs() < 1e-7, "y = {}", y[0]);
    // An explicit method would need ~1e7 steps here.
    assert!(s.stats.steps < 2000, "{:?}", s.stats);
}

struct BlowUp;
impl OdeSystem for BlowUp {
    fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[0] * y[0];
    }
}

#[test]
fn finite_time_blow_up_is_reported_not_hidden() {
    let mut s = Radau5::new(
        1,
        Tolerances {
            rtol: 1e-6,
            atol: vec![1e-9],
        },
        &[1.0],
    );
    let err = integrate(&BlowUp, &mut s, &[1.0], 2.0).unwrap_err();
    assert!(
        matches!(
            err,
            SolverError::StepSizeUnderflow { .. } | SolverError::NonFinite { .. }
        ),
        "{err}"
    );
    let t = match err {
        SolverError::StepSizeUnderflow { t, .. } | SolverError::NonFinite { t } => t,
        _ => unreachable!(),
    };
    assert!(
        (t - 1.0).abs() < 1e-3,
        "stopped at t = {t}, the blow-up is at t = 1"
    );
}

fn z_on_grid(config: SimConfig, damper: bool) -> Vec<f64> {
    let sc = scenario(if damper {
        "paper_damper.toml"
    } else {
        "paper_no_damper.toml"
    });
    let (_, samples) = run_sampled(&paper(), &sc, config, 1e-4);
    samples.iter().map(|s| s.state.z).collect()
}

#[test]
fn halving_the_tolerance_changes_z_by_less_than_a_micrometre() {
    for damper in [false, true] {
        let a = z_on_grid(
            SimConfig {
                rtol: 1e-6,
                ..SimConfig::default()
            },
            damper,
        );
        let b = z_on_grid(
            SimConfig {
                rtol: 0.5e-6,
                ..SimConfig::default()
            },
            damper,
        );
        let d = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        eprintln!("damper {damper}: max |dz| = {d:.3e} m");
        assert!(d < 1e-6, "max |dz| = {d} m");
    }
}

/// A two-move run stepped in frames of 1/60 s, with the second reversal made by the operator
/// between two frames, against the same events in one batch run: the run driver serves frames
/// from the solver's steps without shortening them, so the samples agree to rounding.
#[test]
fn live_stepping_matches_a_batch_run() {
    let params = paper();
    let batch = {
        let sc = scenario("two_moves.toml");
        let (_, samples) = run_sampled(&params, &sc, SimConfig::default(), 1e-3);
        samples
    };
    let sim = Simulation::at_rest(params, Target::T3, false, SimConfig::default()).unwrap();
    let mut runner = Runner::new(sim, Some(1e-3));
    let mut live = Vec::new();
    let mut sink = on_sample(|s| {
        live.push(*s);
        Ok(())
    });
    let reversed = |c: Controls| Controls {
        valve_1: c.valve_2,
        valve_2: c.valve_1,
        ..c
    };
    let c0 = *runner.controls();
    runner.operate(reversed(c0), &mut sink).unwrap();
    let mut frame = 0u32;
    loop {
        frame += 1;
        let t = (frame as f64 / 60.0).min(0.6);
        // the second reversal at exactly 0.3 s, between two frames
        let t_stop = if runner.time() < 0.3 && t > 0.3 {
            0.3
        } else {
            t
        };
        runner.advance_to(t_stop, None, &mut sink).unwrap();
        if t_stop == 0.3 {
            let c = *runner.controls();
            runner.operate(reversed(c), &mut sink).unwrap();
            runner.advance_to(t, None, &mut sink).unwrap();
        }
        if t >= 0.6 {
            break;
        }
    }
    assert_eq!(live.len(), batch.len());
    let d = live
        .iter()
        .zip(&batch)
        .map(|(a, b)| (a.state.z - b.state.z).abs())
        .fold(0.0, f64::max);
    eprintln!("live vs batch: max |dz| = {d:.3e} m over {frame} frames");
    assert!(d <= 1e-12, "max |dz| = {d} m");
}

struct GoesNaN;
impl OdeSystem for GoesNaN {
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = if t > 0.5 { f64::NAN } else { -y[0] };
    }
}

#[test]
fn a_non_finite_derivative_stops_the_run_with_its_time() {
    let mut s = Radau5::new(
        1,
        Tolerances {
            rtol: 1e-6,
            atol: vec![1e-9],
        },
        &[1.0],
    );
    match integrate(&GoesNaN, &mut s, &[1.0], 1.0) {
        Err(SolverError::NonFinite { t }) => assert!((0.0..=0.5 + 1e-9).contains(&t), "t = {t}"),
        Err(SolverError::StepSizeUnderflow { t, .. }) => assert!((t - 0.5).abs() < 1e-6, "t = {t}"),
        other => panic!("expected a failure, got {other:?}"),
    }
}

#[test]
fn every_shipped_scenario_loads_and_runs() {
    for (name, _) in hydropos::scenario::BUILTIN {
        let sc = scenario(name);
        let res = hydropos::run::run_scenario(
            &paper(),
            &sc,
            SimConfig::default(),
            None,
            &mut hydropos::run::Log::default(),
        )
        .unwrap_or_else(|f| panic!("{name}: {}", f.error));
        assert!(!res.moves.is_empty(), "{name} has no move");
        for m in &res.moves {
            assert!(
                m.factors.deviation_mm < 1.3,
                "{name}: move {:?} -> {} missed its target by {} mm",
                m.from,
                m.to,
                m.factors.deviation_mm
            );
        }
    }
    // The scenario files on disk are the ones compiled in.
    for (name, text) in hydropos::scenario::BUILTIN {
        let disk = std::fs::read_to_string(format!(
            "{}/assets/scenarios/{name}",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        assert_eq!(&disk, text, "{name}");
    }
}

//! The default settings are the product's answer: on every shipped scenario and on this
//! test's own set (other parameters, the crossings, the sleeve, the damper), a run at the
//! default tolerance reports the same model events as a run at rtol 1e-9, each within 5 µs,
//! and its piston position stays within 5e-5 mm of it at every 0.1 ms sample (issue 21).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use hydropos_core::model::params::PAPER_TOML;
use hydropos_core::model::Params;
use hydropos_core::run::{on_sample, run_scenario, ModelEvent};
use hydropos_core::scenario::{builtin, Scenario, BUILTIN};
use hydropos_core::sim::{SimConfig, DEFAULT_RTOL};

const DT: f64 = 1e-4;
/// The tight run every default run is held to.
const TIGHT: f64 = 1e-9;
const EVENT_TOL: f64 = 5e-6;
const Z_TOL: f64 = 5e-8;

fn run(params: &Params, sc: &Scenario, rtol: f64) -> (Vec<ModelEvent>, Vec<(f64, f64)>) {
    let mut z = Vec::new();
    let cfg = SimConfig {
        rtol,
        ..SimConfig::default()
    };
    let res = run_scenario(
        params,
        sc,
        cfg,
        Some(DT),
        &mut on_sample(|s| {
            z.push((s.t, s.state.z));
            Ok(())
        }),
    )
    .unwrap_or_else(|f| panic!("{}: {}", sc.name, f.error));
    (res.events, z)
}

/// Worst event-time and z differences of the default run against the tight one.
fn compare(what: &str, params: &Params, sc: &Scenario) -> (f64, f64) {
    let (ev, z) = run(params, sc, DEFAULT_RTOL);
    let (ev_t, z_t) = run(params, sc, TIGHT);
    let kinds = |e: &[ModelEvent]| e.iter().map(|e| e.kind).collect::<Vec<_>>();
    assert_eq!(kinds(&ev), kinds(&ev_t), "{what}: the same events in order");
    let mut worst_t: f64 = 0.0;
    for (a, b) in ev.iter().zip(&ev_t) {
        let d = (a.t - b.t).abs();
        assert!(
            d <= EVENT_TOL,
            "{what}: {:?} at {:.7} s, {:.1} µs from the tight run's {:.7} s ({})",
            a.kind,
            a.t,
            d * 1e6,
            b.t,
            a.text
        );
        worst_t = worst_t.max(d);
    }
    assert_eq!(z.len(), z_t.len(), "{what}: the same samples");
    let mut worst_z: f64 = 0.0;
    for ((t, a), (tt, b)) in z.iter().zip(&z_t) {
        assert_eq!(t, tt);
        let d = (a - b).abs();
        assert!(
            d <= Z_TOL,
            "{what}: z at t = {t} s is {:.2e} mm from the tight run's",
            d * 1e3
        );
        worst_z = worst_z.max(d);
    }
    (worst_t, worst_z)
}

#[test]
fn every_shipped_scenario_at_the_default_reports_what_rtol_1e9_does() {
    let p = Params::paper().unwrap();
    for (name, _) in BUILTIN {
        let (dt, dz) = compare(name, &p, &builtin(name).unwrap());
        eprintln!(
            "{name}: events within {:.2} µs, z within {:.2e} mm",
            dt * 1e6,
            dz * 1e3
        );
    }
}

fn scenario(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "accuracy.rs").unwrap()
}

#[test]
fn other_parameters_and_moves_at_the_default_report_what_rtol_1e9_does() {
    let crossing = scenario(
        "name = \"2 to 4\"\nduration = 0.3\n[start]\nposition = 2\n\
         [[events]]\nt = 0.0\nsleeve_deg = 90.0\nvalve_1 = false\nvalve_2 = true\n",
    );
    let sleeve_then_reverse = scenario(
        "name = \"sleeve, then reverse\"\nduration = 0.35\n[start]\nposition = 3\n\
         [[events]]\nt = 0.0\nvalve_1 = true\nvalve_2 = false\n\
         [[events]]\nt = 0.12\nsleeve_deg = 90.0\n\
         [[events]]\nt = 0.2\nvalve_1 = false\nvalve_2 = true\n",
    );
    let damper_mid_move = scenario(
        "name = \"damper mid-move\"\nduration = 0.3\n[start]\nposition = 3\n\
         [[events]]\nt = 0.0\nvalve_1 = true\nvalve_2 = false\n\
         [[events]]\nt = 0.03\ndamper = true\n",
    );
    let paper = builtin("paper_no_damper.toml").unwrap();
    let damper = builtin("paper_damper.toml").unwrap();
    let with = |set: &[&str]| {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        Params::from_toml_str(PAPER_TOML, "paper.toml", &set).unwrap()
    };
    let paper_params = Params::paper().unwrap();
    let cases: Vec<(&str, Params, &Scenario)> = vec![
        ("F_c = 50 N", with(&["F_c=50"]), &paper),
        ("F_c = 200 N", with(&["F_c=200"]), &paper),
        ("m doubled", with(&["m=24"]), &paper),
        ("R_th x 1.5, damper", with(&["R_th=540300"]), &damper),
        ("the crossing 2 -> 4", paper_params.clone(), &crossing),
        (
            "sleeve, then reverse",
            paper_params.clone(),
            &sleeve_then_reverse,
        ),
        ("damper mid-move", paper_params.clone(), &damper_mid_move),
    ];
    for (what, p, sc) in cases {
        let (dt, dz) = compare(what, &p, sc);
        eprintln!(
            "{what}: events within {:.2} µs, z within {:.2e} mm",
            dt * 1e6,
            dz * 1e3
        );
    }
}

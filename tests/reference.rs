//! The paper's two cases against the reference trajectories and the §7 table of SPEC.md.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use hydropos::sim::SimConfig;

fn check_case(scenario_name: &str, csv: &str, expect: [f64; 4]) {
    let params = paper();
    let sc = scenario(scenario_name);
    let (res, samples) = run_sampled(&params, &sc, SimConfig::default(), 1e-4);
    let reference = reference(csv);
    assert_eq!(
        samples.len(),
        reference.len(),
        "one sample per reference row"
    );
    // Initial steady state equal to the reference's to 1 kPa.
    let (s0, r0) = (&samples[0], &reference[0]);
    assert!(
        (s0.state.p1 - r0[3]).abs() < 1e3,
        "p1(0) = {} vs {}",
        s0.state.p1,
        r0[3]
    );
    assert!(
        (s0.state.p2 - r0[4]).abs() < 1e3,
        "p2(0) = {} vs {}",
        s0.state.p2,
        r0[4]
    );
    let mut max_dz: f64 = 0.0;
    let (mut sum, mut count) = (0.0, 0);
    for (s, r) in samples.iter().zip(&reference) {
        assert!((s.t - r[0]).abs() < 1e-9);
        max_dz = max_dz.max((s.state.z - r[1]).abs());
        if r[0] >= 1e-3 {
            sum += ((s.state.p1 - s.state.p2) - (r[3] - r[4])).powi(2);
            count += 1;
        }
    }
    let rms = (sum / count as f64).sqrt();
    eprintln!(
        "{scenario_name}: max |dz| = {:.4} mm, rms d(p1-p2) = {:.4} MPa, steps {:?}",
        max_dz * 1e3,
        rms / 1e6,
        res.sim_stats
    );
    assert!(max_dz <= 0.1e-3, "max |dz| = {} mm", max_dz * 1e3);
    assert!(rms <= 0.2e6, "rms = {} MPa", rms / 1e6);
    let q = res.moves[0].factors;
    eprintln!("{q:?}");
    assert!((q.overshoot_pct - expect[0]).abs() <= 0.3, "{q:?}");
    assert!((q.setting_time_ms - expect[1]).abs() <= 2.0, "{q:?}");
    assert!((q.time_constant_ms - expect[2]).abs() <= 1.0, "{q:?}");
    assert!((q.deviation_mm - expect[3]).abs() <= 0.05, "{q:?}");
}

#[test]
fn paper_without_damper_matches_reference() {
    check_case(
        "paper_no_damper.toml",
        "paper_no_damper.csv",
        [5.03, 89.1, 33.3, 1.20],
    );
}

#[test]
fn paper_with_damper_matches_reference() {
    check_case(
        "paper_damper.toml",
        "paper_damper.csv",
        [5.56, 76.8, 31.1, 0.67],
    );
}

/// The default tolerance (docs/solver.md: why 1e-5) keeps what the program reports of
/// every shipped scenario as a tight one (the reference's rtol 1e-8) gives it: the quality
/// factors within half a unit of the last digit `simulate` prints, the same events in the same order, each at the
/// same time to 2 µs — except a move's last stick, the instant a creeping piston's velocity
/// reaches zero, which only a tighter `--rtol` places to the microsecond.
#[test]
fn the_default_tolerance_reports_what_a_tight_one_does() {
    use hydropos::run::{run_scenario, EventKind, Log, RunResult};
    use hydropos::scenario::BUILTIN;
    let tight = SimConfig {
        rtol: 1e-8,
        ..SimConfig::default()
    };
    for (name, _) in BUILTIN {
        let sc = scenario(name);
        let run = |c| run_scenario(&paper(), &sc, c, None, &mut Log::default()).unwrap();
        let (a, b) = (run(SimConfig::default()), run(tight));
        assert_eq!(a.moves.len(), b.moves.len(), "{name}");
        for (m, n) in a.moves.iter().zip(&b.moves) {
            let (f, g) = (m.factors, n.factors);
            assert!(
                (f.deviation_mm - g.deviation_mm).abs() < 5e-4,
                "{name}: {f:?} {g:?}"
            );
            assert!(
                (f.overshoot_pct - g.overshoot_pct).abs() < 5e-3,
                "{name}: {f:?} {g:?}"
            );
            assert!(
                (f.oscillation_pct - g.oscillation_pct).abs() < 5e-2,
                "{name}: {f:?} {g:?}"
            );
            assert!(
                (f.setting_time_ms - g.setting_time_ms).abs() < 0.05,
                "{name}: {f:?} {g:?}"
            );
            assert!(
                (f.time_constant_ms - g.time_constant_ms).abs() < 0.05,
                "{name}: {f:?} {g:?}"
            );
        }
        let kinds = |r: &RunResult| r.events.iter().map(|e| e.kind).collect::<Vec<_>>();
        assert_eq!(kinds(&a), kinds(&b), "{name}");
        for (e, f) in a.events.iter().zip(&b.events) {
            let limit = if e.kind == EventKind::Stick {
                2e-4
            } else {
                2e-6
            };
            assert!(
                (e.t - f.t).abs() < limit,
                "{name}: {:?} at {} s vs {} s",
                e.kind,
                e.t,
                f.t
            );
        }
    }
}

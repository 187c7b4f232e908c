//! The linearised modes (issue 22): a linear system with poles known in closed form through
//! the same eigen and participation code, and the paper's state at rest and mid-move against
//! an independent computation made here (a central-difference Jacobian at another step, in
//! SI units, and nalgebra's complex eigenvalues).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use hydropos_core::analysis::modes::{self, jacobian, Linearisation, Mode};
use hydropos_core::model::damper::SpoolStop;
use hydropos_core::model::params::PAPER_TOML;
use hydropos_core::model::state::{ix, State};
use hydropos_core::model::{CylinderModel, Friction, Params};
use hydropos_core::run::{Log, Runner};
use hydropos_core::scenario::builtin;
use hydropos_core::sim::{SimConfig, Snapshot};

fn paper() -> Params {
    Params::from_toml_str(PAPER_TOML, "paper.toml", &[]).unwrap()
}

fn snapshot(scenario: &str, t: f64) -> (CylinderModel, Snapshot) {
    let sc = builtin(scenario).unwrap();
    let mut r = Runner::for_scenario(paper(), &sc, SimConfig::default(), None).unwrap();
    r.advance_to(t, None, &mut Log::default()).unwrap();
    (r.model().clone(), r.snapshot())
}

fn print(m: &[Mode]) {
    for m in m {
        let top: Vec<String> = {
            let mut p = m.participation.clone();
            p.sort_by(|a, b| b.1.total_cmp(&a.1));
            p.iter()
                .take(3)
                .map(|(s, v)| format!("{s} {v:.2}"))
                .collect()
        };
        eprintln!(
            "{:>14.6e} {:>14.6e} {:>10.2} Hz  ζ {:>6.3}  {}  [{}]",
            m.re,
            m.im,
            m.freq_hz,
            m.zeta,
            m.name,
            top.join(", ")
        );
    }
}

/// Prints the modes of the paper's runs (`cargo test -p hydropos-core --test modes -- --nocapture`).
#[test]
fn the_paper_s_modes_are_where_the_issue_says() {
    for (sc, t) in [
        ("paper_no_damper.toml", 0.0),
        ("paper_no_damper.toml", 0.05),
        ("paper_damper.toml", 0.0),
        ("paper_damper.toml", 0.05),
        ("paper_damper.toml", 0.29),
    ] {
        let (model, snap) = snapshot(sc, t);
        let m = modes::modes_at(&model, &snap).unwrap();
        eprintln!(
            "{sc} t={t} {:?} z={} v={}",
            m.friction, snap.state.z, snap.state.v_z
        );
        print(&m.modes);
        let n = if m.damper { 11 } else { 8 } - if m.friction == Friction::Stuck { 2 } else { 0 };
        let counted: usize = m.modes.iter().map(|m| if m.im > 0.0 { 2 } else { 1 }).sum();
        assert_eq!(
            counted, n,
            "{sc} at {t}: every eigenvalue once (pairs twice)"
        );
        for mode in &m.modes {
            let sum: f64 = mode.participation.iter().map(|p| p.1).sum();
            assert!((sum - 1.0).abs() < 1e-9, "shares sum to {sum}");
            assert!(mode.re < 0.0, "{sc} at {t}: an unstable mode {mode:?}");
        }
        // a lightly damped conduit–chamber mode, 0.5–2.5 kHz, ζ 0.03–0.4
        assert!(
            m.modes.iter().any(|x| (500.0..2500.0).contains(&x.freq_hz)
                && (0.03..0.4).contains(&x.zeta)
                && x.name.contains("chamber pressure")
                && x.name.contains("conduit flow")),
            "{sc} at {t}: no conduit–chamber mode"
        );
        if m.damper {
            assert!(
                m.modes
                    .iter()
                    .any(|x| (100.0..140.0).contains(&x.freq_hz)
                        && x.name.starts_with("damper spool")),
                "{sc} at {t}: no spool mode near 120 Hz"
            );
        }
        if m.friction != Friction::Stuck {
            assert!(
                m.modes.iter().any(|x| x.freq_hz < 20.0
                    && x.participation.iter().any(|&(s, v)| s == "z" && v > 0.3)),
                "{sc} at {t}: no slow positioning mode"
            );
        }
    }
}

/// A mass–spring–damper m·ẍ + c·ẋ + k·x = 0 with a first-order filter w' = (x − w)/τ read off
/// it: poles −ζω ± iω√(1 − ζ²) and −1/τ in closed form; the pair is shared half and half by x
/// and v (|p_x| = |p_v| for any underdamped oscillator: p_x = a/(a + λ²), |λ²| = |a| = ω²),
/// the filter's mode is w's alone (A is block-triangular), whatever the states' scales.
#[test]
fn a_mass_spring_damper_has_its_closed_form_poles() {
    let (m, k, c, tau): (f64, f64, f64, f64) = (2.0, 8.0e4, 40.0, 1e-3);
    let omega = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let f = |x: &[f64], dx: &mut [f64]| {
        dx[0] = x[1];
        dx[1] = (-k * x[0] - c * x[1]) / m;
        dx[2] = (x[0] - x[2]) / tau;
    };
    let scales = vec![1e-3, 1.0, 1e-3];
    let a = jacobian::central_differences(&[1e-3, 0.1, 0.0], &[1e-8, 1e-6, 1e-8], &scales, f);
    let lin = Linearisation {
        states: vec![0, 1, 2],
        scales,
        a,
    };
    let modes = modes::modes_of(&lin, &["x", "v", "w"]).unwrap();
    assert_eq!(modes.len(), 2, "{modes:?}");
    let pair = modes.iter().find(|m| m.im > 0.0).unwrap();
    let real = modes.iter().find(|m| m.im == 0.0).unwrap();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(rel(pair.re, -zeta * omega) < 1e-8, "{pair:?}");
    assert!(rel(pair.im, omega * (1.0 - zeta * zeta).sqrt()) < 1e-8);
    assert!(rel(pair.freq_hz, pair.im / std::f64::consts::TAU) < 1e-15);
    assert!(rel(pair.zeta, zeta) < 1e-8);
    assert!(rel(pair.tau_s, 1.0 / (zeta * omega)) < 1e-8);
    assert!(rel(real.re, -1.0 / tau) < 1e-8 && rel(real.tau_s, tau) < 1e-8);
    assert!(rel(real.zeta, 1.0) < 1e-12);
    let share = |m: &Mode, s: &str| m.participation.iter().find(|p| p.0 == s).unwrap().1;
    assert!((share(pair, "x") - 0.5).abs() < 1e-8, "{pair:?}");
    assert!((share(pair, "v") - 0.5).abs() < 1e-8);
    assert!(share(pair, "w") < 1e-8);
    assert!((share(real, "w") - 1.0).abs() < 1e-8, "{real:?}");
    assert_eq!(real.name, "w");
    // slowest first
    assert!(pair.re.hypot(pair.im) < real.re.abs());
}

/// The states kept in a regime, chosen here apart from the library: the damper's three
/// when connected, v_z and z only while the piston slides.
fn kept(damper: bool, friction: Friction) -> Vec<usize> {
    let mut k = vec![ix::P_L1, ix::P_L2, ix::Q_L1, ix::Q_L2, ix::P1, ix::P2];
    if friction != Friction::Stuck {
        k.extend([ix::V_Z, ix::Z]);
    }
    if damper {
        k.extend([ix::Y, ix::V_Y, ix::P_A]);
    }
    k.sort();
    k
}

/// The eigenvalues of the model at a snapshot computed apart from the library: a
/// central-difference Jacobian through `derivatives_in` at other steps (3 p_tr/1000 for a
/// pressure, 3e-4 of the state's size else), balanced by the state's own magnitude (not the
/// library's typical sizes), and nalgebra's Schur form.
fn independent_eigenvalues(model: &CylinderModel, snap: &Snapshot) -> Vec<nalgebra::Complex<f64>> {
    let keep = kept(snap.controls.damper, snap.friction);
    let n = keep.len();
    let x0 = snap.state.to_array();
    let size: Vec<f64> = keep
        .iter()
        .map(|&j| match j {
            ix::P_L1 | ix::P_L2 | ix::P1 | ix::P2 | ix::P_A => x0[j].abs().max(1e5),
            ix::Q_L1 | ix::Q_L2 => 1e-4,
            ix::V_Z | ix::V_Y => 0.1,
            _ => 1e-3,
        })
        .collect();
    let dim = CylinderModel::dim(snap.controls.damper);
    let eval = |x: &[f64; 11]| {
        let mut d = vec![0.0; dim];
        let s = State::from_slice(x, &snap.state);
        model.derivatives_in(
            &s,
            &snap.controls,
            snap.friction,
            SpoolStop::of(&model.params, snap.state.y),
            &mut d,
        );
        d
    };
    let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
    for (c, &j) in keep.iter().enumerate() {
        let h = match j {
            ix::P_L1 | ix::P_L2 | ix::P1 | ix::P2 | ix::P_A => 3e-3 * model.params.p_tr,
            _ => 3e-4 * size[c],
        };
        let (mut xp, mut xm) = (x0, x0);
        xp[j] += h;
        xm[j] -= h;
        let (fp, fm) = (eval(&xp), eval(&xm));
        for (r, &i) in keep.iter().enumerate() {
            a[(r, c)] = (fp[i] - fm[i]) / (2.0 * h) * size[c] / size[r];
        }
    }
    a.complex_eigenvalues().iter().copied().collect()
}

#[test]
fn the_paper_s_modes_agree_with_an_independent_computation() {
    for (sc, t) in [
        ("paper_no_damper.toml", 0.0),
        ("paper_no_damper.toml", 0.05),
        ("paper_damper.toml", 0.0),
        ("paper_damper.toml", 0.05),
    ] {
        let (model, snap) = snapshot(sc, t);
        let mine = modes::modes_at(&model, &snap).unwrap();
        let theirs = independent_eigenvalues(&model, &snap);
        let counted: usize = mine
            .modes
            .iter()
            .map(|m| if m.im > 0.0 { 2 } else { 1 })
            .sum();
        assert_eq!(counted, theirs.len(), "{sc} at {t}");
        for m in &mine.modes {
            let l = nalgebra::Complex::new(m.re, m.im);
            let d = theirs
                .iter()
                .map(|e| (e - l).norm())
                .fold(f64::INFINITY, f64::min);
            // both are central differences: O(h²) apart; 1e-4 of |λ| is far above that and
            // far below any two of the modes' distances
            assert!(
                d <= 1e-4 * l.norm(),
                "{sc} at {t}: {l} has no partner within {d} ({theirs:?})"
            );
        }
    }
}

/// The linear and the nonlinear pictures agree: chamber 1's pressure of the paper's cylinder
/// at rest at target 3 (no damper, piston stuck), knocked by 100 Pa (a tenth of p_tr, so the
/// square-root laws stay in their linear part), rings at the frequency and damping of the
/// linearised chamber mode there, as the matrix pencil reads them off the simulated p1.
#[test]
fn a_knocked_chamber_rings_at_its_linearised_mode() {
    use hydropos_core::analysis::spectrum;
    use hydropos_core::model::Target;
    use hydropos_core::run::on_sample;
    use hydropos_core::sim::Simulation;
    // the tightest tolerance: its absolute error (1e-10 · 1e8 Pa) lies far below the knock
    let config = SimConfig {
        rtol: 1e-10,
        ..SimConfig::default()
    };
    let rest = Simulation::at_rest(paper(), Target::T3, false, config).unwrap();
    let model = rest.model().clone();
    let (x0, c) = (*rest.state(), *rest.controls());
    let linear = modes::modes_at(&model, &rest.snapshot()).unwrap();
    let chamber = linear
        .modes
        .iter()
        .find(|m| m.im > 0.0 && m.name.contains("chamber pressure p1"))
        .unwrap()
        .clone();
    let knocked = State {
        p1: x0.p1 + 100.0,
        ..x0
    };
    let sim = Simulation::from_state(model, knocked, c, 0.0, config);
    let dt = 2e-6;
    let mut r = Runner::new(sim, Some(dt));
    let mut y = Vec::new();
    r.advance_to(
        4e-3,
        None,
        &mut on_sample(|s| {
            assert_eq!(
                s.friction,
                Friction::Stuck,
                "the knock does not free the piston"
            );
            y.push(s.state.p1 - x0.p1);
            Ok(())
        }),
    )
    .unwrap();
    let fit = spectrum::fit(&y, dt);
    let m = fit
        .modes
        .iter()
        .min_by(|a, b| {
            (a.freq_hz - chamber.freq_hz)
                .abs()
                .total_cmp(&(b.freq_hz - chamber.freq_hz).abs())
        })
        .unwrap();
    eprintln!(
        "linearised {:.2} Hz ζ {:.4}; fitted {:.2} Hz ζ {:.4} (order {}, {} modes)",
        chamber.freq_hz,
        chamber.zeta,
        m.freq_hz,
        m.zeta,
        fit.order,
        fit.modes.len()
    );
    assert!(
        (m.freq_hz - chamber.freq_hz).abs() < 0.01 * chamber.freq_hz,
        "{m:?} vs {chamber:?}"
    );
    assert!(
        (m.zeta - chamber.zeta).abs() < 0.1 * chamber.zeta,
        "{m:?} vs {chamber:?}"
    );
}

/// Along the paper's whole moves every millisecond (sliding, sticking, holes covered, the
/// spool on and off its stops): every instant gives every eigenvalue, the shares sum to 1,
/// and chamber 1's conduit–chamber mode stays on one track from rest to rest while its
/// frequency climbs as chamber 1 empties.
#[test]
fn the_modes_along_the_paper_s_moves_are_whole_and_tracked() {
    for sc in ["paper_no_damper.toml", "paper_damper.toml"] {
        let s = builtin(sc).unwrap();
        let mut r = Runner::for_scenario(paper(), &s, SimConfig::default(), None).unwrap();
        let row = modes::along(&mut r, &modes::instants(0.0, 0.3, 1e-3)).unwrap();
        assert_eq!(row.len(), 301);
        let mut chamber1 = std::collections::BTreeSet::new();
        let mut f = Vec::new();
        for tr in &row {
            let at = &tr.at;
            let n =
                if at.damper { 11 } else { 8 } - if at.friction == Friction::Stuck { 2 } else { 0 };
            let counted: usize = at
                .modes
                .iter()
                .map(|m| if m.im > 0.0 { 2 } else { 1 })
                .sum();
            assert_eq!(counted, n, "{sc} at {}", at.t);
            for (m, id) in at.modes.iter().zip(&tr.tracks) {
                let sum: f64 = m.participation.iter().map(|p| p.1).sum();
                assert!(
                    (sum - 1.0).abs() < 1e-9 && m.re.is_finite(),
                    "{sc} at {}: {m:?}",
                    at.t
                );
                if m.im > 0.0 && m.freq_hz > 500.0 && m.name.contains("chamber pressure p1") {
                    chamber1.insert(*id);
                    f.push(m.freq_hz);
                }
            }
        }
        assert_eq!(
            chamber1.len(),
            1,
            "{sc}: chamber 1's mode on tracks {chamber1:?}"
        );
        let (lo, hi) = f
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
        eprintln!("{sc}: chamber 1's mode from {lo:.0} to {hi:.0} Hz");
        assert!(
            hi > 1.5 * lo,
            "{sc}: chamber 1's mode hardly moves ({lo}..{hi} Hz)"
        );
    }
}

#[test]
fn with_the_conduits_blocked_the_piston_rings_at_the_textbook_omega_h() {
    use hydropos_core::analysis::estimates::hydraulic_natural;
    use hydropos_core::analysis::modes::locus::{modes_with, Varied};
    use hydropos_core::model::params::ParamId;
    // mid-move, sliding: a huge conduit inertance I_l stops the flow into the chambers, so
    // the chambers are closed and the piston's mass rings on their oil, as ω_h assumes
    let (model, snap) = snapshot("paper_no_damper.toml", 0.05);
    assert_ne!(snap.friction, Friction::Stuck);
    let at = modes_with(&model, &snap, Varied::Param(ParamId::I_l), 1e12).unwrap();
    print(&at.modes);
    let hn = hydraulic_natural(&model, snap.state.z);
    let piston = at
        .modes
        .iter()
        .filter(|m| m.im > 0.0)
        .max_by(|a, b| {
            let s = |m: &Mode| {
                m.participation
                    .iter()
                    .find(|p| p.0 == "v_z")
                    .map_or(0.0, |p| p.1)
            };
            s(a).total_cmp(&s(b))
        })
        .unwrap();
    assert!(
        (piston.freq_hz / hn.freq_hz - 1.0).abs() < 0.02,
        "piston mode {} Hz vs ω_h {} Hz",
        piston.freq_hz,
        hn.freq_hz
    );
    // its damping is the piston's viscous friction R_v on that spring, and a little more:
    // the slots' flow out of the chamber (found 1.2× ζ_h)
    assert!(
        (1.0..1.4).contains(&(piston.zeta / hn.zeta)),
        "ζ {} vs ζ_h {}",
        piston.zeta,
        hn.zeta
    );
    // and with the paper's conduits it is the conduit–chamber mode that rings, well above
    let at = modes::modes_at(&model, &snap).unwrap();
    let chamber = at
        .modes
        .iter()
        .filter(|m| m.im > 0.0 && m.name.starts_with("chamber pressure p1"))
        .map(|m| m.freq_hz)
        .next()
        .unwrap();
    assert!(chamber > 2.0 * hn.freq_hz, "{chamber} vs {}", hn.freq_hz);
}

/// The frequency response measured on the nonlinear model by a simulated sine sweep agrees
/// with the linearisation's near the chamber mode, for a small force on the sliding piston
/// (issue 22, item 3): at 88 ms of the paper's move with the damper the piston slides
/// towards target 1 slowly and the chamber mode (1.77 kHz, ζ 0.05) moves by under 1 % until
/// the stick at 0.102 s. Measured: within 11 % in gain and 9° in phase from 1.2 to 2.5 kHz,
/// coherence above 0.98 and share above 0.97 — the tolerances below are 20 %, 20° and 0.9.
/// At 700 Hz the 15 cycles run past the stick, and the coherence (0.41) says the number is no
/// transfer function; at a stuck instant nothing responds to the force at all.
#[test]
fn a_small_sine_sweep_measures_the_linearisation_s_response() {
    use hydropos_core::analysis::modes::bode::{self, Input, Output};
    use hydropos_core::analysis::modes::sweep::{self, SweepSettings};
    use hydropos_core::model::excitation::ExcitedInput;
    let sc = builtin("paper_damper.toml").unwrap();
    let mut r = Runner::for_scenario(paper(), &sc, SimConfig::default(), None).unwrap();
    r.advance_to(0.088, None, &mut Log::default()).unwrap();
    let snap = r.snapshot();
    assert_eq!(snap.friction, Friction::SlidingPos);
    let model = r.model().clone();
    let lin = modes::linearise(&model, &snap.state, &snap.controls, snap.friction);
    let b = bode::input_column(
        &model,
        &snap.state,
        &snap.controls,
        snap.friction,
        &lin,
        Input::Force,
    );
    let s = SweepSettings {
        amplitude: 5.0,
        ..SweepSettings::default()
    };
    let measure = |output, f| {
        let h = bode::response(&lin, &b, output, &[f])[0];
        let m = sweep::measure(r.simulation(), ExcitedInput::Force, output, f, &s).unwrap();
        eprintln!(
            "{output:?} {f} Hz: linear {:.4e}, measured {:.4e} (x{:.3}, {:.1} deg), \
             coherence {:.4}, share {:.4}",
            h.norm(),
            m.h.norm(),
            m.h.norm() / h.norm(),
            (m.h / h).arg().to_degrees(),
            m.coherence,
            m.share
        );
        (h, m)
    };
    for output in [Output::P1MinusP2, Output::Z] {
        for f in [1200.0, 1500.0, 1650.0, 1750.0, 1850.0, 2000.0, 2500.0] {
            let (h, m) = measure(output, f);
            let ratio = m.h.norm() / h.norm();
            let dphi = (m.h / h).arg().to_degrees();
            assert!((ratio - 1.0).abs() < 0.2, "{output:?} {f} Hz: x{ratio}");
            assert!(dphi.abs() < 20.0, "{output:?} {f} Hz: {dphi} deg");
            assert!(m.coherence > 0.9, "{output:?} {f} Hz: {m:?}");
            assert!(m.share > 0.9, "{output:?} {f} Hz: {m:?}");
        }
    }
    // past the stick the response is no transfer function, and the coherence says so
    let (_, m) = measure(Output::P1MinusP2, 700.0);
    assert!(m.coherence < 0.5, "{m:?}");
    // stuck (at target 1): the force moves nothing, z does not respond
    let mut stuck = Runner::for_scenario(paper(), &sc, SimConfig::default(), None).unwrap();
    stuck.advance_to(0.2, None, &mut Log::default()).unwrap();
    assert_eq!(stuck.snapshot().friction, Friction::Stuck);
    let m = sweep::measure(
        stuck.simulation(),
        ExcitedInput::Force,
        Output::Z,
        1500.0,
        &s,
    )
    .unwrap();
    assert_eq!(m.h.norm(), 0.0);
    assert!(m.coherence.is_nan() && m.share.is_nan(), "{m:?}");
}

/// An excitation of amplitude zero changes no bit of the paper's runs (without one nothing of
/// the sweep's code runs at all; `tests/oscillations.rs` and the before/after `simulate --csv`
/// of the commit hold that): every piece's time and state are the same as the plain run's.
#[test]
fn a_zero_excitation_leaves_the_paper_s_runs_bit_identical() {
    use hydropos_core::model::excitation::{Excitation, ExcitedInput};
    use hydropos_core::model::{Controls, Target};
    use hydropos_core::sim::Simulation;
    for damper in [false, true] {
        let mut plain =
            Simulation::at_rest(paper(), Target::T3, damper, SimConfig::default()).unwrap();
        plain
            .set_controls(Controls {
                valve_1: true,
                valve_2: false,
                ..*plain.controls()
            })
            .unwrap();
        for input in [ExcitedInput::Force, ExcitedInput::P0] {
            let mut zero = plain.clone();
            zero.set_excitation(Some(Excitation {
                input,
                amplitude: 0.0,
                freq_hz: 1000.0,
                t0: 0.0,
                ramp_s: 0.003,
            }));
            let mut a = plain.clone();
            let mut steps = 0;
            while a.step_piece(0.3).unwrap() {
                assert!(zero.step_piece(0.3).unwrap());
                steps += 1;
                assert_eq!(a.time().to_bits(), zero.time().to_bits(), "step {steps}");
                assert_eq!(a.friction(), zero.friction());
                for (x, y) in a.state().to_array().iter().zip(zero.state().to_array()) {
                    assert_eq!(
                        x.to_bits(),
                        y.to_bits(),
                        "{input:?} step {steps} at {}",
                        a.time()
                    );
                }
            }
            assert!(!zero.step_piece(0.3).unwrap());
            assert!(steps > 100, "{steps} steps");
        }
    }
}

//! Speed of the oscillation analysis (issue 22): the linearised modes at one instant of the
//! paper's move with the damper (11 states, sliding); at every 1e-4 s of the move (3001
//! instants), with the run that reaches them and without it; and the spectrum, peaks and
//! damped-sinusoid fit of 10⁶ samples. Goals: 3000 instants ≤ 50 ms, 10⁶ samples ≤ 50 ms,
//! one core.
//!
//! `cargo bench -p hydropos-core --bench modes` builds only the core.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, Criterion};
use hydropos_core::analysis::modes;
use hydropos_core::analysis::spectrum::{self, Window};
use hydropos_core::model::Params;
use hydropos_core::run::{on_sample, Log, Runner};
use hydropos_core::scenario::builtin;
use hydropos_core::sim::SimConfig;

fn bench(c: &mut Criterion) {
    let params = Params::paper().expect("paper parameters");
    let sc = builtin("paper_damper.toml").expect("the paper's scenario");
    let mut r = Runner::for_scenario(params.clone(), &sc, SimConfig::default(), None).unwrap();
    r.advance_to(0.05, None, &mut Log::default()).unwrap();
    let (model, snap) = (r.model().clone(), r.snapshot());
    c.bench_function("modes_at_one_instant", |b| {
        b.iter(|| modes::modes_at(&model, &snap).unwrap().modes.len())
    });
    // its two parts: the Jacobian (22 right-hand sides) and the eigen-decomposition
    c.bench_function("modes_at_one_instant/jacobian", |b| {
        b.iter(|| {
            modes::linearise(&model, &snap.state, &snap.controls, snap.friction)
                .a
                .len()
        })
    });
    let lin = modes::linearise(&model, &snap.state, &snap.controls, snap.friction);
    c.bench_function("modes_at_one_instant/eigen", |b| {
        b.iter(|| modes::eigen::eigen_pairs(&lin.a, lin.dim()).unwrap().len())
    });
    let times = modes::instants(0.0, 0.3, 1e-4);
    c.bench_function("modes_every_1e-4s_of_the_paper_move_with_its_run", |b| {
        b.iter(|| {
            let mut r =
                Runner::for_scenario(params.clone(), &sc, SimConfig::default(), None).unwrap();
            modes::along(&mut r, &times).unwrap().len()
        })
    });
    // the same instants' snapshots, collected once: what the modes alone cost
    let mut snaps = Vec::new();
    let mut r =
        Runner::for_scenario(params.clone(), &sc, SimConfig::default(), Some(1e-4)).unwrap();
    r.advance_to(
        0.3,
        None,
        &mut on_sample(|s| {
            snaps.push(*s);
            Ok(())
        }),
    )
    .unwrap();
    let model = r.model().clone();
    c.bench_function("modes_at_3001_snapshots", |b| {
        b.iter(|| {
            snaps
                .iter()
                .map(|s| modes::modes_at(&model, s).unwrap().modes.len())
                .sum::<usize>()
        })
    });
    let dt = 1e-6;
    let y: Vec<f64> = (0..1_000_000)
        .map(|k| {
            let t = k as f64 * dt;
            (-60.0 * t).exp() * (std::f64::consts::TAU * 1700.0 * t).cos() + 0.1 * t
        })
        .collect();
    let mut g = c.benchmark_group("spectrum_1e6_samples");
    g.sample_size(20);
    g.bench_function("spectrum_and_peaks", |b| {
        b.iter(|| {
            let s = spectrum::amplitude_spectrum(&y, dt, Window::Hann);
            spectrum::peaks(&s, 10).len()
        })
    });
    g.bench_function("spectrum_peaks_and_fit", |b| {
        b.iter(|| spectrum::analyse(&y, dt, Window::Hann, 10).fit.modes.len())
    });
    g.finish();
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}

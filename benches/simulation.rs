//! Speed of the simulation core: the paper's 0.3 s move (both cases) as one batch run, and
//! the same move stepped live in 1/60 s frames as the window does; both batch moves also at
//! rtol 1e-6, the default before 2026-12-22, to show what the default tolerance buys.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, Criterion};
use hydropos::model::{Params, Target};
use hydropos::sim::{ControlChange, SimConfig, Simulation};

#[inline(never)]
fn paper_move(params: &Params, damper: bool, frame: Option<f64>, config: SimConfig) -> f64 {
    let mut sim =
        Simulation::at_rest(params.clone(), Target::T3, damper, config).expect("steady state");
    sim.apply(ControlChange::ReverseValves).expect("valves");
    match frame {
        None => sim.advance_to(0.3, &mut |_| {}).expect("run"),
        Some(dt) => {
            let mut k = 1;
            while sim.time() < 0.3 {
                sim.advance_to((k as f64 * dt).min(0.3), &mut |_| {})
                    .expect("run");
                k += 1;
            }
        }
    }
    sim.state().z
}

fn bench(c: &mut Criterion) {
    let params = Params::paper().expect("paper parameters");
    let d = SimConfig::default();
    let fine = SimConfig { rtol: 1e-6, ..d };
    let mut g = c.benchmark_group("paper_move_0.3s");
    g.bench_function("no_damper_batch", |b| {
        b.iter(|| paper_move(&params, false, None, d))
    });
    g.bench_function("damper_batch", |b| {
        b.iter(|| paper_move(&params, true, None, d))
    });
    g.bench_function("no_damper_batch_rtol_1e-6", |b| {
        b.iter(|| paper_move(&params, false, None, fine))
    });
    g.bench_function("damper_batch_rtol_1e-6", |b| {
        b.iter(|| paper_move(&params, true, None, fine))
    });
    g.bench_function("no_damper_live_60fps", |b| {
        b.iter(|| paper_move(&params, false, Some(1.0 / 60.0), d))
    });
    g.bench_function("damper_live_60fps", |b| {
        b.iter(|| paper_move(&params, true, Some(1.0 / 60.0), d))
    });
    g.finish();
    c.bench_function("steady_state_at_target_3", |b| {
        b.iter(|| {
            Simulation::at_rest(params.clone(), Target::T3, true, SimConfig::default())
                .expect("steady state")
                .state()
                .p1
        })
    });
}

criterion_group!(benches, bench);

/// `HYDROPOS_ONE_MOVE=damper` (or `no_damper`) runs that move once and exits, for counting
/// its instructions (`valgrind --tool=callgrind --toggle-collect='*paper_move*' BENCH_BINARY`,
/// docs/speed-notebook.md): counts repeat exactly, also on a loaded machine. `HYDROPOS_RTOL` sets the
/// tolerance of that one move (default: the program's).
fn main() {
    if let Ok(case) = std::env::var("HYDROPOS_ONE_MOVE") {
        let params = Params::paper().expect("paper parameters");
        let mut config = SimConfig::default();
        if let Ok(r) = std::env::var("HYDROPOS_RTOL") {
            config.rtol = r.parse().expect("HYDROPOS_RTOL: a number such as 1e-6");
        }
        let z = paper_move(&params, case == "damper", None, config);
        println!("{case}: z = {z:.12e} m");
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}

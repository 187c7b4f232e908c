//! Speed of the simulation core, through the run driver as every program runs it: the paper's
//! 0.3 s move (both cases) as one batch run, and the same move served live in 1/60 s frames as
//! the window does; both batch moves also without locating the switches on finer steps (what
//! that costs, issue 21) and at rtol 1e-6 (the accuracy it replaces).
//!
//! `cargo bench -p hydropos-core --bench simulation` builds only the core (no GPU, window or
//! Rerun). `HYDROPOS_ONE_MOVE=damper` (or `no_damper`) runs that move once and exits, for
//! counting its instructions with callgrind; `HYDROPOS_RTOL` sets its tolerance.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, Criterion};
use hydropos_core::model::{Params, Target};
use hydropos_core::run::{Log, Runner};
use hydropos_core::sim::{ControlChange, SimConfig, Simulation};

#[inline(never)]
fn paper_move(params: &Params, damper: bool, frame: Option<f64>, config: SimConfig) -> f64 {
    let mut sim =
        Simulation::at_rest(params.clone(), Target::T3, damper, config).expect("steady state");
    sim.apply(ControlChange::ReverseValves).expect("valves");
    let mut run = Runner::new(sim, None);
    let mut sink = Log::default();
    match frame {
        None => {
            run.advance_to(0.3, None, &mut sink).expect("run");
        }
        Some(dt) => {
            let mut k = 1;
            while run.simulation().time() < 0.3 {
                run.advance_to((k as f64 * dt).min(0.3), None, &mut sink)
                    .expect("run");
                k += 1;
            }
        }
    }
    run.simulation().state().z
}

fn bench(c: &mut Criterion) {
    let params = Params::paper().expect("paper parameters");
    let d = SimConfig::default();
    let coarse = SimConfig {
        locate_switches: false,
        ..d
    };
    let fine = SimConfig { rtol: 1e-6, ..d };
    let mut g = c.benchmark_group("paper_move_0.3s");
    for (name, damper, frame, cfg) in [
        ("no_damper_batch", false, None, d),
        ("damper_batch", true, None, d),
        ("no_damper_batch_switches_not_located", false, None, coarse),
        ("damper_batch_switches_not_located", true, None, coarse),
        ("no_damper_batch_rtol_1e-6", false, None, fine),
        ("damper_batch_rtol_1e-6", true, None, fine),
        ("no_damper_live_60fps", false, Some(1.0 / 60.0), d),
        ("damper_live_60fps", true, Some(1.0 / 60.0), d),
    ] {
        g.bench_function(name, |b| b.iter(|| paper_move(&params, damper, frame, cfg)));
    }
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

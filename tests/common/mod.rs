//! Helpers shared by the integration tests.
#![allow(dead_code)]

use hydropos::model::Params;
use hydropos::run::{on_sample, run_scenario, RunResult};
use hydropos::scenario::{builtin, Scenario};
use hydropos::sim::{SimConfig, Snapshot};

pub fn paper() -> Params {
    Params::paper().expect("the shipped parameter set loads")
}

pub fn scenario(name: &str) -> Scenario {
    builtin(name).unwrap_or_else(|| panic!("builtin scenario {name}"))
}

/// Runs a scenario and collects samples every `dt`.
pub fn run_sampled(
    params: &Params,
    sc: &Scenario,
    config: SimConfig,
    dt: f64,
) -> (RunResult, Vec<Snapshot>) {
    let mut samples = Vec::new();
    let res = run_scenario(
        params,
        sc,
        config,
        Some(dt),
        &mut on_sample(|s| {
            samples.push(*s);
            Ok(())
        }),
    )
    .map_err(|f| f.error)
    .expect("run succeeds");
    (res, samples)
}

/// Reads a reference CSV `t,z,v_z,p1,p2`.
pub fn reference(name: &str) -> Vec<[f64; 5]> {
    let path = format!("{}/tests/reference/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("reference file");
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3], v[4]]
        })
        .collect()
}

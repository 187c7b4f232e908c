//! hydropos: the bond-graph model of a hydraulic positional cylinder (the paper "Modelling of
//! the dynamics of a hydraulic positional cylinder"), its stiff simulation, the paper's quality
//! factors, and the tools built on them.
//!
//! This crate is the command line ([`cli`]) on top of the workspace's layers, and re-exports
//! each layer under one name so that the integration tests and benches read
//! `hydropos::model`, `hydropos::render`, … (ARCHITECTURE.md draws the crates):
//! - `hydropos-core`: the model, solver, run driver, scenarios, analysis, studies (no GPU,
//!   window or Rerun);
//! - `hydropos-palette`: every colour; `hydropos-scene`: the cutaway as geometry;
//! - `hydropos-figures`: PNG figures; `hydropos-render`: wgpu; `hydropos-record`: Rerun;
//! - `hydropos-app`: the window.

pub use hydropos_core::{
    analysis, bondgraph, interrupt, limits, measured, model, outputs, run, scenario, signals, sim,
    solver, study, units,
};
pub use hydropos_figures::plot;
pub use hydropos_figures::study as study_figure;
pub use hydropos_palette as palette;
pub use {
    hydropos_app as app, hydropos_record as record, hydropos_render as render,
    hydropos_scene as scene,
};

pub mod cli;

//! hydropos-core: the bond-graph model of a hydraulic positional cylinder (the paper "Modelling
//! of the dynamics of a hydraulic positional cylinder"), its stiff simulation, the paper's
//! quality factors, scenarios, measured data and studies — everything that computes, with no
//! GPU, window, plotting or Rerun in its dependency tree.
//!
//! Data flows one way: controls → the run driver [`run`] (advancing [`sim`]: the model in
//! [`model`], integrated by [`solver`]) → samples ([`sim::Snapshot`]), events and moves →
//! the sinks ([`run::sink::Sink`]), which live in the crates above this one: plots, renderer,
//! recorder, CSV, frames, reports.

pub mod analysis;
pub mod bondgraph;
pub mod export;
pub mod interrupt;
pub mod limits;
pub mod measured;
pub mod model;
pub mod outputs;
pub mod run;
pub mod scenario;
pub mod signals;
pub mod sim;
pub mod solver;
pub mod study;
pub mod text;
pub mod units;

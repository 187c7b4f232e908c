//! hydropos: the bond-graph model of a hydraulic positional cylinder (the paper "Modelling of
//! the dynamics of a hydraulic positional cylinder"), its
//! stiff simulation, the paper's quality factors, and the tools built on them.
//!
//! Data flows one way: controls → the run driver [`run`] (advancing [`sim`]: the model in
//! [`model`], integrated by [`solver`]) → samples ([`sim::Snapshot`]), events and moves →
//! the sinks: plots, recorder, CSV, frames, reports.

// Units are written in brackets after a quantity ([m], [Pa]); they are not links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod analysis;
pub mod app;
pub mod bondgraph;
pub mod cli;
pub mod interrupt;
pub mod measured;
pub mod model;
pub mod outputs;
pub mod palette;
pub mod plot;
pub mod record;
pub mod render;
pub mod run;
pub mod scenario;
pub mod scene;
pub mod signals;
pub mod sim;
pub mod solver;
pub mod study;
pub mod units;

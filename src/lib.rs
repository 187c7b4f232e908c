//! hydropos: the bond-graph model of a hydraulic positional cylinder (Kosucki et al.), its
//! stiff simulation, the paper's quality factors, and the tools built on them.
//!
//! Data flows one way: controls → [`sim`] (the model in [`model`], integrated by [`solver`])
//! → a [`sim::Snapshot`] of the state → the plots, the report and the recorders.

pub mod analysis;
pub mod cli;
pub mod model;
pub mod plot;
pub mod record;
pub mod scenario;
pub mod scene;
pub mod sim;
pub mod solver;

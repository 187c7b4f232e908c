//! hydropos: the bond-graph model of a hydraulic positional cylinder (the paper "Modelling of
//! the dynamics of a hydraulic positional cylinder"), its
//! stiff simulation, the paper's quality factors, and the tools built on them.
//!
//! Data flows one way: controls → [`sim`] (the model in [`model`], integrated by [`solver`])
//! → a [`sim::Snapshot`] of the state → the plots, the report and the recorders.

// Units are written in brackets after a quantity ([m], [Pa]); they are not links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod analysis;
pub mod app;
pub mod cli;
pub mod model;
pub mod palette;
pub mod plot;
pub mod record;
pub mod render;
pub mod scenario;
pub mod scene;
pub mod signals;
pub mod sim;
pub mod solver;
pub mod units;

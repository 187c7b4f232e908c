//! The bond-graph model of the hydraulic positional cylinder (paper eqs. 2.1–2.9, 3.1–3.5),
//! completed as in `shared/model/SPEC.md`.
//!
//! A pure library: no GPU, window, plotting or recording dependency. Everything is SI inside.
//! Quantities are named after the paper's symbols: `p1`, `p2` chamber pressures, `p_l1`, `p_l2`
//! conduit pressures, `Q_l1`, `Q_l2` conduit flows, `z`, `v_z` piston position and velocity,
//! `y`, `v_y` damper spool position and velocity, `p_a` accumulator pressure.
//!
//! - [`params`]: the parameter set, its units, sources and validation;
//! - [`geometry`]: piston land, sleeve slots and travel holes, targets and valve groups;
//! - [`hydraulics`]: throttles, conduits, orifices and chambers (eqs. 2.1–2.7);
//! - [`piston`]: the piston with viscous and stick/slip Coulomb friction (eqs. 2.8–2.9);
//! - [`damper`]: spool valve, bypass, check-valve bridge and accumulator (eqs. 3.1–3.5);
//! - [`excitation`]: an optional sine on one input (the simulated sine sweep);
//! - [`system`]: the assembled right-hand side for the solver;
//! - [`steady`]: the hydraulic steady state with the piston held;
//! - [`balance`]: volume and power bookkeeping of the bond graph.

pub mod balance;
pub mod controls;
pub mod damper;
pub mod excitation;
pub mod geometry;
pub mod hydraulics;
pub mod params;
pub mod piston;
pub mod state;
pub mod steady;
pub mod system;

pub use controls::Controls;
pub use geometry::{Group, Target};
pub use params::Params;
pub use piston::Friction;
pub use state::State;
pub use system::{CylinderModel, Flows};

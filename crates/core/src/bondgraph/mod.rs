//! The bond graph of the paper's Figs. 5 and 8 as data: its elements (with their parameters
//! and equations), junctions and bonds, each bond's effort and flow computed from the model's
//! state through the model's own functions, a layout in the unit box, a drawing (a display
//! list in display units) and an SVG writer.
//!
//! A pure library like the model: no GPU, window, plotting or recording dependency. The
//! layout and the display list are kept apart from the SVG writer so that a window panel can
//! draw the same picture with its own painter.
//!
//! - [`graph`]: the description and [`BondGraph::evaluate`];
//! - [`layout`]: where each node sits (unit box) and how each bond is routed;
//! - [`draw`]: the display list of one evaluated graph (colours, widths, half-arrows, causal
//!   strokes, labels in MPa, L/min, N, m/s);
//! - [`svg`]: the display list as an SVG document;
//! - [`params`]: the values and units of an element's parameters (hover texts).

pub mod draw;
pub mod graph;
pub mod layout;
pub mod params;
pub mod svg;

pub use graph::{
    Bond, BondGraph, BondGraphError, BondValue, BondValues, Domain, Element, ElementKind, End,
    Junction, JunctionKind, Node,
};
pub use layout::Layout;

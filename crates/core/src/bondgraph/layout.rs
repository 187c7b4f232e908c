//! Where each node of the bond graph sits and how each bond is routed, in the unit box.
//!
//! Laid out like the paper's Fig. 8, left to right: the supply, the throttles, the conduits,
//! the chambers (side 1 on the upper row, side 2 on the lower), the piston between them, the
//! slots and holes with the valves to tank on the right, and the damper below. Positions are
//! written in design pixels of a 1920-wide canvas (easy to read and edit) and kept as
//! fractions of the canvas, so a painter of any size (the SVG writer, a window panel) scales
//! them; `aspect` says the shape the positions were designed for.

use super::graph::{BondGraph, Node};

/// Width of the design canvas [design px].
pub const DESIGN_WIDTH: f32 = 1920.0;

/// Which side of a bond (or of an element's label) its value labels go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Above,
    Below,
    Left,
    Right,
}

/// Where a bond's two value labels (effort over flow) go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LabelPlace {
    /// Beside the bond at fraction `t` of its path (0 at from, 1 at to).
    Along { t: f32, side: Side },
    /// Beside the label of the bond's one-port element, on that side: the values then read
    /// as the element's own, and the space between the junctions stays clear.
    AtElement(Side),
}

/// How a bond is drawn: its path between the two nodes and where its labels go.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Bends between the two nodes, in the unit box.
    pub via: Vec<[f32; 2]>,
    pub label: LabelPlace,
}

/// Node positions and bond routes in the unit box (x right, y down, both 0..1).
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Width / height of the canvas the layout was designed for.
    pub aspect: f32,
    /// Position of each node, by the graph's element and junction order.
    pub elements: Vec<[f32; 2]>,
    pub junctions: Vec<[f32; 2]>,
    /// One route per bond, in the graph's bond order.
    pub routes: Vec<Route>,
    /// The damper's panel (min, max corners in the unit box), when the damper is drawn.
    pub damper_panel: Option<[[f32; 2]; 2]>,
}

/// Design positions [design px] of every node that can appear.
#[rustfmt::skip]
const POSITIONS: &[(&str, f32, f32)] = &[
    // supply and throttles
    ("Se_p0", 75.0, 470.0), ("0_p0", 175.0, 470.0),
    ("1_R1", 260.0, 300.0), ("R_1", 260.0, 200.0),
    ("1_R2", 260.0, 640.0), ("R_2", 260.0, 740.0),
    // conduits
    ("0_l1", 395.0, 300.0), ("C_l1", 395.0, 200.0),
    ("0_l2", 395.0, 640.0), ("C_l2", 395.0, 740.0),
    ("1_l1", 567.0, 300.0), ("I_l1", 510.0, 200.0), ("R_l1", 625.0, 200.0),
    ("1_l2", 567.0, 640.0), ("I_l2", 510.0, 740.0), ("R_l2", 625.0, 740.0),
    // chambers and piston
    ("0_p1", 750.0, 300.0), ("C_1", 750.0, 200.0),
    ("0_p2", 750.0, 640.0), ("C_2", 750.0, 740.0),
    ("1_A", 750.0, 470.0), ("TF_A", 900.0, 470.0),
    ("1_vz", 1030.0, 470.0), ("I_m", 1030.0, 380.0), ("R_v", 1030.0, 560.0), ("SE_c", 1150.0, 470.0),
    // slots and holes, drain channels, valves, tank
    ("1_R11", 1250.0, 225.0), ("R_11", 1250.0, 150.0),
    ("1_R21", 1250.0, 715.0), ("R_21", 1250.0, 790.0),
    ("0_gI", 1250.0, 470.0),
    ("1_R12", 1710.0, 250.0), ("R_12", 1710.0, 160.0),
    ("1_R22", 1710.0, 690.0), ("R_22", 1710.0, 780.0),
    ("0_gII", 1710.0, 470.0),
    ("1_VI", 1365.0, 470.0), ("V_I", 1365.0, 385.0),
    ("0_pz", 1480.0, 470.0), ("Se_pz", 1480.0, 385.0),
    ("1_VII", 1595.0, 470.0), ("V_II", 1595.0, 385.0),
    // damper: bypass between the chambers
    ("1_ty", 640.0, 470.0), ("R_ty", 530.0, 470.0),
    // damper: damping passage and spool displacement into the accumulator
    ("1_td", 880.0, 895.0), ("R_td", 770.0, 895.0),
    ("1_sp", 1030.0, 895.0),
    ("0_pa", 960.0, 990.0), ("C_a", 830.0, 990.0),
    ("1_Ra", 960.0, 1080.0), ("R_a", 1090.0, 1080.0), ("Se_pza", 830.0, 1080.0),
    // damper: the bridge and the spool
    ("MTF_b", 1200.0, 895.0), ("TF_At", 1390.0, 895.0),
    ("1_vy", 1540.0, 895.0), ("R_th", 1540.0, 815.0), ("R_tv", 1690.0, 850.0), ("C_s", 1720.0, 935.0),
    ("C_stop", 1690.0, 1020.0), ("I_t", 1540.0, 1000.0), ("R_stop", 1400.0, 1010.0),
];

/// Label places that differ from the default (beside the element for a one-port's bond,
/// else the middle of the bond, below a left-right bond and right of an up-down one).
#[rustfmt::skip]
const LABELS: &[(&str, LabelPlace)] = &[
    ("Se_p0-0_p0", LabelPlace::AtElement(Side::Above)),
    ("0_p0-1_R1", LabelPlace::Along { t: 0.55, side: Side::Left }),
    ("0_p0-1_R2", LabelPlace::Along { t: 0.45, side: Side::Left }),
    ("1_R2-0_l2", LabelPlace::Along { t: 0.5, side: Side::Above }),
    ("0_l2-1_l2", LabelPlace::Along { t: 0.5, side: Side::Above }),
    ("1_l2-0_p2", LabelPlace::Along { t: 0.5, side: Side::Above }),
    ("0_p1-1_R11", LabelPlace::Along { t: 0.5, side: Side::Above }),
    ("0_p1-1_R12", LabelPlace::Along { t: 0.88, side: Side::Below }),
    ("0_p2-1_R21", LabelPlace::Along { t: 0.5, side: Side::Below }),
    ("0_p2-1_R22", LabelPlace::Along { t: 0.88, side: Side::Above }),
    ("1_R11-0_gI", LabelPlace::Along { t: 0.6, side: Side::Left }),
    ("1_R21-0_gI", LabelPlace::Along { t: 0.5, side: Side::Left }),
    ("1_R11-R_11", LabelPlace::AtElement(Side::Right)),
    ("1_R12-R_12", LabelPlace::AtElement(Side::Right)),
    ("1_R21-R_21", LabelPlace::AtElement(Side::Right)),
    ("1_R22-R_22", LabelPlace::AtElement(Side::Right)),
    ("1_l1-I_l1", LabelPlace::AtElement(Side::Above)),
    ("1_l1-R_l1", LabelPlace::AtElement(Side::Above)),
    ("1_l2-I_l2", LabelPlace::AtElement(Side::Below)),
    ("1_l2-R_l2", LabelPlace::AtElement(Side::Below)),
    ("1_A-TF_A", LabelPlace::Along { t: 0.6, side: Side::Above }),
    ("TF_A-1_vz", LabelPlace::Along { t: 0.5, side: Side::Above }),
    ("1_vz-I_m", LabelPlace::Along { t: 0.5, side: Side::Right }),
    ("1_vz-R_v", LabelPlace::Along { t: 0.5, side: Side::Left }),
    ("1_vz-SE_c", LabelPlace::AtElement(Side::Below)),
    ("0_p1-1_A", LabelPlace::Along { t: 0.5, side: Side::Right }),
    ("1_A-0_p2", LabelPlace::Along { t: 0.5, side: Side::Right }),
    ("0_p2-1_ty", LabelPlace::Along { t: 0.5, side: Side::Left }),
    ("1_ty-0_p1", LabelPlace::Along { t: 0.5, side: Side::Left }),
    ("1_ty-R_ty", LabelPlace::AtElement(Side::Below)),
    ("0_gI-1_VI", LabelPlace::Along { t: 0.5, side: Side::Below }),
    ("1_VI-0_pz", LabelPlace::Along { t: 0.5, side: Side::Below }),
    ("1_VII-0_pz", LabelPlace::Along { t: 0.5, side: Side::Below }),
    ("0_gII-1_VII", LabelPlace::Along { t: 0.5, side: Side::Below }),
    ("0_p2-1_td", LabelPlace::Along { t: 0.78, side: Side::Left }),
    ("0_p2-1_sp", LabelPlace::Along { t: 0.5, side: Side::Right }),
    ("1_td-0_pa", LabelPlace::Along { t: 0.5, side: Side::Left }),
    ("1_sp-0_pa", LabelPlace::Along { t: 0.5, side: Side::Right }),
    ("1_sp-MTF_b", LabelPlace::Along { t: 0.62, side: Side::Above }),
    ("MTF_b-TF_At", LabelPlace::Along { t: 0.5, side: Side::Above }),
    ("TF_At-1_vy", LabelPlace::Along { t: 0.5, side: Side::Above }),
    ("0_pa-1_Ra", LabelPlace::Along { t: 0.5, side: Side::Right }),
    ("1_vy-R_th", LabelPlace::AtElement(Side::Right)),
];

fn design_position(id: &str) -> Option<[f32; 2]> {
    POSITIONS
        .iter()
        .find(|(n, _, _)| *n == id)
        .map(|&(_, x, y)| [x, y])
}

impl Layout {
    /// The layout of `graph`; without the damper the canvas ends below side 2's elements.
    pub fn new(graph: &BondGraph) -> Self {
        let height = if graph.damper { 1130.0 } else { 835.0 };
        let unit = |p: [f32; 2]| [p[0] / DESIGN_WIDTH, p[1] / height];
        // A node the table does not know goes to the canvas centre (a test keeps the table
        // complete).
        let at = |id: &str| design_position(id).unwrap_or([DESIGN_WIDTH / 2.0, height / 2.0]);
        let elements = graph.elements.iter().map(|e| unit(at(e.id))).collect();
        let junctions = graph.junctions.iter().map(|j| unit(at(j.id))).collect();
        let routes = graph
            .bonds
            .iter()
            .map(|b| {
                let (from, to) = (at(b.from), at(b.to));
                let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
                // a one-port element at one end: its values go beside it, away from the
                // junction
                let one_port = |id: &str| {
                    graph
                        .elements
                        .iter()
                        .any(|e| e.id == id && e.kind.ports() == 1)
                };
                let away = |dx: f32, dy: f32| {
                    if dy.abs() >= dx.abs() {
                        if dy < 0.0 {
                            Side::Above
                        } else {
                            Side::Below
                        }
                    } else if dx < 0.0 {
                        Side::Left
                    } else {
                        Side::Right
                    }
                };
                let default = if one_port(b.to) {
                    LabelPlace::AtElement(away(dx, dy))
                } else if one_port(b.from) {
                    LabelPlace::AtElement(away(-dx, -dy))
                } else if dy.abs() > dx.abs() {
                    LabelPlace::Along {
                        t: 0.5,
                        side: Side::Right,
                    }
                } else {
                    LabelPlace::Along {
                        t: 0.5,
                        side: Side::Below,
                    }
                };
                let label = LABELS
                    .iter()
                    .find(|(id, _)| *id == b.id)
                    .map_or(default, |&(_, l)| l);
                Route {
                    via: Vec::new(),
                    label,
                }
            })
            .collect();
        Self {
            aspect: DESIGN_WIDTH / height,
            elements,
            junctions,
            routes,
            damper_panel: graph
                .damper
                .then(|| [unit([620.0, 835.0]), unit([1900.0, 1122.0])]),
        }
    }

    /// The position of a node in the unit box.
    pub fn position(&self, node: Node) -> [f32; 2] {
        match node {
            Node::Element(i) => self.elements.get(i).copied(),
            Node::Junction(i) => self.junctions.get(i).copied(),
        }
        .unwrap_or([0.5, 0.5])
    }

    /// The nodes of `graph` that have no designed position (none, a test checks).
    pub fn missing(graph: &BondGraph) -> Vec<&'static str> {
        graph
            .elements
            .iter()
            .map(|e| e.id)
            .chain(graph.junctions.iter().map(|j| j.id))
            .filter(|id| design_position(id).is_none())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_node_has_a_place_and_no_two_share_one() {
        for damper in [false, true] {
            let g = BondGraph::new(damper);
            assert_eq!(Layout::missing(&g), Vec::<&str>::new());
            let l = Layout::new(&g);
            let all: Vec<[f32; 2]> = l.elements.iter().chain(&l.junctions).copied().collect();
            for (i, a) in all.iter().enumerate() {
                assert!((0.0..=1.0).contains(&a[0]) && (0.0..=1.0).contains(&a[1]));
                for b in &all[i + 1..] {
                    assert!(
                        (a[0] - b[0]).abs() + (a[1] - b[1]).abs() > 0.02,
                        "{a:?} {b:?}"
                    );
                }
            }
            for id in LABELS.iter().map(|l| l.0) {
                if !damper && g.bond_index(id).is_none() {
                    continue;
                }
                assert!(
                    BondGraph::new(true).bond_index(id).is_some(),
                    "label for unknown bond {id}"
                );
            }
        }
    }
}

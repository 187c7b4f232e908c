//! What the pointer over the bond graph shows: an element's name, its equation with the
//! paper's number, its parameters with their values and units and its bonds' values; a
//! bond's effort, flow and power (and the equation of the element at its end); a junction's
//! law and its balance.

use eframe::egui::{self, RichText};

use hydropos_core::bondgraph::draw::{fmt_bond, fmt_power, Tag};
use hydropos_core::bondgraph::params::element_params;
use hydropos_core::bondgraph::{BondGraph, BondValues, JunctionKind, Node};
use hydropos_core::model::Params;

/// One bond's values as a line: `e = 13.820 MPa, f = 98.5 L/min, P = 2.27 kW`.
pub fn bond_values_line(graph: &BondGraph, values: &BondValues, b: usize) -> Option<String> {
    let (bond, v) = (graph.bonds.get(b)?, values.bonds.get(b)?);
    let (e, f) = fmt_bond(bond.domain, v.effort, v.flow);
    Some(format!("e = {e}, f = {f}, P = {}", fmt_power(v.power())))
}

fn element_ui(ui: &mut egui::Ui, graph: &BondGraph, values: &BondValues, p: &Params, i: usize) {
    let Some(e) = graph.elements.get(i) else {
        return;
    };
    let kind = values.kinds.get(i).copied().unwrap_or(e.kind);
    ui.label(
        RichText::new(format!("{} : {}  ({})", kind.as_str(), e.label, e.id))
            .strong()
            .size(15.0),
    );
    ui.label(e.name);
    ui.label(RichText::new(e.equation).monospace());
    let params = element_params(p, e);
    if params.is_empty() {
        ui.weak("no parameters (a control)");
    } else {
        egui::Grid::new(("bg params", i)).show(ui, |ui| {
            for (name, v) in params {
                ui.label(RichText::new(name).monospace());
                ui.label(v);
                ui.end_row();
            }
        });
    }
    for b in graph.element_bonds(i) {
        if let (Some(bond), Some(line)) = (graph.bonds.get(b), bond_values_line(graph, values, b)) {
            ui.label(format!("bond {} → {}: {line}", bond.from, bond.to));
        }
    }
}

fn bond_ui(ui: &mut egui::Ui, graph: &BondGraph, values: &BondValues, p: &Params, b: usize) {
    let (Some(bond), Some(v)) = (graph.bonds.get(b), values.bonds.get(b)) else {
        return;
    };
    ui.label(
        RichText::new(format!("bond {} → {}", bond.from, bond.to))
            .strong()
            .size(15.0),
    );
    let (e, f) = fmt_bond(bond.domain, v.effort, v.flow);
    let (eu, fu) = bond.domain.units();
    egui::Grid::new(("bg bond", b)).show(ui, |ui| {
        ui.label("effort e");
        ui.label(RichText::new(format!("{e}   ({:.6e} {eu})", v.effort)).monospace());
        ui.end_row();
        ui.label("flow f");
        ui.label(RichText::new(format!("{f}   ({:.6e} {fu})", v.flow)).monospace());
        ui.end_row();
        ui.label("power P = e·f");
        ui.label(RichText::new(fmt_power(v.power())).monospace());
        ui.end_row();
    });
    let dir = if v.power() >= 0.0 {
        format!("the power goes {} → {}", bond.from, bond.to)
    } else {
        format!(
            "the power goes {} → {} (against the bond)",
            bond.to, bond.from
        )
    };
    let stroke = match v.stroke {
        hydropos_core::bondgraph::End::From => bond.from,
        hydropos_core::bondgraph::End::To => bond.to,
    };
    ui.label(format!(
        "{dir}; {stroke} receives the effort (causal stroke)"
    ));
    // the element at an end: what law sets these values
    for id in [bond.to, bond.from] {
        if let Some(Node::Element(i)) = graph.node(id) {
            ui.separator();
            element_ui(ui, graph, values, p, i);
            break;
        }
    }
    ui.separator();
    ui.weak("click: plot e, f and P over the history (a probe)");
}

fn junction_ui(ui: &mut egui::Ui, graph: &BondGraph, values: &BondValues, j: usize) {
    let Some(jn) = graph.junctions.get(j) else {
        return;
    };
    ui.label(
        RichText::new(format!("{}-junction {}", jn.kind.as_str(), jn.id))
            .strong()
            .size(15.0),
    );
    ui.label(jn.name);
    let (law, sum) = match jn.kind {
        JunctionKind::Zero => ("common effort; the flows in sum to the flows out", true),
        JunctionKind::One => ("common flow; the efforts in sum to the efforts out", false),
    };
    ui.label(law);
    let mut balance = 0.0;
    for &b in &jn.bonds {
        let (Some(bond), Some(v)) = (graph.bonds.get(b), values.bonds.get(b)) else {
            continue;
        };
        let x = if sum { v.flow } else { v.effort };
        balance += if bond.to == jn.id { x } else { -x };
        if let Some(line) = bond_values_line(graph, values, b) {
            ui.label(format!("{} → {}: {line}", bond.from, bond.to));
        }
    }
    let unit = jn
        .bonds
        .first()
        .and_then(|&b| graph.bonds.get(b))
        .map_or(("", ""), |b| b.domain.units());
    ui.weak(format!(
        "in − out = {balance:.3e} {}",
        if sum { unit.1 } else { unit.0 }
    ));
}

/// The hover text of `tag`.
pub fn tooltip_ui(
    ui: &mut egui::Ui,
    graph: &BondGraph,
    values: &BondValues,
    params: &Params,
    tag: Tag,
) {
    ui.set_max_width(560.0);
    match tag {
        Tag::Element(i) => {
            element_ui(ui, graph, values, params, i);
            ui.separator();
            ui.weak("click: plot its bond's e, f and P over the history (a probe)");
        }
        Tag::Bond(b) => bond_ui(ui, graph, values, params, b),
        Tag::Junction(j) => junction_ui(ui, graph, values, j),
        Tag::Decoration => {}
    }
}

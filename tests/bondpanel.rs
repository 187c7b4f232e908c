//! The bond-graph panel in the window (egui_kittest, no display): B opens it with every
//! element labelled; the values it draws at a paused instant (the present or the cursor) are
//! those of `hydropos bondgraph --json --at T`; hovering shows an element's equation and
//! parameters; clicking a bond adds probe panes whose values are the bond's, exact over the
//! whole history (recorded live or re-served from the checkpoints alike).
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{run, stderr};

use eframe::egui;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;

use hydropos::app::core::HISTORY_DT;
use hydropos::app::probes::{self, ProbePane, Quantity};
use hydropos::app::ui::{fmt_value, Pane, MIN_BOND_TEXT};
use hydropos::app::{AppCore, Command, HydroUi};
use hydropos::bondgraph::draw::{fmt_bond, Tag};
use hydropos::bondgraph::BondGraph;
use hydropos::model::geometry::Target;
use hydropos::model::{CylinderModel, Params};
use hydropos::run::{on_sample, run_scenario};
use hydropos::sim::{ControlChange, SimConfig};

fn harness_of(core: AppCore) -> Harness<'static, HydroUi> {
    Harness::builder()
        .with_size([1280.0, 800.0])
        .with_step_dt(1.0 / 60.0)
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), HydroUi::new(core))
}

/// The window with a shipped scenario played to `t` and paused there (as `--at t`).
fn paused_at(file: &str, t: f64) -> Harness<'static, HydroUi> {
    let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    core.start_at(&hydropos::scenario::builtin(file).unwrap(), t)
        .unwrap();
    harness_of(core)
}

fn settle(h: &mut Harness<'static, HydroUi>) {
    h.run_steps(3);
}

fn open_panel(h: &mut Harness<'static, HydroUi>) {
    settle(h);
    h.key_press(egui::Key::B);
    settle(h);
    assert!(h.state().bondgraph.open, "B opens the panel");
}

fn click_at(h: &mut Harness<'static, HydroUi>, pos: egui::Pos2) {
    h.hover_at(pos);
    h.run_steps(2);
    h.drag_at(pos);
    h.step();
    h.drop_at(pos);
    h.run_steps(3);
}

/// Where the panel painted last drew bond `id`'s midpoint.
fn bond_point(h: &Harness<'static, HydroUi>, id: &str) -> egui::Pos2 {
    let painted = h
        .state()
        .bondgraph
        .last
        .as_ref()
        .expect("the panel painted");
    painted.bond_point(id).expect("a bond of the graph")
}

/// `hydropos bondgraph --json` of a shipped scenario at `t`.
fn json_at(file: &str, t: f64) -> serde_json::Value {
    let o = run(&[
        "bondgraph",
        "--scenario",
        &format!("assets/scenarios/{file}"),
        "--at",
        &format!("{t}"),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The element label as painted: "MR : R11" (the subscript's underscore is not drawn).
fn painted_label(kind: &str, label: &str) -> String {
    format!("{kind} : {}", label.replace('_', ""))
}

#[test]
fn b_opens_the_panel_with_every_element_labelled_and_the_damper_only_when_connected() {
    let mut h = paused_at("paper_damper.toml", 0.03);
    open_panel(&mut h);
    let p = h.state().bondgraph.last.clone().expect("the panel painted");
    assert!(p.damper);
    let g = BondGraph::new(true);
    for (i, e) in g.elements.iter().enumerate() {
        let kind = p.values.kinds[i].as_str();
        let t = p
            .texts
            .iter()
            .find(|t| t.tag == Tag::Element(i))
            .unwrap_or_else(|| panic!("{} has no label", e.id));
        assert_eq!(t.text, painted_label(kind, e.label), "{}", e.id);
        assert!(
            p.canvas.contains_rect(t.rect),
            "{} is outside the panel",
            e.id
        );
    }
    // every bond's effort and flow with units, readable
    for (b, bond) in g.bonds.iter().enumerate() {
        let v = p.values.bonds[b];
        let (e, f) = fmt_bond(bond.domain, v.effort, v.flow);
        assert_eq!(bond_texts(&p, b), [e.as_str(), f.as_str()], "{}", bond.id);
    }
    // readable: no value or label drawn smaller than the floor
    for t in p.texts.iter().filter(|t| t.tag != Tag::Decoration) {
        assert!(t.rect.height() >= MIN_BOND_TEXT, "{t:?} is too small");
    }
    // the toolbar button closes it
    h.get_by_label("Bond graph").click();
    settle(&mut h);
    assert!(!h.state().bondgraph.open);

    // without the damper: Fig. 5, none of the damper's elements
    let mut h = paused_at("paper_no_damper.toml", 0.03);
    open_panel(&mut h);
    let p = h.state().bondgraph.last.clone().unwrap();
    assert!(!p.damper);
    let full = BondGraph::new(true);
    let base = BondGraph::new(false);
    for e in &full.elements {
        let drawn = p.element_rect(e.id).is_some();
        let in_base = base.elements.iter().any(|b| b.id == e.id);
        assert_eq!(drawn, in_base, "{}", e.id);
    }
}

/// The panel's values against the command's JSON: every bond's effort and flow.
/// The texts the panel painted along bond `b` (its effort and its flow).
fn bond_texts(p: &hydropos::app::ui::Painted, b: usize) -> Vec<&str> {
    p.texts
        .iter()
        .filter(|t| t.tag == Tag::Bond(b))
        .map(|t| t.text.as_str())
        .collect()
}

fn assert_values_match(h: &Harness<'static, HydroUi>, json: &serde_json::Value) {
    let p = h
        .state()
        .bondgraph
        .last
        .as_ref()
        .expect("the panel painted");
    let g = p.graph();
    assert!((p.values.t - json["t"].as_f64().unwrap()).abs() < 1e-12);
    let bonds = json["bonds"].as_array().unwrap();
    assert_eq!(bonds.len(), g.bonds.len());
    for jb in bonds {
        let id = jb["id"].as_str().unwrap();
        let b = g.bond_index(id).unwrap();
        let v = p.values.bonds[b];
        for (got, want, what) in [
            (v.effort, jb["effort"].as_f64().unwrap(), "effort"),
            (v.flow, jb["flow"].as_f64().unwrap(), "flow"),
        ] {
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1e-12),
                "{id} {what}: panel {got}, command {want}"
            );
        }
        // and the text painted is that value's
        let (e, f) = fmt_bond(
            g.bonds[b].domain,
            jb["effort"].as_f64().unwrap(),
            jb["flow"].as_f64().unwrap(),
        );
        assert_eq!(bond_texts(p, b), [e.as_str(), f.as_str()], "{id}");
    }
}

#[test]
fn the_values_drawn_are_the_bondgraph_commands_at_the_present_and_at_the_cursor() {
    let mut h = paused_at("paper_damper.toml", 0.05);
    open_panel(&mut h);
    assert!(h.state().core.playback.cursor.is_none());
    assert_values_match(&h, &json_at("paper_damper.toml", 0.05));
    // the cursor on a sample in the past: the panel follows it, exactly
    h.state_mut().core.push(Command::SetCursor(0.0213));
    settle(&mut h);
    let t = h.state().core.shown_time();
    assert!(h.state().core.playback.cursor.is_some() && (t - 0.0213).abs() < HISTORY_DT);
    assert_values_match(&h, &json_at("paper_damper.toml", t));
    // the damper's part is there and says so in the title
    assert!(h.state().bondgraph.last.as_ref().unwrap().damper);
}

#[test]
fn hovering_an_element_or_a_bond_shows_its_equation_parameters_and_values() {
    let mut h = paused_at("paper_damper.toml", 0.03);
    open_panel(&mut h);
    let p = h.state().bondgraph.last.clone().unwrap();
    let g = p.graph();
    let c1 = g.elements.iter().find(|e| e.id == "C_1").unwrap();
    h.hover_at(p.element_rect("C_1").unwrap().center());
    // a tooltip shows once the pointer has rested a moment
    h.run_steps(45);
    assert_eq!(
        h.state().bondgraph.last.as_ref().unwrap().hovered,
        Some(Tag::Element(
            g.elements.iter().position(|e| e.id == "C_1").unwrap()
        ))
    );
    assert!(
        h.query_by_label(c1.equation).is_some(),
        "the equation (2.7) is shown"
    );
    assert!(c1.equation.contains("eq. 2.7"));
    // its parameters with values and units
    let e_c = hydropos::bondgraph::params::param_value(&Params::paper().unwrap(), "E_c").unwrap();
    assert!(e_c.ends_with(" Pa"), "{e_c}");
    assert!(h.query_by_label(&e_c).is_some(), "E_c = {e_c} is shown");
    // a bond: its effort, flow and power, and the law of the element at its end
    let b = g.bond_index("1_l1-R_l1").unwrap();
    let v = p.values.bonds[b];
    let (e, _) = fmt_bond(g.bonds[b].domain, v.effort, v.flow);
    h.hover_at(p.bond_point("1_l1-R_l1").unwrap());
    // a tooltip shows once the pointer has rested a moment
    h.run_steps(45);
    assert_eq!(
        h.state().bondgraph.last.as_ref().unwrap().hovered,
        Some(Tag::Bond(b))
    );
    assert!(
        h.query_all_by_label_contains(&e).next().is_some(),
        "effort {e}"
    );
    assert!(h.query_by_label("power P = e·f").is_some());
    assert!(
        h.query_all_by_label_contains("eq. 2.6").next().is_some(),
        "R_l's law"
    );
}

/// Every history sample's effort and flow of `bond`, from an independent batch run of the
/// scenario sampled on the history's grid.
fn batch_values(file: &str, bond: &str, until: f64) -> Vec<(f64, f64, f64)> {
    let params = Params::paper().unwrap();
    let sc = hydropos::scenario::builtin(file).unwrap();
    let model = CylinderModel::new(params.clone());
    let mut out = Vec::new();
    run_scenario(
        &params,
        &sc,
        SimConfig::default(),
        Some(HISTORY_DT),
        &mut on_sample(|s| {
            if s.t <= until + 1e-12 {
                let g = probes::graph(s.controls.damper);
                let v = g.evaluate(&model, s).unwrap();
                let bv = v.bonds[g.bond_index(bond).unwrap()];
                out.push((s.t, bv.effort, bv.flow));
            }
            Ok(())
        }),
    )
    .unwrap();
    out
}

#[test]
fn clicking_a_bond_adds_probe_panes_with_the_bonds_exact_values() {
    let file = "paper_damper.toml";
    let mut h = paused_at(file, 0.06);
    open_panel(&mut h);
    let id = "1_A-TF_A";
    let at = bond_point(&h, id);
    click_at(&mut h, at);
    let b = probes::full_graph().bond_index(id).unwrap() as u8;
    let panes: Vec<Pane> = Quantity::ALL
        .iter()
        .map(|&q| Pane::Probe(ProbePane { bond: b, q }))
        .collect();
    let shown: Vec<Pane> = h.state().pane_rects().into_iter().map(|(p, _)| p).collect();
    for p in &panes {
        assert!(shown.contains(p), "{p:?} is not shown: {shown:?}");
    }
    assert!(h.query_by_label("probe 1_A → TF_A:").is_some());
    // at the present (the last sample): the bond's values now, in the panes' units
    let core = &h.state().core;
    let i = core.run.history.len() - 1;
    let snap = core.snapshot();
    // (the last sample's time is the grid's, a rounding away from the present's 0.06 s)
    assert!((core.run.history.t[i] - snap.t).abs() < 1e-12);
    let v = probes::graph(true)
        .evaluate(core.run.runner.model(), &snap)
        .unwrap()
        .bonds[b as usize];
    let want = [v.effort * 1e-6, v.flow * 6e4, v.effort * v.flow];
    for (p, w) in panes.iter().zip(want) {
        let Pane::Probe(pp) = *p else { unreachable!() };
        let got = core.run.probes.value(pp, i).unwrap();
        assert!(
            (got - w).abs() <= 1e-9 * w.abs().max(1e-9),
            "{p:?}: {got} vs {w}"
        );
    }
    // over the whole past, exact: the batch run's values at every sample
    let batch = batch_values(file, id, snap.t);
    assert_eq!(batch.len(), core.run.history.len());
    let pe = ProbePane {
        bond: b,
        q: Quantity::Effort,
    };
    let pf = ProbePane {
        bond: b,
        q: Quantity::Flow,
    };
    for (k, (t, e, f)) in batch.iter().enumerate() {
        assert_eq!(core.run.history.t[k], *t);
        let (ge, gf) = (
            core.run.probes.value(pe, k).unwrap(),
            core.run.probes.value(pf, k).unwrap(),
        );
        assert!(
            (ge - e * 1e-6).abs() <= 1e-9 * (e * 1e-6).abs().max(1e-9),
            "t = {t}: e {ge} vs {e}"
        );
        assert!(
            (gf - f * 6e4).abs() <= 1e-9 * (f * 6e4).abs().max(1e-9),
            "t = {t}: f {gf} vs {f}"
        );
    }
    // the cursor in the past: the panel draws the cursor's state, the probe's sample there
    h.state_mut().core.push(Command::SetCursor(0.0305));
    settle(&mut h);
    let core = &h.state().core;
    let tc = core.shown_time();
    let kc = core.run.history.nearest(tc).unwrap();
    assert_eq!(core.run.history.t[kc], tc);
    let c = h.state().bondgraph.last.as_ref().unwrap();
    assert_eq!(c.values.t, tc);
    let at_cursor = c.values.bonds[b as usize].effort;
    assert_eq!(
        core.run.probes.value(pe, kc).unwrap(),
        ProbePane::unit(pe).from_si(at_cursor)
    );
    // the probe pane's readout under the pointer is the bond's value at that sample (the
    // panel closed: it lies over the plots)
    h.key_press(egui::Key::B);
    settle(&mut h);
    let pane = Pane::Probe(pe);
    let rect = common::window::pane_rect(&h, pane);
    let (x0, x1) = h.state().plots.shown;
    let x = rect.left() + ((tc - x0) / (x1 - x0)) as f32 * rect.width();
    h.hover_at(egui::pos2(x, rect.center().y));
    settle(&mut h);
    let hover = h.state().plots.hover.expect("over the probe pane");
    assert_eq!(hover.pane, pane);
    let core = &h.state().core;
    let k = core.run.history.nearest(hover.t).unwrap();
    // (the values shown are the probe's, which equal the batch run's: checked above)
    let label = format!(
        "e · 1_A → TF_A = {} MPa",
        fmt_value(core.run.probes.value(pe, k).unwrap())
    );
    assert!(h.query_by_label(&label).is_some(), "no readout `{label}`");
    let pp = ProbePane {
        bond: b,
        q: Quantity::Power,
    };
    let label = format!(
        "P · 1_A → TF_A = {} W",
        fmt_value(core.run.probes.value(pp, k).unwrap())
    );
    assert!(h.query_by_label(&label).is_some(), "no readout `{label}`");

    // ✕ removes the probe and its panes
    h.get_by_label("✕").click();
    settle(&mut h);
    assert!(h.state().core.run.probes.is_empty());
    let shown: Vec<Pane> = h.state().pane_rects().into_iter().map(|(p, _)| p).collect();
    assert!(
        shown.iter().all(|p| !matches!(p, Pane::Probe(_))),
        "{shown:?}"
    );
}

#[test]
fn a_probe_recorded_live_equals_one_reconstructed_from_the_checkpoints() {
    // a free session with operator actions (each a checkpoint) and the damper switched on
    let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    core.playback.budget = std::time::Duration::from_secs(10);
    let id = "1_vz-SE_c";
    core.add_probe(id);
    let b = probes::full_graph().bond_index(id).unwrap() as u8;
    let damper_bond = "1_td-R_td";
    core.run_to(0.01);
    core.push(Command::Control(ControlChange::ReverseValves));
    core.frame(0.0);
    core.run_to(0.12);
    core.push(Command::Control(ControlChange::Damper(true)));
    core.frame(0.0);
    core.add_probe(damper_bond);
    core.run_to(0.25);
    core.push(Command::Control(ControlChange::ReverseValves));
    core.frame(0.0);
    core.run_to(0.4);
    // three operator actions and the timed ones: the rebuild crosses several checkpoints
    assert!(
        core.run.timeline.len() >= 8,
        "{} checkpoints",
        core.run.timeline.len()
    );
    let live: Vec<f64> = core
        .run
        .probes
        .get(b)
        .unwrap()
        .values(Quantity::Power)
        .to_vec();
    assert_eq!(live.len(), core.run.history.len());
    // the same bond probed now: re-served from the checkpoints
    core.remove_probe(id);
    core.add_probe(id);
    let rebuilt = core
        .run
        .probes
        .get(b)
        .unwrap()
        .values(Quantity::Power)
        .to_vec();
    assert_eq!(rebuilt.len(), live.len());
    for (k, (a, r)) in live.iter().zip(&rebuilt).enumerate() {
        assert!(a.is_finite(), "sample {k} has no value");
        assert_eq!(
            a.to_bits(),
            r.to_bits(),
            "sample {k} (t = {}): {a} vs {r}",
            core.run.history.t[k]
        );
    }
    // the damper's bond has values only while the damper is connected
    let bd = probes::full_graph().bond_index(damper_bond).unwrap() as u8;
    let d = core.run.probes.get(bd).unwrap().values(Quantity::Flow);
    let k_on = core.run.history.t.iter().position(|&t| t > 0.125).unwrap();
    assert!(d[..100].iter().all(|v| v.is_nan()));
    assert!(d[k_on..].iter().all(|v| v.is_finite()));
    // continue from an instant in the past: the probes are cut back with the history
    core.push(Command::SetCursor(0.2));
    core.push(Command::ContinueFromHere);
    core.frame(0.0);
    let n = core.run.history.len();
    assert_eq!(
        core.run
            .probes
            .get(b)
            .unwrap()
            .values(Quantity::Power)
            .len(),
        n
    );
    core.run_to(0.3);
    let after: Vec<f64> = core
        .run
        .probes
        .get(b)
        .unwrap()
        .values(Quantity::Power)
        .to_vec();
    core.remove_probe(id);
    core.add_probe(id);
    let again = core.run.probes.get(b).unwrap().values(Quantity::Power);
    assert_eq!(after.len(), again.len());
    assert!(after
        .iter()
        .zip(again)
        .all(|(a, r)| a.to_bits() == r.to_bits()));
    // at most a few probes
    for id in ["0_p1-1_R11", "0_p2-1_R21", "0_l1-1_l1"] {
        core.add_probe(id);
    }
    assert_eq!(core.run.probes.probes.len(), probes::MAX_PROBES);
    assert!(core
        .notice
        .as_ref()
        .unwrap()
        .text
        .contains("at most 3 probes"));
}

/// The window with kittest's wgpu renderer and the 3D view's resources installed (as in
/// tests/ui.rs), the paper's damper move played to `t` and paused there.
fn harness_with_3d_at(file: &str, t: f64, size: [f32; 2]) -> Harness<'static, HydroUi> {
    let mut core = AppCore::new(Params::paper().unwrap(), Target::T3, false).unwrap();
    core.start_at(&hydropos::scenario::builtin(file).unwrap(), t)
        .unwrap();
    common::window::harness_3d(HydroUi::new(core), size)
}

#[test]
fn snapshot_of_the_window_with_the_bond_graph_mid_move() {
    let mut h = harness_with_3d_at("paper_damper.toml", 0.03, [1280.0, 800.0]);
    open_panel(&mut h);
    // a probe, so the picture shows one in the plots too
    let at = bond_point(&h, "1_A-TF_A");
    click_at(&mut h, at);
    h.run_steps(3);
    h.snapshot_options(
        "hydropos_window_bondgraph",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(500),
    );
}

#[test]
fn snapshot_of_the_window_at_1920_with_the_bond_graph() {
    let mut h = harness_with_3d_at("paper_damper.toml", 0.03, [1920.0, 1080.0]);
    open_panel(&mut h);
    h.snapshot_options(
        "hydropos_window_bondgraph_1920",
        &egui_kittest::SnapshotOptions::new().max_failed_pixels(500),
    );
}

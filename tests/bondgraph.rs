//! The bond graph: at states along the paper's moves (with and without the damper) every
//! junction balances and every storage bond carries the model's own derivative; the
//! causality is consistent; `hydropos bondgraph` writes JSON, SVG and PNG and refuses bad
//! input without touching existing files.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{root, run, stderr};

use std::path::Path;
use std::process::Output;

use hydropos::bondgraph::{BondGraph, BondValues, ElementKind, End, JunctionKind, Node};
use hydropos::model::state::{ix, N_FULL};
use hydropos::model::{CylinderModel, Friction, Params};
use hydropos::run::{on_sample, run_scenario};
use hydropos::scenario::Scenario;
use hydropos::sim::{SimConfig, Snapshot};

/// Snapshots every 2 ms along a shipped scenario.
fn snapshots(file: &str) -> (CylinderModel, Vec<Snapshot>) {
    let params = Params::paper().unwrap();
    let sc = Scenario::load(&root().join("assets/scenarios").join(file)).unwrap();
    let mut snaps = Vec::new();
    run_scenario(
        &params,
        &sc,
        SimConfig::default(),
        Some(2e-3),
        &mut on_sample(|s| {
            snaps.push(*s);
            Ok(())
        }),
    )
    .unwrap();
    (CylinderModel::new(params), snaps)
}

/// Sum into a junction minus sum out of it, of efforts (1) or flows (0), and the largest
/// magnitude of that quantity and of the other one among its bonds.
fn junction_sums(g: &BondGraph, v: &BondValues, j: usize) -> (f64, f64, f64) {
    let jn = &g.junctions[j];
    let (mut sum, mut big, mut other) = (0.0, 0.0f64, 0.0f64);
    for &k in &jn.bonds {
        let b = &g.bonds[k];
        let bv = v.bonds[k];
        let (q, o) = match jn.kind {
            JunctionKind::Zero => (bv.flow, bv.effort),
            JunctionKind::One => (bv.effort, bv.flow),
        };
        sum += if b.to == jn.id { q } else { -q };
        big = big.max(q.abs());
        other = other.max(o.abs());
    }
    (sum, big, other)
}

fn value_of(g: &BondGraph, v: &BondValues, element: &str) -> (f64, f64) {
    let k = g
        .element_bond(element)
        .unwrap_or_else(|| panic!("no bond at {element}"));
    (v.bonds[k].effort, v.bonds[k].flow)
}

/// Checks one state; returns whether it had a closed valve passing a cross-leak.
fn check_state(model: &CylinderModel, g: &BondGraph, s: &Snapshot) -> bool {
    let v = g.evaluate(model, s).unwrap();
    let p_max = v.max_power();
    assert!(p_max > 1.0, "t = {}: no power anywhere ({p_max} W)", s.t);
    let tol = 1e-9 * p_max;
    for (j, jn) in g.junctions.iter().enumerate() {
        // the common variable is common
        let common: Vec<f64> = jn
            .bonds
            .iter()
            .map(|&k| match jn.kind {
                JunctionKind::Zero => v.bonds[k].effort,
                JunctionKind::One => v.bonds[k].flow,
            })
            .collect();
        let scale = common.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for c in &common {
            assert!(
                (c - common[0]).abs() <= 1e-12 * scale,
                "t = {}: {} has unequal common values {common:?}",
                s.t,
                jn.id
            );
        }
        // the other variable sums to zero, to 1e-9 of the largest bond power
        let (sum, big, other) = junction_sums(g, &v, j);
        assert!(
            sum.abs() * other <= tol,
            "t = {}: {} does not balance: residual {sum:e} x {other:e} > {tol:e} W",
            s.t,
            jn.id
        );
        assert!(
            sum.abs() <= 1e-9 * big.max(1e-300),
            "t = {}: {} residual {sum:e} against {big:e}",
            s.t,
            jn.id
        );
    }

    // storage bonds carry the model's derivatives
    let mut dx = [0.0; N_FULL];
    let dim = CylinderModel::dim(s.controls.damper);
    let f = model.derivatives(&s.state, &s.controls, s.friction, &mut dx[..dim]);
    let p = &model.params;
    let close = |what: &str, got: f64, want: f64, scale: f64| {
        assert!(
            (got - want).abs() <= 1e-9 * scale.max(want.abs()).max(1e-300),
            "t = {}: {what} = {got:e}, the model's derivative gives {want:e}",
            s.t
        );
    };
    let flow_scale = |el: &str| {
        let k = g.element_bond(el).unwrap();
        let Node::Junction(j) = g.node(g.bonds[k].from).unwrap() else {
            panic!()
        };
        junction_sums(g, &v, j).1
    };
    close(
        "flow into C_l1",
        value_of(g, &v, "C_l1").1,
        p.C_l * dx[ix::P_L1],
        flow_scale("C_l1"),
    );
    close(
        "flow into C_l2",
        value_of(g, &v, "C_l2").1,
        p.C_l * dx[ix::P_L2],
        flow_scale("C_l2"),
    );
    close(
        "flow into C_1",
        value_of(g, &v, "C_1").1,
        f.C1 * dx[ix::P1],
        flow_scale("C_1"),
    );
    close(
        "flow into C_2",
        value_of(g, &v, "C_2").1,
        f.C2 * dx[ix::P2],
        flow_scale("C_2"),
    );
    let eff_scale = |el: &str| {
        let k = g.element_bond(el).unwrap();
        let Node::Junction(j) = g.node(g.bonds[k].from).unwrap() else {
            panic!()
        };
        let jn = &g.junctions[j];
        jn.bonds
            .iter()
            .map(|&k| v.bonds[k].effort.abs())
            .fold(0.0, f64::max)
    };
    close(
        "effort on I_l1",
        value_of(g, &v, "I_l1").0,
        p.I_l * dx[ix::Q_L1],
        eff_scale("I_l1"),
    );
    close(
        "effort on I_l2",
        value_of(g, &v, "I_l2").0,
        p.I_l * dx[ix::Q_L2],
        eff_scale("I_l2"),
    );
    close(
        "effort on I_m",
        value_of(g, &v, "I_m").0,
        p.m * dx[ix::V_Z],
        eff_scale("I_m"),
    );
    // the piston's flow is what the model integrates z with
    close("flow of I_m", value_of(g, &v, "I_m").1, dx[ix::Z], 1e-12);
    if s.controls.damper {
        close(
            "flow into C_a",
            value_of(g, &v, "C_a").1,
            p.C_a * dx[ix::P_A],
            flow_scale("C_a"),
        );
        close(
            "effort on I_t",
            value_of(g, &v, "I_t").0,
            p.m_t * dx[ix::V_Y],
            eff_scale("I_t"),
        );
        close("flow of C_s", value_of(g, &v, "C_s").1, dx[ix::Y], 1e-12);
        // the bridge: Q_sp = sgn(p2 - p_a)·A_t·v_y, and A_t transforms exactly
        let (e_in, f_in) = v.bonds[g.bond_index("1_sp-MTF_b").unwrap()].effort_flow();
        let (e_mid, f_mid) = v.bonds[g.bond_index("MTF_b-TF_At").unwrap()].effort_flow();
        let (e_out, f_out) = v.bonds[g.bond_index("TF_At-1_vy").unwrap()].effort_flow();
        close("bridge flow", f_in, f.damper.sgn * f_mid, f_mid.abs());
        close("A_t force", e_out, p.A_t * e_mid, e_out.abs());
        close("A_t flow", f_mid, p.A_t * f_out, f_mid.abs());
        assert!(
            e_mid >= 0.0 && (e_mid - e_in.abs()).abs() <= 1e4,
            "|p2 - p_a| smoothed over p_sg"
        );
    }
    // the piston's transformer
    let (e_h, f_h) = v.bonds[g.bond_index("1_A-TF_A").unwrap()].effort_flow();
    let (e_m, f_m) = v.bonds[g.bond_index("TF_A-1_vz").unwrap()].effort_flow();
    close("A force", e_m, p.A * e_h, e_m.abs());
    close("A flow", f_h, p.A * f_m, f_h.abs());

    // friction: an effort source while sliding, a flow source holding v_z = 0 when stuck
    let fr = g.elements.iter().position(|e| e.id == "SE_c").unwrap();
    let (e_fr, f_fr) = value_of(g, &v, "SE_c");
    match s.friction {
        Friction::Stuck => {
            assert_eq!(v.kinds[fr], ElementKind::Sf);
            assert_eq!(f_fr, 0.0);
            assert!(
                e_fr.abs() <= p.F_c * (1.0 + 1e-6),
                "holding force {e_fr} N > F_c"
            );
            close(
                "holding force",
                e_fr,
                p.A * (s.state.p1 - s.state.p2),
                e_fr.abs(),
            );
        }
        sliding => {
            assert_eq!(v.kinds[fr], ElementKind::Se);
            assert_eq!(e_fr, p.F_c * sliding.sign());
            assert!(e_fr * f_fr >= -1e-6, "sliding friction dissipates");
        }
    }
    check_causality(g, &v, s.t);

    let closed_leak = |valve_open: bool, bond: &str| {
        !valve_open && v.bonds[g.bond_index(bond).unwrap()].flow.abs() > 0.0
    };
    closed_leak(s.controls.valve_1, "1_R21-0_gI") || closed_leak(s.controls.valve_2, "1_R22-0_gII")
}

trait EffortFlow {
    fn effort_flow(&self) -> (f64, f64);
}
impl EffortFlow for hydropos::bondgraph::BondValue {
    fn effort_flow(&self) -> (f64, f64) {
        (self.effort, self.flow)
    }
}

/// One bond sets the effort of each 0-junction and one the flow of each 1-junction; sources
/// and storage have the causality the model integrates with (the stuck piston's mass aside).
fn check_causality(g: &BondGraph, v: &BondValues, t: f64) {
    for jn in &g.junctions {
        let stroke_here = jn
            .bonds
            .iter()
            .filter(|&&k| {
                let b = &g.bonds[k];
                let end = if b.to == jn.id { End::To } else { End::From };
                v.bonds[k].stroke == end
            })
            .count();
        let n = jn.bonds.len();
        match jn.kind {
            JunctionKind::Zero => assert_eq!(
                stroke_here, 1,
                "t = {t}: {} has {stroke_here} effort inputs",
                jn.id
            ),
            JunctionKind::One => assert_eq!(
                stroke_here,
                n - 1,
                "t = {t}: {} has {} flow inputs",
                jn.id,
                n - stroke_here
            ),
        }
    }
    for (i, e) in g.elements.iter().enumerate() {
        let bonds = g.element_bonds(i);
        let at_element = |k: usize| {
            let b = &g.bonds[k];
            let end = if b.to == e.id { End::To } else { End::From };
            v.bonds[k].stroke == end
        };
        let kind = v.kinds[i];
        match kind {
            ElementKind::Se => assert!(!at_element(bonds[0]), "{}: a source of effort", e.id),
            ElementKind::Sf => assert!(at_element(bonds[0]), "{}: a source of flow", e.id),
            ElementKind::C => assert!(!at_element(bonds[0]), "{}: integral causality", e.id),
            ElementKind::I if !(e.id == "I_m" && v.friction == Friction::Stuck) => {
                assert!(at_element(bonds[0]), "{}: integral causality", e.id)
            }
            ElementKind::TF | ElementKind::MTF => {
                let n = bonds.iter().filter(|&&k| at_element(k)).count();
                assert_eq!(n, 1, "{}: one port takes effort, the other gives it", e.id);
            }
            _ => {}
        }
    }
}

#[test]
fn junctions_balance_and_storage_matches_the_model_along_the_paper_moves() {
    for (file, damper) in [("paper_no_damper.toml", false), ("paper_damper.toml", true)] {
        let (model, snaps) = snapshots(file);
        let g = BondGraph::new(damper);
        let (mut stuck, mut sliding, mut leaks) = (0, 0, 0);
        for s in &snaps {
            if check_state(&model, &g, s) {
                leaks += 1;
            }
            if s.friction == Friction::Stuck {
                stuck += 1;
            } else {
                sliding += 1;
            }
        }
        assert!(snaps.len() > 100, "{file}: {} states", snaps.len());
        // the run ends stuck after sliding most of the way; valve II's closed group passes a
        // cross-leak while the piston leaves target 3
        assert!(
            stuck >= 10 && sliding >= 10,
            "{file}: {stuck} stuck, {sliding} sliding"
        );
        assert!(
            leaks >= 1,
            "{file}: no state with a closed valve's cross-leak"
        );
    }
}

#[test]
fn a_graph_without_the_damper_refuses_a_state_with_it() {
    let (model, snaps) = snapshots("paper_damper.toml");
    let e = BondGraph::new(false)
        .evaluate(&model, &snaps[3])
        .unwrap_err();
    assert!(e.to_string().contains("without the damper"), "{e}");
}

// ---- the command ----

fn json_of(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("JSON")
}

#[test]
fn json_lists_elements_junctions_and_bonds_in_si() {
    let j = json_of(&[
        "bondgraph",
        "--scenario",
        "assets/scenarios/paper_damper.toml",
        "--at",
        "0.02",
        "--json",
    ]);
    assert_eq!(j["t"], 0.02);
    let els = j["elements"].as_array().unwrap();
    let jns = j["junctions"].as_array().unwrap();
    let bonds = j["bonds"].as_array().unwrap();
    let mut nodes = std::collections::HashSet::new();
    for e in els {
        let kind = e["kind"].as_str().unwrap();
        assert!(
            ["Se", "Sf", "R", "MR", "C", "I", "TF", "MTF"].contains(&kind),
            "{e}"
        );
        assert!(e["label"].is_string() && e["params"].is_array(), "{e}");
        nodes.insert(e["id"].as_str().unwrap().to_string());
    }
    for id in [
        "Se_p0", "R_1", "C_l1", "I_l1", "R_l1", "C_1", "TF_A", "I_m", "R_v", "SE_c", "R_11",
        "R_12", "R_21", "R_22", "Se_pz", "R_ty", "R_td", "TF_At", "I_t", "C_s", "R_tv", "R_th",
        "C_a", "R_a", "MTF_b",
    ] {
        assert!(nodes.contains(id), "no element {id}");
    }
    let th = els.iter().find(|e| e["id"] == "R_th").unwrap();
    assert!(th["params"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p == "theta_jet"));
    let bond_ids: std::collections::HashSet<String> = bonds
        .iter()
        .map(|b| b["id"].as_str().unwrap().to_string())
        .collect();
    for jn in jns {
        assert!(["0", "1"].contains(&jn["kind"].as_str().unwrap()));
        nodes.insert(jn["id"].as_str().unwrap().to_string());
        for b in jn["bonds"].as_array().unwrap() {
            assert!(bond_ids.contains(b.as_str().unwrap()), "{b}");
        }
    }
    for b in bonds {
        assert!(nodes.contains(b["from"].as_str().unwrap()), "{b}");
        assert!(nodes.contains(b["to"].as_str().unwrap()), "{b}");
        let (eu, fu) = (
            b["effort_unit"].as_str().unwrap(),
            b["flow_unit"].as_str().unwrap(),
        );
        assert!(matches!((eu, fu), ("Pa", "m^3/s") | ("N", "m/s")), "{b}");
        assert!(
            b["effort"].as_f64().unwrap().is_finite() && b["flow"].as_f64().unwrap().is_finite()
        );
    }
    // SI: the supply bond carries p0 = 15 MPa in Pa
    let supply = bonds.iter().find(|b| b["from"] == "Se_p0").unwrap();
    assert_eq!(supply["effort"], 15e6);
    // mid-move the piston slides towards chamber 1: power flows from the transformer into it
    let piston = bonds.iter().find(|b| b["id"] == "TF_A-1_vz").unwrap();
    assert!(piston["flow"].as_f64().unwrap() < -0.05, "{piston}");
    assert!(piston["effort"].as_f64().unwrap() * piston["flow"].as_f64().unwrap() > 0.0);
}

#[test]
fn json_at_the_end_shows_the_stuck_piston_and_damper_override() {
    let j = json_of(&[
        "bondgraph",
        "--scenario",
        "assets/scenarios/paper_no_damper.toml",
        "--damper",
        "on",
        "--json",
    ]);
    assert!((j["t"].as_f64().unwrap() - 0.3).abs() < 1e-12);
    assert_eq!(j["friction"], "stuck");
    let els = j["elements"].as_array().unwrap();
    let fr = els.iter().find(|e| e["id"] == "SE_c").unwrap();
    assert_eq!(fr["kind"], "Sf");
    assert!(
        els.iter().any(|e| e["id"] == "C_a"),
        "--damper on adds the damper"
    );
}

fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

#[test]
fn svg_parses_and_names_every_element() {
    let dir = tempdir();
    let out = dir.path().join("g.svg");
    let o = run(&[
        "bondgraph",
        "--scenario",
        "assets/scenarios/paper_damper.toml",
        "--at",
        "0.03",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed SVG");
    let g = BondGraph::new(true);
    for e in &g.elements {
        let node = doc
            .descendants()
            .find(|n| n.attribute("id") == Some(e.id))
            .unwrap_or_else(|| panic!("no group for {}", e.id));
        assert_eq!(node.attribute("class"), Some("element"));
        let shown: String = node
            .descendants()
            .filter(|n| n.is_text() && n.parent().is_some_and(|p| p.tag_name().name() != "title"))
            .map(|n| n.text().unwrap_or(""))
            .collect();
        let label = e.label.replace('_', "");
        assert!(
            shown.contains(&label),
            "{}: shows {shown:?}, not {label:?}",
            e.id
        );
        let title = node
            .children()
            .find(|n| n.tag_name().name() == "title")
            .unwrap();
        assert!(
            title.text().unwrap().contains(e.equation),
            "{}: hover text",
            e.id
        );
    }
    for b in &g.bonds {
        assert!(
            doc.descendants()
                .any(|n| n.attribute("id") == Some(b.id.as_str())),
            "{}",
            b.id
        );
    }
    assert!(text.contains("MPa") && text.contains("L/min") && text.contains("m/s"));
}

#[test]
fn png_has_the_requested_size_and_shows_the_graph() {
    let dir = tempdir();
    let out = dir.path().join("g.png");
    let o = run(&[
        "bondgraph",
        "--scenario",
        "assets/scenarios/paper_no_damper.toml",
        "--at",
        "0.03",
        "--size",
        "1000x600",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (1000, 600));
    let dark = img
        .pixels()
        .filter(|p| p[0] < 100 && p[1] < 100 && p[2] < 100)
        .count();
    let red = img
        .pixels()
        .filter(|p| p[0] > 170 && p[1] < 90 && p[2] < 90)
        .count();
    let n = (1000 * 600) as f64;
    assert!(
        dark as f64 > 0.005 * n,
        "hardly any text or lines: {dark} dark pixels"
    );
    assert!(red > 200, "no high-power bond drawn in red: {red} pixels");
    assert!((dark as f64) < 0.3 * n, "mostly dark: {dark}");
}

fn fails_with(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "message lacks {n:?}: {err}");
    }
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn bad_input_is_refused_and_existing_files_are_kept() {
    let dir = tempdir();
    let out = dir.path().join("keep.svg");
    std::fs::write(&out, "old picture").unwrap();
    let sc = "assets/scenarios/paper_no_damper.toml";
    let o = run(&[
        "bondgraph",
        "--scenario",
        sc,
        "--at",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    fails_with(&o, &["--at 0.5", "[0, 0.3]"]);
    let o = run(&["bondgraph", "--scenario", sc, "--at", "-1", "--json"]);
    fails_with(&o, &["--at -1"]);
    let o = run(&[
        "bondgraph",
        "--scenario",
        sc,
        "--out",
        dir.path().join("g.pdf").to_str().unwrap(),
    ]);
    fails_with(&o, &["g.pdf", ".svg or .png"]);
    let o = run(&[
        "bondgraph",
        "--scenario",
        sc,
        "--out",
        dir.path().join("no/g.svg").to_str().unwrap(),
    ]);
    fails_with(&o, &["does not exist"]);
    let o = run(&["bondgraph", "--scenario", sc, "--out", "/proc/g.svg"]);
    fails_with(
        &o,
        &["/proc/g.svg", "cannot write --out", "writable folder"],
    );
    let o = run(&["bondgraph", "--scenario", sc]);
    fails_with(&o, &["--out", "--json"]);
    let o = run(&["bondgraph", "--scenario", sc, "--size", "0x5", "--json"]);
    fails_with(&o, &["--size"]);
    let o = run(&["bondgraph", "--scenario", sc, "--set", "F_c=-1", "--json"]);
    fails_with(&o, &["F_c"]);
    // a scenario that happens to end in .svg is never written over
    let sneaky = dir.path().join("s.svg");
    let text = std::fs::read_to_string(root().join(sc)).unwrap();
    std::fs::write(&sneaky, &text).unwrap();
    let o = run(&[
        "bondgraph",
        "--scenario",
        sneaky.to_str().unwrap(),
        "--out",
        sneaky.to_str().unwrap(),
    ]);
    fails_with(&o, &["is the --scenario file"]);
    assert_eq!(std::fs::read_to_string(&sneaky).unwrap(), text);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old picture");
    assert_eq!(
        files_in(dir.path()),
        vec!["keep.svg".to_string(), "s.svg".to_string()]
    );
    // and a good run replaces the old picture, leaving nothing else behind
    let o = run(&[
        "bondgraph",
        "--scenario",
        sc,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("<svg"));
    assert_eq!(
        files_in(dir.path()),
        vec!["keep.svg".to_string(), "s.svg".to_string()]
    );
}

#[test]
fn the_docs_table_lists_every_element() {
    let section = std::fs::read_to_string(root().join("docs/bondgraph.md")).unwrap();
    for e in &BondGraph::new(true).elements {
        assert!(
            section.contains(&format!("`{}`", e.id)),
            "docs/bondgraph.md lacks {}",
            e.id
        );
    }
    assert!(root().join("docs/bondgraph_damper.png").is_file());
}

/// `--at T` shows the state after the events at T (issue 23): in `two_moves.toml` the valves
/// reverse at 0.3 s, so valve I's bond carries flow just before and none at 0.3 s.
#[test]
fn at_a_time_of_events_the_values_are_those_after_them() {
    let flow_through_valve_1 = |t: &str| {
        let v = json_of(&[
            "bondgraph",
            "--scenario",
            "assets/scenarios/two_moves.toml",
            "--at",
            t,
            "--json",
        ]);
        v["bonds"]
            .as_array()
            .unwrap()
            .iter()
            .find(|b| b["to"] == "V_I")
            .and_then(|b| b["flow"].as_f64())
            .unwrap_or_else(|| panic!("no bond into V_I at {t}: {v}"))
    };
    assert!(flow_through_valve_1("0.2999") > 1e-5, "valve I open before");
    assert_eq!(flow_through_valve_1("0.3"), 0.0, "valve I closed at 0.3 s");
}

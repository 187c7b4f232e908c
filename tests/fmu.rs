//! The FMU (issue 24): its variables are the project's tables, `hydropos fmu` guards its
//! output, and FMPy — a client nobody here wrote — validates and simulates it
//! (tests/python/test_fmu.py: the paper's moves and input events equal `simulate`, a refused
//! parameter is an FMI error with the CLI's message).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use hydropos::model::controls::{ControlKind, CONTROL_SPECS};
use hydropos::model::params::PARAM_SPECS;
use hydropos::model::Params;
use hydropos::signals::SIGNALS;

fn description() -> String {
    hydropos_fmu::description::model_description(&Params::paper().unwrap())
}

/// The variable of a name in modelDescription.xml: (element, attributes).
fn variable<'a>(doc: &'a roxmltree::Document<'a>, name: &str) -> roxmltree::Node<'a, 'a> {
    let vars = doc
        .root_element()
        .children()
        .find(|n| n.has_tag_name("ModelVariables"))
        .unwrap();
    let found: Vec<_> = vars
        .children()
        .filter(|n| n.is_element() && n.attribute("name") == Some(name))
        .collect();
    assert_eq!(found.len(), 1, "one variable named {name}");
    found[0]
}

#[test]
fn every_parameter_signal_and_control_is_a_variable_with_its_unit_description_and_start() {
    let xml = description();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let paper = Params::paper().unwrap();
    for spec in PARAM_SPECS {
        let v = variable(&doc, spec.name);
        assert_eq!(v.tag_name().name(), "Float64", "{}", spec.name);
        assert_eq!(v.attribute("causality"), Some("parameter"));
        assert_eq!(v.attribute("variability"), Some("fixed"));
        let unit = (spec.unit != "-").then_some(spec.unit);
        assert_eq!(v.attribute("unit"), unit, "{}", spec.name);
        assert_eq!(v.attribute("description"), Some(spec.what), "{}", spec.name);
        let start: f64 = v.attribute("start").unwrap().parse().unwrap();
        assert_eq!(start, paper.scalar(spec.name).unwrap(), "{}", spec.name);
    }
    for (k, pos) in [
        ("1", paper.positions.p1),
        ("2", paper.positions.p2),
        ("3", paper.positions.p3),
        ("4", paper.positions.p4),
    ] {
        let v = variable(&doc, &format!("positions.{k}"));
        assert_eq!(v.attribute("start").unwrap().parse::<f64>().unwrap(), pos);
    }
    for name in [
        "throttle_law",
        "holes_both_sides",
        "variable_C",
        "start_position",
    ] {
        assert_eq!(
            variable(&doc, name).attribute("causality"),
            Some("parameter")
        );
    }
    assert_eq!(
        variable(&doc, "start_position").attribute("start"),
        Some("3")
    );
    for c in &CONTROL_SPECS {
        let v = variable(&doc, c.name);
        let (tag, unit) = match c.kind {
            ControlKind::Switch => ("Boolean", None),
            ControlKind::AngleDeg => ("Float64", Some("deg")),
        };
        assert_eq!(v.tag_name().name(), tag, "{}", c.name);
        assert_eq!(v.attribute("causality"), Some("input"));
        assert_eq!(v.attribute("unit"), unit);
        assert_eq!(v.attribute("description"), Some(c.what));
    }
    // the piston held at target 3 by valve II, the sleeve at 0 deg
    assert_eq!(variable(&doc, "valve_1").attribute("start"), Some("false"));
    assert_eq!(variable(&doc, "valve_2").attribute("start"), Some("true"));
    let outputs: Vec<u32> = doc
        .descendants()
        .filter(|n| n.has_tag_name("Output"))
        .map(|n| n.attribute("valueReference").unwrap().parse().unwrap())
        .collect();
    for s in &SIGNALS {
        let v = variable(&doc, s.name);
        assert_eq!(v.attribute("causality"), Some("output"), "{}", s.name);
        assert_eq!(v.attribute("unit"), Some(s.si.symbol), "{}", s.name);
        assert!(v.attribute("description").unwrap().contains(s.what));
        let vr: u32 = v.attribute("valueReference").unwrap().parse().unwrap();
        assert!(outputs.contains(&vr), "{} in ModelStructure", s.name);
    }
    // the outputs by name, and the friction state
    for name in [
        "z", "v_z", "p1", "p2", "p_l1", "p_l2", "Q_l1", "Q_l2", "y", "v_y", "p_a", "friction",
    ] {
        assert_eq!(variable(&doc, name).attribute("causality"), Some("output"));
    }
    // value references are unique and every unit used is defined
    let mut vrs: Vec<&str> = doc
        .descendants()
        .filter(|n| n.parent().is_some_and(|p| p.has_tag_name("ModelVariables")) && n.is_element())
        .map(|n| n.attribute("valueReference").unwrap())
        .collect();
    let n = vrs.len();
    vrs.sort();
    vrs.dedup();
    assert_eq!(vrs.len(), n, "unique value references");
    let defined: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("Unit"))
        .map(|n| n.attribute("name").unwrap())
        .collect();
    for v in doc.descendants().filter_map(|n| n.attribute("unit")) {
        assert!(defined.contains(&v), "unit {v} defined");
    }
}

#[test]
fn the_fmu_command_writes_an_archive_and_guards_its_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.fmu");
    let (code, err) = common::hydropos(&["fmu", "--out", out.to_str().unwrap(), "--set", "F_c=50"]);
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..4], b"PK\x03\x04");
    // an --out that is not an .fmu, one that is the parameter file, a bad parameter: refused
    // before anything is written
    let zip = dir.path().join("c.zip");
    let (code, err) = common::hydropos(&["fmu", "--out", zip.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(err.contains("--out") && err.contains(".fmu"), "{err}");
    assert!(!zip.exists());
    let params = dir.path().join("p.fmu");
    std::fs::write(&params, hydropos::model::params::PAPER_TOML).unwrap();
    let (code, err) = common::hydropos(&[
        "fmu",
        "--out",
        params.to_str().unwrap(),
        "--params",
        params.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("--out") && err.contains("--params"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&params).unwrap(),
        hydropos::model::params::PAPER_TOML
    );
    let bad = dir.path().join("bad.fmu");
    let (code, err) = common::hydropos(&["fmu", "--out", bad.to_str().unwrap(), "--set", "F_c=-5"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("--set F_c=-5") && err.contains("`F_c` = -5 N is not allowed"),
        "{err}"
    );
    assert!(!bad.exists());
}

#[test]
#[ignore = "needs FMPy and pytest (scripts/test installs them into a venv)"]
fn fmpy_validates_the_fmu_and_its_runs_equal_simulate() {
    let py = common::python_with(&["fmpy", "pytest", "numpy"]);
    common::pytest(&py, "test_fmu.py", &[]);
}

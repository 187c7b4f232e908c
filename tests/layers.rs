//! The workspace's layers, as ARCHITECTURE.md draws them: each crate depends only on the
//! crates below it, and the core's dependency tree holds no GPU, window, plotting or Rerun
//! crate. Read from the manifests and Cargo.lock (no cargo call, so no lock to wait for).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Each workspace crate and the workspace crates it may depend on (ARCHITECTURE.md's table).
const LAYERS: &[(&str, &[&str])] = &[
    ("hydropos-palette", &[]),
    ("hydropos-core", &["hydropos-palette"]),
    ("hydropos-scene", &["hydropos-core", "hydropos-palette"]),
    (
        "hydropos-figures",
        &["hydropos-core", "hydropos-scene", "hydropos-palette"],
    ),
    (
        "hydropos-render",
        &[
            "hydropos-core",
            "hydropos-scene",
            "hydropos-figures",
            "hydropos-palette",
        ],
    ),
    (
        "hydropos-record",
        &["hydropos-core", "hydropos-scene", "hydropos-palette"],
    ),
    (
        "hydropos-app",
        &[
            "hydropos-core",
            "hydropos-scene",
            "hydropos-figures",
            "hydropos-render",
            "hydropos-record",
            "hydropos-palette",
        ],
    ),
];

/// Crates the model's layer must not pull in, however deep.
const NOT_IN_CORE: &[&str] = &[
    "wgpu",
    "egui",
    "eframe",
    "winit",
    "rerun",
    "re_sdk",
    "plotters",
    "egui-wgpu",
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn manifest(dir: &Path) -> toml::Table {
    let text = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
    text.parse().unwrap()
}

/// A workspace crate's dependencies: name → optional.
fn deps(m: &toml::Table) -> BTreeMap<String, bool> {
    let mut out = BTreeMap::new();
    if let Some(d) = m.get("dependencies").and_then(|d| d.as_table()) {
        for (k, v) in d {
            let name = v
                .get("package")
                .and_then(|p| p.as_str())
                .unwrap_or(k)
                .to_string();
            let optional = v.get("optional").and_then(|o| o.as_bool()) == Some(true);
            out.insert(name, optional);
        }
    }
    out
}

fn members() -> BTreeMap<String, toml::Table> {
    let mut out = BTreeMap::new();
    for e in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = e.unwrap().path();
        let m = manifest(&dir);
        let name = m["package"]["name"].as_str().unwrap().to_string();
        out.insert(name, m);
    }
    out
}

#[test]
fn every_crate_depends_only_on_the_layers_below_it() {
    let members = members();
    let table: BTreeMap<&str, &[&str]> = LAYERS.iter().copied().collect();
    assert_eq!(
        members.keys().map(String::as_str).collect::<BTreeSet<_>>(),
        table.keys().copied().collect::<BTreeSet<_>>(),
        "every crate under crates/ has its row in LAYERS (and ARCHITECTURE.md)"
    );
    for (name, m) in &members {
        for dep in deps(m).keys().filter(|d| d.starts_with("hydropos")) {
            assert!(
                table[name.as_str()].contains(&dep.as_str()),
                "{name} depends on {dep}, which is not below it"
            );
        }
    }
}

#[test]
fn the_core_holds_no_gpu_window_plotting_or_rerun_crate() {
    let members = members();
    let lock: toml::Table = std::fs::read_to_string(root().join("Cargo.lock"))
        .unwrap()
        .parse()
        .unwrap();
    // Cargo.lock: each package's dependencies, as "name" or "name version".
    let mut graph: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for p in lock["package"].as_array().unwrap() {
        let name = p["name"].as_str().unwrap().to_string();
        let list = p
            .get("dependencies")
            .and_then(|d| d.as_array())
            .map(|a| {
                a.iter()
                    .map(|d| d.as_str().unwrap().split(' ').next().unwrap().to_string())
                    .collect::<Vec<_>>()
            })
            .unwrap_or_default();
        graph.entry(name).or_default().extend(list);
    }
    // From the core: a workspace crate through its manifest's non-optional dependencies (the
    // core asks for no features), every other crate through the lock (more than it may use).
    let mut seen = BTreeSet::new();
    let mut todo = vec!["hydropos-core".to_string()];
    while let Some(c) = todo.pop() {
        if !seen.insert(c.clone()) {
            continue;
        }
        let next: Vec<String> = match members.get(&c) {
            Some(m) => deps(m)
                .into_iter()
                .filter(|(_, optional)| !optional)
                .map(|(d, _)| d)
                .collect(),
            None => graph.get(&c).cloned().unwrap_or_default(),
        };
        todo.extend(next);
    }
    for bad in NOT_IN_CORE {
        assert!(
            !seen.contains(*bad),
            "hydropos-core's dependency tree holds {bad}"
        );
    }
    // the walk itself reached the core's real dependencies
    assert!(seen.contains("nalgebra") && seen.contains("hydropos-palette"));
}

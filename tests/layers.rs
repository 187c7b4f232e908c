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
    // the FMU's shared library and the Python module: thin layers over the core alone
    ("hydropos-fmu", &["hydropos-core"]),
    ("hydropos-python", &["hydropos-core"]),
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
    // From the core, the FMU's library and the Python module (each is loaded into another
    // program: no GPU, window or Rerun in them): a workspace crate through its manifest's
    // non-optional dependencies (they ask for no features), every other crate through the
    // lock (more than it may use).
    for top in ["hydropos-core", "hydropos-fmu", "hydropos-python"] {
        let mut seen = BTreeSet::new();
        let mut todo = vec![top.to_string()];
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
            assert!(!seen.contains(*bad), "{top}'s dependency tree holds {bad}");
        }
        // the walk itself reached the core's real dependencies
        assert!(
            seen.contains("nalgebra") && seen.contains("hydropos-palette"),
            "{top}"
        );
    }
}

/// The colour constants of the libraries the program draws with: egui's `Color32::WHITE`,
/// tiny_skia's `Color::BLACK`, and plotters' prelude (`BLACK`, `RED`, …). Clippy's
/// `disallowed_methods`/`disallowed_types` (clippy.toml) see constructors and types but not
/// constants, so this test keeps them to the palette.
const COLOUR_TYPES: &[&str] = &["Color32", "Color", "Rgba", "Rgba32", "RGBColor"];
const PLOTTERS_COLOURS: &[&str] = &[
    "BLACK",
    "WHITE",
    "RED",
    "GREEN",
    "BLUE",
    "CYAN",
    "MAGENTA",
    "YELLOW",
    "TRANSPARENT",
];

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The colour constants named in `code` (comments left out), as `Type::NAME` or a bare
/// plotters name.
fn colour_constants(code: &str) -> Vec<String> {
    let mut found = Vec::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        let b = line.as_bytes();
        let mut i = 0;
        while i < b.len() {
            if !(b[i].is_ascii_alphabetic() || b[i] == b'_') {
                i += 1;
                continue;
            }
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            let word = &line[start..i];
            let after_colons = start >= 2 && &b[start - 2..start] == b"::";
            let in_string = b[..start].iter().filter(|&&c| c == b'"').count() % 2 == 1;
            if in_string {
                continue;
            }
            if COLOUR_TYPES.contains(&word) && line[i..].starts_with("::") {
                let rest = &line[i + 2..];
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                let is_const = name.len() > 1
                    && name
                        .chars()
                        .all(|c| c.is_ascii_uppercase() || c == '_' || c.is_ascii_digit());
                if is_const {
                    found.push(format!("{word}::{name}"));
                }
            } else if PLOTTERS_COLOURS.contains(&word) && !after_colons {
                found.push(word.to_string());
            }
        }
    }
    found
}

#[test]
fn colour_constants_are_named_only_in_the_palette() {
    // the scan finds what it is for
    assert_eq!(
        colour_constants("let c = Color32::WHITE; fill(&BLACK.mix(0.5)); // Color32::RED"),
        ["Color32::WHITE", "BLACK"]
    );
    assert!(colour_constants("palette::INK; x::BLACK; \"RED\"").is_empty());
    let mut files = Vec::new();
    for dir in ["src", "tests", "benches", "crates"] {
        rust_files(&root().join(dir), &mut files);
    }
    let palette = root().join("crates/palette");
    let this = root().join("tests/layers.rs");
    let mut offenders = Vec::new();
    for f in files
        .iter()
        .filter(|f| !f.starts_with(&palette) && **f != this)
    {
        let code = std::fs::read_to_string(f).unwrap();
        for c in colour_constants(&code) {
            offenders.push(format!(
                "{}: {c}",
                f.strip_prefix(root()).unwrap().display()
            ));
        }
    }
    assert!(
        files.len() > 100,
        "the scan reads the workspace ({} files)",
        files.len()
    );
    assert!(
        offenders.is_empty(),
        "colour constants outside crates/palette (name the colour there):\n{}",
        offenders.join("\n")
    );
}

//! The Python module (issue 24): `pip install .` at the repository's root builds it with
//! maturin (once, into a folder of this test), and pytest checks it against the command line
//! (tests/python/test_module.py).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::process::Command;

#[test]
#[ignore = "needs pytest, pandas and maturin (scripts/test installs them into a venv)"]
fn the_python_module_gives_what_the_command_line_gives() {
    let py = common::python_with(&["pytest", "pandas", "maturin"]);
    let site = tempfile::tempdir().unwrap();
    // maturin is run by pip from the venv's bin/; a dev build in cargo's target folder
    // reuses what the tests already built (a release build would build the core again)
    let bin = py.parent().unwrap().to_path_buf();
    let path = std::env::join_paths(
        std::iter::once(bin).chain(std::env::split_paths(&std::env::var_os("PATH").unwrap())),
    )
    .unwrap();
    let o = Command::new(&py)
        .args([
            "-m",
            "pip",
            "install",
            "-q",
            "--no-build-isolation",
            "--no-deps",
            "--target",
        ])
        .arg(site.path())
        .arg(".")
        .env("PATH", &path)
        .env("MATURIN_PEP517_ARGS", "--profile dev")
        .current_dir(common::root())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "pip install . failed:\n{}\n{}",
        common::text(&o.stdout),
        common::stderr(&o)
    );
    common::pytest(
        &py,
        "test_module.py",
        &[("PYTHONPATH", site.path().as_os_str())],
    );
}

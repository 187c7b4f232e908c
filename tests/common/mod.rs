//! Helpers shared by the integration tests: the paper's parameters and scenarios, sampled
//! runs, the reference trajectories, and running the program and reading what it printed.
#![allow(dead_code)]

pub mod window;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use hydropos::model::Params;
use hydropos::run::{on_sample, run_scenario, RunResult};
use hydropos::scenario::{builtin, Scenario};
use hydropos::sim::{SimConfig, Snapshot};

pub fn paper() -> Params {
    Params::paper().expect("the shipped parameter set loads")
}

pub fn scenario(name: &str) -> Scenario {
    builtin(name).unwrap_or_else(|| panic!("builtin scenario {name}"))
}

/// Runs a scenario and collects samples every `dt`.
pub fn run_sampled(
    params: &Params,
    sc: &Scenario,
    config: SimConfig,
    dt: f64,
) -> (RunResult, Vec<Snapshot>) {
    let mut samples = Vec::new();
    let res = run_scenario(
        params,
        sc,
        config,
        Some(dt),
        &mut on_sample(|s| {
            samples.push(*s);
            Ok(())
        }),
    )
    .map_err(|f| f.error)
    .expect("run succeeds");
    (res, samples)
}

/// Reads a reference CSV `t,z,v_z,p1,p2`.
pub fn reference(name: &str) -> Vec<[f64; 5]> {
    let path = format!("{}/tests/reference/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("reference file");
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3], v[4]]
        })
        .collect()
}

/// The `hydropos` binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_hydropos");

/// The repository's root (the shipped scenarios and parameters are found from it).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `hydropos ARGS` in the repository's root.
pub fn run(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(root())
        .output()
        .expect("run hydropos")
}

/// Bytes a command printed, as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// What a command printed on stderr.
pub fn stderr(o: &Output) -> String {
    text(&o.stderr)
}

/// Runs `hydropos ARGS` in the repository's root: its exit code (-1 for a signal) and stderr.
pub fn hydropos(args: &[&str]) -> (i32, String) {
    let o = run(args);
    (o.status.code().unwrap_or(-1), stderr(&o))
}

/// Every frame of a GIF as RGB.
pub fn gif_frames(path: &Path) -> Vec<image::RgbImage> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let mut out = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        let rgba =
            image::RgbaImage::from_raw(f.width as u32, f.height as u32, f.buffer.to_vec()).unwrap();
        out.push(image::DynamicImage::ImageRgba8(rgba).into_rgb8());
    }
    out
}

/// Mean absolute difference per channel [0, 255].
pub fn mean_diff(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let sum: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| x.abs_diff(*y) as u64)
        .sum();
    sum as f64 / a.as_raw().len() as f64
}

/// The path of `cmd` on PATH. A test that needs a tool is `#[ignore = "needs …"]` and runs
/// with `--include-ignored` (scripts/test installs the tools first): a missing tool fails it
/// with what to install, it is never skipped.
pub fn require_tool(cmd: &str, install: &str) -> PathBuf {
    std::env::var_os("PATH")
        .and_then(|p| {
            std::env::split_paths(&p)
                .map(|d| d.join(cmd))
                .find(|f| f.is_file())
        })
        .unwrap_or_else(|| panic!("`{cmd}` is not on PATH: {install} (scripts/test installs it)"))
}

/// Serves `sim` through the run driver to `t` (no samples) and hands it back: how a test that
/// starts from a bare simulation runs it on.
pub fn run_to(sim: hydropos::sim::Simulation, t: f64) -> hydropos::sim::Simulation {
    let mut run = hydropos::run::Runner::new(sim, None);
    run.advance_to(t, None, &mut hydropos::run::Log::default())
        .unwrap_or_else(|e| panic!("the run to t = {t} s: {e}"));
    // (the driver steps past the goal, never short of it: the state is the last step's)
    run.simulation().clone()
}

/// Steps `sim` to `t` piece by piece, handing each piece of trajectory to `observer`: for the
/// tests that check inside the solver's steps (the balances, the physical range), below the
/// run driver.
pub fn pieces_to(
    sim: &mut hydropos::sim::Simulation,
    t: f64,
    observer: &mut dyn FnMut(&hydropos::sim::StepView),
) -> Result<(), hydropos::sim::SimError> {
    while sim.step_piece(t)? {
        if let Some(v) = sim.last_piece() {
            observer(&v);
        }
    }
    Ok(())
}

/// The Python that has `modules`: `$HYDROPOS_PYTHON` (scripts/test sets it to its venv under
/// ~/.cache/hydropos/), else `python3` on PATH. A test that needs it is `#[ignore = "needs …"]`;
/// a Python without the modules fails it with what to install, it is never skipped.
pub fn python_with(modules: &[&str]) -> PathBuf {
    let py =
        std::env::var_os("HYDROPOS_PYTHON").map_or_else(|| PathBuf::from("python3"), PathBuf::from);
    let ok = Command::new(&py)
        .arg("-c")
        .arg(format!("import {}", modules.join(", ")))
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        ok,
        "`{}` cannot import {}: run scripts/test (it installs them into a venv under \
         ~/.cache/hydropos/ and sets HYDROPOS_PYTHON), or pip install them",
        py.display(),
        modules.join(", ")
    );
    py
}

/// Runs pytest on `tests/python/FILE` with `python`, the command line named by HYDROPOS_BIN;
/// fails with pytest's output.
pub fn pytest(python: &Path, file: &str, env: &[(&str, &std::ffi::OsStr)]) {
    // The run's temp folder is its own, so that what it leaves behind is seen (FMPy's
    // extract() once left 23 MB in the system's temp each run) and then removed.
    let temp = tempfile::tempdir().unwrap();
    let mut cmd = Command::new(python);
    cmd.args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg("--basetemp")
        .arg(temp.path().join("pytest"))
        .arg(root().join("tests/python").join(file))
        .env("TMPDIR", temp.path())
        .env("HYDROPOS_BIN", BIN)
        .env("HYDROPOS_ROOT", root())
        // no __pycache__ left in the source tree
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .current_dir(root());
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().expect("run pytest");
    assert!(
        o.status.success(),
        "pytest {file} failed:\n{}\n{}",
        text(&o.stdout),
        stderr(&o)
    );
    let left: Vec<_> = std::fs::read_dir(temp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|name| name != "pytest")
        .collect();
    assert!(
        left.is_empty(),
        "pytest {file} left {left:?} in the temp folder"
    );
}

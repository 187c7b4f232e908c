//! The Python module `hydropos` (docs/fmu_python.md): `simulate`, `sweep` and `modes` of a
//! scenario, as the command line runs them.
//!
//! Each function is the command of its name without its files: the same loading of the
//! scenario and the parameters with their overrides, the same limits, the same run driver
//! ([`run_scenario`], [`run_study`], [`Runner`]) and the same CSV and JSON
//! ([`hydropos_core::export`]), so a trajectory, a move or an error message is the command
//! line's. The run goes without the GIL (other Python threads go on); the results become
//! pandas DataFrames and lists of dicts once it is done.

use std::path::PathBuf;

use anyhow::anyhow;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use hydropos_core::analysis::modes as linear;
use hydropos_core::export;
use hydropos_core::limits;
use hydropos_core::run::{on_sample, run_scenario, Log, Runner};
use hydropos_core::signals;
use hydropos_core::sim::SimConfig;
use hydropos_core::study::run::{run_study, Study};
use hydropos_core::study::vary::{Plan, Vary};

pyo3::create_exception!(
    hydropos,
    HydroposError,
    pyo3::exceptions::PyValueError,
    "A refused argument, parameter or scenario, or a failed run; the message is the command line's."
);

/// The message of an error as the command line prints it (after its `error: `).
fn raise(e: anyhow::Error) -> PyErr {
    HydroposError::new_err(format!("{e:#}"))
}

/// The solver's settings of an `rtol` (None: the command line's default), with its limits.
fn config(rtol: Option<f64>) -> anyhow::Result<SimConfig> {
    let mut c = SimConfig::default();
    if let Some(r) = rtol {
        limits::rtol(r)?;
        c.rtol = r;
    }
    Ok(c)
}

/// `json.loads` of a JSON value: the lists and dicts of the command line's `--json`.
fn from_json<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// A run of `hydropos.simulate`.
#[pyclass(module = "hydropos", frozen, name = "Run")]
struct PyRun {
    /// The samples: `t` and the columns of `simulate --csv` (SI), a pandas DataFrame.
    #[pyo3(get)]
    trajectory: Py<PyAny>,
    /// The model's events, as `simulate --json` lists them (dicts with t, kind, text, …).
    #[pyo3(get)]
    events: Py<PyAny>,
    /// The positioning moves with their quality factors, as `simulate --json` lists them.
    #[pyo3(get)]
    moves: Py<PyAny>,
    /// The scenario's name.
    #[pyo3(get)]
    name: String,
    /// Accepted solver steps.
    #[pyo3(get)]
    steps: u64,
}

#[pymethods]
impl PyRun {
    fn __repr__(&self) -> String {
        format!(
            "<hydropos.Run {:?}, {} solver steps>",
            self.name, self.steps
        )
    }
}

/// Runs a scenario as `hydropos simulate --scenario SCENARIO [--params PARAMS] [--set K=V …]
/// [--rtol R] [--sample-dt S] [--damper on|off] [--duration D]` does; returns a Run with
/// `.trajectory` (DataFrame), `.events` and `.moves` (lists of dicts, as `--json`).
#[pyfunction]
#[pyo3(signature = (scenario, params=None, set=None, rtol=None, sample_dt=1e-4, damper=None, duration=None))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    scenario: PathBuf,
    params: Option<PathBuf>,
    set: Option<Vec<String>>,
    rtol: Option<f64>,
    sample_dt: f64,
    damper: Option<bool>,
    duration: Option<f64>,
) -> PyResult<PyRun> {
    let set = set.unwrap_or_default();
    let columns: Vec<&str> = signals::csv_columns().map(|c| c.name).collect();
    let ran = py.detach(|| -> anyhow::Result<_> {
        // the command line's order: limits, then the files
        limits::sample_dt(sample_dt)?;
        let config = config(rtol)?;
        let params = export::load_params(params.as_deref(), &set)?;
        let sc = export::load_scenario(&scenario, damper, duration)?;
        limits::rows(
            "the trajectory, sampled",
            sc.duration,
            sample_dt,
            limits::MAX_ROWS,
        )?;
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); columns.len() + 1];
        let mut sink = on_sample(|s| {
            cols[0].push(s.t);
            for (k, c) in signals::csv_columns().enumerate() {
                cols[k + 1].push((c.read)(&s.state));
            }
            Ok(())
        });
        let res =
            run_scenario(&params, &sc, config, Some(sample_dt), &mut sink).map_err(|fail| {
                anyhow!(
                    "scenario `{}`: the run failed: {}",
                    scenario.display(),
                    fail.error
                )
            })?;
        let json = serde_json::json!({
            "moves": export::json_moves(&res.moves),
            "events": res.events,
        });
        Ok((sc.name, cols, json, res.sim_stats.steps))
    });
    let (name, cols, json, steps) = ran.map_err(raise)?;
    let data = PyDict::new(py);
    data.set_item("t", PyList::new(py, &cols[0])?)?;
    for (k, c) in columns.iter().enumerate() {
        data.set_item(*c, PyList::new(py, &cols[k + 1])?)?;
    }
    let trajectory = py.import("pandas")?.call_method1("DataFrame", (data,))?;
    Ok(PyRun {
        trajectory: trajectory.unbind(),
        events: from_json(py, &json["events"])?.unbind(),
        moves: from_json(py, &json["moves"])?.unbind(),
        name,
        steps: steps as u64,
    })
}

/// A parameter sweep or a tolerance study, as `hydropos sweep --scenario SCENARIO --vary …
/// [--samples N --seed S] [--jobs N]` does; returns its `--csv` as a pandas DataFrame (one row
/// per run and move: the varied values, the move, the quality factors, the error).
#[pyfunction]
#[pyo3(signature = (scenario, vary, params=None, set=None, samples=None, seed=1, jobs=None, rtol=None, damper=None, duration=None))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    scenario: PathBuf,
    vary: Vec<String>,
    params: Option<PathBuf>,
    set: Option<Vec<String>>,
    samples: Option<usize>,
    seed: i64,
    jobs: Option<i64>,
    rtol: Option<f64>,
    damper: Option<bool>,
    duration: Option<f64>,
) -> PyResult<Py<PyAny>> {
    let set = set.unwrap_or_default();
    let text = py
        .detach(|| -> anyhow::Result<String> {
            if vary.is_empty() {
                anyhow::bail!("give at least one `vary`, e.g. vary=[\"F_c=50:150:5\"]");
            }
            let config = config(rtol)?;
            let jobs = limits::jobs(jobs)?;
            let seed = limits::count("--seed", seed)?;
            let varies = vary
                .iter()
                .map(|v| Vary::parse(v))
                .collect::<Result<Vec<_>, _>>()?;
            let plan = Plan::new(&varies, samples, seed)?;
            let base = export::load_params(params.as_deref(), &set)?;
            let scenario = export::load_scenario(&scenario, damper, duration)?;
            let study = Study {
                base,
                scenario,
                config,
                plan,
            };
            let rows = run_study(&study, jobs, None, &|_| {})?;
            Ok(export::sweep_csv(&study.plan, &rows))
        })
        .map_err(raise)?;
    let io = py.import("io")?.call_method1("StringIO", (text,))?;
    Ok(py
        .import("pandas")?
        .call_method1("read_csv", (io,))?
        .unbind())
}

/// The linearised modes at `at` seconds into a scenario, as `hydropos modes --scenario
/// SCENARIO --at T --json` prints them: a dict with t, friction, damper and the modes
/// (re, im, freq_hz, zeta, tau_s, participation, name).
#[pyfunction]
#[pyo3(signature = (scenario, at, params=None, set=None, rtol=None, damper=None))]
fn modes(
    py: Python<'_>,
    scenario: PathBuf,
    at: f64,
    params: Option<PathBuf>,
    set: Option<Vec<String>>,
    rtol: Option<f64>,
    damper: Option<bool>,
) -> PyResult<Py<PyAny>> {
    let set = set.unwrap_or_default();
    let json = py
        .detach(|| -> anyhow::Result<serde_json::Value> {
            let config = config(rtol)?;
            let params = export::load_params(params.as_deref(), &set)?;
            let sc = export::load_scenario(&scenario, damper, None)?;
            if let Some(why) = export::instant_problem("--at", at, sc.duration, &scenario) {
                anyhow::bail!("{why}");
            }
            let mut runner = Runner::for_scenario(params, &sc, config, None)?;
            runner.advance_to(at, None, &mut Log::default())?;
            let m = linear::modes_at(runner.model(), &runner.snapshot())?;
            Ok(export::instant_json(&m, None))
        })
        .map_err(raise)?;
    Ok(from_json(py, &json)?.unbind())
}

/// The module: `import hydropos`.
#[pymodule]
#[pyo3(name = "hydropos")]
fn hydropos_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_class::<PyRun>()?;
    m.add("HydroposError", m.py().get_type::<HydroposError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

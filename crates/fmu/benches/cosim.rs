//! What co-simulation and Python cost (issue 24): prints figures, no criterion (the runs go
//! through other processes).
//!
//! 1. The paper's move (`paper_no_damper.toml`, 0.3 s) run as `simulate` runs it (the run
//!    driver in this process, sampled every 1 ms), stepped through this FMU's instance at 1 ms
//!    communication steps in this process (the FMI layer's own cost), and the FMU stepped at
//!    1 ms by FMPy (`simulate_fmu`, timed inside Python: the master's cost too).
//! 2. `hydropos.simulate` of the same scenario against the command line `hydropos simulate
//!    --csv` (both whole processes, and the call alone), when the module can be imported and
//!    the command line is found.
//!
//! `cargo bench -p hydropos-fmu --bench cosim`. The Python is `$HYDROPOS_PYTHON` (scripts/test's
//! venv has FMPy) or `python3`; the command line is `$HYDROPOS_BIN` or `hydropos` beside the
//! bench's profile folder; the module is found on `$PYTHONPATH`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use hydropos_core::model::Params;
use hydropos_core::run::{run_scenario, Log};
use hydropos_core::scenario::builtin;
use hydropos_core::sim::SimConfig;
use hydropos_fmu::instance::Instance;
use hydropos_fmu::package;
use hydropos_fmu::variables::{by_name, Value};

const REPEATS: usize = 7;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time(mut f: impl FnMut()) -> f64 {
    median(
        (0..REPEATS)
            .map(|_| {
                let t0 = Instant::now();
                f();
                t0.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

fn python() -> PathBuf {
    std::env::var_os("HYDROPOS_PYTHON").map_or_else(|| PathBuf::from("python3"), PathBuf::from)
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs a Python script; its stdout, or None (with why on stderr).
fn run_python(script: &str) -> Option<String> {
    let o = Command::new(python())
        .arg("-c")
        .arg(script)
        .current_dir(root())
        .output()
        .ok()?;
    if !o.status.success() {
        eprintln!("  (python: {})", String::from_utf8_lossy(&o.stderr).trim());
        return None;
    }
    Some(String::from_utf8_lossy(&o.stdout).trim().to_string())
}

fn main() {
    // `cargo test --all-targets` runs a bench once without `--bench`: then only the
    // in-process part, once (the figures are `cargo bench`'s)
    let measuring = std::env::args().any(|a| a == "--bench");
    let params = Params::paper().unwrap();
    let sc = builtin("paper_no_damper.toml").unwrap();
    println!(
        "the paper's move without the damper, 0.3 s, outputs every 1 ms (median of {REPEATS})"
    );

    let simulate = time(|| {
        run_scenario(
            &params,
            &sc,
            SimConfig::default(),
            Some(1e-3),
            &mut Log::default(),
        )
        .unwrap();
    });
    println!(
        "  simulate (the run driver, in process):        {:8.2} ms",
        simulate * 1e3
    );

    let fmu_inproc = time(|| {
        let mut inst = Instance::new(params.clone());
        inst.enter_initialization(None).unwrap();
        for (name, v) in [("valve_1", true), ("valve_2", false)] {
            inst.set(by_name(name).unwrap().vr, Value::B(v)).unwrap();
        }
        inst.exit_initialization().unwrap();
        let z = by_name("z").unwrap().vr;
        for k in 0..300 {
            inst.do_step(k as f64 * 1e-3, 1e-3).unwrap();
            let _ = inst.get(z, hydropos_fmu::variables::Kind::Float64).unwrap();
        }
    });
    println!(
        "  the FMU's instance at 1 ms steps, in process:  {:8.2} ms  ({:.2}x simulate)",
        fmu_inproc * 1e3,
        fmu_inproc / simulate
    );
    if !measuring {
        println!("(FMPy and Python are timed by `cargo bench -p hydropos-fmu --bench cosim`)");
        return;
    }

    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    let fmu = dir.join("cylinder.fmu");
    match package::find_library() {
        Ok(lib) => {
            let files = package::files(&params, &std::fs::read(lib).unwrap());
            package::write_zip(&mut std::fs::File::create(&fmu).unwrap(), &files).unwrap();
            let script = format!(
                r#"
import time, numpy as np
from fmpy import simulate_fmu, read_model_description, extract
p = {fmu:?}
md = read_model_description(p); d = extract(p)
inp = np.array([(0.0, True, False), (1.0, True, False)], dtype=[("time", float), ("valve_1", bool), ("valve_2", bool)])
ts = []
for _ in range({REPEATS}):
    t0 = time.perf_counter()
    simulate_fmu(d, stop_time=0.3, output_interval=1e-3, input=inp, start_values={{"start_position": 3}},
                 model_description=md, output=["z", "p1", "p2"])
    ts.append(time.perf_counter() - t0)
print(sorted(ts)[len(ts) // 2])
"#
            );
            // FMPy prints its warnings on stdout: the figure is the last line
            let last = |s: String| s.lines().last().and_then(|l| l.trim().parse::<f64>().ok());
            match run_python(&script).and_then(last) {
                Some(t) => println!(
                    "  the FMU under FMPy at 1 ms steps:              {:8.2} ms  ({:.2}x simulate)",
                    t * 1e3,
                    t / simulate
                ),
                None => println!(
                    "  the FMU under FMPy: not run (no FMPy in {})",
                    python().display()
                ),
            }
        }
        Err(e) => println!("  the FMU under FMPy: not run ({e})"),
    }

    println!("the Python module against the command line (paper_no_damper.toml, --csv at 1e-4 s)");
    let bin = std::env::var_os("HYDROPOS_BIN")
        .map(PathBuf::from)
        .or_else(|| {
            let exe = std::env::current_exe().ok()?;
            let p = exe.parent()?.parent()?.join("hydropos");
            p.is_file().then_some(p)
        });
    let Some(bin) = bin else {
        println!("  not run: the command line was not found (set HYDROPOS_BIN)");
        return;
    };
    let csv = dir.join("run.csv");
    let cli = time(|| {
        let _ = std::fs::remove_file(&csv);
        let o = Command::new(&bin)
            .args([
                "simulate",
                "--scenario",
                "assets/scenarios/paper_no_damper.toml",
                "--csv",
            ])
            .arg(&csv)
            .current_dir(root())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    });
    println!(
        "  hydropos simulate --csv (the process):          {:8.2} ms",
        cli * 1e3
    );
    let script = format!(
        r#"
import time
t0 = time.perf_counter()
import hydropos
t1 = time.perf_counter()
ts = []
for _ in range({REPEATS}):
    a = time.perf_counter()
    hydropos.simulate(scenario="assets/scenarios/paper_no_damper.toml")
    ts.append(time.perf_counter() - a)
print(t1 - t0, sorted(ts)[len(ts) // 2])
"#
    );
    let Some(out) = run_python(&script) else {
        println!(
            "  hydropos.simulate: not run (the module is not importable; pip install . first)"
        );
        return;
    };
    let v: Vec<f64> = out
        .split_whitespace()
        .filter_map(|s| s.parse().ok())
        .collect();
    let (import, call) = (v[0], v[1]);
    let process = time(|| {
        let o = Command::new(python())
            .args(["-c", "import hydropos; hydropos.simulate(scenario='assets/scenarios/paper_no_damper.toml')"])
            .current_dir(root())
            .output()
            .unwrap();
        assert!(o.status.success());
    });
    println!(
        "  hydropos.simulate (the call, DataFrame made):   {:8.2} ms  ({:.2}x the command line)",
        call * 1e3,
        call / cli
    );
    println!(
        "  python -c 'import hydropos; …' (the process):   {:8.2} ms  ({:.2}x; the import {:.1} ms)",
        process * 1e3,
        process / cli,
        import * 1e3
    );
}

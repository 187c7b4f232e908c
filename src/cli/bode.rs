//! `hydropos bode`: the frequency response of the linearisation at one instant of a scenario,
//! from an input (p0, an external force, the sleeve angle) to an output (z, p1, p1 − p2)
//! (issue 22, item 3).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::bail;
use clap::Args;
use serde_json::json;

use super::common::{emit, ParamArgs, SolverArgs, Switch};
use hydropos_core::analysis::modes::bode::{self, Input, Output};
use hydropos_core::analysis::modes::{self, friction_name};
use hydropos_core::outputs::{Format, OutputPlan};
use hydropos_core::run::{Log, Runner};

/// The most frequencies one response may hold.
const MAX_POINTS: usize = 100_000;

#[derive(Debug, Args)]
pub struct BodeArgs {
    /// Scenario file (TOML), e.g. assets/scenarios/paper_damper.toml.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// Simulated time [s] of the linearisation, in [0, the scenario's duration].
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub at: f64,
    /// The input: p0 (the supply pressure, pump ripple) [Pa], force (an external force on the
    /// piston along +z) [N], sleeve (the sleeve angle) [deg].
    #[arg(long, value_name = "p0|force|sleeve")]
    pub input: String,
    /// The output: z [m], p1 [Pa], p1-p2 [Pa].
    #[arg(long, value_name = "z|p1|p1-p2")]
    pub output: String,
    /// The lowest frequency [Hz].
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub f_min: f64,
    /// The highest frequency [Hz].
    #[arg(
        long,
        value_name = "HZ",
        default_value_t = 10_000.0,
        allow_negative_numbers = true
    )]
    pub f_max: f64,
    /// How many frequencies, spaced evenly in log.
    #[arg(long, value_name = "N", default_value_t = 400)]
    pub points: usize,
    /// Start with the damper connected or not (overrides the scenario's start).
    #[arg(long, value_name = "on|off")]
    pub damper: Option<Switch>,
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Print JSON instead of CSV.
    #[arg(long)]
    pub json: bool,
    /// Draw the Bode plot as PNG (magnitude in dB and phase over a log-frequency axis, the
    /// linearisation's oscillating modes marked).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

pub fn run(a: BodeArgs) -> anyhow::Result<()> {
    let names = |v: &[&str]| v.join(", ");
    let Some(input) = Input::from_name(&a.input) else {
        bail!(
            "--input `{}` is not allowed: one of {}",
            super::common::escape_controls(&a.input),
            names(&Input::ALL.map(Input::name))
        );
    };
    let Some(output) = Output::from_name(&a.output) else {
        bail!(
            "--output `{}` is not allowed: one of {}",
            super::common::escape_controls(&a.output),
            names(&Output::ALL.map(Output::name))
        );
    };
    if !(a.f_min.is_finite() && a.f_min > 0.0) {
        bail!(
            "--f-min {} Hz is not allowed: a positive frequency",
            a.f_min
        );
    }
    if !(a.f_max.is_finite() && a.f_max > a.f_min) {
        bail!(
            "--f-max {} Hz is not allowed: a frequency above --f-min {} Hz",
            a.f_max,
            a.f_min
        );
    }
    if !(2..=MAX_POINTS).contains(&a.points) {
        bail!("--points {} is not allowed: 2 to {MAX_POINTS}", a.points);
    }
    if let Some(out) = &a.plot {
        let mut plan = OutputPlan::new();
        plan.input("--scenario", &a.scenario);
        if let Some(p) = &a.params.params {
            plan.input("--params", p);
        }
        plan.output("--plot", out, Format::PNG);
        plan.check()?;
    }
    let config = a.solver.config()?;
    let params = a.params.load()?;
    let scenario = super::simulate::load_scenario(&a.scenario, a.damper, None)?;
    let d = scenario.duration;
    if !(a.at.is_finite() && (0.0..=d).contains(&a.at)) {
        bail!(
            "--at {} s is not allowed: a time in [0, {d}] s, the run of `{}`",
            a.at,
            a.scenario.display()
        );
    }
    let mut runner = Runner::for_scenario(params, &scenario, config, None)?;
    runner.advance_to(a.at, None, &mut Log::default())?;
    let snap = runner.snapshot();
    let model = runner.model();
    let lin = modes::linearise(model, &snap.state, &snap.controls, snap.friction);
    let b = bode::input_column(
        model,
        &snap.state,
        &snap.controls,
        snap.friction,
        &lin,
        input,
    );
    let n = a.points;
    let freq: Vec<f64> = (0..n)
        .map(|k| {
            let u = k as f64 / (n - 1) as f64;
            (a.f_min.ln() + u * (a.f_max.ln() - a.f_min.ln())).exp()
        })
        .collect();
    let h = bode::response(&lin, &b, output, &freq);
    let mag: Vec<f64> = h.iter().map(|c| c.norm()).collect();
    let phase: Vec<f64> = unwrap_phase(&h.iter().map(|c| c.im.atan2(c.re)).collect::<Vec<_>>())
        .iter()
        .map(|p| p.to_degrees())
        .collect();
    let unit = format!("{}/{}", output.unit(), input.unit());
    let at = modes::modes_at(model, &snap)?;
    let text = if a.json {
        let v = json!({
            "t": snap.t,
            "friction": friction_name(snap.friction),
            "damper": snap.controls.damper,
            "input": {"name": input.name(), "unit": input.unit()},
            "output": {"name": output.name(), "unit": output.unit()},
            "unit": unit,
            "freq_hz": freq,
            // NaN (ω on an undamped eigenvalue) as null
            "magnitude": mag.iter().map(|m| m.is_finite().then_some(*m)).collect::<Vec<_>>(),
            "phase_deg": phase.iter().map(|m| m.is_finite().then_some(*m)).collect::<Vec<_>>(),
        });
        format!("{v}\n")
    } else {
        let mut s = format!("freq_hz,magnitude [{unit}],phase_deg\n");
        for ((f, m), p) in freq.iter().zip(&mag).zip(&phase) {
            let _ = writeln!(s, "{f:.6e},{m:.6e},{p:.3}");
        }
        s
    };
    emit(&text)?;
    if let Some(out) = &a.plot {
        let fig = hydropos_figures::bode::BodeFigure {
            title: format!(
                "frequency response {} → {} at t = {} s of {} (piston {}, damper {})",
                input.name(),
                output.name(),
                snap.t,
                a.scenario.display(),
                friction_name(snap.friction),
                if snap.controls.damper { "on" } else { "off" }
            ),
            unit,
            freq_hz: freq,
            magnitude: mag,
            phase_deg: phase,
            modes: at
                .modes
                .iter()
                .filter(|m| m.im > 0.0)
                .map(|m| {
                    (
                        m.freq_hz,
                        format!("{} ({:.0} Hz, ζ {:.2})", m.name, m.freq_hz, m.zeta),
                    )
                })
                .collect(),
        };
        hydropos_figures::bode::write_bode_figure(out, &fig)?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

/// The phase without its 2π jumps, so a resonance's 180° turn reads as one.
fn unwrap_phase(p: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(p.len());
    let mut shift = 0.0;
    let tau = std::f64::consts::TAU;
    for (k, &v) in p.iter().enumerate() {
        if k > 0 && v.is_finite() && p[k - 1].is_finite() {
            let d = v - p[k - 1];
            if d > std::f64::consts::PI {
                shift -= tau;
            } else if d < -std::f64::consts::PI {
                shift += tau;
            }
        }
        out.push(v + shift);
    }
    out
}

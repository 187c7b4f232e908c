//! `hydropos bode`: the frequency response of the linearisation at one instant of a scenario,
//! from an input (p0, an external force, the sleeve angle) to an output (z, p1, p1 − p2)
//! (issue 22, item 3), and with `--sweep` the same response measured on the nonlinear model
//! by a simulated sine sweep ([`hydropos_core::analysis::modes::sweep`]), with its coherence.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::bail;
use clap::Args;
use serde_json::json;

use super::common::{emit, ParamArgs, SolverArgs, Switch};
use hydropos_core::analysis::modes::bode::{self, Input, Output};
use hydropos_core::analysis::modes::sweep::{self, SweepSettings, MIN_CYCLES};
use hydropos_core::analysis::modes::{self, friction_name};
use hydropos_core::model::excitation::ExcitedInput;
use hydropos_core::outputs::{Format, OutputPlan};
use hydropos_core::run::{Log, Runner};

/// The most frequencies one response may hold.
const MAX_POINTS: usize = 100_000;
/// The most frequencies one sine sweep may measure (each is two runs).
const MAX_SWEEP_POINTS: usize = 200;
/// The most cycles analysed at one frequency.
const MAX_CYCLES: usize = 1000;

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
    /// linearisation's oscillating modes marked; with --sweep the measured points on it).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Also measure the response on the nonlinear model by a simulated sine sweep (--input
    /// force or p0): at each of --sweep-points frequencies the run goes on from its state at
    /// --at, the controls held, with and without the sine; the output's difference is analysed
    /// (detrended, Hann-windowed) after 5 cycles of settling. The CSV then has one row per
    /// swept frequency, the linearisation beside the measurement, the coherence and the
    /// sinusoid's share of the output's variance.
    #[arg(long)]
    pub sweep: bool,
    /// How many frequencies the sweep measures, spaced evenly in log from --f-min to --f-max.
    #[arg(long, value_name = "N", default_value_t = 16)]
    pub sweep_points: usize,
    /// The sine's amplitude in the input's unit [N or Pa] (default 10 N for force, 1e5 Pa for
    /// p0).
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub amplitude: Option<f64>,
    /// Cycles analysed at each frequency (3 to 1000).
    #[arg(long, value_name = "K", default_value_t = 10)]
    pub cycles: usize,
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
    let sweep_input = if a.sweep {
        let e = match input {
            Input::Force => ExcitedInput::Force,
            Input::P0 => ExcitedInput::P0,
            Input::Sleeve => bail!(
                "--sweep is not allowed with --input sleeve: the sine sweep drives force or p0"
            ),
        };
        if !(2..=MAX_SWEEP_POINTS).contains(&a.sweep_points) {
            bail!(
                "--sweep-points {} is not allowed: 2 to {MAX_SWEEP_POINTS}",
                a.sweep_points
            );
        }
        if !(MIN_CYCLES..=MAX_CYCLES).contains(&a.cycles) {
            bail!(
                "--cycles {} is not allowed: {MIN_CYCLES} to {MAX_CYCLES} cycles analysed at each \
                 frequency",
                a.cycles
            );
        }
        if let Some(amp) = a.amplitude {
            if !(amp.is_finite() && amp > 0.0) {
                bail!(
                    "--amplitude {amp} {} is not allowed: a positive amplitude of the sine on {}",
                    input.unit(),
                    input.name()
                );
            }
        }
        Some(e)
    } else {
        for (given, flag) in [
            (a.amplitude.is_some(), "--amplitude"),
            (a.cycles != 10, "--cycles"),
            (a.sweep_points != 16, "--sweep-points"),
        ] {
            if given {
                bail!("{flag} is not allowed without --sweep: it sets the sine sweep");
            }
        }
        None
    };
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
    let measured = match sweep_input {
        Some(e) => {
            let settings = SweepSettings {
                amplitude: a.amplitude.unwrap_or(match e {
                    ExcitedInput::Force => 10.0,
                    ExcitedInput::P0 => 1e5,
                }),
                cycles: a.cycles,
                ..SweepSettings::default()
            };
            let n = a.sweep_points;
            let fs: Vec<f64> = (0..n)
                .map(|k| {
                    let u = k as f64 / (n - 1) as f64;
                    (a.f_min.ln() + u * (a.f_max.ln() - a.f_min.ln())).exp()
                })
                .collect();
            let lin_at = bode::response(&lin, &b, output, &fs);
            let mut points = Vec::with_capacity(n);
            for (f, hl) in fs.iter().zip(lin_at) {
                let m = sweep::measure(runner.simulation(), e, output, *f, &settings)
                    .map_err(|err| anyhow::anyhow!("the sine sweep at {f:.4} Hz: {err}"))?;
                // the measured phase on the linear curve's branch (unwrapped there)
                let k = freq.partition_point(|g| g < f).min(freq.len() - 1);
                let lin_phase = (hl.im.atan2(hl.re)).to_degrees();
                let branch = phase[k] - lin_phase;
                let branch = (branch / 360.0).round() * 360.0;
                let mp = m.h.im.atan2(m.h.re).to_degrees();
                let rel = (mp - lin_phase + 180.0).rem_euclid(360.0) - 180.0;
                points.push(SweptPoint {
                    freq_hz: *f,
                    magnitude: m.h.norm(),
                    // no phase where nothing responds (a stuck piston's z)
                    phase_deg: if m.h.norm() > 0.0 {
                        lin_phase + branch + rel
                    } else {
                        f64::NAN
                    },
                    linear_magnitude: hl.norm(),
                    // none where the linearisation has no response (a stuck piston's z)
                    linear_phase_deg: if hl.norm() > 0.0 {
                        lin_phase + branch
                    } else {
                        f64::NAN
                    },
                    coherence: m.coherence,
                    share: m.share,
                    t_end: snap.t + (settings.settle_cycles + settings.cycles) as f64 / f,
                });
            }
            Some((settings, points))
        }
        None => None,
    };
    let nul = |v: f64| v.is_finite().then_some(v);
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
            "sweep": measured.as_ref().map(|(s, pts)| json!({
                "input": input.name(),
                "amplitude": s.amplitude,
                "amplitude_unit": input.unit(),
                "cycles": s.cycles,
                "settle_cycles": s.settle_cycles,
                "samples_per_cycle": s.samples_per_cycle,
                "points": pts.iter().map(|p| json!({
                    "freq_hz": p.freq_hz,
                    "magnitude": nul(p.magnitude),
                    "phase_deg": nul(p.phase_deg),
                    "linear_magnitude": nul(p.linear_magnitude),
                    "linear_phase_deg": nul(p.linear_phase_deg),
                    "coherence": nul(p.coherence),
                    "share": nul(p.share),
                    "t_end": p.t_end,
                })).collect::<Vec<_>>(),
            })),
        });
        format!("{v}\n")
    } else if let Some((_, pts)) = &measured {
        let mut s = format!(
            "freq_hz,magnitude [{unit}],phase_deg,linear_magnitude [{unit}],linear_phase_deg,\
             coherence,share\n"
        );
        // empty where there is nothing to give (no response: no phase, no coherence)
        let c = |v: f64, digits: usize| {
            if v.is_finite() {
                format!("{v:.digits$}")
            } else {
                String::new()
            }
        };
        for p in pts {
            let _ = writeln!(
                s,
                "{:.6e},{:.6e},{},{:.6e},{},{},{}",
                p.freq_hz,
                p.magnitude,
                c(p.phase_deg, 3),
                p.linear_magnitude,
                c(p.linear_phase_deg, 3),
                c(p.coherence, 4),
                c(p.share, 4)
            );
        }
        s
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
            measured: measured
                .as_ref()
                .map(|(_, pts)| {
                    pts.iter()
                        .map(|p| hydropos_figures::bode::MeasuredPoint {
                            freq_hz: p.freq_hz,
                            magnitude: p.magnitude,
                            phase_deg: p.phase_deg,
                            coherence: p.coherence,
                        })
                        .collect()
                })
                .unwrap_or_default(),
            measured_label: measured
                .as_ref()
                .map(|(s, _)| {
                    format!(
                        "measured: sine of {} {} on the nonlinear model, {} cycles",
                        s.amplitude,
                        input.unit(),
                        s.cycles
                    )
                })
                .unwrap_or_default(),
        };
        hydropos_figures::bode::write_bode_figure(out, &fig)?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

/// One frequency of the sine sweep: the measurement beside the linearisation.
struct SweptPoint {
    freq_hz: f64,
    magnitude: f64,
    phase_deg: f64,
    linear_magnitude: f64,
    linear_phase_deg: f64,
    coherence: f64,
    share: f64,
    /// When the analysed window ends [s].
    t_end: f64,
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

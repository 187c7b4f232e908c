//! `hydropos spectrum`: the amplitude spectrum of one signal of a run or of a measurement
//! over a window, its peaks, and the damped sinusoids fitted to it (matrix pencil); with a
//! scenario, the model's linearised modes at the window's start beside them (issue 22).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::bail;
use clap::Args;
use serde_json::{json, Value};

use super::common::{emit, ParamArgs, SolverArgs, Switch};
use hydropos_core::analysis::modes::{self, friction_name, ModesAt};
use hydropos_core::analysis::spectrum::{self, Analysis, Window, MIN_SAMPLES};
use hydropos_core::limits;
use hydropos_core::measured::Measurement;
use hydropos_core::outputs::{Format, OutputPlan};
use hydropos_core::run::{on_sample, Log, Runner};
use hydropos_core::signals::SignalId;

/// How many peaks are listed.
const PEAKS: usize = 10;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum WindowArg {
    Hann,
    Rect,
}

#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["scenario", "measured"])))]
pub struct SpectrumArgs {
    /// Scenario file (TOML) whose run is analysed.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// A measurement (CSV with the columns of simulate --csv, SI units) to analyse instead.
    #[arg(long, value_name = "FILE.csv")]
    pub measured: Option<PathBuf>,
    /// The signal, by its name in the signal table (z, v_z, p1, p2, p1_minus_p2, …).
    #[arg(long, value_name = "NAME")]
    pub signal: String,
    /// The window's start [s] (default: the run's or the file's start).
    #[arg(long, value_name = "T0", allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// The window's end [s] (default: the run's or the file's end).
    #[arg(long, value_name = "T1", allow_negative_numbers = true)]
    pub to: Option<f64>,
    /// The interval the window is sampled (a run) or resampled (a file) at [s] (default:
    /// 1e-5 for a run, the file's median interval for a file; 1e-6 to 1).
    #[arg(long, value_name = "DT", allow_negative_numbers = true)]
    pub sample_dt: Option<f64>,
    /// The window the samples are weighed with before the transform.
    #[arg(long, value_name = "hann|rect", default_value = "hann")]
    pub window: WindowArg,
    /// Start with the damper connected or not (a scenario; overrides its start).
    #[arg(long, value_name = "on|off")]
    pub damper: Option<Switch>,
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Print JSON instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Write the spectrum as PNG (log-frequency axis; the fitted modes and, for a run, the
    /// model's linearised modes marked).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Write the spectrogram as PNG: the short-time amplitude spectrum over the window (time
    /// on x, frequency on y, level in dB as colour), for a run with the model's lightly
    /// damped modes along it (ζ < 0.5) drawn over it.
    #[arg(long, value_name = "FILE.png")]
    pub spectrogram: Option<PathBuf>,
    /// The spectrogram's segment [s] (its frequency resolution is 1/S; default 0.01).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.01,
        allow_negative_numbers = true,
        requires = "spectrogram"
    )]
    pub segment: f64,
    /// The share of a segment the next one overlaps (0 to 0.95; default 0.75).
    #[arg(
        long,
        value_name = "F",
        default_value_t = 0.75,
        allow_negative_numbers = true,
        requires = "spectrogram"
    )]
    pub overlap: f64,
    /// The spectrogram's highest frequency [Hz] (default: 5000 or the Nyquist frequency,
    /// whichever is lower).
    #[arg(
        long,
        value_name = "HZ",
        allow_negative_numbers = true,
        requires = "spectrogram"
    )]
    pub max_freq: Option<f64>,
}

/// The most segments a spectrogram may hold.
const MAX_SEGMENTS: usize = 5000;

/// The names `--signal` allows.
fn allowed_signals() -> String {
    SignalId::ALL
        .iter()
        .map(|s| s.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The window [from, to] within [lo, hi], refused with what is allowed.
fn window(a: &SpectrumArgs, lo: f64, hi: f64, what: &str) -> anyhow::Result<(f64, f64)> {
    let from = a.from.unwrap_or(lo);
    let to = a.to.unwrap_or(hi);
    for (name, v) in [("--from", from), ("--to", to)] {
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            bail!("{name} {v} s is not allowed: a time in [{lo}, {hi}] s, {what}");
        }
    }
    if to <= from {
        bail!("--to {to} s is not allowed: it must lie after --from {from} s");
    }
    Ok((from, to))
}

pub fn run(a: SpectrumArgs) -> anyhow::Result<()> {
    let Some(signal) = SignalId::from_name(&a.signal) else {
        bail!(
            "--signal `{}` is not allowed: one of {}",
            super::common::escape_controls(&a.signal),
            allowed_signals()
        );
    };
    if let Some(dt) = a.sample_dt {
        limits::sample_dt(dt)?;
    }
    if a.spectrogram.is_some() {
        if !(a.overlap.is_finite() && (0.0..=0.95).contains(&a.overlap)) {
            bail!(
                "--overlap {} is not allowed: a share of the segment in [0, 0.95]",
                a.overlap
            );
        }
        if !(a.segment.is_finite() && a.segment > 0.0) {
            bail!(
                "--segment {} s is not allowed: a positive duration in seconds",
                a.segment
            );
        }
        if let Some(f) = a.max_freq {
            if !(f.is_finite() && f > 0.0) {
                bail!("--max-freq {f} Hz is not allowed: a positive frequency");
            }
        }
    }
    if a.plot.is_some() || a.spectrogram.is_some() {
        // checked against the inputs before anything is read or run
        let mut plan = OutputPlan::new();
        if let Some(p) = &a.scenario {
            plan.input("--scenario", p);
        }
        if let Some(p) = &a.measured {
            plan.input("--measured", p);
        }
        if let Some(p) = &a.params.params {
            plan.input("--params", p);
        }
        if let Some(out) = &a.plot {
            plan.output("--plot", out, Format::PNG);
        }
        if let Some(out) = &a.spectrogram {
            plan.output("--spectrogram", out, Format::PNG);
        }
        plan.check()?;
    }
    let win = match a.window {
        WindowArg::Hann => Window::Hann,
        WindowArg::Rect => Window::Rect,
    };
    let mut run_for_modes = None;
    let (from, to, dt, y, model) = if let Some(path) = &a.scenario {
        let config = a.solver.config()?;
        let params = a.params.load()?;
        let sc = super::simulate::load_scenario(path, a.damper, None)?;
        let what = format!("the run of `{}`", path.display());
        let (from, to) = window(&a, 0.0, sc.duration, &what)?;
        let dt = a.sample_dt.unwrap_or(1e-5);
        check_count(from, to, dt)?;
        let mut y = Vec::new();
        let mut runner = Runner::for_scenario(params.clone(), &sc, config, Some(dt))?;
        // the grid's samples in the window (the run's own sampling: no interpolation here)
        runner.advance_to(
            to,
            None,
            &mut on_sample(|s| {
                if s.t >= from - 1e-12 && s.t <= to + 1e-12 {
                    y.push(signal.read(&s.state));
                }
                Ok(())
            }),
        )?;
        let mut at = Runner::for_scenario(params.clone(), &sc, config, None)?;
        at.advance_to(from, None, &mut Log::default())?;
        let m = modes::modes_at(at.model(), &at.snapshot())?;
        run_for_modes = Some((params, sc, config));
        (from, to, dt, y, Some(m))
    } else if let Some(path) = &a.measured {
        let m = Measurement::load(path)?;
        let points = match signal {
            SignalId::P1MinusP2 => m.dp_points(),
            s => m.points(s),
        };
        let Some(points) = points else {
            let has: Vec<&str> = m.signals().iter().map(|s| s.name()).collect();
            bail!(
                "--signal {}: `{}` has no such column; it has t and {} (p1_minus_p2 also from p1 and p2)",
                signal.name(),
                path.display(),
                has.join(", ")
            );
        };
        let (t, v): (Vec<f64>, Vec<f64>) = points.into_iter().unzip();
        let (lo, hi) = (
            t.first().copied().unwrap_or(0.0),
            t.last().copied().unwrap_or(0.0),
        );
        let (from, to) = window(&a, lo, hi, &format!("the span of `{}`", path.display()))?;
        let dt = match a.sample_dt {
            Some(dt) => dt,
            None => median_interval(&t).unwrap_or(1e-3),
        };
        check_count(from, to, dt)?;
        (from, to, dt, spectrum::resample(&t, &v, from, to, dt), None)
    } else {
        bail!("give the signal's source: --scenario FILE or --measured FILE.csv");
    };
    if y.len() < MIN_SAMPLES {
        bail!(
            "the window from --from {from} s to --to {to} s holds {} samples every \
             --sample-dt {dt} s: at least {MIN_SAMPLES} are needed (a longer window or a \
             smaller --sample-dt)",
            y.len()
        );
    }
    // the spectrogram's arguments checked before the output is printed
    let stft = match &a.spectrogram {
        Some(_) => Some(short_time(&a, &y, dt, from, win)?),
        None => None,
    };
    let an = spectrum::analyse(&y, dt, win, PEAKS);
    let text = if a.json {
        format!(
            "{}\n",
            to_json(signal, from, to, dt, win, &an, model.as_ref())
        )
    } else {
        tables(signal, from, to, dt, win, y.len(), &an, model.as_ref())
    };
    emit(&text)?;
    if let Some(out) = &a.plot {
        // drawn in the signal's display unit (MPa, mm), as the window shows it
        let sig = signal.signal();
        let fig = hydropos_figures::spectrum::SpectrumFigure {
            title: format!(
                "spectrum of {} from {from} s to {to} s ({} window)",
                sig.label,
                win.name()
            ),
            y_label: format!("amplitude [{}]", sig.display.symbol),
            freq_hz: an.spectrum.freq_hz.clone(),
            amplitude: an
                .spectrum
                .amplitude
                .iter()
                .map(|&a| sig.display.from_si(a))
                .collect(),
            fitted: an.fit.modes.iter().map(|m| m.freq_hz).collect(),
            model: model
                .iter()
                .flat_map(|m| m.modes.iter().filter(|x| x.im > 0.0))
                .map(|x| (x.freq_hz, x.name.clone()))
                .collect(),
        };
        hydropos_figures::spectrum::write_spectrum_figure(out, &fig)?;
        eprintln!("wrote {}", out.display());
    }
    if let (Some(out), Some(sg)) = (&a.spectrogram, stft) {
        let modes = match run_for_modes {
            Some((params, sc, config)) => modes_along(params, &sc, config, &sg.t)?,
            None => Vec::new(),
        };
        let sig = signal.signal();
        let nyquist = 0.5 / dt;
        let fig = hydropos_figures::spectrogram::SpectrogramFigure {
            title: format!(
                "spectrogram of {} from {from} s to {to} s ({} s {} segments, {:.0} % overlap)",
                sig.label,
                a.segment,
                win.name(),
                100.0 * a.overlap
            ),
            unit: sig.display.symbol.to_string(),
            f_max: a.max_freq.unwrap_or(5000.0).min(nyquist),
            t: sg.t,
            freq_hz: sg.freq_hz,
            amplitude: sg
                .amplitude
                .iter()
                .map(|r| r.iter().map(|&v| sig.display.from_si(v)).collect())
                .collect(),
            modes,
        };
        hydropos_figures::spectrogram::write_spectrogram_figure(out, &fig)?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

/// The short-time spectrum of the window's samples, its segment and overlap checked.
fn short_time(
    a: &SpectrumArgs,
    y: &[f64],
    dt: f64,
    from: f64,
    win: Window,
) -> anyhow::Result<spectrum::Spectrogram> {
    let seg = (a.segment / dt).round();
    if seg < MIN_SAMPLES as f64 || seg > y.len() as f64 {
        bail!(
            "--segment {} s is not allowed: {seg} samples every {dt} s; between {MIN_SAMPLES} \
             samples ({} s) and the window's {} samples ({} s)",
            a.segment,
            MIN_SAMPLES as f64 * dt,
            y.len(),
            y.len() as f64 * dt
        );
    }
    let seg = seg as usize;
    let hop = ((seg as f64 * (1.0 - a.overlap)).round() as usize).max(1);
    let n = (y.len() - seg) / hop + 1;
    if n > MAX_SEGMENTS {
        bail!(
            "--overlap {}: {n} segments of --segment {} s, at most {MAX_SEGMENTS} (a smaller \
             --overlap, a longer --segment or a shorter window)",
            a.overlap,
            a.segment
        );
    }
    Ok(spectrum::spectrogram(y, dt, from, seg, hop, win))
}

/// The model's lightly damped oscillating modes (ζ < 0.5) at the segments' centres, each
/// track of at least 3 instants as a label and its (t, f) points.
fn modes_along(
    params: hydropos_core::model::Params,
    sc: &hydropos_core::scenario::Scenario,
    config: hydropos_core::sim::SimConfig,
    times: &[f64],
) -> anyhow::Result<Vec<hydropos_figures::spectrogram::ModeLine>> {
    let mut runner = Runner::for_scenario(params, sc, config, None)?;
    let row = modes::along(&mut runner, times)?;
    let mut tracks: std::collections::BTreeMap<usize, hydropos_figures::spectrogram::ModeLine> =
        std::collections::BTreeMap::new();
    for r in &row {
        for (m, id) in r.at.modes.iter().zip(&r.tracks) {
            if m.im > 0.0 && m.zeta < 0.5 {
                let e = tracks
                    .entry(*id)
                    .or_insert_with(|| (String::new(), Vec::new()));
                e.0 = m.name.clone();
                e.1.push((r.at.t, m.freq_hz));
            }
        }
    }
    Ok(tracks
        .into_values()
        .filter(|(_, p)| p.len() >= 3)
        .map(|(name, p)| (format!("model: {name}"), p))
        .collect())
}

/// Refuses a window that would hold more samples than a CSV may.
fn check_count(from: f64, to: f64, dt: f64) -> anyhow::Result<()> {
    limits::rows("the window", to - from, dt, limits::MAX_ROWS)
}

fn median_interval(t: &[f64]) -> Option<f64> {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(f64::total_cmp);
    d.get(d.len() / 2).copied().filter(|v| *v > 0.0)
}

fn to_json(
    signal: SignalId,
    from: f64,
    to: f64,
    dt: f64,
    win: Window,
    an: &Analysis,
    model: Option<&ModesAt>,
) -> Value {
    let peaks: Vec<Value> = an
        .peaks
        .iter()
        .map(|p| json!({"freq_hz": p.freq_hz, "amplitude": p.amplitude}))
        .collect();
    let fitted: Vec<Value> = an
        .fit
        .modes
        .iter()
        .map(|m| json!({"freq_hz": m.freq_hz, "zeta": m.zeta, "amplitude": m.amplitude, "phase": m.phase}))
        .collect();
    let mut v = json!({
        "signal": signal.name(),
        "unit": signal.unit(),
        "from": from,
        "to": to,
        "sample_dt": dt,
        "window": win.name(),
        "freq_hz": an.spectrum.freq_hz,
        "amplitude": an.spectrum.amplitude,
        "peaks": peaks,
        "modes": fitted,
        "order": an.fit.order,
        "fit_sample_dt": an.fit.dt,
    });
    if let (Some(m), Some(o)) = (model, v.as_object_mut()) {
        let lin: Vec<Value> = m
            .modes
            .iter()
            .filter(|x| x.im > 0.0)
            .map(|x| json!({"freq_hz": x.freq_hz, "zeta": x.zeta, "name": x.name}))
            .collect();
        o.insert(
            "model_modes".into(),
            json!({"t": m.t, "friction": friction_name(m.friction), "damper": m.damper, "modes": lin}),
        );
    }
    v
}

#[allow(clippy::too_many_arguments)]
fn tables(
    signal: SignalId,
    from: f64,
    to: f64,
    dt: f64,
    win: Window,
    n: usize,
    an: &Analysis,
    model: Option<&ModesAt>,
) -> String {
    let unit = signal.unit();
    let mut s = format!(
        "spectrum of {} [{unit}] from {from} s to {to} s: {n} samples every {dt} s, {} window, detrended\n",
        signal.name(),
        win.name()
    );
    let _ = writeln!(
        s,
        "\npeaks (largest first):\n{:>12}  {:>14}",
        "f [Hz]",
        format!("amplitude [{unit}]")
    );
    for p in &an.peaks {
        let _ = writeln!(s, "{:>12.2}  {:>14.4e}", p.freq_hz, p.amplitude);
    }
    let _ = writeln!(
        s,
        "\ndamped modes fitted (matrix pencil, order {}{}; drift and noise left out):\n{:>12}  {:>8}  {:>14}  {:>11}",
        an.fit.order,
        if an.fit.dt > dt {
            format!(", on block means every {} s", an.fit.dt)
        } else {
            String::new()
        },
        "f [Hz]",
        "zeta",
        format!("amplitude [{unit}]"),
        "phase [rad]"
    );
    for m in &an.fit.modes {
        let _ = writeln!(
            s,
            "{:>12.2}  {:>8.4}  {:>14.4e}  {:>11.3}",
            m.freq_hz, m.zeta, m.amplitude, m.phase
        );
    }
    if let Some(m) = model {
        let _ = writeln!(
            s,
            "\nthe model's linearised oscillating modes at t = {} s (piston {}, damper {}):\n{:>12}  {:>8}  name",
            m.t,
            friction_name(m.friction),
            if m.damper { "on" } else { "off" },
            "f [Hz]",
            "zeta"
        );
        for x in m.modes.iter().filter(|x| x.im > 0.0) {
            let _ = writeln!(s, "{:>12.2}  {:>8.4}  {}", x.freq_hz, x.zeta, x.name);
        }
    }
    s
}

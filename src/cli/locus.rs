//! `hydropos modes --at T --vary NAME=LO:HI:N[:log]`: the root locus at one instant of a run
//! (issue 22, item 3), as CSV, JSON and a pole map.

use std::fmt::Write as _;

use anyhow::bail;
use serde_json::{json, Value};

use super::modes::{instant_json, ModesArgs};
use hydropos_core::analysis::modes::locus::{self, modes_with, LocusPoint, Varied};
use hydropos_core::analysis::modes::{friction_name, ModesAt};
use hydropos_core::model::params::{ParamId, PARAM_SPECS};
use hydropos_core::model::{CylinderModel, Params};
use hydropos_core::sim::Snapshot;

/// The most values one locus may hold.
pub const MAX_VALUES: usize = 1000;

/// A parsed `--vary`: what, the values (SI), spaced evenly in log or not.
#[derive(Debug, Clone, PartialEq)]
pub struct VaryArg {
    pub varied: Varied,
    pub values: Vec<f64>,
    pub log: bool,
}

/// What `--vary` allows, for the messages.
fn forms() -> String {
    let names: Vec<&str> = PARAM_SPECS.iter().map(|s| s.name).collect();
    format!(
        "give NAME=LO:HI:N (N >= 2 values from LO to HI, LO < HI), NAME=LO:HI:N:log (LO > 0), \
         or `damper` (off and on); NAME one of {}",
        names.join(", ")
    )
}

/// Parses `--vary ARG` and checks every value against the parameter's rule in `params`.
pub fn parse_vary(arg: &str, params: &Params) -> anyhow::Result<VaryArg> {
    let shown = super::common::escape_controls(arg);
    let (name, rhs) = match arg.split_once('=') {
        Some((n, r)) => (n.trim(), Some(r.trim())),
        None => (arg.trim(), None),
    };
    if name == "damper" {
        if rhs.is_some_and(|r| r != "off:on") {
            bail!("--vary {shown}: the damper varies as `damper` (off, then on) only");
        }
        return Ok(VaryArg {
            varied: Varied::Damper,
            values: vec![0.0, 1.0],
            log: false,
        });
    }
    let Some(id) = ParamId::from_name(name) else {
        bail!("--vary {shown}: unknown parameter `{name}`; {}", forms());
    };
    let Some(rhs) = rhs else {
        bail!("--vary {shown}: no range; {}", forms());
    };
    let parts: Vec<&str> = rhs.split(':').map(str::trim).collect();
    let (lo, hi, n, log) = match parts.as_slice() {
        [lo, hi, n] => (*lo, *hi, *n, false),
        [lo, hi, n, "log"] => (*lo, *hi, *n, true),
        _ => bail!("--vary {shown}: `{rhs}` is not a range; {}", forms()),
    };
    let num = |s: &str, what: &str| -> anyhow::Result<f64> {
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => bail!("--vary {shown}: {what} `{s}` is not a finite number"),
        }
    };
    let (lo, hi) = (num(lo, "LO")?, num(hi, "HI")?);
    let Ok(n) = n.parse::<usize>() else {
        bail!("--vary {shown}: N `{n}` must be a whole number of values, 2 to {MAX_VALUES}");
    };
    if !(2..=MAX_VALUES).contains(&n) {
        bail!("--vary {shown}: N = {n} is not allowed: 2 to {MAX_VALUES} values");
    }
    if lo >= hi {
        bail!("--vary {shown}: LO = {lo} must be below HI = {hi}");
    }
    if log && lo <= 0.0 {
        bail!("--vary {shown}: a log range needs LO > 0 (got {lo})");
    }
    let values: Vec<f64> = (0..n)
        .map(|k| {
            let u = k as f64 / (n - 1) as f64;
            match k {
                0 => lo,
                k if k == n - 1 => hi,
                _ if log => (lo.ln() + u * (hi.ln() - lo.ln())).exp(),
                _ => lo + u * (hi - lo),
            }
        })
        .collect();
    // every value refused before the run, with the rule it breaks
    for &v in [lo, hi].iter() {
        let mut p = params.clone();
        if let Err(e) = p.set_scalar(id.name(), v) {
            bail!("--vary {shown}: {}", e.message);
        }
    }
    Ok(VaryArg {
        varied: Varied::Param(id),
        values,
        log,
    })
}

/// The locus at the runner's snapshot, printed (CSV or JSON) and drawn.
pub fn run(
    a: &ModesArgs,
    v: &VaryArg,
    model: &CylinderModel,
    snap: &Snapshot,
) -> anyhow::Result<()> {
    let points = locus::locus(model, snap, v.varied, &v.values)?;
    let paper_value = v.varied.value_in(model, snap);
    let paper = modes_with(model, snap, v.varied, paper_value)?;
    let text = if a.json {
        format!("{}\n", to_json(v, paper_value, &paper, &points, snap))
    } else {
        csv(v, &points)
    };
    super::common::emit(&text)?;
    if let Some(out) = &a.plot {
        let fig = figure(a, v, paper_value, &paper, &points, snap);
        hydropos_figures::locus::write_locus_figure(out, &fig)?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

fn to_json(
    v: &VaryArg,
    paper_value: f64,
    paper: &ModesAt,
    points: &[LocusPoint],
    snap: &Snapshot,
) -> Value {
    let pts: Vec<Value> = points
        .iter()
        .map(|p| {
            let mut j = instant_json(&p.at, Some(&p.tracks));
            if let Some(o) = j.as_object_mut() {
                o.remove("t");
                o.insert("value".into(), json!(p.value));
            }
            j
        })
        .collect();
    json!({
        "t": snap.t,
        "friction": friction_name(snap.friction),
        "damper": snap.controls.damper,
        "vary": {
            "name": v.varied.name(),
            "unit": v.varied.unit(),
            "values": v.values,
            "log": v.log,
        },
        "paper_value": paper_value,
        "paper": instant_json(paper, None)["modes"],
        "points": pts,
    })
}

/// One line per value and mode: `value,track,friction,damper,re,im,freq_hz,zeta,tau_s,
/// dominant,name`.
fn csv(v: &VaryArg, points: &[LocusPoint]) -> String {
    let mut s = format!(
        "{},track,friction,damper,re,im,freq_hz,zeta,tau_s,dominant,name\n",
        v.varied.name()
    );
    for p in points {
        for (m, id) in p.at.modes.iter().zip(&p.tracks) {
            let _ = writeln!(
                s,
                "{},{id},{},{},{:.9e},{:.9e},{:.6e},{:.6e},{:.6e},{},{}",
                p.value,
                friction_name(p.at.friction),
                p.at.damper,
                m.re,
                m.im,
                m.freq_hz,
                m.zeta,
                m.tau_s,
                m.dominant().unwrap_or(""),
                m.name
            );
        }
    }
    s
}

/// A frequency for a label: "1.90 kHz", "114 Hz", "6.5 Hz".
fn hz(f: f64) -> String {
    if f >= 1000.0 {
        format!("{:.2} kHz", f / 1000.0)
    } else if f >= 100.0 {
        format!("{f:.0} Hz")
    } else {
        format!("{f:.1} Hz")
    }
}

fn figure(
    a: &ModesArgs,
    v: &VaryArg,
    paper_value: f64,
    paper: &ModesAt,
    points: &[LocusPoint],
    snap: &Snapshot,
) -> hydropos_figures::locus::LocusFigure {
    use hydropos_figures::locus::{fmt_value, LocusFigure, LocusPole};
    let (label, show): (String, Box<dyn Fn(f64) -> f64>) = match v.varied {
        Varied::Param(id) => match id.display_unit() {
            Some(u) => (
                format!("{} [{}]", id.name(), u.symbol),
                Box::new(move |x| u.from_si(x)),
            ),
            None => (
                format!("{} [{}]", id.name(), id.spec().unit),
                Box::new(|x| x),
            ),
        },
        Varied::Damper => ("damper".into(), Box::new(|x| x)),
    };
    let poles = points
        .iter()
        .enumerate()
        .flat_map(|(k, p)| {
            p.at.modes
                .iter()
                .zip(&p.tracks)
                .map(move |(m, t)| LocusPole {
                    value: k,
                    track: *t,
                    re: m.re,
                    im: m.im,
                })
        })
        .collect();
    let paper_marks = paper
        .modes
        .iter()
        .map(|m| {
            let l = (m.im > 0.0).then(|| format!("{} ζ {:.2} {}", hz(m.freq_hz), m.zeta, m.name));
            (m.re, m.im, l)
        })
        .collect();
    let paper_label = match v.varied {
        Varied::Param(_) => format!(
            "the given value, {label} = {}",
            fmt_value(show(paper_value))
        ),
        Varied::Damper => format!(
            "the run's damper ({})",
            if paper_value != 0.0 { "on" } else { "off" }
        ),
    };
    LocusFigure {
        title: format!(
            "root locus over {} at t = {} s of {} (piston {})",
            v.varied.name(),
            snap.t,
            a.scenario.display(),
            friction_name(snap.friction)
        ),
        param_label: label,
        values: v.values.iter().map(|&x| show(x)).collect(),
        poles,
        value_labels: match v.varied {
            Varied::Damper => vec!["off".into(), "on".into()],
            Varied::Param(_) => Vec::new(),
        },
        log: v.log,
        paper: paper_marks,
        paper_label,
    }
}

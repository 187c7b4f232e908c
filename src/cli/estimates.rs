//! `hydropos modes --at T --estimates`: four estimates of the main mode side by side, the
//! positioning loop's damping from z about its target, and a stick–slip limit cycle found in
//! the event stream (issue 22, item 4).

use std::fmt::Write as _;

use anyhow::bail;
use serde_json::{json, Value};

use super::modes::ModesArgs;
use hydropos_core::analysis::estimates::{
    self, hydraulic_natural, log_decrement, log_decrement_of, HydraulicNatural, LogDecrement,
    StickSlipCycle,
};
use hydropos_core::analysis::modes::{friction_name, Mode, ModesAt};
use hydropos_core::analysis::spectrum::{self, Window, MIN_SAMPLES};
use hydropos_core::model::{CylinderModel, Params};
use hydropos_core::run::events::ModelEvent;
use hydropos_core::run::sink::{Sink, SinkError};
use hydropos_core::run::Runner;
use hydropos_core::scenario::Scenario;
use hydropos_core::signals::SignalId;
use hydropos_core::sim::{SimConfig, Snapshot};

/// The run's samples from T on: the signal, z, and the events of the whole run.
struct Collect {
    from: f64,
    signal: SignalId,
    t: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    events: Vec<ModelEvent>,
}

impl Sink for Collect {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        if s.t >= self.from - 1e-12 {
            self.t.push(s.t);
            self.y.push(self.signal.read(&s.state));
            self.z.push(s.state.z);
        }
        Ok(())
    }
    fn model_event(&mut self, e: &ModelEvent) {
        self.events.push(e.clone());
    }
}

/// The sampling of the run the estimates read \[s\].
const DT: f64 = 1e-5;

/// The oscillating mode with the largest share of the chambers and the piston (p1, p2, v_z):
/// the mode the textbook ω_h describes.
fn chamber_mode(at: &ModesAt) -> Option<&Mode> {
    let share = |m: &Mode| {
        m.participation
            .iter()
            .filter(|(s, _)| matches!(*s, "p1" | "p2" | "v_z"))
            .map(|p| p.1)
            .sum::<f64>()
    };
    at.modes
        .iter()
        .filter(|m| m.im > 0.0)
        .max_by(|a, b| share(a).total_cmp(&share(b)))
}

/// The positioning loop's decay of z about the target.
struct Loop {
    target: Option<(u8, f64)>,
    crossings: usize,
    decrement: Option<LogDecrement>,
}

#[allow(clippy::too_many_arguments)]
pub fn run(
    a: &ModesArgs,
    params: &Params,
    scenario: &Scenario,
    config: SimConfig,
    model: &CylinderModel,
    snap: &Snapshot,
    at: &ModesAt,
) -> anyhow::Result<()> {
    let signal = match SignalId::from_name(&a.signal) {
        Some(s) => s,
        None => bail!(
            "--signal `{}` is not allowed: one of {}",
            super::common::escape_controls(&a.signal),
            SignalId::ALL
                .iter()
                .map(|s| s.name())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let w = a.window;
    if !(w.is_finite() && w > 0.0) {
        bail!("--window {w} s is not allowed: a positive duration in seconds");
    }
    let t = snap.t;
    let to = (t + w).min(scenario.duration);
    if ((to - t) / DT).floor() as usize + 1 < MIN_SAMPLES {
        bail!(
            "--window: from --at {t} s to {to} s (the run ends at {} s) there are fewer than \
             {MIN_SAMPLES} samples every {DT} s: an earlier --at or a longer --window",
            scenario.duration
        );
    }
    let mut c = Collect {
        from: t,
        signal,
        t: Vec::new(),
        y: Vec::new(),
        z: Vec::new(),
        events: Vec::new(),
    };
    let mut runner = Runner::for_scenario(params.clone(), scenario, config, Some(DT))?;
    runner.advance_to(scenario.duration, None, &mut c)?;
    let n_win = c.t.iter().take_while(|&&s| s <= to + 1e-12).count();
    let win = &c.y[..n_win];
    let hn = hydraulic_natural(model, snap.state.z);
    let eig = chamber_mode(at);
    let an = spectrum::analyse(win, DT, Window::Rect, 20);
    // the ringing's peak: the largest within a factor 2 of the chamber mode (the run's slow
    // pressure change puts larger ones at the low bins); none where nothing rings near it
    let peak = an
        .peaks
        .iter()
        .find(|p| eig.is_some_and(|m| p.freq_hz > 0.5 * m.freq_hz && p.freq_hz < 2.0 * m.freq_hz))
        .copied();
    let fitted = peak.and_then(|p| {
        an.fit
            .modes
            .iter()
            .min_by(|x, y| {
                (x.freq_hz - p.freq_hz)
                    .abs()
                    .total_cmp(&(y.freq_hz - p.freq_hz).abs())
            })
            .copied()
    });
    let dec = log_decrement(win, DT);
    // z about the target the run ends at
    let target = runner
        .controls()
        .target()
        .map(|tg| (tg.number(), tg.position(runner.params())));
    let lp = match target {
        Some((_, zt)) => {
            let e: Vec<f64> = c.z.iter().map(|z| z - zt).collect();
            let crossings = e
                .windows(2)
                .filter(|p| (p[0] > 0.0) != (p[1] > 0.0))
                .count();
            Loop {
                target,
                crossings,
                decrement: if crossings >= 2 {
                    log_decrement_of(&e, DT)
                } else {
                    None
                },
            }
        }
        None => Loop {
            target: None,
            crossings: 0,
            decrement: None,
        },
    };
    let cycle = estimates::stick_slip_cycle(&c.events);
    let stuck = snap.friction == hydropos_core::model::Friction::Stuck;
    let why = differences(
        &hn,
        eig,
        peak.map(|p| p.freq_hz),
        dec.as_ref(),
        model,
        signal,
        stuck,
    );
    let text = if a.json {
        let v = json!({
            "t": t,
            "friction": friction_name(snap.friction),
            "damper": snap.controls.damper,
            "z": snap.state.z,
            "signal": signal.name(),
            "window": [t, to],
            "hydraulic_natural": {
                "form": "two-chamber: omega_h^2 = E_c A^2 / m (1/V1 + 1/V2)",
                "freq_hz": hn.freq_hz, "zeta": hn.zeta, "v1": hn.v1, "v2": hn.v2, "k_h": hn.k_h,
            },
            "eigenvalue": eig.map(|m| json!({"freq_hz": m.freq_hz, "zeta": m.zeta, "name": m.name})),
            "spectrum_peak": peak.map(|p| json!({
                "freq_hz": p.freq_hz,
                "amplitude": p.amplitude,
                "zeta": fitted.map(|f| f.zeta),
                "fit_freq_hz": fitted.map(|f| f.freq_hz),
            })),
            "log_decrement": dec.as_ref().map(dec_json),
            "differences": why,
            "positioning_loop": loop_json(&lp),
            "stick_slip": cycle.as_ref().map(cycle_json),
        });
        format!("{v}\n")
    } else {
        table(
            a,
            snap,
            signal,
            t,
            to,
            &hn,
            eig,
            peak,
            fitted,
            dec.as_ref(),
            &why,
            &lp,
            cycle.as_ref(),
        )
    };
    super::common::emit(&text)
}

fn dec_json(d: &LogDecrement) -> Value {
    json!({"freq_hz": d.freq_hz, "zeta": d.zeta, "delta": d.delta, "swings": d.swings, "amplitude": d.amplitude})
}

fn loop_json(l: &Loop) -> Value {
    json!({
        "target": l.target.map(|t| t.0),
        "target_z": l.target.map(|t| t.1),
        "crossings": l.crossings,
        "oscillates": l.decrement.is_some(),
        "log_decrement": l.decrement.as_ref().map(dec_json),
    })
}

fn cycle_json(c: &StickSlipCycle) -> Value {
    json!({
        "kind": if c.about_target { "hunting about the target" } else { "stick-slip chatter in one place" },
        "limit_cycle": true,
        "target": c.target,
        "sticks": c.sticks,
        "period_s": c.period_s,
        "amplitude_m": c.amplitude_m,
        "offset_m": c.offset_m,
        "from": c.from,
        "to": c.to,
    })
}

/// Where and why the estimates differ, in a sentence or three.
fn differences(
    hn: &HydraulicNatural,
    eig: Option<&Mode>,
    peak: Option<f64>,
    dec: Option<&LogDecrement>,
    model: &CylinderModel,
    signal: SignalId,
    stuck: bool,
) -> String {
    let mut s = String::new();
    if let Some(m) = eig {
        let piston: f64 = m
            .participation
            .iter()
            .filter(|(s, _)| matches!(*s, "v_z" | "z"))
            .map(|p| p.1)
            .sum();
        let conduits: f64 = m
            .participation
            .iter()
            .filter(|(s, _)| s.starts_with("Q_l") || s.starts_with("p_l"))
            .map(|p| p.1)
            .sum();
        let _ = write!(
            s,
            "the eigenvalue is {:.2}× ω_h: ω_h holds the chambers closed, the piston's mass m on \
             the oil; in the model the supply conduits (I_l = {:.3e} Pa s²/m³) feed the \
             chambers, and this mode is {:.0} % conduit, {:.0} % piston",
            m.freq_hz / hn.freq_hz,
            model.params.I_l,
            (100.0 * conduits).max(0.0),
            (100.0 * piston).max(0.0)
        );
        if stuck {
            s.push_str(
                " — the oil column of the conduit rings on the chamber's capacitance; the \
                 piston is stuck here, friction holds it, and takes no part",
            );
        } else if piston < 0.1 {
            s.push_str(
                " — the oil column of the conduit rings on the chamber's capacitance, not the \
                 piston on the oil (the piston's own mode is the slow positioning loop)",
            );
        }
        s.push_str(". ");
        if let Some(f) = peak {
            let r = f / m.freq_hz;
            if (r - 1.0).abs() <= 0.15 {
                let _ = write!(
                    s,
                    "The spectrum's peak is within {:.0} % of the eigenvalue (its bins are \
                     1/window apart). ",
                    100.0 * (r - 1.0).abs()
                );
            } else {
                let _ = write!(
                    s,
                    "The spectrum's peak is {r:.2}× the eigenvalue: the run's {} in the window \
                     is nonlinear (the orifices' square-root laws, the piston starting or \
                     stopping) and the mode moves as z changes the chambers' volumes, while the \
                     eigenvalue is the linearisation at t only. ",
                    signal.name()
                );
            }
        }
        if let Some(d) = dec {
            let r = d.zeta / m.zeta;
            let _ = write!(
                s,
                "The log decrement's ζ is {r:.2}× the eigenvalue's{}",
                if r > 1.1 {
                    ": it reads the largest swings, which the orifices' square-root laws damp \
                     more than their slope at t says."
                } else if r < 0.9 {
                    ": the swings after t ring on a state that has moved on (the mode's ζ \
                     changes with z and the flows), and the largest swings dominate the fit."
                } else {
                    " (within 10 %)."
                }
            );
        }
    } else {
        s.push_str("the linearisation at t has no oscillating mode.");
    }
    s
}

#[allow(clippy::too_many_arguments)]
fn table(
    a: &ModesArgs,
    snap: &Snapshot,
    signal: SignalId,
    t: f64,
    to: f64,
    hn: &HydraulicNatural,
    eig: Option<&Mode>,
    peak: Option<spectrum::Peak>,
    fitted: Option<spectrum::FittedMode>,
    dec: Option<&LogDecrement>,
    why: &str,
    lp: &Loop,
    cycle: Option<&StickSlipCycle>,
) -> String {
    let mut s = format!(
        "four estimates of the main mode of `{}` at t = {t} s (piston {}, damper {}, z = {:.3} mm):\n",
        a.scenario.display(),
        friction_name(snap.friction),
        if snap.controls.damper { "on" } else { "off" },
        snap.state.z * 1e3
    );
    let _ = writeln!(s, "{:<48} {:>9}  {:>6}  note", "estimate", "f [Hz]", "zeta");
    let row = |s: &mut String, what: &str, f: Option<f64>, z: Option<f64>, note: &str| {
        let f = f.map_or("-".into(), |v| format!("{v:.1}"));
        let z = z.map_or("-".into(), |v| format!("{v:.3}"));
        let _ = writeln!(s, "{what:<48} {f:>9}  {z:>6}  {note}");
    };
    row(
        &mut s,
        "textbook ω_h = √(E_c A²/m · (1/V1 + 1/V2))",
        Some(hn.freq_hz),
        Some(hn.zeta),
        &format!(
            "two-chamber form; V1 = {:.2} cm³, V2 = {:.2} cm³ at z (dead volumes in); ζ from R_v",
            hn.v1 * 1e6,
            hn.v2 * 1e6
        ),
    );
    row(
        &mut s,
        "linearised chamber mode (eigenvalue at t)",
        eig.map(|m| m.freq_hz),
        eig.map(|m| m.zeta),
        &eig.map_or("no oscillating mode".into(), |m| m.name.clone()),
    );
    row(
        &mut s,
        &format!("spectrum peak of {} in [{t}, {to}] s", signal.name()),
        peak.map(|p| p.freq_hz),
        fitted.map(|f| f.zeta),
        &fitted.map_or(
            "no peak within a factor 2 of the mode: nothing rings near it".into(),
            |f| {
                format!(
                    "rect window; ζ of the matrix-pencil mode at {:.1} Hz",
                    f.freq_hz
                )
            },
        ),
    );
    row(
        &mut s,
        &format!("log decrement of {} in [{t}, {to}] s", signal.name()),
        dec.map(|d| d.freq_hz),
        dec.map(|d| d.zeta),
        &dec.map_or("fewer than 3 swings: no ringing to measure".into(), |d| {
            format!(
                "δ = {:.3} per period over {} swings (detrended)",
                d.delta, d.swings
            )
        }),
    );
    let _ = writeln!(s, "\nwhere and why they differ: {why}");
    match (lp.target, &lp.decrement) {
        (Some((n, _)), Some(d)) => {
            let _ = writeln!(
                s,
                "\npositioning loop: z oscillates about target {n} ({} crossings from t on): \
                 {:.2} Hz, ζ {:.3} (log decrement of z − z_target, δ = {:.3}, {} swings)",
                lp.crossings, d.freq_hz, d.zeta, d.delta, d.swings
            );
        }
        (Some((n, _)), None) => {
            let _ = writeln!(
                s,
                "\npositioning loop: z does not oscillate about target {n} from t on (it \
                 crosses it {} time{}): no decay to measure",
                lp.crossings,
                if lp.crossings == 1 { "" } else { "s" }
            );
        }
        (None, _) => {
            s.push_str("\npositioning loop: no target commanded at the run's end\n");
        }
    }
    match cycle {
        Some(c) => {
            let _ = writeln!(
                s,
                "stick-slip: a limit cycle (not a mode: the linearisation cannot predict it), {}: \
                 {} sticks from {:.4} s to {:.4} s, period {:.3} ms, amplitude {:.3} mm, \
                 {:.3} mm from the target on average",
                if c.about_target {
                    "hunting about the target"
                } else {
                    "chatter in one place"
                },
                c.sticks,
                c.from,
                c.to,
                c.period_s * 1e3,
                c.amplitude_m * 1e3,
                c.offset_m * 1e3
            );
        }
        None => s.push_str(
            "stick-slip: no limit cycle (fewer than 3 sticks in a row that slip again)\n",
        ),
    }
    s
}

//! `hydropos modes`: the linearised modes of the model at one instant of a scenario, or at a
//! row of instants along it, each mode followed by continuity (issue 22).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::bail;
use clap::Args;
use serde_json::{json, Value};

use super::common::{emit, ParamArgs, SolverArgs, Switch};
use hydropos_core::analysis::modes::{self, friction_name, Mode, ModesAt, Tracked};
use hydropos_core::outputs::{Format, OutputPlan};
use hydropos_core::run::{Log, Runner};

/// The most instants one `--from … --to … --every …` row may hold.
pub const MAX_INSTANTS: usize = 100_000;

#[derive(Debug, Args)]
pub struct ModesArgs {
    /// Scenario file (TOML), e.g. assets/scenarios/paper_damper.toml.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// Simulated time [s] of the linearisation, in [0, the scenario's duration]; the state
    /// after the events at T.
    #[arg(long, value_name = "T", allow_negative_numbers = true, conflicts_with_all = ["from", "to", "every"])]
    pub at: Option<f64>,
    /// The first instant of a row of instants along the run [s] (with --to and --every).
    #[arg(long, value_name = "T0", allow_negative_numbers = true, requires_all = ["to", "every"])]
    pub from: Option<f64>,
    /// The last instant of the row [s].
    #[arg(long, value_name = "T1", allow_negative_numbers = true, requires_all = ["from", "every"])]
    pub to: Option<f64>,
    /// The interval between the row's instants [s]; the row is printed as CSV (or JSON with
    /// --json), each mode with the id of its track.
    #[arg(long, value_name = "DT", allow_negative_numbers = true, requires_all = ["from", "to"])]
    pub every: Option<f64>,
    /// Start with the damper connected or not (overrides the scenario's start).
    #[arg(long, value_name = "on|off")]
    pub damper: Option<Switch>,
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
    /// The root locus at --at: the modes as one parameter varies, NAME=LO:HI:N (N values,
    /// evenly spaced; NAME=LO:HI:N:log evenly in log), NAME any parameter of the table
    /// (R_td, C_a, m, E_c, R_l, …), or `damper` (off and on). The state is the run's at T;
    /// printed as CSV (or JSON with --json), one line per value and mode.
    #[arg(long, value_name = "NAME=LO:HI:N[:log]", requires = "at")]
    pub vary: Option<String>,
    /// Draw the root locus as a PNG (with --vary): the poles in the complex plane on
    /// symmetric-log axes, coloured by the value, the paper's value ringed.
    #[arg(long, value_name = "FILE.png", requires = "vary")]
    pub plot: Option<PathBuf>,
    /// Four estimates of the main mode at --at side by side (the textbook ω_h, the
    /// eigenvalue, the spectrum's peak and the log decrement of --signal over --window after
    /// T), the positioning loop's damping from z about its target, and a stick–slip limit
    /// cycle if the run's events hold one.
    #[arg(long, requires = "at", conflicts_with = "vary")]
    pub estimates: bool,
    /// The signal the spectrum and the log decrement read (with --estimates).
    #[arg(
        long,
        value_name = "NAME",
        default_value = "p1_minus_p2",
        requires = "estimates"
    )]
    pub signal: String,
    /// The span after --at they read [s] (with --estimates).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 0.02,
        allow_negative_numbers = true,
        requires = "estimates"
    )]
    pub window: f64,
    /// Print JSON instead of a table (one instant) or CSV (a row).
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: ModesArgs) -> anyhow::Result<()> {
    let config = a.solver.config()?;
    let params = a.params.load()?;
    let vary = match &a.vary {
        Some(arg) => Some(super::locus::parse_vary(arg, &params)?),
        None => None,
    };
    if let Some(out) = &a.plot {
        // checked against the inputs before anything is run
        let mut plan = OutputPlan::new();
        plan.input("--scenario", &a.scenario);
        if let Some(p) = &a.params.params {
            plan.input("--params", p);
        }
        plan.output("--plot", out, Format::PNG);
        plan.check()?;
    }
    let scenario = super::simulate::load_scenario(&a.scenario, a.damper, None)?;
    let d = scenario.duration;
    let within = |name: &str, t: f64| -> anyhow::Result<()> {
        match hydropos_core::export::instant_problem(name, t, d, &a.scenario) {
            Some(why) => bail!("{why}"),
            None => Ok(()),
        }
    };
    let times = match (a.at, a.from, a.to, a.every) {
        (Some(t), None, None, None) => {
            within("--at", t)?;
            vec![t]
        }
        (None, Some(t0), Some(t1), Some(dt)) => {
            within("--from", t0)?;
            within("--to", t1)?;
            if t1 < t0 {
                bail!("--to {t1} s is not allowed: it must not lie before --from {t0} s");
            }
            if !(dt.is_finite() && dt > 0.0) {
                bail!("--every {dt} s is not allowed: a positive interval in seconds");
            }
            let n = (t1 - t0) / dt + 1.0;
            if n > MAX_INSTANTS as f64 {
                bail!(
                    "--every {dt} s is not allowed: from {t0} s to {t1} s it makes {n:.3e} \
                     instants, at most {MAX_INSTANTS} (a larger --every or a shorter range)"
                );
            }
            modes::instants(t0, t1, dt)
        }
        _ => bail!(
            "give the instant: --at T, or a row of instants --from T0 --to T1 --every DT \
             (times in [0, {d}] s, the run of `{}`)",
            a.scenario.display()
        ),
    };
    let params_for_estimates = params.clone();
    let mut runner = Runner::for_scenario(params, &scenario, config, None)?;
    if let [t] = times[..] {
        runner.advance_to(t, None, &mut Log::default())?;
        if let Some(v) = &vary {
            return super::locus::run(&a, v, runner.model(), &runner.snapshot());
        }
        let at = modes::modes_at(runner.model(), &runner.snapshot())?;
        if a.estimates {
            let (model, snap) = (runner.model().clone(), runner.snapshot());
            return super::estimates::run(
                &a,
                &params_for_estimates,
                &scenario,
                config,
                &model,
                &snap,
                &at,
            );
        }
        let text = if a.json {
            format!("{}\n", instant_json(&at, None))
        } else {
            table(&at, &a.scenario.display().to_string())
        };
        return emit(&text);
    }
    let row = modes::along(&mut runner, &times)?;
    let text = if a.json {
        let instants: Vec<Value> = row
            .iter()
            .map(|r| instant_json(&r.at, Some(&r.tracks)))
            .collect();
        format!(
            "{}\n",
            json!({
                "from": times.first(),
                "to": times.last(),
                "every": a.every,
                "instants": instants,
            })
        )
    } else {
        csv(&row)
    };
    emit(&text)
}

pub(super) use hydropos_core::export::instant_json;

/// The largest shares, "p1 0.50, Q_l1 0.47".
fn top_shares(m: &Mode, n: usize) -> String {
    let mut p = m.participation.clone();
    p.sort_by(|a, b| b.1.total_cmp(&a.1));
    p.iter()
        .take(n)
        .map(|(s, v)| format!("{s} {v:.2}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The table of the modes at one instant, slowest first.
fn table(at: &ModesAt, scenario: &str) -> String {
    let mut s = format!(
        "modes of `{scenario}` at t = {} s (piston {}, damper {}), slowest first:\n",
        at.t,
        friction_name(at.friction),
        if at.damper { "on" } else { "off" }
    );
    let _ = writeln!(
        s,
        "{:>3}  {:>12}  {:>12}  {:>9}  {:>6}  {:>11}  {:<42} participation (largest)",
        "#", "re [1/s]", "im [1/s]", "f [Hz]", "zeta", "tau [ms]", "name"
    );
    for (k, m) in at.modes.iter().enumerate() {
        let _ = writeln!(
            s,
            "{:>3}  {:>12.5e}  {:>12.5e}  {:>9.2}  {:>6.3}  {:>11.4e}  {:<42} {}",
            k + 1,
            m.re,
            m.im,
            m.freq_hz,
            m.zeta,
            m.tau_s * 1e3,
            m.name,
            top_shares(m, 3)
        );
    }
    s
}

/// A time without float noise (0.013, not 0.013000000000000001): the row's instants are
/// from + k·every.
pub(super) fn fmt_t(t: f64) -> String {
    let r = format!("{t:.12}");
    let r = r.trim_end_matches('0').trim_end_matches('.');
    if r.is_empty() || r == "-" {
        "0".into()
    } else {
        r.to_string()
    }
}

/// The row of instants as CSV, one line per mode and instant.
fn csv(row: &[Tracked]) -> String {
    let mut s = String::from("t,track,friction,damper,re,im,freq_hz,zeta,tau_s,dominant,name\n");
    for r in row {
        for (m, id) in r.at.modes.iter().zip(&r.tracks) {
            let _ = writeln!(
                s,
                "{},{id},{},{},{:.9e},{:.9e},{:.6e},{:.6e},{:.6e},{},{}",
                fmt_t(r.at.t),
                friction_name(r.at.friction),
                r.at.damper,
                m.re,
                m.im,
                m.freq_hz,
                m.zeta,
                m.tau_s,
                m.dominant().unwrap_or(""),
                // names hold no commas; a quote keeps the CSV whole should one ever do
                if m.name.contains(',') {
                    format!("\"{}\"", m.name.replace('"', "\"\""))
                } else {
                    m.name.clone()
                }
            );
        }
    }
    s
}

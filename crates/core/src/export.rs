//! What the command line prints and writes of a run, for every front end that gives it:
//! `simulate`'s CSV rows and JSON moves, `sweep`'s CSV, `modes`' JSON, and the loading of a
//! scenario and a parameter set with their overrides. The command line and the Python module
//! (crates/python) both call these, so a trajectory, a move or a message is the same in each.

use std::path::Path;

use serde_json::{json, Value};

use crate::analysis::modes::{friction_name, Mode, ModesAt};
use crate::analysis::paper::ROWS;
use crate::model::params::PAPER_TOML;
use crate::model::Params;
use crate::scenario::moves::{Move, Outcome, ReportedFactors};
use crate::scenario::{Scenario, ScenarioError};
use crate::signals;
use crate::sim::Snapshot;
use crate::study::run::Row;
use crate::study::vary::Plan;

/// The parameter set of a file (default: the paper's, assets/params/paper.toml) with
/// `KEY=VALUE` overrides, validated.
pub fn load_params(
    path: Option<&Path>,
    set: &[String],
) -> Result<Params, crate::model::params::ParamError> {
    match path {
        Some(path) => Params::load(path, set),
        None => Params::from_toml_str(PAPER_TOML, "assets/params/paper.toml", set),
    }
}

/// A scenario file with the command line's overrides of its start's damper and its duration.
pub fn load_scenario(
    path: &Path,
    damper: Option<bool>,
    duration: Option<f64>,
) -> Result<Scenario, ScenarioError> {
    let mut sc = Scenario::load(path)?;
    if let Some(d) = duration {
        sc = sc.with_duration(d, "--duration")?;
    }
    if let Some(d) = damper {
        sc.damper = d;
    }
    Ok(sc)
}

/// One CSV row of a snapshot: `t`, then the columns of [`signals::csv_header`] (SI).
pub fn csv_row(s: &Snapshot) -> String {
    use std::fmt::Write as _;
    let mut row = fmt_t(s.t);
    for c in signals::csv_columns() {
        // Writing to a String cannot fail.
        let _ = write!(row, ",{:.12e}", (c.read)(&s.state));
    }
    row
}

/// A time as the CSVs print it.
pub fn fmt_t(t: f64) -> String {
    // Grid times print without float noise (0.0001, not 0.00010000000000000002).
    let r = format!("{:.10}", t);
    let r = r.trim_end_matches('0').trim_end_matches('.');
    if r.is_empty() {
        "0".into()
    } else {
        r.to_string()
    }
}

/// A move as the JSON of `simulate` and `sweep` writes it.
#[derive(serde::Serialize)]
pub struct JsonMove {
    pub from: Option<u8>,
    pub to: u8,
    pub t_start: f64,
    pub t_end: f64,
    /// Whether the piston came to rest (the factors are final); `outcome` says why not.
    pub settled: bool,
    pub outcome: Outcome,
    /// null where not defined (a move that did not settle or never travelled); |Δz| always.
    pub factors: ReportedFactors,
}

/// The moves of a run for the JSON.
pub fn json_moves(moves: &[Move]) -> Vec<JsonMove> {
    moves
        .iter()
        .map(|m| JsonMove {
            from: m.from,
            to: m.to,
            t_start: m.t_start,
            t_end: m.t_end,
            settled: m.settled_factors().is_some(),
            outcome: m.outcome,
            factors: m.reported_factors(),
        })
        .collect()
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `sweep`'s CSV: one row per run and move (a failed run: one row with its error).
pub fn sweep_csv(plan: &Plan, rows: &[Row]) -> String {
    let mut out = String::from("run");
    for n in &plan.names {
        out.push(',');
        out.push_str(&csv_field(n));
    }
    out.push_str(",move,from,to,t_start,t_end");
    for f in ROWS.map(|r| r.field) {
        out.push(',');
        out.push_str(f);
    }
    out.push_str(",error\n");
    for r in rows {
        let head = std::iter::once(r.index.to_string())
            .chain(r.values.iter().map(|v| format!("{v}")))
            .collect::<Vec<_>>()
            .join(",");
        match &r.outcome {
            Ok(moves) if !moves.is_empty() => {
                for (k, m) in moves.iter().enumerate() {
                    // the factors in the header's order: the paper's table's
                    let factors: String = ROWS
                        .iter()
                        .map(|row| match m.factor(row) {
                            Some(v) => format!(",{v}"),
                            // not defined: the move did not settle or never travelled
                            None => ",".into(),
                        })
                        .collect();
                    out.push_str(&format!(
                        "{head},{},{},{},{},{}{factors},\n",
                        k + 1,
                        m.from.map_or(String::new(), |f| f.to_string()),
                        m.to,
                        m.t_start,
                        m.t_end,
                    ));
                }
            }
            Ok(_) => out.push_str(&format!("{head},,,,,,,,,,,no move\n")),
            Err(e) => out.push_str(&format!("{head},,,,,,,,,,,{}\n", csv_field(&e.to_string()))),
        }
    }
    out
}

/// One mode as the JSON of docs/oscillations.md.
pub fn mode_json(m: &Mode, track: Option<usize>) -> Value {
    let participation: serde_json::Map<String, Value> = m
        .participation
        .iter()
        .map(|(s, v)| (s.to_string(), json!(v)))
        .collect();
    let mut v = json!({
        "re": m.re,
        "im": m.im,
        "freq_hz": m.freq_hz,
        "zeta": m.zeta,
        // infinite at Re λ = 0: JSON has no infinity, null says "no decay"
        "tau_s": m.tau_s.is_finite().then_some(m.tau_s),
        "participation": participation,
        "name": m.name,
    });
    if let (Some(t), Some(o)) = (track, v.as_object_mut()) {
        o.insert("track".into(), json!(t));
    }
    v
}

/// The modes at one instant as `modes --json` prints them.
pub fn instant_json(at: &ModesAt, tracks: Option<&[usize]>) -> Value {
    let modes: Vec<Value> = at
        .modes
        .iter()
        .enumerate()
        .map(|(k, m)| mode_json(m, tracks.and_then(|t| t.get(k).copied())))
        .collect();
    json!({
        "t": at.t,
        "friction": friction_name(at.friction),
        "damper": at.damper,
        "modes": modes,
    })
}

/// Why an instant `t` of `name` (`--at`, `--from`, …) is not in a run of `duration` s of the
/// scenario file `scenario`, or None.
pub fn instant_problem(name: &str, t: f64, duration: f64, scenario: &Path) -> Option<String> {
    (!(t.is_finite() && (0.0..=duration).contains(&t))).then(|| {
        format!(
            "{name} {t} s is not allowed: a time in [0, {duration}] s, the run of `{}`",
            scenario.display()
        )
    })
}

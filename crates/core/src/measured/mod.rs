//! Measured data: a CSV file of a rig's signals, in the columns and SI units of
//! `hydropos simulate --csv` (`t, z, v_z, p1, p2, p_l1, p_l2, Q_l1, Q_l2, y, v_y, p_a`) and
//! `p1_minus_p2` (which the window's Export CSV writes), any subset of them after `t`: the
//! names, units and readers are the one signal table's ([`crate::signals`]).
//!
//! A pure module: it reads and checks the file, and computes the quality factors of the
//! measured piston position by the rules the model's are computed with
//! ([`crate::analysis::quality`]), after a stated noise filter ([`filtered_z`]).
//!
//! ```text
//! # rig run 14, 2026-12-01        <- comment lines (#) and blank lines are skipped
//! t,z,p1,p2                       <- the header: t and any CSV columns, in any order
//! s,m,Pa,Pa                       <- optional unit row: must be the SI units
//! 0.000,0.0400,7.5e6,7.5e6
//! 0.001,0.0399,9.1e6,6.2e6
//! ```
//!
//! Refused, with the line and the column: no `t` column, an unknown column, a column named
//! twice, a unit row that is not SI, a row with more or fewer fields than the header, a field
//! that is not a finite number (NaN, inf, empty), and `t` that does not increase strictly.

mod quality;

use std::fmt;
use std::path::Path;

pub use quality::{filtered_z, move_factors, MeasuredMove, FILTER_WINDOW};

/// A signal a measurement may hold: a column of the one signal table (any of `simulate
/// --csv`'s columns, and `p1_minus_p2`, which the window's Export CSV writes).
pub use crate::signals::SignalId;

/// One measured column.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub signal: SignalId,
    /// One value per row of [`Measurement::t`], SI units.
    pub values: Vec<f64>,
}

/// A measurement read from a file: times and the columns it names.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// The file it came from (for messages, legends and recordings).
    pub origin: String,
    /// Sample times \[s\], strictly increasing.
    pub t: Vec<f64>,
    /// The columns after `t`, in file order.
    pub columns: Vec<Column>,
}

/// A measurement file that was refused: where, and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct MeasuredError {
    /// The file.
    pub origin: String,
    /// The 1-based line, when one is to blame.
    pub line: Option<usize>,
    /// The 1-based column and its name, when one is to blame.
    pub column: Option<(usize, String)>,
    pub message: String,
}

impl fmt::Display for MeasuredError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let Some(l) = self.line {
            write!(f, ", line {l}")?;
        }
        if let Some((c, name)) = &self.column {
            if name.is_empty() {
                write!(f, ", column {c}")?;
            } else {
                write!(f, ", column {c} (`{name}`)")?;
            }
        }
        write!(f, ": {}", self.message)
    }
}

/// Spellings of the SI units a unit row may use, per unit.
fn unit_matches(unit: &str, written: &str) -> bool {
    let w: String = written
        .trim()
        .trim_matches('"')
        .trim_start_matches('[')
        .trim_end_matches(']')
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    match unit {
        "m^3/s" => matches!(w.as_str(), "m^3/s" | "m3/s" | "m³/s" | "m^3s^-1"),
        "m/s" => matches!(w.as_str(), "m/s" | "ms^-1"),
        _ => w == unit,
    }
}

impl Measurement {
    /// Reads and checks a measurement file.
    pub fn load(path: &Path) -> Result<Self, MeasuredError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| MeasuredError {
            origin: origin.clone(),
            line: None,
            column: None,
            message: format!("cannot read the measurement file: {e}"),
        })?;
        Self::from_csv_str(&text, &origin)
    }

    /// Parses measurement CSV text; `origin` names it in messages.
    pub fn from_csv_str(text: &str, origin: &str) -> Result<Self, MeasuredError> {
        // Excel's "CSV UTF-8" starts with a byte-order mark
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let err =
            |line: Option<usize>, column: Option<(usize, String)>, message: String| MeasuredError {
                origin: origin.to_string(),
                line,
                column,
                message,
            };
        let known = || {
            std::iter::once("t")
                .chain(SignalId::ALL.iter().map(|s| s.name()))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((head_line, head)) = lines.next() else {
            return Err(err(
                None,
                None,
                format!("no header: the file must start (after # comments) with a line naming its columns, e.g. `t,z,p1,p2`; allowed columns: {}", known()),
            ));
        };
        // spreadsheets quote the names: "t","z"
        let names: Vec<&str> = head
            .split(',')
            .map(|n| n.trim().trim_matches('"').trim())
            .collect();
        let mut t_col = None;
        let mut signals: Vec<(usize, SignalId)> = Vec::new();
        for (k, name) in names.iter().enumerate() {
            let col = Some((k + 1, name.to_string()));
            if *name == "t" {
                if t_col.is_some() {
                    return Err(err(Some(head_line), col, "`t` is named twice".into()));
                }
                t_col = Some(k);
                continue;
            }
            let Some(s) = SignalId::from_name(name) else {
                return Err(err(
                    Some(head_line),
                    col,
                    format!(
                        "unknown column `{name}`; allowed columns (the columns of `hydropos simulate --csv`, SI units): {}",
                        known()
                    ),
                ));
            };
            if signals.iter().any(|(_, x)| *x == s) {
                return Err(err(
                    Some(head_line),
                    col,
                    format!("`{name}` is named twice"),
                ));
            }
            signals.push((k, s));
        }
        let Some(t_col) = t_col else {
            return Err(err(
                Some(head_line),
                None,
                format!(
                    "no `t` column: the header must name the time column `t` [s] and the measured ones; allowed columns: {}",
                    known()
                ),
            ));
        };
        if signals.is_empty() {
            return Err(err(
                Some(head_line),
                None,
                format!(
                    "the header names only `t`: name at least one measured column ({})",
                    known()
                ),
            ));
        }
        let mut t: Vec<f64> = Vec::new();
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); signals.len()];
        let mut first_data = true;
        for (line, row) in lines {
            let fields: Vec<&str> = row.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(err(
                    Some(line),
                    None,
                    format!(
                        "{} fields, but the header (line {head_line}) names {} columns",
                        fields.len(),
                        names.len()
                    ),
                ));
            }
            // A unit row: the line after the header, when none of its fields is a number.
            if first_data && fields.iter().all(|f| f.parse::<f64>().is_err()) {
                first_data = false;
                let unit_of = |k: usize| {
                    if k == t_col {
                        "s"
                    } else {
                        signals
                            .iter()
                            .find(|(c, _)| *c == k)
                            .map_or("", |(_, s)| s.unit())
                    }
                };
                for (k, f) in fields.iter().enumerate() {
                    let unit = unit_of(k);
                    if !unit_matches(unit, f) {
                        return Err(err(
                            Some(line),
                            Some((k + 1, names[k].to_string())),
                            format!(
                                "unit `{f}` is not allowed: the file must be in SI units, `{}` in {unit}",
                                names[k]
                            ),
                        ));
                    }
                }
                continue;
            }
            first_data = false;
            let mut parsed = Vec::with_capacity(fields.len());
            for (k, f) in fields.iter().enumerate() {
                let col = Some((k + 1, names[k].to_string()));
                let v: f64 = f.parse().map_err(|_| {
                    err(
                        Some(line),
                        col.clone(),
                        if f.is_empty() {
                            "empty field: every row must give every column a number".into()
                        } else {
                            format!("`{f}` is not a number")
                        },
                    )
                })?;
                if !v.is_finite() {
                    return Err(err(
                        Some(line),
                        col,
                        format!("`{f}` is not allowed: every value must be a finite number"),
                    ));
                }
                parsed.push(v);
            }
            let tv = parsed[t_col];
            if let Some(&prev) = t.last() {
                if tv <= prev {
                    return Err(err(
                        Some(line),
                        Some((t_col + 1, "t".into())),
                        format!(
                            "t = {tv} s is not after the previous row's t = {prev} s: rows must be sorted by strictly increasing t"
                        ),
                    ));
                }
            }
            t.push(tv);
            for ((k, _), col) in signals.iter().zip(values.iter_mut()) {
                col.push(parsed[*k]);
            }
        }
        if t.is_empty() {
            return Err(err(None, None, "no data rows after the header".into()));
        }
        Ok(Self {
            origin: origin.to_string(),
            t,
            columns: signals
                .into_iter()
                .zip(values)
                .map(|((_, signal), values)| Column { signal, values })
                .collect(),
        })
    }

    /// The column of a signal, if measured.
    pub fn column(&self, s: SignalId) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|c| c.signal == s)
            .map(|c| &c.values[..])
    }

    /// The signals measured, in file order.
    pub fn signals(&self) -> Vec<SignalId> {
        self.columns.iter().map(|c| c.signal).collect()
    }

    /// `(t, value)` of a signal, if measured.
    pub fn points(&self, s: SignalId) -> Option<Vec<(f64, f64)>> {
        self.column(s)
            .map(|v| self.t.iter().copied().zip(v.iter().copied()).collect())
    }

    /// `(t, p1 − p2)`: the measured difference (a `p1_minus_p2` column, as the window's
    /// Export CSV writes), else the difference of both measured pressures.
    pub fn dp_points(&self) -> Option<Vec<(f64, f64)>> {
        if let Some(dp) = self.points(SignalId::P1MinusP2) {
            return Some(dp);
        }
        let (p1, p2) = (self.column(SignalId::P1)?, self.column(SignalId::P2)?);
        Some(
            self.t
                .iter()
                .zip(p1.iter().zip(p2))
                .map(|(&t, (a, b))| (t, a - b))
                .collect(),
        )
    }

    /// The file name without its folder, for legends.
    pub fn label(&self) -> String {
        Path::new(&self.origin)
            .file_name()
            .map_or_else(|| self.origin.clone(), |n| n.to_string_lossy().into_owned())
    }
}

/// The value of a piecewise-linear signal `(ts, vs)` at `t` (None outside its span).
pub fn interpolate(ts: &[f64], vs: &[f64], t: f64) -> Option<f64> {
    let (&t0, &t1) = (ts.first()?, ts.last()?);
    let slack = 1e-9 * (t1 - t0).abs().max(1e-9);
    if t < t0 - slack || t > t1 + slack {
        return None;
    }
    let i = ts.partition_point(|&x| x < t);
    if i == 0 {
        return vs.first().copied();
    }
    if i >= ts.len() {
        return vs.last().copied();
    }
    let (ta, tb) = (ts[i - 1], ts[i]);
    let (va, vb) = (vs[i - 1], vs[i]);
    if tb <= ta {
        return Some(vb);
    }
    Some(va + (vb - va) * (t - ta) / (tb - ta))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_unit_row_and_any_column_order() {
        let m = Measurement::from_csv_str(
            "# rig\n\n p1 , t ,z\n[Pa],s,m\n1e6,0,0.04\n2e6,0.001,0.039\n",
            "x.csv",
        )
        .unwrap();
        assert_eq!(m.t, vec![0.0, 0.001]);
        assert_eq!(m.column(SignalId::Z), Some(&[0.04, 0.039][..]));
        assert_eq!(m.column(SignalId::P1), Some(&[1e6, 2e6][..]));
        assert_eq!(m.signals(), vec![SignalId::P1, SignalId::Z]);
    }

    #[test]
    fn refusals_name_line_and_column() {
        let e = Measurement::from_csv_str("t,z\n0,0.04\n0.001,nan\n", "a.csv").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert_eq!(e.column, Some((2, "z".into())));
        let e = Measurement::from_csv_str("t,z\nmm,s\n", "a.csv").unwrap_err();
        assert!(e.to_string().contains("SI units"), "{e}");
        let e = Measurement::from_csv_str("z\n0.04\n", "a.csv").unwrap_err();
        assert!(e.to_string().contains("no `t` column"), "{e}");
    }

    #[test]
    fn interpolation() {
        let ts = [0.0, 1.0, 2.0];
        let vs = [0.0, 10.0, 0.0];
        assert_eq!(interpolate(&ts, &vs, 0.5), Some(5.0));
        assert_eq!(interpolate(&ts, &vs, 2.0), Some(0.0));
        assert_eq!(interpolate(&ts, &vs, 2.5), None);
    }
}

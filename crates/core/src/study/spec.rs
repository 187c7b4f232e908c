//! Limits on quality factors (`--spec "deviation_mm<=2"`) and how many runs meet them.

use crate::analysis::paper::ROWS;
use crate::analysis::quality::QualityFactors;

use super::run::Row;
use super::StudyError;

/// A factor's value by name.
pub fn factor(q: &QualityFactors, name: &str) -> Option<f64> {
    ROWS.iter().find(|r| r.field == name).map(|r| (r.get)(q))
}

/// A comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Op {
    #[serde(rename = "<=")]
    Le,
    #[serde(rename = "<")]
    Lt,
    #[serde(rename = ">=")]
    Ge,
    #[serde(rename = ">")]
    Gt,
}

/// One limit: a factor, a comparison and a bound, e.g. `deviation_mm<=2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    pub text: String,
    pub factor: &'static str,
    pub op: Op,
    pub bound: f64,
}

impl Spec {
    /// Parses `FACTOR<=X` (or `<`, `>=`, `>`).
    pub fn parse(s: &str) -> Result<Self, StudyError> {
        let bad = |message: String| StudyError::Arg {
            origin: format!("--spec {s}"),
            message,
        };
        let names = ROWS.map(|r| r.field).join(", ");
        let (name, op, rest) = [("<=", Op::Le), (">=", Op::Ge), ("<", Op::Lt), (">", Op::Gt)]
            .iter()
            .find_map(|(tok, op)| s.split_once(tok).map(|(a, b)| (a.trim(), *op, b.trim())))
            .ok_or_else(|| {
                bad(format!(
                    "expected FACTOR<=LIMIT (or <, >=, >), e.g. deviation_mm<=2; factors: {names}"
                ))
            })?;
        let factor = ROWS
            .iter()
            .find(|r| r.field == name)
            .map(|r| r.field)
            .ok_or_else(|| bad(format!("unknown factor `{name}`; factors: {names}")))?;
        let bound: f64 = rest
            .parse()
            .ok()
            .filter(|b: &f64| b.is_finite())
            .ok_or_else(|| bad(format!("`{rest}` is not a finite number")))?;
        Ok(Spec {
            text: format!("{factor}{}{bound}", op_text(op)),
            factor,
            op,
            bound,
        })
    }

    /// Whether a move's factors meet the limit (a NaN factor does not).
    pub fn holds(&self, q: &QualityFactors) -> bool {
        let v = factor(q, self.factor).unwrap_or(f64::NAN);
        match self.op {
            Op::Le => v <= self.bound,
            Op::Lt => v < self.bound,
            Op::Ge => v >= self.bound,
            Op::Gt => v > self.bound,
        }
    }

    /// Whether a run meets the limit: it ran, and every one of its moves does (a move whose
    /// factor is not defined, one that did not settle or never travelled, does not).
    pub fn run_holds(&self, row: &Row) -> bool {
        let defined = |m: &crate::scenario::moves::Move| {
            ROWS.iter()
                .find(|r| r.field == self.factor)
                .is_some_and(|r| m.factor(r).is_some())
        };
        match &row.outcome {
            Ok(moves) => {
                !moves.is_empty() && moves.iter().all(|m| defined(m) && self.holds(&m.factors))
            }
            Err(_) => false,
        }
    }
}

fn op_text(op: Op) -> &'static str {
    match op {
        Op::Le => "<=",
        Op::Lt => "<",
        Op::Ge => ">=",
        Op::Gt => ">",
    }
}

/// How many runs meet one limit (or all of them, `spec` = "all").
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Share {
    pub spec: String,
    /// Runs that ran and met it in every move.
    pub within: usize,
    /// All runs of the study, failed ones included (they count as outside).
    pub runs: usize,
    pub failed: usize,
    /// within / runs.
    pub share: f64,
}

impl Share {
    /// The share in words, as `sweep` prints it and the Study panel shows it:
    /// "within deviation_mm<=2: 45 of 50 runs (90.0 %)".
    pub fn line(&self) -> String {
        format!(
            "within {}: {} of {} runs ({:.1} %){}",
            self.spec,
            self.within,
            self.runs,
            100.0 * self.share,
            if self.failed > 0 {
                format!("; the {} failed runs count as outside", self.failed)
            } else {
                String::new()
            }
        )
    }
}

/// The share of runs within each limit, and within all of them (the last entry, when there
/// is more than one limit).
pub fn shares<R: std::borrow::Borrow<Row>>(specs: &[Spec], rows: &[R]) -> Vec<Share> {
    let rows: Vec<&Row> = rows.iter().map(|r| r.borrow()).collect();
    let runs = rows.len();
    let failed = rows.iter().filter(|r| r.outcome.is_err()).count();
    let share = |spec: String, within: usize| Share {
        spec,
        within,
        runs,
        failed,
        share: if runs > 0 {
            within as f64 / runs as f64
        } else {
            0.0
        },
    };
    let mut out: Vec<Share> = specs
        .iter()
        .map(|s| {
            share(
                s.text.clone(),
                rows.iter().filter(|r| s.run_holds(r)).count(),
            )
        })
        .collect();
    if specs.len() > 1 {
        let all = rows
            .iter()
            .filter(|r| specs.iter().all(|s| s.run_holds(r)))
            .count();
        out.push(share("all".into(), all));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_hold() {
        let s = Spec::parse("deviation_mm <= 2").unwrap();
        assert_eq!(s.text, "deviation_mm<=2");
        let q = QualityFactors {
            deviation_mm: 2.0,
            ..QualityFactors::default()
        };
        assert!(s.holds(&q));
        assert!(!Spec::parse("deviation_mm<2").unwrap().holds(&q));
        assert!(Spec::parse("overshoot_pct>=1").is_ok());
        assert!(Spec::parse("nope<=1").is_err());
        assert!(Spec::parse("deviation_mm<=x").is_err());
        assert!(Spec::parse("deviation_mm").is_err());
    }
}

//! What a study varies: `--vary NAME=...` specifications and the plan of runs they make.
//!
//! - `NAME=LO:HI:N` — N values from LO to HI, evenly spaced (`:log` — evenly in log);
//! - `NAME=V1,V2,...` — the values given;
//! - `NAME=normal:MEAN:SD`, `NAME=uniform:LO:HI` — drawn at random, `samples` times, from a
//!   seeded generator (ChaCha8, whose stream is fixed by its specification, so the same seed
//!   gives the same study on every platform and with any number of threads: every value is
//!   drawn before the first run starts).
//!
//! Grid variations combine as nested loops (the first `--vary` outermost); random ones are
//! drawn together, one value of each per run. The two kinds do not mix in one study.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Uniform};

use crate::model::params::{spec_of, PARAM_SPECS};

use super::StudyError;

/// The most runs one study may plan.
pub const MAX_RUNS: usize = 1_000_000;

/// The values of one varied parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// These values, in this order.
    List(Vec<f64>),
    /// Normal distribution.
    Normal { mean: f64, sd: f64 },
    /// Uniform distribution on [lo, hi).
    Uniform { lo: f64, hi: f64 },
}

/// One `--vary`: a parameter and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// The parameter's name, as `--set` takes it (`F_c`, `positions.2`).
    pub name: String,
    pub values: Values,
    /// Spaced evenly in log (draw its axis in log).
    pub log: bool,
}

/// The unit of a numeric parameter name (`positions.N` are in m).
pub fn unit_of(name: &str) -> Option<&'static str> {
    match spec_of(name) {
        Some(s) => Some(s.unit),
        None if is_position(name) => Some("m"),
        None => None,
    }
}

fn is_position(name: &str) -> bool {
    matches!(
        name,
        "positions.1" | "positions.2" | "positions.3" | "positions.4"
    )
}

/// Every numeric parameter name a study can vary or fit.
pub fn numeric_names() -> Vec<&'static str> {
    let mut v: Vec<&str> = PARAM_SPECS.iter().map(|s| s.name).collect();
    v.extend(["positions.1", "positions.2", "positions.3", "positions.4"]);
    v
}

/// Checks that `name` is a numeric parameter.
pub fn check_name(name: &str, origin: &str) -> Result<(), StudyError> {
    if unit_of(name).is_some() {
        return Ok(());
    }
    let why = match name {
        "throttle_law" | "holes_both_sides" | "variable_C" => format!(
            "`{name}` is not a number; studies vary numeric parameters (set `{name}` for the whole study with --set)"
        ),
        _ => format!("unknown parameter `{name}`"),
    };
    Err(StudyError::Arg {
        origin: origin.into(),
        message: format!("{why}; numeric parameters: {}", numeric_names().join(", ")),
    })
}

fn number(s: &str, what: &str, origin: &str) -> Result<f64, StudyError> {
    let v: f64 = s.trim().parse().map_err(|_| StudyError::Arg {
        origin: origin.into(),
        message: format!("`{s}` is not a number ({what})"),
    })?;
    if !v.is_finite() {
        return Err(StudyError::Arg {
            origin: origin.into(),
            message: format!("{what} = {v} must be a finite number"),
        });
    }
    Ok(v)
}

impl Vary {
    /// Parses one `--vary` argument.
    pub fn parse(arg: &str) -> Result<Self, StudyError> {
        let origin = format!("--vary {arg}");
        let bad = |message: String| StudyError::Arg {
            origin: origin.clone(),
            message,
        };
        let forms = "give NAME=LO:HI:N, NAME=LO:HI:N:log, NAME=V1,V2,..., NAME=normal:MEAN:SD or NAME=uniform:LO:HI";
        let Some((name, rhs)) = arg.split_once('=') else {
            return Err(bad(format!("expected NAME=VALUES; {forms}")));
        };
        let (name, rhs) = (name.trim(), rhs.trim());
        check_name(name, &origin)?;
        let num = |s: &str, what: &str| number(s, what, &origin);
        let parts: Vec<&str> = rhs.split(':').collect();
        let (values, log) = match parts.as_slice() {
            ["normal", mean, sd] => {
                let (mean, sd) = (num(mean, "MEAN")?, num(sd, "SD")?);
                if sd <= 0.0 {
                    return Err(bad(format!("SD = {sd} must be > 0")));
                }
                (Values::Normal { mean, sd }, false)
            }
            ["uniform", lo, hi] => {
                let (lo, hi) = (num(lo, "LO")?, num(hi, "HI")?);
                if lo >= hi {
                    return Err(bad(format!("LO = {lo} must be below HI = {hi}")));
                }
                (Values::Uniform { lo, hi }, false)
            }
            [lo, hi, n] | [lo, hi, n, "log"] => {
                let log = parts.len() == 4;
                let (lo, hi) = (num(lo, "LO")?, num(hi, "HI")?);
                let n: usize = n
                    .trim()
                    .parse()
                    .map_err(|_| bad(format!("N = `{n}` must be a whole number of values >= 2")))?;
                if n < 2 {
                    return Err(bad(format!(
                        "N = {n} must be >= 2 (for one value give NAME=V)"
                    )));
                }
                if lo == hi {
                    return Err(bad(format!("LO and HI are both {lo}: give a range")));
                }
                if log && (lo <= 0.0 || hi <= 0.0) {
                    return Err(bad(format!(
                        "a log range needs LO and HI > 0 (got {lo} and {hi})"
                    )));
                }
                (Values::List(grid(lo, hi, n, log)), log)
            }
            [list] if !list.is_empty() => {
                let v = list
                    .split(',')
                    .map(|s| num(s, "a listed value"))
                    .collect::<Result<Vec<f64>, _>>()?;
                (Values::List(v), false)
            }
            _ => return Err(bad(format!("`{rhs}` is not a list of values; {forms}"))),
        };
        Ok(Vary {
            name: name.to_string(),
            values,
            log,
        })
    }

    /// Whether the values are drawn at random.
    pub fn is_random(&self) -> bool {
        !matches!(self.values, Values::List(_))
    }
}

/// N values from lo to hi, both included exactly.
fn grid(lo: f64, hi: f64, n: usize, log: bool) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let u = k as f64 / (n - 1) as f64;
            if k == 0 {
                lo
            } else if k == n - 1 {
                hi
            } else if log {
                (lo.ln() + u * (hi.ln() - lo.ln())).exp()
            } else {
                lo + u * (hi - lo)
            }
        })
        .collect()
}

/// The kind of a study.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanKind {
    /// Every combination of the listed values; `axes[i]` are the values of `names[i]`.
    Grid { axes: Vec<Vec<f64>>, log: Vec<bool> },
    /// `samples` random draws from `seed`.
    Random { samples: usize, seed: u64 },
}

/// The runs of a study: the varied names and, per run, their values.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub names: Vec<String>,
    pub points: Vec<Vec<f64>>,
    pub kind: PlanKind,
}

impl Plan {
    /// The runs that `varies` make: a grid, or `samples` random draws from `seed`.
    pub fn new(varies: &[Vary], samples: Option<usize>, seed: u64) -> Result<Self, StudyError> {
        let arg = |message: String| StudyError::Arg {
            origin: "--vary".into(),
            message,
        };
        if varies.is_empty() {
            return Err(arg("give at least one --vary NAME=...".into()));
        }
        for (i, v) in varies.iter().enumerate() {
            if varies[..i].iter().any(|w| w.name == v.name) {
                return Err(arg(format!("`{}` is varied twice", v.name)));
            }
        }
        let names: Vec<String> = varies.iter().map(|v| v.name.clone()).collect();
        let random = varies.iter().filter(|v| v.is_random()).count();
        if random == 0 {
            if samples.is_some() {
                return Err(StudyError::Arg {
                    origin: "--samples".into(),
                    message: "--samples is for random variations (normal:MEAN:SD, uniform:LO:HI); a grid runs every combination once".into(),
                });
            }
            let axes: Vec<Vec<f64>> = varies
                .iter()
                .map(|v| match &v.values {
                    Values::List(l) => l.clone(),
                    _ => Vec::new(),
                })
                .collect();
            let total = axes
                .iter()
                .try_fold(1usize, |acc, a| acc.checked_mul(a.len()))
                .filter(|&n| n <= MAX_RUNS)
                .ok_or_else(|| {
                    arg(format!(
                        "the grid has more than {MAX_RUNS} combinations; use fewer values"
                    ))
                })?;
            let mut points = Vec::with_capacity(total);
            for k in 0..total {
                // The first --vary is the outermost loop.
                let mut rest = k;
                let mut p = vec![0.0; axes.len()];
                for (i, a) in axes.iter().enumerate().rev() {
                    p[i] = a[rest % a.len()];
                    rest /= a.len();
                }
                points.push(p);
            }
            return Ok(Plan {
                names,
                points,
                kind: PlanKind::Grid {
                    axes,
                    log: varies.iter().map(|v| v.log).collect(),
                },
            });
        }
        if random != varies.len() {
            return Err(arg("a study either walks a grid (LO:HI:N, V1,V2,...) or draws at random (normal:, uniform:); give one kind".into()));
        }
        let samples = samples.ok_or_else(|| StudyError::Arg {
            origin: "--samples".into(),
            message: "random variations need --samples N (and --seed S to choose the draw)".into(),
        })?;
        if samples == 0 || samples > MAX_RUNS {
            return Err(StudyError::Arg {
                origin: "--samples".into(),
                message: format!("--samples {samples} must be in 1..={MAX_RUNS}"),
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut dists = Vec::new();
        for v in varies {
            dists.push(match v.values {
                Values::Normal { mean, sd } => Draw::Normal(
                    Normal::new(mean, sd).map_err(|e| arg(format!("{}: {e}", v.name)))?,
                ),
                Values::Uniform { lo, hi } => Draw::Uniform(
                    Uniform::new(lo, hi).map_err(|e| arg(format!("{}: {e}", v.name)))?,
                ),
                Values::List(_) => return Err(arg("mixed variations".into())),
            });
        }
        let points = (0..samples)
            .map(|_| {
                dists
                    .iter()
                    .map(|d| match d {
                        Draw::Normal(n) => n.sample(&mut rng),
                        Draw::Uniform(u) => u.sample(&mut rng),
                    })
                    .collect()
            })
            .collect();
        Ok(Plan {
            names,
            points,
            kind: PlanKind::Random { samples, seed },
        })
    }

    /// The `KEY=VALUE` overrides of run `k` (as `--set` takes them; `{}` of an f64 reads back
    /// as the same number).
    pub fn overrides(&self, k: usize) -> Vec<String> {
        self.names
            .iter()
            .zip(self.points.get(k).map_or(&[][..], |p| &p[..]))
            .map(|(n, v)| format!("{n}={v}"))
            .collect()
    }
}

enum Draw {
    Normal(Normal<f64>),
    Uniform(Uniform<f64>),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms_parse() {
        let v = Vary::parse("F_c=50:150:3").unwrap();
        assert_eq!(v.values, Values::List(vec![50.0, 100.0, 150.0]));
        let v = Vary::parse("R_th=1e5:1e6:3:log").unwrap();
        let Values::List(l) = &v.values else { panic!() };
        assert_eq!(l[0], 1e5);
        assert!((l[1] - 316227.766).abs() < 1e-3);
        assert_eq!(l[2], 1e6);
        assert!(v.log);
        let v = Vary::parse("positions.2=0.01,0.011").unwrap();
        assert_eq!(v.values, Values::List(vec![0.01, 0.011]));
        let v = Vary::parse("l=normal:5e-4:1e-5").unwrap();
        assert!(v.is_random());
        for bad in [
            "F_c",
            "nope=1,2",
            "F_c=1:2:1",
            "F_c=1:2:x",
            "F_c=0:1:3:log",
            "F_c=normal:1:0",
            "F_c=uniform:2:1",
            "F_c=a,b",
            "throttle_law=1,2",
        ] {
            assert!(Vary::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn grid_is_nested_first_outermost() {
        let v = [
            Vary::parse("F_c=1,2").unwrap(),
            Vary::parse("m=10,20,30").unwrap(),
        ];
        let p = Plan::new(&v, None, 0).unwrap();
        assert_eq!(p.points.len(), 6);
        assert_eq!(p.points[0], vec![1.0, 10.0]);
        assert_eq!(p.points[1], vec![1.0, 20.0]);
        assert_eq!(p.points[3], vec![2.0, 10.0]);
        assert_eq!(p.overrides(5), vec!["F_c=2", "m=30"]);
    }

    #[test]
    fn seeded_draws_repeat() {
        let v = [Vary::parse("F_c=normal:100:10").unwrap()];
        let a = Plan::new(&v, Some(50), 7).unwrap();
        let b = Plan::new(&v, Some(50), 7).unwrap();
        let c = Plan::new(&v, Some(50), 8).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.points, c.points);
        let mean: f64 = a.points.iter().map(|p| p[0]).sum::<f64>() / 50.0;
        assert!((mean - 100.0).abs() < 5.0, "{mean}");
        // Mixing kinds, or a random study without --samples, is refused.
        assert!(Plan::new(&v, None, 0).is_err());
        let mixed = [v[0].clone(), Vary::parse("m=1,2").unwrap()];
        assert!(Plan::new(&mixed, Some(3), 0).is_err());
    }
}

//! The Study panel's form: which parameter, its range in the panel's display unit, how many
//! values, linear or log, and which scenario. [`Setup::build`] turns it into the same
//! [`Study`] that `hydropos sweep --vary NAME=LO:HI:N[:log]` runs (the range is handed to
//! [`Vary::parse`] in SI), or says which field is wrong and what is allowed.

use crate::ui::panel_params;
use hydropos_core::model::params::spec_of;
use hydropos_core::model::params::ParamId;
use hydropos_core::model::Params;
use hydropos_core::scenario::Scenario;
use hydropos_core::sim::SimConfig;
use hydropos_core::study::run::{params_with, CaseError, Study};
use hydropos_core::study::spec::Spec;
use hydropos_core::study::vary::{Plan, Vary};
use hydropos_core::study::StudyError;
use hydropos_core::units::Unit;

/// The most values one study of the panel runs (a sweep from the shell takes more).
pub const MAX_N: usize = 200;

/// The scenario a study runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScenarioChoice {
    /// The scenario the window is playing (its commands from t = 0).
    Current,
    /// The paper's move 3 → 1 without the damper (`paper_no_damper.toml`).
    PaperNoDamper,
    /// ... with it (`paper_damper.toml`).
    PaperDamper,
}

impl ScenarioChoice {
    pub const ALL: [ScenarioChoice; 3] = [
        ScenarioChoice::Current,
        ScenarioChoice::PaperNoDamper,
        ScenarioChoice::PaperDamper,
    ];

    pub fn label(self) -> &'static str {
        match self {
            ScenarioChoice::Current => "the scenario played",
            ScenarioChoice::PaperNoDamper => "paper's move, no damper",
            ScenarioChoice::PaperDamper => "paper's move, with damper",
        }
    }

    /// The shipped file, for the paper's moves.
    pub fn file(self) -> Option<&'static str> {
        match self {
            ScenarioChoice::Current => None,
            ScenarioChoice::PaperNoDamper => Some("paper_no_damper.toml"),
            ScenarioChoice::PaperDamper => Some("paper_damper.toml"),
        }
    }
}

/// What a study does: the factors over a range of the parameter (as `sweep --vary
/// NAME=LO:HI:N`), or a tolerance study: runs with the parameter drawn about its value (as
/// `sweep --vary NAME=normal:MEAN:SD --samples N --seed S`), their spread and the share of
/// runs within a limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Sweep,
    Tolerance,
}

/// The form as the user filled it in.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub kind: Kind,
    /// The parameter, as `--set` names it.
    pub name: String,
    /// LO and HI as typed, in [`Setup::unit`].
    pub lo: String,
    pub hi: String,
    pub n: usize,
    pub log: bool,
    pub scenario: ScenarioChoice,
    /// A tolerance study's standard deviation as typed, in [`Setup::unit`] (its mean is the
    /// parameter's value in force), its runs and the seed of its draw.
    pub sd: String,
    pub runs: usize,
    pub seed: u64,
    /// Limits on the factors, as `sweep --spec` takes them ("deviation_mm<=2"), comma
    /// separated; the share of runs within each is shown.
    pub spec: String,
}

impl Default for Setup {
    fn default() -> Self {
        Self {
            kind: Kind::Sweep,
            sd: "10".into(),
            runs: 50,
            seed: 1,
            spec: "deviation_mm<=2".into(),
            name: "F_c".into(),
            lo: "50".into(),
            hi: "150".into(),
            n: 11,
            log: false,
            scenario: ScenarioChoice::PaperNoDamper,
        }
    }
}

/// The display unit of a parameter (every one is in the panel's table; a name that is no
/// parameter, which the form refuses, gets a pure number).
pub fn unit_of(name: &str) -> Unit {
    ParamId::from_name(name)
        .and_then(|id| panel_params().find(|(p, _)| *p == id))
        .map_or(hydropos_core::units::ONE, |(_, u)| u)
}

/// Every parameter the panel can vary: those of the parameter panel, in its order.
pub fn names() -> Vec<&'static str> {
    panel_params().map(|(id, _)| id.name()).collect()
}

/// A value rounded to 4 significant digits, written short ("0.264", "5e-7"): a range the
/// form proposes reads as a person would type it.
pub fn fmt_display(v: f64) -> String {
    let r: f64 = format!("{v:.3e}").parse().unwrap_or(v);
    if r != 0.0 && (r.abs() < 1e-3 || r.abs() >= 1e6) {
        format!("{r:e}")
    } else {
        format!("{r}")
    }
}

impl Setup {
    pub fn unit(&self) -> Unit {
        unit_of(&self.name)
    }

    /// The form with the range set around the parameter's value in `params`: ±50 % (a
    /// factor of 3 either way for a log range), or 0 .. 1 display unit at a value of 0.
    pub fn around(&mut self, params: &Params) {
        let u = self.unit();
        let v = params.scalar(&self.name).map_or(0.0, |v| u.from_si(v));
        let (lo, hi) = if v == 0.0 {
            self.log = false;
            (0.0, 1.0)
        } else if self.log {
            (v / 3.0, v * 3.0)
        } else {
            (v * 0.5, v * 1.5)
        };
        let (lo, hi) = (lo.min(hi), lo.max(hi));
        self.lo = fmt_display(lo);
        self.hi = fmt_display(hi);
        // a tenth of the value (1 display unit at a value of 0)
        self.sd = fmt_display(if v == 0.0 { 1.0 } else { 0.1 * v.abs() });
    }

    /// The form of a `--vary NAME=LO:HI:N[:log]` argument (SI, as `hydropos sweep` takes it;
    /// the window's `--study`), the paper's move without the damper as its scenario.
    pub fn from_vary_arg(arg: &str) -> Result<Self, String> {
        let v = Vary::parse(arg).map_err(|e| e.to_string())?;
        let form = "--study takes NAME=LO:HI:N or NAME=LO:HI:N:log (SI units, as sweep's --vary)";
        let (lo, hi, n) = match &v.values {
            hydropos_core::study::vary::Values::List(l)
                if l.len() >= 2 && arg.matches(':').count() >= 2 =>
            {
                (l[0], l[l.len() - 1], l.len())
            }
            _ => return Err(format!("--study {arg}: {form}")),
        };
        if !names().contains(&v.name.as_str()) {
            return Err(format!(
                "--study {arg}: the Study panel varies {}",
                names().join(", ")
            ));
        }
        let u = unit_of(&v.name);
        Ok(Self {
            lo: format!("{}", u.from_si(lo)),
            hi: format!("{}", u.from_si(hi)),
            n,
            log: v.log,
            name: v.name,
            scenario: ScenarioChoice::PaperNoDamper,
            ..Self::default()
        })
    }

    /// One end of the range in SI, refused as `--set` would refuse it by the parameter's own
    /// rule (relations with other parameters are checked per run: such a run fails alone).
    fn end(&self, which: &str, text: &str, base_toml: &str) -> Result<f64, String> {
        let u = self.unit();
        let v: f64 = text.trim().parse().map_err(|_| {
            format!(
                "{which}: `{}` is not a number (give {} in {})",
                text.trim(),
                self.name,
                u.symbol
            )
        })?;
        if !v.is_finite() {
            return Err(format!("{which}: {v} must be a finite number"));
        }
        let si = u.to_si(v);
        if let Some(spec) = spec_of(&self.name) {
            if !spec.rule.allows(si) {
                let why = match params_with(base_toml, &[format!("{}={si}", self.name)]) {
                    Err(CaseError::Refused(m)) => m,
                    _ => format!("it must be {}", spec.rule),
                };
                return Err(format!("{which} = {v} {}: {why}", u.symbol));
            }
        }
        Ok(si)
    }

    /// The `--vary` argument of this study (SI), e.g. `F_c=50:150:11`.
    pub fn vary_arg(&self, base: &Params) -> Result<String, String> {
        if spec_of(&self.name).is_none() {
            return Err(format!(
                "parameter: `{}` is not one the panel can vary; choose one of {}",
                self.name,
                names().join(", ")
            ));
        }
        let base_toml = base.to_toml();
        let lo = self.end("LO", &self.lo, &base_toml)?;
        let hi = self.end("HI", &self.hi, &base_toml)?;
        if !(2..=MAX_N).contains(&self.n) {
            return Err(format!(
                "N = {} must be in 2 ..= {MAX_N} (for more runs use `hydropos sweep`)",
                self.n
            ));
        }
        if lo == hi {
            return Err(format!(
                "LO and HI are both {}: give a range",
                self.lo.trim()
            ));
        }
        if self.log && (lo <= 0.0 || hi <= 0.0) {
            return Err(format!(
                "a log range needs LO and HI > 0 (got {} and {} {})",
                self.lo.trim(),
                self.hi.trim(),
                self.unit().symbol
            ));
        }
        Ok(format!(
            "{}={lo}:{hi}:{}{}",
            self.name,
            self.n,
            if self.log { ":log" } else { "" }
        ))
    }

    /// The `--vary` argument of this tolerance study (SI), e.g. `F_c=normal:100:10`: the
    /// parameter's value in `base` as the mean.
    pub fn tolerance_arg(&self, base: &Params) -> Result<String, String> {
        let u = self.unit();
        let mean = match (spec_of(&self.name), base.scalar(&self.name)) {
            (Some(_), Some(v)) => v,
            _ => {
                return Err(format!(
                    "parameter: `{}` is not one the panel can vary; choose one of {}",
                    self.name,
                    names().join(", ")
                ))
            }
        };
        let sd: f64 = self.sd.trim().parse().map_err(|_| {
            format!(
                "SD: `{}` is not a number (give the standard deviation of {} in {})",
                self.sd.trim(),
                self.name,
                u.symbol
            )
        })?;
        if !(sd.is_finite() && sd > 0.0) {
            return Err(format!(
                "SD = {} {}: it must be > 0",
                self.sd.trim(),
                u.symbol
            ));
        }
        if !(2..=MAX_N).contains(&self.runs) {
            return Err(format!(
                "runs = {} must be in 2 ..= {MAX_N} (for more runs use `hydropos sweep --samples`)",
                self.runs
            ));
        }
        Ok(format!("{}=normal:{mean}:{}", self.name, u.to_si(sd)))
    }

    /// The limits of [`Setup::spec`], or which one is wrong.
    pub fn specs(&self) -> Result<Vec<Spec>, String> {
        self.spec
            .split(',')
            .map(str::trim)
            .filter(|t| !t.is_empty())
            .map(|t| Spec::parse(t).map_err(|e| format!("limit: {}", arg_message(e))))
            .collect()
    }

    /// The study this form asks for, with `base` for every other parameter; `current` is the
    /// scenario the window's history was started from, if any (also after it has ended).
    pub fn build(&self, base: &Params, current: Option<&Scenario>) -> Result<Study, String> {
        let (arg, samples) = match self.kind {
            Kind::Sweep => (self.vary_arg(base)?, None),
            Kind::Tolerance => {
                self.specs()?;
                (self.tolerance_arg(base)?, Some(self.runs))
            }
        };
        let vary = Vary::parse(&arg).map_err(arg_message)?;
        let plan = Plan::new(&[vary], samples, self.seed).map_err(arg_message)?;
        let scenario = match (self.scenario.file(), current) {
            (Some(f), _) => hydropos_core::scenario::builtin(f)
                .ok_or_else(|| format!("scenario: the shipped `{f}` is missing"))?,
            (None, Some(sc)) => sc.clone(),
            (None, None) => {
                return Err(
                    "scenario: no scenario was played; play one, or choose the paper's move".into(),
                )
            }
        };
        Ok(Study {
            base: base.clone(),
            scenario,
            config: SimConfig::default(),
            plan,
        })
    }
}

fn arg_message(e: StudyError) -> String {
    match e {
        StudyError::Arg { message, .. } => message,
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Params {
        Params::paper().unwrap()
    }

    #[test]
    fn the_form_gives_the_sweeps_argument_in_si() {
        let s = Setup {
            name: "l".into(),
            lo: "0.5".into(),
            hi: "0.6".into(),
            n: 3,
            ..Setup::default()
        };
        // l is shown in mm and varied in m
        let arg = s.vary_arg(&paper()).unwrap();
        assert_eq!(arg, format!("l={}:{}:3", 0.5 * 1e-3, 0.6 * 1e-3));
        let st = s.build(&paper(), None).unwrap();
        assert_eq!(st.plan.points.len(), 3);
        assert_eq!(st.plan.names, vec!["l".to_string()]);
    }

    #[test]
    fn bad_fields_are_refused_with_their_name() {
        let p = paper();
        let with = |f: &dyn Fn(&mut Setup)| {
            let mut s = Setup::default();
            f(&mut s);
            s.build(&p, None).unwrap_err()
        };
        let e = with(&|s| s.lo = "abc".into());
        assert!(e.starts_with("LO: `abc` is not a number"), "{e}");
        let e = with(&|s| s.lo = "-5".into());
        assert!(e.starts_with("LO = -5 N:") && e.contains("F_c"), "{e}");
        let e = with(&|s| s.hi = "inf".into());
        assert!(e.contains("HI"), "{e}");
        let e = with(&|s| s.n = 1);
        assert!(e.starts_with("N = 1"), "{e}");
        let e = with(&|s| s.hi = "50".into());
        assert!(e.contains("give a range"), "{e}");
        let e = with(&|s| {
            s.lo = "0".into();
            s.log = true;
        });
        assert!(e.contains("log range"), "{e}");
        let e = with(&|s| s.scenario = ScenarioChoice::Current);
        assert!(e.starts_with("scenario: no scenario was played"), "{e}");
        let e = with(&|s| s.name = "nope".into());
        assert!(e.starts_with("parameter: `nope`"), "{e}");
    }

    /// A tolerance study is `sweep --vary NAME=normal:VALUE:SD --samples N --seed S`: the same
    /// plan, value for value; bad fields are refused by name.
    #[test]
    fn a_tolerance_study_is_the_sweeps_random_plan() {
        let p = paper();
        let s = Setup {
            kind: Kind::Tolerance,
            sd: "10".into(),
            runs: 20,
            seed: 7,
            ..Setup::default()
        };
        let st = s.build(&p, None).unwrap();
        let cli = Plan::new(&[Vary::parse("F_c=normal:100:10").unwrap()], Some(20), 7).unwrap();
        assert_eq!(st.plan.points, cli.points);
        assert_eq!(s.specs().unwrap().len(), 1);
        let with = |f: &dyn Fn(&mut Setup)| {
            let mut t = s.clone();
            f(&mut t);
            t.build(&p, None).unwrap_err()
        };
        assert!(with(&|t| t.sd = "x".into()).starts_with("SD: `x` is not a number"));
        assert!(with(&|t| t.sd = "-1".into()).starts_with("SD = -1 N: it must be > 0"));
        assert!(with(&|t| t.runs = 1).starts_with("runs = 1"));
        let e = with(&|t| t.spec = "nonsense<=2".into());
        assert!(e.starts_with("limit: "), "{e}");
    }

    #[test]
    fn the_window_flag_fills_the_form() {
        let s = Setup::from_vary_arg("l=5e-4:6e-4:5:log").unwrap();
        assert_eq!((s.name.as_str(), s.n, s.log), ("l", 5, true));
        assert_eq!(s.lo, "0.5");
        assert!(Setup::from_vary_arg("F_c=1,2,3").is_err());
        assert!(Setup::from_vary_arg("positions.2=0.01:0.02:3").is_err());
        assert!(Setup::from_vary_arg("F_c=1:2:1").is_err());
    }

    #[test]
    fn around_sets_a_range_about_the_value() {
        let mut s = Setup::default();
        s.around(&paper());
        assert_eq!(s.lo, "50");
        assert_eq!(s.hi, "150");
        assert_eq!(fmt_display(0.1 + 0.2), "0.3");
        assert_eq!(fmt_display(1.0 / 3.0), "0.3333");
        assert_eq!(fmt_display(4e-15), "4e-15");
        assert_eq!(fmt_display(4.2e-14), "4.2e-14");
        assert_eq!(fmt_display(2.5e6), "2.5e6");
        // every parameter of the panel can be varied
        for n in names() {
            assert!(spec_of(n).is_some(), "{n}");
        }
    }
}

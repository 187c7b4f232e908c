//! Calibration: the free parameters that bring the model's trajectory closest to a
//! measurement, by Levenberg–Marquardt (the `levenberg-marquardt` crate, a port of MINPACK's
//! `lmder`), with ±1σ from the Jacobian at the solution.
//!
//! The residual of a measured sample of signal s at time t is
//! `w_s · (model_s(t) − measured_s(t))` in the unit shown to people (z in mm, pressures in
//! MPa, velocities in m/s, flows in L/min), so `--weights z=1,p1=0.1` weighs 1 mm of z like
//! 10 MPa of p1. The model is sampled on a grid (the measurement's own step when its times
//! are evenly spaced, else 1e-4 s) and interpolated linearly to the measured times.
//!
//! Bounds: each free parameter is fitted in a coordinate u that cannot leave what the
//! parameter's rule allows — u = ln v for the rules "> 0" and ">= 0" (a start of 0 cannot be
//! fitted this way and is refused), a logistic u for an interval (lo, hi), and v itself
//! (scaled by 10 mm) for the target positions. A trial point that the relations between
//! parameters refuse (x0 < b, C_min <= C_max, …), or whose run fails, gets residuals far
//! larger than any so far, so the trust region shrinks away from it.
//!
//! The Jacobian is by forward differences in u (step 1e-3: 0.1 % of a positive parameter,
//! 100 times the trajectory's solver noise at the default rtol of 1e-5), its columns run in
//! parallel.
//! Standard errors: cov(u) = s² (JᵀJ)⁻¹ with s² = |r|²/(m − n), mapped to v by dv/du. A
//! column of J that is zero (the data do not depend on that parameter) or a near-null
//! direction of the column-scaled J (singular value ratio below 1e-6: two parameters move
//! the trajectory the same way) marks the parameters in it as not determined: no σ is given
//! for them, and the result says so.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra_lm as lm;

use crate::measured::{interpolate, Measurement, SignalId};
use crate::model::params::{spec_of, Rule};
use crate::model::Params;
use crate::scenario::Scenario;
use crate::sim::SimConfig;

use super::run::{par_map, params_with, run_case};
use super::vary::check_name;
use super::StudyError;

/// Forward-difference step in the fitted coordinate u.
const FD_STEP: f64 = 1e-3;
/// Singular-value ratio of the column-scaled Jacobian below which a direction is not
/// determined by the data.
const RANK_TOL: f64 = 1e-6;
/// Relative σ above which a determined parameter is reported as poorly determined.
pub const POOR_REL_SIGMA: f64 = 0.5;

/// What to fit: the free parameters and the weight of each measured signal.
#[derive(Debug, Clone, PartialEq)]
pub struct FitSpec {
    pub free: Vec<String>,
    /// Signals compared and their weights; empty: every measured signal, weight 1.
    pub weights: Vec<(SignalId, f64)>,
    /// Solver settings of every run.
    pub config: SimConfig,
    /// Threads for the Jacobian's columns (None: one per core).
    pub jobs: Option<usize>,
}

/// Parses `z=1,p1=0.1`.
pub fn parse_weights(s: &str) -> Result<Vec<(SignalId, f64)>, StudyError> {
    let bad = |message: String| StudyError::Arg {
        origin: format!("--weights {s}"),
        message,
    };
    let mut out: Vec<(SignalId, f64)> = Vec::new();
    for part in s.split(',') {
        let (name, w) = part
            .split_once('=')
            .ok_or_else(|| bad(format!("`{part}`: expected SIGNAL=WEIGHT, e.g. z=1,p1=0.1")))?;
        let sig = SignalId::from_name(name.trim()).ok_or_else(|| {
            bad(format!(
                "unknown signal `{}`; signals: {}",
                name.trim(),
                SignalId::ALL.map(SignalId::name).join(", ")
            ))
        })?;
        let w: f64 = w
            .trim()
            .parse()
            .ok()
            .filter(|w: &f64| w.is_finite() && *w >= 0.0)
            .ok_or_else(|| {
                bad(format!(
                    "weight `{}` must be a finite number >= 0",
                    w.trim()
                ))
            })?;
        if out.iter().any(|(s, _)| *s == sig) {
            return Err(bad(format!("`{sig}` is weighted twice")));
        }
        out.push((sig, w));
    }
    Ok(out)
}

/// How a parameter's value maps to the fitted coordinate u.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Map {
    /// v = exp(u).
    Log,
    /// v = lo + (hi − lo) / (1 + exp(−u)).
    Logistic { lo: f64, hi: f64 },
    /// v = v0 + scale · u.
    Linear { v0: f64, scale: f64 },
}

impl Map {
    fn value(self, u: f64) -> f64 {
        match self {
            Map::Log => u.exp(),
            Map::Logistic { lo, hi } => lo + (hi - lo) / (1.0 + (-u).exp()),
            Map::Linear { v0, scale } => v0 + scale * u,
        }
    }
    fn coord(self, v: f64) -> f64 {
        match self {
            Map::Log => v.ln(),
            Map::Logistic { lo, hi } => {
                let s = (v - lo) / (hi - lo);
                (s / (1.0 - s)).ln()
            }
            Map::Linear { v0, scale } => (v - v0) / scale,
        }
    }
    fn dv_du(self, u: f64) -> f64 {
        match self {
            Map::Log => u.exp(),
            Map::Logistic { lo, hi } => {
                let v = self.value(u);
                (v - lo) * (hi - v) / (hi - lo)
            }
            Map::Linear { scale, .. } => scale,
        }
    }
}

fn map_for(name: &str, v0: f64) -> Result<Map, StudyError> {
    let origin = format!("--free {name}");
    let refuse = |message: String| StudyError::Arg {
        origin: origin.clone(),
        message,
    };
    let Some(spec) = spec_of(name) else {
        return Ok(Map::Linear { v0, scale: 0.01 });
    };
    match spec.rule {
        Rule::Positive => Ok(Map::Log),
        Rule::NonNegative if v0 > 0.0 => Ok(Map::Log),
        Rule::NonNegative => Err(refuse(format!(
            "`{name}` starts at 0; the fit works on log({name}) to keep it >= 0, so start it above 0 (e.g. --set {name}=...)"
        ))),
        Rule::Range(lo, hi) | Rule::AboveUpTo(lo, hi) => {
            if v0 > lo && v0 < hi {
                Ok(Map::Logistic { lo, hi })
            } else {
                Err(refuse(format!(
                    "`{name}` = {v0} starts on the edge of its range ({lo}, {hi}); start it inside (--set {name}=...)"
                )))
            }
        }
    }
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    pub name: String,
    pub start: f64,
    pub value: f64,
    /// ±1σ; None where the data do not determine the parameter.
    pub sigma: Option<f64>,
    /// Why the parameter is not (or poorly) determined, if it is not.
    pub warning: Option<String>,
}

/// A finished fit.
#[derive(Debug, Clone)]
pub struct FitResult {
    pub fitted: Vec<Fitted>,
    /// The fitted parameter set (the start set with the fitted values).
    pub params: Params,
    /// RMS of the weighted residuals at the start and at the solution.
    pub rms_before: f64,
    pub rms_after: f64,
    /// RMS per compared signal in its display unit, before and after.
    pub rms_by_signal: Vec<(SignalId, f64, f64)>,
    /// Simulations run in all.
    pub runs: usize,
    /// Measured samples compared (all signals together).
    pub residuals: usize,
    /// Correlations of the fitted parameters (row-major, n × n; NaN where undetermined).
    pub correlation: Vec<Vec<f64>>,
    /// How Levenberg–Marquardt ended.
    pub termination: String,
    pub converged: bool,
}

/// The compared samples of one signal.
struct Target {
    signal: SignalId,
    /// Weight times the display factor.
    k: f64,
    t: Vec<f64>,
    v: Vec<f64>,
}

/// The least-squares problem the LM crate drives.
struct Problem<'a> {
    base_toml: String,
    names: Vec<String>,
    maps: Vec<Map>,
    /// The start values and their coordinates: a parameter LM leaves where it was keeps its
    /// value bit for bit (exp(ln v) need not be v).
    starts: Vec<f64>,
    u0: Vec<f64>,
    scenario: &'a Scenario,
    spec: &'a FitSpec,
    targets: Vec<Target>,
    sample_dt: f64,
    u: Vec<f64>,
    runs: AtomicUsize,
    /// The last residuals computed, by the point they belong to.
    cache: Mutex<Option<(Vec<f64>, Vec<f64>)>>,
    /// Residual value of a trial point that cannot be run.
    penalty: f64,
}

impl Problem<'_> {
    fn n_residuals(&self) -> usize {
        self.targets.iter().map(|t| t.t.len()).sum()
    }

    fn value(&self, j: usize, u: f64) -> f64 {
        if self.u0.get(j) == Some(&u) {
            self.starts[j]
        } else {
            self.maps[j].value(u)
        }
    }

    fn params_at(&self, u: &[f64]) -> Result<Params, String> {
        let ov: Vec<String> = self
            .names
            .iter()
            .zip(u)
            .enumerate()
            .map(|(j, (n, &u))| format!("{n}={}", self.value(j, u)))
            .collect();
        params_with(&self.base_toml, &ov).map_err(|e| e.to_string())
    }

    /// The weighted residuals at `u`, or why they cannot be had.
    fn eval(&self, u: &[f64]) -> Result<Vec<f64>, String> {
        let p = self.params_at(u)?;
        self.runs.fetch_add(1, Ordering::Relaxed);
        let run = run_case(&p, self.scenario, self.spec.config, Some(self.sample_dt))
            .map_err(|e| e.to_string())?;
        let ts: Vec<f64> = run.samples.iter().map(|s| s.0).collect();
        let mut r = Vec::with_capacity(self.n_residuals());
        for tg in &self.targets {
            let vs: Vec<f64> = run.samples.iter().map(|s| tg.signal.read(&s.1)).collect();
            for (&t, &m) in tg.t.iter().zip(&tg.v) {
                let model = interpolate(&ts, &vs, t)
                    .ok_or_else(|| format!("the run gives no {} at t = {t} s", tg.signal))?;
                r.push(tg.k * (model - m));
            }
        }
        Ok(r)
    }

    fn residuals_at(&self, u: &[f64]) -> Vec<f64> {
        if let Ok(c) = self.cache.lock() {
            if let Some((cu, cr)) = c.as_ref() {
                if cu == u {
                    return cr.clone();
                }
            }
        }
        let r = self
            .eval(u)
            .unwrap_or_else(|_| vec![self.penalty; self.n_residuals()]);
        if let Ok(mut c) = self.cache.lock() {
            *c = Some((u.to_vec(), r.clone()));
        }
        r
    }

    /// Forward differences in u, the columns in parallel; a column whose forward point
    /// cannot run is taken backwards, and is zero if neither can.
    fn jacobian_at(&self, u: &[f64]) -> Vec<Vec<f64>> {
        let r0 = self.residuals_at(u);
        let cols: Vec<usize> = (0..u.len()).collect();
        let col = |&j: &usize| -> Vec<f64> {
            for h in [FD_STEP, -FD_STEP] {
                let mut up = u.to_vec();
                up[j] += h;
                if let Ok(r) = self.eval(&up) {
                    return r.iter().zip(&r0).map(|(a, b)| (a - b) / h).collect();
                }
            }
            vec![0.0; r0.len()]
        };
        par_map(self.spec.jobs, &cols, &col).unwrap_or_else(|_| cols.iter().map(col).collect())
    }
}

impl LeastSquaresProblem<f64, lm::Dyn, lm::Dyn> for Problem<'_> {
    type ResidualStorage = lm::VecStorage<f64, lm::Dyn, lm::U1>;
    type JacobianStorage = lm::VecStorage<f64, lm::Dyn, lm::Dyn>;
    type ParameterStorage = lm::VecStorage<f64, lm::Dyn, lm::U1>;

    fn set_params(&mut self, x: &lm::DVector<f64>) {
        self.u = x.iter().copied().collect();
    }

    fn params(&self) -> lm::DVector<f64> {
        lm::DVector::from_vec(self.u.clone())
    }

    fn residuals(&self) -> Option<lm::DVector<f64>> {
        Some(lm::DVector::from_vec(self.residuals_at(&self.u)))
    }

    fn jacobian(&self) -> Option<lm::DMatrix<f64>> {
        let cols = self.jacobian_at(&self.u);
        let m = self.n_residuals();
        Some(lm::DMatrix::from_fn(m, cols.len(), |i, j| cols[j][i]))
    }
}

fn rms(r: &[f64]) -> f64 {
    if r.is_empty() {
        return 0.0;
    }
    (r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64).sqrt()
}

/// Fits `spec.free` of `start` so that `scenario` run with them matches `measured`.
pub fn fit(
    start: &Params,
    scenario: &Scenario,
    measured: &Measurement,
    spec: &FitSpec,
) -> Result<FitResult, StudyError> {
    let arg = |origin: &str, message: String| StudyError::Arg {
        origin: origin.into(),
        message,
    };
    if spec.free.is_empty() {
        return Err(arg("--free", "name at least one parameter to fit".into()));
    }
    let mut maps = Vec::new();
    let mut u0 = Vec::new();
    let mut starts = Vec::new();
    for (i, name) in spec.free.iter().enumerate() {
        check_name(name, &format!("--free {name}"))?;
        if spec.free[..i].contains(name) {
            return Err(arg("--free", format!("`{name}` is named twice")));
        }
        let v0 = match name.strip_prefix("positions.") {
            Some(k) => {
                let p = &start.positions;
                match k {
                    "1" => p.p1,
                    "2" => p.p2,
                    "3" => p.p3,
                    _ => p.p4,
                }
            }
            None => start.scalar(name).unwrap_or(f64::NAN),
        };
        let m = map_for(name, v0)?;
        starts.push(v0);
        u0.push(m.coord(v0));
        maps.push(m);
    }
    // The compared samples: each weighted signal, inside the run.
    let weights: Vec<(SignalId, f64)> = if spec.weights.is_empty() {
        measured.signals().into_iter().map(|s| (s, 1.0)).collect()
    } else {
        spec.weights.clone()
    };
    let mut targets = Vec::new();
    for &(sig, w) in &weights {
        let Some(vals) = measured.column(sig) else {
            return Err(arg(
                "--weights",
                format!(
                    "`{sig}` is weighted but `{}` does not measure it (it has {})",
                    measured.origin,
                    measured
                        .signals()
                        .iter()
                        .map(|s| s.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        };
        if w == 0.0 {
            continue;
        }
        let (t, v): (Vec<f64>, Vec<f64>) = measured
            .t
            .iter()
            .zip(vals)
            .filter(|(t, _)| **t >= 0.0 && **t <= scenario.duration)
            .map(|(t, v)| (*t, *v))
            .unzip();
        targets.push(Target {
            signal: sig,
            k: w * sig.signal().display.from_si(1.0),
            t,
            v,
        });
    }
    let m: usize = targets.iter().map(|t| t.t.len()).sum();
    if m <= spec.free.len() {
        return Err(arg(
            "--measured",
            format!(
                "`{}` has {m} weighted samples inside the run (0 .. {} s); a fit of {} parameters needs more",
                measured.origin,
                scenario.duration,
                spec.free.len()
            ),
        ));
    }
    let mut problem = Problem {
        base_toml: start.to_toml(),
        names: spec.free.clone(),
        maps: maps.clone(),
        starts: starts.clone(),
        u0: u0.clone(),
        scenario,
        spec,
        targets,
        sample_dt: sample_step(&measured.t),
        u: u0.clone(),
        runs: AtomicUsize::new(0),
        cache: Mutex::new(None),
        penalty: 0.0,
    };
    let r0 = problem
        .eval(&u0)
        .map_err(|e| StudyError::Run(format!("the run with the start values fails: {e}")))?;
    let rms_before = rms(&r0);
    problem.penalty = 1e3 * (1.0 + r0.iter().fold(0.0f64, |a, x| a.max(x.abs())));
    if let Ok(mut c) = problem.cache.lock() {
        *c = Some((u0.clone(), r0.clone()));
    }
    let (problem, report) = LevenbergMarquardt::new()
        .with_ftol(1e-8)
        .with_xtol(1e-8)
        .with_gtol(1e-10)
        .with_patience(40)
        .minimize(problem);
    let u = problem.u.clone();
    let r = problem
        .eval(&u)
        .map_err(|e| StudyError::Run(format!("the run with the fitted values fails: {e}")))?;
    let jac = problem.jacobian_at(&u);
    let params = problem.params_at(&u).map_err(StudyError::Run)?;
    let n = u.len();
    let dof = (r.len() - n) as f64;
    let s2 = r.iter().map(|x| x * x).sum::<f64>() / dof;
    let (cov, undetermined) = covariance(&jac, s2);
    let mut fitted = Vec::new();
    for j in 0..n {
        let value = problem.value(j, u[j]);
        let start_v = starts[j];
        let (sigma, warning) = match &undetermined[j] {
            Some(why) => (None, Some(why.replace("{}", &spec.free[j]))),
            None => {
                let s = cov[j][j].sqrt() * maps[j].dv_du(u[j]).abs();
                let warn = (s > POOR_REL_SIGMA * value.abs()).then(|| {
                    format!(
                        "poorly determined: ±1σ is {:.0} % of the value",
                        100.0 * s / value.abs()
                    )
                });
                (Some(s), warn)
            }
        };
        fitted.push(Fitted {
            name: spec.free[j].clone(),
            start: start_v,
            value,
            sigma,
            warning,
        });
    }
    let correlation = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    if undetermined[i].is_some() || undetermined[j].is_some() {
                        f64::NAN
                    } else {
                        cov[i][j] / (cov[i][i] * cov[j][j]).sqrt()
                    }
                })
                .collect()
        })
        .collect();
    let mut rms_by_signal = Vec::new();
    let mut at = 0;
    for tg in &problem.targets {
        let len = tg.t.len();
        let k = tg.k / tg.signal.signal().display.from_si(1.0);
        let un = |v: &[f64]| rms(&v.iter().map(|x| x / k).collect::<Vec<_>>());
        rms_by_signal.push((tg.signal, un(&r0[at..at + len]), un(&r[at..at + len])));
        at += len;
    }
    Ok(FitResult {
        fitted,
        params,
        rms_before,
        rms_after: rms(&r),
        rms_by_signal,
        runs: problem.runs.load(Ordering::Relaxed),
        residuals: r.len(),
        correlation,
        termination: format!("{:?}", report.termination),
        converged: report.termination.was_successful(),
    })
}

/// The model's sampling step for a measurement: its own step when its times are evenly
/// spaced (then the model is sampled at the measured times), else 1e-4 s.
fn sample_step(t: &[f64]) -> f64 {
    if t.len() >= 2 {
        let d = t[1] - t[0];
        let even = d > 0.0
            && (t[0] / d - (t[0] / d).round()).abs() < 1e-6
            && t.windows(2).all(|w| ((w[1] - w[0]) - d).abs() <= 1e-6 * d);
        if even && d <= 1e-3 {
            return d;
        }
    }
    1e-4
}

/// cov(u) = s² (JᵀJ)⁻¹ from the column-scaled SVD of J, and for each parameter why it is not
/// determined (a zero column, or a part in a near-null direction).
fn covariance(jac: &[Vec<f64>], s2: f64) -> (Vec<Vec<f64>>, Vec<Option<String>>) {
    let n = jac.len();
    let m = jac.first().map_or(0, Vec::len);
    let norms: Vec<f64> = jac
        .iter()
        .map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt())
        .collect();
    let max_norm = norms.iter().fold(0.0f64, |a, &b| a.max(b));
    let mut why: Vec<Option<String>> = norms
        .iter()
        .map(|&nj| {
            (nj.is_nan() || nj <= 1e-12 * max_norm || nj == 0.0).then(|| {
                "not determined: the measured signals do not change when {} does (its column of the Jacobian is zero)".to_string()
            })
        })
        .collect();
    let scaled = nalgebra::DMatrix::from_fn(m, n, |i, j| {
        if norms[j] > 0.0 {
            jac[j][i] / norms[j]
        } else {
            0.0
        }
    });
    let svd = scaled.svd(false, true);
    let mut cov = vec![vec![f64::NAN; n]; n];
    let Some(vt) = svd.v_t else {
        return (cov, why);
    };
    let sv = &svd.singular_values;
    let smax = sv.iter().fold(0.0f64, |a, &b| a.max(b));
    for k in 0..sv.len() {
        if sv[k] < RANK_TOL * smax {
            // The parameters that make up the near-null direction.
            let members: Vec<usize> = (0..n)
                .filter(|&j| vt[(k, j)].abs() > 0.2 && why[j].is_none())
                .collect();
            for &j in &members {
                why[j] = Some(
                    "not determined: {} changes the measured signals only together with others in the same way (the Jacobian is rank-deficient)".to_string(),
                );
            }
        }
    }
    for i in 0..n {
        for j in 0..n {
            if why[i].is_some() || why[j].is_some() {
                continue;
            }
            // (JᵀJ)⁻¹ = D⁻¹ V Σ⁻² Vᵀ D⁻¹ over the determined directions.
            let mut c = 0.0;
            for k in 0..sv.len() {
                if sv[k] >= RANK_TOL * smax {
                    c += vt[(k, i)] * vt[(k, j)] / (sv[k] * sv[k]);
                }
            }
            cov[i][j] = s2 * c / (norms[i] * norms[j]);
        }
    }
    (cov, why)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_round_trip_and_respect_bounds() {
        for (m, v) in [
            (Map::Log, 360200.0),
            (Map::Logistic { lo: 0.0, hi: 1.0 }, 0.61),
            (
                Map::Linear {
                    v0: 0.01,
                    scale: 0.01,
                },
                0.012,
            ),
        ] {
            let u = m.coord(v);
            assert!((m.value(u) - v).abs() < 1e-12 * v.abs().max(1.0), "{m:?}");
            let h = 1e-6;
            let fd = (m.value(u + h) - m.value(u - h)) / (2.0 * h);
            assert!((fd - m.dv_du(u)).abs() < 1e-6 * fd.abs().max(1e-9), "{m:?}");
        }
        let m = Map::Logistic { lo: 0.0, hi: 1.0 };
        assert!(m.value(50.0) <= 1.0 && m.value(-50.0) >= 0.0);
        assert!(Map::Log.value(-800.0) >= 0.0);
    }

    #[test]
    fn weights_parse() {
        let w = parse_weights("z=1, p1=0.1").unwrap();
        assert_eq!(w, vec![(SignalId::Z, 1.0), (SignalId::P1, 0.1)]);
        assert!(parse_weights("q=1").is_err());
        assert!(parse_weights("z=-1").is_err());
        assert!(parse_weights("z=1,z=2").is_err());
    }

    #[test]
    fn covariance_of_a_line_fit_and_a_zero_column() {
        // r = a·x + b·1 − y: J = [x, 1]; cov of (a, b) by the textbook formula.
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let jac = vec![x.clone(), vec![1.0; 10]];
        let (cov, why) = covariance(&jac, 1.0);
        assert!(why.iter().all(Option::is_none));
        let sxx: f64 = x.iter().map(|v| (v - 4.5) * (v - 4.5)).sum();
        assert!((cov[0][0] - 1.0 / sxx).abs() < 1e-12, "{cov:?}");
        let (_, why) = covariance(&[x.clone(), vec![0.0; 10]], 1.0);
        assert!(why[0].is_none() && why[1].is_some());
        let (_, why) = covariance(&[x.clone(), x.iter().map(|v| 2.0 * v).collect()], 1.0);
        assert!(why[0].is_some() && why[1].is_some(), "{why:?}");
    }
}

//! Cross-checks of the main mode and the friction's own oscillation (issue 22, item 4):
//! the textbook hydraulic natural frequency, the log decrement of a ringing signal, and
//! stick–slip limit cycles found in the event stream.
//!
//! - [`hydraulic_natural`]: ω_h of the piston's mass on the oil springs of its two chambers,
//!   the designer's first estimate;
//! - [`log_decrement`]: frequency and damping ratio from the successive extrema of a ringing
//!   signal, the rig engineer's estimate from an oscilloscope trace;
//! - [`stick_slip_cycle`]: a limit cycle of stick and slip (the piston hunting about its
//!   target, or chattering in one place) — a nonlinear oscillation a linearisation cannot
//!   predict, so it is reported as such and not as a mode.

use crate::model::hydraulics::chamber_capacitances;
use crate::model::CylinderModel;
use crate::run::events::{Detail, EventKind, ModelEvent};

/// The textbook hydraulic natural frequency at piston position z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydraulicNatural {
    /// The chambers' oil volumes V1, V2 at z, dead volumes included \[m³\].
    pub v1: f64,
    pub v2: f64,
    /// The oil's stiffness on the piston, k_h = E_c·A²·(1/V1 + 1/V2) \[N/m\].
    pub k_h: f64,
    /// ω_h = √(k_h / m) \[rad/s\].
    pub omega: f64,
    pub freq_hz: f64,
    /// ζ_h = R_v / (2·√(k_h·m)), the piston's viscous friction R_v (eq. 2.8) on that spring.
    pub zeta: f64,
}

/// ω_h of the piston's mass m on its two chambers' oil, closed (no flow in or out):
/// ω_h² = E_c·A²/m · (1/V1 + 1/V2), the two-chamber form of the textbook ω_h = √(4βA²/(V·m))
/// (which it equals for a piston at mid-stroke, V1 = V2 = V/2), with β the bulk modulus E_c
/// (eq. 2.7) and V_i the chambers' volumes at z, dead volumes V_d = C_min·E_c included.
/// With `variable_C` off the model's chambers have C_max each: V_i = C_max·E_c.
pub fn hydraulic_natural(model: &CylinderModel, z: f64) -> HydraulicNatural {
    let p = &model.params;
    let (c1, c2) = chamber_capacitances(p, &model.derived, z);
    let (v1, v2) = (c1 * p.E_c, c2 * p.E_c);
    let k_h = p.E_c * p.A * p.A * (1.0 / v1 + 1.0 / v2);
    let omega = (k_h / p.m).sqrt();
    HydraulicNatural {
        v1,
        v2,
        k_h,
        omega,
        freq_hz: omega / std::f64::consts::TAU,
        zeta: model.derived.r_v / (2.0 * (k_h * p.m).sqrt()),
    }
}

/// The frequency and the damping of a ringing from its extrema.
#[derive(Debug, Clone, PartialEq)]
pub struct LogDecrement {
    /// From the mean interval between successive extrema (half a period each) \[Hz\].
    pub freq_hz: f64,
    /// The logarithmic decrement per period, δ = ln(A_k / A_{k+1}).
    pub delta: f64,
    /// ζ = δ / √(4π² + δ²).
    pub zeta: f64,
    /// How many half-cycles (peak-to-peak swings) the estimate used.
    pub swings: usize,
    /// The first swing's half peak-to-peak amplitude (the signal's unit).
    pub amplitude: f64,
}

/// A swing smaller than this share of the first is noise, not ringing.
pub const NOISE_SHARE: f64 = 0.02;

/// The log decrement of `y` (sampled every `dt`), detrended by a least-squares line: the
/// extrema of y (a sample above or below
/// both neighbours, refined by a parabola), the swings between successive extrema
/// (peak-to-peak, so a slow drift under the ringing cancels to first order), and δ from the
/// least-squares slope of ln(swing) over the half-cycles, ×2 per period. Swings are used
/// from the largest on while they stay above [`NOISE_SHARE`] of it; `None` with fewer than
/// three swings (no ringing to measure).
pub fn log_decrement(y: &[f64], dt: f64) -> Option<LogDecrement> {
    let mut y = y.to_vec();
    super::spectrum::detrend(&mut y);
    log_decrement_of(&y, dt)
}

/// [`log_decrement`] of `y` as it is, not detrended: for a signal about a known level (z
/// about its target), where a line through a settling approach would add a swing of its own.
pub fn log_decrement_of(y: &[f64], dt: f64) -> Option<LogDecrement> {
    let mut ext: Vec<(f64, f64)> = Vec::new();
    for k in 1..y.len().saturating_sub(1) {
        let (a, b, c) = (y[k - 1], y[k], y[k + 1]);
        let is_max = b > a && b >= c;
        let is_min = b < a && b <= c;
        if !(is_max || is_min) {
            continue;
        }
        let den = a - 2.0 * b + c;
        let s = if den != 0.0 {
            (0.5 * (a - c) / den).clamp(-0.5, 0.5)
        } else {
            0.0
        };
        // strict extrema of a sampled signal alternate (a plateau gives one, at its start)
        ext.push(((k as f64 + s) * dt, b - 0.25 * (a - c) * s));
    }
    let swings: Vec<(f64, f64)> = ext
        .windows(2)
        .map(|w| (0.5 * (w[0].0 + w[1].0), (w[1].1 - w[0].1).abs()))
        .collect();
    let start = swings
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))?
        .0;
    let first = swings[start].1;
    if !first.is_finite() || first <= 0.0 {
        return None;
    }
    let used: Vec<(f64, f64)> = swings[start..]
        .iter()
        .copied()
        .take_while(|s| s.1 >= NOISE_SHARE * first)
        .collect();
    if used.len() < 3 {
        return None;
    }
    // ln(swing_k) = a − (δ/2)·k: least squares over k
    let n = used.len() as f64;
    let km = (n - 1.0) / 2.0;
    let lm = used.iter().map(|s| s.1.ln()).sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, s) in used.iter().enumerate() {
        let dk = k as f64 - km;
        sxy += dk * (s.1.ln() - lm);
        sxx += dk * dk;
    }
    let delta = -2.0 * sxy / sxx;
    let half = (used[used.len() - 1].0 - used[0].0) / (n - 1.0);
    let zeta = delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt();
    Some(LogDecrement {
        freq_hz: 0.5 / half,
        delta,
        zeta,
        swings: used.len(),
        amplitude: 0.5 * first,
    })
}

/// A stick–slip limit cycle: the piston sticking and slipping again and again.
#[derive(Debug, Clone, PartialEq)]
pub struct StickSlipCycle {
    /// The target the sticks are held from, if one was commanded.
    pub target: Option<u8>,
    /// Whether the piston sticks on both sides of the target in turn (hunting about it), or
    /// on one side only (chatter: it slips and sticks again in one place).
    pub about_target: bool,
    /// How many sticks the cycle holds (each after a slip).
    pub sticks: usize,
    /// The mean time from one stick to the next of the same side \[s\]: two sticks a period
    /// when hunting about the target, one when chattering.
    pub period_s: f64,
    /// Half the mean distance between successive sticks' positions \[m\] (0 for a piston that
    /// sticks in one place).
    pub amplitude_m: f64,
    /// The sticks' mean distance from the target \[m\].
    pub offset_m: f64,
    /// The span the cycle was found in \[s\].
    pub from: f64,
    pub to: f64,
}

/// A stick: when \[s\], where (z \[m\]) and the target it is held from (number, z \[m\]).
type Stick = (f64, f64, Option<(u8, f64)>);

/// The fewest sticks (each after a slip) that make a cycle.
pub const MIN_STICKS: usize = 3;

/// The last stick–slip limit cycle in `events`: a run of at least [`MIN_STICKS`] stick events
/// about one target, each but the last followed by a slip, with no control change between
/// (a new command starts a new move, not a cycle).
pub fn stick_slip_cycle(events: &[ModelEvent]) -> Option<StickSlipCycle> {
    // the sticks since the last control change, with their position and target
    let mut sticks: Vec<Stick> = Vec::new();
    for e in events {
        match (e.kind, e.detail) {
            (EventKind::Valve1 | EventKind::Valve2 | EventKind::Sleeve | EventKind::Damper, _) => {
                sticks.clear();
            }
            (EventKind::Stick, Detail::Friction { z, target, .. }) => {
                if sticks
                    .last()
                    .is_some_and(|s| s.2.map(|t| t.0) != target.map(|t| t.0))
                {
                    sticks.clear();
                }
                sticks.push((e.t, z, target));
            }
            _ => {}
        }
    }
    let slips = |from: f64, to: f64| {
        events
            .iter()
            .any(|e| e.kind == EventKind::Slip && e.t > from && e.t < to)
    };
    // back from the last stick while the one before it slipped again before this one
    let mut first = sticks.len().saturating_sub(1);
    while first > 0 && slips(sticks[first - 1].0, sticks[first].0) {
        first -= 1;
    }
    let run = sticks.get(first..).unwrap_or_default();
    if run.len() < MIN_STICKS {
        return None;
    }
    let target = run[0].2;
    let zt = target.map_or(0.0, |t| t.1);
    let side = |z: f64| z > zt;
    let alternations = run
        .windows(2)
        .filter(|w| side(w[0].1) != side(w[1].1))
        .count();
    let about = target.is_some() && alternations * 2 >= run.len() - 1;
    let span = run[run.len() - 1].0 - run[0].0;
    let gaps = (run.len() - 1) as f64;
    let amplitude = run.windows(2).map(|w| (w[1].1 - w[0].1).abs()).sum::<f64>() / gaps / 2.0;
    let offset = run.iter().map(|s| (s.1 - zt).abs()).sum::<f64>() / run.len() as f64;
    Some(StickSlipCycle {
        target: target.map(|t| t.0),
        about_target: about,
        sticks: run.len(),
        period_s: if about {
            2.0 * span / gaps
        } else {
            span / gaps
        },
        amplitude_m: amplitude,
        offset_m: offset,
        from: run[0].0,
        to: run[run.len() - 1].0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Friction;

    fn ringing(f: f64, zeta: f64, dt: f64, n: usize, drift: f64) -> Vec<f64> {
        let w = std::f64::consts::TAU * f;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                3.0 * (-zeta * w * t).exp() * (wd * t + 0.3).cos() + drift * t + 1.0
            })
            .collect()
    }

    #[test]
    fn the_log_decrement_of_a_damped_sinusoid_is_its_damping() {
        for (f, zeta) in [(750.0, 0.05), (1900.0, 0.09), (6.5, 0.2), (120.0, 0.01)] {
            let dt = 1.0 / (f * 200.0);
            // drift of a tenth of the amplitude per period
            let y = ringing(f, zeta, dt, 200 * 30, 0.3 * f);
            let d = log_decrement(&y, dt).unwrap();
            assert!(
                (d.zeta / zeta - 1.0).abs() < 0.05,
                "{f} Hz: {d:?} vs ζ {zeta}"
            );
            let fd = f * (1.0 - zeta * zeta).sqrt();
            assert!((d.freq_hz / fd - 1.0).abs() < 0.01, "{f} Hz: {d:?}");
            assert!(d.swings >= 3);
        }
        // a ramp has no ringing
        let ramp: Vec<f64> = (0..1000).map(|k| k as f64).collect();
        assert!(log_decrement(&ramp, 1e-3).is_none());
    }

    fn stick(t: f64, z: f64) -> ModelEvent {
        let mut e = ModelEvent::new(t, EventKind::Stick, "stick");
        e.detail = Detail::Friction {
            from: Friction::SlidingPos,
            to: Friction::Stuck,
            z,
            target: Some((1, 0.0)),
        };
        e
    }

    #[test]
    fn hunting_about_the_target_is_a_cycle_and_one_stick_is_not() {
        let mut ev = vec![ModelEvent::new(0.0, EventKind::Valve1, "valve")];
        for k in 0..6 {
            let t = 0.1 + 0.01 * k as f64;
            let z = if k % 2 == 0 { 1e-3 } else { -1e-3 };
            ev.push(ModelEvent::new(t - 0.004, EventKind::Slip, "slip"));
            ev.push(stick(t, z));
        }
        let c = stick_slip_cycle(&ev).unwrap();
        assert!(c.about_target && c.sticks == 6, "{c:?}");
        assert!((c.period_s - 0.02).abs() < 1e-12, "{c:?}");
        assert!((c.amplitude_m - 1e-3).abs() < 1e-12, "{c:?}");
        // chatter on one side
        let mut one = vec![ModelEvent::new(0.0, EventKind::Valve1, "valve")];
        for k in 0..4 {
            one.push(ModelEvent::new(
                0.1 + 0.002 * k as f64,
                EventKind::Slip,
                "slip",
            ));
            one.push(stick(0.101 + 0.002 * k as f64, -2e-3));
        }
        let c = stick_slip_cycle(&one).unwrap();
        assert!(!c.about_target && c.amplitude_m == 0.0, "{c:?}");
        // one move, one stick: no cycle
        let once = vec![
            ModelEvent::new(0.0, EventKind::Slip, "slip"),
            stick(0.1, -1e-3),
        ];
        assert!(stick_slip_cycle(&once).is_none());
        // sticks that do not slip again between them are no cycle
        let mut held = vec![ModelEvent::new(0.0, EventKind::Valve1, "valve")];
        held.extend((0..4).map(|k| stick(0.1 + 0.01 * k as f64, 1e-3)));
        assert!(stick_slip_cycle(&held).is_none());
    }
}

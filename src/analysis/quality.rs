//! Quality factors of a positioning move (paper §3, SPEC §7).

use serde::{Deserialize, Serialize};

/// The paper's five quality factors of one move.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct QualityFactors {
    /// δp: overshoot, (max s − s_f)/s_f [%].
    pub overshoot_pct: f64,
    /// t_p: positional setting time, the last time |s − s_f| > 2 % of s_f [ms].
    pub setting_time_ms: f64,
    /// T: time constant, the first time s reaches 63.2 % of s_f [ms].
    pub time_constant_ms: f64,
    /// δ0: oscillation, A2/A1 (first undershoot after the first overshoot) [%].
    pub oscillation_pct: f64,
    /// |Δz|: position deviation, |z_end − z_target| [mm].
    pub deviation_mm: f64,
}

/// Quality factors from the piston's trajectory `(t, z)` over a move's window (first sample at
/// the switching instant `t_start`, last at the window's end), evaluated on that grid.
pub fn quality_factors(
    trace: &[(f64, f64)],
    t_start: f64,
    z_start: f64,
    z_target: f64,
) -> QualityFactors {
    let Some(&(_, z_end)) = trace.last() else {
        return QualityFactors::default();
    };
    let deviation_mm = (z_end - z_target).abs() * 1e3;
    let dir = if z_target >= z_start { 1.0 } else { -1.0 };
    let s: Vec<(f64, f64)> = trace
        .iter()
        .map(|&(t, z)| (t - t_start, (z - z_start) * dir))
        .collect();
    let s_f = s.last().map_or(0.0, |p| p.1);
    // A move that ends where it began has no travel to measure factors against.
    if s_f <= 1e-9 {
        return QualityFactors {
            deviation_mm,
            ..QualityFactors::default()
        };
    }
    let s_max = s.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let overshoot_pct = ((s_max - s_f) / s_f * 100.0).max(0.0);
    let band = 0.02 * s_f;
    let setting_time_ms = s
        .iter()
        .rev()
        .find(|p| (p.1 - s_f).abs() > band)
        .map_or(0.0, |p| p.0 * 1e3);
    let time_constant_ms = s
        .iter()
        .find(|p| p.1 >= 0.632 * s_f)
        .map_or(f64::NAN, |p| p.0 * 1e3);
    // First excursion above s_f (A1), then the first excursion below it after that (A2).
    let mut i = 0;
    while i < s.len() && s[i].1 <= s_f {
        i += 1;
    }
    let mut a1: f64 = 0.0;
    while i < s.len() && s[i].1 > s_f {
        a1 = a1.max(s[i].1 - s_f);
        i += 1;
    }
    let mut a2: f64 = 0.0;
    while i < s.len() && s[i].1 < s_f {
        a2 = a2.max(s_f - s[i].1);
        i += 1;
    }
    let oscillation_pct = if a1 > 0.0 { a2 / a1 * 100.0 } else { 0.0 };
    QualityFactors {
        overshoot_pct,
        setting_time_ms,
        time_constant_ms,
        oscillation_pct,
        deviation_mm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_order_step() {
        // A damped step from 0 to 1 with a known overshoot.
        let zeta: f64 = 0.3;
        let wn = 50.0;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let trace: Vec<(f64, f64)> = (0..=100_000)
            .map(|k| {
                let t = k as f64 * 1e-5;
                let y = 1.0
                    - (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin());
                (t, y)
            })
            .collect();
        let q = quality_factors(&trace, 0.0, 0.0, 1.0);
        let expect = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp() * 100.0;
        assert!((q.overshoot_pct - expect).abs() < 0.01, "{q:?}");
        // A2/A1 of a second-order loop is the same decay ratio again.
        assert!((q.oscillation_pct - expect).abs() < 0.05, "{q:?}");
        assert!(q.deviation_mm < 1e-3);
    }
}

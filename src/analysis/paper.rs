//! The quality factors the paper reports, and why some cannot be matched (SPEC §7).

use super::quality::QualityFactors;

/// The paper's values without the damper (its Fig. 6).
pub const PAPER_NO_DAMPER: QualityFactors = QualityFactors {
    overshoot_pct: 5.0,
    setting_time_ms: 90.0,
    time_constant_ms: 33.0,
    oscillation_pct: 75.0,
    deviation_mm: 1.2,
};

/// The paper's values with the damper (its Fig. 9).
pub const PAPER_DAMPER: QualityFactors = QualityFactors {
    overshoot_pct: 7.5,
    setting_time_ms: 65.0,
    time_constant_ms: 26.0,
    oscillation_pct: 50.0,
    deviation_mm: 0.7,
};

/// One row of the comparison table.
pub struct FactorRow {
    pub symbol: &'static str,
    pub name: &'static str,
    pub unit: &'static str,
    pub get: fn(&QualityFactors) -> f64,
    /// Why the model cannot match the paper's value in a case, if it cannot.
    pub reason_no_damper: Option<&'static str>,
    pub reason_damper: Option<&'static str>,
}

const BYPASS: &str = "a bypass between the chambers can only slow the travel, so the damper cannot shorten T or t_p below the undamped run (SPEC §7)";

/// The five rows, in the paper's order.
pub const ROWS: [FactorRow; 5] = [
    FactorRow {
        symbol: "δp",
        name: "overshoot",
        unit: "%",
        get: |q| q.overshoot_pct,
        reason_no_damper: None,
        reason_damper: Some("the damper values the paper leaves out are fitted to its |Δz|; the larger overshoot the paper reports comes with a faster travel that a bypass damper cannot give (SPEC §7)"),
    },
    FactorRow {
        symbol: "t_p",
        name: "setting time",
        unit: "ms",
        get: |q| q.setting_time_ms,
        reason_no_damper: None,
        reason_damper: Some(BYPASS),
    },
    FactorRow { symbol: "T", name: "time constant", unit: "ms", get: |q| q.time_constant_ms, reason_no_damper: None, reason_damper: Some(BYPASS) },
    FactorRow {
        symbol: "δ0",
        name: "oscillation",
        unit: "%",
        get: |q| q.oscillation_pct,
        reason_no_damper: Some("friction that leaves a 1.2 mm stuck offset stops the piston before a second swing; even a frictionless loop with 5 % overshoot has A2/A1 = 5 % (SPEC §7)"),
        reason_damper: Some("the piston sticks after its first overshoot, so there is no second swing to measure (SPEC §7)"),
    },
    FactorRow { symbol: "|Δz|", name: "position deviation", unit: "mm", get: |q| q.deviation_mm, reason_no_damper: None, reason_damper: None },
];

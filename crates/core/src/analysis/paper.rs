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

/// One quality factor: the one table the report, the window, the console text, the
/// recordings and the JSON field names take their symbol, name, unit and digits from.
pub struct FactorRow {
    /// The paper's symbol.
    pub symbol: &'static str,
    pub name: &'static str,
    pub unit: &'static str,
    /// The field of [`QualityFactors`] (the JSON key and the recording's `quality/<field>`).
    pub field: &'static str,
    /// Decimals the value is written with.
    pub decimals: usize,
    pub get: fn(&QualityFactors) -> f64,
    /// Whether the factor is defined only for a move that settled (all but |Δz|, which the
    /// end position alone gives).
    pub needs_settling: bool,
    /// Why the model cannot match the paper's value in a case, if it cannot.
    pub reason_no_damper: Option<&'static str>,
    pub reason_damper: Option<&'static str>,
}

impl FactorRow {
    /// `"name [unit]"`, e.g. "overshoot [%]".
    pub fn label(&self) -> String {
        format!("{} [{}]", self.name, self.unit)
    }

    /// The value with its unit, e.g. "5.00 %".
    pub fn value_text(&self, q: &QualityFactors) -> String {
        format!("{:.*} {}", self.decimals, (self.get)(q), self.unit)
    }
}

const BYPASS: &str = "a bypass between the chambers can only slow the travel, so the damper cannot shorten T or t_p below the undamped run (SPEC §7)";

/// The five rows, in the paper's order.
pub const ROWS: [FactorRow; 5] = [
    FactorRow {
        symbol: "δp",
        name: "overshoot",
        unit: "%",
        field: "overshoot_pct",
        decimals: 2,
        needs_settling: true,
        get: |q| q.overshoot_pct,
        reason_no_damper: None,
        reason_damper: Some("the damper values the paper leaves out are fitted to its |Δz|; the larger overshoot the paper reports comes with a faster travel that a bypass damper cannot give (SPEC §7)"),
    },
    FactorRow {
        symbol: "t_p",
        name: "setting time (2 %)",
        unit: "ms",
        field: "setting_time_ms",
        decimals: 1,
        needs_settling: true,
        get: |q| q.setting_time_ms,
        reason_no_damper: None,
        reason_damper: Some(BYPASS),
    },
    FactorRow {
        symbol: "T",
        name: "time constant",
        unit: "ms",
        field: "time_constant_ms",
        decimals: 1,
        needs_settling: true,
        get: |q| q.time_constant_ms,
        reason_no_damper: None,
        reason_damper: Some(BYPASS),
    },
    FactorRow {
        symbol: "δ0",
        name: "oscillation",
        unit: "%",
        field: "oscillation_pct",
        decimals: 1,
        needs_settling: true,
        get: |q| q.oscillation_pct,
        reason_no_damper: Some("friction that leaves a 1.2 mm stuck offset stops the piston before a second swing; even a frictionless loop with 5 % overshoot has A2/A1 = 5 % (SPEC §7)"),
        reason_damper: Some("the piston sticks after its first overshoot, so there is no second swing to measure (SPEC §7)"),
    },
    FactorRow {
        symbol: "|Δz|",
        name: "position deviation",
        unit: "mm",
        field: "deviation_mm",
        decimals: 3,
        needs_settling: false,
        get: |q| q.deviation_mm,
        reason_no_damper: None,
        reason_damper: None,
    },
];

/// The factors in words on one line, e.g. "overshoot 5.00 %, setting time (2 %) 90.0 ms, …".
pub fn factors_text(q: &QualityFactors, sep: &str) -> String {
    ROWS.iter()
        .map(|r| format!("{} {}", r.name, r.value_text(q)))
        .collect::<Vec<_>>()
        .join(sep)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_row_names_its_json_field_and_reads_it() {
        let q = QualityFactors {
            overshoot_pct: 1.0,
            setting_time_ms: 2.0,
            time_constant_ms: 3.0,
            oscillation_pct: 4.0,
            deviation_mm: 5.0,
        };
        let json = serde_json::to_value(q).unwrap();
        let fields = json.as_object().unwrap();
        assert_eq!(fields.len(), ROWS.len());
        for r in &ROWS {
            assert_eq!(fields[r.field].as_f64(), Some((r.get)(&q)), "{}", r.field);
        }
        assert_eq!(ROWS[0].value_text(&q), "1.00 %");
        assert_eq!(ROWS[4].label(), "position deviation [mm]");
    }
}

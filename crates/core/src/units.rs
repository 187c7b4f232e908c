//! Display units. Everything inside the program is SI; these are the units the window, the
//! plots, the figures and the viewer's labels show, and the one place their factors live.
//!
//! `Unit::new` is refused everywhere else by `clippy.toml`, so a new unit is named here.
#![allow(clippy::disallowed_methods)]

/// A display unit: its symbol and the SI value of one of it (1 MPa = 1e6 Pa).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub symbol: &'static str,
    /// SI value of one display unit.
    pub si: f64,
}

impl Unit {
    /// A unit of `si` SI units.
    pub const fn new(symbol: &'static str, si: f64) -> Self {
        Self { symbol, si }
    }

    /// An SI value in this unit.
    pub fn from_si(self, v: f64) -> f64 {
        v / self.si
    }

    /// A value in this unit in SI.
    pub fn to_si(self, v: f64) -> f64 {
        v * self.si
    }

    /// `"{label} [{symbol}]"`, the form every axis and series label takes.
    pub fn label(self, label: &str) -> String {
        format!("{label} [{}]", self.symbol)
    }
}

/// Seconds.
/// `v` with `decimals` decimals, never "-0.000" (a negative number that rounds to zero is
/// written as zero).
pub fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

pub const S: Unit = Unit::new("s", 1.0);
/// Milliseconds.
pub const MS: Unit = Unit::new("ms", 1e-3);
/// Metres.
pub const M: Unit = Unit::new("m", 1.0);
/// Millimetres.
pub const MM: Unit = Unit::new("mm", 1e-3);
/// Square centimetres.
pub const CM2: Unit = Unit::new("cm²", 1e-4);
/// Metres per second.
pub const M_S: Unit = Unit::new("m/s", 1.0);
/// Pascal.
pub const PA: Unit = Unit::new("Pa", 1.0);
/// Megapascal.
pub const MPA: Unit = Unit::new("MPa", 1e6);
/// Cubic metres per second (the CSV's flow unit).
pub const M3_S: Unit = Unit::new("m^3/s", 1.0);
/// Litres per minute (how a hydraulic engineer reads a flow: 1e-4 m³/s = 6 L/min).
pub const L_MIN: Unit = Unit::new("L/min", 1e-3 / 60.0);
/// Newton.
pub const N: Unit = Unit::new("N", 1.0);
/// Kilogram.
pub const KG: Unit = Unit::new("kg", 1.0);
/// Pascal seconds (viscosity).
pub const PA_S: Unit = Unit::new("Pa s", 1.0);
/// A quadratic throttle's resistance R_th.
pub const R_TH: Unit = Unit::new("Pa^0.5 s/m³", 1.0);
/// A linear (leak) resistance R_l.
pub const R_L: Unit = Unit::new("Pa s/m³", 1.0);
/// Degrees of angle.
pub const DEG: Unit = Unit::new("deg", 1.0);
/// Megabytes (file sizes in the status line).
pub const MB: Unit = Unit::new("MB", 1e6);
/// A conduit's inertance I_l.
pub const INERTANCE: Unit = Unit::new("Pa s²/m³", 1.0);
/// A hydraulic capacitance (conduits, chambers, accumulator).
pub const CAPACITANCE: Unit = Unit::new("m³/Pa", 1.0);
/// Kilogram per cubic metre (density).
pub const KG_M3: Unit = Unit::new("kg/m³", 1.0);
/// Newton seconds per metre (a mechanical damping).
pub const N_S_M: Unit = Unit::new("N s/m", 1.0);
/// Newton per metre (a stiffness).
pub const N_M: Unit = Unit::new("N/m", 1.0);
/// Metres per newton (a compliance).
pub const M_N: Unit = Unit::new("m/N", 1.0);
/// A pure number (discharge coefficients).
pub const ONE: Unit = Unit::new("-", 1.0);
/// Watt (the bond graph's powers).
pub const W: Unit = Unit::new("W", 1.0);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_go_both_ways() {
        assert_eq!(MPA.from_si(15e6), 15.0);
        assert_eq!(MPA.to_si(15.0), 15e6);
        assert!((MM.from_si(0.04) - 40.0).abs() < 1e-12);
        assert!((L_MIN.from_si(1e-4) - 6.0).abs() < 1e-12);
        assert!((MS.from_si(MS.to_si(33.0)) - 33.0).abs() < 1e-12);
        assert_eq!(MM.label("z"), "z [mm]");
    }

    #[test]
    fn no_negative_zero_is_written() {
        assert_eq!(fixed(-1e-9, 6), "0.000000");
        assert_eq!(fixed(-0.0, 3), "0.000");
        assert_eq!(fixed(-0.0005, 3), "-0.001");
        assert_eq!(fixed(0.04, 6), "0.040000");
    }
}

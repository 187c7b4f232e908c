//! The program's pressure colours and their legend: absolute pressures on viridis
//! (perceptually uniform), or pressures relative to the chambers' mean on a diverging map, so
//! that p1 > p2 reads at a glance (the two chambers on opposite sides of the neutral colour).
//! Colours are linear RGB in [0, 1] unless a function says sRGB.

use hydropos_palette::{DIVERGING_SRGB, VIRIDIS_SRGB};

// The transfer functions live with the colour table, which converts with them too.
pub use hydropos_palette::{linear_to_srgb, srgb_to_linear};

/// The viridis colour at u in [0, 1] (clamped), sRGB.
pub fn viridis_srgb(u: f64) -> [f32; 3] {
    sample(&VIRIDIS_SRGB, u)
}

/// The diverging map's colour at u in [0, 1] (clamped; 0.5 the neutral one), sRGB.
pub fn diverging_srgb(u: f64) -> [f32; 3] {
    sample(&DIVERGING_SRGB, u)
}

/// How the oil is coloured by its pressure.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum PressureColours {
    /// Tank to supply pressure on viridis.
    #[default]
    Absolute,
    /// Relative to the chambers' mean, auto-ranged, on the diverging map.
    Difference,
}

impl PressureColours {
    pub const ALL: [PressureColours; 2] = [PressureColours::Absolute, PressureColours::Difference];

    /// The name on the command line and in the window.
    pub fn name(self) -> &'static str {
        match self {
            PressureColours::Absolute => "absolute",
            PressureColours::Difference => "difference",
        }
    }

    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == s)
    }
}

/// A colour table's colour at u in [0, 1] (clamped, NaN at 0), linearly interpolated.
fn sample(table: &[[f32; 3]], u: f64) -> [f32; 3] {
    let u = if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = u * (table.len() - 1) as f64;
    let i = (x.floor() as usize).min(table.len() - 2);
    let f = (x - i as f64) as f32;
    let (a, b) = (table[i], table[i + 1]);
    [
        a[0] + (b[0] - a[0]) * f,
        a[1] + (b[1] - a[1]) * f,
        a[2] + (b[2] - a[2]) * f,
    ]
}

/// Maps pressures \[Pa\] onto viridis over [p_min, p_max], or in the difference colours onto
/// the diverging map with its neutral colour at the middle of the range (the chambers' mean).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureMap {
    pub p_min: f64,
    pub p_max: f64,
    pub colours: PressureColours,
}

impl PressureMap {
    /// From tank pressure to supply pressure, the range every pressure of the circuit lies in
    /// at rest (the dynamic peaks above p0 are shown at the top colour).
    pub fn for_supply(p_z: f64, p0: f64) -> Self {
        let p_max = if p0 > p_z { p0 } else { p_z + 1.0 };
        Self {
            p_min: p_z,
            p_max,
            colours: PressureColours::Absolute,
        }
    }

    /// The difference colours about `mean` \[Pa\], `half` either side of it.
    pub fn difference(mean: f64, half: f64) -> Self {
        let half = if half.is_finite() && half > 0.0 {
            half
        } else {
            1.0
        };
        Self {
            p_min: mean - half,
            p_max: mean + half,
            colours: PressureColours::Difference,
        }
    }

    /// The difference colours for chamber pressures `p1`, `p2` \[Pa\]: about their mean, the
    /// range a round step (1, 2 or 5 × 10ⁿ Pa) above half their difference with a fifth to
    /// spare, at least 0.05 MPa (a resting piston's p1 ≈ p2 is then all neutral, not
    /// magnified noise). Rounded, the range steps rarely while a move plays.
    pub fn chambers(p1: f64, p2: f64) -> Self {
        let raw = (0.6 * (p1 - p2).abs()).max(0.05e6);
        let mag = 10f64.powf(raw.log10().floor());
        let half = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * mag);
        Self::difference(0.5 * (p1 + p2), half)
    }

    /// The difference colours with a range fixed for a whole clip (whose legend is drawn
    /// once): a tenth of the supply's pressure above the tank's either side of the mean.
    pub fn clip_difference(p_z: f64, p0: f64, p1: f64, p2: f64) -> Self {
        Self::difference(0.5 * (p1 + p2), 0.1 * (p0 - p_z).abs().max(1.0))
    }

    /// The pressure at the middle of the range \[Pa\]: the chambers' mean in the difference
    /// colours.
    pub fn centre(&self) -> f64 {
        0.5 * (self.p_min + self.p_max)
    }

    /// The legend's title: the quantity and its unit (Δp: the pressure less the mean).
    pub fn legend_title(&self) -> &'static str {
        match self.colours {
            PressureColours::Absolute => "p [MPa]",
            PressureColours::Difference => "Δp [MPa]",
        }
    }

    /// The colour at position u in [0, 1] along the legend's bar, sRGB.
    pub fn bar_srgb(&self, u: f64) -> [f32; 3] {
        match self.colours {
            PressureColours::Absolute => viridis_srgb(u),
            PressureColours::Difference => diverging_srgb(u),
        }
    }

    pub fn unit(&self, p: f64) -> f64 {
        (p - self.p_min) / (self.p_max - self.p_min)
    }

    /// sRGB colour of a pressure.
    pub fn srgb(&self, p: f64) -> [f32; 3] {
        self.bar_srgb(self.unit(p))
    }

    /// Linear-RGB colour of a pressure (what the shaders take).
    pub fn linear(&self, p: f64) -> [f32; 3] {
        self.srgb(p).map(srgb_to_linear)
    }

    /// Legend ticks: (pressure \[MPa\], position in [0, 1]) at round MPa steps; in the
    /// difference colours the pressure relative to the mean.
    pub fn legend_ticks_mpa(&self) -> Vec<(f64, f64)> {
        let offset = match self.colours {
            PressureColours::Absolute => 0.0,
            PressureColours::Difference => self.centre(),
        };
        let (lo, hi) = (
            hydropos_core::units::MPA.from_si(self.p_min - offset),
            hydropos_core::units::MPA.from_si(self.p_max - offset),
        );
        let span = (hi - lo).max(1e-9);
        let raw = span / 5.0;
        let mag = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 2.5, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * mag);
        let mut out = Vec::new();
        let mut v = (lo / step).ceil() * step;
        while v <= hi + 1e-9 * span {
            // + 0.0: a tick at the mean reads "0.0", not "-0.0"
            out.push((v + 0.0, (v - lo) / span));
            v += step;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_is_monotonic_in_lightness_and_clamped() {
        let m = PressureMap::for_supply(0.0, 15e6);
        let luma = |c: [f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let mut last = -1.0;
        for k in 0..=50 {
            let l = luma(m.linear(15e6 * k as f64 / 50.0));
            assert!(l > last, "lightness must rise with pressure");
            last = l;
        }
        assert_eq!(m.srgb(-5e6), m.srgb(0.0));
        assert_eq!(m.srgb(40e6), m.srgb(15e6));
        assert_eq!(m.srgb(f64::NAN), m.srgb(0.0));
        let ticks = m.legend_ticks_mpa();
        assert_eq!(ticks.first().map(|t| t.0), Some(0.0));
        assert!(ticks.iter().any(|t| (t.0 - 15.0).abs() < 1e-9));
    }

    /// Issue 25: in the difference colours the chambers' mean is the neutral colour, and
    /// with p1 > p2 the chambers lie on opposite sides of it (p1 warm, p2 cool).
    #[test]
    fn the_difference_colours_put_p1_and_p2_on_opposite_sides() {
        let (p1, p2) = (15.0e6, 14.2e6);
        let m = PressureMap::chambers(p1, p2);
        assert_eq!(m.colours, PressureColours::Difference);
        assert_eq!(
            m.srgb(0.5 * (p1 + p2)),
            DIVERGING_SRGB[4],
            "the mean is neutral"
        );
        // red above blue for p1, the other way round for p2
        let (c1, c2) = (m.srgb(p1), m.srgb(p2));
        assert!(c1[0] > c1[2] && c2[2] > c2[0], "p1 {c1:?}, p2 {c2:?}");
        // both inside the range, not clipped to its ends
        assert!(m.unit(p1) < 1.0 && m.unit(p2) > 0.0);
        // the legend counts from the mean, in MPa, with 0 at the middle of the bar
        let ticks = m.legend_ticks_mpa();
        let zero = ticks
            .iter()
            .find(|t| t.0 == 0.0)
            .expect("a tick at the mean");
        assert!((zero.1 - 0.5).abs() < 1e-9);
        assert!(ticks.iter().all(|t| format!("{:.1}", t.0) != "-0.0"));
        assert_eq!(m.legend_title(), "Δp [MPa]");
        // at rest (p1 = p2) the range does not shrink to nothing
        let rest = PressureMap::chambers(14.0e6, 14.0e6);
        assert!(rest.p_max - rest.p_min >= 0.1e6);
        for c in PressureColours::ALL {
            assert_eq!(PressureColours::from_name(c.name()), Some(c));
        }
        assert_eq!(PressureColours::from_name("relative"), None);
    }

    #[test]
    fn srgb_round_trip() {
        for k in 0..=20 {
            let c = k as f32 / 20.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-5);
        }
    }
}

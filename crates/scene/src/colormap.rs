//! The one pressure colour map of the program (viridis, perceptually uniform) and its legend.
//! Colours are linear RGB in [0, 1] unless a function says sRGB.

use hydropos_palette::VIRIDIS_SRGB;

// The transfer functions live with the colour table, which converts with them too.
pub use hydropos_palette::{linear_to_srgb, srgb_to_linear};

/// The viridis colour at u in [0, 1] (clamped), sRGB.
pub fn viridis_srgb(u: f64) -> [f32; 3] {
    let u = if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = u * (VIRIDIS_SRGB.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS_SRGB.len() - 2);
    let f = (x - i as f64) as f32;
    let (a, b) = (VIRIDIS_SRGB[i], VIRIDIS_SRGB[i + 1]);
    [
        a[0] + (b[0] - a[0]) * f,
        a[1] + (b[1] - a[1]) * f,
        a[2] + (b[2] - a[2]) * f,
    ]
}

/// Maps pressures \[Pa\] onto viridis over [p_min, p_max].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureMap {
    pub p_min: f64,
    pub p_max: f64,
}

impl PressureMap {
    /// From tank pressure to supply pressure, the range every pressure of the circuit lies in
    /// at rest (the dynamic peaks above p0 are shown at the top colour).
    pub fn for_supply(p_z: f64, p0: f64) -> Self {
        let p_max = if p0 > p_z { p0 } else { p_z + 1.0 };
        Self { p_min: p_z, p_max }
    }

    pub fn unit(&self, p: f64) -> f64 {
        (p - self.p_min) / (self.p_max - self.p_min)
    }

    /// sRGB colour of a pressure.
    pub fn srgb(&self, p: f64) -> [f32; 3] {
        viridis_srgb(self.unit(p))
    }

    /// Linear-RGB colour of a pressure (what the shaders take).
    pub fn linear(&self, p: f64) -> [f32; 3] {
        self.srgb(p).map(srgb_to_linear)
    }

    /// Legend ticks: (pressure \[MPa\], position in [0, 1]) at round MPa steps.
    pub fn legend_ticks_mpa(&self) -> Vec<(f64, f64)> {
        let (lo, hi) = (
            hydropos_core::units::MPA.from_si(self.p_min),
            hydropos_core::units::MPA.from_si(self.p_max),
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
            out.push((v, (v - lo) / span));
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

    #[test]
    fn srgb_round_trip() {
        for k in 0..=20 {
            let c = k as f32 / 20.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-5);
        }
    }
}

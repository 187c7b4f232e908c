//! Geometry of the piston land and the sleeve's openings (SPEC §2, §9; paper eq. 2.2, Fig. 3).
//!
//! Axial coordinates are in the frame of the piston centre z \[m\]: z > 0 points towards
//! chamber 2. The land spans [z − L_p/2, z + L_p/2]; chamber 1 lies left of it, chamber 2 right.
//! The renderer builds its sleeve from these same openings, so a slot is drawn exactly where
//! the model opens it.

use super::params::Params;

/// One of the four target positions.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub enum Target {
    T1,
    T2,
    T3,
    T4,
}

/// Which shutoff valve drains a target's openings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// Targets 1 and 2, drained by control shutoff valve I.
    Left,
    /// Targets 3 and 4, drained by control shutoff valve II.
    Right,
}

impl Target {
    pub const ALL: [Target; 4] = [Target::T1, Target::T2, Target::T3, Target::T4];

    /// The target with number 1..=4.
    pub fn from_number(n: u8) -> Option<Target> {
        match n {
            1 => Some(Target::T1),
            2 => Some(Target::T2),
            3 => Some(Target::T3),
            4 => Some(Target::T4),
            _ => None,
        }
    }

    pub fn number(self) -> u8 {
        match self {
            Target::T1 => 1,
            Target::T2 => 2,
            Target::T3 => 3,
            Target::T4 => 4,
        }
    }

    pub fn group(self) -> Group {
        match self {
            Target::T1 | Target::T2 => Group::Left,
            Target::T3 | Target::T4 => Group::Right,
        }
    }

    /// Sleeve detent at which this target's openings face the drain channels [deg, mod 180].
    pub fn detent_deg(self) -> f64 {
        match self {
            Target::T1 | Target::T3 => 0.0,
            Target::T2 | Target::T4 => 90.0,
        }
    }

    /// Piston-centre position of the target \[m\].
    pub fn position(self, p: &Params) -> f64 {
        match self {
            Target::T1 => p.positions.p1,
            Target::T2 => p.positions.p2,
            Target::T3 => p.positions.p3,
            Target::T4 => p.positions.p4,
        }
    }

    /// The target selected by a detent and an open valve.
    pub fn from_controls(sleeve_deg: f64, group: Group) -> Option<Target> {
        let d = sleeve_deg.rem_euclid(180.0);
        let at = |x: f64| (d - x).abs() < DETENT_TOL_DEG || (d - x - 180.0).abs() < DETENT_TOL_DEG;
        match (at(0.0), at(90.0), group) {
            (true, _, Group::Left) => Some(Target::T1),
            (true, _, Group::Right) => Some(Target::T3),
            (_, true, Group::Left) => Some(Target::T2),
            (_, true, Group::Right) => Some(Target::T4),
            _ => None,
        }
    }
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.number())
    }
}

/// A sleeve angle closer than this to a detent counts as at the detent \[deg\].
pub const DETENT_TOL_DEG: f64 = 1e-6;

/// Kind of an opening in the sleeve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpeningKind {
    /// Metering slot at the land's left edge (opens towards chamber 1).
    Slot1,
    /// Metering slot at the land's right edge (opens towards chamber 2).
    Slot2,
    /// Travel hole towards chamber 1 (left-group approach side).
    HoleLeft,
    /// Travel hole towards chamber 2 (right-group approach side).
    HoleRight,
}

/// An opening of the sleeve: axial interval [s0, s1] \[m\] and circumferential length w \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Opening {
    pub target: Target,
    pub kind: OpeningKind,
    pub s0: f64,
    pub s1: f64,
    pub w: f64,
}

impl Opening {
    /// How far the land leaves the opening uncovered for the piston at z \[m\], towards
    /// whichever chamber is the more open (≤ 0: covered): the larger of the uncovered lengths
    /// behind [`Self::area_ch1`] and [`Self::area_ch2`] before their clamp at 0, so its zero
    /// is where an area opens or closes (the event watch's crossing).
    #[inline]
    pub fn exposure(&self, z: f64, l_p: f64) -> f64 {
        greater(self.uncovered_ch1(z, l_p), self.uncovered_ch2(z, l_p))
    }

    /// Open area towards chamber 1 for the piston at z (SPEC §9) \[m²\].
    #[inline]
    pub fn area_ch1(&self, z: f64, l_p: f64) -> f64 {
        self.w * pos(self.uncovered_ch1(z, l_p))
    }

    /// Open area towards chamber 2 for the piston at z (SPEC §9) \[m²\].
    #[inline]
    pub fn area_ch2(&self, z: f64, l_p: f64) -> f64 {
        self.w * pos(self.uncovered_ch2(z, l_p))
    }

    /// Axial length of the opening left of the land's chamber-1 edge z − L_p/2 (negative:
    /// covered by that much).
    #[inline]
    fn uncovered_ch1(&self, z: f64, l_p: f64) -> f64 {
        lesser(self.s1, z - 0.5 * l_p) - self.s0
    }

    /// Axial length of the opening right of the land's chamber-2 edge z + L_p/2 (negative:
    /// covered by that much).
    #[inline]
    fn uncovered_ch2(&self, z: f64, l_p: f64) -> f64 {
        self.s1 - greater(self.s0, z + 0.5 * l_p)
    }
}

// `f64::min`/`max` with their NaN rules cost several instructions each; the right-hand side
// takes 24 of them per evaluation. For numbers these are the same; they differ only for a NaN
// z, where the chambers' capacitances and dz/dt are NaN anyway and the solver refuses the
// evaluation.
#[inline]
fn lesser(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}
#[inline]
fn greater(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}
/// max(x, 0).
#[inline]
fn pos(x: f64) -> f64 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

/// Length of the piston land, L_p = a + 2b − 2x0 (SPEC §2) \[m\].
pub fn land_length(p: &Params) -> f64 {
    p.a + 2.0 * p.b - 2.0 * p.x0
}

/// All openings of one target (SPEC §2).
pub fn openings_of(target: Target, p: &Params) -> Vec<Opening> {
    let l_p = land_length(p);
    let zk = target.position(p);
    let e1k = zk - 0.5 * l_p;
    let e2k = zk + 0.5 * l_p;
    let mut out = vec![
        Opening {
            target,
            kind: OpeningKind::Slot1,
            s0: e1k - p.x0,
            s1: e1k - p.x0 + p.b,
            w: p.l,
        },
        Opening {
            target,
            kind: OpeningKind::Slot2,
            s0: e2k + p.x0 - p.b,
            s1: e2k + p.x0,
            w: p.l,
        },
    ];
    if p.l_h > 0.0 && p.b_h > 0.0 {
        let left = Opening {
            target,
            kind: OpeningKind::HoleLeft,
            s0: e1k + p.x_h,
            s1: e1k + p.x_h + p.b_h,
            w: p.l_h,
        };
        let right = Opening {
            target,
            kind: OpeningKind::HoleRight,
            s0: e2k - p.x_h - p.b_h,
            s1: e2k - p.x_h,
            w: p.l_h,
        };
        match (p.holes_both_sides, target.group()) {
            (true, _) => out.extend([left, right]),
            (false, Group::Left) => out.push(left),
            (false, Group::Right) => out.push(right),
        }
    }
    out
}

/// How far a target's holes face the drain channels at a sleeve angle: 1 at its own detent,
/// falling linearly to 0 at the neighbouring detent 90° away (SPEC §2, continuous sleeve
/// angle). SPEC §2 also says "0 at ±45°", which contradicts its own consequence "at 45° both
/// groups are half open"; we keep the consequence, so at 45° targets 1 and 2 (and 3 and 4)
/// are each half open, and at every detent this is exactly the model of §9.
#[inline]
pub fn detent_weight(target: Target, sleeve_deg: f64) -> f64 {
    let d = sleeve_deg - target.detent_deg();
    // rem_euclid(180) without its fmod for the usual |d| < 180 (bit for bit the same: there
    // d % 180 = d); the right-hand side asks for this four times per evaluation.
    let d = if d.abs() < 180.0 {
        if d < 0.0 {
            d + 180.0
        } else {
            d
        }
    } else {
        d.rem_euclid(180.0)
    };
    let dist = d.min(180.0 - d);
    (1.0 - dist / 90.0).max(0.0)
}

/// The openings of the whole sleeve, grouped by target, built once from the parameters.
#[derive(Debug, Clone)]
pub struct Sleeve {
    pub land_length: f64,
    pub openings: Vec<Opening>,
    /// The same openings by target (in `Target::ALL` order), for the flow computation.
    by_target: [Vec<Opening>; 4],
}

impl Sleeve {
    pub fn new(p: &Params) -> Self {
        let by_target = Target::ALL.map(|t| openings_of(t, p));
        let openings = by_target.iter().flatten().copied().collect();
        Self {
            land_length: land_length(p),
            openings,
            by_target,
        }
    }

    /// The openings that face the drain at the sleeve angle, with their detent weights.
    pub fn at(&self, sleeve_deg: f64) -> SleeveAt {
        let mut at = SleeveAt {
            sleeve_deg,
            land_length: self.land_length,
            groups: [GroupOpenings::default(); 2],
        };
        for (g, targets) in [[0, 1], [2, 3]].into_iter().enumerate() {
            let group = &mut at.groups[g];
            for k in targets {
                let w = detent_weight(Target::ALL[k], sleeve_deg);
                if w > 0.0 {
                    for op in &self.by_target[k] {
                        group.items[group.len] = (w, *op);
                        group.len += 1;
                    }
                }
            }
        }
        at
    }
}

/// Openings of one target: two slots and up to two holes ([`openings_of`]).
const MAX_PER_TARGET: usize = 4;

/// A group's openings that face the drain, each with its detent weight.
#[derive(Debug, Clone, Copy)]
struct GroupOpenings {
    len: usize,
    items: [(f64, Opening); 2 * MAX_PER_TARGET],
}

impl Default for GroupOpenings {
    fn default() -> Self {
        let none = Opening {
            target: Target::T1,
            kind: OpeningKind::Slot1,
            s0: 0.0,
            s1: 0.0,
            w: 0.0,
        };
        Self {
            len: 0,
            items: [(0.0, none); 2 * MAX_PER_TARGET],
        }
    }
}

/// The sleeve at one angle ([`Sleeve::at`]): the right-hand side reads the open areas at
/// every evaluation, the angle changes only between steps, so the simulation finds the
/// openings and their detent weights when it changes (the weights were a third of the
/// areas' cost).
#[derive(Debug, Clone, Copy)]
pub struct SleeveAt {
    sleeve_deg: f64,
    land_length: f64,
    groups: [GroupOpenings; 2],
}

impl SleeveAt {
    /// The openings that face the drain, group by group in [`Target::ALL`]'s order.
    pub fn openings(&self) -> impl Iterator<Item = &Opening> {
        self.groups
            .iter()
            .flat_map(|g| g.items[..g.len].iter().map(|(_, o)| o))
    }

    /// The sleeve angle these openings face the drain at \[deg\].
    pub fn deg(&self) -> f64 {
        self.sleeve_deg
    }

    /// The land's length L_p \[m\] (the sleeve's).
    pub fn land_length(&self) -> f64 {
        self.land_length
    }

    /// Open areas (towards chamber 1, towards chamber 2) of a valve's group at z, each
    /// opening scaled by its detent weight \[m²\].
    #[inline]
    pub fn group_areas(&self, group: Group, z: f64) -> (f64, f64) {
        let g = &self.groups[match group {
            Group::Left => 0,
            Group::Right => 1,
        }];
        let mut a = (0.0, 0.0);
        for (w, op) in &g.items[..g.len] {
            a.0 += w * op.area_ch1(z, self.land_length);
            a.1 += w * op.area_ch2(z, self.land_length);
        }
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fig3_breakpoints_of_slot1() {
        let p = Params::paper().unwrap();
        let s = Sleeve::new(&p);
        let slot1 = s
            .openings
            .iter()
            .find(|o| o.target == Target::T1 && o.kind == OpeningKind::Slot1)
            .unwrap();
        // at the null: open by x0
        assert!((slot1.area_ch1(0.0, s.land_length) - p.l * p.x0).abs() < 1e-15);
        // closed at x = -x0, fully open (A0 = l b) at x1 = b - x0
        assert!(slot1.area_ch1(-p.x0, s.land_length).abs() < 1e-15);
        assert!((slot1.area_ch1(p.b - p.x0, s.land_length) - p.l * p.b).abs() < 1e-15);
    }

    #[test]
    fn weights_at_detents() {
        assert_eq!(detent_weight(Target::T1, 0.0), 1.0);
        assert_eq!(detent_weight(Target::T1, 180.0), 1.0);
        assert_eq!(detent_weight(Target::T2, 0.0), 0.0);
        assert_eq!(detent_weight(Target::T2, 270.0), 1.0);
        assert!((detent_weight(Target::T3, 45.0) - 0.5).abs() < 1e-12);
        assert_eq!(Target::from_controls(270.0, Group::Right), Some(Target::T4));
        assert_eq!(Target::from_controls(30.0, Group::Right), None);
    }
}

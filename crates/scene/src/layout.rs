//! Where everything is drawn: sizes and positions derived from the parameters [m], and the
//! angle of each sleeve opening.

use std::f64::consts::PI;

use hydropos_core::model::geometry::{land_length, Group, Opening, Sleeve};
use hydropos_core::model::Params;

use super::MM;

/// Sizes and positions of the drawing, derived from the parameters \[m\].
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub r_bore: f64,
    pub r_rod: f64,
    pub r_sleeve: f64,
    pub r_body: f64,
    /// Bore ends: chamber 1 begins at `x_left`, chamber 2 ends at `x_right`.
    pub x_left: f64,
    pub x_right: f64,
    pub cap: f64,
    pub land_length: f64,
    pub sleeve_x: [f64; 2],
    pub port_x: [f64; 2],
    pub valve_pos: [[f64; 3]; 2],
    pub damper_center: [f64; 3],
    pub damper_len: f64,
    pub spool_len: f64,
    /// Spool radius from its area A_t (drawn between 1.5 and 6 mm).
    pub r_spool: f64,
    /// Spool centre at y = 0.
    pub spool_rest_x: f64,
    /// Factor by which the spool's travel y is magnified in the drawing.
    pub spool_magnification: f64,
    pub accumulator: ([f64; 3], f64),
    pub openings: Vec<Opening>,
    pub p0: f64,
    pub p_z: f64,
    /// The piston's position at targets 1–4 (for their marks).
    pub targets: [f64; 4],
}

/// The sleeve-local angle of a target's openings (and its diametric twin at +180°) \[rad\].
pub fn opening_angle(op: &Opening) -> f64 {
    let drain = match op.target.group() {
        Group::Left => 0.0,
        Group::Right => 90.0,
    };
    (drain - op.target.detent_deg()).to_radians()
}

impl Layout {
    pub fn new(p: &Params) -> Self {
        let r_bore = 0.5 * p.D_bore;
        let r_rod_sq = r_bore * r_bore - p.A / PI;
        let r_rod = if r_rod_sq > (0.2 * r_bore).powi(2) {
            r_rod_sq.sqrt()
        } else {
            0.45 * r_bore
        };
        let r_sleeve = r_bore + 4.0 * MM;
        let r_body = r_bore + 16.0 * MM;
        let sleeve = Sleeve::new(p);
        let l_p = land_length(p);
        let z_lo = p
            .positions
            .p1
            .min(p.positions.p2)
            .min(p.positions.p3.min(p.positions.p4));
        let z_hi = p
            .positions
            .p1
            .max(p.positions.p2)
            .max(p.positions.p3.max(p.positions.p4));
        let dead = (p.C_min * p.E_c / p.A).clamp(2.0 * MM, 0.2);
        let x_left = z_lo - 0.5 * l_p - dead;
        let x_right = z_hi + 0.5 * l_p + dead;
        let (mut s0, mut s1) = (f64::INFINITY, f64::NEG_INFINITY);
        for o in &sleeve.openings {
            s0 = s0.min(o.s0);
            s1 = s1.max(o.s1);
        }
        if !s0.is_finite() {
            s0 = z_lo - 0.5 * l_p;
            s1 = z_hi + 0.5 * l_p;
        }
        let sleeve_x = [
            (s0 - 2.0 * MM).max(x_left + 2.0 * MM),
            (s1 + 2.0 * MM).min(x_right - 2.0 * MM),
        ];
        let port_x = [0.5 * (x_left + sleeve_x[0]), 0.5 * (sleeve_x[1] + x_right)];
        let y_col = r_body + 12.0 * MM;
        let max_x = |g: Group| {
            sleeve
                .openings
                .iter()
                .filter(|o| o.target.group() == g)
                .map(|o| o.s1)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let z_back = -(r_body + 8.0 * MM);
        let valve_pos = [
            [max_x(Group::Left).max(x_left) + 12.0 * MM, y_col, 0.0],
            [max_x(Group::Right).max(x_left) + 12.0 * MM, y_col, z_back],
        ];
        let damper_len = 40.0 * MM;
        let damper_center = [port_x[1] - 0.5 * damper_len, r_body + 40.0 * MM, 0.0];
        let spool_len = 0.5 * damper_len;
        let spool_rest_x = damper_center[0] - 6.0 * MM;
        let spool_magnification = (8.0 * MM / p.y_max).round().clamp(1.0, 100.0);
        let accumulator = (
            [damper_center[0], damper_center[1] + 26.0 * MM, 0.0],
            10.0 * MM,
        );
        Self {
            r_bore,
            r_rod,
            r_sleeve,
            r_body,
            x_left,
            x_right,
            cap: 12.0 * MM,
            land_length: l_p,
            sleeve_x,
            port_x,
            valve_pos,
            damper_center,
            damper_len,
            spool_len,
            r_spool: (p.A_t / PI).sqrt().clamp(1.5 * MM, 6.0 * MM),
            spool_rest_x,
            spool_magnification,
            accumulator,
            openings: sleeve.openings,
            p0: p.p0,
            p_z: p.p_z,
            targets: [
                p.positions.p1,
                p.positions.p2,
                p.positions.p3,
                p.positions.p4,
            ],
        }
    }

    /// Half the length of the rod on either side of the land, long enough to leave the body at
    /// every position.
    pub(super) fn rod_half(&self) -> f64 {
        0.5 * self.land_length + (self.x_right - self.x_left) - self.land_length
            + self.cap
            + 15.0 * MM
    }

    pub(super) fn y_supply(&self) -> f64 {
        -(self.r_body + 22.0 * MM)
    }
}

//! The cutaway scene as pure geometry: meshes of every part built once from the parameters,
//! and per-frame transforms and colours from a [`Snapshot`]. No GPU types; the renderer and
//! the recorder both read this.
//!
//! World frame: metres; x is the cylinder axis and equals the model's axial coordinate (the
//! piston centre sits at x = z); y is up; the section plane is z = 0 and the renderer cuts away
//! everything in front of it (z > 0). The sleeve's openings are placed from
//! [`crate::model::geometry::Sleeve`], so a slot is drawn exactly where the model opens it.
//!
//! Angles around the axis follow [`mesh::polar`]: φ = 0 is the top, φ = 90° faces the viewer
//! from behind the section plane. Valve I's drain pockets are at φ = 0°/180° (in the section
//! plane), valve II's at 90°/270°; the sleeve turns by its angle, and each target's openings sit
//! at the angle where they face their valve's pockets at the target's detent.

pub mod camera;
pub mod colormap;
pub mod mesh;

use std::f64::consts::{FRAC_PI_2, PI};

use crate::model::geometry::{detent_weight, land_length, Group, Opening, Sleeve};
use crate::model::Params;
use crate::sim::Snapshot;

pub use camera::{Camera, CameraPreset};
pub use colormap::PressureMap;
pub use mesh::Mesh;

const MM: f64 = 1e-3;
/// Segments around a full turn of the large solids.
const SEG: usize = 96;

/// The named parts of the cutaway, in the order of [`SceneMeshes::parts`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    Body,
    Sleeve,
    Piston,
    Chamber1,
    Chamber2,
    Drains1,
    Drains2,
    Valve1,
    Valve1Handle,
    Valve2,
    Valve2Handle,
    Tank,
    Supply,
    Throttle1,
    Throttle2,
    Conduit1,
    Conduit2,
    DamperBody,
    Spool,
    DamperLine1,
    DamperLine2,
    Accumulator,
    AccumulatorShell,
}

impl Part {
    pub const ALL: [Part; 23] = [
        Part::Body,
        Part::Sleeve,
        Part::Piston,
        Part::Chamber1,
        Part::Chamber2,
        Part::Drains1,
        Part::Drains2,
        Part::Valve1,
        Part::Valve1Handle,
        Part::Valve2,
        Part::Valve2Handle,
        Part::Tank,
        Part::Supply,
        Part::Throttle1,
        Part::Throttle2,
        Part::Conduit1,
        Part::Conduit2,
        Part::DamperBody,
        Part::Spool,
        Part::DamperLine1,
        Part::DamperLine2,
        Part::Accumulator,
        Part::AccumulatorShell,
    ];

    /// A stable name (entity paths, debugging).
    pub fn name(self) -> &'static str {
        match self {
            Part::Body => "body",
            Part::Sleeve => "sleeve",
            Part::Piston => "piston",
            Part::Chamber1 => "oil/chamber1",
            Part::Chamber2 => "oil/chamber2",
            Part::Drains1 => "oil/drains_valve1",
            Part::Drains2 => "oil/drains_valve2",
            Part::Valve1 => "valve1",
            Part::Valve1Handle => "valve1/handle",
            Part::Valve2 => "valve2",
            Part::Valve2Handle => "valve2/handle",
            Part::Tank => "oil/tank",
            Part::Supply => "oil/supply",
            Part::Throttle1 => "throttle1",
            Part::Throttle2 => "throttle2",
            Part::Conduit1 => "oil/conduit1",
            Part::Conduit2 => "oil/conduit2",
            Part::DamperBody => "damper/body",
            Part::Spool => "damper/spool",
            Part::DamperLine1 => "oil/damper_bypass",
            Part::DamperLine2 => "oil/damper_chamber2",
            Part::Accumulator => "oil/accumulator",
            Part::AccumulatorShell => "damper/accumulator_shell",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether the part is oil (coloured by its pressure each frame).
    pub fn is_oil(self) -> bool {
        self.name().starts_with("oil/")
    }
}

/// Sizes and positions of the drawing, derived from the parameters [m].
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
}

/// The sleeve-local angle of a target's openings (and its diametric twin at +180°) [rad].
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
        }
    }

    /// Half the length of the rod on either side of the land, long enough to leave the body at
    /// every position.
    fn rod_half(&self) -> f64 {
        0.5 * self.land_length + (self.x_right - self.x_left) - self.land_length
            + self.cap
            + 15.0 * MM
    }

    fn y_supply(&self) -> f64 {
        -(self.r_body + 22.0 * MM)
    }
}

/// A mesh of the scene with its part and base colour (linear RGB + alpha).
#[derive(Debug, Clone, PartialEq)]
pub struct PartMesh {
    pub part: Part,
    pub mesh: Mesh,
    pub color: [f32; 4],
}

/// Every mesh of the cutaway, built once from the parameters.
#[derive(Debug, Clone)]
pub struct SceneMeshes {
    pub layout: Layout,
    /// One mesh per [`Part`], in [`Part::ALL`] order.
    pub parts: Vec<PartMesh>,
    /// The flow arrow: along +x from 0 to 1, head radius 0.15.
    pub arrow: Mesh,
}

fn lin(c: [f32; 3]) -> [f32; 4] {
    let l = c.map(colormap::srgb_to_linear);
    [l[0], l[1], l[2], 1.0]
}

const STEEL: [f32; 3] = [0.72, 0.74, 0.78];
const BODY: [f32; 3] = [0.55, 0.58, 0.62];
const BRONZE: [f32; 3] = [0.80, 0.58, 0.30];
const BRASS: [f32; 3] = [0.78, 0.68, 0.35];
const DAMPER: [f32; 3] = [0.50, 0.56, 0.66];
const OPEN: [f32; 3] = [0.20, 0.75, 0.30];
const CLOSED: [f32; 3] = [0.85, 0.20, 0.20];
const OFF: [f32; 3] = [0.45, 0.45, 0.45];

impl SceneMeshes {
    pub fn build(p: &Params) -> Self {
        let l = Layout::new(p);
        let mut parts = Vec::with_capacity(Part::ALL.len());
        for part in Part::ALL {
            let (mesh, color) = build_part(part, &l);
            parts.push(PartMesh {
                part,
                mesh,
                color: lin(color),
            });
        }
        let mut arrow = Mesh::default();
        arrow.lathe(
            &[
                [0.0, 0.0],
                [1.0, 0.0],
                [0.62, 0.15],
                [0.62, 0.06],
                [0.0, 0.06],
            ],
            16,
        );
        Self {
            layout: l,
            parts,
            arrow,
        }
    }

    pub fn part(&self, part: Part) -> &PartMesh {
        &self.parts[part.index()]
    }

    /// Bounds of the static drawing (the piston at both stroke ends included).
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for pm in &self.parts {
            if matches!(pm.part, Part::Piston | Part::Chamber1 | Part::Chamber2) {
                continue;
            }
            let (a, b) = pm.mesh.bounds();
            for k in 0..3 {
                lo[k] = lo[k].min(a[k]);
                hi[k] = hi[k].max(b[k]);
            }
        }
        (lo, hi)
    }

    /// The camera of a preset, framed on this scene.
    pub fn camera(&self, preset: CameraPreset) -> Camera {
        let d = self.layout.damper_center;
        Camera::preset(preset, self.bounds(), [d[0], d[1] + 8.0 * MM, d[2]])
    }
}

fn build_part(part: Part, l: &Layout) -> (Mesh, [f32; 3]) {
    let mut m = Mesh::default();
    let (rb, rr, rs, ro) = (l.r_bore, l.r_rod, l.r_sleeve, l.r_body);
    let color = match part {
        Part::Body => {
            let rh = rr + 0.3 * MM;
            let (xa, xb) = (l.x_left - l.cap, l.x_right + l.cap);
            let [s0, s1] = l.sleeve_x;
            m.lathe(
                &[
                    [xa, rh],
                    [l.x_left, rh],
                    [l.x_left, rb],
                    [s0, rb],
                    [s0, rs],
                    [s1, rs],
                    [s1, rb],
                    [l.x_right, rb],
                    [l.x_right, rh],
                    [xb, rh],
                    [xb, ro],
                    [xa, ro],
                ],
                SEG,
            );
            BODY
        }
        Part::Sleeve => {
            sleeve_mesh(&mut m, l);
            BRONZE
        }
        Part::Piston => {
            let h = l.rod_half();
            let lp = 0.5 * l.land_length;
            let rl = rb - 0.15 * MM;
            m.lathe(
                &[
                    [-h, 0.0],
                    [h, 0.0],
                    [h, rr],
                    [lp, rr],
                    [lp, rl],
                    [-lp, rl],
                    [-lp, rr],
                    [-h, rr],
                ],
                SEG,
            );
            STEEL
        }
        Part::Chamber1 | Part::Chamber2 => {
            // unit length along x; the frame's transform stretches it to the chamber
            m.tube_x(0.0, 1.0, rr + 0.05 * MM, rb - 0.05 * MM, SEG);
            OFF
        }
        Part::Drains1 | Part::Drains2 => {
            let group = if part == Part::Drains1 {
                Group::Left
            } else {
                Group::Right
            };
            drains_mesh(&mut m, l, group);
            OFF
        }
        Part::Valve1 | Part::Valve2 => {
            let c = l.valve_pos[usize::from(part == Part::Valve2)];
            m.sphere(c, 6.0 * MM, 24);
            m.cylinder_between(c, [c[0], c[1] + 7.0 * MM, c[2]], 1.2 * MM, 12);
            BRASS
        }
        Part::Valve1Handle | Part::Valve2Handle => {
            // a lever along local x, centred at the origin; placed and turned each frame
            m.cuboid([0.0, 0.0, 0.0], [8.0 * MM, 1.2 * MM, 2.0 * MM]);
            OPEN
        }
        Part::Tank => {
            for v in l.valve_pos {
                m.cuboid(
                    [v[0] + 20.0 * MM, v[1], v[2]],
                    [5.0 * MM, 5.0 * MM, 5.0 * MM],
                );
            }
            OFF
        }
        Part::Supply => {
            let y = l.y_supply();
            let (xa, xb) = (l.port_x[0] - 22.0 * MM, l.port_x[1] + 8.0 * MM);
            m.cylinder_between([xa, y, 0.0], [xb, y, 0.0], 2.5 * MM, 16);
            m.sphere([xa, y, 0.0], 7.0 * MM, 20);
            for &x in &l.port_x {
                m.cylinder_between([x, y, 0.0], [x, -(ro + 14.0 * MM), 0.0], 2.0 * MM, 16);
            }
            OFF
        }
        Part::Throttle1 | Part::Throttle2 => {
            let x = l.port_x[usize::from(part == Part::Throttle2)];
            let c = [x, -(ro + 14.0 * MM), 0.0];
            m.cuboid(c, [5.0 * MM, 5.0 * MM, 5.0 * MM]);
            m.cylinder_between(c, [x, c[1], -12.0 * MM], 1.2 * MM, 12);
            BRASS
        }
        Part::Conduit1 | Part::Conduit2 => {
            let x = l.port_x[usize::from(part == Part::Conduit2)];
            m.cylinder_between(
                [x, -(ro + 9.0 * MM), 0.0],
                [x, -(rb - 0.5 * MM), 0.0],
                2.2 * MM,
                16,
            );
            OFF
        }
        Part::DamperBody => {
            let c = l.damper_center;
            let rt = damper_bore(l);
            let h = 0.5 * l.damper_len;
            // the shell and its two end plugs
            m.tube_x(c[0] - h, c[0] + h, rt, rt + 5.0 * MM, 48);
            m.tube_x(c[0] - h - 3.0 * MM, c[0] - h, 0.0, rt + 5.0 * MM, 48);
            m.tube_x(c[0] + h, c[0] + h + 3.0 * MM, 0.0, rt + 5.0 * MM, 48);
            let shift = [0.0, c[1], c[2]];
            m = m.mapped(shift, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
            DAMPER
        }
        Part::Spool => {
            let rt = damper_bore(l) - 0.1 * MM;
            let h = 0.5 * l.spool_len;
            let c = l.damper_center;
            let mut local = Mesh::default();
            local.lathe(
                &[
                    [-h, 0.0],
                    [h, 0.0],
                    [h, rt],
                    [0.3 * h, rt],
                    [0.3 * h, 0.45 * rt],
                    [-0.3 * h, 0.45 * rt],
                    [-0.3 * h, rt],
                    [-h, rt],
                ],
                32,
            );
            m = local.mapped(
                [0.0, c[1], c[2]],
                [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            );
            STEEL
        }
        Part::DamperLine1 => {
            // bypass: damper's left end to chamber 1
            let c = l.damper_center;
            let xa = c[0] - 0.5 * l.damper_len - 3.0 * MM;
            let x1 = l.port_x[0];
            m.cylinder_between([xa, c[1], 0.0], [x1, c[1], 0.0], 2.0 * MM, 16);
            m.cylinder_between([x1, c[1], 0.0], [x1, rb - 0.5 * MM, 0.0], 2.0 * MM, 16);
            m.sphere([x1, c[1], 0.0], 2.0 * MM, 12);
            OFF
        }
        Part::DamperLine2 => {
            // chamber 2 to the damper's right end
            let c = l.damper_center;
            let xb = c[0] + 0.5 * l.damper_len + 3.0 * MM;
            let x2 = l.port_x[1];
            m.cylinder_between([x2, rb - 0.5 * MM, 0.0], [x2, c[1], 0.0], 2.0 * MM, 16);
            m.cylinder_between([xb - 1.0 * MM, c[1], 0.0], [x2, c[1], 0.0], 2.0 * MM, 16);
            m.sphere([x2, c[1], 0.0], 2.0 * MM, 12);
            OFF
        }
        Part::Accumulator => {
            let (c, r) = l.accumulator;
            m.sphere(c, r - 1.0 * MM, 32);
            let d = l.damper_center;
            m.cylinder_between(
                [d[0], d[1], 0.0],
                [c[0], c[1] - r + 1.0 * MM, 0.0],
                1.5 * MM,
                12,
            );
            OFF
        }
        Part::AccumulatorShell => {
            let (c, r) = l.accumulator;
            m.sphere(c, r + 1.0 * MM, 32);
            DAMPER
        }
    };
    (m, color)
}

fn damper_bore(l: &Layout) -> f64 {
    l.r_spool
}

/// Axial intervals and (local) angles of the openings, with their diametric twins.
fn opening_cells(l: &Layout) -> Vec<(f64, f64, f64, f64)> {
    let mut out = Vec::new();
    for o in &l.openings {
        let half = 0.5 * o.w / l.r_bore;
        let c = opening_angle(o);
        for twin in [0.0, PI] {
            out.push((o.s0, o.s1, c + twin, half));
        }
    }
    out
}

fn ang_dist(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// The sleeve: a tube between bore and counterbore with its openings cut out as true holes.
fn sleeve_mesh(m: &mut Mesh, l: &Layout) {
    use mesh::polar;
    let (r0, r1) = (l.r_bore, l.r_sleeve);
    let [x0, x1] = l.sleeve_x;
    let cells = opening_cells(l);
    let mut xs = vec![x0, x1];
    let mut fs: Vec<f64> = (0..SEG)
        .map(|k| std::f64::consts::TAU * k as f64 / SEG as f64)
        .collect();
    for &(s0, s1, c, h) in &cells {
        xs.extend([s0.clamp(x0, x1), s1.clamp(x0, x1)]);
        fs.extend([
            (c - h).rem_euclid(std::f64::consts::TAU),
            (c + h).rem_euclid(std::f64::consts::TAU),
        ]);
    }
    let sort_dedup = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    };
    sort_dedup(&mut xs);
    sort_dedup(&mut fs);
    let nf = fs.len();
    let f_at = |j: usize| {
        if j >= nf {
            fs[j - nf] + std::f64::consts::TAU
        } else {
            fs[j]
        }
    };
    let solid = |i: usize, j: usize| -> bool {
        let xc = 0.5 * (xs[i] + xs[i + 1]);
        let fc = 0.5 * (f_at(j) + f_at(j + 1));
        !cells
            .iter()
            .any(|&(s0, s1, c, h)| xc > s0 && xc < s1 && ang_dist(fc, c) < h)
    };
    let nx = xs.len() - 1;
    let solid_grid: Vec<Vec<bool>> = (0..nx)
        .map(|i| (0..nf).map(|j| solid(i, j)).collect())
        .collect();
    for j in 0..nf {
        let (fa, fb) = (f_at(j), f_at(j + 1));
        let (na, nb) = (polar(0.0, 1.0, fa), polar(0.0, 1.0, fb));
        let (ia, ib) = (polar(0.0, -1.0, fa), polar(0.0, -1.0, fb));
        let mut i = 0;
        while i < nx {
            if !solid_grid[i][j] {
                i += 1;
                continue;
            }
            // a run of solid cells along the axis is one quad on each surface
            let i0 = i;
            while i < nx && solid_grid[i][j] {
                i += 1;
            }
            let (xa, xb) = (xs[i0], xs[i]);
            m.quad(
                [
                    polar(xa, r1, fa),
                    polar(xb, r1, fa),
                    polar(xb, r1, fb),
                    polar(xa, r1, fb),
                ],
                [na, na, nb, nb],
            );
            m.quad(
                [
                    polar(xa, r0, fa),
                    polar(xb, r0, fa),
                    polar(xb, r0, fb),
                    polar(xa, r0, fb),
                ],
                [ia, ia, ib, ib],
            );
            // axial walls at the run's ends (an opening or the sleeve's end)
            for (x, sgn) in [(xa, -1.0), (xb, 1.0)] {
                m.flat_quad(
                    [
                        polar(x, r0, fa),
                        polar(x, r1, fa),
                        polar(x, r1, fb),
                        polar(x, r0, fb),
                    ],
                    [sgn, 0.0, 0.0],
                );
            }
        }
        // circumferential walls towards an open neighbour, cell by cell
        for i in 0..nx {
            if !solid_grid[i][j] {
                continue;
            }
            let (xa, xb) = (xs[i], xs[i + 1]);
            let prev_open = !solid_grid[i][(j + nf - 1) % nf];
            let next_open = !solid_grid[i][(j + 1) % nf];
            for (open, f, sgn) in [(prev_open, fa, -1.0), (next_open, fb, 1.0)] {
                if open {
                    let t = [0.0, -sgn * f.sin(), -sgn * f.cos()];
                    m.flat_quad(
                        [
                            polar(xa, r0, f),
                            polar(xb, r0, f),
                            polar(xb, r1, f),
                            polar(xa, r1, f),
                        ],
                        t,
                    );
                }
            }
        }
    }
}

/// Drain pockets in the body behind a group's openings, and the lines to its valve and tank.
fn drains_mesh(m: &mut Mesh, l: &Layout, group: Group) {
    let rs = l.r_sleeve;
    let depth = 3.0 * MM;
    let base = match group {
        Group::Left => 0.0,
        Group::Right => FRAC_PI_2,
    };
    let v = l.valve_pos[usize::from(group == Group::Right)];
    let mut x_min = f64::INFINITY;
    for o in l.openings.iter().filter(|o| o.target.group() == group) {
        let half = (0.5 * o.w / l.r_bore).max(6f64.to_radians());
        let (xa, xb) = (o.s0 - 0.5 * MM, o.s1 + 0.5 * MM);
        for twin in [0.0, PI] {
            let c = base + twin;
            m.sector(xa, xb, rs, rs + depth, c - half, c + half, 6);
        }
        // a riser from the pocket out of the body to the collector
        let xc = 0.5 * (xa + xb);
        x_min = x_min.min(xc);
        match group {
            Group::Left => {
                m.cylinder_between([xc, rs + 1.0 * MM, 0.0], [xc, v[1], 0.0], 1.5 * MM, 12);
            }
            Group::Right => {
                m.cylinder_between([xc, 0.0, -(rs + 1.0 * MM)], [xc, 0.0, v[2]], 1.5 * MM, 12);
                m.cylinder_between([xc, 0.0, v[2]], [xc, v[1], v[2]], 1.5 * MM, 12);
                m.sphere([xc, 0.0, v[2]], 1.5 * MM, 8);
            }
        }
        m.sphere([xc, v[1], v[2]], 2.0 * MM, 8);
    }
    if x_min.is_finite() {
        // collector to the valve, then on to the tank
        m.cylinder_between(
            [x_min, v[1], v[2]],
            [v[0] + 15.0 * MM, v[1], v[2]],
            2.0 * MM,
            16,
        );
    }
}

/// A drawn flow arrow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrow {
    /// Column-major transform of the unit arrow mesh.
    pub transform: [[f32; 4]; 4],
    pub color: [f32; 4],
    /// The flow it shows [m³/s].
    pub flow: f64,
}

/// Per-frame state of one part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartState {
    /// Column-major model matrix.
    pub transform: [[f32; 4]; 4],
    /// Linear RGB + alpha.
    pub color: [f32; 4],
    pub visible: bool,
}

/// Everything that changes from frame to frame, from a snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneState {
    /// One per [`Part`], in [`Part::ALL`] order.
    pub parts: Vec<PartState>,
    pub arrows: Vec<Arrow>,
    pub pressure_map: PressureMap,
    pub spool_magnification: f64,
}

/// Flows below this are not drawn [m³/s].
pub const ARROW_Q_MIN: f64 = 1e-7;
/// Flows at or above this get the longest arrow [m³/s].
pub const ARROW_Q_MAX: f64 = 1e-3;

fn identity() -> [[f32; 4]; 4] {
    [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn translate_scale_x(tx: f64, sx: f64) -> [[f32; 4]; 4] {
    let mut m = identity();
    m[0][0] = sx as f32;
    m[3][0] = tx as f32;
    m
}

/// Rotation about the x axis by θ in the sense of [`mesh::polar`] (φ → φ + θ).
fn rotation_x(theta: f64) -> [[f32; 4]; 4] {
    let (c, s) = (theta.cos() as f32, theta.sin() as f32);
    [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, c, -s, 0.0],
        [0.0, s, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// A lever at `at`, along x when `along_x`, else along z.
fn lever(at: [f64; 3], along_x: bool) -> [[f32; 4]; 4] {
    let mut m = identity();
    if !along_x {
        m[0] = [0.0, 0.0, -1.0, 0.0];
        m[2] = [1.0, 0.0, 0.0, 0.0];
    }
    m[3] = [at[0] as f32, at[1] as f32, at[2] as f32, 1.0];
    m
}

/// Length of the arrow for a flow [m]: logarithmic between the two flow limits.
pub fn arrow_length(q: f64) -> f64 {
    let u = ((q.abs() / ARROW_Q_MIN).log10() / (ARROW_Q_MAX / ARROW_Q_MIN).log10()).clamp(0.0, 1.0);
    (4.0 + 12.0 * u) * MM
}

fn arrow(origin: [f64; 3], dir: [f64; 3], q: f64, color: [f32; 4]) -> Option<Arrow> {
    if !q.is_finite() || q.abs() < ARROW_Q_MIN {
        return None;
    }
    let len = arrow_length(q);
    let u = mesh::norm(dir);
    let helper = if u[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let v = mesh::norm([
        u[1] * helper[2] - u[2] * helper[1],
        u[2] * helper[0] - u[0] * helper[2],
        u[0] * helper[1] - u[1] * helper[0],
    ]);
    let w = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let thick = 10.0 * MM;
    let col = |a: [f64; 3], s: f64| [(a[0] * s) as f32, (a[1] * s) as f32, (a[2] * s) as f32, 0.0];
    Some(Arrow {
        transform: [
            col(u, len),
            col(v, thick),
            col(w, thick),
            [origin[0] as f32, origin[1] as f32, origin[2] as f32, 1.0],
        ],
        color,
        flow: q,
    })
}

impl SceneState {
    /// Transforms and colours of every part for a snapshot.
    pub fn from_snapshot(scene: &SceneMeshes, s: &Snapshot) -> Self {
        let l = &scene.layout;
        let map = PressureMap::for_supply(l.p_z, l.p0);
        let x = &s.state;
        let c = &s.controls;
        let oil = |p: f64| {
            let k = map.linear(p);
            [k[0], k[1], k[2], 1.0]
        };
        let grey = lin(OFF);
        let half = 0.5 * l.land_length;
        let e1 = x.z - half;
        let e2 = x.z + half;
        let theta = c.sleeve_deg.to_radians();
        let mut parts: Vec<PartState> = scene
            .parts
            .iter()
            .map(|pm| PartState {
                transform: identity(),
                color: pm.color,
                visible: true,
            })
            .collect();
        let mut set = |part: Part, transform: [[f32; 4]; 4], color: Option<[f32; 4]>| {
            let ps = &mut parts[part.index()];
            ps.transform = transform;
            if let Some(col) = color {
                ps.color = col;
            }
        };
        set(Part::Piston, translate_scale_x(x.z, 1.0), None);
        set(Part::Sleeve, rotation_x(theta), None);
        set(
            Part::Chamber1,
            translate_scale_x(l.x_left, (e1 - l.x_left).max(1e-5)),
            Some(oil(x.p1)),
        );
        set(
            Part::Chamber2,
            translate_scale_x(e2, (l.x_right - e2).max(1e-5)),
            Some(oil(x.p2)),
        );
        set(Part::Drains1, identity(), Some(oil(l.p_z)));
        set(Part::Drains2, identity(), Some(oil(l.p_z)));
        set(Part::Tank, identity(), Some(oil(l.p_z)));
        set(Part::Supply, identity(), Some(oil(l.p0)));
        set(Part::Conduit1, identity(), Some(oil(x.p_l1)));
        set(Part::Conduit2, identity(), Some(oil(x.p_l2)));
        for (k, (handle, open)) in [
            (Part::Valve1Handle, c.valve_1),
            (Part::Valve2Handle, c.valve_2),
        ]
        .into_iter()
        .enumerate()
        {
            let v = l.valve_pos[k];
            let color = if open { lin(OPEN) } else { lin(CLOSED) };
            set(
                handle,
                lever([v[0], v[1] + 8.0 * MM, v[2]], open),
                Some(color),
            );
        }
        let spool_dx = l.spool_rest_x + l.spool_magnification * x.y;
        if c.damper {
            set(Part::Spool, translate_scale_x(spool_dx, 1.0), None);
            set(Part::DamperLine1, identity(), Some(oil(x.p1)));
            set(Part::DamperLine2, identity(), Some(oil(x.p2)));
            set(Part::Accumulator, identity(), Some(oil(x.p_a)));
        } else {
            set(
                Part::Spool,
                translate_scale_x(l.spool_rest_x, 1.0),
                Some(grey),
            );
            set(Part::DamperLine1, identity(), Some(grey));
            set(Part::DamperLine2, identity(), Some(grey));
            set(Part::Accumulator, identity(), Some(grey));
        }

        // flow arrows
        let white = [0.95, 0.95, 0.95, 1.0];
        let mut arrows = Vec::new();
        let f = &s.flows;
        for op in &l.openings {
            let g = op.target.group();
            let gf = match g {
                Group::Left => &f.left,
                Group::Right => &f.right,
            };
            if !c.valve_open(g) {
                continue;
            }
            let w = detent_weight(op.target, c.sleeve_deg);
            if w <= 0.0 {
                continue;
            }
            let a1 = w * op.area_ch1(x.z, l.land_length);
            let a2 = w * op.area_ch2(x.z, l.land_length);
            let phi = opening_angle(op) + theta;
            for (a, total, ga, xa, xb) in [
                (a1, gf.to_tank[0], gf.area[0], op.s0, op.s1.min(e1)),
                (a2, gf.to_tank[1], gf.area[1], op.s0.max(e2), op.s1),
            ] {
                if a <= 0.0 || ga <= 0.0 {
                    continue;
                }
                let q = total * a / ga * 0.5;
                let xm = 0.5 * (xa + xb);
                for twin in [0.0, PI] {
                    let dir = mesh::polar(0.0, 1.0, phi + twin);
                    let o = mesh::polar(xm, l.r_bore - 3.0 * MM, phi + twin);
                    arrows.extend(arrow(o, dir, q, white));
                }
            }
        }
        for k in 0..2 {
            let xk = l.port_x[k];
            arrows.extend(arrow(
                [xk, -(l.r_body + 2.0 * MM), 0.0],
                [0.0, 1.0, 0.0],
                f.Q_th[k],
                white,
            ));
        }
        if c.damper {
            let d = &f.damper;
            let dc = l.damper_center;
            let xa = dc[0] - 0.5 * l.damper_len - 10.0 * MM;
            arrows.extend(arrow(
                [xa, dc[1], 0.0],
                [-d.Q_ty.signum(), 0.0, 0.0],
                d.Q_ty,
                white,
            ));
            arrows.extend(arrow(
                [dc[0] + 3.0 * MM, dc[1] + 6.0 * MM, 0.0],
                [0.0, d.Q_td.signum(), 0.0],
                d.Q_td,
                white,
            ));
        }
        Self {
            parts,
            arrows,
            pressure_map: map,
            spool_magnification: l.spool_magnification,
        }
    }

    pub fn part(&self, part: Part) -> &PartState {
        &self.parts[part.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::{OpeningKind, Target};
    use crate::sim::{SimConfig, Simulation};

    fn scene() -> (Params, SceneMeshes) {
        let p = Params::paper().unwrap();
        let s = SceneMeshes::build(&p);
        (p, s)
    }

    #[test]
    fn every_part_has_a_mesh_and_a_unique_name() {
        let (_, s) = scene();
        assert_eq!(s.parts.len(), Part::ALL.len());
        let mut names = std::collections::HashSet::new();
        for (k, pm) in s.parts.iter().enumerate() {
            assert_eq!(pm.part.index(), k);
            assert!(pm.mesh.triangle_count() > 0, "{} is empty", pm.part.name());
            assert_eq!(pm.mesh.positions.len(), pm.mesh.normals.len());
            assert!(names.insert(pm.part.name()));
        }
    }

    #[test]
    fn sleeve_has_holes_where_the_model_has_openings() {
        let (p, s) = scene();
        let sleeve = &s.part(Part::Sleeve).mesh;
        let l = &s.layout;
        let r_mid = 0.5 * (l.r_bore + l.r_sleeve);
        // the inner or outer surface has no triangle over an opening's centre
        let covered = |x: f64, phi: f64| {
            let q = mesh::polar(x, r_mid, phi);
            sleeve.indices.chunks(3).any(|t| {
                let v: Vec<[f32; 3]> = t.iter().map(|&i| sleeve.positions[i as usize]).collect();
                let xs = v.iter().map(|p| p[0] as f64);
                let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |a, x| {
                    (a.0.min(x), a.1.max(x))
                });
                let ang = |p: &[f32; 3]| (-(p[2] as f64)).atan2(p[1] as f64);
                let angs: Vec<f64> = v.iter().map(ang).collect();
                let qa = (-q[2]).atan2(q[1]);
                let amin = angs.iter().cloned().fold(f64::INFINITY, f64::min);
                let amax = angs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                let radial = v.iter().all(|p| {
                    let r = ((p[1] as f64).powi(2) + (p[2] as f64).powi(2)).sqrt();
                    (r - l.r_bore).abs() < 1e-6 || (r - l.r_sleeve).abs() < 1e-6
                });
                radial && x > lo && x < hi && qa > amin && qa < amax && amax - amin < 1.0
            })
        };
        for o in Sleeve::new(&p).openings {
            let xm = 0.5 * (o.s0 + o.s1);
            let phi = opening_angle(&o);
            assert!(!covered(xm, phi), "{:?} {:?} is covered", o.target, o.kind);
            // and the sleeve is solid a little beside it
            assert!(covered(xm, phi + 0.5 * o.w / l.r_bore + 0.2));
        }
    }

    #[test]
    fn openings_are_at_the_model_positions() {
        // the land edge over slot 1 of target 3 at the null: open by x0 exactly as the model
        let (p, s) = scene();
        let l = &s.layout;
        let slot = l
            .openings
            .iter()
            .find(|o| o.target == Target::T3 && o.kind == OpeningKind::Slot1)
            .unwrap();
        let edge = p.positions.p3 - 0.5 * l.land_length;
        assert!((edge - slot.s0 - p.x0).abs() < 1e-12);
    }

    #[test]
    fn state_follows_the_snapshot() {
        let (p, s) = scene();
        let sim = Simulation::at_rest(p.clone(), Target::T3, false, SimConfig::default()).unwrap();
        let mut snap = sim.snapshot();
        let a = SceneState::from_snapshot(&s, &snap);
        assert!((a.part(Part::Piston).transform[3][0] as f64 - p.positions.p3).abs() < 1e-6);
        snap.state.z = 0.0;
        snap.state.p1 = 2e6;
        snap.controls.sleeve_deg = 90.0;
        let b = SceneState::from_snapshot(&s, &snap);
        assert_eq!(b.part(Part::Piston).transform[3][0], 0.0);
        assert_ne!(a.part(Part::Chamber1).color, b.part(Part::Chamber1).color);
        assert_ne!(
            a.part(Part::Sleeve).transform,
            b.part(Part::Sleeve).transform
        );
        // open valve II at rest: its openings drain, so there are arrows
        assert!(!a.arrows.is_empty());
        assert!(a.arrows.iter().all(|ar| ar.flow.abs() >= ARROW_Q_MIN));
        // the valve levers show open and closed
        assert_ne!(
            a.part(Part::Valve1Handle).color,
            a.part(Part::Valve2Handle).color
        );
    }

    #[test]
    fn arrow_length_grows_with_flow() {
        assert!(arrow_length(1e-6) < arrow_length(1e-4));
        assert_eq!(arrow_length(1.0), arrow_length(ARROW_Q_MAX));
    }
}

//! The meshes of every part, built once from the [`Layout`]: barrel, piston, sleeve with its
//! openings cut where the model opens them, drains, valves, conduits, damper and accumulator.

use std::f64::consts::{FRAC_PI_2, PI};

use hydropos_core::model::geometry::Group;
use hydropos_core::model::Params;
use hydropos_palette::scene::{BODY, BRASS, BRONZE, DAMPER, OFF, OPEN, STEEL};

use super::camera::Frame;
use super::layout::{opening_angle, Layout};
use super::mesh::{self, Mesh};
use super::{colormap, Camera, CameraPreset, GhostShape, Part, MM, SEG};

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
    /// A pinned run's piston as a ghost: the land alone (the rod would tint the whole bore),
    /// centred on x = 0 like [`Part::Piston`].
    pub ghost_piston: Mesh,
}

/// sRGB → linear RGB, opaque.
pub(super) fn lin(c: [f32; 3]) -> [f32; 4] {
    let l = c.map(colormap::srgb_to_linear);
    [l[0], l[1], l[2], 1.0]
}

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
        let mut ghost_piston = Mesh::default();
        let (lp, rl) = (0.5 * l.land_length, l.r_bore - 0.15 * MM);
        ghost_piston.lathe(&[[-lp, 0.0], [lp, 0.0], [lp, rl], [-lp, rl]], SEG);
        Self {
            layout: l,
            parts,
            arrow,
            ghost_piston,
        }
    }

    pub fn part(&self, part: Part) -> &PartMesh {
        &self.parts[part.index()]
    }

    /// The mesh a ghost of `shape` is drawn with.
    pub fn ghost_mesh(&self, shape: GhostShape) -> &Mesh {
        match shape {
            GhostShape::Piston => &self.ghost_piston,
            GhostShape::Spool => &self.part(Part::Spool).mesh,
        }
    }

    /// Bounds of the static drawing (the piston at both stroke ends included).
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        union_bounds(
            self.parts
                .iter()
                .filter(|pm| !matches!(pm.part, Part::Piston | Part::Chamber1 | Part::Chamber2)),
        )
    }

    /// What a preset frames \[m\]: the points of the whole drawing with the piston and its
    /// rod at both ends of the travel, or for the damper preset those of the damper, its lines
    /// and the accumulator. Every few vertices: the outline, not every facet.
    pub fn framed_points(&self, preset: CameraPreset) -> Vec<[f64; 3]> {
        let damper = |p: Part| {
            matches!(
                p,
                Part::DamperBody
                    | Part::Spool
                    | Part::DamperLine1
                    | Part::DamperLine2
                    | Part::Accumulator
                    | Part::AccumulatorShell
            )
        };
        let ends = {
            let t = &self.layout.targets;
            [
                t.iter().copied().fold(f64::INFINITY, f64::min),
                t.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ]
        };
        let mut out = Vec::new();
        for pm in &self.parts {
            let shifts: &[f64] = match (preset, pm.part) {
                (CameraPreset::Damper, p) if !damper(p) => &[],
                (_, Part::Chamber1 | Part::Chamber2) => &[],
                // drawn where their valve is: inside the drawing anyway
                (_, Part::Valve1Handle | Part::Valve2Handle) => &[],
                (_, Part::Piston) => &ends,
                _ => &[0.0],
            };
            let stride = (pm.mesh.positions.len() / 400).max(1);
            for &dx in shifts {
                out.extend(
                    pm.mesh
                        .positions
                        .iter()
                        .step_by(stride)
                        .map(|p| [p[0] as f64 + dx, p[1] as f64, p[2] as f64]),
                );
            }
        }
        out
    }

    /// The camera of a preset turned as [`Self::camera`] and framed so that what the preset
    /// shows fills `frame` (the window's view, whatever its shape, clear of its legends).
    pub fn framed_camera(&self, preset: CameraPreset, frame: &Frame) -> Camera {
        self.camera(preset)
            .framed(&self.framed_points(preset), frame)
    }

    /// The camera of a preset, framed on this scene.
    pub fn camera(&self, preset: CameraPreset) -> Camera {
        let d = self.layout.damper_center;
        Camera::preset(preset, self.bounds(), [d[0], d[1] + 8.0 * MM, d[2]])
    }
}

/// The bounds of some parts' meshes together.
fn union_bounds<'a>(parts: impl Iterator<Item = &'a PartMesh>) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for pm in parts {
        let (a, b) = pm.mesh.bounds();
        for k in 0..3 {
            lo[k] = lo[k].min(a[k]);
            hi[k] = hi[k].max(b[k]);
        }
    }
    (lo, hi)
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
            for (r, a, b) in [(r1, na, nb), (r0, ia, ib)] {
                m.quad(
                    [
                        polar(xa, r, fa),
                        polar(xb, r, fa),
                        polar(xb, r, fb),
                        polar(xa, r, fb),
                    ],
                    [a, a, b, b],
                );
            }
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

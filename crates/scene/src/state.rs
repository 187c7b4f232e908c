//! What changes from frame to frame: each part's transform and colour and the flow arrows,
//! from a [`Snapshot`].

use std::f64::consts::PI;

use hydropos_core::sim::Snapshot;

use hydropos_core::model::geometry::{detent_weight, Group};

use super::build::{lin, SceneMeshes};
use super::layout::opening_angle;
use super::mesh;
use super::{Part, PressureColours, PressureMap, MM};
use hydropos_palette::scene::{ARROW_LINEAR, CLOSED, OFF, OPEN};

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

/// Which moving part a ghost shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GhostShape {
    /// The piston's land ([`SceneMeshes::ghost_piston`]).
    Piston,
    /// The damper's spool (the [`Part::Spool`] mesh).
    Spool,
}

/// A pinned run's piston or spool, drawn translucent over the scene at the instant shown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ghost {
    pub shape: GhostShape,
    /// Column-major model matrix.
    pub transform: [[f32; 4]; 4],
    /// Linear RGB + alpha (the alpha is the ghost's opacity).
    pub color: [f32; 4],
    /// Half its length along the axis \[m\]: its ends are outlined (seen edge-on in the
    /// section view, they would not show otherwise).
    pub half_length: f32,
}

/// Everything that changes from frame to frame, from a snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneState {
    /// One per [`Part`], in [`Part::ALL`] order.
    pub parts: Vec<PartState>,
    pub arrows: Vec<Arrow>,
    /// Translucent ghosts of pinned runs, drawn after the opaque scene (none from a snapshot).
    pub ghosts: Vec<Ghost>,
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

/// Length of the arrow for a flow \[m\]: logarithmic between the two flow limits.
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
    /// Transforms and colours of every part for a snapshot, the oil in absolute colours.
    pub fn from_snapshot(scene: &SceneMeshes, s: &Snapshot) -> Self {
        let l = &scene.layout;
        Self::coloured(scene, s, PressureMap::for_supply(l.p_z, l.p0))
    }

    /// [`Self::from_snapshot`] with the oil in `colours`: the difference colours auto-ranged
    /// on this snapshot's chambers (the window), or with `fixed_range` the range of
    /// [`PressureMap::clip_difference`] (a clip, whose legend is drawn once).
    pub fn in_colours(
        scene: &SceneMeshes,
        s: &Snapshot,
        colours: PressureColours,
        fixed_range: bool,
    ) -> Self {
        let l = &scene.layout;
        let (p1, p2) = (s.state.p1, s.state.p2);
        let map = match (colours, fixed_range) {
            (PressureColours::Absolute, _) => PressureMap::for_supply(l.p_z, l.p0),
            (PressureColours::Difference, false) => PressureMap::chambers(p1, p2),
            (PressureColours::Difference, true) => {
                PressureMap::clip_difference(l.p_z, l.p0, p1, p2)
            }
        };
        Self::coloured(scene, s, map)
    }

    /// Transforms and colours of every part for a snapshot, the oil coloured by `map`.
    pub fn coloured(scene: &SceneMeshes, s: &Snapshot, map: PressureMap) -> Self {
        let l = &scene.layout;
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
        let white = ARROW_LINEAR;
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
            ghosts: Vec::new(),
            pressure_map: map,
            spool_magnification: l.spool_magnification,
        }
    }

    pub fn part(&self, part: Part) -> &PartState {
        &self.parts[part.index()]
    }

    /// Adds the ghost of another run's piston at `z` \[m\] and, when `y` is given (that run had
    /// its damper on), its spool at `y` \[m\] (magnified as the live spool), in `color` (linear
    /// RGB + opacity).
    pub fn add_ghost(&mut self, scene: &SceneMeshes, z: f64, y: Option<f64>, color: [f32; 4]) {
        let l = &scene.layout;
        self.ghosts.push(Ghost {
            shape: GhostShape::Piston,
            transform: translate_scale_x(z, 1.0),
            color,
            half_length: (0.5 * l.land_length) as f32,
        });
        if let Some(y) = y {
            self.ghosts.push(Ghost {
                shape: GhostShape::Spool,
                transform: translate_scale_x(l.spool_rest_x + l.spool_magnification * y, 1.0),
                color,
                half_length: (0.5 * l.spool_len) as f32,
            });
        }
    }
}

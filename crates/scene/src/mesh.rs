//! Triangle meshes and the small set of solids the cutaway is made of (pure geometry, f64 while
//! building, f32 when stored). Every solid is closed, so the renderer can show the section
//! plane's cut face as the inside of the solid (back faces seen through the cut).

/// A triangle mesh with flat-or-smooth normals, in metres.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    /// Triangles, counter-clockwise seen from outside the solid.
    pub indices: Vec<u32>,
}

pub type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub fn norm(a: V3) -> V3 {
    let l = dot(a, a).sqrt();
    if l > 0.0 {
        [a[0] / l, a[1] / l, a[2] / l]
    } else {
        [0.0, 0.0, 1.0]
    }
}
fn f32v(a: V3) -> [f32; 3] {
    [a[0] as f32, a[1] as f32, a[2] as f32]
}

/// Point at axial x, radius r and angle φ around the x axis: (x, r cos φ, −r sin φ). Angles in
/// (0, π) lie behind the section plane z = 0, the half that the cutaway keeps.
pub fn polar(x: f64, r: f64, phi: f64) -> V3 {
    [x, r * phi.cos(), -r * phi.sin()]
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds (min, max); zeros for an empty mesh.
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if self.positions.is_empty() {
            ([0.0; 3], [0.0; 3])
        } else {
            (lo, hi)
        }
    }

    /// One triangle with per-vertex normals, wound so that its face agrees with the normals.
    pub fn tri(&mut self, p: [V3; 3], n: [V3; 3]) {
        let face = cross(sub(p[1], p[0]), sub(p[2], p[0]));
        if dot(face, face) < 1e-30 {
            return;
        }
        let avg = [
            n[0][0] + n[1][0] + n[2][0],
            n[0][1] + n[1][1] + n[2][1],
            n[0][2] + n[1][2] + n[2][2],
        ];
        let order = if dot(face, avg) >= 0.0 {
            [0, 1, 2]
        } else {
            [0, 2, 1]
        };
        let base = self.positions.len() as u32;
        for &k in &order {
            self.positions.push(f32v(p[k]));
            self.normals.push(f32v(norm(n[k])));
        }
        self.indices.extend([base, base + 1, base + 2]);
    }

    /// A quad a-b-c-d (a loop) with per-vertex normals.
    pub fn quad(&mut self, p: [V3; 4], n: [V3; 4]) {
        self.tri([p[0], p[1], p[2]], [n[0], n[1], n[2]]);
        self.tri([p[0], p[2], p[3]], [n[0], n[2], n[3]]);
    }

    /// A flat quad.
    pub fn flat_quad(&mut self, p: [V3; 4], n: V3) {
        self.quad(p, [n; 4]);
    }

    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// The solid of revolution of a closed polygon in the (x, r) half-plane (r ≥ 0) about the
    /// x axis, over the angles [φ0, φ1] (a full turn when they differ by 2π).
    pub fn lathe(&mut self, profile: &[[f64; 2]], segments: usize) {
        let n = profile.len();
        if n < 3 {
            return;
        }
        let area: f64 = (0..n)
            .map(|i| {
                let (p, q) = (profile[i], profile[(i + 1) % n]);
                p[0] * q[1] - q[0] * p[1]
            })
            .sum();
        let s = if area >= 0.0 { 1.0 } else { -1.0 };
        let seg = segments.max(3);
        for i in 0..n {
            let (p, q) = (profile[i], profile[(i + 1) % n]);
            let (dx, dr) = (q[0] - p[0], q[1] - p[1]);
            if p[1] <= 0.0 && q[1] <= 0.0 {
                continue;
            }
            // outward normal of the edge in the half-plane
            let (nx, nr) = (s * dr, -s * dx);
            for k in 0..seg {
                let f0 = std::f64::consts::TAU * k as f64 / seg as f64;
                let f1 = std::f64::consts::TAU * (k + 1) as f64 / seg as f64;
                let n0 = polar(nx, nr, f0);
                let n1 = polar(nx, nr, f1);
                self.quad(
                    [
                        polar(p[0], p[1], f0),
                        polar(q[0], q[1], f0),
                        polar(q[0], q[1], f1),
                        polar(p[0], p[1], f1),
                    ],
                    [n0, n0, n1, n1],
                );
            }
        }
    }

    /// A closed tube segment (annulus r0..r1, or a full cylinder with r0 = 0) from x0 to x1.
    pub fn tube_x(&mut self, x0: f64, x1: f64, r0: f64, r1: f64, segments: usize) {
        self.lathe(&[[x0, r0], [x1, r0], [x1, r1], [x0, r1]], segments);
    }

    /// A closed cylinder of radius r from a to b.
    pub fn cylinder_between(&mut self, a: V3, b: V3, r: f64, segments: usize) {
        let d = sub(b, a);
        let len = dot(d, d).sqrt();
        if len <= 0.0 {
            return;
        }
        let mut local = Mesh::default();
        local.tube_x(0.0, len, 0.0, r, segments);
        let u = norm(d);
        let helper = if u[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let v = norm(cross(u, helper));
        let w = cross(u, v);
        self.append(&local.mapped(a, [u, v, w]));
    }

    /// This mesh in a frame: local x, y, z go to the axes, then shifted by `origin`.
    pub fn mapped(&self, origin: V3, axes: [V3; 3]) -> Mesh {
        let map = |p: [f32; 3], with_origin: bool| -> V3 {
            let mut out = if with_origin { origin } else { [0.0; 3] };
            for (k, ax) in axes.iter().enumerate() {
                for c in 0..3 {
                    out[c] += p[k] as f64 * ax[c];
                }
            }
            out
        };
        Mesh {
            positions: self.positions.iter().map(|&p| f32v(map(p, true))).collect(),
            normals: self
                .normals
                .iter()
                .map(|&n| f32v(norm(map(n, false))))
                .collect(),
            indices: self.indices.clone(),
        }
    }

    /// An axis-aligned box.
    pub fn cuboid(&mut self, center: V3, half: V3) {
        let c = center;
        let h = half;
        let p = |sx: f64, sy: f64, sz: f64| [c[0] + sx * h[0], c[1] + sy * h[1], c[2] + sz * h[2]];
        for axis in 0..3 {
            for s in [-1.0, 1.0] {
                let mut n = [0.0; 3];
                n[axis] = s;
                let q = match axis {
                    0 => [p(s, -1., -1.), p(s, 1., -1.), p(s, 1., 1.), p(s, -1., 1.)],
                    1 => [p(-1., s, -1.), p(1., s, -1.), p(1., s, 1.), p(-1., s, 1.)],
                    _ => [p(-1., -1., s), p(1., -1., s), p(1., 1., s), p(-1., 1., s)],
                };
                self.flat_quad(q, n);
            }
        }
    }

    /// A sphere from latitude/longitude bands.
    pub fn sphere(&mut self, c: V3, r: f64, segments: usize) {
        let seg = segments.max(6);
        let rings = seg / 2;
        let pt = |i: usize, j: usize| -> (V3, V3) {
            let th = std::f64::consts::PI * i as f64 / rings as f64;
            let ph = std::f64::consts::TAU * j as f64 / seg as f64;
            let n = [th.cos(), th.sin() * ph.cos(), th.sin() * ph.sin()];
            ([c[0] + r * n[0], c[1] + r * n[1], c[2] + r * n[2]], n)
        };
        for i in 0..rings {
            for j in 0..seg {
                let (a, na) = pt(i, j);
                let (b, nb) = pt(i + 1, j);
                let (cc, nc) = pt(i + 1, j + 1);
                let (d, nd) = pt(i, j + 1);
                self.quad([a, b, cc, d], [na, nb, nc, nd]);
            }
        }
    }

    /// A closed annular sector: axial [x0, x1], radial [r0, r1], angular [f0, f1] (f0 < f1).
    #[allow(clippy::too_many_arguments)]
    pub fn sector(&mut self, x0: f64, x1: f64, r0: f64, r1: f64, f0: f64, f1: f64, segs: usize) {
        let segs = segs.max(1);
        let ang = |k: usize| f0 + (f1 - f0) * k as f64 / segs as f64;
        let tangent = |f: f64| [0.0, -f.sin(), -f.cos()];
        for k in 0..segs {
            let (a, b) = (ang(k), ang(k + 1));
            let (na, nb) = (polar(0.0, 1.0, a), polar(0.0, 1.0, b));
            let (ia, ib) = (polar(0.0, -1.0, a), polar(0.0, -1.0, b));
            // outer and inner surfaces
            self.quad(
                [
                    polar(x0, r1, a),
                    polar(x1, r1, a),
                    polar(x1, r1, b),
                    polar(x0, r1, b),
                ],
                [na, na, nb, nb],
            );
            if r0 > 0.0 {
                self.quad(
                    [
                        polar(x0, r0, a),
                        polar(x1, r0, a),
                        polar(x1, r0, b),
                        polar(x0, r0, b),
                    ],
                    [ia, ia, ib, ib],
                );
            }
            // end faces
            for (x, nx) in [(x0, -1.0), (x1, 1.0)] {
                self.flat_quad(
                    [
                        polar(x, r0, a),
                        polar(x, r1, a),
                        polar(x, r1, b),
                        polar(x, r0, b),
                    ],
                    [nx, 0.0, 0.0],
                );
            }
        }
        // side walls
        for (f, s) in [(f0, -1.0), (f1, 1.0)] {
            let t = tangent(f);
            self.flat_quad(
                [
                    polar(x0, r0, f),
                    polar(x1, r0, f),
                    polar(x1, r1, f),
                    polar(x0, r1, f),
                ],
                [s * t[0], s * t[1], s * t[2]],
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Twice the signed volume by the divergence theorem: positive when every face points out.
    fn volume(m: &Mesh) -> f64 {
        m.indices
            .chunks(3)
            .map(|t| {
                let p = |i: u32| {
                    let v = m.positions[i as usize];
                    [v[0] as f64, v[1] as f64, v[2] as f64]
                };
                dot(p(t[0]), cross(p(t[1]), p(t[2]))) / 6.0
            })
            .sum()
    }

    #[test]
    fn solids_are_closed_and_point_outwards() {
        let mut tube = Mesh::default();
        tube.tube_x(0.0, 2.0, 1.0, 2.0, 256);
        let exact = std::f64::consts::PI * (4.0 - 1.0) * 2.0;
        assert!((volume(&tube) - exact).abs() / exact < 1e-3);

        let mut b = Mesh::default();
        b.cuboid([1.0, 2.0, 3.0], [0.5, 1.0, 2.0]);
        assert!((volume(&b) - 8.0).abs() < 1e-5);

        let mut s = Mesh::default();
        s.sector(0.0, 1.0, 1.0, 2.0, 0.0, std::f64::consts::FRAC_PI_2, 64);
        let exact = std::f64::consts::FRAC_PI_4 * 3.0;
        assert!((volume(&s) - exact).abs() / exact < 1e-3);

        let mut c = Mesh::default();
        c.cylinder_between([1.0, 1.0, 1.0], [1.0, 3.0, 1.0], 0.5, 256);
        let exact = std::f64::consts::PI * 0.25 * 2.0;
        assert!((volume(&c) - exact).abs() / exact < 1e-3);
    }
}

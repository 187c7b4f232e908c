//! An orbit camera (target, yaw, pitch, distance) and the preset views. Pure math; the
//! matrices are for wgpu's clip space (z in 0..1), column-major.

use nalgebra::{Matrix4, Point3, Vector3};

/// A preset view of the cutaway.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CameraPreset {
    /// Straight at the section plane.
    Section,
    /// From the front, above and to the side.
    Isometric,
    /// Close to the damper spool and accumulator.
    Damper,
}

impl CameraPreset {
    pub const ALL: [CameraPreset; 3] = [
        CameraPreset::Section,
        CameraPreset::Isometric,
        CameraPreset::Damper,
    ];

    pub fn name(self) -> &'static str {
        match self {
            CameraPreset::Section => "section",
            CameraPreset::Isometric => "isometric",
            CameraPreset::Damper => "damper",
        }
    }

    /// The preset by its name (as on the command line).
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == s)
    }
}

/// Where a view frames its drawing: its size and the margins its keys take \[px\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub size: [f64; 2],
    /// Left, top, right, bottom: kept free of the drawing for the legends over the view.
    pub margins: [f64; 4],
    /// The share of the free area's width or height (whichever binds) the drawing takes.
    pub fill: f64,
}

impl Frame {
    /// A view of `size` with no margins.
    pub fn plain(size: [f64; 2]) -> Self {
        Self {
            size,
            margins: [0.0; 4],
            fill: 0.9,
        }
    }
}

/// Orbit camera around `target` \[m\]; yaw about the vertical axis, pitch above the horizon.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Camera {
    pub target: [f64; 3],
    /// Angle about +y from the +z axis \[rad\].
    pub yaw: f64,
    /// Elevation \[rad\], kept inside ±85°.
    pub pitch: f64,
    /// Distance from the target \[m\].
    pub distance: f64,
    /// Vertical field of view \[rad\].
    pub fovy: f64,
}

impl Camera {
    /// The camera of a preset for a scene with the given bounds.
    pub fn preset(p: CameraPreset, bounds: ([f32; 3], [f32; 3]), damper_at: [f64; 3]) -> Self {
        let (lo, hi) = bounds;
        let c = [
            0.5 * (lo[0] + hi[0]) as f64,
            0.5 * (lo[1] + hi[1]) as f64,
            0.0,
        ];
        let size = ((hi[0] - lo[0]).max(hi[1] - lo[1]) as f64).max(1e-3);
        let fovy = 35f64.to_radians();
        let fit = 0.55 * size / (0.5 * fovy).tan();
        match p {
            CameraPreset::Section => Self {
                target: c,
                yaw: 0.0,
                pitch: 0.0,
                distance: fit * 1.05,
                fovy,
            },
            CameraPreset::Isometric => Self {
                target: c,
                yaw: 35f64.to_radians(),
                pitch: 28f64.to_radians(),
                distance: fit * 1.3,
                fovy,
            },
            CameraPreset::Damper => Self {
                target: damper_at,
                yaw: 20f64.to_radians(),
                pitch: 15f64.to_radians(),
                distance: fit * 0.35,
                fovy,
            },
        }
    }

    /// This camera turned the same way, moved back or forth and panned so that the points
    /// `pts` \[m\] (the outline of what is framed) fill `frame`'s free area: the projected
    /// bounding box as large as fits in the view less its margins, centred there. Perspective
    /// makes the size depend non-linearly on the distance, hence the iteration.
    pub fn framed(mut self, pts: &[[f64; 3]], frame: &Frame) -> Self {
        let [w, h] = [frame.size[0].max(1.0), frame.size[1].max(1.0)];
        let [ml, mt, mr, mb] = frame.margins;
        // a free area of at least a quarter of the view each way, whatever the margins
        let (iw, ih) = ((w - ml - mr).max(0.25 * w), (h - mt - mb).max(0.25 * h));
        let (cx, cy) = (ml + 0.5 * (w - ml - mr), mt + 0.5 * (h - mt - mb));
        for _ in 0..60 {
            let Some([x0, y0, x1, y1]) = self.projected_box([w, h], pts) else {
                self.distance *= 1.5;
                continue;
            };
            let s = ((x1 - x0) / iw).max((y1 - y0) / ih) / frame.fill;
            if s.is_finite() && s > 0.0 {
                self.distance = (self.distance * s.powf(0.7)).clamp(1e-3, 10.0);
            }
            // pan by the centre's offset, in fractions of the view's height
            let (dx, dy) = (cx - 0.5 * (x0 + x1), cy - 0.5 * (y0 + y1));
            self.pan(0.7 * dx / h, 0.7 * dy / h);
        }
        self
    }

    /// The picture's bounding box of `pts` \[px from the top left of a `size` view\]:
    /// [left, top, right, bottom], or None when a point lies behind the camera.
    pub fn projected_box(&self, size: [f64; 2], pts: &[[f64; 3]]) -> Option<[f64; 4]> {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for &p in pts {
            let [x, y] = self.project(size, p)?;
            b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
        }
        b[0].is_finite().then_some(b)
    }

    /// Projects a scene point to the picture: pixels from the top left of a `size` view, or
    /// None when it lies behind the camera.
    pub fn project(&self, size: [f64; 2], p: [f64; 3]) -> Option<[f64; 2]> {
        let m = self.view_proj(size[0] / size[1].max(1.0));
        let v = [p[0] as f32, p[1] as f32, p[2] as f32, 1.0];
        let mut o = [0f32; 4];
        for (c, col) in m.iter().enumerate() {
            for r in 0..4 {
                o[r] += col[r] * v[c];
            }
        }
        if o[3] <= 1e-6 {
            return None;
        }
        let (nx, ny) = ((o[0] / o[3]) as f64, (o[1] / o[3]) as f64);
        Some([(nx + 1.0) * 0.5 * size[0], (1.0 - ny) * 0.5 * size[1]])
    }

    pub fn eye(&self) -> [f64; 3] {
        let (cy, sy) = (self.yaw.cos(), self.yaw.sin());
        let (cp, sp) = (self.pitch.cos(), self.pitch.sin());
        [
            self.target[0] + self.distance * cp * sy,
            self.target[1] + self.distance * sp,
            self.target[2] + self.distance * cp * cy,
        ]
    }

    /// Turns the camera by mouse drag angles \[rad\].
    pub fn orbit(&mut self, d_yaw: f64, d_pitch: f64) {
        self.yaw += d_yaw;
        let lim = 85f64.to_radians();
        self.pitch = (self.pitch + d_pitch).clamp(-lim, lim);
    }

    /// Moves the target in the view plane by fractions of the view height.
    pub fn pan(&mut self, dx: f64, dy: f64) {
        let eye = self.eye();
        let fwd = Vector3::new(
            self.target[0] - eye[0],
            self.target[1] - eye[1],
            self.target[2] - eye[2],
        )
        .normalize();
        let right = fwd.cross(&Vector3::y()).normalize();
        let up = right.cross(&fwd);
        let h = 2.0 * self.distance * (0.5 * self.fovy).tan();
        let m = right * (-dx * h) + up * (dy * h);
        for k in 0..3 {
            self.target[k] += m[k];
        }
    }

    /// Zooms by a factor (> 1 moves away).
    pub fn zoom(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(1e-3, 10.0);
        }
    }

    /// View-projection matrix for wgpu clip space at an aspect ratio (width/height).
    pub fn view_proj(&self, aspect: f64) -> [[f32; 4]; 4] {
        let eye = self.eye();
        let view = Matrix4::look_at_rh(
            &Point3::new(eye[0], eye[1], eye[2]),
            &Point3::new(self.target[0], self.target[1], self.target[2]),
            &Vector3::y(),
        );
        let near = (self.distance * 0.02).max(1e-4);
        let far = self.distance * 20.0 + 1.0;
        let proj = Matrix4::new_perspective(aspect.max(1e-3), self.fovy, near, far);
        // nalgebra's projection is GL-style (z in −1..1); wgpu wants 0..1.
        let remap = Matrix4::new(
            1.0, 0.0, 0.0, 0.0, //
            0.0, 1.0, 0.0, 0.0, //
            0.0, 0.0, 0.5, 0.5, //
            0.0, 0.0, 0.0, 1.0,
        );
        let m = remap * proj * view;
        let mut out = [[0f32; 4]; 4];
        for (c, col) in out.iter_mut().enumerate() {
            for (r, v) in col.iter_mut().enumerate() {
                *v = m[(r, c)] as f32;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn project(m: &[[f32; 4]; 4], p: [f32; 3]) -> [f32; 3] {
        let v = [p[0], p[1], p[2], 1.0];
        let mut o = [0f32; 4];
        for (c, col) in m.iter().enumerate() {
            for r in 0..4 {
                o[r] += col[r] * v[c];
            }
        }
        [o[0] / o[3], o[1] / o[3], o[2] / o[3]]
    }

    #[test]
    fn target_projects_to_the_centre_in_wgpu_depth_range() {
        let cam = Camera::preset(CameraPreset::Isometric, ([-0.1; 3], [0.1; 3]), [0.0; 3]);
        let c = project(&cam.view_proj(16.0 / 9.0), [0.0, 0.0, 0.0]);
        assert!(c[0].abs() < 1e-5 && c[1].abs() < 1e-5);
        assert!(c[2] > 0.0 && c[2] < 1.0);
        // +x is to the right in the section view
        let s = Camera::preset(CameraPreset::Section, ([-0.1; 3], [0.1; 3]), [0.0; 3]);
        let r = project(&s.view_proj(1.0), [0.05, 0.0, 0.0]);
        assert!(r[0] > 0.0);
    }

    #[test]
    fn orbit_clamps_pitch_and_presets_have_names() {
        let mut cam = Camera::preset(CameraPreset::Section, ([-0.1; 3], [0.1; 3]), [0.0; 3]);
        cam.orbit(0.3, 10.0);
        assert!(cam.pitch < 1.5);
        for p in CameraPreset::ALL {
            assert_eq!(CameraPreset::from_name(p.name()), Some(p));
        }
        assert_eq!(CameraPreset::from_name("nope"), None);
    }
}

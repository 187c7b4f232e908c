//! The cutaway scene as pure geometry: meshes of every part built once from the parameters,
//! and per-frame transforms and colours from a [`Snapshot`](hydropos_core::sim::Snapshot). No GPU types; the renderer and
//! the recorder both read this.
//!
//! World frame: metres; x is the cylinder axis and equals the model's axial coordinate (the
//! piston centre sits at x = z); y is up; the section plane is z = 0 and the renderer cuts away
//! everything in front of it (z > 0). The sleeve's openings are placed from
//! [`hydropos_core::model::geometry::Sleeve`], so a slot is drawn exactly where the model opens it.
//!
//! Angles around the axis follow [`mesh::polar`]: φ = 0 is the top, φ = 90° faces the viewer
//! from behind the section plane. Valve I's drain pockets are at φ = 0°/180° (in the section
//! plane), valve II's at 90°/270°; the sleeve turns by its angle, and each target's openings sit
//! at the angle where they face their valve's pockets at the target's detent.
//!
//! Files: `layout` (sizes and positions from the parameters), `build` (the meshes), `state`
//! (per-frame transforms, colours and flow arrows), `mesh` (mesh primitives), `camera`,
//! `colormap`; the [`Part`] list is here.

mod build;
pub mod camera;
pub mod colormap;
pub mod labels;
mod layout;
pub mod mesh;
mod state;

pub use build::{PartMesh, SceneMeshes};
pub use camera::{Camera, CameraPreset};
pub use colormap::{PressureColours, PressureMap};
pub use layout::{opening_angle, Layout};
pub use mesh::Mesh;
pub use state::{
    arrow_length, Arrow, Ghost, GhostShape, PartState, SceneState, ARROW_Q_MAX, ARROW_Q_MIN,
};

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

#[cfg(test)]
mod tests {
    use super::*;
    use hydropos_core::model::geometry::{OpeningKind, Sleeve, Target};
    use hydropos_core::model::Params;
    use hydropos_core::sim::{SimConfig, Simulation};

    fn scene() -> (Params, SceneMeshes) {
        let p = Params::paper().unwrap();
        let s = SceneMeshes::build(&p);
        (p, s)
    }

    /// In every preset, at the 3D view's shapes of a 1280×800 and a 1920×1080 window, what
    /// the preset shows spans ≥ 60 % of the view's width and stays inside the view, clear of
    /// the legends' margins (issue 25).
    #[test]
    fn every_preset_fills_the_view_clear_of_the_legends() {
        let (_, s) = scene();
        for size in [[690.0, 720.0], [1120.0, 1000.0]] {
            let frame = camera::Frame {
                size,
                margins: [4.0, 80.0, 84.0, 4.0],
                fill: 0.92,
            };
            for preset in CameraPreset::ALL {
                let cam = s.framed_camera(preset, &frame);
                let [x0, y0, x1, y1] = cam
                    .projected_box(size, &s.framed_points(preset))
                    .expect("in front of the camera");
                let what = format!(
                    "{} at {size:?}: box {x0:.0}..{x1:.0} × {y0:.0}..{y1:.0}",
                    preset.name()
                );
                assert!(x1 - x0 >= 0.6 * size[0], "too small: {what}");
                assert!(
                    x0 >= 4.0 - 0.5 && x1 <= size[0] - 84.0 + 0.5,
                    "into the sides: {what}"
                );
                assert!(
                    y0 >= 80.0 - 0.5 && y1 <= size[1] - 4.0 + 0.5,
                    "into the top or bottom: {what}"
                );
            }
        }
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
    fn ghosts_stand_where_the_other_run_was() {
        let (p, s) = scene();
        let sim = Simulation::at_rest(p, Target::T3, true, SimConfig::default()).unwrap();
        let mut st = SceneState::from_snapshot(&s, &sim.snapshot());
        assert!(st.ghosts.is_empty());
        let color = [1.0, 0.5, 0.0, 0.35];
        st.add_ghost(&s, 0.012, Some(1e-4), color);
        assert_eq!(st.ghosts.len(), 2);
        let (piston, spool) = (st.ghosts[0], st.ghosts[1]);
        assert_eq!(piston.shape, GhostShape::Piston);
        assert_eq!(piston.transform[3][0], 0.012);
        assert_eq!(piston.color, color);
        // the spool as the live one would be drawn at y = 0.1 mm (magnified alike)
        let mut snap = sim.snapshot();
        snap.state.y = 1e-4;
        let live = SceneState::from_snapshot(&s, &snap);
        assert_eq!(spool.shape, GhostShape::Spool);
        assert_eq!(spool.transform, live.part(Part::Spool).transform);
        // the ghost's mesh is the piston's land, no longer than the piston
        let (lo, hi) = s.ghost_mesh(GhostShape::Piston).bounds();
        assert!(((hi[0] - lo[0]) as f64 - s.layout.land_length).abs() < 1e-6);
        assert!((piston.half_length as f64 - 0.5 * s.layout.land_length).abs() < 1e-6);
    }

    #[test]
    fn arrow_length_grows_with_flow() {
        assert!(arrow_length(1e-6) < arrow_length(1e-4));
        assert_eq!(arrow_length(1.0), arrow_length(ARROW_Q_MAX));
    }
}

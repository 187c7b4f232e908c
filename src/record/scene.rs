//! The 3D cutaway in a recording: the meshes of [`crate::scene::SceneMeshes`] (the renderer's
//! geometry) logged once under `scene/<part>`, and per sample each part's transform and colour
//! from [`SceneState::from_snapshot`], written only when they change.
//!
//! The Rerun viewer has no section plane, so the meshes are cut on the CPU: each keeps the
//! triangles behind the plane z = 0 of its own frame (the half the renderer keeps). A part
//! that turns (the sleeve) turns its cut with it.

use rerun::{RecordingStream, TimeColumn};

use crate::model::Params;
use crate::scene::colormap::linear_to_srgb;
use crate::scene::{Part, PartState, SceneMeshes, SceneState};
use crate::sim::Snapshot;

/// Root of the 3D view.
pub const ROOT: &str = "scene";

/// The entity path of a part, e.g. `scene/piston`, `scene/oil/chamber1`.
pub fn path(part: Part) -> String {
    format!("{ROOT}/{}", part.name())
}

/// Linear RGB + alpha → the sRGB bytes Rerun takes.
fn color(c: [f32; 4]) -> rerun::datatypes::Rgba32 {
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let s = |v: f32| byte(linear_to_srgb(v));
    rerun::datatypes::Rgba32::from_unmultiplied_rgba(s(c[0]), s(c[1]), s(c[2]), byte(c[3]))
}

/// Translation and 3×3 part of a column-major 4×4 matrix.
fn split(m: &[[f32; 4]; 4]) -> ([f32; 3], rerun::components::TransformMat3x3) {
    let cols = [
        [m[0][0], m[0][1], m[0][2]],
        [m[1][0], m[1][1], m[1][2]],
        [m[2][0], m[2][1], m[2][2]],
    ];
    (
        [m[3][0], m[3][1], m[3][2]],
        rerun::datatypes::Mat3x3::from(cols).into(),
    )
}

/// The triangles of `m` behind the plane z = 0 (by their centroid), with only the vertices
/// they use.
#[allow(clippy::type_complexity)]
fn cut(m: &crate::scene::Mesh) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let mut map = vec![u32::MAX; m.positions.len()];
    let (mut pos, mut nor, mut tris) = (Vec::new(), Vec::new(), Vec::new());
    for t in m.indices.chunks_exact(3) {
        let Some(ps) = t
            .iter()
            .map(|&i| m.positions.get(i as usize).copied())
            .collect::<Option<Vec<_>>>()
        else {
            continue;
        };
        if ps.iter().map(|p| p[2]).sum::<f32>() > 0.0 {
            continue;
        }
        let mut tri = [0u32; 3];
        for (slot, &i) in tri.iter_mut().zip(t) {
            let i = i as usize;
            if map[i] == u32::MAX {
                map[i] = pos.len() as u32;
                pos.push(m.positions[i]);
                nor.push(m.normals.get(i).copied().unwrap_or([0.0, 0.0, 1.0]));
            }
            *slot = map[i];
        }
        tris.push(tri);
    }
    (pos, nor, tris)
}

/// Logs the scene: meshes once, then the parts' poses and colours.
pub struct SceneLog {
    meshes: SceneMeshes,
    last: Vec<Option<PartState>>,
}

impl SceneLog {
    pub fn new(params: &Params) -> Self {
        let meshes = SceneMeshes::build(params);
        let last = vec![None; meshes.parts.len()];
        Self { meshes, last }
    }

    /// The view's axes (y up, as the renderer) and every part's cut mesh, static.
    pub fn log_static(&self, rec: &RecordingStream) -> rerun::RecordingStreamResult<()> {
        rec.log_static(ROOT, &rerun::ViewCoordinates::RIGHT_HAND_Y_UP())?;
        for pm in &self.meshes.parts {
            let (positions, normals, tris) = cut(&pm.mesh);
            rec.log_static(
                path(pm.part),
                &rerun::Mesh3D::new(positions)
                    .with_vertex_normals(normals)
                    .with_triangle_indices(tris)
                    .with_albedo_factor(color(pm.color)),
            )?;
        }
        Ok(())
    }

    /// Poses and colours for a batch of samples, each only where it changed.
    pub fn log_batch(&mut self, rec: &RecordingStream, samples: &[Snapshot]) -> Result<(), String> {
        let states: Vec<SceneState> = samples
            .iter()
            .map(|s| SceneState::from_snapshot(&self.meshes, s))
            .collect();
        for (k, part) in Part::ALL.iter().enumerate() {
            let (mut tt, mut tr, mut tm) = (Vec::new(), Vec::new(), Vec::new());
            let (mut ct, mut cc) = (Vec::new(), Vec::new());
            for (s, st) in samples.iter().zip(&states) {
                let Some(ps) = st.parts.get(k) else { continue };
                let prev = self.last.get(k).copied().flatten();
                if prev.is_none_or(|p| p.transform != ps.transform) {
                    let (t, m) = split(&ps.transform);
                    tt.push(s.t);
                    tr.push(t);
                    tm.push(m);
                }
                if prev.is_none_or(|p| p.color != ps.color) {
                    ct.push(s.t);
                    cc.push(color(ps.color));
                }
                if let Some(slot) = self.last.get_mut(k) {
                    *slot = Some(*ps);
                }
            }
            let p = path(*part);
            if !tt.is_empty() {
                let cols = rerun::Transform3D::update_fields()
                    .with_many_translation(tr)
                    .with_many_mat3x3(tm)
                    .columns_of_unit_batches()
                    .map_err(|e| e.to_string())?;
                rec.send_columns(
                    p.as_str(),
                    [TimeColumn::new_duration_secs(super::TIMELINE, tt)],
                    cols,
                )
                .map_err(|e| e.to_string())?;
            }
            if !ct.is_empty() {
                let cols = rerun::Mesh3D::update_fields()
                    .with_many_albedo_factor(cc)
                    .columns_of_unit_batches()
                    .map_err(|e| e.to_string())?;
                rec.send_columns(
                    p.as_str(),
                    [TimeColumn::new_duration_secs(super::TIMELINE, ct)],
                    cols,
                )
                .map_err(|e| e.to_string())?;
            }
        }
        Ok(())
    }
}

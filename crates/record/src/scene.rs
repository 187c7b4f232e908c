//! The 3D cutaway in a recording: the meshes of [`hydropos_scene::SceneMeshes`] (the very ones
//! the renderer draws, shared by `Arc`) logged under `scene/<part>` at the start and again when
//! a parameter change rebuilds them, and every [`SCENE_DT`] each part's transform and colour
//! and the flow arrows (`scene/flows`) from [`SceneState::in_colours`] (absolute, or the
//! difference colours the window or `--pressure-colours` chose), written only when
//! they change.
//!
//! Nothing here is static: in Rerun static data hides the temporal values of the same
//! component, so a mesh logged static with its colour would show that colour at every time.
//! The meshes carry no colour at all; the colours come only from the timeline.
//!
//! The Rerun viewer has no section plane, so the meshes are cut on the CPU: each keeps the
//! triangles behind the plane z = 0 of its own frame (the half the renderer keeps). A part
//! that turns (the sleeve) turns its cut with it.

use std::collections::VecDeque;
use std::sync::Arc;

use rerun::{RecordingStream, TimeColumn};
use rustc_hash::FxHashMap;

use super::LogError;
use hydropos_core::sim::Snapshot;
use hydropos_palette::recording::rgba as color;
use hydropos_scene::{Part, PartState, PressureColours, SceneMeshes, SceneState};

/// Root of the 3D view.
pub const ROOT: &str = "scene";

/// The entity path of a part, e.g. `scene/piston`, `scene/oil/chamber1`.
pub fn path(part: Part) -> String {
    format!("{ROOT}/{}", part.name())
}

/// The `sim_time` column of rows at times `ts` [s].
fn on_timeline(ts: Vec<f64>) -> [TimeColumn; 1] {
    [TimeColumn::new_duration_secs(super::TIMELINE, ts)]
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

/// The triangles of `m` behind the plane z = 0 (by their centroid), with their vertices
/// merged where position and normal agree (the renderer's meshes give every triangle its own
/// three vertices; shared ones make the recording's static part a few times smaller).
#[allow(clippy::type_complexity)]
fn cut(m: &hydropos_scene::Mesh) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let mut index: FxHashMap<[u32; 6], u32> = FxHashMap::default();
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
        for (slot, (&i, p)) in tri.iter_mut().zip(t.iter().zip(&ps)) {
            let n = m
                .normals
                .get(i as usize)
                .copied()
                .unwrap_or([0.0, 0.0, 1.0]);
            let key = [p[0], p[1], p[2], n[0], n[1], n[2]].map(f32::to_bits);
            *slot = *index.entry(key).or_insert_with(|| {
                pos.push(*p);
                nor.push(n);
                (pos.len() - 1) as u32
            });
        }
        tris.push(tri);
    }
    (pos, nor, tris)
}

/// Simulated time between two logged poses of the scene \[s\]. The signals keep every sample;
/// the 3D view needs far fewer: at the window's default 1/20× a frame shows 0.8 ms, so 0.5 ms
/// scrubs as smoothly as the window plays, at a fifth of the cost of logging every sample.
pub const SCENE_DT: f64 = 5e-4;

/// Entity of the flow arrows (world frame).
pub const FLOWS: &str = "scene/flows";

/// Rerun's arrow radius [m].
const ARROW_RADIUS: f32 = 0.6e-3;

/// One flow arrow as logged: origin, vector and colour.
type LoggedArrow = ([f32; 3], [f32; 3], rerun::datatypes::Rgba32);

/// The arrows of a scene state: the unit arrow's x axis scaled to the arrow's length.
fn arrows(st: &SceneState) -> Vec<LoggedArrow> {
    st.arrows
        .iter()
        .map(|a| {
            let m = &a.transform;
            (
                [m[3][0], m[3][1], m[3][2]],
                [m[0][0], m[0][1], m[0][2]],
                color(a.color),
            )
        })
        .collect()
}

/// Logs the scene: the meshes, then the parts' poses and colours and the flow arrows, every
/// [`SCENE_DT`] of simulated time and each only where it changed; the last sample is logged
/// too, so the recording ends on the run's final state.
pub struct SceneLog {
    meshes: Arc<SceneMeshes>,
    /// Per part, the state of the last sample seen and the colour last logged.
    last: Vec<Option<(PartState, rerun::datatypes::Rgba32)>>,
    last_arrows: Option<Vec<LoggedArrow>>,
    /// The next time a pose is due.
    next_t: Option<f64>,
    /// The newest sample, when it fell between two poses.
    unlogged: Option<Snapshot>,
    /// How the oil is coloured now, and the changes still to come `(t [s], colours)`.
    colours: PressureColours,
    colour_changes: VecDeque<(f64, PressureColours)>,
    /// Poses, colours and arrows not yet sent: they go with the signals' chunk (the worker's
    /// hold), not batch by batch, so the footer's index stays short.
    held: Vec<PartColumns>,
    held_arrows: ArrowColumns,
}

impl SceneLog {
    pub fn new(meshes: Arc<SceneMeshes>) -> Self {
        let last = vec![None; meshes.parts.len()];
        Self {
            meshes,
            last,
            last_arrows: None,
            next_t: None,
            unlogged: None,
            colours: PressureColours::Absolute,
            colour_changes: VecDeque::new(),
            held: PartColumns::each_part(),
            held_arrows: ArrowColumns::default(),
        }
    }

    /// The oil in `colours` from the first pose at or after `t` \[s\] on (the difference
    /// colours over the clips' fixed span: one colour, one Δp, all along the recording).
    pub fn colours_from(&mut self, t: f64, colours: PressureColours) {
        self.colour_changes.push_back((t, colours));
    }

    /// The view's axes (y up, as the renderer), static: they never change.
    pub fn log_static(&self, rec: &RecordingStream) -> rerun::RecordingStreamResult<()> {
        rec.log_static(ROOT, &rerun::ViewCoordinates::RIGHT_HAND_Y_UP())
    }

    /// Every part's cut mesh, in use from `t` \[s\] on (without colour: see the module's doc).
    pub fn log_meshes(&self, rec: &RecordingStream, t: f64) -> rerun::RecordingStreamResult<()> {
        rec.set_duration_secs(super::TIMELINE, t);
        for pm in &self.meshes.parts {
            let (positions, normals, tris) = cut(&pm.mesh);
            rec.log(
                path(pm.part),
                &rerun::Mesh3D::new(positions)
                    .with_vertex_normals(normals)
                    .with_triangle_indices(tris),
            )?;
        }
        Ok(())
    }

    /// New meshes from `t` \[s\] on (a parameter changed): logged at `t`, and every pose and
    /// colour logged again from the next sample on (the layout they come from moved).
    pub fn set_meshes(
        &mut self,
        rec: &RecordingStream,
        t: f64,
        meshes: Arc<SceneMeshes>,
    ) -> Result<(), LogError> {
        self.last = vec![None; meshes.parts.len()];
        self.meshes = meshes;
        self.last_arrows = None;
        self.next_t = None;
        self.unlogged = None;
        self.log_meshes(rec, t)?;
        Ok(())
    }

    /// Poses, colours and arrows for a batch of samples (those due by [`SCENE_DT`]), held
    /// until [`Self::send`].
    pub fn hold_batch(&mut self, samples: &[Snapshot]) {
        let mut due = Vec::new();
        for s in samples {
            if self.next_t.is_none_or(|t| s.t >= t) {
                due.push(*s);
                self.next_t = Some(s.t + SCENE_DT);
                self.unlogged = None;
            } else {
                self.unlogged = Some(*s);
            }
        }
        self.hold_poses(&due);
    }

    /// Holds the newest sample too if it fell between two poses; call when the run ends.
    pub fn hold_last(&mut self) {
        if let Some(s) = self.unlogged.take() {
            self.hold_poses(&[s]);
        }
    }

    fn hold_poses(&mut self, samples: &[Snapshot]) {
        let mut parts = std::mem::take(&mut self.held);
        let mut arrows = std::mem::take(&mut self.held_arrows);
        // the scene's states a slice at a time: a long batch never holds them all
        for slice in samples.chunks(STATES_AT_ONCE) {
            let states: Vec<SceneState> = slice
                .iter()
                .map(|s| {
                    while let Some(&(t, c)) = self.colour_changes.front() {
                        if t > s.t {
                            break;
                        }
                        self.colours = c;
                        self.colour_changes.pop_front();
                    }
                    SceneState::in_colours(&self.meshes, s, self.colours, true)
                })
                .collect();
            for (k, c) in parts.iter_mut().enumerate() {
                for (s, st) in slice.iter().zip(&states) {
                    let Some(ps) = st.parts.get(k) else { continue };
                    let prev = self.last.get(k).copied().flatten();
                    if prev.is_none_or(|(p, _)| p.transform != ps.transform) {
                        let (t, m) = split(&ps.transform);
                        c.tt.push(s.t);
                        c.tr.push(t);
                        c.tm.push(m);
                    }
                    // sRGB bytes (three powf) only when the linear colour moved; logged only
                    // when the bytes changed.
                    let rgba = match prev {
                        Some((p, logged)) if p.color == ps.color => logged,
                        _ => color(ps.color),
                    };
                    if prev.is_none_or(|(_, logged)| logged != rgba) {
                        c.ct.push(s.t);
                        c.cc.push(rgba);
                    }
                    if let Some(slot) = self.last.get_mut(k) {
                        *slot = Some((*ps, rgba));
                    }
                }
            }
            self.collect_arrows(slice, &states, &mut arrows);
        }
        self.held = parts;
        self.held_arrows = arrows;
    }

    /// Sends what is held, a chunk per part and column, and lets it go.
    pub fn send(&mut self, rec: &RecordingStream) -> Result<(), LogError> {
        let parts = std::mem::replace(&mut self.held, PartColumns::each_part());
        for (part, c) in Part::ALL.iter().zip(parts) {
            let p = path(*part);
            if !c.tt.is_empty() {
                let cols = rerun::Transform3D::update_fields()
                    .with_many_translation(c.tr)
                    .with_many_mat3x3(c.tm)
                    .columns_of_unit_batches()?;
                rec.send_columns(p.as_str(), on_timeline(c.tt), cols)?;
            }
            if !c.ct.is_empty() {
                let cols = rerun::Mesh3D::update_fields()
                    .with_many_albedo_factor(c.cc)
                    .columns_of_unit_batches()?;
                rec.send_columns(p.as_str(), on_timeline(c.ct), cols)?;
            }
        }
        std::mem::take(&mut self.held_arrows).send(rec)
    }

    /// The flow arrows, one row (of any length, empty when nothing flows) per change.
    fn collect_arrows(
        &mut self,
        samples: &[Snapshot],
        states: &[SceneState],
        a: &mut ArrowColumns,
    ) {
        for (s, st) in samples.iter().zip(states) {
            let now = arrows(st);
            if self.last_arrows.as_ref() == Some(&now) {
                continue;
            }
            a.ts.push(s.t);
            a.lengths.push(now.len());
            for (o, v, c) in &now {
                a.origins.push(*o);
                a.vectors.push(*v);
                a.colors.push(*c);
            }
            self.last_arrows = Some(now);
        }
    }
}

/// The scene states made at once while a batch is logged.
const STATES_AT_ONCE: usize = 512;

/// One part's poses and colours where they changed, held until sent.
#[derive(Default)]
struct PartColumns {
    tt: Vec<f64>,
    tr: Vec<[f32; 3]>,
    tm: Vec<rerun::components::TransformMat3x3>,
    ct: Vec<f64>,
    cc: Vec<rerun::Rgba32>,
}

impl PartColumns {
    /// Empty columns for each part, in the order of [`Part::ALL`].
    fn each_part() -> Vec<Self> {
        Part::ALL.iter().map(|_| Self::default()).collect()
    }
}

/// The flow arrows where they changed, held until sent.
#[derive(Default)]
struct ArrowColumns {
    ts: Vec<f64>,
    lengths: Vec<usize>,
    origins: Vec<[f32; 3]>,
    vectors: Vec<[f32; 3]>,
    colors: Vec<rerun::Rgba32>,
}

impl ArrowColumns {
    fn send(self, rec: &RecordingStream) -> Result<(), LogError> {
        if self.ts.is_empty() {
            return Ok(());
        }
        let radii = vec![ARROW_RADIUS; self.vectors.len()];
        let cols = rerun::Arrows3D::update_fields()
            .with_vectors(self.vectors)
            .with_origins(self.origins)
            .with_colors(self.colors)
            .with_radii(radii)
            .columns(self.lengths)?;
        rec.send_columns(FLOWS, on_timeline(self.ts), cols)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hydropos_core::model::Params;
    use hydropos_scene::Mesh;

    #[test]
    fn the_cut_keeps_the_back_half_and_shares_vertices() {
        let mut m = Mesh::default();
        m.tube_x(0.0, 0.1, 0.01, 0.02, 48);
        let (pos, nor, tris) = cut(&m);
        let kept = tris.len();
        let all = m.indices.len() / 3;
        assert!(kept > all / 3 && kept < 2 * all / 3, "{kept} of {all}");
        for t in &tris {
            let z: f32 = t.iter().map(|&i| pos[i as usize][2]).sum();
            assert!(z <= 0.0, "a triangle in front of the section plane");
        }
        assert_eq!(pos.len(), nor.len());
        assert!(tris.iter().flatten().all(|&i| (i as usize) < pos.len()));
        // Smooth surfaces share their vertices: far fewer than three per triangle.
        assert!(
            pos.len() < 2 * kept,
            "{} vertices for {kept} triangles",
            pos.len()
        );
        // The whole scene: every part keeps some triangles.
        let scene = SceneMeshes::build(&Params::paper().unwrap());
        let (v, t) = scene.parts.iter().fold((0, 0), |(v, t), pm| {
            let (p, _, tr) = cut(&pm.mesh);
            assert!(!tr.is_empty(), "{:?}", pm.part);
            (v + p.len(), t + tr.len())
        });
        eprintln!("scene cut: {v} vertices, {t} triangles");
    }
}

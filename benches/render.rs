//! Frame times of the off-screen scene (render + read-back) on whatever adapter wgpu finds
//! (lavapipe on a machine without a GPU). Run with `cargo bench --bench render`.

use criterion::{criterion_group, criterion_main, Criterion};

use hydropos::model::geometry::Target;
use hydropos::model::Params;
use hydropos::render::{Headless, RenderStyle};
use hydropos::scene::{CameraPreset, SceneMeshes, SceneState};
use hydropos::sim::{SimConfig, Simulation};

fn scene_frame(c: &mut Criterion) {
    let p = Params::paper().expect("paper parameters");
    let scene = SceneMeshes::build(&p);
    let mut gpu = match Headless::new(&scene) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("skipping the render benchmark: {e}");
            return;
        }
    };
    let snap = Simulation::at_rest(p, Target::T3, false, SimConfig::default())
        .expect("steady state")
        .snapshot();
    let state = SceneState::from_snapshot(&scene, &snap);
    let cam = scene.camera(CameraPreset::Isometric);
    let style = RenderStyle::dark();
    eprintln!("adapter: {}", gpu.adapter_info.name);
    c.bench_function("scene frame 1280x720 (render + read-back)", |b| {
        b.iter(|| {
            gpu.render(&state, &cam, [1280, 720], &style)
                .expect("render")
        })
    });
    c.bench_function("scene state from snapshot", |b| {
        b.iter(|| SceneState::from_snapshot(&scene, &snap))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = scene_frame
}
criterion_main!(benches);

//! Frame times of the off-screen scene (render + read-back) on whatever adapter wgpu finds
//! (lavapipe on a machine without a GPU). Run with `cargo bench --bench render`.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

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

/// A full UI frame (interface logic, simulation, plots and the 3D view through the paint
/// callback, rendered by kittest's wgpu renderer at 1280x800) during the paper's move.
fn ui_frame(c: &mut Criterion) {
    use egui_kittest::wgpu::{create_render_state, default_wgpu_setup, WgpuTestRenderer};
    use egui_kittest::Harness;
    use hydropos::app::{AppCore, Command, HydroUi};
    use hydropos::sim::ControlChange;

    use hydropos::app::ui::PlotRange;
    for (label, scale_index, move_frames, history_s) in [
        ("1x", 0usize, 18u64, 0.0),
        ("1/100x", 6, 1800, 0.0),
        // 100 s held at target 3 first: 10^6 samples of history, drawn whole.
        (
            "1x with 10^6 samples in the full-history view",
            0,
            18,
            100.0,
        ),
    ] {
        let rs = create_render_state(
            default_wgpu_setup(),
            eframe::egui_wgpu::RendererOptions::PREDICTABLE,
        );
        let core = AppCore::new(Params::paper().expect("paper"), Target::T3, false).expect("core");
        let mut app = HydroUi::new(core);
        if history_s > 0.0 {
            app.core.run_to(history_s);
            app.range = PlotRange::Full;
            eprintln!(
                "  {label}: {} samples of history",
                app.core.run.history.len()
            );
        }
        hydropos::render::callback::WindowScene::install(
            &rs,
            &app.core.run.scene,
            app.core.run.scene_generation,
        );
        app.gpu_ready = true;
        let mut h = Harness::builder()
            .with_size([1280.0, 800.0])
            .with_step_dt(1.0 / 60.0)
            .renderer(WgpuTestRenderer::from_render_state(rs))
            .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), app);
        let mut frame = 0u64;
        c.bench_function(
            &format!("UI frame 1280x800 during the move at {label}"),
            |b| {
                b.iter(|| {
                    if frame.is_multiple_of(move_frames) {
                        h.state_mut().core.push(Command::SetTimeScale(scale_index));
                        if history_s == 0.0 {
                            h.state_mut().core.push(Command::Reset(Target::T3));
                        }
                        h.state_mut()
                            .core
                            .push(Command::Control(ControlChange::ReverseValves));
                    }
                    frame += 1;
                    h.step();
                    h.render().expect("render")
                })
            },
        );
        eprintln!(
            "  {label}: {frame} frames, simulated time now {:.4} s",
            h.state().core.time()
        );
    }
}

/// Decimating 10^6 samples of history for a 1200-pixel-wide plot.
fn plot_decimation(c: &mut Criterion) {
    use hydropos::app::history::{History, Series};
    use hydropos::model::State;
    let mut h = History::default();
    for k in 0..1_000_000u32 {
        let t = k as f64 * 1e-4;
        h.push_si(
            t,
            &State {
                z: (t * 7.0).sin() * 0.02,
                p1: 1e7,
                ..State::default()
            },
        );
    }
    c.bench_function("decimate 10^6 samples to 1200 px (one series)", |b| {
        b.iter(|| h.decimated(Series::Z, 0.0, 100.0, 1200))
    });
    c.bench_function(
        "decimate 10^6 samples to 1200 px by scanning (one series)",
        |b| b.iter(|| h.decimated_by_scan(Series::Z, 0.0, 100.0, 1200)),
    );
    c.bench_function("decimate 10^6 samples to 1200 px (five series)", |b| {
        b.iter(|| {
            Series::ALL
                .iter()
                .map(|&s| h.decimated(s, 0.0, 100.0, 1200).len())
                .sum::<usize>()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(4));
    targets = scene_frame, ui_frame, plot_decimation
}
criterion_main!(benches);

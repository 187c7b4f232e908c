//! The window under egui_kittest with kittest's wgpu renderer and the 3D view's resources
//! installed in it, so snapshots show the cutaway drawn by the window's own paint callback.

use egui_kittest::wgpu::{create_render_state, default_wgpu_setup, WgpuTestRenderer};
use egui_kittest::Harness;

use hydropos::app::HydroUi;

/// `app` in a harness of `size` points with the 3D view drawn.
pub fn harness_3d(app: HydroUi, size: [f32; 2]) -> Harness<'static, HydroUi> {
    harness_3d_and_samples(app, size).0
}

/// [`harness_3d`], and the multisampling the window uses on this adapter.
pub fn harness_3d_and_samples(
    mut app: HydroUi,
    size: [f32; 2],
) -> (Harness<'static, HydroUi>, u32) {
    let rs = create_render_state(
        default_wgpu_setup(),
        eframe::egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let samples = hydropos::render::window_samples(&rs.adapter.get_info());
    hydropos::render::callback::WindowScene::install(
        &rs,
        &app.core.run.scene,
        app.core.run.scene_generation,
    );
    app.gpu_ready = true;
    let h = Harness::builder()
        .with_size(size)
        .with_step_dt(1.0 / 60.0)
        .renderer(WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, app: &mut HydroUi| app.ui(ui), app);
    (h, samples)
}

/// Where `pane` lies in the window (points); the pane must be shown.
pub fn pane_rect(
    h: &Harness<'static, HydroUi>,
    pane: hydropos::app::ui::Pane,
) -> eframe::egui::Rect {
    h.state()
        .pane_rects()
        .into_iter()
        .find(|(p, _)| *p == pane)
        .map(|(_, r)| r)
        .expect("the pane is shown")
}

/// The window's core with the shipped scenario `file` played to its end, paused there.
pub fn core_played(file: &str) -> hydropos::app::AppCore {
    let mut core = hydropos::app::AppCore::new(
        hydropos::model::Params::paper().expect("the shipped parameter set loads"),
        hydropos::model::geometry::Target::T3,
        false,
    )
    .expect("the window's core at rest");
    let sc = hydropos::scenario::builtin(file).expect("a shipped scenario");
    core.play_scenario(&sc).expect("the scenario starts");
    core.run_to(sc.duration);
    core.playback.playing = false;
    core
}

//! The scene inside egui: an egui-wgpu paint callback whose `prepare` renders the scene with
//! the same [`SceneRenderer`] as the headless path into its own target, and whose `paint`
//! draws that picture into the egui pass (as it is stored, sRGB bytes, on a non-sRGB surface).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

use eframe::egui_wgpu::{self, wgpu};

use super::{window_samples, RenderStyle, SceneRenderer, Target};
use hydropos_scene::{Camera, SceneMeshes, SceneState};

/// Whether the 3D pass is timed (`--frame-stats`): it is then submitted on its own and
/// waited for, so its time is the rasteriser's, not only the recording of its commands.
static TIMING: AtomicBool = AtomicBool::new(false);
/// The last frame's 3D pass [ns of CPU]: every thread's, and the UI thread's share (0: the
/// picture was reused).
static LAST_PASS_NS: AtomicU64 = AtomicU64::new(0);
static LAST_PASS_THREAD_NS: AtomicU64 = AtomicU64::new(0);

/// Turns the timing of the 3D pass on or off (see [`last_pass_cpu`]).
pub fn set_timing(on: bool) {
    TIMING.store(on, Ordering::Relaxed);
}

/// The CPU time of the last 3D pass, submitted and waited for (with [`set_timing`] on; 0
/// when the target's picture was reused), and resets it for the next frame.
pub fn last_pass_cpu() -> crate::cpu_time::PassCpu {
    crate::cpu_time::PassCpu {
        process: LAST_PASS_NS.swap(0, Ordering::Relaxed) as f64 * 1e-9,
        thread: LAST_PASS_THREAD_NS.swap(0, Ordering::Relaxed) as f64 * 1e-9,
    }
}

/// GPU resources of the window's 3D view, kept in egui-wgpu's callback resources.
pub struct WindowScene {
    renderer: SceneRenderer,
    target: Option<Target>,
    blit: crate::blit::Blit,
    /// The surface encodes to sRGB itself: the blit samples the picture decoded to linear
    /// ([`Target::resolved_view`]); else as its stored sRGB bytes ([`Target::encoded_view`]).
    surface_srgb: bool,
    blit_bg: Option<wgpu::BindGroup>,
    generation: u64,
    /// Whether a software rasteriser draws (the view is then drawn smaller while moving).
    software: bool,
    /// What the target shows now; an unchanged frame is not drawn again.
    drawn: Option<(SceneState, Camera, RenderStyle, u64)>,
}

impl WindowScene {
    /// Creates the resources and stores them in the render state's callback resources.
    pub fn install(rs: &egui_wgpu::RenderState, scene: &SceneMeshes, generation: u64) {
        let device = &rs.device;
        let me = Self {
            renderer: SceneRenderer::new(device, scene, window_samples(&rs.adapter.get_info())),
            target: None,
            blit: crate::blit::Blit::new(device, rs.target_format),
            surface_srgb: rs.target_format.is_srgb(),
            blit_bg: None,
            generation,
            software: rs.adapter.get_info().device_type == wgpu::DeviceType::Cpu,
            drawn: None,
        };
        rs.renderer.write().callback_resources.insert(me);
    }
}

/// One frame's 3D view: what to draw and at which size.
pub struct SceneCallback {
    pub state: SceneState,
    pub camera: Camera,
    pub style: RenderStyle,
    pub size_px: [u32; 2],
    /// The scene to upload if its generation differs from the one on the GPU.
    pub scene: Arc<SceneMeshes>,
    pub generation: u64,
    /// The picture changes from frame to frame (playing or replaying): on a software
    /// rasteriser it is then drawn at [`moving_scale`] of the view's size and scaled up.
    pub moving: bool,
}

/// The share of each side of the view that the 3D pass draws while the picture moves on a
/// software rasteriser: `HYDROPOS_3D_SCALE` (0.25 to 1), else 1 (every pixel). Measured on
/// llvmpipe the 3D pass is 7 % of a frame's CPU or less (docs/speed-notebook.md), so drawing it smaller
/// gains little by default; on a slow machine with a big view 0.5 draws a quarter of the
/// pixels while playing (paused, the view is always drawn whole).
pub fn moving_scale() -> f32 {
    static SCALE: std::sync::OnceLock<f32> = std::sync::OnceLock::new();
    *SCALE.get_or_init(|| {
        std::env::var("HYDROPOS_3D_SCALE")
            .ok()
            .and_then(|v| v.trim().parse::<f32>().ok())
            .filter(|v| v.is_finite())
            .map_or(1.0, |v| v.clamp(0.25, 1.0))
    })
}

impl egui_wgpu::CallbackTrait for SceneCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(ws) = resources.get_mut::<WindowScene>() else {
            return Vec::new();
        };
        if ws.generation != self.generation {
            ws.renderer.set_scene(device, &self.scene);
            ws.generation = self.generation;
        }
        let scale = if ws.software && self.moving {
            moving_scale()
        } else {
            1.0
        };
        let size = self
            .size_px
            .map(|v| ((v as f32 * scale).round() as u32).max(1));
        if ws.target.as_ref().map(|t| t.size) != Some(size) {
            let t = ws.renderer.new_target(device, size);
            let view = if ws.surface_srgb {
                &t.resolved_view
            } else {
                &t.encoded_view
            };
            ws.blit_bg = Some(ws.blit.bind(device, view));
            ws.target = Some(t);
            ws.drawn = None;
        }
        let key = (self.state.clone(), self.camera, self.style, self.generation);
        if ws.drawn.as_ref() == Some(&key) {
            // paused and untouched: the target still holds this picture
            return Vec::new();
        }
        let Some(t) = ws.target.as_ref() else {
            return Vec::new();
        };
        if TIMING.load(Ordering::Relaxed) {
            use crate::cpu_time::{process_cpu, thread_cpu};
            let (p0, t0) = (process_cpu(), thread_cpu());
            let mut own = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("3D pass (timed)"),
            });
            let (camera, state, style) = (&self.camera, &self.state, &self.style);
            ws.renderer
                .render(device, queue, &mut own, t, camera, state, style);
            queue.submit([own.finish()]);
            // a failed wait leaves the time as far as it went: only a statistic
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
            let ns = |s: f64| (s.max(0.0) * 1e9) as u64;
            LAST_PASS_NS.store(ns(process_cpu() - p0), Ordering::Relaxed);
            LAST_PASS_THREAD_NS.store(ns(thread_cpu() - t0), Ordering::Relaxed);
        } else {
            let (camera, state, style) = (&self.camera, &self.state, &self.style);
            ws.renderer
                .render(device, queue, encoder, t, camera, state, style);
        }
        ws.drawn = Some(key);
        Vec::new()
    }

    fn paint(
        &self,
        _info: eframe::egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(ws) = resources.get::<WindowScene>() else {
            return;
        };
        let Some(bg) = ws.blit_bg.as_ref() else {
            return;
        };
        ws.blit.draw(render_pass, bg);
    }
}

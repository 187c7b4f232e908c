//! Off-screen rendering with no window and no display: a wgpu device of its own, the scene
//! drawn into a [`Target`] and copied back to an RGBA image.

use image::RgbaImage;

use super::{RenderStyle, SceneRenderer, Target};
use hydropos_scene::{Camera, SceneMeshes, SceneState};

/// Why the scene could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no usable GPU adapter (wgpu found none for Vulkan, GL or Metal: {0}). \
         Without a GPU, install software rendering: on Debian/Ubuntu \
         `apt-get install mesa-vulkan-drivers libvulkan1` (Vulkan on lavapipe) or \
         `libegl1 libgl1-mesa-dri` (GL on llvmpipe); WGPU_BACKEND=vulkan|gl picks a backend"
    )]
    NoAdapter(String),
    #[error("the GPU adapter `{adapter}` refused to create a device: {message}")]
    Device { adapter: String, message: String },
    #[error("reading the rendered picture back from the GPU failed: {0}")]
    Readback(String),
    #[error("the picture size {0}x{1} is not allowed: each side must be 1 to 8192 pixels")]
    Size(u32, u32),
}

/// A headless renderer: its own device, queue and scene renderer.
pub struct Headless {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter_info: wgpu::AdapterInfo,
    renderer: SceneRenderer,
    target: Option<Target>,
}

impl Headless {
    /// Opens a device (any backend wgpu finds; WGPU_BACKEND narrows it) and uploads the scene;
    /// pictures are drawn with [`super::SAMPLES`]-fold multisampling.
    pub fn new(scene: &SceneMeshes) -> Result<Self, RenderError> {
        Self::with_samples(scene, super::SAMPLES)
    }

    /// The same with `samples`-fold multisampling (1: none, as the window on a software
    /// rasteriser; 4).
    pub fn with_samples(scene: &SceneMeshes, samples: u32) -> Result<Self, RenderError> {
        Self::open(scene, |_| samples)
    }

    /// For a sequence of pictures (a clip, frames): multisampling as the window has it
    /// ([`super::window_samples`]: 4× on a GPU, none on a software rasteriser, where 4×
    /// triples a frame's cost).
    pub fn for_sequence(scene: &SceneMeshes) -> Result<Self, RenderError> {
        Self::open(scene, super::window_samples)
    }

    /// How many samples the pictures get.
    pub fn samples(&self) -> u32 {
        self.renderer.samples()
    }

    fn open(
        scene: &SceneMeshes,
        samples: impl FnOnce(&wgpu::AdapterInfo) -> u32,
    ) -> Result<Self, RenderError> {
        let (instance, adapter) = without_wayland_probe_noise(|| {
            let instance = wgpu::Instance::new(
                wgpu::InstanceDescriptor::new_without_display_handle_from_env(),
            );
            let adapter =
                pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::default(),
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    apply_limit_buckets: false,
                }));
            (instance, adapter)
        });
        let adapter = adapter.map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        drop(instance);
        let adapter_info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("hydropos headless"),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device {
            adapter: adapter_info.name.clone(),
            message: e.to_string(),
        })?;
        let renderer = SceneRenderer::new(&device, scene, samples(&adapter_info));
        Ok(Self {
            device,
            queue,
            adapter_info,
            renderer,
            target: None,
        })
    }

    /// Uploads the meshes of a rebuilt scene (after a parameter change).
    pub fn set_scene(&mut self, scene: &SceneMeshes) {
        self.renderer.set_scene(&self.device, scene);
    }

    /// Renders one picture of `size` = [width, height] pixels.
    pub fn render(
        &mut self,
        state: &SceneState,
        camera: &Camera,
        size: [u32; 2],
        style: &RenderStyle,
    ) -> Result<RgbaImage, RenderError> {
        let [w, h] = size;
        if !(1..=8192).contains(&w) || !(1..=8192).contains(&h) {
            return Err(RenderError::Size(w, h));
        }
        if self.target.as_ref().map(|t| t.size) != Some(size) {
            self.target = Some(self.renderer.new_target(&self.device, size));
        }
        let Some(target) = self.target.as_ref() else {
            return Err(RenderError::Readback("no target".into()));
        };
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("headless"),
            });
        self.renderer.render(
            &self.device,
            &self.queue,
            &mut encoder,
            target,
            camera,
            state,
            style,
        );
        let row = 4 * w;
        let padded =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded as u64 * h as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &target.resolved,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([encoder.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let data = buffer
            .get_mapped_range(..)
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut pixels = Vec::with_capacity((row * h) as usize);
        for y in 0..h as usize {
            let start = y * padded as usize;
            pixels.extend_from_slice(&data[start..start + row as usize]);
        }
        drop(data);
        buffer.unmap();
        RgbaImage::from_raw(w, h, pixels)
            .ok_or_else(|| RenderError::Readback("wrong number of bytes".into()))
    }
}

/// Runs `f` (the adapter's search) with the process's stderr silenced when there is no
/// `XDG_RUNTIME_DIR`: wgpu's EGL backend probes for a Wayland display through libwayland,
/// which then prints "error: XDG_RUNTIME_DIR is invalid or not set in the environment." twice
/// on every headless render (CI, ssh, containers), though nothing is wrong. Whatever really
/// fails comes back through wgpu's results, which are reported as errors.
#[cfg(unix)]
fn without_wayland_probe_noise<R>(f: impl FnOnce() -> R) -> R {
    /// Puts stderr back when dropped (also if `f` panics, so its message is seen).
    struct Restore(i32);
    impl Drop for Restore {
        fn drop(&mut self) {
            // SAFETY: `self.0` is the duplicate of fd 2 made below, closed once here.
            unsafe {
                libc::dup2(self.0, 2);
                libc::close(self.0);
            }
        }
    }
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return f();
    }
    // SAFETY: descriptor calls on fd 2, its duplicate and a fresh /dev/null.
    let _restore = unsafe {
        let saved = libc::dup(2);
        if saved < 0 {
            return f();
        }
        let null = libc::open(c"/dev/null".as_ptr(), libc::O_WRONLY);
        if null >= 0 {
            libc::dup2(null, 2);
            libc::close(null);
        }
        Restore(saved)
    };
    f()
}

#[cfg(not(unix))]
fn without_wayland_probe_noise<R>(f: impl FnOnce() -> R) -> R {
    f()
}

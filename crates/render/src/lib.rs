//! The wgpu renderer of the cutaway. One [`SceneRenderer`] draws into an off-screen target
//! (multisampled, depth-tested, sRGB); the headless path reads that target back to an image,
//! the window shows the same target inside egui through a paint callback ([`callback`]).

pub mod blit;
pub mod callback;
pub mod cpu_time;
pub mod gif_palette;
mod headless;
pub mod overlay;
pub mod video;

use std::num::NonZeroU64;

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

pub use headless::{Headless, RenderError};

use hydropos_scene::{Camera, GhostShape, Part, SceneMeshes, SceneState};

/// Colour format of the scene target (read back as sRGB; the window's blit samples it
/// decoded on an sRGB surface, else as its bytes through a plain Rgba8Unorm view).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// [`COLOR_FORMAT`] without the sRGB decoding: a view of the picture as its stored bytes.
const ENCODED_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth format of the scene target.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Multisampling of the scene on a GPU, and of every off-screen picture.
pub const SAMPLES: u32 = 4;

/// What draws the window's 3D view, for its status line: e.g. "3D: llvmpipe (LLVM 15.0.6,
/// 256 bits), software rasteriser, no multisampling".
pub fn describe_adapter(adapter: &wgpu::AdapterInfo) -> String {
    let samples = window_samples(adapter);
    let kind = if adapter.device_type == wgpu::DeviceType::Cpu {
        "software rasteriser, "
    } else {
        ""
    };
    let msaa = if samples > 1 {
        format!("{samples}× multisampling")
    } else {
        "no multisampling".to_string()
    };
    format!("3D: {}, {kind}{msaa}", adapter.name)
}

/// Multisampling of the window's 3D view on `adapter`: [`SAMPLES`] on a GPU, none on a
/// software rasteriser (lavapipe/llvmpipe), where 4× multisampling triples the view's cost
/// (131 ms against 41 ms for 1280×720 here) and the frame rate matters more than smooth edges.
/// Clips and frame sequences follow the same rule (`render --video` of the paper's move at
/// 1280×720 with the overlay: 9.3 frames/s with 4×, 26.5 without, `cargo bench --bench
/// clip`; the section view is mostly straight edges, so the pictures differ little).
pub fn window_samples(adapter: &wgpu::AdapterInfo) -> u32 {
    if adapter.device_type == wgpu::DeviceType::Cpu {
        1
    } else {
        SAMPLES
    }
}
/// Stride of the per-draw uniforms (the usual minimum uniform offset alignment).
const DRAW_STRIDE: u64 = 256;

/// How the picture looks apart from the scene itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderStyle {
    /// Background, linear RGB.
    pub background: [f32; 3],
    /// Cut away everything in front of the section plane.
    pub section: bool,
}

impl RenderStyle {
    pub fn dark() -> Self {
        Self {
            background: hydropos_palette::scene::BACKGROUND_DARK_LINEAR,
            section: true,
        }
    }
    pub fn light() -> Self {
        Self {
            background: hydropos_palette::scene::BACKGROUND_LIGHT_LINEAR,
            section: true,
        }
    }
}

impl Default for RenderStyle {
    fn default() -> Self {
        Self::dark()
    }
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Vertex {
    pos: [f32; 3],
    normal: [f32; 3],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    light_dir: [f32; 4],
    eye: [f32; 4],
    flags: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct DrawUniform {
    model: [[f32; 4]; 4],
    color: [f32; 4],
    extra: [f32; 4],
    _pad: [f32; 40],
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

fn upload(device: &wgpu::Device, name: &str, m: &hydropos_scene::Mesh) -> GpuMesh {
    let verts: Vec<Vertex> = m
        .positions
        .iter()
        .zip(&m.normals)
        .map(|(&pos, &normal)| Vertex { pos, normal })
        .collect();
    // wgpu refuses empty buffers; a degenerate mesh draws nothing
    let verts = if verts.is_empty() {
        vec![Vertex::zeroed(); 1]
    } else {
        verts
    };
    let idx = if m.indices.is_empty() {
        vec![0u32; 3]
    } else {
        m.indices.clone()
    };
    GpuMesh {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(name),
            contents: bytemuck::cast_slice(&verts),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(name),
            contents: bytemuck::cast_slice(&idx),
            usage: wgpu::BufferUsages::INDEX,
        }),
        count: m.indices.len() as u32,
    }
}

/// The colour (multisampled + resolved) and depth textures the scene is drawn into; made by
/// [`SceneRenderer::new_target`], so that its sample count is the pipeline's.
pub struct Target {
    pub size: [u32; 2],
    /// The multisampled colour, when there is multisampling.
    msaa: Option<wgpu::TextureView>,
    /// The resolved picture: sampled by the window's blit and copied out by the headless path.
    pub resolved: wgpu::Texture,
    pub resolved_view: wgpu::TextureView,
    /// The same picture read as its stored bytes (sRGB-encoded, not decoded): the window's
    /// blit copies them to a non-sRGB surface as they are, with no decode and encode per
    /// pixel (on a software rasteriser that pair was 6 ms of a frame's CPU at 1280×800).
    pub encoded_view: wgpu::TextureView,
    depth: wgpu::TextureView,
}

impl Target {
    fn new(device: &wgpu::Device, size: [u32; 2], samples: u32) -> Self {
        let size = [size[0].max(1), size[1].max(1)];
        let extent = wgpu::Extent3d {
            width: size[0],
            height: size[1],
            depth_or_array_layers: 1,
        };
        let tex = |label: &str, format, samples, usage, view_formats: &[wgpu::TextureFormat]| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats,
            })
        };
        let msaa = (samples > 1).then(|| {
            tex(
                "scene msaa",
                COLOR_FORMAT,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
                &[],
            )
        });
        let resolved = tex(
            "scene resolved",
            COLOR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
            &[ENCODED_FORMAT],
        );
        let depth = tex(
            "scene depth",
            DEPTH_FORMAT,
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
            &[],
        );
        Self {
            size,
            msaa: msaa.map(|t| t.create_view(&Default::default())),
            resolved_view: resolved.create_view(&Default::default()),
            encoded_view: resolved.create_view(&wgpu::TextureViewDescriptor {
                format: Some(ENCODED_FORMAT),
                ..Default::default()
            }),
            resolved,
            depth: depth.create_view(&Default::default()),
        }
    }
}

/// Pipeline and GPU meshes of the cutaway.
pub struct SceneRenderer {
    pipeline: wgpu::RenderPipeline,
    ghost_pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    globals_bg: wgpu::BindGroup,
    draw_bgl: wgpu::BindGroupLayout,
    draws: wgpu::Buffer,
    draws_bg: wgpu::BindGroup,
    draw_capacity: u64,
    parts: Vec<GpuMesh>,
    arrow: GpuMesh,
    /// The ghosts' meshes, by [`GhostShape`]: the piston's land, the spool.
    ghost_meshes: [GpuMesh; 2],
    staging: Vec<DrawUniform>,
    samples: u32,
}

impl SceneRenderer {
    /// The pipeline for `samples`-fold multisampling ([`SAMPLES`], or [`window_samples`]).
    pub fn new(device: &wgpu::Device, scene: &SceneMeshes, samples: u32) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../../shaders/scene.wgsl").into()),
        });
        let uniform_entry = |dynamic: bool, size: u64| wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: dynamic,
                min_binding_size: NonZeroU64::new(size),
            },
            count: None,
        };
        let globals_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene globals"),
            entries: &[uniform_entry(false, std::mem::size_of::<Globals>() as u64)],
        });
        let draw_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene draw"),
            entries: &[uniform_entry(true, 96)],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&globals_bgl), Some(&draw_bgl)],
            immediate_size: 0,
        });
        // The opaque scene (depth written), and the translucent pass drawn after it: the
        // ghosts of pinned runs, alpha-blended, depth-tested against the scene but not
        // writing depth (so ghosts never hide each other), their back faces culled (each
        // ghost blends once where the camera sees it).
        let make = |label: &str, translucent: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: translucent.then_some(wgpu::Face::Back),
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(!translucent),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOR_FORMAT,
                        blend: translucent.then_some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let pipeline = make("scene", false);
        let ghost_pipeline = make("scene ghosts", true);
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene globals"),
            layout: &globals_bgl,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let (draws, draws_bg) = Self::draw_buffer(device, &draw_bgl, 64);
        let mut r = Self {
            pipeline,
            ghost_pipeline,
            globals,
            globals_bg,
            draw_bgl,
            draws,
            draws_bg,
            draw_capacity: 64,
            parts: Vec::new(),
            arrow: upload(device, "arrow", &scene.arrow),
            ghost_meshes: Self::ghost_meshes(device, scene),
            staging: Vec::new(),
            samples,
        };
        r.set_scene(device, scene);
        r
    }

    fn draw_buffer(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        capacity: u64,
    ) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene draws"),
            size: capacity * DRAW_STRIDE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene draws"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &buf,
                    offset: 0,
                    size: NonZeroU64::new(96),
                }),
            }],
        });
        (buf, bg)
    }

    /// The pipeline's multisampling.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// A target of `size` pixels for this pipeline.
    pub fn new_target(&self, device: &wgpu::Device, size: [u32; 2]) -> Target {
        Target::new(device, size, self.samples)
    }

    /// Uploads the meshes of a (re)built scene.
    pub fn set_scene(&mut self, device: &wgpu::Device, scene: &SceneMeshes) {
        self.parts = scene
            .parts
            .iter()
            .map(|pm| upload(device, pm.part.name(), &pm.mesh))
            .collect();
        self.ghost_meshes = Self::ghost_meshes(device, scene);
    }

    fn ghost_meshes(device: &wgpu::Device, scene: &SceneMeshes) -> [GpuMesh; 2] {
        [GhostShape::Piston, GhostShape::Spool]
            .map(|g| upload(device, "ghost", scene.ghost_mesh(g)))
    }

    /// Draws the scene into `target`, recording into `encoder`.
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &Target,
        camera: &Camera,
        state: &SceneState,
        style: &RenderStyle,
    ) {
        let aspect = target.size[0] as f64 / target.size[1] as f64;
        let eye = camera.eye();
        // light from above, front and left of the camera
        let light = hydropos_scene::mesh::norm([
            eye[0] - camera.target[0] - 0.4 * camera.distance,
            eye[1] - camera.target[1] + 0.8 * camera.distance,
            eye[2] - camera.target[2] + 0.3 * camera.distance,
        ]);
        let g = Globals {
            view_proj: camera.view_proj(aspect),
            light_dir: [light[0] as f32, light[1] as f32, light[2] as f32, 0.0],
            eye: [eye[0] as f32, eye[1] as f32, eye[2] as f32, 1.0],
            flags: [f32::from(u8::from(style.section)), 0.0, 0.0, 0.0],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));

        self.staging.clear();
        let mut items: Vec<(usize, bool)> = Vec::new();
        for (k, ps) in state.parts.iter().enumerate() {
            if !ps.visible || k >= self.parts.len() {
                continue;
            }
            let oil = Part::ALL.get(k).is_some_and(|p| p.is_oil());
            self.staging.push(DrawUniform {
                model: ps.transform,
                color: ps.color,
                extra: [
                    if oil { 0.9 } else { 0.6 },
                    if oil { 0.0 } else { 1.0 },
                    0.0,
                    0.0,
                ],
                _pad: [0.0; 40],
            });
            items.push((k, false));
        }
        for a in &state.arrows {
            self.staging.push(DrawUniform {
                model: a.transform,
                color: a.color,
                extra: [0.8, 0.0, 0.0, 0.0],
                _pad: [0.0; 40],
            });
            items.push((0, true));
        }
        let opaque = items.len();
        for gh in &state.ghosts {
            self.staging.push(DrawUniform {
                model: gh.transform,
                color: gh.color,
                // z: a ghost (translucent, not cut by the section plane), w: its half length
                extra: [0.0, 0.0, 1.0, gh.half_length],
                _pad: [0.0; 40],
            });
            items.push((gh.shape as usize, false));
        }
        let n = self.staging.len() as u64;
        if n > self.draw_capacity {
            let cap = n.next_power_of_two();
            let (b, bg) = Self::draw_buffer(device, &self.draw_bgl, cap);
            self.draws = b;
            self.draws_bg = bg;
            self.draw_capacity = cap;
        }
        if n > 0 {
            queue.write_buffer(&self.draws, 0, bytemuck::cast_slice(&self.staging));
        }

        let bgc = style.background;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target.msaa.as_ref().unwrap_or(&target.resolved_view),
                depth_slice: None,
                resolve_target: target.msaa.as_ref().map(|_| &target.resolved_view),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: bgc[0] as f64,
                        g: bgc[1] as f64,
                        b: bgc[2] as f64,
                        a: 1.0,
                    }),
                    store: if target.msaa.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.globals_bg, &[]);
        for (i, &(k, is_arrow)) in items.iter().enumerate() {
            if i == opaque {
                pass.set_pipeline(&self.ghost_pipeline);
            }
            let mesh = if i >= opaque {
                &self.ghost_meshes[k]
            } else if is_arrow {
                &self.arrow
            } else {
                &self.parts[k]
            };
            if mesh.count == 0 {
                continue;
            }
            pass.set_bind_group(1, &self.draws_bg, &[(i as u64 * DRAW_STRIDE) as u32]);
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.count, 0, 0..1);
        }
    }
}

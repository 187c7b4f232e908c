// Shows a picture inside the egui pass (one full-viewport triangle): the rendered scene, and
// the window's retained Modes panel (hydropos-app's retained.rs, drawn in the surface's format).
// The scene is stored sRGB-encoded. On a non-sRGB surface (eframe's Bgra8Unorm) it is bound
// through a plain Rgba8Unorm view, so its bytes are copied as they are; on an sRGB surface
// through its sRGB view, decoded here and encoded again by the surface. Either way the window
// shows what the PNGs hold, and no pixel pays for a decode and an encode in this shader.

@group(0) @binding(0) var tex: texture_2d<f32>;
@group(0) @binding(1) var samp: sampler;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VsOut {
    var out: VsOut;
    let x = f32((i << 1u) & 2u);
    let y = f32(i & 2u);
    out.clip = vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
    out.uv = vec2<f32>(x, y);
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return vec4<f32>(textureSample(tex, samp, in.uv).rgb, 1.0);
}

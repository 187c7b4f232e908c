// The cutaway scene: lit opaque parts, cut open by the section plane z = 0.
// Everything in front of the plane (world z > 0) is discarded; where the cut opens a solid, the
// viewer sees its back faces, which are drawn flat as the section face (hatched for metal).

struct Globals {
    view_proj: mat4x4<f32>,
    // xyz: direction towards the light (world)
    light_dir: vec4<f32>,
    // xyz: camera position (world)
    eye: vec4<f32>,
    // x: 1 to cut at the section plane
    flags: vec4<f32>,
};

struct Draw {
    model: mat4x4<f32>,
    // linear RGB + alpha
    color: vec4<f32>,
    // x: brightness of the section face, y: 1 to hatch the section face,
    // z: 1 for a ghost (a pinned run's part: translucent, whole, drawn after the scene),
    // w: the ghost's half length along x (its ends are outlined)
    extra: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;
@group(1) @binding(0) var<uniform> d: Draw;

struct VsIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_main(v: VsIn) -> VsOut {
    var out: VsOut;
    let w = d.model * vec4<f32>(v.pos, 1.0);
    out.clip = g.view_proj * w;
    out.world = w.xyz;
    out.normal = (d.model * vec4<f32>(v.normal, 0.0)).xyz;
    return out;
}

@fragment
fn fs_main(in: VsOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let ghost = d.extra.z > 0.5;
    if (g.flags.x > 0.5 && in.world.z > 0.0 && !ghost) {
        discard;
    }
    var c = d.color.rgb;
    if (ghost) {
        // a whole translucent solid in front of the cut (only its front faces are drawn):
        // lit, and more opaque towards its outline so its edges read over any colour
        let n = normalize(in.normal);
        let l = normalize(g.light_dir.xyz);
        let v = normalize(g.eye.xyz - in.world);
        let facing = abs(dot(n, v));
        let lit = c * (0.55 + 0.30 * max(dot(n, l), 0.0) + 0.25 * facing);
        var a = clamp(d.color.a + 0.45 * (1.0 - facing), 0.0, 0.92);
        // the ends: an opaque band, 12 % of the half length, at either end along x
        let local_x = abs(in.world.x - d.model[3].x);
        if (local_x > d.extra.w * 0.88) {
            a = 0.95;
        }
        return vec4<f32>(lit, a);
    }
    if (!front) {
        // section face: flat, optionally hatched at 45 degrees every 2.5 mm
        var k = d.extra.x;
        if (d.extra.y > 0.5) {
            // where the view ray crosses the section plane, so the hatch lies in the plane
            let ray = in.world - g.eye.xyz;
            let t = select(1.0, -g.eye.z / ray.z, abs(ray.z) > 1e-9);
            let q = g.eye.xyz + ray * t;
            let s = fract((q.x + q.y) * 400.0);
            if (s < 0.18) {
                k = k * 0.55;
            }
        }
        return vec4<f32>(c * k, 1.0);
    }
    let n = normalize(in.normal);
    let l = normalize(g.light_dir.xyz);
    let v = normalize(g.eye.xyz - in.world);
    let diff = max(dot(n, l), 0.0);
    let fill = max(dot(n, v), 0.0);
    let h = normalize(l + v);
    let spec = pow(max(dot(n, h), 0.0), 40.0) * 0.22;
    let col = c * (0.18 + 0.55 * diff + 0.30 * fill) + vec3<f32>(spec);
    return vec4<f32>(col, 1.0);
}

// Field evaluation pass (fragment path): one fragment per field-texture texel evaluates the
// freestream + sink + every element, and stores (u, v, cos phi, sin phi) with
// phi = 2 pi psi / spacing: the phase survives the sink's branch cut (spacing divides its
// strength) and interpolates smoothly, so the composite pass can draw isolines from it.
// Prepended: flow.wgsl.

struct FieldUniforms {
    // world = clip.xy * world_from_clip.xy + world_from_clip.zw
    world_from_clip: vec4<f32>,
    // (U, V, psi spacing, element count)
    freestream: vec4<f32>,
    // (x, y, strength absorbed, 1 if present)
    sink: vec4<f32>,
    // (element texture width in texels, unused x3)
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: FieldUniforms;
@group(0) @binding(1) var elements: texture_2d<f32>;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VsOut {
    // One triangle covering the viewport.
    let x = f32((index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(index & 2u) * 2.0 - 1.0;
    var out: VsOut;
    out.position = vec4<f32>(x, y, 0.0, 1.0);
    out.world = vec2<f32>(x, y) * u.world_from_clip.xy + u.world_from_clip.zw;
    return out;
}

fn eval_flow(p: vec2<f32>) -> vec3<f32> {
    var acc = vec3<f32>(u.freestream.xy, u.freestream.x * p.y - u.freestream.y * p.x);
    if (u.sink.w > 0.5) {
        acc += point_source(p, u.sink.xy, -u.sink.z);
    }
    let count = i32(u.freestream.w);
    let width = i32(u.params.x);
    // Panels of one body are stored in order; one that starts where the last ended continues
    // the angle branch of its stream function (see flow.wgsl).
    var branch = -1000.0;
    var prev_end = vec2<f32>(1e30, 1e30);
    for (var i = 0; i < count; i++) {
        let texel = 2 * i;
        let t0 = textureLoad(elements, vec2<i32>(texel % width, texel / width), 0);
        let t1 = textureLoad(elements, vec2<i32>((texel + 1) % width, (texel + 1) / width), 0);
        if (t1.z == KIND_PANEL) {
            if (any(t0.xy != prev_end)) {
                branch = -1000.0;
            }
            let r = panel_element(p, t0.xy, t0.zw, t1.x, t1.y, branch);
            acc += r.xyz;
            branch = r.w;
            prev_end = t0.zw;
        } else if (t1.z == KIND_POINT_VORTEX) {
            acc += point_vortex(p, t0.xy, t1.y);
        } else {
            acc += point_source(p, t0.xy, t1.x);
        }
    }
    return acc;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let f = eval_flow(in.world);
    let phase = TAU * fract(f.z / u.freestream.z);
    return vec4<f32>(f.xy, cos(phase), sin(phase));
}

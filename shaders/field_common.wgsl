// Field evaluation shared by the fragment path (field_eval.wgsl) and the compute path
// (field_compute.wgsl): the freestream + sink + every element at a world point, stored as
// (u, v, cos phi, sin phi) with phi = 2 pi psi / spacing. The phase survives the sink's branch
// cut (the spacing divides its strength) and interpolates smoothly, so the composite pass can
// draw isolines from it. Prepended: flow.wgsl.

struct FieldUniforms {
    // world = clip.xy * world_from_clip.xy + world_from_clip.zw
    world_from_clip: vec4<f32>,
    // (U, V, psi spacing, element count)
    freestream: vec4<f32>,
    // (x, y, strength absorbed, 1 if present)
    sink: vec4<f32>,
    // (element texture width in texels, field width, field height, parts hidden: bit 1
    // freestream, 2 sink, 4 panels; 0 draws the sum)
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: FieldUniforms;
@group(0) @binding(1) var elements: texture_2d<f32>;

// Stream function of a point source of strength q at c, used to cancel a body's cut.
fn cancel_cut(p: vec2<f32>, c: vec2<f32>, q: f32) -> f32 {
    if (q == 0.0) {
        return 0.0;
    }
    let d = p - c;
    return q / TAU * atan2(d.y, d.x);
}

fn eval_flow(p: vec2<f32>) -> vec3<f32> {
    // The superposition view leaves parts out (eqs. 4-8 one at a time); the sum hides none.
    let hidden = u32(u.params.w);
    var acc = vec3<f32>(0.0, 0.0, 0.0);
    if ((hidden & 1u) == 0u) {
        acc = vec3<f32>(u.freestream.xy, u.freestream.x * p.y - u.freestream.y * p.x);
    }
    if (u.sink.w > 0.5 && (hidden & 2u) == 0u) {
        acc += point_source(p, u.sink.xy, -u.sink.z);
    }
    let count = select(i32(u.freestream.w), 0, (hidden & 4u) != 0u);
    let width = i32(u.params.x);
    // Panels of one body are stored in order; one that starts where the last ended continues
    // the angle branch of its stream function (see flow.wgsl).
    var branch = -1000.0;
    var prev_end = vec2<f32>(1e30, 1e30);
    // First vertex and net source of the body being summed: its stream-function cut is
    // cancelled when the body ends (see Flow::eval).
    var first = vec2<f32>(0.0, 0.0);
    var net_source = 0.0;
    for (var i = 0; i < count; i++) {
        let texel = 2 * i;
        let t0 = textureLoad(elements, vec2<i32>(texel % width, texel / width), 0);
        let t1 = textureLoad(elements, vec2<i32>((texel + 1) % width, (texel + 1) / width), 0);
        let continues = t1.z == KIND_PANEL && all(t0.xy == prev_end);
        if (!continues) {
            acc.z -= cancel_cut(p, first, net_source);
            net_source = 0.0;
            branch = -1000.0;
            first = t0.xy;
        }
        if (t1.z == KIND_PANEL) {
            let r = panel_element(p, t0.xy, t0.zw, t1.x, t1.y, branch);
            acc += r.xyz;
            branch = r.w;
            prev_end = t0.zw;
            net_source += t1.x * distance(t0.xy, t0.zw);
        } else {
            prev_end = vec2<f32>(1e30, 1e30);
            if (t1.z == KIND_LINEAR_VORTEX) {
                acc += linear_vortex_element(p, t0.xy, t0.zw, t1.x, t1.y);
            } else if (t1.z == KIND_POINT_VORTEX) {
                acc += point_vortex(p, t0.xy, t1.y);
            } else if (t1.z == KIND_FLUX_SOURCE) {
                acc += vec3<f32>(point_source(p, t0.xy, t1.x).xy, 0.0);
            } else {
                acc += point_source(p, t0.xy, t1.x);
            }
        }
    }
    acc.z -= cancel_cut(p, first, net_source);
    return acc;
}

// Pack a field sample for the field texture.
fn pack_field(f: vec3<f32>) -> vec4<f32> {
    let phase = TAU * fract(f.z / u.freestream.z);
    return vec4<f32>(f.xy, cos(phase), sin(phase));
}

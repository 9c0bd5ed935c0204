// Field evaluation, fragment path (WebGL2 and selectable natively): one fragment per texel of
// the field texture. Prepended: flow.wgsl, field_common.wgsl.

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

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return pack_field(eval_flow(in.world));
}

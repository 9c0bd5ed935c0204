// Field evaluation, fragment path (WebGL2 and selectable natively): one fragment per texel of
// the field texture. Prepended: fullscreen.wgsl, flow.wgsl, field_common.wgsl.

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) world: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VsOut {
    let clip = fullscreen_clip(index);
    var out: VsOut;
    out.position = vec4<f32>(clip, 0.0, 1.0);
    out.world = clip * u.world_from_clip.xy + u.world_from_clip.zw;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    return pack_field(eval_flow(in.world));
}

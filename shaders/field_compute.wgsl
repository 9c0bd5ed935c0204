// Field evaluation, compute path (native and WebGPU): one invocation per texel of the field
// texture, written to a storage texture. Prepended: flow.wgsl, field_common.wgsl.

@group(0) @binding(2) var field_out: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = vec2<u32>(u32(u.params.y), u32(u.params.z));
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    // Texel centre to clip space (row 0 is the top, like the fragment path's render target).
    let uv = (vec2<f32>(id.xy) + 0.5) / vec2<f32>(size);
    let clip = vec2<f32>(2.0 * uv.x - 1.0, 1.0 - 2.0 * uv.y);
    let world = clip * u.world_from_clip.xy + u.world_from_clip.zw;
    textureStore(field_out, vec2<i32>(id.xy), pack_field(eval_flow(world)));
}

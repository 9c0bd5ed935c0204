// Particle step, compute path (native and WebGPU): one invocation per particle, reading the
// previous state texture and writing the next. Prepended: flow.wgsl, particles_common.wgsl.

@group(0) @binding(5) var state_out: texture_storage_2d<rgba32float, write>;

@compute @workgroup_size(8, 8)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let width = u32(pu.sizes.x);
    if (id.x >= width || id.y >= width) {
        return;
    }
    let s = textureLoad(state_in, vec2<i32>(id.xy), 0);
    textureStore(state_out, vec2<i32>(id.xy), advance(id.y * width + id.x, s));
}

// Particle step, fragment ping-pong path (WebGL2, which has no compute; selectable natively):
// one fragment per particle renders the next state texture from the previous one.
// Prepended: fullscreen.wgsl, flow.wgsl, particles_common.wgsl.

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return vec4<f32>(fullscreen_clip(index), 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let texel = vec2<u32>(position.xy);
    let width = u32(pu.sizes.x);
    return advance(texel.y * width + texel.x, textureLoad(state_in, vec2<i32>(texel), 0));
}

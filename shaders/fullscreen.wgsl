// The one triangle that covers the viewport, shared by every fullscreen pass: clip-space
// position of vertex `index` (0, 1, 2).

fn fullscreen_clip(index: u32) -> vec2<f32> {
    return vec2<f32>(f32((index << 1u) & 2u) * 2.0 - 1.0, f32(index & 2u) * 2.0 - 1.0);
}

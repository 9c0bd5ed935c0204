// Overlay pass: obstacles, contours, laser rays, robots, trails and the target, as coloured
// triangles in world coordinates.

struct OverlayUniforms {
    // clip = world * clip_from_world.xy + clip_from_world.zw
    clip_from_world: vec4<f32>,
    // (output needs sRGB decode, unused x3)
    flags: vec4<f32>,
};

@group(0) @binding(0) var<uniform> o: OverlayUniforms;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(@location(0) pos: vec2<f32>, @location(1) color: vec4<f32>) -> VsOut {
    var out: VsOut;
    out.position = vec4<f32>(pos * o.clip_from_world.xy + o.clip_from_world.zw, 0.0, 1.0);
    out.color = color;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    var rgb = in.color.rgb;
    if (o.flags.x > 0.5) {
        rgb = pow(rgb, vec3<f32>(2.2));
    }
    return vec4<f32>(rgb, in.color.a);
}

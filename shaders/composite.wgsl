// Composite pass: colours speed from the field texture and draws anti-aliased stream-function
// isolines from its phase channels. Runs every frame; the field itself is re-evaluated only when
// the flow changes.

struct CompositeUniforms {
    // world = clip.xy * world_from_clip.xy + world_from_clip.zw
    world_from_clip: vec4<f32>,
    // (reference speed for the colour map, psi spacing, metres per pixel, line width px)
    style: vec4<f32>,
    // (show speed colours, show isolines, output needs sRGB decode, unused)
    layers: vec4<f32>,
};

const TAU: f32 = 6.28318530717959;

@group(0) @binding(0) var<uniform> c: CompositeUniforms;
@group(0) @binding(1) var field_tex: texture_2d<f32>;
@group(0) @binding(2) var field_sampler: sampler;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VsOut {
    let x = f32((index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(index & 2u) * 2.0 - 1.0;
    var out: VsOut;
    out.position = vec4<f32>(x, y, 0.0, 1.0);
    out.uv = vec2<f32>(0.5 * x + 0.5, 0.5 - 0.5 * y);
    return out;
}

// A dark-blue -> teal -> green -> pale-yellow ramp, roughly uniform in lightness.
fn ramp(t: f32) -> vec3<f32> {
    let c0 = vec3<f32>(0.10, 0.07, 0.28);
    let c1 = vec3<f32>(0.13, 0.35, 0.55);
    let c2 = vec3<f32>(0.15, 0.62, 0.55);
    let c3 = vec3<f32>(0.55, 0.82, 0.33);
    let c4 = vec3<f32>(0.98, 0.92, 0.55);
    let s = clamp(t, 0.0, 1.0) * 4.0;
    if (s < 1.0) { return mix(c0, c1, s); }
    if (s < 2.0) { return mix(c1, c2, s - 1.0); }
    if (s < 3.0) { return mix(c2, c3, s - 2.0); }
    return mix(c3, c4, s - 3.0);
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    return pow(c, vec3<f32>(2.2));
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let f = textureSample(field_tex, field_sampler, in.uv);
    let speed = length(f.xy);
    var color = vec3<f32>(0.06, 0.07, 0.10);
    if (c.layers.x > 0.5) {
        color = ramp(sqrt(speed / (2.0 * c.style.x)));
    }
    if (c.layers.y > 0.5) {
        // Distance to the nearest isoline in spacing units, and its rate per pixel.
        let phase = atan2(f.w, f.z);
        let d = abs(phase) / TAU;
        let per_px = max(speed * c.style.z / c.style.y, 1e-6);
        let px = d / per_px;
        let half_w = 0.5 * c.style.w;
        var a = 1.0 - smoothstep(half_w - 0.5, half_w + 0.5, px);
        // Fade lines where they crowd closer than a few pixels (near the sink).
        a *= 1.0 - smoothstep(0.15, 0.35, per_px);
        color = mix(color, vec3<f32>(0.95, 0.97, 1.0), 0.75 * a);
    }
    if (c.layers.z > 0.5) {
        color = srgb_to_linear(color);
    }
    return vec4<f32>(color, 1.0);
}

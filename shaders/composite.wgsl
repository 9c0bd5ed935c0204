// Composite pass: colours speed from the field texture and draws anti-aliased stream-function
// isolines from its phase channels. Runs every frame; the field itself is re-evaluated only when
// the flow changes. Prepended: fullscreen.wgsl.

struct CompositeUniforms {
    // world = clip.xy * world_from_clip.xy + world_from_clip.zw
    world_from_clip: vec4<f32>,
    // (speed at the top of the colour map, psi spacing, metres per pixel, line width px)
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
    let clip = fullscreen_clip(index);
    var out: VsOut;
    out.position = vec4<f32>(clip, 0.0, 1.0);
    out.uv = vec2<f32>(0.5 * clip.x + 0.5, 0.5 - 0.5 * clip.y);
    return out;
}

// Viridis (perceptually uniform, colour-blind safe), as nine sRGB samples at t = k / 8.
fn ramp(t: f32) -> vec3<f32> {
    var stops = array<vec3<f32>, 9>(
        vec3<f32>(0.267, 0.005, 0.329),
        vec3<f32>(0.283, 0.141, 0.458),
        vec3<f32>(0.254, 0.265, 0.530),
        vec3<f32>(0.191, 0.407, 0.556),
        vec3<f32>(0.150, 0.510, 0.557),
        vec3<f32>(0.122, 0.620, 0.537),
        vec3<f32>(0.208, 0.718, 0.473),
        vec3<f32>(0.431, 0.808, 0.345),
        vec3<f32>(0.993, 0.906, 0.144),
    );
    let s = clamp(t, 0.0, 1.0) * 8.0;
    let k = min(u32(s), 7u);
    return mix(stops[k], stops[k + 1u], s - f32(k));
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
        color = ramp(sqrt(speed / c.style.x));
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

// Particle trails: each step fades the previous trail image (fs_fade), draws every particle's
// latest segment on top as an anti-aliased quad (vs_segment / fs_segment, max-blended), and the
// frame pass adds the result over the field with a screen blend (fs_blit).
// Prepended: fullscreen.wgsl.

struct TrailUniforms {
    // clip = world * clip_from_world.xy + clip_from_world.zw
    clip_from_world: vec4<f32>,
    // (target width px, target height px, segment half width px, fade factor per step)
    target_px: vec4<f32>,
    // (tint r, g, b, 1 if the output needs sRGB decode)
    tint: vec4<f32>,
    // (state texture width, intensity of a new segment, unused, unused)
    particles: vec4<f32>,
};

@group(0) @binding(0) var<uniform> tu: TrailUniforms;
// The particle state (segment pass) or the trail image (fade and blit passes).
@group(0) @binding(1) var source: texture_2d<f32>;

@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return vec4<f32>(fullscreen_clip(index), 0.0, 1.0);
}

@fragment
fn fs_fade(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let previous = textureLoad(source, vec2<i32>(position.xy), 0);
    // The constant term makes 8-bit trails reach zero instead of stalling at a low value.
    return max(previous * tu.target_px.w - vec4<f32>(1.5 / 255.0), vec4<f32>(0.0));
}

struct SegmentOut {
    @builtin(position) position: vec4<f32>,
    // Signed distance from the segment's axis (px).
    @location(0) across_px: f32,
};

@vertex
fn vs_segment(@builtin(vertex_index) index: u32) -> SegmentOut {
    // Six vertices per particle in one non-instanced draw: software rasterisers run each
    // instance of an instanced draw as a draw of its own.
    let particle = index / 6u;
    let vertex = index % 6u;
    var out: SegmentOut;
    out.across_px = 0.0;
    let width = u32(tu.particles.x);
    let s = textureLoad(source, vec2<i32>(i32(particle % width), i32(particle / width)), 0);
    let px_per_clip = 0.5 * tu.target_px.xy;
    let a = (s.zw * tu.clip_from_world.xy + tu.clip_from_world.zw) * px_per_clip;
    let b = (s.xy * tu.clip_from_world.xy + tu.clip_from_world.zw) * px_per_clip;
    let d = b - a;
    let len = length(d);
    // Parked or freshly spawned particles have no segment: emit a degenerate triangle.
    if (abs(s.x) > 1e8 || len < 1e-3) {
        out.position = vec4<f32>(2.0, 2.0, 0.0, 1.0);
        return out;
    }
    let along = d / len;
    let normal = vec2<f32>(-along.y, along.x);
    let half_width = tu.target_px.z + 1.0;
    // Corners of two triangles, (0,-1) (1,-1) (1,1) (0,-1) (1,1) (0,1), from bit masks: a
    // dynamically indexed local array is slow on software WebGL2.
    let corner = vec2<f32>(f32((0x16u >> vertex) & 1u), 2.0 * f32((0x34u >> vertex) & 1u) - 1.0);
    let start = a - along * (0.5 * half_width);
    let end = b + along * (0.5 * half_width);
    let p = mix(start, end, corner.x) + normal * (corner.y * half_width);
    out.position = vec4<f32>(p / px_per_clip, 0.0, 1.0);
    out.across_px = corner.y * half_width;
    return out;
}

@fragment
fn fs_segment(in: SegmentOut) -> @location(0) vec4<f32> {
    let w = tu.target_px.z;
    let coverage = 1.0 - smoothstep(w - 0.5, w + 0.5, abs(in.across_px));
    let i = coverage * tu.particles.y;
    return vec4<f32>(i, i, i, i);
}

@fragment
fn fs_blit(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let t = textureLoad(source, vec2<i32>(position.xy), 0).r;
    var rgb = tu.tint.rgb * t;
    if (tu.tint.w > 0.5) {
        rgb = pow(rgb, vec3<f32>(2.2));
    }
    return vec4<f32>(rgb, t);
}

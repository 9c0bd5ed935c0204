// Particle advection shared by the compute path (particles_compute.wgsl) and the fragment
// ping-pong path for WebGL2 (particles_step.wgsl). A particle is one RGBA32F texel of the state
// texture: (x, y, previous x, previous y) in world metres; the trail pass draws the segment
// between the two. Randomness comes from hashing the particle's own position bits, so a step is
// a pure function of the previous state: no frame counter, identical on every backend.
// Prepended: flow.wgsl.

struct ParticleUniforms {
    // world = clip.xy * world_from_clip.xy + world_from_clip.zw (the field texture's view)
    world_from_clip: vec4<f32>,
    // Spawn region (min x, min y, max x, max y), m.
    arena: vec4<f32>,
    // (sink x, sink y, capture radius m, 1 if present)
    sink: vec4<f32>,
    // (time step s, largest step m, respawn probability per step, element count)
    params: vec4<f32>,
    // (state texture width, element texture width, particles in use, unused)
    sizes: vec4<f32>,
};

@group(0) @binding(0) var<uniform> pu: ParticleUniforms;
@group(0) @binding(1) var state_in: texture_2d<f32>;
@group(0) @binding(2) var field_tex: texture_2d<f32>;
@group(0) @binding(3) var field_sampler: sampler;
@group(0) @binding(4) var elements: texture_2d<f32>;

// Position of a particle waiting to be spawned (outside every arena).
const PARTICLE_PARKED: f32 = 1e9;
// Speeds above this (m/s) are clipped: the field next to the sink's core is not meaningful.
const PARTICLE_MAX_SPEED: f32 = 1e4;

// An integer mixer with good avalanche (xorshift-multiply rounds).
fn particle_hash(x: u32) -> u32 {
    var h = x;
    h = h ^ (h >> 16u);
    h = h * 0x7feb352du;
    h = h ^ (h >> 15u);
    h = h * 0x846ca68bu;
    h = h ^ (h >> 16u);
    return h;
}

// Uniform in [0, 1) from a hash.
fn particle_unit(h: u32) -> f32 {
    return f32(h >> 8u) / 16777216.0;
}

fn field_uv(p: vec2<f32>) -> vec2<f32> {
    let clip = (p - pu.world_from_clip.zw) / pu.world_from_clip.xy;
    return vec2<f32>(0.5 * clip.x + 0.5, 0.5 - 0.5 * clip.y);
}

fn field_velocity(p: vec2<f32>) -> vec2<f32> {
    let v = textureSampleLevel(field_tex, field_sampler, field_uv(p), 0.0).xy;
    return clamp(v, vec2<f32>(-PARTICLE_MAX_SPEED), vec2<f32>(PARTICLE_MAX_SPEED));
}

// Even-odd crossing test against every panel: whether p lies inside a planning contour.
fn inside_bodies(p: vec2<f32>) -> bool {
    let count = i32(pu.params.w);
    let width = i32(pu.sizes.y);
    var inside = false;
    for (var i = 0; i < count; i++) {
        let texel = 2 * i;
        let t1 = textureLoad(elements, vec2<i32>((texel + 1) % width, (texel + 1) / width), 0);
        if (t1.z != KIND_PANEL && t1.z != KIND_LINEAR_VORTEX) {
            continue;
        }
        let t0 = textureLoad(elements, vec2<i32>(texel % width, texel / width), 0);
        let a = t0.xy;
        let b = t0.zw;
        if ((a.y > p.y) != (b.y > p.y)) {
            let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if (p.x < x) {
                inside = !inside;
            }
        }
    }
    return inside;
}

fn in_arena(p: vec2<f32>) -> bool {
    return all(p >= pu.arena.xy) && all(p <= pu.arena.zw);
}

// A fresh particle at a random free point of the arena (previous = current: nothing drawn).
fn spawn(index: u32, seed: u32) -> vec4<f32> {
    var h = particle_hash(seed ^ particle_hash(index + 0x68e31da4u));
    for (var attempt = 0; attempt < 8; attempt++) {
        let hx = particle_hash(h);
        let hy = particle_hash(hx);
        h = hy;
        let p = mix(pu.arena.xy, pu.arena.zw, vec2<f32>(particle_unit(hx), particle_unit(hy)));
        if (!inside_bodies(p)) {
            return vec4<f32>(p, p);
        }
    }
    return vec4<f32>(PARTICLE_PARKED, PARTICLE_PARKED, PARTICLE_PARKED, PARTICLE_PARKED);
}

// One midpoint (RK2) step of particle `index` from state `s`.
fn advance(index: u32, s: vec4<f32>) -> vec4<f32> {
    if (f32(index) >= pu.sizes.z) {
        return vec4<f32>(PARTICLE_PARKED, PARTICLE_PARKED, PARTICLE_PARKED, PARTICLE_PARKED);
    }
    let p = s.xy;
    let seed = particle_hash(bitcast<u32>(p.x) ^ particle_hash(bitcast<u32>(p.y) ^ (index * 0x9e3779b9u)));
    if (!in_arena(p)) {
        return spawn(index, seed);
    }
    let dt = pu.params.x;
    let k1 = field_velocity(p);
    let k2 = field_velocity(p + 0.5 * dt * k1);
    var d = dt * k2;
    let len = length(d);
    if (len > pu.params.y) {
        d = d * (pu.params.y / len);
    }
    let q = p + d;
    let captured = pu.sink.w > 0.5 && distance(q, pu.sink.xy) < pu.sink.z;
    // Stagnant particles (stagnation points, body interiors) would never move again.
    let stalled = len < 1e-3 * pu.params.y;
    let expired = particle_unit(seed) < pu.params.z;
    if (captured || stalled || expired || !in_arena(q)) {
        return spawn(index, seed ^ 0x5bd1e995u);
    }
    return vec4<f32>(q, p);
}

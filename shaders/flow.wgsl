// Shared potential-flow math: the GPU mirror of src/panel/elements.rs, element for element.
// Conventions as there: sources emit q (sink: q < 0), vortices are counter-clockwise positive,
// source stream functions take the global angle so branch cuts run in -x from each source.

const PI: f32 = 3.14159265358979;
const TAU: f32 = 6.28318530717959;
const CORE2: f32 = 1e-12;

// Element kinds in the element texture (texel 1, component z).
const KIND_PANEL: f32 = 0.0;
const KIND_POINT_VORTEX: f32 = 1.0;
const KIND_POINT_SOURCE: f32 = 2.0;
const KIND_LINEAR_VORTEX: f32 = 3.0;
// A point source that carries velocity but no stream function (see Element::FluxSource).
const KIND_FLUX_SOURCE: f32 = 4.0;

// Velocity (xy) and stream function (z).
fn point_source(p: vec2<f32>, c: vec2<f32>, q: f32) -> vec3<f32> {
    let d = p - c;
    let r2 = max(dot(d, d), CORE2);
    return vec3<f32>(d * (q / (TAU * r2)), q / TAU * atan2(d.y, d.x));
}

fn point_vortex(p: vec2<f32>, c: vec2<f32>, g: f32) -> vec3<f32> {
    let d = p - c;
    let r2 = max(dot(d, d), CORE2);
    return vec3<f32>(vec2<f32>(-d.y, d.x) * (g / (TAU * r2)), -g / (2.0 * TAU) * log(r2));
}

// A straight panel from a to b seen from p, in the panel's own frame (elements::PanelFrame):
// unit tangent t, its normal nrm = perp(t), length, coordinates (xi, eta) of p, xi - len,
// squared distances and their logs to both ends, and the subtended angle beta.
struct PanelFrame {
    t: vec2<f32>,
    nrm: vec2<f32>,
    len: f32,
    xi: f32,
    eta: f32,
    x1: f32,
    r0sq: f32,
    r1sq: f32,
    ln_r0: f32,
    ln_r1: f32,
    beta: f32,
};

fn panel_frame(p: vec2<f32>, a: vec2<f32>, b: vec2<f32>) -> PanelFrame {
    let e = b - a;
    let len = length(e);
    let t = e / len;
    let w = p - a;
    let xi = dot(w, t);
    let eta = t.x * w.y - t.y * w.x;
    let x1 = xi - len;
    let r0sq = xi * xi + eta * eta;
    let r1sq = x1 * x1 + eta * eta;
    return PanelFrame(
        t,
        vec2<f32>(-t.y, t.x),
        len,
        xi,
        eta,
        x1,
        r0sq,
        r1sq,
        log(max(r0sq, CORE2)),
        log(max(r1sq, CORE2)),
        atan2(eta * len, xi * x1 + eta * eta),
    );
}

// Constant source (sigma) + constant vortex (gamma) panel from a to b. The source stream
// function takes the angle of p continuously around the body: `start_angle` is the angle seen
// from a (the previous panel's end angle), or a value below -100 to start a body. Returns
// (u, v, psi, end angle).
fn panel_element(p: vec2<f32>, a: vec2<f32>, b: vec2<f32>, sigma: f32, gamma: f32, start_angle: f32) -> vec4<f32> {
    let f = panel_frame(p, a, b);
    let t = f.t;
    let nrm = f.nrm;
    let len = f.len;
    let xi = f.xi;
    let eta = f.eta;
    let x1 = f.x1;
    let ln_r0 = f.ln_r0;
    let ln_r1 = f.ln_r1;
    let beta = f.beta;
    let u_src = (ln_r0 - ln_r1) / (4.0 * PI);
    let v_src = beta / TAU;
    let vel = t * (u_src * sigma - v_src * gamma) + nrm * (v_src * sigma + u_src * gamma);
    let int_ln = xi * ln_r0 - x1 * ln_r1 - 2.0 * len + 2.0 * eta * beta;
    let alpha = atan2(t.y, t.x);
    let phi0 = atan2(eta, xi);
    let phi1 = atan2(eta, x1);
    let g0 = alpha + phi0;
    var turns = 0.0;
    if (start_angle < -100.0) {
        turns = round((atan2(sin(g0), cos(g0)) - g0) / TAU);
    } else {
        turns = round((start_angle - g0) / TAU);
    }
    let base = alpha + TAU * turns;
    let local = xi * phi0 - x1 * phi1 + 0.5 * eta * (ln_r0 - ln_r1);
    let psi = sigma * (local + base * len) / TAU - gamma * int_ln / (2.0 * TAU);
    return vec4<f32>(vel, psi, base + phi1);
}

// Vortex sheet on panel a-b whose strength varies linearly from ga at a to gb at b
// (elements::linear_vortex_panel). Returns (u, v, psi); the stream function has no cut.
fn linear_vortex_element(p: vec2<f32>, a: vec2<f32>, b: vec2<f32>, ga: f32, gb: f32) -> vec3<f32> {
    let f = panel_frame(p, a, b);
    let t = f.t;
    let nrm = f.nrm;
    let len = f.len;
    let xi = f.xi;
    let eta = f.eta;
    let x1 = f.x1;
    let r0sq = f.r0sq;
    let r1sq = f.r1sq;
    let ln_r0 = f.ln_r0;
    let ln_r1 = f.ln_r1;
    let beta = f.beta;
    let j0 = 0.5 * (ln_r0 - ln_r1);
    // Ramp s/L (node b) and constant sheet; node a's hat is their difference.
    let ub = -(xi * beta - eta * j0) / (TAU * len);
    let vb = (xi * j0 - len + eta * beta) / (TAU * len);
    let u0 = -beta / TAU;
    let v0 = j0 / TAU;
    let u_local = (u0 - ub) * ga + ub * gb;
    let v_local = (v0 - vb) * ga + vb * gb;
    let k0 = xi * ln_r0 - x1 * ln_r1 - 2.0 * len + 2.0 * eta * beta;
    let k1 = xi * k0 - 0.5 * (r0sq * ln_r0 - r1sq * ln_r1) + 0.5 * len * (2.0 * xi - len);
    let psi_b = -k1 / (2.0 * TAU * len);
    let psi_a = -k0 / (2.0 * TAU) - psi_b;
    return vec3<f32>(t * u_local + nrm * v_local, psi_a * ga + psi_b * gb);
}

//! The row kernels of the influence-matrix assembly: one row segment (a control point against
//! one body's panel unknowns) for each method, over the body's geometry in structure-of-arrays
//! form, with per-thread scratch buffers.
//!
//! Speed: per row and body, `ln r^2` and the angle of every vertex seen from the control point
//! are computed once ([`fastmath`], vectorisable) and shared by the two panels meeting there;
//! the per-panel pass is plain arithmetic over slices. Natively the loops run under a run-time
//! CPU check ([`fastmath::vectorized`], AVX2); the fill loops in [`assembly`](super::assembly)
//! spread the rows over the cores.

use super::body::Body;
use super::elements;
use super::fastmath;
use super::solver::Method;
use glam::DVec2;
use std::f64::consts::{PI, TAU};

/// Per-body geometry in structure-of-arrays form for the row kernels.
#[derive(Clone, Debug)]
pub(super) struct BodyGeometry {
    /// Vertex x, with the first vertex repeated at the end (`m + 1` values).
    vx: Vec<f64>,
    /// Vertex y, likewise.
    vy: Vec<f64>,
    /// Unit tangent of each panel.
    tx: Vec<f64>,
    ty: Vec<f64>,
    /// Panel length.
    pub(super) len: Vec<f64>,
    /// `1 / (2 pi len)` of each panel (the linear-vortex ramp's scale, divided once).
    inv_len: Vec<f64>,
    /// Lumped vortex positions (quarter chord), lumped-vortex only.
    px: Vec<f64>,
    py: Vec<f64>,
    /// The body's interior point (where its flux source sits).
    pub(super) interior: DVec2,
}

impl BodyGeometry {
    /// The kernel geometry of `body` for `method`.
    pub(super) fn new(method: Method, body: &Body) -> Self {
        let m = body.panel_count();
        let mut g = BodyGeometry {
            vx: Vec::with_capacity(m + 1),
            vy: Vec::with_capacity(m + 1),
            tx: Vec::with_capacity(m),
            ty: Vec::with_capacity(m),
            len: Vec::with_capacity(m),
            inv_len: Vec::with_capacity(m),
            px: Vec::new(),
            py: Vec::new(),
            interior: body.interior,
        };
        for k in 0..=m {
            let v = body.contour[k % m];
            g.vx.push(v.x);
            g.vy.push(v.y);
        }
        for k in 0..m {
            let (a, b) = body.panel(k);
            let e = b - a;
            let len = e.length();
            g.tx.push(e.x / len);
            g.ty.push(e.y / len);
            g.len.push(len);
            g.inv_len.push(1.0 / (TAU * len));
            if method == Method::LumpedVortex {
                let p = a.lerp(b, 0.25);
                g.px.push(p.x);
                g.py.push(p.y);
            }
        }
        g
    }
}

/// Reusable buffers of one row kernel (one per thread).
#[derive(Debug, Default)]
pub struct Scratch {
    wx: Vec<f64>,
    wy: Vec<f64>,
    ln_r2: Vec<f64>,
    theta: Vec<f64>,
    first: Vec<f64>,
    second: Vec<f64>,
}

impl Scratch {
    /// Grow every buffer to at least `vertices` entries.
    pub(super) fn reserve(&mut self, vertices: usize) {
        for v in [
            &mut self.wx,
            &mut self.wy,
            &mut self.ln_r2,
            &mut self.theta,
            &mut self.first,
            &mut self.second,
        ] {
            if v.len() < vertices {
                v.resize(vertices, 0.0);
            }
        }
    }
}

/// A lumped vortex's velocity per unit strength and per unit offset at squared distance `r2`:
/// `1 / (2 pi r^2)`, and none inside the core.
#[inline(always)]
fn lumped_scale(r2: f64) -> f64 {
    if r2 < elements::CORE_RADIUS2 {
        0.0
    } else {
        1.0 / (TAU * r2)
    }
}

/// `to - from` wrapped into `(-pi, pi]`: the angle a panel subtends (branch-free).
#[inline(always)]
pub(super) fn angle_between(from: f64, to: f64) -> f64 {
    let beta = to - from;
    let beta = if beta > PI { beta - TAU } else { beta };
    if beta <= -PI { beta + TAU } else { beta }
}

/// A linear vortex panel's velocity per unit node strength in the panel's frame (along its
/// tangent, along its left perpendicular), `(ua, va)` for the start node and `(ub, vb)` for the
/// end, from the point's panel coordinates `xi`, `eta`, the angle `beta` the panel subtends,
/// `j0 = ln(r0 / r1)`, the length and `inv_len = 1 / (2 pi len)`.
#[inline(always)]
pub(super) fn linear_vortex_local(
    beta: f64,
    xi: f64,
    eta: f64,
    j0: f64,
    len: f64,
    inv_len: f64,
) -> (f64, f64, f64, f64) {
    let ub = -(xi * beta - eta * j0) * inv_len;
    let vb = (xi * j0 - len + eta * beta) * inv_len;
    let ua = -beta * (1.0 / TAU) - ub;
    let va = j0 * (1.0 / TAU) - vb;
    (ua, va, ub, vb)
}

/// One row segment: the influence of body `g`'s panel unknowns on the normal velocity at
/// `control`, written to `out` (one entry per panel unknown). `own` is the local index of the
/// control point's own panel when the row belongs to this body. Returns, for source-vortex,
/// the normal velocity of the body's unit vortex sheet (0 otherwise).
pub(super) fn segment(
    method: Method,
    g: &BodyGeometry,
    control: DVec2,
    normal: DVec2,
    own: Option<usize>,
    out: &mut [f64],
    scratch: &mut Scratch,
) -> f64 {
    fastmath::vectorized(
        #[inline(always)]
        || segment_kernel(method, g, control, normal, own, out, scratch),
    )
}

// Indexed loops over slices cut to one length: the form the vectoriser handles best.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn segment_kernel(
    method: Method,
    g: &BodyGeometry,
    control: DVec2,
    normal: DVec2,
    own: Option<usize>,
    out: &mut [f64],
    scratch: &mut Scratch,
) -> f64 {
    let m = out.len();
    let (cx, cy) = (control.x, control.y);
    let (nx, ny) = (normal.x, normal.y);
    if method == Method::LumpedVortex {
        for k in 0..m {
            let dx = cx - g.px[k];
            let dy = cy - g.py[k];
            let scale = lumped_scale(dx * dx + dy * dy);
            out[k] = (-dy * nx + dx * ny) * scale;
        }
        return 0.0;
    }
    let Scratch {
        wx,
        wy,
        ln_r2,
        theta,
        first,
        second,
    } = scratch;
    vertex_pass(g, control, m + 1, wx, wy, ln_r2, theta);
    let v = m + 1;
    let (first, second) = (&mut first[..m], &mut second[..m]);
    let (tx, ty, len, inv_len) = (&g.tx[..m], &g.ty[..m], &g.len[..m], &g.inv_len[..m]);
    let (ln0, ln1) = (&ln_r2[..m], &ln_r2[1..v]);
    let (th0, th1) = (&theta[..m], &theta[1..v]);
    let (wx, wy) = (&wx[..m], &wy[..m]);
    if method == Method::SourceVortex {
        for k in 0..m {
            let beta = angle_between(th0[k], th1[k]);
            // Normal components of the panel tangent and of its left perpendicular.
            let nt = nx * tx[k] + ny * ty[k];
            let np = -nx * ty[k] + ny * tx[k];
            let u_s = (ln0[k] - ln1[k]) * (1.0 / (4.0 * PI));
            let v_s = beta * (1.0 / TAU);
            first[k] = u_s * nt + v_s * np;
            second[k] = -v_s * nt + u_s * np;
        }
    } else {
        for k in 0..m {
            let beta = angle_between(th0[k], th1[k]);
            let nt = nx * tx[k] + ny * ty[k];
            let np = -nx * ty[k] + ny * tx[k];
            let xi = wx[k] * tx[k] + wy[k] * ty[k];
            let eta = tx[k] * wy[k] - ty[k] * wx[k];
            let j0 = 0.5 * (ln0[k] - ln1[k]);
            let (ua, va, ub, vb) = linear_vortex_local(beta, xi, eta, j0, len[k], inv_len[k]);
            first[k] = ua * nt + va * np;
            second[k] = ub * nt + vb * np;
        }
    }
    let mut vortex_sum = 0.0;
    match method {
        Method::SourceVortex => {
            if let Some(k) = own {
                // Seen from outside, a source sheet's own normal velocity is sigma/2, and a
                // straight vortex sheet induces no normal velocity on itself.
                first[k] = 0.5;
                second[k] = 0.0;
            }
            out.copy_from_slice(first);
            for &x in second.iter() {
                vortex_sum += x;
            }
        }
        _ => {
            if let Some(k) = own {
                // Own panel: finite normal self-influence (gamma_b - gamma_a) / (2 pi).
                first[k] = -1.0 / TAU;
                second[k] = 1.0 / TAU;
            }
            nodes(first, second, out);
        }
    }
    vortex_sum
}

/// The vertex pass of a row segment: the offset from each of the `v` vertices of `g` to
/// `control`, its log squared distance and the angle of the vertex seen from `control`.
// Every slice is cut to the loop length so that the loop carries no bounds checks and
// vectorises.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn vertex_pass(
    g: &BodyGeometry,
    control: DVec2,
    v: usize,
    wx: &mut [f64],
    wy: &mut [f64],
    ln_r2: &mut [f64],
    theta: &mut [f64],
) {
    let (cx, cy) = (control.x, control.y);
    let (vx, vy) = (&g.vx[..v], &g.vy[..v]);
    let (wx, wy) = (&mut wx[..v], &mut wy[..v]);
    let (ln_r2, theta) = (&mut ln_r2[..v], &mut theta[..v]);
    for k in 0..v {
        let dx = cx - vx[k];
        let dy = cy - vy[k];
        wx[k] = dx;
        wy[k] = dy;
        ln_r2[k] = fastmath::ln((dx * dx + dy * dy).max(elements::CORE_RADIUS2));
        theta[k] = fastmath::atan2(-dy, -dx);
    }
}

/// Linear-vortex node coefficients from the per-panel ones: node `k` collects the start of
/// panel `k` and the end of panel `k - 1`.
#[inline(always)]
fn nodes(first: &[f64], second: &[f64], out: &mut [f64]) {
    let m = out.len();
    out[0] = first[0] + second[m - 1];
    for k in 1..m {
        out[k] = first[k] + second[k - 1];
    }
}

/// The velocity (both components) that body `g`'s panel unknowns induce at the field point
/// `p` (on none of its panels), per unit strength: `u` to `out_u`, `v` to `out_v`. The values
/// [`segment`] gives with the normals `(1, 0)` and `(0, 1)`, for half the `ln` and `atan2`
/// work: the vertex pass is shared.
pub(super) fn segment_velocity(
    method: Method,
    g: &BodyGeometry,
    p: DVec2,
    out_u: &mut [f64],
    out_v: &mut [f64],
    scratch: &mut Scratch,
) {
    fastmath::vectorized(
        #[inline(always)]
        || velocity_kernel(method, g, p, out_u, out_v, scratch),
    )
}

#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn velocity_kernel(
    method: Method,
    g: &BodyGeometry,
    p: DVec2,
    out_u: &mut [f64],
    out_v: &mut [f64],
    scratch: &mut Scratch,
) {
    let m = out_u.len();
    let out_v = &mut out_v[..m];
    if method == Method::LumpedVortex {
        let (px, py) = (&g.px[..m], &g.py[..m]);
        for k in 0..m {
            let dx = p.x - px[k];
            let dy = p.y - py[k];
            let scale = lumped_scale(dx * dx + dy * dy);
            out_u[k] = -dy * scale;
            out_v[k] = dx * scale;
        }
        return;
    }
    let Scratch {
        wx,
        wy,
        ln_r2,
        theta,
        first,
        second,
    } = scratch;
    let v = m + 1;
    vertex_pass(g, p, v, wx, wy, ln_r2, theta);
    // The per-panel coefficients of both components: `u` in the first halves of `first` and
    // `second`, `v` in the second halves.
    let (first_u, first_v) = first[..2 * m].split_at_mut(m);
    let (second_u, second_v) = second[..2 * m].split_at_mut(m);
    let (tx, ty, len, inv_len) = (&g.tx[..m], &g.ty[..m], &g.len[..m], &g.inv_len[..m]);
    let (ln0, ln1) = (&ln_r2[..m], &ln_r2[1..v]);
    let (th0, th1) = (&theta[..m], &theta[1..v]);
    let (wx, wy) = (&wx[..m], &wy[..m]);
    if method == Method::SourceVortex {
        for k in 0..m {
            let beta = angle_between(th0[k], th1[k]);
            let u_s = (ln0[k] - ln1[k]) * (1.0 / (4.0 * PI));
            let v_s = beta * (1.0 / TAU);
            // The source panel's velocity along its tangent and its left perpendicular,
            // turned into x and y: t = (tx, ty), perp = (-ty, tx).
            out_u[k] = u_s * tx[k] - v_s * ty[k];
            out_v[k] = u_s * ty[k] + v_s * tx[k];
        }
        return;
    }
    for k in 0..m {
        let beta = angle_between(th0[k], th1[k]);
        let xi = wx[k] * tx[k] + wy[k] * ty[k];
        let eta = tx[k] * wy[k] - ty[k] * wx[k];
        let j0 = 0.5 * (ln0[k] - ln1[k]);
        let (ua, va, ub, vb) = linear_vortex_local(beta, xi, eta, j0, len[k], inv_len[k]);
        first_u[k] = ua * tx[k] - va * ty[k];
        first_v[k] = ua * ty[k] + va * tx[k];
        second_u[k] = ub * tx[k] - vb * ty[k];
        second_v[k] = ub * ty[k] + vb * tx[k];
    }
    nodes(first_u, second_u, out_u);
    nodes(first_v, second_v, &mut out_v[..m]);
}

/// The `(first, second)` normal-velocity coefficients of panel `p` of `g` at `control` (the
/// per-panel pass of [`segment`] for one panel, with the same operations, so the same bits).
#[inline]
fn panel_pair(
    method: Method,
    g: &BodyGeometry,
    control: DVec2,
    normal: DVec2,
    p: usize,
) -> (f64, f64) {
    let (cx, cy) = (control.x, control.y);
    let (nx, ny) = (normal.x, normal.y);
    let vertex = |k: usize| {
        let dx = cx - g.vx[k];
        let dy = cy - g.vy[k];
        (
            dx,
            dy,
            fastmath::ln((dx * dx + dy * dy).max(elements::CORE_RADIUS2)),
            fastmath::atan2(-dy, -dx),
        )
    };
    let (wx, wy, ln0, th0) = vertex(p);
    let (_, _, ln1, th1) = vertex(p + 1);
    let (tx, ty, len) = (g.tx[p], g.ty[p], g.len[p]);
    let beta = angle_between(th0, th1);
    let nt = nx * tx + ny * ty;
    let np = -nx * ty + ny * tx;
    if method == Method::SourceVortex {
        let u_s = (ln0 - ln1) * (1.0 / (4.0 * PI));
        let v_s = beta * (1.0 / TAU);
        return (u_s * nt + v_s * np, -v_s * nt + u_s * np);
    }
    let xi = wx * tx + wy * ty;
    let eta = tx * wy - ty * wx;
    let j0 = 0.5 * (ln0 - ln1);
    let (ua, va, ub, vb) = linear_vortex_local(beta, xi, eta, j0, len, g.inv_len[p]);
    (ua * nt + va * np, ub * nt + vb * np)
}

/// One entry of a row segment: the coefficient of panel unknown `k` of body `g` in the normal
/// velocity at `control`; `own` as in [`segment`]. The same value [`segment`] writes there.
pub(super) fn entry(
    method: Method,
    g: &BodyGeometry,
    control: DVec2,
    normal: DVec2,
    own: Option<usize>,
    k: usize,
) -> f64 {
    let m = g.len.len();
    match method {
        Method::LumpedVortex => {
            let dx = control.x - g.px[k];
            let dy = control.y - g.py[k];
            let scale = lumped_scale(dx * dx + dy * dy);
            (-dy * normal.x + dx * normal.y) * scale
        }
        Method::SourceVortex => {
            if own == Some(k) {
                0.5
            } else {
                panel_pair(method, g, control, normal, k).0
            }
        }
        Method::LinearVortex => {
            let before = (k + m - 1) % m;
            let first = if own == Some(k) {
                -1.0 / TAU
            } else {
                panel_pair(method, g, control, normal, k).0
            };
            let second = if own == Some(before) {
                1.0 / TAU
            } else {
                panel_pair(method, g, control, normal, before).1
            };
            first + second
        }
    }
}

/// Control points and normals of many rows, structure of arrays (for [`column`]).
#[derive(Debug, Default)]
pub struct Controls {
    /// Control-point x, y.
    pub cx: Vec<f64>,
    pub cy: Vec<f64>,
    /// Unit normal x, y.
    pub nx: Vec<f64>,
    pub ny: Vec<f64>,
    ln: [Vec<f64>; 3],
    theta: [Vec<f64>; 3],
    wx: [Vec<f64>; 3],
    wy: [Vec<f64>; 3],
}

impl Controls {
    /// Empty the rows.
    pub fn clear(&mut self) {
        self.cx.clear();
        self.cy.clear();
        self.nx.clear();
        self.ny.clear();
    }

    /// Add a row at `control` with `normal`.
    pub fn push(&mut self, control: DVec2, normal: DVec2) {
        self.cx.push(control.x);
        self.cy.push(control.y);
        self.nx.push(normal.x);
        self.ny.push(normal.y);
    }
}

/// One column: the coefficient of panel unknown `k` of body `g` at every row of `rows`, as
/// [`entry`] computes it with `own = None` (the caller fixes a row on the panel itself). Loops
/// over the rows, so it vectorises like [`segment`].
pub(super) fn column(
    method: Method,
    g: &BodyGeometry,
    k: usize,
    rows: &mut Controls,
    out: &mut [f64],
) {
    fastmath::vectorized(
        #[inline(always)]
        || column_kernel(method, g, k, rows, out),
    )
}

#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn column_kernel(method: Method, g: &BodyGeometry, k: usize, rows: &mut Controls, out: &mut [f64]) {
    let n = out.len();
    let m = g.len.len();
    let (cx, cy, nx, ny) = (&rows.cx[..n], &rows.cy[..n], &rows.nx[..n], &rows.ny[..n]);
    if method == Method::LumpedVortex {
        let (px, py) = (g.px[k], g.py[k]);
        for r in 0..n {
            let dx = cx[r] - px;
            let dy = cy[r] - py;
            let scale = lumped_scale(dx * dx + dy * dy);
            out[r] = (-dy * nx[r] + dx * ny[r]) * scale;
        }
        return;
    }
    // Vertices: the panel before k (linear vortex), k and k + 1.
    let before = (k + m - 1) % m;
    let verts = [before, k, k + 1];
    for (slot, &v) in verts.iter().enumerate() {
        let (vx, vy) = (g.vx[v], g.vy[v]);
        for buf in [
            &mut rows.ln[slot],
            &mut rows.theta[slot],
            &mut rows.wx[slot],
            &mut rows.wy[slot],
        ] {
            if buf.len() < n {
                buf.resize(n, 0.0);
            }
        }
        let (ln, th) = (&mut rows.ln[slot][..n], &mut rows.theta[slot][..n]);
        let (wx, wy) = (&mut rows.wx[slot][..n], &mut rows.wy[slot][..n]);
        for r in 0..n {
            let dx = cx[r] - vx;
            let dy = cy[r] - vy;
            wx[r] = dx;
            wy[r] = dy;
            ln[r] = fastmath::ln((dx * dx + dy * dy).max(elements::CORE_RADIUS2));
            th[r] = fastmath::atan2(-dy, -dx);
        }
    }
    // Panel k from vertex k to k + 1: its first coefficient (source-vortex: its only one).
    let (tx, ty, len, inv) = (g.tx[k], g.ty[k], g.len[k], g.inv_len[k]);
    {
        let (ln0, ln1) = (&rows.ln[1][..n], &rows.ln[2][..n]);
        let (th0, th1) = (&rows.theta[1][..n], &rows.theta[2][..n]);
        let (wx, wy) = (&rows.wx[1][..n], &rows.wy[1][..n]);
        if method == Method::SourceVortex {
            for r in 0..n {
                let beta = angle_between(th0[r], th1[r]);
                let nt = nx[r] * tx + ny[r] * ty;
                let np = -nx[r] * ty + ny[r] * tx;
                let u_s = (ln0[r] - ln1[r]) * (1.0 / (4.0 * PI));
                let v_s = beta * (1.0 / TAU);
                out[r] = u_s * nt + v_s * np;
            }
            return;
        }
        for r in 0..n {
            let beta = angle_between(th0[r], th1[r]);
            let nt = nx[r] * tx + ny[r] * ty;
            let np = -nx[r] * ty + ny[r] * tx;
            let xi = wx[r] * tx + wy[r] * ty;
            let eta = tx * wy[r] - ty * wx[r];
            let j0 = 0.5 * (ln0[r] - ln1[r]);
            let ub = -(xi * beta - eta * j0) * inv;
            let vb = (xi * j0 - len + eta * beta) * inv;
            let ua = -beta * (1.0 / TAU) - ub;
            let va = j0 * (1.0 / TAU) - vb;
            out[r] = ua * nt + va * np;
        }
    }
    // Panel k - 1 from vertex k - 1 to k: its second coefficient.
    let (tx, ty, len, inv) = (g.tx[before], g.ty[before], g.len[before], g.inv_len[before]);
    let (ln0, ln1) = (&rows.ln[0][..n], &rows.ln[1][..n]);
    let (th0, th1) = (&rows.theta[0][..n], &rows.theta[1][..n]);
    let (wx, wy) = (&rows.wx[0][..n], &rows.wy[0][..n]);
    for r in 0..n {
        let beta = angle_between(th0[r], th1[r]);
        let nt = nx[r] * tx + ny[r] * ty;
        let np = -nx[r] * ty + ny[r] * tx;
        let xi = wx[r] * tx + wy[r] * ty;
        let eta = tx * wy[r] - ty * wx[r];
        let j0 = 0.5 * (ln0[r] - ln1[r]);
        let ub = -(xi * beta - eta * j0) * inv;
        let vb = (xi * j0 - len + eta * beta) * inv;
        out[r] += ub * nt + vb * np;
    }
}

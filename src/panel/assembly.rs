//! Influence-matrix assembly, one row segment (control point x body) at a time.
//!
//! Every entry of the boundary-condition matrix couples one row (a control point, or a body's
//! circulation condition) to one body's unknowns, so the matrix is a grid of body blocks. The
//! direct solver fills every row; the incremental planner refills only the blocks of bodies
//! that moved. Both go through [`Layout::fill_row`], so the two paths build bit-identical
//! entries.
//!
//! Storage is row-major (`a[i * size + j]` is row `i`, column `j`): a row is contiguous, which
//! suits both the row-by-row kernels and the planner's matrix-vector products, and the same
//! buffer read column-major is `A^T`, which the dense LU factorises in place.
//!
//! Speed: per row and body, `ln r^2` and the angle of every vertex seen from the control point
//! are computed once ([`fastmath`], vectorisable) and shared by the two panels meeting there;
//! the per-panel pass is plain arithmetic over slices. Natively the loops run under a run-time
//! CPU check ([`fastmath::vectorized`], AVX2) and the rows are spread over the cores.
//!
//! Longer than most files (~520 lines) on purpose: the layout, the per-method row kernels and the
//! fill loops are one concept, and splitting them would put the kernels' shared scratch and
//! branch bookkeeping across files.

use super::body::Body;
use super::elements;
use super::fastmath;
use super::solver::Method;
use glam::DVec2;
use std::f64::consts::{PI, TAU};

/// Per-body geometry in structure-of-arrays form for the row kernels.
#[derive(Clone, Debug)]
struct BodyGeometry {
    /// Vertex x, with the first vertex repeated at the end (`m + 1` values).
    vx: Vec<f64>,
    /// Vertex y, likewise.
    vy: Vec<f64>,
    /// Unit tangent of each panel.
    tx: Vec<f64>,
    ty: Vec<f64>,
    /// Panel length.
    len: Vec<f64>,
    /// Lumped vortex positions (quarter chord), lumped-vortex only.
    px: Vec<f64>,
    py: Vec<f64>,
    interior: DVec2,
}

impl BodyGeometry {
    fn new(method: Method, body: &Body) -> Self {
        let m = body.panel_count();
        let mut g = BodyGeometry {
            vx: Vec::with_capacity(m + 1),
            vy: Vec::with_capacity(m + 1),
            tx: Vec::with_capacity(m),
            ty: Vec::with_capacity(m),
            len: Vec::with_capacity(m),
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
            if method == Method::LumpedVortex {
                let p = a.lerp(b, 0.25);
                g.px.push(p.x);
                g.py.push(p.y);
            }
        }
        g
    }
}

/// What a row of the matrix states.
#[derive(Clone, Copy, Debug, PartialEq)]
enum RowKind {
    /// No penetration at a control point of `body`'s panel `local`.
    Panel {
        body: usize,
        local: usize,
        control: DVec2,
        normal: DVec2,
    },
    /// The circulation condition of `body`.
    Circulation { body: usize },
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
    fn reserve(&mut self, vertices: usize) {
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

/// Index layout and kernel geometry of one system: which rows and columns belong to which body.
///
/// Unknowns: the panel unknowns of every body in order (vortex or source strengths), then, for
/// the methods that have them, one extra unknown per body (its interior flux source). Rows use
/// the same indices: one condition per panel, then one circulation condition per body.
#[derive(Clone, Debug)]
pub struct Layout {
    method: Method,
    offsets: Vec<usize>,
    counts: Vec<usize>,
    panels: usize,
    size: usize,
    geometry: Vec<BodyGeometry>,
    rows: Vec<RowKind>,
    max_vertices: usize,
}

impl Layout {
    /// The layout of `bodies` for `method`.
    pub fn new(method: Method, bodies: &[Body]) -> Self {
        let counts: Vec<usize> = bodies.iter().map(Body::panel_count).collect();
        let mut offsets = Vec::with_capacity(bodies.len());
        let mut panels = 0;
        for &m in &counts {
            offsets.push(panels);
            panels += m;
        }
        let extras = if method.has_body_unknowns() {
            bodies.len()
        } else {
            0
        };
        let mut rows = Vec::with_capacity(panels + extras);
        for (bi, body) in bodies.iter().enumerate() {
            for k in 0..body.panel_count() {
                let (a, b) = body.panel(k);
                let (control, normal) = control_point(method, a, b);
                rows.push(RowKind::Panel {
                    body: bi,
                    local: k,
                    control,
                    normal,
                });
            }
        }
        for body in 0..extras {
            rows.push(RowKind::Circulation { body });
        }
        Layout {
            method,
            geometry: bodies
                .iter()
                .map(|b| BodyGeometry::new(method, b))
                .collect(),
            max_vertices: counts.iter().copied().max().unwrap_or(0) + 1,
            offsets,
            counts,
            panels,
            size: panels + extras,
            rows,
        }
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Number of unknowns (= rows).
    pub fn size(&self) -> usize {
        self.size
    }

    /// Number of panels.
    pub fn panels(&self) -> usize {
        self.panels
    }

    /// Number of bodies.
    pub fn bodies(&self) -> usize {
        self.counts.len()
    }

    /// Panels per body.
    pub fn counts(&self) -> &[usize] {
        &self.counts
    }

    /// Control point and outward normal of every panel row.
    pub fn controls(&self) -> impl Iterator<Item = (DVec2, DVec2)> + '_ {
        self.rows.iter().filter_map(|r| match *r {
            RowKind::Panel {
                control, normal, ..
            } => Some((control, normal)),
            RowKind::Circulation { .. } => None,
        })
    }

    /// The unknowns (and rows) of body `b`, ascending.
    pub fn body_indices(&self, b: usize) -> Vec<usize> {
        let mut idx: Vec<usize> = (self.offsets[b]..self.offsets[b] + self.counts[b]).collect();
        if self.method.has_body_unknowns() {
            idx.push(self.panels + b);
        }
        idx
    }

    /// The body that row `i` belongs to.
    pub fn row_body(&self, i: usize) -> usize {
        match self.rows[i] {
            RowKind::Panel { body, .. } | RowKind::Circulation { body } => body,
        }
    }

    /// Fill row `i` of the matrix into `row` (length [`Layout::size`]) and, for source-vortex,
    /// the normal velocity of each body's unit vortex sheet at its control point into `vortex`
    /// (length [`Layout::bodies`]). With `only = Some(mask)` just the columns of the bodies
    /// marked in `mask` are written; everything else is left as it is.
    pub fn fill_row(
        &self,
        i: usize,
        row: &mut [f64],
        vortex: &mut [f64],
        only: Option<&[bool]>,
        scratch: &mut Scratch,
    ) {
        scratch.reserve(self.max_vertices);
        match self.rows[i] {
            RowKind::Circulation { body } => {
                if only.is_some_and(|mask| !mask[body]) {
                    return;
                }
                // A circulation row has entries on its own body's columns only.
                if only.is_none() {
                    row.iter_mut().for_each(|x| *x = 0.0);
                }
                let offset = self.offsets[body];
                let m = self.counts[body];
                let g = &self.geometry[body];
                for k in 0..m {
                    row[offset + k] = match self.method {
                        Method::LinearVortex => 0.5 * (g.len[(k + m - 1) % m] + g.len[k]),
                        _ => 1.0,
                    };
                }
                if self.method.has_body_unknowns() {
                    row[self.panels + body] = 0.0;
                }
            }
            RowKind::Panel {
                body: own_body,
                local,
                control,
                normal,
            } => {
                for (b, g) in self.geometry.iter().enumerate() {
                    if only.is_some_and(|mask| !mask[b]) {
                        continue;
                    }
                    let own = (b == own_body).then_some(local);
                    let offset = self.offsets[b];
                    let m = self.counts[b];
                    let out = &mut row[offset..offset + m];
                    let vortex_entry = segment(self.method, g, control, normal, own, out, scratch);
                    if self.method == Method::SourceVortex {
                        vortex[b] = vortex_entry;
                    }
                    if self.method.has_body_unknowns() {
                        row[self.panels + b] = elements::point_source(control, g.interior, 1.0)
                            .0
                            .dot(normal);
                    }
                }
            }
        }
    }
}

/// Control point and outward normal of a counter-clockwise panel for `method`.
pub fn control_point(method: Method, a: DVec2, b: DVec2) -> (DVec2, DVec2) {
    let t = (b - a).normalize();
    let n = DVec2::new(t.y, -t.x);
    let c = match method {
        Method::LumpedVortex => a.lerp(b, 0.75),
        Method::SourceVortex | Method::LinearVortex => a.lerp(b, 0.5),
    };
    (c, n)
}

/// `to - from` wrapped into `(-pi, pi]`: the angle a panel subtends (branch-free).
#[inline(always)]
fn angle_between(from: f64, to: f64) -> f64 {
    let beta = to - from;
    let beta = if beta > PI { beta - TAU } else { beta };
    if beta <= -PI { beta + TAU } else { beta }
}

/// One row segment: the influence of body `g`'s panel unknowns on the normal velocity at
/// `control`, written to `out` (one entry per panel unknown). `own` is the local index of the
/// control point's own panel when the row belongs to this body. Returns, for source-vortex,
/// the normal velocity of the body's unit vortex sheet (0 otherwise).
fn segment(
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
            let r2 = dx * dx + dy * dy;
            let scale = if r2 < elements::CORE_RADIUS2 {
                0.0
            } else {
                1.0 / (TAU * r2)
            };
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
    // Every slice is cut to the loop length so that the loops carry no bounds checks and
    // vectorise.
    let v = m + 1;
    let (vx, vy) = (&g.vx[..v], &g.vy[..v]);
    let (wx, wy) = (&mut wx[..v], &mut wy[..v]);
    let (ln_r2, theta) = (&mut ln_r2[..v], &mut theta[..v]);
    // Vertex pass: offset from each vertex to the control point, its log distance and the
    // angle of the vertex seen from the control point.
    for k in 0..v {
        let dx = cx - vx[k];
        let dy = cy - vy[k];
        wx[k] = dx;
        wy[k] = dy;
        ln_r2[k] = fastmath::ln((dx * dx + dy * dy).max(elements::CORE_RADIUS2));
        theta[k] = fastmath::atan2(-dy, -dx);
    }
    let (first, second) = (&mut first[..m], &mut second[..m]);
    let (tx, ty, len) = (&g.tx[..m], &g.ty[..m], &g.len[..m]);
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
            let inv = 1.0 / (TAU * len[k]);
            let ub = -(xi * beta - eta * j0) * inv;
            let vb = (xi * j0 - len[k] + eta * beta) * inv;
            let ua = -beta * (1.0 / TAU) - ub;
            let va = j0 * (1.0 / TAU) - vb;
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
            // Node k collects the start of panel k and the end of panel k - 1.
            out[0] = first[0] + second[m - 1];
            for k in 1..m {
                out[k] = first[k] + second[k - 1];
            }
        }
    }
    vortex_sum
}

/// Number of rows at which the row loop is spread over threads (natively).
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_ROWS: usize = 192;

/// Fill the rows listed in `rows` (all rows when `None`) of the row-major `matrix` and of the
/// row-major `vortex` (`size x bodies`, source-vortex only; may be empty otherwise). `only`
/// restricts each listed row to the columns of the marked bodies, as in [`Layout::fill_row`].
pub fn fill_rows(
    layout: &Layout,
    matrix: &mut [f64],
    vortex: &mut [f64],
    rows: Option<&[bool]>,
    only: Option<&[bool]>,
) {
    let size = layout.size;
    let nb = layout.bodies();
    let wants = |i: usize| rows.is_none_or(|r| r[i]);
    let vortex_width = if layout.method == Method::SourceVortex {
        nb
    } else {
        0
    };
    #[cfg(not(target_arch = "wasm32"))]
    if size >= PARALLEL_ROWS {
        use rayon::prelude::*;
        let vortex_rows: Vec<&mut [f64]> = if vortex_width > 0 {
            vortex.chunks_mut(vortex_width).collect()
        } else {
            (0..size).map(|_| -> &mut [f64] { &mut [] }).collect()
        };
        matrix
            .par_chunks_mut(size)
            .zip(vortex_rows.into_par_iter())
            .enumerate()
            .for_each_init(Scratch::default, |scratch, (i, (row, v))| {
                if wants(i) {
                    layout.fill_row(i, row, v, only, scratch);
                }
            });
        return;
    }
    let mut scratch = Scratch::default();
    let mut none: [f64; 0] = [];
    for i in 0..size {
        if !wants(i) {
            continue;
        }
        let row = &mut matrix[i * size..(i + 1) * size];
        let v = if vortex_width > 0 {
            &mut vortex[i * vortex_width..(i + 1) * vortex_width]
        } else {
            &mut none[..]
        };
        layout.fill_row(i, row, v, only, &mut scratch);
    }
}

/// The full row-major matrix of `layout` and its source-vortex columns (empty for the other
/// methods).
pub fn assemble_rows(layout: &Layout) -> (Vec<f64>, Vec<f64>) {
    let size = layout.size;
    let mut matrix = vec![0.0; size * size];
    let mut vortex = if layout.method == Method::SourceVortex {
        vec![0.0; size * layout.bodies()]
    } else {
        Vec::new()
    };
    fill_rows(layout, &mut matrix, &mut vortex, None, None);
    (matrix, vortex)
}

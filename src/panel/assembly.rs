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
//! The per-method row kernels (one control point against one body's panels) and their scratch
//! buffers are in [`row_kernel`](super::row_kernel); this file keeps the layout, what each row
//! states and the fill loops.

use super::body::Body;
use super::elements;
use super::row_kernel::{self, BodyGeometry, segment};
use super::solver::Method;
use glam::DVec2;

pub use super::row_kernel::Scratch;

/// Reusable buffers of [`Layout::column`].
#[derive(Debug, Default)]
pub struct ColumnScratch {
    controls: super::row_kernel::Controls,
    special: Vec<usize>,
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
                body,
                local,
                control,
                normal,
            } => self.fill_panel_row(
                Some((body, local)),
                control,
                normal,
                row,
                vortex,
                only,
                scratch,
            ),
        }
    }

    /// Fill `row_u` and `row_v` (length [`Layout::size`]) with the velocity (its `x` and `y`
    /// components) that every unknown induces per unit strength at the field point `p` (on no
    /// panel); with `only` just the columns of the marked bodies. The rows
    /// [`Layout::fill_row`]'s kernels give with the normals `(1, 0)` and `(0, 1)`, for half their
    /// `ln` and `atan2` work.
    pub fn fill_velocity(
        &self,
        p: DVec2,
        row_u: &mut [f64],
        row_v: &mut [f64],
        only: Option<&[bool]>,
        scratch: &mut Scratch,
    ) {
        // Both components' per-panel coefficients side by side.
        scratch.reserve(2 * self.max_vertices);
        for (b, g) in self.geometry.iter().enumerate() {
            if only.is_some_and(|mask| !mask[b]) {
                continue;
            }
            let range = self.offsets[b]..self.offsets[b] + self.counts[b];
            row_kernel::segment_velocity(
                self.method,
                g,
                p,
                &mut row_u[range.clone()],
                &mut row_v[range],
                scratch,
            );
            if self.method.has_body_unknowns() {
                let velocity = elements::point_source(p, g.interior, 1.0).0;
                row_u[self.panels + b] = velocity.x;
                row_v[self.panels + b] = velocity.y;
            }
        }
    }

    /// The panel-row part of [`Layout::fill_row`]: `own` is the row's `(body, local panel)`.
    #[allow(clippy::too_many_arguments)]
    fn fill_panel_row(
        &self,
        own: Option<(usize, usize)>,
        control: DVec2,
        normal: DVec2,
        row: &mut [f64],
        vortex: &mut [f64],
        only: Option<&[bool]>,
        scratch: &mut Scratch,
    ) {
        for (b, g) in self.geometry.iter().enumerate() {
            if only.is_some_and(|mask| !mask[b]) {
                continue;
            }
            let own_panel = own.and_then(|(ob, local)| (ob == b).then_some(local));
            let offset = self.offsets[b];
            let m = self.counts[b];
            let out = &mut row[offset..offset + m];
            let vortex_entry = segment(self.method, g, control, normal, own_panel, out, scratch);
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

    /// The body and local index of unknown `j` (`local == counts[body]` for a body's extra
    /// unknown).
    pub fn column_owner(&self, j: usize) -> (usize, usize) {
        if j >= self.panels {
            let b = j - self.panels;
            return (b, self.counts[b]);
        }
        let b = self.offsets.partition_point(|&o| o <= j) - 1;
        (b, j - self.offsets[b])
    }

    /// Entry `(i, j)` of the matrix: the value [`Layout::fill_row`] writes there, computed alone
    /// (for compressed solvers that sample single columns).
    pub fn entry(&self, i: usize, j: usize) -> f64 {
        let (b, k) = self.column_owner(j);
        let extra = k == self.counts[b];
        match self.rows[i] {
            RowKind::Circulation { body } => {
                if body != b || extra {
                    0.0
                } else {
                    let g = &self.geometry[b];
                    let m = self.counts[b];
                    match self.method {
                        Method::LinearVortex => 0.5 * (g.len[(k + m - 1) % m] + g.len[k]),
                        _ => 1.0,
                    }
                }
            }
            RowKind::Panel {
                body,
                local,
                control,
                normal,
            } => {
                let g = &self.geometry[b];
                if extra {
                    elements::point_source(control, g.interior, 1.0)
                        .0
                        .dot(normal)
                } else {
                    let own = (body == b).then_some(local);
                    row_kernel::entry(self.method, g, control, normal, own, k)
                }
            }
        }
    }

    /// Column `j` at the rows `rows`, written to `out`: the values [`Layout::entry`] gives, many
    /// rows at a time (vectorised; the rows on the column's own panels and circulation rows one
    /// by one).
    pub fn column(&self, j: usize, rows: &[usize], out: &mut [f64], scratch: &mut ColumnScratch) {
        let (b, k) = self.column_owner(j);
        let controls = &mut scratch.controls;
        controls.clear();
        scratch.special.clear();
        for (r, &i) in rows.iter().enumerate() {
            match self.rows[i] {
                RowKind::Panel {
                    body,
                    local,
                    control,
                    normal,
                } => {
                    let m = self.counts[b];
                    if body == b && k < m && (local == k || (local + 1) % m == k) {
                        scratch.special.push(r);
                    }
                    controls.push(control, normal);
                }
                RowKind::Circulation { .. } => {
                    scratch.special.push(r);
                    // Placeholder geometry: the entry is set one by one below.
                    controls.push(DVec2::new(1e3, 1e3), DVec2::X);
                }
            }
        }
        let g = &self.geometry[b];
        if k == self.counts[b] {
            for (r, o) in out.iter_mut().enumerate() {
                let c = DVec2::new(controls.cx[r], controls.cy[r]);
                let n = DVec2::new(controls.nx[r], controls.ny[r]);
                *o = elements::point_source(c, g.interior, 1.0).0.dot(n);
            }
        } else {
            row_kernel::column(self.method, g, k, controls, out);
        }
        for &r in &scratch.special {
            out[r] = self.entry(rows[r], j);
        }
    }

    /// Control point and outward normal of row `i` (`None` for a circulation row).
    pub fn row_control(&self, i: usize) -> Option<(DVec2, DVec2)> {
        match self.rows[i] {
            RowKind::Panel {
                control, normal, ..
            } => Some((control, normal)),
            RowKind::Circulation { .. } => None,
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

/// The source-vortex columns alone (`size x bodies`, row-major): the normal velocity of each
/// body's unit vortex sheet at every control point (the right-hand side's circulation terms),
/// for a solver that assembles no matrix. Costs a full pass of the kernels.
pub fn vortex_columns(layout: &Layout) -> Vec<f64> {
    let (size, nb) = (layout.size, layout.bodies());
    let mut vortex = vec![0.0; size * nb];
    let mut row = vec![0.0; size];
    let mut scratch = Scratch::default();
    for (i, v) in vortex.chunks_mut(nb.max(1)).enumerate() {
        layout.fill_row(i, &mut row, v, None, &mut scratch);
    }
    vortex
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry;

    /// A 23-gon and a quadrilateral: the shapes the entry and velocity tests fill.
    fn two_bodies() -> Vec<Body> {
        vec![
            Body {
                name: "a".into(),
                sources: Vec::new(),
                interior: DVec2::new(0.1, 0.0),
                contour: geometry::circle_polygon(DVec2::new(0.1, 0.0), 0.3, 23, 0.1),
            },
            Body {
                name: "b".into(),
                sources: Vec::new(),
                interior: DVec2::new(1.0, 0.5),
                contour: vec![
                    DVec2::new(0.8, 0.3),
                    DVec2::new(1.2, 0.35),
                    DVec2::new(1.15, 0.7),
                    DVec2::new(0.85, 0.65),
                ],
            },
        ]
    }

    /// The velocity rows at a field point are the normal-velocity rows along `x` and `y`, for
    /// every method and with a mask (the shared vertex pass changes no value).
    #[test]
    fn velocity_rows_are_the_normal_rows_along_x_and_y() {
        let bodies = two_bodies();
        for method in Method::ALL {
            let layout = Layout::new(method, &bodies);
            let n = layout.size();
            let mut scratch = Scratch::default();
            scratch.reserve(layout.max_vertices);
            for (p, only) in [
                (DVec2::new(0.55, 0.9), None),
                (DVec2::new(-0.7, -0.2), Some(&[false, true][..])),
                (DVec2::new(1.0, 0.5), Some(&[true, false][..])),
            ] {
                let (mut u, mut v) = (vec![7.0; n], vec![7.0; n]);
                layout.fill_velocity(p, &mut u, &mut v, only, &mut scratch);
                for (normal, got) in [(DVec2::X, &u), (DVec2::Y, &v)] {
                    let mut row = vec![7.0; n];
                    let mut vortex = vec![0.0; layout.bodies()];
                    layout.fill_panel_row(
                        None,
                        p,
                        normal,
                        &mut row,
                        &mut vortex,
                        only,
                        &mut scratch,
                    );
                    assert!(row.iter().any(|&x| x != 7.0 && x != 0.0));
                    assert_eq!(got, &row, "{}: at {p} along {normal}", method.name());
                }
            }
        }
    }

    #[test]
    fn single_entries_are_the_filled_rows_bit_for_bit() {
        let bodies = two_bodies();
        for method in Method::ALL {
            let layout = Layout::new(method, &bodies);
            let n = layout.size();
            let (matrix, _) = assemble_rows(&layout);
            let rows: Vec<usize> = (0..n).collect();
            let mut column = vec![0.0; n];
            let mut scratch = ColumnScratch::default();
            for j in 0..n {
                layout.column(j, &rows, &mut column, &mut scratch);
                for i in 0..n {
                    assert_eq!(
                        column[i].to_bits(),
                        matrix[i * n + j].to_bits(),
                        "{}: column ({i}, {j})",
                        method.name()
                    );
                }
            }
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(
                        layout.entry(i, j).to_bits(),
                        matrix[i * n + j].to_bits(),
                        "{}: ({i}, {j})",
                        method.name()
                    );
                }
            }
        }
    }
}

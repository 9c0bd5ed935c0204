//! Drag re-plans whose cost follows the moving body: the Schur-complement path.
//!
//! Split the unknowns into the moving bodies' (`m`) and the static ones (`F`). The static block
//! `A_FF` does not change while only `m` moves, so it is factorised once, when the drag starts.
//! Each step then needs only the moving bodies' couplings (their rows `A_mF`, `A_mm` and columns
//! `A_Fm`, refilled by the caller or here) and the small Schur complement
//! `S = A_mm - A_mF A_FF^-1 A_Fm`.
//!
//! `A_FF^-1 A_Fm` would cost a static solve per moving unknown. Instead the couplings pass through
//! expansions about the drag's centre ([`expansion`](super::expansion)): static bodies within
//! `r_out` of it (the near set) couple exactly, the others through the moving bodies' multipole
//! (`A_sm ~ E M`) and their own local series at the moving rows (`A_ms ~ L F`). With
//! `U = [I_near; E]`, `V = [I_near, F]` and `W = A_FF^-1 U`, `K = V W` (both built once per frame),
//! `S ~ A_mm - [A_mn, L] K [A_nm; M]`: the cost of a step is the refill plus a few small products,
//! not a solve per unknown. A step's solution is checked against the exact couplings (the static
//! rows' residual is exactly the expansion's error on the moving unknowns' field, the moving rows'
//! is computed outright) and refined with one static solve per sweep until it meets
//! [`RESIDUAL_BOUND`](super::planner::RESIDUAL_BOUND); it is refused otherwise (the planner then
//! falls back to GMRES or a factorisation).
//!
//! The frame is re-centred (a new `W` and `K`, not a new factorisation) when a moving body leaves
//! its inner disc.

use super::assembly::{Layout, Scratch};
use super::body::Body;
use super::dense::DenseLu;
use super::expansion::Frame;
use super::gmres::norm;
use super::hodlr::Hodlr;
use super::planner::RESIDUAL_BOUND;
use super::static_block::{SolveCache, StaticSolver};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use glam::DVec2;

/// How far the frame's inner disc reaches beyond the moving bodies, relative to their radius
/// (at least two panel lengths): the drag distance before the frame is re-centred.
const MARGIN: f64 = 0.3;
/// `r_in / r_out` of a frame: static bodies closer than `r_out` couple exactly.
const RATIO: f64 = 0.5;
/// Refinement sweeps (static solves) a step may spend.
const MAX_SWEEPS: usize = 4;
/// Rows from which the couplings are filled on two threads (natively).
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_ROWS: usize = 192;

/// Why the Schur path did not solve a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// No frame separates the moving bodies from enough of the static ones (radii too close).
    NoFrame,
    /// The exact residual missed the bound after [`MAX_SWEEPS`] sweeps.
    NotConverged,
    /// A value was not finite.
    NonFinite,
}

impl Refusal {
    /// Short name for read-outs.
    pub fn name(self) -> &'static str {
        match self {
            Refusal::NoFrame => "no expansion frame",
            Refusal::NotConverged => "refinement did not converge",
            Refusal::NonFinite => "non-finite value",
        }
    }
}

/// What a Schur solve did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SchurReport {
    /// Static solves spent (one per sweep).
    pub sweeps: usize,
    /// Final relative residual `||b - A x|| / ||b||`.
    pub relative_residual: f64,
}

/// A frame and what depends on it.
struct Expansion {
    frame: Frame,
    /// Layout indices of the near static unknowns (their rows are the same indices).
    near: Vec<usize>,
    /// Layout indices of the far static panel rows, and their multipole basis (row-major,
    /// `far_rows x width`).
    far_rows: Vec<usize>,
    far_basis: Vec<f64>,
    /// `W = A_FF^-1 U` (`n_F x c`) and `K = V W` (`c x c`), `c = near + width`.
    w: Mat<f64>,
    k: Mat<f64>,
}

impl Expansion {
    fn columns(&self) -> usize {
        self.near.len() + self.frame.width()
    }
}

/// The moving bodies' couplings and the Schur complement of the current geometry.
struct Step {
    /// Full rows of the moving unknowns (`n_m x N`, row-major).
    rows: Vec<f64>,
    /// The moving unknowns' columns of every row (`N x n_m`, row-major).
    cols: Vec<f64>,
    /// `Z = [A_nm; M]` (`c x n_m`).
    z: Mat<f64>,
    /// LU of the approximate Schur complement.
    s: DenseLu,
}

/// A drag in progress: the static block's factorisation and the current step.
pub(crate) struct SchurDrag {
    /// Moving bodies, ascending, and as a mask over bodies.
    moving: Vec<usize>,
    mask: Vec<bool>,
    /// Layout indices of the moving and of the static unknowns, ascending.
    m_idx: Vec<usize>,
    f_idx: Vec<usize>,
    /// Position of each layout index in `f_idx` (`usize::MAX` for a moving one).
    f_pos: Vec<usize>,
    /// The static bodies the factorisation holds (the moving ones' entries unused).
    statics: Vec<Body>,
    solver: StaticSolver,
    expansion: Option<Expansion>,
    step: Option<Step>,
    /// Frames built so far (the first included).
    pub(crate) frames: usize,
    /// The last static right-hand side and its solve `A_FF^-1 b_F`.
    static_cache: SolveCache,
}

/// `y = A x` for a row-major `rows x x.len()` block.
fn block_product(a: &[f64], x: &[f64], out: &mut [f64]) {
    let n = x.len();
    for (o, row) in out.iter_mut().zip(a.chunks_exact(n.max(1))) {
        *o = row.iter().zip(x).map(|(p, q)| p * q).sum();
    }
}

impl SchurDrag {
    /// Start a drag of the bodies `moving` on the geometry of `layout` and `bodies`, factorising
    /// the static block of the row-major `matrix` (which must be that geometry's).
    pub(crate) fn dense(
        layout: &Layout,
        bodies: &[Body],
        moving: &[usize],
        matrix: &[f64],
    ) -> Self {
        let (_, f_idx, _, _) = Self::split(layout, moving);
        let solver = StaticSolver::Dense(DenseLu::factor_block(matrix, layout.size(), &f_idx));
        Self::with_solver(layout, bodies, moving, solver)
    }

    /// Start a drag of the bodies `moving` on the geometry of `layout` and `bodies`, whose
    /// whole system `full` factorises hierarchically (the static block is solved through it,
    /// [`StaticSolver::hierarchical`]).
    pub(crate) fn hierarchical(
        layout: &Layout,
        bodies: &[Body],
        moving: &[usize],
        full: Hodlr,
    ) -> Self {
        let (m_idx, f_idx, _, _) = Self::split(layout, moving);
        let solver = StaticSolver::hierarchical(full, m_idx, f_idx);
        Self::with_solver(layout, bodies, moving, solver)
    }

    fn with_solver(
        layout: &Layout,
        bodies: &[Body],
        moving: &[usize],
        solver: StaticSolver,
    ) -> Self {
        let (m_idx, f_idx, f_pos, mask) = Self::split(layout, moving);
        SchurDrag {
            moving: moving.to_vec(),
            mask,
            m_idx,
            f_idx,
            f_pos,
            statics: bodies.to_vec(),
            solver,
            expansion: None,
            step: None,
            frames: 0,
            static_cache: SolveCache::default(),
        }
    }

    /// Layout indices of the moving and of the static unknowns, each static one's position
    /// among them (`usize::MAX` for a moving one), and the moving bodies as a mask.
    pub(crate) fn split(
        layout: &Layout,
        moving: &[usize],
    ) -> (Vec<usize>, Vec<usize>, Vec<usize>, Vec<bool>) {
        let size = layout.size();
        let mut mask = vec![false; layout.bodies()];
        for &b in moving {
            mask[b] = true;
        }
        let mut is_m = vec![false; size];
        for &b in moving {
            for i in layout.body_indices(b) {
                is_m[i] = true;
            }
        }
        let m_idx: Vec<usize> = (0..size).filter(|&i| is_m[i]).collect();
        let f_idx: Vec<usize> = (0..size).filter(|&i| !is_m[i]).collect();
        let mut f_pos = vec![usize::MAX; size];
        for (p, &i) in f_idx.iter().enumerate() {
            f_pos[i] = p;
        }
        (m_idx, f_idx, f_pos, mask)
    }

    /// The whole system's factorisation a hierarchical drag works through (the drag ends).
    pub(crate) fn into_base(self) -> Option<Hodlr> {
        self.solver.take_base()
    }

    /// The moving bodies.
    pub(crate) fn moving(&self) -> &[usize] {
        &self.moving
    }

    /// Whether this drag can solve `bodies`: the same bodies, only the moving ones changed.
    pub(crate) fn covers(&self, bodies: &[Body]) -> bool {
        bodies.len() == self.statics.len()
            && bodies
                .iter()
                .zip(&self.statics)
                .enumerate()
                .all(|(b, (new, old))| {
                    if self.mask[b] {
                        new.contour.len() == old.contour.len()
                    } else {
                        new == old
                    }
                })
    }

    /// Unknowns of the moving bodies.
    pub(crate) fn moving_unknowns(&self) -> usize {
        self.m_idx.len()
    }

    /// Whether the prepared step is for exactly `bodies`.
    pub(crate) fn current(&self, bodies: &[Body]) -> bool {
        self.step.is_some() && bodies == self.statics.as_slice()
    }

    /// Prepare the step for the moving bodies' geometry in `bodies`, with their couplings read
    /// from the row-major `matrix` (already refilled for that geometry).
    pub(crate) fn step(
        &mut self,
        layout: &Layout,
        bodies: &[Body],
        matrix: &[f64],
    ) -> Result<(), Refusal> {
        let size = layout.size();
        let nm = self.m_idx.len();
        let mut rows = Vec::with_capacity(nm * size);
        for &i in &self.m_idx {
            rows.extend_from_slice(&matrix[i * size..(i + 1) * size]);
        }
        let mut cols = Vec::with_capacity(size * nm);
        for i in 0..size {
            let row = &matrix[i * size..(i + 1) * size];
            cols.extend(self.m_idx.iter().map(|&j| row[j]));
        }
        self.step_with(layout, bodies, rows, cols)
    }

    /// Prepare the step, computing the moving bodies' couplings with the row kernels (for a
    /// solver that keeps no matrix). Also refreshes the moving bodies' entries of the row-major
    /// source-vortex `vortex` (`size x bodies`; empty for the other methods).
    pub(crate) fn step_computed(
        &mut self,
        layout: &Layout,
        bodies: &[Body],
        vortex: &mut [f64],
    ) -> Result<(), Refusal> {
        let (rows, cols) = self.couplings(layout, vortex);
        self.step_with(layout, bodies, rows, cols)
    }

    /// The moving unknowns' rows and columns from the kernels.
    fn couplings(&self, layout: &Layout, vortex: &mut [f64]) -> (Vec<f64>, Vec<f64>) {
        let size = layout.size();
        let nm = self.m_idx.len();
        let nb = layout.bodies();
        let vw = if vortex.is_empty() { 0 } else { nb };
        let mut is_m = vec![false; size];
        for &i in &self.m_idx {
            is_m[i] = true;
        }
        let mut rows = vec![0.0; nm * size];
        let mut cols = vec![0.0; size * nm];
        let fill = |i: usize,
                    out_cols: &mut [f64],
                    vrow: &mut [f64],
                    full: &mut [f64],
                    scratch: &mut Scratch| {
            if is_m[i] {
                layout.fill_row(i, full, vrow, None, scratch);
            } else {
                for &j in &self.m_idx {
                    full[j] = 0.0;
                }
                layout.fill_row(i, full, vrow, Some(&self.mask), scratch);
            }
            for (o, &j) in out_cols.iter_mut().zip(&self.m_idx) {
                *o = full[j];
            }
        };
        let mut none: [f64; 0] = [];
        #[cfg(not(target_arch = "wasm32"))]
        if size >= PARALLEL_ROWS {
            use rayon::prelude::*;
            let vrows: Vec<&mut [f64]> = if vw > 0 {
                vortex.chunks_mut(vw).collect()
            } else {
                (0..size).map(|_| -> &mut [f64] { &mut [] }).collect()
            };
            cols.par_chunks_mut(nm.max(1))
                .zip(vrows.into_par_iter())
                .enumerate()
                .for_each_init(
                    || (vec![0.0; size], Scratch::default()),
                    |(full, scratch), (i, (c, v))| fill(i, c, v, full, scratch),
                );
            rows.par_chunks_mut(size.max(1))
                .zip(self.m_idx.par_iter())
                .for_each_init(Scratch::default, |scratch, (row, &i)| {
                    let mut dummy = vec![0.0; vw];
                    layout.fill_row(i, row, &mut dummy, None, scratch);
                });
            return (rows, cols);
        }
        let mut full = vec![0.0; size];
        let mut scratch = Scratch::default();
        for i in 0..size {
            let v = if vw > 0 {
                &mut vortex[i * vw..(i + 1) * vw]
            } else {
                &mut none[..]
            };
            fill(
                i,
                &mut cols[i * nm..(i + 1) * nm],
                v,
                &mut full,
                &mut scratch,
            );
        }
        let mut dummy = vec![0.0; vw];
        for (r, &i) in self.m_idx.iter().enumerate() {
            layout.fill_row(
                i,
                &mut rows[r * size..(r + 1) * size],
                &mut dummy,
                None,
                &mut scratch,
            );
        }
        (rows, cols)
    }

    fn step_with(
        &mut self,
        layout: &Layout,
        bodies: &[Body],
        rows: Vec<f64>,
        cols: Vec<f64>,
    ) -> Result<(), Refusal> {
        self.step = None;
        for (b, body) in bodies.iter().enumerate() {
            if self.mask[b] {
                self.statics[b] = body.clone();
            }
        }
        let inside = self.expansion.as_ref().is_some_and(|e| {
            self.moving_points(bodies)
                .all(|p| p.distance(e.frame.centre) <= e.frame.r_in)
        });
        if !inside {
            self.expansion = Some(self.reframe(layout, bodies)?);
            self.frames += 1;
        }
        let Some(e) = &self.expansion else {
            return Err(Refusal::NoFrame);
        };
        let size = layout.size();
        let nm = self.m_idx.len();
        let width = e.frame.width();
        let c = e.columns();
        let nn = e.near.len();
        let moments = e.frame.multipole(layout, &self.mask, &self.m_idx);
        let mut z = Mat::<f64>::zeros(c, nm);
        for (k, &i) in e.near.iter().enumerate() {
            for j in 0..nm {
                z[(k, j)] = cols[i * nm + j];
            }
        }
        for r in 0..width {
            for j in 0..nm {
                z[(nn + r, j)] = moments[r * nm + j];
            }
        }
        let mut y = Mat::<f64>::zeros(nm, c);
        let mut basis = vec![0.0; width];
        for (r, &i) in self.m_idx.iter().enumerate() {
            let row = &rows[r * size..(r + 1) * size];
            for (k, &j) in e.near.iter().enumerate() {
                y[(r, k)] = row[j];
            }
            if let Some((p, n)) = layout.row_control(i) {
                e.frame.local_row(p, n, &mut basis);
                for (q, &v) in basis.iter().enumerate() {
                    y[(r, nn + q)] = v;
                }
            }
        }
        let mut kz = Mat::<f64>::zeros(c, nm);
        matmul(
            kz.as_mut(),
            Accum::Replace,
            e.k.as_ref(),
            z.as_ref(),
            1.0,
            Par::Seq,
        );
        let mut s = Mat::<f64>::zeros(nm, nm);
        for r in 0..nm {
            let row = &rows[r * size..(r + 1) * size];
            for (q, &j) in self.m_idx.iter().enumerate() {
                s[(r, q)] = row[j];
            }
        }
        matmul(
            s.as_mut(),
            Accum::Add,
            y.as_ref(),
            kz.as_ref(),
            -1.0,
            Par::Seq,
        );
        let mut s_rows = Vec::with_capacity(nm * nm);
        for r in 0..nm {
            for q in 0..nm {
                s_rows.push(s[(r, q)]);
            }
        }
        if s_rows.iter().any(|v| !v.is_finite()) {
            return Err(Refusal::NonFinite);
        }
        self.step = Some(Step {
            rows,
            cols,
            z,
            s: DenseLu::factor_rows(s_rows, nm),
        });
        Ok(())
    }

    /// Every vertex and interior point of the moving bodies.
    fn moving_points<'a>(&'a self, bodies: &'a [Body]) -> impl Iterator<Item = DVec2> + 'a {
        self.moving.iter().flat_map(move |&b| {
            bodies[b]
                .contour
                .iter()
                .copied()
                .chain([bodies[b].interior])
        })
    }

    /// A frame about the moving bodies' current place, its near set, `W` and `K`.
    fn reframe(&self, layout: &Layout, bodies: &[Body]) -> Result<Expansion, Refusal> {
        let (lo, hi) = self.moving_points(bodies).fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p), hi.max(p)),
        );
        let centre = 0.5 * (lo + hi);
        let radius = self
            .moving_points(bodies)
            .map(|p| p.distance(centre))
            .fold(0.0, f64::max);
        let panel = self
            .moving
            .iter()
            .flat_map(|&b| (0..bodies[b].panel_count()).map(move |k| bodies[b].panel(k)))
            .map(|(a, b)| a.distance(b))
            .fold(0.0, f64::max);
        let r_in = radius + (MARGIN * radius).max(2.0 * panel);
        let r_out = r_in / RATIO;
        let frame = Frame::new(centre, r_in, r_out).ok_or(Refusal::NoFrame)?;
        let mut near_mask = vec![false; bodies.len()];
        let mut far_mask = vec![false; bodies.len()];
        for (b, body) in bodies.iter().enumerate() {
            if self.mask[b] {
                continue;
            }
            let close = (0..body.panel_count()).any(|k| {
                let (a, q) = body.panel(k);
                crate::geometry::closest_on_segment(centre, a, q).distance(centre) < r_out
            });
            if close {
                near_mask[b] = true;
            } else {
                far_mask[b] = true;
            }
        }
        let near: Vec<usize> = (0..bodies.len())
            .filter(|&b| near_mask[b])
            .flat_map(|b| layout.body_indices(b))
            .collect();
        let far_unknowns: Vec<usize> = (0..bodies.len())
            .filter(|&b| far_mask[b])
            .flat_map(|b| layout.body_indices(b))
            .collect();
        let width = frame.width();
        let mut far_rows = Vec::new();
        let mut far_basis = Vec::new();
        let mut basis = vec![0.0; width];
        for &i in &far_unknowns {
            if let Some((p, n)) = layout.row_control(i) {
                frame.multipole_row(p, n, &mut basis);
                far_rows.push(i);
                far_basis.extend_from_slice(&basis);
            }
        }
        let nf = self.f_idx.len();
        let c = near.len() + width;
        // U: unit columns at the near unknowns, the multipole basis on the far rows.
        let mut u = vec![0.0; nf * c];
        for (k, &i) in near.iter().enumerate() {
            u[k * nf + self.f_pos[i]] = 1.0;
        }
        for (r, &i) in far_rows.iter().enumerate() {
            let p = self.f_pos[i];
            for q in 0..width {
                u[(near.len() + q) * nf + p] = far_basis[r * width + q];
            }
        }
        self.solver.solve_columns(&mut u, c);
        if u.iter().any(|v| !v.is_finite()) {
            return Err(Refusal::NonFinite);
        }
        let w = Mat::from_fn(nf, c, |i, j| u[j * nf + i]);
        // K = V W: the near rows of W, and the far unknowns' local series applied to theirs.
        let local = frame.local(layout, &far_mask, &far_unknowns);
        let nfar = far_unknowns.len();
        let lmat = Mat::from_fn(width, nfar, |r, j| local[r * nfar + j]);
        let wfar = Mat::from_fn(nfar, c, |r, j| w[(self.f_pos[far_unknowns[r]], j)]);
        let mut k = Mat::<f64>::zeros(c, c);
        for (r, &i) in near.iter().enumerate() {
            for j in 0..c {
                k[(r, j)] = w[(self.f_pos[i], j)];
            }
        }
        matmul(
            k.as_mut().subrows_mut(near.len(), width),
            Accum::Replace,
            lmat.as_ref(),
            wfar.as_ref(),
            1.0,
            Par::Seq,
        );
        Ok(Expansion {
            frame,
            near,
            far_rows,
            far_basis,
            w,
            k,
        })
    }

    /// Solve the current geometry for the right-hand side `rhs` (layout order).
    pub(crate) fn solve(&self, rhs: &[f64]) -> Result<(Vec<f64>, SchurReport), Refusal> {
        let (Some(step), Some(e)) = (&self.step, &self.expansion) else {
            return Err(Refusal::NoFrame);
        };
        let size = rhs.len();
        let nm = self.m_idx.len();
        let nf = self.f_idx.len();
        let nn = e.near.len();
        let c = e.columns();
        let width = e.frame.width();
        let b_norm = norm(rhs);
        let mut x = vec![0.0; size];
        if b_norm == 0.0 {
            return Ok((x, SchurReport::default()));
        }
        // The right-hand side of the current sweep, split.
        let mut r_f: Vec<f64> = self.f_idx.iter().map(|&i| rhs[i]).collect();
        let mut r_m: Vec<f64> = self.m_idx.iter().map(|&i| rhs[i]).collect();
        let mut report = SchurReport::default();
        let mut full = vec![0.0; size];
        let mut t = vec![0.0; c];
        let mut dm = vec![0.0; nm];
        let mut g = vec![0.0; nm];
        while report.sweeps < MAX_SWEEPS {
            report.sweeps += 1;
            // y = A_FF^-1 r_F, laid out over all unknowns (zero at the moving ones). The static
            // rows' right-hand side rarely changes during a drag: the first sweep's solve is
            // kept for the next step.
            let mut y = if report.sweeps == 1 {
                self.static_cache.solve(&r_f, |y| self.solver.solve(y))
            } else {
                let mut y = r_f.clone();
                self.solver.solve(&mut y);
                y
            };
            full.iter_mut().for_each(|v| *v = 0.0);
            for (p, &i) in self.f_idx.iter().enumerate() {
                full[i] = y[p];
            }
            block_product(&step.rows, &full, &mut g);
            for (gi, ri) in g.iter_mut().zip(&r_m) {
                *gi = ri - *gi;
            }
            dm.copy_from_slice(&g);
            step.s.solve(&mut dm);
            // t = Z dm; dF = y - W t.
            matmul(
                MatMut::from_column_major_slice_mut(&mut t, c, 1),
                Accum::Replace,
                step.z.as_ref(),
                MatRef::from_column_major_slice(&dm, nm, 1),
                1.0,
                Par::Seq,
            );
            matmul(
                MatMut::from_column_major_slice_mut(&mut y, nf, 1),
                Accum::Add,
                e.w.as_ref(),
                MatRef::from_column_major_slice(&t, c, 1),
                -1.0,
                Par::Seq,
            );
            for (p, &i) in self.f_idx.iter().enumerate() {
                x[i] += y[p];
            }
            for (q, &i) in self.m_idx.iter().enumerate() {
                x[i] += dm[q];
            }
            if x.iter().any(|v| !v.is_finite()) {
                return Err(Refusal::NonFinite);
            }
            // Static rows: near ones are exact; far ones miss by the multipole's error on the
            // moving unknowns' field, E t - A_sm dm.
            r_f.iter_mut().for_each(|v| *v = 0.0);
            for (r, &i) in e.far_rows.iter().enumerate() {
                let series: f64 = (0..width)
                    .map(|q| e.far_basis[r * width + q] * t[nn + q])
                    .sum();
                let exact: f64 = step.cols[i * nm..(i + 1) * nm]
                    .iter()
                    .zip(&dm)
                    .map(|(a, d)| a * d)
                    .sum();
                r_f[self.f_pos[i]] = series - exact;
            }
            // Moving rows: b_m - A_m x, outright.
            block_product(&step.rows, &x, &mut g);
            for (q, &i) in self.m_idx.iter().enumerate() {
                r_m[q] = rhs[i] - g[q];
            }
            let residual = (norm(&r_f).powi(2) + norm(&r_m).powi(2)).sqrt() / b_norm;
            report.relative_residual = residual;
            if residual <= RESIDUAL_BOUND {
                return Ok((x, report));
            }
            if !residual.is_finite() {
                return Err(Refusal::NonFinite);
            }
        }
        Err(Refusal::NotConverged)
    }
}

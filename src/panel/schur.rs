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
//! falls back to GMRES or a factorisation). Where the couplings come from the kernels (no kept
//! matrix, above the dense sizes), the far static rows are checked where the multipole is
//! weakest, the rows nearest the frame, and a few spread over the rest, as the far drag does
//! ([`far_drag`](super::far_drag)): the columns of the other far rows are never computed, half
//! a step's kernel work.
//!
//! The frame is re-centred (a new `W` and `K`, not a new factorisation) when a moving body leaves
//! its inner disc. A new frame leaves room for two steps of the drag's last stride and leads the
//! bodies along it by half that room, so a steady drag builds one every three steps; the near
//! columns of `W` (those of `A_FF^-1` itself) do not depend on the frame and are kept across
//! frames, so a new frame solves only its multipole columns and the near bodies it newly reaches.
//!
//! The static bodies are fixed for the drag, not the moving ones: a geometry is any in which every
//! static body still stands, in order, whatever the others (a dragged body merged with a
//! neighbour into one contour, a new body). Where a static body is gone (merged, or changed), the
//! drag narrows to the rest on the same whole-system factorisation, and widens back to the old
//! static set, solver, frame and columns, when it stands again.

use super::assembly::{Layout, Scratch};
use super::body::Body;
use super::dense::DenseLu;
use super::expansion::{Frame, spot_rows};
use super::gmres::norm;
use super::hodlr::Hodlr;
use super::planner::RESIDUAL_BOUND;
use super::static_block::{SolveCache, StaticSolver};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use glam::DVec2;
use std::sync::Arc;

/// How far the frame's inner disc reaches beyond the moving bodies, relative to their radius
/// (at least two panel lengths): the least drag distance before the frame is re-centred.
const MARGIN: f64 = 0.3;
/// A new frame's room as a multiple of the drag's last step, so that a steady drag crosses
/// `1.5 STEP_ROOM` steps per frame (the centre leads the bodies by half the room): a frame
/// costs a static solve per column, a step only the couplings.
const STEP_ROOM: f64 = 2.0;
/// The room's cap, relative to the moving bodies' radius: a fling's long step must not pull
/// half the scene into the near set.
const MAX_ROOM: f64 = 2.0;
/// Entries (`f64`) of the static block's inverse columns kept across frames (16 MB).
const NEAR_CACHE_ENTRIES: usize = 1 << 21;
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
    /// A static body of the drag changed or is gone.
    StaticChanged,
}

impl Refusal {
    /// Short name for read-outs.
    pub fn name(self) -> &'static str {
        match self {
            Refusal::NoFrame => "no expansion frame",
            Refusal::NotConverged => "refinement did not converge",
            Refusal::NonFinite => "non-finite value",
            Refusal::StaticChanged => "a static body changed",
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

/// A frame and what depends on it. Static unknowns are named by their position among the
/// static ones (in `f_idx`), which the moving bodies' unknowns changing in number or place do not
/// change.
struct Expansion {
    frame: Frame,
    /// Positions of the near static unknowns (their rows are the same).
    near: Vec<usize>,
    /// Positions of the far static panel rows, and their multipole basis (row-major,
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
    /// The moving unknowns' columns of every row (`N x n_m`, row-major), or of the near, the
    /// moving and the checked far rows (the others zero).
    cols: Vec<f64>,
    /// The far rows whose columns are computed, as positions in the frame's far rows (`None`:
    /// all). Their residual stands for the others', as in the far drag: the multipole's error
    /// is largest at the rows nearest the frame.
    far_checked: Option<Vec<usize>>,
    /// `Z = [A_nm; M]` (`c x n_m`).
    z: Mat<f64>,
    /// LU of the approximate Schur complement.
    s: DenseLu,
}

/// A drag in progress: the static block's factorisation and the current step.
///
/// The static bodies are fixed for the drag; every other body of a geometry moves, however many
/// there are and whatever their panels. So a dragged body that merges with a static one (their
/// inflated contours touch) is a new geometry the drag [narrows](SchurDrag::narrowed) to, on
/// the same whole-system factorisation, not a new factorisation.
pub(crate) struct SchurDrag {
    /// The static bodies, in their order: the block the solver holds.
    fixed: Vec<Body>,
    /// Where the hierarchical solver's factorisation came from: its geometry and each static
    /// body's index there (empty for a dense drag, which cannot narrow).
    base: Vec<Body>,
    fixed_in_base: Vec<usize>,
    /// The split of the last geometry prepared (the drag's first before any step): moving
    /// bodies ascending and as a mask over bodies.
    moving: Vec<usize>,
    mask: Vec<bool>,
    /// Layout indices of the moving and of the static unknowns, ascending.
    m_idx: Vec<usize>,
    f_idx: Vec<usize>,
    /// Position of each layout index in `f_idx` (`usize::MAX` for a moving one).
    f_pos: Vec<usize>,
    /// The last geometry prepared, and the moving bodies' point count and mean point there
    /// (the drag's last step is measured from it).
    geometry: Vec<Body>,
    anchor: (usize, DVec2),
    solver: StaticSolver,
    expansion: Option<Expansion>,
    step: Option<Step>,
    /// Frames built so far (the first included).
    pub(crate) frames: usize,
    /// The drag this one narrowed, kept while its static bodies may all come back (a merged
    /// body separating again): it is taken back, solver, frame and columns, when they do.
    wider: Option<Box<SchurDrag>>,
    /// Columns of `A_FF^-1` at near static unknowns (by position), kept across frames: they
    /// do not depend on the frame, and consecutive frames share most of their near set.
    near_columns: NearColumns,
    /// The last static right-hand side and its solve `A_FF^-1 b_F`.
    static_cache: SolveCache,
}

/// Columns of `A_FF^-1` by static position, kept across a drag's frames.
#[derive(Default)]
struct NearColumns {
    columns: Vec<Option<Vec<f64>>>,
    /// Columns held.
    stored: usize,
}

impl NearColumns {
    fn get(&self, p: usize) -> Option<&Vec<f64>> {
        self.columns.get(p).and_then(Option::as_ref)
    }

    /// Keep `column` for position `p` of `static_count`.
    fn insert(&mut self, static_count: usize, p: usize, column: Vec<f64>) {
        self.columns
            .resize(static_count.max(self.columns.len()), None);
        if self.columns[p].replace(column).is_none() {
            self.stored += 1;
        }
    }

    /// Drop every column but those at `positions`.
    fn keep_only(&mut self, positions: &[usize]) {
        for (p, column) in self.columns.iter_mut().enumerate() {
            if column.is_some() && !positions.contains(&p) {
                *column = None;
                self.stored -= 1;
            }
        }
    }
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
        Self::with_solver(layout, bodies, moving, solver, Vec::new())
    }

    /// Start a drag of the bodies `moving` on the geometry of `layout` and `bodies`, whose
    /// whole system `full` factorises hierarchically (the static block is solved through it,
    /// [`StaticSolver::hierarchical`]).
    pub(crate) fn hierarchical(
        layout: &Layout,
        bodies: &[Body],
        moving: &[usize],
        full: Arc<Hodlr>,
    ) -> Self {
        let (m_idx, f_idx, _, _) = Self::split(layout, moving);
        let solver = StaticSolver::hierarchical(full, m_idx, f_idx);
        Self::with_solver(layout, bodies, moving, solver, bodies.to_vec())
    }

    /// The drag of `moving` on `solver`; `base` is the geometry a hierarchical solver's
    /// factorisation is of (`bodies` itself at a drag's start), empty for a dense one.
    fn with_solver(
        layout: &Layout,
        bodies: &[Body],
        moving: &[usize],
        solver: StaticSolver,
        base: Vec<Body>,
    ) -> Self {
        let (m_idx, f_idx, f_pos, mask) = Self::split(layout, moving);
        let fixed_in_base: Vec<usize> = if base.is_empty() {
            Vec::new()
        } else {
            (0..bodies.len()).filter(|&b| !mask[b]).collect()
        };
        let mut drag = SchurDrag {
            fixed: (0..bodies.len())
                .filter(|&b| !mask[b])
                .map(|b| bodies[b].clone())
                .collect(),
            base,
            fixed_in_base,
            moving: moving.to_vec(),
            mask,
            m_idx,
            f_idx,
            f_pos,
            geometry: bodies.to_vec(),
            anchor: (0, DVec2::ZERO),
            solver,
            expansion: None,
            step: None,
            frames: 0,
            wider: None,
            near_columns: NearColumns::default(),
            static_cache: SolveCache::default(),
        };
        drag.anchor = drag.anchor_of(bodies);
        drag
    }

    /// The moving bodies' point count and mean point in `bodies` (split as now).
    fn anchor_of(&self, bodies: &[Body]) -> (usize, DVec2) {
        let (sum, count) = self
            .moving_points(bodies)
            .fold((DVec2::ZERO, 0usize), |(s, n), p| (s + p, n + 1));
        (count, sum / count.max(1) as f64)
    }

    /// Where each static body is in `bodies`: an ascending index, or `None` where it is gone
    /// (changed, or merged into another body).
    fn placed(&self, bodies: &[Body]) -> Vec<Option<usize>> {
        let mut next = 0;
        self.fixed
            .iter()
            .map(|f| {
                let at = (next..bodies.len()).find(|&b| bodies[b] == *f);
                if let Some(b) = at {
                    next = b + 1;
                }
                at
            })
            .collect()
    }

    /// Split the geometry `bodies` (on `layout`) into the static bodies and the moving rest.
    fn resplit(&mut self, layout: &Layout, bodies: &[Body]) -> Result<(), Refusal> {
        let placed = self.placed(bodies);
        if placed.iter().any(Option::is_none) || bodies.len() == self.fixed.len() {
            return Err(Refusal::StaticChanged);
        }
        let mut is_static = vec![false; bodies.len()];
        for b in placed.into_iter().flatten() {
            is_static[b] = true;
        }
        let moving: Vec<usize> = (0..bodies.len()).filter(|&b| !is_static[b]).collect();
        // Recomputed every step: the moving bodies' panels may change in number (a merged
        // contour), which shifts the layout indices of the bodies after them.
        let (m_idx, f_idx, f_pos, mask) = Self::split(layout, &moving);
        if f_idx.len() != self.f_idx.len() {
            return Err(Refusal::StaticChanged);
        }
        self.moving = moving;
        self.mask = mask;
        self.m_idx = m_idx;
        self.f_idx = f_idx;
        self.f_pos = f_pos;
        Ok(())
    }

    /// This drag on the same whole-system factorisation with fewer static bodies: those gone
    /// from `bodies` (merged with a moving one, or changed) and those at `also_moving` (indices
    /// into `bodies`) move from now on. The static block's solver is rebuilt (a solve per
    /// unknown of the base's bodies that no longer stay still) and the frame starts again.
    /// With `keep_wider` this drag is kept inside the new one, to be [taken
    /// back](SchurDrag::widest) when its static bodies are all there again (one level: a drag
    /// it kept itself is dropped). `None` where narrowing cannot be done: a dense drag, or
    /// nothing left static.
    pub(crate) fn narrowed(
        mut self,
        layout: &Layout,
        bodies: &[Body],
        also_moving: &[usize],
        keep_wider: bool,
    ) -> Option<SchurDrag> {
        let full = self.solver.base()?;
        let placed = self.placed(bodies);
        let keep: Vec<usize> = (0..self.fixed.len())
            .filter(|&k| placed[k].is_some_and(|b| !also_moving.contains(&b)))
            .collect();
        let base_layout = Layout::new(layout.method(), &self.base);
        if keep.is_empty() || base_layout.size() != full.size() {
            return None;
        }
        let mut still = vec![false; self.base.len()];
        for &k in &keep {
            still[self.fixed_in_base[k]] = true;
        }
        let base_moving: Vec<usize> = (0..self.base.len()).filter(|&b| !still[b]).collect();
        let (base_m, base_f, _, _) = Self::split(&base_layout, &base_moving);
        let solver = StaticSolver::hierarchical(full, base_m, base_f);
        let mut is_static = vec![false; bodies.len()];
        for b in keep.iter().filter_map(|&k| placed[k]) {
            is_static[b] = true;
        }
        let moving: Vec<usize> = (0..bodies.len()).filter(|&b| !is_static[b]).collect();
        let (m_idx, f_idx, f_pos, mask) = Self::split(layout, &moving);
        self.step = None;
        self.wider = None;
        let mut drag = SchurDrag {
            fixed: keep.iter().map(|&k| self.fixed[k].clone()).collect(),
            base: self.base.clone(),
            fixed_in_base: keep.iter().map(|&k| self.fixed_in_base[k]).collect(),
            moving,
            mask,
            m_idx,
            f_idx,
            f_pos,
            geometry: bodies.to_vec(),
            anchor: (0, DVec2::ZERO),
            solver,
            expansion: None,
            step: None,
            frames: 0,
            wider: keep_wider.then(|| Box::new(self)),
            near_columns: NearColumns::default(),
            static_cache: SolveCache::default(),
        };
        drag.anchor = drag.anchor_of(bodies);
        Some(drag)
    }

    /// The widest drag, this one or one it narrowed, whose static bodies are all in `bodies`:
    /// where a merged body separated again, the static set (and its solver, frame and kept
    /// columns) from before the merge.
    pub(crate) fn widest(mut self, bodies: &[Body]) -> SchurDrag {
        match self.wider.take() {
            Some(wider) => {
                let wider = wider.widest(bodies);
                if wider.covers(bodies) {
                    wider
                } else {
                    self.wider = Some(Box::new(wider));
                    self
                }
            }
            None => self,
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

    /// The moving bodies.
    pub(crate) fn moving(&self) -> &[usize] {
        &self.moving
    }

    /// Whether this drag can solve `bodies`: every static body still there, in its order, and
    /// something else besides (the moving bodies, in any number and shape).
    pub(crate) fn covers(&self, bodies: &[Body]) -> bool {
        bodies.len() > self.fixed.len() && self.placed(bodies).iter().all(Option::is_some)
    }

    /// Unknowns of the moving bodies.
    pub(crate) fn moving_unknowns(&self) -> usize {
        self.m_idx.len()
    }

    /// Whether the prepared step is for exactly `bodies`.
    pub(crate) fn current(&self, bodies: &[Body]) -> bool {
        self.step.is_some() && bodies == self.geometry.as_slice()
    }

    /// Prepare the step for the moving bodies' geometry in `bodies`, with their couplings read
    /// from the row-major `matrix` (already refilled for that geometry).
    pub(crate) fn step(
        &mut self,
        layout: &Layout,
        bodies: &[Body],
        matrix: &[f64],
    ) -> Result<(), Refusal> {
        self.prepare(layout, bodies)?;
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
        self.step_with(layout, rows, cols, None)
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
        self.prepare(layout, bodies)?;
        // Without vortex columns to refresh, the far rows' columns are computed only where
        // they are checked: half the kernel evaluations of a step.
        let far_checked = vortex.is_empty().then(|| self.far_spots(layout)).flatten();
        let wanted = far_checked.as_ref().map(|spots| self.column_rows(spots));
        let (rows, cols) = self.couplings(layout, vortex, wanted.as_deref());
        self.step_with(layout, rows, cols, far_checked)
    }

    /// The far rows checked outright (positions in the frame's far rows): those nearest the
    /// frame, where the multipole's error is largest, and a few spread over the rest.
    fn far_spots(&self, layout: &Layout) -> Option<Vec<usize>> {
        let e = self.expansion.as_ref()?;
        let scored: Vec<(f64, usize)> = e
            .far_rows
            .iter()
            .enumerate()
            .filter_map(|(r, &p)| {
                layout
                    .row_control(self.f_idx[p])
                    .map(|(z, _)| (-z.distance(e.frame.centre), r))
            })
            .collect();
        Some(spot_rows(&scored))
    }

    /// The rows whose moving columns a step computes, as a mask over rows: the near and the
    /// moving ones and the far ones at `spots`.
    fn column_rows(&self, spots: &[usize]) -> Vec<bool> {
        let mut wanted = vec![false; self.f_pos.len()];
        for &i in &self.m_idx {
            wanted[i] = true;
        }
        if let Some(e) = &self.expansion {
            for &p in &e.near {
                wanted[self.f_idx[p]] = true;
            }
            for &r in spots {
                wanted[self.f_idx[e.far_rows[r]]] = true;
            }
        }
        wanted
    }

    /// The moving unknowns' rows and columns from the kernels: the columns of every row, or of
    /// the rows in `wanted` (the others left zero).
    fn couplings(
        &self,
        layout: &Layout,
        vortex: &mut [f64],
        wanted: Option<&[bool]>,
    ) -> (Vec<f64>, Vec<f64>) {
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
            if wanted.is_some_and(|w| !w[i]) {
                return;
            }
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

    /// Split `bodies` and make sure a frame holds their moving bodies (a new one where they
    /// left it): what a step needs before its couplings.
    fn prepare(&mut self, layout: &Layout, bodies: &[Body]) -> Result<(), Refusal> {
        self.step = None;
        self.resplit(layout, bodies)?;
        // The drag's last step: how far the moving bodies' mean point went since the last
        // geometry (none where their points changed in number: a merge, a new body).
        let anchor = self.anchor_of(bodies);
        let stride = if anchor.0 == self.anchor.0 {
            anchor.1 - self.anchor.1
        } else {
            DVec2::ZERO
        };
        self.anchor = anchor;
        self.geometry = bodies.to_vec();
        let inside = self.expansion.as_ref().is_some_and(|e| {
            self.moving_points(bodies)
                .all(|p| p.distance(e.frame.centre) <= e.frame.r_in)
        });
        if !inside {
            let mut cache = std::mem::take(&mut self.near_columns);
            let framed = self.reframe(layout, bodies, stride, &mut cache);
            self.near_columns = cache;
            self.expansion = Some(framed?);
            self.frames += 1;
        }
        Ok(())
    }

    /// The step from the moving bodies' full `rows` and their columns `cols` (`N x n_m`; of
    /// the far static rows only those at `far_checked`, positions in the frame's far rows,
    /// where given), after [`SchurDrag::prepare`].
    fn step_with(
        &mut self,
        layout: &Layout,
        rows: Vec<f64>,
        cols: Vec<f64>,
        far_checked: Option<Vec<usize>>,
    ) -> Result<(), Refusal> {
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
        for (k, &p) in e.near.iter().enumerate() {
            let i = self.f_idx[p];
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
            for (k, &p) in e.near.iter().enumerate() {
                y[(r, k)] = row[self.f_idx[p]];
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
            far_checked,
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

    /// A frame about the moving bodies' current place, its near set, `W` and `K`. The frame
    /// leaves room for [`STEP_ROOM`] drag steps of `stride` (the last one) and leads the bodies
    /// along it by half that room; `cache` holds the near columns of `W` of earlier frames.
    fn reframe(
        &self,
        layout: &Layout,
        bodies: &[Body],
        stride: DVec2,
        cache: &mut NearColumns,
    ) -> Result<Expansion, Refusal> {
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
        let step = if stride.is_finite() {
            stride.length()
        } else {
            0.0
        };
        let room = (MARGIN * radius)
            .max(2.0 * panel)
            .max((STEP_ROOM * step).min(MAX_ROOM * radius));
        // Led by half the room: the bodies lie within `radius + room / 2` of the centre and
        // go `1.5 room` ahead (half of it back) before the next frame.
        let centre = centre + 0.5 * room * stride.normalize_or_zero();
        let r_in = radius + room;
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
        // Near unknowns and far rows by static position.
        let near: Vec<usize> = (0..bodies.len())
            .filter(|&b| near_mask[b])
            .flat_map(|b| layout.body_indices(b))
            .map(|i| self.f_pos[i])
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
                far_rows.push(self.f_pos[i]);
                far_basis.extend_from_slice(&basis);
            }
        }
        let nf = self.f_idx.len();
        let c = near.len() + width;
        // U: unit columns at the near unknowns, the multipole basis on the far rows. Solved
        // are the near columns no earlier frame solved, and the basis.
        let missing: Vec<usize> = near
            .iter()
            .copied()
            .filter(|&p| cache.get(p).is_none())
            .collect();
        let solved = missing.len() + width;
        let mut u = vec![0.0; nf * solved];
        for (k, &p) in missing.iter().enumerate() {
            u[k * nf + p] = 1.0;
        }
        for (r, &p) in far_rows.iter().enumerate() {
            for q in 0..width {
                u[(missing.len() + q) * nf + p] = far_basis[r * width + q];
            }
        }
        self.solver.solve_columns(&mut u, solved);
        if u.iter().any(|v| !v.is_finite()) {
            return Err(Refusal::NonFinite);
        }
        if (cache.stored + missing.len()) * nf > NEAR_CACHE_ENTRIES {
            cache.keep_only(&near);
        }
        for (k, &p) in missing.iter().enumerate() {
            cache.insert(nf, p, u[k * nf..(k + 1) * nf].to_vec());
        }
        let mut w = Mat::<f64>::zeros(nf, c);
        for (j, i) in near.iter().enumerate() {
            let column = cache.get(*i).ok_or(Refusal::NonFinite)?;
            for (r, &v) in column.iter().enumerate() {
                w[(r, j)] = v;
            }
        }
        for q in 0..width {
            let column = &u[(missing.len() + q) * nf..(missing.len() + q + 1) * nf];
            for (r, &v) in column.iter().enumerate() {
                w[(r, near.len() + q)] = v;
            }
        }
        // K = V W: the near rows of W, and the far unknowns' local series applied to theirs.
        let local = frame.local(layout, &far_mask, &far_unknowns);
        let nfar = far_unknowns.len();
        let lmat = Mat::from_fn(width, nfar, |r, j| local[r * nfar + j]);
        let wfar = Mat::from_fn(nfar, c, |r, j| w[(self.f_pos[far_unknowns[r]], j)]);
        let mut k = Mat::<f64>::zeros(c, c);
        for (r, &p) in near.iter().enumerate() {
            for j in 0..c {
                k[(r, j)] = w[(p, j)];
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
            // moving unknowns' field, E t - A_sm dm: on every far row, or on the checked ones,
            // whose largest miss bounds the rest's (`sqrt(rows) max |r_i|`).
            r_f.iter_mut().for_each(|v| *v = 0.0);
            let all: Vec<usize>;
            let checked = match &step.far_checked {
                Some(spots) => spots.as_slice(),
                None => {
                    all = (0..e.far_rows.len()).collect();
                    all.as_slice()
                }
            };
            let mut far_worst: f64 = 0.0;
            for &r in checked {
                let p = e.far_rows[r];
                let i = self.f_idx[p];
                let series: f64 = (0..width)
                    .map(|q| e.far_basis[r * width + q] * t[nn + q])
                    .sum();
                let exact: f64 = step.cols[i * nm..(i + 1) * nm]
                    .iter()
                    .zip(&dm)
                    .map(|(a, d)| a * d)
                    .sum();
                r_f[p] = series - exact;
                far_worst = far_worst.max(r_f[p].abs());
            }
            let far_miss = if step.far_checked.is_some() {
                (e.far_rows.len() as f64).sqrt() * far_worst
            } else {
                norm(&r_f)
            };
            // Moving rows: b_m - A_m x, outright.
            block_product(&step.rows, &x, &mut g);
            for (q, &i) in self.m_idx.iter().enumerate() {
                r_m[q] = rhs[i] - g[q];
            }
            let residual = (far_miss.powi(2) + norm(&r_m).powi(2)).sqrt() / b_norm;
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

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
//!
//! Files: this one holds the drag and its solve; [`frame`] the frame, its near set, `W`, `K` and
//! the kept columns; [`step`] a step's couplings and Schur complement; [`static_set`] which
//! bodies stand still, and the drag narrowed and widened.

mod frame;
mod static_set;
mod step;

use super::assembly::Layout;
use super::body::Body;
use super::dense::DenseLu;
use super::gmres::norm;
use super::hodlr::Hodlr;
use super::planner::RESIDUAL_BOUND;
use super::static_block::{SolveCache, StaticSolver};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use frame::{Expansion, NearColumns};
use glam::DVec2;
use std::sync::Arc;
use step::Step;

/// Refinement sweeps (static solves) a step may spend.
const MAX_SWEEPS: usize = 4;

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
        let statics: Vec<usize> = (0..bodies.len()).filter(|b| !moving.contains(b)).collect();
        let fixed_in_base = if base.is_empty() {
            Vec::new()
        } else {
            statics.clone()
        };
        Self::from_parts(layout, bodies, &statics, solver, base, fixed_in_base, None)
    }

    /// The drag whose static bodies are `bodies[statics]` (ascending; every other body moves),
    /// at `fixed_in_base` in `base`, on `solver`, with no frame yet; `wider` as in
    /// [`SchurDrag::narrowed`].
    fn from_parts(
        layout: &Layout,
        bodies: &[Body],
        statics: &[usize],
        solver: StaticSolver,
        base: Vec<Body>,
        fixed_in_base: Vec<usize>,
        wider: Option<Box<SchurDrag>>,
    ) -> Self {
        let moving = static_set::moving_besides(bodies.len(), statics);
        let (m_idx, f_idx, f_pos, mask) = Self::split(layout, &moving);
        let mut drag = SchurDrag {
            fixed: statics.iter().map(|&b| bodies[b].clone()).collect(),
            base,
            fixed_in_base,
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
            wider,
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

    /// The moving bodies.
    pub(crate) fn moving(&self) -> &[usize] {
        &self.moving
    }

    /// The relative residual the static solver's own error adds to a step's checked one
    /// ([`StaticSolver::own_residual`]): the check assumes exact static solves.
    pub(crate) fn static_residual(&self) -> f64 {
        self.solver.own_residual()
    }

    /// Unknowns of the moving bodies.
    pub(crate) fn moving_unknowns(&self) -> usize {
        self.m_idx.len()
    }

    /// Whether the prepared step is for exactly `bodies`.
    pub(crate) fn current(&self, bodies: &[Body]) -> bool {
        self.step.is_some() && bodies == self.geometry.as_slice()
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

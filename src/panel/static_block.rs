//! The static block of a drag, factorised: the solves `A_FF^-1 b` the Schur path
//! ([`schur`](super::schur)) makes, densely or through the whole system's hierarchical
//! factorisation.
//!
//! Above the dense sizes the whole system `A` of the geometry the drag starts from is already
//! factorised ([`Hodlr`]). Its static block's inverse follows from it without a new
//! factorisation: with `B = A^-1`, `A_FF^-1 = B_FF - B_Fm B_mm^-1 B_mF`. So `A_FF^-1 u` is one
//! solve with `A` on `[u; 0]` and a correction through the moving columns of `A^-1` (`G = A^-1
//! E_m`, one solve per moving unknown when the drag starts) and the small LU of `G_m`.

use super::dense::DenseLu;
use super::hodlr::Hodlr;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use std::sync::{Arc, Mutex};

/// The factorised static block.
pub(crate) enum StaticSolver {
    /// Dense LU of `A_FF`.
    Dense(DenseLu),
    /// Through the whole system's hierarchical factorisation.
    Hierarchical {
        /// `A` of the drag's first geometry, factorised (shared with the solvers of the same
        /// drag's other static sets).
        full: Arc<Hodlr>,
        /// Layout indices of the moving and the static unknowns.
        m_idx: Vec<usize>,
        f_idx: Vec<usize>,
        /// `G = A^-1 E_m`, column-major `N x n_m` in layout order.
        g: Vec<f64>,
        /// LU of `G_m` (the moving rows of `G`).
        h: DenseLu,
    },
}

impl StaticSolver {
    /// Numbers read per right-hand side of [`StaticSolver::solve_columns`] (about half its
    /// flops): the LU's `n_F^2`, or the compressed factors plus the correction through the
    /// moving columns.
    pub(crate) fn numbers_per_solve(&self) -> usize {
        match self {
            StaticSolver::Dense(lu) => lu.size() * lu.size(),
            StaticSolver::Hierarchical { full, g, .. } => full.stats.stored + 2 * g.len(),
        }
    }

    /// The relative residual of the static solves' own error: the hierarchical factorisation's
    /// sampled estimate ([`Hodlr::measure_residual`]), 0 for a dense LU.
    pub(crate) fn own_residual(&self) -> f64 {
        match self {
            StaticSolver::Hierarchical { full, .. } => full.stats.sampled_residual,
            StaticSolver::Dense(_) => 0.0,
        }
    }

    /// The whole system's factorisation a hierarchical solver works through, shared.
    pub(crate) fn base(&self) -> Option<Arc<Hodlr>> {
        match self {
            StaticSolver::Hierarchical { full, .. } => Some(Arc::clone(full)),
            StaticSolver::Dense(_) => None,
        }
    }

    /// The static block's solver from `full`, the factorised whole system.
    pub(crate) fn hierarchical(full: Arc<Hodlr>, m_idx: Vec<usize>, f_idx: Vec<usize>) -> Self {
        let n = full.size();
        let nm = m_idx.len();
        let mut g = vec![0.0; n * nm];
        for (c, &i) in m_idx.iter().enumerate() {
            g[c * n + i] = 1.0;
        }
        full.solve_columns(&mut g, nm);
        let mut h_rows = Vec::with_capacity(nm * nm);
        for &i in &m_idx {
            h_rows.extend((0..nm).map(|c| g[c * n + i]));
        }
        StaticSolver::Hierarchical {
            full,
            m_idx,
            f_idx,
            g,
            h: DenseLu::factor_rows(h_rows, nm),
        }
    }

    /// Overwrite `b` (static unknowns, in their order) with `A_FF^-1 b`.
    pub(crate) fn solve(&self, b: &mut [f64]) {
        self.solve_columns(b, 1);
    }

    /// Overwrite the `columns` static right-hand sides in `b` (column-major) with `A_FF^-1 b`.
    pub(crate) fn solve_columns(&self, b: &mut [f64], columns: usize) {
        match self {
            StaticSolver::Dense(lu) => {
                if columns == 1 {
                    lu.solve(b);
                } else {
                    lu.solve_columns(b, columns);
                }
            }
            StaticSolver::Hierarchical {
                full,
                m_idx,
                f_idx,
                g,
                h,
            } => {
                let n = full.size();
                let (nf, nm) = (f_idx.len(), m_idx.len());
                let mut p = vec![0.0; n * columns];
                for c in 0..columns {
                    for (q, &i) in f_idx.iter().enumerate() {
                        p[c * n + i] = b[c * nf + q];
                    }
                }
                full.solve_columns(&mut p, columns);
                // t = G_m^-1 p_m; b = p_F - G_F t.
                let mut t = vec![0.0; nm * columns];
                for c in 0..columns {
                    for (q, &i) in m_idx.iter().enumerate() {
                        t[c * nm + q] = p[c * n + i];
                    }
                }
                if columns == 1 {
                    h.solve(&mut t);
                } else {
                    h.solve_columns(&mut t, columns);
                }
                // p -= G t over all rows at once (a dense product: a frame's solve has a hundred
                // columns or more), then the static rows are read out.
                if nm > 0 {
                    matmul(
                        MatMut::from_column_major_slice_mut(&mut p, n, columns),
                        Accum::Add,
                        MatRef::from_column_major_slice(g, n, nm),
                        MatRef::from_column_major_slice(&t, nm, columns),
                        -1.0,
                        Par::Seq,
                    );
                }
                for c in 0..columns {
                    for (q, &i) in f_idx.iter().enumerate() {
                        b[c * nf + q] = p[c * n + i];
                    }
                }
            }
        }
    }
}

/// The last static right-hand side and its solve: during a drag the static rows' right-hand
/// side rarely changes, so the next step skips that solve.
#[derive(Default)]
pub(crate) struct SolveCache(Mutex<Option<(Vec<f64>, Vec<f64>)>>);

impl SolveCache {
    /// The solve of `b`: the kept one when `b` is the right-hand side solved last, else
    /// `solve` on a copy of `b` (kept for next time).
    pub(crate) fn solve(&self, b: &[f64], solve: impl FnOnce(&mut [f64])) -> Vec<f64> {
        if let Ok(cache) = self.0.lock()
            && let Some((kept, y)) = cache.as_ref()
            && kept.as_slice() == b
        {
            return y.clone();
        }
        let mut y = b.to_vec();
        solve(&mut y);
        if let Ok(mut cache) = self.0.lock() {
            *cache = Some((b.to_vec(), y.clone()));
        }
        y
    }
}

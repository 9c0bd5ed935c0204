//! A drag step: the moving bodies' couplings (read from the kept matrix, or from the kernels)
//! and the approximate Schur complement of the current geometry.

use super::{Refusal, SchurDrag};
use crate::panel::assembly::{Layout, Scratch};
use crate::panel::body::Body;
use crate::panel::dense::DenseLu;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// Rows from which the couplings are filled on two threads (natively).
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_ROWS: usize = 192;

/// The moving bodies' couplings and the Schur complement of the current geometry.
pub(super) struct Step {
    /// Full rows of the moving unknowns (`n_m x N`, row-major).
    pub(super) rows: Vec<f64>,
    /// The moving unknowns' columns of every row (`N x n_m`, row-major), or of the near, the
    /// moving and the checked far rows (the others zero).
    pub(super) cols: Vec<f64>,
    /// The far rows whose columns are computed, as positions in the frame's far rows (`None`:
    /// all). Their residual stands for the others', as in the far drag: the multipole's error
    /// is largest at the rows nearest the frame.
    pub(super) far_checked: Option<Vec<usize>>,
    /// `Z = [A_nm; M]` (`c x n_m`).
    pub(super) z: Mat<f64>,
    /// LU of the approximate Schur complement.
    pub(super) s: DenseLu,
}

impl SchurDrag {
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

    /// The moving unknowns' rows and columns from the kernels: the columns of every row, or of
    /// the rows in `wanted` (the others left zero).
    pub(super) fn couplings(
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

    /// The step from the moving bodies' full `rows` and their columns `cols` (`N x n_m`; of
    /// the far static rows only those at `far_checked`, positions in the frame's far rows,
    /// where given), after [`SchurDrag::prepare`].
    pub(super) fn step_with(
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
}

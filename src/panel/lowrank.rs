//! Low-rank blocks of the panel matrix: adaptive cross approximation (ACA) on the kernel's own
//! rows and columns, recompressed to the rank the tolerance needs.
//!
//! ACA with partial pivoting builds `A_XY ~ U V^T` one cross at a time from one row and one
//! column of the residual, each evaluated from the kernel ([`Layout::fill_row`] for rows,
//! [`Layout::entry`] for columns), so a block of `m x n` costs `O((m + n) r)` kernel entries
//! instead of `m n`. It stops when the last cross is below the tolerance relative to the
//! approximation's Frobenius norm, then checks a few rows it did not pick and continues where
//! one misses. The factors are then orthogonalised (`U = Q_u R_u`, `V = Q_v R_v`) and the small
//! core `R_u R_v^T` cut by its singular values, which brings ACA's rank down to what the
//! tolerance needs.

use super::assembly::{ColumnScratch, Layout, Scratch};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::householder;
use faer::linalg::matmul::matmul;
use faer::linalg::qr::no_pivoting::factor as qr;
use faer::linalg::svd;
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par};

/// Most crosses one block may take: a block that needs more is not of low rank at the
/// tolerance, and says so ([`LowRank::converged`]).
pub const MAX_RANK: usize = 640;
/// Crosses in a row that no longer shrink (none below half the smallest before them) mark the
/// entries' own rounding: see [`NOISE_FLOOR_MAX`].
pub const NOISE_RUN: usize = 24;
/// Largest cross, relative to the block's norm, that a run of [`NOISE_RUN`] crosses may hold
/// level at and still count as the entries' rounding (the block is then converged): the
/// linear-vortex kernel's far-field entries lose digits to cancellation, which on a ring of
/// 4000 panels 6 m across puts the root block's crosses on a floor above the `8 eps sqrt(m n)`
/// assumed in [`aca`] (`3.6e-12` there) and below this. A plateau above this is a block of too
/// high a rank.
pub const NOISE_FLOOR_MAX: f64 = 1e-10;

/// `A_XY ~ u v^T` (`u`: `|X| x r`, `v`: `|Y| x r`).
#[derive(Clone, Debug)]
pub struct LowRank {
    /// Left factor.
    pub u: Mat<f64>,
    /// Right factor.
    pub v: Mat<f64>,
    /// Whether the approximation met the tolerance (else it stopped at [`MAX_RANK`] crosses
    /// or at the block's size short of it).
    pub converged: bool,
    /// Kernel entries evaluated for it.
    pub entries: usize,
}

impl LowRank {
    /// The rank.
    pub fn rank(&self) -> usize {
        self.u.ncols()
    }
}

/// Rows and columns of the kernel restricted to a block.
struct Sampler<'a> {
    layout: &'a Layout,
    rows: &'a [usize],
    cols: &'a [usize],
    /// Bodies owning `cols`.
    mask: Vec<bool>,
    full: Vec<f64>,
    vortex: Vec<f64>,
    scratch: Scratch,
    columns: ColumnScratch,
}

impl<'a> Sampler<'a> {
    fn new(layout: &'a Layout, rows: &'a [usize], cols: &'a [usize]) -> Self {
        let mut mask = vec![false; layout.bodies()];
        for &j in cols {
            mask[layout.column_owner(j).0] = true;
        }
        Sampler {
            layout,
            rows,
            cols,
            mask,
            full: vec![0.0; layout.size()],
            vortex: vec![0.0; layout.bodies()],
            scratch: Scratch::default(),
            columns: ColumnScratch::default(),
        }
    }

    fn row(&mut self, r: usize, out: &mut [f64]) {
        for &j in self.cols {
            self.full[j] = 0.0;
        }
        self.layout.fill_row(
            self.rows[r],
            &mut self.full,
            &mut self.vortex,
            Some(&self.mask),
            &mut self.scratch,
        );
        for (o, &j) in out.iter_mut().zip(self.cols) {
            *o = self.full[j];
        }
    }

    fn column(&mut self, c: usize, out: &mut [f64]) {
        self.layout
            .column(self.cols[c], self.rows, out, &mut self.columns);
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `out -= a x` for the column-major `rows x k` matrix in `a` (BLAS-2, vectorised).
fn subtract_product(a: &[f64], rows: usize, x: &[f64], out: &mut [f64]) {
    let k = x.len();
    if k == 0 {
        return;
    }
    matmul(
        MatMut::from_column_major_slice_mut(out, rows, 1),
        Accum::Add,
        MatRef::from_column_major_slice(a, rows, k),
        MatRef::from_column_major_slice(x, k, 1),
        -1.0,
        Par::Seq,
    );
}

/// ACA of the block of `layout`'s matrix with rows `rows` and columns `cols` (layout indices)
/// to the relative tolerance `tol`, recompressed.
pub fn aca(layout: &Layout, rows: &[usize], cols: &[usize], tol: f64) -> LowRank {
    let (m, n) = (rows.len(), cols.len());
    let max_rank = m.min(n).min(MAX_RANK);
    let mut sampler = Sampler::new(layout, rows, cols);
    // The crosses, column-major: u_k in us[k m..], v_k in vs[k n..].
    let mut us: Vec<f64> = Vec::new();
    let mut vs: Vec<f64> = Vec::new();
    let mut rank = 0;
    let mut used_row = vec![false; m];
    let mut used_col = vec![false; n];
    let mut norm2 = 0.0f64;
    let mut row = vec![0.0; n];
    let mut col = vec![0.0; m];
    let mut next = Some(0usize);
    let mut converged = false;
    let mut entries = 0;
    // Rows checked after convergence, spread over the block.
    let mut probes = (1..=8).map(|k| (k * m) / 9);
    // The residual of a large block carries rounding of about eps sqrt(m n) relative to its
    // norm: crosses below that are noise, whatever the tolerance asks.
    let stop = tol.max(8.0 * f64::EPSILON * ((m * n) as f64).sqrt());
    // The smallest cross so far and how many crosses since one halved it.
    let mut least_cross = f64::INFINITY;
    let mut level_run = 0;
    while rank < max_rank {
        let Some(i) = next.take() else { break };
        used_row[i] = true;
        sampler.row(i, &mut row);
        entries += n;
        let ui: Vec<f64> = (0..rank).map(|l| us[l * m + i]).collect();
        subtract_product(&vs, n, &ui, &mut row);
        let (j, pivot) = row
            .iter()
            .enumerate()
            .filter(|(k, _)| !used_col[*k])
            .map(|(k, v)| (k, v.abs()))
            .fold(
                (usize::MAX, 0.0),
                |acc, x| if x.1 > acc.1 { x } else { acc },
            );
        // An entry below the tolerance times the approximation's mean entry is noise.
        let limit = if rank == 0 {
            0.0
        } else {
            stop * (norm2 / (m * n) as f64).sqrt()
        };
        if j == usize::MAX || pivot <= limit {
            // Nothing new in this row: before the first cross a zero row (another body's
            // circulation row), so the next one; after it, the row is in the span already,
            // which is convergence unless a probe row says otherwise.
            next = if rank == 0 {
                (i + 1..m).find(|&k| !used_row[k])
            } else {
                converged = true;
                probes.by_ref().find(|&p| !used_row[p])
            };
            continue;
        }
        used_col[j] = true;
        let scale = 1.0 / row[j];
        row.iter_mut().for_each(|x| *x *= scale);
        sampler.column(j, &mut col);
        entries += m;
        let vj: Vec<f64> = (0..rank).map(|l| vs[l * n + j]).collect();
        subtract_product(&us, m, &vj, &mut col);
        // The approximation's Frobenius norm, its crosses taken as orthogonal (they nearly
        // are; the probes below catch what this misses).
        let (un, vn) = (dot(&col, &col), dot(&row, &row));
        norm2 += un * vn;
        let cross = (un * vn).sqrt();
        if cross < 0.5 * least_cross {
            least_cross = cross;
            level_run = 0;
        } else {
            level_run += 1;
        }
        // Crosses that hold level far below the block's norm are the entries' rounding,
        // whatever the tolerance asks: more of them add noise, not accuracy.
        let at_noise_floor = level_run >= NOISE_RUN && cross <= NOISE_FLOOR_MAX * norm2.sqrt();
        converged = cross <= stop * norm2.sqrt() || at_noise_floor;
        next = if converged {
            probes.by_ref().find(|&p| !used_row[p])
        } else {
            (0..m)
                .filter(|&k| !used_row[k])
                .max_by(|&a, &b| col[a].abs().total_cmp(&col[b].abs()).then(b.cmp(&a)))
        };
        us.extend_from_slice(&col);
        vs.extend_from_slice(&row);
        rank += 1;
    }
    let mut out = recompress(us, vs, m, n, rank, tol);
    out.converged = converged || rank == m.min(n);
    out.entries = entries;
    out
}

/// SVD of the square `c` (`c = W diag(s) Z^T`, singular values decreasing), sequential;
/// `None` if it did not converge.
fn svd(c: &Mat<f64>) -> Option<(Mat<f64>, Vec<f64>, Mat<f64>)> {
    let k = c.nrows();
    let mut s = faer::diag::Diag::<f64>::zeros(k);
    let mut w = Mat::<f64>::zeros(k, k);
    let mut z = Mat::<f64>::zeros(k, k);
    let par = Par::Seq;
    let mut buffer = MemBuffer::new(svd::svd_scratch::<f64>(
        k,
        k,
        svd::ComputeSvdVectors::Thin,
        svd::ComputeSvdVectors::Thin,
        par,
        Default::default(),
    ));
    svd::svd(
        c.as_ref(),
        s.as_mut(),
        Some(w.as_mut()),
        Some(z.as_mut()),
        par,
        MemStack::new(&mut buffer),
        Default::default(),
    )
    .ok()?;
    let values = (0..k).map(|i| s[i]).collect();
    Some((w, values, z))
}

/// Householder QR of `a` in place (sequential, so the same bits everywhere); returns the
/// block reflector coefficients. `R` is the upper triangle of `a`'s top rows.
fn qr_in_place(a: &mut Mat<f64>) -> Mat<f64> {
    let (m, n) = a.shape();
    let block = qr::recommended_block_size::<f64>(m, n);
    let mut coeff = Mat::<f64>::zeros(block, m.min(n));
    let par = Par::Seq;
    let mut buffer = MemBuffer::new(qr::qr_in_place_scratch::<f64>(
        m,
        n,
        block,
        par,
        Default::default(),
    ));
    qr::qr_in_place(
        a.as_mut(),
        coeff.as_mut(),
        par,
        MemStack::new(&mut buffer),
        Default::default(),
    );
    coeff
}

/// `x = Q x` for the `Q` of [`qr_in_place`]'s `a` and `coeff`.
fn apply_q(a: &Mat<f64>, coeff: &Mat<f64>, x: &mut Mat<f64>) {
    let mut buffer = MemBuffer::new(
        householder::apply_block_householder_sequence_on_the_left_in_place_scratch::<f64>(
            a.nrows(),
            coeff.nrows(),
            x.ncols(),
        ),
    );
    householder::apply_block_householder_sequence_on_the_left_in_place_with_conj(
        a.as_ref(),
        coeff.as_ref(),
        Conj::No,
        x.as_mut(),
        Par::Seq,
        MemStack::new(&mut buffer),
    );
}

/// `U V^T` from the `k` crosses (column-major `m x k` and `n x k`), orthogonalised (Householder
/// QR) and cut to the singular values above `tol` times the largest.
fn recompress(us: Vec<f64>, vs: Vec<f64>, m: usize, n: usize, k: usize, tol: f64) -> LowRank {
    if k == 0 {
        return LowRank {
            u: Mat::zeros(m, 0),
            v: Mat::zeros(n, 0),
            converged: true,
            entries: 0,
        };
    }
    let mut qu = Mat::from_fn(m, k, |i, j| us[j * m + i]);
    let mut qv = Mat::from_fn(n, k, |i, j| vs[j * n + i]);
    let cu = qr_in_place(&mut qu);
    let cv = qr_in_place(&mut qv);
    let upper = |a: &Mat<f64>| Mat::from_fn(k, k, |i, j| if i <= j { a[(i, j)] } else { 0.0 });
    let (ru, rv) = (upper(&qu), upper(&qv));
    let mut core = Mat::<f64>::zeros(k, k);
    matmul(
        core.as_mut(),
        Accum::Replace,
        ru.as_ref(),
        rv.as_ref().transpose(),
        1.0,
        Par::Seq,
    );
    let Some((w, s, z)) = svd(&core) else {
        // Not converged (never seen): the crosses as they are.
        return LowRank {
            u: Mat::from_fn(m, k, |i, j| us[j * m + i]),
            v: Mat::from_fn(n, k, |i, j| vs[j * n + i]),
            converged: true,
            entries: 0,
        };
    };
    let keep = s.iter().take_while(|&&x| x > tol * s[0]).count().max(1);
    // U = Q_u [W_keep diag(s); 0], V = Q_v [Z_keep; 0].
    let mut u = Mat::from_fn(m, keep, |i, j| if i < k { w[(i, j)] * s[j] } else { 0.0 });
    let mut v = Mat::from_fn(n, keep, |i, j| if i < k { z[(i, j)] } else { 0.0 });
    apply_q(&qu, &cu, &mut u);
    apply_q(&qv, &cv, &mut v);
    LowRank {
        u,
        v,
        converged: true,
        entries: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry;
    use crate::panel::body::Body;
    use crate::panel::solver::Method;
    use glam::DVec2;

    /// Two groups of pillars side by side: the block between them is reproduced to the
    /// tolerance with a rank far below its size, for every method.
    #[test]
    fn aca_reproduces_a_coupling_block_at_low_rank() {
        let bodies: Vec<Body> = (0..8)
            .map(|k| {
                let c = DVec2::new((k % 4) as f64 * 0.7, (k / 4) as f64 * 0.8);
                Body {
                    name: format!("p{k}"),
                    sources: Vec::new(),
                    interior: c,
                    contour: geometry::circle_polygon(c, 0.2, 30, 0.1 * k as f64),
                }
            })
            .collect();
        for method in Method::ALL {
            let layout = Layout::new(method, &bodies);
            let n = layout.size();
            let (matrix, _) = crate::panel::assembly::assemble_rows(&layout);
            let rows: Vec<usize> = (0..4).flat_map(|b| layout.body_indices(b)).collect();
            let cols: Vec<usize> = (4..8).flat_map(|b| layout.body_indices(b)).collect();
            let lr = aca(&layout, &rows, &cols, 1e-12);
            let mut worst: f64 = 0.0;
            let mut scale: f64 = 0.0;
            for (a, &i) in rows.iter().enumerate() {
                for (b, &j) in cols.iter().enumerate() {
                    let approx: f64 = (0..lr.rank()).map(|r| lr.u[(a, r)] * lr.v[(b, r)]).sum();
                    worst = worst.max((approx - matrix[i * n + j]).abs());
                    scale = scale.max(matrix[i * n + j].abs());
                }
            }
            assert!(
                worst <= 1e-10 * scale,
                "{}: off by {worst:e}",
                method.name()
            );
            assert!(
                lr.rank() < rows.len() / 2,
                "{}: rank {}",
                method.name(),
                lr.rank()
            );
        }
    }
}

//! Dense LU with partial pivoting over a row-major buffer, and its condition estimate.
//!
//! The assembly writes rows contiguously; the same buffer read column-major is `A^T`, which
//! faer factorises in place without a copy. Solves of `A x = b` are then transposed solves of
//! that factorisation. Large factorisations run on two threads natively; the split does not
//! depend on the machine's core count, so results are identical everywhere.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Conj, MatMut, MatRef, Par};

/// Size from which a factorisation is worth two threads (natively).
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_SIZE: usize = 400;

/// The threads a dense kernel of size `n` runs on: two natively from [`PARALLEL_SIZE`], else
/// one.
#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn parallelism(n: usize) -> Par {
    if n >= PARALLEL_SIZE {
        Par::rayon(2)
    } else {
        Par::Seq
    }
}

/// The browser build has one thread.
#[cfg(target_arch = "wasm32")]
pub(crate) fn parallelism(_n: usize) -> Par {
    Par::Seq
}

/// LU factors of a square matrix `A`, held as the in-place factorisation of `A^T`.
pub struct DenseLu {
    n: usize,
    /// Column-major `L\U` of `A^T` (= the row-major input buffer, overwritten).
    factors: Vec<f64>,
    forward: Vec<usize>,
    inverse: Vec<usize>,
}

impl std::fmt::Debug for DenseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DenseLu").field("n", &self.n).finish()
    }
}

impl DenseLu {
    /// Factorise the block of the row-major `matrix` (`size` columns) at the rows and columns
    /// `idx`.
    pub fn factor_block(matrix: &[f64], size: usize, idx: &[usize]) -> Self {
        let mut block = Vec::with_capacity(idx.len() * idx.len());
        for &i in idx {
            let row = &matrix[i * size..(i + 1) * size];
            block.extend(idx.iter().map(|&j| row[j]));
        }
        Self::factor_rows(block, idx.len())
    }

    /// Factorise the row-major `n x n` matrix in `rows` (consumed).
    pub fn factor_rows(mut rows: Vec<f64>, n: usize) -> Self {
        assert_eq!(rows.len(), n * n, "matrix buffer of the wrong size");
        let mut forward = vec![0usize; n];
        let mut inverse = vec![0usize; n];
        let par = parallelism(n);
        let mut buffer = MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(
            n,
            n,
            par,
            Default::default(),
        ));
        factor::lu_in_place(
            MatMut::from_column_major_slice_mut(&mut rows, n, n),
            &mut forward,
            &mut inverse,
            par,
            MemStack::new(&mut buffer),
            Default::default(),
        );
        DenseLu {
            n,
            factors: rows,
            forward,
            inverse,
        }
    }

    /// Order of the matrix.
    pub fn size(&self) -> usize {
        self.n
    }

    fn parts(&self) -> (MatRef<'_, f64>, PermRef<'_, usize>) {
        (
            MatRef::from_column_major_slice(&self.factors, self.n, self.n),
            PermRef::new_checked(&self.forward, &self.inverse, self.n),
        )
    }

    /// Overwrite `b` with `A^-1 b`.
    pub fn solve(&self, b: &mut [f64]) {
        self.solve_impl(b, 1, true);
    }

    /// Overwrite `b` with `A^-T b`.
    pub fn solve_transpose(&self, b: &mut [f64]) {
        self.solve_impl(b, 1, false);
    }

    /// Overwrite the `columns` right-hand sides in `b` (column-major, `n x columns`) with
    /// `A^-1 b`; many columns run on two threads natively.
    pub fn solve_columns(&self, b: &mut [f64], columns: usize) {
        assert_eq!(
            b.len(),
            self.n * columns,
            "right-hand sides of the wrong size"
        );
        self.solve_impl(b, columns, true);
    }

    /// Overwrite the right-hand sides `b` (any strides) with `A^-1 b`.
    pub fn solve_mat(&self, b: MatMut<'_, f64>) {
        let n = self.n;
        if n == 0 || b.ncols() == 0 {
            return;
        }
        let (lu, perm) = self.parts();
        let par = Par::Seq;
        let mut buffer = MemBuffer::new(solve::solve_transpose_in_place_scratch::<usize, f64>(
            n,
            b.ncols(),
            par,
        ));
        solve::solve_transpose_in_place_with_conj(
            lu,
            lu,
            perm,
            Conj::No,
            b,
            par,
            MemStack::new(&mut buffer),
        );
    }

    fn solve_impl(&self, b: &mut [f64], columns: usize, of_a: bool) {
        let n = self.n;
        if n == 0 || columns == 0 {
            return;
        }
        let (lu, perm) = self.parts();
        let rhs = MatMut::from_column_major_slice_mut(b, n, columns);
        let par = if columns >= 16 {
            parallelism(n)
        } else {
            Par::Seq
        };
        if of_a {
            // A = (A^T)^T: a transposed solve of the stored factorisation.
            let mut buffer = MemBuffer::new(solve::solve_transpose_in_place_scratch::<usize, f64>(
                n, columns, par,
            ));
            solve::solve_transpose_in_place_with_conj(
                lu,
                lu,
                perm,
                Conj::No,
                rhs,
                par,
                MemStack::new(&mut buffer),
            );
        } else {
            let mut buffer =
                MemBuffer::new(solve::solve_in_place_scratch::<usize, f64>(n, columns, par));
            solve::solve_in_place_with_conj(
                lu,
                lu,
                perm,
                Conj::No,
                rhs,
                par,
                MemStack::new(&mut buffer),
            );
        }
    }

    /// Hager-Higham estimate of `||A^-1||_1` (a few solves, O(n^2) each).
    pub fn inverse_norm1_estimate(&self) -> f64 {
        let n = self.n;
        if n == 0 {
            return 0.0;
        }
        let mut x = vec![1.0 / n as f64; n];
        let mut estimate = 0.0;
        for _ in 0..5 {
            self.solve(&mut x);
            let y_norm: f64 = x.iter().map(|v| v.abs()).sum();
            if !y_norm.is_finite() {
                return f64::INFINITY;
            }
            if y_norm <= estimate {
                break;
            }
            estimate = y_norm;
            let mut z: Vec<f64> = x
                .iter()
                .map(|&v| if v >= 0.0 { 1.0 } else { -1.0 })
                .collect();
            self.solve_transpose(&mut z);
            let (jmax, zmax) = z
                .iter()
                .enumerate()
                .map(|(i, v)| (i, v.abs()))
                .fold((0, -1.0), |acc, v| if v.1 > acc.1 { v } else { acc });
            let ztx: f64 = z.iter().sum::<f64>() / n as f64;
            if zmax <= ztx.abs() {
                break;
            }
            x = vec![0.0; n];
            x[jmax] = 1.0;
        }
        estimate
    }
}

/// `||A||_1` (largest column sum) of a row-major `n x n` matrix.
pub fn norm1_rows(rows: &[f64], n: usize) -> f64 {
    let mut sums = vec![0.0; n];
    for row in rows.chunks(n.max(1)) {
        for (s, v) in sums.iter_mut().zip(row) {
            *s += v.abs();
        }
    }
    sums.into_iter().fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_and_transposed_solves_match_the_matrix() {
        let n = 7;
        let a: Vec<f64> = (0..n * n)
            .map(|k| {
                let (i, j) = (k / n, k % n);
                if i == j {
                    4.0 + i as f64
                } else {
                    ((i * 3 + j * 5) % 7) as f64 / 7.0 - 0.4
                }
            })
            .collect();
        let lu = DenseLu::factor_rows(a.clone(), n);
        let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let mut x = b.clone();
        lu.solve(&mut x);
        let mut y = b.clone();
        lu.solve_transpose(&mut y);
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| a[i * n + j] * x[j]).sum();
            let aty: f64 = (0..n).map(|j| a[j * n + i] * y[j]).sum();
            assert!((ax - b[i]).abs() < 1e-12, "row {i}: {ax} vs {}", b[i]);
            assert!(
                (aty - b[i]).abs() < 1e-12,
                "row {i} of A^T: {aty} vs {}",
                b[i]
            );
        }
        let cond = norm1_rows(&a, n) * lu.inverse_norm1_estimate();
        assert!(cond > 1.0 && cond < 10.0, "condition {cond}");
    }
}

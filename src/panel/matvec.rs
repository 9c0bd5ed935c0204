//! The dense row-major matrix-vector product of the planner's iterative solves: a fixed-order
//! dot product (eight partial sums, vectorisable), two threads natively for large systems (the
//! split depends on the size only, so results are identical everywhere).

use super::fastmath;

/// Rows from which the matrix-vector product runs on two threads (natively).
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_PRODUCT: usize = 400;

/// `sum a_k b_k` with eight independent partial sums (vectorisable; fixed order).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = a.len() / 8;
    for c in 0..chunks {
        let (x, y) = (&a[c * 8..c * 8 + 8], &b[c * 8..c * 8 + 8]);
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for k in chunks * 8..a.len() {
        tail += a[k] * b[k];
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// `out = A v` for the row-major `matrix`.
pub fn product(matrix: &[f64], v: &[f64], out: &mut [f64]) {
    let n = v.len();
    let row_dot = |row: &[f64]| {
        fastmath::vectorized(
            #[inline(always)]
            || dot(row, v),
        )
    };
    #[cfg(not(target_arch = "wasm32"))]
    if n >= PARALLEL_PRODUCT {
        use rayon::prelude::*;
        out.par_chunks_mut(n.div_ceil(2))
            .enumerate()
            .for_each(|(half, chunk)| {
                let first = half * n.div_ceil(2);
                for (k, o) in chunk.iter_mut().enumerate() {
                    let i = first + k;
                    *o = row_dot(&matrix[i * n..(i + 1) * n]);
                }
            });
        return;
    }
    for (i, o) in out.iter_mut().enumerate() {
        *o = row_dot(&matrix[i * n..(i + 1) * n]);
    }
}

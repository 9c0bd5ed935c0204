//! A dense LU with partial pivoting on two threads, with look-ahead (natively): the `f32`
//! factorisation of the mixed-precision path ([`mixed`](super::mixed)).
//!
//! In `f32` faer's recursive LU of `n = 1000` runs on two cores at about 1.15x its one-thread
//! speed (8.7 against 10 ms here), while its matrix products alone scale by 1.8x: the panels
//! run one thread at a time. This is the right-looking
//! blocked LU with one panel of look-ahead: while one thread brings the next panel up to date
//! and factorises it (faer's own LU on the tall panel), the other updates the rest of the
//! trailing matrix in column chunks; whichever is done first takes chunks from the rest
//! (rayon's work stealing). A panel's pivoting moves at most two rows a pivot, and only those
//! rows are moved in the other columns; the factors and permutation come out as faer's
//! `lu_in_place` gives them, so faer's solves read them unchanged.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::factor;
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_unit_lower_triangular_in_place;
use faer::traits::ComplexField;
use faer::{Accum, MatMut, MatRef, Par};
use rayon::prelude::*;

/// Columns of a panel.
const PANEL: usize = 96;
/// Columns of a chunk of the trailing update (the unit of work stealing).
const CHUNK: usize = 128;

/// Factorise the column-major `n x n` matrix `a` in place as faer's `lu_in_place` does (`L`
/// unit lower and `U` in place, `forward`/`inverse` the row permutation: row `i` of `L U` is
/// row `forward[i]` of `a`), on two threads.
pub(crate) fn factor_in_place<T: ComplexField + Copy + Send + Sync + From<f32>>(
    a: &mut [T],
    n: usize,
    forward: &mut [usize],
    inverse: &mut [usize],
) {
    assert_eq!(a.len(), n * n, "matrix buffer of the wrong size");
    for (i, f) in forward.iter_mut().enumerate() {
        *f = i;
    }
    if n > 0 {
        let first = PANEL.min(n);
        let mut moves = factor_panel(a, n, 0, first);
        let mut k = 0;
        loop {
            // Rows `moves` of `k..n` took the rows `from` (both relative to `k`): the panel's
            // interchanges, applied to the permutation and to every other column.
            permute(forward, k, &moves, &mut Vec::new());
            let kb = PANEL.min(n - k);
            let next = k + kb;
            let (left, after_left) = a.split_at_mut(k * n);
            let (current, after) = after_left.split_at_mut(kb * n);
            let current = &*current;
            if next >= n {
                permute_columns(left, n, k, &moves);
                break;
            }
            let nkb = PANEL.min(n - next);
            let (next_panel, rest) = after.split_at_mut(nkb * n);
            let mut next_moves = Moves::default();
            rayon::join(
                || {
                    permute_columns(next_panel, n, k, &moves);
                    update(next_panel, n, current, k, kb);
                    next_moves = factor_panel(next_panel, n, next, nkb);
                },
                || {
                    rest.par_chunks_mut(CHUNK * n).for_each(|chunk| {
                        permute_columns(chunk, n, k, &moves);
                        update(chunk, n, current, k, kb);
                    });
                    permute_columns(left, n, k, &moves);
                },
            );
            moves = next_moves;
            k = next;
        }
    }
    for (i, &f) in forward.iter().enumerate() {
        inverse[f] = i;
    }
}

/// The rows a panel's pivoting moved, relative to the panel's first row: row `to[j]` took the
/// row that was at `from[j]`.
#[derive(Default)]
struct Moves {
    to: Vec<usize>,
    from: Vec<usize>,
}

/// Apply `moves` (relative to row `k`) to `column`, through `taken` (scratch).
fn permute<T: Copy>(column: &mut [T], k: usize, moves: &Moves, taken: &mut Vec<T>) {
    taken.clear();
    taken.extend(moves.from.iter().map(|&r| column[k + r]));
    for (&r, &v) in moves.to.iter().zip(taken.iter()) {
        column[k + r] = v;
    }
}

/// Apply `moves` to every column of `columns` (whole columns of `n` rows).
fn permute_columns<T: Copy>(columns: &mut [T], n: usize, k: usize, moves: &Moves) {
    let mut taken = Vec::with_capacity(moves.from.len());
    for column in columns.chunks_exact_mut(n) {
        permute(column, k, moves, &mut taken);
    }
}

/// Bring `columns` (whole columns, already interchanged) up to date with the factorised panel
/// `current` (columns `k..k + kb`): `U_12 = L_11^-1 A_12`, then `A_22 -= L_21 U_12`.
fn update<T: ComplexField + Copy + From<f32>>(
    columns: &mut [T],
    n: usize,
    current: &[T],
    k: usize,
    kb: usize,
) {
    let width = columns.len() / n;
    if width == 0 {
        return;
    }
    let panel = MatRef::from_column_major_slice(current, n, kb);
    let l11 = panel.submatrix(k, 0, kb, kb);
    let l21 = panel.submatrix(k + kb, 0, n - k - kb, kb);
    let block = MatMut::from_column_major_slice_mut(columns, n, width);
    let (mut top, bottom) = block.split_at_row_mut(k + kb);
    solve_unit_lower_triangular_in_place(l11, top.as_mut().subrows_mut(k, kb), Par::Seq);
    matmul(
        bottom,
        Accum::Add,
        l21,
        top.as_ref().subrows(k, kb),
        T::from(-1.0),
        Par::Seq,
    );
}

/// Factorise the panel held in `columns` (columns `k..k + kb`, rows `k..n`) with faer's LU,
/// and return the rows its pivoting moved.
fn factor_panel<T: ComplexField + Copy>(columns: &mut [T], n: usize, k: usize, kb: usize) -> Moves {
    let rows = n - k;
    let mut forward = vec![0usize; rows];
    let mut inverse = vec![0usize; rows];
    let mut buffer = MemBuffer::new(factor::lu_in_place_scratch::<usize, T>(
        rows,
        kb,
        Par::Seq,
        Default::default(),
    ));
    let panel = MatMut::from_column_major_slice_mut(&mut columns[..n * kb], n, kb);
    factor::lu_in_place(
        panel.subrows_mut(k, rows),
        &mut forward,
        &mut inverse,
        Par::Seq,
        MemStack::new(&mut buffer),
        Default::default(),
    );
    // Partial pivoting moves at most two rows a pivot.
    let to: Vec<usize> = (0..rows).filter(|&i| forward[i] != i).collect();
    let from = to.iter().map(|&i| forward[i]).collect();
    Moves { to, from }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::lu::partial_pivoting::solve;
    use faer::perm::PermRef;
    use faer::{Conj, Mat};

    /// A matrix whose partial pivoting interchanges rows at every step: no diagonal dominance.
    fn matrix(n: usize) -> Vec<f64> {
        let mut state = 12_345u64;
        (0..n * n)
            .map(|_| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    /// The factors solve the system as faer's own do, and the permutation is faer's kind: for
    /// sizes below, at and across the panel width, in `f64` and in `f32`.
    #[test]
    fn the_factors_solve_the_system_through_faers_solve() {
        for n in [1, 5, PANEL, PANEL + 1, 3 * PANEL + 17, 700] {
            let a = matrix(n);
            let b: Vec<f64> = (0..n).map(|i| ((i * 7 % 13) as f64 - 6.0) / 6.0).collect();
            let (mut f64_lu, mut f32_lu) = (a.clone(), a.iter().map(|&v| v as f32).collect());
            for (name, bound) in [("f64", 1e-11), ("f32", 5e-4)] {
                let (mut forward, mut inverse) = (vec![0; n], vec![0; n]);
                let x: Vec<f64> = if name == "f64" {
                    factor_in_place(&mut f64_lu, n, &mut forward, &mut inverse);
                    let mut x = Mat::from_fn(n, 1, |i, _| b[i]);
                    solve_with(&f64_lu, n, &forward, &inverse, x.as_mut());
                    (0..n).map(|i| x[(i, 0)]).collect()
                } else {
                    let lu: &mut Vec<f32> = &mut f32_lu;
                    factor_in_place(lu, n, &mut forward, &mut inverse);
                    let mut x = Mat::from_fn(n, 1, |i, _| b[i] as f32);
                    solve_with(lu, n, &forward, &inverse, x.as_mut());
                    (0..n).map(|i| f64::from(x[(i, 0)])).collect()
                };
                let mut sorted = forward.clone();
                sorted.sort_unstable();
                assert!(
                    sorted.iter().enumerate().all(|(i, &f)| i == f),
                    "{n}: not a permutation"
                );
                // Column-major `a` is the matrix solved.
                let residual = (0..n)
                    .map(|i| {
                        let ax: f64 = (0..n).map(|j| a[j * n + i] * x[j]).sum();
                        (ax - b[i]).abs()
                    })
                    .fold(0.0f64, f64::max);
                let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                assert!(
                    residual <= bound * scale * n as f64,
                    "{name} {n}: residual {residual:e}"
                );
            }
        }
    }

    fn solve_with<T: ComplexField>(
        lu: &[T],
        n: usize,
        forward: &[usize],
        inverse: &[usize],
        rhs: MatMut<'_, T>,
    ) {
        let lu = MatRef::from_column_major_slice(lu, n, n);
        let perm = PermRef::new_checked(forward, inverse, n);
        let mut buffer = MemBuffer::new(solve::solve_in_place_scratch::<usize, T>(n, 1, Par::Seq));
        solve::solve_in_place_with_conj(
            lu,
            lu,
            perm,
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut buffer),
        );
    }
}

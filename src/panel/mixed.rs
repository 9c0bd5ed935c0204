//! Mixed-precision direct solves: an `f32` LU of the `f64` matrix (half the memory traffic and
//! twice the vector width of an `f64` one), refined in `f64` to the `f64` answer.
//!
//! Iterative refinement: `x = LU32^-1 b`, then `x += LU32^-1 (b - A x)` with the residual in `f64`
//! on the kept matrix. Each sweep shrinks the error by about `condition * 6e-8`, so it converges
//! where the condition estimate is below [`MAX_CONDITION`]; there the factorisation is accepted,
//! otherwise it is refused with [`Fallback::Conditioned`] and the caller factorises in `f64`. A
//! solve that stops improving is refused with [`Fallback::Stalled`].

use super::dense::parallelism;
use super::matvec;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Conj, MatMut, MatRef, Par};

/// Condition estimate above which refinement is not trusted to converge quickly.
pub const MAX_CONDITION: f64 = 1e5;
/// Relative residual `||b - A x|| / ||b||` a refined solve reaches (a few ulps of `f64`).
pub const REFINED_RESIDUAL: f64 = 1e-14;
/// Refinement sweeps before a solve is refused.
const MAX_SWEEPS: usize = 8;
/// Size from which the `f32` factorisation is the two-thread blocked LU with look-ahead
/// ([`blocked_lu`](super::blocked_lu)), natively: a fresh full re-plan of 1000 unknowns about
/// 15-20 % faster than faer's recursive LU on two threads (in `f64` faer's is as fast, so the
/// exact factorisation keeps it).
#[cfg(not(target_arch = "wasm32"))]
const BLOCKED_SIZE: usize = 400;

/// Why the mixed-precision path was not used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fallback {
    /// The condition estimate exceeds [`MAX_CONDITION`].
    Conditioned(f64),
    /// Refinement stopped improving at this relative residual.
    Stalled(f64),
}

impl Fallback {
    /// The reason as a read-out names it.
    pub fn name(self) -> &'static str {
        match self {
            Fallback::Conditioned(_) => "condition estimate above the mixed-precision limit",
            Fallback::Stalled(_) => "mixed-precision refinement stalled",
        }
    }
}

/// The `f32` LU factors of a square matrix, as the in-place factorisation of its transpose
/// (as [`DenseLu`](super::dense::DenseLu)).
pub struct MixedLu {
    n: usize,
    factors: Vec<f32>,
    forward: Vec<usize>,
    inverse: Vec<usize>,
}

impl std::fmt::Debug for MixedLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MixedLu").field("n", &self.n).finish()
    }
}

impl MixedLu {
    /// Factorise the row-major `n x n` matrix `rows` in `f32`.
    pub fn factor_rows(rows: &[f64], n: usize) -> Self {
        assert_eq!(rows.len(), n * n, "matrix buffer of the wrong size");
        let mut factors: Vec<f32> = rows.iter().map(|&v| v as f32).collect();
        let mut forward = vec![0usize; n];
        let mut inverse = vec![0usize; n];
        #[cfg(not(target_arch = "wasm32"))]
        if n >= BLOCKED_SIZE {
            super::blocked_lu::factor_in_place(&mut factors, n, &mut forward, &mut inverse);
            return MixedLu {
                n,
                factors,
                forward,
                inverse,
            };
        }
        let par = parallelism(n);
        let mut buffer = MemBuffer::new(factor::lu_in_place_scratch::<usize, f32>(
            n,
            n,
            par,
            Default::default(),
        ));
        factor::lu_in_place(
            MatMut::from_column_major_slice_mut(&mut factors, n, n),
            &mut forward,
            &mut inverse,
            par,
            MemStack::new(&mut buffer),
            Default::default(),
        );
        MixedLu {
            n,
            factors,
            forward,
            inverse,
        }
    }

    /// Order of the matrix.
    pub fn size(&self) -> usize {
        self.n
    }

    /// Overwrite `b` with the `f32` solve `A^-1 b` (or `A^-T b`).
    fn solve32(&self, b: &mut [f32], of_a: bool) {
        let n = self.n;
        if n == 0 {
            return;
        }
        let lu = MatRef::from_column_major_slice(&self.factors, n, n);
        let perm = PermRef::new_checked(&self.forward, &self.inverse, n);
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        let par = Par::Seq;
        if of_a {
            let mut buffer = MemBuffer::new(solve::solve_transpose_in_place_scratch::<usize, f32>(
                n, 1, par,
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
            let mut buffer = MemBuffer::new(solve::solve_in_place_scratch::<usize, f32>(n, 1, par));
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

    /// `A^-1 v` in `f32` arithmetic, returned in `f64` (one unrefined correction).
    fn correction(&self, v: &[f64], of_a: bool) -> Vec<f64> {
        // Scaled into f32 range: the residuals of late sweeps are tiny.
        let scale = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if scale == 0.0 || !scale.is_finite() {
            return vec![if scale == 0.0 { 0.0 } else { f64::NAN }; v.len()];
        }
        let mut b: Vec<f32> = v.iter().map(|&x| (x / scale) as f32).collect();
        self.solve32(&mut b, of_a);
        b.iter().map(|&x| f64::from(x) * scale).collect()
    }

    /// Hager-Higham estimate of `||A^-1||_1` from the `f32` factors (ample for a condition
    /// estimate, which is good to a factor of a few anyway).
    pub fn inverse_norm1_estimate(&self) -> f64 {
        let n = self.n;
        if n == 0 {
            return 0.0;
        }
        let mut x = vec![1.0 / n as f64; n];
        let mut estimate = 0.0;
        for _ in 0..5 {
            x = self.correction(&x, true);
            let y_norm: f64 = x.iter().map(|v| v.abs()).sum();
            if !y_norm.is_finite() {
                return f64::INFINITY;
            }
            if y_norm <= estimate {
                break;
            }
            estimate = y_norm;
            let z: Vec<f64> = x
                .iter()
                .map(|&v| if v >= 0.0 { 1.0 } else { -1.0 })
                .collect();
            let z = self.correction(&z, false);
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

    /// Solve `A x = b` for the row-major `f64` matrix `matrix` these factors approximate, refined
    /// to [`REFINED_RESIDUAL`]. Returns the solution and the sweeps spent, or why it stopped.
    pub fn solve_refined(&self, matrix: &[f64], b: &[f64]) -> Result<(Vec<f64>, usize), Fallback> {
        let n = self.n;
        let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        if b_norm == 0.0 {
            return Ok((vec![0.0; n], 0));
        }
        let mut x = self.correction(b, true);
        let mut ax = vec![0.0; n];
        let mut last = f64::INFINITY;
        for sweep in 1..=MAX_SWEEPS {
            matvec::product(matrix, &x, &mut ax);
            let r: Vec<f64> = b.iter().zip(&ax).map(|(p, q)| p - q).collect();
            let residual = r.iter().map(|v| v * v).sum::<f64>().sqrt() / b_norm;
            if residual <= REFINED_RESIDUAL {
                return Ok((x, sweep));
            }
            // A residual that is not at least halved (or is not a number) has stalled.
            if residual.is_nan() || residual >= 0.5 * last {
                return Err(Fallback::Stalled(residual));
            }
            last = residual;
            let d = self.correction(&r, true);
            for (xi, di) in x.iter_mut().zip(&d) {
                *xi += di;
            }
        }
        Err(Fallback::Stalled(last))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matrix(n: usize, coupling: f64) -> Vec<f64> {
        (0..n * n)
            .map(|k| {
                let (i, j) = (k / n, k % n);
                if i == j {
                    2.0 + (i % 5) as f64 * 0.3
                } else {
                    coupling * (((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.45)
                        / (1.0 + (i as f64 - j as f64).abs())
                }
            })
            .collect()
    }

    #[test]
    fn refinement_reaches_the_f64_answer() {
        let n = 60;
        let a = matrix(n, 1.0);
        let lu = MixedLu::factor_rows(&a, n);
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).cos()).collect();
        let (x, sweeps) = lu.solve_refined(&a, &b).expect("refined");
        assert!(
            sweeps >= 2,
            "an f32 solve alone is not f64-accurate ({sweeps})"
        );
        let exact = {
            let dense = super::super::dense::DenseLu::factor_rows(a.clone(), n);
            let mut y = b.clone();
            dense.solve(&mut y);
            y
        };
        let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = x
            .iter()
            .zip(&exact)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        assert!(err <= 1e-13 * scale, "refined solve off by {err:e}");
        let cond = super::super::dense::norm1_rows(&a, n) * lu.inverse_norm1_estimate();
        assert!(cond > 1.0 && cond < 100.0, "condition {cond}");
    }

    #[test]
    fn a_nearly_singular_matrix_stalls_and_says_so() {
        // Two equal rows but for 1e-9: condition ~1e9, beyond what f32 refinement can fix.
        let n = 20;
        let mut a = matrix(n, 0.5);
        for j in 0..n {
            a[n + j] = a[j] * (1.0 + 1e-9);
        }
        let lu = MixedLu::factor_rows(&a, n);
        let cond = super::super::dense::norm1_rows(&a, n) * lu.inverse_norm1_estimate();
        assert!(cond > MAX_CONDITION, "condition {cond:e}");
        let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        match lu.solve_refined(&a, &b) {
            Err(Fallback::Stalled(r)) => assert!(r > REFINED_RESIDUAL),
            Ok((x, _)) => panic!("refinement claimed convergence: {x:?}"),
            Err(other) => panic!("unexpected {other:?}"),
        }
    }
}

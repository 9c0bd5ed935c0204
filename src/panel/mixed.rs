//! Mixed-precision direct solves: an `f32` LU of the `f64` matrix (half the memory traffic and
//! twice the vector width of an `f64` one), refined in `f64` to the `f64` answer.
//!
//! Iterative refinement: `x = LU32^-1 b`, then `x += LU32^-1 (b - A x)` with the residual in `f64`
//! on the kept matrix. Each sweep shrinks the error by at most about `condition * 6e-8` (in
//! practice by far more: paper-fig4's 976 unknowns at a condition of 1.03e5 reach the `f64`
//! answer in 3 sweeps), so it converges where the condition estimate is below
//! [`MAX_CONDITION`]; there the factorisation is accepted, otherwise it is refused with
//! [`Fallback::Conditioned`] and the caller factorises in `f64`. A refined solve reaches the
//! relative residual [`REFINED_RESIDUAL`] and, above a condition of `1e5`, a normwise backward
//! error small enough that its forward error, at most the condition times the backward error,
//! stays within [`FORWARD_ERROR`] ([`Target`]). A solve that stops improving before it gets there
//! is refused with [`Fallback::Stalled`].

use super::dense::parallelism;
use super::matvec;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Conj, MatMut, MatRef, Par};

/// Condition estimate above which refinement is not trusted to converge: a backward error of
/// `FORWARD_ERROR / condition` would be `1e-15`, a few ulps of `f64`.
pub const MAX_CONDITION: f64 = 1e6;
/// Relative residual `||b - A x|| / ||b||` a refined solve reaches (a few ulps of `f64`).
pub const REFINED_RESIDUAL: f64 = 1e-14;
/// Relative forward error (1-norm) a refined solve is held to, through its backward error.
pub const FORWARD_ERROR: f64 = 1e-9;
/// Refinement sweeps before a solve is refused.
const MAX_SWEEPS: usize = 8;

/// What a refined solve must reach: the relative residual [`REFINED_RESIDUAL`] and, where the
/// condition estimate is above `FORWARD_ERROR / REFINED_RESIDUAL` (`1e5`), the normwise backward
/// error `||b - A x||_1 / (||A||_1 ||x||_1) <= FORWARD_ERROR / condition`. The relative forward
/// error is at most the condition times that backward error, so it stays within
/// [`FORWARD_ERROR`]; below `1e5` the residual alone keeps it there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// `||A||_1`.
    a_norm1: f64,
    /// The backward error to reach, where the condition calls for one.
    backward_error: Option<f64>,
}

impl Target {
    /// The target for a matrix of 1-norm `a_norm1` and condition estimate `condition`.
    pub fn new(a_norm1: f64, condition: f64) -> Self {
        let backward = FORWARD_ERROR / condition;
        Target {
            a_norm1,
            backward_error: (backward < REFINED_RESIDUAL).then_some(backward),
        }
    }

    /// Whether `x`, whose residual is `r` at the relative residual `relative`, meets the target.
    fn met(&self, relative: f64, r: &[f64], x: &[f64]) -> bool {
        let one = |v: &[f64]| v.iter().map(|e| e.abs()).sum::<f64>();
        relative <= REFINED_RESIDUAL
            && self
                .backward_error
                .is_none_or(|eta| one(r) <= eta * self.a_norm1 * one(x))
    }
}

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
    /// to `target`. Returns the solution and the sweeps spent, or why it stopped.
    pub fn solve_refined(
        &self,
        matrix: &[f64],
        b: &[f64],
        target: Target,
    ) -> Result<(Vec<f64>, usize), Fallback> {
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
            if target.met(residual, &r, &x) {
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
        let norm = super::super::dense::norm1_rows(&a, n);
        let cond = norm * lu.inverse_norm1_estimate();
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).cos()).collect();
        let (x, sweeps) = lu
            .solve_refined(&a, &b, Target::new(norm, cond))
            .expect("refined");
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
        assert!(cond > 1.0 && cond < 100.0, "condition {cond}");
    }

    #[test]
    fn a_condition_above_1e5_refines_to_the_forward_error_it_is_held_to() {
        // Two rows equal but for 1e-5: a condition between 1e5 and the limit, where the
        // residual alone would not keep the forward error within FORWARD_ERROR. The right-hand
        // side is that of a solution of order one, as a flow's is.
        let n = 40;
        let mut a = matrix(n, 0.5);
        for j in 0..n {
            a[n + j] = a[j] * (1.0 + 1e-5) + if j == 1 { 1e-5 } else { 0.0 };
        }
        let lu = MixedLu::factor_rows(&a, n);
        let norm = super::super::dense::norm1_rows(&a, n);
        let cond = norm * lu.inverse_norm1_estimate();
        assert!(cond > 1e5 && cond < MAX_CONDITION, "condition {cond:e}");
        let truth: Vec<f64> = (0..n).map(|i| (i as f64 * 0.61).sin() + 0.2).collect();
        let mut b = vec![0.0; n];
        matvec::product(&a, &truth, &mut b);
        let target = Target::new(norm, cond);
        let (x, sweeps) = match lu.solve_refined(&a, &b, target) {
            Ok(v) => v,
            Err(e) => panic!("condition {cond:e}: {e:?}"),
        };
        let mut ax = vec![0.0; n];
        matvec::product(&a, &x, &mut ax);
        let r: Vec<f64> = b.iter().zip(&ax).map(|(p, q)| p - q).collect();
        let one = |v: &[f64]| v.iter().map(|e| e.abs()).sum::<f64>();
        let backward = one(&r) / (norm * one(&x));
        assert!(
            backward * cond <= FORWARD_ERROR,
            "backward error {backward:e} at condition {cond:e} ({sweeps} sweeps)"
        );
        let err = x
            .iter()
            .zip(&truth)
            .map(|(p, q)| (p - q).abs())
            .sum::<f64>()
            / one(&truth);
        assert!(err <= FORWARD_ERROR, "refined solve off by {err:e}");
    }

    #[test]
    fn above_1e5_the_target_asks_for_the_backward_error_as_well() {
        // A residual of 5e-15 of ||b|| on a solution of 1-norm 1 with ||A||_1 = 1: a backward
        // error of 5e-15 (r and x of one entry each). Enough at a condition of 1e4 (forward
        // error at most 5e-11) and at 1e5; not at 5e5 (2.5e-9 > FORWARD_ERROR).
        let (r, x) = ([5e-15], [1.0]);
        assert!(Target::new(1.0, 1e4).met(5e-15, &r, &x));
        assert!(Target::new(1.0, 1e5).met(5e-15, &r, &x));
        assert!(!Target::new(1.0, 5e5).met(5e-15, &r, &x));
        assert!(Target::new(1.0, 5e5).met(1e-15, &[1e-15], &x));
        // The relative residual is asked for at every condition.
        assert!(!Target::new(1.0, 1.0).met(2e-14, &[1e-20], &x));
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
        let norm = super::super::dense::norm1_rows(&a, n);
        let cond = norm * lu.inverse_norm1_estimate();
        assert!(cond > MAX_CONDITION, "condition {cond:e}");
        let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        match lu.solve_refined(&a, &b, Target::new(norm, 1.0)) {
            Err(Fallback::Stalled(r)) => assert!(r > REFINED_RESIDUAL),
            Ok((x, _)) => panic!("refinement claimed convergence: {x:?}"),
            Err(other) => panic!("unexpected {other:?}"),
        }
    }
}

//! The direct solve of a whole panel system: a checked factorisation, in `f64`, or for large
//! systems in `f32` with `f64` refinement ([`mixed`](super::mixed)) where the condition estimate
//! allows, falling back to `f64` with the reason named.

use super::dense::{self, DenseLu};
use super::mixed::{self, Fallback, MixedLu};
use super::solver::MAX_CONDITION;
use crate::error::{Error, Result};
use std::sync::OnceLock;

/// Unknowns from which a full factorisation is tried in `f32` with `f64` refinement. Below it
/// the `f64` LU is cheap, and every preset stays on it (bit for bit as before).
pub const MIXED_MIN_SIZE: usize = 512;

/// A factorisation of one system's matrix.
pub enum Direct {
    /// `f64` LU.
    Exact(DenseLu),
    /// `f32` LU, refined on the kept `f64` matrix; the `f64` LU is made once if a solve's
    /// refinement stalls.
    Mixed {
        /// The `f32` factors.
        lu: MixedLu,
        /// The `f64` factorisation made after a stalled refinement.
        fallback: OnceLock<DenseLu>,
        /// What a refined solve must reach.
        target: mixed::Target,
    },
}

impl std::fmt::Debug for Direct {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Direct::Exact(lu) => write!(f, "Exact({})", lu.size()),
            Direct::Mixed { lu, .. } => write!(f, "Mixed({})", lu.size()),
        }
    }
}

/// A checked factorisation.
pub struct Factored {
    /// The factorisation.
    pub direct: Direct,
    /// 1-norm condition estimate.
    pub condition: f64,
    /// Why the mixed-precision path was not taken (`None` where it was, or below its size).
    pub fallback: Option<&'static str>,
}

fn exact(rows: Vec<f64>, n: usize, norm: f64) -> Result<(DenseLu, f64)> {
    let lu = DenseLu::factor_rows(rows, n);
    let condition = if n == 0 {
        1.0
    } else {
        norm * lu.inverse_norm1_estimate()
    };
    if !(condition.is_finite() && condition < MAX_CONDITION) {
        return Err(Error::IllConditioned {
            unknowns: n,
            condition,
        });
    }
    Ok((lu, condition))
}

/// Factorise the row-major `n x n` matrix `rows` and refuse it when singular or ill-conditioned:
/// in `f32` with refinement from [`MIXED_MIN_SIZE`] unknowns when `mixed` and the condition
/// estimate is below [`mixed::MAX_CONDITION`] (the caller keeps `rows` for the refinement),
/// else in `f64` (on a copy when `rows` is borrowed, in place when it is owned).
pub fn factor(rows: std::borrow::Cow<'_, [f64]>, n: usize, mixed: bool) -> Result<Factored> {
    let norm = dense::norm1_rows(&rows, n);
    let mut fallback = None;
    if mixed && n >= MIXED_MIN_SIZE {
        let lu = MixedLu::factor_rows(&rows, n);
        let condition = norm * lu.inverse_norm1_estimate();
        if condition.is_finite() && condition < mixed::MAX_CONDITION {
            return Ok(Factored {
                direct: Direct::Mixed {
                    lu,
                    fallback: OnceLock::new(),
                    target: mixed::Target::new(norm, condition),
                },
                condition,
                fallback: None,
            });
        }
        fallback = Some(Fallback::Conditioned(condition).name());
    }
    let (lu, condition) = exact(rows.into_owned(), n, norm)?;
    Ok(Factored {
        direct: Direct::Exact(lu),
        condition,
        fallback,
    })
}

impl Direct {
    /// Whether this is the mixed-precision factorisation.
    pub fn is_mixed(&self) -> bool {
        matches!(self, Direct::Mixed { .. })
    }

    /// `A^-1 b` for `A` the row-major `matrix` that was factorised (read by the mixed
    /// factorisation only; may be empty for an exact one). Returns the solution and why
    /// refinement fell back, if it did.
    pub fn solve(&self, matrix: &[f64], b: &[f64]) -> Result<(Vec<f64>, Option<&'static str>)> {
        match self {
            Direct::Exact(lu) => {
                let mut x = b.to_vec();
                lu.solve(&mut x);
                Ok((x, None))
            }
            Direct::Mixed {
                lu,
                fallback,
                target,
            } => {
                if let Some(exact) = fallback.get() {
                    let mut x = b.to_vec();
                    exact.solve(&mut x);
                    return Ok((x, Some(Fallback::Stalled(f64::NAN).name())));
                }
                match lu.solve_refined(matrix, b, *target) {
                    Ok((x, _)) => Ok((x, None)),
                    Err(why) => {
                        let n = lu.size();
                        let norm = dense::norm1_rows(matrix, n);
                        let (exact, _) = exact(matrix.to_vec(), n, norm)?;
                        let mut x = b.to_vec();
                        exact.solve(&mut x);
                        // A solve beside this one may have kept its own meanwhile: the same
                        // matrix's factors, so either serves.
                        fallback.get_or_init(|| exact);
                        Ok((x, Some(why.name())))
                    }
                }
            }
        }
    }
}

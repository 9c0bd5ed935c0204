//! Restarted GMRES with right preconditioning, for the incremental re-plans.
//!
//! With right preconditioning the residual GMRES minimises is the true residual `b - A x`,
//! so the stopping test is on the quantity the caller bounds; the final residual is
//! recomputed from scratch with one more product so rounding in the recurrences cannot hide
//! a miss.

/// How a GMRES run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GmresReport {
    /// Matrix-vector products spent (one per inner iteration, plus restarts and the check).
    pub iterations: usize,
    /// `||b - A x|| / ||b||` recomputed at the end (0 for a zero right-hand side).
    pub relative_residual: f64,
    /// Whether the bound was reached.
    pub converged: bool,
}

/// Solve `A x = b` to `||b - A x|| <= tol ||b||`, starting from `x`.
///
/// `apply(v, out)` writes `A v` to `out`; `precondition(v)` overwrites `v` with `M^-1 v`.
/// At most `max_iterations` products; the Krylov basis is restarted every `restart` steps.
pub fn gmres(
    mut apply: impl FnMut(&[f64], &mut [f64]),
    mut precondition: impl FnMut(&mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iterations: usize,
    restart: usize,
) -> GmresReport {
    let n = b.len();
    let b_norm = norm(b);
    let mut products = 0;
    let mut residual = vec![0.0; n];
    let mut work = vec![0.0; n];
    let true_residual = |apply: &mut dyn FnMut(&[f64], &mut [f64]),
                         x: &[f64],
                         out: &mut [f64],
                         work: &mut [f64]| {
        apply(x, work);
        for i in 0..n {
            out[i] = b[i] - work[i];
        }
        norm(out)
    };
    if b_norm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return GmresReport {
            iterations: 0,
            relative_residual: 0.0,
            converged: true,
        };
    }
    let restart = restart.max(1);
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(restart + 1);
    let mut hessenberg = vec![vec![0.0; restart]; restart + 1];
    let (mut cs, mut sn) = (vec![0.0; restart], vec![0.0; restart]);
    let mut g = vec![0.0; restart + 1];
    let mut r_norm = true_residual(&mut apply, x, &mut residual, &mut work);
    products += 1;
    while r_norm > tol * b_norm && products < max_iterations {
        basis.clear();
        basis.push(residual.iter().map(|v| v / r_norm).collect());
        g.iter_mut().for_each(|v| *v = 0.0);
        g[0] = r_norm;
        let mut steps = 0;
        for j in 0..restart {
            if products >= max_iterations {
                break;
            }
            // w = A M^-1 v_j
            let mut z = basis[j].clone();
            precondition(&mut z);
            apply(&z, &mut work);
            products += 1;
            let mut w = work.clone();
            // Modified Gram-Schmidt, twice for the orthogonality the 1e-10 bound needs.
            for h_col in hessenberg.iter_mut() {
                h_col[j] = 0.0;
            }
            for _ in 0..2 {
                for (i, v) in basis.iter().enumerate() {
                    let h = dot(&w, v);
                    hessenberg[i][j] += h;
                    for (wk, vk) in w.iter_mut().zip(v) {
                        *wk -= h * vk;
                    }
                }
            }
            let h_next = norm(&w);
            hessenberg[j + 1][j] = h_next;
            // Apply the earlier Givens rotations to the new column, then make a new one.
            for i in 0..j {
                let (a, b2) = (hessenberg[i][j], hessenberg[i + 1][j]);
                hessenberg[i][j] = cs[i] * a + sn[i] * b2;
                hessenberg[i + 1][j] = -sn[i] * a + cs[i] * b2;
            }
            let (a, b2) = (hessenberg[j][j], hessenberg[j + 1][j]);
            let r = a.hypot(b2);
            (cs[j], sn[j]) = if r > 0.0 { (a / r, b2 / r) } else { (1.0, 0.0) };
            hessenberg[j][j] = r;
            hessenberg[j + 1][j] = 0.0;
            g[j + 1] = -sn[j] * g[j];
            g[j] *= cs[j];
            steps = j + 1;
            let breakdown = h_next <= 1e-300;
            if g[j + 1].abs() <= 0.5 * tol * b_norm || breakdown {
                break;
            }
            basis.push(w.iter().map(|v| v / h_next).collect());
        }
        if steps == 0 {
            break;
        }
        // Back-substitute y from the triangular Hessenberg, x += M^-1 V y.
        let mut y = vec![0.0; steps];
        for i in (0..steps).rev() {
            let mut s = g[i];
            for k in i + 1..steps {
                s -= hessenberg[i][k] * y[k];
            }
            y[i] = if hessenberg[i][i] != 0.0 {
                s / hessenberg[i][i]
            } else {
                0.0
            };
        }
        let mut update = vec![0.0; n];
        for (yk, v) in y.iter().zip(&basis) {
            for (u, vk) in update.iter_mut().zip(v) {
                *u += yk * vk;
            }
        }
        precondition(&mut update);
        for (xi, u) in x.iter_mut().zip(&update) {
            *xi += u;
        }
        r_norm = true_residual(&mut apply, x, &mut residual, &mut work);
        products += 1;
        if !r_norm.is_finite() {
            break;
        }
    }
    GmresReport {
        iterations: products,
        relative_residual: r_norm / b_norm,
        converged: r_norm <= tol * b_norm,
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Euclidean norm.
pub(crate) fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matrix(n: usize) -> Vec<f64> {
        (0..n * n)
            .map(|k| {
                let (i, j) = (k / n, k % n);
                let coupling = 0.3 / (1.0 + (i as f64 - j as f64).abs());
                if i == j {
                    2.0 + 0.1 * i as f64
                } else {
                    coupling
                }
            })
            .collect()
    }

    #[test]
    fn reaches_the_bound_with_and_without_restarts() {
        let n = 40;
        let a = matrix(n);
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        let apply = |v: &[f64], out: &mut [f64]| {
            for i in 0..n {
                out[i] = (0..n).map(|j| a[i * n + j] * v[j]).sum();
            }
        };
        for restart in [5, 50] {
            let mut x = vec![0.0; n];
            let report = gmres(apply, |_| {}, &b, &mut x, 1e-12, 400, restart);
            assert!(report.converged, "restart {restart}: {report:?}");
            let mut ax = vec![0.0; n];
            apply(&x, &mut ax);
            let err: f64 = ax
                .iter()
                .zip(&b)
                .map(|(p, q)| (p - q).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(err <= 1e-11, "restart {restart}: residual {err:e}");
        }
        // A Jacobi preconditioner helps: fewer products for the same bound.
        let mut x0 = vec![0.0; n];
        let plain = gmres(apply, |_| {}, &b, &mut x0, 1e-12, 400, 50);
        let mut x1 = vec![0.0; n];
        let jacobi = gmres(
            apply,
            |v: &mut [f64]| {
                for (i, vi) in v.iter_mut().enumerate() {
                    *vi /= a[i * n + i];
                }
            },
            &b,
            &mut x1,
            1e-12,
            400,
            50,
        );
        assert!(jacobi.converged && jacobi.iterations <= plain.iterations);
        // A bound it cannot reach in the budget is reported, not hidden.
        let mut x2 = vec![0.0; n];
        let short = gmres(apply, |_| {}, &b, &mut x2, 1e-14, 3, 50);
        assert!(!short.converged && short.relative_residual > 1e-14);
    }
}

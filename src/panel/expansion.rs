//! Multipole and local expansions of the unknowns' velocity about a centre, read off the exact
//! panel kernel on a check circle: the compression of the couplings between a moving body and
//! the static world in the Schur drag ([`schur`](super::schur)).
//!
//! In complex form the velocity `w = u - i v` of singularities inside the disc `|z - c| < r_in`
//! is, outside it, the multipole series `w(z) = sum_k a_k (r / (z - c))^(k+1)`; that of
//! singularities outside `|z - c| > r_out` is, inside, the local series
//! `w(z) = sum_l b_l ((z - c) / r)^l`. On the check circle `|z - c| = r` (between the two radii)
//! both are Fourier series, so `a_k` and `b_l` are discrete Fourier coefficients of `w` sampled
//! there by the same row kernels that fill the matrix ([`Layout::fill_velocity`]): no element
//! needs its own moment formula, and the expansion of a body does not depend on how it got where
//! it is (a rigid move or turn only changes the samples).
//!
//! Accuracy: the series are cut after `P` terms with `(r_in / r_out)^P` below [`TOLERANCE`], and
//! the circle carries enough points that aliasing stays below it too. The normal velocity at a
//! control point with unit normal `n` is `Re(w n)`; every coefficient is stored as its real and
//! imaginary part, so the maps here are plain real matrices.

use super::assembly::{Layout, Scratch};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use glam::DVec2;
use std::f64::consts::TAU;

/// Relative size of the first dropped term of either series.
pub const TOLERANCE: f64 = 1e-14;
/// Most complex terms a frame uses (a ratio of radii close to 1 would need more).
pub const MAX_TERMS: usize = 96;

/// Rows of each kind a drag checks outright where a frame's series are weakest, and rows spread
/// over the rest ([`spot_rows`]).
pub(crate) const SPOT_WORST: usize = 8;
const SPOT_SPREAD: usize = 4;
/// Samples (check points x unknowns) from which a transform's samples are taken on two
/// threads (natively): a frame's local series over a whole scene, not a step's multipole.
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_SAMPLES: usize = 20_000;

/// The rows to check outright, from `(score, row)` pairs: the [`SPOT_WORST`] of highest score
/// (where the series are weakest) and [`SPOT_SPREAD`] spread over all, ascending.
pub(crate) fn spot_rows(scored: &[(f64, usize)]) -> Vec<usize> {
    let mut worst: Vec<(f64, usize)> = Vec::with_capacity(SPOT_WORST + 1);
    for &(score, row) in scored {
        let at = worst
            .iter()
            .position(|w| score > w.0)
            .unwrap_or(worst.len());
        if at < SPOT_WORST {
            worst.insert(at, (score, row));
            worst.truncate(SPOT_WORST);
        }
    }
    let mut rows: Vec<usize> = worst.iter().map(|w| w.1).collect();
    let stride = (scored.len() / SPOT_SPREAD).max(1);
    rows.extend(scored.iter().step_by(stride).map(|s| s.1));
    rows.sort_unstable();
    rows.dedup();
    rows
}

/// The expansion frame: a centre, the check circle and the number of terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Centre of both series (m).
    pub centre: DVec2,
    /// Radius of the disc holding the expanded (moving) singularities (m).
    pub r_in: f64,
    /// Radius outside which the other singularities and the rows lie (m).
    pub r_out: f64,
    /// Check-circle radius (m), the geometric mean of the two.
    pub r_check: f64,
    /// Complex terms of each series.
    pub terms: usize,
    /// Points on the check circle.
    pub points: usize,
}

/// The complex product of `a` and `b` (as `x + i y`).
#[inline]
pub(crate) fn mul(a: DVec2, b: DVec2) -> DVec2 {
    DVec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

#[inline]
fn div(a: DVec2, b: DVec2) -> DVec2 {
    let d = b.length_squared();
    DVec2::new(a.x * b.x + a.y * b.y, a.y * b.x - a.x * b.y) / d
}

impl Frame {
    /// A frame about `centre` for singularities within `r_in` and rows and other singularities
    /// beyond `r_out`; `None` when the radii are too close for [`MAX_TERMS`] terms.
    pub fn new(centre: DVec2, r_in: f64, r_out: f64) -> Option<Self> {
        Self::with_tolerance(centre, r_in, r_out, TOLERANCE)
    }

    /// [`Frame::new`] with the series cut at `tolerance` instead of [`TOLERANCE`] (for a caller
    /// that refines what the series miss).
    pub fn with_tolerance(centre: DVec2, r_in: f64, r_out: f64, tolerance: f64) -> Option<Self> {
        if !(r_in > 0.0 && r_out > r_in && centre.is_finite() && tolerance > 0.0 && tolerance < 1.0)
        {
            return None;
        }
        let ratio = r_in / r_out;
        let terms = (tolerance.ln() / ratio.ln()).ceil() as usize;
        if terms > MAX_TERMS {
            return None;
        }
        let terms = terms.max(4);
        Some(Frame {
            centre,
            r_in,
            r_out,
            r_check: (r_in * r_out).sqrt(),
            terms,
            // Aliasing: (r_in / r_check)^points = sqrt(ratio)^points, below the tolerance.
            points: 2 * terms + 4,
        })
    }

    /// Real coefficients per series (twice the complex terms).
    pub fn width(&self) -> usize {
        2 * self.terms
    }

    /// Point `q` of the check circle and its angle.
    fn check_point(&self, q: usize) -> (DVec2, f64) {
        let phi = TAU * q as f64 / self.points as f64;
        (
            self.centre + self.r_check * DVec2::new(phi.cos(), phi.sin()),
            phi,
        )
    }

    /// `(u, v)` of every unknown in `columns` (of the bodies marked in `mask`) at each check
    /// point: `2 points x columns`, row-major, the `u` rows first.
    fn samples(&self, layout: &Layout, mask: &[bool], columns: &[usize]) -> Vec<f64> {
        let q_count = self.points;
        let n = columns.len();
        let mut out = vec![0.0; 2 * q_count * n];
        let (out_u, out_v) = out.split_at_mut(q_count * n);
        let sample =
            |q: usize,
             dst_u: &mut [f64],
             dst_v: &mut [f64],
             (row_u, row_v, scratch): &mut (Vec<f64>, Vec<f64>, Scratch)| {
                let (p, _) = self.check_point(q);
                layout.fill_velocity(p, row_u, row_v, Some(mask), scratch);
                for ((du, dv), &c) in dst_u.iter_mut().zip(dst_v.iter_mut()).zip(columns) {
                    *du = row_u[c];
                    *dv = row_v[c];
                }
            };
        let buffers = || {
            (
                vec![0.0; layout.size()],
                vec![0.0; layout.size()],
                Scratch::default(),
            )
        };
        if n == 0 {
            return out;
        }
        // Natively the check points are spread over the cores: a frame samples every far
        // static unknown at each of them.
        #[cfg(not(target_arch = "wasm32"))]
        if n * q_count >= PARALLEL_SAMPLES {
            use rayon::prelude::*;
            out_u
                .par_chunks_mut(n)
                .zip(out_v.par_chunks_mut(n))
                .enumerate()
                .for_each_init(buffers, |b, (q, (du, dv))| sample(q, du, dv, b));
            return out;
        }
        let mut b = buffers();
        for (q, (du, dv)) in out_u.chunks_mut(n).zip(out_v.chunks_mut(n)).enumerate() {
            sample(q, du, dv, &mut b);
        }
        out
    }

    /// Multipole coefficients (`width x columns`, row-major: `Re a_k`, `Im a_k` per term) of
    /// the unknowns `columns`, which belong to the bodies marked in `mask`; those bodies must
    /// lie within `r_in`.
    pub fn multipole(&self, layout: &Layout, mask: &[bool], columns: &[usize]) -> Vec<f64> {
        self.transform(layout, mask, columns, true)
    }

    /// Local coefficients (`width x columns`: `Re b_l`, `Im b_l` per term) of the unknowns
    /// `columns` of the bodies marked in `mask`, which must lie beyond `r_out`.
    pub fn local(&self, layout: &Layout, mask: &[bool], columns: &[usize]) -> Vec<f64> {
        self.transform(layout, mask, columns, false)
    }

    fn transform(
        &self,
        layout: &Layout,
        mask: &[bool],
        columns: &[usize],
        outgoing: bool,
    ) -> Vec<f64> {
        let n = columns.len();
        let q_count = self.points;
        let samples = self.samples(layout, mask, columns);
        let width = self.width();
        // One product of the Fourier weights (`width x 2 points`: the `u` samples' weights,
        // then the `v` samples') with the samples (`2 points x n`): a dense kernel rather than
        // a loop per term, the bulk of a frame's cost over a whole scene's unknowns.
        let inv = 1.0 / q_count as f64;
        let mut weights = vec![0.0; width * 2 * q_count];
        for t in 0..self.terms {
            // Multipole a_k: frequency -(k+1), w e^{i(k+1)phi}; local b_l: w e^{-i l phi}.
            let freq = if outgoing {
                t as f64 + 1.0
            } else {
                -(t as f64)
            };
            let (re, im) =
                weights[2 * t * 2 * q_count..(2 * t + 2) * 2 * q_count].split_at_mut(2 * q_count);
            for q in 0..q_count {
                let (_, phi) = self.check_point(q);
                let theta = freq * phi;
                let (c, s) = (theta.cos() * inv, theta.sin() * inv);
                // (u - i v)(c + i s) = (u c + v s) + i (u s - v c).
                re[q] = c;
                re[q_count + q] = s;
                im[q] = s;
                im[q_count + q] = -c;
            }
        }
        let mut out = vec![0.0; width * n];
        if n > 0 {
            matmul(
                MatMut::from_row_major_slice_mut(&mut out, width, n),
                Accum::Replace,
                MatRef::from_row_major_slice(&weights, width, 2 * q_count),
                MatRef::from_row_major_slice(&samples, 2 * q_count, n),
                1.0,
                Par::Seq,
            );
        }
        out
    }

    /// The normal velocity along `normal` at `z` (beyond `r_out`) per real multipole
    /// coefficient, written to `out` (length [`Frame::width`]).
    pub fn multipole_row(&self, z: DVec2, normal: DVec2, out: &mut [f64]) {
        let rho = div(DVec2::new(self.r_check, 0.0), z - self.centre);
        let mut power = rho;
        for k in 0..self.terms {
            let g = mul(normal, power);
            // Re(a g) = Re a Re g - Im a Im g.
            out[2 * k] = g.x;
            out[2 * k + 1] = -g.y;
            power = mul(power, rho);
        }
    }

    /// The normal velocity along `normal` at `z` (within `r_in`) per real local coefficient.
    pub fn local_row(&self, z: DVec2, normal: DVec2, out: &mut [f64]) {
        let t = (z - self.centre) / self.r_check;
        let mut power = DVec2::X;
        for l in 0..self.terms {
            let h = mul(normal, power);
            out[2 * l] = h.x;
            out[2 * l + 1] = -h.y;
            power = mul(power, t);
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::geometry;
    use crate::panel::body::Body;
    use crate::panel::solver::Method;

    /// A disc of `n` panels (shared with the far drag's tests).
    pub(crate) fn circle(center: DVec2, r: f64, n: usize) -> Body {
        Body {
            name: "c".into(),
            sources: Vec::new(),
            interior: center,
            contour: geometry::circle_polygon(center, r, n, 0.2),
        }
    }

    /// The series reproduce the kernel's own entries: a body's multipole at rows far away and
    /// the far body's local series at the near body's rows, to the tolerance, for every method;
    /// and cut at a looser tolerance, to that one.
    #[test]
    fn both_series_reproduce_the_matrix_entries() {
        for (method, tolerance, bound) in Method::ALL
            .into_iter()
            .flat_map(|m| [(m, TOLERANCE, 1e-12), (m, 1e-8, 1e-8)])
        {
            let bodies = vec![
                circle(DVec2::new(0.1, -0.2), 0.3, 40),
                circle(DVec2::new(1.9, 0.4), 0.4, 50),
            ];
            let layout = Layout::new(method, &bodies);
            let size = layout.size();
            let (matrix, _) = crate::panel::assembly::assemble_rows(&layout);
            let frame =
                Frame::with_tolerance(DVec2::new(0.1, -0.2), 0.35, 1.2, tolerance).expect("frame");
            let near = layout.body_indices(0);
            let far = layout.body_indices(1);
            let scale = matrix.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let width = frame.width();
            // Body 0's columns at body 1's rows through body 0's multipole.
            let moments = frame.multipole(&layout, &[true, false], &near);
            let mut basis = vec![0.0; width];
            let mut worst: f64 = 0.0;
            for &i in &far {
                let Some((z, n)) = layout.row_control(i) else {
                    continue;
                };
                frame.multipole_row(z, n, &mut basis);
                for (j, &c) in near.iter().enumerate() {
                    let series: f64 = (0..width)
                        .map(|r| basis[r] * moments[r * near.len() + j])
                        .sum();
                    worst = worst.max((series - matrix[i * size + c]).abs());
                }
            }
            assert!(
                worst <= bound * scale,
                "{} at {tolerance:e}: multipole off by {worst:e}",
                method.name()
            );
            // Body 1's columns at body 0's rows through body 1's local series.
            let local = frame.local(&layout, &[false, true], &far);
            let mut worst: f64 = 0.0;
            for &i in &near {
                let Some((z, n)) = layout.row_control(i) else {
                    continue;
                };
                frame.local_row(z, n, &mut basis);
                for (j, &c) in far.iter().enumerate() {
                    let series: f64 = (0..width)
                        .map(|r| basis[r] * local[r * far.len() + j])
                        .sum();
                    worst = worst.max((series - matrix[i * size + c]).abs());
                }
            }
            assert!(
                worst <= bound * scale,
                "{} at {tolerance:e}: local off by {worst:e}",
                method.name()
            );
        }
    }

    #[test]
    fn radii_too_close_are_refused() {
        assert!(Frame::new(DVec2::ZERO, 1.0, 1.05).is_none());
        assert!(Frame::new(DVec2::ZERO, 1.0, 0.5).is_none());
        let f = Frame::new(DVec2::ZERO, 1.0, 2.0).expect("frame");
        assert!(0.5f64.powi(f.terms as i32) <= TOLERANCE);
        let loose = Frame::with_tolerance(DVec2::ZERO, 1.0, 2.0, 1e-8).expect("frame");
        assert_eq!(loose.terms, 27);
        assert!(Frame::with_tolerance(DVec2::ZERO, 1.0, 2.0, 1.0).is_none());
        assert!(Frame::with_tolerance(DVec2::ZERO, 1.0, 2.0, f64::NAN).is_none());
    }
}

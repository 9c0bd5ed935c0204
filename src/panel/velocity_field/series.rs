//! Multipole series of the panels' complex velocity `w = u - i v` about a centre `c`,
//! `w = sum_k a_k (rho / (z - c))^(k+1)`: built from the panels' moments, moved to a larger
//! disc's centre, and summed.
//!
//! A panel from `a` to `b` carrying a complex density `q(s) = sigma(s) - i gamma(s)` (source
//! minus `i` times vortex, both linear along it) induces `w(z) = (1 / 2 pi) int q / (z - zeta)
//! ds`. Expanding `1 / (z - zeta)` about `c` gives `a_k = (L / 2 pi rho) int_0^1 q(t) u(t)^k
//! dt` with `u = (zeta - c) / rho` running straight from `u0` to `u1`. Written in the two end
//! densities, the integrals are the sums `S_k = sum_j u0^(k-j) u1^j` and `T_k = sum_j (j + 1)
//! u0^(k-j) u1^j`: positive weights on products of size at most `|u|^k`, with no difference of
//! near-equal numbers (the closed form `(u1^(k+1) - u0^(k+1)) / (u1 - u0)` loses digits to one
//! on a short panel).
//!
//! A series moves to a parent centre `c'` of radius `rho'` exactly (the parent's first
//! [`TERMS`] moments are fixed by the child's): with `s = (c - c') / rho'` and `alpha = rho /
//! rho'`, `a'_j = sum_i C(j, i) s^(j-i) alpha^(i+1) a_i`. Every term is bounded by the
//! child's disc lying inside the parent's, so this too is stable.

use glam::DVec2;
use std::f64::consts::TAU;

/// Complex terms of a series.
pub const TERMS: usize = 40;
/// A series is summed to the first term below this fraction of its leading one's scale,
/// `2^-53.15` ...
#[cfg(test)]
const CUT: f64 = 1e-16;
/// ... so its terms must span `2 log2(1 / CUT)` half-octaves of `|p - c| / rho`, rounded up.
const CUT_HALF_OCTAVES: usize = 107;

/// A multipole series `w = sum_k a_k (rho / (z - c))^(k+1)`, `a_k` as `(re, im)`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Multipole {
    pub(super) centre: DVec2,
    pub(super) rho: f64,
    pub(super) coefficients: [DVec2; TERMS],
}

/// The complex product of `(re, im)` pairs.
#[inline(always)]
fn complex_mul(a: DVec2, b: DVec2) -> DVec2 {
    DVec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

impl Multipole {
    /// An empty series about `centre`, scaled by `rho` (the radius of the disc holding what
    /// it will carry).
    pub(super) fn new(centre: DVec2, rho: f64) -> Self {
        Multipole {
            centre,
            rho: rho.max(f64::MIN_POSITIVE.sqrt()),
            coefficients: [DVec2::ZERO; TERMS],
        }
    }

    /// Add the panel `a -> b` whose complex density `sigma - i gamma` runs linearly from
    /// `q_a` at `a` to `q_b` at `b`.
    #[cfg(test)]
    pub(super) fn add_panel(&mut self, a: DVec2, b: DVec2, q_a: DVec2, q_b: DVec2) {
        self.add_panels(1, |_| (a, b, q_a, q_b));
    }

    /// Add `count` panels, panel `k` from `a` to `b` with its complex density `sigma - i
    /// gamma` running linearly from `q_a` to `q_b`, `(a, b, q_a, q_b) = panel(k)`. [`LANES`]
    /// panels go through the recurrences side by side, a form the vectoriser keeps in vector
    /// registers.
    pub(super) fn add_panels(
        &mut self,
        count: usize,
        panel: impl Fn(usize) -> (DVec2, DVec2, DVec2, DVec2),
    ) {
        // Per-lane sums of every coefficient (re, im), folded into the series at the end.
        let mut sum_re = [[0.0; LANES]; TERMS];
        let mut sum_im = [[0.0; LANES]; TERMS];
        let inv_rho = 1.0 / self.rho;
        for first in (0..count).step_by(LANES) {
            let mut lane = Lanes::default();
            for l in 0..LANES.min(count - first) {
                let (a, b, q_a, q_b) = panel(first + l);
                let u0 = (a - self.centre) * inv_rho;
                let u1 = (b - self.centre) * inv_rho;
                let scale = a.distance(b) * inv_rho / TAU;
                lane.set(l, u0, u1, q_a * scale, q_b * scale);
            }
            lane.accumulate(&mut sum_re, &mut sum_im);
        }
        for (k, a_k) in self.coefficients.iter_mut().enumerate() {
            *a_k += DVec2::new(sum_re[k].iter().sum(), sum_im[k].iter().sum());
        }
    }

    /// Add `child`'s series, moved to this one's centre (the child's disc must lie inside
    /// this one's).
    pub(super) fn add_translated(&mut self, child: &Multipole) {
        let s = (child.centre - self.centre) / self.rho;
        let alpha = child.rho / self.rho;
        let mut alpha_pow = alpha;
        for i in 0..TERMS {
            // beta = alpha^(i+1) a_i, carried through s^(j-i) C(j, i) for j >= i.
            let beta = child.coefficients[i] * alpha_pow;
            alpha_pow *= alpha;
            let mut term = beta;
            let mut binomial = 1.0;
            for j in i..TERMS {
                if j > i {
                    term = complex_mul(term, s);
                    // C(j, i) = C(j - 1, i) j / (j - i).
                    binomial = binomial * j as f64 / (j - i) as f64;
                }
                self.coefficients[j] += term * binomial;
            }
        }
    }

    /// The series' velocity `(u, v)` at `p`, at least `far_ratio` (> 1) times `rho` from the
    /// centre: only the terms above [`CUT`] of the leading scale, `(rho / |p - c|)^k` (about
    /// 16 at ten radii).
    #[inline]
    pub(super) fn velocity(&self, p: DVec2) -> DVec2 {
        let d = p - self.centre;
        let r2 = d.length_squared();
        // rho / (z - c) = rho conj(d) / |d|^2.
        let zeta = DVec2::new(d.x, -d.y) * (self.rho / r2);
        let terms = terms_at(r2 / (self.rho * self.rho));
        let mut power = zeta;
        let mut w = DVec2::ZERO;
        for a in &self.coefficients[..terms] {
            w += complex_mul(*a, power);
            power = complex_mul(power, zeta);
        }
        DVec2::new(w.x, -w.y)
    }
}

/// Panels a series' moments take side by side: a vector register's `f64`s (AVX2's four
/// natively, simd128's two in the page, where four lanes cost 3 kB of gzipped wasm).
const LANES: usize = if cfg!(target_arch = "wasm32") { 2 } else { 4 };

/// `1 / ((k + 1)(k + 2))`: the moments' common factor.
const MOMENT_SCALE: [f64; TERMS] = {
    let mut out = [0.0; TERMS];
    let mut k = 0;
    while k < TERMS {
        out[k] = 1.0 / ((k as f64 + 1.0) * (k as f64 + 2.0));
        k += 1;
    }
    out
};

/// [`LANES`] panels' ends `u0`, `u1` (scaled to the series' disc) and end densities, split
/// into real and imaginary parts; unused lanes carry zero densities.
#[derive(Default)]
struct Lanes {
    u0r: [f64; LANES],
    u0i: [f64; LANES],
    u1r: [f64; LANES],
    u1i: [f64; LANES],
    qar: [f64; LANES],
    qai: [f64; LANES],
    qbr: [f64; LANES],
    qbi: [f64; LANES],
}

impl Lanes {
    fn set(&mut self, l: usize, u0: DVec2, u1: DVec2, q_a: DVec2, q_b: DVec2) {
        (self.u0r[l], self.u0i[l], self.u1r[l], self.u1i[l]) = (u0.x, u0.y, u1.x, u1.y);
        (self.qar[l], self.qai[l], self.qbr[l], self.qbi[l]) = (q_a.x, q_a.y, q_b.x, q_b.y);
    }

    /// Add each lane's moments into `sum_re` / `sum_im` (per term, per lane): with `P = u1^k`,
    /// `S_k = u0 S_(k-1) + P` and `T_k = u0 T_(k-1) + (k + 1) P` (see the module docs), term
    /// `k` is `(q_a ((k + 2) S_k - T_k) + q_b T_k) / ((k + 1)(k + 2))`.
    fn accumulate(&self, sum_re: &mut [[f64; LANES]; TERMS], sum_im: &mut [[f64; LANES]; TERMS]) {
        super::super::fastmath::vectorized(
            #[inline(always)]
            || self.accumulate_kernel(sum_re, sum_im),
        )
    }

    #[inline(always)]
    fn accumulate_kernel(
        &self,
        sum_re: &mut [[f64; LANES]; TERMS],
        sum_im: &mut [[f64; LANES]; TERMS],
    ) {
        let (mut pr, mut pi) = ([1.0; LANES], [0.0; LANES]);
        let (mut sr, mut si) = ([1.0; LANES], [0.0; LANES]);
        let (mut tr, mut ti) = ([1.0; LANES], [0.0; LANES]);
        for k in 0..TERMS {
            let kf = k as f64;
            for l in 0..LANES {
                if k > 0 {
                    let (r, i) = (
                        pr[l] * self.u1r[l] - pi[l] * self.u1i[l],
                        pr[l] * self.u1i[l] + pi[l] * self.u1r[l],
                    );
                    (pr[l], pi[l]) = (r, i);
                    let (r, i) = (
                        self.u0r[l] * sr[l] - self.u0i[l] * si[l] + pr[l],
                        self.u0r[l] * si[l] + self.u0i[l] * sr[l] + pi[l],
                    );
                    (sr[l], si[l]) = (r, i);
                    let (r, i) = (
                        self.u0r[l] * tr[l] - self.u0i[l] * ti[l] + pr[l] * (kf + 1.0),
                        self.u0r[l] * ti[l] + self.u0i[l] * tr[l] + pi[l] * (kf + 1.0),
                    );
                    (tr[l], ti[l]) = (r, i);
                }
                let (start_r, start_i) = (sr[l] * (kf + 2.0) - tr[l], si[l] * (kf + 2.0) - ti[l]);
                let re = self.qar[l] * start_r - self.qai[l] * start_i + self.qbr[l] * tr[l]
                    - self.qbi[l] * ti[l];
                let im = self.qar[l] * start_i
                    + self.qai[l] * start_r
                    + self.qbr[l] * ti[l]
                    + self.qbi[l] * tr[l];
                sum_re[k][l] += re * MOMENT_SCALE[k];
                sum_im[k][l] += im * MOMENT_SCALE[k];
            }
        }
    }
}

/// Terms a series needs at `ratio2 = |p - c|^2 / rho^2`: the least `k` with `ratio^-k` below
/// [`CUT`], from the binary exponent of `ratio2` (its floor: a term or two more, never fewer),
/// so no logarithm is taken per evaluation.
#[inline]
fn terms_at(ratio2: f64) -> usize {
    let octaves = ((ratio2.to_bits() >> 52) & 0x7ff) as i64 - 1023;
    if octaves < 1 {
        return TERMS;
    }
    // ratio^k >= 2^(octaves k / 2) must reach 1 / CUT.
    (CUT_HALF_OCTAVES / octaves as usize + 2).min(TERMS)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direct complex velocity of a panel with linear complex density, by Gauss-Legendre
    /// quadrature at a point far from it.
    fn direct(a: DVec2, b: DVec2, q_a: DVec2, q_b: DVec2, z: DVec2) -> DVec2 {
        // The 8-point rule on 64 sub-intervals: converged to rounding far from the panel.
        let (x, w) = gauss_legendre_8();
        let mut sum = DVec2::ZERO;
        let pieces = 64;
        let len = a.distance(b);
        for piece in 0..pieces {
            for (xi, wi) in x.iter().zip(&w) {
                let t = (piece as f64 + 0.5 + 0.5 * xi) / pieces as f64;
                let zeta = a + (b - a) * t;
                let q = q_a * (1.0 - t) + q_b * t;
                let dz = z - zeta;
                // q / dz = q conj(dz) / |dz|^2.
                let inv = DVec2::new(dz.x, -dz.y) / dz.length_squared();
                sum += complex_mul(q, inv) * (0.5 * wi / pieces as f64);
            }
        }
        let w = sum * (len / TAU);
        DVec2::new(w.x, -w.y)
    }

    fn gauss_legendre_8() -> ([f64; 8], [f64; 8]) {
        let x = [
            -0.960_289_856_497_536_3,
            -0.796_666_477_413_626_7,
            -0.525_532_409_916_329,
            -0.183_434_642_495_649_8,
            0.183_434_642_495_649_8,
            0.525_532_409_916_329,
            0.796_666_477_413_626_7,
            0.960_289_856_497_536_3,
        ];
        let w = [
            0.101_228_536_290_376_26,
            0.222_381_034_453_374_47,
            0.313_706_645_877_887_3,
            0.362_683_783_378_362,
            0.362_683_783_378_362,
            0.313_706_645_877_887_3,
            0.222_381_034_453_374_47,
            0.101_228_536_290_376_26,
        ];
        (x, w)
    }

    fn panels() -> Vec<(DVec2, DVec2, DVec2, DVec2)> {
        // Three panels of a small bent contour, with sources and vortices of both signs.
        vec![
            (
                DVec2::new(0.1, 0.0),
                DVec2::new(0.3, 0.1),
                DVec2::new(0.5, -1.2),
                DVec2::new(-0.3, 0.7),
            ),
            (
                DVec2::new(0.3, 0.1),
                DVec2::new(0.2, 0.35),
                DVec2::new(0.0, 2.0),
                DVec2::new(0.0, -1.0),
            ),
            (
                DVec2::new(0.2, 0.35),
                DVec2::new(-0.1, 0.2),
                DVec2::new(1.0, 0.0),
                DVec2::new(1.0, 0.0),
            ),
        ]
    }

    #[test]
    fn a_series_from_the_moments_is_the_panels_field_far_away() {
        let centre = DVec2::new(0.1, 0.15);
        let mut series = Multipole::new(centre, 0.3);
        for &(a, b, qa, qb) in &panels() {
            series.add_panel(a, b, qa, qb);
        }
        for (k, ratio) in [3.0, 5.0, 20.0].into_iter().enumerate() {
            let z = centre + DVec2::from_angle(0.7 + k as f64) * (0.3 * ratio);
            let want: DVec2 = panels()
                .iter()
                .map(|&(a, b, qa, qb)| direct(a, b, qa, qb, z))
                .sum();
            let got = series.velocity(z);
            assert!(
                (got - want).length() <= 1e-13 * want.length(),
                "{ratio} radii: {got} against {want}"
            );
        }
    }

    #[test]
    fn a_moved_series_is_the_series_built_at_the_new_centre() {
        let child_centre = DVec2::new(0.1, 0.15);
        let mut child = Multipole::new(child_centre, 0.3);
        let parent_centre = DVec2::new(-0.4, 0.5);
        let mut built = Multipole::new(parent_centre, 1.2);
        for &(a, b, qa, qb) in &panels() {
            child.add_panel(a, b, qa, qb);
            built.add_panel(a, b, qa, qb);
        }
        let mut moved = Multipole::new(parent_centre, 1.2);
        moved.add_translated(&child);
        let scale = built.coefficients[0].length();
        for (k, (m, b)) in moved
            .coefficients
            .iter()
            .zip(&built.coefficients)
            .enumerate()
        {
            assert!(
                (*m - *b).length() <= 1e-14 * scale,
                "term {k}: {m} against {b}"
            );
        }
    }

    #[test]
    fn the_term_count_never_falls_short_of_the_cut() {
        for ratio in [1.6f64, 2.0, 3.0, 4.5, 10.0, 100.0, 1e4] {
            let terms = terms_at(ratio * ratio);
            let left = ratio.powi(-(terms as i32));
            assert!(
                terms == TERMS || left <= CUT,
                "{ratio}: {terms} terms leave {left:e}"
            );
            // And not many more than needed: within three of the least.
            let least = (CUT.ln() / (1.0 / ratio).ln()).ceil() as usize;
            assert!(
                terms <= least.max(1) + 3 || terms == TERMS,
                "{ratio}: {terms} > {least}"
            );
        }
    }
}

//! Registration of one scan's hits on an obstacle onto the previous scan's: the translation
//! ([`register`]: each new hit against the line through its nearest old hit and that hit's
//! scan-order neighbours) and the rigid motion, a rotation about the old hits' centroid plus a
//! translation ([`register_rigid`]: each new hit against a parabola fitted to its nearest old
//! hit's nearest neighbours, [`Surface`]), both linearised ICP iterated to convergence; pairs
//! farther than [`MATCH_DISTANCE_M`] are left out.
//!
//! A rotation is only seen where the surface is not round: a rotation of a disc about its
//! centre moves none of its hits, and a rotation about any other point looks like a
//! translation. [`Surface`] measures how far the hits stray from their best circle beside
//! their scatter, and [`is_round`] decides over a track's scans; [`register_rigid`] also gives
//! up where its normal matrix leaves the rotation too little information of its own. The
//! tracker then keeps the translation alone.

use crate::geometry;
use glam::DVec2;

/// Pairs of hits farther apart than this are left out of a registration (m).
pub const MATCH_DISTANCE_M: f64 = 0.06;
/// Iterations of a registration.
const REGISTRATION_STEPS: usize = 12;
/// Hits (itself included) a [`Patch`] of the surface at an old hit is fitted to in
/// [`register_rigid`]: its nearest ones, by distance rather than by index because a cluster
/// lists the laser's hits in scan order and then the proximity ring's points in outline order.
/// Eleven: with 1 cm range noise two neighbours' chord points anywhere (tens of degrees off);
/// through eleven hits 5-10 mm apart the spin a translating square gets from the noise fell
/// from sd 0.02 rad/s (seven) to 0.012; and the neighbourhood stays a few centimetres across,
/// so the patches a corner bends are few (with all hits within 3 cm instead, a slow slide along
/// a long bar turned it steadily, 0.04 rad/s in the `moving-gate` preset; now below 0.006).
const LINE_NEIGHBOURS: usize = 11;

/// How far, as a multiple of the hits' scatter about their patches, the hits must stray from
/// their best-fitting circle, in mean square over a track's recent scans, for its rotation
/// to be observable.
///
/// A rotation of a disc about its centre moves none of its hits, and about any other point it
/// is a translation; so the rotation is seen only as far as the surface is not round. The
/// scatter about the patches is the laser's noise, and a disc's hits stray from their circle
/// by the same: over six scans at 1 cm noise the ratio of a 0.18 m disc came out 0.94-1.04
/// (30 seeds), of a 3:1 ellipse (0.25 x 0.08 m) 1.16-1.38, of a 0.3 m square 2.2-3.2 and
/// more. 1.1 lies between the disc and the ellipse: an ellipse counts where its visible part
/// departs from a circle by about half the noise (sqrt(1.1^2 - 1) = 0.46 sigma) or more; a
/// rounder one's spin is lost in the noise (a 2:1 ellipse of 0.2 x 0.1 m at 1.3 m is
/// borderline at 1 cm noise), and the translation alone is the better model there.
/// Noiseless, only [`ROUND_FLOOR_M`] decides.
pub const ROUND_WITHIN_NOISE: f64 = 1.1;

/// Scans a track must have (this one included) before its roundness is trusted: a single
/// scan's ratio spreads over 0.93-1.15 on a disc at 1 cm noise, six scans' over 0.94-1.04.
pub const ROUND_MIN_SCANS: usize = 3;

/// Least stray from the best circle that counts as not round whatever the scatter (m): a
/// noiseless disc drawn as a polygon strays by its sagitta (0.1 mm for a 96-gon of 0.2 m).
pub const ROUND_FLOOR_M: f64 = 0.0003;

/// How far along the surface from its nearest old hit, in that hit's spacings to its nearest
/// neighbour, a new hit may lie and still be paired in [`register_rigid`]. Inside the old
/// hits' span a new hit lies within about half a spacing of the nearest (one with noise);
/// beyond its end, up to [`MATCH_DISTANCE_M`], where a curved surface has left the end's
/// patch.
const LINE_REACH_GAPS: f64 = 2.0;

/// Least share of the rotation's information that is left once the translation is solved for
/// (the Schur complement of the translation block in the normal matrix, over the rotation's
/// own diagonal entry), below which the rotation is taken as unobservable: a guard against a
/// numerically singular system. Measured while tuning (with line patches): 0.4-1 for a
/// square's corner, 0.02-0.25 for a noiseless 2:1 ellipse (the least near its tips, which look
/// like a small disc), below 0.01 for a noiseless disc; but 0.07-0.38 for a disc at 1 cm noise,
/// whose noisy normals give its rotation column a part of its own: hence [`is_round`].
pub const ROTATION_OBSERVABLE_MIN: f64 = 0.01;

/// Fewest pairs a rigid registration stands on. Fewer hits are a fragment of a surface (a
/// corner coming into view or being hidden), whose pairs change from scan to scan as much as
/// the surface moves; there a turn of a few hits' worth is no evidence of a spin. Twenty hits
/// are 0.1-0.2 m of surface at 1-2 m, a side of the smaller obstacles.
pub const MIN_RIGID_PAIRS: usize = 20;

/// A rigid motion between two scans: `p -> center + R(rotation_rad) (p - center) + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidStep {
    /// The old hits' centroid, about which the rotation turns (m).
    pub center: DVec2,
    /// Counter-clockwise rotation (rad).
    pub rotation_rad: f64,
    /// Translation (m).
    pub translation: DVec2,
}

impl RigidStep {
    /// Where the step carries `p`.
    pub fn apply(&self, p: DVec2) -> DVec2 {
        self.center
            + DVec2::from_angle(self.rotation_rad).rotate(p - self.center)
            + self.translation
    }
}

/// The translation that carries `old` onto `new` where they overlap (see the module docs). A
/// direction the surfaces do not fix (along a straight wall) gets no motion.
pub fn register(old: &[DVec2], new: &[DVec2]) -> DVec2 {
    let mut shift = DVec2::ZERO;
    if old.len() < 2 || new.is_empty() {
        return shift;
    }
    let normals: Vec<DVec2> = (0..old.len())
        .map(|i| {
            let a = old[i.saturating_sub(1)];
            let b = old[(i + 1).min(old.len() - 1)];
            geometry::perp(b - a).normalize_or_zero()
        })
        .collect();
    for _ in 0..REGISTRATION_STEPS {
        // Normal equations of sum ((q - p - shift - step) . n)^2 over the pairs.
        let (mut axx, mut axy, mut ayy, mut b) = (0.0, 0.0, 0.0, DVec2::ZERO);
        for &q in new {
            let Some((d2, k)) = old
                .iter()
                .enumerate()
                .map(|(k, &p)| ((p + shift).distance_squared(q), k))
                .min_by(|a, b| a.0.total_cmp(&b.0))
            else {
                continue;
            };
            if d2 > MATCH_DISTANCE_M * MATCH_DISTANCE_M {
                continue;
            }
            let n = normals[k];
            let r = (q - old[k] - shift).dot(n);
            axx += n.x * n.x;
            axy += n.x * n.y;
            ayy += n.y * n.y;
            b += n * r;
        }
        // A small ridge keeps an unobservable direction at rest instead of undefined.
        let ridge = 1e-6 * (axx + ayy) + 1e-12;
        let (axx, ayy) = (axx + ridge, ayy + ridge);
        let det = axx * ayy - axy * axy;
        if det <= 0.0 {
            break;
        }
        let step = DVec2::new(ayy * b.x - axy * b.y, axx * b.y - axy * b.x) / det;
        shift += step;
        if step.length() < 1e-7 {
            break;
        }
    }
    shift
}

/// The surface near an old hit, as [`register_rigid`] pairs a new hit with it: a parabola
/// `y = a + b x + c x^2` in the frame of the neighbourhood's principal line (origin at its
/// mean, x along it, y along its normal). A line alone misses a curved surface by the sagitta
/// of the hits' spacing, which on the tip of an ellipse turned the registration by a fifth of
/// a scan's rotation.
#[derive(Clone, Copy, Debug)]
struct Patch {
    /// The neighbourhood's mean.
    origin: DVec2,
    /// Unit direction of the principal line (x).
    tangent: DVec2,
    /// The parabola's coefficients `[a, b, c]`.
    coeffs: [f64; 3],
    /// Distance from the hit to its nearest other hit (m): the local spacing.
    gap_m: f64,
    /// Mean squared distance of the neighbourhood from the parabola (m^2), corrected for the
    /// three coefficients it took: the laser's noise variance.
    scatter2: f64,
}

/// The surface's patch at each of `points` (see [`Patch`]), fitted to its [`LINE_NEIGHBOURS`]
/// nearest points; `None` for a point with no neighbour.
fn fitted_patches(points: &[DVec2]) -> Vec<Option<Patch>> {
    points
        .iter()
        .map(|&p| {
            let mut by_distance: Vec<(f64, DVec2)> =
                points.iter().map(|&q| (q.distance_squared(p), q)).collect();
            by_distance.sort_by(|a, b| a.0.total_cmp(&b.0));
            by_distance.truncate(LINE_NEIGHBOURS);
            let n = by_distance.len();
            if n < 2 {
                return None;
            }
            let m = by_distance.iter().map(|d| d.1).sum::<DVec2>() / n as f64;
            let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
            for (_, q) in &by_distance {
                let d = *q - m;
                sxx += d.x * d.x;
                sxy += d.x * d.y;
                syy += d.y * d.y;
            }
            let tangent = DVec2::from_angle(0.5 * (2.0 * sxy).atan2(sxx - syy));
            let normal = geometry::perp(tangent);
            // Least squares of the parabola; a straight line where it is singular.
            let (mut a, mut b) = ([[0.0; 3]; 3], [0.0; 3]);
            for (_, q) in &by_distance {
                let (x, y) = ((*q - m).dot(tangent), (*q - m).dot(normal));
                let row = [1.0, x, x * x];
                for r in 0..3 {
                    for c in 0..3 {
                        a[r][c] += row[r] * row[c];
                    }
                    b[r] += row[r] * y;
                }
            }
            let coeffs = if n > 3 {
                solve3(a, b).unwrap_or([0.0; 3])
            } else {
                [0.0; 3]
            };
            let patch = Patch {
                origin: m,
                tangent,
                coeffs,
                gap_m: by_distance[1].0.sqrt(),
                scatter2: 0.0,
            };
            let residual2: f64 = by_distance
                .iter()
                .map(|(_, q)| patch.local(*q, m, tangent).2.powi(2))
                .sum();
            Some(Patch {
                scatter2: if n > 3 {
                    residual2 / (n - 3) as f64
                } else {
                    0.0
                },
                ..patch
            })
        })
        .collect()
}

impl Patch {
    /// For `q`, against this patch placed at `origin` along `tangent`: the point of the
    /// parabola at `q`'s abscissa, the parabola's unit normal there, and `q`'s distance from
    /// the parabola along that normal (to first order).
    fn local(&self, q: DVec2, origin: DVec2, tangent: DVec2) -> (DVec2, DVec2, f64) {
        let normal = geometry::perp(tangent);
        let (x, y) = ((q - origin).dot(tangent), (q - origin).dot(normal));
        let [a, b, c] = self.coeffs;
        let f = a + b * x + c * x * x;
        let slope = b + 2.0 * c * x;
        let norm = (1.0 + slope * slope).sqrt();
        let on_curve = origin + x * tangent + f * normal;
        (on_curve, (normal - slope * tangent) / norm, (y - f) / norm)
    }
}

/// One scan's hits on an obstacle, fitted once for the rigid registrations: a parabola patch
/// at each hit, and how far the hits stray from their best circle beside how far they scatter
/// about their patches (whether the surface is round within the noise, [`is_round`]).
#[derive(Clone, Debug, Default)]
pub struct Surface {
    points: Vec<DVec2>,
    patches: Vec<Option<Patch>>,
    /// Mean squared distance of the hits from their best-fitting circle (an algebraic fit;
    /// m^2); infinite where no circle fits (collinear hits).
    pub stray2_m2: f64,
    /// Mean squared scatter of the hits about their patches (m^2): the laser's noise.
    pub scatter2_m2: f64,
}

impl Surface {
    /// Fit `points` (one cluster of one scan, in scan order or not).
    pub fn fit(points: &[DVec2]) -> Self {
        let patches = fitted_patches(points);
        let scatter: Vec<f64> = patches.iter().flatten().map(|l| l.scatter2).collect();
        let scatter2_m2 = if scatter.is_empty() {
            0.0
        } else {
            scatter.iter().sum::<f64>() / scatter.len() as f64
        };
        Surface {
            points: points.to_vec(),
            patches,
            stray2_m2: circle_stray2(points),
            scatter2_m2,
        }
    }
}

/// Mean squared distance of `points` from their best-fitting circle (an algebraic fit, of
/// `|d|^2 + D d.x + E d.y + F = 0` over `d = p - mean`; m^2); infinite where none fits.
fn circle_stray2(points: &[DVec2]) -> f64 {
    if points.len() < 3 {
        return f64::INFINITY;
    }
    let n = points.len() as f64;
    let m = points.iter().sum::<DVec2>() / n;
    let (mut a, mut b) = ([[0.0; 3]; 3], [0.0; 3]);
    for p in points {
        let d = *p - m;
        let row = [d.x, d.y, 1.0];
        for r in 0..3 {
            for c in 0..3 {
                a[r][c] += row[r] * row[c];
            }
            b[r] -= row[r] * d.length_squared();
        }
    }
    let Some([dx, ey, f]) = solve3(a, b) else {
        return f64::INFINITY;
    };
    let center = m - 0.5 * DVec2::new(dx, ey);
    let r2 = 0.25 * (dx * dx + ey * ey) - f;
    if !(r2.is_finite() && r2 > 0.0) {
        return f64::INFINITY;
    }
    let radius = r2.sqrt();
    points
        .iter()
        .map(|p| (p.distance(center) - radius).powi(2))
        .sum::<f64>()
        / n
}

/// Whether a surface that strays `stray2_m2` from its best circle and scatters `scatter2_m2`
/// about its patches (both mean squares, or sums over the same scans) is round within the
/// noise: a stray within [`ROUND_WITHIN_NOISE`] times the scatter, or within [`ROUND_FLOOR_M`]
/// (`scans`: how many scans the sums take in; fewer than [`ROUND_MIN_SCANS`] count as round).
pub fn is_round(stray2_m2: f64, scatter2_m2: f64, scans: usize) -> bool {
    scans < ROUND_MIN_SCANS
        || stray2_m2 <= ROUND_FLOOR_M * ROUND_FLOOR_M * scans as f64
        || stray2_m2 <= ROUND_WITHIN_NOISE * ROUND_WITHIN_NOISE * scatter2_m2
}

/// Solve the symmetric 3 x 3 system `a x = b` (Cramer's rule); `None` when singular.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let det = det3(a);
    if !(det.is_finite() && det.abs() > 0.0) {
        return None;
    }
    let mut x = [0.0; 3];
    for (col, xc) in x.iter_mut().enumerate() {
        let mut m = a;
        for row in 0..3 {
            m[row][col] = b[row];
        }
        *xc = det3(m) / det;
    }
    Some(x)
}

/// The rigid motion (a rotation about the old hits' centroid and a translation) that carries
/// the hits of `old_surface` onto `new` where they overlap: linearised ICP with three
/// unknowns, each new hit against the parabola `Patch` of its nearest old hit, iterated. `None` where the rotation's share of the normal matrix is below
/// [`ROTATION_OBSERVABLE_MIN`] at some iteration, or on fewer than [`MIN_RIGID_PAIRS`] pairs;
/// then only [`register`]'s translation is known. Whether the surface is round enough for
/// its rotation to be lost in the noise is the caller's to decide beforehand ([`is_round`],
/// over several scans).
pub fn register_rigid(old_surface: &Surface, new: &[DVec2]) -> Option<RigidStep> {
    let (old, lines) = (&old_surface.points, &old_surface.patches);
    if old.len() < 3 || new.is_empty() {
        return None;
    }
    let center = old.iter().sum::<DVec2>() / old.len() as f64;
    let mut step = RigidStep {
        center,
        rotation_rad: 0.0,
        translation: DVec2::ZERO,
    };
    for _ in 0..REGISTRATION_STEPS {
        let moved: Vec<DVec2> = old.iter().map(|&p| step.apply(p)).collect();
        let rot = DVec2::from_angle(step.rotation_rad);
        let c = center + step.translation;
        // The pairs: (new hit, the nearest point of the moved patch of its nearest moved old
        // hit, the patch's normal there, the new hit's distance along it).
        let pairs: Vec<(DVec2, DVec2, DVec2, f64)> = new
            .iter()
            .filter_map(|&q| {
                let (d2, k) = moved
                    .iter()
                    .enumerate()
                    .map(|(k, &p)| (p.distance_squared(q), k))
                    .min_by(|a, b| a.0.total_cmp(&b.0))?;
                let patch = lines[k]?;
                let tangent = rot.rotate(patch.tangent);
                // A new hit beyond the old surface's end (farther along it from its nearest
                // old hit than the hits' spacing) has no old surface to lie on.
                let beyond = (q - moved[k]).dot(tangent).abs() > LINE_REACH_GAPS * patch.gap_m;
                if d2 > MATCH_DISTANCE_M * MATCH_DISTANCE_M || beyond {
                    return None;
                }
                let (on_curve, normal, r) = patch.local(q, step.apply(patch.origin), tangent);
                Some((q, on_curve, normal, r))
            })
            .collect();
        if pairs.len() < MIN_RIGID_PAIRS {
            return None;
        }
        // The rotation's column in length units over the pairs' RMS lever arm, so that the
        // three unknowns are on one scale.
        let lever = (pairs.iter().map(|p| p.1.distance_squared(c)).sum::<f64>()
            / pairs.len() as f64)
            .sqrt();
        if lever <= 0.0 {
            return None;
        }
        // Normal equations of sum (r - (dt + dphi perp(p - c)) . n)^2.
        let (mut a, mut b) = ([[0.0; 3]; 3], [0.0; 3]);
        for &(_, p, n, r) in &pairs {
            let j = [n.x, n.y, geometry::perp(p - c).dot(n) / lever];
            for row in 0..3 {
                for col in 0..3 {
                    a[row][col] += j[row] * j[col];
                }
                b[row] += j[row] * r;
            }
        }
        // The translation's ridge as in `register`: a direction along a straight side stays at
        // rest instead of undefined.
        let ridge = 1e-6 * (a[0][0] + a[1][1]) + 1e-12;
        a[0][0] += ridge;
        a[1][1] += ridge;
        // The rotation's information left over once the translation is solved for.
        let det_t = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        if !(det_t > 0.0 && a[2][2] > 0.0) {
            return None;
        }
        let (u, w) = (a[0][2], a[1][2]);
        let explained = (a[1][1] * u * u - 2.0 * a[0][1] * u * w + a[0][0] * w * w) / det_t;
        if (a[2][2] - explained) / a[2][2] < ROTATION_OBSERVABLE_MIN {
            return None;
        }
        let x = solve3(a, b)?;
        let dt = DVec2::new(x[0], x[1]);
        let dphi = x[2] / lever;
        // Compose: the increment turns about the moved centroid `c`, which is where
        // `center` goes, so the rotation adds and the translation adds.
        step.rotation_rad += dphi;
        step.translation += dt;
        if dt.length() + lever * dphi.abs() < 1e-7 {
            break;
        }
    }
    step.rotation_rad.is_finite().then_some(step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::test_hits::visible_arc;

    /// `n` hits along each of two sides of the square of half-size `h` about `center` turned by
    /// `angle`: a corner seen from outside.
    fn square_corner(center: DVec2, h: f64, angle: f64, n: usize) -> Vec<DVec2> {
        let r = DVec2::from_angle(angle);
        let side =
            |a: DVec2, b: DVec2| (0..n).map(move |k| a + (b - a) * (k as f64 + 0.5) / n as f64);
        let (a, b, c) = (DVec2::new(-h, -h), DVec2::new(h, -h), DVec2::new(h, h));
        side(a, b)
            .chain(side(b, c))
            .map(|p| center + r.rotate(p))
            .collect()
    }

    #[test]
    fn registration_recovers_a_translation_of_an_arc() {
        let a = visible_arc(DVec2::new(1.0, 1.0), 0.2, DVec2::new(1.0, 0.0), 60);
        let shift = DVec2::new(0.012, -0.007);
        let b: Vec<DVec2> = a.iter().map(|p| *p + shift).collect();
        assert!((register(&a, &b) - shift).length() < 1e-3);
    }

    #[test]
    fn rigid_registration_recovers_a_turn_of_a_corner() {
        let c = DVec2::new(1.0, 2.0);
        let a = square_corner(c, 0.15, 0.2, 40);
        let (turn, shift) = (0.06, DVec2::new(0.01, -0.004));
        let b = square_corner(c + shift, 0.15, 0.2 + turn, 40);
        let surface = Surface::fit(&a);
        assert!(!is_round(
            surface.stray2_m2,
            surface.scatter2_m2,
            ROUND_MIN_SCANS
        ));
        let step = register_rigid(&surface, &b).expect("a corner's rotation is observable");
        assert!((step.rotation_rad - turn).abs() < 1e-3, "{step:?}");
        // Every old hit lands on the new square within a millimetre.
        let worst = a
            .iter()
            .map(|&p| {
                let q = step.apply(p);
                b.iter()
                    .map(|&s| s.distance(q))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        assert!(worst < 0.004, "{worst}");
    }

    #[test]
    fn a_disc_is_round_and_an_ellipse_is_not() {
        let arc = visible_arc(DVec2::new(1.0, 1.0), 0.2, DVec2::new(1.0, 0.0), 60);
        let s = Surface::fit(&arc);
        assert!(s.stray2_m2 < 1e-20, "{}", s.stray2_m2);
        assert!(is_round(s.stray2_m2, s.scatter2_m2, ROUND_MIN_SCANS));
        // The same arc squashed 2:1 along its axis of symmetry strays by millimetres.
        let squashed: Vec<DVec2> = arc
            .iter()
            .map(|p| DVec2::new(1.0, 1.0) + (*p - DVec2::new(1.0, 1.0)) * DVec2::new(1.0, 0.5))
            .collect();
        let s = Surface::fit(&squashed);
        assert!(s.stray2_m2.sqrt() > 0.002, "{}", s.stray2_m2.sqrt());
        assert!(!is_round(s.stray2_m2, s.scatter2_m2, ROUND_MIN_SCANS));
        // Too few scans to trust.
        assert!(is_round(s.stray2_m2, s.scatter2_m2, ROUND_MIN_SCANS - 1));
    }

    #[test]
    fn solve3_solves_and_refuses_a_singular_matrix() {
        let a = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let x = [0.3, -1.2, 2.5];
        let b: Vec<f64> = (0..3)
            .map(|r| (0..3).map(|c| a[r][c] * x[c]).sum())
            .collect();
        let got = solve3(a, [b[0], b[1], b[2]]).expect("regular");
        assert!(got.iter().zip(x).all(|(g, e)| (g - e).abs() < 1e-12));
        let singular = [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]];
        assert_eq!(solve3(singular, [1.0, 2.0, 3.0]), None);
    }
}

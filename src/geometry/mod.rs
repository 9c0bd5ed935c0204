//! Plane geometry on closed polygons: orientation, containment, distances, offsets, hulls.
//!
//! Polygons are `Vec<DVec2>` without a repeated closing vertex. Functions that build contours
//! return them counter-clockwise, so the outward normal of edge `a -> b` is `perp_cw(b - a)`.

pub mod angle;
pub mod arena;
pub mod point;
pub mod shape;
pub mod triangulate;

pub use angle::wrap_angle;
pub use arena::Arena;
pub use point::{P2, Pose};
pub use shape::Shape;

use glam::DVec2;

/// Rotate a vector by +90 degrees.
#[inline]
pub fn perp(v: DVec2) -> DVec2 {
    DVec2::new(-v.y, v.x)
}

/// Twice the signed area (positive when counter-clockwise).
pub fn signed_area(poly: &[DVec2]) -> f64 {
    let n = poly.len();
    let mut sum = 0.0;
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        sum += a.perp_dot(b);
    }
    0.5 * sum
}

/// Perimeter of a closed polygon.
pub fn perimeter(poly: &[DVec2]) -> f64 {
    let n = poly.len();
    (0..n).map(|i| poly[i].distance(poly[(i + 1) % n])).sum()
}

/// Area centroid of a simple polygon (falls back to the vertex mean when the area vanishes).
pub fn centroid(poly: &[DVec2]) -> DVec2 {
    let n = poly.len();
    let area = signed_area(poly);
    if area.abs() < 1e-14 {
        return poly.iter().copied().sum::<DVec2>() / n.max(1) as f64;
    }
    let mut c = DVec2::ZERO;
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        c += (a + b) * a.perp_dot(b);
    }
    c / (6.0 * area)
}

/// The polygon made counter-clockwise (reversed when it was clockwise).
pub fn to_ccw(mut poly: Vec<DVec2>) -> Vec<DVec2> {
    if signed_area(&poly) < 0.0 {
        poly.reverse();
    }
    poly
}

/// Even-odd point-in-polygon test; points on the boundary may go either way.
pub fn contains(poly: &[DVec2], p: DVec2) -> bool {
    let n = poly.len();
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let a = poly[i];
        let b = poly[j];
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Closest point to `p` on segment `a-b`.
pub fn closest_on_segment(p: DVec2, a: DVec2, b: DVec2) -> DVec2 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 <= 0.0 {
        return a;
    }
    let t = ((p - a).dot(ab) / len2).clamp(0.0, 1.0);
    a + ab * t
}

/// Closest point on the polygon's boundary to `p`, and the distance to it.
pub fn closest_on_boundary(poly: &[DVec2], p: DVec2) -> (DVec2, f64) {
    let n = poly.len();
    let mut best = (poly[0], f64::INFINITY);
    for i in 0..n {
        let q = closest_on_segment(p, poly[i], poly[(i + 1) % n]);
        let d = q.distance(p);
        if d < best.1 {
            best = (q, d);
        }
    }
    best
}

/// Signed distance to a polygon's boundary: negative inside.
pub fn signed_distance(poly: &[DVec2], p: DVec2) -> f64 {
    let (_, d) = closest_on_boundary(poly, p);
    if contains(poly, p) { -d } else { d }
}

fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// True when closed segments `a-b` and `c-d` share a point (touching counts).
pub fn segments_intersect(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let scale = (b - a).length().max((d - c).length()).max(1e-12);
    let eps = 1e-12 * scale * scale;
    let d1 = orient(c, d, a);
    let d2 = orient(c, d, b);
    let d3 = orient(a, b, c);
    let d4 = orient(a, b, d);
    if ((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps))
        && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps))
    {
        return true;
    }
    let on = |p: DVec2, q: DVec2, r: DVec2, o: f64| {
        o.abs() <= eps
            && r.x >= p.x.min(q.x) - 1e-12
            && r.x <= p.x.max(q.x) + 1e-12
            && r.y >= p.y.min(q.y) - 1e-12
            && r.y <= p.y.max(q.y) + 1e-12
    };
    on(c, d, a, d1) || on(c, d, b, d2) || on(a, b, c, d3) || on(a, b, d, d4)
}

/// Parameter `t` along the ray `origin + t * dir` (unit `dir`) where it first meets segment `a-b`.
pub fn ray_segment(origin: DVec2, dir: DVec2, a: DVec2, b: DVec2) -> Option<f64> {
    let e = b - a;
    let denom = dir.perp_dot(e);
    if denom.abs() < 1e-15 {
        return None;
    }
    let w = a - origin;
    let t = w.perp_dot(e) / denom;
    let u = w.perp_dot(dir) / denom;
    (t >= 0.0 && (-1e-12..=1.0 + 1e-12).contains(&u)).then_some(t)
}

/// Parameter `t` along the ray where it first meets a circle, from outside.
pub fn ray_circle(origin: DVec2, dir: DVec2, center: DVec2, radius: f64) -> Option<f64> {
    let oc = origin - center;
    let b = oc.dot(dir);
    let c = oc.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let t0 = -b - s;
    let t1 = -b + s;
    if t0 >= 0.0 {
        Some(t0)
    } else if t1 >= 0.0 {
        Some(t1)
    } else {
        None
    }
}

/// Index pair of the first two non-adjacent edges that intersect, if any (O(n^2)).
pub fn self_intersection(poly: &[DVec2]) -> Option<(usize, usize)> {
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        for j in i + 1..n {
            if j == i + 1 || (i == 0 && j == n - 1) {
                continue;
            }
            let (c, d) = (poly[j], poly[(j + 1) % n]);
            if segments_intersect(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

/// True when two polygons overlap or touch (an edge crossing, or one inside the other).
pub fn polygons_touch(p: &[DVec2], q: &[DVec2]) -> bool {
    let (pmin, pmax) = bounds(p);
    let (qmin, qmax) = bounds(q);
    if pmax.x < qmin.x || qmax.x < pmin.x || pmax.y < qmin.y || qmax.y < pmin.y {
        return false;
    }
    let n = p.len();
    let m = q.len();
    for i in 0..n {
        for j in 0..m {
            if segments_intersect(p[i], p[(i + 1) % n], q[j], q[(j + 1) % m]) {
                return true;
            }
        }
    }
    contains(p, q[0]) || contains(q, p[0])
}

/// Axis-aligned bounds `(min, max)`.
pub fn bounds(poly: &[DVec2]) -> (DVec2, DVec2) {
    poly.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    )
}

/// Remove repeated points, zero-length edges and exactly collinear middle vertices.
pub fn clean(poly: &[DVec2], tol: f64) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(poly.len());
    for &p in poly {
        if out.last().is_none_or(|q| q.distance(p) > tol) {
            out.push(p);
        }
    }
    while out.len() > 1 && out[0].distance(out[out.len() - 1]) <= tol {
        out.pop();
    }
    // Drop vertices whose neighbours make a straight line through them.
    let mut changed = true;
    while changed && out.len() > 3 {
        changed = false;
        let n = out.len();
        for i in 0..n {
            let a = out[(i + n - 1) % n];
            let b = out[i];
            let c = out[(i + 1) % n];
            let cross = (b - a).perp_dot(c - b);
            let scale = (b - a).length() * (c - b).length();
            if cross.abs() <= 1e-12 * scale.max(1e-300) && (b - a).dot(c - b) > 0.0 {
                out.remove(i);
                changed = true;
                break;
            }
        }
    }
    out
}

/// Convex hull (counter-clockwise, Andrew's monotone chain). Returns fewer than 3 points
/// when the input is collinear.
pub fn convex_hull(points: &[DVec2]) -> Vec<DVec2> {
    let mut pts: Vec<DVec2> = points.to_vec();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup_by(|a, b| a.distance_squared(*b) < 1e-24);
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<DVec2> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &DVec2>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2 {
                let a = hull[hull.len() - 2];
                let b = hull[hull.len() - 1];
                if orient(a, b, p) <= 0.0 {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Segments of a circle of `radius` sampled every `step` along its arc: at least 8, at most
/// `max` (a tiny or non-finite step gives `max`, never an unbounded count).
pub fn circle_segments(radius: f64, step: f64, max: usize) -> usize {
    let n = (std::f64::consts::TAU * radius / step).ceil();
    if n.is_finite() {
        (n as usize).clamp(8, max.max(8))
    } else {
        max.max(8)
    }
}

/// A regular polygon approximating a circle, counter-clockwise, starting at angle `phase`.
pub fn circle_polygon(center: DVec2, radius: f64, segments: usize, phase: f64) -> Vec<DVec2> {
    let n = segments.max(3);
    (0..n)
        .map(|k| {
            let t = phase + std::f64::consts::TAU * k as f64 / n as f64;
            center + radius * DVec2::new(t.cos(), t.sin())
        })
        .collect()
}

/// Grow a counter-clockwise polygon by `radius`: round arcs at convex corners (steps no longer
/// than `arc_step`), mitred joins at concave ones. `None` when the offset is not simple
/// (a concave notch narrower than the offset), so the caller can fall back to the hull.
pub fn inflate(poly: &[DVec2], radius: f64, arc_step: f64) -> Option<Vec<DVec2>> {
    if radius <= 0.0 {
        return Some(poly.to_vec());
    }
    let n = poly.len();
    let mut out = Vec::with_capacity(n * 4);
    for i in 0..n {
        let prev = poly[(i + n - 1) % n];
        let cur = poly[i];
        let next = poly[(i + 1) % n];
        let d0 = (cur - prev).normalize();
        let d1 = (next - cur).normalize();
        let n0 = -perp(d0); // outward for CCW
        let n1 = -perp(d1);
        let turn = d0.perp_dot(d1);
        if turn >= 0.0 {
            // Convex corner: arc from n0 to n1 around `cur`.
            let a0 = n0.y.atan2(n0.x);
            let mut sweep = n1.y.atan2(n1.x) - a0;
            while sweep < 0.0 {
                sweep += std::f64::consts::TAU;
            }
            let steps = ((sweep * radius / arc_step).ceil() as usize).max(1);
            for k in 0..=steps {
                let a = a0 + sweep * k as f64 / steps as f64;
                out.push(cur + radius * DVec2::new(a.cos(), a.sin()));
            }
        } else {
            // Concave corner: intersection of the two offset lines.
            let bis = (n0 + n1).normalize_or_zero();
            let cos_half = bis.dot(n0).max(0.2);
            out.push(cur + bis * (radius / cos_half));
        }
    }
    let out = clean(&out, 1e-9);
    (out.len() >= 3 && self_intersection(&out).is_none() && signed_area(&out) > 0.0).then_some(out)
}

/// Inflate, falling back to the inflated convex hull when the plain offset is not simple.
pub fn inflate_or_hull(poly: &[DVec2], radius: f64, arc_step: f64) -> Vec<DVec2> {
    if let Some(p) = inflate(poly, radius, arc_step) {
        return p;
    }
    let hull = convex_hull(poly);
    inflate(&hull, radius, arc_step).unwrap_or(hull)
}

/// Split every edge into equal pieces no longer than `max_len`, keeping the original corners.
pub fn resample(poly: &[DVec2], max_len: f64) -> Vec<DVec2> {
    let n = poly.len();
    let mut out = Vec::new();
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        let pieces = ((a.distance(b) / max_len).ceil() as usize).max(1);
        for k in 0..pieces {
            out.push(a.lerp(b, k as f64 / pieces as f64));
        }
    }
    out
}

/// A point strictly inside a simple polygon: the middle of the widest interior span of the
/// horizontal line through the centroid (the centroid itself may lie outside a concave shape).
pub fn interior_point(poly: &[DVec2]) -> DVec2 {
    let c = centroid(poly);
    if contains(poly, c) && signed_distance(poly, c) < -1e-9 {
        return c;
    }
    let (lo, hi) = bounds(poly);
    let mut best = (c, -1.0);
    for k in 1..8 {
        let y = lo.y + (hi.y - lo.y) * k as f64 / 8.0;
        let mut xs = Vec::new();
        let n = poly.len();
        for i in 0..n {
            let a = poly[i];
            let b = poly[(i + 1) % n];
            if (a.y > y) != (b.y > y) {
                xs.push(a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x));
            }
        }
        xs.sort_by(f64::total_cmp);
        for pair in xs.chunks_exact(2) {
            let w = pair[1] - pair[0];
            if w > best.1 {
                best = (DVec2::new(0.5 * (pair[0] + pair[1]), y), w);
            }
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<DVec2> {
        vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
        ]
    }

    #[test]
    fn area_and_orientation() {
        assert!((signed_area(&square()) - 1.0).abs() < 1e-15);
        let mut cw = square();
        cw.reverse();
        assert!(signed_area(&cw) < 0.0);
        assert!(signed_area(&to_ccw(cw)) > 0.0);
    }

    #[test]
    fn containment_and_distance() {
        let s = square();
        assert!(contains(&s, DVec2::new(0.5, 0.5)));
        assert!(!contains(&s, DVec2::new(1.5, 0.5)));
        assert!((signed_distance(&s, DVec2::new(0.5, 0.5)) + 0.5).abs() < 1e-12);
        assert!((signed_distance(&s, DVec2::new(2.0, 0.5)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn inflate_square_is_rounded_and_larger() {
        let p = inflate(&square(), 0.1, 0.01).expect("square offsets cleanly");
        let area = signed_area(&p);
        let exact = 1.0 + 4.0 * 0.1 + std::f64::consts::PI * 0.01;
        assert!((area - exact).abs() < 1e-3, "area {area} vs {exact}");
        for q in &p {
            assert!((signed_distance(&square(), *q) - 0.1).abs() < 1e-9);
        }
    }

    #[test]
    fn self_intersection_found() {
        let bow = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, 1.0),
        ];
        assert!(self_intersection(&bow).is_some());
        assert!(self_intersection(&square()).is_none());
    }

    #[test]
    fn hull_of_square_with_inner_point() {
        let mut pts = square();
        pts.push(DVec2::new(0.5, 0.5));
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        assert!(signed_area(&h) > 0.0);
    }

    #[test]
    fn interior_point_of_u_shape_is_inside() {
        let u = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(3.0, 0.0),
            DVec2::new(3.0, 3.0),
            DVec2::new(2.0, 3.0),
            DVec2::new(2.0, 1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 3.0),
            DVec2::new(0.0, 3.0),
        ];
        let p = interior_point(&u);
        assert!(contains(&u, p));
    }
}

//! Ear-clipping triangulation of simple polygons (the overlay fills obstacles and contours with
//! it).

use super::{contains, signed_area};
use glam::DVec2;

/// Ear-clipping triangulation of a simple polygon (either orientation).
pub fn triangulate(poly: &[DVec2]) -> Vec<[usize; 3]> {
    let n = poly.len();
    if n < 3 {
        return Vec::new();
    }
    let ccw = signed_area(poly) >= 0.0;
    let mut idx: Vec<usize> = if ccw {
        (0..n).collect()
    } else {
        (0..n).rev().collect()
    };
    let mut out = Vec::with_capacity(n - 2);
    let mut guard = 0;
    while idx.len() > 3 && guard < n * n {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for k in 0..m {
            let (i0, i1, i2) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            let (a, b, c) = (poly[i0], poly[i1], poly[i2]);
            if (b - a).perp_dot(c - b) <= 0.0 {
                continue;
            }
            let tri = [a, b, c];
            let blocked = idx
                .iter()
                .any(|&j| j != i0 && j != i1 && j != i2 && contains(&tri, poly[j]));
            if !blocked {
                out.push([i0, i1, i2]);
                idx.remove(k);
                clipped = true;
                break;
            }
        }
        if !clipped {
            break;
        }
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(poly: &[DVec2], tris: &[[usize; 3]]) -> f64 {
        tris.iter()
            .map(|t| signed_area(&[poly[t[0]], poly[t[1]], poly[t[2]]]).abs())
            .sum()
    }

    #[test]
    fn a_concave_polygon_in_either_orientation_is_covered_exactly() {
        // An L shape, area 3.
        let l = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 2.0),
            DVec2::new(0.0, 2.0),
        ];
        for poly in [l.clone(), l.into_iter().rev().collect()] {
            let tris = triangulate(&poly);
            assert_eq!(tris.len(), poly.len() - 2);
            assert!((area(&poly, &tris) - 3.0).abs() < 1e-12);
            // No triangle is clockwise.
            for t in &tris {
                assert!(signed_area(&[poly[t[0]], poly[t[1]], poly[t[2]]]) >= 0.0);
            }
        }
    }

    #[test]
    fn degenerate_input_gives_no_triangles() {
        assert!(triangulate(&[]).is_empty());
        assert!(triangulate(&[DVec2::ZERO, DVec2::X]).is_empty());
        assert_eq!(triangulate(&[DVec2::ZERO, DVec2::X, DVec2::Y]).len(), 1);
    }
}

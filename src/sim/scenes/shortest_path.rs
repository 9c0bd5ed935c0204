//! Shortest collision-free path for the leader: Dijkstra on the visibility graph of the inflated
//! obstacles (the reference length the navigation benchmark compares paths against).

use crate::geometry;
use glam::DVec2;

fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// True when the open segment `a-b` crosses the interior of any polygon: a proper crossing of
/// an edge, or a midpoint strictly inside (a chord between two vertices of one polygon).
pub fn segment_blocked(a: DVec2, b: DVec2, polygons: &[Vec<DVec2>]) -> bool {
    let eps = 1e-9;
    for poly in polygons {
        let n = poly.len();
        for i in 0..n {
            let (c, d) = (poly[i], poly[(i + 1) % n]);
            let shares = [c, d]
                .iter()
                .any(|q| q.distance(a) < eps || q.distance(b) < eps);
            if shares {
                continue;
            }
            let (o1, o2) = (orient(c, d, a), orient(c, d, b));
            let (o3, o4) = (orient(a, b, c), orient(a, b, d));
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                return true;
            }
        }
        let mid = 0.5 * (a + b);
        if geometry::contains(poly, mid) && geometry::signed_distance(poly, mid) < -eps {
            return true;
        }
    }
    false
}

/// Length of the shortest path from `start` to `goal` around `polygons`, if one exists.
pub fn shortest_path_length(start: DVec2, goal: DVec2, polygons: &[Vec<DVec2>]) -> Option<f64> {
    let mut nodes = vec![start, goal];
    for p in polygons {
        nodes.extend(p.iter().copied());
    }
    let n = nodes.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    dist[0] = 0.0;
    for _ in 0..n {
        let u = (0..n)
            .filter(|&i| !done[i])
            .min_by(|&i, &j| dist[i].total_cmp(&dist[j]))?;
        if !dist[u].is_finite() {
            return None;
        }
        if u == 1 {
            return Some(dist[1]);
        }
        done[u] = true;
        for v in 0..n {
            if done[v] {
                continue;
            }
            let d = dist[u] + nodes[u].distance(nodes[v]);
            if d < dist[v] && !segment_blocked(nodes[u], nodes[v], polygons) {
                dist[v] = d;
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_around_a_square_goes_via_two_corners() {
        let sq = vec![
            DVec2::new(-1.0, -1.0),
            DVec2::new(1.0, -1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(-1.0, 1.0),
        ];
        let l = shortest_path_length(DVec2::new(0.0, -2.0), DVec2::new(0.0, 2.0), &[sq]).unwrap();
        let expected = 2.0 * 2f64.sqrt() + 2.0;
        assert!((l - expected).abs() < 1e-9, "{l} vs {expected}");
        assert!((shortest_path_length(DVec2::ZERO, DVec2::X, &[]).unwrap() - 1.0).abs() < 1e-12);
    }
}

//! The robots' short-range (infrared) proximity ring: the surface points of the obstacles
//! within its reach of any robot, which perception takes in beside the laser's hits (they see
//! what the laser's cone misses, such as a wall beside a follower).

use crate::geometry::Shape;
use glam::DVec2;

/// Spacing of the surface points the ring reports (m).
pub const PROXIMITY_STEP_M: f64 = 0.01;

/// Surface points of `obstacles` within `reach_m` of any robot centre in `robots`, every
/// [`PROXIMITY_STEP_M`] along each outline.
pub fn ring_points(obstacles: &[Shape], robots: &[DVec2], reach_m: f64) -> Vec<DVec2> {
    let mut out = Vec::new();
    for shape in obstacles {
        let near: Vec<DVec2> = robots
            .iter()
            .copied()
            .filter(|&p| shape.signed_distance(p) < reach_m)
            .collect();
        if near.is_empty() {
            continue;
        }
        let outline = match shape {
            Shape::Circle { radius, .. } => {
                let n = ((std::f64::consts::TAU * radius / PROXIMITY_STEP_M).ceil() as usize)
                    .clamp(8, 4096);
                shape.outline(n)
            }
            Shape::Polygon(v) => v.clone(),
        };
        let m = outline.len();
        for k in 0..m {
            let (a, b) = (outline[k], outline[(k + 1) % m]);
            let steps = ((a.distance(b) / PROXIMITY_STEP_M).ceil() as usize).clamp(1, 100_000);
            for s in 0..steps {
                let q = a.lerp(b, s as f64 / steps as f64);
                if near.iter().any(|p| p.distance(q) <= reach_m) {
                    out.push(q);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_points_lie_on_the_surface_within_reach() {
        let center = DVec2::new(1.2, 1.7);
        let shapes = [Shape::Circle {
            center,
            radius: 0.2,
        }];
        let reach = 0.065 + 0.10;
        let robot = DVec2::new(1.2 + 0.2 + 0.1, 1.7);
        let pts = ring_points(&shapes, &[robot], reach);
        assert!(!pts.is_empty());
        for q in &pts {
            assert!((q.distance(center) - 0.2).abs() < 1e-3, "{q}");
            assert!(q.distance(robot) <= reach + 1e-12);
        }
        // Far from every robot: nothing.
        assert!(ring_points(&shapes, &[DVec2::new(0.3, 0.3)], reach).is_empty());
    }
}

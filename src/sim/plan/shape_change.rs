//! Whether a new set of sensed contours differs enough from the planned ones to refactorise.

use super::replan_event::ReplanReason;
use crate::geometry::{self, Shape};
use crate::sensor::perception;

/// A contour that moved less than this keeps the current factorisation (m).
pub const REPLAN_TOLERANCE_M: f64 = 0.01;

/// Whether and why a new set of contours needs a refactorisation.
pub fn compare_shapes(old: &[(String, Shape)], new: &[(String, Shape)]) -> Option<ReplanReason> {
    let outline = |s: &Shape| s.outline(32);
    let old_o: Vec<_> = old.iter().map(|s| outline(&s.1)).collect();
    let new_o: Vec<_> = new.iter().map(|s| outline(&s.1)).collect();
    // A new contour that overlaps none of the old ones is a newly seen obstacle.
    let fresh = new_o
        .iter()
        .any(|n| !old_o.iter().any(|o| geometry::polygons_touch(n, o)));
    if fresh {
        return Some(ReplanReason::NewObstacle);
    }
    if new_o.len() < old_o.len() {
        return Some(ReplanReason::ObstacleLost);
    }
    if new_o.len() != old_o.len() {
        return Some(ReplanReason::ShapeChanged);
    }
    old_o
        .iter()
        .zip(&new_o)
        .any(|(a, b)| perception::contour_distance(a, b) > REPLAN_TOLERANCE_M)
        .then_some(ReplanReason::ShapeChanged)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn shapes_compare_by_newness_loss_and_movement() {
        let circle = |x: f64| {
            (
                "c".to_string(),
                Shape::Circle {
                    center: DVec2::new(x, 0.0),
                    radius: 0.2,
                },
            )
        };
        let a = vec![circle(0.0)];
        assert_eq!(compare_shapes(&a, &a), None);
        assert_eq!(
            compare_shapes(&a, &[circle(REPLAN_TOLERANCE_M * 0.5)]),
            None
        );
        assert_eq!(
            compare_shapes(&a, &[circle(REPLAN_TOLERANCE_M * 3.0)]),
            Some(ReplanReason::ShapeChanged)
        );
        assert_eq!(
            compare_shapes(&a, &[circle(0.0), circle(5.0)]),
            Some(ReplanReason::NewObstacle)
        );
        assert_eq!(compare_shapes(&a, &[]), Some(ReplanReason::ObstacleLost));
    }
}

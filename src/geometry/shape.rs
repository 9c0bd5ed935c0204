//! The world obstacle: a polygon or a disc, as a scenario or perception gives it.

use glam::DVec2;

/// An obstacle outline as given by a scenario or by perception.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A closed polygon (implicitly closed, either orientation, at least 3 points).
    Polygon(Vec<DVec2>),
    /// A disc.
    Circle {
        /// Centre (m).
        center: DVec2,
        /// Radius (m).
        radius: f64,
    },
}

impl Shape {
    /// True when `p` lies inside the shape (boundary may go either way).
    pub fn contains(&self, p: DVec2) -> bool {
        match self {
            Shape::Polygon(v) => v.len() >= 3 && super::contains(v, p),
            Shape::Circle { center, radius } => p.distance(*center) < *radius,
        }
    }

    /// Signed distance from `p` to the outline (negative inside).
    pub fn signed_distance(&self, p: DVec2) -> f64 {
        match self {
            Shape::Polygon(v) => super::signed_distance(v, p),
            Shape::Circle { center, radius } => p.distance(*center) - radius,
        }
    }

    /// The nearest point of the outline to `p` and the signed distance to it (negative
    /// inside).
    pub fn nearest_surface(&self, p: DVec2) -> (DVec2, f64) {
        match self {
            Shape::Circle { center, radius } => (
                *center + (p - *center).normalize_or_zero() * *radius,
                p.distance(*center) - radius,
            ),
            Shape::Polygon(v) => {
                let (q, d) = super::closest_on_boundary(v, p);
                (q, if super::contains(v, p) { -d } else { d })
            }
        }
    }

    /// Outline as a polygon (circles with `segments` vertices).
    pub fn outline(&self, segments: usize) -> Vec<DVec2> {
        match self {
            Shape::Polygon(v) => v.clone(),
            Shape::Circle { center, radius } => {
                super::circle_polygon(*center, *radius, segments, 0.0)
            }
        }
    }
}

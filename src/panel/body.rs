//! Obstacles to panelled bodies: validation, orientation, inflation, overlap repair, discretisation.

use crate::error::{Error, Result};
use crate::geometry;
use crate::geometry::Shape;
use glam::DVec2;

/// Largest panel count a single system may have (keeps the dense solve bounded in memory/time).
pub const MAX_PANELS: usize = 6000;

/// A closed body ready for the panel method: a counter-clockwise contour whose edges are the panels.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Human-readable name used in errors (`obstacle 2`, `sensed contour 0`, `obstacle 1+3`).
    pub name: String,
    /// What the body stands for: the indices, into the shapes [`build_bodies`] was given, of
    /// the shapes it was built from (several where touching bodies merged, in merge order, as
    /// in the name). Empty for a body built by hand.
    pub sources: Vec<usize>,
    /// Counter-clockwise vertices; edge `k` runs from `contour[k]` to `contour[k+1]`.
    pub contour: Vec<DVec2>,
    /// A point strictly inside the body.
    pub interior: DVec2,
}

impl Body {
    /// Number of panels (= vertices).
    pub fn panel_count(&self) -> usize {
        self.contour.len()
    }

    /// Panel `k` as `(a, b)`.
    pub fn panel(&self, k: usize) -> (DVec2, DVec2) {
        (self.contour[k], self.contour[(k + 1) % self.contour.len()])
    }

    /// Perimeter (m).
    pub fn perimeter(&self) -> f64 {
        geometry::perimeter(&self.contour)
    }
}

/// Validate and normalise one polygon, naming `body` in any error.
pub fn validate_polygon(body: &str, points: &[DVec2]) -> Result<Vec<DVec2>> {
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        return Err(Error::geometry(body, format!("vertex {i} is not finite")));
    }
    let scale = points
        .iter()
        .fold(0.0f64, |m, p| m.max(p.abs().max_element()))
        .max(1.0);
    let cleaned = geometry::clean(points, 1e-9 * scale);
    if cleaned.len() < 3 {
        return Err(Error::geometry(
            body,
            format!(
                "polygon needs at least 3 distinct, non-collinear points (has {})",
                cleaned.len()
            ),
        ));
    }
    if let Some((i, j)) = geometry::self_intersection(&cleaned) {
        return Err(Error::geometry(
            body,
            format!("polygon intersects itself (edges {i} and {j})"),
        ));
    }
    if geometry::signed_area(&cleaned).abs() < 1e-12 * scale * scale {
        return Err(Error::geometry(body, "polygon has zero area"));
    }
    Ok(geometry::to_ccw(cleaned))
}

/// A body during construction: name, source shapes, exact circle if it is one, inflated outline.
type Grown = (String, Vec<usize>, Option<(DVec2, f64)>, Vec<DVec2>);

/// Turn named shapes into panelled bodies: each is validated, grown by `inflation` (m) and split
/// into panels no longer than `panel_length` (m). Bodies that touch or overlap after inflation
/// are merged into their common convex hull (a point-vortex or source sheet cannot represent two
/// overlapping bodies, and the hull keeps robots out of the gap between them).
pub fn build_bodies(
    shapes: &[(String, Shape)],
    inflation: f64,
    panel_length: f64,
) -> Result<Vec<Body>> {
    if !(panel_length.is_finite() && panel_length > 0.0) {
        return Err(Error::InvalidArgument(format!(
            "panel_length must be a positive number of metres (got {panel_length:?})"
        )));
    }
    if !(inflation.is_finite() && inflation >= 0.0) {
        return Err(Error::InvalidArgument(format!(
            "inflation must be >= 0 m (got {inflation:?})"
        )));
    }
    let estimate = estimated_panels(shapes, inflation, panel_length);
    if estimate > MAX_PANELS as f64 {
        return Err(Error::InvalidArgument(format!(
            "panel_length {panel_length:?} m would make about {} panels of these obstacles, over the \
             limit of {MAX_PANELS}; use a larger panel_length",
            count_text(estimate)
        )));
    }
    let arc_step = panel_length;
    // Outlines after inflation, before resampling; circles stay exact until then.
    let mut grown: Vec<Grown> = Vec::new();
    for (index, (name, shape)) in shapes.iter().enumerate() {
        match shape {
            Shape::Circle { center, radius } => {
                if !center.is_finite() || !radius.is_finite() || *radius <= 0.0 {
                    return Err(Error::geometry(
                        name,
                        format!(
                            "circle needs a finite centre and a positive radius (got {radius})"
                        ),
                    ));
                }
                let r = radius + inflation;
                let n = circle_segments(r, panel_length);
                grown.push((
                    name.clone(),
                    vec![index],
                    Some((*center, r)),
                    geometry::circle_polygon(*center, r, n, 0.0),
                ));
            }
            Shape::Polygon(points) => {
                let poly = validate_polygon(name, points)?;
                grown.push((
                    name.clone(),
                    vec![index],
                    None,
                    geometry::inflate_or_hull(&poly, inflation, arc_step),
                ));
            }
        }
    }
    // Merge touching bodies until none touch.
    loop {
        let mut merged = false;
        'outer: for i in 0..grown.len() {
            for j in i + 1..grown.len() {
                if geometry::polygons_touch(&grown[i].3, &grown[j].3) {
                    let (name_j, sources_j, _, poly_j) = grown.remove(j);
                    let (name_i, sources_i, _, poly_i) = &mut grown[i];
                    let mut pts = poly_i.clone();
                    pts.extend(poly_j);
                    *poly_i = geometry::convex_hull(&pts);
                    *name_i = format!("{name_i}+{}", name_j.trim_start_matches("obstacle "));
                    sources_i.extend(sources_j);
                    grown[i].2 = None;
                    merged = true;
                    break 'outer;
                }
            }
        }
        if !merged {
            break;
        }
    }
    let mut bodies = Vec::with_capacity(grown.len());
    let mut total = 0;
    for (name, sources, circle, outline) in grown {
        let contour = match circle {
            // Vertices on a slightly larger circle so the polygon encloses the disc's area:
            // this removes the O(1/N^2) shrinkage of an inscribed polygon.
            Some((c, r)) => {
                let n = circle_segments(r, panel_length);
                let h = std::f64::consts::TAU / n as f64;
                geometry::circle_polygon(c, r * (h / h.sin()).sqrt(), n, 0.0)
            }
            None => geometry::resample(&outline, panel_length),
        };
        total += contour.len();
        if total > MAX_PANELS {
            return Err(Error::InvalidArgument(format!(
                "{total} panels exceed the limit of {MAX_PANELS}; use a larger panel_length"
            )));
        }
        let interior = geometry::interior_point(&contour);
        bodies.push(Body {
            name,
            sources,
            contour,
            interior,
        });
    }
    Ok(bodies)
}

/// About how many panels [`build_bodies`] makes of `shapes` grown by `inflation` (m) at
/// `panel_length` (m), counted from outline lengths before anything is discretised: a circle's
/// grown circumference, a polygon's convex hull grown by the inflation (at least its vertex
/// count). Bodies that would merge are counted separately. Cheap (no outline is built), so it
/// bounds the work before any allocation; shapes with non-finite values count 0 (they are
/// refused later, with their name).
pub fn estimated_panels(shapes: &[(String, Shape)], inflation: f64, panel_length: f64) -> f64 {
    let grow = if inflation.is_finite() {
        inflation.max(0.0)
    } else {
        0.0
    };
    shapes
        .iter()
        .map(|(_, shape)| match shape {
            Shape::Circle { radius, .. } if radius.is_finite() && *radius > 0.0 => {
                (std::f64::consts::TAU * (radius + grow) / panel_length).max(8.0)
            }
            Shape::Circle { .. } => 0.0,
            Shape::Polygon(points) if points.iter().all(|p| p.is_finite()) => {
                let hull = geometry::convex_hull(points);
                let length = geometry::perimeter(&hull) + std::f64::consts::TAU * grow;
                (length / panel_length).max(points.len() as f64)
            }
            Shape::Polygon(_) => 0.0,
        })
        .sum()
}

/// A panel count for messages: whole numbers up to a billion, then scientific notation.
pub(crate) fn count_text(count: f64) -> String {
    if count < 1e9 {
        format!("{count:.0}")
    } else {
        format!("{count:.1e}")
    }
}

/// Panel count for a circle of radius `r` at panel length `h` (at least 8).
pub fn circle_segments(r: f64, h: f64) -> usize {
    geometry::circle_segments(r, h, MAX_PANELS)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn named(shapes: Vec<Shape>) -> Vec<(String, Shape)> {
        shapes
            .into_iter()
            .enumerate()
            .map(|(i, s)| (format!("obstacle {i}"), s))
            .collect()
    }

    #[test]
    fn clockwise_polygon_is_normalised() {
        let cw = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(1.0, 0.0),
        ];
        let b = build_bodies(&named(vec![Shape::Polygon(cw)]), 0.0, 0.1).unwrap();
        assert!(geometry::signed_area(&b[0].contour) > 0.0);
        assert_eq!(b[0].panel_count(), 40);
    }

    #[test]
    fn degenerate_polygons_name_the_body() {
        let line = vec![DVec2::ZERO, DVec2::X, DVec2::X * 2.0];
        let err = build_bodies(&named(vec![Shape::Polygon(line)]), 0.0, 0.1).unwrap_err();
        assert!(err.to_string().contains("obstacle 0"), "{err}");
        let bow = vec![DVec2::ZERO, DVec2::ONE, DVec2::X, DVec2::Y];
        let err = build_bodies(&named(vec![Shape::Polygon(bow)]), 0.0, 0.1).unwrap_err();
        assert!(err.to_string().contains("intersects itself"), "{err}");
    }

    #[test]
    fn a_tiny_panel_length_is_refused_before_any_outline_is_built() {
        let shapes = named(vec![
            Shape::Polygon(vec![
                DVec2::ZERO,
                DVec2::X,
                DVec2::new(1.0, 1.0),
                DVec2::new(0.5, 0.4),
                DVec2::Y,
            ]),
            Shape::Circle {
                center: DVec2::new(3.0, 0.0),
                radius: 0.5,
            },
        ]);
        // Refused from the estimate, before any panel is built: a build at these lengths would
        // exhaust memory or never end, not return this error.
        for h in [1e-300, 1e-9, 1e-4] {
            let err = build_bodies(&shapes, 0.1, h).unwrap_err().to_string();
            assert!(
                err.contains("panel_length") && err.contains("6000"),
                "{err}"
            );
        }
        // The estimate is close to what is built, and below it (so nothing is refused that fits).
        let built: usize = build_bodies(&shapes, 0.1, 0.01)
            .unwrap()
            .iter()
            .map(Body::panel_count)
            .sum();
        let estimate = estimated_panels(&shapes, 0.1, 0.01);
        assert!(
            estimate <= built as f64 * 1.01 && estimate > built as f64 * 0.8,
            "{estimate} vs {built}"
        );
    }

    #[test]
    fn overlapping_bodies_are_merged() {
        let shapes = named(vec![
            Shape::Circle {
                center: DVec2::ZERO,
                radius: 0.5,
            },
            Shape::Circle {
                center: DVec2::new(0.8, 0.0),
                radius: 0.5,
            },
            Shape::Circle {
                center: DVec2::new(5.0, 0.0),
                radius: 0.5,
            },
        ]);
        let b = build_bodies(&shapes, 0.0, 0.05).unwrap();
        assert_eq!(b.len(), 2);
        assert_eq!(b[0].name, "obstacle 0+1");
        // The merged body records both shapes it stands for, the other its own.
        assert_eq!(b[0].sources, vec![0, 1]);
        assert_eq!(b[1].sources, vec![2]);
    }
}

//! The flow's topology: its stagnation points ([`super::stagnation`]) and the dividing
//! streamlines through them, traced by velocity integration ([`super::streamline`]) from just
//! off each point, so no stream-function branch cut can bend them.

use super::flow::Flow;
use super::stagnation::{self, StagnationPoint};
use super::streamline::{self, TraceOptions};
use super::velocity_field::VelocityField;
use glam::DVec2;

/// How far off a stagnation point its dividing streamlines start (m).
pub const DIVIDING_START_OFFSET_M: f64 = 0.01;

/// Stagnation points and dividing streamlines of one flow.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Topology {
    /// The stagnation points, surface ones first.
    pub points: Vec<StagnationPoint>,
    /// The dividing streamlines, each starting at its stagnation point (m).
    pub dividing: Vec<Vec<DVec2>>,
}

/// The topology of `flow` inside `bounds` (`(min, max)` corners).
pub fn topology(flow: &Flow, bounds: (DVec2, DVec2)) -> Topology {
    let points = stagnation::stagnation_points(flow, bounds);
    let size = bounds.1 - bounds.0;
    let base = TraceOptions {
        max_length: 2.0 * (size.x + size.y),
        max_step: 0.04,
        tolerance: 1e-5,
        bounds: Some(bounds),
        sink_radius: 0.02,
        max_steps: 3000,
        ..TraceOptions::default()
    };
    let mut dividing = Vec::new();
    // One field for every leg: the far-field series built on one serve the others.
    let mut field = VelocityField::new(flow);
    for p in &points {
        let legs = p
            .incoming
            .iter()
            .map(|&d| (d, true))
            .chain(p.outgoing.iter().map(|&d| (d, false)));
        for (dir, backward) in legs {
            let start = p.position + dir * DIVIDING_START_OFFSET_M;
            if flow.body_at(start).is_some() {
                continue;
            }
            let opts = TraceOptions { backward, ..base };
            let mut line = vec![p.position];
            line.extend(streamline::trace_in(flow, &mut field, start, &opts).points);
            dividing.push(line);
        }
    }
    Topology { points, dividing }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Shape;
    use crate::panel::{FlowConditions, Method, PanelSystem, build_bodies};

    #[test]
    fn the_front_dividing_streamline_comes_from_upstream_on_the_stagnation_streamline() {
        let shapes = vec![(
            "c".to_string(),
            Shape::Circle {
                center: DVec2::ZERO,
                radius: 0.5,
            },
        )];
        let bodies = build_bodies(&shapes, 0.0, 0.03).expect("bodies");
        let flow = PanelSystem::new(Method::LinearVortex, bodies)
            .expect("system")
            .solve(&FlowConditions {
                freestream: DVec2::X,
                sink: None,
                circulations: vec![1.0],
                wall_motions: Vec::new(),
            })
            .expect("solve");
        let bounds = (DVec2::splat(-2.0), DVec2::splat(2.0));
        let t = topology(&flow, bounds);
        assert_eq!(t.points.len(), 2);
        assert_eq!(t.dividing.len(), 2);
        let (_, psi_stag) = flow.eval(t.points[0].position);
        for line in &t.dividing {
            // Each leg reaches the boundary and keeps the stagnation streamline's psi (the
            // body's surface value) to well under a percent of U * size.
            let end = *line.last().expect("points");
            assert!(end.x.abs() > 1.9 || end.y.abs() > 1.9, "ends at {end}");
            for &q in line.iter().skip(5) {
                assert!((flow.eval(q).1 - psi_stag).abs() < 5e-3, "{q}");
            }
        }
    }
}

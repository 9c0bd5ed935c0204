//! The flow split into the paper's three parts (eqs. 4-8): the uniform freestream, the sink at
//! the target, and everything the panels (and the small sources inside the bodies) add.

use super::flow::{Element, Flow};
use glam::DVec2;

/// The velocity at one point, part by part; the three add up to [`Flow::velocity`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityParts {
    /// The uniform freestream (m/s).
    pub freestream: DVec2,
    /// The sink at the target (m/s); zero without one.
    pub sink: DVec2,
    /// Every solved element: the panels and the bodies' flux sources (m/s).
    pub panels: DVec2,
}

impl VelocityParts {
    /// The sum of the three parts (m/s).
    pub fn total(&self) -> DVec2 {
        self.freestream + self.sink + self.panels
    }
}

impl Flow {
    /// The velocity at `p` split into freestream, sink and panels.
    pub fn velocity_parts(&self, p: DVec2) -> VelocityParts {
        let sink = Flow::free(DVec2::ZERO, self.sink).external(p).0;
        let panels = self
            .elements
            .iter()
            .map(|e: &Element| e.eval(p).0)
            .fold(DVec2::ZERO, |a, b| a + b);
        VelocityParts {
            freestream: self.freestream,
            sink,
            panels,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::flow::Sink;
    use super::*;

    #[test]
    fn the_parts_add_up_to_the_flow_and_each_is_its_own_term() {
        let flow = Flow {
            freestream: DVec2::new(0.3, 0.8),
            sink: Some(Sink {
                position: DVec2::new(1.0, 2.0),
                strength: 0.5,
            }),
            elements: vec![Element::PointVortex {
                pos: DVec2::new(-0.5, 0.0),
                gamma: 0.7,
            }],
            ..Default::default()
        };
        let p = DVec2::new(0.2, 0.4);
        let parts = flow.velocity_parts(p);
        assert!((parts.total() - flow.velocity(p)).length() < 1e-12);
        assert_eq!(parts.freestream, flow.freestream);
        // The sink pulls toward the target with q / (2 pi r).
        let d = DVec2::new(1.0, 2.0) - p;
        let want = d.normalize() * (0.5 / (std::f64::consts::TAU * d.length()));
        assert!((parts.sink - want).length() < 1e-12);
        // The vortex part is perpendicular to the line from the vortex.
        assert!(parts.panels.dot(p - DVec2::new(-0.5, 0.0)).abs() < 1e-12);
        assert!(parts.panels.length() > 0.1);
    }
}

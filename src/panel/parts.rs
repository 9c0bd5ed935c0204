//! The velocity at a point split into what makes it: the freestream, the sink at the target and
//! the panels (every solved singular element), for the page's probe and teaching views.

use super::elements;
use super::flow::Flow;
use glam::DVec2;

/// The three parts of the velocity at one point (m/s); they sum to [`Flow::eval`]'s velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityParts {
    /// The uniform freestream.
    pub freestream: DVec2,
    /// The sink at the target (zero without one).
    pub sink: DVec2,
    /// Every solved element together: the panels and their bodies' auxiliary sources.
    pub panels: DVec2,
}

impl VelocityParts {
    /// The total velocity (m/s).
    pub fn total(&self) -> DVec2 {
        self.freestream + self.sink + self.panels
    }
}

impl Flow {
    /// The velocity at `p` split into freestream, sink and panels. Each part is evaluated on
    /// its own (not as a difference), so a read-out of the parts shows what each contributes.
    pub fn velocity_parts(&self, p: DVec2) -> VelocityParts {
        let (freestream, _) = elements::freestream(p, self.freestream);
        let sink = self.sink.map_or(DVec2::ZERO, |s| {
            elements::point_source(p, s.position, -s.strength).0
        });
        let panels = self.elements.iter().map(|e| e.eval(p).0).sum();
        VelocityParts {
            freestream,
            sink,
            panels,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panel::{Element, Sink};

    fn flow() -> Flow {
        let mut flow = Flow::free(
            DVec2::new(0.3, -0.1),
            Some(Sink {
                position: DVec2::new(1.0, 3.0),
                strength: 0.8,
            }),
        );
        let (a, b, c) = (
            DVec2::new(0.5, 1.0),
            DVec2::new(0.9, 1.1),
            DVec2::new(0.7, 1.5),
        );
        flow.elements = vec![
            Element::Panel {
                a,
                b,
                sigma: 0.2,
                gamma: -0.4,
            },
            Element::Panel {
                a: b,
                b: c,
                sigma: -0.1,
                gamma: 0.3,
            },
            Element::LinearVortex {
                a: c,
                b: a,
                gamma_a: 0.5,
                gamma_b: -0.2,
            },
            Element::FluxSource {
                pos: DVec2::new(0.7, 1.2),
                q: 1e-3,
            },
            Element::PointVortex {
                pos: DVec2::new(2.0, 0.5),
                gamma: 0.7,
            },
        ];
        flow
    }

    #[test]
    fn parts_sum_to_the_total() {
        let flow = flow();
        for p in [
            DVec2::new(0.1, 0.2),
            DVec2::new(1.3, 2.9),
            DVec2::new(0.72, 0.98),
            DVec2::new(-3.0, 5.0),
        ] {
            let parts = flow.velocity_parts(p);
            let total = flow.eval(p).0;
            assert!(
                parts.total().distance(total) < 1e-12,
                "{p}: {:?} vs {total}",
                parts
            );
            assert_eq!(parts.freestream, flow.freestream);
            // Freestream plus sink is what the flow calls external.
            let external = flow.external(p).0;
            assert!((parts.freestream + parts.sink).distance(external) < 1e-12);
            assert!(
                parts.panels.length() > 1e-6,
                "the elements contribute at {p}"
            );
        }
    }

    #[test]
    fn without_sink_or_elements_the_parts_are_zero() {
        let flow = Flow::free(DVec2::new(0.5, 0.0), None);
        let parts = flow.velocity_parts(DVec2::new(1.0, 1.0));
        assert_eq!(parts.sink, DVec2::ZERO);
        assert_eq!(parts.panels, DVec2::ZERO);
        assert_eq!(parts.total(), DVec2::new(0.5, 0.0));
    }
}

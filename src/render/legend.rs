//! What the colours mean: the isoline spacing, the speed colour map's range, the panels'
//! strengths with their diverging colour map, and the legend that names them.

use super::frame::Frame;
use crate::panel::{Element, Flow};
use glam::DVec2;

/// Number of streamlines across the arena's height in the freestream.
pub const ISOLINES_ACROSS_ARENA: f64 = 28.0;

/// Isoline spacing of the stream function (m^2/s): about `lines` lines across the arena's
/// height in the freestream, adjusted so it divides the sink strength exactly (then the sink's
/// branch cut jumps by a whole number of spacings and leaves no seam).
pub fn psi_spacing(flow: &Flow, arena_height_m: f64, lines: f64) -> f64 {
    let u = flow.freestream.length();
    let base = if u > 0.0 {
        u * arena_height_m / lines
    } else {
        0.0
    };
    match flow.sink {
        Some(s) if s.strength > 0.0 => {
            let base = if base > 0.0 { base } else { s.strength / 24.0 };
            let k = (s.strength / base).round().max(1.0);
            s.strength / k
        }
        _ if base > 0.0 => base,
        _ => 1.0,
    }
}

/// Reference speed for the colour map (m/s).
pub fn reference_speed(flow: &Flow) -> f64 {
    let u = flow.freestream.length();
    if u > 0.0 {
        u
    } else {
        flow.sink.map_or(1.0, |s| s.strength.max(1e-6))
    }
}

/// Speed at which the colour map saturates, relative to the reference speed (the composite pass
/// colours `sqrt(speed / (SPEED_COLOUR_RANGE * reference))`).
pub const SPEED_COLOUR_RANGE: f64 = 2.0;

/// The panels' solved strengths as the panels layer colours them.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelStrengths {
    /// What the value is, with its unit, for legends.
    pub quantity: &'static str,
    /// `(start, end, value)` per panel.
    pub panels: Vec<(DVec2, DVec2, f64)>,
    /// Largest `|value|` (the colour map's range is `-max_abs ..= max_abs`); 0 without panels.
    pub max_abs: f64,
}

/// Per-panel strengths of `flow`: the source strength `sigma` of source-vortex panels, the
/// sheet strength `gamma` at the midpoint of linear-vortex panels (which is the surface speed
/// there), or for the lumped-vortex method each panel's vortex divided by the panel's length
/// (a sheet strength, so all read in m/s).
pub fn panel_strengths(flow: &Flow) -> PanelStrengths {
    let mut quantity = "source strength σ (m/s)";
    let mut panels: Vec<(DVec2, DVec2, f64)> = flow
        .elements
        .iter()
        .filter_map(|e| match *e {
            Element::Panel { a, b, sigma, .. } => Some((a, b, sigma)),
            Element::LinearVortex {
                a,
                b,
                gamma_a,
                gamma_b,
            } => {
                quantity = "vortex sheet strength γ (m/s)";
                Some((a, b, 0.5 * (gamma_a + gamma_b)))
            }
            _ => None,
        })
        .collect();
    if panels.is_empty() {
        // Lumped vortices are stored in contour order, one per panel.
        let vortices = flow.elements.iter().filter_map(|e| match *e {
            Element::PointVortex { gamma, .. } => Some(gamma),
            _ => None,
        });
        let edges = flow.bodies.iter().flat_map(|body| {
            let c = &body.contour;
            (0..c.len()).map(move |i| (c[i], c[(i + 1) % c.len()]))
        });
        panels = edges
            .zip(vortices)
            .map(|((a, b), gamma)| (a, b, gamma / a.distance(b).max(1e-12)))
            .collect();
        quantity = "vortex strength γ / panel length (m/s)";
    }
    let max_abs = panels.iter().map(|p| p.2.abs()).fold(0.0, f64::max);
    PanelStrengths {
        quantity,
        panels,
        max_abs,
    }
}

/// Diverging colour for a panel strength `t` in `[-1, 1]`: blue (negative), grey-white (zero),
/// red (positive).
pub fn strength_colour(t: f64) -> [f32; 4] {
    let t = t.clamp(-1.0, 1.0) as f32;
    let mid = [0.90, 0.90, 0.92];
    let end = if t < 0.0 {
        [0.20, 0.45, 1.0]
    } else {
        [1.0, 0.30, 0.20]
    };
    let a = t.abs();
    [
        mid[0] + (end[0] - mid[0]) * a,
        mid[1] + (end[1] - mid[1]) * a,
        mid[2] + (end[2] - mid[2]) * a,
        1.0,
    ]
}

/// What the colours of a frame mean, for legends next to the picture.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Legend {
    /// Speed at which the speed colour map reaches its last colour (m/s); the scale is the
    /// square root of speed.
    pub speed_max_mps: f64,
    /// What the panel colours show.
    pub panel_quantity: &'static str,
    /// Panel colours span `-panel_max_abs ..= panel_max_abs`.
    pub panel_max_abs: f64,
    /// Stream-function difference between neighbouring isolines (m^2/s).
    pub psi_spacing: f64,
}

impl Legend {
    /// The legend of `frame`.
    pub fn of(frame: &Frame) -> Legend {
        Legend::of_flow(frame.flow, frame.arena.1.y - frame.arena.0.y)
    }

    /// The legend of `flow` drawn in an arena `arena_height_m` high.
    pub fn of_flow(flow: &Flow, arena_height_m: f64) -> Legend {
        let strengths = panel_strengths(flow);
        Legend {
            speed_max_mps: SPEED_COLOUR_RANGE * reference_speed(flow),
            panel_quantity: strengths.quantity,
            panel_max_abs: strengths.max_abs,
            psi_spacing: psi_spacing(flow, arena_height_m, ISOLINES_ACROSS_ARENA),
        }
    }

    /// One line for terminals.
    pub fn describe(&self) -> String {
        format!(
            "speed colours 0..{:.3} m/s (square-root scale); panels: {} in [-{:.3}, {:.3}], blue negative; isolines every {:.4} m^2/s",
            self.speed_max_mps,
            self.panel_quantity,
            self.panel_max_abs,
            self.panel_max_abs,
            self.psi_spacing
        )
    }
}

/// Flows for the tests of the renderer's CPU side.
#[cfg(test)]
pub mod test_flows {
    use crate::geometry::Shape;
    use crate::panel::{Flow, FlowConditions, Method, PanelSystem, build_bodies};
    use glam::DVec2;

    /// A box solved by `method` in a skewed freestream with circulation 0.3.
    pub fn solved(method: Method) -> Flow {
        let shapes = vec![(
            "box".to_string(),
            Shape::Polygon(vec![
                DVec2::new(0.0, 0.0),
                DVec2::new(1.0, 0.0),
                DVec2::new(1.0, 0.5),
                DVec2::new(0.0, 0.5),
            ]),
        )];
        let bodies = build_bodies(&shapes, 0.0, 0.1).expect("box");
        let system = PanelSystem::new(method, bodies).expect("system");
        system
            .solve(&FlowConditions {
                freestream: DVec2::new(1.0, 0.2),
                sink: None,
                circulations: vec![0.3],
                wall_motions: Vec::new(),
            })
            .expect("solve")
    }
}

#[cfg(test)]
mod tests {
    use super::test_flows::solved;
    use super::*;
    use crate::panel::Method;

    #[test]
    fn panel_strengths_show_sigma_or_sheet_gamma() {
        let flow = solved(Method::SourceVortex);
        let s = panel_strengths(&flow);
        assert!(s.quantity.contains('σ'));
        assert_eq!(s.panels.len(), flow.bodies[0].panel_count());
        let max_sigma = flow
            .elements
            .iter()
            .filter_map(|e| match e {
                Element::Panel { sigma, .. } => Some(sigma.abs()),
                _ => None,
            })
            .fold(0.0, f64::max);
        assert!((s.max_abs - max_sigma).abs() < 1e-12 && s.max_abs > 0.1);

        let flow = solved(Method::LumpedVortex);
        let s = panel_strengths(&flow);
        assert!(s.quantity.contains('γ'));
        assert_eq!(s.panels.len(), flow.bodies[0].panel_count());
        // The sheet strengths integrate back to the body's circulation.
        let total: f64 = s.panels.iter().map(|(a, b, g)| g * a.distance(*b)).sum();
        assert!((total - 0.3).abs() < 1e-9, "circulation {total}");
    }

    #[test]
    fn legend_speed_range_is_twice_the_freestream() {
        let flow = solved(Method::SourceVortex);
        let frame = Frame::of_flow(&flow, (DVec2::ZERO, DVec2::new(2.0, 3.0)));
        let legend = Legend::of(&frame);
        let u = frame.flow.freestream.length();
        assert!((legend.speed_max_mps - SPEED_COLOUR_RANGE * u).abs() < 1e-12);
        assert!(legend.describe().contains("m/s"));
        assert!(legend.psi_spacing > 0.0);
    }
}

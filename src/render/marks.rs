//! Marks the lessons add to the overlay: the free flow elements a student placed (a vortex as a
//! ring with an arrowhead showing its turn, a source as a disc with a plus, a negative one with
//! a minus) and the keyboard's focus ring (white between two dark rims, visible on any
//! colour of the field).

use super::frame::Frame;
use super::overlay::Painter;
use crate::session::elements::ElementKind;
use glam::DVec2;

/// A vortex turning counter-clockwise (positive circulation).
pub const VORTEX_CCW: [f32; 4] = [0.95, 0.45, 0.95, 1.0];
/// A vortex turning clockwise.
pub const VORTEX_CW: [f32; 4] = [0.55, 0.75, 1.0, 1.0];
/// A source (positive flux).
pub const SOURCE: [f32; 4] = [1.0, 0.62, 0.2, 1.0];
/// A negative source (a sink).
pub const NEGATIVE_SOURCE: [f32; 4] = [0.3, 0.6, 1.0, 1.0];
/// The focus ring's bright middle.
pub const FOCUS: [f32; 4] = [1.0, 1.0, 1.0, 1.0];
/// The focus ring's dark rims.
pub const FOCUS_RIM: [f32; 4] = [0.02, 0.02, 0.04, 1.0];

const DARK: [f32; 4] = [0.05, 0.05, 0.07, 1.0];

/// Draw the free elements and the focus ring of `frame`.
pub(super) fn draw(p: &mut Painter, frame: &Frame) {
    let px = p.m_per_px;
    for e in frame.elements {
        let c = e.at();
        match e.kind {
            ElementKind::Vortex => {
                let color = if e.strength >= 0.0 {
                    VORTEX_CCW
                } else {
                    VORTEX_CW
                };
                let r = 9.0 * px;
                p.disc(c, 2.5 * px, color);
                // Three quarters of a ring, then an arrowhead the way the vortex turns.
                let sign = if e.strength >= 0.0 { 1.0 } else { -1.0 };
                let arc: Vec<DVec2> = (0..=18)
                    .map(|k| {
                        let a = sign * (std::f64::consts::PI * 1.5) * k as f64 / 18.0;
                        c + r * DVec2::from_angle(a)
                    })
                    .collect();
                p.polyline(&arc, false, 2.5, color);
                if let (Some(&tip), Some(&before)) = (arc.last(), arc.get(arc.len() - 2)) {
                    let along = (tip - before).normalize_or_zero();
                    let side = crate::geometry::perp(along);
                    let head = 5.0 * px;
                    p.segment(tip, tip - along * head + side * head, 2.5, color);
                    p.segment(tip, tip - along * head - side * head, 2.5, color);
                }
            }
            ElementKind::Source => {
                let color = if e.strength >= 0.0 {
                    SOURCE
                } else {
                    NEGATIVE_SOURCE
                };
                p.disc(c, 8.0 * px, DARK);
                p.disc(c, 6.5 * px, color);
                let arm = 4.0 * px;
                p.segment(c - DVec2::X * arm, c + DVec2::X * arm, 2.0, DARK);
                if e.strength >= 0.0 {
                    p.segment(c - DVec2::Y * arm, c + DVec2::Y * arm, 2.0, DARK);
                }
            }
        }
    }
    if let Some(ring) = &frame.focus_ring {
        p.polyline(ring, true, 6.0, FOCUS_RIM);
        p.polyline(ring, true, 3.0, FOCUS);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::overlay::overlay;
    use crate::render::view::View;
    use crate::session::elements::FreeElement;
    use crate::session::{Layers, Session};
    use crate::sim::presets;

    #[test]
    fn elements_and_the_focus_ring_are_drawn_in_their_colours() {
        let s = Session::new(presets::preset("paper-fig4").expect("preset"), None).expect("ok");
        let view = View::fit(DVec2::ZERO, DVec2::new(2.4, 3.4), 240, 340, 0.0);
        let elements = [
            FreeElement {
                kind: ElementKind::Vortex,
                position: [1.0, 1.0],
                strength: -0.5,
            },
            FreeElement {
                kind: ElementKind::Source,
                position: [1.5, 1.0],
                strength: 0.5,
            },
        ];
        let mut frame = Frame::from_simulation(&s.sim, s.predicted());
        let has = |frame: &Frame, c: [f32; 4]| {
            overlay(frame, &view, &Layers::none())
                .iter()
                .any(|v| v.color == c)
        };
        assert!(!has(&frame, VORTEX_CW) && !has(&frame, FOCUS));
        frame.elements = &elements;
        frame.focus_ring = Some(crate::geometry::circle_polygon(DVec2::ONE, 0.2, 24, 0.0));
        assert!(has(&frame, VORTEX_CW) && has(&frame, SOURCE) && !has(&frame, VORTEX_CCW));
        assert!(has(&frame, FOCUS) && has(&frame, FOCUS_RIM));
    }
}

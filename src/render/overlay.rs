//! The overlay's tessellation: obstacles, contours and panels, sensed hits, laser, trails, the
//! predicted path, target and robots as coloured triangles in world space (drawn by
//! [`super::overlay_pass::OverlayPass`]).

use super::frame::Frame;
use super::legend::{panel_strengths, strength_colour};
use super::view::View;
use crate::geometry;
use crate::geometry::triangulate::triangulate;
use crate::session::{Layer, Layers};
use bytemuck::{Pod, Zeroable};
use glam::DVec2;

/// One overlay vertex: world position (m) and sRGB colour with alpha.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct OverlayVertex {
    /// World position (m).
    pub pos: [f32; 2],
    /// sRGB colour, straight alpha.
    pub color: [f32; 4],
}

/// Overlay triangles builder with line widths in pixels.
pub(super) struct Painter {
    pub(super) verts: Vec<OverlayVertex>,
    pub(super) m_per_px: f64,
}

impl Painter {
    fn tri(&mut self, a: DVec2, b: DVec2, c: DVec2, color: [f32; 4]) {
        for p in [a, b, c] {
            self.verts.push(OverlayVertex {
                pos: p.as_vec2().to_array(),
                color,
            });
        }
    }

    pub(super) fn segment(&mut self, a: DVec2, b: DVec2, width_px: f64, color: [f32; 4]) {
        let d = b - a;
        let len = d.length();
        if len < 1e-12 {
            return;
        }
        let n = geometry::perp(d / len) * (0.5 * width_px * self.m_per_px);
        self.tri(a - n, b - n, b + n, color);
        self.tri(a - n, b + n, a + n, color);
    }

    pub(super) fn polyline(&mut self, pts: &[DVec2], closed: bool, width_px: f64, color: [f32; 4]) {
        if pts.len() < 2 {
            return;
        }
        for w in pts.windows(2) {
            self.segment(w[0], w[1], width_px, color);
        }
        if closed {
            self.segment(pts[pts.len() - 1], pts[0], width_px, color);
        }
    }

    pub(super) fn disc(&mut self, c: DVec2, r: f64, color: [f32; 4]) {
        let n = 32;
        for k in 0..n {
            let a0 = std::f64::consts::TAU * k as f64 / n as f64;
            let a1 = std::f64::consts::TAU * (k + 1) as f64 / n as f64;
            self.tri(
                c,
                c + r * DVec2::new(a0.cos(), a0.sin()),
                c + r * DVec2::new(a1.cos(), a1.sin()),
                color,
            );
        }
    }

    fn fill(&mut self, poly: &[DVec2], color: [f32; 4]) {
        for [a, b, c] in triangulate(poly) {
            self.tri(poly[a], poly[b], poly[c], color);
        }
    }
}

const ROBOT_LEADER: [f32; 4] = [0.95, 0.35, 0.25, 1.0];
const ROBOT_FOLLOWER: [f32; 4] = [0.98, 0.65, 0.20, 1.0];

/// Overlay triangles for `frame` under `view`.
pub fn overlay(frame: &Frame, view: &View, layers: &Layers) -> Vec<OverlayVertex> {
    let mut p = Painter {
        verts: Vec::new(),
        m_per_px: view.meters_per_pixel(),
    };
    let (lo, hi) = frame.arena;
    let arena = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    p.polyline(&arena, true, 2.0, [0.85, 0.85, 0.90, 1.0]);
    if layers.contains(Layer::Contours) {
        for body in frame.contours {
            p.fill(&body.contour, [0.20, 0.22, 0.30, 0.55]);
            p.polyline(&body.contour, true, 1.2, [0.75, 0.80, 1.0, 0.9]);
        }
    }
    if layers.contains(Layer::Obstacles) {
        for shape in &frame.obstacles {
            let outline = shape.outline(48);
            p.fill(&outline, [0.13, 0.13, 0.16, 1.0]);
            p.polyline(&outline, true, 1.5, [0.55, 0.55, 0.60, 1.0]);
        }
    }
    if layers.contains(Layer::Panels) {
        let strengths = panel_strengths(frame.flow);
        let scale = if strengths.max_abs > 0.0 {
            1.0 / strengths.max_abs
        } else {
            0.0
        };
        for &(a, b, value) in &strengths.panels {
            p.segment(a, b, 3.0, strength_colour(value * scale));
        }
    }
    if layers.contains(Layer::Sensed) {
        let color = [1.0, 0.55, 0.45, 0.95];
        for hull in frame.sensed_hulls {
            p.polyline(hull, hull.len() > 2, 1.2, color);
        }
        for &q in frame.sensed_points {
            p.disc(q, 1.5 * p.m_per_px, color);
        }
    }
    if layers.contains(Layer::Laser)
        && let Some(scan) = frame.scan
    {
        for ray in &scan.rays {
            let color = if matches!(ray.hit, crate::sensor::Hit::Obstacle(_)) {
                [1.0, 0.25, 0.3, 0.35]
            } else {
                [1.0, 0.4, 0.4, 0.10]
            };
            p.segment(scan.origin, ray.end(scan.origin), 1.0, color);
        }
        for ray in &scan.rays {
            if matches!(ray.hit, crate::sensor::Hit::Obstacle(_)) {
                p.disc(ray.end(scan.origin), 2.0 * p.m_per_px, [1.0, 0.3, 0.3, 1.0]);
            }
        }
    }
    if layers.contains(Layer::Trails) {
        for (k, trail) in frame.trails.iter().enumerate() {
            let c = if k == 0 { ROBOT_LEADER } else { ROBOT_FOLLOWER };
            p.polyline(trail, false, 1.5, [c[0], c[1], c[2], 0.8]);
        }
    }
    if layers.contains(Layer::Path) {
        p.polyline(frame.predicted, false, 2.5, [1.0, 1.0, 1.0, 0.9]);
    }
    super::ghost::draw(&mut p, frame);
    if layers.contains(Layer::Target) {
        let r = frame.robot_radius.max(0.02);
        p.disc(frame.target, 0.6 * r, [0.3, 1.0, 0.5, 1.0]);
        let ring = geometry::circle_polygon(frame.target, 1.2 * r, 32, 0.0);
        p.polyline(&ring, true, 2.0, [0.3, 1.0, 0.5, 1.0]);
    }
    if layers.contains(Layer::Robots) {
        for &(i, j) in &frame.formation {
            if let (Some(a), Some(b)) = (frame.robots.get(i), frame.robots.get(j)) {
                p.segment(a.0, b.0, 1.5, [1.0, 0.9, 0.6, 0.8]);
            }
        }
        for (k, &(pos, theta)) in frame.robots.iter().enumerate() {
            let c = if k == 0 { ROBOT_LEADER } else { ROBOT_FOLLOWER };
            p.disc(pos, frame.robot_radius, [0.05, 0.05, 0.07, 1.0]);
            p.disc(pos, frame.robot_radius - 1.5 * p.m_per_px, c);
            let h = DVec2::new(theta.cos(), theta.sin());
            p.segment(
                pos,
                pos + h * frame.robot_radius,
                2.5,
                [0.05, 0.05, 0.07, 1.0],
            );
        }
    }
    if layers.contains(Layer::Stagnation)
        && let Some(t) = frame.topology
    {
        stagnation(&mut p, t);
    }
    super::marks::draw(&mut p, frame);
    p.verts
}

/// Colours of the topology layer: dividing streamlines, then the points by kind.
const DIVIDING: [f32; 4] = [1.0, 0.45, 0.85, 0.95];
const ATTACHMENT: [f32; 4] = [1.0, 0.85, 0.2, 1.0];
const SEPARATION: [f32; 4] = [0.35, 0.9, 1.0, 1.0];
const FREE_POINT: [f32; 4] = [1.0, 0.45, 0.85, 1.0];

/// Dividing streamlines as thin lines and stagnation points as dark-rimmed discs: yellow where
/// the flow attaches to a body, cyan where it leaves, pink in the free field.
fn stagnation(p: &mut Painter, t: &crate::panel::topology::Topology) {
    use crate::panel::stagnation::StagnationKind;
    for line in &t.dividing {
        p.polyline(line, false, 1.5, DIVIDING);
    }
    let r = 5.0 * p.m_per_px;
    for s in &t.points {
        let c = match s.kind {
            StagnationKind::Attachment => ATTACHMENT,
            StagnationKind::Separation => SEPARATION,
            StagnationKind::Free => FREE_POINT,
        };
        p.disc(s.position, r, [0.05, 0.05, 0.07, 1.0]);
        p.disc(s.position, r - 1.5 * p.m_per_px, c);
    }
}

#[cfg(test)]
mod tests {
    use super::super::legend::test_flows::solved;
    use super::*;
    use crate::panel::Method;

    #[test]
    fn panels_layer_draws_the_extremes_in_the_end_colours() {
        let flow = solved(Method::SourceVortex);
        let frame = Frame::of_flow(&flow, (DVec2::new(-1.0, -1.0), DVec2::new(2.0, 1.5)));
        let view = View::fit(frame.arena.0, frame.arena.1, 300, 250, 0.0);
        let layers = Layers::none().with(Layer::Panels);
        let verts = overlay(&frame, &view, &layers);
        let has = |c: [f32; 4]| verts.iter().any(|v| v.color == c);
        let strengths = panel_strengths(frame.flow);
        let extreme = strengths
            .panels
            .iter()
            .map(|p| p.2)
            .fold(0.0, |m: f64, v| if v.abs() > m.abs() { v } else { m });
        assert!(has(strength_colour(extreme.signum())));
        assert_eq!(strength_colour(0.0), [0.90, 0.90, 0.92, 1.0]);
        assert!(overlay(&frame, &view, &Layers::none()).len() < verts.len());
    }
}

//! What one frame shows, in world coordinates: built from the simulation, read by the passes.

use super::view::View;
use crate::geometry;
use crate::geometry::Shape;
use crate::panel::{Body, Element, Flow};
use crate::sensor::Scan;
use crate::sim::Simulation;
use bytemuck::{Pod, Zeroable};
use glam::DVec2;

pub use crate::session::layers::{Layer, Layers};
pub use crate::sim::predicted::predicted_path;

/// One overlay vertex: world position (m) and sRGB colour with alpha.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct OverlayVertex {
    /// World position (m).
    pub pos: [f32; 2],
    /// sRGB colour, straight alpha.
    pub color: [f32; 4],
}

/// Everything a frame draws, borrowed from the simulation (nothing big is copied per frame).
#[derive(Clone, Debug)]
pub struct Frame<'a> {
    /// The flow to evaluate per pixel.
    pub flow: &'a Flow,
    /// Arena bounds (m).
    pub arena: (DVec2, DVec2),
    /// True obstacles.
    pub obstacles: Vec<Shape>,
    /// Inflated contours the flow was solved for.
    pub contours: &'a [Body],
    /// Remembered laser hits (m).
    pub sensed_points: &'a [DVec2],
    /// Convex hulls of the remembered hits, before inflation.
    pub sensed_hulls: &'a [Vec<DVec2>],
    /// Latest laser scan.
    pub scan: Option<&'a Scan>,
    /// Robot poses `(position, heading)`; the first is the leader.
    pub robots: Vec<(DVec2, f64)>,
    /// Robot radius (m).
    pub robot_radius: f64,
    /// Formation pairs.
    pub formation: Vec<(usize, usize)>,
    /// Trails, one per robot.
    pub trails: &'a [Vec<DVec2>],
    /// Target.
    pub target: DVec2,
    /// Predicted leader path (a streamline from the leader).
    pub predicted: &'a [DVec2],
}

impl<'a> Frame<'a> {
    /// The frame for the simulation's current state. `predicted` is the leader's streamline
    /// (see [`predicted_path`]).
    pub fn from_simulation(sim: &'a Simulation, predicted: &'a [DVec2]) -> Frame<'a> {
        let sc = sim.scenario();
        Frame {
            flow: sim.flow(),
            arena: (sc.arena.min.0, sc.arena.max.0),
            obstacles: sc.obstacles.iter().map(|o| o.shape()).collect(),
            contours: sim.bodies(),
            sensed_points: sim.perceived_points(),
            sensed_hulls: sim.sensed_hulls(),
            scan: sim.last_scan(),
            robots: sim.robots().iter().map(|r| (r.position, r.theta)).collect(),
            robot_radius: sc.robot_radius,
            formation: sc
                .formation
                .distances
                .iter()
                .map(|&(i, j, _)| (i, j))
                .collect(),
            trails: &sim.trails,
            target: sc.target.0,
            predicted,
        }
    }

    /// A frame showing only `flow` in `arena` (benchmarks and tests).
    pub fn of_flow(flow: &'a Flow, arena: (DVec2, DVec2)) -> Frame<'a> {
        Frame {
            flow,
            arena,
            obstacles: Vec::new(),
            contours: &[],
            sensed_points: &[],
            sensed_hulls: &[],
            scan: None,
            robots: Vec::new(),
            robot_radius: 0.0,
            formation: Vec::new(),
            trails: &[],
            target: DVec2::ZERO,
            predicted: &[],
        }
    }
}

/// Elements packed two RGBA32F texels each: `(ax, ay, bx, by)`, `(sigma, gamma, kind, 0)`
/// (kinds as in `shaders/flow.wgsl`: 0 panel, 1 point vortex, 2 point source, 3 linear
/// vortex with `(gamma_a, gamma_b)` in place of `(sigma, gamma)`, 4 flux source).
pub fn pack_elements(flow: &Flow) -> Vec<[f32; 4]> {
    let mut out = Vec::with_capacity(flow.elements.len() * 2);
    for e in &flow.elements {
        let (t0, t1) = match *e {
            Element::Panel { a, b, sigma, gamma } => (
                [a.x as f32, a.y as f32, b.x as f32, b.y as f32],
                [sigma as f32, gamma as f32, 0.0, 0.0],
            ),
            Element::LinearVortex {
                a,
                b,
                gamma_a,
                gamma_b,
            } => (
                [a.x as f32, a.y as f32, b.x as f32, b.y as f32],
                [gamma_a as f32, gamma_b as f32, 3.0, 0.0],
            ),
            Element::FluxSource { pos, q } => (
                [pos.x as f32, pos.y as f32, 0.0, 0.0],
                [q as f32, 0.0, 4.0, 0.0],
            ),
            Element::PointVortex { pos, gamma } => (
                [pos.x as f32, pos.y as f32, 0.0, 0.0],
                [0.0, gamma as f32, 1.0, 0.0],
            ),
            Element::PointSource { pos, q } => (
                [pos.x as f32, pos.y as f32, 0.0, 0.0],
                [q as f32, 0.0, 2.0, 0.0],
            ),
        };
        out.push(t0);
        out.push(t1);
    }
    out
}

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

/// Overlay triangles builder with line widths in pixels.
struct Painter {
    verts: Vec<OverlayVertex>,
    m_per_px: f64,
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

    fn segment(&mut self, a: DVec2, b: DVec2, width_px: f64, color: [f32; 4]) {
        let d = b - a;
        let len = d.length();
        if len < 1e-12 {
            return;
        }
        let n = geometry::perp(d / len) * (0.5 * width_px * self.m_per_px);
        self.tri(a - n, b - n, b + n, color);
        self.tri(a - n, b + n, a + n, color);
    }

    fn polyline(&mut self, pts: &[DVec2], closed: bool, width_px: f64, color: [f32; 4]) {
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

    fn disc(&mut self, c: DVec2, r: f64, color: [f32; 4]) {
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

/// Ear-clipping triangulation of a simple polygon (either orientation).
pub fn triangulate(poly: &[DVec2]) -> Vec<[usize; 3]> {
    let n = poly.len();
    if n < 3 {
        return Vec::new();
    }
    let ccw = geometry::signed_area(poly) >= 0.0;
    let mut idx: Vec<usize> = if ccw {
        (0..n).collect()
    } else {
        (0..n).rev().collect()
    };
    let mut out = Vec::with_capacity(n - 2);
    let mut guard = 0;
    while idx.len() > 3 && guard < n * n {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for k in 0..m {
            let (i0, i1, i2) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            let (a, b, c) = (poly[i0], poly[i1], poly[i2]);
            if (b - a).perp_dot(c - b) <= 0.0 {
                continue;
            }
            let tri = [a, b, c];
            let blocked = idx
                .iter()
                .any(|&j| j != i0 && j != i1 && j != i2 && geometry::contains(&tri, poly[j]));
            if !blocked {
                out.push([i0, i1, i2]);
                idx.remove(k);
                clipped = true;
                break;
            }
        }
        if !clipped {
            break;
        }
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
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
    p.verts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panel::{FlowConditions, Method, PanelSystem, build_bodies};

    fn solved(method: Method) -> Flow {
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
            })
            .expect("solve")
    }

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

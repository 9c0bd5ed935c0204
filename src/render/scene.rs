//! What one frame shows, in world coordinates: built from the simulation, read by the passes.

use super::view::View;
use crate::geometry;
use crate::panel::{Body, Element, Flow, Shape};
use crate::sensor::Scan;
use crate::sim::Simulation;
use bytemuck::{Pod, Zeroable};
use glam::DVec2;

/// Switchable render layers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layers {
    /// Speed colour map.
    pub speed: bool,
    /// Stream-function isolines.
    pub streamlines: bool,
    /// True obstacles.
    pub obstacles: bool,
    /// Inflated planning contours.
    pub contours: bool,
    /// Laser rays and cone.
    pub laser: bool,
    /// Robots and formation edges.
    pub robots: bool,
    /// Trails.
    pub trails: bool,
    /// Target.
    pub target: bool,
    /// Leader's predicted path.
    pub predicted_path: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Layers {
            speed: true,
            streamlines: true,
            obstacles: true,
            contours: true,
            laser: true,
            robots: true,
            trails: true,
            target: true,
            predicted_path: true,
        }
    }
}

impl Layers {
    /// Names accepted by [`Layers::set`], in drawing order.
    pub const NAMES: [&'static str; 9] = [
        "speed",
        "streamlines",
        "obstacles",
        "contours",
        "laser",
        "robots",
        "trails",
        "target",
        "path",
    ];

    /// Every layer off.
    pub fn none() -> Self {
        Layers {
            speed: false,
            streamlines: false,
            obstacles: false,
            contours: false,
            laser: false,
            robots: false,
            trails: false,
            target: false,
            predicted_path: false,
        }
    }

    /// Switch the layer called `name` (one of [`Layers::NAMES`]).
    pub fn set(&mut self, name: &str, on: bool) -> crate::Result<()> {
        let slot = match name {
            "speed" => &mut self.speed,
            "streamlines" => &mut self.streamlines,
            "obstacles" => &mut self.obstacles,
            "contours" => &mut self.contours,
            "laser" => &mut self.laser,
            "robots" => &mut self.robots,
            "trails" => &mut self.trails,
            "target" => &mut self.target,
            "path" => &mut self.predicted_path,
            other => {
                return Err(crate::Error::InvalidArgument(format!(
                    "unknown layer '{other}' (known: {})",
                    Self::NAMES.join(", ")
                )));
            }
        };
        *slot = on;
        Ok(())
    }
}

/// One overlay vertex: world position (m) and sRGB colour with alpha.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct OverlayVertex {
    /// World position (m).
    pub pos: [f32; 2],
    /// sRGB colour, straight alpha.
    pub color: [f32; 4],
}

/// Everything a frame draws.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    /// The flow to evaluate per pixel.
    pub flow: Flow,
    /// Arena bounds (m).
    pub arena: (DVec2, DVec2),
    /// True obstacles.
    pub obstacles: Vec<Shape>,
    /// Inflated contours the flow was solved for.
    pub contours: Vec<Body>,
    /// Latest laser scan.
    pub scan: Option<Scan>,
    /// Robot poses `(position, heading)`; the first is the leader.
    pub robots: Vec<(DVec2, f64)>,
    /// Robot radius (m).
    pub robot_radius: f64,
    /// Formation pairs.
    pub formation: Vec<(usize, usize)>,
    /// Trails, one per robot.
    pub trails: Vec<Vec<DVec2>>,
    /// Target.
    pub target: DVec2,
    /// Predicted leader path (a streamline from the leader).
    pub predicted: Vec<DVec2>,
}

impl Frame {
    /// The frame for the simulation's current state. `predicted` is the leader's streamline.
    pub fn from_simulation(sim: &Simulation, predicted: Vec<DVec2>) -> Frame {
        let sc = sim.scenario();
        Frame {
            flow: sim.flow().clone(),
            arena: (sc.arena.min.0, sc.arena.max.0),
            obstacles: sc.obstacles.iter().map(|o| o.shape()).collect(),
            contours: sim.bodies().to_vec(),
            scan: sim.last_scan().cloned(),
            robots: sim.robots().iter().map(|r| (r.position, r.theta)).collect(),
            robot_radius: sc.robot_radius,
            formation: sc
                .formation
                .distances
                .iter()
                .map(|&(i, j, _)| (i, j))
                .collect(),
            trails: sim.trails.clone(),
            target: sc.target.0,
            predicted,
        }
    }
}

/// The leader's predicted path: the streamline through its position, to the sink or 6 m.
pub fn predicted_path(sim: &Simulation) -> Vec<DVec2> {
    let sc = sim.scenario();
    let opts = crate::panel::streamline::TraceOptions {
        max_length: 6.0,
        max_step: 0.03,
        tolerance: 1e-4,
        sink_radius: sc.sim.goal_radius,
        bounds: Some((sc.arena.min.0, sc.arena.max.0)),
        max_steps: 600,
        ..Default::default()
    };
    let start = sim.robots()[0].position;
    if sim.flow().body_at(start).is_some() {
        return Vec::new();
    }
    crate::panel::streamline::trace(sim.flow(), start, &opts).points
}

/// Elements packed two RGBA32F texels each: `(ax, ay, bx, by)`, `(sigma, gamma, kind, 0)`.
pub fn pack_elements(flow: &Flow) -> Vec<[f32; 4]> {
    let mut out = Vec::with_capacity(flow.elements.len() * 2);
    for e in &flow.elements {
        let (t0, t1) = match *e {
            Element::Panel { a, b, sigma, gamma } => (
                [a.x as f32, a.y as f32, b.x as f32, b.y as f32],
                [sigma as f32, gamma as f32, 0.0, 0.0],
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
    if layers.contours {
        for body in &frame.contours {
            p.fill(&body.contour, [0.20, 0.22, 0.30, 0.55]);
            p.polyline(&body.contour, true, 1.2, [0.75, 0.80, 1.0, 0.9]);
        }
    }
    if layers.obstacles {
        for shape in &frame.obstacles {
            let outline = shape.outline(48);
            p.fill(&outline, [0.13, 0.13, 0.16, 1.0]);
            p.polyline(&outline, true, 1.5, [0.55, 0.55, 0.60, 1.0]);
        }
    }
    if layers.laser
        && let Some(scan) = &frame.scan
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
    if layers.trails {
        for (k, trail) in frame.trails.iter().enumerate() {
            let c = if k == 0 { ROBOT_LEADER } else { ROBOT_FOLLOWER };
            p.polyline(trail, false, 1.5, [c[0], c[1], c[2], 0.8]);
        }
    }
    if layers.predicted_path {
        p.polyline(&frame.predicted, false, 2.5, [1.0, 1.0, 1.0, 0.9]);
    }
    if layers.target {
        let r = frame.robot_radius.max(0.02);
        p.disc(frame.target, 0.6 * r, [0.3, 1.0, 0.5, 1.0]);
        let ring = geometry::circle_polygon(frame.target, 1.2 * r, 32, 0.0);
        p.polyline(&ring, true, 2.0, [0.3, 1.0, 0.5, 1.0]);
    }
    if layers.robots {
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

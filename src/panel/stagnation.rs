//! Stagnation points of a solved flow: where the velocity vanishes.
//!
//! On a body the no-penetration condition leaves only the tangential velocity, so the
//! stagnation points are where it changes sign along the contour. The surface velocity at each
//! panel midpoint ([`Flow::velocity_on_panel`], the exact one-sided value the boundary condition
//! constrains) is second-order accurate with the default linear-vortex panels; between two
//! neighbouring midpoints of opposite sign the zero is placed by linear interpolation in arc
//! length along the contour (through the shared vertex), which is second order too.
//!
//! In the free field a stagnation point is a zero of `v(p)`: a saddle of the stream function.
//! The sink at the target is a node (all flow ends there), not a stagnation point. The field's
//! speed is sampled on a coarse grid, and Newton's method (Jacobian by central differences)
//! runs from every local minimum of the speed; zeros that converge inside the bounds, outside
//! every body and clear of its surface are kept once.

use super::flow::{Element, Flow};
use glam::DVec2;
use serde::Serialize;

/// What kind of stagnation point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StagnationKind {
    /// On a body, where the flow arrives and splits (the front one).
    Attachment,
    /// On a body, where the two sides' flows meet and leave (the rear one).
    Separation,
    /// In the free field: a saddle of the stream function.
    Free,
}

/// One stagnation point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StagnationPoint {
    /// Position (m, world frame).
    pub position: DVec2,
    /// Its kind.
    pub kind: StagnationKind,
    /// The body it lies on (index into [`Flow::bodies`]), `None` in the free field.
    pub body: Option<usize>,
    /// Unit directions from the point along which a dividing streamline arrives (traced
    /// backward from just off the point).
    pub incoming: Vec<DVec2>,
    /// Unit directions along which a dividing streamline leaves (traced forward).
    pub outgoing: Vec<DVec2>,
}

/// Grid of seeds for the free-field search (points across x and y of the bounds).
pub const FREE_SEARCH_GRID: (usize, usize) = (24, 32);
/// Newton iterations per seed.
const NEWTON_ITERATIONS: usize = 40;
/// A free-field zero this close to a body's contour is the body's own surface point (m).
pub const SURFACE_CLEARANCE_M: f64 = 0.01;

/// Every stagnation point of `flow`: on the bodies, then in the free field inside `bounds`
/// (`(min, max)` corners).
pub fn stagnation_points(flow: &Flow, bounds: (DVec2, DVec2)) -> Vec<StagnationPoint> {
    let mut out = surface_stagnation_points(flow);
    out.extend(free_stagnation_points(flow, bounds, FREE_SEARCH_GRID));
    out
}

/// Surface velocity at the midpoint of panel `k` (flat index over every body's panels): the
/// exact one-sided value where the flow has panel elements, else (point vortices) the velocity
/// a quarter panel outside the midpoint.
fn surface_velocity(flow: &Flow, k: usize, a: DVec2, b: DVec2, has_panels: bool) -> DVec2 {
    if has_panels && let Some(v) = flow.velocity_on_panel(k) {
        return v;
    }
    let t = (b - a).normalize_or_zero();
    let outward = DVec2::new(t.y, -t.x);
    flow.velocity(0.5 * (a + b) + outward * (0.25 * a.distance(b)))
}

/// The stagnation points on the bodies' surfaces, body by body in contour order.
pub fn surface_stagnation_points(flow: &Flow) -> Vec<StagnationPoint> {
    let has_panels = flow
        .elements
        .iter()
        .any(|e| matches!(e, Element::Panel { .. } | Element::LinearVortex { .. }));
    let mut out = Vec::new();
    let mut first_panel = 0;
    for (bi, body) in flow.bodies.iter().enumerate() {
        let n = body.panel_count();
        // Tangent, half length, midpoint and tangential velocity of each panel.
        let panels: Vec<(DVec2, f64, DVec2, f64)> = (0..n)
            .map(|k| {
                let (a, b) = body.panel(k);
                let t = (b - a).normalize_or_zero();
                let v = surface_velocity(flow, first_panel + k, a, b, has_panels);
                (t, 0.5 * a.distance(b), 0.5 * (a + b), v.dot(t))
            })
            .collect();
        first_panel += n;
        for (k, &(t0, h0, m0, u0)) in panels.iter().enumerate() {
            let (t1, h1, _, u1) = panels[(k + 1) % n];
            if (u0 > 0.0) == (u1 > 0.0) || u0 == u1 {
                continue;
            }
            let s = u0 / (u0 - u1) * (h0 + h1);
            let (position, tangent) = if s <= h0 {
                (m0 + t0 * s, t0)
            } else {
                (body.panel(k).1 + t1 * (s - h0), t1)
            };
            let outward = DVec2::new(tangent.y, -tangent.x);
            // Going counter-clockwise the flow turns from clockwise to counter-clockwise at an
            // attachment point: it leaves the point both ways.
            let attachment = u0 < 0.0;
            out.push(StagnationPoint {
                position,
                kind: if attachment {
                    StagnationKind::Attachment
                } else {
                    StagnationKind::Separation
                },
                body: Some(bi),
                incoming: if attachment { vec![outward] } else { vec![] },
                outgoing: if attachment { vec![] } else { vec![outward] },
            });
        }
    }
    out
}

/// Velocity gradient `[[du/dx, du/dy], [dv/dx, dv/dy]]` at `p` by central differences of step `h`.
fn jacobian(flow: &Flow, p: DVec2, h: f64) -> [[f64; 2]; 2] {
    let dx = (flow.velocity(p + DVec2::X * h) - flow.velocity(p - DVec2::X * h)) / (2.0 * h);
    let dy = (flow.velocity(p + DVec2::Y * h) - flow.velocity(p - DVec2::Y * h)) / (2.0 * h);
    [[dx.x, dy.x], [dx.y, dy.y]]
}

/// Newton's method for `v(p) = 0` from `seed`, steps at most `max_step` (m); the zero, if it
/// converged.
fn newton(flow: &Flow, seed: DVec2, h: f64, max_step: f64, tol_speed: f64) -> Option<DVec2> {
    let mut p = seed;
    for _ in 0..NEWTON_ITERATIONS {
        let v = flow.velocity(p);
        if !v.is_finite() {
            return None;
        }
        if v.length() <= tol_speed {
            return Some(p);
        }
        let [[a, b], [c, d]] = jacobian(flow, p, h);
        let det = a * d - b * c;
        if !det.is_finite() || det.abs() < 1e-300 {
            return None;
        }
        let step = -DVec2::new(d * v.x - b * v.y, -c * v.x + a * v.y) / det;
        let len = step.length();
        p += if len > max_step {
            step * (max_step / len)
        } else {
            step
        };
    }
    (flow.velocity(p).length() <= tol_speed).then_some(p)
}

/// The free-field stagnation points inside `bounds`, seeded from the local speed minima of a
/// `grid` of samples.
pub fn free_stagnation_points(
    flow: &Flow,
    bounds: (DVec2, DVec2),
    grid: (usize, usize),
) -> Vec<StagnationPoint> {
    let (lo, hi) = bounds;
    let (nx, ny) = (grid.0.max(2), grid.1.max(2));
    let cell = (hi - lo) / DVec2::new(nx as f64, ny as f64);
    let at = |i: usize, j: usize| lo + cell * DVec2::new(i as f64 + 0.5, j as f64 + 0.5);
    let speed: Vec<f64> = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| (i, j)))
        .map(|(i, j)| {
            let p = at(i, j);
            if flow.body_at(p).is_some() {
                f64::INFINITY
            } else {
                flow.velocity(p).length()
            }
        })
        .collect();
    let scale = (hi - lo).length();
    // Speeds are compared to the freestream (or, without one, a sink's speed across the bounds).
    let reference = flow
        .freestream
        .length()
        .max(flow.sink.map_or(0.0, |s| s.strength / scale))
        .max(1e-12);
    let mut out: Vec<StagnationPoint> = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let s = speed[j * nx + i];
            if !s.is_finite() {
                continue;
            }
            let minimum = (-1i64..=1).all(|dj| {
                (-1i64..=1).all(|di| {
                    let (ii, jj) = (i as i64 + di, j as i64 + dj);
                    ii < 0
                        || jj < 0
                        || ii >= nx as i64
                        || jj >= ny as i64
                        || speed[jj as usize * nx + ii as usize] >= s
                })
            });
            if !minimum {
                continue;
            }
            let Some(p) = newton(
                flow,
                at(i, j),
                1e-6 * scale,
                cell.length(),
                1e-9 * reference,
            ) else {
                continue;
            };
            let inside = p.x >= lo.x && p.y >= lo.y && p.x <= hi.x && p.y <= hi.y;
            let clear = flow.bodies.iter().all(|b| {
                !crate::geometry::contains(&b.contour, p)
                    && crate::geometry::closest_on_boundary(&b.contour, p).1 > SURFACE_CLEARANCE_M
            });
            let off_sink = flow
                .sink
                .is_none_or(|s| s.position.distance(p) > 1e-6 * scale);
            let fresh = out
                .iter()
                .all(|q| q.position.distance(p) > 1e-6 * scale.max(1.0));
            if inside && clear && off_sink && fresh {
                out.push(saddle(flow, p, 1e-6 * scale));
            }
        }
    }
    out
}

/// A free stagnation point at `p` with the directions of its dividing streamlines: the
/// eigenvectors of the (symmetric, traceless in a potential flow) velocity gradient.
fn saddle(flow: &Flow, p: DVec2, h: f64) -> StagnationPoint {
    let [[a, b], [c, d]] = jacobian(flow, p, h);
    let (sa, sb, sd) = (a, 0.5 * (b + c), d);
    let angle = 0.5 * (2.0 * sb).atan2(sa - sd);
    // The flow leaves along the eigenvector of the positive eigenvalue and arrives along the other.
    let out_dir = DVec2::new(angle.cos(), angle.sin());
    let in_dir = crate::geometry::perp(out_dir);
    StagnationPoint {
        position: p,
        kind: StagnationKind::Free,
        body: None,
        incoming: vec![in_dir, -in_dir],
        outgoing: vec![out_dir, -out_dir],
    }
}

#[cfg(test)]
mod tests {
    use super::super::body::build_bodies;
    use super::super::flow::Sink;
    use super::super::solver::{FlowConditions, Method, PanelSystem};
    use super::*;
    use crate::geometry::Shape;
    use std::f64::consts::{PI, TAU};

    /// Unit cylinder at the origin in a unit stream along +x with circulation `g`, `n` panels.
    fn cylinder(g: f64, n: usize) -> Flow {
        let shapes = vec![(
            "cylinder".to_string(),
            Shape::Circle {
                center: DVec2::ZERO,
                radius: 1.0,
            },
        )];
        let bodies = build_bodies(&shapes, 0.0, TAU / n as f64 * (1.0 + 1e-9)).expect("bodies");
        let system = PanelSystem::new(Method::LinearVortex, bodies).expect("system");
        system
            .solve(&FlowConditions {
                freestream: DVec2::X,
                sink: None,
                circulations: vec![g],
                wall_motions: Vec::new(),
            })
            .expect("solve")
    }

    /// Angle of `p` wrapped to `(-pi, pi]`, and the distance between two angles.
    fn gap(a: f64, b: f64) -> f64 {
        let d = (a - b).rem_euclid(TAU);
        d.min(TAU - d)
    }

    /// Stated tolerance on the angle of a surface point with 128 panels (rad, 0.06 degrees).
    const ANGLE_TOL_RAD: f64 = 1e-3;

    #[test]
    fn the_cylinder_with_circulation_has_its_points_at_asin_g_over_4_pi_u_r() {
        for g in [0.0, 2.0, -5.0, 10.0] {
            let flow = cylinder(g, 128);
            let points = surface_stagnation_points(&flow);
            assert_eq!(points.len(), 2, "G = {g}: {points:?}");
            let theta = (g / (4.0 * PI)).asin();
            // Rear (separation) at theta, front (attachment) at pi - theta.
            for p in &points {
                let angle = p.position.y.atan2(p.position.x);
                let want = match p.kind {
                    StagnationKind::Separation => theta,
                    StagnationKind::Attachment => PI - theta,
                    StagnationKind::Free => panic!("a free point on the surface"),
                };
                println!(
                    "G = {g}: {:?} at {angle:.6} rad, exact {want:.6}, error {:.2e} rad",
                    p.kind,
                    gap(angle, want)
                );
                assert!(
                    gap(angle, want) < ANGLE_TOL_RAD,
                    "G = {g}, {:?}: {angle} vs {want}",
                    p.kind
                );
                assert!((p.position.length() - 1.0).abs() < 1e-3);
                assert_eq!(p.body, Some(0));
            }
            assert!(
                points.iter().any(|p| p.kind == StagnationKind::Attachment)
                    && points.iter().any(|p| p.kind == StagnationKind::Separation)
            );
            // No free-field zero while the points sit on the body.
            let bounds = (DVec2::splat(-4.0), DVec2::splat(4.0));
            assert!(free_stagnation_points(&flow, bounds, (24, 24)).is_empty());
        }
    }

    #[test]
    fn past_4_pi_u_r_the_stagnation_point_leaves_the_body() {
        let g = 16.0;
        assert!(g > 4.0 * PI);
        let flow = cylinder(g, 128);
        assert!(surface_stagnation_points(&flow).is_empty());
        let bounds = (DVec2::splat(-4.0), DVec2::splat(4.0));
        let free = free_stagnation_points(&flow, bounds, (24, 24));
        assert_eq!(free.len(), 1, "{free:?}");
        // On the axis above the cylinder where -(1 + 1/r^2) + G / (2 pi r) = 0.
        let k = g / TAU;
        let r = 0.5 * (k + (k * k - 4.0).sqrt());
        let p = free[0].position;
        println!(
            "G = {g}: free point at {p}, exact (0, {r:.6}), error {:.2e} m",
            p.distance(DVec2::new(0.0, r))
        );
        assert!(p.distance(DVec2::new(0.0, r)) < 1e-3, "{p} vs r = {r}");
        assert!(flow.velocity(p).length() < 1e-6);
        assert_eq!(free[0].kind, StagnationKind::Free);
    }

    #[test]
    fn a_sink_in_a_stream_has_one_saddle_downstream_and_its_directions_are_right() {
        let q = 0.6;
        let flow = Flow::free(
            DVec2::new(0.0, 0.5),
            Some(Sink {
                position: DVec2::new(1.0, 2.0),
                strength: q,
            }),
        );
        let bounds = (DVec2::ZERO, DVec2::new(2.4, 3.4));
        let free = free_stagnation_points(&flow, bounds, FREE_SEARCH_GRID);
        assert_eq!(free.len(), 1, "{free:?}");
        let want = DVec2::new(1.0, 2.0 + q / (TAU * 0.5));
        assert!(free[0].position.distance(want) < 1e-6, "{:?}", free[0]);
        // The flow leaves along the stream axis (+-y) and arrives across it.
        let leave = free[0].outgoing[0];
        assert!(leave.x.abs() < 1e-6 && (leave.y.abs() - 1.0).abs() < 1e-6);
        let v = flow.velocity(free[0].position + leave * 0.01);
        assert!(v.dot(leave) > 0.0);
        let arrive = free[0].incoming[0];
        assert!(flow.velocity(free[0].position + arrive * 0.01).dot(arrive) < 0.0);
        assert!(surface_stagnation_points(&flow).is_empty());
    }
}

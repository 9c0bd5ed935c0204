//! Moving walls: the boundary condition `v . n = V_wall . n` against exact solutions.
//!
//! - A cylinder translating through still fluid induces the dipole `u - i v = V a^2 / z^2`.
//! - Galilean check: a cylinder moving at `-U` through still fluid, seen from the body
//!   (adding `U` everywhere), is the fixed cylinder in a stream `U`.
//! - A rotating circle leaves the fluid at rest (its wall moves along itself); a rotating
//!   ellipse does not, and its wall-relative normal velocity vanishes at the control points.
//! - Rigid motion carries no net flux, so the flux-mismatch sources stay at discretisation size.

use glam::DVec2;
use panelnav::geometry::Shape;
use panelnav::panel::{
    Body, Element, Flow, FlowConditions, Method, PanelSystem, Planner, RigidMotion, build_bodies,
};
use std::f64::consts::TAU;

fn circle(center: DVec2, radius: f64, n: usize) -> Vec<Body> {
    let shapes = vec![("cylinder".to_string(), Shape::Circle { center, radius })];
    let bodies = build_bodies(&shapes, 0.0, TAU * radius / n as f64 * (1.0 + 1e-9))
        .expect("cylinder geometry");
    assert_eq!(bodies[0].panel_count(), n);
    bodies
}

fn ellipse(a: f64, b: f64, n: usize) -> Vec<Body> {
    let pts: Vec<DVec2> = (0..n)
        .map(|k| {
            let t = TAU * k as f64 / n as f64;
            DVec2::new(a * t.cos(), b * t.sin())
        })
        .collect();
    let shapes = vec![("ellipse".to_string(), Shape::Polygon(pts))];
    build_bodies(&shapes, 0.0, 10.0).expect("ellipse geometry")
}

fn moving(freestream: DVec2, motion: RigidMotion) -> FlowConditions {
    FlowConditions {
        freestream,
        sink: None,
        circulations: vec![0.0],
        wall_motions: vec![motion],
    }
}

/// Exact velocity around a cylinder of radius `a` at `center` translating at `v` through
/// still fluid: `u - i v = V a^2 / z^2`, `z` measured from the centre.
fn dipole(center: DVec2, a: f64, v: DVec2, p: DVec2) -> DVec2 {
    let z = p - center;
    let z2 = DVec2::new(z.x * z.x - z.y * z.y, 2.0 * z.x * z.y);
    let r4 = z2.length_squared();
    // V / z^2 = V conj(z^2) / |z|^4 (complex), then (u, v) = conj of it.
    let q = DVec2::new(v.x * z2.x + v.y * z2.y, v.y * z2.x - v.x * z2.y) * (a * a / r4);
    DVec2::new(q.x, -q.y)
}

fn ring_points(center: DVec2, r: f64, count: usize) -> impl Iterator<Item = DVec2> {
    (0..count).map(move |k| {
        let t = TAU * (k as f64 + 0.5) / count as f64;
        center + r * DVec2::new(t.cos(), t.sin())
    })
}

#[test]
fn a_translating_cylinder_induces_the_dipole() {
    let center = DVec2::new(0.3, -0.2);
    let (a, v) = (0.5, DVec2::new(0.4, -0.3));
    // Max error relative to |V| on rings at 1.1 a and 2 a, 128 panels.
    for (method, tolerance) in [
        (Method::LinearVortex, 2e-3),
        (Method::SourceVortex, 3e-2),
        (Method::LumpedVortex, 3e-2),
    ] {
        let system = PanelSystem::new(method, circle(center, a, 128)).expect("system");
        let flow = system
            .solve(&moving(DVec2::ZERO, RigidMotion::translation(v)))
            .expect("solve");
        let mut worst: f64 = 0.0;
        for r in [1.1 * a, 2.0 * a] {
            for p in ring_points(center, r, 360) {
                worst = worst.max((flow.velocity(p) - dipole(center, a, v, p)).length());
            }
        }
        let worst = worst / v.length();
        assert!(worst < tolerance, "{}: {worst:e}", method.name());
        // Far away the fluid is at rest (a dipole decays as 1/r^2).
        let far = flow.velocity(center + DVec2::new(40.0, 0.0)).length() / v.length();
        assert!(far < 1e-3, "{}: {far:e}", method.name());
    }
}

#[test]
fn the_dipole_error_is_second_order_for_the_default_method() {
    let (center, a, v) = (DVec2::ZERO, 1.0, DVec2::new(0.0, 1.0));
    let error = |n: usize| {
        let system = PanelSystem::new(Method::LinearVortex, circle(center, a, n)).expect("system");
        let flow = system
            .solve(&moving(DVec2::ZERO, RigidMotion::translation(v)))
            .expect("solve");
        ring_points(center, 1.1, 720)
            .map(|p| (flow.velocity(p) - dipole(center, a, v, p)).length())
            .fold(0.0, f64::max)
    };
    let ratio = error(64) / error(256);
    assert!(
        ratio >= 12.0,
        "error falls only {ratio:.1}x from N=64 to N=256"
    );
}

#[test]
fn moving_at_minus_u_in_still_fluid_is_the_fixed_body_in_a_stream_u() {
    let u = DVec2::new(1.0, 0.25);
    for method in Method::ALL {
        for bodies in [circle(DVec2::ZERO, 0.5, 96), ellipse(0.8, 0.3, 96)] {
            let system = PanelSystem::new(method, bodies).expect("system");
            let fixed = system.solve(&moving(u, RigidMotion::STILL)).expect("fixed");
            let mover = system
                .solve(&moving(DVec2::ZERO, RigidMotion::translation(-u)))
                .expect("moving");
            for p in ring_points(DVec2::new(0.05, 0.0), 1.3, 90) {
                let body_frame = mover.velocity(p) + u;
                let diff = (body_frame - fixed.velocity(p)).length() / u.length();
                assert!(diff < 1e-12, "{}: {diff:e} at {p}", method.name());
            }
        }
    }
}

#[test]
fn a_rotating_circle_leaves_the_fluid_at_rest() {
    let center = DVec2::new(0.2, 0.1);
    let spin = RigidMotion {
        angular_velocity_radps: 3.0,
        center,
        ..RigidMotion::STILL
    };
    // The polygon's chords move slightly off their own line, more at the lumped-vortex
    // control points (3/4 along each chord) than at the midpoints.
    for (method, tolerance) in [
        (Method::LinearVortex, 2e-3),
        (Method::SourceVortex, 2e-3),
        (Method::LumpedVortex, 3e-2),
    ] {
        let system = PanelSystem::new(method, circle(center, 0.5, 64)).expect("system");
        let flow = system.solve(&moving(DVec2::ZERO, spin)).expect("solve");
        let v = flow.velocity(center + DVec2::new(0.0, 0.8)).length() / (3.0 * 0.5);
        assert!(v < tolerance, "{}: {v:e}", method.name());
    }
}

#[test]
fn a_rotating_ellipse_meets_the_moving_wall_condition() {
    let spin = RigidMotion {
        angular_velocity_radps: 2.0,
        center: DVec2::ZERO,
        ..RigidMotion::STILL
    };
    for method in Method::ALL {
        let system = PanelSystem::new(method, ellipse(0.8, 0.3, 128)).expect("system");
        let flow = system.solve(&moving(DVec2::ZERO, spin)).expect("solve");
        let residual = system.relative_residual(&flow);
        assert!(residual < 1e-9, "{}: residual {residual:e}", method.name());
        // The fluid does move: the tips push it aside at about the wall's speed.
        let tip = flow.velocity(DVec2::new(0.85, 0.0)).length();
        assert!(tip > 0.1 * 2.0 * 0.8, "{}: {tip}", method.name());
        // A still-wall residual would be large: the condition really is the moving one.
        let mut as_still = flow.clone();
        as_still.wall_motions.clear();
        assert!(
            system.relative_residual(&as_still) > 0.1,
            "{}",
            method.name()
        );
    }
}

#[test]
fn rigid_motion_carries_no_net_flux() {
    let motion = RigidMotion {
        velocity_mps: DVec2::new(0.3, 0.2),
        angular_velocity_radps: 1.5,
        center: DVec2::new(0.1, 0.0),
    };
    // The lumped-vortex control points sit 3/4 along each chord, where the discrete wall flux
    // is first-order off zero; the linear vortex collocates at the midpoints.
    for (method, tolerance) in [(Method::LinearVortex, 1e-3), (Method::LumpedVortex, 5e-2)] {
        let system = PanelSystem::new(method, ellipse(0.8, 0.3, 128)).expect("system");
        let flow = system.solve(&moving(DVec2::ZERO, motion)).expect("solve");
        let q: f64 = flow
            .elements
            .iter()
            .map(|e| match *e {
                Element::FluxSource { q, .. } | Element::PointSource { q, .. } => q.abs(),
                _ => 0.0,
            })
            .sum();
        assert!(
            q < tolerance,
            "{}: interior sources total {q:e}",
            method.name()
        );
    }
}

#[test]
fn the_planner_and_the_direct_solve_agree_with_moving_walls() {
    let mut planner = Planner::new();
    let bodies = circle(DVec2::ZERO, 0.5, 80);
    let conditions = moving(DVec2::X, RigidMotion::translation(DVec2::new(0.0, 0.7)));
    let (planned, _) = planner
        .plan(Method::LinearVortex, &bodies, &conditions)
        .expect("plan");
    let direct: Flow = PanelSystem::new(Method::LinearVortex, bodies)
        .expect("system")
        .solve(&conditions)
        .expect("solve");
    for p in ring_points(DVec2::ZERO, 0.8, 36) {
        assert!((planned.velocity(p) - direct.velocity(p)).length() < 1e-10);
    }
    assert_eq!(planned.wall_motions, conditions.wall_motions);
}

#[test]
fn a_motion_list_of_the_wrong_length_is_refused() {
    let system = PanelSystem::new(Method::LinearVortex, circle(DVec2::ZERO, 0.5, 32)).expect("s");
    let mut c = moving(DVec2::X, RigidMotion::STILL);
    c.wall_motions.push(RigidMotion::STILL);
    let e = system
        .solve(&c)
        .expect_err("two motions for one body")
        .to_string();
    assert!(e.contains("2 wall motions given for 1 bodies"), "{e}");
}

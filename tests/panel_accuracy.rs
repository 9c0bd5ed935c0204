//! The panel methods against exact potential-flow solutions: the circular cylinder.

use glam::DVec2;
use panelnav::panel::{FlowConditions, Method, PanelSystem, Shape, build_bodies};
use std::f64::consts::{PI, TAU};

/// Exact velocity of uniform flow `U` (+x) past a cylinder of radius 1 with circulation `g`
/// (counter-clockwise positive) at polar position `(r, t)`.
fn exact(r: f64, t: f64, g: f64) -> DVec2 {
    let ur = (1.0 - 1.0 / (r * r)) * t.cos();
    let ut = -(1.0 + 1.0 / (r * r)) * t.sin() + g / (TAU * r);
    DVec2::new(ur * t.cos() - ut * t.sin(), ur * t.sin() + ut * t.cos())
}

fn cylinder(method: Method, n: usize) -> PanelSystem {
    let shapes = vec![(
        "cylinder".to_string(),
        Shape::Circle {
            center: DVec2::ZERO,
            radius: 1.0,
        },
    )];
    let bodies =
        build_bodies(&shapes, 0.0, TAU / n as f64 * (1.0 + 1e-9)).expect("cylinder geometry");
    assert_eq!(bodies[0].panel_count(), n);
    PanelSystem::new(method, bodies).expect("cylinder system")
}

/// Max velocity error (relative to U = 1) on the ring of radius `r`.
fn ring_error(method: Method, n: usize, r: f64, g: f64) -> f64 {
    let system = cylinder(method, n);
    let flow = system
        .solve(&FlowConditions {
            freestream: DVec2::X,
            sink: None,
            circulations: vec![g],
        })
        .expect("solve");
    (0..720)
        .map(|k| {
            let t = TAU * (k as f64 + 0.5) / 720.0;
            let p = DVec2::new(r * t.cos(), r * t.sin());
            (flow.velocity(p) - exact(r, t, g)).length()
        })
        .fold(0.0, f64::max)
}

#[test]
fn accuracy_table_and_default_method_bounds() {
    println!("max |error| / U on rings around the unit cylinder, circulation none");
    println!(
        "{:>6} {:>14} {:>10} {:>10} {:>10}",
        "N", "method", "r=1.02", "r=1.1", "r=2"
    );
    let ns = [16, 32, 64, 128, 256, 512];
    let mut default_errors = Vec::new();
    for method in [Method::SourceVortex, Method::LumpedVortex] {
        for &n in &ns {
            let e: Vec<f64> = [1.02, 1.1, 2.0]
                .iter()
                .map(|&r| ring_error(method, n, r, 0.0))
                .collect();
            println!(
                "{n:>6} {:>14} {:>10.2e} {:>10.2e} {:>10.2e}",
                method.name(),
                e[0],
                e[1],
                e[2]
            );
            if method == Method::default() {
                default_errors.push((n, e[1]));
            }
        }
    }
    let at128 = default_errors
        .iter()
        .find(|(n, _)| *n == 128)
        .map(|x| x.1)
        .unwrap();
    assert!(
        at128 < 0.01,
        "default method error at N=128, r=1.1: {at128}"
    );
    // Error must fall at least as fast as 1/N from 32 to 128 (ratio of 4 in N).
    let at32 = default_errors
        .iter()
        .find(|(n, _)| *n == 32)
        .map(|x| x.1)
        .unwrap();
    assert!(
        at32 / at128 >= 4.0,
        "convergence: {at32} at N=32 vs {at128} at N=128"
    );
}

#[test]
fn prescribed_circulation_places_stagnation_points() {
    for g in [1.0, 3.0, -5.0] {
        let system = cylinder(Method::SourceVortex, 256);
        let flow = system
            .solve(&FlowConditions {
                freestream: DVec2::X,
                sink: None,
                circulations: vec![g],
            })
            .expect("solve");
        // Find surface speed minima just outside the body.
        let r = 1.0 + 1e-3;
        let speeds: Vec<(f64, f64)> = (0..3600)
            .map(|k| {
                let t = TAU * k as f64 / 3600.0;
                (
                    t,
                    flow.velocity(DVec2::new(r * t.cos(), r * t.sin())).length(),
                )
            })
            .collect();
        let expected = (g / (4.0 * PI)).asin();
        let targets = [expected, PI - expected];
        for target in targets {
            // Local minimum nearest the expected angle, within +-20 deg.
            let best = speeds
                .iter()
                .filter(|(t, _)| angle_diff(*t, target).abs() < 20f64.to_radians())
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("samples near the expected point");
            let err_deg = angle_diff(best.0, target).to_degrees().abs();
            assert!(
                err_deg < 1.0,
                "G={g}: stagnation at {:.2} deg, expected {:.2} deg",
                best.0.to_degrees(),
                target.to_degrees()
            );
        }
    }
}

fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b + PI).rem_euclid(TAU) - PI
}

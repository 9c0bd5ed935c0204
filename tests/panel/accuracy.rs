//! The panel methods against exact potential-flow solutions: the circular cylinder (with and
//! without circulation), the ellipse at incidence (by conformal map), and the flow through the
//! walls of polygons between control points.
//!
//! `cargo test --test panel accuracy -- --nocapture` prints the accuracy table of every method.

use glam::DVec2;
use panelnav::geometry::Shape;
use panelnav::panel::{
    Body, Element, Flow, FlowConditions, Method, PanelSystem, Sink, build_bodies,
};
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

fn uniform(circulations: Vec<f64>) -> FlowConditions {
    FlowConditions {
        freestream: DVec2::X,
        sink: None,
        circulations,
        wall_motions: Vec::new(),
    }
}

/// Max velocity error (relative to U = 1) on the ring of radius `r`.
fn ring_error(method: Method, n: usize, r: f64, g: f64) -> f64 {
    let flow = cylinder(method, n).solve(&uniform(vec![g])).expect("solve");
    (0..720)
        .map(|k| {
            let t = TAU * (k as f64 + 0.5) / 720.0;
            let p = DVec2::new(r * t.cos(), r * t.sin());
            (flow.velocity(p) - exact(r, t, g)).length()
        })
        .fold(0.0, f64::max)
}

/// Net strength of the flux-mismatch sources of a linear-vortex flow (0 for other methods).
fn flux_source_total(flow: &Flow) -> f64 {
    flow.elements
        .iter()
        .map(|e| match *e {
            Element::FluxSource { q, .. } => q.abs(),
            _ => 0.0,
        })
        .sum()
}

#[test]
fn accuracy_table_and_default_method_bounds() {
    // Printed in one piece so that tests running in parallel do not interleave it.
    let mut out = String::new();
    out += "max |error| / U on rings around the unit cylinder, circulation none\n";
    out += &format!(
        "{:>6} {:>14} {:>10} {:>10} {:>10}\n",
        "N", "method", "r=1.02", "r=1.1", "r=2"
    );
    let ns = [16, 32, 64, 128, 256, 512];
    let mut table = Vec::new();
    for method in Method::ALL {
        for &n in &ns {
            let e: Vec<f64> = [1.02, 1.1, 2.0]
                .iter()
                .map(|&r| ring_error(method, n, r, 0.0))
                .collect();
            out += &format!(
                "{n:>6} {:>14} {:>10.2e} {:>10.2e} {:>10.2e}\n",
                method.name(),
                e[0],
                e[1],
                e[2]
            );
            table.push((method, n, e));
        }
    }
    print!("{out}");
    let at = |method: Method, n: usize, ring: usize| {
        table
            .iter()
            .find(|(m, k, _)| *m == method && *k == n)
            .map(|x| x.2[ring])
            .expect("row in the table")
    };
    let default = Method::default();
    assert_eq!(default, Method::LinearVortex);
    let at128 = at(default, 128, 1);
    assert!(
        at128 < 1e-3,
        "default method error at N=128, r=1.1: {at128:e}"
    );
    // Second order: the error falls at least 12x from N=64 to N=256 (16x for exactly h^2),
    // both near the wall and a little farther out.
    for (ring, r) in [(0, 1.02), (1, 1.1)] {
        let ratio = at(default, 64, ring) / at(default, 256, ring);
        assert!(
            ratio >= 12.0,
            "convergence at r={r}: error falls only {ratio:.1}x from N=64 to N=256"
        );
    }
    // The first-order methods stay first order: at least 1/N.
    for method in [Method::SourceVortex, Method::LumpedVortex] {
        let ratio = at(method, 32, 1) / at(method, 128, 1);
        assert!(
            ratio >= 3.5,
            "{}: {ratio:.1}x from 32 to 128",
            method.name()
        );
    }
}

/// The velocity's local minima just outside the surface, near each expected angle.
fn stagnation_angles(flow: &Flow, targets: [f64; 2]) -> [f64; 2] {
    let r = 1.0 + 1e-3;
    let samples = 36_000;
    let speeds: Vec<(f64, f64)> = (0..samples)
        .map(|k| {
            let t = TAU * k as f64 / samples as f64;
            (
                t,
                flow.velocity(DVec2::new(r * t.cos(), r * t.sin())).length(),
            )
        })
        .collect();
    targets.map(|target| {
        speeds
            .iter()
            .filter(|(t, _)| angle_diff(*t, target).abs() < 20f64.to_radians())
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("samples near the expected point")
            .0
    })
}

#[test]
fn prescribed_circulation_places_stagnation_points() {
    for (method, n, tolerance_deg) in [
        (Method::LinearVortex, 128, 0.5),
        (Method::SourceVortex, 256, 1.0),
    ] {
        let system = cylinder(method, n);
        for g in [1.0, 3.0, -5.0] {
            let flow = system.solve(&uniform(vec![g])).expect("solve");
            let expected = (g / (4.0 * PI)).asin();
            let targets = [expected, PI - expected];
            let found = stagnation_angles(&flow, targets);
            for (t, f) in targets.iter().zip(found) {
                let err_deg = angle_diff(f, *t).to_degrees().abs();
                println!(
                    "{} N={n} G={g}: stagnation at {:.2} deg, exact {:.2} deg",
                    method.name(),
                    f.to_degrees(),
                    t.to_degrees()
                );
                assert!(
                    err_deg < tolerance_deg,
                    "{} G={g}: stagnation at {:.2} deg, expected {:.2} deg",
                    method.name(),
                    f.to_degrees(),
                    t.to_degrees()
                );
            }
        }
    }
}

/// Complex numbers, just enough for the conformal map.
#[derive(Clone, Copy, Debug)]
struct C(f64, f64);

impl C {
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn scale(self, s: f64) -> C {
        C(self.0 * s, self.1 * s)
    }
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
    fn sqrt(self) -> C {
        let r = self.abs().sqrt();
        let t = 0.5 * self.1.atan2(self.0);
        C(r * t.cos(), r * t.sin())
    }
    fn expi(t: f64) -> C {
        C(t.cos(), t.sin())
    }
}

/// Ellipse `x^2/a^2 + y^2/b^2 = 1` (a > b) in a unit stream at incidence `alpha`, no
/// circulation: the Joukowski map `z = zeta + c^2 / zeta` (c^2 = (a^2 - b^2) / 4) takes the
/// circle `|zeta| = (a + b) / 2` to the ellipse, and the circle's flow to the ellipse's.
struct Ellipse {
    a: f64,
    b: f64,
    alpha: f64,
}

impl Ellipse {
    fn radius(&self) -> f64 {
        0.5 * (self.a + self.b)
    }
    fn c2(&self) -> f64 {
        0.25 * (self.a * self.a - self.b * self.b)
    }
    fn z(&self, zeta: C) -> C {
        zeta.add(C(self.c2(), 0.0).div(zeta))
    }
    fn velocity(&self, z: C) -> DVec2 {
        // Inverse map: the root of zeta^2 - z zeta + c^2 = 0 outside the circle.
        let s = z.mul(z).sub(C(4.0 * self.c2(), 0.0)).sqrt();
        let r1 = z.add(s).scale(0.5);
        let r2 = z.sub(s).scale(0.5);
        let zeta = if r1.abs() >= r2.abs() { r1 } else { r2 };
        let r2 = self.radius() * self.radius();
        let zeta2 = zeta.mul(zeta);
        let dw_dzeta = C::expi(-self.alpha).sub(C::expi(self.alpha).scale(r2).div(zeta2));
        let dz_dzeta = C(1.0, 0.0).sub(C(self.c2(), 0.0).div(zeta2));
        let w = dw_dzeta.div(dz_dzeta);
        // dW/dz = u - i v.
        DVec2::new(w.0, -w.1)
    }
}

/// Max velocity error on the confocal ellipse `|zeta| = ring * R` around an ellipse of `n` panels.
fn ellipse_error(method: Method, e: &Ellipse, n: usize, ring: f64) -> f64 {
    let outline: Vec<DVec2> = (0..n)
        .map(|k| {
            let t = TAU * k as f64 / n as f64;
            DVec2::new(e.a * t.cos(), e.b * t.sin())
        })
        .collect();
    let shapes = vec![("ellipse".to_string(), Shape::Polygon(outline))];
    let bodies = build_bodies(&shapes, 0.0, 10.0).expect("ellipse geometry");
    assert_eq!(bodies[0].panel_count(), n);
    let flow = PanelSystem::new(method, bodies)
        .expect("ellipse system")
        .solve(&FlowConditions {
            freestream: DVec2::new(e.alpha.cos(), e.alpha.sin()),
            sink: None,
            circulations: vec![0.0],
            wall_motions: Vec::new(),
        })
        .expect("solve");
    (0..720)
        .map(|k| {
            let t = TAU * (k as f64 + 0.5) / 720.0;
            let z = e.z(C::expi(t).scale(ring * e.radius()));
            (flow.velocity(DVec2::new(z.0, z.1)) - e.velocity(z)).length()
        })
        .fold(0.0, f64::max)
}

#[test]
fn ellipse_at_incidence_matches_the_conformal_map() {
    println!("ellipse 2:1, max |error| / U on the confocal ring |zeta| = 1.1 R");
    for alpha_deg in [10.0f64, 40.0] {
        let e = Ellipse {
            a: 1.0,
            b: 0.5,
            alpha: alpha_deg.to_radians(),
        };
        for method in Method::ALL {
            let errors: Vec<f64> = [64, 128, 256]
                .iter()
                .map(|&n| ellipse_error(method, &e, n, 1.1))
                .collect();
            println!(
                "alpha {alpha_deg:>4} deg {:>14}: N=64 {:.2e}  N=128 {:.2e}  N=256 {:.2e}",
                method.name(),
                errors[0],
                errors[1],
                errors[2]
            );
            if method == Method::LinearVortex {
                assert!(
                    errors[1] < 2e-3,
                    "ellipse at {alpha_deg} deg, N=128: {:e}",
                    errors[1]
                );
            }
        }
    }
}

/// Largest `|v.n| / U` 0.2 mm outside the middle half of every edge of `corners` (a polygon
/// panelled at 2 cm), over several stream directions with a sink and circulation.
fn wall_leakage(method: Method, corners: &[DVec2]) -> f64 {
    let shapes = vec![("box".to_string(), Shape::Polygon(corners.to_vec()))];
    let bodies = build_bodies(&shapes, 0.0, 0.02).expect("box geometry");
    let system = PanelSystem::new(method, bodies).expect("box system");
    let ccw = panelnav::geometry::to_ccw(corners.to_vec());
    let mut worst: f64 = 0.0;
    for (k, angle_deg) in [0.0f64, 30.0, 75.0, 140.0, 260.0].iter().enumerate() {
        let a = angle_deg.to_radians();
        let flow = system
            .solve(&FlowConditions {
                freestream: DVec2::new(a.cos(), a.sin()),
                sink: Some(Sink {
                    position: DVec2::new(1.5, 1.2),
                    strength: 0.5,
                }),
                circulations: vec![[0.0, 0.1, -0.2, 0.05, 0.0][k]],
                wall_motions: Vec::new(),
            })
            .expect("solve");
        for i in 0..ccw.len() {
            let (p0, p1) = (ccw[i], ccw[(i + 1) % ccw.len()]);
            let t = (p1 - p0).normalize();
            let outward = DVec2::new(t.y, -t.x);
            for s in 0..=400 {
                let p = p0.lerp(p1, 0.25 + 0.5 * s as f64 / 400.0) + outward * 2e-4;
                worst = worst.max(flow.velocity(p).dot(outward).abs());
            }
        }
    }
    worst
}

#[test]
fn flow_does_not_cross_polygon_walls_between_control_points() {
    let square = vec![
        DVec2::new(0.0, 0.0),
        DVec2::new(0.4, 0.0),
        DVec2::new(0.4, 0.4),
        DVec2::new(0.0, 0.4),
    ];
    let (s, c) = 0.5f64.sin_cos();
    let rotated: Vec<DVec2> = [(-0.3, -0.1), (0.3, -0.1), (0.3, 0.1), (-0.3, 0.1)]
        .iter()
        .map(|&(x, y)| DVec2::new(0.5 + c * x - s * y, 0.4 + s * x + c * y))
        .collect();
    println!("max |v.n| / U 0.2 mm outside the middle half of the edges, 2 cm panels");
    for method in Method::ALL {
        let sq = wall_leakage(method, &square);
        let rot = wall_leakage(method, &rotated);
        println!(
            "{:>14}: square {:.3} %, rotated rectangle {:.3} %",
            method.name(),
            100.0 * sq,
            100.0 * rot
        );
        if method == Method::LinearVortex {
            assert!(sq <= 5e-3, "square leaks {:.3} % of U", 100.0 * sq);
            assert!(
                rot <= 5e-3,
                "rotated rectangle leaks {:.3} % of U",
                100.0 * rot
            );
        }
    }
}

#[test]
fn flux_mismatch_sources_are_small() {
    // Two bodies and a sink close to one of them: the worst case for the discrete flux.
    let shapes = vec![
        (
            "a".to_string(),
            Shape::Circle {
                center: DVec2::ZERO,
                radius: 0.3,
            },
        ),
        (
            "b".to_string(),
            Shape::Polygon(vec![
                DVec2::new(0.8, -0.2),
                DVec2::new(1.3, -0.2),
                DVec2::new(1.3, 0.3),
            ]),
        ),
    ];
    let bodies: Vec<Body> = build_bodies(&shapes, 0.0, 0.02).expect("geometry");
    let flow = PanelSystem::new(Method::LinearVortex, bodies)
        .expect("system")
        .solve(&FlowConditions {
            freestream: DVec2::new(0.6, 0.8),
            sink: Some(Sink {
                position: DVec2::new(0.45, 0.0),
                strength: 1.0,
            }),
            circulations: vec![0.2, -0.1],
            wall_motions: Vec::new(),
        })
        .expect("solve");
    let q = flux_source_total(&flow);
    println!("total |q| of the flux-mismatch sources: {q:.2e} m^2/s (sink 1.0, U 1.0)");
    assert!(q < 1e-3, "flux-mismatch sources total {q:e}");
    let uniform_q = flux_source_total(
        &cylinder(Method::LinearVortex, 128)
            .solve(&uniform(vec![0.0]))
            .expect("solve"),
    );
    assert!(
        uniform_q < 1e-12,
        "cylinder in a uniform stream: {uniform_q:e}"
    );
}

fn angle_diff(a: f64, b: f64) -> f64 {
    (a - b + PI).rem_euclid(TAU) - PI
}

/// The fluid-side surface velocity (`Flow::velocity_on_panel`) is tangent to the cylinder and
/// equals the exact `-2 U sin t + G / (2 pi R)`; a wrong sign of the sheet's jump would be off
/// by `G / (2 pi R)` (0.32 U here). On the surface itself the error is first order for every
/// method: the polygon's vertices are real (if slight) corners, whose weak singularity changes
/// the speed along each panel by about `U * 2 / N`; it fades within a panel length of the wall
/// (the rings above).
#[test]
fn surface_velocity_matches_the_exact_cylinder() {
    let g = 2.0;
    for (method, tolerance) in [(Method::LinearVortex, 1e-2), (Method::SourceVortex, 1e-2)] {
        let flow = cylinder(method, 256)
            .solve(&uniform(vec![g]))
            .expect("solve");
        let mut worst: f64 = 0.0;
        for (k, (_, e)) in flow.panels().enumerate() {
            let (a, b) = match *e {
                Element::Panel { a, b, .. } | Element::LinearVortex { a, b, .. } => (a, b),
                _ => unreachable!("panels() yields panels"),
            };
            let mid = 0.5 * (a + b);
            let t = mid.y.atan2(mid.x);
            let tangent = (b - a).normalize();
            let v = flow.velocity_on_panel(k).expect("panel k");
            let exact_t = -2.0 * t.sin() + g / TAU;
            worst = worst.max((v.dot(tangent) - exact_t).abs());
            worst = worst.max(v.dot(tangent.perp()).abs());
        }
        println!(
            "{} N=256: surface velocity error {worst:.2e}",
            method.name()
        );
        assert!(worst < tolerance, "{}: {worst:e}", method.name());
    }
}

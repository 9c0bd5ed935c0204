//! Boundary-condition residuals, streamline invariants and robustness of the panel solver.

use super::common;

use glam::DVec2;
use panelnav::geometry;
use panelnav::geometry::Shape;
use panelnav::panel::streamline::{StopReason, TraceOptions, trace};
use panelnav::panel::{Body, FlowConditions, Method, PanelSystem, Planner, Sink, build_bodies};
use panelnav::rng::Rng;
use proptest::prelude::*;

fn named(polys: &[Vec<DVec2>]) -> Vec<(String, Shape)> {
    polys
        .iter()
        .enumerate()
        .map(|(k, p)| (format!("obstacle {k}"), Shape::Polygon(p.clone())))
        .collect()
}

fn conditions(bodies: &[Body], rng: &mut Rng) -> FlowConditions {
    let a = rng.range(0.0, std::f64::consts::TAU);
    FlowConditions {
        freestream: DVec2::new(a.cos(), a.sin()),
        sink: Some(Sink {
            position: DVec2::new(-1.0, 5.5),
            strength: 1.0,
        }),
        circulations: bodies.iter().map(|_| rng.range(-0.5, 0.5)).collect(),
        wall_motions: Vec::new(),
    }
}

#[test]
fn no_penetration_residual_below_1e_10_for_random_polygon_sets() {
    let mut rng = Rng::new(7);
    let mut worst: f64 = 0.0;
    for trial in 0..20 {
        let polys = common::random_polygons(&mut rng, 1 + trial % 6, 4.0);
        let bodies = build_bodies(&named(&polys), 0.0, 0.05).expect("valid random polygons");
        for method in Method::ALL {
            let system = PanelSystem::new(method, bodies.clone()).expect("solvable");
            let flow = system.solve(&conditions(&bodies, &mut rng)).expect("solve");
            let r = system.relative_residual(&flow);
            worst = worst.max(r);
            assert!(
                r < 1e-10,
                "trial {trial} {}: relative residual {r:e}",
                method.name()
            );
        }
    }
    println!("worst relative boundary-condition residual over 60 systems: {worst:.2e}");
}

/// The stream function has no seam outside the bodies: just above and just below the ray in -x
/// from each body's first vertex (where a source panel's angle branch would cut), psi agrees.
/// Without the cut correction the jump is the body's net discrete source, about 1e-3.
#[test]
fn stream_function_has_no_branch_cut_outside_bodies() {
    let mut rng = Rng::new(11);
    let mut worst: f64 = 0.0;
    for trial in 0..10 {
        let polys = common::random_polygons(&mut rng, 1 + trial % 4, 4.0);
        let bodies = build_bodies(&named(&polys), 0.0, 0.05).expect("valid random polygons");
        let method = [Method::LinearVortex, Method::SourceVortex][trial % 2];
        let system = PanelSystem::new(method, bodies.clone()).expect("solvable");
        let flow = system.solve(&conditions(&bodies, &mut rng)).expect("solve");
        for body in &flow.bodies {
            let first = body.contour[0];
            for d in [0.3, 1.0, 2.5] {
                let above = first + DVec2::new(-d, 1e-7);
                let below = first + DVec2::new(-d, -1e-7);
                if flow.bodies.iter().any(|b| {
                    geometry::contains(&b.contour, above) || geometry::contains(&b.contour, below)
                }) {
                    continue;
                }
                let jump = (flow.eval(above).1 - flow.eval(below).1).abs();
                worst = worst.max(jump);
                assert!(
                    jump < 1e-5,
                    "trial {trial} {}: psi jumps by {jump:e} at {above}",
                    method.name()
                );
            }
        }
    }
    println!("largest psi jump across the would-be cuts: {worst:.2e}");
}

#[test]
fn rhs_only_resolve_reuses_the_factorisation() {
    let mut rng = Rng::new(3);
    let polys = common::random_polygons(&mut rng, 3, 4.0);
    let bodies = build_bodies(&named(&polys), 0.0, 0.05).unwrap();
    let mut planner = Planner::new();
    let c1 = conditions(&bodies, &mut rng);
    let (f1, refactored1) = planner.plan(Method::LinearVortex, &bodies, &c1).unwrap();
    let c2 = conditions(&bodies, &mut rng);
    let (f2, refactored2) = planner.plan(Method::LinearVortex, &bodies, &c2).unwrap();
    assert!(refactored1 && !refactored2);
    assert_eq!(planner.factorizations, 1);
    // The cached solve equals a fresh one.
    let fresh = PanelSystem::new(Method::LinearVortex, bodies)
        .unwrap()
        .solve(&c2)
        .unwrap();
    assert_eq!(f2, fresh);
    assert_ne!(f1, f2);
}

#[test]
fn streamlines_never_enter_a_body() {
    let mut rng = Rng::new(11);
    let mut traced = 0;
    let mut slides = 0;
    let mut slid_lines = 0;
    let mut stops = std::collections::BTreeMap::new();
    for trial in 0..25 {
        let polys = common::random_polygons(&mut rng, 1 + trial % 8, 4.0);
        let bodies = build_bodies(&named(&polys), 0.0, 0.04).unwrap();
        // The default method's raw field: no wall layer keeps these streamlines out.
        let system = PanelSystem::new(Method::default(), bodies.clone()).unwrap();
        let flow = system
            .solve(&FlowConditions {
                freestream: DVec2::new(0.2, 1.0).normalize(),
                sink: Some(Sink {
                    position: DVec2::new(2.0, 4.6),
                    strength: 1.0,
                }),
                circulations: vec![0.0; bodies.len()],
                wall_motions: Vec::new(),
            })
            .unwrap();
        let opts = TraceOptions {
            bounds: Some((DVec2::splat(-0.5), DVec2::splat(5.0))),
            max_length: 12.0,
            ..Default::default()
        };
        for _ in 0..20 {
            let seed = loop {
                let p = DVec2::new(rng.range(0.0, 4.0), rng.range(0.0, 4.0));
                if bodies
                    .iter()
                    .all(|b| geometry::signed_distance(&b.contour, p) > 0.01)
                {
                    break p;
                }
            };
            let line = trace(&flow, seed, &opts);
            traced += 1;
            slides += line.wall_slides;
            if line.wall_slides > 0 {
                slid_lines += 1;
            }
            *stops.entry(format!("{:?}", line.stop)).or_insert(0) += 1;
            assert_ne!(
                line.stop,
                StopReason::EnteredBody,
                "trial {trial}: streamline from {seed} entered a body"
            );
            // Independent check on every segment: no point inside any body.
            for p in &line.points {
                for b in &bodies {
                    assert!(
                        !geometry::contains(&b.contour, *p),
                        "trial {trial}: point {p} of the streamline from {seed} is inside {}",
                        b.name
                    );
                }
            }
        }
    }
    assert_eq!(traced, 500);
    println!("500 streamlines, stop reasons: {stops:?}");
    println!(
        "{slid_lines} of them took {slides} steps of 0.2 mm along a wall where the raw field crossed it"
    );
    // The contact rule is a remnant for streamlines that skim a panel vertex, not a wall layer.
    assert!(
        slid_lines <= 10,
        "{slid_lines} streamlines needed the contact rule"
    );
}

#[test]
fn coincident_bodies_are_merged_not_singular() {
    let square = vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y];
    let bodies = build_bodies(&named(&[square.clone(), square]), 0.0, 0.1).unwrap();
    assert_eq!(bodies.len(), 1);
    for method in Method::ALL {
        assert!(PanelSystem::new(method, bodies.clone()).is_ok());
    }
}

#[test]
fn duplicate_vertices_are_repaired() {
    let p = vec![
        DVec2::ZERO,
        DVec2::ZERO,
        DVec2::X,
        DVec2::ONE,
        DVec2::ONE,
        DVec2::Y,
    ];
    let bodies = build_bodies(&named(&[p]), 0.0, 0.1).unwrap();
    assert_eq!(bodies[0].panel_count(), 40);
}

#[test]
fn ill_conditioned_system_is_reported() {
    // Two bodies sharing panels exactly, hand-built (bypassing the merge): the matrix is singular.
    let c = geometry::circle_polygon(DVec2::ZERO, 1.0, 32, 0.0);
    let body = Body {
        name: "a".into(),
        sources: Vec::new(),
        contour: c,
        interior: DVec2::ZERO,
    };
    for method in Method::ALL {
        let err = PanelSystem::new(method, vec![body.clone(), body.clone()]).unwrap_err();
        assert!(
            err.to_string().contains("ill-conditioned"),
            "{}: {err}",
            method.name()
        );
    }
}

fn arb_polygon() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 0..9)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Arbitrary (often degenerate) geometry: an Ok with finite strengths and field, or an Err
    /// that names the cause; never a panic or NaN.
    #[test]
    fn arbitrary_geometry_is_ok_and_finite_or_a_named_error(
        polys in prop::collection::vec(arb_polygon(), 1..4),
        inflation in 0.0f64..0.1,
        method_index in 0usize..3,
    ) {
        let shapes: Vec<(String, Shape)> = polys
            .iter()
            .enumerate()
            .map(|(k, p)| (format!("obstacle {k}"), Shape::Polygon(p.iter().map(|&(x, y)| DVec2::new(x + 3.0 * k as f64, y)).collect())))
            .collect();
        match build_bodies(&shapes, inflation, 0.08) {
            Err(e) => prop_assert!(e.to_string().contains("obstacle"), "error names no body: {e}"),
            Ok(bodies) => {
                let method = Method::ALL[method_index];
                match PanelSystem::new(method, bodies.clone()) {
                    Err(e) => prop_assert!(e.to_string().contains("ill-conditioned"), "{e}"),
                    Ok(system) => {
                        let flow = system.solve(&FlowConditions {
                            freestream: DVec2::X,
                            sink: Some(Sink { position: DVec2::new(0.0, 5.0), strength: 1.0 }),
                            circulations: vec![0.1; bodies.len()],
                            wall_motions: Vec::new(),
                        });
                        match flow {
                            Err(e) => prop_assert!(!e.to_string().is_empty()),
                            Ok(flow) => {
                                for p in [DVec2::new(-2.0, 0.3), DVec2::new(1.5, 2.0), DVec2::new(10.0, -1.0)] {
                                    let (v, psi) = flow.eval(p);
                                    prop_assert!(v.is_finite() && psi.is_finite(), "non-finite field at {p}");
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

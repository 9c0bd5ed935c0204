//! The incremental planner against fresh factorisations: drag sequences, bodies brought close
//! together, a body that grows, for every method.

use glam::DVec2;
use panelnav::geometry;
use panelnav::panel::{
    Body, Element, Flow, FlowConditions, Method, PanelSystem, Planner, Sink, SolvePath,
};
use panelnav::rng::Rng;

/// Agreement required between an incremental solve and a fresh factorisation, relative to the
/// largest strength.
const TOLERANCE: f64 = 1e-10;

fn circle(name: &str, center: DVec2, radius: f64, panels: usize) -> Body {
    Body {
        name: name.into(),
        sources: Vec::new(),
        interior: center,
        contour: geometry::circle_polygon(center, radius, panels, 0.1),
    }
}

/// A rectangle `w x h` centred at `center`, turned by `angle`, with `per_side` panels a side.
fn rectangle(name: &str, center: DVec2, w: f64, h: f64, angle: f64, per_side: usize) -> Body {
    let corners = [
        DVec2::new(-w / 2.0, -h / 2.0),
        DVec2::new(w / 2.0, -h / 2.0),
        DVec2::new(w / 2.0, h / 2.0),
        DVec2::new(-w / 2.0, h / 2.0),
    ];
    let rot = DVec2::from_angle(angle);
    let mut contour = Vec::new();
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        for s in 0..per_side {
            contour.push(center + rot.rotate(a.lerp(b, s as f64 / per_side as f64)));
        }
    }
    Body {
        name: name.into(),
        sources: Vec::new(),
        interior: center,
        contour,
    }
}

/// Five bodies, about 420 panels: enough for the incremental path.
fn scene() -> Vec<Body> {
    vec![
        circle("c0", DVec2::new(0.0, 0.0), 0.3, 80),
        circle("c1", DVec2::new(1.2, 0.3), 0.25, 90),
        rectangle("r2", DVec2::new(0.4, 1.3), 0.8, 0.2, 0.3, 20),
        circle("c3", DVec2::new(-1.0, 1.0), 0.35, 90),
        rectangle("r4", DVec2::new(-0.6, -1.0), 0.3, 0.6, -0.5, 20),
    ]
}

fn conditions(bodies: &[Body], rng: &mut Rng) -> FlowConditions {
    let a = rng.range(0.0, std::f64::consts::TAU);
    FlowConditions {
        freestream: DVec2::new(a.cos(), a.sin()),
        sink: Some(Sink {
            position: DVec2::new(2.5, 2.5),
            strength: 1.0,
        }),
        circulations: bodies.iter().map(|_| rng.range(-0.3, 0.3)).collect(),
        wall_motions: Vec::new(),
    }
}

fn strengths(flow: &Flow) -> Vec<f64> {
    flow.elements
        .iter()
        .flat_map(|e| match *e {
            Element::LinearVortex { gamma_a, .. } => vec![gamma_a],
            Element::Panel { sigma, .. } => vec![sigma],
            Element::PointVortex { gamma, .. } => vec![gamma],
            Element::PointSource { q, .. } | Element::FluxSource { q, .. } => vec![q],
        })
        .collect()
}

/// The flow of `bodies` under `cond` from a fresh dense factorisation: the reference every
/// re-plan is held to.
fn dense(method: Method, bodies: &[Body], cond: &FlowConditions) -> Flow {
    PanelSystem::new(method, bodies.to_vec())
        .unwrap()
        .solve(cond)
        .unwrap()
}

/// Largest strength difference relative to the largest strength.
fn difference(a: &Flow, b: &Flow) -> f64 {
    let (x, y) = (strengths(a), strengths(b));
    assert_eq!(x.len(), y.len());
    let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    x.iter()
        .zip(&y)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
        / scale
}

/// Check a drag step's `flow` (for `cond`) and another right-hand side solved on the dragged
/// geometry (the followers' flows) against fresh factorisations; returns the step's difference.
fn agrees_with_fresh(
    planner: &Planner,
    method: Method,
    bodies: &[Body],
    flow: &Flow,
    cond: &FlowConditions,
    rng: &mut Rng,
    step: usize,
) -> f64 {
    let fresh = |c: &FlowConditions| dense(method, bodies, c);
    let d = difference(flow, &fresh(cond));
    assert!(
        d <= TOLERANCE,
        "{}: step {step}: {d:e} from a fresh factorisation ({:?})",
        method.name(),
        planner.last
    );
    let other = conditions(bodies, rng);
    let again = planner.solve_rhs(bodies, &other).unwrap();
    assert!(difference(&again, &fresh(&other)) <= TOLERANCE);
    d
}

fn translate(body: &mut Body, delta: DVec2) {
    body.contour.iter_mut().for_each(|p| *p += delta);
    body.interior += delta;
}

fn rotate(body: &mut Body, angle: f64) {
    let (c, rot) = (body.interior, DVec2::from_angle(angle));
    body.contour
        .iter_mut()
        .for_each(|p| *p = c + rot.rotate(*p - c));
}

#[test]
fn random_drags_match_fresh_factorisations_for_every_method() {
    for method in Method::ALL {
        let mut rng = Rng::new(21);
        let mut bodies = scene();
        let mut planner = Planner::new();
        planner
            .plan(method, &bodies, &conditions(&bodies, &mut rng))
            .unwrap();
        let mut incremental = 0;
        let mut worst: f64 = 0.0;
        for step in 0..14 {
            let k = (rng.next_u64() % bodies.len() as u64) as usize;
            match step % 7 {
                // A drag brings body 1 within 2 cm of body 0.
                3 => {
                    let gap = bodies[1].interior - bodies[0].interior;
                    let to = bodies[0].interior + gap.normalize() * (0.3 + 0.25 + 0.02);
                    let delta = to - bodies[1].interior;
                    translate(&mut bodies[1], delta);
                }
                5 => rotate(&mut bodies[k], rng.range(-0.5, 0.5)),
                _ => translate(
                    &mut bodies[k],
                    DVec2::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05)),
                ),
            }
            let cond = conditions(&bodies, &mut rng);
            let (flow, replanned) = planner.plan(method, &bodies, &cond).unwrap();
            assert!(replanned);
            // A body moved twice in a row starts a drag: the Schur path is incremental too.
            if matches!(
                planner.last.path,
                SolvePath::Incremental | SolvePath::Schur | SolvePath::FarDrag
            ) {
                incremental += 1;
                assert!(
                    planner.last.relative_residual <= 1e-10,
                    "{:?}",
                    planner.last
                );
            }
            let fresh = dense(method, &bodies, &cond);
            let d = difference(&flow, &fresh);
            worst = worst.max(d);
            assert!(
                d <= TOLERANCE,
                "{}: step {step}: {d:e} from a fresh factorisation",
                method.name()
            );
            // The followers' right-hand sides on the same geometry agree too.
            let other = conditions(&bodies, &mut rng);
            let again = planner.solve_rhs(&bodies, &other).unwrap();
            let fresh_other = dense(method, &bodies, &other);
            assert!(difference(&again, &fresh_other) <= TOLERANCE);
        }
        println!(
            "{}: {incremental} of 14 re-plans incremental, worst difference {worst:.1e}",
            method.name()
        );
        assert!(
            incremental >= 10,
            "{}: only {incremental} incremental re-plans",
            method.name()
        );
    }
}

#[test]
fn a_rigid_move_reuses_every_block_and_a_grown_body_refactors_only_its_own() {
    let mut rng = Rng::new(5);
    let mut bodies = scene();
    let mut planner = Planner::new();
    let method = Method::LinearVortex;
    planner
        .plan(method, &bodies, &conditions(&bodies, &mut rng))
        .unwrap();
    // The first incremental re-plan builds the blocks of every body.
    translate(&mut bodies[2], DVec2::new(0.01, 0.0));
    planner
        .plan(method, &bodies, &conditions(&bodies, &mut rng))
        .unwrap();
    assert_eq!(planner.last.path, SolvePath::Incremental);
    assert_eq!(planner.last.blocks_factorised, bodies.len());
    // A rigid move and turn: every block is re-used; only the moved body's couplings (its rows
    // and columns outside its own block) are refilled. (The second move of the same body starts
    // a drag: the Schur path.)
    translate(&mut bodies[2], DVec2::new(0.0, 0.02));
    rotate(&mut bodies[2], 0.2);
    let cond = conditions(&bodies, &mut rng);
    let (flow, _) = planner.plan(method, &bodies, &cond).unwrap();
    assert_eq!(planner.last.path, SolvePath::Schur);
    assert_eq!(planner.last.blocks_factorised, 0);
    let size = bodies.iter().map(|b| b.contour.len() + 1).sum::<usize>();
    let moved = bodies[2].contour.len() + 1;
    assert_eq!(planner.last.entries_filled, 2 * moved * (size - moved));
    let fresh = dense(method, &bodies, &cond);
    assert!(difference(&flow, &fresh) <= TOLERANCE);
    // A sensed hull grows: more panels, a new shape. Only its block is factorised.
    bodies[3] = circle("c3", DVec2::new(-1.0, 1.0), 0.42, 110);
    let cond = conditions(&bodies, &mut rng);
    let (flow, _) = planner.plan(method, &bodies, &cond).unwrap();
    assert_eq!(planner.last.path, SolvePath::Incremental);
    assert_eq!(planner.last.blocks_factorised, 1);
    let fresh = dense(method, &bodies, &cond);
    assert!(difference(&flow, &fresh) <= TOLERANCE);
    // Right-hand sides on the unchanged geometry: iterative at first, then a factorisation
    // once it pays for itself; the answers stay those of a fresh factorisation.
    let before = planner.factorizations;
    for _ in 0..12 {
        let cond = conditions(&bodies, &mut rng);
        let (flow, replanned) = planner.plan(method, &bodies, &cond).unwrap();
        assert!(!replanned);
        let fresh = dense(method, &bodies, &cond);
        assert!(difference(&flow, &fresh) <= TOLERANCE);
    }
    assert_eq!(planner.factorizations, before + 1);
}

#[test]
fn a_body_bent_by_a_micrometre_has_its_own_rows_refilled_whole() {
    let mut rng = Rng::new(9);
    let mut bodies = scene();
    let mut planner = Planner::new();
    // Re-plan and check against a fresh factorisation; the entries the re-plan filled.
    let mut replan = |planner: &mut Planner, bodies: &[Body], method: Method| {
        let cond = conditions(bodies, &mut rng);
        let (flow, _) = planner.plan(method, bodies, &cond).unwrap();
        let fresh = dense(method, bodies, &cond);
        assert!(difference(&flow, &fresh) <= TOLERANCE, "{}", method.name());
        planner.last.entries_filled
    };
    for method in [Method::LinearVortex, Method::SourceVortex] {
        replan(&mut planner, &bodies, method);
        let size = bodies.iter().map(|b| b.contour.len() + 1).sum::<usize>();
        let own = bodies[1].contour.len() + 1;
        // Moved rigidly: the couplings alone (source-vortex has no body unknowns: other sizes).
        translate(&mut bodies[1], DVec2::new(0.004, -0.003));
        let filled = replan(&mut planner, &bodies, method);
        if method == Method::LinearVortex {
            assert_eq!(filled, 2 * own * (size - own));
        }
        // The same count of panels, one vertex a micrometre off: a new shape.
        bodies[1].contour[5].y += 1e-6;
        let filled = replan(&mut planner, &bodies, method);
        if method == Method::LinearVortex {
            assert_eq!(filled, 2 * own * size - own * own);
        }
    }
}

#[test]
fn an_overlapping_drag_that_cannot_converge_falls_back_or_refuses_cleanly() {
    // Two bodies pushed onto each other make a nearly singular system: the planner either
    // factorises and refuses with a condition number, or solves; it never returns garbage.
    let mut rng = Rng::new(9);
    let mut bodies = scene();
    let mut planner = Planner::new();
    let method = Method::LinearVortex;
    planner
        .plan(method, &bodies, &conditions(&bodies, &mut rng))
        .unwrap();
    let delta = bodies[0].interior - bodies[1].interior;
    translate(&mut bodies[1], delta);
    let cond = conditions(&bodies, &mut rng);
    match planner.plan(method, &bodies, &cond) {
        Ok((flow, _)) => {
            assert!(strengths(&flow).iter().all(|v| v.is_finite()));
            let fresh = PanelSystem::new(method, bodies.clone());
            if let Ok(system) = fresh {
                assert!(difference(&flow, &system.solve(&cond).unwrap()) <= 1e-6);
            }
        }
        Err(e) => assert!(
            e.to_string().contains("condition") || e.to_string().contains("finite"),
            "{e}"
        ),
    }
}

#[test]
fn drags_on_the_schur_path_match_fresh_factorisations_for_every_method() {
    for method in Method::ALL {
        let mut rng = Rng::new(33);
        let mut bodies = scene();
        let mut planner = Planner::new();
        planner
            .plan(method, &bodies, &conditions(&bodies, &mut rng))
            .unwrap();
        // The drag of body 1 starts: its static block is factorised before the first move.
        assert!(planner.prepare_motion(&[1]), "{}", method.name());
        let mut on_schur = 0;
        let mut worst: f64 = 0.0;
        for step in 0..16 {
            match step {
                // Close to body 0 (2 cm gap), then away again: near bodies couple exactly.
                6 => {
                    let gap = bodies[1].interior - bodies[0].interior;
                    let to = bodies[0].interior + gap.normalize() * (0.3 + 0.25 + 0.02);
                    let delta = to - bodies[1].interior;
                    translate(&mut bodies[1], delta);
                }
                9 => rotate(&mut bodies[1], 0.4),
                // A long pull: the frame is re-centred.
                11 => translate(&mut bodies[1], DVec2::new(0.3, 0.2)),
                _ => translate(
                    &mut bodies[1],
                    DVec2::new(rng.range(-0.03, 0.03), rng.range(-0.03, 0.03)),
                ),
            }
            let cond = conditions(&bodies, &mut rng);
            let (flow, replanned) = planner.plan(method, &bodies, &cond).unwrap();
            assert!(replanned);
            if matches!(planner.last.path, SolvePath::Schur | SolvePath::FarDrag) {
                on_schur += 1;
                assert!(
                    planner.last.relative_residual <= 1e-11,
                    "{:?}",
                    planner.last
                );
            }
            worst = worst.max(agrees_with_fresh(
                &planner, method, &bodies, &flow, &cond, &mut rng, step,
            ));
        }
        println!(
            "{}: {on_schur} of 16 drag steps on the Schur path, worst difference {worst:.1e}",
            method.name()
        );
        assert_eq!(on_schur, 16, "{}: {:?}", method.name(), planner.last);
        // The far drag prepared at the announcement takes the steps until body 1 comes within
        // its frame (step 6); the Schur drag's static block is factorised then.
        let far_capable = method != Method::SourceVortex;
        assert_eq!(
            planner.static_factorizations,
            if far_capable { 2 } else { 1 },
            "{}",
            method.name()
        );
    }
}

#[test]
fn a_second_move_of_the_same_body_starts_a_drag_without_an_announcement() {
    let mut rng = Rng::new(4);
    let mut bodies = scene();
    let mut planner = Planner::new();
    let method = Method::LinearVortex;
    planner
        .plan(method, &bodies, &conditions(&bodies, &mut rng))
        .unwrap();
    translate(&mut bodies[3], DVec2::new(0.02, 0.0));
    planner
        .plan(method, &bodies, &conditions(&bodies, &mut rng))
        .unwrap();
    assert_eq!(planner.last.path, SolvePath::Incremental);
    translate(&mut bodies[3], DVec2::new(0.02, 0.01));
    let cond = conditions(&bodies, &mut rng);
    let (flow, _) = planner.plan(method, &bodies, &cond).unwrap();
    assert_eq!(planner.last.path, SolvePath::Schur);
    let fresh = dense(method, &bodies, &cond);
    assert!(difference(&flow, &fresh) <= TOLERANCE);
    // Another body moves: the drag does not cover it; GMRES solves it.
    translate(&mut bodies[0], DVec2::new(0.0, 0.02));
    planner
        .plan(method, &bodies, &conditions(&bodies, &mut rng))
        .unwrap();
    assert_eq!(planner.last.path, SolvePath::Incremental);
}

/// A grove of pillars above the dense planner's size: the hierarchical path and drags on it
/// agree with fresh dense solves (the compressed path's agreement test).
/// 78 pillars of 40 panels, 0.9 m and 0.8 m apart: above the dense sizes.
fn grove() -> Vec<Body> {
    (0..78)
        .map(|k| {
            let (i, j) = ((k % 9) as f64, (k / 9) as f64);
            let c = DVec2::new(
                0.9 * i + 0.12 * (j * 1.7).sin(),
                0.8 * j + 0.1 * (i * 2.3).cos(),
            );
            circle(&format!("p{k}"), c, 0.2 + 0.03 * (k % 3) as f64, 40)
        })
        .collect()
}

#[test]
fn a_large_grove_plans_hierarchically_and_drags_on_the_compressed_factorisation() {
    let mut bodies = grove();
    let method = Method::LinearVortex;
    let size: usize = bodies.iter().map(|b| b.contour.len() + 1).sum();
    assert!(
        size > panelnav::panel::planner::INCREMENTAL_MAX_SIZE,
        "{size}"
    );
    let mut rng = Rng::new(8);
    let mut planner = Planner::new();
    let cond = conditions(&bodies, &mut rng);
    let (flow, _) = planner.plan(method, &bodies, &cond).unwrap();
    assert_eq!(planner.last.path, SolvePath::Hierarchical);
    let d = difference(&flow, &dense(method, &bodies, &cond));
    assert!(d <= 1e-9, "hierarchical plan {d:e} from the dense solve");
    // Pillar 40 is dragged: its static block is solved through the factorisation above, which
    // goes on solving this geometry; the first frame waits for the first step's stride.
    assert!(planner.prepare_motion(&[40]));
    assert_eq!(planner.drag_frames(), 0);
    let cond = conditions(&bodies, &mut rng);
    let d = difference(
        &planner.solve_rhs(&bodies, &cond).unwrap(),
        &dense(method, &bodies, &cond),
    );
    assert!(
        d <= 1e-9,
        "announced, unchanged: {d:e} from the dense solve"
    );
    for step in 0..2 {
        translate(&mut bodies[40], DVec2::new(0.03, 0.02 * step as f64));
        let cond = conditions(&bodies, &mut rng);
        let (flow, _) = planner.plan(method, &bodies, &cond).unwrap();
        assert_eq!(planner.last.path, SolvePath::Schur, "{:?}", planner.last);
        let d = difference(&flow, &dense(method, &bodies, &cond));
        assert!(d <= 1e-9, "drag step {step}: {d:e} from the dense solve");
    }
    // A steady pull of 8 cm a step toward the gap between pillars 40, 41, 49 and 50, more than
    // the first frame's room (7 cm): each new frame leaves room for two such steps and leads
    // the pillar by half of it, so a frame lasts three steps, where a frame about the pillar
    // alone would last one.
    let before = planner.drag_frames();
    let pull = DVec2::new(0.666, 0.746) * 0.08;
    for step in 0..6 {
        translate(&mut bodies[40], pull);
        let cond = conditions(&bodies, &mut rng);
        let (flow, _) = planner.plan(method, &bodies, &cond).unwrap();
        assert_eq!(planner.last.path, SolvePath::Schur, "{:?}", planner.last);
        if step % 3 == 0 || step == 5 {
            let d = difference(&flow, &dense(method, &bodies, &cond));
            assert!(d <= 1e-9, "pull step {step}: {d:e} from the dense solve");
        }
    }
    let built = planner.drag_frames() - before;
    assert!(
        (1..=2).contains(&built),
        "{built} frames for 6 steps of a steady pull"
    );
}

/// A drag announced for more bodies than a drag takes (over a third of the unknowns) while one
/// is in progress is refused, and the drag in progress still solves the current geometry.
#[test]
fn an_announcement_too_large_for_a_drag_keeps_the_drag_in_progress() {
    let method = Method::LinearVortex;
    let mut bodies = grove();
    let mut rng = Rng::new(11);
    let mut planner = Planner::new();
    planner
        .plan(method, &bodies, &conditions(&bodies, &mut rng))
        .unwrap();
    assert!(planner.prepare_motion(&[40]));
    translate(&mut bodies[40], DVec2::new(0.02, 0.01));
    let cond = conditions(&bodies, &mut rng);
    planner.plan(method, &bodies, &cond).unwrap();
    assert_eq!(planner.last.path, SolvePath::Schur);
    let many: Vec<usize> = (0..30).collect();
    assert!(!planner.prepare_motion(&many));
    let cond = conditions(&bodies, &mut rng);
    let flow = planner.solve_rhs(&bodies, &cond).unwrap();
    let fresh = dense(method, &bodies, &cond);
    let d = difference(&flow, &fresh);
    assert!(d <= 1e-9, "{d:e} from the dense solve");
}

/// A dragged pillar that reaches its neighbour: the two become one body (as inflated contours
/// that touch merge), then part again. The drag narrows to the other pillars on the same
/// hierarchical factorisation, then widens back to its first static set; no step factorises,
/// every one agrees with the dense solve.
#[test]
fn a_dragged_pillar_merging_with_another_narrows_the_drag_and_widens_it_back() {
    for method in [Method::LinearVortex, Method::SourceVortex] {
        let mut bodies = grove();
        let mut rng = Rng::new(9);
        let mut planner = Planner::new();
        planner
            .plan(method, &bodies, &conditions(&bodies, &mut rng))
            .unwrap();
        assert_eq!(planner.last.path, SolvePath::Hierarchical);
        assert!(planner.prepare_motion(&[40]));
        let mut step = |planner: &mut Planner, bodies: &[Body], what: &str| {
            let cond = conditions(bodies, &mut rng);
            let (flow, replanned) = planner.plan(method, bodies, &cond).unwrap();
            assert!(replanned);
            assert_eq!(
                planner.last.path,
                SolvePath::Schur,
                "{what}, {}: {:?}",
                method.name(),
                planner.last
            );
            let d = difference(&flow, &dense(method, bodies, &cond));
            assert!(
                d <= 1e-9,
                "{what}, {}: {d:e} from the dense solve",
                method.name()
            );
        };
        translate(&mut bodies[40], DVec2::new(0.02, 0.0));
        step(&mut planner, &bodies, "a first step");
        let (factorizations, alone) = (planner.factorizations, planner.last.entries_filled);
        // Pillars 40 and 41 as one body (77 bodies).
        let (a, b) = (bodies[40].interior, bodies[41].interior);
        let mut merged = bodies.clone();
        merged[40] = circle("p40+p41", 0.5 * (a + b), 0.5 * a.distance(b) + 0.05, 90);
        merged.remove(41);
        step(&mut planner, &merged, "merged");
        assert!(planner.last.entries_filled > alone, "{}", method.name());
        // Apart again, pillar 41 where it always was: only pillar 40 moves.
        translate(&mut bodies[40], DVec2::new(0.02, 0.0));
        step(&mut planner, &bodies, "apart");
        assert_eq!(
            planner.last.entries_filled,
            alone,
            "{}: the first static set again",
            method.name()
        );
        assert_eq!(planner.factorizations, factorizations, "{}", method.name());
    }
}

/// paper-fig4's drag at fine panels: a disc far from the polygon, announced and translated.
/// Every translation steps on the far drag (no entry refilled, no product) and agrees with a
/// fresh factorisation; a long pull rebuilds the frame, a turn falls back to the refilled
/// paths, and a new announcement starts the far drag again.
#[test]
fn a_far_body_dragged_by_translation_refills_nothing_and_matches_fresh_factorisations() {
    for method in Method::ALL {
        let mut rng = Rng::new(12);
        let mut bodies = vec![
            rectangle("polygon", DVec2::new(1.15, 1.35), 0.6, 0.4, 0.1, 60),
            circle("disc", DVec2::new(1.6, 2.3), 0.15, 150),
        ];
        let mut planner = Planner::new();
        planner
            .plan(method, &bodies, &conditions(&bodies, &mut rng))
            .unwrap();
        let far_capable = method != Method::SourceVortex;
        // Source-vortex keeps vortex columns the far drag does not update, and the disc holds
        // over a third of the unknowns: no drag is prepared; the steps solve incrementally.
        assert_eq!(
            planner.prepare_motion(&[1]),
            far_capable,
            "{}",
            method.name()
        );
        let mut worst: f64 = 0.0;
        for step in 0..16 {
            match step {
                // A long pull: out of the frame's inner disc, which is rebuilt about the disc.
                8 => translate(&mut bodies[1], DVec2::new(-0.25, -0.1)),
                12 => rotate(&mut bodies[1], 0.3),
                _ => translate(&mut bodies[1], DVec2::new(0.01, -0.0067)),
            }
            if step == 13 {
                assert_eq!(planner.prepare_motion(&[1]), far_capable);
            }
            let cond = conditions(&bodies, &mut rng);
            let (flow, replanned) = planner.plan(method, &bodies, &cond).unwrap();
            assert!(replanned);
            let far = planner.last.path == SolvePath::FarDrag;
            let turned = step == 12;
            if far_capable {
                assert_eq!(
                    far,
                    !turned,
                    "{} step {step}: {:?}",
                    method.name(),
                    planner.last
                );
            } else {
                assert!(!far, "{}", method.name());
            }
            if far {
                assert!(
                    planner.last.relative_residual <= 1e-11,
                    "{:?}",
                    planner.last
                );
                assert!(
                    planner.last.entries_filled < 40 * 1000,
                    "{:?}",
                    planner.last
                );
            }
            worst = worst.max(agrees_with_fresh(
                &planner, method, &bodies, &flow, &cond, &mut rng, step,
            ));
        }
        // After the drag the polygon moves: the kept matrix, stale in the disc's couplings
        // since the last refill, is brought up to date before the incremental solve.
        planner.end_motion();
        translate(&mut bodies[0], DVec2::new(0.0, -0.05));
        let cond = conditions(&bodies, &mut rng);
        let (flow, _) = planner.plan(method, &bodies, &cond).unwrap();
        let fresh = dense(method, &bodies, &cond);
        let d = difference(&flow, &fresh);
        assert!(
            d <= TOLERANCE,
            "{}: after the drag {d:e} ({:?})",
            method.name(),
            planner.last
        );
        println!(
            "{}: worst difference {worst:.1e} over 16 steps, after the drag {d:.1e}",
            method.name()
        );
    }
}

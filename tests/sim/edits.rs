//! Edits of a running world: a valid one re-plans at once, a refused one restores the world
//! and names the edit and the reason.

use glam::DVec2;
use panelnav::Error;
use panelnav::panel::SolvePath;
use panelnav::sim::scenario::{CircleSpec, ObstacleSpec, P2};
use panelnav::sim::{PlannerKind, ReplanReason, Simulation, presets};

fn sim() -> Simulation {
    let sc = presets::preset("paper-fig4").expect("preset");
    Simulation::new(sc, PlannerKind::Flow).expect("valid")
}

#[test]
fn a_valid_edit_replans_at_once() {
    let mut s = sim();
    let before = s.events().len();
    s.set_target(DVec2::new(1.0, 3.0)).expect("target moves");
    assert_eq!(s.scenario().target.0, DVec2::new(1.0, 3.0));
    assert_eq!(s.events().len(), before + 1);
    assert_eq!(
        s.events().last().map(|e| e.reason),
        Some(ReplanReason::WorldChanged)
    );
}

#[test]
fn a_refused_edit_restores_the_world_and_names_the_edit_and_the_reason() {
    let mut s = sim();
    let start = s.scenario().robots[0].position;
    while s.robots()[0].position.distance(start) < 0.2 && s.time_s() < 60.0 {
        s.step().expect("step");
    }
    let obstacles = s.scenario().obstacles.clone();
    let leader = s.robots()[0].position;
    assert!(leader.distance(start) >= 0.2, "the leader moved");
    // A small disc where the leader is now (clear of its start pose): refused by the edit.
    let on_leader = ObstacleSpec::from_circle(CircleSpec {
        center: P2(leader),
        radius: 0.05,
    });
    let e = s.add_obstacle(on_leader).expect_err("overlaps the leader");
    match &e {
        Error::Edit { edit, message } => {
            assert_eq!(edit, "add an obstacle");
            assert_eq!(message, "obstacle 2 would overlap robot 0");
        }
        other => panic!("not an edit refusal: {other:?}"),
    }
    assert!(!e.is_internal());
    assert_eq!(s.scenario().obstacles, obstacles);
    assert!(s.last_error().is_none());
    // Moved onto the leader's start pose, an obstacle breaks a scenario rule: named by path.
    let mut over_start = obstacles[1].clone();
    over_start.translate(s.scenario().robots[0].position - over_start.centroid());
    let e = s
        .set_obstacle(1, over_start)
        .expect_err("overlaps the start");
    assert!(
        matches!(&e, Error::Scenario { path, .. } if path == "robots[0]"),
        "{e:?}"
    );
    assert!(e.to_string().contains("obstacle 1"), "{e}");
    assert_eq!(s.scenario().obstacles, obstacles);
    let e = s.remove_obstacle(7).expect_err("no such obstacle");
    assert_eq!(e.to_string(), "remove obstacle 7: no obstacle 7");
    assert!(matches!(
        s.set_robot_position(9, leader),
        Err(Error::Edit { .. })
    ));
    assert_eq!(s.scenario().obstacles.len(), 2);
}

#[test]
fn an_edit_may_change_the_scene_only() {
    let mut s = sim();
    let before = s.scenario().clone();
    let e = s
        .edit_world(|sc, _| {
            sc.sensor.scan_every += 1;
            Ok(())
        })
        .expect_err("the sensor settings are not the scene");
    assert!(matches!(e, Error::Edit { .. }), "{e}");
    assert_eq!(s.scenario(), &before);
    // A scenario rule broken by an edit names the value by its JSON path.
    let e = s
        .edit_world(|sc, _| {
            sc.obstacles[0] = ObstacleSpec::from_circle(CircleSpec {
                center: P2(DVec2::new(0.5, 2.0)),
                radius: -0.1,
            });
            Ok(())
        })
        .expect_err("a negative radius");
    assert!(
        matches!(&e, Error::Scenario { path, .. } if path.starts_with("obstacles[0]")),
        "{e:?}"
    );
    assert_eq!(s.scenario(), &before);
}

/// A drag announced before it starts (as a pointer going down on an obstacle does) re-plans
/// each step on the far drag (cluttered's obstacle 1 lies clear of the others: nothing is
/// refilled), and every step's flow is the one a fresh simulation of the same world plans, to
/// 1e-9 relative in the velocity.
#[test]
fn an_announced_obstacle_drag_replans_on_the_far_drag_as_a_fresh_plan_would() {
    let mut sc = presets::preset("cluttered").expect("preset");
    sc.sensor.known_map = true;
    sc.flow.panel_length = 0.0075;
    let mut s = Simulation::new(sc, PlannerKind::Flow).expect("valid");
    let panels: usize = s.bodies().iter().map(|b| b.panel_count()).sum();
    assert!(panels > 800, "{panels} panels: too few for the drag path");
    // Obstacle 1, a circle with about a seventh of the unknowns.
    assert!(s.prepare_obstacle_drag(1), "the drag is prepared");
    let probes = [
        DVec2::new(0.3, 0.5),
        DVec2::new(2.0, 0.8),
        DVec2::new(1.1, 1.3),
        DVec2::new(0.5, 2.8),
    ];
    for _ in 0..4 {
        let mut moved = s.scenario().obstacles[1].clone();
        moved.translate(DVec2::new(0.01, 0.004));
        s.set_obstacle(1, moved).expect("the obstacle moves");
        assert_eq!(s.last_replan().path, SolvePath::FarDrag);
        let fresh = Simulation::new(s.scenario().clone(), PlannerKind::Flow).expect("valid");
        for p in probes {
            let (a, b) = (s.flow().velocity(p), fresh.flow().velocity(p));
            assert!(
                (a - b).length() <= 1e-9 * b.length().max(1.0),
                "at {p}: drag {a} against fresh {b}"
            );
        }
    }
    s.end_obstacle_drag();
}

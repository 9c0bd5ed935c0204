//! Per-obstacle circulation: an obstacle's own value changes the flow the robots ride, round
//! trips through the scenario, is refused out of range, and follows a sensed contour to the
//! obstacle it stands for.

use glam::DVec2;
use panelnav::sim::scenario::MAX_OBSTACLE_CIRCULATION;
use panelnav::sim::{PlannerKind, Simulation, presets};

fn known_map_sim() -> Simulation {
    let mut sc = presets::preset("paper-fig4").expect("preset");
    sc.sensor.known_map = true;
    Simulation::new(sc, PlannerKind::Flow).expect("sim")
}

#[test]
fn an_own_circulation_changes_the_flow_the_robots_ride_and_round_trips() {
    let mut sim = known_map_sim();
    sim.step().expect("step");
    let before = sim.circulation_readout(0).expect("obstacle 0");
    assert_eq!(before.own, None);
    assert_eq!(before.bodies.len(), 1);
    let auto = before.auto.expect("seen");
    // The flow was solved where the leader was at the last scan: auto moves a little since.
    let near = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-3 * b.abs());
    assert!(
        near(before.used, auto),
        "flow.circulation is auto: {before:?}"
    );
    // The opposite of the auto value: the flow goes round the other side.
    let g = -auto.signum() * 0.5;
    let p = DVec2::new(1.15, 1.0);
    let v_before = sim.flow().velocity(p);
    sim.set_obstacle_circulation(0, Some(g)).expect("set");
    let after = sim.circulation_readout(0).expect("obstacle 0");
    assert_eq!(after.own, Some(g));
    assert_eq!(after.used, Some(g));
    assert_eq!(
        after.auto,
        Some(auto),
        "auto does not depend on the override"
    );
    assert_ne!(after.used_side, before.used_side);
    assert!((sim.flow().velocity(p) - v_before).length() > 1e-3);
    // It is part of the scenario: JSON keeps it.
    let json = sim.scenario().to_json();
    let back = panelnav::Scenario::from_json(&json).expect("parses");
    assert_eq!(back.obstacles[0].circulation, Some(g));
    assert_eq!(back.obstacles[1].circulation, None);
    // Cleared, the policy's value is back.
    sim.set_obstacle_circulation(0, None).expect("clear");
    assert!(near(sim.circulation_readout(0).expect("0").used, auto));
}

#[test]
fn out_of_range_values_are_refused_and_change_nothing() {
    let mut sim = known_map_sim();
    sim.step().expect("step");
    let used = sim.flow().circulations.clone();
    let e = sim
        .set_obstacle_circulation(1, Some(MAX_OBSTACLE_CIRCULATION * 2.0))
        .unwrap_err();
    assert!(e.to_string().contains("obstacles[1].circulation"), "{e}");
    assert!(sim.set_obstacle_circulation(1, Some(f64::NAN)).is_err());
    assert!(sim.set_obstacle_circulation(9, Some(0.1)).is_err());
    assert_eq!(sim.flow().circulations, used);
    assert_eq!(sim.scenario().obstacles[1].circulation, None);
}

#[test]
fn sensed_contours_take_the_circulation_of_the_obstacle_they_stand_for() {
    let mut sc = presets::preset("paper-fig4").expect("preset");
    sc.obstacles[1].circulation = Some(0.4);
    let mut sim = Simulation::new(sc, PlannerKind::Flow).expect("sim");
    for _ in 0..400 {
        sim.step().expect("step");
        if sim
            .circulation_readout(1)
            .is_some_and(|r| !r.bodies.is_empty())
        {
            break;
        }
    }
    let r = sim.circulation_readout(1).expect("obstacle 1");
    assert!(!r.bodies.is_empty(), "the laser saw obstacle 1");
    assert!(sim.bodies()[r.bodies[0]].name.starts_with("sensed contour"));
    assert_eq!(r.used, Some(0.4));
}

//! The simulator against the paper's experiments and the invariants it must keep.

use panelnav::sim::random::random_scenario;
use panelnav::sim::scenario::Scenario;
use panelnav::sim::{PlannerKind, Simulation, presets};

fn run(sc: Scenario, planner: PlannerKind) -> (panelnav::sim::metrics::Summary, Simulation) {
    let mut sim = Simulation::new(sc, planner).expect("valid scenario");
    sim.set_record(true);
    let summary = sim.run().expect("run");
    (summary, sim)
}

#[test]
fn paper_fig4_reaches_without_collision_and_holds_the_triangle() {
    let (s, _) = run(presets::preset("paper-fig4").unwrap(), PlannerKind::Flow);
    println!("{s:?}");
    assert!(s.reached(), "{s:?}");
    assert_eq!(s.collisions, 0);
    assert!(
        s.formation_rms_error_m < 0.02,
        "formation RMS error {} m",
        s.formation_rms_error_m
    );
}

#[test]
fn paper_fig3_finds_the_hidden_obstacle_and_replans() {
    let (s, sim) = run(presets::preset("paper-fig3").unwrap(), PlannerKind::Flow);
    assert!(s.reached() && s.collisions == 0, "{s:?}");
    assert!(
        s.replans_new_obstacle >= 2,
        "only {} re-plans on new obstacles",
        s.replans_new_obstacle
    );
    // The second obstacle (the circle) is first seen after the leader has passed the box.
    let second = sim
        .events()
        .iter()
        .filter(|e| e.reason == panelnav::sim::ReplanReason::NewObstacle)
        .map(|e| e.time_s)
        .next();
    assert!(
        second.is_some_and(|t| t > 5.0),
        "new-obstacle re-plan times: {:?}",
        sim.events()
    );
}

#[test]
fn formation_alone_converges_to_the_requested_sides() {
    let mut sc = presets::preset("paper-fig4").unwrap();
    sc.obstacles.clear();
    // Start off the desired triangle.
    sc.robots[1].position.x -= 0.08;
    sc.robots[2].position.y += 0.05;
    sc.sim.max_time = 40.0;
    let mut sim = Simulation::new(sc.clone(), PlannerKind::Flow).unwrap();
    sim.set_record(true);
    let _ = sim.run().unwrap();
    // Sides after 30 s, before the sink at the target squeezes the formation.
    let rec = sim
        .log()
        .iter()
        .find(|r| r.time_s >= 30.0)
        .expect("ran 30 s");
    for (d, (_, _, want)) in rec.distances_m.iter().zip(&sc.formation.distances) {
        assert!(
            (d - want).abs() < 0.005,
            "side {d:.4} m, want {want} m (all: {:?})",
            rec.distances_m
        );
    }
}

#[test]
fn u_trap_flow_escapes_where_the_potential_field_gets_stuck() {
    let (flow, _) = run(presets::preset("u-trap").unwrap(), PlannerKind::Flow);
    assert!(flow.reached() && flow.collisions == 0, "flow: {flow:?}");
    let (apf, _) = run(presets::preset("u-trap").unwrap(), PlannerKind::Apf);
    assert!(
        !apf.reached() && apf.stalled(),
        "APF baseline was expected to stall: {apf:?}"
    );
}

#[test]
fn fifty_random_scenarios_succeed_without_collisions() {
    let mut reached = 0;
    for seed in 0..50 {
        let (s, _) = run(random_scenario(seed), PlannerKind::Flow);
        assert_eq!(s.collisions, 0, "seed {seed}: {s:?}");
        if s.reached() {
            reached += 1;
        } else {
            println!("seed {seed} not reached: {}", s.end_reason());
        }
    }
    println!("flow planner reached {reached}/50");
    assert!(reached >= 48, "flow planner reached only {reached}/50");
}

#[test]
fn same_scenario_and_seed_give_identical_summaries() {
    let mut sc = presets::preset("paper-fig4").unwrap();
    sc.sensor.noise_std = 0.005;
    sc.sim.seed = 42;
    let (a, _) = run(sc.clone(), PlannerKind::Flow);
    let (b, _) = run(sc.clone(), PlannerKind::Flow);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    sc.sim.seed = 43;
    let (c, _) = run(sc, PlannerKind::Flow);
    assert_ne!(a.path_length_m, c.path_length_m, "noise seed has no effect");
}

#[test]
fn bad_input_is_a_clear_error() {
    let e = Scenario::from_json("{not json").unwrap_err().to_string();
    assert!(e.contains("scenario"), "{e}");
    let mut sc = presets::preset("paper-fig4").unwrap();
    sc.robots[0].position = glam::DVec2::new(1.15, 1.35);
    let e = Simulation::new(sc, PlannerKind::Flow)
        .err()
        .expect("robot inside an obstacle")
        .to_string();
    assert!(e.contains("robots[0]") && e.contains("obstacle 0"), "{e}");
}

#[test]
fn unreachable_target_ends_cleanly_not_reached() {
    // A closed ring of obstacles around the target: the leader cannot get in.
    let mut sc = presets::preset("paper-fig4").unwrap();
    sc.target = panelnav::sim::scenario::P2(glam::DVec2::new(1.2, 2.7));
    sc.obstacles = (0..16)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 16.0;
            panelnav::sim::scenario::ObstacleSpec::from_circle(
                panelnav::sim::scenario::CircleSpec {
                    center: panelnav::sim::scenario::P2(glam::DVec2::new(
                        1.2 + 0.45 * a.cos(),
                        2.7 + 0.45 * a.sin(),
                    )),
                    radius: 0.09,
                },
            )
        })
        .collect();
    sc.sim.max_time = 120.0;
    let (s, _) = run(sc, PlannerKind::Flow);
    assert!(!s.reached(), "{s:?}");
    assert_eq!(s.collisions, 0, "{s:?}");
}

/// The sensed layer shows laser hits: every remembered point lies on a true obstacle's boundary
/// (paper-fig4 has no range noise) and every sensed hull vertex is one of those points.
#[test]
fn sensed_points_lie_on_obstacle_boundaries() {
    let mut sim =
        Simulation::new(presets::preset("paper-fig4").unwrap(), PlannerKind::Flow).unwrap();
    while sim.time_s() < 30.0 {
        sim.step().unwrap();
    }
    let points = sim.perceived_points().to_vec();
    assert!(points.len() > 20, "only {} points sensed", points.len());
    let outlines: Vec<Vec<glam::DVec2>> = sim
        .scenario()
        .obstacles
        .iter()
        .map(|o| o.shape().outline(720))
        .collect();
    for p in &points {
        let d = outlines
            .iter()
            .map(|o| panelnav::geometry::signed_distance(o, *p).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            d < 2e-3,
            "sensed point {p} is {d} m from every obstacle boundary"
        );
    }
    let hulls = sim.sensed_hulls();
    assert!(!hulls.is_empty());
    for v in hulls.iter().flatten() {
        assert!(points.contains(v), "hull vertex {v} is not a sensed point");
    }
}

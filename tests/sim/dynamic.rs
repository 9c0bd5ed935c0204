//! The dynamic world: obstacles that move, seen by the laser or known, and robots that keep
//! clear of them on the moving-body flow.

use glam::DVec2;
use panelnav::sim::metrics::Summary;
use panelnav::sim::scenario::{MotionSpec, P2, Scenario};
use panelnav::sim::{PlannerKind, Simulation, presets};

fn run(sc: Scenario) -> Summary {
    Simulation::new(sc, PlannerKind::Flow)
        .expect("valid scenario")
        .run()
        .expect("run")
}

fn assert_clean_arrival(s: &Summary) {
    assert!(s.reached(), "{s:?}");
    assert_eq!(s.collisions, 0, "{s:?}");
    assert_eq!(s.robot_collisions, 0, "{s:?}");
    assert!(s.min_clearance_m > 0.0, "{s:?}");
}

#[test]
fn crossing_is_reached_without_contact_sensed_and_known() {
    let sc = presets::preset("crossing").expect("preset");
    assert_clean_arrival(&run(sc.clone()));
    let mut known = sc;
    known.sensor.known_map = true;
    assert_clean_arrival(&run(known));
}

#[test]
fn moving_gate_is_reached_without_contact() {
    assert_clean_arrival(&run(presets::preset("moving-gate").expect("preset")));
}

/// The disc of `swarm-7` sweeps through the formation's place at the target for good: the
/// followers step aside as it passes and the whole wedge still forms, untouched.
#[test]
fn swarm_7_is_reached_without_contact() {
    assert_clean_arrival(&run(presets::preset("swarm-7").expect("preset")));
}

#[test]
fn motion_keeps_the_summary_a_pure_function_of_the_scenario() {
    let sc = presets::preset("crossing").expect("preset");
    let a = serde_json::to_string(&run(sc.clone())).expect("json");
    let b = serde_json::to_string(&run(sc)).expect("json");
    assert_eq!(a, b);
}

#[test]
fn a_bouncing_obstacle_stays_in_the_arena_and_a_still_one_stays_put() {
    let mut sc = presets::preset("paper-fig4").expect("preset");
    sc.sensor.known_map = true;
    sc.sim.max_time = 60.0;
    sc.obstacles[1].motion = Some(MotionSpec {
        velocity: Some(P2(DVec2::new(0.3, 0.2))),
        ..MotionSpec::default()
    });
    let still = sc.obstacles[0].clone();
    let mut sim = Simulation::new(sc, PlannerKind::Flow).expect("valid");
    let (lo, hi) = sim.scenario().arena.corners();
    let mut moved = 0.0f64;
    let start = sim.scenario().obstacles[1].centroid();
    for _ in 0..1200 {
        sim.step().expect("step");
        let o = &sim.scenario().obstacles[1];
        for p in o.shape().outline(32) {
            assert!(
                p.cmpge(lo - 1e-9).all() && p.cmple(hi + 1e-9).all(),
                "{p} left the arena"
            );
        }
        moved = moved.max(o.centroid().distance(start));
    }
    assert!(moved > 0.5, "the obstacle moved only {moved} m");
    assert_eq!(sim.scenario().obstacles[0], still);
}

#[test]
fn the_flow_meets_the_moving_wall_condition_in_the_simulation() {
    let mut sc = presets::preset("crossing").expect("preset");
    sc.sensor.known_map = true;
    let mut sim = Simulation::new(sc, PlannerKind::Flow).expect("valid");
    for _ in 0..200 {
        sim.step().expect("step");
    }
    let flow = sim.flow();
    assert_eq!(flow.wall_motions.len(), flow.bodies.len());
    let wall = flow.wall_motions[0];
    // In the flow's units: the true 0.0175 m/s divided by the speed gain.
    let gain = sim.scenario().control.speed_gain;
    assert!(
        (wall.velocity_mps.length() * gain - 0.0175).abs() < 1e-9,
        "{wall:?}"
    );
    let residual = panelnav::panel::solver::relative_residual(sim.scenario().flow.method, flow);
    assert!(residual < 1e-8, "boundary-condition residual {residual:e}");
}

#[test]
fn a_dragged_moving_obstacle_keeps_moving_from_where_it_was_put() {
    let sc = presets::preset("crossing").expect("preset");
    let mut sim = Simulation::new(sc, PlannerKind::Flow).expect("valid");
    for _ in 0..20 {
        sim.step().expect("step");
    }
    let mut dragged = sim.scenario().obstacles[0].clone();
    dragged.translate(DVec2::new(0.0, 0.3));
    sim.set_obstacle(0, dragged).expect("drag");
    let after_drag = sim.scenario().obstacles[0].centroid();
    for _ in 0..20 {
        sim.step().expect("step");
    }
    let later = sim.scenario().obstacles[0].centroid();
    assert!(later.x > after_drag.x + 0.01, "{after_drag} -> {later}");
    assert!(
        (later.y - after_drag.y).abs() < 1e-9,
        "{after_drag} -> {later}"
    );
}

/// The test: 50 random dynamic scenes (1-7 robots, moving obstacles at up to half the
/// leader's speed cap): every leader home, at least the benchmark target of 95 % of
/// the formations home (the issue asks 90 % here; all 50 are now), no contact of either kind.
/// `panelnav bench nav --dynamic` prints the figures, and `--seed 50 --count 250` those of
/// scenes this test does not see.
#[test]
fn random_dynamic_scenes_leaders_arrive_and_robots_never_touch() {
    use panelnav::sim::random::random_dynamic_scenario;
    let count = 50;
    let summaries: Vec<Summary> = (0..count)
        .map(|seed| run(random_dynamic_scenario(seed)))
        .collect();
    let leaders = summaries.iter().filter(|s| s.leader_reached).count();
    let whole = summaries.iter().filter(|s| s.reached()).count();
    let contacts: u32 = summaries.iter().map(|s| s.collisions).sum();
    let robot_contacts: u32 = summaries.iter().map(|s| s.robot_collisions).sum();
    println!(
        "{count} dynamic scenes: leaders {leaders}, whole {whole}, obstacle contacts {contacts}, robot contacts {robot_contacts}"
    );
    assert_eq!(leaders, count as usize);
    assert!(
        whole as f64 >= 0.95 * count as f64,
        "only {whole} of {count} formations home"
    );
    assert_eq!(robot_contacts, 0);
    assert_eq!(contacts, 0, "{contacts} obstacle contacts");
}

/// A contour that closes over a follower (a moving or freshly grown body) must not turn it
/// round: just inside, the follower keeps the flow's way along the wall and leans out; deep
/// inside it is pushed straight out.
#[test]
fn just_inside_a_contour_the_flow_slips_along_the_wall_and_leans_out() {
    use panelnav::geometry::Shape;
    use panelnav::panel::{FlowConditions, Method, PanelSystem, build_bodies};
    use panelnav::sim::{SLIP_DEPTH_M, flow_or_escape, flow_or_slip};
    let shapes = vec![(
        "c".to_string(),
        Shape::Circle {
            center: DVec2::ZERO,
            radius: 0.3,
        },
    )];
    let bodies = build_bodies(&shapes, 0.0, 0.02).expect("bodies");
    let flow = PanelSystem::new(Method::LinearVortex, bodies)
        .expect("system")
        .solve(&FlowConditions {
            freestream: DVec2::X,
            sink: None,
            circulations: vec![0.0],
            wall_motions: Vec::new(),
        })
        .expect("solve");
    // On top of the cylinder the stream runs along +x at about 2U.
    let inside = DVec2::new(0.0, 0.3 - 0.01);
    let slip = flow_or_slip(&flow, inside);
    assert!(slip.x > 1.5, "keeps the way along the wall: {slip}");
    assert!(slip.y > 0.5, "and leans out: {slip}");
    // The plain escape only pushes out, which turns a robot riding the wall round.
    let escape = flow_or_escape(&flow, inside);
    assert!(escape.x.abs() < 0.2 && escape.y > 0.9, "{escape}");
    // Deep inside both push straight out.
    let deep = DVec2::new(0.0, 0.3 - 2.0 * SLIP_DEPTH_M);
    assert_eq!(flow_or_slip(&flow, deep), flow_or_escape(&flow, deep));
    // Outside both are the flow itself.
    let outside = DVec2::new(0.0, 0.35);
    assert_eq!(flow_or_slip(&flow, outside), flow.velocity(outside));
}

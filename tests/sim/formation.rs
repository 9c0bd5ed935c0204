//! The whole formation arrives: the slot-flow follower law against the paper's eq. (20), the
//! line-up through gaps narrower than the formation, and the summary's arrival fields.

use panelnav::sim::followers::{ARRIVAL_TOLERANCE_M, Goal};
use panelnav::sim::metrics::Summary;
use panelnav::sim::random::random_hard_scenario;
use panelnav::sim::scenario::{FollowerLaw, Scenario};
use panelnav::sim::{GUARD_MIN_CLEARANCE_M, PlannerKind, Simulation, Status, presets};

fn with_law(mut sc: Scenario, law: FollowerLaw) -> Scenario {
    sc.control.follower_law = law;
    sc
}

fn run(sc: Scenario) -> (Summary, Simulation) {
    let mut sim = Simulation::new(sc, PlannerKind::Flow).expect("valid scenario");
    let summary = sim.run().expect("run");
    (summary, sim)
}

/// A wall whose tip lies between the followers and the leader's way at the start: eq. (20)
/// pulls the followers onto the wall, and only the proximity guard keeps them off it (they
/// scrape along it at the guard's least clearance until they slip past its tip); their own
/// flows take them round it with room to spare.
#[test]
fn thin_wall_presses_the_paper_law_onto_the_wall_and_not_the_slot_flow() {
    let sc = presets::preset("thin-wall").expect("preset");
    let (paper, _) = run(with_law(sc.clone(), FollowerLaw::Paper));
    println!("paper law: {paper:?}");
    assert!(paper.leader_reached, "{paper:?}");
    assert_eq!(paper.collisions, 0, "the guard holds: {paper:?}");
    assert!(
        paper.min_clearance_m < GUARD_MIN_CLEARANCE_M + 1e-3,
        "the paper law's follower should be pressed onto the wall: {paper:?}"
    );

    let (slot, sim) = run(with_law(sc, FollowerLaw::SlotFlow));
    println!("slot flow: {slot:?}");
    assert!(slot.reached() && slot.leader_reached, "{slot:?}");
    assert_eq!(slot.robots_reached, 3);
    assert_eq!(slot.collisions, 0);
    // The flow keeps the followers off the wall; the guard never has to.
    assert!(
        slot.min_clearance_m > 2.0 * GUARD_MIN_CLEARANCE_M,
        "{slot:?}"
    );
    // Arrival means every follower at its goal point at the end.
    for (i, goal) in sim.goals().iter().enumerate().skip(1) {
        let goal = goal.expect("followers have goals");
        let gap = goal.point().distance(sim.robots()[i].position);
        assert!(
            gap <= ARRIVAL_TOLERANCE_M,
            "follower {i} is {gap} m from its goal"
        );
    }
}

/// A five-robot wedge (0.73 m wide) and a 0.5 m gap: the followers line up behind the leader,
/// pass, and form the wedge again.
#[test]
fn five_robot_wedge_lines_up_through_a_narrow_gap_and_reforms() {
    let sc = presets::preset("narrow-gap").expect("preset");
    assert_eq!(sc.robots.len(), 5);
    let mut sim = Simulation::new(sc, PlannerKind::Flow).expect("valid scenario");
    let mut lined_up = vec![false; 5];
    while sim.step().expect("step") == Status::Running {
        for (i, g) in sim.goals().iter().enumerate() {
            if matches!(g, Some(Goal::InLine(_))) {
                lined_up[i] = true;
            }
        }
    }
    let s = sim.summary();
    println!("{s:?}; lined up: {lined_up:?}");
    assert!(s.reached(), "{s:?}");
    assert_eq!(s.robots_reached, 5);
    assert_eq!(s.collisions, 0);
    assert!(
        lined_up.iter().filter(|&&l| l).count() >= 2,
        "the wedge should have lined up for the gap: {lined_up:?}"
    );
    // It re-formed: every follower is back in its formation slot.
    assert!(
        sim.goals()
            .iter()
            .skip(1)
            .all(|g| matches!(g, Some(Goal::Slot(_)))),
        "{:?}",
        sim.goals()
    );
}

/// Hard random scenes (concave traps facing the start, thin walls, wall spurs; three and five
/// robots): the whole formation arrives in at least 96 % of them, without a collision.
#[test]
fn fifty_hard_random_scenes_arrive_whole_without_collisions() {
    let mut whole = 0;
    let mut worst_clearance = f64::INFINITY;
    for seed in 0..50 {
        let (s, _) = run(random_hard_scenario(seed));
        assert_eq!(s.collisions, 0, "seed {seed}: {s:?}");
        assert!(s.leader_reached, "seed {seed}: {s:?}");
        worst_clearance = worst_clearance.min(s.min_clearance_m);
        if s.reached() {
            whole += 1;
        } else {
            println!("seed {seed}: {}", s.end_reason());
        }
    }
    println!("whole formation arrived in {whole}/50; smallest clearance {worst_clearance:.3} m");
    assert!(whole >= 48, "whole formation arrived in only {whole}/50");
}

#[test]
fn reached_means_the_whole_formation() {
    let (s, sim) = run(presets::preset("paper-fig4").expect("preset"));
    assert!(s.reached() && s.leader_reached, "{s:?}");
    assert_eq!(s.robots_reached, 3);
    assert!(s.max_follower_gap_m < 0.2, "{s:?}");
    // The leader arrived first and waited for the followers.
    let arrived = sim.leader_arrived_s().expect("leader arrived");
    assert!(arrived <= s.time_s + 1e-9);
    // A leader alone counts as the whole formation.
    let (alone, _) = run(presets::preset("paper-fig3").expect("preset"));
    assert!(alone.reached() && alone.leader_reached && alone.robots_reached == 1);
    assert_eq!(alone.max_follower_gap_m, 0.0);
}

/// paper-fig4 bends the formation's way round two obstacles at the followers' paper heading
/// gain (K_i = 0.225 1/s), which alone trails a bend by its rate over K_i: the sides stretched
/// and shrank to a formation RMS of 20.0 mm. With the intent heading's rate fed forward the
/// slot-flow followers hold them to 12.0 mm, and with the formation pull doubled in a still
/// world to 6.6 mm (the bound, the 10 mm, leaves room for small changes elsewhere, not
/// for either to go); the eq. (20) followers keep the paper's law.
#[test]
fn paper_fig4_followers_hold_the_sides_through_the_bends() {
    let sc = presets::preset("paper-fig4").expect("preset");
    let (slot, _) = run(sc.clone());
    assert!(slot.reached() && slot.collisions == 0, "{slot:?}");
    assert!(slot.formation_rms_error_m < 0.010, "{slot:?}");
    let (paper, _) = run(with_law(sc, FollowerLaw::Paper));
    assert!(
        paper.formation_rms_error_m > 0.015,
        "the paper's law lags as before: {paper:?}"
    );
}

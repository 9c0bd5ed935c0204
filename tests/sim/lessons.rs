//! The teaching scenes: the cylinder preset of the accuracy lesson is a sensible robot run, and
//! its lesson's errors fall with the panel count for every method.

use panelnav::panel::accuracy::CURVE_PANELS;
use panelnav::sim::cylinder_case::{cylinder_case, scene_panels};
use panelnav::sim::{PlannerKind, Simulation, presets};

#[test]
fn the_cylinder_preset_is_reached_without_collisions() {
    let sc = presets::preset("cylinder").expect("preset");
    let s = Simulation::new(sc, PlannerKind::Flow)
        .expect("valid")
        .run()
        .expect("run");
    assert!(s.reached() && !s.stalled(), "{s:?}");
    assert_eq!((s.collisions, s.robot_collisions), (0, 0), "{s:?}");
    assert!(s.min_clearance_m > 0.05, "{s:?}");
}

#[test]
fn the_cylinder_lesson_converges_for_every_method() {
    let sc = presets::preset("cylinder").expect("preset");
    let case = cylinder_case(&sc).expect("case");
    let curve = case.curve(&CURVE_PANELS).expect("curve");
    assert_eq!(curve.methods.len(), 3);
    for m in &curve.methods {
        assert_eq!(m.n, CURVE_PANELS);
        for w in m.max_error.windows(2) {
            assert!(w[1] < w[0], "{}: {:?}", m.name, m.max_error);
        }
    }
    // At the scene's own panel count the default is within 0.2 % of U.
    let n = scene_panels(&sc).expect("panels");
    let e = case
        .max_error(sc.flow.method, n)
        .expect("error at the scene's count");
    assert!(e < 2e-3, "N = {n}: {e:e}");
}

//! The library's front door: a scenario loaded by name or path, a run with options, the
//! summary's status and its JSON, which keeps the keys (and their order) `panelnav sim --json`
//! has always printed.

use panelnav::sim::{Stage, presets};
use panelnav::{Error, Options, PlannerKind, Scenario, Simulation, Status, Summary};

fn wall_ms() -> f64 {
    use std::sync::OnceLock;
    static START: OnceLock<std::time::Instant> = OnceLock::new();
    START
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_secs_f64()
        * 1e3
}

#[test]
fn a_scenario_loads_by_preset_name_or_by_path_and_says_why_not() {
    let by_name = Scenario::load("u-trap").expect("preset");
    assert_eq!(by_name, presets::preset("u-trap").expect("preset"));
    let path =
        std::env::temp_dir().join(format!("panelnav-front-door-{}.json", std::process::id()));
    std::fs::write(&path, by_name.to_json()).expect("write");
    assert_eq!(Scenario::load(&path).expect("file"), by_name);
    std::fs::write(
        &path,
        r#"{"target": [1, 3], "robots": [[1, 0.3, 0]], "obstacles": [{"polygon": [[0, 0], [1]]}]}"#,
    )
    .expect("write");
    match Scenario::load(&path) {
        Err(Error::Scenario { path, .. }) => assert_eq!(path, "obstacles[0].polygon[1]"),
        other => panic!("{other:?}"),
    }
    std::fs::remove_file(&path).ok();
    let e = Scenario::load("no-such-scene").expect_err("neither");
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(
        e.to_string().contains("neither a preset") && e.to_string().contains("u-trap"),
        "{e}"
    );
    assert!(!e.is_internal());
}

#[test]
fn the_summary_has_a_status_and_the_json_keys_of_old() {
    let sc = Scenario::load("corridor").expect("preset");
    let summary: Summary = Simulation::new(sc, Options::default())
        .expect("valid")
        .run()
        .expect("run");
    assert_eq!(summary.status, Status::Reached);
    assert!(summary.reached() && !summary.stalled());
    assert_eq!(summary.planner, PlannerKind::Flow);
    let text = serde_json::to_string(&summary).expect("json");
    assert_in_order(
        &text,
        &[
            "scenario",
            "planner",
            "seed",
            "reached",
            "leader_reached",
            "robots_reached",
            "max_follower_gap_m",
            "stalled",
            "end_reason",
            "time_s",
            "steps",
            "collisions",
            "min_clearance_m",
            "robot_collisions",
            "min_robot_separation_m",
            "collisions_at_fault",
            "passive_collisions",
            "formation_rms_error_m",
            "replans",
            "replans_new_obstacle",
            "rhs_solves",
            "path_length_m",
            "max_panels",
            "formation_rms_in_slots_m",
        ],
    );
    let json = serde_json::to_value(&summary).expect("json");
    assert_eq!(json["planner"], "flow");
    assert_eq!(json["reached"], true);
    assert_eq!(json["stalled"], false);
    assert_eq!(json["end_reason"], Status::Reached.end_reason());
    let apf = Simulation::new(Scenario::load("u-trap").expect("preset"), PlannerKind::Apf)
        .expect("valid")
        .run()
        .expect("run");
    assert_eq!(apf.status, Status::Stalled);
    let json = serde_json::to_value(&apf).expect("json");
    assert_eq!(
        (json["reached"].clone(), json["stalled"].clone()),
        (false.into(), true.into())
    );
    assert_eq!(json["planner"], "apf");
}

#[test]
fn a_clock_in_the_options_times_every_stage_and_changes_nothing_else() {
    let sc = Scenario::load("crossing").expect("preset");
    let mut untimed = Simulation::new(sc.clone(), Options::default()).expect("valid");
    let mut timed = Simulation::new(sc, Options::default().with_clock(wall_ms).with_record(true))
        .expect("valid");
    for _ in 0..200 {
        untimed.step().expect("step");
        timed.step().expect("step");
    }
    assert_eq!(untimed.summary(), timed.summary());
    assert_eq!(untimed.robots(), timed.robots());
    assert_eq!(timed.log().len(), 200);
    assert!(untimed.log().is_empty());
    let times = timed.stage_times();
    assert_eq!(times.steps(), 200);
    assert!(Stage::ALL.iter().all(|&s| times.total_ms(s) >= 0.0));
    assert!(times.total_ms(Stage::Intents) > 0.0 && times.total_ms(Stage::Replan) > 0.0);
    assert!(
        Stage::ALL
            .iter()
            .all(|&s| untimed.stage_times().total_ms(s) == 0.0)
    );
    assert_in_order(
        &serde_json::to_string(times).expect("json"),
        &Stage::ALL.map(Stage::name),
    );
}

/// `text` is a JSON object with exactly the keys `keys`, in that order.
fn assert_in_order(text: &str, keys: &[&str]) {
    let object: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(text).expect("an object");
    assert_eq!(object.len(), keys.len(), "{text}");
    let mut at = 0;
    for key in keys {
        let quoted = format!("\"{key}\":");
        let found = text[at..]
            .find(&quoted)
            .unwrap_or_else(|| panic!("{key} missing or out of order in {text}"));
        at += found + quoted.len();
    }
}

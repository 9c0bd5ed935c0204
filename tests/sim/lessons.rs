//! The teaching scenes and the page's lessons (`www/lessons.json`): the cylinder preset of the
//! accuracy lesson is a sensible robot run and its errors fall with the panel count; every
//! lesson is well formed, every prediction's answer is what the simulation then shows, every
//! task is unmet at its start and met by its worked example, and the teacher's guide covers
//! them all.

use panelnav::panel::accuracy::CURVE_PANELS;
use panelnav::session::Session;
use panelnav::session::lesson::{Edit, Goal, SceneSpec};
use panelnav::sim::cylinder_case::{cylinder_case, scene_panels};
use panelnav::sim::{PlannerKind, Simulation, presets};
use serde_json::Value;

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

/// The lessons, in the page's order.
const ORDER: [&str; 8] = [
    "elements",
    "body",
    "circulation",
    "sensing",
    "minima",
    "formation",
    "moving",
    "lab",
];
/// Most words in a step's text (and in a question, an answer's why, a task).
const MAX_WORDS: usize = 60;
/// Most controls on a lesson's screen.
const MAX_CONTROLS: usize = 6;

fn lessons() -> Vec<Value> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/www/lessons.json");
    let text = std::fs::read_to_string(path).expect("www/lessons.json");
    let v: Value = serde_json::from_str(&text).expect("lessons.json is JSON");
    v["lessons"].as_array().expect("a lessons list").clone()
}

fn steps(lesson: &Value) -> &Vec<Value> {
    lesson["steps"].as_array().expect("steps")
}

fn words(v: &Value) -> usize {
    v.as_str().map_or(0, |s| s.split_whitespace().count())
}

fn scene(v: &Value) -> SceneSpec {
    SceneSpec::from_json(v).unwrap_or_else(|e| panic!("scene {v}: {e}"))
}

/// The scenes that set step `k` up, as the page applies them on a deep link: the last step at
/// or before `k` that loads a scene, then the scenes of the steps after it, in order.
fn chain(lesson: &Value, k: usize) -> Vec<SceneSpec> {
    let empty = Value::Object(Default::default());
    let specs: Vec<SceneSpec> = steps(lesson)[..=k]
        .iter()
        .map(|s| scene(s.get("scene").unwrap_or(&empty)))
        .collect();
    let start = specs.iter().rposition(SceneSpec::loads).unwrap_or(0);
    specs[start..].to_vec()
}

/// A session on step `k` of `lesson`, set up as the page sets it up.
fn session_at(lesson: &Value, k: usize) -> Session {
    let mut s = Session::new(presets::preset("paper-fig4").expect("preset"), None).expect("ok");
    for spec in chain(lesson, k) {
        s.apply_scene(&spec)
            .unwrap_or_else(|e| panic!("{} step {}: {e}", lesson["id"], k + 1));
    }
    frame(&mut s);
    s
}

/// What a frame of the page does between edits: paused, it only brings the predicted path up
/// to date; running, it steps.
fn frame(s: &mut Session) {
    s.tick(0.0).expect("tick");
}

fn goals(v: &Value) -> Vec<Goal> {
    v.as_array()
        .expect("a goal list")
        .iter()
        .map(|g| Goal::from_json(g).unwrap_or_else(|e| panic!("goal {g}: {e}")))
        .collect()
}

/// Every goal's value, and whether all are met.
fn verdicts(s: &mut Session, goals: &[Goal]) -> (Vec<Value>, bool) {
    let mut all = true;
    let values = goals
        .iter()
        .map(|g| {
            let v = s.verdict(g).expect("verdict");
            all &= v.met;
            v.value
        })
        .collect();
    (values, all)
}

#[test]
fn every_lesson_is_well_formed() {
    let lessons = lessons();
    let ids: Vec<&str> = lessons
        .iter()
        .map(|l| l["id"].as_str().expect("id"))
        .collect();
    assert_eq!(ids, ORDER);
    for l in &lessons {
        let id = l["id"].as_str().unwrap_or("?");
        assert!(words(&l["title"]) > 0 && words(&l["goal"]) > 0, "{id}");
        let n = steps(l).len();
        assert!((2..=6).contains(&n), "{id}: {n} steps");
        let controls = l["controls"].as_array().map_or(0, Vec::len);
        assert!(controls <= MAX_CONTROLS, "{id}: {controls} controls");
        let predictions = steps(l)
            .iter()
            .filter(|s| s.get("predict").is_some())
            .count();
        let tasks = steps(l).iter().filter(|s| s.get("task").is_some()).count();
        assert!(
            predictions >= 1 && tasks >= 1,
            "{id}: {predictions} predictions, {tasks} tasks"
        );
        for (k, step) in steps(l).iter().enumerate() {
            let at = format!("{id} step {}", k + 1);
            assert!(words(&step["title"]) > 0, "{at}: a title");
            let w = words(&step["text"]);
            assert!(w > 0 && w <= MAX_WORDS, "{at}: {w} words");
            if let Some(p) = step.get("predict") {
                for key in ["question", "why"] {
                    assert!(
                        words(&p[key]) > 0 && words(&p[key]) <= MAX_WORDS,
                        "{at}: {key}"
                    );
                }
                let choices = p["choices"].as_array().expect("choices");
                assert!((2..=4).contains(&choices.len()), "{at}: choices");
                let answer = p["answer"].as_str().expect("answer");
                assert!(
                    choices.iter().any(|c| c["id"] == answer),
                    "{at}: the answer is a choice"
                );
                scene(&p["reveal"]);
                assert!(!goals(&p["verify"]["goals"]).is_empty(), "{at}: verified");
            }
            if let Some(t) = step.get("task") {
                for key in ["text", "met", "hint"] {
                    assert!(
                        words(&t[key]) > 0 && words(&t[key]) <= MAX_WORDS,
                        "{at}: {key}"
                    );
                }
                assert!(!goals(&t["goals"]).is_empty(), "{at}: goals");
                let example = t["example"].to_string();
                assert!(
                    !Edit::list_from_json_text(&example)
                        .expect("edits")
                        .is_empty(),
                    "{at}"
                );
            }
            // Every step sets up.
            session_at(l, k);
        }
    }
}

#[test]
fn every_prediction_is_what_the_simulation_then_shows() {
    let mut failed = Vec::new();
    for l in &lessons() {
        for (k, step) in steps(l).iter().enumerate() {
            let Some(p) = step.get("predict") else {
                continue;
            };
            let at = format!("{} step {}", l["id"], k + 1);
            let mut s = session_at(l, k);
            s.apply_scene(&scene(&p["reveal"])).expect("reveal");
            let run = p["verify"]["run_s"].as_f64().unwrap_or(0.0);
            s.run_for(run).expect("run");
            frame(&mut s);
            let (values, met) = verdicts(&mut s, &goals(&p["verify"]["goals"]));
            println!("{at}: answer {} -> {values:?} after {run} s", p["answer"]);
            if !met {
                failed.push(format!("{at}: {values:?}"));
            }
        }
    }
    assert!(failed.is_empty(), "predictions not borne out: {failed:#?}");
}

#[test]
fn every_task_is_unmet_at_its_start_and_met_by_its_example() {
    let mut failed = Vec::new();
    for l in &lessons() {
        for (k, step) in steps(l).iter().enumerate() {
            let Some(t) = step.get("task") else { continue };
            let at = format!("{} step {}", l["id"], k + 1);
            let mut s = session_at(l, k);
            let goals = goals(&t["goals"]);
            let (before, met_before) = verdicts(&mut s, &goals);
            let edits = Edit::list_from_json_text(&t["example"].to_string()).expect("edits");
            for e in &edits {
                s.apply_edit(e)
                    .unwrap_or_else(|err| panic!("{at}: {e:?}: {err}"));
            }
            frame(&mut s);
            let (after, met_after) = verdicts(&mut s, &goals);
            println!("{at}: {before:?} -> {after:?}");
            if met_before || !met_after {
                failed.push(format!(
                    "{at}: start {before:?} (met {met_before}), example {after:?} (met {met_after})"
                ));
            }
        }
    }
    assert!(failed.is_empty(), "tasks: {failed:#?}");
}

#[test]
fn the_teachers_guide_covers_every_lesson_and_answer() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/teaching.md");
    let guide = std::fs::read_to_string(path).expect("docs/teaching.md");
    for l in &lessons() {
        let id = l["id"].as_str().expect("id");
        let title = l["title"].as_str().expect("title");
        assert!(guide.contains(title), "the guide names '{title}'");
        assert!(
            guide.contains(&format!("?embed&lesson={id}")),
            "the guide embeds {id}"
        );
        for step in steps(l) {
            if let Some(p) = step.get("predict") {
                let answer = p["answer"].as_str().expect("answer");
                let label = p["choices"]
                    .as_array()
                    .and_then(|c| c.iter().find(|c| c["id"] == answer))
                    .and_then(|c| c["label"].as_str())
                    .expect("label");
                assert!(
                    guide.contains(label),
                    "the guide gives the answer '{label}' ({id})"
                );
            }
        }
    }
}

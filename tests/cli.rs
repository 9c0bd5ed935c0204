//! The `panelnav` binary: outputs parse, errors name what is wrong.

use std::process::Command;

fn panelnav(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_panelnav"))
        .args(args)
        .output()
        .expect("run panelnav");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn scenario_prints_a_preset_that_loads_again() {
    let (ok, json, _) = panelnav(&["scenario", "paper-fig4"]);
    assert!(ok);
    let sc = panelnav::sim::scenario::Scenario::from_json(&json).expect("printed preset parses");
    assert_eq!(sc.robots.len(), 3);
    let (ok, list, _) = panelnav(&["scenario"]);
    assert!(ok && list.lines().any(|l| l == "u-trap"));
}

#[test]
fn field_at_points_and_on_a_grid() {
    let (ok, csv, err) = panelnav(&["field", "paper-fig4", "--at", "0.3,0.3", "--at", "2.0,1.0"]);
    assert!(ok, "{err}");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "x,y,u,v,psi");
    assert_eq!(lines.len(), 3);
    let row: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
    assert!(row.iter().all(|v| v.is_finite()) && (row[2].hypot(row[3]) > 0.1));
    let (ok, csv, _) = panelnav(&[
        "field",
        "paper-fig4",
        "--grid",
        "4x3",
        "--bounds",
        "0,0,2.4,3.4",
    ]);
    assert!(ok);
    assert_eq!(csv.lines().count(), 13);
    let (ok, json, _) = panelnav(&["field", "paper-fig4", "--at", "1,1", "--json"]);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(v[0]["u"].is_number());
}

#[test]
fn sim_json_is_one_object() {
    let (ok, json, err) = panelnav(&["sim", "paper-fig3", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(json.trim()).expect("one JSON object");
    assert_eq!(v["reached"], serde_json::Value::Bool(true));
}

#[test]
fn bad_inputs_exit_non_zero_with_the_reason() {
    let dir = std::env::temp_dir().join(format!("panelnav-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(
        &bad,
        r#"{"target": [1, 3], "robots": [[1, 0.3, 0]], "obstacles": [{"polygon": [[0, 0], [1]]}]}"#,
    )
    .unwrap();
    let (ok, _, err) = panelnav(&["sim", bad.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("obstacles[0].polygon[1]"), "{err}");
    let (ok, _, err) = panelnav(&["sim", "no-such-preset-or-file"]);
    assert!(!ok && err.contains("neither a preset"), "{err}");
    let (ok, _, err) = panelnav(&["field", "paper-fig4", "--at", "1,nope"]);
    assert!(!ok && err.contains("X,Y"), "{err}");
}

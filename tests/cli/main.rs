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
fn a_reader_that_closes_the_pipe_early_ends_the_program_quietly() {
    use std::io::{BufRead, BufReader, Read};
    use std::process::Stdio;
    // 160 000 rows, far more than a pipe holds: the program is still writing when the reader
    // goes, as under `panelnav field ... | head -1`.
    let mut child = Command::new(env!("CARGO_BIN_EXE_panelnav"))
        .args(["field", "paper-fig4", "--grid", "400x400"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run panelnav");
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("piped stdout"))
        .read_line(&mut first)
        .expect("read the first line");
    assert_eq!(first, "x,y,u,v,psi\n");
    // The reader (and with it the pipe's read end) was dropped above.
    let mut err = String::new();
    child
        .stderr
        .take()
        .expect("piped stderr")
        .read_to_string(&mut err)
        .expect("read stderr");
    let status = child.wait().expect("wait for panelnav");
    assert!(status.success(), "exit {status}: {err}");
    assert!(!err.contains("panicked"), "{err}");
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

/// A scenario file in a fresh temporary directory.
fn scenario_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("panelnav-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.json"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn field_takes_negative_coordinates() {
    let (ok, csv, err) = panelnav(&["field", "paper-fig4", "--at", "-0.5,1"]);
    assert!(ok, "{err}");
    assert!(
        csv.lines().nth(1).is_some_and(|l| l.starts_with("-0.5,1,")),
        "{csv}"
    );
    let (ok, csv, err) = panelnav(&[
        "field",
        "paper-fig4",
        "--grid",
        "2x2",
        "--bounds",
        "-1,-1,0,0",
    ]);
    assert!(ok, "{err}");
    assert_eq!(csv.lines().count(), 5);
}

#[test]
fn size_flags_are_bounded_and_named() {
    let (ok, _, err) = panelnav(&[
        "render",
        "paper-fig4",
        "--out",
        "x.png",
        "--size",
        "100000x100000",
    ]);
    assert!(
        !ok && err.contains("--size") && !err.contains("--grid"),
        "{err}"
    );
    let (ok, _, err) = panelnav(&["render", "paper-fig4", "--out", "x.png", "--size", "800"]);
    assert!(!ok && err.contains("--size"), "{err}");
    let (ok, _, err) = panelnav(&["render", "paper-fig4", "--out", "x.png", "--time", "1e300"]);
    assert!(!ok && err.contains("--time"), "{err}");
    let (ok, _, err) = panelnav(&["bench", "render", "--size", "0x10"]);
    assert!(!ok && err.contains("--size"), "{err}");
    let (ok, _, err) = panelnav(&["bench", "nav", "--count", "100000000000"]);
    assert!(!ok && err.contains("--count"), "{err}");
    let (ok, _, err) = panelnav(&[
        "bench",
        "nav",
        "--count",
        "2",
        "--seed",
        "18446744073709551615",
    ]);
    assert!(!ok && err.contains("--seed"), "{err}");
    let (ok, _, err) = panelnav(&[
        "bench",
        "nav",
        "--dynamic",
        "--count",
        "1",
        "--spin-max",
        "11",
    ]);
    assert!(!ok && err.contains("--spin-max"), "{err}");
    // 2^32 x 2^32 overflows a 64-bit product: refused, not wrapped.
    let (ok, _, err) = panelnav(&["field", "paper-fig4", "--grid", "4294967296x4294967296"]);
    assert!(!ok && err.contains("--grid"), "{err}");
    let (ok, _, err) = panelnav(&["field", "paper-fig4", "--grid", "3000x3000"]);
    assert!(
        !ok && err.contains("--grid") && err.contains("4000000"),
        "{err}"
    );
}

/// Peak resident memory (MiB) of `panelnav args` and its result, where `/usr/bin/time -v`
/// reports it; `None` for the memory elsewhere.
fn panelnav_peak(args: &[&str]) -> (bool, String, Option<f64>) {
    let time = std::path::Path::new("/usr/bin/time");
    if !time.exists() {
        let (ok, _, err) = panelnav(args);
        return (ok, err, None);
    }
    let out = Command::new(time)
        .arg("-v")
        .arg(env!("CARGO_BIN_EXE_panelnav"))
        .args(args)
        .output()
        .expect("run panelnav under /usr/bin/time");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    let peak = err
        .lines()
        .find_map(|l| l.trim().strip_prefix("Maximum resident set size (kbytes):"))
        .and_then(|v| v.trim().parse::<f64>().ok())
        .map(|kib| kib / 1024.0);
    (out.status.success(), err, peak)
}

#[test]
fn a_vanishing_panel_length_is_refused_quickly_in_little_memory() {
    let path = scenario_file(
        "tiny-panels",
        r#"{"target": [1.2, 3.1], "robots": [[1.2, 0.3, 1.57]],
            "obstacles": [{"polygon": [[0.8, 1.2], [1.5, 1.1], [1.4, 1.5], [0.9, 1.6]]},
                          {"circle": {"center": [1.6, 2.3], "radius": 0.15}}],
            "flow": {"panel_length": 1e-300}}"#,
    );
    let t0 = std::time::Instant::now();
    let (ok, err, peak) = panelnav_peak(&["sim", path.to_str().unwrap(), "--json"]);
    let secs = t0.elapsed().as_secs_f64();
    assert!(!ok && err.contains("flow.panel_length"), "{err}");
    assert!(secs < 1.0, "took {secs:.2} s");
    if let Some(mib) = peak {
        assert!(mib < 100.0, "peak memory {mib:.0} MiB");
    }
}

#[test]
fn the_window_help_lists_every_key_of_the_one_key_map() {
    let (ok, out, err) = panelnav(&["view", "--help"]);
    assert!(ok, "{err}");
    for (key, what) in panelnav::session::Action::KEYS {
        assert!(
            out.contains(key) && out.contains(what),
            "{key} ({what}) missing:\n{out}"
        );
    }
}

#[test]
fn bench_accuracy_prints_a_table_and_json_of_three_falling_curves() {
    let (ok, table, err) = panelnav(&["bench", "accuracy"]);
    assert!(ok, "{err}");
    assert!(
        table.contains("linear-vortex") && table.lines().any(|l| l.trim_start().starts_with("256")),
        "{table}"
    );
    let (ok, json, err) = panelnav(&["bench", "accuracy", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(json.trim()).expect("one JSON object");
    let methods = v["methods"].as_array().expect("methods");
    assert_eq!(methods.len(), 3);
    for m in methods {
        let e: Vec<f64> = m["max_error"]
            .as_array()
            .expect("errors")
            .iter()
            .filter_map(|x| x.as_f64())
            .collect();
        assert_eq!(e.len(), 6, "{m}");
        assert!(e.windows(2).all(|w| w[1] < w[0]), "{m}");
    }
}

#[test]
fn bench_ghost_times_the_flow_and_the_ghost_step() {
    let (ok, out, err) = panelnav(&["bench", "ghost"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("ghost ms/step") && out.contains("u-trap"),
        "{out}"
    );
}

/// `render --parts` and the `stagnation` layer.
mod parts;

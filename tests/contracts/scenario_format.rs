//! `src/sim/scenario.md` is true: every field the parser accepts is documented and every
//! documented field is accepted, documented defaults are what a minimal scenario parses to,
//! documented bounds and rules are enforced with errors naming the path, and the example parses.

use panelnav::panel::body::MAX_PANELS;
use panelnav::sim::scenario::{
    MAX_DELAYED_FLOWS, MAX_FOLLOWER_DELAY_S, MAX_RAYS, MAX_ROBOT_STEPS, MAX_ROBOTS, MAX_SCAN_EVERY,
    MAX_STEPS, MIN_PANEL_LENGTH_M, Scenario,
};
use serde_json::Value;
use std::collections::BTreeSet;

const DOC: &str = include_str!("../../src/sim/scenario.md");
const MINIMAL: &str = r#"{"target": [1.2, 3.0], "robots": [[1.2, 0.3, 1.57]], "obstacles": []}"#;

/// One row of the field table.
struct Field {
    path: String,
    ty: String,
    default: Option<String>,
    bounds: String,
}

/// Split a table row into trimmed cells (`\|` is a literal bar inside a cell).
fn cells(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cell = String::new();
    let mut escaped = false;
    for c in line.trim().trim_start_matches('|').chars() {
        match c {
            '|' if !escaped => out.push(std::mem::take(&mut cell).trim().to_string()),
            _ => cell.push(c),
        }
        escaped = c == '\\';
    }
    out.into_iter().map(|c| c.replace("\\|", "|")).collect()
}

/// Rows (without header and separator) of the first table after the heading `# {title}`.
fn table(title: &str) -> Vec<Vec<String>> {
    let start = DOC
        .find(&format!("\n# {title}\n"))
        .unwrap_or_else(|| panic!("no '# {title}' section"));
    DOC[start..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(cells)
        .collect()
}

fn unquote(cell: &str) -> &str {
    cell.trim().trim_start_matches('`').trim_end_matches('`')
}

fn fields() -> Vec<Field> {
    table("Fields")
        .into_iter()
        .map(|row| {
            assert_eq!(row.len(), 6, "field row {row:?}");
            Field {
                path: unquote(&row[0]).to_string(),
                ty: row[1].clone(),
                default: (row[3] != "required").then(|| unquote(&row[3]).to_string()),
                bounds: row[4].clone(),
            }
        })
        .collect()
}

/// The example scenario's JSON text.
fn example_text() -> &'static str {
    let start = DOC.find("```json\n").expect("a json example") + "```json\n".len();
    let len = DOC[start..].find("```").expect("end of the example");
    &DOC[start..start + len]
}

/// The example, parsed and serialized again: every field present with its value.
fn example_full() -> Value {
    let sc = Scenario::from_json(example_text()).expect("the documented example parses");
    serde_json::to_value(&sc).expect("serializes")
}

/// Documented leaf paths of the serialized `v`: objects are walked, lists of objects are
/// walked as `name[]`, anything else is a leaf.
fn leaves(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    let Value::Object(map) = v else { return };
    for (k, child) in map {
        let path = join(prefix, k);
        match child {
            Value::Object(_) => leaves(child, &path, out),
            Value::Array(items) if !items.is_empty() && items.iter().all(Value::is_object) => {
                for item in items {
                    leaves(item, &format!("{path}[]"), out);
                }
            }
            _ => {
                out.insert(path);
            }
        }
    }
}

/// Object paths of `v` (`""` for the top level), list elements as `name[]`.
fn objects(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    match v {
        Value::Object(map) => {
            out.insert(prefix.to_string());
            for (k, child) in map {
                objects(child, &join(prefix, k), out);
            }
        }
        Value::Array(items) if !items.is_empty() && items.iter().all(Value::is_object) => {
            for item in items {
                objects(item, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Segments of a documented path: `obstacles[].circle.radius` -> `obstacles`, `[]`, `circle`,
/// `radius`.
fn segments(path: &str) -> Vec<&str> {
    let mut out = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        match part.strip_suffix("[]") {
            Some(name) => {
                out.push(name);
                out.push("[]");
            }
            None => out.push(part),
        }
    }
    out
}

/// The value at a documented path, `[]` taking the first element that has the rest of the path;
/// also the concrete path (`obstacles[1].circle.radius`).
fn locate<'a>(
    v: &'a mut Value,
    segs: &[&str],
    concrete: String,
) -> Option<(&'a mut Value, String)> {
    let Some((first, rest)) = segs.split_first() else {
        return Some((v, concrete));
    };
    if *first == "[]" {
        let items = v.as_array_mut()?;
        let k = items
            .iter_mut()
            .position(|item| locate(item, rest, String::new()).is_some())?;
        return locate(&mut items[k], rest, format!("{concrete}[{k}]"));
    }
    let child = v.as_object_mut()?.get_mut(*first)?;
    locate(child, rest, join(&concrete, first))
}

/// The value at a concrete path (`obstacles[1].motion`).
fn at_concrete<'a>(v: &'a mut Value, path: &str) -> Option<&'a mut Value> {
    let mut at = v;
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (name, index) = match part.split_once('[') {
            Some((n, i)) => (n, Some(i.trim_end_matches(']').parse::<usize>().ok()?)),
            None => (part, None),
        };
        at = at.as_object_mut()?.get_mut(name)?;
        if let Some(i) = index {
            at = at.as_array_mut()?.get_mut(i)?;
        }
    }
    Some(at)
}

/// Parse `v` as a scenario; the error text when it is refused.
fn refusal(v: &Value) -> Option<String> {
    Scenario::from_json(&v.to_string())
        .err()
        .map(|e| e.to_string())
}

/// The backticked names after "expected" in a serde error (`expected one of `a`, `b``).
fn expected_names(msg: &str) -> BTreeSet<String> {
    let Some(i) = msg.find("expected") else {
        return BTreeSet::new();
    };
    msg[i..]
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// Numbers compare as numbers (`0` equals `0.0`); everything else structurally.
fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x.as_f64() == y.as_f64(),
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same(p, q))
        }
        _ => a == b,
    }
}

#[test]
fn every_accepted_field_is_documented_and_every_documented_field_is_accepted() {
    let documented: BTreeSet<String> = fields().into_iter().map(|f| f.path).collect();
    let full = example_full();
    let mut walked = BTreeSet::new();
    leaves(&full, "", &mut walked);
    let undocumented: Vec<_> = walked.difference(&documented).collect();
    let unknown: Vec<_> = documented.difference(&walked).collect();
    assert!(
        undocumented.is_empty(),
        "fields missing from scenario.md: {undocumented:?}"
    );
    assert!(
        unknown.is_empty(),
        "documented but not in the parsed example: {unknown:?}"
    );
    // What the parser accepts at each object, from its own unknown-key error: a field that does
    // not serialize, or an obstacle kind the example lacks, is caught here.
    let mut sections = BTreeSet::new();
    objects(&full, "", &mut sections);
    for section in sections {
        let mut v = full.clone();
        let segs = segments(&section);
        let (at, concrete) = locate(&mut v, &segs, String::new()).expect("section exists");
        if section.ends_with("[]") {
            *at = serde_json::json!({"zzz_unknown": 1});
        } else {
            at.as_object_mut()
                .expect("an object")
                .insert("zzz_unknown".into(), Value::from(1));
        }
        let msg = refusal(&v).unwrap_or_else(|| panic!("unknown key accepted at '{concrete}'"));
        assert!(msg.contains("zzz_unknown"), "{msg}");
        let accepted = expected_names(&msg);
        let prefix = if section.is_empty() {
            String::new()
        } else if section.ends_with("[]") {
            section.clone()
        } else {
            format!("{section}.")
        };
        let keys: BTreeSet<String> = documented
            .iter()
            .filter_map(|p| p.strip_prefix(&prefix))
            .filter(|rest| !section.ends_with("[]") || rest.starts_with('.'))
            .map(|rest| {
                let rest = rest.trim_start_matches('.');
                rest.split(['.', '[']).next().unwrap_or(rest).to_string()
            })
            .collect();
        assert_eq!(
            accepted, keys,
            "keys the parser accepts at '{section}' (left) against scenario.md (right)"
        );
    }
}

#[test]
fn documented_defaults_are_what_a_minimal_scenario_gets() {
    let minimal =
        serde_json::to_value(Scenario::from_json(MINIMAL).expect("minimal parses")).expect("json");
    let example: Value = serde_json::from_str(example_text()).expect("example is JSON");
    for f in fields() {
        match &f.default {
            Some(text) if f.path.contains("[]") => {
                // A defaulted field of an obstacle: leave it out of the first obstacle that has
                // it and read what the parser fills in.
                let want: Value = serde_json::from_str(text)
                    .unwrap_or_else(|e| panic!("{}: default '{text}' is not JSON: {e}", f.path));
                let segs = segments(&f.path);
                let key = segs[segs.len() - 1];
                let mut v = example_full();
                let (_, concrete) = locate(&mut v, &segs, String::new())
                    .unwrap_or_else(|| panic!("{}: the example has no such field", f.path));
                let parent_path = concrete.rsplit_once('.').map_or("", |p| p.0);
                let obj = at_concrete(&mut v, parent_path)
                    .unwrap_or_else(|| panic!("{}: the example has no such object", f.path));
                obj.as_object_mut().expect("an object").remove(key);
                let mut parsed = serde_json::to_value(
                    Scenario::from_json(&v.to_string()).expect("parses without the field"),
                )
                .expect("json");
                // A `null` default may be left out of the serialized obstacle.
                let got = match locate(&mut parsed, &segs, String::new()) {
                    Some((got, _)) => got.clone(),
                    None if want.is_null() => Value::Null,
                    None => panic!("{} has a default but no value", f.path),
                };
                assert!(
                    same(&got, &want),
                    "{}: parsed {got}, documented {want}",
                    f.path
                );
            }
            Some(text) => {
                let want: Value = serde_json::from_str(text)
                    .unwrap_or_else(|e| panic!("{}: default '{text}' is not JSON: {e}", f.path));
                let mut m = minimal.clone();
                let (got, _) = locate(&mut m, &segments(&f.path), String::new())
                    .unwrap_or_else(|| panic!("{} has a default but no value", f.path));
                assert!(
                    same(got, &want),
                    "{}: parsed {got}, documented {want}",
                    f.path
                );
            }
            None if !f.path.contains("[]") => {
                let mut v = example.clone();
                v.as_object_mut().expect("object").remove(&f.path);
                let msg = refusal(&v).unwrap_or_else(|| {
                    panic!("{} is documented required but may be left out", f.path)
                });
                assert!(msg.contains(&f.path), "{msg}");
            }
            None => {
                // A required field of an obstacle: leave it out of the first obstacle that has it.
                let segs = segments(&f.path);
                let key = &segs[segs.len() - 1..];
                let mut v = example_full();
                // The obstacle whose object holds the field, not merely the first with `parent`.
                let concrete = locate(&mut v, &segs, String::new()).map(|(_, c)| c);
                let parent_path = concrete
                    .as_deref()
                    .and_then(|c| c.rsplit_once('.'))
                    .map(|p| p.0);
                if let Some(obj) = parent_path.and_then(|p| at_concrete(&mut v, p))
                    && let Some(obj) = obj.as_object_mut()
                    && obj.len() > 1
                {
                    obj.remove(key[0]);
                    let msg = refusal(&v).unwrap_or_else(|| {
                        panic!("{} is documented required but may be left out", f.path)
                    });
                    assert!(msg.contains(key[0]), "{msg}");
                }
            }
        }
    }
}

/// Documented enumerations (`"a" | "b"` in the type column, no number) list what the parser
/// accepts.
#[test]
fn documented_enumerations_are_what_the_parser_accepts() {
    let full = example_full();
    for f in fields().into_iter().filter(|f| f.ty.contains('"')) {
        if f.ty.contains("number") {
            continue;
        }
        let documented: BTreeSet<String> =
            f.ty.split('`')
                .filter(|s| s.starts_with('"'))
                .map(|s| s.trim_matches('"').to_string())
                .collect();
        let mut v = full.clone();
        let (at, _) = locate(&mut v, &segments(&f.path), String::new()).expect("field exists");
        *at = Value::from("zzz_unknown");
        let msg = refusal(&v).unwrap_or_else(|| panic!("{} accepted 'zzz_unknown'", f.path));
        assert_eq!(expected_names(&msg), documented, "{}: {msg}", f.path);
    }
}

#[test]
fn documented_bounds_are_enforced_and_name_the_field() {
    let full = example_full();
    let mut checked = 0;
    for f in fields() {
        if f.bounds == "—" {
            continue;
        }
        for term in f.bounds.split(',').map(str::trim) {
            let (op, num) = term
                .split_once(' ')
                .unwrap_or_else(|| panic!("{}: bound '{term}' is not 'op number'", f.path));
            let bound: f64 = num
                .parse()
                .unwrap_or_else(|_| panic!("{}: bound '{term}' is not 'op number'", f.path));
            let mut v = full.clone();
            let (at, concrete) =
                locate(&mut v, &segments(&f.path), String::new()).expect("field exists");
            let integer = at.is_u64() || at.is_i64();
            let delta = if integer {
                1.0
            } else {
                (bound.abs() * 1e-6).max(1e-9)
            };
            let (outside, inside) = match op {
                ">" => (bound, None),
                ">=" => (bound - delta, Some(bound)),
                "<=" => (bound + delta, Some(bound)),
                "<" => (bound, None),
                _ => panic!("{}: unknown bound operator in '{term}'", f.path),
            };
            let number = |x: f64| {
                if integer {
                    Value::from(x as i64)
                } else {
                    Value::from(x)
                }
            };
            *at = number(outside);
            let msg = refusal(&v)
                .unwrap_or_else(|| panic!("{concrete} = {outside} accepted against '{term}'"));
            assert!(msg.contains(&concrete), "{concrete} = {outside}: {msg}");
            if let Some(inside) = inside {
                let (at, _) = locate(&mut v, &segments(&f.path), String::new()).expect("exists");
                *at = number(inside);
                assert_eq!(
                    refusal(&v),
                    None,
                    "{concrete} = {inside} refused ('{term}')"
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} bounds found in scenario.md");
}

/// Merge `patch` into `v` (objects key by key, anything else replaced).
fn merge(v: &mut Value, patch: &Value) {
    match (v, patch) {
        (Value::Object(into), Value::Object(from)) => {
            for (k, p) in from {
                match into.get_mut(k) {
                    Some(slot) => merge(slot, p),
                    None => {
                        into.insert(k.clone(), p.clone());
                    }
                }
            }
        }
        (slot, p) => *slot = p.clone(),
    }
}

#[test]
fn documented_rules_are_enforced_and_name_their_path() {
    let example: Value = serde_json::from_str(example_text()).expect("example is JSON");
    let mut checked = 0;
    for row in table("Rules") {
        assert_eq!(row.len(), 3, "rule row {row:?}");
        let path = unquote(&row[0]);
        if row[2] == "—" {
            continue;
        }
        let patch: Value = serde_json::from_str(unquote(&row[2]))
            .unwrap_or_else(|e| panic!("{path}: example '{}' is not JSON: {e}", row[2]));
        let mut v = example.clone();
        merge(&mut v, &patch);
        let msg = refusal(&v).unwrap_or_else(|| panic!("{path}: {patch} accepted"));
        assert!(msg.contains(path), "{path}: {patch}: {msg}");
        checked += 1;
    }
    assert!(checked >= 12, "only {checked} rules checked");
}

#[test]
fn documented_limits_are_the_code_constants() {
    for (name, value) in [
        ("MAX_PANELS", MAX_PANELS.to_string()),
        ("MAX_ROBOTS", MAX_ROBOTS.to_string()),
        ("MAX_RAYS", MAX_RAYS.to_string()),
        ("MAX_SCAN_EVERY", MAX_SCAN_EVERY.to_string()),
        ("MAX_STEPS", MAX_STEPS.to_string()),
        ("MAX_ROBOT_STEPS", MAX_ROBOT_STEPS.to_string()),
        ("MAX_FOLLOWER_DELAY_S", MAX_FOLLOWER_DELAY_S.to_string()),
        ("MAX_DELAYED_FLOWS", MAX_DELAYED_FLOWS.to_string()),
        ("MIN_PANEL_LENGTH_M", MIN_PANEL_LENGTH_M.to_string()),
    ] {
        assert!(
            DOC.contains(&value),
            "scenario.md does not mention {name} = {value}"
        );
    }
}

/// Peak resident memory of this process (MiB), where the system says (Linux).
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

#[test]
fn a_vanishing_panel_length_is_refused_at_once_naming_the_field() {
    let mut v: Value = serde_json::from_str(example_text()).expect("example is JSON");
    merge(
        &mut v,
        &serde_json::json!({"flow": {"panel_length": 1e-300}}),
    );
    let msg = refusal(&v).expect("refused");
    assert!(msg.contains("flow.panel_length"), "{msg}");
    // The library entry refuses too, before building any outline.
    let sc = Scenario::from_json(example_text()).expect("example parses");
    let err = panelnav::panel::build_bodies(&sc.shapes(), sc.inflation(), 1e-300)
        .expect_err("refused")
        .to_string();
    assert!(err.contains("panel_length"), "{err}");
    // At once: a build at this length would exhaust memory or never end, not return; the peak
    // memory shows nothing was built.
    if let Some(mib) = peak_rss_mib() {
        assert!(mib < 100.0, "peak memory {mib:.0} MiB");
    }
}

/// A scenario written as JSON and read back is the same scenario, bit for bit: an exported
/// file, a `#s=` link or a Python dict reproduces the run exactly. (serde_json's default float
/// parser may land one unit in the last place away; the `float_roundtrip` feature is exact.)
#[test]
fn a_scenario_round_trips_through_json_bit_for_bit() {
    use panelnav::sim::random::{random_dynamic_scenario, random_hard_scenario, random_scenario};
    for seed in 0..40 {
        for sc in [
            random_scenario(seed),
            random_hard_scenario(seed),
            random_dynamic_scenario(seed),
        ] {
            let back = panelnav::Scenario::from_json(&sc.to_json()).expect("its own JSON parses");
            assert!(back == sc, "{} changed in a JSON round trip", sc.name);
        }
    }
}

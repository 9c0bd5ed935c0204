//! The library's layers follow the data flow: a module imports only the layers below it
//! (scenario input types and geometry at the bottom, the front ends at the top). Read from the
//! source, so a new `use crate::...` that points upward fails here.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Each library module's layer; a module may import modules of a lower layer only.
const LAYERS: [(&str, u32); 13] = [
    ("error", 0),
    ("rng", 0),
    ("geometry", 1),
    ("sensor", 2),
    ("panel", 2),
    ("robot", 2),
    ("sim", 3),
    ("session", 4),
    ("render", 5),
    ("viewer", 6),
    ("web", 6),
    // `Error` and `Result` are re-exported at the root.
    ("Error", 0),
    ("Result", 0),
];

fn rank(name: &str) -> Option<u32> {
    LAYERS.iter().find(|(n, _)| *n == name).map(|(_, r)| *r)
}

/// The `crate::NAME` roots a source text imports (grouped `crate::{a, b::c}` included).
fn imported_roots(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in text.match_indices("crate::") {
        let rest = &text[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let root = item.trim().split("::").next().unwrap_or("").trim();
                if !root.is_empty() {
                    out.insert(root.to_string());
                }
            }
        } else {
            let root: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.insert(root);
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read src") {
        let path = entry.expect("dir entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn lower_layers_import_nothing_above_them() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut violations: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut checked = 0;
    for path in files {
        let rel = path.strip_prefix(&src).expect("under src");
        let module = rel
            .components()
            .next()
            .and_then(|c| c.as_os_str().to_str())
            .map(|s| s.trim_end_matches(".rs").to_string())
            .unwrap_or_default();
        // The binary's own files (src/bin/: main, cli, plots, benches) sit on top of
        // everything; they use the library as any other program does.
        let Some(own) = rank(&module) else {
            continue;
        };
        checked += 1;
        let text = std::fs::read_to_string(&path).expect("read source");
        for root in imported_roots(&text) {
            if root == module {
                continue;
            }
            match rank(&root) {
                Some(r) if r < own => {}
                _ => violations
                    .entry(rel.display().to_string())
                    .or_default()
                    .push(root),
            }
        }
    }
    assert!(checked > 30, "only {checked} library files found");
    assert!(
        violations.is_empty(),
        "imports that break the layering (module -> imported root): {violations:#?}"
    );
}

#[test]
fn the_import_reader_sees_grouped_and_plain_imports() {
    let roots = imported_roots("use crate::{geometry::Shape, panel};\nlet x = crate::sim::f();");
    let want: BTreeSet<String> = ["geometry", "panel", "sim"].map(String::from).into();
    assert_eq!(roots, want);
}

/// The simulation's own rooms, in the order a step needs them: a part may use the parts of a
/// lower rank only (the scenario format and its presets at the bottom, the step's stages and
/// the `Simulation` that runs them on top).
const SIM_RANKS: [(&str, u32); 10] = [
    ("options", 0),
    ("status", 0),
    ("scenario", 0),
    ("scenes", 1),
    ("world", 1),
    ("metrics", 1),
    ("plan", 2),
    ("followers", 3),
    ("step", 4),
    ("simulation", 5),
];

fn sim_rank(group: &str) -> Option<u32> {
    SIM_RANKS.iter().find(|(n, _)| *n == group).map(|(_, r)| *r)
}

/// The names `src/sim/mod.rs` re-exports, each with the part it comes from
/// (`pub use world::World;` maps `World` to `world`).
fn sim_reexports(sim_mod: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let flat = sim_mod.replace('\n', " ");
    for stmt in flat.split(';') {
        let Some(rest) = stmt.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((group, items)) = rest.split_once("::") else {
            continue;
        };
        let items = items.trim().trim_start_matches('{').trim_end_matches('}');
        for item in items.split(',') {
            let name = item.trim().rsplit("::").next().unwrap_or("").trim();
            if !name.is_empty() {
                out.insert(name.to_string(), group.trim().to_string());
            }
        }
    }
    out
}

/// The parts of `sim` a source text names: `crate::sim::PART...` and, in a file directly
/// under `src/sim/`, `super::PART...`; a name the root re-exports counts as its part. The
/// unit tests at the end of a file (`#[cfg(test)] mod tests`) may use any part, and comments
/// may point anywhere.
fn sim_parts_used(
    text: &str,
    direct: bool,
    reexports: &BTreeMap<String, String>,
) -> BTreeSet<String> {
    let code: String = text
        .split("#[cfg(test)]\nmod tests")
        .next()
        .unwrap_or("")
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    // Keep only the paths into `sim`, spelled `crate::` for `imported_roots`.
    let mut only_sim = code.replace("crate::sim::", "\u{1}").replace("crate::", "");
    if direct {
        only_sim = only_sim.replace("super::", "\u{1}");
    }
    imported_roots(&only_sim.replace('\u{1}', "crate::"))
        .into_iter()
        .filter_map(|r| {
            if sim_rank(&r).is_some() {
                Some(r)
            } else {
                reexports.get(&r).cloned()
            }
        })
        .collect()
}

#[test]
fn the_simulation_s_parts_use_only_the_parts_below_them() {
    let sim = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("src")
        .join("sim");
    let reexports =
        sim_reexports(&std::fs::read_to_string(sim.join("mod.rs")).expect("sim/mod.rs"));
    assert!(
        reexports
            .get("Simulation")
            .is_some_and(|g| g == "simulation"),
        "{reexports:?}"
    );
    let mut files = Vec::new();
    rust_files(&sim, &mut files);
    let mut violations: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for path in files {
        let rel = path.strip_prefix(&sim).expect("under sim");
        let parts: Vec<&str> = rel
            .components()
            .filter_map(|c| c.as_os_str().to_str())
            .collect();
        let group = parts[0].trim_end_matches(".rs");
        if group == "mod" {
            continue;
        }
        let own = sim_rank(group).unwrap_or_else(|| panic!("src/sim/{group} has no rank"));
        let text = std::fs::read_to_string(&path).expect("read source");
        for used in sim_parts_used(&text, parts.len() == 1, &reexports) {
            if used == group {
                continue;
            }
            if sim_rank(&used).is_none_or(|r| r >= own) {
                violations
                    .entry(format!("sim/{}", rel.display()))
                    .or_default()
                    .push(used);
            }
        }
    }
    assert!(
        violations.is_empty(),
        "sim parts that use a part at or above their own rank: {violations:#?}"
    );
}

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

//! The module map of `docs/architecture.md` is the source tree: one line per file under `src/`
//! with the first sentence of its `//!` doc, generated from the files themselves. Every file
//! must say what it holds. `PANELNAV_BLESS=1 cargo test --test contracts module_map` rewrites
//! the map after files are added, moved or their first line changed.

use std::path::{Path, PathBuf};

const BEGIN: &str =
    "<!-- module map: generated from the sources by tests/contracts/module_map.rs -->";
const END: &str = "<!-- end of the module map -->";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("read src")
        .map(|e| e.expect("dir entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The first sentence of the file's leading `//!` paragraph; `None` without one.
fn first_sentence(text: &str) -> Option<String> {
    let mut paragraph = Vec::new();
    for line in text.lines() {
        let Some(doc) = line.trim_start().strip_prefix("//!") else {
            break;
        };
        let doc = doc.trim();
        // A markdown heading (the crate's name) is not a sentence.
        if doc.is_empty() || doc.starts_with("# ") {
            if paragraph.is_empty() {
                continue;
            }
            break;
        }
        paragraph.push(doc);
    }
    if paragraph.is_empty() {
        return None;
    }
    let joined = paragraph.join(" ");
    // A sentence ends at a full stop followed by a space and a capital or a backtick, or at
    // the paragraph's end.
    let bytes = joined.as_bytes();
    for i in 0..bytes.len().saturating_sub(2) {
        let next = bytes[i + 2];
        if bytes[i] == b'.' && bytes[i + 1] == b' ' && (next.is_ascii_uppercase() || next == b'`') {
            return Some(joined[..=i].to_string());
        }
    }
    Some(joined)
}

/// The map as it should read.
fn generated() -> String {
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    let mut out = String::new();
    let mut missing = Vec::new();
    for path in files {
        let rel = path.strip_prefix(root()).expect("under the root");
        let text = std::fs::read_to_string(&path).expect("read source");
        match first_sentence(&text) {
            Some(s) => out += &format!("- `{}`: {s}\n", rel.display()),
            None => missing.push(rel.display().to_string()),
        }
    }
    assert!(
        missing.is_empty(),
        "files without a `//!` line saying what they hold: {missing:#?}"
    );
    out
}

#[test]
fn the_module_map_in_docs_architecture_is_the_source_tree() {
    let doc_path = root().join("docs").join("architecture.md");
    let doc = std::fs::read_to_string(&doc_path).expect("docs/architecture.md");
    let (Some(begin), Some(end)) = (doc.find(BEGIN), doc.find(END)) else {
        panic!("docs/architecture.md has no module map between `{BEGIN}` and `{END}`");
    };
    let have = &doc[begin + BEGIN.len()..end];
    let want = format!("\n{}", generated());
    if have == want {
        return;
    }
    if std::env::var("PANELNAV_BLESS").is_ok_and(|v| v == "1") {
        let updated = format!("{}{want}{}", &doc[..begin + BEGIN.len()], &doc[end..]);
        std::fs::write(&doc_path, updated).expect("write docs/architecture.md");
        return;
    }
    panic!(
        "docs/architecture.md's module map is out of date; run \
         `PANELNAV_BLESS=1 cargo test --test contracts module_map` (or paste this between the \
         markers):\n{want}"
    );
}

#[test]
fn a_first_sentence_is_cut_at_its_full_stop() {
    assert_eq!(
        first_sentence("//! The step. Then `more`.\n//! Still.\n\nfn x() {}").as_deref(),
        Some("The step.")
    );
    assert_eq!(
        first_sentence("//! One line\n//! on two (e.g. this).\n//!\n//! More.").as_deref(),
        Some("One line on two (e.g. this).")
    );
    assert_eq!(first_sentence("fn x() {}"), None);
}

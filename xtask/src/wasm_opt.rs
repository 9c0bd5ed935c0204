//! Optimising the shipped wasm with binaryen's `wasm-opt`.

use crate::wasm_tables;
use crate::workspace::{in_ci, run};
use anyhow::{Result, bail};
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// `wasm-opt` arguments: optimise for size (`-Oz` gave the same size, 8 bytes less, and took
/// longer), allowing exactly the features rustc's wasm32 output
/// uses (its `target_features` section lists them; `+simd128` comes from .cargo/config.toml),
/// so that binaryen neither rejects the input nor emits anything the browser was not promised.
const WASM_OPT_ARGS: [&str; 9] = [
    "-Os",
    "--enable-simd",
    "--enable-bulk-memory",
    "--enable-nontrapping-float-to-int",
    "--enable-sign-ext",
    "--enable-mutable-globals",
    "--enable-reference-types",
    "--enable-multivalue",
    "--strip-producers",
];

/// Optimise `wasm` in place with binaryen's `wasm-opt`; `Ok(false)` when it is not installed
/// (in CI that is an error: CI ships the optimised wasm).
pub(crate) fn wasm_opt(wasm: &Path) -> Result<bool> {
    if Command::new("wasm-opt").arg("--version").output().is_err() {
        if in_ci() {
            bail!(
                "wasm-opt not found: CI ships the optimised wasm; install binaryen (apt-get install -y --no-install-recommends binaryen)"
            );
        }
        eprintln!(
            "note: wasm-opt not found (apt-get install binaryen); shipping the unoptimised wasm"
        );
        return Ok(false);
    }
    let t0 = Instant::now();
    let before = std::fs::read(wasm)?;
    run(Command::new("wasm-opt")
        .args(WASM_OPT_ARGS)
        .arg("-o")
        .arg(wasm)
        .arg(wasm))?;
    let mut after = std::fs::read(wasm)?;
    let repaired = wasm_tables::repair_table_exports(&before, &mut after)?;
    if repaired > 0 {
        std::fs::write(wasm, &after)?;
        eprintln!(
            "note: renumbered {repaired} table export(s) that this wasm-opt wrote as table 0 \
             (binaryen before 109, WebAssembly/binaryen#4711)"
        );
    }
    eprintln!("dist: wasm-opt took {:.0} s", t0.elapsed().as_secs_f64());
    Ok(true)
}

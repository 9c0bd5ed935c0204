//! `cargo xtask dist`: the static site (www/ plus the wasm and its glue) in `dist/`.

use crate::budget::wasm_budget;
use crate::wasm_opt::wasm_opt;
use crate::workspace::{WASM_TARGET, cargo, ensure_wasm_target, in_ci, root, run, target_dir};
use anyhow::{Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Copy the directory tree `from` into `to`.
fn copy_dir(from: &Path, to: &Path) -> Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from).with_context(|| format!("reading {}", from.display()))? {
        let entry = entry?;
        let dest = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_dir(&entry.path(), &dest)?;
        } else {
            std::fs::copy(entry.path(), &dest)?;
        }
    }
    Ok(())
}

/// The length of `bytes` gzipped at the best compression (what the budget counts).
fn gzip_len(bytes: &[u8]) -> Result<usize> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    enc.write_all(bytes)?;
    Ok(enc.finish()?.len())
}

/// Build the static site into `dist/` and return its path.
pub(crate) fn dist() -> Result<PathBuf> {
    ensure_wasm_target()?;
    let t0 = Instant::now();
    run(cargo().args([
        "build",
        "--lib",
        "--target",
        WASM_TARGET,
        "--profile",
        "wasm-release",
    ]))?;
    let wasm = target_dir()
        .join(WASM_TARGET)
        .join("wasm-release")
        .join("panelnav.wasm");
    // The built module still has its function names (`wasm-opt` drops them).
    let built_module =
        std::fs::read(&wasm).with_context(|| format!("reading {}", wasm.display()))?;
    match crate::simd_report::simd_report(&built_module) {
        Ok(lines) => {
            for line in lines {
                eprintln!("dist: {line}");
            }
        }
        Err(e) => eprintln!("dist: no simd128 report ({e:#})"),
    }
    let out = root().join("dist");
    if out.exists() {
        std::fs::remove_dir_all(&out)?;
    }
    copy_dir(&root().join("www"), &out)?;
    let pkg = out.join("pkg");
    let mut bindgen = wasm_bindgen_cli_support::Bindgen::new();
    bindgen
        .input_path(&wasm)
        .web(true)?
        .typescript(false)
        .out_name("panelnav")
        .generate(&pkg)
        .context("running wasm-bindgen")?;
    let bg = pkg.join("panelnav_bg.wasm");
    let built = std::fs::read(&bg)?;
    let built_gz = gzip_len(&built)?;
    eprintln!(
        "dist: rustc + wasm-bindgen: {:.2} MB wasm, {:.2} MB gzipped",
        built.len() as f64 / 1e6,
        built_gz as f64 / 1e6
    );
    let optimised = wasm_opt(&bg)?;
    let bytes = std::fs::read(&bg)?;
    let gz = gzip_len(&bytes)?;
    eprintln!(
        "dist: {} ({:.2} MB wasm, {:.2} MB gzipped{}) in {:.0} s",
        out.display(),
        bytes.len() as f64 / 1e6,
        gz as f64 / 1e6,
        if optimised {
            ", after wasm-opt"
        } else {
            ", not optimised"
        },
        t0.elapsed().as_secs_f64()
    );
    if let Some(note) = wasm_budget(gz, optimised, in_ci())? {
        eprintln!("note: {note}");
    }
    Ok(out)
}

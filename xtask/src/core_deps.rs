//! The check that the core builds without GPU, window, browser, CLI or plotting crates: what a
//! library user with `default-features = false` gets.

use crate::workspace::{WASM_TARGET, cargo};
use anyhow::{Context, Result, bail};

/// Crates the core must build without (`cargo tree --no-default-features`).
const NOT_IN_CORE: [&str; 9] = [
    "wgpu",
    "winit",
    "web-sys",
    "wasm-bindgen",
    "clap",
    "anyhow",
    "plotters",
    "pollster",
    "png",
];

/// Fail when the core's dependency tree (natively and for wasm32) holds a GPU, window,
/// browser, CLI or plotting crate.
pub(crate) fn core_has_no_gpu_deps() -> Result<()> {
    for target in [None, Some(WASM_TARGET)] {
        let mut cmd = cargo();
        cmd.args([
            "tree",
            "-p",
            "panelnav",
            "--no-default-features",
            "-e",
            "normal",
            "--prefix",
            "none",
        ]);
        if let Some(t) = target {
            cmd.args(["--target", t]);
        }
        let out = cmd.output().context("run cargo tree")?;
        if !out.status.success() {
            bail!(
                "cargo tree failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        let tree = String::from_utf8_lossy(&out.stdout);
        for line in tree.lines() {
            let name = line.split_whitespace().next().unwrap_or("");
            if NOT_IN_CORE.contains(&name) {
                bail!(
                    "the core depends on {name} ({}); gate it behind a feature",
                    target.unwrap_or("native")
                );
            }
        }
    }
    Ok(())
}

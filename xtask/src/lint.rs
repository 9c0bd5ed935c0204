//! Clippy as part of the builds: with `clippy-driver` as the rustc of the workspace's own
//! crates (`RUSTC_WORKSPACE_WRAPPER`, as `cargo clippy` does it), a `cargo build` or
//! `cargo test` lints every target it compiles, with `-D warnings`, and still produces the
//! artifacts. CI then needs no separate check builds for clippy: the native lints come with
//! the test build, the wasm32 lints with the wasm build.
//!
//! Cargo counts the wrapper in its fingerprints, so every cargo step of one `cargo xtask test`
//! runs with it (see [`crate::workspace::cargo`]) or it would compile the workspace again.

use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

/// How to install clippy.
const RUSTUP_CLIPPY: &str = "rustup component add clippy";

/// The `clippy-driver` of the toolchain running xtask, once lint builds are on.
static DRIVER: OnceLock<PathBuf> = OnceLock::new();

/// Lint every later cargo build of this process (see the module docs).
pub(crate) fn lint_builds() -> Result<()> {
    let driver = find_driver()?;
    // Already on (a second call) with the same driver is fine.
    let _ = DRIVER.set(driver);
    Ok(())
}

/// The environment a linted cargo build needs, when lint builds are on.
pub(crate) fn lint_env() -> Option<[(&'static str, std::ffi::OsString); 2]> {
    let driver = DRIVER.get()?;
    Some([
        ("RUSTC_WORKSPACE_WRAPPER", driver.clone().into_os_string()),
        // What `cargo clippy -- -D warnings` passes on (its separator between arguments).
        (
            "CLIPPY_ARGS",
            "-D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__".into(),
        ),
    ])
}

/// `clippy-driver` beside the cargo running xtask (`$CARGO`), else where rustup says it is.
fn find_driver() -> Result<PathBuf> {
    let exe = format!("clippy-driver{}", std::env::consts::EXE_SUFFIX);
    if let Some(dir) = std::env::var_os("CARGO").map(PathBuf::from) {
        let beside = dir.with_file_name(&exe);
        if beside.exists() {
            return Ok(beside);
        }
    }
    let out = Command::new("rustup")
        .args(["which", "clippy-driver"])
        .output()
        .with_context(|| format!("finding clippy-driver (install it with `{RUSTUP_CLIPPY}`)"))?;
    let path = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    if !out.status.success() || !path.exists() {
        bail!("clippy-driver not found; install it with `{RUSTUP_CLIPPY}`");
    }
    Ok(path)
}

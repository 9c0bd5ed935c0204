//! The workspace and its tools: where the root is, how cargo and other commands are run, and
//! the wasm target being there.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The target triple the demo is built for.
pub(crate) const WASM_TARGET: &str = "wasm32-unknown-unknown";

/// The workspace root, found at run time (a path baked in at compile time goes stale when the
/// target directory is copied or moved): the nearest directory at or above the current one whose
/// `Cargo.toml` has a `[workspace]` table, else what `cargo locate-project --workspace` says,
/// else the current directory.
pub(crate) fn root() -> PathBuf {
    static ROOT: OnceLock<PathBuf> = OnceLock::new();
    ROOT.get_or_init(|| {
        find_root().unwrap_or_else(|e| {
            eprintln!("note: {e:#}; using the current directory as the workspace root");
            PathBuf::from(".")
        })
    })
    .clone()
}

/// The workspace root, or why it could not be found (see [`root`]).
fn find_root() -> Result<PathBuf> {
    let cwd = std::env::current_dir().context("reading the current directory")?;
    if let Some(dir) = workspace_at_or_above(&cwd) {
        return Ok(dir);
    }
    let out = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(["locate-project", "--workspace", "--message-format", "plain"])
        .output()
        .context("running cargo locate-project")?;
    if !out.status.success() {
        bail!(
            "no Cargo.toml with [workspace] at or above {} and cargo locate-project failed",
            cwd.display()
        );
    }
    let manifest = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    manifest
        .parent()
        .map(Path::to_path_buf)
        .with_context(|| format!("cargo locate-project gave '{}'", manifest.display()))
}

/// The nearest directory at or above `start` whose `Cargo.toml` declares a workspace.
fn workspace_at_or_above(start: &Path) -> Option<PathBuf> {
    start
        .ancestors()
        .find(|dir| {
            std::fs::read_to_string(dir.join("Cargo.toml"))
                .is_ok_and(|text| text.lines().any(|l| l.trim() == "[workspace]"))
        })
        .map(Path::to_path_buf)
}

/// Where cargo puts its builds: `CARGO_TARGET_DIR` when set (relative to the workspace, as
/// cargo reads it), else `target/`.
pub(crate) fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(|d| root().join(d))
        .unwrap_or_else(|| root().join("target"))
}

/// Whether this runs in CI (`CI=true` or `CI=1`), where a missing tool is an error, not a note.
pub(crate) fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}

/// A `cargo` command (the one running xtask, via `$CARGO`) in the workspace root; its builds
/// lint as they compile once [`crate::lint::lint_builds`] is on.
pub(crate) fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(root());
    if let Some(env) = crate::lint::lint_env() {
        c.envs(env);
    }
    c
}

/// Run `cmd`, echoing it first; fail when it cannot start or exits unsuccessfully.
pub(crate) fn run(cmd: &mut Command) -> Result<()> {
    eprintln!("+ {cmd:?}");
    let status = cmd.status().with_context(|| format!("starting {cmd:?}"))?;
    if !status.success() {
        bail!("{cmd:?} failed with {status}");
    }
    Ok(())
}

/// Add the wasm target with rustup when it is missing (without rustup, assume it is there).
pub(crate) fn ensure_wasm_target() -> Result<()> {
    let out = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output();
    match out {
        Ok(o)
            if String::from_utf8_lossy(&o.stdout)
                .lines()
                .any(|l| l.trim() == WASM_TARGET) =>
        {
            Ok(())
        }
        Ok(_) => run(Command::new("rustup").args(["target", "add", WASM_TARGET])),
        Err(_) => {
            eprintln!("note: rustup not found; assuming the {WASM_TARGET} target is installed");
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_workspace_root_is_found_from_a_subdirectory_at_run_time() {
        let base = std::env::temp_dir().join(format!("xtask-root-{}", std::process::id()));
        let member = base.join("ws").join("member").join("src");
        std::fs::create_dir_all(&member).expect("temp dirs");
        std::fs::write(
            base.join("ws").join("Cargo.toml"),
            "[package]\nname = \"a\"\n\n[workspace]\nmembers = [\".\"]\n",
        )
        .expect("workspace manifest");
        std::fs::write(
            base.join("ws").join("member").join("Cargo.toml"),
            "[package]\nname = \"b\"\n",
        )
        .expect("member manifest");
        assert_eq!(workspace_at_or_above(&member), Some(base.join("ws")));
        assert_eq!(
            workspace_at_or_above(&base.join("ws")),
            Some(base.join("ws"))
        );
        std::fs::remove_dir_all(&base).ok();
    }
}

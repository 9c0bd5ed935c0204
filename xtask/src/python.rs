//! The Python package's step of `cargo xtask test`: a virtual environment under the target
//! directory with maturin, numpy and pytest; the extension (`python/`) built into it with
//! the dev profile in the test build's target directory, so the dependencies it shares with
//! the test build compile once; then pytest on `python/tests`, the parity tests comparing
//! with the `panelnav` binary the test build made.

use crate::workspace::{root, run, target_dir};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What the virtual environment needs (maturin sets PyO3's extension-module build from 1.9.4).
const PACKAGES: [&str; 3] = ["maturin>=1.9.4,<2", "numpy", "pytest"];

/// How to get Python with venv on Debian.
pub(crate) const APT_PYTHON: &str = "apt-get install -y python3 python3-venv";

/// How the step ended when it could run.
pub(crate) enum PythonRun {
    /// Built and tested.
    Tested,
    /// No Python 3 with venv here: why, and how to get it.
    Missing(String),
}

/// Build the extension into the virtual environment and run pytest (see the module docs).
pub(crate) fn python_tests(cli: &Path) -> Result<PythonRun> {
    let venv = target_dir().join("python-venv");
    let python = venv.join("bin").join("python");
    if !python.exists() {
        let made = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status();
        match made {
            Ok(s) if s.success() => {}
            Ok(_) | Err(_) => {
                return Ok(PythonRun::Missing(format!(
                    "python3 -m venv failed; install Python with `{APT_PYTHON}`"
                )));
            }
        }
    }
    // Install the packages once: a second run finds them importable.
    let have = Command::new(&python)
        .args(["-c", "import numpy, pytest, maturin"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        run(Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
            ])
            .args(PACKAGES))
        .context("installing maturin, numpy and pytest into the virtual environment")?;
    }
    let bin: PathBuf = venv.join("bin");
    let path = std::env::join_paths(std::iter::once(bin.clone()).chain(std::env::split_paths(
        &std::env::var_os("PATH").unwrap_or_default(),
    )))
    .context("building PATH for the virtual environment")?;
    let mut develop = Command::new(bin.join("maturin"));
    develop
        .current_dir(root())
        .args(["develop", "--quiet", "--manifest-path", "python/Cargo.toml"])
        .env("VIRTUAL_ENV", &venv)
        .env("PATH", &path)
        .env("CARGO_TARGET_DIR", target_dir());
    // The extension is linted as it builds, as the rest of the workspace is.
    if let Some(env) = crate::lint::lint_env() {
        develop.envs(env);
    }
    run(&mut develop).context("building the Python extension (maturin develop)")?;
    run(Command::new(&python)
        .current_dir(root())
        .args(["-m", "pytest", "-q", "python"])
        .env("PANELNAV_CLI", cli))
    .context("the Python package's tests")?;
    Ok(PythonRun::Tested)
}

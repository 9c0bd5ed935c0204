"""Shared fixtures: the `panelnav` command line the parity tests compare with."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> str:
    """The panelnav binary: $PANELNAV_CLI, else one this checkout built, else built now
    (`cargo build --release`, a few minutes the first time)."""
    given = os.environ.get("PANELNAV_CLI")
    if given:
        return given
    for profile in ("release", "debug"):
        exe = ROOT / "target" / profile / "panelnav"
        if exe.exists():
            return str(exe)
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.fail("no panelnav binary: set PANELNAV_CLI or install cargo to build it")
    subprocess.run([cargo, "build", "--release", "--bin", "panelnav"], cwd=ROOT, check=True)
    return str(ROOT / "target" / "release" / "panelnav")

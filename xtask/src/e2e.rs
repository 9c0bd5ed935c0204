//! The browser end-to-end test: Chromium driven by tests/e2e/browser.mjs (playwright-core).

use crate::workspace::{root, run};
use anyhow::Result;
use std::path::Path;
use std::process::Command;

/// How to install the browser the e2e test needs.
pub(crate) const APT_BROWSER: &str = "apt-get install -y --no-install-recommends chromium";

/// The Chromium binary to drive: `$CHROMIUM`, else the first one installed at a usual path.
pub(crate) fn chromium() -> Option<String> {
    if let Ok(p) = std::env::var("CHROMIUM") {
        return Some(p);
    }
    [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ]
    .iter()
    .find(|p| Path::new(p).exists())
    .map(|p| p.to_string())
}

/// Run the e2e test against the site at `url` in `mode` (webgpu or webgl2) with `browser`;
/// `backend_only` skips the checks no backend can change (another run has them).
pub(crate) fn e2e(url: &str, mode: &str, browser: &str, backend_only: bool) -> Result<()> {
    let dir = root().join("tests").join("e2e");
    // A package the lock gained since the last install (axe-core) installs it afresh too.
    let modules = dir.join("node_modules");
    if !["playwright-core", "@axe-core/playwright"]
        .iter()
        .all(|p| modules.join(p).exists())
    {
        run(Command::new("npm")
            .args(["ci", "--no-audit", "--no-fund"])
            .current_dir(&dir))?;
    }
    let mut node = Command::new("node");
    node.arg("browser.mjs").args([url, mode, browser]);
    if backend_only {
        node.arg("--backend-only");
    }
    run(node.current_dir(&dir))
}

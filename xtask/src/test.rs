//! `cargo xtask test`: every check CI runs, one step after another, then a summary.

use crate::core_deps::core_has_no_gpu_deps;
use crate::dist::dist;
use crate::e2e::{APT_BROWSER, chromium, e2e};
use crate::serve::serve_in_background;
use crate::workspace::{WASM_TARGET, cargo, ensure_wasm_target, in_ci, run};
use anyhow::{Result, bail};
use std::process::Command;
use std::time::Instant;

/// How to install the GPU drivers the snapshot tests need.
const APT_GPU: &str = "apt-get install -y --no-install-recommends mesa-vulkan-drivers libvulkan1";

/// How one step ended.
enum Outcome {
    Pass,
    Fail(String),
    Skipped(String),
}

/// Run every step, print the summary and fail when any step failed.
pub(crate) fn test() -> Result<()> {
    let t0 = Instant::now();
    let mut results: Vec<(String, Outcome, f64)> = Vec::new();
    let mut step = |name: &str, f: &mut dyn FnMut() -> Result<Outcome>| {
        let t = Instant::now();
        let outcome = f().unwrap_or_else(|e| Outcome::Fail(format!("{e:#}")));
        results.push((name.to_string(), outcome, t.elapsed().as_secs_f64()));
    };
    step("rustfmt", &mut || {
        run(cargo().args(["fmt", "--all", "--check"])).map(|_| Outcome::Pass)
    });
    step("clippy (native)", &mut || {
        run(cargo().args([
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ]))
        .map(|_| Outcome::Pass)
    });
    step("clippy (wasm32)", &mut || {
        ensure_wasm_target()?;
        run(cargo().args([
            "clippy",
            "--lib",
            "--target",
            WASM_TARGET,
            "--",
            "-D",
            "warnings",
        ]))
        .map(|_| Outcome::Pass)
    });
    step("gpu adapter", &mut || {
        let out = cargo().args(["run", "--quiet", "--", "adapter"]).output()?;
        let text = String::from_utf8_lossy(&out.stdout).trim().to_string();
        if out.status.success() {
            eprintln!("adapter: {text}");
            Ok(Outcome::Pass)
        } else if in_ci() {
            Ok(Outcome::Fail(format!(
                "no GPU adapter; install with `{APT_GPU}`"
            )))
        } else {
            Ok(Outcome::Skipped(format!(
                "no GPU adapter (snapshot tests skip); install with `{APT_GPU}`"
            )))
        }
    });
    // The core's tests run once, built without the renderer, the window or the web entry;
    // the full build then runs what needs those features (targets with `required-features`
    // and the library's own unit tests).
    step("core without GPU deps", &mut || {
        core_has_no_gpu_deps()?;
        run(cargo().args(["test", "--workspace", "--no-default-features"])).map(|_| Outcome::Pass)
    });
    step("cargo test (render, cli)", &mut || {
        run(cargo().args([
            "test",
            "--lib",
            "--bins",
            "--test",
            "render_snapshots",
            "--test",
            "cli",
        ]))
        .map(|_| Outcome::Pass)
    });
    let mut site = None;
    step("dist (wasm build)", &mut || {
        site = Some(dist()?);
        Ok(Outcome::Pass)
    });
    let browser = chromium();
    let node_ok = Command::new("node").arg("--version").output().is_ok();
    match (&site, &browser, node_ok) {
        (Some(dir), Some(browser), true) => {
            let port = serve_in_background(dir.clone(), 0)?;
            let url = format!("http://127.0.0.1:{port}/");
            for mode in ["webgpu", "webgl2"] {
                step(&format!("browser e2e ({mode})"), &mut || {
                    e2e(&url, mode, browser).map(|_| Outcome::Pass)
                });
            }
        }
        _ => {
            let why = if site.is_none() {
                "the dist build failed".to_string()
            } else if browser.is_none() {
                format!("no Chromium; install with `{APT_BROWSER}`")
            } else {
                "no node; install Node.js (apt-get install nodejs npm)".to_string()
            };
            for mode in ["webgpu", "webgl2"] {
                let outcome = if in_ci() || site.is_none() {
                    Outcome::Fail(why.clone())
                } else {
                    Outcome::Skipped(why.clone())
                };
                results.push((format!("browser e2e ({mode})"), outcome, 0.0));
            }
        }
    }
    println!(
        "\n== cargo xtask test summary ({:.0} s) ==",
        t0.elapsed().as_secs_f64()
    );
    let mut failed = 0;
    for (name, outcome, secs) in &results {
        match outcome {
            Outcome::Pass => println!("  PASS     {name} ({secs:.0} s)"),
            Outcome::Skipped(why) => println!("  SKIPPED  {name}: {why}"),
            Outcome::Fail(why) => {
                failed += 1;
                println!("  FAIL     {name}: {why}");
            }
        }
    }
    if failed > 0 {
        bail!("{failed} step(s) failed");
    }
    Ok(())
}

//! `cargo xtask test`: every check CI runs, one step after another, then a summary.

use crate::core_deps::core_has_no_gpu_deps;
use crate::dist::dist;
use crate::e2e::{APT_BROWSER, chromium, e2e};
use crate::lint::lint_builds;
use crate::python::{PythonRun, python_tests};
use crate::serve::serve_in_background;
use crate::workspace::{cargo, in_ci, run, target_dir};
use anyhow::{Context, Result, bail};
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

/// CPU seconds (user + system) the finished child processes of xtask have used so far, where
/// the system says (`/proc/self/stat` on Linux): a step's CPU time does not depend on what else
/// the machine runs, its wall time does.
fn children_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which may hold spaces) start at state, field 3.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // cutime and cstime are fields 16 and 17, in clock ticks (100 per second on Linux).
    let ticks: f64 = fields.get(13)?.parse::<f64>().ok()? + fields.get(14)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Run every step, print the summary and fail when any step failed.
pub(crate) fn test() -> Result<()> {
    let t0 = Instant::now();
    let cpu0 = children_cpu_s();
    let mut results: Vec<(String, Outcome, f64, Option<f64>)> = Vec::new();
    let mut step = |name: &str, f: &mut dyn FnMut() -> Result<Outcome>| {
        let (t, cpu) = (Instant::now(), children_cpu_s());
        let outcome = f().unwrap_or_else(|e| Outcome::Fail(format!("{e:#}")));
        let cpu = cpu.zip(children_cpu_s()).map(|(a, b)| b - a);
        results.push((name.to_string(), outcome, t.elapsed().as_secs_f64(), cpu));
    };
    step("rustfmt", &mut || {
        run(cargo().args(["fmt", "--all", "--check"]))?;
        run(cargo().args(["fmt", "--check", "--manifest-path", "python/Cargo.toml"]))
            .map(|_| Outcome::Pass)
    });
    // One native compile of everything, linted as it builds (see `lint`): the library and
    // its unit tests, the binary, the test binaries, the examples; then xtask's own tests.
    // Each package alone: built together, their shared dependencies' features would unify
    // differently from `cargo xtask` and `cargo run`, and xtask's dependencies (the whole
    // wasm-bindgen stack) would compile a second time.
    step("build + clippy (native)", &mut || {
        lint_builds()?;
        run(cargo().args(["test", "-p", "panelnav", "--no-run"]))?;
        run(cargo().args(["test", "-p", "xtask", "--no-run"])).map(|_| Outcome::Pass)
    });
    // What a library user with default features off gets: no GPU, window, CLI or plotting
    // crate in the tree (natively and for wasm32). The core's own build without default
    // features is the Python package's (its dependency on panelnav turns them off), so it is
    // compiled once, in that step, and run there by pytest.
    step(
        "core without default features (dependency tree)",
        &mut || core_has_no_gpu_deps().map(|_| Outcome::Pass),
    );
    // The binary the test build made, run as it is: `cargo run` would resolve the
    // dependencies' features without the test build's dev-dependencies and compile again.
    let debug = target_dir().join("debug");
    step("gpu adapter", &mut || {
        let out = Command::new(debug.join("panelnav"))
            .arg("adapter")
            .output()
            .context("running the panelnav binary of the test build")?;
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
    // Every test on the builds above: unit tests, the five test binaries (panel, sim,
    // contracts, cli, render), the doc tests, xtask's; then the examples run.
    step("tests", &mut || {
        run(cargo().args(["test", "-p", "panelnav", "--no-fail-fast"]))?;
        run(cargo().args(["test", "-p", "xtask"]))?;
        let examples = debug.join("examples");
        run(&mut Command::new(examples.join("run_preset")))?;
        run(Command::new(examples.join("seed_sweep")).args(["0", "2"])).map(|_| Outcome::Pass)
    });
    // The Python package: its extension built once (dev profile, the same target directory)
    // on the core without default features, its tests against the binary above.
    step(
        "python package (core without default features: build + pytest)",
        &mut || match python_tests(&debug.join("panelnav"))? {
            PythonRun::Tested => Ok(Outcome::Pass),
            PythonRun::Missing(why) if in_ci() => Ok(Outcome::Fail(why)),
            PythonRun::Missing(why) => Ok(Outcome::Skipped(why)),
        },
    );
    let mut site = None;
    // The wasm build, linted as it builds: clippy for wasm32 comes with it.
    step("dist (wasm build + clippy wasm32)", &mut || {
        site = Some(dist()?);
        Ok(Outcome::Pass)
    });
    let browser = chromium();
    let node_ok = Command::new("node").arg("--version").output().is_ok();
    match (&site, &browser, node_ok) {
        (Some(dir), Some(browser), true) => {
            let port = serve_in_background(dir.clone(), 0)?;
            let url = format!("http://127.0.0.1:{port}/");
            // What no backend can change (parameters, the address, imports, edits, the
            // lessons' simulations, the layout) is checked once, on WebGL2.
            for (mode, backend_only) in [("webgpu", true), ("webgl2", false)] {
                step(&format!("browser e2e ({mode})"), &mut || {
                    e2e(&url, mode, browser, backend_only).map(|_| Outcome::Pass)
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
                results.push((format!("browser e2e ({mode})"), outcome, 0.0, None));
            }
        }
    }
    let cpu = |c: Option<f64>| c.map_or(String::new(), |c| format!(", {c:.0} s CPU"));
    println!(
        "\n== cargo xtask test summary ({:.0} s{}) ==",
        t0.elapsed().as_secs_f64(),
        cpu(cpu0.zip(children_cpu_s()).map(|(a, b)| b - a))
    );
    let mut failed = 0;
    for (name, outcome, secs, step_cpu) in &results {
        match outcome {
            Outcome::Pass => println!("  PASS     {name} ({secs:.0} s{})", cpu(*step_cpu)),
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

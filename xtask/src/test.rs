//! `cargo xtask test`: every check CI runs, then a summary. Two lanes run side by side, as
//! no step of one needs the other's: the build lane (rustfmt, the native build linted as it
//! compiles, the tests on it, the Python package) in this process, and the site lane (the wasm
//! build, then the browser e2e on WebGPU and on WebGL2) in a child (see [`crate::lane`]). The
//! e2e keeps about one core busy with the software renderer, the builds use what is left:
//! run one after the other they took 2359 s on 2 cores, the sum of the two lanes' times.
//! `cargo xtask test --lane build` or `--lane site` runs one lane alone.

use crate::core_deps::core_has_no_gpu_deps;
use crate::dist::dist;
use crate::e2e::{APT_BROWSER, chromium, e2e};
use crate::lane::{Lane, reporting};
use crate::lint::lint_builds;
use crate::python::{PythonRun, python_tests};
use crate::serve::serve_in_background;
use crate::steps::{Outcome, Steps};
use crate::workspace::{cargo, in_ci, run, target_dir};
use anyhow::{Context, Result, bail};
use std::process::Command;

/// How to install the GPU drivers the snapshot tests need.
const APT_GPU: &str = "apt-get install -y --no-install-recommends mesa-vulkan-drivers libvulkan1";

/// The site lane's steps, as its summary names them.
const SITE_STEPS: [&str; 3] = [
    "dist (wasm build + clippy wasm32)",
    "browser e2e (webgpu)",
    "browser e2e (webgl2)",
];

/// Which steps to run: `--lane build`, `--lane site`, or both side by side (no flag).
pub(crate) fn test(args: &[String]) -> Result<()> {
    let lane = match args.iter().position(|a| a == "--lane") {
        Some(i) => Some(
            args.get(i + 1)
                .map(String::as_str)
                .context("--lane needs build or site")?,
        ),
        None => None,
    };
    match lane {
        None => both_lanes(),
        Some("build") => finish(build_lane(Steps::new())),
        Some("site") => finish(site_lane(Steps::new())),
        Some(other) => bail!("--lane {other}: the lanes are build and site"),
    }
}

/// A lane run alone: its summary, or (as a lane's child) its steps as report lines.
fn finish(steps: Steps) -> Result<()> {
    if reporting() {
        for r in &steps.results {
            println!("{}", r.report_line());
        }
        return Ok(());
    }
    steps.finish("cargo xtask test summary")
}

/// Both lanes at once: the site lane in a child process, the build lane here; one summary.
fn both_lanes() -> Result<()> {
    let mut steps = Steps::new();
    let site = Lane::spawn("site", &["test", "--lane", "site"]);
    steps = build_lane(steps);
    match site {
        Ok(lane) => steps.results.extend(lane.join(&SITE_STEPS)),
        Err(e) => {
            for name in SITE_STEPS {
                steps.record(name, Outcome::Fail(format!("{e:#}")));
            }
        }
    }
    steps.finish("cargo xtask test summary")
}

/// rustfmt, the native build linted as it compiles, the tests on it, the Python package.
fn build_lane(mut steps: Steps) -> Steps {
    steps.run("rustfmt", || {
        run(cargo().args(["fmt", "--all", "--check"]))?;
        run(cargo().args(["fmt", "--check", "--manifest-path", "python/Cargo.toml"]))
            .map(|_| Outcome::Pass)
    });
    // One native compile of everything, linted as it builds (see `lint`): the library and
    // its unit tests, the binary, the test binaries, the examples; then xtask's own tests.
    // Each package alone: built together, their shared dependencies' features would unify
    // differently from `cargo xtask` and `cargo run`, and xtask's dependencies (the whole
    // wasm-bindgen stack) would compile a second time.
    steps.run("build + clippy (native)", || {
        lint_builds()?;
        run(cargo().args(["test", "-p", "panelnav", "--no-run"]))?;
        run(cargo().args(["test", "-p", "xtask", "--no-run"])).map(|_| Outcome::Pass)
    });
    // What a library user with default features off gets: no GPU, window, CLI or plotting
    // crate in the tree (natively and for wasm32). The core's own build without default
    // features is the Python package's (its dependency on panelnav turns them off), so it is
    // compiled once, in that step, and run there by pytest.
    steps.run("core without default features (dependency tree)", || {
        core_has_no_gpu_deps().map(|_| Outcome::Pass)
    });
    // The binary the test build made, run as it is: `cargo run` would resolve the
    // dependencies' features without the test build's dev-dependencies and compile again.
    let debug = target_dir().join("debug");
    steps.run("gpu adapter", || {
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
    steps.run("tests", || {
        run(cargo().args(["test", "-p", "panelnav", "--no-fail-fast"]))?;
        run(cargo().args(["test", "-p", "xtask"]))?;
        let examples = debug.join("examples");
        run(&mut Command::new(examples.join("run_preset")))?;
        run(Command::new(examples.join("seed_sweep")).args(["0", "2"])).map(|_| Outcome::Pass)
    });
    // The Python package: its extension built once (dev profile, the same target directory)
    // on the core without default features, its tests against the binary above.
    steps.run(
        "python package (core without default features: build + pytest)",
        || match python_tests(&debug.join("panelnav"))? {
            PythonRun::Tested => Ok(Outcome::Pass),
            PythonRun::Missing(why) if in_ci() => Ok(Outcome::Fail(why)),
            PythonRun::Missing(why) => Ok(Outcome::Skipped(why)),
        },
    );
    steps
}

/// The wasm build (linted as it builds: clippy for wasm32 comes with it), then the browser e2e
/// on WebGPU and on WebGL2 against it. Its builds (the wasm-release profile) lock other
/// directories of the target than the build lane's dev profile, so the lanes never wait on
/// each other.
fn site_lane(mut steps: Steps) -> Steps {
    let mut site = None;
    steps.run(SITE_STEPS[0], || {
        lint_builds()?;
        site = Some(dist()?);
        Ok(Outcome::Pass)
    });
    let browser = chromium();
    let node_ok = Command::new("node").arg("--version").output().is_ok();
    let e2e_steps = [
        (SITE_STEPS[1], "webgpu", true),
        (SITE_STEPS[2], "webgl2", false),
    ];
    match (&site, &browser, node_ok) {
        (Some(dir), Some(browser), true) => {
            let served = serve_in_background(dir.clone(), 0);
            // What no backend can change (parameters, the address, imports, edits, the
            // lessons' simulations, the layout) is checked once, on WebGL2.
            for (name, mode, backend_only) in e2e_steps {
                match &served {
                    Ok(port) => steps.run(name, || {
                        let url = format!("http://127.0.0.1:{port}/");
                        e2e(&url, mode, browser, backend_only).map(|_| Outcome::Pass)
                    }),
                    Err(e) => steps.record(name, Outcome::Fail(format!("serving the site: {e:#}"))),
                }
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
            for (name, _, _) in e2e_steps {
                let outcome = if in_ci() || site.is_none() {
                    Outcome::Fail(why.clone())
                } else {
                    Outcome::Skipped(why.clone())
                };
                steps.record(name, outcome);
            }
        }
    }
    steps
}

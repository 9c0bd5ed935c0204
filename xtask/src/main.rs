//! Project tasks: `cargo xtask dist | serve [--port P] | test | bench`.

use anyhow::{Context, Result, bail};
use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Instant;

mod wasm_check;

const WASM_TARGET: &str = "wasm32-unknown-unknown";
const APT_BROWSER: &str = "apt-get install -y --no-install-recommends chromium";
const APT_GPU: &str = "apt-get install -y --no-install-recommends mesa-vulkan-drivers libvulkan1";

/// The workspace root, found at run time (a path baked in at compile time goes stale when the
/// target directory is copied or moved): the nearest directory at or above the current one whose
/// `Cargo.toml` has a `[workspace]` table, else what `cargo locate-project --workspace` says,
/// else the current directory.
fn root() -> PathBuf {
    static ROOT: OnceLock<PathBuf> = OnceLock::new();
    ROOT.get_or_init(|| {
        find_root().unwrap_or_else(|e| {
            eprintln!("note: {e:#}; using the current directory as the workspace root");
            PathBuf::from(".")
        })
    })
    .clone()
}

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

fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(root());
    c
}

fn run(cmd: &mut Command) -> Result<()> {
    eprintln!("+ {cmd:?}");
    let status = cmd.status().with_context(|| format!("starting {cmd:?}"))?;
    if !status.success() {
        bail!("{cmd:?} failed with {status}");
    }
    Ok(())
}

fn ensure_wasm_target() -> Result<()> {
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

fn gzip_len(bytes: &[u8]) -> Result<usize> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    enc.write_all(bytes)?;
    Ok(enc.finish()?.len())
}

/// Build the static site into `dist/` and return its path.
fn dist() -> Result<PathBuf> {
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
    let wasm = root()
        .join("target")
        .join(WASM_TARGET)
        .join("wasm-release")
        .join("panelnav.wasm");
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
    if Command::new("wasm-opt").arg("--version").output().is_ok() {
        let unoptimised = std::fs::read(&bg)?;
        run(Command::new("wasm-opt")
            .args([
                "-Os",
                "--enable-simd",
                "--enable-bulk-memory",
                "--enable-nontrapping-float-to-int",
                // wasm-bindgen's glue keeps JS values in an externref table: without this the
                // optimiser rewrites it into a funcref table and the page fails at start
                // ("WebAssembly.Table.set(): Argument 1 is invalid for table").
                "--enable-reference-types",
                "--enable-sign-ext",
                "--enable-mutable-globals",
                "--enable-multivalue",
                "-o",
            ])
            .arg(&bg)
            .arg(&bg))?;
        let table = "__wbindgen_externrefs";
        let before = wasm_check::exported_table_type(&unoptimised, table);
        if wasm_check::exported_table_type(&std::fs::read(&bg)?, table) != before {
            eprintln!(
                "note: this wasm-opt broke the export of {table} (binaryen 108 does); shipping \
                 the unoptimised wasm"
            );
            std::fs::write(&bg, &unoptimised)?;
        }
    } else {
        eprintln!(
            "note: wasm-opt not found (apt-get install binaryen); shipping the unoptimised wasm"
        );
    }
    let bytes = std::fs::read(&bg)?;
    eprintln!(
        "dist: {} ({:.2} MB wasm, {:.2} MB gzipped) in {:.0} s",
        out.display(),
        bytes.len() as f64 / 1e6,
        gzip_len(&bytes)? as f64 / 1e6,
        t0.elapsed().as_secs_f64()
    );
    Ok(out)
}

fn mime(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "wasm" => "application/wasm",
        "json" => "application/json",
        "png" => "image/png",
        "svg" => "image/svg+xml",
        _ => "application/octet-stream",
    }
}

fn handle(mut stream: TcpStream, dir: &Path) -> Result<()> {
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut line = String::new();
    reader.read_line(&mut line)?;
    // Drain the headers.
    let mut h = String::new();
    while reader.read_line(&mut h)? > 2 {
        h.clear();
    }
    let path = line.split_whitespace().nth(1).unwrap_or("/");
    let path = path.split(['?', '#']).next().unwrap_or("/");
    let rel = path.trim_start_matches('/');
    let rel = if rel.is_empty() || rel.ends_with('/') {
        format!("{rel}index.html")
    } else {
        rel.to_string()
    };
    let file = dir.join(&rel);
    let safe = !rel.split('/').any(|c| c == "..");
    match std::fs::read(&file) {
        Ok(body) if safe => {
            write!(
                stream,
                "HTTP/1.1 200 OK\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n",
                mime(&file),
                body.len()
            )?;
            stream.write_all(&body)?;
        }
        _ => {
            let body = b"not found";
            write!(
                stream,
                "HTTP/1.1 404 Not Found\r\nContent-Type: text/plain\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                body.len()
            )?;
            stream.write_all(body)?;
        }
    }
    Ok(())
}

/// Serve `dir` on 127.0.0.1:`port` in background threads; returns the bound port.
fn serve_in_background(dir: PathBuf, port: u16) -> Result<u16> {
    let listener = TcpListener::bind(("127.0.0.1", port))
        .with_context(|| format!("binding 127.0.0.1:{port}"))?;
    let port = listener.local_addr()?.port();
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let dir = dir.clone();
            std::thread::spawn(move || {
                if let Err(e) = handle(stream, &dir) {
                    eprintln!("serve: {e}");
                }
            });
        }
    });
    Ok(port)
}

fn chromium() -> Option<String> {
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

enum Outcome {
    Pass,
    Fail(String),
    Skipped(String),
}

fn e2e(url: &str, mode: &str, browser: &str) -> Result<()> {
    let dir = root().join("tests").join("e2e");
    if !dir.join("node_modules").join("playwright-core").exists() {
        run(Command::new("npm")
            .args(["ci", "--no-audit", "--no-fund"])
            .current_dir(&dir))?;
    }
    run(Command::new("node")
        .arg("browser.mjs")
        .args([url, mode, browser])
        .current_dir(&dir))
}

/// Crates the core must build without (`cargo tree --no-default-features`).
const NOT_IN_CORE: [&str; 4] = ["wgpu", "winit", "web-sys", "wasm-bindgen"];

/// Fail when the core's dependency tree (natively and for wasm32) holds a GPU, window or
/// browser crate.
fn core_has_no_gpu_deps() -> Result<()> {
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

fn test() -> Result<()> {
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

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("dist") => {
            dist()?;
        }
        Some("serve") => {
            let port = match args.iter().position(|a| a == "--port") {
                Some(i) => args
                    .get(i + 1)
                    .context("--port needs a number")?
                    .parse()
                    .context("--port needs a number")?,
                None => 8000,
            };
            let dir = dist()?;
            let port = serve_in_background(dir, port)?;
            println!("panelnav demo: http://127.0.0.1:{port}/  (Ctrl-C to stop)");
            loop {
                std::thread::park();
            }
        }
        Some("test") => test()?,
        Some("bench") => run(cargo().args(["run", "--release", "--", "bench", "solve"]))?,
        _ => {
            eprintln!("usage: cargo xtask <dist | serve [--port P] | test | bench>");
            std::process::exit(2);
        }
    }
    Ok(())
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

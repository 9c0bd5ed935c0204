//! Project tasks: `cargo xtask dist | serve [--port P] | test [--lane build|site] | bench`.

use anyhow::{Context, Result};

mod budget;
mod core_deps;
mod dist;
mod e2e;
mod lane;
mod lint;
mod python;
mod serve;
mod simd_report;
mod steps;
mod test;
mod wasm_opt;
mod wasm_tables;
mod workspace;

use workspace::{cargo, run};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("dist") => {
            dist::dist()?;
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
            serve::serve(port)?;
        }
        Some("test") => test::test(&args[1..])?,
        Some("bench") => run(cargo().args(["run", "--release", "--", "bench", "solve"]))?,
        _ => {
            eprintln!(
                "usage: cargo xtask <dist | serve [--port P] | test [--lane build|site] | bench>"
            );
            std::process::exit(2);
        }
    }
    Ok(())
}

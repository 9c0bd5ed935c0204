//! `panelnav`: the command-line front end (thin: the logic lives in the library, which it
//! uses like any other program would).

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use glam::DVec2;
use panelnav::Scenario;
use panelnav::sim::{PlannerKind, presets};
use std::path::PathBuf;

/// `println!` that returns the write's error instead of panicking: a reader that closes the
/// pipe early (`panelnav bench nav --json | head -1`) ends the program quietly (see `main`).
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)?;
    }};
}

/// `print!` as [`out!`] is `println!`: part of a line.
macro_rules! out_part {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*)?;
    }};
}

mod bench;
mod cli;
mod plot;

#[derive(Parser)]
#[command(
    name = "panelnav",
    version,
    about = "Potential-flow robot formation navigation with a real-time panel method"
)]
struct Args {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Print a preset scenario as JSON (no name: list the presets).
    Scenario {
        /// Preset name.
        preset: Option<String>,
    },
    /// Run a scenario headless and print its summary.
    Sim {
        /// Scenario file or preset name.
        scenario: String,
        /// Override the seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Print the summary as one JSON object.
        #[arg(long)]
        json: bool,
        /// Write trajectories and distances (CSV) and plots (PNG) here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Leader planner.
        #[arg(long, default_value = "flow")]
        planner: String,
    },
    /// Evaluate the planning flow (every obstacle known) at points or on a grid, as CSV x,y,u,v,psi.
    Field {
        /// Scenario file or preset name.
        scenario: String,
        /// A point X,Y (repeatable; X may be negative: `--at -0.5,1`).
        #[arg(long = "at", value_name = "X,Y", allow_hyphen_values = true)]
        at: Vec<String>,
        /// A grid NXxNY over --bounds (default: the arena).
        #[arg(long, value_name = "NXxNY")]
        grid: Option<String>,
        /// Grid bounds X0,Y0,X1,Y1 (X0 may be negative).
        #[arg(long, value_name = "X0,Y0,X1,Y1", allow_hyphen_values = true)]
        bounds: Option<String>,
        /// JSON instead of CSV.
        #[arg(long)]
        json: bool,
    },
    /// Render one frame headless with wgpu and write a PNG.
    Render {
        /// Scenario file or preset name.
        scenario: String,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
        /// Image size WxH.
        #[arg(long, default_value = "800x1000")]
        size: String,
        /// Simulate this many seconds first (0 to the scenario's sim.max_time).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        time: f64,
        #[arg(long, help = panelnav::session::Layers::help())]
        layers: Option<String>,
        /// How the field is evaluated: compute or fragment (default: compute where available).
        #[arg(long)]
        path: Option<String>,
        /// Which parts of the flow the field picture sums: sum (default), or freestream, sink,
        /// panels, alone or joined by `+`; coloured and isolined on the sum's scale.
        #[arg(long)]
        parts: Option<String>,
    },
    /// Open the scenario in a window (drag obstacles; `--help` lists the keys).
    #[command(long_about = panelnav::session::Action::keys_help())]
    View {
        /// Scenario file or preset name.
        scenario: String,
        /// Run the APF ghost leader beside the flow leader (the planner comparison).
        #[arg(long)]
        ghost: bool,
    },
    /// Print the GPU adapter headless rendering would use (fails when there is none).
    Adapter,
    /// Benchmarks: `solve` (panel solver), `nav` (flow planner against the APF baseline),
    /// `render`, `accuracy` (panel methods against the exact cylinder flow), `ghost` (the APF
    /// ghost's cost per step).
    Bench {
        /// What to benchmark: solve, nav, render, accuracy or ghost.
        what: String,
        /// Number of random scenarios (nav).
        #[arg(long, default_value_t = 100)]
        count: usize,
        /// First scenario seed (nav).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Hard scenes (nav): concave traps, thin walls, wall spurs; three and five robots.
        #[arg(long, conflicts_with = "dynamic")]
        hard: bool,
        /// Dynamic scenes (nav): moving obstacles, one to seven robots.
        #[arg(long)]
        dynamic: bool,
        /// Laser range noise for every scene (nav; m, one standard deviation; e.g. 0.01).
        #[arg(long)]
        noise: Option<f64>,
        /// Fastest moving obstacle of the dynamic scenes (nav), as a fraction of the leader's
        /// speed cap.
        #[arg(long, default_value_t = panelnav::sim::random::DYNAMIC_SPEED_FRACTION, requires = "dynamic")]
        speed_max: f64,
        /// Formation sizes of the dynamic scenes (nav), one drawn per scene, e.g. 3,5,7
        /// (default: 1 to 7).
        #[arg(long, value_delimiter = ',', requires = "dynamic")]
        robots: Vec<usize>,
        /// Fastest spin of the dynamic scenes' spinning obstacles (nav; rad/s): three in ten
        /// moving obstacles spin, at a rate drawn uniform in +-this.
        #[arg(long, value_name = "RAD_S", default_value_t = panelnav::sim::random::DYNAMIC_SPIN_MAX_RADPS, requires = "dynamic")]
        spin_max: f64,
        /// Also run the flow and APF planners without the safety filter (nav).
        #[arg(long)]
        unfiltered: bool,
        /// Write the scenes where a filtered run had a contact, or flow's formation did not
        /// come home, to this folder as scenario files (nav; replay with `panelnav sim`).
        #[arg(long, value_name = "DIR")]
        scenes_out: Option<PathBuf>,
        /// Frame size WxH (render).
        #[arg(long, default_value = "1280x720")]
        size: String,
        /// One JSON object per line instead of a table (solve, nav, accuracy).
        #[arg(long)]
        json: bool,
    },
}

/// Load a scenario from a file path or a preset name.
pub fn load_scenario(arg: &str) -> Result<Scenario> {
    Scenario::load(arg).with_context(|| format!("loading {arg}"))
}

fn parse_pair(s: &str) -> Result<DVec2> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("'{s}': expected X,Y"))?;
    match v[..] {
        [x, y] if x.is_finite() && y.is_finite() => Ok(DVec2::new(x, y)),
        _ => bail!("'{s}': expected two finite numbers X,Y"),
    }
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // The reader has what it wanted and went away (`| head`): nothing is lost, so no
        // error, as with any Unix filter.
        Err(e) if is_broken_pipe(&e) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {e:?}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Whether `e` is, or was caused by, a write to a pipe whose reader has closed it.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn run() -> Result<()> {
    let args = Args::parse();
    match args.command {
        Cmd::Scenario { preset } => match preset {
            None => {
                for name in presets::names() {
                    out!("{name}");
                }
            }
            Some(name) => out!("{}", presets::preset(&name)?.to_json()),
        },
        Cmd::Sim {
            scenario,
            seed,
            json,
            out,
            planner,
        } => {
            let mut sc = load_scenario(&scenario)?;
            if let Some(seed) = seed {
                sc.sim.seed = seed;
            }
            let kind = match planner.as_str() {
                "flow" => PlannerKind::Flow,
                "apf" => PlannerKind::Apf,
                other => bail!("unknown planner '{other}' (flow or apf)"),
            };
            cli::sim(sc, kind, json, out.as_deref())?;
        }
        Cmd::Field {
            scenario,
            at,
            grid,
            bounds,
            json,
        } => {
            let sc = load_scenario(&scenario)?;
            let points: Vec<DVec2> = at.iter().map(|s| parse_pair(s)).collect::<Result<_>>()?;
            cli::field(&sc, points, grid.as_deref(), bounds.as_deref(), json)?;
        }
        Cmd::Render {
            scenario,
            out,
            size,
            time,
            layers,
            path,
            parts,
        } => {
            let sc = load_scenario(&scenario)?;
            cli::render(
                sc,
                &out,
                &size,
                time,
                layers.as_deref(),
                path.as_deref(),
                parts.as_deref(),
            )?;
        }
        Cmd::View { scenario, ghost } => {
            panelnav::viewer::run_with(load_scenario(&scenario)?, ghost)?
        }
        Cmd::Adapter => {
            let gpu = pollster::block_on(panelnav::render::headless::HeadlessGpu::new())?;
            out!("{}", gpu.adapter);
        }
        Cmd::Bench {
            what,
            count,
            seed,
            hard,
            dynamic,
            noise,
            speed_max,
            robots,
            spin_max,
            unfiltered,
            scenes_out,
            size,
            json,
        } => match what.as_str() {
            "solve" => bench::solve::run(json)?,
            "nav" => {
                let scenes = match (hard, dynamic) {
                    (true, _) => bench::nav::Scenes::Hard,
                    (_, true) => bench::nav::Scenes::Dynamic,
                    _ => bench::nav::Scenes::Easy,
                };
                let options = bench::nav::NavOptions {
                    noise,
                    dynamic: panelnav::sim::random::DynamicScenes {
                        speed_max,
                        robots,
                        spin_max_radps: spin_max,
                    },
                    unfiltered,
                    scenes_out,
                };
                bench::nav::run(count, seed, scenes, &options, json)?
            }
            "render" => {
                let (w, h) = cli::parse_image_size(&size)?;
                bench::render::run(w, h)?
            }
            "accuracy" => bench::accuracy::run(json)?,
            "ghost" => bench::ghost::run()?,
            other => bail!("unknown benchmark '{other}' (solve, nav, render, accuracy or ghost)"),
        },
    }
    Ok(())
}

/// Wall clock for timing re-plans (the library never reads one itself).
pub fn wall_ms() -> f64 {
    use std::sync::OnceLock;
    static START: OnceLock<std::time::Instant> = OnceLock::new();
    START
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_secs_f64()
        * 1e3
}

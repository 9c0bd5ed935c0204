//! PNG plots in the style of the paper's Fig. 4: (a) robot paths with the formation drawn at a
//! few instants, (b) inter-agent distances against time with the desired values.

use anyhow::{Result, anyhow};
use panelnav::Simulation;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

const FONT: &str = "sans-serif";
const ROBOT_COLORS: [RGBColor; 6] = [
    RGBColor(220, 60, 40),
    RGBColor(230, 150, 20),
    RGBColor(40, 120, 200),
    RGBColor(60, 160, 80),
    RGBColor(140, 80, 180),
    RGBColor(100, 100, 100),
];

fn fonts() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT)
            .is_ok()
    });
    ok.then_some(())
        .ok_or_else(|| anyhow!("could not load the plot font"))
}

fn plot_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plotting: {e}")
}

/// Fig. 4(a): paths, obstacles, target and the formation at `snapshots` instants.
pub fn paths_png(path: &Path, sim: &Simulation, snapshots: usize) -> Result<()> {
    fonts()?;
    let sc = sim.scenario();
    let (lo, hi) = (sc.arena.min.0, sc.arena.max.0);
    let size = hi - lo;
    let height = 900u32;
    let width = ((height as f64 - 80.0) * size.x / size.y + 120.0) as u32;
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{}: robot paths", sc.name), (FONT, 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(lo.x..hi.x, lo.y..hi.y)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(plot_err)?;
    for o in &sc.obstacles {
        let pts: Vec<(f64, f64)> = o.shape().outline(64).iter().map(|p| (p.x, p.y)).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                pts,
                RGBColor(90, 90, 100).filled(),
            )))
            .map_err(plot_err)?;
    }
    let log = sim.log();
    if !log.is_empty() {
        let step = (log.len() / snapshots.max(1)).max(1);
        for rec in log.iter().step_by(step) {
            for &(i, j, _) in &sc.formation.distances {
                let (a, b) = (rec.poses[i], rec.poses[j]);
                chart
                    .draw_series(LineSeries::new(
                        [(a[0], a[1]), (b[0], b[1])],
                        BLACK.mix(0.5).stroke_width(1),
                    ))
                    .map_err(plot_err)?;
            }
        }
        for r in 0..sc.robots.len() {
            let color = ROBOT_COLORS[r % ROBOT_COLORS.len()];
            let name = if r == 0 {
                "leader".to_string()
            } else {
                format!("follower {r}")
            };
            chart
                .draw_series(LineSeries::new(
                    log.iter().map(|rec| (rec.poses[r][0], rec.poses[r][1])),
                    color.stroke_width(2),
                ))
                .map_err(plot_err)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
    }
    let t = sc.target.0;
    chart
        .draw_series(std::iter::once(Circle::new(
            (t.x, t.y),
            6,
            RGBColor(40, 170, 90).filled(),
        )))
        .map_err(plot_err)?
        .label("target")
        .legend(|(x, y)| Circle::new((x + 9, y), 5, RGBColor(40, 170, 90).filled()));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(plot_err)?;
    root.present().map_err(plot_err)
}

/// Fig. 4(b): each formation side against time, with its desired value dashed.
pub fn distances_png(path: &Path, sim: &Simulation) -> Result<()> {
    fonts()?;
    let sc = sim.scenario();
    let log = sim.log();
    let t_end = log.last().map_or(1.0, |r| r.time_s).max(1e-3);
    let d_max = log
        .iter()
        .flat_map(|r| r.distances_m.iter().copied())
        .chain(sc.formation.distances.iter().map(|d| d.2))
        .fold(0.1f64, f64::max)
        * 1.15;
    let root = BitMapBackend::new(path, (1000, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{}: inter-agent distances", sc.name), (FONT, 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, 0.0..d_max)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("distance (m)")
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(plot_err)?;
    for (k, &(i, j, want)) in sc.formation.distances.iter().enumerate() {
        let color = ROBOT_COLORS[(k + 2) % ROBOT_COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                log.iter().map(|r| (r.time_s, r.distances_m[k])),
                color.stroke_width(2),
            ))
            .map_err(plot_err)?
            .label(format!("d{i}{j}"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, want), (t_end, want)],
                8,
                6,
                color.mix(0.7).stroke_width(1),
            ))
            .map_err(plot_err)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(plot_err)?;
    root.present().map_err(plot_err)
}

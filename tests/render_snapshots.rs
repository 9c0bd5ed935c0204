//! Headless GPU snapshots against reference PNGs in `tests/snapshots/`.
//!
//! Tolerance: a pixel differs when any channel is off by more than 16/255; a snapshot fails when
//! more than 1 % of its pixels differ. A missing reference fails; `UPDATE_SNAPSHOTS=1` writes
//! references instead. On failure `NAME.actual.png` and `NAME.diff.png` are written beside the
//! reference. Without a GPU adapter the tests fail when `CI=true` and skip (loudly) otherwise.

use panelnav::render::headless::{HeadlessGpu, Image};
use panelnav::render::scene::{Frame, Layers, predicted_path};
use panelnav::sim::{PlannerKind, Simulation, presets};
use std::path::PathBuf;

const CHANNEL_TOLERANCE: u8 = 16;
const MAX_DIFFERING_FRACTION: f64 = 0.01;

fn gpu() -> Option<HeadlessGpu> {
    match pollster::block_on(HeadlessGpu::new()) {
        Ok(g) => Some(g),
        Err(e) if std::env::var("CI").is_ok_and(|v| v == "true") => {
            panic!("CI=true and no GPU adapter: {e}")
        }
        Err(e) => {
            eprintln!("SKIPPED: no GPU adapter ({e})");
            None
        }
    }
}

fn snapshot_path(name: &str, suffix: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("snapshots")
        .join(format!("{name}{suffix}.png"))
}

fn compare(name: &str, actual: &Image) {
    let reference = snapshot_path(name, "");
    if std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| v == "1") {
        actual.save_png(&reference).expect("write reference");
        eprintln!("updated {}", reference.display());
        return;
    }
    let expected = Image::load_png(&reference).unwrap_or_else(|e| {
        actual.save_png(&snapshot_path(name, ".actual")).ok();
        panic!(
            "missing or unreadable reference {} ({e}); run with UPDATE_SNAPSHOTS=1 to create it",
            reference.display()
        )
    });
    assert_eq!(
        (expected.width, expected.height),
        (actual.width, actual.height),
        "{name}: size differs from the reference"
    );
    let mut diff = actual.clone();
    let mut differing = 0usize;
    for (i, (a, e)) in actual
        .rgba
        .chunks_exact(4)
        .zip(expected.rgba.chunks_exact(4))
        .enumerate()
    {
        let off = (0..3).map(|k| a[k].abs_diff(e[k])).max().unwrap_or(0);
        let px = &mut diff.rgba[4 * i..4 * i + 4];
        if off > CHANNEL_TOLERANCE {
            differing += 1;
            px.copy_from_slice(&[255, 0, 255, 255]);
        } else {
            px.copy_from_slice(&[a[0] / 4, a[1] / 4, a[2] / 4, 255]);
        }
    }
    let fraction = differing as f64 / (actual.width * actual.height) as f64;
    if fraction > MAX_DIFFERING_FRACTION {
        actual.save_png(&snapshot_path(name, ".actual")).ok();
        diff.save_png(&snapshot_path(name, ".diff")).ok();
        panic!(
            "{name}: {:.2} % of pixels differ by more than {CHANNEL_TOLERANCE}/255 (allowed {:.2} %); see {}",
            fraction * 100.0,
            MAX_DIFFERING_FRACTION * 100.0,
            snapshot_path(name, ".diff").display()
        );
    }
}

fn render_preset(gpu: &HeadlessGpu, preset: &str, time_s: f64, size: (u32, u32)) -> Image {
    let mut sim = Simulation::new(presets::preset(preset).unwrap(), PlannerKind::Flow).unwrap();
    let steps = (time_s / sim.scenario().sim.dt).round() as u64;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let frame = Frame::from_simulation(&sim, predicted_path(&sim));
    gpu.render(&frame, size.0, size.1, &Layers::default())
        .expect("render")
}

#[test]
fn snapshot_paper_fig4_start() {
    let Some(gpu) = gpu() else { return };
    let img = render_preset(&gpu, "paper-fig4", 0.0, (240, 320));
    compare("paper-fig4-start", &img);
}

#[test]
fn snapshot_paper_fig3_laser_mid_run() {
    let Some(gpu) = gpu() else { return };
    let img = render_preset(&gpu, "paper-fig3", 25.0, (240, 320));
    compare("paper-fig3-25s", &img);
}

#[test]
fn rendered_frame_is_not_blank_and_shows_the_obstacle() {
    let Some(gpu) = gpu() else { return };
    let img = render_preset(&gpu, "paper-fig4", 0.0, (120, 160));
    let luma: Vec<f64> = img
        .rgba
        .chunks_exact(4)
        .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
        .collect();
    let mean = luma.iter().sum::<f64>() / luma.len() as f64;
    let var = luma.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / luma.len() as f64;
    assert!(
        var.sqrt() > 10.0,
        "frame looks blank (luma std {:.1})",
        var.sqrt()
    );
    // The polygon obstacle's centre (1.15, 1.35) is drawn in the obstacle colour.
    let sim = Simulation::new(presets::preset("paper-fig4").unwrap(), PlannerKind::Flow).unwrap();
    let frame = Frame::from_simulation(&sim, Vec::new());
    let view = panelnav::render::headless::frame_view(&frame, 120, 160);
    let px = view.pixel_from_world(glam::DVec2::new(1.15, 1.35));
    let i = (px.y as usize * 120 + px.x as usize) * 4;
    assert!(
        img.rgba[i] < 60 && img.rgba[i + 1] < 60 && img.rgba[i + 2] < 70,
        "obstacle pixel {:?}",
        &img.rgba[i..i + 4]
    );
}

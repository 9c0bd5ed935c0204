//! Headless GPU snapshots against reference PNGs in `tests/snapshots/`.
//!
//! Tolerance: a pixel differs when any channel is off by more than 16/255; a snapshot fails when
//! more than 1 % of its pixels differ. A missing reference fails; `UPDATE_SNAPSHOTS=1` writes
//! references instead. On failure `NAME.actual.png` and `NAME.diff.png` are written beside the
//! reference. Without a GPU adapter the tests fail when `CI=true` and skip (loudly) otherwise.

use glam::DVec2;
use panelnav::panel::Method;
use panelnav::render::FieldPath;
use panelnav::render::headless::{HeadlessGpu, Image, frame_view};
use panelnav::render::scene::{Frame, Layer, Layers};
use panelnav::sim::{PlannerKind, Simulation, presets};
use std::path::PathBuf;

const CHANNEL_TOLERANCE: u8 = 16;

/// Whether `p` is clear of the bodies (8 cm) and the sink (25 cm), where f32 on the GPU and
/// f64 on the CPU may part by more than the field tolerance.
fn away_from_singularities(flow: &panelnav::panel::Flow, p: DVec2) -> bool {
    let near_body = flow
        .bodies
        .iter()
        .any(|b| panelnav::geometry::signed_distance(&b.contour, p) < 0.08);
    let near_sink = flow.sink.is_some_and(|s| s.position.distance(p) < 0.25);
    !near_body && !near_sink
}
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

fn simulated(preset: &str, time_s: f64) -> Simulation {
    let mut sim = Simulation::new(presets::preset(preset).unwrap(), PlannerKind::Flow).unwrap();
    let steps = (time_s / sim.scenario().sim.dt).round() as u64;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

fn render_preset(gpu: &HeadlessGpu, preset: &str, time_s: f64, size: (u32, u32)) -> Image {
    render_with(gpu, preset, time_s, size, &Layers::default(), gpu.best_path)
}

fn render_with(
    gpu: &HeadlessGpu,
    preset: &str,
    time_s: f64,
    size: (u32, u32),
    layers: &Layers,
    path: FieldPath,
) -> Image {
    let sim = simulated(preset, time_s);
    let predicted = sim.predicted_path();
    let frame = Frame::from_simulation(&sim, &predicted);
    gpu.render(&frame, size.0, size.1, layers, path)
        .expect("render")
}

#[test]
fn snapshot_fragment_path_corridor() {
    let Some(gpu) = gpu() else { return };
    let img = render_with(
        &gpu,
        "corridor",
        30.0,
        (240, 320),
        &Layers::default(),
        FieldPath::Fragment,
    );
    compare("corridor-30s-fragment", &img);
}

#[test]
fn snapshot_field_only_u_trap() {
    let Some(gpu) = gpu() else { return };
    let layers = Layers::default()
        .without(Layer::Laser)
        .without(Layer::Robots)
        .without(Layer::Trails)
        .without(Layer::Path);
    let img = render_with(&gpu, "u-trap", 10.0, (240, 320), &layers, gpu.best_path);
    compare("u-trap-10s-field", &img);
}

/// The field read back from both GPU paths matches the CPU evaluation: velocity within 1e-3 of
/// (local speed + freestream speed; the latter covers the f16 storage of near-zero values) and
/// stream-function phase within 2e-3 of a spacing, at texels farther than 8 cm from every body
/// and 0.25 m from the sink (the singular points).
#[test]
fn gpu_field_matches_cpu_on_both_paths() {
    let Some(gpu) = gpu() else { return };
    for method in [Method::LinearVortex, Method::SourceVortex] {
        let mut sc = presets::preset("cluttered").unwrap();
        sc.sensor.known_map = true;
        sc.flow.method = method;
        println!("{}:", method.name());
        field_matches_cpu(&gpu, sc);
    }
}

fn field_matches_cpu(gpu: &HeadlessGpu, sc: panelnav::sim::scenario::Scenario) {
    let sim = Simulation::new(sc, PlannerKind::Flow).unwrap();
    let frame = Frame::from_simulation(&sim, &[]);
    let (w, h) = (96, 128);
    let view = frame_view(&frame, w, h);
    let flow = sim.flow();
    let spacing = panelnav::render::scene::psi_spacing(
        flow,
        frame.arena.1.y - frame.arena.0.y,
        panelnav::render::scene::ISOLINES_ACROSS_ARENA,
    );
    let u_ref = flow.freestream.length();
    let paths: Vec<FieldPath> = if gpu.best_path == FieldPath::Compute {
        vec![FieldPath::Compute, FieldPath::Fragment]
    } else {
        vec![FieldPath::Fragment]
    };
    for path in paths {
        let texels = gpu.field(&frame, w, h, path).expect("field readback");
        let (mut checked, mut worst_v, mut worst_phase) = (0, 0.0f64, 0.0f64);
        for y in 0..h {
            for x in 0..w {
                let p = view.world_from_pixel(DVec2::new(x as f64 + 0.5, y as f64 + 0.5));
                if !away_from_singularities(flow, p) {
                    continue;
                }
                let (v, psi) = flow.eval(p);
                let t = texels[(y * w + x) as usize];
                let dv = (DVec2::new(t[0] as f64, t[1] as f64) - v).length() / (v.length() + u_ref);
                let phase_cpu = std::f64::consts::TAU * (psi / spacing).rem_euclid(1.0);
                let phase_gpu = (t[3] as f64).atan2(t[2] as f64);
                let dphase = ((phase_gpu - phase_cpu + std::f64::consts::PI)
                    .rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI)
                    .abs()
                    / std::f64::consts::TAU;
                worst_v = worst_v.max(dv);
                worst_phase = worst_phase.max(dphase);
                checked += 1;
            }
        }
        println!(
            "{path:?}: {checked} texels, worst velocity error {worst_v:.2e}, worst phase error {worst_phase:.2e} spacings"
        );
        assert!(checked > 5000, "too few texels checked ({checked})");
        assert!(worst_v < 1e-3, "{path:?}: velocity error {worst_v:e}");
        assert!(
            worst_phase < 2e-3,
            "{path:?}: stream-function phase error {worst_phase:e}"
        );
    }
}

/// Particles on: paper-fig4 after 20 s with speed colours, particles and the world, no isolines.
#[test]
fn snapshot_particles_paper_fig4() {
    let Some(gpu) = gpu() else { return };
    let layers = Layers::default().without(Layer::Streamlines);
    let img = render_with(&gpu, "paper-fig4", 20.0, (360, 480), &layers, gpu.best_path);
    compare("paper-fig4-20s-particles", &img);
}

/// GPU particles follow the CPU flow on both paths: after 60 steps nearly every particle in use
/// is moving, almost none is inside a planning contour, each step points along the CPU velocity
/// at its midpoint, and its length is the configured time step times the local speed.
#[test]
fn gpu_particles_follow_the_flow_on_both_paths() {
    use panelnav::render::particle_pass::{self, MAX_STEP_PX, STEP_PX_AT_REFERENCE_SPEED};
    let Some(gpu) = gpu() else { return };
    let mut sc = presets::preset("cluttered").unwrap();
    sc.sensor.known_map = true;
    let sim = Simulation::new(sc, PlannerKind::Flow).unwrap();
    let frame = Frame::from_simulation(&sim, &[]);
    let flow = sim.flow();
    let (w, h) = (300, 400);
    let view = frame_view(&frame, w, h);
    let m_per_px = view.meters_per_pixel();
    let dt = STEP_PX_AT_REFERENCE_SPEED * m_per_px / flow.freestream.length();
    let in_use = particle_pass::particles_in_use(frame.arena, &view) as usize;
    for path in [FieldPath::Compute, FieldPath::Fragment] {
        if path == FieldPath::Compute && gpu.best_path != FieldPath::Compute {
            continue;
        }
        let states = gpu.particles(&frame, w, h, path, 60).expect("particles");
        let moving: Vec<(DVec2, DVec2)> = states
            .iter()
            .filter(|s| s[0].abs() < 1e8)
            .map(|s| {
                (
                    DVec2::new(s[2] as f64, s[3] as f64),
                    DVec2::new(s[0] as f64, s[1] as f64),
                )
            })
            .filter(|(a, b)| a != b)
            .collect();
        let inside = moving
            .iter()
            .filter(|(_, b)| {
                flow.bodies
                    .iter()
                    .any(|body| panelnav::geometry::contains(&body.contour, *b))
            })
            .count();
        let (mut checked, mut aligned, mut length_ok) = (0, 0, 0);
        for &(a, b) in &moving {
            let mid = 0.5 * (a + b);
            let clear = flow.bodies.iter().all(|body| {
                panelnav::geometry::signed_distance(&body.contour, mid) > 4.0 * m_per_px
            }) && flow
                .sink
                .is_none_or(|s| s.position.distance(mid) > 20.0 * m_per_px);
            let (v, _) = flow.eval(mid);
            let step = b - a;
            if !clear || v.length() * dt > MAX_STEP_PX * m_per_px * 0.9 {
                continue;
            }
            checked += 1;
            if step.dot(v) > 0.97 * step.length() * v.length() {
                aligned += 1;
            }
            if (step.length() / (v.length() * dt) - 1.0).abs() < 0.1 {
                length_ok += 1;
            }
        }
        println!(
            "{path:?}: {} of {in_use} particles moving, {inside} inside contours, {aligned}/{checked} aligned, {length_ok}/{checked} with the expected step",
            moving.len()
        );
        assert!(
            moving.len() as f64 > 0.9 * in_use as f64,
            "{path:?}: only {} of {in_use} particles move",
            moving.len()
        );
        assert!(
            moving.len() <= in_use,
            "{path:?}: more particles than in use"
        );
        assert!(
            (inside as f64) < 0.01 * moving.len() as f64,
            "{path:?}: {inside} particles inside contours"
        );
        assert!(
            checked > in_use / 2,
            "{path:?}: too few checked ({checked})"
        );
        assert!(
            aligned as f64 > 0.97 * checked as f64,
            "{path:?}: {aligned}/{checked} steps along the flow"
        );
        assert!(
            length_ok as f64 > 0.95 * checked as f64,
            "{path:?}: {length_ok}/{checked} steps of the expected length"
        );
    }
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
    let frame = Frame::from_simulation(&sim, &[]);
    let view = panelnav::render::headless::frame_view(&frame, 120, 160);
    let px = view.pixel_from_world(glam::DVec2::new(1.15, 1.35));
    let i = (px.y as usize * 120 + px.x as usize) * 4;
    assert!(
        img.rgba[i] < 60 && img.rgba[i + 1] < 60 && img.rgba[i + 2] < 70,
        "obstacle pixel {:?}",
        &img.rgba[i..i + 4]
    );
}

/// The field is evaluated only for frames that draw it.
mod field_layers;
/// The superposition view on the GPU against the CPU flow, part by part.
mod superposition;

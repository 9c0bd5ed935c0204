//! The field shader's parts mask: each part alone on the GPU is the CPU's
//! `Flow::velocity_parts` of that part, on both field paths, and the sum is the full field.
//! Without a GPU adapter the test fails when `CI=true` and skips (loudly) otherwise.

use super::{away_from_singularities, gpu};
use glam::DVec2;
use panelnav::panel::parts::VelocityParts;
use panelnav::render::FieldPath;
use panelnav::render::headless::frame_view;
use panelnav::render::scene::Frame;
use panelnav::session::superposition::FieldParts;
use panelnav::sim::{PlannerKind, Simulation, presets};

/// One part of the flow's velocity, picked from the three.
type PartOf = fn(&VelocityParts) -> DVec2;

#[test]
fn each_part_alone_on_the_gpu_is_that_part_of_the_cpu_flow() {
    let Some(gpu) = gpu() else { return };
    let mut sc = presets::preset("paper-fig4").expect("preset");
    sc.sensor.known_map = true;
    let sim = Simulation::new(sc, PlannerKind::Flow).expect("sim");
    let flow = sim.flow();
    let u_ref = flow.freestream.length();
    let (w, h) = (60, 85);
    let paths: Vec<FieldPath> = if gpu.best_path == FieldPath::Compute {
        vec![FieldPath::Compute, FieldPath::Fragment]
    } else {
        vec![FieldPath::Fragment]
    };
    let pick: [(&str, PartOf); 4] = [
        ("sum", |v| v.total()),
        ("freestream", |v| v.freestream),
        ("sink", |v| v.sink),
        ("panels", |v| v.panels),
    ];
    for path in paths {
        for (name, part) in pick {
            let mut frame = Frame::from_simulation(&sim, &[]);
            frame.parts = FieldParts::parse(name).expect("name");
            let view = frame_view(&frame, w, h);
            let texels = gpu.field(&frame, w, h, path).expect("field readback");
            let (mut checked, mut worst) = (0, 0.0f64);
            for y in 0..h {
                for x in 0..w {
                    let p = view.world_from_pixel(DVec2::new(x as f64 + 0.5, y as f64 + 0.5));
                    if !away_from_singularities(flow, p) {
                        continue;
                    }
                    let want = part(&flow.velocity_parts(p));
                    let t = texels[(y * w + x) as usize];
                    let got = DVec2::new(t[0] as f64, t[1] as f64);
                    worst = worst.max((got - want).length() / (want.length() + u_ref));
                    checked += 1;
                }
            }
            println!("{path:?} {name}: {checked} texels, worst velocity error {worst:.2e}");
            assert!(checked > 2000, "too few texels ({checked})");
            assert!(worst < 1e-3, "{path:?} {name}: velocity error {worst:e}");
        }
    }
}

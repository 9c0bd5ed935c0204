//! `panelnav bench render`: GPU field evaluation and full frames against the CPU evaluating the
//! same field on one thread and on all threads.

use crate::wall_ms;
use anyhow::Result;
use glam::DVec2;
use panelnav::panel::{self, FlowConditions, Method, PanelSystem, Sink};
use panelnav::render::FieldPath;
use panelnav::render::scene::Layers;
use rayon::prelude::*;

fn time_ms<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = wall_ms();
    let v = f();
    (v, wall_ms() - t0)
}

/// A flow with `n` panels: `k` circles on a ring inside the paper's arena, solved.
fn ring_flow(n: usize) -> Result<panel::Flow> {
    let k = (n / 60).clamp(1, 10);
    let per = n / k;
    let center = DVec2::new(1.2, 1.7);
    let mut bodies = Vec::new();
    for c in 0..k {
        let a = std::f64::consts::TAU * c as f64 / k as f64;
        let pos = center
            + if k > 1 {
                0.8 * DVec2::new(a.cos(), a.sin())
            } else {
                DVec2::ZERO
            };
        let count = if c == k - 1 { n - per * (k - 1) } else { per };
        let contour = panelnav::geometry::circle_polygon(pos, 0.15, count, 0.0);
        bodies.push(panel::Body {
            name: format!("c{c}"),
            sources: Vec::new(),
            interior: pos,
            contour,
        });
    }
    let system = PanelSystem::new(Method::default(), bodies)?;
    Ok(system.solve(&FlowConditions {
        freestream: DVec2::Y,
        sink: Some(Sink {
            position: DVec2::new(1.2, 3.1),
            strength: 1.0,
        }),
        circulations: vec![0.2; k],
        wall_motions: Vec::new(),
    })?)
}

/// `panelnav bench render`: GPU field evaluation and full frames against the CPU evaluating the
/// same field on one thread and on all threads.
pub fn run(width: u32, height: u32) -> Result<()> {
    use panelnav::render::headless::{HeadlessGpu, frame_view};
    use panelnav::render::scene::Frame;
    let gpu = pollster::block_on(HeadlessGpu::new())?;
    out!(
        "render benchmark at {width}x{height} on {} (best of 3)",
        gpu.adapter
    );
    out!(
        "{:>7} {:>9} {:>9} {:>11} {:>10} {:>10} {:>9} {:>11} {:>11} {:>10}",
        "panels",
        "path",
        "field ms",
        "replan fr.",
        "steady fr.",
        "particles",
        "Mevals/s",
        "CPU 1thr ms",
        "CPU all ms",
        "GPU/CPUall"
    );
    for n in [100usize, 682, 2000] {
        let flow = ring_flow(n)?;
        let frame = Frame::of_flow(&flow, (DVec2::ZERO, DVec2::new(2.4, 3.4)));
        let view = frame_view(&frame, width, height);
        // CPU: every 10th pixel in x and y, scaled by 100 (the full grid takes minutes on one core).
        let pts: Vec<DVec2> = (0..height)
            .step_by(10)
            .flat_map(|y| (0..width).step_by(10).map(move |x| (x, y)))
            .map(|(x, y)| view.world_from_pixel(DVec2::new(x as f64 + 0.5, y as f64 + 0.5)))
            .collect();
        let scale = (width as f64 * height as f64) / pts.len() as f64;
        let (_, cpu1) = time_ms(|| pts.iter().map(|&p| frame.flow.eval(p).0.x).sum::<f64>());
        let (_, cpun) = time_ms(|| pts.par_iter().map(|&p| frame.flow.eval(p).0.x).sum::<f64>());
        let (cpu1, cpun) = (cpu1 * scale, cpun * scale);
        let paths: Vec<FieldPath> = if gpu.best_path == FieldPath::Compute {
            vec![FieldPath::Compute, FieldPath::Fragment]
        } else {
            vec![FieldPath::Fragment]
        };
        for path in paths {
            let particles =
                panelnav::render::particle_pass::particles_supported(&gpu.wgpu_adapter, path);
            let mut renderer = panelnav::render::Renderer::new(
                &gpu.device,
                panelnav::render::headless::TARGET_FORMAT,
                (width, height),
                1,
                path,
                particles,
            );
            let target = panelnav::render::headless::target_texture(&gpu.device, width, height);
            let target_view = target.create_view(&Default::default());
            let layers = Layers::default();
            #[derive(Clone, Copy, PartialEq)]
            enum Work {
                Field,
                ReplanFrame,
                SteadyFrame,
                ParticleStep,
            }
            let mut run = |work: Work| -> Result<f64> {
                let replan = matches!(work, Work::Field | Work::ReplanFrame);
                renderer.update(&gpu.device, &gpu.queue, &frame, &view, &layers, replan);
                let t0 = wall_ms();
                let mut encoder = gpu.device.create_command_encoder(&Default::default());
                match work {
                    Work::Field => renderer.render_field(&mut encoder),
                    Work::ReplanFrame | Work::SteadyFrame => {
                        renderer.render(&mut encoder, &target_view)
                    }
                    Work::ParticleStep => renderer.step_particles(&mut encoder, 1),
                }
                gpu.queue.submit([encoder.finish()]);
                gpu.device
                    .poll(wgpu::PollType::Wait {
                        submission_index: None,
                        timeout: None,
                    })
                    .map_err(|e| anyhow::anyhow!("waiting for the GPU: {e}"))?;
                Ok(wall_ms() - t0)
            };
            let mut best = |work: Work| -> Result<f64> {
                let mut ms = f64::INFINITY;
                for _ in 0..3 {
                    ms = ms.min(run(work)?);
                }
                Ok(ms)
            };
            let field_ms = best(Work::Field)?;
            let replan_ms = best(Work::ReplanFrame)?;
            let steady_ms = best(Work::SteadyFrame)?;
            let particle_ms = best(Work::ParticleStep)?;
            let particle_col = if particles {
                format!("{particle_ms:.2}")
            } else {
                "n/a".to_string()
            };
            let mevals = (width as f64 * height as f64 * n as f64) / (field_ms * 1e-3) / 1e6;
            out!(
                "{n:>7} {:>9} {field_ms:>9.1} {replan_ms:>11.1} {steady_ms:>10.1} {particle_col:>10} {mevals:>9.0} {cpu1:>11.0} {cpun:>11.0} {:>9.1}x",
                path.name(),
                cpun / field_ms
            );
        }
    }
    out!(
        "field: the panel sum per pixel alone; replan fr.: a frame that re-evaluates the field; \
         steady fr.: a frame that reuses it (composite, particle step, trails, overlay); \
         particles: one step of the particles in use ({} here, of {}) with its trail pass",
        panelnav::render::particle_pass::particles_in_use(
            (DVec2::ZERO, DVec2::new(2.4, 3.4)),
            &panelnav::render::headless::arena_view(
                (DVec2::ZERO, DVec2::new(2.4, 3.4)),
                width,
                height
            )
        ),
        panelnav::render::particle_pass::PARTICLE_COUNT
    );
    out!(
        "CPU columns: f64 evaluation of every 10th pixel in x and y, scaled to the full frame; {} threads",
        rayon::current_num_threads()
    );
    Ok(())
}

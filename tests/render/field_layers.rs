//! The field is evaluated only for a frame that draws it: with the speed, isolines and
//! particle layers all off a new flow leaves the field texture out of date (no per-texel panel
//! sum for a picture nobody sees), and the first frame that switches one on evaluates it, so
//! the picture is the one a fresh renderer draws. Without a GPU adapter the test fails when
//! `CI=true` and skips (loudly) otherwise.

use super::gpu;
use panelnav::render::headless::{HeadlessGpu, frame_view, target_texture};
use panelnav::render::scene::{Frame, Layer, Layers};
use panelnav::render::view::View;
use panelnav::render::{FieldPath, Renderer};
use panelnav::sim::{PlannerKind, Simulation, presets};

/// Draw `frame` with `renderer` and read the picture back (RGBA8).
fn draw(
    gpu: &HeadlessGpu,
    renderer: &mut Renderer,
    frame: &Frame,
    view: &View,
    layers: &Layers,
    flow_changed: bool,
    size: (u32, u32),
) -> Vec<u8> {
    let target = target_texture(&gpu.device, size.0, size.1);
    renderer.draw(
        &gpu.device,
        &gpu.queue,
        frame,
        view,
        layers,
        flow_changed,
        &target.create_view(&Default::default()),
    );
    let encoder = gpu.device.create_command_encoder(&Default::default());
    gpu.read_texture(encoder, &target, 4, |row| row.to_vec())
        .expect("readback")
}

#[test]
fn a_flow_nobody_draws_is_evaluated_when_a_field_layer_comes_on() {
    let Some(gpu) = gpu() else { return };
    let size = (96, 128);
    // Two flows over one arena: the start of paper-fig4 as the robot sees it (nothing sensed
    // yet) and with the map known (both bodies' panels).
    let unseen = Simulation::new(
        presets::preset("paper-fig4").expect("preset"),
        PlannerKind::Flow,
    )
    .expect("sim");
    let mut known_sc = presets::preset("paper-fig4").expect("preset");
    known_sc.sensor.known_map = true;
    let known = Simulation::new(known_sc, PlannerKind::Flow).expect("sim");
    assert!(unseen.flow().elements.len() < known.flow().elements.len());
    let frame_unseen = Frame::from_simulation(&unseen, &[]);
    let frame_known = Frame::from_simulation(&known, &[]);
    let view = frame_view(&frame_known, size.0, size.1);
    // Speed colours and isolines, no particles (their spawn is random per renderer).
    let field_layers = Layers::none()
        .with(Layer::Speed)
        .with(Layer::Streamlines)
        .with(Layer::Obstacles);
    let world_only = Layers::none().with(Layer::Obstacles).with(Layer::Robots);
    let path = FieldPath::Fragment;

    let mut renderer = gpu.renderer(size.0, size.1, path).expect("renderer");
    draw(
        &gpu,
        &mut renderer,
        &frame_unseen,
        &view,
        &field_layers,
        true,
        size,
    );
    assert!(
        !renderer.field_pass().out_of_date(),
        "a drawn field is up to date"
    );
    // The flow changes while no layer reads the field: it is left out of date.
    draw(
        &gpu,
        &mut renderer,
        &frame_known,
        &view,
        &world_only,
        true,
        size,
    );
    assert!(
        renderer.field_pass().out_of_date(),
        "with every field layer off the new flow must not be evaluated"
    );
    // The field layers come back on (no flow change this frame): evaluated now.
    let late = draw(
        &gpu,
        &mut renderer,
        &frame_known,
        &view,
        &field_layers,
        false,
        size,
    );
    assert!(!renderer.field_pass().out_of_date());
    let mut fresh = gpu.renderer(size.0, size.1, path).expect("renderer");
    let want = draw(
        &gpu,
        &mut fresh,
        &frame_known,
        &view,
        &field_layers,
        true,
        size,
    );
    let stale = draw(
        &gpu,
        &mut fresh,
        &frame_unseen,
        &view,
        &field_layers,
        true,
        size,
    );
    let differ = |a: &[u8], b: &[u8]| {
        a.chunks_exact(4)
            .zip(b.chunks_exact(4))
            .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > 2))
            .count()
    };
    let pixels = (size.0 * size.1) as usize;
    // The two flows draw differently, so the comparison below can tell them apart.
    assert!(
        differ(&want, &stale) > pixels / 20,
        "the two flows look alike ({} of {pixels} pixels differ)",
        differ(&want, &stale)
    );
    assert_eq!(
        differ(&late, &want),
        0,
        "the late-evaluated picture must be the fresh renderer's"
    );
}

//! The wgpu renderer: evaluates the vortex + sink + freestream field per pixel on the GPU and
//! draws it with the world on top. It reads a [`scene::Frame`] and never owns simulation state.
//!
//! Passes, in order: [`field_pass::FieldPass`] (flow -> float field texture, only when the flow
//! or view changed), [`particle_pass::ParticlePass`] (particles advected through that texture,
//! drawn into a fading trail image), [`field_pass::CompositePass`] (field texture -> speed
//! colours + isolines), the trails screen-blended on top, and [`overlay_pass::OverlayPass`]
//! (obstacles, contours and panels, laser, robots, trails, target).

pub mod camera;
pub mod field_pass;
pub mod frame;
pub mod ghost;
pub mod gpu;
#[cfg(not(target_arch = "wasm32"))]
pub mod headless;
pub mod legend;
mod marks;
pub mod overlay;
pub mod overlay_pass;
pub mod pack;
pub mod particle_budget;
pub mod particle_pass;
mod pipeline;
pub mod scene;
pub mod screen;
pub mod trail_image;
pub mod view;

pub use field_pass::FieldPath;
use field_pass::{CompositePass, FieldPass};
use overlay_pass::OverlayPass;
use particle_pass::ParticlePass;
use scene::{Frame, Layer, Layers};
use view::View;

/// Background colour behind everything (sRGB).
pub const BACKGROUND: wgpu::Color = wgpu::Color {
    r: 0.04,
    g: 0.045,
    b: 0.06,
    a: 1.0,
};

/// All passes for one render target format.
pub struct Renderer {
    field: FieldPass,
    composite: CompositePass,
    overlay: OverlayPass,
    particles: Option<ParticlePass>,
    field_divisor: u32,
    /// The particles stand still (the last frame's [`Frame::particles_paused`]).
    particles_paused: bool,
    /// A layer on in the last frame reads the field texture (speed, isolines, particles).
    field_read: bool,
}

/// Steps a paused particle layer takes at once after its trail image was cleared, so that the
/// still picture shows streaks rather than nothing.
pub const PAUSED_PARTICLE_WARM_STEPS: u32 = 40;

impl Renderer {
    /// A renderer drawing into targets of `format` and `size` pixels. The field is evaluated at
    /// `1 / field_divisor` of the target resolution and filtered up (software rasterisers in
    /// browsers cannot afford one full panel sum per screen pixel), by `path`. `particles`
    /// says whether the adapter can run the particle layer (see
    /// [`particle_pass::particles_supported`]); without it that layer draws nothing.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        size: (u32, u32),
        field_divisor: u32,
        path: FieldPath,
        particles: bool,
    ) -> Self {
        let field_divisor = field_divisor.max(1);
        Renderer {
            field: FieldPass::new(device, field_size(size, field_divisor), path),
            composite: CompositePass::new(device, format),
            overlay: OverlayPass::new(device, format),
            particles: particles.then(|| ParticlePass::new(device, format, size, path)),
            field_divisor,
            particles_paused: false,
            field_read: true,
        }
    }

    /// Follow a resized target.
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        self.field
            .resize(device, field_size(size, self.field_divisor));
        if let Some(p) = &mut self.particles {
            p.resize(device, size);
        }
    }

    /// Upload the frame. `flow_changed` re-evaluates the field (also done after a resize or view change).
    pub fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        view: &View,
        layers: &Layers,
        flow_changed: bool,
    ) {
        if flow_changed {
            self.field.update(device, queue, frame, view);
        }
        self.composite
            .update(device, queue, frame, view, layers, &self.field);
        if let Some(p) = &mut self.particles {
            p.update(device, queue, frame, view, layers, &self.field);
        }
        self.particles_paused = frame.particles_paused;
        self.field_read = [Layer::Speed, Layer::Streamlines]
            .into_iter()
            .any(|l| layers.contains(l))
            || (self.particles.is_some() && layers.contains(Layer::Particles));
        let verts = scene::overlay(frame, view, layers);
        self.overlay.update(device, queue, &verts, view);
    }

    /// The one draw path (page, window, headless): upload `frame` seen through `view` with
    /// `layers` (re-evaluating the field when `flow_changed`), record it drawing into `target`
    /// and submit it.
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        view: &View,
        layers: &Layers,
        flow_changed: bool,
        target: &wgpu::TextureView,
    ) {
        self.update(device, queue, frame, view, layers, flow_changed);
        let mut encoder = device.create_command_encoder(&Default::default());
        self.render(&mut encoder, target);
        queue.submit([encoder.finish()]);
    }

    /// Record the frame into `encoder`, drawing into `target`.
    pub fn render(&mut self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView) {
        // With no layer reading it the field stays out of date until one is switched on: one
        // panel sum per texel is most of a dense frame's GPU work (tens of seconds a re-plan on
        // a software renderer), wasted on a picture nobody draws.
        if self.field_read {
            self.field.render(encoder);
        }
        if let Some(p) = &mut self.particles {
            if !self.particles_paused {
                p.step(encoder);
            } else if !p.warm(PAUSED_PARTICLE_WARM_STEPS) {
                for _ in 0..PAUSED_PARTICLE_WARM_STEPS {
                    p.step(encoder);
                }
            }
        }
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(BACKGROUND),
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        });
        self.composite.render(&mut pass);
        if let Some(p) = &self.particles {
            p.render(&mut pass);
        }
        self.overlay.render(&mut pass);
    }

    /// Only (re-)evaluate the field, without drawing a frame (for readback and benchmarks).
    pub fn render_field(&mut self, encoder: &mut wgpu::CommandEncoder) {
        self.field.render(encoder);
    }

    /// Advance the particles `steps` times without drawing a frame (headless renders warm the
    /// trails up this way). The field is evaluated first if it is out of date.
    pub fn step_particles(&mut self, encoder: &mut wgpu::CommandEncoder, steps: u32) {
        self.field.render(encoder);
        if let Some(p) = &mut self.particles {
            for _ in 0..steps {
                p.step(encoder);
            }
        }
    }

    /// Run `budget` particles (see [`ParticlePass::set_budget`]); `None`: the fixed density.
    pub fn set_particle_budget(&mut self, budget: Option<u32>) {
        if let Some(p) = &mut self.particles {
            p.set_budget(budget);
        }
    }

    /// The particle pass, when the adapter supports it.
    pub fn particle_pass(&self) -> Option<&ParticlePass> {
        self.particles.as_ref()
    }

    /// Park every particle so that they spawn afresh (after loading another scenario).
    pub fn reset_particles(&mut self) {
        if let Some(p) = &mut self.particles {
            p.reset();
        }
    }

    /// The field pass (for readback and tests).
    pub fn field_pass(&self) -> &FieldPass {
        &self.field
    }

    /// GPU bytes held by growable buffers (for leak checks).
    pub fn allocated_bytes(&self) -> u64 {
        self.overlay.allocated_bytes()
    }
}

fn field_size(size: (u32, u32), divisor: u32) -> (u32, u32) {
    (
        size.0.div_ceil(divisor).max(1),
        size.1.div_ceil(divisor).max(1),
    )
}

//! The particles' trail image: each particle step fades the previous image and draws every
//! particle's latest segment into the next (ping-pong), and the frame pass screen-blends the
//! image over the field. The particle states themselves live in [`super::particle_pass`].

use super::particle_pass::{PARTICLE_STATE_WIDTH, views};
use super::pipeline::{self, texture_entry, uniform_entry};
use super::view::View;
use bytemuck::{Pod, Zeroable};

/// Format of the trail images (8-bit is plenty for a fading intensity and blends everywhere).
const TRAIL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Trail intensity kept per step.
const TRAIL_FADE: f32 = 0.93;
/// Intensity of a new segment.
const SEGMENT_INTENSITY: f32 = 0.8;
/// Half width of a segment (px).
const SEGMENT_HALF_WIDTH_PX: f32 = 0.8;
/// Trail colour (sRGB), a warm white that stands apart from the white isolines.
const TRAIL_TINT: [f32; 3] = [1.0, 0.93, 0.78];
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct TrailUniforms {
    clip_from_world: [f32; 4],
    target_px: [f32; 4],
    tint: [f32; 4],
    particles: [f32; 4],
}

fn trail_textures(device: &wgpu::Device, size: (u32, u32)) -> [wgpu::Texture; 2] {
    let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
    [0, 1].map(|_| pipeline::texture_2d(device, "particle trails", size, TRAIL_FORMAT, usage))
}

fn bind_source(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    uniforms: &wgpu::Buffer,
    views: &[wgpu::TextureView; 2],
) -> [wgpu::BindGroup; 2] {
    [0, 1].map(|i| {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("particle trails"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&views[i]),
                },
            ],
        })
    })
}

/// The fading trail image and the pipelines that draw into and from it.
pub struct TrailImage {
    fade_pipeline: wgpu::RenderPipeline,
    segment_pipeline: wgpu::RenderPipeline,
    blit_pipeline: wgpu::RenderPipeline,
    trail_layout: wgpu::BindGroupLayout,
    trail_uniforms: wgpu::Buffer,
    /// The two images, kept alive with their views.
    trails: [wgpu::Texture; 2],
    trail_views: [wgpu::TextureView; 2],
    /// `trail_binds[i]` reads trail image `i`; `segment_binds[i]` reads particle state `i`.
    trail_binds: [wgpu::BindGroup; 2],
    segment_binds: [wgpu::BindGroup; 2],
    current_trail: usize,
    size: (u32, u32),
    decode_srgb: bool,
    clear_trails: bool,
}

impl TrailImage {
    /// Trail images of `size` pixels, blitted into targets of `format`; segments are read from
    /// the particle states `state_views`.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        size: (u32, u32),
        state_views: &[wgpu::TextureView; 2],
    ) -> TrailImage {
        let trail_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("particle trails"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                texture_entry(1, false, wgpu::ShaderStages::VERTEX_FRAGMENT),
            ],
        });
        let source = pipeline::with_fullscreen(include_str!("../../shaders/trails.wgsl"));
        let module = pipeline::shader(device, "trails", &source);
        let trail = |label: &str, vs: &str, fs: &str, fmt, blend| {
            pipeline::render_pipeline(device, label, &module, &trail_layout, vs, fs, fmt, blend)
        };
        let max_blend = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::One,
            operation: wgpu::BlendOperation::Max,
        };
        let fade_pipeline = trail("trail fade", "vs_fullscreen", "fs_fade", TRAIL_FORMAT, None);
        let segment_pipeline = trail(
            "trail segments",
            "vs_segment",
            "fs_segment",
            TRAIL_FORMAT,
            Some(wgpu::BlendState {
                color: max_blend,
                alpha: max_blend,
            }),
        );
        let screen = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::OneMinusSrc,
            operation: wgpu::BlendOperation::Add,
        };
        let blit_pipeline = trail(
            "trail blit",
            "vs_fullscreen",
            "fs_blit",
            format,
            Some(wgpu::BlendState {
                color: screen,
                alpha: wgpu::BlendComponent::OVER,
            }),
        );
        let trail_uniforms = pipeline::uniform_buffer(
            device,
            "trail uniforms",
            std::mem::size_of::<TrailUniforms>(),
        );
        let trails = trail_textures(device, size);
        let trail_views = views(&trails);
        let trail_binds = bind_source(device, &trail_layout, &trail_uniforms, &trail_views);
        let segment_binds = bind_source(device, &trail_layout, &trail_uniforms, state_views);
        TrailImage {
            fade_pipeline,
            segment_pipeline,
            blit_pipeline,
            trail_layout,
            trail_uniforms,
            trails,
            trail_views,
            trail_binds,
            segment_binds,
            current_trail: 0,
            size,
            decode_srgb: format.is_srgb(),
            clear_trails: true,
        }
    }

    /// Follow a resized frame (the trails start again).
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if size == self.size {
            return;
        }
        self.size = size;
        self.trails = trail_textures(device, size);
        self.trail_views = views(&self.trails);
        self.trail_binds = bind_source(
            device,
            &self.trail_layout,
            &self.trail_uniforms,
            &self.trail_views,
        );
        self.clear_trails = true;
    }

    /// Start the trails afresh at the next step.
    pub fn clear(&mut self) {
        self.clear_trails = true;
    }

    /// Upload the parameters for frames seen through `view`, new segments at
    /// `intensity_scale` times their usual brightness.
    pub fn update(&self, queue: &wgpu::Queue, view: &View, intensity_scale: f32) {
        let t = TrailUniforms {
            clip_from_world: view.clip_from_world(),
            target_px: [
                self.size.0 as f32,
                self.size.1 as f32,
                SEGMENT_HALF_WIDTH_PX,
                TRAIL_FADE,
            ],
            tint: [
                TRAIL_TINT[0],
                TRAIL_TINT[1],
                TRAIL_TINT[2],
                f32::from(u8::from(self.decode_srgb)),
            ],
            particles: [
                PARTICLE_STATE_WIDTH as f32,
                SEGMENT_INTENSITY * intensity_scale,
                0.0,
                0.0,
            ],
        };
        queue.write_buffer(&self.trail_uniforms, 0, bytemuck::bytes_of(&t));
    }

    /// Fade the image and draw the segments of the first `in_use` particles of state `state`.
    pub fn draw_step(&mut self, encoder: &mut wgpu::CommandEncoder, state: usize, in_use: u32) {
        let (previous, next) = (self.current_trail, 1 - self.current_trail);
        let clear = std::mem::take(&mut self.clear_trails);
        let mut pass = pipeline::clear_pass(encoder, "particle trails", &self.trail_views[next]);
        if !clear {
            pass.set_pipeline(&self.fade_pipeline);
            pass.set_bind_group(0, &self.trail_binds[previous], &[]);
            pass.draw(0..3, 0..1);
        }
        pass.set_pipeline(&self.segment_pipeline);
        pass.set_bind_group(0, &self.segment_binds[state], &[]);
        // Particles at and beyond `in_use` are parked (see the shader): no need to draw them.
        pass.draw(0..6 * in_use, 0..1);
        drop(pass);
        self.current_trail = next;
    }

    /// Screen-blend the trails over the frame in an open render pass.
    pub fn render(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_pipeline(&self.blit_pipeline);
        pass.set_bind_group(0, &self.trail_binds[self.current_trail], &[]);
        pass.draw(0..3, 0..1);
    }
}

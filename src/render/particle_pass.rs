//! Animated particles advected through the field texture on the GPU, drawn with fading trails.
//!
//! The state of every particle lives in an RGBA32F texture, `(x, y, previous x, previous y)` in
//! metres, ping-ponged between two textures: a compute shader steps it where the adapter has
//! compute (native, WebGPU), a fragment shader renders the next state on WebGL2. Both run the
//! same WGSL step (`shaders/particles_common.wgsl`). Each step then fades the trail image and
//! draws every particle's latest segment into it; the frame pass screen-blends the trails over
//! the field. Where the adapter cannot render to RGBA32F (WebGL2 without
//! `EXT_color_buffer_float`) the layer is unavailable and says so ([`particles_supported`]).

use super::field_pass::{ELEMENT_TEXTURE_WIDTH, FieldPass, FieldPath};
use super::pipeline::{self, storage_entry, texture_entry, uniform_entry};
use super::scene::{self, Frame, Layer, Layers};
use super::trail_image::TrailImage;
use super::view::View;
use bytemuck::{Pod, Zeroable};

/// Particles per side of the square state texture (512 x 512 = 262,144 particles, 8 MiB for
/// the two RGBA32F states; WebGL2 guarantees 2048 x 2048 textures). A step only touches the
/// rows that hold particles in use, so the capacity costs memory, not time.
pub const PARTICLE_STATE_WIDTH: u32 = 512;
/// Format of the particle state textures.
pub const STATE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Distance a particle moves per step at the reference speed (px).
pub const STEP_PX_AT_REFERENCE_SPEED: f64 = 1.6;
/// Largest distance a particle moves per step (px); the sink's core is much faster.
pub const MAX_STEP_PX: f64 = 8.0;
/// Radius around the sink within which particles are absorbed and respawned (px).
pub const SINK_CAPTURE_PX: f64 = 6.0;
/// Chance per step that a particle is respawned elsewhere (mean life: 200 steps).
const RESPAWN_PROBABILITY: f32 = 1.0 / 200.0;
/// Parked particles wait here (see `PARTICLE_PARKED` in the shader) and spawn on the first step.
const PARKED_M: f32 = 1e9;

/// Most particles in use at once (the capacity of the state textures).
pub const PARTICLE_COUNT: u32 = PARTICLE_STATE_WIDTH * PARTICLE_STATE_WIDTH;
/// Visible arena area per particle (px^2) of the fixed density that headless renders use and
/// that budgets are measured against: the density stays the same at any zoom or canvas size.
const ARENA_PX2_PER_PARTICLE: f64 = 240.0;
/// Fewest particles in use at the fixed density.
const MIN_PARTICLES: u32 = 256;
/// Most particles in use at the fixed density (the count of the snapshot references).
const MAX_DENSITY_PARTICLES: u32 = 4096;

/// The part of the arena `(min, max)` that `view` shows, where particles spawn and live.
pub fn visible_arena(arena: (glam::DVec2, glam::DVec2), view: &View) -> (glam::DVec2, glam::DVec2) {
    let lo = arena.0.max(view.world_min);
    let hi = arena.1.min(view.world_max).max(lo);
    (lo, hi)
}

/// Particles in use at the fixed density for an arena `(min, max)` seen through `view`.
pub fn particles_in_use(arena: (glam::DVec2, glam::DVec2), view: &View) -> u32 {
    let (lo, hi) = visible_arena(arena, view);
    let m_per_px = view.meters_per_pixel().max(1e-12);
    let size_px = (hi - lo) / m_per_px;
    let wanted = (size_px.x.max(0.0) * size_px.y.max(0.0) / ARENA_PX2_PER_PARTICLE).round();
    (wanted as u32).clamp(MIN_PARTICLES, MAX_DENSITY_PARTICLES)
}

/// Brightness of a new trail segment relative to the fixed density's: more particles than
/// that density draw dimmer segments, so that a large budget reads as finer texture, not as
/// a white wash (1 at or below the fixed density, at least 0.3).
pub fn segment_intensity_scale(in_use: u32, density_in_use: u32) -> f32 {
    if in_use <= density_in_use {
        return 1.0;
    }
    ((density_in_use as f64 / in_use as f64).powf(0.25) as f32).max(0.3)
}

/// Whether particles can run on an adapter whose field is filled by `path`: the compute path
/// writes RGBA32F storage textures (core WebGPU); the fragment path must render to RGBA32F.
pub fn particles_supported(adapter: &wgpu::Adapter, path: FieldPath) -> bool {
    let usage = adapter
        .get_texture_format_features(STATE_FORMAT)
        .allowed_usages;
    match path {
        FieldPath::Compute => usage.contains(wgpu::TextureUsages::STORAGE_BINDING),
        FieldPath::Fragment => usage.contains(wgpu::TextureUsages::RENDER_ATTACHMENT),
    }
}

fn particle_source(pass: &str) -> String {
    pipeline::with_fullscreen(&format!(
        "{}\n{}\n{}",
        include_str!("../../shaders/flow.wgsl"),
        include_str!("../../shaders/particles_common.wgsl"),
        pass
    ))
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ParticleUniforms {
    world_from_clip: [f32; 4],
    arena: [f32; 4],
    sink: [f32; 4],
    params: [f32; 4],
    sizes: [f32; 4],
}

/// The particle pass: GPU advection plus trail images.
pub struct ParticlePass {
    path: FieldPath,
    step_render: Option<wgpu::RenderPipeline>,
    step_compute: Option<wgpu::ComputePipeline>,
    step_layout: wgpu::BindGroupLayout,
    step_uniforms: wgpu::Buffer,
    sampler: wgpu::Sampler,
    states: [wgpu::Texture; 2],
    state_views: [wgpu::TextureView; 2],
    /// `step_binds[i]` reads state `i` (and writes state `1 - i` on the compute path), made for
    /// the field pass's textures of version `bound_version`.
    step_binds: Option<[wgpu::BindGroup; 2]>,
    bound_version: Option<u64>,
    current_state: usize,
    /// The fading image the particles draw their steps into.
    trails: TrailImage,
    needs_reset: bool,
    last_view: Option<View>,
    active: bool,
    /// Whether a step has been drawn into the trail image since the pass was made.
    stepped: bool,
    /// Steps drawn into the trail image since it was last cleared.
    steps_since_clear: u32,
    in_use: u32,
    /// Particles to run, set by a frame-time controller; `None`: the fixed density.
    budget: Option<u32>,
}

fn state_textures(device: &wgpu::Device, path: FieldPath) -> [wgpu::Texture; 2] {
    let target = match path {
        FieldPath::Compute => wgpu::TextureUsages::STORAGE_BINDING,
        FieldPath::Fragment => wgpu::TextureUsages::RENDER_ATTACHMENT,
    };
    let usage = target
        | wgpu::TextureUsages::TEXTURE_BINDING
        | wgpu::TextureUsages::COPY_DST
        | wgpu::TextureUsages::COPY_SRC;
    let size = (PARTICLE_STATE_WIDTH, PARTICLE_STATE_WIDTH);
    [0, 1].map(|_| pipeline::texture_2d(device, "particle state", size, STATE_FORMAT, usage))
}

/// Views of a ping-pong pair of textures.
pub(super) fn views(textures: &[wgpu::Texture; 2]) -> [wgpu::TextureView; 2] {
    [0, 1].map(|i| textures[i].create_view(&Default::default()))
}

impl ParticlePass {
    /// Create the pass for frames of `size` pixels in `format`, stepping by `path`.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        size: (u32, u32),
        path: FieldPath,
    ) -> Self {
        let stages = wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE;
        let mut entries = vec![
            uniform_entry(0, stages),
            texture_entry(1, false, stages),
            texture_entry(2, true, stages),
            wgpu::BindGroupLayoutEntry {
                binding: 3,
                visibility: stages,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
            texture_entry(4, false, stages),
        ];
        if path == FieldPath::Compute {
            entries.push(storage_entry(5, STATE_FORMAT));
        }
        let step_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("particle step"),
            entries: &entries,
        });
        let (step_render, step_compute) = match path {
            FieldPath::Compute => {
                let source = particle_source(include_str!("../../shaders/particles_compute.wgsl"));
                let module = pipeline::shader(device, "particle step", &source);
                let p = pipeline::compute_pipeline(
                    device,
                    "particle step",
                    &module,
                    &step_layout,
                    "cs_main",
                );
                (None, Some(p))
            }
            FieldPath::Fragment => {
                let source = particle_source(include_str!("../../shaders/particles_step.wgsl"));
                let module = pipeline::shader(device, "particle step", &source);
                let p = pipeline::render_pipeline(
                    device,
                    "particle step",
                    &module,
                    &step_layout,
                    "vs_main",
                    "fs_main",
                    STATE_FORMAT,
                    None,
                );
                (Some(p), None)
            }
        };
        let step_uniforms = pipeline::uniform_buffer(
            device,
            "particle uniforms",
            std::mem::size_of::<ParticleUniforms>(),
        );
        let sampler = pipeline::linear_clamp_sampler(device, "particle field");
        let states = state_textures(device, path);
        let state_views = views(&states);
        let trails = TrailImage::new(device, format, size, &state_views);
        ParticlePass {
            path,
            step_render,
            step_compute,
            step_layout,
            step_uniforms,
            sampler,
            states,
            state_views,
            step_binds: None,
            bound_version: None,
            current_state: 0,
            trails,
            needs_reset: true,
            last_view: None,
            active: false,
            stepped: false,
            steps_since_clear: 0,
            in_use: PARTICLE_COUNT,
            budget: None,
        }
    }

    /// Follow a resized frame (the trails start again).
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        self.trails.resize(device, size);
    }

    /// Park every particle; they spawn afresh at the next step.
    pub fn reset(&mut self) {
        self.needs_reset = true;
        self.clear_trails();
    }

    fn clear_trails(&mut self) {
        self.trails.clear();
        self.steps_since_clear = 0;
    }

    /// Whether the trail image holds at least `steps` steps since it was last cleared (a
    /// paused picture then shows the particles' streaks).
    pub fn warm(&self, steps: u32) -> bool {
        self.steps_since_clear >= steps
    }

    /// Particles in use at the last update.
    pub fn in_use(&self) -> u32 {
        self.in_use
    }

    /// Run `budget` particles (at most [`PARTICLE_COUNT`]) from the next update on; `None`
    /// goes back to the fixed density of [`particles_in_use`] (headless renders keep it, so
    /// that their pictures do not depend on the machine's speed).
    pub fn set_budget(&mut self, budget: Option<u32>) {
        self.budget = budget.map(|b| b.clamp(1, PARTICLE_COUNT));
    }

    /// Rows of the state texture holding the particles in use.
    fn rows_in_use(&self) -> u32 {
        self.in_use
            .div_ceil(PARTICLE_STATE_WIDTH)
            .clamp(1, PARTICLE_STATE_WIDTH)
    }

    /// The texture holding the current particle states (for readback in tests).
    pub fn state_texture(&self) -> &wgpu::Texture {
        &self.states[self.current_state]
    }

    /// Upload this frame's parameters and bind the field of `field`.
    pub fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        view: &View,
        layers: &Layers,
        field: &FieldPass,
    ) {
        if layers.contains(Layer::Particles) && !self.active {
            self.clear_trails();
        }
        self.active = layers.contains(Layer::Particles);
        if !self.active {
            return;
        }
        if self.last_view != Some(*view) {
            self.last_view = Some(*view);
            self.clear_trails();
        }
        if std::mem::take(&mut self.needs_reset) {
            let parked = vec![[PARKED_M; 4]; PARTICLE_COUNT as usize];
            // Both states: a step writes only the rows in use, and rows joining later must
            // hold parked particles, not whatever the texture started with.
            for state in &self.states {
                queue.write_texture(
                    wgpu::TexelCopyTextureInfo {
                        texture: state,
                        mip_level: 0,
                        origin: wgpu::Origin3d::ZERO,
                        aspect: wgpu::TextureAspect::All,
                    },
                    bytemuck::cast_slice(&parked),
                    wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(PARTICLE_STATE_WIDTH * 16),
                        rows_per_image: Some(PARTICLE_STATE_WIDTH),
                    },
                    wgpu::Extent3d {
                        width: PARTICLE_STATE_WIDTH,
                        height: PARTICLE_STATE_WIDTH,
                        depth_or_array_layers: 1,
                    },
                );
            }
        }
        let density = particles_in_use(frame.arena, view);
        self.in_use = self.budget.unwrap_or(density);
        let m_per_px = view.meters_per_pixel();
        let reference = scene::reference_speed(frame.flow);
        let sink = frame.flow.sink.map_or([0.0; 4], |s| {
            [
                s.position.x as f32,
                s.position.y as f32,
                (SINK_CAPTURE_PX * m_per_px) as f32,
                1.0,
            ]
        });
        // Particles live in the visible part of the arena: the field texture covers the view.
        let (lo, hi) = visible_arena(frame.arena, view);
        let u = ParticleUniforms {
            world_from_clip: view.world_from_clip(),
            arena: [lo.x as f32, lo.y as f32, hi.x as f32, hi.y as f32],
            sink,
            params: [
                (STEP_PX_AT_REFERENCE_SPEED * m_per_px / reference) as f32,
                (MAX_STEP_PX * m_per_px) as f32,
                RESPAWN_PROBABILITY,
                frame.flow.elements.len() as f32,
            ],
            sizes: [
                PARTICLE_STATE_WIDTH as f32,
                ELEMENT_TEXTURE_WIDTH as f32,
                self.in_use as f32,
                0.0,
            ],
        };
        queue.write_buffer(&self.step_uniforms, 0, bytemuck::bytes_of(&u));
        self.trails
            .update(queue, view, segment_intensity_scale(self.in_use, density));
        // The field and element textures are replaced on resize and growth: bind them afresh then.
        if self.bound_version == Some(field.textures_version()) {
            return;
        }
        self.bound_version = Some(field.textures_version());
        let elements = field.elements_view();
        self.step_binds = Some([0, 1].map(|i| {
            let mut entries = vec![
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.step_uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&self.state_views[i]),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(field.field_view()),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(&elements),
                },
            ];
            if self.path == FieldPath::Compute {
                entries.push(wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::TextureView(&self.state_views[1 - i]),
                });
            }
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("particle step"),
                layout: &self.step_layout,
                entries: &entries,
            })
        }));
    }

    /// Advance every particle one step and draw the step into the trail image.
    pub fn step(&mut self, encoder: &mut wgpu::CommandEncoder) {
        let Some(binds) = &self.step_binds else {
            return;
        };
        if !self.active {
            return;
        }
        let (from, to) = (self.current_state, 1 - self.current_state);
        if let Some(pipeline) = &self.step_compute {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("particle step"),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &binds[from], &[]);
            let groups = PARTICLE_STATE_WIDTH.div_ceil(8);
            pass.dispatch_workgroups(groups, self.rows_in_use().div_ceil(8), 1);
        } else if let Some(pipeline) = &self.step_render {
            // Keep the rows outside the scissor: they hold parked or resting particles.
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("particle step"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.state_views[to],
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &binds[from], &[]);
            pass.set_scissor_rect(0, 0, PARTICLE_STATE_WIDTH, self.rows_in_use());
            pass.draw(0..3, 0..1);
        }
        self.current_state = to;
        self.stepped = true;
        self.steps_since_clear = self.steps_since_clear.saturating_add(1);
        self.trails.draw_step(encoder, to, self.in_use);
    }

    /// Screen-blend the trails over the frame in an open render pass.
    pub fn render(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.active && self.stepped {
            self.trails.render(pass);
        }
    }
}

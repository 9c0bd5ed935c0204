//! Native headless rendering: an adapter without a window (lavapipe in CI), render to a
//! texture, read it back, write PNG.

use super::gpu::Gpu;
use super::scene::{Frame, Layer, Layers};
use super::view::View;
use super::{FieldPath, Renderer};
use crate::error::{Error, Result};
use crate::sim::Simulation;
use std::path::Path;

/// Format of headless targets (plain, not sRGB: the shaders write display-ready colours).
pub const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// An RGBA8 image.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width (px).
    pub width: u32,
    /// Height (px).
    pub height: u32,
    /// Row-major RGBA bytes, top row first.
    pub rgba: Vec<u8>,
    /// Adapter that rendered it.
    pub adapter: String,
}

impl Image {
    /// Write as PNG.
    pub fn save_png(&self, path: &Path) -> Result<()> {
        let file = std::fs::File::create(path).map_err(|e| Error::io(path.display(), e))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), self.width, self.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc
            .write_header()
            .map_err(|e| Error::io(path.display(), e))?;
        w.write_image_data(&self.rgba)
            .map_err(|e| Error::io(path.display(), e))
    }

    /// Read an RGBA8 PNG.
    pub fn load_png(path: &Path) -> Result<Image> {
        let err = |e: String| Error::io(path.display(), e);
        let file = std::fs::File::open(path).map_err(|e| err(e.to_string()))?;
        let mut dec = png::Decoder::new(std::io::BufReader::new(file));
        dec.set_transformations(png::Transformations::EXPAND);
        let mut reader = dec.read_info().map_err(|e| err(e.to_string()))?;
        let mut buf = vec![
            0;
            reader
                .output_buffer_size()
                .ok_or_else(|| err("image too large".into()))?
        ];
        let info = reader
            .next_frame(&mut buf)
            .map_err(|e| err(e.to_string()))?;
        buf.truncate(info.buffer_size());
        let rgba = match info.color_type {
            png::ColorType::Rgba => buf,
            png::ColorType::Rgb => buf
                .chunks_exact(3)
                .flat_map(|c| [c[0], c[1], c[2], 255])
                .collect(),
            other => return Err(err(format!("unsupported PNG colour type {other:?}"))),
        };
        Ok(Image {
            width: info.width,
            height: info.height,
            rgba,
            adapter: String::new(),
        })
    }
}

/// A device and queue without a window.
pub struct HeadlessGpu {
    /// Device.
    pub device: wgpu::Device,
    /// Queue.
    pub queue: wgpu::Queue,
    /// Adapter description (`name (backend, device type)`).
    pub adapter: String,
    /// Whether the adapter is a CPU (software) implementation.
    pub is_software: bool,
    /// The best field path this adapter supports.
    pub best_path: FieldPath,
    /// The adapter (for format capability queries).
    pub wgpu_adapter: wgpu::Adapter,
}

/// Particle steps a headless frame runs before it is drawn, so that the trails have grown.
pub const PARTICLE_WARMUP_STEPS: u32 = 120;

impl HeadlessGpu {
    /// The first adapter wgpu finds (respects `WGPU_BACKEND` and friends). Fails with a message
    /// that says what to install when there is none.
    pub async fn new() -> Result<Self> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        // Vulkan (lavapipe in CI) unless WGPU_BACKEND says otherwise: probing GL/EGL without a
        // display only prints noise.
        desc.backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
        let instance = wgpu::Instance::new(desc);
        // Validation errors are reported through error scopes (see `render`), others logged.
        let gpu = Gpu::new(&instance, None).await?;
        Ok(HeadlessGpu {
            adapter: gpu.describe(),
            is_software: gpu.is_software(),
            best_path: gpu.path,
            device: gpu.device,
            queue: gpu.queue,
            wgpu_adapter: gpu.adapter,
        })
    }

    /// A renderer on this device for `width` x `height` targets whose field is filled by `path`
    /// (particles where the adapter can run them); pipeline errors are returned, not logged.
    pub fn renderer(&self, width: u32, height: u32, path: FieldPath) -> Result<Renderer> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let particles = super::particle_pass::particles_supported(&self.wgpu_adapter, path);
        let renderer = Renderer::new(
            &self.device,
            TARGET_FORMAT,
            (width, height),
            1,
            path,
            particles,
        );
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!("creating the render pipelines: {e}")));
        }
        Ok(renderer)
    }

    /// Evaluate the field of `frame` at `width` x `height` by `path` and read back
    /// `(u, v, cos phase, sin phase)` per texel, top row first.
    pub fn field(
        &self,
        frame: &Frame,
        width: u32,
        height: u32,
        path: FieldPath,
    ) -> Result<Vec<[f32; 4]>> {
        let view = frame_view(frame, width, height);
        let mut renderer = self.renderer(width, height, path)?;
        renderer.update(
            &self.device,
            &self.queue,
            frame,
            &view,
            &Layers::default(),
            true,
        );
        let mut encoder = self.device.create_command_encoder(&Default::default());
        renderer.render_field(&mut encoder);
        self.read_texture(encoder, renderer.field_pass().field_texture(), 8, |row| {
            row.chunks_exact(8)
                .map(|t| {
                    let h = |k: usize| f16_to_f32(u16::from_le_bytes([t[2 * k], t[2 * k + 1]]));
                    [h(0), h(1), h(2), h(3)]
                })
                .collect()
        })
    }

    /// Run the particles of `frame` (field at `width` x `height` by `path`) for `steps` steps
    /// and read back their states `(x, y, previous x, previous y)` in metres.
    pub fn particles(
        &self,
        frame: &Frame,
        width: u32,
        height: u32,
        path: FieldPath,
        steps: u32,
    ) -> Result<Vec<[f32; 4]>> {
        let view = frame_view(frame, width, height);
        let mut renderer = self.renderer(width, height, path)?;
        let layers = Layers::none().with(Layer::Particles);
        renderer.update(&self.device, &self.queue, frame, &view, &layers, true);
        let mut encoder = self.device.create_command_encoder(&Default::default());
        renderer.step_particles(&mut encoder, steps);
        let pass = renderer.particle_pass().ok_or_else(|| {
            Error::Gpu(format!(
                "{} cannot run particles on the {} path (no RGBA32F target)",
                self.adapter,
                path.name()
            ))
        })?;
        self.read_texture(encoder, pass.state_texture(), 16, |row| {
            row.chunks_exact(16)
                .map(|t| {
                    let f = |k: usize| {
                        f32::from_le_bytes([t[4 * k], t[4 * k + 1], t[4 * k + 2], t[4 * k + 3]])
                    };
                    [f(0), f(1), f(2), f(3)]
                })
                .collect()
        })
    }

    /// Render `frame` at `width` x `height` (field filled by `path`) and read it back. With
    /// the particle layer on, the particles first run [`PARTICLE_WARMUP_STEPS`] steps.
    pub fn render(
        &self,
        frame: &Frame,
        width: u32,
        height: u32,
        layers: &Layers,
        path: FieldPath,
    ) -> Result<Image> {
        let view = frame_view(frame, width, height);
        let mut renderer = self.renderer(width, height, path)?;
        // Particles first run the warm-up steps on the field of this frame.
        let warm = layers.contains(Layer::Particles);
        if warm {
            renderer.update(&self.device, &self.queue, frame, &view, layers, true);
            let mut encoder = self.device.create_command_encoder(&Default::default());
            renderer.step_particles(&mut encoder, PARTICLE_WARMUP_STEPS.saturating_sub(1));
            self.queue.submit([encoder.finish()]);
        }
        let target = target_texture(&self.device, width, height);
        renderer.draw(
            &self.device,
            &self.queue,
            frame,
            &view,
            layers,
            !warm,
            &target.create_view(&Default::default()),
        );
        let encoder = self.device.create_command_encoder(&Default::default());
        let rgba = self.read_texture(encoder, &target, 4, |row| row.to_vec())?;
        Ok(Image {
            width,
            height,
            rgba,
            adapter: self.adapter.clone(),
        })
    }

    /// Copy `texture` to the CPU after submitting `encoder`; `convert` maps each unpadded row.
    pub fn read_texture<T>(
        &self,
        mut encoder: wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        bytes_per_texel: u32,
        convert: impl Fn(&[u8]) -> Vec<T>,
    ) -> Result<Vec<T>> {
        let (w, h) = (texture.width(), texture.height());
        let row = w * bytes_per_texel;
        let padded =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (padded * h) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([encoder.finish()]);
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            // The receiver waits below; it is only gone if this function already returned.
            if tx.send(r).is_err() {
                log::warn!("readback finished after its caller gave up");
            }
        });
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))?;
        rx.recv()
            .map_err(|e| Error::Gpu(format!("readback: {e}")))?
            .map_err(|e| Error::Gpu(format!("mapping the readback buffer: {e}")))?;
        let data = buffer
            .get_mapped_range(..)
            .map_err(|e| Error::Gpu(format!("readback range: {e}")))?;
        let mut out = Vec::with_capacity((w * h) as usize);
        for y in 0..h as usize {
            let start = y * padded as usize;
            out.extend(convert(&data[start..start + row as usize]));
        }
        drop(data);
        buffer.unmap();
        Ok(out)
    }
}

/// A render target for headless frames that can be copied back to the CPU.
pub fn target_texture(device: &wgpu::Device, width: u32, height: u32) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("headless target"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: TARGET_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// IEEE half to single precision.
pub fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((h >> 10) & 0x1f) as i32;
    let frac = (h & 0x3ff) as f32;
    match exp {
        0 => sign * frac * 2f32.powi(-24),
        31 => {
            if frac == 0.0 {
                sign * f32::INFINITY
            } else {
                f32::NAN
            }
        }
        e => sign * (1.0 + frac / 1024.0) * 2f32.powi(e - 15),
    }
}

/// The view a headless frame uses: the arena with a 2 % margin.
pub fn frame_view(frame: &Frame, width: u32, height: u32) -> View {
    arena_view(frame.arena, width, height)
}

/// The view of `arena` (min, max) that headless frames use: the arena with a 2 % margin.
pub fn arena_view(arena: (glam::DVec2, glam::DVec2), width: u32, height: u32) -> View {
    View::of_arena(arena, width, height)
}

/// Render the simulation's current state on the first adapter found (`path`: the adapter's
/// best when `None`).
pub async fn render_simulation(
    sim: &Simulation,
    width: u32,
    height: u32,
    layers: &Layers,
    path: Option<FieldPath>,
) -> Result<Image> {
    let gpu = HeadlessGpu::new().await?;
    let predicted = sim.predicted_path();
    let frame = Frame::from_simulation(sim, &predicted);
    gpu.render(&frame, width, height, layers, path.unwrap_or(gpu.best_path))
}

/// [`render_simulation`] showing only the flow's `parts` in the field picture, with the
/// stagnation points and dividing streamlines computed when `layers` has that layer.
pub async fn render_simulation_parts(
    sim: &Simulation,
    width: u32,
    height: u32,
    layers: &Layers,
    path: Option<FieldPath>,
    parts: crate::session::superposition::FieldParts,
) -> Result<Image> {
    let gpu = HeadlessGpu::new().await?;
    let predicted = sim.predicted_path();
    let arena = &sim.scenario().arena;
    let topology = layers
        .contains(Layer::Stagnation)
        .then(|| crate::panel::topology::topology(sim.flow(), (arena.min.0, arena.max.0)));
    let mut frame = Frame::from_simulation(sim, &predicted);
    frame.parts = parts;
    frame.topology = topology.as_ref();
    gpu.render(&frame, width, height, layers, path.unwrap_or(gpu.best_path))
}

//! Field evaluation (fragment path) into an offscreen float texture, and the composite pass that
//! draws speed colours and isolines from it every frame.

use super::pipeline::{self, texture_entry, uniform_entry};
use super::scene::{self, Frame, Layer, Layers};
use super::view::View;
use bytemuck::{Pod, Zeroable};

/// Element texture width in texels (WebGL2 guarantees 2048).
pub const ELEMENT_TEXTURE_WIDTH: u32 = 1024;
/// Format of the field texture: `(u, v, cos phase, sin phase)`; filterable and renderable on
/// WebGPU, Vulkan and WebGL2 (with `EXT_color_buffer_float`/half float).
pub const FIELD_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// How the field texture is filled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FieldPath {
    /// A compute shader writes a storage texture (native, WebGPU).
    #[default]
    Compute,
    /// A fragment shader renders into the texture (WebGL2, which has no compute; selectable natively).
    Fragment,
}

impl FieldPath {
    /// The best path `device` supports: compute when it has compute shaders.
    pub fn best_for(adapter_flags: wgpu::DownlevelFlags) -> Self {
        if adapter_flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS) {
            FieldPath::Compute
        } else {
            FieldPath::Fragment
        }
    }

    /// Name for read-outs.
    pub fn name(self) -> &'static str {
        match self {
            FieldPath::Compute => "compute",
            FieldPath::Fragment => "fragment",
        }
    }
}

fn field_source(pass: &str) -> String {
    pipeline::with_fullscreen(&format!(
        "{}\n{}\n{}",
        include_str!("../../shaders/flow.wgsl"),
        include_str!("../../shaders/field_common.wgsl"),
        pass
    ))
}

/// WGSL of the fragment field evaluation pass.
pub fn field_eval_source() -> String {
    field_source(include_str!("../../shaders/field_eval.wgsl"))
}

/// WGSL of the compute field evaluation pass.
pub fn field_compute_source() -> String {
    field_source(include_str!("../../shaders/field_compute.wgsl"))
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FieldUniforms {
    world_from_clip: [f32; 4],
    freestream: [f32; 4],
    sink: [f32; 4],
    params: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct CompositeUniforms {
    world_from_clip: [f32; 4],
    style: [f32; 4],
    layers: [f32; 4],
}

/// Evaluates the flow per texel of a field texture whenever the flow or the view changes.
pub struct FieldPass {
    path: FieldPath,
    render_pipeline: Option<wgpu::RenderPipeline>,
    compute_pipeline: Option<wgpu::ComputePipeline>,
    layout: wgpu::BindGroupLayout,
    uniforms: wgpu::Buffer,
    elements: wgpu::Texture,
    element_capacity: u32,
    bind_group: wgpu::BindGroup,
    field: wgpu::Texture,
    field_view: wgpu::TextureView,
    /// Field texture size (texels).
    pub size: (u32, u32),
    dirty: bool,
    /// Bumped whenever the field or element texture is replaced (see [`FieldPass::textures_version`]).
    textures_version: u64,
}

fn element_texture(device: &wgpu::Device, texels: u32) -> wgpu::Texture {
    let rows = texels.div_ceil(ELEMENT_TEXTURE_WIDTH).max(1);
    pipeline::texture_2d(
        device,
        "panel elements",
        (ELEMENT_TEXTURE_WIDTH, rows),
        wgpu::TextureFormat::Rgba32Float,
        wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
    )
}

fn field_texture(device: &wgpu::Device, size: (u32, u32), path: FieldPath) -> wgpu::Texture {
    let target = match path {
        FieldPath::Compute => wgpu::TextureUsages::STORAGE_BINDING,
        FieldPath::Fragment => wgpu::TextureUsages::RENDER_ATTACHMENT,
    };
    let usage = target | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
    pipeline::texture_2d(device, "field", size, FIELD_FORMAT, usage)
}

fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    source: &str,
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let module = pipeline::shader(device, label, source);
    pipeline::render_pipeline(
        device, label, &module, layout, "vs_main", "fs_main", format, None,
    )
}

impl FieldPass {
    /// Create the pass with a field texture of `size` texels filled by `path`.
    pub fn new(device: &wgpu::Device, size: (u32, u32), path: FieldPath) -> Self {
        let stages = wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE;
        let mut entries = vec![uniform_entry(0, stages), texture_entry(1, false, stages)];
        if path == FieldPath::Compute {
            entries.push(pipeline::storage_entry(2, FIELD_FORMAT));
        }
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("field eval"),
            entries: &entries,
        });
        let (render_pipeline, compute_pipeline) = match path {
            FieldPath::Fragment => (
                Some(fullscreen_pipeline(
                    device,
                    "field eval",
                    &field_eval_source(),
                    &layout,
                    FIELD_FORMAT,
                )),
                None,
            ),
            FieldPath::Compute => {
                let module = pipeline::shader(device, "field compute", &field_compute_source());
                let pipeline = pipeline::compute_pipeline(
                    device,
                    "field compute",
                    &module,
                    &layout,
                    "cs_main",
                );
                (None, Some(pipeline))
            }
        };
        let uniforms = pipeline::uniform_buffer(
            device,
            "field uniforms",
            std::mem::size_of::<FieldUniforms>(),
        );
        let element_capacity = ELEMENT_TEXTURE_WIDTH;
        let elements = element_texture(device, element_capacity);
        let field = field_texture(device, size, path);
        let field_view = field.create_view(&Default::default());
        let bind_group = Self::bind(device, &layout, &uniforms, &elements, path, &field_view);
        FieldPass {
            path,
            render_pipeline,
            compute_pipeline,
            layout,
            uniforms,
            elements,
            element_capacity,
            bind_group,
            field,
            field_view,
            size,
            dirty: true,
            textures_version: 0,
        }
    }

    fn bind(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        uniforms: &wgpu::Buffer,
        elements: &wgpu::Texture,
        path: FieldPath,
        field_view: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        let view = elements.create_view(&Default::default());
        let mut entries = vec![
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&view),
            },
        ];
        if path == FieldPath::Compute {
            entries.push(wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::TextureView(field_view),
            });
        }
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("field eval"),
            layout,
            entries: &entries,
        })
    }

    fn rebind(&mut self, device: &wgpu::Device) {
        self.textures_version += 1;
        self.bind_group = Self::bind(
            device,
            &self.layout,
            &self.uniforms,
            &self.elements,
            self.path,
            &self.field_view,
        );
    }

    /// Resize the field texture (marks the field for re-evaluation).
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        if size != self.size {
            self.size = size;
            self.field = field_texture(device, size, self.path);
            self.field_view = self.field.create_view(&Default::default());
            self.rebind(device);
            self.dirty = true;
        }
    }

    /// The field texture's view.
    pub fn field_view(&self) -> &wgpu::TextureView {
        &self.field_view
    }

    /// Changes whenever the field or element texture is replaced: passes that bind them rebuild
    /// their bind groups only then, not every frame.
    pub fn textures_version(&self) -> u64 {
        self.textures_version
    }

    /// A view of the panel element texture (read by the particle pass's spawn test).
    pub fn elements_view(&self) -> wgpu::TextureView {
        self.elements.create_view(&Default::default())
    }

    /// The field texture itself (for readback in tests).
    pub fn field_texture(&self) -> &wgpu::Texture {
        &self.field
    }

    /// Upload a new flow and view; the field is re-evaluated at the next [`FieldPass::render`].
    pub fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        view: &View,
    ) {
        let packed = scene::pack_elements(frame.flow);
        let texels = packed.len() as u32;
        if texels > self.element_capacity {
            self.element_capacity = texels.div_ceil(ELEMENT_TEXTURE_WIDTH) * ELEMENT_TEXTURE_WIDTH;
            self.elements = element_texture(device, self.element_capacity);
            self.rebind(device);
        }
        if !packed.is_empty() {
            let rows = texels.div_ceil(ELEMENT_TEXTURE_WIDTH);
            let mut data = packed;
            data.resize((rows * ELEMENT_TEXTURE_WIDTH) as usize, [0.0; 4]);
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.elements,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                bytemuck::cast_slice(&data),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(ELEMENT_TEXTURE_WIDTH * 16),
                    rows_per_image: Some(rows),
                },
                wgpu::Extent3d {
                    width: ELEMENT_TEXTURE_WIDTH,
                    height: rows,
                    depth_or_array_layers: 1,
                },
            );
        }
        let flow = frame.flow;
        let spacing = scene::psi_spacing(
            flow,
            frame.arena.1.y - frame.arena.0.y,
            scene::ISOLINES_ACROSS_ARENA,
        );
        let sink = flow.sink.map_or([0.0; 4], |s| {
            [
                s.position.x as f32,
                s.position.y as f32,
                s.strength as f32,
                1.0,
            ]
        });
        let u = FieldUniforms {
            world_from_clip: view.world_from_clip(),
            freestream: [
                flow.freestream.x as f32,
                flow.freestream.y as f32,
                spacing as f32,
                flow.elements.len() as f32,
            ],
            sink,
            params: [
                ELEMENT_TEXTURE_WIDTH as f32,
                self.size.0 as f32,
                self.size.1 as f32,
                frame.parts.hidden_bits() as f32,
            ],
        };
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&u));
        self.dirty = true;
    }

    /// Whether the field texture lags the last uploaded flow or view (the next
    /// [`FieldPass::render`] evaluates it).
    pub fn out_of_date(&self) -> bool {
        self.dirty
    }

    /// Evaluate the field into the field texture if it is out of date.
    pub fn render(&mut self, encoder: &mut wgpu::CommandEncoder) {
        if !self.dirty {
            return;
        }
        self.dirty = false;
        if let Some(pipeline) = &self.compute_pipeline {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("field compute"),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.dispatch_workgroups(self.size.0.div_ceil(8), self.size.1.div_ceil(8), 1);
        } else if let Some(pipeline) = &self.render_pipeline {
            let mut pass = pipeline::clear_pass(encoder, "field eval", &self.field_view);
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

/// Draws the field texture as speed colours plus isolines.
pub struct CompositePass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniforms: wgpu::Buffer,
    sampler: wgpu::Sampler,
    bind_group: Option<wgpu::BindGroup>,
    decode_srgb: bool,
    /// The field texture version the bind group was made for.
    bound_version: Option<u64>,
}

impl CompositePass {
    /// Create the pass for a target of `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("composite"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                texture_entry(1, true, wgpu::ShaderStages::FRAGMENT),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline = fullscreen_pipeline(
            device,
            "composite",
            &pipeline::with_fullscreen(include_str!("../../shaders/composite.wgsl")),
            &layout,
            format,
        );
        let uniforms = pipeline::uniform_buffer(
            device,
            "composite uniforms",
            std::mem::size_of::<CompositeUniforms>(),
        );
        let sampler = pipeline::linear_clamp_sampler(device, "field");
        CompositePass {
            pipeline,
            layout,
            uniforms,
            sampler,
            bind_group: None,
            decode_srgb: format.is_srgb(),
            bound_version: None,
        }
    }

    /// Upload the style for `frame` and bind the field texture of `field` (again only when it
    /// was replaced).
    pub fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
        view: &View,
        layers: &Layers,
        field: &FieldPass,
    ) {
        let spacing = scene::psi_spacing(
            frame.flow,
            frame.arena.1.y - frame.arena.0.y,
            scene::ISOLINES_ACROSS_ARENA,
        );
        let u = CompositeUniforms {
            world_from_clip: view.world_from_clip(),
            style: [
                (scene::SPEED_COLOUR_RANGE * scene::reference_speed(frame.flow)) as f32,
                spacing as f32,
                view.meters_per_pixel() as f32,
                1.6,
            ],
            layers: [
                f32::from(u8::from(layers.contains(Layer::Speed))),
                f32::from(u8::from(layers.contains(Layer::Streamlines))),
                f32::from(u8::from(self.decode_srgb)),
                0.0,
            ],
        };
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&u));
        if self.bound_version == Some(field.textures_version()) {
            return;
        }
        self.bound_version = Some(field.textures_version());
        self.bind_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("composite"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(field.field_view()),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        }));
    }

    /// Draw into an open render pass.
    pub fn render(&self, pass: &mut wgpu::RenderPass<'_>) {
        if let Some(bg) = &self.bind_group {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, bg, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

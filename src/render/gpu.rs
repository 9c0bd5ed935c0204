//! The one GPU set-up: adapter, device and queue with the limits and the error messages in one
//! place, for the page (WebGPU or WebGL2 on a canvas), the native window and headless rendering.

use super::field_pass::FieldPath;
use super::{Renderer, particle_pass};
use crate::error::{Error, Result};

/// An adapter with its device and queue, and what the renderer can use on it.
pub struct Gpu {
    /// The adapter (for capability queries).
    pub adapter: wgpu::Adapter,
    /// Device.
    pub device: wgpu::Device,
    /// Queue.
    pub queue: wgpu::Queue,
    /// What the adapter says about itself.
    pub info: wgpu::AdapterInfo,
    /// The best field path the adapter supports.
    pub path: FieldPath,
}

impl Gpu {
    /// The best adapter of `instance` (one that can present to `compatible_surface` when
    /// given) and a device on it with downlevel limits (WebGL2's on a GL adapter) at the
    /// adapter's resolution. Validation errors nobody captured are logged.
    pub async fn new(
        instance: &wgpu::Instance,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu> {
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                compatible_surface,
                force_fallback_adapter: false,
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| Error::Gpu(no_adapter_message(compatible_surface.is_some(), &e)))?;
        let info = adapter.get_info();
        let limits = if info.backend == wgpu::Backend::Gl {
            wgpu::Limits::downlevel_webgl2_defaults()
        } else {
            wgpu::Limits::downlevel_defaults()
        }
        .using_resolution(adapter.limits());
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("panelnav"),
                required_features: wgpu::Features::empty(),
                required_limits: limits,
                experimental_features: Default::default(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: Default::default(),
            })
            .await
            .map_err(|e| Error::Gpu(format!("could not open a device on {}: {e}", info.name)))?;
        device.on_uncaptured_error(std::sync::Arc::new(|e| log::error!("wgpu: {e}")));
        let path = FieldPath::best_for(adapter.get_downlevel_capabilities().flags);
        Ok(Gpu {
            adapter,
            device,
            queue,
            info,
            path,
        })
    }

    /// `name (backend, device type)`.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.backend, self.info.device_type
        )
    }

    /// The backend as the page names it: `WebGPU`, `WebGL2`, or wgpu's name.
    pub fn backend_name(&self) -> &'static str {
        backend_name(self.info.backend)
    }

    /// Whether the adapter is a CPU (software) implementation.
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    /// Whether the particle layer can run here when the field is filled by `path`.
    pub fn particles_supported(&self, path: FieldPath) -> bool {
        particle_pass::particles_supported(&self.adapter, path)
    }

    /// A renderer for targets of `format` and `size` with the field at `1 / field_divisor` of
    /// the resolution, filled by `path`, with particles where the adapter allows them.
    pub fn renderer(
        &self,
        format: wgpu::TextureFormat,
        size: (u32, u32),
        field_divisor: u32,
        path: FieldPath,
    ) -> Renderer {
        Renderer::new(
            &self.device,
            format,
            size,
            field_divisor,
            path,
            self.particles_supported(path),
        )
    }

    /// The configuration of `surface` at `width` x `height`: a plain (not sRGB) format where
    /// offered (the shaders write display-ready colours), vsync, the first alpha mode.
    pub fn surface_config(
        &self,
        surface: &wgpu::Surface<'_>,
        width: u32,
        height: u32,
    ) -> Result<wgpu::SurfaceConfiguration> {
        let caps = surface.get_capabilities(&self.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| Error::Gpu("the surface offers no texture format".into()))?;
        Ok(wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: width.max(1),
            height: height.max(1),
            present_mode: wgpu::PresentMode::Fifo,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: Default::default(),
        })
    }
}

/// The backend as the page names it.
pub fn backend_name(backend: wgpu::Backend) -> &'static str {
    match backend {
        wgpu::Backend::BrowserWebGpu => "WebGPU",
        wgpu::Backend::Gl => "WebGL2",
        wgpu::Backend::Vulkan => "Vulkan",
        wgpu::Backend::Metal => "Metal",
        wgpu::Backend::Dx12 => "DX12",
        _ => "other",
    }
}

/// What to tell the user when no adapter was found.
fn no_adapter_message(for_surface: bool, e: &dyn std::fmt::Display) -> String {
    if cfg!(target_arch = "wasm32") {
        format!("this browser offers neither WebGPU nor WebGL2 ({e})")
    } else if for_surface {
        format!("no GPU adapter can draw to this window ({e})")
    } else {
        format!(
            "no GPU adapter found ({e}); for a software Vulkan adapter install \
             `mesa-vulkan-drivers libvulkan1` (Debian/Ubuntu)"
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_messages() {
        assert_eq!(backend_name(wgpu::Backend::Gl), "WebGL2");
        assert_eq!(backend_name(wgpu::Backend::BrowserWebGpu), "WebGPU");
        assert!(no_adapter_message(false, &"none").contains("mesa-vulkan-drivers"));
        assert!(no_adapter_message(true, &"none").contains("window"));
    }
}

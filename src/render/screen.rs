//! The one frame loop on a window or canvas surface: keep the surface sized, fit the view to
//! the arena (through the user's [`Camera`]), draw with [`Renderer::draw`], present; used by
//! the page and the native window.

use super::camera::Camera;
use super::gpu::Gpu;
use super::scene::{Frame, Layers};
use super::view::View;
use super::{FieldPath, Renderer};
use crate::error::Result;

/// A surface with its renderer and view.
pub struct Screen {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The renderer drawing into the surface.
    pub renderer: Renderer,
    /// The view of the last frame.
    pub view: View,
    /// The arena's fitted view of the last frame (what [`Camera`] operations start from).
    pub fitted: View,
    /// The user's pan and zoom.
    pub camera: Camera,
    force_field: bool,
}

impl Screen {
    /// Configure `surface` at `size` pixels with a renderer whose field runs at
    /// `1 / field_divisor` of the resolution by `path`.
    pub fn new(
        gpu: &Gpu,
        surface: wgpu::Surface<'static>,
        size: (u32, u32),
        field_divisor: u32,
        path: FieldPath,
    ) -> Result<Screen> {
        let config = gpu.surface_config(&surface, size.0, size.1)?;
        surface.configure(&gpu.device, &config);
        let size = (config.width, config.height);
        let renderer = gpu.renderer(config.format, size, field_divisor, path);
        Ok(Screen {
            surface,
            config,
            renderer,
            view: View::fit(glam::DVec2::ZERO, glam::DVec2::ONE, size.0, size.1, 0.0),
            fitted: View::fit(glam::DVec2::ZERO, glam::DVec2::ONE, size.0, size.1, 0.0),
            camera: Camera::FIT,
            force_field: true,
        })
    }

    /// The surface size (px).
    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// Follow a resized window or canvas (nothing happens when the size is the same).
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        let size = (size.0.max(1), size.1.max(1));
        if size == self.size() {
            return;
        }
        self.config.width = size.0;
        self.config.height = size.1;
        self.surface.configure(device, &self.config);
        self.renderer.resize(device, size);
        self.force_field = true;
    }

    /// Re-evaluate the field at the next frame (after loading another scene).
    pub fn redraw_field(&mut self) {
        self.force_field = true;
    }

    /// Draw `frame` with `layers` and present it. `flow_changed` re-evaluates the field (so do
    /// a resize and a lost surface). A frame the surface cannot take now is skipped.
    pub fn draw(&mut self, gpu: &Gpu, frame: &Frame, layers: &Layers, flow_changed: bool) {
        self.fitted = View::of_arena(frame.arena, self.config.width, self.config.height);
        let view = self.camera.view(&self.fitted);
        // A new view is a new field: evaluated afresh for it, never a scaled old picture.
        if view != self.view {
            self.force_field = true;
        }
        self.view = view;
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            other => {
                log::warn!("skipping a frame: {other:?}");
                self.surface.configure(&gpu.device, &self.config);
                self.force_field = true;
                return;
            }
        };
        let target = texture.texture.create_view(&Default::default());
        let redraw = flow_changed || std::mem::take(&mut self.force_field);
        self.renderer.draw(
            &gpu.device,
            &gpu.queue,
            frame,
            &self.view,
            layers,
            redraw,
            &target,
        );
        gpu.queue.present(texture);
    }
}

//! Pan and zoom on top of the arena's fitted view: a zoom factor and a centre, applied to
//! [`View::of_arena`] each frame, so a resize or another scene keeps the user's framing.
//! Every operation takes the fitted view of the current frame and works in its pixels
//! (top-left origin, y down, as [`View::world_from_pixel`]).

use super::view::View;
use glam::DVec2;

/// Smallest zoom (the fitted view is 1; below 1 the arena shrinks inside the canvas).
pub const MIN_ZOOM: f64 = 0.5;
/// Largest zoom.
pub const MAX_ZOOM: f64 = 64.0;
/// Zoom factor of one zoom-in button press (zoom-out divides by it).
pub const ZOOM_STEP: f64 = 1.5;

/// The user's framing of the arena: how much it is magnified and where it is centred.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Magnification over the fitted view (1: the whole arena fits).
    zoom: f64,
    /// Centre of the view relative to the fitted view's centre (m).
    offset_m: DVec2,
}

impl Default for Camera {
    fn default() -> Self {
        Camera::FIT
    }
}

impl Camera {
    /// The fitted view: the whole arena with its margin.
    pub const FIT: Camera = Camera {
        zoom: 1.0,
        offset_m: DVec2::ZERO,
    };

    /// The magnification over the fitted view.
    pub fn zoom(&self) -> f64 {
        self.zoom
    }

    /// Whether this is the fitted view.
    pub fn is_fit(&self) -> bool {
        *self == Camera::FIT
    }

    /// Back to the fitted view.
    pub fn fit(&mut self) {
        *self = Camera::FIT;
    }

    /// The view this camera sees, given the fitted view `fitted` of the frame.
    pub fn view(&self, fitted: &View) -> View {
        if self.is_fit() {
            return *fitted;
        }
        let half = 0.5 * (fitted.world_max - fitted.world_min) / self.zoom;
        let center = 0.5 * (fitted.world_min + fitted.world_max) + self.offset_m;
        View {
            world_min: center - half,
            world_max: center + half,
            ..*fitted
        }
    }

    /// Multiply the zoom by `factor` (clamped to [`MIN_ZOOM`], [`MAX_ZOOM`]) keeping the world
    /// point under pixel `pixel` where it is.
    pub fn zoom_about(&mut self, fitted: &View, pixel: DVec2, factor: f64) {
        if !factor.is_finite() || factor <= 0.0 || !pixel.is_finite() {
            return;
        }
        let before = self.view(fitted);
        let anchor_m = before.world_from_pixel(pixel);
        let zoom = (self.zoom * factor).clamp(MIN_ZOOM, MAX_ZOOM);
        let center = 0.5 * (before.world_min + before.world_max);
        // The anchor keeps its pixel when its offset from the centre scales with 1 / zoom.
        let new_center = anchor_m - (anchor_m - center) * (self.zoom / zoom);
        self.zoom = zoom;
        self.set_center(fitted, new_center);
    }

    /// Zoom by `factor` about the middle of the view.
    pub fn zoom_centered(&mut self, fitted: &View, factor: f64) {
        let middle = 0.5 * DVec2::new(fitted.width_px as f64, fitted.height_px as f64);
        self.zoom_about(fitted, middle, factor);
    }

    /// Move the picture by `delta_px` pixels (a drag to the right shows what lies left).
    pub fn pan_by_pixels(&mut self, fitted: &View, delta_px: DVec2) {
        if !delta_px.is_finite() {
            return;
        }
        let v = self.view(fitted);
        let m_per_px = v.meters_per_pixel();
        let center = 0.5 * (v.world_min + v.world_max);
        // Pixels grow downwards, metres upwards.
        self.set_center(
            fitted,
            center - DVec2::new(delta_px.x, -delta_px.y) * m_per_px,
        );
    }

    /// Centre the view on `center_m`, kept within the fitted view so that some of the arena
    /// always shows.
    fn set_center(&mut self, fitted: &View, center_m: DVec2) {
        let clamped = center_m.clamp(fitted.world_min, fitted.world_max);
        self.offset_m = clamped - 0.5 * (fitted.world_min + fitted.world_max);
        // Snap back to the exact fitted view, so that "fit" compares equal after zooming out.
        if (self.zoom - 1.0).abs() < 1e-9 && self.offset_m.length() < 1e-12 {
            *self = Camera::FIT;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fitted() -> View {
        View::of_arena((DVec2::ZERO, DVec2::new(2.4, 3.4)), 800, 600)
    }

    #[test]
    fn fit_is_the_arena_view() {
        let f = fitted();
        assert_eq!(Camera::FIT.view(&f), f);
    }

    #[test]
    fn zoom_keeps_the_point_under_the_pointer() {
        let f = fitted();
        let mut c = Camera::FIT;
        let pixel = DVec2::new(610.0, 140.0);
        let w = c.view(&f).world_from_pixel(pixel);
        c.zoom_about(&f, pixel, 3.0);
        let v = c.view(&f);
        assert!(v.world_from_pixel(pixel).distance(w) < 1e-9);
        let width = |v: &View| v.world_max.x - v.world_min.x;
        assert!((width(&v) - width(&f) / 3.0).abs() < 1e-12);
        // Square pixels survive the zoom.
        let size = v.world_max - v.world_min;
        assert!((size.x / 800.0 - size.y / 600.0).abs() < 1e-12);
    }

    #[test]
    fn zoom_is_clamped_and_zooming_back_fits() {
        let f = fitted();
        let mut c = Camera::FIT;
        for _ in 0..40 {
            c.zoom_centered(&f, ZOOM_STEP);
        }
        assert_eq!(c.zoom(), MAX_ZOOM);
        for _ in 0..60 {
            c.zoom_centered(&f, 1.0 / ZOOM_STEP);
        }
        assert_eq!(c.zoom(), MIN_ZOOM);
        c.fit();
        assert!(c.is_fit());
        c.zoom_centered(&f, 2.0);
        c.zoom_centered(&f, 0.5);
        assert!(c.is_fit(), "{c:?}");
    }

    #[test]
    fn pan_moves_the_picture_with_the_pointer() {
        let f = fitted();
        let mut c = Camera::FIT;
        c.zoom_centered(&f, 4.0);
        let pixel = DVec2::new(300.0, 300.0);
        let w = c.view(&f).world_from_pixel(pixel);
        let delta = DVec2::new(25.0, -40.0);
        c.pan_by_pixels(&f, delta);
        // The world point that was under the pointer follows it.
        assert!(c.view(&f).world_from_pixel(pixel + delta).distance(w) < 1e-9);
    }

    #[test]
    fn pan_keeps_the_centre_over_the_arena_view() {
        let f = fitted();
        let mut c = Camera::FIT;
        c.zoom_centered(&f, 2.0);
        c.pan_by_pixels(&f, DVec2::new(1e7, 1e7));
        let v = c.view(&f);
        let center = 0.5 * (v.world_min + v.world_max);
        assert!((center.x - f.world_min.x).abs() < 1e-9);
        assert!((center.y - f.world_max.y).abs() < 1e-9);
        // Nonsense input changes nothing.
        let before = c;
        c.pan_by_pixels(&f, DVec2::new(f64::NAN, 0.0));
        c.zoom_about(&f, DVec2::ZERO, f64::INFINITY);
        c.zoom_about(&f, DVec2::ZERO, -2.0);
        assert_eq!(c, before);
    }
}

//! The one world <-> screen transform: world metres to pixels with the aspect ratio preserved.

use glam::DVec2;

/// Margin around the arena in every view (fraction of its larger side).
pub const ARENA_MARGIN: f64 = 0.02;

/// Maps a world rectangle onto a viewport of `width_px` x `height_px`, letterboxed so that
/// one metre is the same number of pixels in x and y. Pixel (0, 0) is the top-left corner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Visible world rectangle, lower-left (m).
    pub world_min: DVec2,
    /// Visible world rectangle, upper-right (m).
    pub world_max: DVec2,
    /// Viewport width (px).
    pub width_px: u32,
    /// Viewport height (px).
    pub height_px: u32,
}

impl View {
    /// Fit `[min, max]` plus a margin (fraction of the larger side) into the viewport.
    pub fn fit(min: DVec2, max: DVec2, width_px: u32, height_px: u32, margin: f64) -> View {
        let w = width_px.max(1) as f64;
        let h = height_px.max(1) as f64;
        let size = (max - min).max(DVec2::splat(1e-9));
        let pad = size.max_element() * margin;
        let (min, size) = (min - DVec2::splat(pad), size + DVec2::splat(2.0 * pad));
        let m_per_px = (size.x / w).max(size.y / h);
        let visible = DVec2::new(w, h) * m_per_px;
        let center = min + 0.5 * size;
        View {
            world_min: center - 0.5 * visible,
            world_max: center + 0.5 * visible,
            width_px: width_px.max(1),
            height_px: height_px.max(1),
        }
    }

    /// The view every front-end uses: the arena `(min, max)` with a [`ARENA_MARGIN`] margin.
    pub fn of_arena(arena: (DVec2, DVec2), width_px: u32, height_px: u32) -> View {
        View::fit(arena.0, arena.1, width_px, height_px, ARENA_MARGIN)
    }

    /// Metres per pixel.
    pub fn meters_per_pixel(&self) -> f64 {
        (self.world_max.x - self.world_min.x) / self.width_px as f64
    }

    /// `[sx, sy, ox, oy]` with `clip = world * s + o`.
    pub fn clip_from_world(&self) -> [f32; 4] {
        let size = self.world_max - self.world_min;
        let s = DVec2::new(2.0 / size.x, 2.0 / size.y);
        let o = -DVec2::ONE - self.world_min * s;
        [s.x as f32, s.y as f32, o.x as f32, o.y as f32]
    }

    /// `[sx, sy, ox, oy]` with `world = clip * s + o`.
    pub fn world_from_clip(&self) -> [f32; 4] {
        let half = 0.5 * (self.world_max - self.world_min);
        let center = self.world_min + half;
        [
            half.x as f32,
            half.y as f32,
            center.x as f32,
            center.y as f32,
        ]
    }

    /// World point under a pixel position (pixels from the top-left, y down).
    pub fn world_from_pixel(&self, px: DVec2) -> DVec2 {
        let f = DVec2::new(
            px.x / self.width_px as f64,
            1.0 - px.y / self.height_px as f64,
        );
        self.world_min + f * (self.world_max - self.world_min)
    }

    /// Pixel position of a world point.
    pub fn pixel_from_world(&self, p: DVec2) -> DVec2 {
        let f = (p - self.world_min) / (self.world_max - self.world_min);
        DVec2::new(
            f.x * self.width_px as f64,
            (1.0 - f.y) * self.height_px as f64,
        )
    }

    /// Height over width of the rectangle [`View::of_arena`] frames (the arena and its margin):
    /// a viewport of this aspect shows the arena with no letterbox bands.
    pub fn arena_aspect(arena: (DVec2, DVec2)) -> f64 {
        let size = (arena.1 - arena.0).max(DVec2::splat(1e-9));
        let framed = size + DVec2::splat(2.0 * size.max_element() * ARENA_MARGIN);
        framed.y / framed.x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixel_round_trip_and_square_pixels() {
        let v = View::fit(DVec2::ZERO, DVec2::new(2.4, 3.4), 800, 600, 0.02);
        let p = DVec2::new(1.1, 2.2);
        assert!(v.world_from_pixel(v.pixel_from_world(p)).distance(p) < 1e-12);
        let size = v.world_max - v.world_min;
        assert!((size.x / 800.0 - size.y / 600.0).abs() < 1e-12);
        assert!(v.world_min.y <= -0.0 && v.world_max.y >= 3.4);
    }

    #[test]
    fn a_viewport_of_the_arena_aspect_has_no_letterbox_bands() {
        for arena in [
            (DVec2::ZERO, DVec2::new(2.4, 3.4)),
            (DVec2::new(-1.0, 0.5), DVec2::new(5.0, 2.5)),
        ] {
            let aspect = View::arena_aspect(arena);
            let (w, h) = (1000, (1000.0 * aspect).round() as u32);
            let v = View::of_arena(arena, w, h);
            // Both sides carry exactly the margin of the larger side (to a pixel's rounding).
            let pad = (arena.1 - arena.0).max_element() * ARENA_MARGIN;
            let px_m = v.meters_per_pixel();
            for (lo, hi) in [(v.world_min, arena.0), (arena.1, v.world_max)] {
                let band = hi - lo;
                assert!((band.x - pad).abs() < px_m, "x band {} vs {pad}", band.x);
                assert!((band.y - pad).abs() < px_m, "y band {} vs {pad}", band.y);
            }
        }
        // The paper arena (2.4 x 3.4 m) is taller than wide: a phone-width canvas is taller.
        let paper = View::arena_aspect((DVec2::ZERO, DVec2::new(2.4, 3.4)));
        assert!((paper - 3.536 / 2.536).abs() < 1e-9, "{paper}");
    }
}

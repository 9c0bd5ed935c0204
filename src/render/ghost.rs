//! The APF ghost of the planner comparison in the overlay: its path in translucent violet (so
//! the flow leader's trail stays readable under it), the ghost robot, and a cross in a ring
//! where it stalled.

use super::frame::Frame;
use super::overlay::Painter;
use glam::DVec2;

/// The ghost's path (translucent violet).
pub const GHOST_PATH: [f32; 4] = [0.72, 0.52, 1.0, 0.55];
/// The ghost robot.
pub const GHOST_ROBOT: [f32; 4] = [0.72, 0.52, 1.0, 0.6];
/// The stall marker.
pub const GHOST_STALL: [f32; 4] = [1.0, 0.3, 0.85, 0.95];

/// Draw the ghost of `frame`, if it has one.
pub(super) fn draw(p: &mut Painter, frame: &Frame) {
    let Some(ghost) = frame.ghost else {
        return;
    };
    p.polyline(ghost.path(), false, 2.0, GHOST_PATH);
    let (pos, theta) = ghost.pose();
    let r = frame.robot_radius.max(0.02);
    p.disc(pos, r, GHOST_ROBOT);
    let h = DVec2::new(theta.cos(), theta.sin());
    p.segment(pos, pos + h * r, 2.0, [0.1, 0.05, 0.2, 0.8]);
    if let Some(at) = ghost.stalled_at() {
        let ring = crate::geometry::circle_polygon(at, 2.0 * r, 32, 0.0);
        p.polyline(&ring, true, 2.5, GHOST_STALL);
        for d in [DVec2::new(1.0, 1.0), DVec2::new(1.0, -1.0)] {
            let arm = d * (1.3 * r);
            p.segment(at - arm, at + arm, 2.5, GHOST_STALL);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::overlay::overlay;
    use crate::render::view::View;
    use crate::session::{Layers, Session};
    use crate::sim::presets;

    #[test]
    fn the_ghost_draws_its_path_and_a_stall_marker_once_it_stalls() {
        let mut s = Session::new(presets::preset("u-trap").expect("preset"), None).expect("ok");
        s.set_ghost(true).expect("on");
        s.steps_per_frame = 10;
        let view = View::fit(DVec2::ZERO, DVec2::new(2.4, 3.4), 240, 340, 0.0);
        let colours = |s: &Session| {
            let mut frame = Frame::from_simulation(&s.sim, s.predicted());
            frame.ghost = s.ghost();
            let verts = overlay(&frame, &view, &Layers::none());
            let has = |c: [f32; 4]| verts.iter().any(|v| v.color == c);
            (has(GHOST_PATH), has(GHOST_STALL))
        };
        s.tick(0.0).expect("tick");
        assert_eq!(colours(&s), (true, false));
        while s.ghost().is_some_and(|g| g.running()) {
            s.tick(0.0).expect("tick");
        }
        assert_eq!(colours(&s), (true, true));
        // Without the ghost in the frame, none of it.
        let frame = Frame::from_simulation(&s.sim, s.predicted());
        let verts = overlay(&frame, &view, &Layers::none());
        assert!(!verts.iter().any(|v| v.color == GHOST_PATH));
    }
}

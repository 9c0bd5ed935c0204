//! Synthetic laser hits the sensing layer's unit tests share (test builds only).

use glam::DVec2;

/// `n` hits on the part of a circle facing `eye`, 2.6 rad of arc centred on the eye's side.
pub(crate) fn visible_arc(center: DVec2, radius: f64, eye: DVec2, n: usize) -> Vec<DVec2> {
    let facing = (eye - center).to_angle();
    (0..n)
        .map(|k| {
            let a = facing - 1.3 + 2.6 * k as f64 / (n - 1) as f64;
            center + radius * DVec2::from_angle(a)
        })
        .collect()
}

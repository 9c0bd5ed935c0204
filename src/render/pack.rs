//! The flow's elements packed for the GPU (the element texture the field and particle shaders
//! read).

use crate::panel::{Element, Flow};

/// Elements packed two RGBA32F texels each: `(ax, ay, bx, by)`, `(sigma, gamma, kind, 0)`
/// (kinds as in `shaders/flow.wgsl`: 0 panel, 1 point vortex, 2 point source, 3 linear
/// vortex with `(gamma_a, gamma_b)` in place of `(sigma, gamma)`, 4 flux source).
pub fn pack_elements(flow: &Flow) -> Vec<[f32; 4]> {
    let mut out = Vec::with_capacity(flow.elements.len() * 2);
    for e in &flow.elements {
        let (t0, t1) = match *e {
            Element::Panel { a, b, sigma, gamma } => (
                [a.x as f32, a.y as f32, b.x as f32, b.y as f32],
                [sigma as f32, gamma as f32, 0.0, 0.0],
            ),
            Element::LinearVortex {
                a,
                b,
                gamma_a,
                gamma_b,
            } => (
                [a.x as f32, a.y as f32, b.x as f32, b.y as f32],
                [gamma_a as f32, gamma_b as f32, 3.0, 0.0],
            ),
            Element::FluxSource { pos, q } => (
                [pos.x as f32, pos.y as f32, 0.0, 0.0],
                [q as f32, 0.0, 4.0, 0.0],
            ),
            Element::PointVortex { pos, gamma } => (
                [pos.x as f32, pos.y as f32, 0.0, 0.0],
                [0.0, gamma as f32, 1.0, 0.0],
            ),
            Element::PointSource { pos, q } => (
                [pos.x as f32, pos.y as f32, 0.0, 0.0],
                [q as f32, 0.0, 2.0, 0.0],
            ),
        };
        out.push(t0);
        out.push(t1);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn two_texels_per_element_with_the_kind_in_the_second() {
        let flow = Flow {
            elements: vec![
                Element::Panel {
                    a: DVec2::ZERO,
                    b: DVec2::X,
                    sigma: 0.5,
                    gamma: -0.25,
                },
                Element::PointVortex {
                    pos: DVec2::new(2.0, 3.0),
                    gamma: 1.5,
                },
            ],
            ..Default::default()
        };
        let packed = pack_elements(&flow);
        assert_eq!(packed.len(), 4);
        assert_eq!(packed[0], [0.0, 0.0, 1.0, 0.0]);
        assert_eq!(packed[1], [0.5, -0.25, 0.0, 0.0]);
        assert_eq!(packed[2], [2.0, 3.0, 0.0, 0.0]);
        assert_eq!(packed[3], [0.0, 1.5, 1.0, 0.0]);
    }
}

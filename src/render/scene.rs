//! What one frame shows and how it is coloured, in one place for the passes and the front-ends:
//! the [`Frame`] ([`super::frame`]), the layers ([`crate::session::layers`]), the element
//! packing ([`super::pack`]), the colour maps and legend ([`super::legend`]) and the overlay's
//! tessellation ([`super::overlay`]).

pub use super::frame::Frame;
pub use super::legend::{
    ISOLINES_ACROSS_ARENA, Legend, PanelStrengths, SPEED_COLOUR_RANGE, panel_strengths,
    psi_spacing, reference_speed, strength_colour,
};
pub use super::overlay::{OverlayVertex, overlay};
pub use super::pack::pack_elements;
pub use crate::geometry::triangulate::triangulate;
pub use crate::session::layers::{Layer, Layers};

//! What a viewer can switch on and off: one [`Layer`] per kind of drawing, and the set of them
//! that is on ([`Layers`]). Plain data, shared by the CLI, the window, the page and the renderer.

use crate::error::{Error, Result};

/// One switchable drawing layer, in drawing order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Layer {
    /// Speed colour map.
    Speed,
    /// Stream-function isolines.
    Streamlines,
    /// Particles advected on the GPU, with fading trails.
    Particles,
    /// True obstacles.
    Obstacles,
    /// What the laser has sensed: remembered hit points and their convex hulls.
    Sensed,
    /// Inflated planning contours.
    Contours,
    /// Panels coloured by their solved strength.
    Panels,
    /// Laser rays and cone.
    Laser,
    /// Robots and formation edges.
    Robots,
    /// Trails.
    Trails,
    /// Target.
    Target,
    /// Leader's predicted path.
    Path,
    /// Stagnation points and the dividing streamlines through them.
    Stagnation,
}

impl Layer {
    /// Every layer, in drawing order.
    pub const ALL: [Layer; 13] = [
        Layer::Speed,
        Layer::Streamlines,
        Layer::Particles,
        Layer::Obstacles,
        Layer::Sensed,
        Layer::Contours,
        Layer::Panels,
        Layer::Laser,
        Layer::Robots,
        Layer::Trails,
        Layer::Target,
        Layer::Path,
        Layer::Stagnation,
    ];

    /// The name used by `--layers`, the page's check boxes and `set_layer`.
    pub const fn name(self) -> &'static str {
        match self {
            Layer::Speed => "speed",
            Layer::Streamlines => "streamlines",
            Layer::Particles => "particles",
            Layer::Obstacles => "obstacles",
            Layer::Sensed => "sensed",
            Layer::Contours => "contours",
            Layer::Panels => "panels",
            Layer::Laser => "laser",
            Layer::Robots => "robots",
            Layer::Trails => "trails",
            Layer::Target => "target",
            Layer::Path => "path",
            Layer::Stagnation => "stagnation",
        }
    }

    /// The layer called `name`, if any.
    pub fn from_name(name: &str) -> Option<Layer> {
        Layer::ALL.into_iter().find(|l| l.name() == name)
    }

    fn bit(self) -> u16 {
        1 << self as u16
    }
}

/// A set of layers that are on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Layers(u16);

impl Default for Layers {
    /// Every layer on.
    fn default() -> Self {
        Layers::all()
    }
}

impl Layers {
    /// Names accepted by [`Layers::set`], in drawing order.
    pub const NAMES: [&'static str; 13] = {
        let mut names = [""; 13];
        let mut k = 0;
        while k < 13 {
            names[k] = Layer::ALL[k].name();
            k += 1;
        }
        names
    };

    /// Every layer on.
    pub fn all() -> Self {
        Layer::ALL.into_iter().fold(Layers(0), Layers::with)
    }

    /// Every layer off.
    pub fn none() -> Self {
        Layers(0)
    }

    /// Whether `layer` is on.
    pub fn contains(self, layer: Layer) -> bool {
        self.0 & layer.bit() != 0
    }

    /// This set with `layer` on.
    pub fn with(self, layer: Layer) -> Self {
        Layers(self.0 | layer.bit())
    }

    /// This set with `layer` off.
    pub fn without(self, layer: Layer) -> Self {
        Layers(self.0 & !layer.bit())
    }

    /// Switch `layer` on or off.
    pub fn switch(&mut self, layer: Layer, on: bool) {
        *self = if on {
            self.with(layer)
        } else {
            self.without(layer)
        };
    }

    /// Flip `layer`.
    pub fn toggle(&mut self, layer: Layer) {
        self.switch(layer, !self.contains(layer));
    }

    /// Switch the layer called `name` (one of [`Layers::NAMES`]).
    pub fn set(&mut self, name: &str, on: bool) -> Result<()> {
        let layer = Layer::from_name(name).ok_or_else(|| {
            Error::InvalidArgument(format!(
                "unknown layer '{name}' (known: {})",
                Self::NAMES.join(", ")
            ))
        })?;
        self.switch(layer, on);
        Ok(())
    }

    /// The layers that are on, in drawing order.
    pub fn iter(self) -> impl Iterator<Item = Layer> {
        Layer::ALL.into_iter().filter(move |&l| self.contains(l))
    }

    /// Help text naming every layer (for `render --layers`).
    pub fn help() -> String {
        format!(
            "Comma-separated layers to draw (default all): {}",
            Self::NAMES.join(", ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_match_the_enum() {
        for (k, layer) in Layer::ALL.into_iter().enumerate() {
            assert_eq!(Layer::from_name(layer.name()), Some(layer));
            assert_eq!(Layers::NAMES[k], layer.name());
            assert!(Layers::help().contains(layer.name()));
        }
        assert_eq!(Layer::from_name("nope"), None);
    }

    #[test]
    fn set_switch_toggle_and_iterate() {
        let mut l = Layers::none();
        assert_eq!(l.iter().count(), 0);
        l.set("particles", true).unwrap();
        assert!(l.contains(Layer::Particles) && !l.contains(Layer::Speed));
        l.toggle(Layer::Speed);
        assert_eq!(
            l.iter().collect::<Vec<_>>(),
            [Layer::Speed, Layer::Particles]
        );
        l.toggle(Layer::Speed);
        assert!(!l.contains(Layer::Speed));
        let err = l.set("nope", true).unwrap_err().to_string();
        assert!(err.contains("path") && err.contains("sensed"), "{err}");
        assert_eq!(Layers::default(), Layers::all());
        assert_eq!(Layers::all().iter().count(), 13);
        assert_eq!(Layers::all().without(Layer::Path).iter().count(), 12);
    }
}

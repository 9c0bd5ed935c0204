//! Which parts of the flow the field picture shows: the freestream, the sink, the panels, or
//! their sum (the paper's eqs. 4-8 one at a time). A view only: the robots ride the full flow.
//! A part alone is coloured and drawn with the sum's speed scale and isoline spacing, so the
//! pictures compare directly.

use crate::error::{Error, Result};

/// The parts of the flow the field picture sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FieldParts {
    /// The uniform freestream.
    pub freestream: bool,
    /// The sink at the target.
    pub sink: bool,
    /// The panels (every solved element).
    pub panels: bool,
}

impl Default for FieldParts {
    /// The sum.
    fn default() -> Self {
        FieldParts::SUM
    }
}

impl FieldParts {
    /// All three parts: the flow the robots ride.
    pub const SUM: FieldParts = FieldParts {
        freestream: true,
        sink: true,
        panels: true,
    };
    /// Names accepted by [`FieldParts::parse`], each alone.
    pub const NAMES: [&'static str; 4] = ["sum", "freestream", "sink", "panels"];

    /// `sum`, or one or more of `freestream`, `sink`, `panels` joined by `,` or `+`.
    pub fn parse(spec: &str) -> Result<Self> {
        let mut parts = FieldParts {
            freestream: false,
            sink: false,
            panels: false,
        };
        for name in spec
            .split([',', '+'])
            .map(str::trim)
            .filter(|s| !s.is_empty())
        {
            match name {
                "sum" => parts = FieldParts::SUM,
                "freestream" => parts.freestream = true,
                "sink" => parts.sink = true,
                "panels" => parts.panels = true,
                _ => {
                    return Err(Error::InvalidArgument(format!(
                        "unknown flow part '{name}' (known: {})",
                        Self::NAMES.join(", ")
                    )));
                }
            }
        }
        if parts == FieldParts::parse_none() {
            return Err(Error::InvalidArgument(format!(
                "no flow part named (known: {})",
                Self::NAMES.join(", ")
            )));
        }
        Ok(parts)
    }

    const fn parse_none() -> FieldParts {
        FieldParts {
            freestream: false,
            sink: false,
            panels: false,
        }
    }

    /// The name [`FieldParts::parse`] reads back: `sum`, or the parts joined by `+`.
    pub fn name(self) -> String {
        if self == FieldParts::SUM {
            return "sum".into();
        }
        [
            (self.freestream, "freestream"),
            (self.sink, "sink"),
            (self.panels, "panels"),
        ]
        .iter()
        .filter(|(on, _)| *on)
        .map(|(_, n)| *n)
        .collect::<Vec<_>>()
        .join("+")
    }

    /// The bits of the parts left out, as the field shader reads them (1 freestream, 2 sink,
    /// 4 panels; 0 for the sum).
    pub fn hidden_bits(self) -> u32 {
        u32::from(!self.freestream) | (u32::from(!self.sink) << 1) | (u32::from(!self.panels) << 2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_round_trip_and_map_to_the_shader_bits() {
        assert_eq!(FieldParts::default().hidden_bits(), 0);
        for name in FieldParts::NAMES {
            let p = FieldParts::parse(name).unwrap();
            assert_eq!(FieldParts::parse(&p.name()).unwrap(), p);
        }
        assert_eq!(FieldParts::parse("freestream").unwrap().hidden_bits(), 6);
        assert_eq!(FieldParts::parse("sink").unwrap().hidden_bits(), 5);
        assert_eq!(FieldParts::parse("panels").unwrap().hidden_bits(), 3);
        let two = FieldParts::parse("freestream+sink").unwrap();
        assert_eq!(two.hidden_bits(), 4);
        assert_eq!(two.name(), "freestream+sink");
        assert!(FieldParts::parse("vortex").is_err());
        assert!(FieldParts::parse("").is_err());
    }
}

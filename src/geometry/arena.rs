//! The rectangular arena the world lives in: its corners and walls.

use super::point::P2;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Rectangular arena.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arena {
    /// Lower-left corner (m).
    pub min: P2,
    /// Upper-right corner (m).
    pub max: P2,
}

impl Default for Arena {
    fn default() -> Self {
        Arena {
            min: P2(DVec2::ZERO),
            max: P2(DVec2::new(2.4, 3.4)),
        }
    }
}

impl Arena {
    /// `(min, max)` corners (m).
    pub fn corners(&self) -> (DVec2, DVec2) {
        (self.min.0, self.max.0)
    }

    /// Width and height (m).
    pub fn size(&self) -> DVec2 {
        self.max.0 - self.min.0
    }
    /// True when `p` is inside the arena.
    pub fn contains(&self, p: DVec2) -> bool {
        p.x >= self.min.0.x && p.y >= self.min.0.y && p.x <= self.max.0.x && p.y <= self.max.0.y
    }
    /// The four walls as segments.
    pub fn walls(&self) -> [(DVec2, DVec2); 4] {
        let (a, c) = (self.min.0, self.max.0);
        let b = DVec2::new(c.x, a.y);
        let d = DVec2::new(a.x, c.y);
        [(a, b), (b, c), (c, d), (d, a)]
    }
}

//! Where a follower is heading: its formation slot, or its place in line behind the leader.

use glam::DVec2;

/// Where a follower is heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Goal {
    /// Its formation slot: the leader's pose plus the formation offset.
    Slot(DVec2),
    /// A point on the leader's trail, in line behind the leader (the slot is blocked).
    InLine(DVec2),
}

impl Goal {
    /// The goal point (m).
    pub fn point(self) -> DVec2 {
        match self {
            Goal::Slot(p) | Goal::InLine(p) => p,
        }
    }
}

//! What the sensors report ([`Observation`]) and what of the true world they can reach to
//! report it ([`Surroundings`]).

use crate::geometry::{Arena, Shape};
use glam::DVec2;

/// What the indices of an observation's contours refer to (and so the planning bodies'
/// sources, see `panel::Body::sources`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ContourSource {
    /// The scenario's obstacles, in its order (a known map).
    #[default]
    Obstacles,
    /// Perception's sensed contours, in its order.
    SensedContours,
}

/// One scan's worth of what the robots know of the obstacles: the contours to plan for.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// The contours, named (`obstacle k` or `sensed contour k`), before the planner's
    /// inflation.
    pub contours: Vec<(String, Shape)>,
    /// What the contours' indices refer to.
    pub source: ContourSource,
    /// How much the planner must still grow the contours (m): the scenario's inflation for a
    /// known map, none for sensed contours (perception grew them already).
    pub inflation_m: f64,
    /// The true world was edited since the last observation (everything may have changed).
    pub world_changed: bool,
}

impl Observation {
    /// The observation of a known map: the true obstacles themselves, named `obstacle k`, to be
    /// grown by `inflation_m`.
    pub fn known_map(obstacles: &[Shape], inflation_m: f64, world_changed: bool) -> Self {
        Observation {
            contours: obstacles
                .iter()
                .enumerate()
                .map(|(k, s)| (format!("obstacle {k}"), s.clone()))
                .collect(),
            source: ContourSource::Obstacles,
            inflation_m,
            world_changed,
        }
    }
}

/// What the robots' sensors can reach of the true world in one step.
#[derive(Clone, Copy, Debug)]
pub struct Surroundings<'a> {
    /// The true obstacles' shapes, in the scenario's order.
    pub obstacles: &'a [Shape],
    /// The arena (its walls stop the laser).
    pub arena: &'a Arena,
    /// Every robot's position (m); the leader first.
    pub robots: &'a [DVec2],
    /// The leader's heading (rad): the laser looks along it.
    pub leader_theta: f64,
    /// The target the laser's cone points toward (m).
    pub target: DVec2,
    /// Whether any obstacle moves (the sensing then tracks what it sees).
    pub moving: bool,
}

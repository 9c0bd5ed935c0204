//! Per-obstacle circulation (scenario key `obstacles[].circulation`): a number that replaces
//! `flow.circulation`'s value for the body the planner makes of that obstacle, so a viewer can
//! move the body's stagnation points and pick the side the robots pass.
//!
//! The value's range is a scenario rule ([`MAX_OBSTACLE_CIRCULATION`](crate::sim::scenario::MAX_OBSTACLE_CIRCULATION)).
//! It lives in the scenario, not in the viewer, so that the run stays a pure function of
//! scenario and seed: the JSON export, the `#s=` link and `panelnav sim` reproduce it, and it
//! moves and is deleted with its obstacle.
//!
//! Bodies are matched to obstacles by their sources ([`Body::sources`]) where the map is known
//! (obstacle 2, or 1 and 3 merged) and by geometry where they are sensed contours: the
//! obstacle nearest the contour's interior point, within [`SENSED_MATCH_M`].

use crate::panel::Body;
use crate::sensor::ContourSource;
use crate::sim::scenario::ObstacleSpec;
use serde::Serialize;

/// A sensed contour stands for the obstacle nearest its interior point within this (m).
pub const SENSED_MATCH_M: f64 = 0.1;

/// The obstacles `body` stands for, in its sources' order (sensed contours: the nearest one);
/// `sources` says what the body's [`Body::sources`] index.
pub fn obstacles_of_body(
    body: &Body,
    sources: ContourSource,
    obstacles: &[ObstacleSpec],
) -> Vec<usize> {
    if sources == ContourSource::Obstacles {
        return body
            .sources
            .iter()
            .copied()
            .filter(|&k| k < obstacles.len())
            .collect();
    }
    obstacles
        .iter()
        .enumerate()
        .map(|(k, o)| (k, o.shape().signed_distance(body.interior)))
        .filter(|(_, d)| *d < SENSED_MATCH_M)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)
        .into_iter()
        .collect()
}

/// Replace the policy's circulation of every body whose obstacle has its own.
pub fn apply(
    circulations: &mut [f64],
    bodies: &[Body],
    sources: ContourSource,
    obstacles: &[ObstacleSpec],
) {
    for (g, body) in circulations.iter_mut().zip(bodies) {
        if let Some(own) = obstacles_of_body(body, sources, obstacles)
            .into_iter()
            .find_map(|k| obstacles[k].circulation)
        {
            *g = own;
        }
    }
}

/// What the circulation of one obstacle is, for a read-out beside its control.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CirculationReadout {
    /// The obstacle.
    pub obstacle: usize,
    /// The bodies that stand for it now (none before the laser has seen it).
    pub bodies: Vec<usize>,
    /// Its own circulation (m^2/s), if set.
    pub own: Option<f64>,
    /// What the `auto` rule gives its body for the leader's position now (m^2/s).
    pub auto: Option<f64>,
    /// The side of the body (seen along the flow) the `auto` value sends the flow round:
    /// `"right"` for a positive (counter-clockwise) one, `"left"` for negative, `"either"` for 0.
    pub auto_side: Option<&'static str>,
    /// The circulation the planner uses for it now (m^2/s).
    pub used: Option<f64>,
    /// The side the used value sends the flow round.
    pub used_side: Option<&'static str>,
}

/// The side a circulation `g` sends the flow round (counter-clockwise speeds the flow on the
/// right of the approach direction, see [`crate::panel::circulation::auto_circulation`]).
pub fn side_of(g: f64) -> &'static str {
    if g > 0.0 {
        "right"
    } else if g < 0.0 {
        "left"
    } else {
        "either"
    }
}

//! Per-obstacle circulation (scenario key `obstacles[].circulation`): a number that replaces
//! `flow.circulation`'s value for the body the planner makes of that obstacle, so a viewer can
//! move the body's stagnation points and pick the side the robots pass.
//!
//! It lives in the scenario, not in the viewer, so that the run stays a pure function of
//! scenario and seed: the JSON export, the `#s=` link and `panelnav sim` reproduce it, and it
//! moves and is deleted with its obstacle.
//!
//! Bodies are matched to obstacles by their sources ([`Body::sources`]) where the map is known
//! (obstacle 2, or 1 and 3 merged) and by geometry where they are sensed contours: the
//! obstacle nearest the contour's interior point, within [`SENSED_MATCH_M`].

use super::Simulation;
use super::replanner::BodySources;
use super::scenario::ObstacleSpec;
use crate::error::{Error, Result};
use crate::panel::{Body, CirculationName, CirculationPolicy};
use serde::Serialize;

/// Largest per-obstacle circulation magnitude (m^2/s).
pub const MAX_OBSTACLE_CIRCULATION: f64 = 10.0;
/// A sensed contour stands for the obstacle nearest its interior point within this (m).
pub const SENSED_MATCH_M: f64 = 0.1;

/// Check obstacle `k`'s circulation `g`.
pub fn validate(k: usize, g: f64) -> Result<()> {
    if !g.is_finite() || g.abs() > MAX_OBSTACLE_CIRCULATION {
        return Err(Error::scenario(
            format!("obstacles[{k}].circulation"),
            format!(
                "must be a number from -{MAX_OBSTACLE_CIRCULATION} to {MAX_OBSTACLE_CIRCULATION} m^2/s (got {g:?})"
            ),
        ));
    }
    Ok(())
}

/// The obstacles `body` stands for, in its sources' order (sensed contours: the nearest one);
/// `sources` says what the body's [`Body::sources`] index.
pub fn obstacles_of_body(
    body: &Body,
    sources: BodySources,
    obstacles: &[ObstacleSpec],
) -> Vec<usize> {
    if sources == BodySources::Obstacles {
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
    sources: BodySources,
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

impl Simulation {
    /// Give obstacle `k` its own circulation `g` (m^2/s; `None`: the policy's again) and
    /// re-solve the flow at once. The perception keeps what it has seen: the geometry did not
    /// change. A refused value changes nothing.
    pub fn set_obstacle_circulation(&mut self, k: usize, g: Option<f64>) -> Result<()> {
        if k >= self.world.scenario.obstacles.len() {
            return Err(Error::InvalidArgument(format!("no obstacle {k}")));
        }
        if let Some(g) = g {
            validate(k, g)?;
        }
        let saved = self.world.scenario.obstacles[k].circulation;
        self.world.scenario.obstacles[k].circulation = g;
        if let Err(e) = self.replanner.resolve(&self.world, self.time_s) {
            self.world.scenario.obstacles[k].circulation = saved;
            if let Err(again) = self.replanner.resolve(&self.world, self.time_s) {
                log::warn!("re-solve with the previous circulation failed: {again}");
            }
            return Err(e);
        }
        Ok(())
    }

    /// The circulation read-out of obstacle `k` (`None`: no such obstacle).
    pub fn circulation_readout(&self, k: usize) -> Option<CirculationReadout> {
        let obstacles = &self.world.scenario.obstacles;
        let own = obstacles.get(k)?.circulation;
        let sources = self.replanner.body_sources();
        let bodies: Vec<usize> = self
            .replanner
            .bodies()
            .iter()
            .enumerate()
            .filter(|(_, b)| obstacles_of_body(b, sources, obstacles).contains(&k))
            .map(|(i, _)| i)
            .collect();
        let auto_all = self
            .replanner
            .leader_circulations(&self.world, CirculationPolicy::Named(CirculationName::Auto));
        let used_all = &self.replanner.flow().circulations;
        let auto = bodies.first().and_then(|&i| auto_all.get(i).copied());
        let used = bodies.first().and_then(|&i| used_all.get(i).copied());
        Some(CirculationReadout {
            obstacle: k,
            bodies,
            own,
            auto,
            auto_side: auto.map(side_of),
            used,
            used_side: used.map(side_of),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{PlannerKind, presets};
    use glam::DVec2;

    fn known_map_sim() -> Simulation {
        let mut sc = presets::preset("paper-fig4").expect("preset");
        sc.sensor.known_map = true;
        Simulation::new(sc, PlannerKind::Flow).expect("sim")
    }

    #[test]
    fn an_own_circulation_changes_the_flow_the_robots_ride_and_round_trips() {
        let mut sim = known_map_sim();
        sim.step().expect("step");
        let before = sim.circulation_readout(0).expect("obstacle 0");
        assert_eq!(before.own, None);
        assert_eq!(before.bodies.len(), 1);
        let auto = before.auto.expect("seen");
        // The flow was solved where the leader was at the last scan: auto moves a little since.
        let near = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-3 * b.abs());
        assert!(
            near(before.used, auto),
            "flow.circulation is auto: {before:?}"
        );
        // The opposite of the auto value: the flow goes round the other side.
        let g = -auto.signum() * 0.5;
        let p = DVec2::new(1.15, 1.0);
        let v_before = sim.flow().velocity(p);
        sim.set_obstacle_circulation(0, Some(g)).expect("set");
        let after = sim.circulation_readout(0).expect("obstacle 0");
        assert_eq!(after.own, Some(g));
        assert_eq!(after.used, Some(g));
        assert_eq!(
            after.auto,
            Some(auto),
            "auto does not depend on the override"
        );
        assert_ne!(after.used_side, before.used_side);
        assert!((sim.flow().velocity(p) - v_before).length() > 1e-3);
        // It is part of the scenario: JSON keeps it.
        let json = sim.scenario().to_json();
        let back = crate::sim::scenario::Scenario::from_json(&json).expect("parses");
        assert_eq!(back.obstacles[0].circulation, Some(g));
        assert_eq!(back.obstacles[1].circulation, None);
        // Cleared, the policy's value is back.
        sim.set_obstacle_circulation(0, None).expect("clear");
        assert!(near(sim.circulation_readout(0).expect("0").used, auto));
    }

    #[test]
    fn out_of_range_values_are_refused_and_change_nothing() {
        let mut sim = known_map_sim();
        sim.step().expect("step");
        let used = sim.flow().circulations.clone();
        let e = sim
            .set_obstacle_circulation(1, Some(MAX_OBSTACLE_CIRCULATION * 2.0))
            .unwrap_err();
        assert!(e.to_string().contains("obstacles[1].circulation"), "{e}");
        assert!(sim.set_obstacle_circulation(1, Some(f64::NAN)).is_err());
        assert!(sim.set_obstacle_circulation(9, Some(0.1)).is_err());
        assert_eq!(sim.flow().circulations, used);
        assert_eq!(sim.scenario().obstacles[1].circulation, None);
    }

    #[test]
    fn sensed_contours_take_the_circulation_of_the_obstacle_they_stand_for() {
        let mut sc = presets::preset("paper-fig4").expect("preset");
        sc.obstacles[1].circulation = Some(0.4);
        let mut sim = Simulation::new(sc, PlannerKind::Flow).expect("sim");
        for _ in 0..400 {
            sim.step().expect("step");
            if sim
                .circulation_readout(1)
                .is_some_and(|r| !r.bodies.is_empty())
            {
                break;
            }
        }
        let r = sim.circulation_readout(1).expect("obstacle 1");
        assert!(!r.bodies.is_empty(), "the laser saw obstacle 1");
        assert!(sim.bodies()[r.bodies[0]].name.starts_with("sensed contour"));
        assert_eq!(r.used, Some(0.4));
    }
}

//! The re-planner: senses the world (laser + perception, or the known map), decides whether
//! the planning contours changed, and keeps the flow solved for them through the incremental
//! [`Planner`](crate::panel::Planner), with the delayed copies the followers act on.

use super::Clock;
use super::metrics::{ReplanEvent, ReplanReason};
use super::scenario::Scenario;
use super::world::{GUARD_RANGE_M, World};
use crate::error::Result;
use crate::geometry::Shape;
use crate::panel::{self, Body, Flow, FlowConditions, Planner, RigidMotion, Sink};
use crate::rng::Rng;
use crate::sensor::laser::{self, Hit, LaserSpec, Scan};
use crate::sensor::perception::Perception;
use crate::sensor::tracker::ContourTracker;
use glam::DVec2;
use std::collections::VecDeque;
use std::sync::Arc;

pub use super::own_flow::{OwnFlow, OwnFlowQuery};
pub use super::shape_change::{REPLAN_TOLERANCE_M, compare_shapes};

/// Smallest gap that splits the laser's hits into separate tracked obstacles (m).
pub const TRACK_CLUSTER_GAP_M: f64 = 0.05;

/// What the indices in the current bodies' [`Body::sources`] refer to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BodySources {
    /// The scenario's obstacles (a known map).
    #[default]
    Obstacles,
    /// Perception's sensed contours, in its order.
    SensedContours,
}

/// Sensing and planning state of a run.
pub struct Replanner {
    laser: LaserSpec,
    perception: Perception,
    /// Velocity estimates of the sensed contours (worlds with moving obstacles only).
    tracker: ContourTracker,
    /// Latest velocity estimate of each sensed contour, in perception's order (m/s).
    sensed_velocities: Vec<DVec2>,
    /// Some obstacle moves: solve with moving walls, track the sensed contours.
    moving_world: bool,
    /// The laser's noise stream.
    rng: Rng,
    planner: Planner,
    /// The contours the current flow was planned for, before inflation.
    sensed: Vec<(String, Shape)>,
    bodies: Vec<Body>,
    /// What `bodies`' sources index.
    body_sources: BodySources,
    flow: Arc<Flow>,
    /// `(time_s, flow)` of recent plans, for the followers' delay.
    history: VecDeque<(f64, Arc<Flow>)>,
    last_scan: Option<Scan>,
    world_changed: bool,
    planned: bool,
    last_error: Option<String>,
    rhs_solves: u32,
    max_panels: usize,
    clock: Option<Clock>,
}

impl Replanner {
    /// A re-planner for `scenario` (nothing planned yet); `clock` (ms) times re-plans.
    pub fn new(scenario: &Scenario, clock: Option<Clock>) -> Self {
        Replanner {
            laser: LaserSpec::from(&scenario.sensor),
            perception: Perception::new(
                scenario.sensor.memory,
                scenario.inflation(),
                scenario.flow.panel_length,
            ),
            tracker: ContourTracker::new(),
            sensed_velocities: Vec::new(),
            // Switched on by the first update in a world where something moves.
            moving_world: false,
            rng: Rng::new(scenario.sim.seed),
            planner: Planner::new(),
            sensed: Vec::new(),
            bodies: Vec::new(),
            body_sources: BodySources::default(),
            flow: Arc::new(Flow::default()),
            history: VecDeque::new(),
            last_scan: None,
            world_changed: true,
            planned: false,
            last_error: None,
            rhs_solves: 0,
            max_panels: 0,
            clock,
        }
    }

    /// The true world was edited: the next [`Replanner::update`] senses and re-plans.
    pub fn mark_world_changed(&mut self) {
        self.world_changed = true;
    }

    /// Sense (when a scan is due at `step_index` or the world changed) and re-plan (when the
    /// contours changed) or refresh the right-hand side for the leader's new position.
    /// Returns the refactorising re-plan, if there was one.
    pub fn update(
        &mut self,
        world: &World,
        step_index: u64,
        time_s: f64,
    ) -> Result<Option<ReplanEvent>> {
        let sc = &world.scenario;
        let scan_due = step_index.is_multiple_of(sc.sensor.scan_every as u64) || self.world_changed;
        if !scan_due {
            return Ok(None);
        }
        let world_changed = std::mem::take(&mut self.world_changed);
        // An obstacle may be set moving (or stopped) mid-run: sense and solve accordingly.
        let moving = world.has_moving_obstacles();
        if moving != self.moving_world {
            self.moving_world = moving;
            self.perception.set_forgetting_seen_through(moving);
            self.tracker.clear();
            self.sensed_velocities.clear();
        }
        let shapes = if sc.sensor.known_map {
            sc.shapes()
        } else {
            let leader = world.robots[0];
            let scan = laser::scan(
                &self.laser,
                leader.position,
                leader.theta,
                sc.target.0,
                &world.true_shapes(),
                &sc.arena,
                &mut self.rng,
            );
            if world_changed && step_index > 0 {
                self.perception.clear();
                self.tracker.clear();
            }
            let touch = world.proximity_points();
            self.perception.forget_free_near(
                &world.positions(),
                sc.robot_radius + GUARD_RANGE_M,
                &touch,
            );
            let shapes = if self.moving_world {
                // What the robots sense now: the laser's hits and the proximity ring's points.
                let hits: Vec<DVec2> = scan
                    .rays
                    .iter()
                    .filter(|r| matches!(r.hit, Hit::Obstacle(_)))
                    .map(|r| r.end(scan.origin))
                    .chain(touch.iter().copied())
                    .collect();
                self.tracker
                    .observe(time_s, &hits, sc.inflation().max(TRACK_CLUSTER_GAP_M));
                let moving_hits = self.tracker.moving_hits();
                let shapes =
                    self.perception
                        .update_with_motion(&scan, &touch, time_s, &moving_hits);
                self.sensed_velocities = self
                    .perception
                    .sensed_hulls()
                    .iter()
                    .map(|h| self.tracker.velocity_of(h))
                    .collect();
                shapes
            } else {
                self.perception.update_with_touch(&scan, &touch)
            };
            self.last_scan = Some(scan);
            shapes
        };
        let reason = if !self.planned {
            Some(ReplanReason::Initial)
        } else if world_changed {
            Some(ReplanReason::WorldChanged)
        } else {
            compare_shapes(&self.sensed, &shapes)
        };
        if reason.is_some() {
            self.sensed = shapes;
            let inflation = if sc.sensor.known_map {
                sc.inflation()
            } else {
                0.0
            };
            self.bodies = panel::build_bodies(&self.sensed, inflation, sc.flow.panel_length)?;
            self.body_sources = if sc.sensor.known_map {
                BodySources::Obstacles
            } else {
                BodySources::SensedContours
            };
        }
        self.solve(world, reason, time_s)
    }

    /// The leader's flow conditions: freestream toward the target (or as given), the sink at
    /// the target, the circulations the policy picks for the leader's position.
    fn conditions(&self, world: &World) -> FlowConditions {
        let leader = world.robots[0].position;
        let target = world.scenario.target.0;
        let dir = match world.scenario.flow.freestream_dir {
            Some(d) => d.0.normalize(),
            None => (target - leader).try_normalize().unwrap_or(DVec2::Y),
        };
        self.conditions_at(world, leader, target, dir, &[], self.wall_motions(world))
    }

    /// The wall motion of every current body, in the flow's units: the true motion of the
    /// obstacles it stands for with a known map, the tracked velocity of its sensed contours
    /// otherwise; a body merged from parts that move differently is taken as still. Empty in a
    /// still world.
    ///
    /// Robots move at `control.speed_gain` times the flow, so a wall that moves at `V` m/s
    /// moves at `V / speed_gain` in the flow: then a robot riding the flow beside it keeps
    /// pace with it instead of being caught.
    ///
    /// The same for every robot within a step: the simulation computes it once per step for
    /// all the followers' own flows ([`OwnFlowQuery::wall_motions`]).
    pub fn wall_motions(&self, world: &World) -> Vec<RigidMotion> {
        if !self.moving_world {
            return Vec::new();
        }
        let to_flow = 1.0 / world.scenario.control.speed_gain;
        let truth: Vec<RigidMotion> = world
            .wall_motions()
            .into_iter()
            .map(|m| RigidMotion {
                velocity_mps: m.velocity_mps * to_flow,
                angular_velocity_radps: m.angular_velocity_radps * to_flow,
                center: m.center,
            })
            .collect();
        let sensed = self.body_sources == BodySources::SensedContours;
        self.bodies
            .iter()
            .map(|body| {
                let parts: Vec<RigidMotion> = body
                    .sources
                    .iter()
                    .map(|&k| {
                        if sensed {
                            let v = self.sensed_velocities.get(k).copied().unwrap_or_default()
                                * to_flow;
                            RigidMotion {
                                center: body.interior,
                                ..RigidMotion::translation(v)
                            }
                        } else {
                            truth.get(k).copied().unwrap_or(RigidMotion::STILL)
                        }
                    })
                    .collect();
                match parts.split_first() {
                    Some((first, rest)) if rest.iter().all(|m| m == first) => *first,
                    _ => RigidMotion::STILL,
                }
            })
            .collect()
    }

    /// Flow conditions for a robot at `p` heading for `goal` along `dir`, which last used the
    /// circulations `previous` on these bodies (`&[]`: none; see
    /// [`panel::circulation::circulations_keeping`]), with the walls moving as `wall_motions`
    /// (from [`Replanner::wall_motions`]).
    pub(super) fn conditions_at(
        &self,
        world: &World,
        p: DVec2,
        goal: DVec2,
        dir: DVec2,
        previous: &[f64],
        wall_motions: Vec<RigidMotion>,
    ) -> FlowConditions {
        let spec = &world.scenario.flow;
        let freestream = dir * spec.freestream_speed;
        let sink = (spec.sink_strength > 0.0).then_some(Sink {
            position: goal,
            strength: spec.sink_strength,
        });
        let mut circulations = panel::circulation::circulations_keeping(
            spec.circulation,
            &self.bodies,
            p,
            freestream,
            sink,
            Some(world.scenario.arena.corners()),
            previous,
        );
        super::circulation_override::apply(
            &mut circulations,
            &self.bodies,
            self.body_sources,
            &world.scenario.obstacles,
        );
        FlowConditions {
            circulations,
            freestream,
            sink,
            wall_motions,
        }
    }

    /// The circulation of each current body under `policy` for the leader's position, without
    /// the obstacles' own values (the `auto` read-out).
    pub fn leader_circulations(&self, world: &World, policy: panel::CirculationPolicy) -> Vec<f64> {
        let c = self.conditions(world);
        panel::circulation::circulations(
            policy,
            &self.bodies,
            world.robots[0].position,
            c.freestream,
            c.sink,
            Some(world.scenario.arena.corners()),
        )
    }

    /// Solve again for the current bodies and conditions (an obstacle's circulation was set):
    /// no sensing, the perception is kept.
    pub fn resolve(&mut self, world: &World, time_s: f64) -> Result<()> {
        self.solve(world, None, time_s).map(|_| ())
    }

    fn solve(
        &mut self,
        world: &World,
        reason: Option<ReplanReason>,
        time_s: f64,
    ) -> Result<Option<ReplanEvent>> {
        let t0 = self.now_ms();
        let conditions = self.conditions(world);
        let result = self
            .planner
            .plan(world.scenario.flow.method, &self.bodies, &conditions);
        let (flow, refactored) = match result {
            Ok(x) => x,
            Err(e) => {
                self.last_error = Some(e.to_string());
                return Err(e);
            }
        };
        self.last_error = None;
        self.planned = true;
        let solve_ms = self.now_ms() - t0;
        let panels: usize = self.bodies.iter().map(Body::panel_count).sum();
        self.max_panels = self.max_panels.max(panels);
        let event = if refactored || reason.is_some() {
            Some(ReplanEvent {
                time_s,
                reason: reason.unwrap_or(ReplanReason::ShapeChanged),
                panels,
                solve_ms,
            })
        } else {
            self.rhs_solves += 1;
            None
        };
        self.flow = Arc::new(flow);
        self.history.push_back((time_s, self.flow.clone()));
        Ok(event)
    }

    fn now_ms(&self) -> f64 {
        self.clock.map_or(0.0, |c| c())
    }

    /// The flow followers act on at `time_s`: the newest one at least `delay_s` old.
    pub fn delayed_flow(&mut self, time_s: f64, delay_s: f64) -> Arc<Flow> {
        let cutoff = time_s - delay_s;
        while self.history.len() > 1 && self.history[1].0 <= cutoff + 1e-12 {
            self.history.pop_front();
        }
        self.history
            .front()
            .map_or_else(|| self.flow.clone(), |f| f.1.clone())
    }

    /// The flow the leader follows.
    pub fn flow(&self) -> &Flow {
        &self.flow
    }

    /// The bodies (inflated contours) the current flow was solved for.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// What the current bodies' [`Body::sources`] index.
    pub fn body_sources(&self) -> BodySources {
        self.body_sources
    }

    /// Latest laser scan.
    pub fn last_scan(&self) -> Option<&Scan> {
        self.last_scan.as_ref()
    }

    /// The perception state (remembered points and hulls).
    pub fn perception(&self) -> &Perception {
        &self.perception
    }

    /// Message of the last failed re-plan, if the current flow is older than the world.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// The incremental planner and its counters.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// Right-hand-side-only re-solves so far.
    pub fn rhs_solves(&self) -> u32 {
        self.rhs_solves
    }

    /// Largest panel count planned for so far.
    pub fn max_panels(&self) -> usize {
        self.max_panels
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn known_map_world() -> World {
        let mut sc = crate::sim::presets::preset("paper-fig4").expect("preset");
        sc.sensor.known_map = true;
        World::new(sc)
    }

    #[test]
    fn first_plan_is_initial_then_unchanged_scans_refresh_only_the_right_hand_side() {
        let mut w = known_map_world();
        let mut r = Replanner::new(&w.scenario, None);
        let first = r.update(&w, 0, 0.0).expect("plan").expect("an event");
        assert_eq!(first.reason, ReplanReason::Initial);
        assert_eq!(
            first.panels,
            r.bodies().iter().map(Body::panel_count).sum::<usize>()
        );
        assert!(first.panels > 0);
        // Not a scan step: nothing happens.
        assert_eq!(r.update(&w, 1, 0.05).expect("plan"), None);
        assert_eq!(r.rhs_solves(), 0);
        // A scan step with the same world: the leader moved, the flow is re-solved, no event.
        w.robots[0].position.y += 0.01;
        let every = w.scenario.sensor.scan_every as u64;
        assert_eq!(r.update(&w, every, 0.5).expect("plan"), None);
        assert_eq!(r.rhs_solves(), 1);
        assert!(r.last_error().is_none());
    }

    #[test]
    fn an_edit_replans_at_once_as_world_changed() {
        let mut w = known_map_world();
        let mut r = Replanner::new(&w.scenario, None);
        r.update(&w, 0, 0.0).expect("plan");
        w.scenario.obstacles[1].translate(DVec2::new(0.1, 0.0));
        r.mark_world_changed();
        let e = r.update(&w, 3, 0.15).expect("plan").expect("an event");
        assert_eq!(e.reason, ReplanReason::WorldChanged);
        // The flow now goes round the moved circle: its centre is inside a body.
        assert!(r.flow().body_at(DVec2::new(1.7, 2.3)).is_some());
    }

    #[test]
    fn followers_get_the_newest_flow_at_least_the_delay_old() {
        let mut w = known_map_world();
        let mut r = Replanner::new(&w.scenario, None);
        let every = w.scenario.sensor.scan_every as u64;
        let mut flows = Vec::new();
        for k in 0..4u64 {
            w.robots[0].position.y += 0.02;
            r.update(&w, k * every, k as f64).expect("plan");
            flows.push(r.flow().freestream);
        }
        // Plans at 0, 1, 2, 3 s; with a 1.5 s delay at 3 s the one of 1 s is the newest old enough.
        assert_eq!(r.delayed_flow(3.0, 1.5).freestream, flows[1]);
        assert_eq!(r.delayed_flow(3.0, 0.0).freestream, flows[3]);
    }
}

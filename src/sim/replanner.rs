//! The re-planner: senses the world (laser + perception, or the known map), decides whether
//! the planning contours changed, and keeps the flow solved for them through the incremental
//! [`Planner`](crate::panel::Planner), with the delayed copies the followers act on.

use super::crowd::{crowd_radius_m, crowd_velocity};
use super::metrics::{ReplanEvent, ReplanReason};
use super::scenario::Scenario;
use super::world::{GUARD_RANGE_M, World};
use super::{Clock, flow_or_slip};
use crate::error::{Error, Result};
use crate::geometry::{self, Shape};
use crate::panel::{self, Body, Flow, FlowConditions, Planner, RigidMotion, Sink};
use crate::rng::Rng;
use crate::sensor::laser::{self, Hit, LaserSpec, Scan};
use crate::sensor::perception::{self, Perception};
use crate::sensor::tracker::ContourTracker;
use glam::DVec2;
use std::collections::VecDeque;
use std::sync::Arc;

/// Smallest gap that splits the laser's hits into separate tracked obstacles (m).
pub const TRACK_CLUSTER_GAP_M: f64 = 0.05;
/// A contour that moved less than this keeps the current factorisation (m).
pub const REPLAN_TOLERANCE_M: f64 = 0.01;

/// What [`Replanner::own_flow`] needs to know of a follower.
#[derive(Clone, Copy, Debug)]
pub struct OwnFlowQuery<'a> {
    /// The follower's position (m).
    pub position: DVec2,
    /// Its goal point, where the sink goes (m).
    pub goal: DVec2,
    /// Freestream direction when it stands on its goal.
    pub fallback_dir: DVec2,
    /// The other robots' positions (m).
    pub others: &'a [DVec2],
    /// The circulations its own flow used last (`&[]`: none yet).
    pub previous: &'a [f64],
}

/// A follower's own flow where it stands.
#[derive(Clone, Debug)]
pub struct OwnFlow {
    /// Flow velocity at the follower (flow units; robots move at `speed_gain` times it).
    pub velocity: DVec2,
    /// The circulation of each body in it (m^2/s).
    pub circulations: Vec<f64>,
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
            let shapes = self.perception.update_with_touch(&scan, &touch);
            if self.moving_world {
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
                self.sensed_velocities = self
                    .perception
                    .sensed_hulls()
                    .iter()
                    .map(|h| self.tracker.velocity_of(h))
                    .collect();
            }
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
        self.conditions_at(world, leader, target, dir, &[])
    }

    /// The wall motion of every current body, in the flow's units: the true motion of the
    /// obstacles it stands for with a known map, the tracked velocity of its sensed contours
    /// otherwise; a body merged from parts that move differently is taken as still. Empty in a
    /// still world.
    ///
    /// Robots move at `control.speed_gain` times the flow, so a wall that moves at `V` m/s
    /// moves at `V / speed_gain` in the flow: then a robot riding the flow beside it keeps
    /// pace with it instead of being caught.
    fn wall_motions(&self, world: &World) -> Vec<RigidMotion> {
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
        self.bodies
            .iter()
            .map(|body| {
                let parts: Vec<RigidMotion> = body_sources(&body.name)
                    .into_iter()
                    .map(|(sensed, k)| {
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

    /// Flow conditions for a robot at `p` heading for `goal` along `dir`.
    /// Flow conditions for a robot at `p` heading for `goal` along `dir`, which last used the
    /// circulations `previous` on these bodies (`&[]`: none; see
    /// [`panel::circulation::circulations_keeping`]).
    fn conditions_at(
        &self,
        world: &World,
        p: DVec2,
        goal: DVec2,
        dir: DVec2,
        previous: &[f64],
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
            &world.scenario.obstacles,
        );
        FlowConditions {
            circulations,
            freestream,
            sink,
            wall_motions: self.wall_motions(world),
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

    /// A follower's own flow at its position: the current bodies with the sink at its goal
    /// and the freestream pointing there, the circulation chosen by the scenario's policy for
    /// a robot there (keeping the sides it used last), and the other robots as cylinders (see
    /// [`crowd_velocity`]). One right-hand-side solve on the current factorisation.
    pub fn own_flow(&self, world: &World, q: &OwnFlowQuery) -> Result<OwnFlow> {
        let dir = (q.goal - q.position)
            .try_normalize()
            .unwrap_or(q.fallback_dir);
        let conditions = self.conditions_at(world, q.position, q.goal, dir, q.previous);
        let flow = match self.planner.bodies() {
            Some(bodies) if bodies == self.bodies.as_slice() => {
                self.planner.solve_rhs(&self.bodies, &conditions)?
            }
            _ if self.bodies.is_empty() => Flow::free(conditions.freestream, conditions.sink),
            _ => {
                return Err(Error::InvalidArgument(
                    "no panel system for the current bodies".into(),
                ));
            }
        };
        let radius_m = crowd_radius_m(world.scenario.robot_radius);
        Ok(OwnFlow {
            velocity: flow_or_slip(&flow, q.position)
                + crowd_velocity(&flow, q.position, q.goal, q.others, radius_m),
            circulations: conditions.circulations,
        })
    }

    /// The flow the leader follows.
    pub fn flow(&self) -> &Flow {
        &self.flow
    }

    /// The bodies (inflated contours) the current flow was solved for.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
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

/// What a body stands for, from its name: `(sensed, index)` for each of `obstacle k` or
/// `sensed contour k` joined by `+` where bodies merged (`obstacle 1+3`).
fn body_sources(name: &str) -> Vec<(bool, usize)> {
    let sensed = name.starts_with("sensed contour ");
    name.split('+')
        .filter_map(|part| {
            let index = part
                .trim_start_matches("sensed contour ")
                .trim_start_matches("obstacle ");
            index.trim().parse().ok().map(|k| (sensed, k))
        })
        .collect()
}

/// Whether and why a new set of contours needs a refactorisation.
pub fn compare_shapes(old: &[(String, Shape)], new: &[(String, Shape)]) -> Option<ReplanReason> {
    let outline = |s: &Shape| s.outline(32);
    let old_o: Vec<_> = old.iter().map(|s| outline(&s.1)).collect();
    let new_o: Vec<_> = new.iter().map(|s| outline(&s.1)).collect();
    // A new contour that overlaps none of the old ones is a newly seen obstacle.
    let fresh = new_o
        .iter()
        .any(|n| !old_o.iter().any(|o| geometry::polygons_touch(n, o)));
    if fresh {
        return Some(ReplanReason::NewObstacle);
    }
    if new_o.len() < old_o.len() {
        return Some(ReplanReason::ObstacleLost);
    }
    if new_o.len() != old_o.len() {
        return Some(ReplanReason::ShapeChanged);
    }
    old_o
        .iter()
        .zip(&new_o)
        .any(|(a, b)| perception::contour_distance(a, b) > REPLAN_TOLERANCE_M)
        .then_some(ReplanReason::ShapeChanged)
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

    #[test]
    fn shapes_compare_by_newness_loss_and_movement() {
        let circle = |x: f64| {
            (
                "c".to_string(),
                Shape::Circle {
                    center: DVec2::new(x, 0.0),
                    radius: 0.2,
                },
            )
        };
        let a = vec![circle(0.0)];
        assert_eq!(compare_shapes(&a, &a), None);
        assert_eq!(
            compare_shapes(&a, &[circle(REPLAN_TOLERANCE_M * 0.5)]),
            None
        );
        assert_eq!(
            compare_shapes(&a, &[circle(REPLAN_TOLERANCE_M * 3.0)]),
            Some(ReplanReason::ShapeChanged)
        );
        assert_eq!(
            compare_shapes(&a, &[circle(0.0), circle(5.0)]),
            Some(ReplanReason::NewObstacle)
        );
        assert_eq!(compare_shapes(&a, &[]), Some(ReplanReason::ObstacleLost));
    }
}

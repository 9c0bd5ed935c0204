//! The re-planner: takes each [`Observation`] of the sensing, decides whether the planning
//! contours changed, and keeps the flow solved for them through the incremental
//! [`Planner`](crate::panel::Planner), with the delayed copies the followers act on. It never
//! reads the true world: what it knows of the obstacles comes from the observation, and their
//! motion from a [`ContourMotions`]; the scenario gives it its settings (the flow's spec, the
//! arena, the obstacles' own circulations).

use super::circulation_override;
use super::flow_history::FlowHistory;
use super::replan_event::{ReplanEvent, ReplanReason};
use super::shape_change::compare_shapes;
use crate::error::Result;
use crate::geometry::Shape;
use crate::panel::{self, Body, Flow, FlowConditions, PlanStats, Planner, RigidMotion, Sink};
use crate::sensor::{ContourSource, Observation, TrackedMotion};
use crate::sim::Clock;
use crate::sim::scenario::Scenario;
use glam::DVec2;
use std::sync::Arc;

/// How the planning contours move this step, as the re-planner may know it.
#[derive(Clone, Copy, Debug)]
pub enum ContourMotions<'a> {
    /// Nothing moves (or the sensing does not track motion yet).
    Still,
    /// A known map: each obstacle's true motion, in the scenario's order (m/s, rad/s).
    Known(&'a [RigidMotion]),
    /// Sensed contours: the tracker's motion of each (a velocity and a spin about a centre),
    /// in perception's order.
    Tracked(&'a [TrackedMotion]),
}

/// Planning state of a run.
pub struct Replanner {
    planner: Planner,
    /// The contours the current flow was planned for, before inflation.
    planned_for: Vec<(String, Shape)>,
    bodies: Vec<Body>,
    /// What `bodies`' sources index.
    body_sources: ContourSource,
    flow: Arc<Flow>,
    /// Recent plans, for the followers' delay.
    history: FlowHistory,
    planned: bool,
    last_error: Option<String>,
    rhs_solves: u32,
    max_panels: usize,
    clock: Option<Clock>,
    /// What the planner did at the last re-plan (a geometry change).
    last_replan: PlanStats,
}

impl Replanner {
    /// A re-planner with nothing planned yet; `clock` (ms) times re-plans.
    pub fn new(clock: Option<Clock>) -> Self {
        Replanner {
            planner: Planner::new(),
            planned_for: Vec::new(),
            bodies: Vec::new(),
            body_sources: ContourSource::default(),
            flow: Arc::new(Flow::default()),
            history: FlowHistory::default(),
            planned: false,
            last_error: None,
            rhs_solves: 0,
            max_panels: 0,
            clock,
            last_replan: PlanStats::default(),
        }
    }

    /// Take in `observation` (none: no scan this step, nothing to do) and re-plan when the
    /// contours changed, or refresh the right-hand side for the leader at `leader` otherwise.
    /// `motions` is how the contours move now. Returns the refactorising re-plan, if there
    /// was one.
    pub fn update(
        &mut self,
        sc: &Scenario,
        observation: Option<Observation>,
        leader: DVec2,
        motions: ContourMotions,
        time_s: f64,
    ) -> Result<Option<ReplanEvent>> {
        let Some(observation) = observation else {
            return Ok(None);
        };
        let reason = if !self.planned {
            Some(ReplanReason::Initial)
        } else if observation.world_changed {
            Some(ReplanReason::WorldChanged)
        } else {
            compare_shapes(&self.planned_for, &observation.contours)
        };
        if reason.is_some() {
            self.planned_for = observation.contours;
            self.bodies = panel::build_bodies(
                &self.planned_for,
                observation.inflation_m,
                sc.flow.panel_length,
            )?;
            self.body_sources = observation.source;
        }
        self.solve(sc, leader, motions, reason, time_s)
    }

    /// The leader's flow conditions: freestream toward the target (or as given), the sink at
    /// the target, the circulations the policy picks for the leader at `leader`.
    fn conditions(&self, sc: &Scenario, leader: DVec2, motions: ContourMotions) -> FlowConditions {
        let target = sc.target.0;
        let dir = match sc.flow.freestream_dir {
            Some(d) => d.0.normalize(),
            None => (target - leader).try_normalize().unwrap_or(DVec2::Y),
        };
        let walls = self.wall_motions(motions, sc.control.speed_gain);
        self.conditions_at(sc, leader, target, dir, &[], walls)
    }

    /// The wall motion of every current body, in the flow's units, from `motions`: the true
    /// motion of the obstacles it stands for with a known map, the tracked rigid motion of its
    /// sensed contours otherwise (their velocity, and their spin about the track's centre, so
    /// each panel's wall moves at `v + omega x (p - c)`); a body merged from parts that move
    /// differently is taken as still. Empty in a still world.
    ///
    /// Robots move at `speed_gain` times the flow, so a wall that moves at `V` m/s moves at
    /// `V / speed_gain` in the flow: then a robot riding the flow beside it keeps pace with it
    /// instead of being caught.
    ///
    /// The same for every robot within a step: the step computes it once for the followers'
    /// own flows.
    pub fn wall_motions(&self, motions: ContourMotions, speed_gain: f64) -> Vec<RigidMotion> {
        if matches!(motions, ContourMotions::Still) {
            return Vec::new();
        }
        let to_flow = 1.0 / speed_gain;
        let truth: Vec<RigidMotion> = match motions {
            ContourMotions::Known(m) => m
                .iter()
                .map(|m| RigidMotion {
                    velocity_mps: m.velocity_mps * to_flow,
                    angular_velocity_radps: m.angular_velocity_radps * to_flow,
                    center: m.center,
                })
                .collect(),
            _ => Vec::new(),
        };
        let tracked = match motions {
            ContourMotions::Tracked(v) => v,
            _ => &[],
        };
        let sensed = self.body_sources == ContourSource::SensedContours;
        self.bodies
            .iter()
            .map(|body| {
                let parts: Vec<RigidMotion> = body
                    .sources
                    .iter()
                    .map(|&k| {
                        if sensed {
                            let m = tracked.get(k).copied().unwrap_or_default();
                            let v = m.velocity_mps * to_flow;
                            if m.angular_velocity_radps == 0.0 {
                                RigidMotion {
                                    center: body.interior,
                                    ..RigidMotion::translation(v)
                                }
                            } else {
                                RigidMotion {
                                    velocity_mps: v,
                                    angular_velocity_radps: m.angular_velocity_radps * to_flow,
                                    center: m.center,
                                }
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
    pub fn conditions_at(
        &self,
        sc: &Scenario,
        p: DVec2,
        goal: DVec2,
        dir: DVec2,
        previous: &[f64],
        wall_motions: Vec<RigidMotion>,
    ) -> FlowConditions {
        let spec = &sc.flow;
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
            Some(sc.arena.corners()),
            previous,
        );
        circulation_override::apply(
            &mut circulations,
            &self.bodies,
            self.body_sources,
            &sc.obstacles,
        );
        FlowConditions {
            circulations,
            freestream,
            sink,
            wall_motions,
        }
    }

    /// The circulation of each current body under `policy` for the leader at `leader`,
    /// without the obstacles' own values (the `auto` read-out).
    pub fn leader_circulations(
        &self,
        sc: &Scenario,
        leader: DVec2,
        motions: ContourMotions,
        policy: panel::CirculationPolicy,
    ) -> Vec<f64> {
        let c = self.conditions(sc, leader, motions);
        panel::circulation::circulations(
            policy,
            &self.bodies,
            leader,
            c.freestream,
            c.sink,
            Some(sc.arena.corners()),
        )
    }

    /// Solve again for the current bodies and conditions (an obstacle's circulation was set):
    /// no sensing, the contours are kept.
    pub fn resolve(
        &mut self,
        sc: &Scenario,
        leader: DVec2,
        motions: ContourMotions,
        time_s: f64,
    ) -> Result<()> {
        self.solve(sc, leader, motions, None, time_s).map(|_| ())
    }

    fn solve(
        &mut self,
        sc: &Scenario,
        leader: DVec2,
        motions: ContourMotions,
        reason: Option<ReplanReason>,
        time_s: f64,
    ) -> Result<Option<ReplanEvent>> {
        let t0 = self.now_ms();
        let conditions = self.conditions(sc, leader, motions);
        let result = self.planner.plan(sc.flow.method, &self.bodies, &conditions);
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
            self.last_replan = self.planner.last;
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
        self.history.push(time_s, self.flow.clone());
        Ok(event)
    }

    fn now_ms(&self) -> f64 {
        self.clock.map_or(0.0, |c| c())
    }

    /// Forget the delayed flows no follower can act on any more at time `time_s` or later
    /// with a delay of `delay_s` (see [`Replanner::delayed_flow`]).
    pub fn forget_flows_before(&mut self, time_s: f64, delay_s: f64) {
        self.history.forget_before(time_s - delay_s);
    }

    /// The flow followers act on at `time_s`: the newest one at least `delay_s` old.
    pub fn delayed_flow(&self, time_s: f64, delay_s: f64) -> Arc<Flow> {
        self.history
            .at(time_s - delay_s)
            .map_or_else(|| self.flow.clone(), Arc::clone)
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
    pub fn body_sources(&self) -> ContourSource {
        self.body_sources
    }

    /// Message of the last failed re-plan, if the current flow is older than the world.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// The incremental planner and its counters.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// What the planner did at the last re-plan: its path, products and fallback.
    pub fn last_replan(&self) -> PlanStats {
        self.last_replan
    }

    /// Obstacle `k` is about to be dragged: the planner prepares the move of the bodies it
    /// stands for (with a known map; sensed contours are sensed anew after an edit), so each
    /// step of the drag costs only their couplings. Returns whether a drag was prepared.
    pub fn prepare_obstacle_motion(&mut self, k: usize) -> bool {
        if self.body_sources != ContourSource::Obstacles {
            return false;
        }
        let moving: Vec<usize> = (0..self.bodies.len())
            .filter(|&b| self.bodies[b].sources.contains(&k))
            .collect();
        !moving.is_empty() && self.planner.prepare_motion(&moving)
    }

    /// The drag announced by [`Replanner::prepare_obstacle_motion`] ended.
    pub fn end_obstacle_motion(&mut self) {
        self.planner.end_motion();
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
    use crate::sensor::{Sensing, Surroundings};
    use crate::sim::world::World;

    fn known_map_world() -> World {
        let mut sc = crate::sim::presets::preset("paper-fig4").expect("preset");
        sc.sensor.known_map = true;
        World::new(sc)
    }

    fn sensing(w: &World) -> Sensing {
        let sc = &w.scenario;
        Sensing::new(
            &sc.sensor,
            sc.sim.seed,
            sc.inflation(),
            sc.flow.panel_length,
            sc.robot_radius,
        )
    }

    /// Sense `w` at `step` and update `r` with what was seen.
    fn update(
        r: &mut Replanner,
        s: &mut Sensing,
        w: &World,
        step: u64,
        time_s: f64,
    ) -> Option<ReplanEvent> {
        let shapes = w.true_shapes();
        let positions = w.positions();
        let around = Surroundings {
            obstacles: &shapes,
            arena: &w.scenario.arena,
            robots: &positions,
            leader_theta: w.robots[0].theta,
            target: w.scenario.target.0,
            moving: false,
        };
        let observation = s.observe(&around, step, time_s);
        r.update(
            &w.scenario,
            observation,
            positions[0],
            ContourMotions::Still,
            time_s,
        )
        .expect("plan")
    }

    #[test]
    fn first_plan_is_initial_then_unchanged_scans_refresh_only_the_right_hand_side() {
        let mut w = known_map_world();
        let (mut r, mut s) = (Replanner::new(None), sensing(&w));
        let first = update(&mut r, &mut s, &w, 0, 0.0).expect("an event");
        assert_eq!(first.reason, ReplanReason::Initial);
        assert_eq!(
            first.panels,
            r.bodies().iter().map(Body::panel_count).sum::<usize>()
        );
        assert!(first.panels > 0);
        // Not a scan step: nothing happens.
        assert_eq!(update(&mut r, &mut s, &w, 1, 0.05), None);
        assert_eq!(r.rhs_solves(), 0);
        // A scan step with the same world: the leader moved, the flow is re-solved, no event.
        w.robots[0].position.y += 0.01;
        let every = u64::from(w.scenario.sensor.scan_every);
        assert_eq!(update(&mut r, &mut s, &w, every, 0.5), None);
        assert_eq!(r.rhs_solves(), 1);
        assert!(r.last_error().is_none());
    }

    #[test]
    fn an_edit_replans_at_once_as_world_changed() {
        let mut w = known_map_world();
        let (mut r, mut s) = (Replanner::new(None), sensing(&w));
        update(&mut r, &mut s, &w, 0, 0.0);
        w.scenario.obstacles[1].translate(DVec2::new(0.1, 0.0));
        s.world_edited();
        let e = update(&mut r, &mut s, &w, 3, 0.15).expect("an event");
        assert_eq!(e.reason, ReplanReason::WorldChanged);
        // The flow now goes round the moved circle: its centre is inside a body.
        assert!(r.flow().body_at(DVec2::new(1.7, 2.3)).is_some());
    }

    #[test]
    fn followers_get_the_newest_flow_at_least_the_delay_old() {
        let mut w = known_map_world();
        let (mut r, mut s) = (Replanner::new(None), sensing(&w));
        let every = u64::from(w.scenario.sensor.scan_every);
        let mut flows = Vec::new();
        for k in 0..4u64 {
            w.robots[0].position.y += 0.02;
            update(&mut r, &mut s, &w, k * every, k as f64);
            flows.push(r.flow().freestream);
        }
        // Plans at 0, 1, 2, 3 s; with a 1.5 s delay at 3 s the one of 1 s is the newest old enough.
        assert_eq!(r.delayed_flow(3.0, 1.5).freestream, flows[1]);
        assert_eq!(r.delayed_flow(3.0, 0.0).freestream, flows[3]);
        // Forgetting what a 1.5 s delay no longer needs keeps that answer.
        r.forget_flows_before(3.0, 1.5);
        assert_eq!(r.delayed_flow(3.0, 1.5).freestream, flows[1]);
    }
}

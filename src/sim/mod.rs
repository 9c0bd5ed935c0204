//! The deterministic simulation (paper sections III-VI): world, sensing, re-planning, control,
//! dynamics and metrics, stepped at a fixed `dt`.

pub mod apf;
pub mod followers;
pub mod metrics;
pub mod predicted;
pub mod presets;
pub mod random;
pub mod scenario;
pub mod shortest;

use crate::error::{Error, Result};
use crate::geometry;
use crate::geometry::Shape;
use crate::panel::{self, Body, CirculationPolicy, Flow, FlowConditions, Sink};
use crate::rng::Rng;
use crate::robot::{Command, FormationPotential, Unicycle, safe_speed, slide, steer};
use crate::sensor::laser::{self, LaserSpec, Scan};
use crate::sensor::perception::{self, Perception};
use followers::{Goal, Slots};
use glam::DVec2;
use metrics::{ReplanEvent, ReplanReason, StepRecord, Summary, Timing};
use scenario::{FollowerLaw, Scenario};
use std::collections::VecDeque;
use std::sync::Arc;

/// Range of the short-range proximity (infrared) guard (m).
pub const GUARD_RANGE_M: f64 = 0.10;
/// Clearance the guard never lets a robot go below (m).
pub const GUARD_MIN_CLEARANCE_M: f64 = 0.005;
/// A contour that moved less than this keeps the current factorisation (m).
pub const REPLAN_TOLERANCE_M: f64 = 0.01;
/// Window over which the leader must move to not count as stalled (s).
pub const STALL_WINDOW_S: f64 = 20.0;
/// Distance the leader must cover within the window (m).
pub const STALL_DISTANCE_M: f64 = 0.02;
/// Transient excluded from the formation error (s).
pub const FORMATION_TRANSIENT_S: f64 = 20.0;
/// After the leader arrives, the followers have this long to reach their goals (s).
pub const FOLLOWER_ARRIVAL_WAIT_S: f64 = 60.0;
/// Window at the end of a run over which `max_follower_gap_m` is taken (s).
pub const FOLLOWER_GAP_WINDOW_S: f64 = 10.0;

/// Which planner drives the leader.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlannerKind {
    /// Potential flow from the panel method (the paper).
    #[default]
    Flow,
    /// Classic artificial potential field (attractive goal + repulsive obstacles), the baseline.
    Apf,
}

impl PlannerKind {
    /// Name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Flow => "flow",
            PlannerKind::Apf => "apf",
        }
    }
}

/// State of the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Still going (after the leader arrives: while the followers form up).
    Running,
    /// The whole formation arrived: the leader at the goal, every follower at its goal point.
    Reached,
    /// The leader stopped short of the goal.
    Stalled,
    /// The leader arrived but a follower did not reach its goal point within
    /// [`FOLLOWER_ARRIVAL_WAIT_S`].
    FollowersLate,
    /// Out of time.
    Timeout,
}

/// Optional wall clock in milliseconds, injected by the caller (the core never reads one).
pub type Clock = fn() -> f64;

/// A running simulation.
pub struct Simulation {
    scenario: Scenario,
    planner_kind: PlannerKind,
    /// Robot states; `robots[0]` is the leader.
    robots: Vec<Unicycle>,
    commands: Vec<Command>,
    formation: FormationPotential,
    laser: LaserSpec,
    perception: Perception,
    rng: Rng,
    planner: panel::Planner,
    sensed: Vec<(String, Shape)>,
    bodies: Vec<Body>,
    flow: Arc<Flow>,
    follower_flows: VecDeque<(f64, Arc<Flow>)>,
    last_scan: Option<Scan>,
    step_index: u64,
    time_s: f64,
    world_dirty: bool,
    status: Status,
    clock: Option<Clock>,
    /// Refactorising re-plans so far.
    pub events: Vec<ReplanEvent>,
    /// Per-step log (filled when `record` is on).
    pub log: Vec<StepRecord>,
    /// Keep a per-step log.
    pub record: bool,
    /// Leader trail, one point per step.
    pub trails: Vec<Vec<DVec2>>,
    rhs_solves: u32,
    collisions: u32,
    in_contact: Vec<bool>,
    min_clearance_m: f64,
    formation_sq_sum: f64,
    formation_samples: u64,
    path_length_m: f64,
    max_panels: usize,
    stall_history: VecDeque<(f64, DVec2)>,
    last_error: Option<String>,
    slots: Slots,
    /// Each follower's goal this step (`None` for the leader).
    goals: Vec<Option<Goal>>,
    /// When the leader first came within the goal radius (s).
    leader_arrived_s: Option<f64>,
    /// `(time, largest follower distance from its goal)` over the last [`FOLLOWER_GAP_WINDOW_S`].
    gap_history: VecDeque<(f64, f64)>,
    /// Each follower's goal-point velocity over the last step (m/s).
    goal_velocities: Vec<DVec2>,
}

impl Simulation {
    /// A simulation of `scenario` (validated again here) driven by `planner_kind`.
    pub fn new(scenario: Scenario, planner_kind: PlannerKind) -> Result<Self> {
        Self::build(scenario, planner_kind, None)
    }

    /// As [`Simulation::new`], timing every re-plan (the first one included) with `clock` (ms).
    pub fn new_timed(scenario: Scenario, planner_kind: PlannerKind, clock: Clock) -> Result<Self> {
        Self::build(scenario, planner_kind, Some(clock))
    }

    fn build(scenario: Scenario, planner_kind: PlannerKind, clock: Option<Clock>) -> Result<Self> {
        scenario.validate()?;
        let robots: Vec<Unicycle> = scenario
            .robots
            .iter()
            .map(|p| Unicycle {
                position: p.position,
                theta: p.theta,
            })
            .collect();
        let n = robots.len();
        let formation =
            FormationPotential::new(&scenario.formation.distances, &scenario.formation.gains);
        let perception = Perception::new(
            scenario.sensor.memory,
            scenario.inflation(),
            scenario.flow.panel_length,
        );
        let mut sim = Simulation {
            laser: LaserSpec::from(&scenario.sensor),
            rng: Rng::new(scenario.sim.seed),
            planner_kind,
            commands: vec![Command::default(); n],
            formation,
            perception,
            planner: panel::Planner::new(),
            sensed: Vec::new(),
            bodies: Vec::new(),
            flow: Arc::new(Flow::default()),
            follower_flows: VecDeque::new(),
            last_scan: None,
            step_index: 0,
            time_s: 0.0,
            world_dirty: true,
            status: Status::Running,
            clock,
            events: Vec::new(),
            log: Vec::new(),
            record: false,
            trails: robots.iter().map(|r| vec![r.position]).collect(),
            rhs_solves: 0,
            collisions: 0,
            in_contact: vec![false; n],
            min_clearance_m: f64::INFINITY,
            formation_sq_sum: 0.0,
            formation_samples: 0,
            path_length_m: 0.0,
            max_panels: 0,
            stall_history: VecDeque::new(),
            last_error: None,
            slots: Slots::new(&robots, &scenario.formation.distances),
            goals: vec![None; n],
            leader_arrived_s: None,
            gap_history: VecDeque::new(),
            goal_velocities: vec![DVec2::ZERO; n],
            robots,
            scenario,
        };
        sim.update_goals();
        sim.sense_and_plan()?;
        Ok(sim)
    }

    /// The scenario being simulated (with any edits).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Robot states.
    pub fn robots(&self) -> &[Unicycle] {
        &self.robots
    }

    /// Latest commands.
    pub fn commands(&self) -> &[Command] {
        &self.commands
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

    /// The sensed contours before inflation (convex hulls of the remembered clusters).
    pub fn sensed_hulls(&self) -> &[Vec<DVec2>] {
        self.perception.sensed_hulls()
    }

    /// Points perception remembers.
    pub fn perceived_points(&self) -> &[DVec2] {
        self.perception.points()
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Run status.
    pub fn status(&self) -> Status {
        self.status
    }

    /// Message of the last failed re-plan, if the current flow is older than the world.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// The planner counters.
    pub fn planner(&self) -> &panel::Planner {
        &self.planner
    }

    /// Apply an edit of the true world (obstacles, target, robot positions) and re-plan at once.
    /// The result must satisfy the scenario rules and keep every robot's current body clear of
    /// every obstacle; otherwise the world is restored and the reason returned.
    pub fn edit_world(
        &mut self,
        edit: impl FnOnce(&mut Scenario, &mut [Unicycle]) -> Result<()>,
    ) -> Result<()> {
        let saved = (self.scenario.clone(), self.robots.clone());
        let result = edit(&mut self.scenario, &mut self.robots)
            .and_then(|()| self.check_world())
            .and_then(|()| {
                self.world_dirty = true;
                self.sense_and_plan()
            });
        if let Err(e) = result {
            (self.scenario, self.robots) = saved;
            self.world_dirty = true;
            let _ = self.sense_and_plan();
            return Err(e);
        }
        Ok(())
    }

    fn check_world(&self) -> Result<()> {
        self.scenario.validate()?;
        for (r, robot) in self.robots.iter().enumerate() {
            if !self.scenario.arena.contains(robot.position) {
                return Err(Error::InvalidArgument(format!(
                    "robot {r} would leave the arena"
                )));
            }
            for (k, o) in self.scenario.obstacles.iter().enumerate() {
                if o.shape().signed_distance(robot.position) < self.scenario.robot_radius {
                    return Err(Error::InvalidArgument(format!(
                        "obstacle {k} would overlap robot {r}"
                    )));
                }
            }
        }
        Ok(())
    }

    /// Replace obstacle `k` (see [`Simulation::edit_world`]).
    pub fn set_obstacle(&mut self, k: usize, obstacle: scenario::ObstacleSpec) -> Result<()> {
        self.edit_world(|sc, _| {
            let slot = sc
                .obstacles
                .get_mut(k)
                .ok_or_else(|| Error::InvalidArgument(format!("no obstacle {k}")))?;
            *slot = obstacle;
            Ok(())
        })
    }

    /// Add an obstacle (see [`Simulation::edit_world`]).
    pub fn add_obstacle(&mut self, obstacle: scenario::ObstacleSpec) -> Result<()> {
        self.edit_world(|sc, _| {
            sc.obstacles.push(obstacle);
            Ok(())
        })
    }

    /// Remove obstacle `k` (see [`Simulation::edit_world`]).
    pub fn remove_obstacle(&mut self, k: usize) -> Result<()> {
        self.edit_world(|sc, _| {
            if k >= sc.obstacles.len() {
                return Err(Error::InvalidArgument(format!("no obstacle {k}")));
            }
            sc.obstacles.remove(k);
            Ok(())
        })
    }

    /// Move the target (see [`Simulation::edit_world`]).
    pub fn set_target(&mut self, target: DVec2) -> Result<()> {
        self.edit_world(|sc, _| {
            sc.target = scenario::P2(target);
            Ok(())
        })
    }

    /// Move robot `k` to `position` (see [`Simulation::edit_world`]).
    pub fn set_robot_position(&mut self, k: usize, position: DVec2) -> Result<()> {
        self.edit_world(|_, robots| {
            let r = robots
                .get_mut(k)
                .ok_or_else(|| Error::InvalidArgument(format!("no robot {k}")))?;
            r.position = position;
            Ok(())
        })
    }

    fn now_ms(&self) -> f64 {
        self.clock.map_or(0.0, |c| c())
    }

    fn true_shapes(&self) -> Vec<Shape> {
        self.scenario.obstacles.iter().map(|o| o.shape()).collect()
    }

    /// Sense (when due) and re-plan (when perception changed), or refresh the right-hand side.
    fn sense_and_plan(&mut self) -> Result<()> {
        let scan_due = self
            .step_index
            .is_multiple_of(self.scenario.sensor.scan_every as u64)
            || self.world_dirty;
        if !scan_due {
            return Ok(());
        }
        let world_changed = std::mem::take(&mut self.world_dirty);
        let leader = self.robots[0];
        let shapes = if self.scenario.sensor.known_map {
            self.scenario.shapes()
        } else {
            let truth = self.true_shapes();
            let scan = laser::scan(
                &self.laser,
                leader.position,
                leader.theta,
                self.scenario.target.0,
                &truth,
                &self.scenario.arena,
                &mut self.rng,
            );
            if world_changed && self.step_index > 0 {
                self.perception.clear();
            }
            let touch = self.proximity_points();
            let shapes = self.perception.update_with_touch(&scan, &touch);
            self.last_scan = Some(scan);
            shapes
        };
        let reason = if self.step_index == 0 && self.events.is_empty() {
            Some(ReplanReason::Initial)
        } else if world_changed {
            Some(ReplanReason::WorldChanged)
        } else {
            compare_shapes(&self.sensed, &shapes)
        };
        if reason.is_some() {
            self.sensed = shapes;
            let inflation = if self.scenario.sensor.known_map {
                self.scenario.inflation()
            } else {
                0.0
            };
            self.bodies =
                panel::build_bodies(&self.sensed, inflation, self.scenario.flow.panel_length)?;
        }
        self.solve(reason)
    }

    fn conditions(&self) -> FlowConditions {
        let leader = self.robots[0].position;
        let target = self.scenario.target.0;
        let spec = &self.scenario.flow;
        let dir = match spec.freestream_dir {
            Some(d) => d.0.normalize(),
            None => (target - leader).try_normalize().unwrap_or(DVec2::Y),
        };
        let freestream = dir * spec.freestream_speed;
        let sink = (spec.sink_strength > 0.0).then_some(Sink {
            position: target,
            strength: spec.sink_strength,
        });
        let policy: CirculationPolicy = spec.circulation;
        FlowConditions {
            circulations: panel::circulation::circulations(
                policy,
                &self.bodies,
                leader,
                freestream,
                sink,
                Some(self.scenario.arena.corners()),
            ),
            freestream,
            sink,
        }
    }

    fn solve(&mut self, reason: Option<ReplanReason>) -> Result<()> {
        let t0 = self.now_ms();
        let conditions = self.conditions();
        let result = self
            .planner
            .plan(self.scenario.flow.method, &self.bodies, &conditions);
        let (flow, refactored) = match result {
            Ok(x) => x,
            Err(e) => {
                self.last_error = Some(e.to_string());
                return Err(e);
            }
        };
        self.last_error = None;
        let solve_ms = self.now_ms() - t0;
        let panels: usize = self.bodies.iter().map(Body::panel_count).sum();
        self.max_panels = self.max_panels.max(panels);
        if refactored || reason.is_some() {
            self.events.push(ReplanEvent {
                time_s: self.time_s,
                reason: reason.unwrap_or(ReplanReason::ShapeChanged),
                panels,
                solve_ms,
            });
        } else {
            self.rhs_solves += 1;
        }
        self.flow = Arc::new(flow);
        self.follower_flows
            .push_back((self.time_s, self.flow.clone()));
        Ok(())
    }

    /// The flow followers act on: the newest one at least `follower_delay` old.
    fn follower_flow(&mut self) -> Arc<Flow> {
        let cutoff = self.time_s - self.scenario.sim.follower_delay;
        while self.follower_flows.len() > 1 && self.follower_flows[1].0 <= cutoff + 1e-12 {
            self.follower_flows.pop_front();
        }
        self.follower_flows
            .front()
            .map_or_else(|| self.flow.clone(), |f| f.1.clone())
    }

    /// Surfaces within the guard range of a robot at `p`: `(clearance, away)` pairs against
    /// the true obstacles and the arena walls (the robots' short-range infrared sensing).
    fn contacts(&self, p: DVec2) -> Vec<(f64, DVec2)> {
        let r = self.scenario.robot_radius;
        let mut out = Vec::new();
        for o in &self.scenario.obstacles {
            let (closest, dist) = match o.shape() {
                Shape::Circle { center, radius } => {
                    let d = p.distance(center);
                    (
                        center + (p - center).normalize_or_zero() * radius,
                        d - radius,
                    )
                }
                Shape::Polygon(v) => {
                    let (q, d) = geometry::closest_on_boundary(&v, p);
                    (q, if geometry::contains(&v, p) { -d } else { d })
                }
            };
            let clearance = dist - r;
            if clearance < GUARD_RANGE_M {
                let away = (p - closest).normalize_or_zero() * dist.signum();
                out.push((clearance, away));
            }
        }
        let (lo, hi) = (self.scenario.arena.min.0, self.scenario.arena.max.0);
        for (d, away) in [
            (p.x - lo.x, DVec2::X),
            (hi.x - p.x, -DVec2::X),
            (p.y - lo.y, DVec2::Y),
            (hi.y - p.y, -DVec2::Y),
        ] {
            if d - r < GUARD_RANGE_M {
                out.push((d - r, away));
            }
        }
        out
    }

    /// Surface points of the true obstacles within the proximity guard's range of any robot,
    /// every 1 cm: what the robots' short-range (infrared) ring senses.
    fn proximity_points(&self) -> Vec<DVec2> {
        const STEP_M: f64 = 0.01;
        let reach = self.scenario.robot_radius + GUARD_RANGE_M;
        let mut out = Vec::new();
        for o in &self.scenario.obstacles {
            let shape = o.shape();
            let near: Vec<DVec2> = self
                .robots
                .iter()
                .map(|r| r.position)
                .filter(|&p| shape.signed_distance(p) < reach)
                .collect();
            if near.is_empty() {
                continue;
            }
            let outline = match &shape {
                Shape::Circle { radius, .. } => {
                    let n =
                        ((std::f64::consts::TAU * radius / STEP_M).ceil() as usize).clamp(8, 4096);
                    shape.outline(n)
                }
                Shape::Polygon(v) => v.clone(),
            };
            let m = outline.len();
            for k in 0..m {
                let (a, b) = (outline[k], outline[(k + 1) % m]);
                let steps = ((a.distance(b) / STEP_M).ceil() as usize).clamp(1, 100_000);
                for s in 0..steps {
                    let q = a.lerp(b, s as f64 / steps as f64);
                    if near.iter().any(|p| p.distance(q) <= reach) {
                        out.push(q);
                    }
                }
            }
        }
        out
    }

    /// Clearance of a robot body at `p` to the nearest true obstacle (m).
    pub fn clearance(&self, p: DVec2) -> f64 {
        self.scenario
            .obstacles
            .iter()
            .map(|o| o.shape().signed_distance(p) - self.scenario.robot_radius)
            .fold(f64::INFINITY, f64::min)
    }

    /// Each follower's goal this step (`None` for the leader): its formation slot, or its
    /// place in line behind the leader where the slot is blocked.
    pub fn goals(&self) -> &[Option<Goal>] {
        &self.goals
    }

    /// When the leader reached the goal radius, if it has (s).
    pub fn leader_arrived_s(&self) -> Option<f64> {
        self.leader_arrived_s
    }

    fn update_goals(&mut self) {
        let leader = self.robots[0];
        if self.step_index > 0 {
            self.slots.turn_toward(leader.theta, self.scenario.sim.dt);
        }
        let margin = DVec2::splat(self.scenario.robot_radius + GUARD_RANGE_M * 0.5);
        let (lo, hi) = self.scenario.arena.corners();
        let free_area = (lo + margin, hi - margin);
        for i in 1..self.robots.len() {
            let goal = self.slots.goal(
                i,
                &leader,
                &self.trails[0],
                &self.bodies,
                free_area,
                self.time_s,
            );
            // The goal point's velocity feeds the tracking law; a switch between slot and line
            // is a jump, not a velocity.
            self.goal_velocities[i] = match (self.goals[i], goal) {
                (Some(Goal::Slot(a)), Goal::Slot(b)) | (Some(Goal::InLine(a)), Goal::InLine(b)) => {
                    (b - a) / self.scenario.sim.dt
                }
                _ => DVec2::ZERO,
            };
            self.goals[i] = Some(goal);
        }
    }

    /// Velocity of the follower's own flow at `p`: the leader's bodies with the sink at the
    /// follower's goal point and the freestream pointing there, the circulation chosen by the
    /// scenario's policy for a robot at `p`. One right-hand-side solve on the shared
    /// factorisation.
    fn own_flow_velocity(&self, p: DVec2, goal: DVec2) -> Result<DVec2> {
        let spec = &self.scenario.flow;
        let dir = (goal - p)
            .try_normalize()
            .unwrap_or_else(|| self.robots[0].heading());
        let freestream = dir * spec.freestream_speed;
        let sink = (spec.sink_strength > 0.0).then_some(Sink {
            position: goal,
            strength: spec.sink_strength,
        });
        let flow = match self.planner.bodies() {
            Some(bodies) if bodies == self.bodies.as_slice() => self.planner.solve_rhs(
                &self.bodies,
                &FlowConditions {
                    circulations: panel::circulation::circulations(
                        spec.circulation,
                        &self.bodies,
                        p,
                        freestream,
                        sink,
                        Some(self.scenario.arena.corners()),
                    ),
                    freestream,
                    sink,
                },
            )?,
            _ if self.bodies.is_empty() => Flow::free(freestream, sink),
            _ => {
                return Err(Error::InvalidArgument(
                    "no panel system for the current bodies".into(),
                ));
            }
        };
        Ok(flow_or_escape(&flow, p))
    }

    /// Desired planar velocity of follower `i` under the slot-flow law (m/s).
    ///
    /// In formation and in sight of the leader it is eq. (20) on the leader's flow; a follower
    /// far from its slot, or with a body between it and the leader, rides its own flow to its
    /// slot instead (blended by distance). In line it tracks its place behind the leader,
    /// riding its own flow to it when far.
    fn slot_flow_desired(&self, i: usize, positions: &[DVec2], follower_flow: &Flow) -> DVec2 {
        let p = positions[i];
        let Some(goal) = self.goals[i] else {
            return DVec2::ZERO;
        };
        let ctl = &self.scenario.control;
        let (near, w) = match goal {
            // Once the leader waits at the target the formation is fixed: every follower
            // tracks its goal point, which eq. (20) alone would not bring it to (the sides
            // leave the triangle free to turn).
            Goal::Slot(point) | Goal::InLine(point) if self.leader_arrived_s.is_some() => (
                followers::tracking_velocity(self.goal_velocities[i], p, point),
                followers::flow_weight(
                    p.distance(point),
                    followers::FLOW_BLEND_NEAR_M,
                    followers::FLOW_BLEND_FAR_M,
                ),
            ),
            Goal::Slot(slot) => {
                let q = flow_or_escape(follower_flow, p);
                // The formation pull may point into a planning contour (toward a leader beyond
                // an obstacle's corner): near one its inward part is removed, so only the flow,
                // which cannot enter, brings the follower close to a wall.
                let pull = slide(
                    -ctl.speed_gain * self.formation.gradient(positions, i),
                    &body_contacts(&self.bodies, p, FORMATION_SLIDE_RANGE_M),
                    FORMATION_SLIDE_RANGE_M,
                    0.0,
                );
                let paper = ctl.speed_gain * q + pull;
                let w = if followers::sight_blocked(p, positions[0], &self.bodies) {
                    1.0
                } else {
                    followers::flow_weight(
                        p.distance(slot),
                        followers::SLOT_BLEND_NEAR_M,
                        followers::SLOT_BLEND_FAR_M,
                    )
                };
                (paper, w)
            }
            Goal::InLine(point) => (
                followers::tracking_velocity(self.goal_velocities[i], p, point),
                followers::flow_weight(
                    p.distance(point),
                    followers::FLOW_BLEND_NEAR_M,
                    followers::FLOW_BLEND_FAR_M,
                ),
            ),
        };
        // Tracking a point in a straight line may cut a contour's corner: the same rule.
        let near = slide(
            near,
            &body_contacts(&self.bodies, p, FORMATION_SLIDE_RANGE_M),
            FORMATION_SLIDE_RANGE_M,
            0.0,
        );
        if w <= 0.0 {
            return near;
        }
        match self.own_flow_velocity(p, goal.point()) {
            Ok(q) => ctl.speed_gain * q * w + near * (1.0 - w),
            Err(e) => {
                log::warn!("follower {i}: own flow unavailable ({e}); tracking its goal");
                near
            }
        }
    }

    /// Desired planar velocity of the leader from its planner (m/s, before saturation); zero
    /// once it has arrived (it waits there for the followers).
    fn leader_desired(&self) -> DVec2 {
        if self.leader_arrived_s.is_some() {
            return DVec2::ZERO;
        }
        let p = self.robots[0].position;
        let k = self.scenario.control.speed_gain;
        match self.planner_kind {
            PlannerKind::Flow => k * flow_or_escape(&self.flow, p),
            PlannerKind::Apf => {
                k * apf::velocity(
                    p,
                    self.scenario.target.0,
                    &self.bodies,
                    self.scenario.flow.freestream_speed.max(1.0),
                )
            }
        }
    }

    /// Advance one fixed step. Returns the status after the step.
    pub fn step(&mut self) -> Result<Status> {
        if self.status != Status::Running {
            return Ok(self.status);
        }
        let ctl = self.scenario.control.clone();
        let dt = self.scenario.sim.dt;
        let positions: Vec<DVec2> = self.robots.iter().map(|r| r.position).collect();
        let follower_flow = self.follower_flow();
        let mut commands = Vec::with_capacity(self.robots.len());
        for (i, robot) in self.robots.iter().enumerate() {
            let (desired, gain, max_speed) = if i == 0 {
                (
                    self.leader_desired(),
                    ctl.k_leader,
                    ctl.max_speed * ctl.leader_speed_fraction.min(1.0),
                )
            } else {
                let desired = match ctl.follower_law {
                    FollowerLaw::Paper => {
                        // Eq. (20), scaled to robot speed: G_i = k (q(p_i) - grad_i J).
                        let q = flow_or_escape(&follower_flow, positions[i]);
                        ctl.speed_gain * (q - self.formation.gradient(&positions, i))
                    }
                    FollowerLaw::SlotFlow => self.slot_flow_desired(i, &positions, &follower_flow),
                };
                (desired, ctl.k_follower, ctl.max_speed)
            };
            let contacts = self.contacts(robot.position);
            let desired = slide(desired, &contacts, GUARD_RANGE_M, GUARD_MIN_CLEARANCE_M);
            let mut cmd = steer(robot.theta, desired, gain, max_speed, ctl.max_turn_rate);
            cmd.v_mps = safe_speed(
                cmd.v_mps,
                robot.heading(),
                &contacts,
                ctl.max_speed,
                GUARD_RANGE_M,
                GUARD_MIN_CLEARANCE_M,
            );
            commands.push(cmd);
        }
        let before = self.robots[0].position;
        for (robot, cmd) in self.robots.iter_mut().zip(&commands) {
            robot.step(cmd.v_mps, cmd.w_radps, dt);
        }
        self.commands = commands;
        self.step_index += 1;
        self.time_s = self.step_index as f64 * dt;
        self.path_length_m += before.distance(self.robots[0].position);
        for (trail, r) in self.trails.iter_mut().zip(&self.robots) {
            trail.push(r.position);
        }
        if let Err(e) = self.sense_and_plan() {
            // Keep flying on the last good flow; the error is reported through `last_error`.
            log::warn!("re-plan failed at t={:.2}s: {e}", self.time_s);
        }
        self.update_goals();
        self.update_metrics();
        self.update_status();
        Ok(self.status)
    }

    fn update_metrics(&mut self) {
        let positions: Vec<DVec2> = self.robots.iter().map(|r| r.position).collect();
        let mut step_clearance = f64::INFINITY;
        for (i, p) in positions.iter().enumerate() {
            let c = self.clearance(*p);
            step_clearance = step_clearance.min(c);
            let touching = c < 0.0;
            if touching && !self.in_contact[i] {
                self.collisions += 1;
            }
            self.in_contact[i] = touching;
        }
        self.min_clearance_m = self.min_clearance_m.min(step_clearance);
        let gap = self.follower_gap(&positions);
        self.gap_history.push_back((self.time_s, gap));
        keep_window(&mut self.gap_history, self.time_s, FOLLOWER_GAP_WINDOW_S);
        let distances: Vec<f64> = self
            .scenario
            .formation
            .distances
            .iter()
            .map(|&(i, j, _)| positions[i].distance(positions[j]))
            .collect();
        // En route only: after the first 20 s and until the leader arrives (the formation then
        // re-forms round the waiting leader, which would dilute the figure with standing still).
        if self.time_s > FORMATION_TRANSIENT_S && self.leader_arrived_s.is_none() {
            for (d, &(_, _, want)) in distances.iter().zip(&self.scenario.formation.distances) {
                self.formation_sq_sum += (d - want) * (d - want);
                self.formation_samples += 1;
            }
        }
        if self.record {
            let replanned = self
                .events
                .last()
                .is_some_and(|e| (e.time_s - self.time_s).abs() < 1e-9);
            self.log.push(StepRecord {
                time_s: self.time_s,
                poses: self
                    .robots
                    .iter()
                    .map(|r| [r.position.x, r.position.y, r.theta])
                    .collect(),
                commands: self.commands.iter().map(|c| [c.v_mps, c.w_radps]).collect(),
                distances_m: distances,
                clearance_m: step_clearance,
                replanned,
            });
        }
    }

    /// Largest distance of any follower from its goal point (m; 0 without followers).
    fn follower_gap(&self, positions: &[DVec2]) -> f64 {
        self.goals
            .iter()
            .zip(positions)
            .filter_map(|(g, p)| g.map(|g| g.point().distance(*p)))
            .fold(0.0, f64::max)
    }

    /// Robots at their goal now: the leader within the goal radius, followers within
    /// [`followers::ARRIVAL_TOLERANCE_M`] of their goal points.
    fn robots_at_goal(&self) -> u32 {
        let leader = self.robots[0].position;
        let leader_home =
            leader.distance(self.scenario.target.0) <= self.scenario.sim.goal_radius + 1e-9;
        let followers = self
            .goals
            .iter()
            .zip(&self.robots)
            .filter(|(g, r)| {
                g.is_some_and(|g| g.point().distance(r.position) <= followers::ARRIVAL_TOLERANCE_M)
            })
            .count();
        u32::from(leader_home) + followers as u32
    }

    fn update_status(&mut self) {
        let leader = self.robots[0].position;
        if self.leader_arrived_s.is_none()
            && leader.distance(self.scenario.target.0) <= self.scenario.sim.goal_radius
        {
            self.leader_arrived_s = Some(self.time_s);
        }
        if let Some(arrived) = self.leader_arrived_s {
            let home = self.goals.iter().zip(&self.robots).all(|(g, r)| {
                g.is_none_or(|g| g.point().distance(r.position) <= followers::ARRIVAL_TOLERANCE_M)
            });
            if home {
                self.status = Status::Reached;
            } else if self.time_s - arrived >= FOLLOWER_ARRIVAL_WAIT_S - 1e-9 {
                self.status = Status::FollowersLate;
            } else if self.time_s >= self.scenario.sim.max_time - 1e-9 {
                self.status = Status::Timeout;
            }
            return;
        }
        if self.time_s >= self.scenario.sim.max_time - 1e-9 {
            self.status = Status::Timeout;
            return;
        }
        // Sample once per second; stalled when the window's displacement is tiny.
        if self
            .step_index
            .is_multiple_of((1.0 / self.scenario.sim.dt).round().max(1.0) as u64)
        {
            self.stall_history.push_back((self.time_s, leader));
            keep_window(&mut self.stall_history, self.time_s, STALL_WINDOW_S);
            if let Some(&(t0, p0)) = self.stall_history.front()
                && self.time_s - t0 >= STALL_WINDOW_S - 1e-9
                && p0.distance(leader) < STALL_DISTANCE_M
            {
                self.status = Status::Stalled;
            }
        }
    }

    /// Run to the end and summarise.
    pub fn run(&mut self) -> Result<Summary> {
        while self.step()? == Status::Running {}
        Ok(self.summary())
    }

    /// Summary of the run so far.
    pub fn summary(&self) -> Summary {
        let end_reason = match self.status {
            Status::Running => "running",
            Status::Reached => "the whole formation reached the goal",
            Status::Stalled => "the leader stalled (moved < 2 cm in 20 s)",
            Status::FollowersLate => {
                "the leader reached the goal; a follower was not at its slot 60 s later"
            }
            Status::Timeout => "max_time reached",
        };
        Summary {
            scenario: self.scenario.name.clone(),
            planner: self.planner_kind.name().into(),
            seed: self.scenario.sim.seed,
            reached: self.status == Status::Reached,
            leader_reached: self.leader_arrived_s.is_some(),
            robots_reached: self.robots_at_goal(),
            max_follower_gap_m: self.gap_history.iter().map(|g| g.1).fold(0.0, f64::max),
            stalled: self.status == Status::Stalled,
            end_reason: end_reason.into(),
            time_s: self.time_s,
            steps: self.step_index,
            collisions: self.collisions,
            min_clearance_m: if self.min_clearance_m.is_finite() {
                self.min_clearance_m
            } else {
                -1.0
            },
            formation_rms_error_m: if self.formation_samples > 0 {
                (self.formation_sq_sum / self.formation_samples as f64).sqrt()
            } else {
                0.0
            },
            replans: self.events.len() as u32,
            replans_new_obstacle: self
                .events
                .iter()
                .filter(|e| {
                    matches!(e.reason, ReplanReason::NewObstacle | ReplanReason::Initial)
                        && e.panels > 0
                })
                .count() as u32,
            rhs_solves: self.rhs_solves,
            path_length_m: self.path_length_m,
            max_panels: self.max_panels,
        }
    }

    /// Re-plan timing so far.
    pub fn timing(&self, wall_ms: f64) -> Timing {
        let n = self.events.len().max(1) as f64;
        Timing {
            mean_replan_ms: self.events.iter().map(|e| e.solve_ms).sum::<f64>() / n,
            max_replan_ms: self.events.iter().map(|e| e.solve_ms).fold(0.0, f64::max),
            wall_ms,
        }
    }
}

/// Flow velocity at `p` (the raw potential flow, as drawn), or, when `p` lies inside a body
/// (the flow is meaningless there), a unit push straight out through the nearest boundary point.
pub fn flow_or_escape(flow: &Flow, p: DVec2) -> DVec2 {
    match flow.body_at(p) {
        None => flow.velocity(p),
        Some(b) => {
            let (q, _) = geometry::closest_on_boundary(&flow.bodies[b].contour, p);
            (q - p).normalize_or_zero()
        }
    }
}

/// Drop the samples of a time-stamped history older than `window_s` before `now_s`.
fn keep_window<T>(history: &mut VecDeque<(f64, T)>, now_s: f64, window_s: f64) {
    while history
        .front()
        .is_some_and(|(t, _)| now_s - t > window_s + 1e-9)
    {
        history.pop_front();
    }
}

/// Within this distance of a planning contour a follower's formation pull loses its inward
/// part (m).
pub const FORMATION_SLIDE_RANGE_M: f64 = 0.08;

/// `(distance, away)` pairs, as [`slide`] takes them, for the planning contours within `range_m`
/// of `p`: the distance to each contour (0 inside) and the unit vector from it to `p`.
fn body_contacts(bodies: &[Body], p: DVec2, range_m: f64) -> Vec<(f64, DVec2)> {
    bodies
        .iter()
        .filter_map(|b| {
            let (q, d) = geometry::closest_on_boundary(&b.contour, p);
            if d >= range_m {
                return None;
            }
            let inside = geometry::contains(&b.contour, p);
            let away = if inside { q - p } else { p - q }.try_normalize()?;
            Some((if inside { 0.0 } else { d }, away))
        })
        .collect()
}

/// Whether and why a new set of contours needs a refactorisation.
fn compare_shapes(old: &[(String, Shape)], new: &[(String, Shape)]) -> Option<ReplanReason> {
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

//! The deterministic simulation (paper sections III-VI): world, sensing, re-planning, control,
//! dynamics and metrics, stepped at a fixed `dt`.
//!
//! A [`Simulation`] is assembled from named parts, each in its own file: the true [`World`]
//! ([`world`]) and its edits ([`edits`]), the [`Replanner`] (sensing and the flow, [`replanner`]), the
//! followers' goals ([`goals`]), what each robot wants ([`desired`]), the running totals
//! ([`accumulator`]) and the [`StallDetector`] ([`stall`]). One step reads them in that order.
//! What a run reports is in [`summary`]; the flow probes robots steer by ([`flow_or_escape`],
//! [`flow_or_slip`]) in [`flow_probe`].

pub mod accumulator;
pub mod accuracy;
pub mod apf;
pub mod circulation_override;
pub mod crowd;
mod desired;
mod edits;
pub mod escape;
mod flow_probe;
pub mod followers;
pub mod goals;
pub mod metrics;
pub mod motion;
mod own_flow;
pub mod predicted;
pub mod presets;
pub mod random;
pub mod replanner;
pub mod scenario;
mod shape_change;
pub mod shortest;
pub mod sight;
pub mod stall;
mod summary;
pub mod wedge;
pub mod window;
pub mod world;

pub use accumulator::{FOLLOWER_GAP_WINDOW_S, FORMATION_TRANSIENT_S, MetricsAccumulator};
pub use desired::FORMATION_SLIDE_RANGE_M;
pub use flow_probe::{SLIP_DEPTH_M, flow_or_escape, flow_or_slip};
pub use goals::{FollowerGoals, FrameTurn};
pub use replanner::{REPLAN_TOLERANCE_M, Replanner};
pub use stall::{STALL_DISTANCE_M, STALL_WINDOW_S, StallDetector};
pub use world::{GUARD_RANGE_M, World};

use crate::error::Result;
use crate::panel::{self, Body, Flow};
use crate::robot::{
    Command, FormationPotential, Unicycle, safe_speed, slide, steer, steer_either_way,
};
use crate::sensor::laser::Scan;
use accumulator::StepSample;
use followers::Goal;
use glam::DVec2;
use metrics::{ReplanEvent, StepRecord, Summary};
use scenario::{FollowerLaw, Scenario};

/// Clearance the guard never lets a robot go below (m).
pub const GUARD_MIN_CLEARANCE_M: f64 = 0.005;
/// After the leader arrives, the followers have this long to reach their goals (s).
pub const FOLLOWER_ARRIVAL_WAIT_S: f64 = 60.0;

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
    world: World,
    planner_kind: PlannerKind,
    formation: FormationPotential,
    replanner: Replanner,
    goals: FollowerGoals,
    totals: MetricsAccumulator,
    stall: StallDetector,
    /// Latest commands, one per robot.
    commands: Vec<Command>,
    step_index: u64,
    time_s: f64,
    status: Status,
    /// When the leader first came within the goal radius (s).
    leader_arrived_s: Option<f64>,
    /// Refactorising re-plans so far.
    pub events: Vec<ReplanEvent>,
    /// Per-step log (filled when `record` is on).
    pub log: Vec<StepRecord>,
    /// Keep a per-step log.
    pub record: bool,
    /// Each robot's trail, one point per step.
    pub trails: Vec<Vec<DVec2>>,
    /// Per follower: the circulations its own flow used last (it keeps their sides).
    own_circulations: Vec<Vec<f64>>,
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
        let world = World::new(scenario);
        let sc = &world.scenario;
        let n = world.robots.len();
        let mut sim = Simulation {
            planner_kind,
            formation: FormationPotential::new(&sc.formation.distances, &sc.formation.gains),
            replanner: Replanner::new(sc, clock),
            goals: FollowerGoals::new(&world),
            totals: MetricsAccumulator::new(n),
            stall: StallDetector::new(sc.sim.dt),
            commands: vec![Command::default(); n],
            step_index: 0,
            time_s: 0.0,
            status: Status::Running,
            leader_arrived_s: None,
            events: Vec::new(),
            log: Vec::new(),
            record: false,
            trails: world.robots.iter().map(|r| vec![r.position]).collect(),
            own_circulations: vec![Vec::new(); n],
            world,
        };
        sim.goals.update(
            &sim.world,
            &sim.trails[0],
            sim.replanner.bodies(),
            sim.time_s,
            FrameTurn::Hold,
        );
        sim.replan()?;
        Ok(sim)
    }

    /// The scenario being simulated (with any edits).
    pub fn scenario(&self) -> &Scenario {
        &self.world.scenario
    }

    /// The true world: the scenario as edited and the robots.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Robot states.
    pub fn robots(&self) -> &[Unicycle] {
        &self.world.robots
    }

    /// Latest commands.
    pub fn commands(&self) -> &[Command] {
        &self.commands
    }

    /// The flow the leader follows.
    pub fn flow(&self) -> &Flow {
        self.replanner.flow()
    }

    /// The bodies (inflated contours) the current flow was solved for.
    pub fn bodies(&self) -> &[Body] {
        self.replanner.bodies()
    }

    /// Latest laser scan.
    pub fn last_scan(&self) -> Option<&Scan> {
        self.replanner.last_scan()
    }

    /// The sensed contours before inflation (convex hulls of the remembered clusters).
    pub fn sensed_hulls(&self) -> &[Vec<DVec2>] {
        self.replanner.perception().sensed_hulls()
    }

    /// Points perception remembers.
    pub fn perceived_points(&self) -> &[DVec2] {
        self.replanner.perception().points()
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
        self.replanner.last_error()
    }

    /// The planner counters.
    pub fn planner(&self) -> &panel::Planner {
        self.replanner.planner()
    }

    /// What the planner did at the last re-plan (path, products, fallback).
    pub fn last_replan(&self) -> panel::PlanStats {
        self.replanner.last_replan()
    }

    /// Each follower's goal this step (`None` for the leader): its formation slot, or its
    /// place in line behind the leader where the slot is blocked.
    pub fn goals(&self) -> &[Option<Goal>] {
        self.goals.goals()
    }

    /// When the leader reached the goal radius, if it has (s).
    pub fn leader_arrived_s(&self) -> Option<f64> {
        self.leader_arrived_s
    }

    /// Clearance of a robot body at `p` to the nearest true obstacle (m).
    pub fn clearance(&self, p: DVec2) -> f64 {
        self.world.clearance(p)
    }

    /// Sense and re-plan through the re-planner, logging a refactorising re-plan.
    pub(crate) fn replan(&mut self) -> Result<()> {
        let event = self
            .replanner
            .update(&self.world, self.step_index, self.time_s)?;
        self.events.extend(event);
        Ok(())
    }

    /// Advance one fixed step. Returns the status after the step.
    pub fn step(&mut self) -> Result<Status> {
        if self.status != Status::Running {
            return Ok(self.status);
        }
        let ctl = self.world.scenario.control.clone();
        let dt = self.world.scenario.sim.dt;
        let positions = self.world.positions();
        let follower_flow = self
            .replanner
            .delayed_flow(self.time_s, self.world.scenario.sim.follower_delay);
        let evasions = if self.world.has_moving_obstacles() {
            self.world.evasion_velocities()
        } else {
            Vec::new()
        };
        // The walls' motion is the same for every follower's own flow this step: once, here.
        let wall_motions = self.replanner.wall_motions(&self.world);
        let mut commands = Vec::with_capacity(positions.len());
        let mut own_circulations = Vec::new();
        for (i, robot) in self.world.robots.iter().enumerate() {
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
                    FollowerLaw::SlotFlow => {
                        let (desired, used) =
                            self.slot_flow_desired(i, &positions, &follower_flow, &wall_motions);
                        if let Some(used) = used {
                            own_circulations.push((i, used));
                        }
                        desired
                    }
                };
                (desired, ctl.k_follower, ctl.max_speed)
            };
            let contacts = self.world.contacts_of(i);
            let mut desired = slide(desired, &contacts, GUARD_RANGE_M, GUARD_MIN_CLEARANCE_M);
            if let Some(evade) = evasions.get(i) {
                desired += *evade;
            }
            let evading = evasions.get(i).is_some_and(|v| *v != DVec2::ZERO);
            let cmd = if evading {
                steer_either_way(
                    robot.theta,
                    desired,
                    max_speed,
                    ctl.max_turn_rate,
                    &contacts,
                    (GUARD_RANGE_M, GUARD_MIN_CLEARANCE_M),
                )
            } else {
                let mut cmd = steer(robot.theta, desired, gain, max_speed, ctl.max_turn_rate);
                cmd.v_mps = safe_speed(
                    cmd.v_mps,
                    robot.heading(),
                    &contacts,
                    ctl.max_speed,
                    GUARD_RANGE_M,
                    GUARD_MIN_CLEARANCE_M,
                );
                cmd
            };
            commands.push(cmd);
        }
        let before = self.world.robots[0].position;
        for (robot, cmd) in self.world.robots.iter_mut().zip(&commands) {
            robot.step(cmd.v_mps, cmd.w_radps, dt);
        }
        self.commands = commands;
        for (i, used) in own_circulations {
            if let Some(slot) = self.own_circulations.get_mut(i) {
                *slot = used;
            }
        }
        self.world.advance_obstacles(dt);
        self.step_index += 1;
        self.time_s = self.step_index as f64 * dt;
        self.totals
            .add_leader_travel(before.distance(self.world.robots[0].position));
        for (trail, r) in self.trails.iter_mut().zip(&self.world.robots) {
            trail.push(r.position);
        }
        if let Err(e) = self.replan() {
            // Keep flying on the last good flow; the error is reported through `last_error`.
            log::warn!("re-plan failed at t={:.2}s: {e}", self.time_s);
        }
        if self.leader_arrived_s.is_some() {
            self.goals.trade_slots(&self.world, self.time_s);
        }
        let turn = if self.leader_arrived_s.is_some() {
            FrameTurn::TowardFollowers
        } else {
            FrameTurn::LeaderHeading
        };
        self.goals.update(
            &self.world,
            &self.trails[0],
            self.replanner.bodies(),
            self.time_s,
            turn,
        );
        self.update_metrics();
        self.update_status();
        Ok(self.status)
    }

    fn update_metrics(&mut self) {
        let positions = self.world.positions();
        let clearances: Vec<f64> = positions.iter().map(|&p| self.world.clearance(p)).collect();
        let sides: Vec<(f64, f64)> = self
            .world
            .scenario
            .formation
            .distances
            .iter()
            .map(|&(i, j, want)| (positions[i].distance(positions[j]), want))
            .collect();
        let two_radii = 2.0 * self.world.scenario.robot_radius;
        let robot_gaps: Vec<f64> = (0..positions.len())
            .flat_map(|i| (i + 1..positions.len()).map(move |j| (i, j)))
            .map(|(i, j)| positions[i].distance(positions[j]) - two_radii)
            .collect();
        let step_clearance = self.totals.observe(&StepSample {
            time_s: self.time_s,
            clearances_m: &clearances,
            robot_gaps_m: &robot_gaps,
            follower_gap_m: self.goals.gap_m(&positions),
            sides_m: &sides,
            en_route: self.leader_arrived_s.is_none(),
        });
        if self.record {
            let replanned = self
                .events
                .last()
                .is_some_and(|e| (e.time_s - self.time_s).abs() < 1e-9);
            self.log.push(StepRecord {
                time_s: self.time_s,
                poses: self
                    .world
                    .robots
                    .iter()
                    .map(|r| [r.position.x, r.position.y, r.theta])
                    .collect(),
                commands: self.commands.iter().map(|c| [c.v_mps, c.w_radps]).collect(),
                distances_m: sides.iter().map(|s| s.0).collect(),
                clearance_m: step_clearance,
                replanned,
            });
        }
    }

    fn update_status(&mut self) {
        let sc = &self.world.scenario;
        let leader = self.world.robots[0].position;
        if self.leader_arrived_s.is_none() && leader.distance(sc.target.0) <= sc.sim.goal_radius {
            self.leader_arrived_s = Some(self.time_s);
        }
        if let Some(arrived) = self.leader_arrived_s {
            if self.goals.all_home(&self.world.positions()) {
                self.status = Status::Reached;
            } else if self.time_s - arrived >= FOLLOWER_ARRIVAL_WAIT_S - 1e-9 {
                self.status = Status::FollowersLate;
            } else if self.time_s >= sc.sim.max_time - 1e-9 {
                self.status = Status::Timeout;
            }
            return;
        }
        if self.time_s >= sc.sim.max_time - 1e-9 {
            self.status = Status::Timeout;
            return;
        }
        // Waiting for a moving obstacle to clear the target is not a stall.
        if self.world.has_moving_obstacles() && self.world.target_covered_by_moving_obstacle() {
            self.stall.restart();
        } else if self.stall.observe(self.step_index, self.time_s, leader) {
            self.status = Status::Stalled;
        }
    }

    /// Run to the end and summarise.
    pub fn run(&mut self) -> Result<Summary> {
        while self.step()? == Status::Running {}
        Ok(self.summary())
    }
}

//! The [`Simulation`]: its parts, how one step runs them stage by stage, the edits of its
//! world and what it reports.

use super::followers::{FollowerGoals, FrameTurn, Goal};
use super::metrics::{MetricsAccumulator, StallDetector, StepRecord, Summary, Timing};
use super::options::{Clock, Options, PlannerKind};
use super::plan::circulation_override::{CirculationReadout, obstacles_of_body, side_of};
use super::plan::predicted_path::leader_path;
use super::plan::{ReplanEvent, ReplanReason, Replanner};
use super::scenario::{self, Scenario};
use super::status::Status;
use super::step::context::{StepContext, contour_motions, true_motions};
use super::step::stage::{Stage, StageClock, StageTimes};
use super::step::{goals, guard, integrate, intents, measure, replan, safety, status};
use super::world::World;
use crate::error::{Error, Result};
use crate::panel::{self, Body, CirculationName, CirculationPolicy, Flow};
use crate::robot::safety::Plan;
use crate::robot::{Command, FormationPotential, HeadingRate, Unicycle};
use crate::sensor::{Scan, Sensing, TrackedMotion};
use glam::DVec2;

/// A running simulation of a scenario: the true [`World`], the robots' [`Sensing`], the
/// re-planner that keeps the leader's flow, the followers' goals and the run's metrics,
/// advanced one fixed step at a time by [`Simulation::step`].
///
/// ```
/// use panelnav::{Options, Scenario, Simulation, Status};
/// let mut sim = Simulation::new(Scenario::load("paper-fig4")?, Options::default())?;
/// while sim.step()? == Status::Running && sim.time_s() < 5.0 {}
/// assert!(sim.robots()[0].position.y > sim.scenario().robots[0].position.y);
/// # Ok::<(), panelnav::Error>(())
/// ```
pub struct Simulation {
    world: World,
    options: Options,
    formation: FormationPotential,
    sensing: Sensing,
    plan: Replanner,
    goals: FollowerGoals,
    /// Per follower: the circulations its own flow used last (it keeps their sides).
    kept_circulations: Vec<Vec<f64>>,
    /// Per robot: its desired heading's rate, for the steering law's feed-forward.
    heading_rates: Vec<HeadingRate>,
    totals: MetricsAccumulator,
    stall: StallDetector,
    /// Latest commands, one per robot.
    commands: Vec<Command>,
    /// Each robot's plan from the safety filter's last step (`None` before the first).
    safety_plans: Vec<Option<Plan>>,
    step_index: u64,
    time_s: f64,
    status: Status,
    /// When the leader first came within the goal radius (s); noted by the status stage at
    /// the end of a step, read by the next step's stages.
    leader_arrived_s: Option<f64>,
    /// Refactorising re-plans so far.
    events: Vec<ReplanEvent>,
    /// Per-step log (filled when recording).
    log: Vec<StepRecord>,
    /// Each robot's trail, one point per step.
    trails: Vec<Vec<DVec2>>,
    stage_times: StageTimes,
}

impl Simulation {
    /// A simulation of `scenario` (validated again here) run as `options` say (a
    /// [`PlannerKind`] alone will do). Senses and plans once before the first step.
    pub fn new(scenario: Scenario, options: impl Into<Options>) -> Result<Self> {
        let options = options.into();
        scenario.validate()?;
        let sc = &scenario;
        let n = sc.robots.len();
        let formation = FormationPotential::new(&sc.formation.distances, &sc.formation.gains);
        let sensing = Sensing::new(
            &sc.sensor,
            sc.sim.seed,
            sc.inflation(),
            sc.flow.panel_length,
            sc.robot_radius,
        );
        let stall = StallDetector::new(sc.sim.dt);
        let world = World::new(scenario);
        let mut sim = Simulation {
            options,
            formation,
            sensing,
            plan: Replanner::new(options.clock),
            goals: FollowerGoals::new(&world),
            kept_circulations: vec![Vec::new(); n],
            heading_rates: vec![HeadingRate::default(); n],
            totals: MetricsAccumulator::new(n),
            stall,
            commands: vec![Command::default(); n],
            safety_plans: vec![None; n],
            step_index: 0,
            time_s: 0.0,
            status: Status::Running,
            leader_arrived_s: None,
            events: Vec::new(),
            log: Vec::new(),
            trails: world.robots.iter().map(|r| vec![r.position]).collect(),
            stage_times: StageTimes::default(),
            world,
        };
        let positions = sim.world.positions();
        sim.goals.update(
            &sim.world,
            &positions,
            &sim.trails[0],
            sim.plan.bodies(),
            sim.time_s,
            FrameTurn::Hold,
        );
        sim.replan()?;
        Ok(sim)
    }

    /// The flow the leader plans with at its start pose when every obstacle of `scenario` is
    /// known (`sensor.known_map`), as `panelnav field` evaluates it: velocity and stream
    /// function anywhere.
    ///
    /// ```
    /// use panelnav::glam::DVec2;
    /// let flow = panelnav::Simulation::planning_flow(&panelnav::Scenario::load("paper-fig4")?)?;
    /// let (velocity, psi) = flow.eval(DVec2::new(0.3, 0.3));
    /// assert!(velocity.length() > 0.0 && psi.is_finite());
    /// # Ok::<(), panelnav::Error>(())
    /// ```
    pub fn planning_flow(scenario: &Scenario) -> Result<Flow> {
        let mut sc = scenario.clone();
        sc.sensor.known_map = true;
        let sim = Simulation::new(sc, PlannerKind::Flow)?;
        Ok(sim.flow().clone())
    }

    /// Advance one fixed step through its stages (see [`Stage`]) and return the status after
    /// it. A finished run stays as it is.
    pub fn step(&mut self) -> Result<Status> {
        if self.status != Status::Running {
            return Ok(self.status);
        }
        let times = &mut self.stage_times;
        let mut clock = StageClock::start(self.options.clock);
        let arrived = self.leader_arrived_s.is_some();
        let ctx = StepContext::gather(&self.world, &self.sensing, &self.plan, self.time_s, arrived);
        clock.lap(Stage::Context, times);
        let planners = intents::Planners {
            kind: self.options.planner,
            plan: &self.plan,
            goals: &self.goals,
            formation: &self.formation,
        };
        let intents = intents::run(&ctx, &self.world, &planners, &mut self.kept_circulations);
        clock.lap(Stage::Intents, times);
        let commands = guard::run(
            &ctx,
            &self.world.robots,
            &intents,
            &self.world.scenario.control,
            &mut self.heading_rates,
            self.world.scenario.sim.dt,
        );
        clock.lap(Stage::Guard, times);
        let commands = if self.options.without_safety_filter {
            commands
        } else {
            safety::run(&self.world, &commands, &mut self.safety_plans)
        };
        clock.lap(Stage::Safety, times);
        let dt = self.world.scenario.sim.dt;
        let travel = integrate::run(&mut self.world, &commands, dt);
        self.commands = commands;
        self.step_index += 1;
        self.time_s = self.step_index as f64 * dt;
        self.totals.add_leader_travel(travel);
        for (trail, r) in self.trails.iter_mut().zip(&self.world.robots) {
            trail.push(r.position);
        }
        clock.lap(Stage::Integrate, times);
        if let Err(e) = replan::run(
            &self.world,
            &mut self.sensing,
            &mut self.plan,
            &mut self.events,
            self.step_index,
            self.time_s,
        ) {
            // Keep flying on the last good flow; the error is reported through `last_error`.
            log::warn!("re-plan failed at t={:.2}s: {e}", self.time_s);
        }
        clock.lap(Stage::Replan, times);
        let positions = self.world.positions();
        goals::run(
            &mut self.goals,
            &self.world,
            &positions,
            &self.trails[0],
            self.plan.bodies(),
            self.time_s,
            arrived,
        );
        clock.lap(Stage::Goals, times);
        let measured = measure::run(
            &mut self.totals,
            &self.world,
            &self.commands,
            &self.goals,
            &positions,
            self.time_s,
            arrived,
        );
        if self.options.record {
            let replanned = self
                .events
                .last()
                .is_some_and(|e| (e.time_s - self.time_s).abs() < 1e-9);
            self.log.push(measure::record(
                &self.world,
                &self.commands,
                measured,
                self.time_s,
                replanned,
            ));
        }
        clock.lap(Stage::Measure, times);
        self.status = status::run(
            &self.world,
            &self.goals,
            &mut self.stall,
            &positions,
            &mut self.leader_arrived_s,
            self.step_index,
            self.time_s,
        );
        clock.lap(Stage::Status, times);
        clock.finish(times);
        Ok(self.status)
    }

    /// Run to the end and summarise.
    ///
    /// ```
    /// use panelnav::{PlannerKind, Scenario, Simulation, Status};
    /// let summary = Simulation::new(Scenario::load("paper-fig4")?, PlannerKind::Flow)?.run()?;
    /// assert_eq!(summary.status, Status::Reached);
    /// assert_eq!(summary.collisions, 0);
    /// # Ok::<(), panelnav::Error>(())
    /// ```
    pub fn run(&mut self) -> Result<Summary> {
        while self.step()? == Status::Running {}
        Ok(self.summary())
    }

    /// Sense and re-plan now (the first plan, or after an edit), logging a refactorising
    /// re-plan.
    fn replan(&mut self) -> Result<()> {
        replan::run(
            &self.world,
            &mut self.sensing,
            &mut self.plan,
            &mut self.events,
            self.step_index,
            self.time_s,
        )
    }

    /// Solve the flow again for the current bodies (an obstacle's circulation changed).
    fn resolve(&mut self) -> Result<()> {
        let truth = true_motions(&self.world, &self.sensing);
        self.plan.resolve(
            &self.world.scenario,
            self.world.robots[0].position,
            contour_motions(&self.sensing, &truth),
            self.time_s,
        )
    }

    // ----- Edits of the true world -----

    /// Apply an edit of the true world (the scenario's obstacles and target, the robots'
    /// states; nothing else of the scenario may change) and re-plan at once. The result must
    /// satisfy the scenario rules (else an [`Error::Scenario`] names the value) and keep every
    /// robot's current body clear of every obstacle (else an [`Error::Edit`] says why);
    /// otherwise the world is restored and the reason returned.
    pub fn edit_world(
        &mut self,
        edit: impl FnOnce(&mut Scenario, &mut [Unicycle]) -> Result<()>,
    ) -> Result<()> {
        self.edit_named("world edit", edit)
    }

    /// [`Simulation::edit_world`], refusals naming the edit `name`.
    fn edit_named(
        &mut self,
        name: &str,
        edit: impl FnOnce(&mut Scenario, &mut [Unicycle]) -> Result<()>,
    ) -> Result<()> {
        let saved = self.world.clone();
        let result = edit(&mut self.world.scenario, &mut self.world.robots)
            .and_then(|()| {
                if only_the_scene_differs(&saved.scenario, &self.world.scenario) {
                    Ok(())
                } else {
                    Err(Error::edit(
                        name,
                        "an edit of a running world may change its obstacles, its target and \
                         its robots' states only",
                    ))
                }
            })
            .and_then(|()| {
                self.world.sync_motions();
                self.world.check()
            })
            .and_then(|()| {
                self.sensing.world_edited();
                self.replan()
            });
        if let Err(e) = result {
            self.world = saved;
            self.sensing.world_edited();
            if let Err(again) = self.replan() {
                // The restored world planned before; if it no longer does, the flow stays the
                // last good one and `last_error` says why.
                log::warn!("re-plan of the restored world failed: {again}");
            }
            return Err(match e {
                Error::Edit { message, .. } => Error::edit(name, message),
                other => other,
            });
        }
        Ok(())
    }

    /// Obstacle `k` is about to be dragged (a pointer went down on it): the re-planner prepares
    /// the move, so each drag step re-plans at the cost of that obstacle alone. Returns whether
    /// a drag was prepared (not for small systems, nor without a known map).
    pub fn prepare_obstacle_drag(&mut self, k: usize) -> bool {
        self.plan.prepare_obstacle_motion(k)
    }

    /// The drag of [`Simulation::prepare_obstacle_drag`] ended.
    pub fn end_obstacle_drag(&mut self) {
        self.plan.end_obstacle_motion();
    }

    /// Replace obstacle `k` (see [`Simulation::edit_world`]).
    pub fn set_obstacle(&mut self, k: usize, obstacle: scenario::ObstacleSpec) -> Result<()> {
        self.edit_named(&format!("change obstacle {k}"), |sc, _| {
            let slot = sc
                .obstacles
                .get_mut(k)
                .ok_or_else(|| Error::edit("", format!("no obstacle {k}")))?;
            *slot = obstacle;
            Ok(())
        })
    }

    /// Add an obstacle (see [`Simulation::edit_world`]).
    pub fn add_obstacle(&mut self, obstacle: scenario::ObstacleSpec) -> Result<()> {
        self.edit_named("add an obstacle", |sc, _| {
            sc.obstacles.push(obstacle);
            Ok(())
        })
    }

    /// Remove obstacle `k` (see [`Simulation::edit_world`]).
    pub fn remove_obstacle(&mut self, k: usize) -> Result<()> {
        self.edit_named(&format!("remove obstacle {k}"), |sc, _| {
            if k >= sc.obstacles.len() {
                return Err(Error::edit("", format!("no obstacle {k}")));
            }
            sc.obstacles.remove(k);
            Ok(())
        })
    }

    /// Move the target (see [`Simulation::edit_world`]).
    pub fn set_target(&mut self, target: DVec2) -> Result<()> {
        self.edit_named("move the target", |sc, _| {
            sc.target = scenario::P2(target);
            Ok(())
        })
    }

    /// Move robot `k` to `position` (see [`Simulation::edit_world`]).
    pub fn set_robot_position(&mut self, k: usize, position: DVec2) -> Result<()> {
        self.edit_named(&format!("move robot {k}"), |_, robots| {
            let r = robots
                .get_mut(k)
                .ok_or_else(|| Error::edit("", format!("no robot {k}")))?;
            r.position = position;
            Ok(())
        })
    }

    /// Give obstacle `k` its own circulation `g` (m^2/s; `None`: the policy's again) and
    /// re-solve the flow at once. The perception keeps what it has seen: the geometry did not
    /// change. A refused value changes nothing.
    pub fn set_obstacle_circulation(&mut self, k: usize, g: Option<f64>) -> Result<()> {
        if k >= self.world.scenario.obstacles.len() {
            return Err(Error::edit(
                format!("set the circulation of obstacle {k}"),
                format!("no obstacle {k}"),
            ));
        }
        if let Some(g) = g {
            scenario::check_obstacle_circulation(k, g)?;
        }
        let saved = self.world.scenario.obstacles[k].circulation;
        self.world.scenario.obstacles[k].circulation = g;
        if let Err(e) = self.resolve() {
            self.world.scenario.obstacles[k].circulation = saved;
            if let Err(again) = self.resolve() {
                log::warn!("re-solve with the previous circulation failed: {again}");
            }
            return Err(e);
        }
        Ok(())
    }

    // ----- What it reports -----

    /// The circulation read-out of obstacle `k` (`None`: no such obstacle).
    pub fn circulation_readout(&self, k: usize) -> Option<CirculationReadout> {
        let obstacles = &self.world.scenario.obstacles;
        let own = obstacles.get(k)?.circulation;
        let sources = self.plan.body_sources();
        let bodies: Vec<usize> = self
            .plan
            .bodies()
            .iter()
            .enumerate()
            .filter(|(_, b)| obstacles_of_body(b, sources, obstacles).contains(&k))
            .map(|(i, _)| i)
            .collect();
        let truth = true_motions(&self.world, &self.sensing);
        let auto_all = self.plan.leader_circulations(
            &self.world.scenario,
            self.world.robots[0].position,
            contour_motions(&self.sensing, &truth),
            CirculationPolicy::Named(CirculationName::Auto),
        );
        let used_all = &self.plan.flow().circulations;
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

    /// Summary of the run so far.
    pub fn summary(&self) -> Summary {
        Summary {
            scenario: self.world.scenario.name.clone(),
            planner: self.options.planner,
            seed: self.world.scenario.sim.seed,
            status: self.status,
            leader_reached: self.leader_arrived_s.is_some(),
            robots_reached: self.robots_at_goal(),
            max_follower_gap_m: self.totals.max_follower_gap_m(),
            time_s: self.time_s,
            steps: self.step_index,
            collisions: self.totals.collisions(),
            robot_collisions: self.totals.robot_collisions(),
            collisions_at_fault: self.totals.collisions_at_fault(),
            passive_collisions: self.totals.passive_collisions(),
            min_robot_separation_m: self.totals.min_robot_separation_m().unwrap_or(-1.0),
            min_clearance_m: self.totals.min_clearance_m().unwrap_or(-1.0),
            formation_rms_error_m: self.totals.formation_rms_error_m(),
            formation_rms_in_slots_m: self.totals.formation_rms_in_slots_m(),
            replans: self.events.len() as u32,
            replans_new_obstacle: self
                .events
                .iter()
                .filter(|e| {
                    matches!(e.reason, ReplanReason::NewObstacle | ReplanReason::Initial)
                        && e.panels > 0
                })
                .count() as u32,
            rhs_solves: self.plan.rhs_solves(),
            path_length_m: self.totals.path_length_m(),
            max_panels: self.plan.max_panels(),
        }
    }

    /// Re-plan timing so far, with `wall_ms` the caller's wall time of the whole run.
    pub fn timing(&self, wall_ms: f64) -> Timing {
        let n = self.events.len().max(1) as f64;
        Timing {
            mean_replan_ms: self.events.iter().map(|e| e.solve_ms).sum::<f64>() / n,
            max_replan_ms: self.events.iter().map(|e| e.solve_ms).fold(0.0, f64::max),
            wall_ms,
        }
    }

    /// Robots at their goal now: the leader within the goal radius, followers within
    /// [`ARRIVAL_TOLERANCE_M`](super::followers::ARRIVAL_TOLERANCE_M) of their goal points.
    fn robots_at_goal(&self) -> u32 {
        let sc = &self.world.scenario;
        let leader_home =
            self.world.robots[0].position.distance(sc.target.0) <= sc.sim.goal_radius + 1e-9;
        u32::from(leader_home) + self.goals.followers_home(&self.world.positions()) as u32
    }

    /// The leader's predicted path: the streamline of its flow through its position, to the
    /// sink or [`PREDICTED_MAX_LENGTH_M`](super::plan::predicted_path::PREDICTED_MAX_LENGTH_M);
    /// empty when the leader is inside a planning contour.
    pub fn predicted_path(&self) -> Vec<DVec2> {
        match self.world.robots.first() {
            Some(leader) => leader_path(self.plan.flow(), leader.position, &self.world.scenario),
            None => Vec::new(),
        }
    }

    /// Wall time spent in each stage of the steps so far (all zero without a clock in the
    /// options).
    pub fn stage_times(&self) -> &StageTimes {
        &self.stage_times
    }

    /// The scenario being simulated (with any edits).
    pub fn scenario(&self) -> &Scenario {
        &self.world.scenario
    }

    /// The true world: the scenario as edited and the robots.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// How this simulation runs.
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// Keep a per-step log from now on (or stop keeping it).
    pub fn set_record(&mut self, record: bool) {
        self.options.record = record;
    }

    /// The wall clock given in the options.
    pub fn clock(&self) -> Option<Clock> {
        self.options.clock
    }

    /// The leader's planner.
    pub fn planner_kind(&self) -> PlannerKind {
        self.options.planner
    }

    /// Robot states; the leader first.
    pub fn robots(&self) -> &[Unicycle] {
        &self.world.robots
    }

    /// Latest commands, one per robot.
    pub fn commands(&self) -> &[Command] {
        &self.commands
    }

    /// Each robot's trail so far, one point per step (the start first).
    pub fn trails(&self) -> &[Vec<DVec2>] {
        &self.trails
    }

    /// Refactorising re-plans so far.
    pub fn events(&self) -> &[ReplanEvent] {
        &self.events
    }

    /// The per-step log (empty unless recording, see [`Options::record`]).
    pub fn log(&self) -> &[StepRecord] {
        &self.log
    }

    /// The flow the leader follows.
    pub fn flow(&self) -> &Flow {
        self.plan.flow()
    }

    /// The bodies (inflated contours) the current flow was solved for.
    pub fn bodies(&self) -> &[Body] {
        self.plan.bodies()
    }

    /// Latest laser scan.
    pub fn last_scan(&self) -> Option<&Scan> {
        self.sensing.last_scan()
    }

    /// The sensed contours before inflation (convex hulls of the remembered clusters).
    pub fn sensed_hulls(&self) -> &[Vec<DVec2>] {
        self.sensing.perception().sensed_hulls()
    }

    /// The tracker's latest motion of each sensed contour (a velocity and a spin about a
    /// centre), in [`Simulation::sensed_hulls`]'s order (empty unless the sensing tracks a
    /// sensed world's motion).
    pub fn contour_motions(&self) -> &[TrackedMotion] {
        self.sensing.contour_motions()
    }

    /// Points perception remembers.
    pub fn perceived_points(&self) -> &[DVec2] {
        self.sensing.perception().points()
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
        self.plan.last_error()
    }

    /// The planner counters.
    pub fn planner(&self) -> &panel::Planner {
        self.plan.planner()
    }

    /// What the planner did at the last re-plan (path, products, fallback).
    pub fn last_replan(&self) -> panel::PlanStats {
        self.plan.last_replan()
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
}

/// Whether `after` differs from `before` in its obstacles and target at most: what an edit of
/// a running world may change of its scenario (the sensing, the plan and the followers keep
/// the scenario's other settings from the start).
fn only_the_scene_differs(before: &Scenario, after: &Scenario) -> bool {
    let mut same = after.clone();
    same.obstacles.clone_from(&before.obstacles);
    same.target = before.target;
    same == *before
}

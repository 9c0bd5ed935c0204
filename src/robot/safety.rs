//! The backup-horizon safety filter: the command nearest a robot's desired one whose rollout
//! (that command for one step, then a backup manoeuvre over a short horizon, then the
//! backup's last, straight motion for ever) stays clear of every hazard it is told of.
//!
//! A [`Plan`] is one command per step over the horizon; its last command drives straight (or
//! not at all) and is held for ever after. A plan is *safe* ([`plan_score`] `>= 0`) when
//! - at every step of the horizon the robot body keeps [`SafetyConfig::margin_m`] (plus the
//!   velocity-error allowance `velocity_error_mps * t`) from every still obstacle, every
//!   moving obstacle where its predicted motion puts it, every other robot where its committed
//!   plan puts it, and the arena walls;
//! - after the horizon, its straight motion keeps the margin from every obstacle and robot for
//!   ever: in each hazard's frame the robot's relative motion is a ray, and the ray misses the
//!   hazard's convex hull grown by the robot radius and the margin. The straight motion stops
//!   where it reaches the arena wall (a segment, then the standing robot's ray); against a
//!   spinning hazard it is sampled for [`SPIN_TAIL_S`] against the turning body, then must
//!   miss the disc the body sweeps.
//!
//! [`filter`] tries, nearest the desired command first, a small set of first commands, each
//! followed by the robot's own previous plan shifted by a step (for the first command that
//! plan had next) and by the backups of [`backups`] (stop; drive forward or backward at full
//! speed, turning for half the horizon or not, then stop or go on straight); it returns the
//! first safe one.
//!
//! **The guarantee** (`docs/safety.md` states it with its proof): suppose every moving obstacle
//! translates at a constant velocity known to the filter, reflecting off the arena walls as
//! the world reflects it (a spinning one also turns at a constant rate known to it), the
//! still obstacles stand, and every robot runs this
//! filter in index order each step against the others' committed plans (the new plan of the
//! robots already filtered this step, the previous plan shifted of the others). Then if every
//! robot found a safe plan at one step, each finds one the next step (its previous plan
//! shifted, which remains safe: its horizon part was checked, its straight tail lies on the
//! ray that was checked), so no robot ever touches an obstacle or another robot, sampled at
//! every step (the margin covers the motion between samples), provided every robot had a
//! safe plan at the start (the assumption "not cornered"). With a velocity error up to
//! `velocity_error_mps`, the allowance keeps the horizon clear; the tail's guarantee needs the
//! estimate refreshed every step. When no plan is safe (an assumption broken), the filter
//! returns a plan whose horizon is clear if there is one (only its tail comes near later),
//! and among those, or else, the one with the largest (least negative) score.

use super::{Command, Unicycle};
use glam::DVec2;

/// How the filter checks plans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetyConfig {
    /// Simulation step (s): a plan holds each command for one step.
    pub dt_s: f64,
    /// Steps in a plan (the horizon is `steps * dt_s`).
    pub steps: usize,
    /// The robots' top speed (m/s) and turn rate (rad/s).
    pub max_speed_mps: f64,
    /// Largest turn rate (rad/s).
    pub max_turn_radps: f64,
    /// Robot body radius (m).
    pub radius_m: f64,
    /// Clearance every plan keeps (m); at least the relative motion over half a step.
    pub margin_m: f64,
    /// Bound on the error of a moving obstacle's velocity estimate (m/s): the margin grows by
    /// it times the time ahead.
    pub velocity_error_mps: f64,
}

impl SafetyConfig {
    /// The filter's settings for robots of `radius_m` with speed and turn limits
    /// `max_speed_mps`, `max_turn_radps`, stepped at `dt_s`, among movers no faster than
    /// `max_mover_speed_mps`: a horizon of [`HORIZON_S`], a margin of the relative motion
    /// over half a step plus 1 mm.
    pub fn new(
        dt_s: f64,
        max_speed_mps: f64,
        max_turn_radps: f64,
        radius_m: f64,
        max_mover_speed_mps: f64,
    ) -> Self {
        SafetyConfig {
            dt_s,
            steps: ((HORIZON_S / dt_s).ceil() as usize).clamp(2, MAX_STEPS),
            max_speed_mps,
            max_turn_radps,
            radius_m,
            margin_m: 0.5 * (max_speed_mps + max_mover_speed_mps.max(max_speed_mps)) * dt_s + 0.001,
            velocity_error_mps: 0.0,
        }
    }

    /// The horizon (s).
    pub fn horizon_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }
}

/// The backup horizon (s): long enough for a robot at full speed to turn a quarter round
/// and get a body length away.
pub const HORIZON_S: f64 = 3.0;
/// Most steps in a plan (bounds the work a scenario's `dt` can ask for).
pub const MAX_STEPS: usize = 200;

mod hazard;

use hazard::point_ray_distance;
pub use hazard::{Body, Hazard, Spin, Walls};

/// Where a robot will be: its position at every step of the horizon (the start first) and the
/// straight velocity it keeps after.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Position at steps `0..=steps` (m).
    pub positions: Vec<DVec2>,
    /// Velocity after the horizon (m/s).
    pub tail_velocity_mps: DVec2,
}

/// A plan: one command per step, the last one held for ever (it drives straight or not at
/// all).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// One command per step of the horizon.
    pub commands: Vec<Command>,
}

impl Plan {
    /// Standing still over `steps` steps.
    pub fn stop(steps: usize) -> Self {
        Plan {
            commands: vec![Command::default(); steps],
        }
    }

    /// The plan one step later: the first command done, the last one held a step longer.
    pub fn shifted(&self) -> Self {
        let mut commands: Vec<Command> = self.commands.iter().skip(1).copied().collect();
        if let Some(&last) = self.commands.last() {
            commands.push(last);
        }
        Plan { commands }
    }

    /// Where a robot starting at `start` goes under the plan, stepped at `dt_s`.
    pub fn rollout(&self, start: Unicycle, dt_s: f64) -> Trajectory {
        let mut robot = start;
        let mut positions = Vec::with_capacity(self.commands.len() + 1);
        positions.push(robot.position);
        for c in &self.commands {
            robot.step(c.v_mps, c.w_radps, dt_s);
            positions.push(robot.position);
        }
        let tail_velocity_mps = match self.commands.last() {
            Some(c) if c.w_radps == 0.0 => c.v_mps * robot.heading(),
            _ => DVec2::ZERO,
        };
        Trajectory {
            positions,
            tail_velocity_mps,
        }
    }
}

/// What a robot's filter is told of its surroundings.
#[derive(Clone, Copy, Debug)]
pub struct Surroundings<'a> {
    /// Obstacles, still and moving.
    pub hazards: &'a [Hazard],
    /// The other robots' committed trajectories.
    pub robots: &'a [Trajectory],
    /// The arena `(min, max)` corners, kept clear over the horizon (`None`: no walls).
    pub arena: Option<(DVec2, DVec2)>,
}

/// What [`filter`] decided.
#[derive(Clone, Debug, PartialEq)]
pub struct Filtered {
    /// The command to apply now.
    pub command: Command,
    /// The plan it starts (keep it: shifted, it is next step's fallback).
    pub plan: Plan,
    /// The plan's score: `>= 0` when it is safe.
    pub score: f64,
    /// The command differs from the desired one.
    pub changed: bool,
}

/// The backup manoeuvres after a first step: stop; forward or backward at full speed, turning
/// at none, half or the full rate either way for half the horizon, then stopping or going on
/// straight. `steps - 1` commands each.
pub fn backups(config: &SafetyConfig) -> Vec<Vec<Command>> {
    let n = config.steps.saturating_sub(1);
    let turn = n / 2;
    let stop = Command::default();
    let mut out = vec![vec![stop; n]];
    let v = config.max_speed_mps;
    let w = config.max_turn_radps;
    for speed in [v, -v] {
        for rate in [0.0, 0.5 * w, -0.5 * w, w, -w] {
            for go_on in [true, false] {
                let moving = Command {
                    v_mps: speed,
                    w_radps: rate,
                };
                let straight = Command {
                    v_mps: speed,
                    w_radps: 0.0,
                };
                let mut plan = vec![moving; turn];
                plan.resize(n, if go_on { straight } else { stop });
                out.push(plan);
            }
        }
    }
    out
}

/// The first commands [`filter`] tries besides the desired one, nearest first.
fn candidates(desired: Command, config: &SafetyConfig) -> Vec<Command> {
    let (v, w) = (config.max_speed_mps, config.max_turn_radps);
    let speeds = [
        desired.v_mps,
        0.5 * desired.v_mps,
        0.0,
        v,
        0.5 * v,
        -0.5 * v,
        -v,
    ];
    let speeds = speeds.map(|s| s.clamp(-v, v));
    let rates = [desired.w_radps.clamp(-w, w), 0.0, 0.5 * w, -0.5 * w, w, -w];
    let mut out: Vec<Command> = speeds
        .iter()
        .flat_map(|&v_mps| rates.iter().map(move |&w_radps| Command { v_mps, w_radps }))
        .collect();
    let cost = |c: &Command| {
        ((c.v_mps - desired.v_mps) / v.max(1e-9)).powi(2)
            + ((c.w_radps - desired.w_radps) / w.max(1e-9)).powi(2)
    };
    out.sort_by(|a, b| cost(a).total_cmp(&cost(b)));
    out.dedup();
    out
}

/// The score of a trajectory `me` of a robot in `around`: the least, over the horizon's steps
/// `1..=steps` and every hazard, of clearance less the required clearance, and over the tail
/// of the least distance its ray keeps less the same (m; `>= 0`: safe). `now` holds the
/// clearances at step 0: a hazard already nearer than the margin is only required not to come
/// nearer.
pub fn plan_score(me: &Trajectory, around: &Surroundings, config: &SafetyConfig) -> f64 {
    let s = plan_scores(me, around, config);
    s.horizon_m.min(s.tail_m)
}

/// A plan's score in two parts: over the horizon's steps, and over the straight tail after.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Scores {
    horizon_m: f64,
    tail_m: f64,
}

impl Scores {
    /// Whether the whole plan is safe.
    fn safe(&self) -> bool {
        self.horizon_m >= 0.0 && self.tail_m >= 0.0
    }

    /// The order of plans when none is safe: first a clear horizon (a contact within the
    /// horizon is worse than a tail that may come near later, since the plan is made again
    /// every step), then the least negative score.
    fn fallback_key(&self) -> (f64, f64) {
        (self.horizon_m.min(0.0), self.horizon_m.min(self.tail_m))
    }
}

/// [`plan_score`]'s two parts.
fn plan_scores(me: &Trajectory, around: &Surroundings, config: &SafetyConfig) -> Scores {
    let r = config.radius_m;
    let dt = config.dt_s;
    let n = me.positions.len() - 1;
    let t_end = n as f64 * dt;
    let mut horizon = f64::INFINITY;
    let mut tail = f64::INFINITY;
    let p0 = me.positions[0];
    let reach_me = config.max_speed_mps * t_end;
    // The straight tail ends at the arena wall: the robot drives on until it would come
    // within the margin of a wall, then stands there for ever (a robot cannot leave the
    // arena, so a tail through the wall would hide that it is cornered).
    let tail_end = me.positions[n];
    let wall_stop_s = around
        .arena
        .and_then(|a| wall_stop_s(tail_end, me.tail_velocity_mps, a, r + config.margin_m));
    let mut spinning: Vec<(&Hazard, f64)> = Vec::new();
    for h in around.hazards {
        let now = h.distance_at(p0, 0.0) - r;
        let reach = reach_me + h.top_speed_mps() * t_end;
        let need0 = config.margin_m.min(now - 1e-6);
        if now - reach - config.velocity_error_mps * t_end > config.margin_m {
            // Out of reach over the horizon: the tail alone can come near.
        } else {
            for (k, &p) in me.positions.iter().enumerate().skip(1) {
                let t = k as f64 * dt;
                let need = need0 + config.velocity_error_mps * t;
                let gap = h.distance_at(p, t) - r;
                horizon = horizon.min(gap - need);
                if horizon < -1.0 {
                    return Scores {
                        horizon_m: horizon,
                        tail_m: tail,
                    };
                }
            }
        }
        if h.spin.is_some() {
            // A spinning body's tail is checked last, and only for a plan otherwise safe.
            spinning.push((h, need0));
        } else if me.tail_velocity_mps != DVec2::ZERO || h.velocity_mps != DVec2::ZERO {
            let gap = straight_tail_gap(
                &h.body,
                h,
                tail_end,
                t_end,
                me.tail_velocity_mps,
                wall_stop_s,
            );
            tail = tail.min(gap - r - need0);
        }
    }
    for other in around.robots {
        let now = p0.distance(other.positions[0]) - 2.0 * r;
        let need0 = config.margin_m.min(now - 1e-6);
        let m = other.positions.len().min(me.positions.len());
        let apart = now - 2.0 * config.max_speed_mps * t_end > config.margin_m;
        for k in (1..m).filter(|_| !apart) {
            let gap = me.positions[k].distance(other.positions[k]) - 2.0 * r;
            horizon = horizon.min(gap - need0);
        }
        let rel = me.tail_velocity_mps - other.tail_velocity_mps;
        let (a, b) = (me.positions[m - 1], other.positions[m - 1]);
        let gap = point_ray_distance(b, a, rel) - 2.0 * r;
        tail = tail.min(gap - need0);
    }
    if let Some((lo, hi)) = around.arena {
        let wall = |p: DVec2| (p.x - lo.x).min(hi.x - p.x).min(p.y - lo.y).min(hi.y - p.y) - r;
        let need0 = config.margin_m.min(wall(p0) - 1e-6);
        for &p in &me.positions[1..] {
            horizon = horizon.min(wall(p) - need0);
        }
    }
    if horizon >= 0.0 && tail >= 0.0 {
        for (h, need0) in spinning {
            let gap = spinning_tail_gap(h, me, t_end, wall_stop_s, config);
            tail = tail.min(gap - r - need0);
        }
    }
    Scores {
        horizon_m: horizon,
        tail_m: tail,
    }
}

/// How long after the horizon the tail is checked against a spinning body where it turns
/// (s): after that it must be clear of the disc the body sweeps. A robot standing inside
/// that disc is hit by the body's tip sooner or later, so its tail must leave the disc; at
/// the robots' 0.05 m/s this is time to cross a disc 0.6 m across.
pub const SPIN_TAIL_S: f64 = 12.0;

/// The least distance (m, the robot radius not taken off) from `body` moving as `h` predicts
/// (its translation, reflected off the walls; no spin) to a robot that drives straight from
/// `start` at `t_s` at `velocity_mps`, and stops where `stop_s` later it reaches a wall.
fn straight_tail_gap(
    body: &Body,
    h: &Hazard,
    start: DVec2,
    t_s: f64,
    velocity_mps: DVec2,
    stop_s: Option<f64>,
) -> f64 {
    let (moved, hazard_mps) = h.travel(t_s);
    let rel = velocity_mps - hazard_mps;
    match stop_s {
        None => body.ray_distance(start, rel, moved),
        Some(stop_s) => {
            // Driving to the wall, then standing where it stopped.
            let (moved_then, hazard_then_mps) = h.travel(t_s + stop_s);
            let stopped = start + velocity_mps * stop_s;
            body.sweep_distance(start, rel, stop_s, moved)
                .min(body.ray_distance(stopped, -hazard_then_mps, moved_then))
        }
    }
}

/// The least distance (m, the robot radius not taken off) from a spinning hazard `h` to the
/// straight tail of `me` after the horizon `t_end`: sampled every two steps over
/// [`SPIN_TAIL_S`] against the body where it turns (less what either moves between samples),
/// then against the disc it sweeps, for ever.
fn spinning_tail_gap(
    h: &Hazard,
    me: &Trajectory,
    t_end: f64,
    wall_stop_s: Option<f64>,
    config: &SafetyConfig,
) -> f64 {
    let Some(spin) = &h.spin else {
        return f64::INFINITY;
    };
    let start = me.positions[me.positions.len() - 1];
    let velocity = me.tail_velocity_mps;
    let at = |t: f64| start + velocity * wall_stop_s.map_or(t, |s| t.min(s));
    let step = 2.0 * config.dt_s;
    let count = (SPIN_TAIL_S / step).ceil() as usize;
    let slack = 0.5 * (config.max_speed_mps + h.top_speed_mps()) * (step - config.dt_s);
    let mut least = f64::INFINITY;
    for k in 1..=count {
        let t = k as f64 * step;
        least = least.min(h.distance_at(at(t), t_end + t) - slack);
    }
    let t_out = count as f64 * step;
    let stop_left = wall_stop_s.map(|s| (s - t_out).max(0.0));
    least.min(straight_tail_gap(
        &spin.swept,
        h,
        at(t_out),
        t_end + t_out,
        velocity,
        stop_left,
    ))
}

/// How long a robot at `p` driving straight at `velocity_mps` takes to come within `keep_m`
/// of a wall of the arena `(min, max)` (its centre's distance; 0 if it already is and drives
/// on into it); `None` when it stands or drives parallel to the walls it is near.
fn wall_stop_s(p: DVec2, velocity_mps: DVec2, arena: (DVec2, DVec2), keep_m: f64) -> Option<f64> {
    let (lo, hi) = (arena.0 + keep_m, arena.1 - keep_m);
    let mut stop = None::<f64>;
    for axis in 0..2 {
        let v = velocity_mps[axis];
        let room = if v < 0.0 {
            p[axis] - lo[axis]
        } else if v > 0.0 {
            hi[axis] - p[axis]
        } else {
            continue;
        };
        let t = room.max(0.0) / v.abs();
        stop = Some(stop.map_or(t, |s| s.min(t)));
    }
    stop
}

/// The command nearest `desired` for a robot at `robot` whose plan (first command, then a
/// backup) is safe in `around`, with `kept` its plan of the step before (shifted here). See
/// the module docs for the order of the tries and the guarantee.
pub fn filter(
    robot: Unicycle,
    desired: Command,
    kept: Option<&Plan>,
    around: &Surroundings,
    config: &SafetyConfig,
) -> Filtered {
    let n = config.steps;
    let kept = kept
        .filter(|p| p.commands.len() == n)
        .map(Plan::shifted)
        .unwrap_or_else(|| Plan::stop(n));
    let backups = backups(config);
    let mut best: Option<(Scores, Plan)> = None;
    let better = |a: &Scores, best: &Option<(Scores, Plan)>| {
        best.as_ref()
            .is_none_or(|b| a.fallback_key() > b.0.fallback_key())
    };
    for (k, first) in candidates(desired, config).into_iter().enumerate() {
        // The kept plan goes on where its first command is this one.
        let kept_tail = (kept.commands[0] == first).then(|| kept.commands[1..].to_vec());
        for tail in kept_tail.iter().chain(&backups) {
            let mut commands = Vec::with_capacity(n);
            commands.push(first);
            commands.extend_from_slice(tail);
            let plan = Plan { commands };
            let scores = plan_scores(&plan.rollout(robot, config.dt_s), around, config);
            if scores.safe() {
                return Filtered {
                    command: first,
                    plan,
                    score: scores.horizon_m.min(scores.tail_m),
                    changed: k > 0,
                };
            }
            if better(&scores, &best) {
                best = Some((scores, plan));
            }
        }
    }
    // The kept plan itself (its first command may not be among the candidates).
    let scores = plan_scores(&kept.rollout(robot, config.dt_s), around, config);
    if scores.safe() || better(&scores, &best) {
        best = Some((scores, kept));
    }
    let (score, plan) = best.map_or_else(
        || (f64::NEG_INFINITY, Plan::stop(n)),
        |(s, p)| (s.horizon_m.min(s.tail_m), p),
    );
    let command = plan.commands.first().copied().unwrap_or_default();
    Filtered {
        command,
        changed: command != desired,
        plan,
        score,
    }
}

/// Filter every robot's `desired` command, in index order, each against the plans the others
/// have committed to (the new plan of a robot already filtered, the previous plan shifted of
/// the others; see the module docs), among `hazards` in `arena`. `plans` holds each robot's
/// plan of the step before and is replaced by this step's. Returns each robot's
/// [`Filtered`] (its `command` is the one to apply).
pub fn filter_robots(
    robots: &[Unicycle],
    desired: &[Command],
    plans: &mut [Option<Plan>],
    hazards: &[Hazard],
    arena: Option<(DVec2, DVec2)>,
    config: &SafetyConfig,
) -> Vec<Filtered> {
    let mut committed: Vec<Trajectory> = robots
        .iter()
        .zip(plans.iter())
        .map(|(r, p)| {
            p.as_ref()
                .filter(|p| p.commands.len() == config.steps)
                .map_or_else(|| Plan::stop(config.steps), Plan::shifted)
                .rollout(*r, config.dt_s)
        })
        .collect();
    let mut out = Vec::with_capacity(robots.len());
    for (i, (robot, &want)) in robots.iter().zip(desired).enumerate() {
        let others: Vec<Trajectory> = committed
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, t)| t.clone())
            .collect();
        let around = Surroundings {
            hazards,
            robots: &others,
            arena,
        };
        let kept = plans.get(i).and_then(Option::as_ref);
        let filtered = filter(*robot, want, kept, &around, config);
        committed[i] = filtered.plan.rollout(*robot, config.dt_s);
        if let Some(slot) = plans.get_mut(i) {
            *slot = Some(filtered.plan.clone());
        }
        out.push(filtered);
    }
    out
}

#[cfg(test)]
mod tests;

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
//!   hazard's convex hull grown by the robot radius and the margin.
//!
//! [`filter`] tries, nearest the desired command first, a small set of first commands, each
//! followed by the robot's own previous plan shifted by a step (for the first command that
//! plan had next) and by the backups of [`backups`] (stop; drive forward or backward at full
//! speed, turning for half the horizon or not, then stop or go on straight); it returns the
//! first safe one.
//!
//! **The guarantee** (`docs/safety.md` states it with its proof): suppose every moving obstacle
//! translates at a constant velocity known to the filter (a spinning one also turns at a
//! constant rate known to it, predicted where it turns over the horizon, and its tail kept
//! out of the disc it sweeps), the still obstacles stand, and every robot runs this
//! filter in index order each step against the others' committed plans (the new plan of the
//! robots already filtered this step, the previous plan shifted of the others). Then if every
//! robot found a safe plan at one step, each finds one the next step (its previous plan
//! shifted, which remains safe: its horizon part was checked, its straight tail lies on the
//! ray that was checked), so no robot ever touches an obstacle or another robot, sampled at
//! every step (the margin covers the motion between samples). The arena walls are checked
//! over the horizon only: a robot pressed into a corner by a mover may be left without a
//! safe plan (the assumption "not cornered"). With a velocity error up to
//! `velocity_error_mps`, the allowance keeps the horizon clear; the tail's guarantee needs the
//! estimate refreshed every step. When no plan is safe (an assumption broken), the filter
//! returns a plan whose horizon is clear if there is one (only its tail comes near later),
//! and among those, or else, the one with the largest (least negative) score.

use super::{Command, Unicycle};
use crate::geometry::{self, Shape};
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

/// The shape of an obstacle the filter keeps clear of: a disc or a polygon with its convex
/// hull (the tail's check uses the hull).
#[derive(Clone, Debug, PartialEq)]
pub enum Body {
    /// A disc.
    Disc {
        /// Centre (m).
        center: DVec2,
        /// Radius (m).
        radius: f64,
    },
    /// A polygon (any simple one) and its convex hull.
    Polygon {
        /// The outline (m).
        outline: Vec<DVec2>,
        /// Its convex hull (m).
        hull: Vec<DVec2>,
    },
}

impl Body {
    /// The body of an obstacle `shape`.
    pub fn of_shape(shape: &Shape) -> Self {
        match shape {
            Shape::Circle { center, radius } => Body::Disc {
                center: *center,
                radius: *radius,
            },
            Shape::Polygon(v) => Body::Polygon {
                outline: v.clone(),
                hull: geometry::convex_hull(v),
            },
        }
    }

    /// The disc round `center` that holds `shape` however it turns about that centre.
    pub fn spin_disc(shape: &Shape, center: DVec2) -> Self {
        let radius = match shape {
            Shape::Circle { center: c, radius } => c.distance(center) + radius,
            Shape::Polygon(v) => v.iter().map(|p| p.distance(center)).fold(0.0, f64::max),
        };
        Body::Disc { center, radius }
    }

    /// Signed distance from `p` to the body moved by `offset` (m).
    fn distance(&self, p: DVec2, offset: DVec2) -> f64 {
        match self {
            Body::Disc { center, radius } => p.distance(*center + offset) - radius,
            Body::Polygon { outline, .. } => geometry::signed_distance(outline, p - offset),
        }
    }

    /// The least distance from the ray `origin + s * dir` (`s >= 0`) to the body's convex
    /// hull moved by `offset` (m; negative when the origin is inside it).
    fn ray_distance(&self, origin: DVec2, dir: DVec2, offset: DVec2) -> f64 {
        let o = origin - offset;
        match self {
            Body::Disc { center, radius } => point_ray_distance(*center, o, dir) - radius,
            Body::Polygon { hull, .. } => {
                if hull.len() < 3 {
                    return hull
                        .iter()
                        .map(|&q| point_ray_distance(q, o, dir))
                        .fold(f64::INFINITY, f64::min);
                }
                if geometry::contains(hull, o) {
                    return geometry::signed_distance(hull, o);
                }
                let mut best = f64::INFINITY;
                for k in 0..hull.len() {
                    let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
                    if dir != DVec2::ZERO && geometry::ray_segment(o, dir, a, b).is_some() {
                        return 0.0;
                    }
                    let on_edge = geometry::closest_on_segment(o, a, b).distance(o);
                    best = best
                        .min(on_edge)
                        .min(point_ray_distance(a, o, dir))
                        .min(point_ray_distance(b, o, dir));
                }
                best
            }
        }
    }
}

/// Distance from `q` to the ray `origin + s * dir`, `s >= 0`.
fn point_ray_distance(q: DVec2, origin: DVec2, dir: DVec2) -> f64 {
    let len2 = dir.length_squared();
    if len2 == 0.0 {
        return q.distance(origin);
    }
    let s = ((q - origin).dot(dir) / len2).max(0.0);
    q.distance(origin + s * dir)
}

/// An obstacle as the filter predicts it: its body now, its velocity (zero for a still one)
/// and its spin, all constant over the prediction.
#[derive(Clone, Debug, PartialEq)]
pub struct Hazard {
    /// Where it is now.
    pub body: Body,
    /// Its (estimated) velocity (m/s), constant over the prediction.
    pub velocity_mps: DVec2,
    /// Its spin, if it turns.
    pub spin: Option<Spin>,
}

/// A hazard's spin: a constant rate about a centre that moves with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Spin {
    /// Angular velocity (rad/s, counter-clockwise positive).
    pub rate_radps: f64,
    /// The centre it turns about, where it is now (m).
    pub center: DVec2,
    /// The disc round the centre that holds the body however it turns: what the body sweeps
    /// for ever, so what the straight tail after the horizon must miss.
    pub swept: Body,
}

impl Hazard {
    /// A hazard that stands still.
    pub fn still(body: Body) -> Self {
        Hazard::translating(body, DVec2::ZERO)
    }

    /// A hazard translating at `velocity_mps` without turning.
    pub fn translating(body: Body, velocity_mps: DVec2) -> Self {
        Hazard {
            body,
            velocity_mps,
            spin: None,
        }
    }

    /// An obstacle `shape` translating at `velocity_mps` and turning at `rate_radps` about
    /// `center` (a disc spun about its own centre is only translating).
    pub fn spinning(shape: &Shape, center: DVec2, velocity_mps: DVec2, rate_radps: f64) -> Self {
        let body = Body::of_shape(shape);
        let swept = Body::spin_disc(shape, center);
        let turns_in_place =
            matches!(&body, Body::Disc { center: c, .. } if c.distance(center) < 1e-12);
        Hazard {
            body,
            velocity_mps,
            spin: (rate_radps != 0.0 && !turns_in_place).then_some(Spin {
                rate_radps,
                center,
                swept,
            }),
        }
    }

    /// Signed distance from `p` to the hazard as predicted `t_s` ahead (m): moved by its
    /// velocity, turned by its spin (`p` taken back into the body's frame of now).
    fn distance_at(&self, p: DVec2, t_s: f64) -> f64 {
        let q = p - self.velocity_mps * t_s;
        match &self.spin {
            Some(spin) => {
                let back = DVec2::from_angle(-spin.rate_radps * t_s);
                self.body
                    .distance(spin.center + back.rotate(q - spin.center), DVec2::ZERO)
            }
            None => self.body.distance(q, DVec2::ZERO),
        }
    }

    /// What the tail after the horizon must miss: the body, or the disc it sweeps if it turns.
    fn tail_body(&self) -> &Body {
        self.spin.as_ref().map_or(&self.body, |s| &s.swept)
    }

    /// The fastest any point of its surface moves (m/s): translation plus spin.
    fn top_speed_mps(&self) -> f64 {
        let spin = self.spin.as_ref().map_or(0.0, |s| match s.swept {
            Body::Disc { radius, .. } => s.rate_radps.abs() * radius,
            Body::Polygon { .. } => f64::INFINITY,
        });
        self.velocity_mps.length() + spin
    }
}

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
        if me.tail_velocity_mps != DVec2::ZERO || h.velocity_mps != DVec2::ZERO || h.spin.is_some()
        {
            let body = h.tail_body();
            // Already inside the disc a spinning body sweeps: the tail must only not go deeper.
            let tail_need = match &h.spin {
                Some(_) => config
                    .margin_m
                    .min(body.distance(p0, DVec2::ZERO) - r - 1e-6),
                None => need0,
            };
            let rel = me.tail_velocity_mps - h.velocity_mps;
            let gap = body.ray_distance(me.positions[n], rel, h.velocity_mps * t_end) - r;
            tail = tail.min(gap - tail_need);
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
    Scores {
        horizon_m: horizon,
        tail_m: tail,
    }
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
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::robot::steer;

    const R: f64 = 0.065;
    const V: f64 = 0.05;
    const W: f64 = 2.0;
    const DT: f64 = 0.05;

    fn config() -> SafetyConfig {
        SafetyConfig::new(DT, V, W, R, V)
    }

    /// A random state meeting the guarantee's assumptions: 1-3 robots, 0-2 still obstacles
    /// and 1-2 movers translating at constant velocities up to the robots' top speed, aimed
    /// at a robot (half the polygons also spinning, their surface no faster), in the open
    /// plane.
    fn random_state(rng: &mut Rng) -> (Vec<Unicycle>, Vec<Hazard>) {
        let mut robots: Vec<Unicycle> = Vec::new();
        let count = 1 + (rng.uniform() * 3.0) as usize;
        while robots.len() < count {
            let p = DVec2::new(rng.range(-0.4, 0.4), rng.range(-0.4, 0.4));
            if robots
                .iter()
                .all(|r| r.position.distance(p) > 2.0 * R + 0.03)
            {
                robots.push(Unicycle {
                    position: p,
                    theta: rng.range(-3.1, 3.1),
                });
            }
        }
        let mut hazards = Vec::new();
        let clear_of_robots = |body: &Body, robots: &[Unicycle]| {
            robots
                .iter()
                .all(|r| body.distance(r.position, DVec2::ZERO) > R + 0.03)
        };
        let stills = (rng.uniform() * 3.0) as usize;
        let movers = 1 + (rng.uniform() * 2.0) as usize;
        let mut tries = 0;
        while hazards.len() < stills + movers && tries < 1000 {
            tries += 1;
            let moving = hazards.len() >= stills;
            let c = if moving {
                DVec2::from_angle(rng.range(-3.1, 3.1)) * rng.range(0.45, 0.9)
            } else {
                DVec2::new(rng.range(-0.8, 0.8), rng.range(-0.8, 0.8))
            };
            let size = rng.range(0.06, 0.2);
            let body = if rng.uniform() < 0.5 {
                Body::Disc {
                    center: c,
                    radius: size,
                }
            } else {
                let points: Vec<DVec2> = (0..7)
                    .map(|_| c + DVec2::new(rng.range(-size, size), rng.range(-size, size)))
                    .collect();
                let hull = geometry::convex_hull(&points);
                if hull.len() < 3 {
                    continue;
                }
                Body::Polygon {
                    outline: hull.clone(),
                    hull,
                }
            };
            if !clear_of_robots(&body, &robots) {
                continue;
            }
            if !moving {
                hazards.push(Hazard::still(body));
                continue;
            }
            let aim = robots[(rng.uniform() * robots.len() as f64) as usize].position;
            let dir = (aim - c)
                .normalize_or_zero()
                .rotate(DVec2::from_angle(rng.range(-0.3, 0.3)));
            let speed = rng.range(0.3, 1.0) * V;
            // Half the moving polygons also spin, sharing the top speed between translation
            // and the spin of their farthest point (assumption 3 bounds the surface's speed).
            match &body {
                Body::Polygon { hull, .. } if rng.uniform() < 0.5 => {
                    let center = geometry::centroid(hull);
                    let reach = hull.iter().map(|p| p.distance(center)).fold(0.0, f64::max);
                    let share = rng.range(0.2, 0.8);
                    let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
                    hazards.push(Hazard::spinning(
                        &Shape::Polygon(hull.clone()),
                        center,
                        dir * (1.0 - share) * speed,
                        sign * share * speed / reach,
                    ));
                }
                _ => hazards.push(Hazard::translating(body, dir * speed)),
            }
        }
        (robots, hazards)
    }

    /// Drive at full speed at the nearest mover: the worst a planner could ask.
    fn reckless(robot: &Unicycle, hazards: &[Hazard], t: f64) -> Command {
        let centre = |h: &Hazard| match &h.body {
            Body::Disc { center, .. } => *center + h.velocity_mps * t,
            Body::Polygon { hull, .. } => geometry::centroid(hull) + h.velocity_mps * t,
        };
        let target = hazards
            .iter()
            .filter(|h| h.velocity_mps != DVec2::ZERO)
            .map(centre)
            .min_by(|a, b| {
                a.distance(robot.position)
                    .total_cmp(&b.distance(robot.position))
            })
            .unwrap_or(robot.position);
        steer(robot.theta, (target - robot.position) * 10.0, 2.0, V, W)
    }

    /// The least clearance of any robot from any obstacle or other robot over `steps` steps
    /// of the state, every robot driven recklessly, through the filter or not.
    fn least_clearance(
        mut robots: Vec<Unicycle>,
        hazards: &[Hazard],
        filtered: bool,
        steps: usize,
    ) -> f64 {
        let config = config();
        let mut plans = vec![None; robots.len()];
        let mut least = f64::INFINITY;
        for k in 0..steps {
            let t = k as f64 * DT;
            let moved: Vec<Hazard> = hazards.iter().map(|h| advanced(h, t)).collect();
            let desired: Vec<Command> = robots.iter().map(|r| reckless(r, hazards, t)).collect();
            let commands: Vec<Command> = if filtered {
                filter_robots(&robots, &desired, &mut plans, &moved, None, &config)
                    .into_iter()
                    .map(|f| f.command)
                    .collect()
            } else {
                desired
            };
            for (r, c) in robots.iter_mut().zip(&commands) {
                r.step(c.v_mps, c.w_radps, DT);
            }
            let t1 = t + DT;
            for (i, r) in robots.iter().enumerate() {
                for h in hazards {
                    least = least.min(h.distance_at(r.position, t1) - R);
                }
                for other in &robots[i + 1..] {
                    least = least.min(r.position.distance(other.position) - 2.0 * R);
                }
            }
        }
        least
    }

    fn moved(body: &Body, by: DVec2) -> Body {
        match body {
            Body::Disc { center, radius } => Body::Disc {
                center: *center + by,
                radius: *radius,
            },
            Body::Polygon { outline, hull } => Body::Polygon {
                outline: outline.iter().map(|&p| p + by).collect(),
                hull: hull.iter().map(|&p| p + by).collect(),
            },
        }
    }

    /// The hazard `h` as it is `t` later: moved by its velocity, turned by its spin.
    fn advanced(h: &Hazard, t: f64) -> Hazard {
        let by = h.velocity_mps * t;
        let Some(spin) = &h.spin else {
            return Hazard::translating(moved(&h.body, by), h.velocity_mps);
        };
        let turn = DVec2::from_angle(spin.rate_radps * t);
        let place = |p: DVec2| spin.center + by + turn.rotate(p - spin.center);
        let body = match &h.body {
            Body::Disc { center, radius } => Body::Disc {
                center: place(*center),
                radius: *radius,
            },
            Body::Polygon { outline, hull } => Body::Polygon {
                outline: outline.iter().map(|&p| place(p)).collect(),
                hull: hull.iter().map(|&p| place(p)).collect(),
            },
        };
        Hazard {
            body,
            velocity_mps: h.velocity_mps,
            spin: Some(Spin {
                rate_radps: spin.rate_radps,
                center: spin.center + by,
                swept: moved(&spin.swept, by),
            }),
        }
    }

    /// A bar 0.6 m long turning at 0.1 rad/s about its middle: the filter predicts it where
    /// it turns to, not as the disc it sweeps. A robot standing 0.2 m from the middle where
    /// the bar reaches it in 2 s has an unsafe horizon; one standing as near behind it (inside
    /// the swept disc, where the bar has just been) has a clear one, and so may stay while the
    /// bar turns away.
    #[test]
    fn a_spinning_bar_is_predicted_where_it_turns() {
        let config = config();
        let bar = Shape::Polygon(vec![
            DVec2::new(-0.3, -0.01),
            DVec2::new(0.3, -0.01),
            DVec2::new(0.3, 0.01),
            DVec2::new(-0.3, 0.01),
        ]);
        let hazards = [Hazard::spinning(&bar, DVec2::ZERO, DVec2::ZERO, 0.1)];
        let around = Surroundings {
            hazards: &hazards,
            robots: &[],
            arena: None,
        };
        let standing = |angle: f64| {
            let robot = Unicycle {
                position: DVec2::from_angle(angle) * 0.2,
                theta: 0.0,
            };
            plan_scores(
                &Plan::stop(config.steps).rollout(robot, DT),
                &around,
                &config,
            )
        };
        // The robot touches the bar's side at 0.384 rad: 0.6 rad is 2 s of turn away.
        let ahead = standing(0.6);
        assert!(ahead.horizon_m < 0.0, "{ahead:?}");
        let behind = standing(-0.6);
        assert!(behind.safe(), "{behind:?}");
        // The disc the bar sweeps holds both points: the old prediction (the body as that disc)
        // put both robots inside it.
        let swept = Body::spin_disc(&bar, DVec2::ZERO);
        assert!(swept.distance(DVec2::from_angle(-0.6) * 0.2, DVec2::ZERO) < -R);
        // Where the bar comes, the filter finds a safe plan, and it is not standing still:
        // the robot is to leave before the bar arrives.
        let robot = Unicycle {
            position: DVec2::from_angle(0.6) * 0.2,
            theta: 0.0,
        };
        let f = filter(robot, Command::default(), None, &around, &config);
        assert!(f.score >= 0.0, "{f:?}");
        assert!(f.plan.commands.iter().any(|c| c.v_mps != 0.0), "{f:?}");
    }

    /// Whether every robot of the state has a safe plan now (the assumption "not cornered").
    fn feasible(robots: &[Unicycle], hazards: &[Hazard]) -> bool {
        let mut plans = vec![None; robots.len()];
        let stop = vec![Command::default(); robots.len()];
        filter_robots(robots, &stop, &mut plans, hazards, None, &config())
            .iter()
            .all(|f| f.score >= 0.0)
    }

    /// The guarantee, tested directly: random states that meet its assumptions, every robot
    /// asking to drive at full speed into the nearest mover for 20 s, never reach contact
    /// through the filter; without it most of them do (so the test fails without the filter).
    #[test]
    fn random_states_meeting_the_assumptions_never_reach_contact() {
        let mut rng = Rng::new(26);
        let (mut states, mut unfiltered_contacts) = (0, 0);
        while states < 40 {
            let (robots, hazards) = random_state(&mut rng);
            if !feasible(&robots, &hazards) {
                continue;
            }
            states += 1;
            let steps = 400;
            let safe = least_clearance(robots.clone(), &hazards, true, steps);
            assert!(
                safe >= 0.0,
                "contact ({safe} m) through the filter from {robots:?} among {hazards:?}"
            );
            if least_clearance(robots, &hazards, false, steps) < 0.0 {
                unfiltered_contacts += 1;
            }
        }
        assert!(
            unfiltered_contacts * 2 > states,
            "only {unfiltered_contacts} of {states} states reach contact unfiltered"
        );
    }

    #[test]
    fn the_desired_command_passes_unchanged_where_it_is_safe() {
        let config = config();
        let robot = Unicycle {
            position: DVec2::ZERO,
            theta: 0.0,
        };
        let desired = Command {
            v_mps: 0.03,
            w_radps: 0.4,
        };
        let far = [Hazard::still(Body::Disc {
            center: DVec2::new(2.0, 0.0),
            radius: 0.2,
        })];
        let around = Surroundings {
            hazards: &far,
            robots: &[],
            arena: None,
        };
        let f = filter(robot, desired, None, &around, &config);
        assert_eq!(f.command, desired);
        assert!(!f.changed && f.score >= 0.0);
        // A disc 4 mm ahead: a full-speed step (2.5 mm) would leave less than the margin, so
        // the nearest command that keeps it is taken.
        let near = [Hazard::still(Body::Disc {
            center: DVec2::new(R + 0.2 + 0.004, 0.0),
            radius: 0.2,
        })];
        let around = Surroundings {
            hazards: &near,
            ..around
        };
        let fast = Command {
            v_mps: V,
            w_radps: 0.0,
        };
        let f = filter(robot, fast, None, &around, &config);
        assert!(f.changed && f.score >= 0.0, "{f:?}");
        assert!(f.command.v_mps < V, "{f:?}");
    }

    #[test]
    fn a_ray_keeps_its_least_distance_from_a_hull() {
        let square = Body::of_shape(&Shape::Polygon(vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
        ]));
        let d = square.ray_distance(DVec2::new(-1.0, 1.5), DVec2::X, DVec2::ZERO);
        assert!((d - 0.5).abs() < 1e-12, "{d}");
        let hit = square.ray_distance(DVec2::new(-1.0, 0.5), DVec2::X, DVec2::ZERO);
        assert_eq!(hit, 0.0);
        let away = square.ray_distance(DVec2::new(-1.0, 0.5), -DVec2::X, DVec2::ZERO);
        assert!((away - 1.0).abs() < 1e-12, "{away}");
        let disc = Body::Disc {
            center: DVec2::ZERO,
            radius: 0.5,
        };
        let d = disc.ray_distance(DVec2::new(-2.0, 1.0), DVec2::X, DVec2::new(0.0, 0.25));
        assert!((d - 0.25).abs() < 1e-12, "{d}");
    }
}

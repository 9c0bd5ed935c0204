//! Tests of the safety filter: its guarantee on random states, the spin and wall-reflection
//! predictions, the tail that stops at a wall, the hull ray and the desired command passing
//! unchanged.

use super::*;
use crate::geometry::{self, Shape};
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
        walls: None,
    }
}

/// A bar 0.6 m long turning at 0.1 rad/s about its middle: the filter predicts it where
/// it turns to, not as the disc it sweeps. A robot standing 0.2 m from the middle where
/// the bar reaches it in 2 s has an unsafe horizon; one standing as near behind it (inside
/// the swept disc, where the bar has just been) has a clear one, but may not stand there
/// for ever: the bar's other end comes round in about 22 s. Both get plans that leave.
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
    assert!(behind.horizon_m >= 0.0, "{behind:?}");
    assert!(behind.tail_m < 0.0, "{behind:?}");
    // The disc the bar sweeps holds both points: the old prediction (the body as that disc)
    // put both robots inside it.
    let swept = Body::spin_disc(&bar, DVec2::ZERO);
    assert!(swept.distance(DVec2::from_angle(-0.6) * 0.2, DVec2::ZERO) < -R);
    // Either way the filter finds a safe plan, and it is not standing still: the robot is
    // to leave the disc before the bar arrives.
    for angle in [0.6, -0.6] {
        let robot = Unicycle {
            position: DVec2::from_angle(angle) * 0.2,
            theta: 0.0,
        };
        let f = filter(robot, Command::default(), None, &around, &config);
        assert!(f.score >= 0.0, "{angle}: {f:?}");
        assert!(f.plan.commands.iter().any(|c| c.v_mps != 0.0), "{f:?}");
        let end = *f.plan.rollout(robot, DT).positions.last().expect("rollout");
        let tail = f.plan.rollout(robot, DT).tail_velocity_mps;
        // Out of the disc by the end of the horizon, or on the way out of it.
        assert!(
            swept.distance(end, DVec2::ZERO) > 0.0 || tail.dot(end) > 0.0,
            "{angle}: ends at {end} going {tail}"
        );
    }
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

/// A box runs back and forth over the room the arena leaves it: 0.2 m of 0.8 m of room to
/// the right wall, then back.
#[test]
fn a_mover_is_predicted_reflecting_off_the_walls() {
    let walls = Walls {
        body_box: (DVec2::new(0.5, 0.2), DVec2::new(0.7, 0.4)),
        arena: (DVec2::ZERO, DVec2::ONE),
    };
    let v = DVec2::new(0.1, 0.0);
    let (gone, now) = walls.travel(v, 2.0);
    assert!((gone - DVec2::new(0.2, 0.0)).length() < 1e-12, "{gone}");
    assert_eq!(now, v);
    // 0.3 m on: 0.1 m to the wall and 0.2 m back.
    let (gone, now) = walls.travel(v, 5.0);
    assert!((gone - DVec2::new(0.1, 0.0)).length() < 1e-12, "{gone}");
    assert_eq!(now, -v);
    // Both axes at once, 1.2 m into the corner and out again: in x 0.5 m to the left wall and
    // 0.7 m back; in y 0.2 m to the floor, 0.8 m up to the ceiling and 0.2 m down.
    let (gone, now) = walls.travel(DVec2::new(-0.1, -0.1), 12.0);
    assert!((gone - DVec2::new(0.2, 0.4)).length() < 1e-9, "{gone}");
    assert!((now - DVec2::new(0.1, -0.1)).length() < 1e-12, "{now}");

    // A robot standing clear of a disc that heads past it into the left wall: straight on,
    // the disc goes away and standing still is safe; reflected, it comes back across the
    // robot, so the filter plans a way out.
    let config = config();
    let robot = Unicycle {
        position: DVec2::new(0.5, 0.5),
        theta: 0.0,
    };
    let disc = Body::Disc {
        center: DVec2::new(0.2, 0.9),
        radius: 0.1,
    };
    let velocity = DVec2::new(-0.035, -0.035);
    let arena = (DVec2::ZERO, DVec2::splat(4.0));
    let straight = [Hazard::translating(disc.clone(), velocity)];
    let reflected = [Hazard::translating(disc, velocity).within(arena)];
    let stop = Plan::stop(config.steps).rollout(robot, config.dt_s);
    let around = |hazards| Surroundings {
        hazards,
        robots: &[],
        arena: Some(arena),
    };
    assert!(plan_score(&stop, &around(&straight), &config) >= 0.0);
    assert!(plan_score(&stop, &around(&reflected), &config) < 0.0);
    let f = filter(
        robot,
        Command::default(),
        None,
        &around(&reflected),
        &config,
    );
    assert!(f.score >= 0.0, "no safe plan: {}", f.score);
    // It may stand this step, but its plan leaves before the disc comes back.
    assert!(f.plan != Plan::stop(config.steps));
    let planned = f.plan.rollout(robot, config.dt_s);
    assert!(plan_score(&planned, &around(&reflected), &config) >= 0.0);
}

/// A robot that outruns a mover toward the arena wall is safe only until the wall stops it:
/// the tail ends at the wall, where the mover arrives.
#[test]
fn a_tail_into_the_wall_stops_there() {
    let config = config();
    let robot = Unicycle {
        position: DVec2::new(0.3, 1.0),
        theta: std::f64::consts::PI,
    };
    let flee = Plan {
        commands: vec![
            Command {
                v_mps: V,
                w_radps: 0.0,
            };
            config.steps
        ],
    };
    let arena = (DVec2::ZERO, DVec2::splat(4.0));
    let mover = Body::Disc {
        center: DVec2::new(0.8, 1.0),
        radius: 0.1,
    };
    let hazards = [Hazard::translating(mover, DVec2::new(-0.03, 0.0)).within(arena)];
    let run = flee.rollout(robot, DT);
    let open = Surroundings {
        hazards: &hazards,
        robots: &[],
        arena: None,
    };
    assert!(
        plan_score(&run, &open, &config) >= 0.0,
        "it outruns the mover"
    );
    // The horizon ends 0.15 m from the wall: clear, but the tail then stands at the wall.
    let walled = Surroundings {
        arena: Some(arena),
        ..open
    };
    let scores = plan_scores(&run, &walled, &config);
    assert!(scores.horizon_m >= 0.0 && scores.tail_m < 0.0, "{scores:?}");
    let stop = wall_stop_s(DVec2::new(0.3, 1.0), DVec2::new(-0.05, 0.0), arena, 0.1);
    assert!(stop.is_some_and(|s| (s - 4.0).abs() < 1e-9), "{stop:?}");
    assert_eq!(wall_stop_s(DVec2::ONE, DVec2::ZERO, arena, 0.1), None);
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

//! Seeded random scenarios for tests and the navigation benchmark: a three-robot formation
//! crossing the paper's arena through 2-6 obstacles that always leave passages wide enough for
//! the leader (obstacles are kept apart and off the walls by at least one robot width plus the
//! inflation on each side).

use crate::rng::Rng;
use crate::sim::scenario::presets;
use crate::sim::scenario::{CircleSpec, ObstacleSpec, P2, Pose, Scenario};
use glam::DVec2;

/// A random solvable scenario, a pure function of `seed`.
pub fn random_scenario(seed: u64) -> Scenario {
    let mut rng = Rng::new(seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0xA5A5);
    let mut sc = presets::preset("paper-fig4").expect("built-in preset parses");
    sc.name = format!("random-{seed}");
    sc.sim.seed = seed;
    let leader_x = rng.range(0.6, 1.8);
    sc.robots = vec![
        Pose {
            position: DVec2::new(leader_x, 0.42),
            theta: std::f64::consts::FRAC_PI_2,
        },
        Pose {
            position: DVec2::new(leader_x - 0.15, 0.1038),
            theta: std::f64::consts::FRAC_PI_2,
        },
        Pose {
            position: DVec2::new(leader_x + 0.15, 0.1038),
            theta: std::f64::consts::FRAC_PI_2,
        },
    ];
    sc.target = P2(DVec2::new(rng.range(0.4, 2.0), 3.05));
    let clearance = 2.0 * sc.inflation() + 2.0 * sc.robot_radius + 0.05;
    let count = 2 + (rng.uniform() * 5.0) as usize;
    let obstacles = scatter(&mut rng, count, (0.08, 0.25), (0.95, 2.6), clearance);
    sc.obstacles = obstacles.into_iter().map(|o| o.2).collect();
    sc
}

/// A hard random scene, a pure function of `seed`: a 4 x 5 m arena, a formation of three robots
/// (even seeds) or five (odd seeds) in a wedge near the bottom, the target near the top, and
/// between them a concave trap (U or L) facing the start, thin walls (one of them, in a third
/// of the scenes, with its tip beside the formation at the start) and spurs from the side
/// walls. Obstacles keep the same spacing as [`random_scenario`]'s, so the leader always has a
/// passage; the wedge may have to line up to use it.
pub fn random_hard_scenario(seed: u64) -> Scenario {
    let robots = if seed.is_multiple_of(2) { 3 } else { 5 };
    // A layout can fail validation (an obstacle too close to the target, say): try the next
    // sub-seed; the first valid one is the scene.
    (0..64)
        .find_map(|attempt| hard_layout(seed, attempt, robots))
        .unwrap_or_else(|| wedge_base(seed, robots, DVec2::new(2.0, 0.7), DVec2::new(2.0, 4.5)))
}

/// The formation and arena of a hard scene without obstacles.
fn wedge_base(seed: u64, robots: usize, leader: DVec2, target: DVec2) -> Scenario {
    let mut sc = presets::preset("paper-fig4").expect("built-in preset parses");
    sc.name = format!("hard-{seed}");
    sc.sim.seed = seed;
    sc.sim.max_time = 500.0;
    sc.arena = crate::sim::scenario::Arena {
        min: P2(DVec2::ZERO),
        max: P2(DVec2::new(4.0, 5.0)),
    };
    let up = std::f64::consts::FRAC_PI_2;
    // Rows of the wedge: 0.35 m sides to the leader, 0.30 m between neighbours in a row.
    let back = (0.35f64 * 0.35 - 0.15 * 0.15).sqrt();
    let mut poses = vec![Pose {
        position: leader,
        theta: up,
    }];
    for k in 1..robots {
        let row = k.div_ceil(2) as f64;
        let side = if k % 2 == 1 { -1.0 } else { 1.0 };
        poses.push(Pose {
            position: leader + DVec2::new(side * 0.15 * row, -back * row),
            theta: up,
        });
    }
    let mut distances = Vec::new();
    let mut gains = Vec::new();
    let mut edge = |i: usize, j: usize, gain: f64| {
        distances.push((i, j, poses[i].position.distance(poses[j].position)));
        gains.push((i, j, gain));
    };
    // Each robot to the one ahead of it on its side (the leader for the first row), and the
    // two of a row to each other; five robots also tie the second row across (as before).
    for k in 1..robots {
        edge(k.saturating_sub(2), k, 4.0);
        if k % 2 == 0 {
            edge(k - 1, k, 1.0);
        }
    }
    if robots == 5 {
        edge(2, 3, 1.0);
    }
    sc.formation.distances = distances;
    sc.formation.gains = gains;
    sc.robots = poses;
    sc.target = P2(target);
    sc
}

/// A thin wall of `thickness_m` from `a` to `b` as a polygon.
fn wall(a: DVec2, b: DVec2, thickness_m: f64) -> ObstacleSpec {
    let n = (b - a).normalize_or_zero().perp() * (0.5 * thickness_m);
    ObstacleSpec::from_polygon(vec![P2(a - n), P2(b - n), P2(b + n), P2(a + n)])
}

/// One attempt at a hard layout; `None` when it breaks a rule.
fn hard_layout(seed: u64, attempt: u64, robots: usize) -> Option<Scenario> {
    let mut rng = Rng::new(
        (seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ attempt.wrapping_mul(0xD1B5_4A32_D192_ED03))
            ^ 0x5A5A,
    );
    let leader = DVec2::new(rng.range(1.0, 3.0), 0.8);
    let target = DVec2::new(rng.range(0.6, 3.4), 4.5);
    let mut sc = wedge_base(seed, robots, leader, target);
    let clearance = 2.0 * sc.inflation() + 2.0 * sc.robot_radius + 0.05;
    // Discs that obstacles may not enter: the start formation and the target.
    let mut placed: Vec<(DVec2, f64)> = vec![(leader - DVec2::new(0.0, 0.3), 0.55), (target, 0.3)];
    let mut obstacles = Vec::new();
    let fits = |placed: &[(DVec2, f64)], c: DVec2, r: f64| {
        placed
            .iter()
            .all(|(d, s)| d.distance(c) >= r + s + clearance)
    };
    // A trap facing the start, on the way to the target.
    let along = rng.range(0.4, 0.6);
    let c = leader.lerp(target, along) + DVec2::new(rng.range(-0.3, 0.3), 0.0);
    let (w, depth, t) = (rng.range(0.7, 1.1), rng.range(0.45, 0.7), 0.06);
    let trap = if rng.uniform() < 0.6 {
        // U opening toward the start (down).
        let (l, r, top, bottom) = (
            c.x - 0.5 * w,
            c.x + 0.5 * w,
            c.y + 0.5 * depth,
            c.y - 0.5 * depth,
        );
        vec![
            DVec2::new(l, bottom),
            DVec2::new(l + t, bottom),
            DVec2::new(l + t, top - t),
            DVec2::new(r - t, top - t),
            DVec2::new(r - t, bottom),
            DVec2::new(r, bottom),
            DVec2::new(r, top),
            DVec2::new(l, top),
        ]
    } else {
        // L: a bar across the way with one leg toward the start.
        let (l, r, top) = (c.x - 0.5 * w, c.x + 0.5 * w, c.y + 0.5 * depth);
        let leg_x = if rng.uniform() < 0.5 { l } else { r - t };
        let mut pts = vec![
            DVec2::new(l, top - t),
            DVec2::new(r, top - t),
            DVec2::new(r, top),
            DVec2::new(l, top),
        ];
        // Insert the leg below the bar.
        let leg = [
            DVec2::new(leg_x, top - depth),
            DVec2::new(leg_x + t, top - depth),
        ];
        if leg_x == l {
            pts = vec![
                leg[0],
                leg[1],
                DVec2::new(l + t, top - t),
                pts[1],
                pts[2],
                pts[3],
            ];
        } else {
            pts = vec![
                pts[0],
                DVec2::new(r - t, top - t),
                leg[0],
                leg[1],
                pts[2],
                pts[3],
            ];
        }
        pts
    };
    let trap_r = 0.5 * w.hypot(depth);
    if fits(&placed, c, trap_r) {
        placed.push((c, trap_r));
        obstacles.push(ObstacleSpec::from_polygon(
            trap.into_iter().map(P2).collect(),
        ));
    }
    // In a third of the scenes: a thin wall whose tip is beside the formation at the start,
    // between a follower and the leader's way around it.
    if rng.uniform() < 1.0 / 3.0 {
        let side = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
        let x = leader.x + side * rng.range(0.28, 0.4);
        let a = DVec2::new(x, leader.y - 0.15);
        let b = DVec2::new(
            x + side * rng.range(0.0, 0.3),
            leader.y + rng.range(0.6, 1.1),
        );
        let mid = 0.5 * (a + b);
        let r = 0.5 * a.distance(b);
        // This wall may come close to the start formation: it is the point of the scene.
        if placed[1..]
            .iter()
            .all(|(d, s)| d.distance(mid) >= r + s + clearance)
        {
            placed.push((mid, r));
            obstacles.push(wall(a, b, 0.04));
        }
    }
    // Thin walls at random.
    for _ in 0..(1 + (rng.uniform() * 2.0) as usize) {
        for _ in 0..50 {
            let mid = DVec2::new(rng.range(0.5, 3.5), rng.range(1.5, 4.0));
            let len = rng.range(0.5, 1.1);
            let dir = DVec2::from_angle(rng.range(0.0, std::f64::consts::PI));
            if fits(&placed, mid, 0.5 * len) {
                placed.push((mid, 0.5 * len));
                obstacles.push(wall(mid - dir * (0.5 * len), mid + dir * (0.5 * len), 0.04));
                break;
            }
        }
    }
    // Spurs from the side walls.
    for _ in 0..((rng.uniform() * 3.0) as usize) {
        for _ in 0..50 {
            let left = rng.uniform() < 0.5;
            let len = rng.range(0.5, 1.2);
            let y = rng.range(1.4, 4.0);
            let (a, b) = if left {
                (DVec2::new(0.0, y), DVec2::new(len, y))
            } else {
                (DVec2::new(4.0, y), DVec2::new(4.0 - len, y))
            };
            let mid = 0.5 * (a + b);
            if fits(&placed, mid, 0.5 * len) {
                placed.push((mid, 0.5 * len));
                obstacles.push(wall(a, b, 0.04));
                break;
            }
        }
    }
    sc.obstacles = obstacles;
    sc.validate().ok().map(|()| sc)
}

/// Fastest obstacle of a random dynamic scene, as a fraction of the leader's speed cap.
pub const DYNAMIC_SPEED_FRACTION: f64 = 0.5;
/// Fastest spin of a random dynamic scene's moving obstacles (rad/s; drawn uniform in
/// +-this for the three in ten that spin).
pub const DYNAMIC_SPIN_MAX_RADPS: f64 = 0.2;

/// A random dynamic scene, a pure function of `seed`: a 2.4 x 4.4 m arena, a wedge of 1 to 7
/// robots at the bottom, the target at the top, and 2-5 obstacles between them of which at
/// least one moves (a velocity that reflects off the walls, or a waypoint path there and back,
/// some of them spinning) no faster than [`DYNAMIC_SPEED_FRACTION`] of the leader's speed cap.
/// Obstacles start apart as in [`random_scenario`], and clear of the robots and the target.
pub fn random_dynamic_scenario(seed: u64) -> Scenario {
    random_dynamic_scenario_with(seed, &DynamicScenes::default())
}

/// What varies between families of random dynamic scenes ([`random_dynamic_scenario_with`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicScenes {
    /// Fastest obstacle, as a fraction of the leader's speed cap (each moving one draws its
    /// speed from 0.3-1.0 times it).
    pub speed_max: f64,
    /// The formation sizes drawn from (one of them per scene); empty: 1 to 7 robots.
    pub robots: Vec<usize>,
    /// Fastest spin (rad/s): the three in ten moving obstacles that spin draw their angular
    /// velocity uniform in +-this.
    pub spin_max_radps: f64,
}

impl Default for DynamicScenes {
    /// [`random_dynamic_scenario`]'s family: obstacles up to [`DYNAMIC_SPEED_FRACTION`], 1-7
    /// robots, spins up to [`DYNAMIC_SPIN_MAX_RADPS`].
    fn default() -> Self {
        DynamicScenes {
            speed_max: DYNAMIC_SPEED_FRACTION,
            robots: Vec::new(),
            spin_max_radps: DYNAMIC_SPIN_MAX_RADPS,
        }
    }
}

/// A random dynamic scene of the family `family`, a pure function of `seed` and the family:
/// [`random_dynamic_scenario`] with the obstacles' top speed and spin and the formation sizes
/// the family says (the same draws, so a family's scenes differ from the default's in those
/// alone).
pub fn random_dynamic_scenario_with(seed: u64, family: &DynamicScenes) -> Scenario {
    let mut rng = Rng::new(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x5A5A);
    let draw = rng.uniform();
    let robots = if family.robots.is_empty() {
        1 + (draw * 7.0) as usize
    } else {
        let k = ((draw * family.robots.len() as f64) as usize).min(family.robots.len() - 1);
        family.robots[k].clamp(1, 7)
    };
    let leader = DVec2::new(rng.range(0.9, 1.5), 1.15);
    let target = DVec2::new(rng.range(0.4, 2.0), 4.05);
    let mut sc = wedge_base(seed, robots.min(7), leader, target);
    sc.name = format!("dynamic-{seed}");
    sc.obstacles.clear();
    sc.sim.max_time = 600.0;
    sc.arena = crate::sim::scenario::Arena {
        min: P2(DVec2::ZERO),
        max: P2(DVec2::new(2.4, 4.4)),
    };
    sc.sensor.cone_deg = 120.0;
    let cap = sc.control.max_speed * sc.control.leader_speed_fraction.min(1.0);
    let top_speed = family.speed_max * cap;
    let clearance = 2.0 * sc.inflation() + 2.0 * sc.robot_radius + 0.05;
    let count = 2 + (rng.uniform() * 4.0) as usize;
    let scattered = scatter(&mut rng, count, (0.08, 0.22), (1.9, 3.6), clearance);
    for (k, (c, _, mut obstacle)) in scattered.into_iter().enumerate() {
        let moving = k == 0 || rng.uniform() < 0.5;
        if moving {
            let speed = rng.range(0.3, 1.0) * top_speed;
            let heading = rng.range(0.0, std::f64::consts::TAU);
            let spin = if rng.uniform() < 0.3 {
                rng.range(-family.spin_max_radps, family.spin_max_radps)
            } else {
                0.0
            };
            obstacle.motion = Some(if rng.uniform() < 0.5 {
                crate::sim::scenario::MotionSpec {
                    velocity: Some(P2(DVec2::from_angle(heading) * speed)),
                    angular_velocity: spin,
                    ..Default::default()
                }
            } else {
                // There and back along a random chord of the obstacles' band.
                let end = DVec2::new(rng.range(0.3, 2.1), c.y + rng.range(-0.3, 0.3));
                crate::sim::scenario::MotionSpec {
                    waypoints: Some(vec![P2(end)]),
                    speed: Some(speed),
                    mode: Some(crate::sim::scenario::PathMode::Bounce),
                    angular_velocity: spin,
                    ..Default::default()
                }
            });
        }
        sc.obstacles.push(obstacle);
    }
    sc
}

/// Up to `count` obstacles of radius in `radius_m` with centres in the band `y_m` of the
/// 2.4 m wide arena, each a disc or a random convex-ish polygon, kept `clearance_m` apart
/// (beyond their radii) and 0.2 m off the side walls: `(centre, radius, obstacle)`.
fn scatter(
    rng: &mut Rng,
    count: usize,
    radius_m: (f64, f64),
    y_m: (f64, f64),
    clearance_m: f64,
) -> Vec<(DVec2, f64, ObstacleSpec)> {
    let mut out: Vec<(DVec2, f64, ObstacleSpec)> = Vec::new();
    let mut tries = 0;
    while out.len() < count && tries < 2000 {
        tries += 1;
        let r = rng.range(radius_m.0, radius_m.1);
        let c = DVec2::new(
            rng.range(0.25 + r, 2.15 - r),
            rng.range(y_m.0 + r, y_m.1 - r),
        );
        let wall_gap = (c.x - r).min(2.4 - c.x - r);
        if wall_gap < 0.2
            || out
                .iter()
                .any(|(d, s, _)| d.distance(c) < r + s + clearance_m)
        {
            continue;
        }
        let obstacle = if rng.uniform() < 0.5 {
            ObstacleSpec::from_circle(CircleSpec {
                center: P2(c),
                radius: r,
            })
        } else {
            let n = 3 + (rng.uniform() * 4.0) as usize;
            let phase = rng.range(0.0, std::f64::consts::TAU);
            ObstacleSpec::from_polygon(
                (0..n)
                    .map(|k| {
                        let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
                        P2(c + r * rng.range(0.7, 1.0) * DVec2::new(a.cos(), a.sin()))
                    })
                    .collect(),
            )
        };
        out.push((c, r, obstacle));
    }
    out
}

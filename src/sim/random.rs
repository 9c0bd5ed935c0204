//! Seeded random scenarios for tests and the navigation benchmark: a three-robot formation
//! crossing the paper's arena through 2-6 obstacles that always leave passages wide enough for
//! the leader (obstacles are kept apart and off the walls by at least one robot width plus the
//! inflation on each side).

use super::presets;
use super::scenario::{CircleSpec, ObstacleSpec, P2, Pose, Scenario};
use crate::rng::Rng;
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
    let mut placed: Vec<(DVec2, f64)> = Vec::new();
    let mut obstacles = Vec::new();
    let mut tries = 0;
    while placed.len() < count && tries < 2000 {
        tries += 1;
        let r = rng.range(0.08, 0.25);
        let c = DVec2::new(rng.range(0.25 + r, 2.15 - r), rng.range(0.95 + r, 2.6 - r));
        let wall_gap = (c.x - r).min(2.4 - c.x - r);
        if wall_gap < 0.2
            || placed
                .iter()
                .any(|(d, s)| d.distance(c) < r + s + clearance)
        {
            continue;
        }
        placed.push((c, r));
        if rng.uniform() < 0.5 {
            obstacles.push(ObstacleSpec::Circle(CircleSpec {
                center: P2(c),
                radius: r,
            }));
        } else {
            let n = 3 + (rng.uniform() * 4.0) as usize;
            let phase = rng.range(0.0, std::f64::consts::TAU);
            let poly = (0..n)
                .map(|k| {
                    let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
                    P2(c + r * rng.range(0.7, 1.0) * DVec2::new(a.cos(), a.sin()))
                })
                .collect();
            obstacles.push(ObstacleSpec::Polygon(poly));
        }
    }
    sc.obstacles = obstacles;
    sc
}

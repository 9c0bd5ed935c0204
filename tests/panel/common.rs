//! Helpers shared by the panel tests: random simple polygons.
#![allow(dead_code)]

use glam::DVec2;
use panelnav::rng::Rng;

/// A random star-shaped polygon (simple by construction) around `center`.
pub fn random_polygon(rng: &mut Rng, center: DVec2, radius: f64) -> Vec<DVec2> {
    let n = 3 + (rng.uniform() * 6.0) as usize;
    let mut angles: Vec<f64> = (0..n)
        .map(|_| rng.range(0.0, std::f64::consts::TAU))
        .collect();
    angles.sort_by(f64::total_cmp);
    // Keep vertices apart in angle so the polygon is not a sliver.
    angles.dedup_by(|a, b| (*a - *b).abs() < 0.3);
    if angles.len() < 3 {
        angles = vec![0.0, 2.1, 4.2];
    }
    angles
        .iter()
        .map(|&a| center + radius * rng.range(0.6, 1.0) * DVec2::new(a.cos(), a.sin()))
        .collect()
}

/// `count` random polygons whose bounding discs do not overlap, in a `size` x `size` box.
pub fn random_polygons(rng: &mut Rng, count: usize, size: f64) -> Vec<Vec<DVec2>> {
    let mut centers: Vec<(DVec2, f64)> = Vec::new();
    let mut tries = 0;
    while centers.len() < count && tries < 10_000 {
        tries += 1;
        let r = rng.range(0.1, 0.35);
        let c = DVec2::new(rng.range(r, size - r), rng.range(r, size - r));
        if centers.iter().all(|(d, s)| d.distance(c) > r + s + 0.05) {
            centers.push((c, r));
        }
    }
    centers
        .iter()
        .map(|&(c, r)| random_polygon(rng, c, r))
        .collect()
}

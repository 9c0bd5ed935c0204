//! Laser hits -> clusters -> convex hulls -> closed, inflated contours, with optional memory.
//!
//! A laser sees only the near side of an obstacle: an open polyline. The panel method needs
//! closed bodies, so each cluster becomes the convex hull of its points grown by the inflation
//! radius (a stadium for a straight wall). The hull also closes concave traps such as a U opening
//! toward the robot, which is what a planner should do with a dead end it has seen into.

use super::laser::{Hit, Scan};
use crate::geometry;
use crate::geometry::Shape;
use crate::sensor::spec::Memory;
use glam::DVec2;
use std::collections::HashMap;

/// Most points an inflation arc is sampled with, whatever the arc step.
pub const MAX_ARC_SEGMENTS: usize = 6000;
/// Grid used to thin accumulated hits (m).
pub const MEMORY_CELL_M: f64 = 0.01;
/// A remembered point is forgotten only when both rays beside it reach this much farther (m).
pub const SEEN_THROUGH_MARGIN_M: f64 = 0.03;

fn memory_cell(p: DVec2) -> (i64, i64) {
    (
        (p.x / MEMORY_CELL_M).round() as i64,
        (p.y / MEMORY_CELL_M).round() as i64,
    )
}

/// True when both rays of `scan` on either side of `p` reach past it by the margin: the
/// laser sees free space where `p` was.
fn seen_through(scan: &Scan, p: DVec2) -> bool {
    let d = p - scan.origin;
    let r = d.length();
    if r >= scan.range_m || scan.rays.len() < 2 {
        return false;
    }
    let rel = |a: f64| geometry::wrap_angle(a - scan.cone_axis);
    let at = rel(d.y.atan2(d.x));
    // Rays are in increasing angle about the cone's axis.
    let i = scan.rays.partition_point(|ray| rel(ray.angle) < at);
    if i == 0 || i >= scan.rays.len() {
        return false;
    }
    let reach = scan.rays[i - 1].range_m.min(scan.rays[i].range_m);
    r < reach - SEEN_THROUGH_MARGIN_M
}

/// A remembered point this close to a hit on a moving obstacle is marked as lying on it (m):
/// the obstacle's own earlier hits, up to a few scans old.
pub const MOVING_MARK_M: f64 = 0.05;
/// A point marked moving that no ray or ring has hit for this long is forgotten (s): four
/// scans at the default rate, in which an obstacle at the random scenes' top speed moves 3.5 cm.
pub const MOVING_MEMORY_S: f64 = 2.0;

/// A remembered point within a proximity ring's reach stays only with a ring hit this close (m).
pub const TOUCH_CONFIRM_M: f64 = 0.02;

/// Obstacle perception with optional memory.
#[derive(Clone, Debug)]
pub struct Perception {
    memory: Memory,
    inflation_m: f64,
    arc_step_m: f64,
    cluster_gap_m: f64,
    points: Vec<DVec2>,
    /// Per point: when a ray or a proximity ring last hit it (s).
    seen_s: Vec<f64>,
    /// Per point: whether it lies on an obstacle the tracker saw moving.
    moving: Vec<bool>,
    /// Memory cell of each point -> its index in `points`.
    cells: HashMap<(i64, i64), usize>,
    /// Convex hull of each cluster of `points`, kept in step with them.
    hulls: Vec<Vec<DVec2>>,
    /// Forget remembered points that a newer ray passes through (for worlds that move).
    forget_seen_through: bool,
}

impl Perception {
    /// Perception that grows contours by `inflation_m`, with arcs of at most `arc_step_m`.
    pub fn new(memory: Memory, inflation_m: f64, arc_step_m: f64) -> Self {
        Perception {
            memory,
            inflation_m,
            arc_step_m,
            cluster_gap_m: inflation_m.max(0.05),
            points: Vec::new(),
            seen_s: Vec::new(),
            moving: Vec::new(),
            cells: HashMap::new(),
            hulls: Vec::new(),
            forget_seen_through: false,
        }
    }

    /// Also forget (with `on`) remembered points that a newer ray passes clear through: where
    /// an obstacle has moved on, its old points would otherwise stay as a ghost. Off for still
    /// worlds, where every remembered point is still on a surface.
    pub fn set_forgetting_seen_through(&mut self, on: bool) {
        self.forget_seen_through = on;
    }

    /// Points currently remembered (m).
    pub fn points(&self) -> &[DVec2] {
        &self.points
    }

    /// Forget everything (the world changed under us).
    pub fn clear(&mut self) {
        self.points.clear();
        self.seen_s.clear();
        self.moving.clear();
        self.cells.clear();
        self.hulls.clear();
    }

    /// Take in a scan and return the current inflated contours, named `sensed contour k`.
    pub fn update(&mut self, scan: &Scan) -> Vec<(String, Shape)> {
        self.update_with_touch(scan, &[])
    }

    /// As [`Perception::update`], also taking in `touch` points: surface points the robots'
    /// short-range proximity sensors found (they see what the laser's cone misses, such as a
    /// wall beside a follower).
    pub fn update_with_touch(&mut self, scan: &Scan, touch: &[DVec2]) -> Vec<(String, Shape)> {
        self.update_with_motion(scan, touch, 0.0, &[])
    }

    /// As [`Perception::update_with_touch`], for a world where obstacles move: the scan is
    /// taken at `time_s`, and `moving_hits` are this scan's hits (laser and touch) on obstacles
    /// the tracker sees moving. Remembered points within [`MOVING_MARK_M`] of them are marked
    /// as lying on a moving obstacle, and a marked point no ray or ring has hit for
    /// [`MOVING_MEMORY_S`] is forgotten: it is where that obstacle was, not where it is. A
    /// moving obstacle that has left the laser's cone leaves no ghost behind, while still
    /// obstacles are remembered as before.
    pub fn update_with_motion(
        &mut self,
        scan: &Scan,
        touch: &[DVec2],
        time_s: f64,
        moving_hits: &[DVec2],
    ) -> Vec<(String, Shape)> {
        if self.memory == Memory::CurrentScan {
            self.clear();
        } else if self.forget_seen_through {
            self.forget_points_seen_through(scan);
        }
        let hits = scan.rays.iter().filter_map(|ray| match ray.hit {
            Hit::Obstacle(_) => Some(ray.end(scan.origin)),
            _ => None,
        });
        for p in hits.chain(touch.iter().copied()) {
            match self.cells.get(&memory_cell(p)) {
                Some(&k) => {
                    // Hit again: fresh, and moving only if marked so below.
                    self.seen_s[k] = time_s;
                    self.moving[k] = false;
                }
                None => {
                    self.cells.insert(memory_cell(p), self.points.len());
                    self.points.push(p);
                    self.seen_s.push(time_s);
                    self.moving.push(false);
                }
            }
        }
        if !moving_hits.is_empty() || self.moving.iter().any(|&m| m) {
            self.forget_moved_on(time_s, moving_hits);
        }
        self.hulls = cluster(&self.points, self.cluster_gap_m)
            .iter()
            .map(|idx| {
                let pts: Vec<DVec2> = idx.iter().map(|&i| self.points[i]).collect();
                geometry::convex_hull(&pts)
            })
            .collect();
        self.contours()
    }

    /// Mark the points near `moving_hits` as moving and forget the marked points not hit for
    /// [`MOVING_MEMORY_S`] up to `time_s`.
    fn forget_moved_on(&mut self, time_s: f64, moving_hits: &[DVec2]) {
        let reach2 = MOVING_MARK_M * MOVING_MARK_M;
        for (p, moving) in self.points.iter().zip(self.moving.iter_mut()) {
            if !*moving && moving_hits.iter().any(|h| h.distance_squared(*p) <= reach2) {
                *moving = true;
            }
        }
        let stale: Vec<bool> = self
            .moving
            .iter()
            .zip(&self.seen_s)
            .map(|(&m, &seen)| m && time_s - seen > MOVING_MEMORY_S + 1e-9)
            .collect();
        self.retain_points(|k, _| !stale[k]);
    }

    /// Keep only the points `keep(index, point)` accepts, with their records and cells.
    fn retain_points(&mut self, keep: impl Fn(usize, DVec2) -> bool) {
        let before = self.points.len();
        let kept: Vec<usize> = (0..before).filter(|&k| keep(k, self.points[k])).collect();
        if kept.len() == before {
            return;
        }
        self.points = kept.iter().map(|&k| self.points[k]).collect();
        self.seen_s = kept.iter().map(|&k| self.seen_s[k]).collect();
        self.moving = kept.iter().map(|&k| self.moving[k]).collect();
        self.cells = self
            .points
            .iter()
            .enumerate()
            .map(|(k, &p)| (memory_cell(p), k))
            .collect();
    }

    fn forget_points_seen_through(&mut self, scan: &Scan) {
        self.retain_points(|_, p| !seen_through(scan, p));
    }

    /// Forget remembered points that the robots' proximity rings now find free: points
    /// within `reach_m` of a robot centre in `robots` with no surface point of this scan's
    /// `touch` (the rings' hits) within [`TOUCH_CONFIRM_M`]. Where an obstacle has moved on
    /// past a follower, out of the leader's sight, its old points would otherwise stay as a
    /// ghost around the follower. Only while forgetting is on (see
    /// [`Perception::set_forgetting_seen_through`]).
    pub fn forget_free_near(&mut self, robots: &[DVec2], reach_m: f64, touch: &[DVec2]) {
        if !self.forget_seen_through || self.points.is_empty() {
            return;
        }
        self.retain_points(|_, p| {
            let in_reach = robots.iter().any(|r| r.distance(p) <= reach_m);
            !in_reach || touch.iter().any(|t| t.distance(p) <= TOUCH_CONFIRM_M)
        });
    }

    /// What was sensed, before inflation: the convex hull of each cluster of remembered points
    /// (a single point or a segment for small clusters).
    pub fn sensed_hulls(&self) -> &[Vec<DVec2>] {
        &self.hulls
    }

    /// Contours of the remembered points: their clusters' hulls, inflated.
    pub fn contours(&self) -> Vec<(String, Shape)> {
        self.hulls
            .iter()
            .enumerate()
            .map(|(k, hull)| {
                (
                    format!("sensed contour {k}"),
                    Shape::Polygon(self.inflated_hull(hull)),
                )
            })
            .collect()
    }

    /// The convex hull of the cluster grown by the inflation radius: the hull of discs around
    /// the hull's vertices (the Minkowski sum with a disc, arcs sampled at the arc step). Unlike
    /// an offset polygon this is valid for any input, a single point or a straight wall included.
    fn inflated_hull(&self, pts: &[DVec2]) -> Vec<DVec2> {
        let r = self.inflation_m.max(1e-3);
        let n = geometry::circle_segments(r, self.arc_step_m, MAX_ARC_SEGMENTS);
        let discs: Vec<DVec2> = geometry::convex_hull(pts)
            .iter()
            .flat_map(|&c| geometry::circle_polygon(c, r, n, 0.0))
            .collect();
        geometry::convex_hull(&discs)
    }
}

/// Single-linkage clusters of `points` with link distance `gap` (indices, in first-seen order).
pub fn cluster(points: &[DVec2], gap: f64) -> Vec<Vec<usize>> {
    let n = points.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let gap2 = gap * gap;
    for i in 0..n {
        for j in i + 1..n {
            if points[i].distance_squared(points[j]) <= gap2 {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
    }
    let mut roots: Vec<usize> = Vec::new();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for i in 0..n {
        let r = find(&mut parent, i);
        match roots.iter().position(|&x| x == r) {
            Some(g) => groups[g].push(i),
            None => {
                roots.push(r);
                groups.push(vec![i]);
            }
        }
    }
    groups
}

/// Largest distance from a vertex of either contour to the other's boundary (a Hausdorff
/// bound); used to decide whether a re-plan is needed.
pub fn contour_distance(a: &[DVec2], b: &[DVec2]) -> f64 {
    let one_way = |p: &[DVec2], q: &[DVec2]| {
        p.iter()
            .map(|&v| geometry::closest_on_boundary(q, v).1)
            .fold(0.0, f64::max)
    };
    one_way(a, b).max(one_way(b, a))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Arena, P2};
    use crate::rng::Rng;
    use crate::sensor::laser::{self, LaserSpec};
    use crate::sensor::spec::SensorSpec;
    use crate::sensor::tracker::ContourTracker;

    #[test]
    fn a_moving_obstacle_out_of_sight_is_forgotten_and_a_still_one_is_kept() {
        // A noiseless laser, so that every remembered point lies within 1 cm of its surface.
        let spec = LaserSpec::from(&SensorSpec {
            noise_std: 0.0,
            ..SensorSpec::default()
        });
        let arena = Arena {
            min: P2(DVec2::ZERO),
            max: P2(DVec2::new(3.0, 4.0)),
        };
        let eye = DVec2::new(1.5, 0.5);
        let still = Shape::Circle {
            center: DVec2::new(1.2, 2.0),
            radius: 0.15,
        };
        let velocity = DVec2::new(0.0175, 0.0);
        let mover = |t: f64| Shape::Circle {
            center: DVec2::new(1.7, 2.0) + velocity * t,
            radius: 0.15,
        };
        let mut perception = Perception::new(Memory::Accumulate, 0.1, 0.02);
        perception.set_forgetting_seen_through(true);
        let mut tracker = ContourTracker::new();
        let mut rng = Rng::new(7);
        // Ten seconds looking at both, scanned every 0.5 s; then four looking away (the cone
        // toward a target behind the eye), while the mover goes on.
        for k in 0..=28 {
            let t = 0.5 * k as f64;
            let target = if t <= 10.0 {
                DVec2::new(1.5, 3.5)
            } else {
                DVec2::new(1.5, -3.0)
            };
            let shapes = [still.clone(), mover(t)];
            let scan = laser::scan(&spec, eye, 0.0, target, &shapes, &arena, &mut rng);
            let hits: Vec<DVec2> = scan
                .rays
                .iter()
                .filter(|r| matches!(r.hit, Hit::Obstacle(_)))
                .map(|r| r.end(scan.origin))
                .collect();
            tracker.observe(t, &hits, 0.05);
            perception.update_with_motion(&scan, &[], t, &tracker.moving_hits());
            if t == 10.0 {
                // Both are remembered while in sight.
                let near = |shape: &Shape| {
                    perception
                        .points()
                        .iter()
                        .filter(|p| shape.signed_distance(**p).abs() < 0.01)
                        .count()
                };
                assert!(near(&still) > 10 && near(&mover(t)) > 10);
            }
        }
        let points = perception.points();
        assert!(points.len() > 10, "the still obstacle is remembered");
        for p in points {
            assert!(
                still.signed_distance(*p).abs() < 0.01,
                "{p} is not on the still obstacle: a ghost of the mover"
            );
        }
        assert_eq!(perception.sensed_hulls().len(), 1);
    }

    #[test]
    fn clusters_split_on_gaps() {
        let pts = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(0.03, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.02, 0.01),
        ];
        let c = cluster(&pts, 0.05);
        assert_eq!(c, vec![vec![0, 1], vec![2, 3]]);
    }
}

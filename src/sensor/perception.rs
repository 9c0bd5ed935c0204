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
use std::collections::HashSet;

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
    cells: HashSet<(i64, i64)>,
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
            cells: HashSet::new(),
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
            if self.cells.insert(memory_cell(p)) {
                self.points.push(p);
            }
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

    fn forget_points_seen_through(&mut self, scan: &Scan) {
        let before = self.points.len();
        self.points.retain(|&p| !seen_through(scan, p));
        if self.points.len() != before {
            self.cells = self.points.iter().map(|&p| memory_cell(p)).collect();
        }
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
        let before = self.points.len();
        self.points.retain(|&p| {
            let in_reach = robots.iter().any(|r| r.distance(p) <= reach_m);
            !in_reach || touch.iter().any(|t| t.distance(p) <= TOUCH_CONFIRM_M)
        });
        if self.points.len() != before {
            self.cells = self.points.iter().map(|&p| memory_cell(p)).collect();
        }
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

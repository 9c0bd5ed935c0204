//! A wedge formation of any size behind a leader, laid out as the `swarm-7` preset is: the
//! leader in front, then rows of 2, 4, 6, ... robots.
//!
//! The rule: row `r` (1, 2, ...) lies `r * h` behind the leader, where `h` is set by the
//! leader-to-row-1 length `leg` and the spacing across a row `side`
//! (`h = sqrt(leg^2 - side^2 / 4)`); its `2 r` slots sit `side` apart, centred on the leader's
//! line. The robots fill the rows in order; a row left part-full takes its slots from the middle
//! out. Each robot is tied to its neighbours in its row (`side`, gain
//! [`ROW_GAIN`]) and to the robots ahead of it (gain [`AHEAD_GAIN`]): row 1 to the leader
//! (`leg`), later rows to the robot straight ahead (`h`) and the two diagonally ahead, so the
//! formation is triangulated. With three robots, `leg = 0.35` and `side = 0.30` this is the
//! paper's triangle.

use crate::error::{Error, Result};
use crate::geometry::Pose;
use glam::DVec2;

/// Gain of a tie to a robot ahead (the paper's leader-follower `a_0i`).
pub const AHEAD_GAIN: f64 = 4.0;
/// Gain of a tie between neighbours in a row (the paper's `a_12`).
pub const ROW_GAIN: f64 = 1.0;

/// Robot poses and formation ties of a wedge.
#[derive(Clone, Debug, PartialEq)]
pub struct Wedge {
    /// Poses, the leader first; every robot faces the leader's heading.
    pub poses: Vec<Pose>,
    /// `(i, j, D_ij)`: the tied pairs and their lengths (m).
    pub distances: Vec<(usize, usize, f64)>,
    /// `(i, j, a_ij)` for the same pairs.
    pub gains: Vec<(usize, usize, f64)>,
}

/// Row and slot of every robot after the leader, in order.
fn slots(n: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::with_capacity(n.saturating_sub(1));
    let mut row = 1;
    while out.len() + 1 < n {
        let width = 2 * row;
        let count = width.min(n - 1 - out.len());
        let start = (width - count) / 2;
        out.extend((start..start + count).map(|k| (row, k)));
        row += 1;
    }
    out
}

/// The wedge of `n` robots (at least 1) behind `leader`, with the leader-to-row-1 length `leg`
/// and the spacing across a row `side` (m, `0 < side < 2 leg`).
pub fn wedge(n: usize, leader: Pose, leg: f64, side: f64) -> Result<Wedge> {
    if n == 0 {
        return Err(Error::InvalidArgument(
            "a wedge needs at least one robot".into(),
        ));
    }
    if !(side.is_finite() && leg.is_finite() && side > 0.0 && side < 2.0 * leg) {
        return Err(Error::InvalidArgument(format!(
            "a wedge needs 0 < side < 2 leg (side {side} m, leg {leg} m)"
        )));
    }
    let h = (leg * leg - side * side / 4.0).sqrt();
    let ahead = DVec2::from_angle(leader.theta);
    let right = DVec2::new(ahead.y, -ahead.x);
    let slots = slots(n);
    let at = |row: usize, k: usize| {
        let across = (k as f64 - (2 * row - 1) as f64 / 2.0) * side;
        leader.position - ahead * (row as f64 * h) + right * across
    };
    let mut poses = vec![leader];
    poses.extend(slots.iter().map(|&(row, k)| Pose {
        position: at(row, k),
        theta: leader.theta,
    }));
    let index = |row: usize, k: usize| slots.iter().position(|&s| s == (row, k)).map(|i| i + 1);
    let mut ties = Vec::new();
    for (i, &(row, k)) in slots.iter().enumerate() {
        let me = i + 1;
        if row == 1 {
            ties.push((0, me, AHEAD_GAIN));
        } else {
            // Row `row - 1`'s slot `j` lies straight ahead of this row's slot `j + 1`.
            for j in [k.checked_sub(2), k.checked_sub(1), Some(k)]
                .into_iter()
                .flatten()
            {
                if let Some(other) = index(row - 1, j) {
                    ties.push((other, me, AHEAD_GAIN));
                }
            }
        }
        if let Some(left) = k.checked_sub(1).and_then(|l| index(row, l)) {
            ties.push((left, me, ROW_GAIN));
        }
    }
    let length = |i: usize, j: usize| poses[i].position.distance(poses[j].position);
    Ok(Wedge {
        distances: ties.iter().map(|&(i, j, _)| (i, j, length(i, j))).collect(),
        gains: ties,
        poses,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leader() -> Pose {
        Pose {
            position: DVec2::new(1.2, 0.9),
            theta: std::f64::consts::FRAC_PI_2,
        }
    }

    #[test]
    fn three_robots_make_the_papers_triangle() {
        let w = wedge(3, leader(), 0.35, 0.30).expect("fits");
        assert_eq!(w.poses.len(), 3);
        let mut sides: Vec<_> = w.distances.iter().map(|&(i, j, d)| (i, j, d)).collect();
        sides.sort_by_key(|&(i, j, _)| (i, j));
        assert_eq!(sides.len(), 3);
        for ((i, j, d), want) in sides.iter().zip([(0, 1, 0.35), (0, 2, 0.35), (1, 2, 0.30)]) {
            assert_eq!((*i, *j), (want.0, want.1));
            assert!((d - want.2).abs() < 1e-12, "{d}");
        }
        // Behind the leader, follower 1 on the leader's left.
        assert!(w.poses[1].position.y < 0.9 && w.poses[1].position.x < 1.2);
        assert!(w.poses[2].position.x > 1.2);
        let gains: Vec<f64> = w.gains.iter().map(|g| g.2).collect();
        assert_eq!(gains, vec![AHEAD_GAIN, AHEAD_GAIN, ROW_GAIN]);
    }

    #[test]
    fn every_side_has_its_length_and_bodies_keep_apart() {
        let radius = 0.065;
        for n in 1..=9 {
            let w = wedge(n, leader(), 0.30, 0.30).expect("fits");
            assert_eq!(w.poses.len(), n);
            assert_eq!(w.distances.len(), w.gains.len());
            if n >= 3 {
                // Triangulated: at least the 2 n - 3 ties of a rigid formation.
                assert!(w.distances.len() >= 2 * n - 3, "n={n}: {:?}", w.distances);
            }
            for (&(i, j, d), &(gi, gj, _)) in w.distances.iter().zip(&w.gains) {
                assert_eq!((i, j), (gi, gj));
                assert!(i != j && i < n && j < n);
                let real = w.poses[i].position.distance(w.poses[j].position);
                assert!((real - d).abs() < 1e-12, "n={n} ({i},{j})");
            }
            for i in 0..n {
                // Every follower is tied to someone.
                assert!(i == 0 || w.distances.iter().any(|t| t.0 == i || t.1 == i));
                for j in i + 1..n {
                    let gap = w.poses[i].position.distance(w.poses[j].position) - 2.0 * radius;
                    assert!(gap >= 0.1, "n={n}: robots {i} and {j} {gap} m apart");
                }
            }
        }
    }

    #[test]
    fn seven_robots_lay_out_as_swarm_7() {
        let sc = crate::sim::presets::preset("swarm-7").expect("preset");
        let w = wedge(7, sc.robots[0], 0.30, 0.30).expect("fits");
        for (a, b) in w.poses.iter().zip(&sc.robots) {
            assert!(a.position.distance(b.position) < 0.01, "{a:?} {b:?}");
        }
    }

    #[test]
    fn a_part_row_fills_from_the_middle_and_bad_sizes_are_refused() {
        let w = wedge(4, leader(), 0.30, 0.30).expect("fits");
        // The one robot of row 2 sits just off the leader's line, straight behind robot 1.
        let (p1, p3) = (w.poses[1].position, w.poses[3].position);
        assert!((p1.x - p3.x).abs() < 1e-12 && p3.y < p1.y);
        assert!(wedge(0, leader(), 0.3, 0.3).is_err());
        assert!(wedge(3, leader(), 0.1, 0.3).is_err());
        assert!(wedge(3, leader(), 0.3, f64::NAN).is_err());
    }
}

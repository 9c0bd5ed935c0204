//! Formation slots: each follower's place in the leader's frame, taken from the start poses,
//! and the line-up behind the leader that replaces a slot that is blocked.

use super::goal::Goal;
use super::sight::sight_blocked;
use crate::geometry;
use crate::panel::Body;
use crate::robot::Unicycle;
use glam::DVec2;

/// A blocked slot must be free for this long before a follower leaves the line (s).
pub const REFORM_DELAY_S: f64 = 1.0;
/// Time constant with which the formation turns to the leader's heading (s): the slots swing
/// slowly, so followers can track them while the leader weaves around obstacles.
pub const FORMATION_TURN_TIME_S: f64 = 4.0;

/// Formation slots in the leader's frame, taken from the robots' start poses, and the state of
/// the line-up that replaces them where a slot is blocked.
#[derive(Clone, Debug, PartialEq)]
pub struct Slots {
    /// Offset of each robot from the leader in the leader's frame (x ahead, y left); index 0 is
    /// the leader's own (zero).
    offsets: Vec<DVec2>,
    /// Place in line behind the leader (1 = right behind it) of each robot.
    rank: Vec<usize>,
    /// Distance between robots in line (m).
    spacing_m: f64,
    /// Per robot: since when its slot has been free while it is in line (s).
    free_since_s: Vec<Option<f64>>,
    /// Per robot: whether it is in line.
    in_line: Vec<bool>,
    /// Heading of the formation frame (rad): the leader's heading, low-pass filtered.
    frame_theta: f64,
}

impl Slots {
    /// Slots from the start poses (the leader is `robots[0]`), corrected to the formation's
    /// sides `(i, j, D_ij)`: the shape nearest to the start poses whose listed sides have the
    /// requested lengths (found by projecting each side onto its length in turn, the leader
    /// held fixed), so a scenario that starts out of formation still forms the right shape.
    pub fn new(robots: &[Unicycle], distances: &[(usize, usize, f64)]) -> Self {
        let mut shaped: Vec<Unicycle> = robots.to_vec();
        let mut p: Vec<DVec2> = robots.iter().map(|r| r.position).collect();
        let count = p.len();
        for _ in 0..500 {
            for &(i, j, want) in distances {
                if i >= count || j >= count || i == j {
                    continue;
                }
                let d = p[j] - p[i];
                let len = d.length();
                if len < 1e-9 {
                    continue;
                }
                let fix = d * ((len - want) / len);
                match (i == 0, j == 0) {
                    (true, _) => p[j] -= fix,
                    (_, true) => p[i] += fix,
                    _ => {
                        p[i] += 0.5 * fix;
                        p[j] -= 0.5 * fix;
                    }
                }
            }
        }
        for (r, q) in shaped.iter_mut().zip(&p) {
            r.position = *q;
        }
        Self::from_start(&shaped)
    }

    /// Slots exactly at the start poses: the leader is `robots[0]`.
    pub fn from_start(robots: &[Unicycle]) -> Self {
        let Some(leader) = robots.first() else {
            return Slots {
                offsets: Vec::new(),
                rank: Vec::new(),
                spacing_m: 0.0,
                free_since_s: Vec::new(),
                in_line: Vec::new(),
                frame_theta: 0.0,
            };
        };
        let offsets: Vec<DVec2> = robots
            .iter()
            .map(|r| leader_frame(leader.theta, r.position - leader.position))
            .collect();
        let mut order: Vec<usize> = (1..robots.len()).collect();
        order.sort_by(|&a, &b| {
            offsets[a]
                .length()
                .total_cmp(&offsets[b].length())
                .then(a.cmp(&b))
        });
        let mut rank = vec![0; robots.len()];
        for (k, &i) in order.iter().enumerate() {
            rank[i] = k + 1;
        }
        let spacing_m = order
            .first()
            .map_or(0.3, |&i| offsets[i].length())
            .clamp(0.2, 0.5);
        Slots {
            offsets,
            rank,
            spacing_m,
            free_since_s: vec![None; robots.len()],
            in_line: vec![false; robots.len()],
            frame_theta: leader.theta,
        }
    }

    /// Turn the formation frame toward the leader's heading `theta` over one step `dt_s`.
    pub fn turn_toward(&mut self, theta: f64, dt_s: f64) {
        let error = geometry::wrap_angle(theta - self.frame_theta);
        self.frame_theta = geometry::wrap_angle(
            self.frame_theta + error * (dt_s / FORMATION_TURN_TIME_S).min(1.0),
        );
    }

    /// The frame heading (rad) that puts the slots' centroid, seen from the leader, in the
    /// direction of the followers' centroid at `positions` (the leader first): the frame a
    /// formation that has come in behind its leader settles in, the one it holds once every
    /// follower is at its slot. `None` when either centroid sits on the leader.
    pub fn heading_toward(&self, positions: &[DVec2]) -> Option<f64> {
        let leader = *positions.first()?;
        let n = positions.len().min(self.offsets.len());
        if n < 2 {
            return None;
        }
        let count = (n - 1) as f64;
        let offsets = self.offsets[1..n].iter().sum::<DVec2>() / count;
        let followers = positions[1..n].iter().sum::<DVec2>() / count - leader;
        if offsets.length() < 1e-6 || followers.length() < 1e-6 {
            return None;
        }
        Some(geometry::wrap_angle(
            followers.to_angle() - offsets.to_angle(),
        ))
    }

    /// Formation slot of robot `i` for the leader's current position and the formation frame.
    pub fn slot(&self, leader: &Unicycle, i: usize) -> DVec2 {
        leader.position + DVec2::from_angle(self.frame_theta).rotate(self.offsets[i])
    }

    /// Give follower `i` follower `j`'s slot and `j` follower `i`'s (places in line too).
    pub fn swap(&mut self, i: usize, j: usize) {
        if i == 0 || j == 0 || i >= self.offsets.len() || j >= self.offsets.len() {
            return;
        }
        self.offsets.swap(i, j);
        self.rank.swap(i, j);
    }

    /// Update and return the goal of follower `i`: its slot when the slot is free (outside
    /// every body and in sight of the leader across no body) and has been for
    /// [`REFORM_DELAY_S`], else its place in line on the leader's `trail`.
    /// `free_area` is the `(min, max)` box a robot's centre may use (the arena less the robot's
    /// radius and a margin).
    pub fn goal(
        &mut self,
        i: usize,
        leader: &Unicycle,
        trail: &[DVec2],
        bodies: &[Body],
        free_area: (DVec2, DVec2),
        time_s: f64,
    ) -> Goal {
        let reachable = free_slot(leader.position, self.slot(leader, i), bodies, free_area);
        if reachable.is_some() {
            let since = *self.free_since_s[i].get_or_insert(time_s);
            if time_s - since >= REFORM_DELAY_S - 1e-9 {
                self.in_line[i] = false;
            }
        } else {
            self.free_since_s[i] = None;
            self.in_line[i] = true;
        }
        match reachable {
            Some(slot) if !self.in_line[i] => Goal::Slot(slot),
            _ => Goal::InLine(point_behind(trail, self.rank[i] as f64 * self.spacing_m)),
        }
    }
}

/// `v` (world frame) in the frame of a robot heading `theta`.
fn leader_frame(theta: f64, v: DVec2) -> DVec2 {
    DVec2::from_angle(-theta).rotate(v)
}

/// The formation squeezes: a slot inside a body moves to just outside it, by at most this much (m).
pub const SQUEEZE_MAX_M: f64 = 0.12;
/// How far outside a body a squeezed slot is put (m).
const SQUEEZE_MARGIN_M: f64 = 0.01;

/// The slot the formation can use: `slot` itself, or, when it lies inside a body or beyond
/// `free_area` (see [`Slots::goal`]), the nearest point just outside that body and inside the
/// area (at most [`SQUEEZE_MAX_M`] away); `None` when no such
/// point exists or a body lies between the leader and it ([`sight_blocked`]): the follower
/// must line up.
pub fn free_slot(
    leader: DVec2,
    slot: DVec2,
    bodies: &[Body],
    free_area: (DVec2, DVec2),
) -> Option<DVec2> {
    // A slot beyond the arena's wall squeezes in the same way.
    let mut point = slot.clamp(free_area.0, free_area.1.max(free_area.0));
    if point.distance(slot) > SQUEEZE_MAX_M {
        return None;
    }
    for b in bodies {
        if geometry::contains(&b.contour, point) {
            let (q, d) = geometry::closest_on_boundary(&b.contour, point);
            if d > SQUEEZE_MAX_M {
                return None;
            }
            point = q + (q - point).try_normalize()? * SQUEEZE_MARGIN_M;
        }
    }
    let outside = bodies
        .iter()
        .all(|b| !geometry::contains(&b.contour, point));
    (outside && !sight_blocked(leader, point, bodies)).then_some(point)
}

/// The point `distance_m` back along `trail` (oldest first) from its newest point; the oldest
/// point when the trail is shorter.
pub fn point_behind(trail: &[DVec2], distance_m: f64) -> DVec2 {
    let Some(&last) = trail.last() else {
        return DVec2::ZERO;
    };
    let mut left = distance_m;
    let mut here = last;
    for &p in trail.iter().rev().skip(1) {
        let d = here.distance(p);
        if d >= left && d > 0.0 {
            return here.lerp(p, left / d);
        }
        left -= d;
        here = p;
    }
    here
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(x: f64, y: f64, theta: f64) -> Unicycle {
        Unicycle {
            position: DVec2::new(x, y),
            theta,
        }
    }

    #[test]
    fn slots_turn_with_the_leader() {
        let start = [
            robot(1.0, 1.0, std::f64::consts::FRAC_PI_2),
            robot(0.85, 0.7, std::f64::consts::FRAC_PI_2),
            robot(1.15, 0.7, std::f64::consts::FRAC_PI_2),
        ];
        let slots = Slots::from_start(&start);
        // At the start every robot is in its slot.
        for (i, r) in start.iter().enumerate() {
            assert!(slots.slot(&start[0], i).distance(r.position) < 1e-12);
        }
        // The leader turned to face +x and the formation followed: the follower that was
        // behind-left is now behind-left of the new heading.
        let turned = robot(2.0, 2.0, 0.0);
        let mut slots = slots;
        for _ in 0..2000 {
            slots.turn_toward(turned.theta, 0.05);
        }
        let s1 = slots.slot(&turned, 1);
        assert!((s1 - DVec2::new(1.7, 2.15)).length() < 1e-9, "{s1}");
        assert_eq!(slots.rank[1], 1);
        assert_eq!(slots.rank[2], 2);
    }

    #[test]
    fn a_waiting_formation_turns_its_slots_to_where_its_followers_are() {
        // Wedge behind a leader facing +y, near the arena's top wall.
        let start = [
            robot(1.0, 4.0, std::f64::consts::FRAC_PI_2),
            robot(0.85, 3.7, std::f64::consts::FRAC_PI_2),
            robot(1.15, 3.7, std::f64::consts::FRAC_PI_2),
        ];
        let mut slots = Slots::from_start(&start);
        let positions: Vec<DVec2> = start.iter().map(|r| r.position).collect();
        // Followers at their slots: the frame they ask for is the one it has.
        let held = slots.heading_toward(&positions).expect("heading");
        assert!(geometry::wrap_angle(held - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // The leader has arrived facing down (-y): slots laid out behind it would lie above it,
        // beyond the wall. Turning toward the followers, still below it, keeps them below.
        let backwards = robot(1.0, 4.0, -std::f64::consts::FRAC_PI_2);
        for _ in 0..2000 {
            slots.turn_toward(backwards.theta, 0.05);
        }
        assert!(
            slots.slot(&backwards, 1).y > 4.0,
            "the leader's heading puts them above"
        );
        for _ in 0..2000 {
            let theta = slots.heading_toward(&positions).expect("heading");
            slots.turn_toward(theta, 0.05);
        }
        for (i, p) in positions.iter().enumerate().skip(1) {
            let s = slots.slot(&backwards, i);
            assert!((s - *p).length() < 1e-6, "slot {i} at {s}");
        }
        // Nothing to turn toward without followers, or with them on the leader.
        assert_eq!(slots.heading_toward(&positions[..1]), None);
        assert_eq!(slots.heading_toward(&[positions[0]; 3]), None);
    }

    #[test]
    fn slots_take_the_requested_sides_from_an_untidy_start() {
        let start = [
            robot(1.0, 1.0, std::f64::consts::FRAC_PI_2),
            robot(0.8, 0.75, std::f64::consts::FRAC_PI_2),
            robot(1.2, 0.65, std::f64::consts::FRAC_PI_2),
        ];
        let sides = [(0, 1, 0.35), (0, 2, 0.35), (1, 2, 0.30)];
        let slots = Slots::new(&start, &sides);
        let at: Vec<DVec2> = (0..3).map(|i| slots.slot(&start[0], i)).collect();
        for &(i, j, want) in &sides {
            let got = at[i].distance(at[j]);
            assert!(
                (got - want).abs() < 1e-6,
                "side {i}-{j}: {got} m, want {want} m"
            );
        }
        // Still behind the leader, left and right as at the start.
        assert!(at[1].y < 1.0 && at[2].y < 1.0 && at[1].x < at[2].x);
    }

    #[test]
    fn point_behind_walks_back_along_the_trail() {
        let trail = [DVec2::ZERO, DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0)];
        assert!((point_behind(&trail, 0.5) - DVec2::new(1.0, 0.5)).length() < 1e-12);
        assert!((point_behind(&trail, 1.5) - DVec2::new(0.5, 0.0)).length() < 1e-12);
        assert_eq!(point_behind(&trail, 5.0), DVec2::ZERO);
    }

    #[test]
    fn blocked_slot_sends_the_follower_into_line_and_it_reforms_later() {
        let start = [robot(0.0, 0.0, 0.0), robot(-0.3, 0.2, 0.0)];
        let mut slots = Slots::from_start(&start);
        let wall = Body {
            name: "wall".into(),
            sources: Vec::new(),
            // The slot lies 0.15 m inside this body: deeper than a squeeze can fix.
            contour: vec![
                DVec2::new(-0.6, 0.05),
                DVec2::new(0.6, 0.05),
                DVec2::new(0.6, 0.5),
                DVec2::new(-0.6, 0.5),
            ],
            interior: DVec2::new(0.0, 0.3),
        };
        let trail = [DVec2::new(-1.0, 0.0), DVec2::ZERO];
        let area = (DVec2::splat(-10.0), DVec2::splat(10.0));
        let g = slots.goal(1, &start[0], &trail, std::slice::from_ref(&wall), area, 0.0);
        // In line right behind the leader, one spacing back along its trail.
        assert_eq!(g, Goal::InLine(DVec2::new(-slots.spacing_m, 0.0)));
        // Free again: the follower stays in line for REFORM_DELAY_S, then takes its slot.
        assert!(matches!(
            slots.goal(1, &start[0], &trail, &[], area, 0.5),
            Goal::InLine(_)
        ));
        assert!(matches!(
            slots.goal(1, &start[0], &trail, &[], area, 0.5 + REFORM_DELAY_S),
            Goal::Slot(_)
        ));
        // A slot beyond the arena's wall: squeezed in when close, in line when far.
        let near_wall = (DVec2::splat(-10.0), DVec2::new(10.0, 0.15));
        assert_eq!(
            free_slot(DVec2::ZERO, DVec2::new(-0.3, 0.2), &[], near_wall),
            Some(DVec2::new(-0.3, 0.15))
        );
        let far_wall = (DVec2::splat(-10.0), DVec2::new(10.0, 0.0));
        assert_eq!(
            free_slot(DVec2::ZERO, DVec2::new(-0.3, 0.2), &[], far_wall),
            None
        );
    }
}

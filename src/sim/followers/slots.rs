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
/// Two followers in line trade places when the one placed behind stands this much further
/// along the leader's trail than the one placed ahead of it (m): less would let noise swap
/// them back and forth.
pub const LINE_SWAP_M: f64 = 0.1;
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
    /// Place in line behind the leader (1 = right behind it) of each robot: first by the
    /// distance from the leader at the start, then (among the followers in line) by where
    /// they stand along the trail ([`Slots::order_line`]).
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

    /// Give the followers in line their places in the order they stand along the leader's
    /// `trail` (oldest point first), the places themselves unchanged: a follower that stands
    /// ahead of one placed before it takes that one's place, so no follower has to pass
    /// another in a passage to reach its own (they would block each other). Two trade only
    /// when they stand [`LINE_SWAP_M`] out of order. `positions` are the robots' (the leader
    /// first). Returns the followers whose place changed.
    pub fn order_line(&mut self, positions: &[DVec2], trail: &[DVec2]) -> Vec<usize> {
        let count = self.rank.len().min(positions.len());
        let mut line: Vec<usize> = (1..count).filter(|&i| self.in_line[i]).collect();
        if line.len() < 2 {
            return Vec::new();
        }
        line.sort_by_key(|&i| self.rank[i]);
        // Nobody in line stands further back than the last place and a little more.
        let reach_m = (count as f64 + 2.0) * self.spacing_m + 1.0;
        let mut back_m: Vec<f64> = line
            .iter()
            .map(|&i| distance_back(trail, positions[i], reach_m))
            .collect();
        let mut changed = Vec::new();
        // Adjacent trades, as in a bubble sort: each fixes one pair out of order, so at most
        // n^2 of them.
        for _ in 0..line.len() * line.len() {
            let mut traded = false;
            for k in 0..line.len() - 1 {
                if back_m[k + 1] + LINE_SWAP_M < back_m[k] {
                    self.rank.swap(line[k], line[k + 1]);
                    changed.extend([line[k], line[k + 1]]);
                    line.swap(k, k + 1);
                    back_m.swap(k, k + 1);
                    traded = true;
                }
            }
            if !traded {
                break;
            }
        }
        changed.sort_unstable();
        changed.dedup();
        changed
    }

    /// Update and return the goal of follower `i`: its slot when the slot is free (outside
    /// every body and in sight of the leader across no body) and has been for
    /// [`REFORM_DELAY_S`], else its place in line on the leader's `trail`.
    /// `free_area` is the `(min, max)` box a robot's centre may use (the arena less the robot's
    /// radius and a margin).
    ///
    /// `settling` (the leader waits at the target): a slot is then blocked only where no
    /// squeeze frees it ([`squeezed`]), not where a body stands between it and the leader.
    /// The sight rule keeps eq. (20)'s pull toward a leader beyond a corner from pressing a
    /// follower into the wall en route; once the leader waits, no follower feels that pull
    /// (each tracks its slot, riding its own flow when far), and the rule only sent followers
    /// into line, far back along the trail, whenever a mover crossed between the leader and
    /// their slots, and back one [`REFORM_DELAY_S`] after, until the run's minute was up.
    #[allow(clippy::too_many_arguments)]
    pub fn goal(
        &mut self,
        i: usize,
        leader: &Unicycle,
        trail: &[DVec2],
        bodies: &[Body],
        free_area: (DVec2, DVec2),
        time_s: f64,
        settling: bool,
    ) -> Goal {
        let slot = self.slot(leader, i);
        let reachable = if settling {
            squeezed(slot, bodies, free_area)
        } else {
            free_slot(leader.position, slot, bodies, free_area)
        };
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
            _ => Goal::InLine(point_behind(trail, self.line_distance_m(i))),
        }
    }

    /// How far back along the trail follower `i`'s place in line lies (m): one spacing per
    /// follower in line ranked before it, and one more. The line closes up where followers
    /// ahead hold their slots: a place kept for every rank would park a follower ranked last
    /// far back along the trail, where movers keep crossing, waiting for a slot near the
    /// leader (a "behind the deepest slot held" rule was measured too and brought fewer
    /// formations home: docs/safety.md).
    fn line_distance_m(&self, i: usize) -> f64 {
        let place = 1
            + (1..self.rank.len())
                .filter(|&j| j != i && self.in_line[j] && self.rank[j] < self.rank[i])
                .count();
        place as f64 * self.spacing_m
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
    squeezed(slot, bodies, free_area).filter(|&point| !sight_blocked(leader, point, bodies))
}

/// `slot` itself, or, when it lies inside a body or beyond `free_area`, the nearest point just
/// outside that body and inside the area (at most [`SQUEEZE_MAX_M`] away); `None` when no such
/// point exists. [`free_slot`] without the leader's sight.
pub fn squeezed(slot: DVec2, bodies: &[Body], free_area: (DVec2, DVec2)) -> Option<DVec2> {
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
    outside.then_some(point)
}

/// How far back along `trail` (oldest point first) from its newest point lies the trail's
/// point nearest `p` (m), searched over the newest `reach_m` of it.
pub fn distance_back(trail: &[DVec2], p: DVec2, reach_m: f64) -> f64 {
    let Some(&last) = trail.last() else {
        return 0.0;
    };
    let (mut best_gap, mut best_back) = (last.distance(p), 0.0);
    let mut walked = 0.0;
    let mut here = last;
    for &q in trail.iter().rev().skip(1) {
        if walked > reach_m {
            break;
        }
        let len = here.distance(q);
        if len > 0.0 {
            let along = ((p - here).dot(q - here) / (len * len)).clamp(0.0, 1.0);
            let gap = here.lerp(q, along).distance(p);
            if gap < best_gap {
                (best_gap, best_back) = (gap, walked + along * len);
            }
        }
        walked += len;
        here = q;
    }
    best_back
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

    /// An axis-aligned box body from corner `lo` to corner `hi`.
    fn rect(name: &str, lo: DVec2, hi: DVec2) -> Body {
        Body {
            name: name.into(),
            sources: Vec::new(),
            contour: vec![lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)],
            interior: 0.5 * (lo + hi),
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

    /// A leader at the origin heading +x and three followers behind it.
    fn diamond_of_four() -> [Unicycle; 4] {
        [
            robot(0.0, 0.0, 0.0),
            robot(-0.3, 0.2, 0.0),
            robot(-0.3, -0.25, 0.0),
            robot(-0.6, 0.3, 0.0),
        ]
    }

    #[test]
    fn followers_in_line_take_their_places_in_the_order_they_stand() {
        let mut slots = Slots::from_start(&diamond_of_four());
        assert_eq!(slots.rank, vec![0, 1, 2, 3]);
        let trail = [DVec2::new(-3.0, 0.0), DVec2::ZERO];
        // Robot 3, placed last, stands first in the passage; robots 1 and 2 behind it.
        let positions = [
            DVec2::ZERO,
            DVec2::new(-0.6, 0.02),
            DVec2::new(-0.95, -0.01),
            DVec2::new(-0.3, 0.05),
        ];
        // Out of line nobody moves up.
        assert!(slots.order_line(&positions, &trail).is_empty());
        slots.in_line = vec![false, true, true, true];
        assert_eq!(slots.order_line(&positions, &trail), vec![1, 2, 3]);
        assert_eq!(slots.rank, vec![0, 2, 3, 1]);
        // The places themselves are the ones there were.
        assert_eq!(
            slots.order_line(&positions, &trail),
            Vec::<usize>::new(),
            "in order now"
        );
        // Less than LINE_SWAP_M out of order: they keep their places.
        let close = [
            DVec2::ZERO,
            DVec2::new(-0.6, 0.0),
            DVec2::new(-0.55, 0.0),
            DVec2::new(-0.3, 0.0),
        ];
        assert!(slots.order_line(&close, &trail).is_empty());
        // A follower at its slot keeps its place while the others trade.
        slots.in_line[3] = false;
        let swapped = [
            DVec2::ZERO,
            DVec2::new(-1.0, 0.0),
            DVec2::new(-0.4, 0.0),
            DVec2::new(-0.3, 0.2),
        ];
        assert_eq!(slots.order_line(&swapped, &trail), vec![1, 2]);
        assert_eq!(slots.rank, vec![0, 3, 2, 1]);
    }

    #[test]
    fn the_line_closes_up_where_followers_ahead_hold_their_slots() {
        let start = diamond_of_four();
        let mut slots = Slots::from_start(&start);
        let spacing_m = slots.spacing_m;
        let trail = [DVec2::new(-5.0, 0.0), DVec2::ZERO];
        let area = (DVec2::splat(-10.0), DVec2::splat(10.0));
        // Nobody holds a slot: the places are one spacing apart, in rank order.
        slots.in_line = vec![false, true, true, true];
        for i in 1..4 {
            let want_m = i as f64 * spacing_m;
            assert!((slots.line_distance_m(i) - want_m).abs() < 1e-12, "{i}");
        }
        // Followers 1 and 2 hold their slots: 3, ranked last, waits right behind the leader,
        // not three spacings back.
        slots.in_line = vec![false, false, false, true];
        assert!((slots.line_distance_m(3) - spacing_m).abs() < 1e-12);
        // Through goal(): its slot lies 0.2 m inside a wall, so it waits at that point on the
        // trail.
        let wall = Body {
            name: "wall".into(),
            sources: Vec::new(),
            contour: vec![
                DVec2::new(-1.0, 0.1),
                DVec2::new(-0.35, 0.1),
                DVec2::new(-0.35, 0.7),
                DVec2::new(-1.0, 0.7),
            ],
            interior: DVec2::new(-0.65, 0.4),
        };
        let g = slots.goal(
            3,
            &start[0],
            &trail,
            std::slice::from_ref(&wall),
            area,
            0.0,
            false,
        );
        match g {
            Goal::InLine(p) => assert!((p - DVec2::new(-spacing_m, 0.0)).length() < 1e-9, "{p}"),
            other => panic!("slot blocked, yet {other:?}"),
        }
        // Followers 1 and 3 in line, 2 at its slot: 1 first, 3 one spacing behind it.
        slots.in_line = vec![false, true, false, true];
        assert!((slots.line_distance_m(1) - spacing_m).abs() < 1e-12);
        assert!((slots.line_distance_m(3) - 2.0 * spacing_m).abs() < 1e-12);
    }

    #[test]
    fn distance_back_finds_where_a_point_stands_along_the_trail() {
        let trail = [DVec2::ZERO, DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0)];
        assert!((distance_back(&trail, DVec2::new(1.1, 0.7), 10.0) - 0.3).abs() < 1e-12);
        assert!((distance_back(&trail, DVec2::new(0.4, -0.1), 10.0) - 1.6).abs() < 1e-12);
        // Beyond the reach searched: the nearest point within it.
        assert!((distance_back(&trail, DVec2::new(0.4, -0.1), 0.5) - 1.0).abs() < 1e-12);
        assert_eq!(distance_back(&[], DVec2::ONE, 1.0), 0.0);
    }

    #[test]
    fn point_behind_walks_back_along_the_trail() {
        let trail = [DVec2::ZERO, DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0)];
        assert!((point_behind(&trail, 0.5) - DVec2::new(1.0, 0.5)).length() < 1e-12);
        assert!((point_behind(&trail, 1.5) - DVec2::new(0.5, 0.0)).length() < 1e-12);
        assert_eq!(point_behind(&trail, 5.0), DVec2::ZERO);
    }

    #[test]
    fn once_the_formation_settles_a_slot_out_of_the_leaders_sight_is_kept() {
        let start = [robot(0.0, 0.0, 0.0), robot(-0.3, 0.2, 0.0)];
        let mut slots = Slots::from_start(&start);
        // A post between the leader and the slot (the segment runs 0.24 m inside it), clear
        // of the slot itself.
        let post = rect("post", DVec2::new(-0.25, -0.3), DVec2::new(-0.05, 0.3));
        let bodies = std::slice::from_ref(&post);
        let trail = [DVec2::new(-1.0, 0.0), DVec2::ZERO];
        let area = (DVec2::splat(-10.0), DVec2::splat(10.0));
        let slot = DVec2::new(-0.3, 0.2);
        assert!(sight_blocked(DVec2::ZERO, slot, bodies));
        assert_eq!(squeezed(slot, bodies, area), Some(slot));
        // En route the post sends the follower into line.
        assert!(matches!(
            slots.goal(1, &start[0], &trail, bodies, area, 0.0, false),
            Goal::InLine(_)
        ));
        // Settling, the slot counts as free: the follower takes it once it has been free for
        // the reform delay (as after any block).
        assert!(matches!(
            slots.goal(1, &start[0], &trail, bodies, area, 0.5, true),
            Goal::InLine(_)
        ));
        let g = slots.goal(
            1,
            &start[0],
            &trail,
            bodies,
            area,
            0.5 + REFORM_DELAY_S,
            true,
        );
        assert_eq!(g, Goal::Slot(slot));
        // A slot deep inside a body stays blocked, settling or not.
        let deep = rect("block", DVec2::new(-0.6, 0.0), DVec2::new(0.0, 0.6));
        assert_eq!(squeezed(slot, std::slice::from_ref(&deep), area), None);
        assert!(matches!(
            slots.goal(
                1,
                &start[0],
                &trail,
                std::slice::from_ref(&deep),
                area,
                9.0,
                true
            ),
            Goal::InLine(_)
        ));
    }

    #[test]
    fn blocked_slot_sends_the_follower_into_line_and_it_reforms_later() {
        let start = [robot(0.0, 0.0, 0.0), robot(-0.3, 0.2, 0.0)];
        let mut slots = Slots::from_start(&start);
        // The slot lies 0.15 m inside this body: deeper than a squeeze can fix.
        let wall = rect("wall", DVec2::new(-0.6, 0.05), DVec2::new(0.6, 0.5));
        let trail = [DVec2::new(-1.0, 0.0), DVec2::ZERO];
        let area = (DVec2::splat(-10.0), DVec2::splat(10.0));
        let g = slots.goal(
            1,
            &start[0],
            &trail,
            std::slice::from_ref(&wall),
            area,
            0.0,
            false,
        );
        // In line right behind the leader, one spacing back along its trail.
        assert_eq!(g, Goal::InLine(DVec2::new(-slots.spacing_m, 0.0)));
        // Free again: the follower stays in line for REFORM_DELAY_S, then takes its slot.
        assert!(matches!(
            slots.goal(1, &start[0], &trail, &[], area, 0.5, false),
            Goal::InLine(_)
        ));
        assert!(matches!(
            slots.goal(1, &start[0], &trail, &[], area, 0.5 + REFORM_DELAY_S, false),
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

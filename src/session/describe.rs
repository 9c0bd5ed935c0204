//! The scene in words, for a screen reader's live region and the window's title: where the
//! leader is going and which side of the next obstacle it passes, how often it re-planned, a
//! stall, an arrival, what the keyboard selected. [`Narrator`] decides when a change is worth
//! saying, so that a polite live region is not read out every frame.
//!
//! Sides are seen along the direction of travel: the leader "passes the box on the left" when
//! it goes round the box's left side (the box is then on its right), the convention of the
//! circulation read-out (`sim::plan::circulation_override::side_of`).

use super::{Focus, Session};
use crate::geometry::Shape;
use crate::sim::Status;
use glam::DVec2;

/// An obstacle counts as passed when the leader's path comes this close to it (m).
pub const PASS_REACH_M: f64 = 0.5;
/// The narrator repeats the distance at most this often while nothing else changes (ms).
pub const NARRATE_EVERY_MS: f64 = 12_000.0;
/// ... and only when the leader moved at least this much closer or further (m).
pub const NARRATE_DISTANCE_M: f64 = 0.2;

/// Which side of an obstacle the leader's path goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PassSide {
    /// Round the obstacle's left side, seen along the travel direction.
    Left,
    /// Round its right side.
    Right,
    /// Through it: the plan does not know the obstacle (the laser has not seen it).
    Through,
}

impl PassSide {
    /// `left`, `right` or `through`.
    pub fn name(self) -> &'static str {
        match self {
            PassSide::Left => "left",
            PassSide::Right => "right",
            PassSide::Through => "through",
        }
    }
}

/// Which side of `shape` the path `path` passes: the side at its closest approach, if it comes
/// within [`PASS_REACH_M`] there and the closest approach is not one of its ends. Returns the
/// side and the index of the closest point.
pub fn passing_side(path: &[DVec2], shape: &Shape) -> Option<(PassSide, usize)> {
    if path.len() < 3 {
        return None;
    }
    let (i, d) = path
        .iter()
        .map(|&p| shape.signed_distance(p))
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    if d > PASS_REACH_M {
        return None;
    }
    if d < 0.0 {
        return Some((PassSide::Through, i));
    }
    if i == 0 || i + 1 == path.len() {
        return None;
    }
    let travel = path[i + 1] - path[i - 1];
    let (q, _) = shape.nearest_surface(path[i]);
    // The obstacle on the right of the travel direction: the path goes round its left side.
    let side = if travel.perp_dot(q - path[i]) < 0.0 {
        PassSide::Left
    } else {
        PassSide::Right
    };
    Some((side, i))
}

/// The name of each obstacle for read-outs: `circle`, `box`, `wall` (a thin box) or `obstacle`,
/// numbered when a scene has more than one of a kind.
pub fn obstacle_names(shapes: &[Shape]) -> Vec<String> {
    let kind = |s: &Shape| match s {
        Shape::Circle { .. } => "circle",
        Shape::Polygon(p) if p.len() == 4 => {
            let sides: Vec<f64> = (0..4).map(|k| p[k].distance(p[(k + 1) % 4])).collect();
            let (lo, hi) = sides.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
            if lo < 0.2 * hi { "wall" } else { "box" }
        }
        Shape::Polygon(_) => "obstacle",
    };
    let kinds: Vec<&str> = shapes.iter().map(kind).collect();
    kinds
        .iter()
        .enumerate()
        .map(|(k, &name)| {
            let same = kinds.iter().filter(|&&n| n == name).count();
            if same > 1 {
                let nth = kinds[..=k].iter().filter(|&&n| n == name).count();
                format!("{name} {nth}")
            } else {
                name.to_string()
            }
        })
        .collect()
}

/// What the leader is doing, in numbers and names.
#[derive(Clone, Debug, PartialEq)]
pub struct Description {
    /// The run's state (`running`, `paused`, `reached`, `stalled`, ...).
    pub state: &'static str,
    /// Leader to target (m).
    pub distance_m: f64,
    /// The next obstacle the leader's predicted path passes, and the side.
    pub passing: Option<(String, PassSide)>,
    /// Re-plans so far.
    pub replans: usize,
    /// Simulated time (s).
    pub time_s: f64,
    /// The APF ghost's state, when it is on (`running`, `stalled`, `reached`, ...).
    pub ghost: Option<&'static str>,
}

/// `1 re-plan`, `3 re-plans`.
fn replans_text(n: usize) -> String {
    format!("{n} re-plan{}", if n == 1 { "" } else { "s" })
}

impl Description {
    /// The description of `session` now.
    pub fn of(session: &Session) -> Description {
        let sim = &session.sim;
        let sc = sim.scenario();
        let leader = sim.robots().first().map_or(sc.target.0, |r| r.position);
        let names = obstacle_names(&sc.obstacles.iter().map(|o| o.shape()).collect::<Vec<_>>());
        // The next obstacle: the nearest closest approach along the path ahead.
        let ahead = session.predicted();
        let passing = sc
            .obstacles
            .iter()
            .enumerate()
            .filter_map(|(k, o)| {
                let (side, i) = passing_side(ahead, &o.shape())?;
                Some((i, names[k].clone(), side))
            })
            .min_by_key(|(i, _, _)| *i)
            .map(|(_, name, side)| (name, side));
        let state = match sim.status() {
            Status::Running if session.paused => "paused",
            Status::Running if sim.leader_arrived_s().is_some() => "arrived",
            Status::Running => "running",
            Status::Reached => "reached",
            Status::FollowersLate => "followers-late",
            Status::Stalled => "stalled",
            Status::Timeout => "timeout",
        };
        Description {
            state,
            distance_m: leader.distance(sc.target.0),
            passing,
            replans: sim.events().len(),
            time_s: sim.time_s(),
            ghost: session.ghost().map(|g| g.readout().state),
        }
    }

    /// One sentence (or two) for a live region, e.g. `Leader 1.2 m from the target, passing
    /// the box on the left; 2 re-plans.`
    pub fn text(&self) -> String {
        let d = self.distance_m;
        let way = match &self.passing {
            Some((name, PassSide::Through)) => {
                format!(", heading into the {name}, which its plan does not know yet")
            }
            Some((name, side)) => format!(", passing the {name} on the {}", side.name()),
            None => String::new(),
        };
        let replans = replans_text(self.replans);
        let mut text = match self.state {
            "reached" => format!(
                "The formation has reached the target after {:.0} s; {replans}.",
                self.time_s
            ),
            "arrived" => format!(
                "The leader has reached the target after {:.0} s; the followers are forming up.",
                self.time_s
            ),
            "followers-late" => "The leader is at the target; a follower did not make it.".into(),
            "stalled" => format!(
                "The leader has stalled {d:.1} m from the target after {:.0} s; {replans}.",
                self.time_s
            ),
            "timeout" => format!("Out of time, {d:.1} m from the target."),
            "paused" => format!("Paused. Leader {d:.1} m from the target{way}; {replans}."),
            _ => format!("Leader {d:.1} m from the target{way}; {replans}."),
        };
        match self.ghost {
            Some("stalled") => text += " The APF leader has stalled.",
            Some("reached") => text += " The APF leader has reached the target.",
            _ => {}
        }
        text
    }
}

/// Decides when the scene's description is worth saying again.
#[derive(Clone, Debug, Default)]
pub struct Narrator {
    last: Option<Description>,
    said_ms: f64,
}

impl Narrator {
    /// Forget what was said (a new scene): the next [`Narrator::update`] speaks.
    pub fn restart(&mut self) {
        self.last = None;
    }

    /// The text to say at wall time `now_ms`, if something changed: the state (a stall, an
    /// arrival, a pause), the next obstacle or its side, the ghost's state; or, while running,
    /// the distance every [`NARRATE_EVERY_MS`] when it changed by [`NARRATE_DISTANCE_M`].
    pub fn update(&mut self, session: &Session, now_ms: f64) -> Option<String> {
        let now = Description::of(session);
        let speak = match &self.last {
            None => true,
            Some(last) => {
                last.state != now.state
                    || last.passing != now.passing
                    || last.ghost != now.ghost
                    || (now.state == "running"
                        && now_ms - self.said_ms >= NARRATE_EVERY_MS
                        && (now.distance_m - last.distance_m).abs() >= NARRATE_DISTANCE_M)
            }
        };
        if !speak {
            return None;
        }
        let text = now.text();
        self.last = Some(now);
        self.said_ms = now_ms;
        Some(text)
    }
}

impl Session {
    /// The name of what `focus` selects, e.g. `box`, `vortex 2`, `target`, `leader`,
    /// `follower 1`.
    pub fn focus_name(&self, focus: Focus) -> String {
        match focus {
            Focus::Obstacle(k) => {
                let shapes: Vec<Shape> = self
                    .sim
                    .scenario()
                    .obstacles
                    .iter()
                    .map(|o| o.shape())
                    .collect();
                obstacle_names(&shapes)
                    .get(k)
                    .cloned()
                    .unwrap_or_else(|| format!("obstacle {k}"))
            }
            Focus::Element(k) => {
                let list = self.free_elements();
                let Some(e) = list.get(k) else {
                    return format!("element {k}");
                };
                let same = list.iter().filter(|f| f.kind == e.kind).count();
                let nth = list[..=k].iter().filter(|f| f.kind == e.kind).count();
                if same > 1 {
                    format!("{} {nth}", e.kind.name())
                } else {
                    e.kind.name().to_string()
                }
            }
            Focus::Target => "target".into(),
            Focus::Robot(0) => "leader".into(),
            Focus::Robot(k) => format!("follower {k}"),
        }
    }

    /// What the keyboard selected and where, with the keys that act on it; `Nothing
    /// selected.` when nothing is.
    pub fn describe_focus(&self) -> String {
        let Some(f) = self.focus() else {
            return "Nothing selected.".into();
        };
        let name = self.focus_name(f);
        let at = self
            .focus_position(f)
            .map(|p| format!(" at ({:.2}, {:.2}) m", p.x, p.y))
            .unwrap_or_default();
        let keys = match f {
            Focus::Obstacle(k) => {
                let moving = self
                    .sim
                    .scenario()
                    .obstacles
                    .get(k)
                    .is_some_and(|o| o.motion.is_some());
                format!(
                    "{}; arrows move it, q and e turn it, f flings it, x stops it, Delete removes it",
                    if moving { ", moving" } else { "" }
                )
            }
            Focus::Element(k) => {
                let s = self.free_elements().get(k).map_or(0.0, |e| e.strength);
                format!(
                    ", strength {s:+.2} m²/s; arrows move it, q and e change its strength, Delete removes it"
                )
            }
            Focus::Target => "; arrows move it".into(),
            Focus::Robot(_) if self.paused => "; arrows move it".into(),
            Focus::Robot(_) => "; pause (space) to move it".into(),
        };
        // Names are ASCII: capitalise the first letter for the sentence.
        let mut name = name;
        if let Some(first) = name.get_mut(..1) {
            first.make_ascii_uppercase();
        }
        format!("{name}{at}{keys}.")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    #[test]
    fn sides_are_seen_along_the_travel_direction() {
        let circle = Shape::Circle {
            center: DVec2::new(0.0, 1.0),
            radius: 0.2,
        };
        let up =
            |x: f64| -> Vec<DVec2> { (0..20).map(|k| DVec2::new(x, 0.1 * k as f64)).collect() };
        // Travelling up with the circle on the right (x < 0 of it): round its left side.
        assert_eq!(
            passing_side(&up(-0.4), &circle).map(|s| s.0),
            Some(PassSide::Left)
        );
        assert_eq!(
            passing_side(&up(0.4), &circle).map(|s| s.0),
            Some(PassSide::Right)
        );
        assert_eq!(
            passing_side(&up(0.05), &circle).map(|s| s.0),
            Some(PassSide::Through)
        );
        assert_eq!(passing_side(&up(1.0), &circle), None, "too far to count");
        // Travelling down, the same path passes the other side.
        let mut down = up(-0.4);
        down.reverse();
        assert_eq!(
            passing_side(&down, &circle).map(|s| s.0),
            Some(PassSide::Right)
        );
        // Ending beside it is not passing it.
        let short: Vec<DVec2> = (0..11).map(|k| DVec2::new(-0.4, 0.1 * k as f64)).collect();
        assert_eq!(passing_side(&short, &circle), None);
    }

    #[test]
    fn obstacles_are_named_by_kind_and_numbered_when_several() {
        let names = |p: &str| {
            let sc = presets::preset(p).unwrap();
            obstacle_names(&sc.obstacles.iter().map(|o| o.shape()).collect::<Vec<_>>())
        };
        assert_eq!(names("paper-fig4"), ["box", "circle"]);
        assert_eq!(names("thin-wall"), ["wall", "circle"]);
        assert_eq!(names("narrow-gap"), ["wall 1", "wall 2"]);
        assert_eq!(names("u-trap"), ["obstacle"]);
    }

    #[test]
    fn the_description_says_distance_side_and_replans() {
        let mut s = Session::new(presets::preset("cylinder").unwrap(), None).unwrap();
        s.tick(0.0).unwrap();
        let d = Description::of(&s);
        assert_eq!(d.state, "running");
        assert!((d.distance_m - 2.6).abs() < 0.01, "{d:?}");
        // The cylinder's circulation is +2 m²/s: counter-clockwise, round its right side.
        assert_eq!(d.passing, Some(("circle".to_string(), PassSide::Right)));
        assert_eq!(
            d.text(),
            "Leader 2.6 m from the target, passing the circle on the right; 1 re-plan."
        );
        s.set_obstacle_circulation(0, Some(-2.0)).unwrap();
        s.tick(1.0).unwrap();
        assert_eq!(
            Description::of(&s).passing.map(|p| p.1),
            Some(PassSide::Left)
        );
        s.paused = true;
        assert!(
            Description::of(&s)
                .text()
                .starts_with("Paused. Leader 2.6 m")
        );
    }

    #[test]
    fn the_narrator_speaks_on_changes_not_every_frame() {
        let mut s = Session::new(presets::preset("cylinder").unwrap(), None).unwrap();
        s.tick(0.0).unwrap();
        let mut n = Narrator::default();
        assert!(n.update(&s, 0.0).is_some(), "the first look is said");
        assert!(n.update(&s, 16.0).is_none(), "nothing changed");
        s.paused = true;
        assert!(n.update(&s, 32.0).unwrap().starts_with("Paused."));
        s.paused = false;
        assert!(n.update(&s, 48.0).is_some(), "running again");
        s.set_obstacle_circulation(0, Some(-2.0)).unwrap();
        s.tick(64.0).unwrap();
        let said = n.update(&s, 80.0).expect("the side changed");
        assert!(said.contains("passing the circle on the left"), "{said}");
        s.steps_per_frame = 10;
        for k in 0..40 {
            s.tick(100.0 + k as f64).unwrap();
        }
        // The leader moved on, but too soon for a repeat of the distance.
        assert!(n.update(&s, 1000.0).is_none());
        let said = n
            .update(&s, 80.0 + NARRATE_EVERY_MS)
            .expect("the distance, later");
        assert!(
            said.starts_with("Leader 2.") || said.starts_with("Leader 1."),
            "{said}"
        );
    }

    #[test]
    fn the_focus_is_named_with_its_keys() {
        let mut s = Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap();
        assert_eq!(s.describe_focus(), "Nothing selected.");
        s.focus_step(true);
        let t = s.describe_focus();
        assert!(
            t.starts_with("Box at (") && t.contains("arrows move it"),
            "{t}"
        );
        s.set_focus(Some(Focus::Robot(0)));
        assert!(s.describe_focus().ends_with("pause (space) to move it."));
        s.set_focus(Some(Focus::Robot(2)));
        assert!(s.describe_focus().starts_with("Follower 2 at"));
    }
}

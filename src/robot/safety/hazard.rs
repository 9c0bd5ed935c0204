//! What the safety filter keeps clear of: an obstacle's [`Body`] and its predicted motion as
//! a [`Hazard`] (constant velocity and spin, reflected off the arena walls it would cross).

use crate::geometry::{self, Shape};
use glam::DVec2;

/// The shape of an obstacle the filter keeps clear of: a disc or a polygon with its convex
/// hull (the tail's check uses the hull).
#[derive(Clone, Debug, PartialEq)]
pub enum Body {
    /// A disc.
    Disc {
        /// Centre (m).
        center: DVec2,
        /// Radius (m).
        radius: f64,
    },
    /// A polygon (any simple one) and its convex hull.
    Polygon {
        /// The outline (m).
        outline: Vec<DVec2>,
        /// Its convex hull (m).
        hull: Vec<DVec2>,
    },
}

impl Body {
    /// The body of an obstacle `shape`.
    pub fn of_shape(shape: &Shape) -> Self {
        match shape {
            Shape::Circle { center, radius } => Body::Disc {
                center: *center,
                radius: *radius,
            },
            Shape::Polygon(v) => Body::Polygon {
                outline: v.clone(),
                hull: geometry::convex_hull(v),
            },
        }
    }

    /// The disc round `center` that holds `shape` however it turns about that centre.
    pub fn spin_disc(shape: &Shape, center: DVec2) -> Self {
        let radius = match shape {
            Shape::Circle { center: c, radius } => c.distance(center) + radius,
            Shape::Polygon(v) => v.iter().map(|p| p.distance(center)).fold(0.0, f64::max),
        };
        Body::Disc { center, radius }
    }

    /// The `(min, max)` corners of the box round it (m).
    pub fn bounding_box(&self) -> (DVec2, DVec2) {
        match self {
            Body::Disc { center, radius } => (*center - *radius, *center + *radius),
            Body::Polygon { outline, .. } => geometry::bounds(outline),
        }
    }

    /// Signed distance from `p` to the body moved by `offset` (m).
    pub(super) fn distance(&self, p: DVec2, offset: DVec2) -> f64 {
        match self {
            Body::Disc { center, radius } => p.distance(*center + offset) - radius,
            Body::Polygon { outline, .. } => geometry::signed_distance(outline, p - offset),
        }
    }

    /// The least distance from the ray `origin + s * dir` (`s >= 0`) to the body's convex
    /// hull moved by `offset` (m; negative when the origin is inside it).
    pub(super) fn ray_distance(&self, origin: DVec2, dir: DVec2, offset: DVec2) -> f64 {
        self.sweep_distance(origin, dir, f64::INFINITY, offset)
    }

    /// The least distance from the path `origin + s * dir`, `0 <= s <= until`, to the body's
    /// convex hull moved by `offset` (m; negative when the origin is inside it): a ray when
    /// `until` is infinite.
    pub(super) fn sweep_distance(
        &self,
        origin: DVec2,
        dir: DVec2,
        until: f64,
        offset: DVec2,
    ) -> f64 {
        let o = origin - offset;
        let path = |q: DVec2| point_path_distance(q, o, dir, until);
        match self {
            Body::Disc { center, radius } => path(*center) - radius,
            Body::Polygon { hull, .. } => {
                if hull.len() < 3 {
                    return hull.iter().map(|&q| path(q)).fold(f64::INFINITY, f64::min);
                }
                if geometry::contains(hull, o) {
                    return geometry::signed_distance(hull, o);
                }
                let end = (until.is_finite()).then(|| o + dir * until);
                let mut best = f64::INFINITY;
                for k in 0..hull.len() {
                    let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
                    if dir != DVec2::ZERO
                        && geometry::ray_segment(o, dir, a, b).is_some_and(|s| s <= until)
                    {
                        return 0.0;
                    }
                    let on_edge = geometry::closest_on_segment(o, a, b).distance(o);
                    let end_on_edge = end.map_or(f64::INFINITY, |e| {
                        geometry::closest_on_segment(e, a, b).distance(e)
                    });
                    best = best.min(on_edge).min(end_on_edge).min(path(a)).min(path(b));
                }
                best
            }
        }
    }
}

/// Distance from `q` to the ray `origin + s * dir`, `s >= 0`.
pub(super) fn point_ray_distance(q: DVec2, origin: DVec2, dir: DVec2) -> f64 {
    point_path_distance(q, origin, dir, f64::INFINITY)
}

/// Distance from `q` to the path `origin + s * dir`, `0 <= s <= until`.
fn point_path_distance(q: DVec2, origin: DVec2, dir: DVec2, until: f64) -> f64 {
    let len2 = dir.length_squared();
    if len2 == 0.0 {
        return q.distance(origin);
    }
    let s = ((q - origin).dot(dir) / len2).clamp(0.0, until);
    q.distance(origin + s * dir)
}

/// An obstacle as the filter predicts it: its body now, its velocity (zero for a still one)
/// and its spin, all constant over the prediction except where the body would cross an
/// arena wall ([`Walls`]): there its velocity reflects, as the world moves it.
#[derive(Clone, Debug, PartialEq)]
pub struct Hazard {
    /// Where it is now.
    pub body: Body,
    /// Its (estimated) velocity (m/s), constant over the prediction.
    pub velocity_mps: DVec2,
    /// Its spin, if it turns.
    pub spin: Option<Spin>,
    /// The walls it reflects off, if any.
    pub walls: Option<Walls>,
}

/// The arena walls a moving hazard reflects off: a velocity component flips when the body's
/// bounding box would cross the wall on that side (the world's own rule, so a mover heading
/// into a corner is predicted coming back out of it, not going on through the wall).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walls {
    /// The body's bounding box now, `(min, max)` (m).
    pub body_box: (DVec2, DVec2),
    /// The arena's `(min, max)` corners (m).
    pub arena: (DVec2, DVec2),
}

impl Walls {
    /// How far a body moving at `velocity_mps` has gone after `t_s` (m), and its velocity
    /// then (m/s): per axis the box's low side runs back and forth over the room the arena
    /// leaves it (a triangle wave; the world reflects within a step of the same place).
    pub fn travel(&self, velocity_mps: DVec2, t_s: f64) -> (DVec2, DVec2) {
        let mut offset = velocity_mps * t_s;
        let mut velocity = velocity_mps;
        for axis in 0..2 {
            let v = velocity_mps[axis];
            let room = (self.arena.1[axis] - self.arena.0[axis])
                - (self.body_box.1[axis] - self.body_box.0[axis]);
            if v == 0.0 || room <= 0.0 {
                continue;
            }
            let start = (self.body_box.0[axis] - self.arena.0[axis]).clamp(0.0, room);
            let u = (start + v * t_s).rem_euclid(2.0 * room);
            let (at, sign) = if u <= room {
                (u, 1.0)
            } else {
                (2.0 * room - u, -1.0)
            };
            offset[axis] = at - start;
            velocity[axis] = v * sign;
        }
        (offset, velocity)
    }
}

/// A hazard's spin: a constant rate about a centre that moves with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Spin {
    /// Angular velocity (rad/s, counter-clockwise positive).
    pub rate_radps: f64,
    /// The centre it turns about, where it is now (m).
    pub center: DVec2,
    /// The disc round the centre that holds the body however it turns: what the body sweeps
    /// for ever, so what the straight tail after the horizon must miss.
    pub swept: Body,
}

impl Hazard {
    /// A hazard that stands still.
    pub fn still(body: Body) -> Self {
        Hazard::translating(body, DVec2::ZERO)
    }

    /// A hazard translating at `velocity_mps` without turning.
    pub fn translating(body: Body, velocity_mps: DVec2) -> Self {
        Hazard {
            body,
            velocity_mps,
            spin: None,
            walls: None,
        }
    }

    /// An obstacle `shape` translating at `velocity_mps` and turning at `rate_radps` about
    /// `center` (a disc spun about its own centre is only translating).
    pub fn spinning(shape: &Shape, center: DVec2, velocity_mps: DVec2, rate_radps: f64) -> Self {
        let body = Body::of_shape(shape);
        let swept = Body::spin_disc(shape, center);
        let turns_in_place =
            matches!(&body, Body::Disc { center: c, .. } if c.distance(center) < 1e-12);
        Hazard {
            body,
            velocity_mps,
            spin: (rate_radps != 0.0 && !turns_in_place).then_some(Spin {
                rate_radps,
                center,
                swept,
            }),
            walls: None,
        }
    }

    /// The same hazard reflecting off the walls of the arena `(min, max)` (a still one never
    /// reaches them).
    pub fn within(mut self, arena: (DVec2, DVec2)) -> Self {
        if self.velocity_mps != DVec2::ZERO {
            self.walls = Some(Walls {
                body_box: self.body.bounding_box(),
                arena,
            });
        }
        self
    }

    /// How far it has moved after `t_s` (m) and its velocity then (m/s).
    pub(super) fn travel(&self, t_s: f64) -> (DVec2, DVec2) {
        match &self.walls {
            Some(w) => w.travel(self.velocity_mps, t_s),
            None => (self.velocity_mps * t_s, self.velocity_mps),
        }
    }

    /// Signed distance from `p` to the hazard as predicted `t_s` ahead (m): moved by its
    /// velocity (reflected off the walls), turned by its spin (`p` taken back into the body's
    /// frame of now).
    pub(super) fn distance_at(&self, p: DVec2, t_s: f64) -> f64 {
        let q = p - self.travel(t_s).0;
        match &self.spin {
            Some(spin) => {
                let back = DVec2::from_angle(-spin.rate_radps * t_s);
                self.body
                    .distance(spin.center + back.rotate(q - spin.center), DVec2::ZERO)
            }
            None => self.body.distance(q, DVec2::ZERO),
        }
    }

    /// The fastest any point of its surface moves (m/s): translation plus spin.
    pub(super) fn top_speed_mps(&self) -> f64 {
        let spin = self.spin.as_ref().map_or(0.0, |s| match s.swept {
            Body::Disc { radius, .. } => s.rate_radps.abs() * radius,
            Body::Polygon { .. } => f64::INFINITY,
        });
        self.velocity_mps.length() + spin
    }
}

//! A 2-D laser range finder (Hokuyo URG-04LX by default) ray-cast against the true world.

use crate::geometry;
use crate::geometry::Arena;
use crate::geometry::Shape;
use crate::geometry::wrap_angle;
use crate::rng::Rng;
use crate::sensor::spec::SensorSpec;
use glam::DVec2;

/// Closest range the scanner reports (m).
pub const MIN_RANGE_M: f64 = 0.02;

/// What a ray hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hit {
    /// Nothing within range.
    Nothing,
    /// True obstacle `k`.
    Obstacle(usize),
    /// An arena wall.
    Wall,
}

/// One laser return.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// World angle of the ray (rad).
    pub angle: f64,
    /// Measured range (m), noise included; the maximum range when nothing was hit.
    pub range_m: f64,
    /// What it hit.
    pub hit: Hit,
}

impl Ray {
    /// The measured end point from `origin`.
    pub fn end(&self, origin: DVec2) -> DVec2 {
        origin + self.range_m * DVec2::new(self.angle.cos(), self.angle.sin())
    }
}

/// One scan: the rays inside the cone toward the target.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// Scanner position (m).
    pub origin: DVec2,
    /// World angle of the cone's axis (toward the target).
    pub cone_axis: f64,
    /// Half the cone's width (rad).
    pub cone_half: f64,
    /// Maximum range (m).
    pub range_m: f64,
    /// Rays inside the cone and the field of view, in increasing angle.
    pub rays: Vec<Ray>,
}

/// Scanner parameters in radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaserSpec {
    /// Maximum range (m).
    pub range_m: f64,
    /// Field of view (rad).
    pub fov: f64,
    /// Angular step (rad).
    pub resolution: f64,
    /// Cone toward the target (rad, full width).
    pub cone: f64,
    /// Range noise standard deviation (m).
    pub noise_std_m: f64,
}

impl From<&SensorSpec> for LaserSpec {
    fn from(s: &SensorSpec) -> Self {
        LaserSpec {
            range_m: s.range,
            fov: s.fov_deg.to_radians(),
            resolution: s.resolution_deg.to_radians(),
            cone: s.cone_deg.to_radians(),
            noise_std_m: s.noise_std,
        }
    }
}

/// Cast one ray from `origin` at world angle `angle` against the obstacles and walls.
pub fn cast(
    origin: DVec2,
    angle: f64,
    max_range: f64,
    obstacles: &[Shape],
    arena: &Arena,
) -> (f64, Hit) {
    let dir = DVec2::new(angle.cos(), angle.sin());
    let mut best = (max_range, Hit::Nothing);
    for (k, shape) in obstacles.iter().enumerate() {
        let t = match shape {
            Shape::Circle { center, radius } => geometry::ray_circle(origin, dir, *center, *radius),
            Shape::Polygon(p) => {
                let n = p.len();
                (0..n)
                    .filter_map(|i| geometry::ray_segment(origin, dir, p[i], p[(i + 1) % n]))
                    .reduce(f64::min)
            }
        };
        if let Some(t) = t
            && t < best.0
        {
            best = (t, Hit::Obstacle(k));
        }
    }
    for (a, b) in arena.walls() {
        if let Some(t) = geometry::ray_segment(origin, dir, a, b)
            && t < best.0
        {
            best = (t, Hit::Wall);
        }
    }
    best
}

/// Scan from a robot at `origin` with heading `theta`: only rays inside both the field of view
/// and the cone toward `target` are cast (the paper's 45 degree choice).
pub fn scan(
    spec: &LaserSpec,
    origin: DVec2,
    theta: f64,
    target: DVec2,
    obstacles: &[Shape],
    arena: &Arena,
    rng: &mut Rng,
) -> Scan {
    let to_target = target - origin;
    let cone_axis = to_target.y.atan2(to_target.x);
    let cone_half = 0.5 * spec.cone;
    let count = (spec.fov / spec.resolution).floor() as usize + 1;
    let mut rays = Vec::new();
    for k in 0..count {
        let rel = -0.5 * spec.fov + k as f64 * spec.resolution;
        let angle = wrap_angle(theta + rel);
        if wrap_angle(angle - cone_axis).abs() > cone_half {
            continue;
        }
        let (true_range, hit) = cast(origin, angle, spec.range_m, obstacles, arena);
        let (range_m, hit) = if hit == Hit::Nothing {
            (spec.range_m, hit)
        } else {
            let noisy = true_range + spec.noise_std_m * rng.normal();
            if true_range < MIN_RANGE_M {
                (MIN_RANGE_M, hit)
            } else {
                (noisy.clamp(MIN_RANGE_M, spec.range_m), hit)
            }
        };
        rays.push(Ray {
            angle,
            range_m,
            hit,
        });
    }
    rays.sort_by(|a, b| {
        wrap_angle(a.angle - cone_axis).total_cmp(&wrap_angle(b.angle - cone_axis))
    });
    Scan {
        origin,
        cone_axis,
        cone_half,
        range_m: spec.range_m,
        rays,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_hits_the_nearest_surface() {
        let arena = Arena::default();
        let obstacles = vec![Shape::Circle {
            center: DVec2::new(1.2, 1.0),
            radius: 0.2,
        }];
        let (r, hit) = cast(
            DVec2::new(1.2, 0.3),
            std::f64::consts::FRAC_PI_2,
            4.0,
            &obstacles,
            &arena,
        );
        assert_eq!(hit, Hit::Obstacle(0));
        assert!((r - 0.5).abs() < 1e-12);
        let (r, hit) = cast(
            DVec2::new(1.2, 0.3),
            -std::f64::consts::FRAC_PI_2,
            4.0,
            &obstacles,
            &arena,
        );
        assert_eq!(hit, Hit::Wall);
        assert!((r - 0.3).abs() < 1e-12);
    }

    #[test]
    fn only_the_cone_toward_the_target_is_scanned() {
        let spec = LaserSpec::from(&SensorSpec::default());
        let s = scan(
            &spec,
            DVec2::new(1.2, 0.3),
            std::f64::consts::FRAC_PI_2,
            DVec2::new(1.2, 3.0),
            &[],
            &Arena::default(),
            &mut Rng::new(0),
        );
        assert!(!s.rays.is_empty());
        assert!(
            s.rays
                .iter()
                .all(|r| wrap_angle(r.angle - s.cone_axis).abs() <= s.cone_half + 1e-12)
        );
        // 45 deg at 0.36 deg steps: 125 or 126 rays depending on how the grid aligns with the cone.
        assert!((125..=126).contains(&s.rays.len()), "{} rays", s.rays.len());
    }
}

//! The accuracy lesson: each panel method against the exact potential flow past a circular
//! cylinder in a uniform stream with circulation, as the number of panels grows.
//!
//! The exact flow is the freestream `U` plus a doublet and a point vortex `G` at the centre:
//! in polar coordinates about the centre, with `a` the freestream's angle,
//! `u_r = |U| (1 - R^2/r^2) cos(t - a)` and `u_t = -|U| (1 + R^2/r^2) sin(t - a) + G / (2 pi r)`.
//! There is no sink and no wall: this is the flow the planner's panels approximate around an
//! isolated body, without the target's sink (whose exact image system is not what the lesson
//! is about). The error is measured on a ring just off the surface, at [`RING_RATIO`] times
//! the radius (on the surface itself the discrete sheet's velocity jumps by design), relative
//! to `|U|`.

use super::{Body, FlowConditions, Method, PanelSystem, build_bodies};
use crate::error::{Error, Result};
use crate::geometry::Shape;
use glam::DVec2;
use serde::Serialize;
use std::f64::consts::TAU;

/// Radius of the ring the error is measured on, in cylinder radii.
pub const RING_RATIO: f64 = 1.1;
/// Points on that ring.
pub const RING_POINTS: usize = 360;
/// The panel counts of the lesson's curve.
pub const CURVE_PANELS: [usize; 6] = [8, 16, 32, 64, 128, 256];
/// Fewest and most panels the lesson takes (the panelling puts at least 8 on a circle).
pub const PANEL_RANGE: (usize, usize) = (8, 1024);

/// A cylinder in a uniform stream with circulation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CylinderCase {
    /// Centre (m).
    pub center: [f64; 2],
    /// Radius (m).
    pub radius_m: f64,
    /// Freestream velocity (m/s).
    pub freestream_mps: [f64; 2],
    /// Net circulation (m^2/s, counter-clockwise positive).
    pub circulation_m2ps: f64,
}

/// One method's errors against the panel count.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MethodCurve {
    /// The method's scenario name (`linear-vortex`, ...).
    pub name: &'static str,
    /// Panel counts.
    pub n: Vec<usize>,
    /// Max velocity error on the ring at each count, relative to `|U|`.
    pub max_error: Vec<f64>,
}

/// Every method's curve for one case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AccuracyCurve {
    /// The case.
    pub case: CylinderCase,
    /// Radius of the ring the error is measured on (m).
    pub ring_radius_m: f64,
    /// One curve per method, the default first.
    pub methods: Vec<MethodCurve>,
}

impl CylinderCase {
    fn center(&self) -> DVec2 {
        DVec2::from_array(self.center)
    }

    fn freestream(&self) -> DVec2 {
        DVec2::from_array(self.freestream_mps)
    }

    /// Check the case: a finite centre, a positive radius, a non-zero finite stream.
    pub fn check(&self) -> Result<()> {
        let u = self.freestream();
        if !(self.center().is_finite() && self.radius_m.is_finite() && self.radius_m > 0.0) {
            return Err(Error::InvalidArgument(format!(
                "the cylinder needs a finite centre and a positive radius (got {:?}, {})",
                self.center, self.radius_m
            )));
        }
        if !(u.is_finite() && u.length() > 0.0 && self.circulation_m2ps.is_finite()) {
            return Err(Error::InvalidArgument(format!(
                "the accuracy lesson needs a finite, non-zero freestream and a finite \
                 circulation (got {:?}, {})",
                self.freestream_mps, self.circulation_m2ps
            )));
        }
        Ok(())
    }

    /// The exact velocity at `p` (m/s), outside the cylinder.
    pub fn exact_velocity(&self, p: DVec2) -> DVec2 {
        let d = p - self.center();
        let (r, t) = (d.length(), d.y.atan2(d.x));
        let u = self.freestream();
        let (speed, a) = (u.length(), u.y.atan2(u.x));
        let k = (self.radius_m / r).powi(2);
        let ur = speed * (1.0 - k) * (t - a).cos();
        let ut = -speed * (1.0 + k) * (t - a).sin() + self.circulation_m2ps / (TAU * r);
        DVec2::new(ur * t.cos() - ut * t.sin(), ur * t.sin() + ut * t.cos())
    }

    /// The cylinder as `n` straight panels (vertices on the circle).
    pub fn bodies(&self, n: usize) -> Result<Vec<Body>> {
        let (lo, hi) = PANEL_RANGE;
        if !(lo..=hi).contains(&n) {
            return Err(Error::InvalidArgument(format!(
                "the panel count must be {lo} to {hi} (got {n})"
            )));
        }
        let shape = Shape::Circle {
            center: self.center(),
            radius: self.radius_m,
        };
        // A panel a hair longer than the circumference over n gives exactly n panels.
        let panel_length = TAU * self.radius_m / n as f64 * (1.0 + 1e-9);
        build_bodies(&[("cylinder".to_string(), shape)], 0.0, panel_length)
    }

    /// The largest velocity error of `method` with `n` panels on the ring at [`RING_RATIO`]
    /// radii, relative to `|U|`.
    pub fn max_error(&self, method: Method, n: usize) -> Result<f64> {
        self.check()?;
        let flow = PanelSystem::new(method, self.bodies(n)?)?.solve(&FlowConditions {
            freestream: self.freestream(),
            sink: None,
            circulations: vec![self.circulation_m2ps],
            wall_motions: Vec::new(),
        })?;
        let ring = RING_RATIO * self.radius_m;
        let worst = (0..RING_POINTS)
            .map(|k| {
                // Half a step off the panel vertices' angles, where no sample sits on a symmetry.
                let t = TAU * (k as f64 + 0.5) / RING_POINTS as f64;
                let p = self.center() + ring * DVec2::new(t.cos(), t.sin());
                (flow.velocity(p) - self.exact_velocity(p)).length()
            })
            .fold(0.0, f64::max);
        Ok(worst / self.freestream().length())
    }

    /// Every method's error at each of `counts` panels.
    pub fn curve(&self, counts: &[usize]) -> Result<AccuracyCurve> {
        let methods = Method::ALL
            .iter()
            .map(|&method| {
                let max_error = counts
                    .iter()
                    .map(|&n| self.max_error(method, n))
                    .collect::<Result<Vec<f64>>>()?;
                Ok(MethodCurve {
                    name: method.name(),
                    n: counts.to_vec(),
                    max_error,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(AccuracyCurve {
            case: *self,
            ring_radius_m: RING_RATIO * self.radius_m,
            methods,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case() -> CylinderCase {
        CylinderCase {
            center: [1.2, 1.6],
            radius_m: 0.4,
            freestream_mps: [0.0, 1.5],
            circulation_m2ps: 2.0,
        }
    }

    #[test]
    fn the_exact_flow_is_tangent_on_the_surface_and_the_freestream_far_away() {
        let c = case();
        for k in 0..16 {
            let t = TAU * k as f64 / 16.0;
            let n = DVec2::new(t.cos(), t.sin());
            let on = c.exact_velocity(DVec2::from_array(c.center) + c.radius_m * n);
            assert!(on.dot(n).abs() < 1e-12, "normal velocity {}", on.dot(n));
        }
        let far = c.exact_velocity(DVec2::new(1.2, 1.6) + DVec2::new(3e3, 4e3));
        assert!((far - DVec2::new(0.0, 1.5)).length() < 1e-3, "{far}");
        // The circulation round any circle about the centre is G.
        let loop_integral: f64 = (0..720)
            .map(|k| {
                let t = TAU * (k as f64 + 0.5) / 720.0;
                let tangent = DVec2::new(-t.sin(), t.cos());
                let p = DVec2::from_array(c.center) + 0.9 * DVec2::new(t.cos(), t.sin());
                c.exact_velocity(p).dot(tangent) * 0.9 * TAU / 720.0
            })
            .sum();
        assert!((loop_integral - 2.0).abs() < 1e-9, "{loop_integral}");
    }

    #[test]
    fn every_method_converges_and_the_default_is_second_order() {
        let c = case();
        let curve = c.curve(&[16, 32, 64, 128]).expect("curve");
        assert_eq!(curve.methods.len(), 3);
        assert_eq!(curve.methods[0].name, Method::default().name());
        for m in &curve.methods {
            for w in m.max_error.windows(2) {
                assert!(w[1] < w[0], "{}: {:?}", m.name, m.max_error);
            }
        }
        let linear = &curve.methods[0].max_error;
        // About 4x per doubling (h^2); at least 3x.
        assert!(linear[2] / linear[3] > 3.0, "{linear:?}");
        // The first-order methods about 2x; at least 1.6x.
        for m in &curve.methods[1..] {
            assert!(m.max_error[2] / m.max_error[3] > 1.6, "{m:?}");
        }
    }

    #[test]
    fn bad_cases_and_counts_are_refused() {
        let c = case();
        assert_eq!(c.bodies(64).expect("bodies")[0].panel_count(), 64);
        assert!(c.max_error(Method::LinearVortex, 2).is_err());
        assert!(c.max_error(Method::LinearVortex, 5000).is_err());
        let still = CylinderCase {
            freestream_mps: [0.0, 0.0],
            ..c
        };
        assert!(still.max_error(Method::LinearVortex, 32).is_err());
        let flat = CylinderCase { radius_m: 0.0, ..c };
        assert!(flat.max_error(Method::LinearVortex, 32).is_err());
    }
}

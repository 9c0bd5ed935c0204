//! Streamline tracing with an adaptive Runge-Kutta-Fehlberg 4(5) integrator in arc length.

use super::flow::Flow;
use glam::DVec2;
use serde::Serialize;

/// Why a streamline ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// Reached the sink.
    Sink,
    /// The speed fell below the stagnation threshold or the step size collapsed.
    Stagnation,
    /// Left the tracing bounds.
    LeftBounds,
    /// Reached the length limit.
    MaxLength,
    /// Entered a body (a failure of the flow; never expected).
    EnteredBody,
    /// Used up the step budget.
    MaxSteps,
}

/// Options for [`trace`].
#[derive(Clone, Copy, Debug)]
pub struct TraceOptions {
    /// Longest streamline (m).
    pub max_length: f64,
    /// Largest step (m).
    pub max_step: f64,
    /// Smallest step before declaring stagnation (m).
    pub min_step: f64,
    /// Local error tolerance per step (m).
    pub tolerance: f64,
    /// Speed below which the flow counts as stagnant (m/s).
    pub stagnation_speed: f64,
    /// Distance to the sink at which tracing stops (m).
    pub sink_radius: f64,
    /// Tracing bounds `(min, max)`.
    pub bounds: Option<(DVec2, DVec2)>,
    /// Trace against the flow instead of with it.
    pub backward: bool,
    /// Step budget.
    pub max_steps: usize,
}

impl Default for TraceOptions {
    fn default() -> Self {
        TraceOptions {
            max_length: 20.0,
            max_step: 0.02,
            min_step: 1e-7,
            tolerance: 1e-6,
            stagnation_speed: 1e-6,
            sink_radius: 0.01,
            bounds: None,
            backward: false,
            max_steps: 20_000,
        }
    }
}

/// A traced streamline.
#[derive(Clone, Debug, Serialize)]
pub struct Streamline {
    /// Points from the seed on (m).
    pub points: Vec<DVec2>,
    /// Arc length (m).
    pub length: f64,
    /// Why it ended.
    pub stop: StopReason,
}

/// Flow velocity with the wall-layer correction: within one panel length of a body surface the
/// inward normal component is removed progressively (all of it at the wall). Constant-strength
/// panels satisfy no-penetration only at their control points; between them, and near convex
/// corners where the panel velocity is singular, the discrete field leaks O(panel length) into
/// the body. The exact flow has no normal component at the wall, so this correction moves the
/// discrete field toward it and makes streamlines (and robots that follow them) stay outside.
pub fn wall_corrected_velocity(flow: &Flow, p: DVec2) -> DVec2 {
    let mut v = flow.velocity(p);
    for body in &flow.bodies {
        let layer = body_layer(body);
        let (lo, hi) = crate::geometry::bounds(&body.contour);
        if p.x < lo.x - layer || p.y < lo.y - layer || p.x > hi.x + layer || p.y > hi.y + layer {
            continue;
        }
        let (q, d) = crate::geometry::closest_on_boundary(&body.contour, p);
        if d >= layer {
            continue;
        }
        let inside = crate::geometry::contains(&body.contour, p);
        let Some(out) = (if inside { q - p } else { p - q }).try_normalize() else {
            continue;
        };
        let inward = -v.dot(out);
        let w = if inside { 1.0 } else { 1.0 - d / layer };
        if inward > 0.0 {
            v += out * (inward * w);
        }
        if inside {
            // Inside a body the discrete field means nothing: head out.
            v += out * v.length().max(1e-3);
        }
    }
    v
}

fn body_layer(body: &super::body::Body) -> f64 {
    let n = body.contour.len();
    (0..n)
        .map(|k| body.contour[k].distance(body.contour[(k + 1) % n]))
        .fold(0.0, f64::max)
}

fn direction(flow: &Flow, p: DVec2, sign: f64, min_speed: f64) -> Option<DVec2> {
    let v = wall_corrected_velocity(flow, p);
    let s = v.length();
    (s.is_finite() && s > min_speed).then(|| v * (sign / s))
}

/// Trace the streamline through `start`.
pub fn trace(flow: &Flow, start: DVec2, opts: &TraceOptions) -> Streamline {
    let sign = if opts.backward { -1.0 } else { 1.0 };
    let mut points = vec![start];
    let mut p = start;
    let mut length = 0.0;
    let mut h = opts.max_step * 0.25;
    let out = |points, length, stop| Streamline {
        points,
        length,
        stop,
    };
    for _ in 0..opts.max_steps {
        if let Some(s) = flow.sink
            && !opts.backward
            && p.distance(s.position) < opts.sink_radius
        {
            return out(points, length, StopReason::Sink);
        }
        if length >= opts.max_length {
            return out(points, length, StopReason::MaxLength);
        }
        let f = |q: DVec2| direction(flow, q, sign, opts.stagnation_speed);
        // Runge-Kutta-Fehlberg 4(5) coefficients.
        let step = |h: f64| -> Option<(DVec2, f64)> {
            let k1 = f(p)?;
            let k2 = f(p + h * (k1 / 4.0))?;
            let k3 = f(p + h * (k1 * (3.0 / 32.0) + k2 * (9.0 / 32.0)))?;
            let k4 =
                f(p + h
                    * (k1 * (1932.0 / 2197.0) - k2 * (7200.0 / 2197.0) + k3 * (7296.0 / 2197.0)))?;
            let k5 = f(p + h
                * (k1 * (439.0 / 216.0) - k2 * 8.0 + k3 * (3680.0 / 513.0)
                    - k4 * (845.0 / 4104.0)))?;
            let k6 = f(p + h
                * (-k1 * (8.0 / 27.0) + k2 * 2.0 - k3 * (3544.0 / 2565.0)
                    + k4 * (1859.0 / 4104.0)
                    - k5 * (11.0 / 40.0)))?;
            let y4 = p + h
                * (k1 * (25.0 / 216.0) + k3 * (1408.0 / 2565.0) + k4 * (2197.0 / 4104.0)
                    - k5 / 5.0);
            let y5 = p + h
                * (k1 * (16.0 / 135.0) + k3 * (6656.0 / 12825.0) + k4 * (28561.0 / 56430.0)
                    - k5 * (9.0 / 50.0)
                    + k6 * (2.0 / 55.0));
            Some((y5, (y5 - y4).length()))
        };
        let Some((next, err)) = step(h) else {
            return out(points, length, StopReason::Stagnation);
        };
        if err > opts.tolerance && h > opts.min_step {
            h = (h * 0.9 * (opts.tolerance / err).powf(0.25))
                .max(h * 0.1)
                .max(opts.min_step);
            continue;
        }
        if h <= opts.min_step && err > opts.tolerance {
            return out(points, length, StopReason::Stagnation);
        }
        if flow.body_at(next).is_some() {
            // A step that ends inside a body is too long for the wall layer: shorten it.
            if h > opts.min_step {
                h = (h * 0.25).max(opts.min_step);
                continue;
            }
            points.push(next);
            return out(points, length, StopReason::EnteredBody);
        }
        length += next.distance(p);
        p = next;
        points.push(p);
        if let Some((lo, hi)) = opts.bounds
            && (p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y)
        {
            return out(points, length, StopReason::LeftBounds);
        }
        let grow = if err > 0.0 {
            0.9 * (opts.tolerance / err).powf(0.2)
        } else {
            4.0
        };
        h = (h * grow.clamp(0.2, 4.0)).min(opts.max_step);
    }
    out(points, length, StopReason::MaxSteps)
}

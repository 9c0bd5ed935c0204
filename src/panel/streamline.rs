//! Streamline tracing with an adaptive Runge-Kutta-Fehlberg 4(5) integrator in arc length.
//!
//! The tracer follows the raw potential flow, the same field the GPU draws: no wall-layer
//! correction. With the default linear-vortex panels the flow crosses a wall between control
//! points by well under 1 % of U (see `tests/panel/accuracy.rs`). The one place where the
//! discrete field still points into a wall is the last millimetre or so around a panel
//! vertex: a straight-panel contour has a real corner there, and a vortex sheet of nonzero
//! strength turning a corner induces a logarithmically singular velocity. A streamline that
//! skims a wall that closely (its stream function within about 1e-4 U m of the wall's) would be
//! caught; when even the smallest step would cross the wall, the tracer instead steps along
//! the wall ([`Streamline::wall_slides`] counts those steps; `tests/panel/solver.rs` prints them).

use super::flow::Flow;
use super::velocity_field::VelocityField;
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
    /// Steps taken along a wall because the raw field crossed it near a panel vertex (see the
    /// module docs); 0 for almost every streamline.
    pub wall_slides: usize,
}

/// Length of one step along a wall (m).
const WALL_SLIDE_STEP_M: f64 = 2e-4;

/// A step of [`WALL_SLIDE_STEP_M`] from `p` along the wall of the body nearest `blocked` (the
/// point a minimal step would have reached), in the direction of `dir` and a little away from
/// the wall; `None` when that point is inside a body too.
fn slide_along_wall(flow: &Flow, p: DVec2, dir: DVec2, blocked: DVec2) -> Option<DVec2> {
    let body = flow.body_at(blocked)?;
    let (q, d) = crate::geometry::closest_on_boundary(&flow.bodies[body].contour, p);
    let out = if d > 0.0 {
        (p - q) / d
    } else {
        (p - blocked).try_normalize()?
    };
    let tangent = out.perp();
    let along = if tangent.dot(dir) >= 0.0 {
        tangent
    } else {
        -tangent
    };
    let next = p + along * WALL_SLIDE_STEP_M + out * (0.1 * WALL_SLIDE_STEP_M);
    flow.body_at(next).is_none().then_some(next)
}

fn direction(field: &mut VelocityField, p: DVec2, sign: f64, min_speed: f64) -> Option<DVec2> {
    let v = field.velocity(p);
    let s = v.length();
    (s.is_finite() && s > min_speed).then(|| v * (sign / s))
}

/// Trace the streamline through `start`.
pub fn trace(flow: &Flow, start: DVec2, opts: &TraceOptions) -> Streamline {
    trace_in(flow, &mut VelocityField::new(flow), start, opts)
}

/// [`trace`] on a velocity field built from `flow` (by [`VelocityField::new`]) and kept
/// between traces, so the far-field series it builds as it goes serve every trace of the
/// same flow (the topology's dividing streamlines, say).
pub fn trace_in(
    flow: &Flow,
    field: &mut VelocityField,
    start: DVec2,
    opts: &TraceOptions,
) -> Streamline {
    let sign = if opts.backward { -1.0 } else { 1.0 };
    let mut points = vec![start];
    let mut p = start;
    let mut length = 0.0;
    let mut h = opts.max_step * 0.25;
    let mut wall_slides = 0;
    let out = |points, length, stop, wall_slides| Streamline {
        points,
        length,
        stop,
        wall_slides,
    };
    for _ in 0..opts.max_steps {
        if let Some(s) = flow.sink
            && !opts.backward
            && p.distance(s.position) < opts.sink_radius
        {
            return out(points, length, StopReason::Sink, wall_slides);
        }
        if length >= opts.max_length {
            return out(points, length, StopReason::MaxLength, wall_slides);
        }
        let mut f = |q: DVec2| direction(field, q, sign, opts.stagnation_speed);
        // Runge-Kutta-Fehlberg 4(5) coefficients.
        let mut step = |h: f64| -> Option<(DVec2, f64)> {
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
            return out(points, length, StopReason::Stagnation, wall_slides);
        };
        if err > opts.tolerance && h > opts.min_step {
            h = (h * 0.9 * (opts.tolerance / err).powf(0.25))
                .max(h * 0.1)
                .max(opts.min_step);
            continue;
        }
        if h <= opts.min_step && err > opts.tolerance {
            return out(points, length, StopReason::Stagnation, wall_slides);
        }
        if flow.body_at(next).is_some() {
            // A step that ends inside a body cut a corner of the wall's curvature: shorten it.
            if h > opts.min_step {
                h = (h * 0.25).max(opts.min_step);
                continue;
            }
            let Some(dir) = f(p) else {
                return out(points, length, StopReason::Stagnation, wall_slides);
            };
            let Some(slid) = slide_along_wall(flow, p, dir, next) else {
                points.push(next);
                return out(points, length, StopReason::EnteredBody, wall_slides);
            };
            wall_slides += 1;
            length += slid.distance(p);
            p = slid;
            points.push(p);
            h = (WALL_SLIDE_STEP_M * 0.5).max(opts.min_step);
            continue;
        }
        length += next.distance(p);
        p = next;
        points.push(p);
        if let Some((lo, hi)) = opts.bounds
            && (p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y)
        {
            return out(points, length, StopReason::LeftBounds, wall_slides);
        }
        let grow = if err > 0.0 {
            0.9 * (opts.tolerance / err).powf(0.2)
        } else {
            4.0
        };
        h = (h * grow.clamp(0.2, 4.0)).min(opts.max_step);
    }
    out(points, length, StopReason::MaxSteps, wall_slides)
}

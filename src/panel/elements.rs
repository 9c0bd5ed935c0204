//! Closed-form velocity and stream function of every singular element the panel method uses.
//!
//! This file is the single CPU definition of the field; `shaders/flow.wgsl` mirrors it line for
//! line. Conventions: a source of strength `q` (m^2/s) emits `q` per unit time (a sink has
//! `q < 0`); a vortex of circulation `gamma` is positive counter-clockwise. (The paper's eqs. 5-6
//! use clockwise-positive vortices: its `Gamma_k` is `-gamma` here.) Stream functions of sources
//! take the angle continuously around each body (see [`source_panel_psi`]), so only net
//! sources (the sink at the target) leave a branch cut.

use crate::geometry::wrap_angle;
use glam::DVec2;
use std::f64::consts::{PI, TAU};

/// Squared distance below which a point element contributes nothing (avoids 1/0).
pub const CORE_RADIUS2: f64 = 1e-20;

/// Uniform flow: velocity and stream function `psi = U y - V x`.
#[inline]
pub fn freestream(p: DVec2, velocity: DVec2) -> (DVec2, f64) {
    (velocity, velocity.x * p.y - velocity.y * p.x)
}

/// Point source of strength `q` at `c` (eqs. 7-8 with `q = -Gamma_sink`).
#[inline]
pub fn point_source(p: DVec2, c: DVec2, q: f64) -> (DVec2, f64) {
    let d = p - c;
    let r2 = d.length_squared();
    if r2 < CORE_RADIUS2 {
        return (DVec2::ZERO, 0.0);
    }
    (d * (q / (TAU * r2)), q / TAU * d.y.atan2(d.x))
}

/// Point vortex of circulation `gamma` (counter-clockwise positive) at `c` (eqs. 5-6).
#[inline]
pub fn point_vortex(p: DVec2, c: DVec2, gamma: f64) -> (DVec2, f64) {
    let d = p - c;
    let r2 = d.length_squared();
    if r2 < CORE_RADIUS2 {
        return (DVec2::ZERO, 0.0);
    }
    (
        DVec2::new(-d.y, d.x) * (gamma / (TAU * r2)),
        -gamma / (2.0 * TAU) * r2.ln(),
    )
}

/// Velocity of the doublet that makes a circle of `radius` about `c` a streamline of a
/// uniform `onset` flow (the circle theorem: `F = conj(V) z + V R^2 / z`); it decays as
/// `R^2 / r^2`. Zero inside the core and at the centre.
#[inline]
pub fn cylinder_doublet(p: DVec2, c: DVec2, radius: f64, onset: DVec2) -> DVec2 {
    let d = p - c;
    let r2 = d.length_squared();
    if r2 < CORE_RADIUS2 {
        return DVec2::ZERO;
    }
    // -conj(V) R^2 / conj(d)^2, written out in real parts.
    let (dx, dy) = (d.x, d.y);
    let re = onset.x * (dx * dx - dy * dy) + onset.y * 2.0 * dx * dy;
    let im = onset.x * 2.0 * dx * dy - onset.y * (dx * dx - dy * dy);
    -DVec2::new(re, im) * (radius * radius / (r2 * r2))
}

/// A straight panel from `a` to `b` seen from a field point, in the panel's own frame.
#[derive(Clone, Copy, Debug)]
pub struct PanelFrame {
    /// Unit tangent `a -> b`.
    pub t: DVec2,
    /// Panel length (m).
    pub len: f64,
    /// Field point's coordinate along the tangent, from `a`.
    pub xi: f64,
    /// Field point's coordinate along `perp(t)` (inward for a counter-clockwise body).
    pub eta: f64,
    /// `ln(r0^2)`, `r0` = distance to `a`.
    pub ln_r0sq: f64,
    /// `ln(r1^2)`, `r1` = distance to `b`.
    pub ln_r1sq: f64,
    /// Signed angle the panel subtends at the field point (`+-pi` on the panel itself).
    pub beta: f64,
}

impl PanelFrame {
    /// Frame of panel `a-b` for field point `p`.
    #[inline]
    pub fn new(p: DVec2, a: DVec2, b: DVec2) -> Self {
        let e = b - a;
        let len = e.length();
        let t = e / len;
        let w = p - a;
        let xi = w.dot(t);
        let eta = t.perp_dot(w);
        let r0sq = (xi * xi + eta * eta).max(CORE_RADIUS2);
        let x1 = xi - len;
        let r1sq = (x1 * x1 + eta * eta).max(CORE_RADIUS2);
        let beta = (eta * len).atan2(xi * x1 + eta * eta);
        PanelFrame {
            t,
            len,
            xi,
            eta,
            ln_r0sq: r0sq.ln(),
            ln_r1sq: r1sq.ln(),
            beta,
        }
    }

    #[inline]
    fn local_to_global(&self, u_local: f64, v_local: f64) -> DVec2 {
        self.t * u_local + DVec2::new(-self.t.y, self.t.x) * v_local
    }

    /// Velocity of a unit-strength constant source panel.
    #[inline]
    pub fn source_velocity(&self) -> DVec2 {
        self.local_to_global((self.ln_r0sq - self.ln_r1sq) / (4.0 * PI), self.beta / TAU)
    }

    /// Velocity of a unit-strength constant vortex panel (counter-clockwise positive).
    #[inline]
    pub fn vortex_velocity(&self) -> DVec2 {
        self.local_to_global(-self.beta / TAU, (self.ln_r0sq - self.ln_r1sq) / (4.0 * PI))
    }

    /// Stream function of a unit-strength constant vortex panel.
    #[inline]
    pub fn vortex_psi(&self) -> f64 {
        let x1 = self.xi - self.len;
        let integral_ln_r2 = self.xi * self.ln_r0sq - x1 * self.ln_r1sq - 2.0 * self.len
            + 2.0 * self.eta * self.beta;
        -integral_ln_r2 / (2.0 * TAU)
    }
}

/// Influence of the two nodal strengths of a linear-vorticity panel (see [`linear_vortex_panel`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearVortexInfluence {
    /// Velocity per unit strength at the start node `a` (hat function `1 - s/L`).
    pub velocity_a: DVec2,
    /// Velocity per unit strength at the end node `b` (hat function `s/L`).
    pub velocity_b: DVec2,
    /// Stream function per unit strength at `a`.
    pub psi_a: f64,
    /// Stream function per unit strength at `b`.
    pub psi_b: f64,
}

impl PanelFrame {
    /// Velocities (local tangential `u`, local `perp(t)` component `v`) of the two hat
    /// functions of a linear-vorticity panel, per unit nodal strength:
    /// `((u_a, v_a), (u_b, v_b))`.
    ///
    /// With `J0 = (ln r0^2 - ln r1^2) / 2` and the first moments
    /// `I1 = int s eta / r^2 ds = xi beta - eta J0` and
    /// `J1 = int s (xi - s) / r^2 ds = xi J0 - L + eta beta`, the ramp `s / L` induces
    /// `u = -I1 / (2 pi L)`, `v = J1 / (2 pi L)`; the start node's hat is the constant sheet minus the ramp.
    #[inline]
    pub fn linear_vortex_local(&self) -> ((f64, f64), (f64, f64)) {
        let j0 = 0.5 * (self.ln_r0sq - self.ln_r1sq);
        let i1 = self.xi * self.beta - self.eta * j0;
        let j1 = self.xi * j0 - self.len + self.eta * self.beta;
        let ub = -i1 / (TAU * self.len);
        let vb = j1 / (TAU * self.len);
        let u0 = -self.beta / TAU;
        let v0 = j0 / TAU;
        ((u0 - ub, v0 - vb), (ub, vb))
    }

    /// Velocity and stream function of the two hat functions of a linear-vorticity panel.
    ///
    /// Stream function of a vortex sheet: `psi = -1/(4 pi) int gamma(s) ln r^2 ds`, with
    /// `K0 = int ln r^2 ds` (see [`PanelFrame::vortex_psi`]) and
    /// `K1 = int s ln r^2 ds = xi K0 - (r0^2 ln r0^2 - r1^2 ln r1^2) / 2 + L (2 xi - L) / 2`.
    /// Both are single-valued: the element leaves no branch cut.
    #[inline]
    pub fn linear_vortex(&self) -> LinearVortexInfluence {
        let ((ua, va), (ub, vb)) = self.linear_vortex_local();
        let x1 = self.xi - self.len;
        let r0sq = self.xi * self.xi + self.eta * self.eta;
        let r1sq = x1 * x1 + self.eta * self.eta;
        let k0 = self.xi * self.ln_r0sq - x1 * self.ln_r1sq - 2.0 * self.len
            + 2.0 * self.eta * self.beta;
        let k1 = self.xi * k0 - 0.5 * (r0sq * self.ln_r0sq - r1sq * self.ln_r1sq)
            + 0.5 * self.len * (2.0 * self.xi - self.len);
        let psi_b = -k1 / (2.0 * TAU * self.len);
        let psi_a = -k0 / (2.0 * TAU) - psi_b;
        LinearVortexInfluence {
            velocity_a: self.local_to_global(ua, va),
            velocity_b: self.local_to_global(ub, vb),
            psi_a,
            psi_b,
        }
    }
}

/// Velocity and stream function at `p` of a vortex sheet on panel `a-b` whose strength (m/s,
/// counter-clockwise positive) varies linearly from `gamma_a` at `a` to `gamma_b` at `b`
/// (XFOIL's linear-vorticity element).
#[inline]
pub fn linear_vortex_panel(
    p: DVec2,
    a: DVec2,
    b: DVec2,
    gamma_a: f64,
    gamma_b: f64,
) -> (DVec2, f64) {
    let f = PanelFrame::new(p, a, b);
    let inf = f.linear_vortex();
    (
        inf.velocity_a * gamma_a + inf.velocity_b * gamma_b,
        inf.psi_a * gamma_a + inf.psi_b * gamma_b,
    )
}

/// Velocity a linear-vorticity panel induces at its own midpoint, on the fluid (outer) side
/// of a counter-clockwise body: half the sheet strength along the tangent (the jump) plus
/// the normal part `(gamma_b - gamma_a) / (2 pi)` along the outward normal, which is finite
/// and the same on both sides.
#[inline]
pub fn linear_vortex_self_velocity(a: DVec2, b: DVec2, gamma_a: f64, gamma_b: f64) -> DVec2 {
    let t = (b - a).normalize();
    let outward = DVec2::new(t.y, -t.x);
    t * (0.25 * (gamma_a + gamma_b)) + outward * ((gamma_b - gamma_a) / TAU)
}

/// Stream function of a unit-strength constant source panel seen from `p`, and the angle of
/// `p` as seen from the panel's end vertex.
///
/// A source's stream function is its strength times the angle of `p` seen from it. Along one
/// closed body that angle is taken continuously (`start_angle` is the angle seen from this
/// panel's start, i.e. the previous panel's returned end angle; `None` starts a body on the
/// principal branch). Because `p` lies outside the contour the angle returns to its start value
/// after a full lap, so a body whose sources sum to zero has a single-valued, seam-free stream
/// function; only the net sink at the target keeps a branch cut.
pub fn source_panel_psi(f: &PanelFrame, start_angle: Option<f64>) -> (f64, f64) {
    let alpha = f.t.y.atan2(f.t.x);
    let x1 = f.xi - f.len;
    let phi0 = f.eta.atan2(f.xi);
    let phi1 = f.eta.atan2(x1);
    let g0 = alpha + phi0;
    let turns = match start_angle {
        None => ((wrap_angle(g0) - g0) / TAU).round(),
        Some(th) => ((th - g0) / TAU).round(),
    };
    let base = alpha + TAU * turns;
    // Integral over the panel of the local angle atan2(eta, xi - s): antiderivative
    // F(t) = t atan2(eta, t) + eta/2 ln(t^2 + eta^2), evaluated between xi - L and xi.
    let local = f.xi * phi0 - x1 * phi1 + 0.5 * f.eta * (f.ln_r0sq - f.ln_r1sq);
    ((local + base * f.len) / TAU, base + phi1)
}

/// Velocity and stream function of a constant source (`sigma`) + constant vortex (`gamma`)
/// panel `a-b` at `p`, continuing the angle branch `start_angle` of the body (see
/// [`source_panel_psi`]); also returns the end angle for the next panel.
#[inline]
pub fn panel(
    p: DVec2,
    a: DVec2,
    b: DVec2,
    sigma: f64,
    gamma: f64,
    start_angle: Option<f64>,
) -> (DVec2, f64, f64) {
    let f = PanelFrame::new(p, a, b);
    let (src_psi, end_angle) = source_panel_psi(&f, start_angle);
    let vel = f.source_velocity() * sigma + f.vortex_velocity() * gamma;
    (vel, src_psi * sigma + f.vortex_psi() * gamma, end_angle)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Numerical integration of point elements along the panel, for checking closed forms. The
    /// source angle is unwrapped along the panel from its principal value at `a`, the branch
    /// [`source_panel_psi`] uses.
    fn quadrature(p: DVec2, a: DVec2, b: DVec2, sigma: f64, gamma: f64) -> (DVec2, f64) {
        let n = 20000;
        let len = a.distance(b);
        let ds = len / n as f64;
        let mut vel = DVec2::ZERO;
        let mut psi = 0.0;
        let d0 = p - a;
        let mut angle = d0.y.atan2(d0.x);
        for k in 0..n {
            let c = a.lerp(b, (k as f64 + 0.5) / n as f64);
            let (v1, _) = point_source(p, c, sigma * ds);
            let (v2, p2) = point_vortex(p, c, gamma * ds);
            let d = p - c;
            angle += wrap_angle(d.y.atan2(d.x) - angle);
            vel += v1 + v2;
            psi += p2 + sigma * ds * angle / TAU;
        }
        (vel, psi)
    }

    #[test]
    fn panel_matches_quadrature_of_point_elements() {
        let a = DVec2::new(0.3, -0.2);
        let b = DVec2::new(-0.1, 0.4);
        for p in [
            DVec2::new(1.0, 1.0),
            DVec2::new(-1.0, 0.1),
            DVec2::new(0.2, -1.3),
            DVec2::new(-0.9, 0.05),
            DVec2::new(0.5, 0.6),
        ] {
            for (s, g) in [(1.0, 0.0), (0.0, 1.0), (0.7, -0.4)] {
                let (v, psi, _) = panel(p, a, b, s, g, None);
                let (vq, psiq) = quadrature(p, a, b, s, g);
                assert!((v - vq).length() < 1e-6, "velocity at {p}: {v} vs {vq}");
                assert!((psi - psiq).abs() < 1e-6, "psi at {p}: {psi} vs {psiq}");
            }
        }
    }

    /// `(u, v) = (d psi/dy, -d psi/dx)` by central differences at every point, to 1e-6.
    fn assert_psi_gives_velocity(field: impl Fn(DVec2) -> (DVec2, f64), points: &[DVec2]) {
        let h = 1e-6;
        for &p in points {
            let (v, _) = field(p);
            let psi = |q: DVec2| field(q).1;
            let u_fd = (psi(p + DVec2::Y * h) - psi(p - DVec2::Y * h)) / (2.0 * h);
            let v_fd = -(psi(p + DVec2::X * h) - psi(p - DVec2::X * h)) / (2.0 * h);
            assert!(
                (v.x - u_fd).abs() < 1e-6 && (v.y - v_fd).abs() < 1e-6,
                "{v} vs ({u_fd}, {v_fd}) at {p}"
            );
        }
    }

    #[test]
    fn psi_derivatives_give_velocity() {
        let (a, b) = (DVec2::new(0.0, 0.0), DVec2::new(0.5, 0.2));
        assert_psi_gives_velocity(
            |q| {
                let (v, psi, _) = panel(q, a, b, 0.8, 0.3, None);
                (v, psi)
            },
            &[
                DVec2::new(0.2, 0.7),
                DVec2::new(-0.4, -0.3),
                DVec2::new(1.2, 0.1),
            ],
        );
    }

    #[test]
    fn a_cylinder_doublet_makes_its_circle_a_streamline_with_the_exact_surface_speed() {
        let c = DVec2::new(0.4, -0.3);
        let radius = 0.15;
        let onset = DVec2::new(0.7, -0.4);
        for k in 0..36 {
            let t = k as f64 * TAU / 36.0;
            let n = DVec2::new(t.cos(), t.sin());
            let v = onset + cylinder_doublet(c + n * radius, c, radius, onset);
            // No flow through the circle; the surface speed is 2 |V| sin(angle from V).
            assert!(v.dot(n).abs() < 1e-12, "{k}: {v}");
            let exact = 2.0 * onset.length() * onset.normalize().perp_dot(n).abs();
            assert!(
                (v.length() - exact).abs() < 1e-12,
                "{k}: {} vs {exact}",
                v.length()
            );
        }
        // Far away the doublet fades as R^2 / r^2.
        let far = cylinder_doublet(c + DVec2::new(30.0, 0.0), c, radius, onset);
        assert!(far.length() <= onset.length() * (radius / 30.0).powi(2) * (1.0 + 1e-12));
    }

    /// Midpoint-rule integral of point vortices along a linearly varying sheet.
    fn linear_quadrature(p: DVec2, a: DVec2, b: DVec2, ga: f64, gb: f64) -> (DVec2, f64) {
        let n = 20000;
        let ds = a.distance(b) / n as f64;
        let mut vel = DVec2::ZERO;
        let mut psi = 0.0;
        for k in 0..n {
            let s = (k as f64 + 0.5) / n as f64;
            let (v, ps) = point_vortex(p, a.lerp(b, s), (ga + (gb - ga) * s) * ds);
            vel += v;
            psi += ps;
        }
        (vel, psi)
    }

    #[test]
    fn linear_vortex_matches_quadrature_of_point_vortices() {
        let a = DVec2::new(0.3, -0.2);
        let b = DVec2::new(-0.1, 0.4);
        for p in [
            DVec2::new(1.0, 1.0),
            DVec2::new(-1.0, 0.1),
            DVec2::new(0.2, -1.3),
            DVec2::new(0.12, 0.1),
            DVec2::new(5.0, -3.0),
        ] {
            for (ga, gb) in [(1.0, 0.0), (0.0, 1.0), (0.7, -0.4)] {
                let (v, psi) = linear_vortex_panel(p, a, b, ga, gb);
                let (vq, psiq) = linear_quadrature(p, a, b, ga, gb);
                assert!((v - vq).length() < 1e-7, "velocity at {p}: {v} vs {vq}");
                assert!((psi - psiq).abs() < 1e-7, "psi at {p}: {psi} vs {psiq}");
            }
        }
    }

    #[test]
    fn linear_vortex_psi_derivatives_give_velocity() {
        let (a, b) = (DVec2::new(0.0, 0.0), DVec2::new(0.5, 0.2));
        assert_psi_gives_velocity(
            |q| linear_vortex_panel(q, a, b, 0.8, -0.3),
            &[
                DVec2::new(0.2, 0.7),
                DVec2::new(-0.4, -0.3),
                DVec2::new(1.2, 0.1),
                DVec2::new(0.3, 0.1),
            ],
        );
    }

    #[test]
    fn linear_vortex_self_velocity_is_the_outer_limit() {
        let a = DVec2::new(0.1, 0.2);
        let b = DVec2::new(0.6, -0.1);
        let t = (b - a).normalize();
        let outward = DVec2::new(t.y, -t.x);
        let mid = 0.5 * (a + b);
        let (ga, gb) = (0.9, -0.5);
        let exact = linear_vortex_self_velocity(a, b, ga, gb);
        let outer = linear_vortex_panel(mid + outward * 1e-9, a, b, ga, gb).0;
        let inner = linear_vortex_panel(mid - outward * 1e-9, a, b, ga, gb).0;
        assert!((outer - exact).length() < 1e-7, "{outer} vs {exact}");
        // The sheet's tangential jump is its strength at the midpoint; the normal part is continuous.
        assert!(((outer - inner).dot(t) - 0.5 * (ga + gb)).abs() < 1e-7);
        assert!((outer - inner).dot(outward).abs() < 1e-7);
    }

    #[test]
    fn source_jump_on_panel_is_half_sigma() {
        let a = DVec2::new(0.0, 0.0);
        let b = DVec2::new(1.0, 0.0);
        let above = panel(DVec2::new(0.5, 1e-9), a, b, 2.0, 0.0, None).0;
        let below = panel(DVec2::new(0.5, -1e-9), a, b, 2.0, 0.0, None).0;
        assert!((above.y - 1.0).abs() < 1e-6 && (below.y + 1.0).abs() < 1e-6);
    }
}

//! The solved potential flow: freestream + sink + singularities, evaluated anywhere.

use super::body::Body;
use super::elements;
use super::motion::RigidMotion;
use glam::DVec2;

/// The attracting sink placed at the target (eqs. 7-8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sink {
    /// Target position (m).
    pub position: DVec2,
    /// Volume flux absorbed (m^2/s); the paper's `Gamma_sink`.
    pub strength: f64,
}

/// One singular element with its solved strength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Element {
    /// Constant source (`sigma`, m/s) + constant vortex (`gamma`, m/s) panel from `a` to `b`.
    Panel {
        /// Start vertex.
        a: DVec2,
        /// End vertex.
        b: DVec2,
        /// Source strength per unit length.
        sigma: f64,
        /// Vortex strength per unit length (counter-clockwise positive).
        gamma: f64,
    },
    /// Vortex sheet whose strength (m/s, counter-clockwise positive) varies linearly from
    /// `gamma_a` at `a` to `gamma_b` at `b`; neighbouring panels share their nodal values.
    LinearVortex {
        /// Start vertex.
        a: DVec2,
        /// End vertex.
        b: DVec2,
        /// Sheet strength at `a`.
        gamma_a: f64,
        /// Sheet strength at `b`.
        gamma_b: f64,
    },
    /// Point source of strength `q` (m^2/s) inside a body that carries velocity but no stream
    /// function: the linear-vortex method's absorber of the discrete flux mismatch. A net
    /// source's stream function must jump by `q` across a cut reaching infinity; dropping it
    /// keeps the isolines seam-free and moves them by at most `|q| / 2`, where `|q|` is
    /// a few 1e-4 U m at most, with a sink right beside a body (the `panel_accuracy` test prints it).
    FluxSource {
        /// Position (strictly inside its body).
        pos: DVec2,
        /// Strength.
        q: f64,
    },
    /// Point vortex of circulation `gamma` (m^2/s, counter-clockwise positive).
    PointVortex {
        /// Position.
        pos: DVec2,
        /// Circulation.
        gamma: f64,
    },
    /// Point source of strength `q` (m^2/s).
    PointSource {
        /// Position.
        pos: DVec2,
        /// Strength.
        q: f64,
    },
}

impl Element {
    /// Velocity and stream function induced at `p` by this element alone.
    #[inline]
    pub fn eval(&self, p: DVec2) -> (DVec2, f64) {
        let (v, psi, _) = self.eval_continuing(p, None);
        (v, psi)
    }

    /// As [`Element::eval`], continuing a body's angle branch for panels (see
    /// [`elements::source_panel_psi`]); returns the branch for the next panel.
    #[inline]
    pub fn eval_continuing(&self, p: DVec2, branch: Option<f64>) -> (DVec2, f64, Option<f64>) {
        match *self {
            Element::Panel { a, b, sigma, gamma } => {
                let (v, psi, end) = elements::panel(p, a, b, sigma, gamma, branch);
                (v, psi, Some(end))
            }
            Element::LinearVortex {
                a,
                b,
                gamma_a,
                gamma_b,
            } => {
                let (v, psi) = elements::linear_vortex_panel(p, a, b, gamma_a, gamma_b);
                (v, psi, None)
            }
            Element::FluxSource { pos, q } => {
                let (v, _) = elements::point_source(p, pos, q);
                (v, 0.0, None)
            }
            Element::PointVortex { pos, gamma } => {
                let (v, psi) = elements::point_vortex(p, pos, gamma);
                (v, psi, None)
            }
            Element::PointSource { pos, q } => {
                let (v, psi) = elements::point_source(p, pos, q);
                (v, psi, None)
            }
        }
    }
}

/// A potential flow that can be evaluated at any point (eqs. 11-12).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flow {
    /// Uniform freestream velocity (m/s).
    pub freestream: DVec2,
    /// Sink at the target, if any.
    pub sink: Option<Sink>,
    /// Solved singular elements.
    pub elements: Vec<Element>,
    /// The bodies the elements represent.
    pub bodies: Vec<Body>,
    /// Net circulation of each body (m^2/s, counter-clockwise positive).
    pub circulations: Vec<f64>,
    /// Rigid motion of each body's walls (empty: every body at rest).
    pub wall_motions: Vec<RigidMotion>,
}

impl Flow {
    /// Freestream + sink only, no obstacles.
    pub fn free(freestream: DVec2, sink: Option<Sink>) -> Self {
        Flow {
            freestream,
            sink,
            ..Default::default()
        }
    }

    /// Velocity of the freestream and the sink alone at `p`.
    #[inline]
    pub fn external(&self, p: DVec2) -> (DVec2, f64) {
        let (mut v, mut psi) = elements::freestream(p, self.freestream);
        if let Some(s) = self.sink {
            let (vs, ps) = elements::point_source(p, s.position, -s.strength);
            v += vs;
            psi += ps;
        }
        (v, psi)
    }

    /// Velocity (m/s) and stream function (m^2/s) at `p`.
    ///
    /// The stream function is single-valued outside the bodies: a body's source panels leave a
    /// branch cut (along -x from its first vertex) whose jump is the body's net source `Q`,
    /// zero in the exact solution but about 1e-3 U m after discretisation, enough to shift
    /// drawn isolines. A stream-function-only point source `-Q` at the first vertex cancels
    /// that cut; velocities are untouched and `psi` changes by at most `|Q| / 2`.
    pub fn eval(&self, p: DVec2) -> (DVec2, f64) {
        let (mut v, mut psi) = self.external(p);
        // Panels of one body are stored in order around it; a panel that starts where the
        // previous one ended continues its angle branch.
        let mut branch: Option<f64> = None;
        let mut prev_end: Option<DVec2> = None;
        // First vertex and net source of the body being summed.
        let mut body: Option<(DVec2, f64)> = None;
        let close = |body: &mut Option<(DVec2, f64)>, psi: &mut f64| {
            if let Some((first, q)) = body.take() {
                let d = p - first;
                *psi -= q / std::f64::consts::TAU * d.y.atan2(d.x);
            }
        };
        for e in &self.elements {
            let continues = match (e, prev_end) {
                (Element::Panel { a, .. }, Some(end)) => *a == end,
                _ => false,
            };
            if !continues {
                close(&mut body, &mut psi);
            }
            let (ve, pe, next) = e.eval_continuing(p, if continues { branch } else { None });
            v += ve;
            psi += pe;
            branch = next;
            prev_end = match *e {
                Element::Panel { a, b, sigma, .. } => {
                    body.get_or_insert((a, 0.0)).1 += sigma * a.distance(b);
                    Some(b)
                }
                _ => None,
            };
        }
        close(&mut body, &mut psi);
        (v, psi)
    }

    /// Velocity at `p` (m/s).
    pub fn velocity(&self, p: DVec2) -> DVec2 {
        self.eval(p).0
    }

    /// Index of the body containing `p`, if any.
    pub fn body_at(&self, p: DVec2) -> Option<usize> {
        self.bodies
            .iter()
            .position(|b| crate::geometry::contains(&b.contour, p))
    }

    /// The panel-like elements (constant or linear panels) in order, with their element index.
    pub fn panels(&self) -> impl Iterator<Item = (usize, &Element)> {
        self.elements
            .iter()
            .enumerate()
            .filter(|(_, e)| matches!(e, Element::Panel { .. } | Element::LinearVortex { .. }))
    }

    /// Velocity at the midpoint of the `k`-th panel (counting only panel elements, see
    /// [`Flow::panels`]), on the fluid side. Uses the exact one-sided self-influence, so it is
    /// the value the boundary condition constrains and the surface velocity a body feels.
    pub fn velocity_on_panel(&self, k: usize) -> Option<DVec2> {
        let (index, own) = self.panels().nth(k)?;
        let (a, b) = match *own {
            Element::Panel { a, b, .. } | Element::LinearVortex { a, b, .. } => (a, b),
            _ => return None,
        };
        let mid = 0.5 * (a + b);
        let (mut v, _) = self.external(mid);
        for (j, e) in self.elements.iter().enumerate() {
            if j != index {
                v += e.eval(mid).0;
            }
        }
        v += match *own {
            Element::Panel { sigma, gamma, .. } => {
                let t = (b - a).normalize();
                let outward = DVec2::new(t.y, -t.x);
                // Just outside a source sheet the normal jump is +sigma/2; a vortex sheet of a
                // counter-clockwise contour adds +gamma/2 along the tangent on the outer side
                // (the inside of a body with a pure vortex sheet is at rest, the outside moves
                // at gamma along the surface).
                outward * (0.5 * sigma) + t * (0.5 * gamma)
            }
            Element::LinearVortex {
                gamma_a, gamma_b, ..
            } => elements::linear_vortex_self_velocity(a, b, gamma_a, gamma_b),
            _ => DVec2::ZERO,
        };
        Some(v)
    }
}

//! The boundary-condition system (eqs. 9-10) solved directly: assembly, a checked LU
//! factorisation, and right-hand-side solves that moving robots and targets cost.

use super::assembly::{self, Layout};
use super::body::Body;
use super::direct::{self, Direct};
use super::flow::{Element, Flow, Sink};
use super::motion::{RigidMotion, motion_of};
use crate::error::{Error, Result};
use faer::Mat;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// Which singularity distribution represents the bodies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The paper's point vortices, made solvable by the lumped-vortex placement: vortex at 1/4
    /// and control point at 3/4 of each panel, plus one circulation condition per body (and a
    /// small auxiliary source inside each body that absorbs the discrete flux mismatch).
    LumpedVortex,
    /// Hess-Smith: constant-strength source panels plus a constant vortex sheet per body whose
    /// total circulation is prescribed. First order: the velocity error halves when the panel
    /// count doubles, and the flow crosses a wall between control points by a few % of U.
    SourceVortex,
    /// XFOIL-style linear vorticity: a vortex sheet whose strength is linear along each panel
    /// and continuous at the nodes, no penetration at the panel midpoints, one circulation row
    /// per body and a point source inside each body that absorbs the discrete flux mismatch.
    /// Second order (the error falls about 4x per doubling of the panel count) and the flow
    /// crosses a wall by a small fraction of a % of U between control points; the default.
    #[default]
    LinearVortex,
}

impl Method {
    /// Name as used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Method::LumpedVortex => "lumped-vortex",
            Method::SourceVortex => "source-vortex",
            Method::LinearVortex => "linear-vortex",
        }
    }

    /// Whether the method has one extra unknown (an interior flux source) and one extra row
    /// (the circulation condition) per body.
    pub fn has_body_unknowns(self) -> bool {
        matches!(self, Method::LumpedVortex | Method::LinearVortex)
    }

    /// Every method, the default first.
    pub const ALL: [Method; 3] = [
        Method::LinearVortex,
        Method::SourceVortex,
        Method::LumpedVortex,
    ];
}

/// Condition-number estimate above which a solution is refused.
pub const MAX_CONDITION: f64 = 1e12;

/// The external conditions a solve depends on besides geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct FlowConditions {
    /// Freestream velocity (m/s).
    pub freestream: DVec2,
    /// Sink at the target.
    pub sink: Option<Sink>,
    /// Prescribed net circulation per body (m^2/s, counter-clockwise positive).
    pub circulations: Vec<f64>,
    /// Rigid motion of each body's walls, whose normal velocity the flow must match (empty:
    /// every body at rest).
    pub wall_motions: Vec<RigidMotion>,
}

/// An assembled and factorised panel system for one geometry.
pub struct PanelSystem {
    bodies: Vec<Body>,
    layout: Layout,
    lu: Direct,
    /// The row-major matrix, kept for the mixed-precision factorisation's refinement.
    matrix: Vec<f64>,
    /// Source-vortex only: row-major `panels x bodies`, the normal velocity at each control
    /// point of a unit vortex sheet on each body.
    vortex: Vec<f64>,
    condition: f64,
}

impl std::fmt::Debug for PanelSystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PanelSystem")
            .field("method", &self.layout.method())
            .field("panels", &self.layout.panels())
            .field("condition", &self.condition)
            .finish()
    }
}

/// Unknowns of the panel system of `bodies` under `method` (the matrix's order).
pub fn unknowns(method: Method, bodies: &[Body]) -> usize {
    Layout::new(method, bodies).size()
}

/// Dense influence matrix of `bodies` for `method` (row = condition, column = unknown).
pub fn assemble(method: Method, bodies: &[Body]) -> Mat<f64> {
    let rows = assemble_row_major(method, bodies);
    let n = unknowns(method, bodies);
    Mat::from_fn(n, n, |i, j| rows[i * n + j])
}

/// The same matrix row-major (`a[i * n + j]`), as the planner assembles and factorises it.
pub fn assemble_row_major(method: Method, bodies: &[Body]) -> Vec<f64> {
    assembly::assemble_rows(&Layout::new(method, bodies)).0
}

/// The right-hand side of the boundary conditions under `conditions`.
pub(crate) fn right_hand_side(
    layout: &Layout,
    bodies: &[Body],
    vortex: &[f64],
    conditions: &FlowConditions,
) -> Result<Vec<f64>> {
    let nb = bodies.len();
    if conditions.circulations.len() != nb {
        return Err(Error::InvalidArgument(format!(
            "{} circulations given for {nb} bodies",
            conditions.circulations.len()
        )));
    }
    if !conditions.wall_motions.is_empty() && conditions.wall_motions.len() != nb {
        return Err(Error::InvalidArgument(format!(
            "{} wall motions given for {nb} bodies",
            conditions.wall_motions.len()
        )));
    }
    let base = Flow::free(conditions.freestream, conditions.sink);
    let method = layout.method();
    let mut rhs = vec![0.0; layout.size()];
    let sheet: Vec<f64> = bodies
        .iter()
        .zip(&conditions.circulations)
        .map(|(body, g)| g / body.perimeter())
        .collect();
    for (i, (c, nrm)) in layout.controls().enumerate() {
        let mut value = -base.external(c).0.dot(nrm);
        if !conditions.wall_motions.is_empty() {
            // No penetration relative to the wall: (v_external + v_induced - V_wall) . n = 0.
            let wall = motion_of(&conditions.wall_motions, layout.row_body(i)).wall_velocity(c);
            value += wall.dot(nrm);
        }
        if method == Method::SourceVortex {
            for (bi, gamma) in sheet.iter().enumerate() {
                value -= gamma * vortex[i * nb + bi];
            }
        }
        rhs[i] = value;
    }
    if method.has_body_unknowns() {
        let n = layout.panels();
        for (bi, g) in conditions.circulations.iter().enumerate() {
            rhs[n + bi] = *g;
        }
    }
    Ok(rhs)
}

/// The flow of the solved strengths `x` (in [`Layout`] order).
pub(crate) fn flow_from_strengths(
    method: Method,
    bodies: &[Body],
    x: &[f64],
    conditions: &FlowConditions,
) -> Result<Flow> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFinite {
            what: format!("panel strength {i}"),
        });
    }
    let n: usize = bodies.iter().map(Body::panel_count).sum();
    let mut elements = Vec::with_capacity(x.len());
    let mut offset = 0;
    for (bi, body) in bodies.iter().enumerate() {
        let m = body.panel_count();
        for k in 0..m {
            let (a, b) = body.panel(k);
            elements.push(match method {
                Method::SourceVortex => Element::Panel {
                    a,
                    b,
                    sigma: x[offset + k],
                    gamma: conditions.circulations[bi] / body.perimeter(),
                },
                Method::LinearVortex => Element::LinearVortex {
                    a,
                    b,
                    gamma_a: x[offset + k],
                    gamma_b: x[offset + (k + 1) % m],
                },
                Method::LumpedVortex => Element::PointVortex {
                    pos: a.lerp(b, 0.25),
                    gamma: x[offset + k],
                },
            });
        }
        if method == Method::LinearVortex {
            elements.push(Element::FluxSource {
                pos: body.interior,
                q: x[n + bi],
            });
        }
        offset += m;
    }
    if method == Method::LumpedVortex {
        for (bi, body) in bodies.iter().enumerate() {
            elements.push(Element::PointSource {
                pos: body.interior,
                q: x[n + bi],
            });
        }
    }
    Ok(Flow {
        freestream: conditions.freestream,
        sink: conditions.sink,
        elements,
        bodies: bodies.to_vec(),
        circulations: conditions.circulations.clone(),
        wall_motions: conditions.wall_motions.clone(),
    })
}

/// Largest normal velocity relative to the wall at the control points of `flow`, relative to
/// the largest normal component of the external (freestream + sink) or wall velocity there: the
/// boundary-condition residual.
pub fn relative_residual(method: Method, flow: &Flow) -> f64 {
    let layout = Layout::new(method, &flow.bodies);
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for (i, (c, nrm)) in layout.controls().enumerate() {
        let wall = motion_of(&flow.wall_motions, layout.row_body(i)).wall_velocity(c);
        let v = match method {
            Method::SourceVortex | Method::LinearVortex => {
                flow.velocity_on_panel(i).unwrap_or(DVec2::NAN)
            }
            Method::LumpedVortex => flow.velocity(c),
        };
        worst = worst.max((v - wall).dot(nrm).abs());
        scale = scale
            .max(flow.external(c).0.dot(nrm).abs())
            .max(wall.dot(nrm).abs());
    }
    if scale > 0.0 { worst / scale } else { worst }
}

impl PanelSystem {
    /// Assemble and factorise the system for `bodies`. Fails when the system is singular or
    /// its condition number estimate exceeds [`MAX_CONDITION`].
    pub fn new(method: Method, bodies: Vec<Body>) -> Result<Self> {
        let layout = Layout::new(method, &bodies);
        let (rows, vortex) = assembly::assemble_rows(&layout);
        let size = layout.size();
        // From MIXED_MIN_SIZE the f32 factorisation keeps the matrix for its refinement.
        let (factored, matrix) = if size >= direct::MIXED_MIN_SIZE {
            let f = direct::factor(Cow::Borrowed(&rows), size, true)?;
            let keep = if f.direct.is_mixed() {
                rows
            } else {
                Vec::new()
            };
            (f, keep)
        } else {
            (direct::factor(Cow::Owned(rows), size, false)?, Vec::new())
        };
        Ok(PanelSystem {
            bodies,
            layout,
            lu: factored.direct,
            matrix,
            vortex,
            condition: factored.condition,
        })
    }

    /// The method this system was built for.
    pub fn method(&self) -> Method {
        self.layout.method()
    }

    /// The bodies this system was built for.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Number of panels.
    pub fn panel_count(&self) -> usize {
        self.layout.panels()
    }

    /// Solve for the singularity strengths under `conditions` (O(n^2): the factorisation is
    /// reused; a mixed-precision one is refined in `f64`).
    pub fn solve(&self, conditions: &FlowConditions) -> Result<Flow> {
        let rhs = right_hand_side(&self.layout, &self.bodies, &self.vortex, conditions)?;
        let (x, _) = self.lu.solve(&self.matrix, &rhs)?;
        flow_from_strengths(self.method(), &self.bodies, &x, conditions)
    }

    /// Largest normal velocity at the control points of `flow`, relative to the largest normal
    /// component of the external (freestream + sink) velocity there: the boundary-condition residual.
    pub fn relative_residual(&self, flow: &Flow) -> f64 {
        relative_residual(self.method(), flow)
    }
}

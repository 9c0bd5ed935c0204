//! Assembly and solution of the boundary-condition system (eqs. 9-10), with a factorisation
//! cached by geometry so that moving robots and targets only cost a right-hand side.

use super::body::Body;
use super::elements;
use super::flow::{Element, Flow, Sink};
use crate::error::{Error, Result};
use faer::Mat;
use faer::linalg::solvers::{PartialPivLu, Solve};
use glam::DVec2;
use serde::{Deserialize, Serialize};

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
}

/// An assembled and factorised panel system for one geometry.
pub struct PanelSystem {
    method: Method,
    bodies: Vec<Body>,
    /// Flattened panels `(a, b, body index)`.
    panels: Vec<(DVec2, DVec2, usize)>,
    /// Control point and outward unit normal of each boundary condition row.
    controls: Vec<(DVec2, DVec2)>,
    lu: PartialPivLu<f64>,
    /// Source-vortex only: normal velocity at each control point of a unit vortex sheet on each body.
    vortex_normal: Vec<Vec<f64>>,
    condition: f64,
}

impl std::fmt::Debug for PanelSystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PanelSystem")
            .field("method", &self.method)
            .field("panels", &self.panels.len())
            .field("condition", &self.condition)
            .finish()
    }
}

/// Control point and outward normal of a counter-clockwise panel for `method`.
fn control_point(method: Method, a: DVec2, b: DVec2) -> (DVec2, DVec2) {
    let t = (b - a).normalize();
    let n = DVec2::new(t.y, -t.x);
    let c = match method {
        Method::LumpedVortex => a.lerp(b, 0.75),
        Method::SourceVortex | Method::LinearVortex => a.lerp(b, 0.5),
    };
    (c, n)
}

/// Dense influence matrix of `bodies` for `method` (row = condition, column = unknown).
pub fn assemble(method: Method, bodies: &[Body]) -> Mat<f64> {
    match method {
        Method::SourceVortex => assemble_source_vortex(bodies).0,
        Method::LumpedVortex => assemble_lumped(bodies),
        Method::LinearVortex => assemble_linear_vortex(bodies),
    }
}

/// Linear-vorticity influence matrix, `(n + bodies) x (n + bodies)`.
///
/// Columns: the sheet strength at every node (vertex) of every body, then one point source
/// inside each body. Rows: the outward normal velocity at every panel midpoint, then each
/// body's circulation `sum_k gamma_k (L_{k-1} + L_k) / 2`. A vortex sheet alone cannot fix
/// either the circulation (its Neumann block has a near-null vector, the circulation mode) or
/// the discrete flux through each contour (which no vortex field changes); the extra rows and
/// columns remove both near-singularities.
///
/// As in [`assemble_source_vortex`], `ln r^2` and the angle of every vertex seen from the
/// control point are computed once per row and shared by the two panels meeting there.
pub fn assemble_linear_vortex(bodies: &[Body]) -> Mat<f64> {
    use std::f64::consts::{PI, TAU};
    let panels = flatten(bodies);
    let n = panels.len();
    let nb = bodies.len();
    let size = n + nb;
    let geometry: Vec<(DVec2, DVec2, f64)> = panels
        .iter()
        .map(|&(a, b, _)| {
            let e = b - a;
            let len = e.length();
            (0.5 * (a + b), e / len, len)
        })
        .collect();
    let max_vertices = bodies.iter().map(Body::panel_count).max().unwrap_or(0);
    let mut ln_r2 = vec![0.0; max_vertices + 1];
    let mut theta = vec![0.0; max_vertices + 1];
    let mut delta = vec![DVec2::ZERO; max_vertices + 1];
    // Row-major scratch row: faer stores columns contiguously, so a whole row is built here
    // and written once.
    let mut row = vec![0.0; size];
    let mut matrix = Mat::<f64>::zeros(size, size);
    for (i, &(c, ti, _)) in geometry.iter().enumerate() {
        let nrm = DVec2::new(ti.y, -ti.x);
        row.iter_mut().for_each(|x| *x = 0.0);
        let mut offset = 0;
        for (bi, body) in bodies.iter().enumerate() {
            let m = body.panel_count();
            for k in 0..=m {
                let d = c - body.contour[k % m];
                delta[k] = d;
                ln_r2[k] = d.length_squared().max(elements::CORE_RADIUS2).ln();
                theta[k] = (-d.y).atan2(-d.x);
            }
            for k in 0..m {
                let j = offset + k;
                let next = offset + (k + 1) % m;
                if j == i {
                    // Own panel: finite normal self-influence (gamma_b - gamma_a) / (2 pi).
                    row[j] -= 1.0 / TAU;
                    row[next] += 1.0 / TAU;
                    continue;
                }
                let (_, t, len) = geometry[j];
                let w = delta[k];
                let xi = w.dot(t);
                let eta = t.perp_dot(w);
                let mut beta = theta[k + 1] - theta[k];
                if beta > PI {
                    beta -= TAU;
                } else if beta <= -PI {
                    beta += TAU;
                }
                let j0 = 0.5 * (ln_r2[k] - ln_r2[k + 1]);
                let ub = -(xi * beta - eta * j0) / (TAU * len);
                let vb = (xi * j0 - len + eta * beta) / (TAU * len);
                let ua = -beta / TAU - ub;
                let va = j0 / TAU - vb;
                // Outward normal components of the local tangent and local perp(t).
                let nt = nrm.dot(t);
                let np = nrm.dot(DVec2::new(-t.y, t.x));
                row[j] += ua * nt + va * np;
                row[next] += ub * nt + vb * np;
            }
            row[n + bi] = elements::point_source(c, body.interior, 1.0).0.dot(nrm);
            offset += m;
        }
        for (j, &x) in row.iter().enumerate() {
            matrix[(i, j)] = x;
        }
    }
    let mut offset = 0;
    for (bi, body) in bodies.iter().enumerate() {
        let m = body.panel_count();
        for k in 0..m {
            let before = geometry[offset + (k + m - 1) % m].2;
            let after = geometry[offset + k].2;
            matrix[(n + bi, offset + k)] = 0.5 * (before + after);
        }
        offset += m;
    }
    matrix
}

/// Source-panel influence matrix and, per body, the normal velocity its unit vortex sheet
/// induces at every control point, in one pass.
///
/// Row by row, `ln r^2` and the angle of every vertex seen from the control point are computed
/// once and shared by the two panels meeting there; a panel's subtended angle is then the
/// difference of its end angles. This halves the transcendental calls of a per-entry
/// [`elements::PanelFrame`] and yields the vortex columns for free.
pub fn assemble_source_vortex(bodies: &[Body]) -> (Mat<f64>, Vec<Vec<f64>>) {
    use std::f64::consts::{PI, TAU};
    let panels = flatten(bodies);
    let n = panels.len();
    let controls: Vec<_> = panels
        .iter()
        .map(|&(a, b, _)| control_point(Method::SourceVortex, a, b))
        .collect();
    let tangents: Vec<DVec2> = panels
        .iter()
        .map(|&(a, b, _)| (b - a).normalize())
        .collect();
    let mut matrix = Mat::<f64>::zeros(n, n);
    let mut vortex = vec![vec![0.0; n]; bodies.len()];
    let max_vertices = bodies.iter().map(Body::panel_count).max().unwrap_or(0);
    let mut ln_r2 = vec![0.0; max_vertices + 1];
    let mut theta = vec![0.0; max_vertices + 1];
    for (i, &(c, nrm)) in controls.iter().enumerate() {
        let mut j = 0;
        for (bi, body) in bodies.iter().enumerate() {
            let m = body.panel_count();
            for k in 0..=m {
                let d = body.contour[k % m] - c;
                ln_r2[k] = d.length_squared().max(elements::CORE_RADIUS2).ln();
                theta[k] = d.y.atan2(d.x);
            }
            let mut vortex_sum = 0.0;
            for k in 0..m {
                if j == i {
                    // Self-influence seen from outside: sigma/2 normal, no normal vortex part.
                    matrix[(i, j)] = 0.5;
                    j += 1;
                    continue;
                }
                let t = tangents[j];
                let mut beta = theta[k + 1] - theta[k];
                if beta > PI {
                    beta -= TAU;
                } else if beta <= -PI {
                    beta += TAU;
                }
                let u_s = (ln_r2[k] - ln_r2[k + 1]) / (4.0 * PI);
                let v_s = beta / TAU;
                let nt = nrm.dot(t);
                let np = nrm.dot(DVec2::new(-t.y, t.x));
                matrix[(i, j)] = u_s * nt + v_s * np;
                vortex_sum += -v_s * nt + u_s * np;
                j += 1;
            }
            vortex[bi][i] = vortex_sum;
        }
    }
    (matrix, vortex)
}

fn assemble_lumped(bodies: &[Body]) -> Mat<f64> {
    let panels = flatten(bodies);
    let n = panels.len();
    let b = bodies.len();
    let controls: Vec<_> = panels
        .iter()
        .map(|&(a, bb, _)| control_point(Method::LumpedVortex, a, bb))
        .collect();
    Mat::from_fn(n + b, n + b, |i, j| {
        if i < n {
            let (c, nrm) = controls[i];
            if j < n {
                let (a, bb, _) = panels[j];
                elements::point_vortex(c, a.lerp(bb, 0.25), 1.0).0.dot(nrm)
            } else {
                elements::point_source(c, bodies[j - n].interior, 1.0)
                    .0
                    .dot(nrm)
            }
        } else if j < n && panels[j].2 == i - n {
            1.0
        } else {
            0.0
        }
    })
}

fn flatten(bodies: &[Body]) -> Vec<(DVec2, DVec2, usize)> {
    bodies
        .iter()
        .enumerate()
        .flat_map(|(bi, body)| {
            (0..body.panel_count()).map(move |k| {
                let (a, b) = body.panel(k);
                (a, b, bi)
            })
        })
        .collect()
}

fn norm1(m: &Mat<f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Hager-Higham estimate of `||A^-1||_1` from a factorisation (a few solves, O(n^2) each).
fn inverse_norm1_estimate(lu: &PartialPivLu<f64>, n: usize) -> f64 {
    let mut x = Mat::<f64>::from_fn(n, 1, |_, _| 1.0 / n as f64);
    let mut estimate = 0.0;
    for _ in 0..5 {
        lu.solve_in_place(x.as_mut());
        let y_norm: f64 = (0..n).map(|i| x[(i, 0)].abs()).sum();
        if !y_norm.is_finite() {
            return f64::INFINITY;
        }
        if y_norm <= estimate {
            break;
        }
        estimate = y_norm;
        let mut z = Mat::<f64>::from_fn(n, 1, |i, _| if x[(i, 0)] >= 0.0 { 1.0 } else { -1.0 });
        lu.solve_transpose_in_place(z.as_mut());
        let (jmax, zmax) = (0..n)
            .map(|i| (i, z[(i, 0)].abs()))
            .fold((0, -1.0), |acc, v| if v.1 > acc.1 { v } else { acc });
        let ztx: f64 = (0..n).map(|i| z[(i, 0)] / n as f64).sum();
        if zmax <= ztx.abs() {
            break;
        }
        x = Mat::<f64>::from_fn(n, 1, |i, _| if i == jmax { 1.0 } else { 0.0 });
    }
    estimate
}

impl PanelSystem {
    /// Assemble and factorise the system for `bodies`. Fails when the system is singular or
    /// its condition number estimate exceeds [`MAX_CONDITION`].
    pub fn new(method: Method, bodies: Vec<Body>) -> Result<Self> {
        let panels = flatten(&bodies);
        let controls: Vec<_> = panels
            .iter()
            .map(|&(a, b, _)| control_point(method, a, b))
            .collect();
        let (matrix, vortex_normal) = match method {
            Method::SourceVortex => assemble_source_vortex(&bodies),
            Method::LumpedVortex => (assemble_lumped(&bodies), Vec::new()),
            Method::LinearVortex => (assemble_linear_vortex(&bodies), Vec::new()),
        };
        let n = matrix.nrows();
        let lu = matrix.partial_piv_lu();
        let condition = if n == 0 {
            1.0
        } else {
            norm1(&matrix) * inverse_norm1_estimate(&lu, n)
        };
        if !(condition.is_finite() && condition < MAX_CONDITION) {
            return Err(Error::IllConditioned {
                unknowns: n,
                condition,
            });
        }
        Ok(PanelSystem {
            method,
            bodies,
            panels,
            controls,
            lu,
            vortex_normal,
            condition,
        })
    }

    /// The method this system was built for.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The bodies this system was built for.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Number of panels.
    pub fn panel_count(&self) -> usize {
        self.panels.len()
    }

    /// Estimated 1-norm condition number of the influence matrix.
    pub fn condition_estimate(&self) -> f64 {
        self.condition
    }

    /// Solve for the singularity strengths under `conditions` (O(n^2): the factorisation is reused).
    pub fn solve(&self, conditions: &FlowConditions) -> Result<Flow> {
        let n = self.panels.len();
        let nb = self.bodies.len();
        if conditions.circulations.len() != nb {
            return Err(Error::InvalidArgument(format!(
                "{} circulations given for {nb} bodies",
                conditions.circulations.len()
            )));
        }
        let base = Flow::free(conditions.freestream, conditions.sink);
        let rows = match self.method {
            Method::SourceVortex => n,
            Method::LumpedVortex | Method::LinearVortex => n + nb,
        };
        let mut rhs = Mat::<f64>::zeros(rows, 1);
        for (i, &(c, nrm)) in self.controls.iter().enumerate() {
            let mut value = -base.external(c).0.dot(nrm);
            if self.method == Method::SourceVortex {
                for (bi, body) in self.bodies.iter().enumerate() {
                    let gamma = conditions.circulations[bi] / body.perimeter();
                    value -= gamma * self.vortex_normal[bi][i];
                }
            }
            rhs[(i, 0)] = value;
        }
        if matches!(self.method, Method::LumpedVortex | Method::LinearVortex) {
            for (bi, g) in conditions.circulations.iter().enumerate() {
                rhs[(n + bi, 0)] = *g;
            }
        }
        if rows > 0 {
            self.lu.solve_in_place(rhs.as_mut());
        }
        if let Some(i) = (0..rows).find(|&i| !rhs[(i, 0)].is_finite()) {
            return Err(Error::NonFinite {
                what: format!("panel strength {i}"),
            });
        }
        let mut elements = Vec::with_capacity(rows);
        match self.method {
            Method::SourceVortex => {
                for (j, &(a, b, bi)) in self.panels.iter().enumerate() {
                    elements.push(Element::Panel {
                        a,
                        b,
                        sigma: rhs[(j, 0)],
                        gamma: conditions.circulations[bi] / self.bodies[bi].perimeter(),
                    });
                }
            }
            Method::LinearVortex => {
                let mut offset = 0;
                for (bi, body) in self.bodies.iter().enumerate() {
                    let m = body.panel_count();
                    for k in 0..m {
                        let (a, b) = body.panel(k);
                        elements.push(Element::LinearVortex {
                            a,
                            b,
                            gamma_a: rhs[(offset + k, 0)],
                            gamma_b: rhs[(offset + (k + 1) % m, 0)],
                        });
                    }
                    elements.push(Element::FluxSource {
                        pos: body.interior,
                        q: rhs[(n + bi, 0)],
                    });
                    offset += m;
                }
            }
            Method::LumpedVortex => {
                for (j, &(a, b, _)) in self.panels.iter().enumerate() {
                    elements.push(Element::PointVortex {
                        pos: a.lerp(b, 0.25),
                        gamma: rhs[(j, 0)],
                    });
                }
                for (bi, body) in self.bodies.iter().enumerate() {
                    elements.push(Element::PointSource {
                        pos: body.interior,
                        q: rhs[(n + bi, 0)],
                    });
                }
            }
        }
        Ok(Flow {
            freestream: conditions.freestream,
            sink: conditions.sink,
            elements,
            bodies: self.bodies.clone(),
            circulations: conditions.circulations.clone(),
        })
    }

    /// Largest normal velocity at the control points of `flow`, relative to the largest normal
    /// component of the external (freestream + sink) velocity there: the boundary-condition residual.
    pub fn relative_residual(&self, flow: &Flow) -> f64 {
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for (i, &(c, nrm)) in self.controls.iter().enumerate() {
            let v = match self.method {
                Method::SourceVortex | Method::LinearVortex => {
                    flow.velocity_on_panel(i).unwrap_or(DVec2::NAN)
                }
                Method::LumpedVortex => flow.velocity(c),
            };
            worst = worst.max(v.dot(nrm).abs());
            scale = scale.max(flow.external(c).0.dot(nrm).abs());
        }
        if scale > 0.0 { worst / scale } else { worst }
    }
}

/// Re-uses a [`PanelSystem`] while the geometry is unchanged; rebuilds it when it changes.
#[derive(Debug, Default)]
pub struct Planner {
    system: Option<PanelSystem>,
    /// Number of factorisations performed.
    pub factorizations: usize,
    /// Number of right-hand-side solves performed.
    pub solves: usize,
}

impl Planner {
    /// An empty planner.
    pub fn new() -> Self {
        Self::default()
    }

    /// The current system, if any.
    pub fn system(&self) -> Option<&PanelSystem> {
        self.system.as_ref()
    }

    /// Solve for `bodies` under `conditions`, refactorising only when the geometry or method
    /// changed. Returns the flow and whether a refactorisation happened.
    pub fn plan(
        &mut self,
        method: Method,
        bodies: &[Body],
        conditions: &FlowConditions,
    ) -> Result<(Flow, bool)> {
        let reuse = self
            .system
            .as_ref()
            .is_some_and(|s| s.method == method && s.bodies == bodies);
        if !reuse {
            self.system = None;
            self.system = Some(PanelSystem::new(method, bodies.to_vec())?);
            self.factorizations += 1;
        }
        self.solves += 1;
        let system = self
            .system
            .as_ref()
            .ok_or_else(|| Error::InvalidArgument("no panel system".into()))?;
        Ok((system.solve(conditions)?, !reuse))
    }
}

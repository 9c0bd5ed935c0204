//! A flow's velocity at many points, fast: what streamline tracing needs.
//!
//! [`Flow::eval`] sums every element as an enum, with two library `ln`s and up to three
//! `atan2`s per panel and the stream function that tracing never reads. The leader's predicted
//! path, traced again at every drag step, took 60 of the 100 ms of a paper-fig4 drag step
//! natively that way (974 panels, about 700 velocities a path; measured 2026-12-23). Here:
//!
//! - Each chain of panels (one body's contour) is held in structure-of-arrays form with its
//!   strengths, and a velocity costs one vectorisable `fastmath::ln` and `fastmath::atan2`
//!   per vertex, shared by the two panels meeting there (the assembly's row kernel does the
//!   same, `row_kernel.rs`), then plain arithmetic per panel: about 4x faster per velocity.
//! - Each chain is also cut into clusters of [`CLUSTER_PANELS`] consecutive panels (a compact
//!   piece of the contour). Far from a cluster, or from the whole chain (beyond [`FAR_RATIO`]
//!   times the radius of the disc holding it), its velocity is its multipole series instead,
//!   `w = u - i v = sum_k a_k (rho / (z - c))^(k+1)`: up to [`TERMS`] terms, from the panels'
//!   moments (`series.rs`), summed only as far as they matter (about 16 terms at ten radii). A
//!   point beside a body sums just the clusters near it panel by panel. A series is built once
//!   its cluster has been evaluated far away [`BUILD_AFTER`] times directly (about half what
//!   building it costs), so a short trace never pays for it. The first dropped term is
//!   `(1 / FAR_RATIO)^TERMS` = 1e-19 of the cluster's field.
//! - The chains themselves sit in a binary tree (`tree.rs`) whose nodes hold the series of all
//!   their chains, moved up from the children's: a point far from a group of bodies sums one
//!   series, not one a body. In `forest` (137 pillars) the leader's path had summed every
//!   pillar's series at every velocity, 2000 terms, and sampled each series from 90 direct
//!   evaluations: 33-36 ms a path natively, 14 ms with the moments and the tree (2026-12-24,
//!   docs/performance.md).
//!
//! The result equals [`Flow::velocity`] to rounding (the tests hold it to 1e-12 relative).

mod series;
mod tree;

use super::elements::{self, CORE_RADIUS2};
use super::fastmath;
use super::flow::{Element, Flow, Sink};
use super::row_kernel::{angle_between, linear_vortex_local};
use glam::DVec2;
use series::Multipole;
use std::f64::consts::{PI, TAU};
use tree::ChainTree;

/// Panels of a cluster (the last of a chain takes up to half as many more).
pub const CLUSTER_PANELS: usize = 64;
/// A point at least this many disc radii from a cluster's centre sees the cluster's multipole.
pub const FAR_RATIO: f64 = 3.0;
/// Far evaluations a cluster makes directly before it builds its series.
pub const BUILD_AFTER: usize = 8;
pub use series::TERMS;

/// How a chain's panels carry their strengths.
#[derive(Clone, Debug, PartialEq)]
enum Strengths {
    /// Constant source and vortex panels: `sigma` and `gamma` of each panel.
    Constant { sigma: Vec<f64>, gamma: Vec<f64> },
    /// Linear vortex panels: the sheet strength at each panel's start and end.
    Linear {
        gamma_a: Vec<f64>,
        gamma_b: Vec<f64>,
    },
}

/// Panels joined end to start (one body's contour, or part of it) in structure-of-arrays form.
#[derive(Clone, Debug, PartialEq)]
struct Chain {
    /// Vertex x: the panels' starts and the last panel's end (`m + 1` values).
    vx: Vec<f64>,
    /// Vertex y, likewise.
    vy: Vec<f64>,
    /// Unit tangent of each panel.
    tx: Vec<f64>,
    ty: Vec<f64>,
    /// Panel length.
    len: Vec<f64>,
    /// `1 / (2 pi len)`.
    inv_len: Vec<f64>,
    strengths: Strengths,
}

/// Consecutive panels `first..end` of a chain, the disc holding them and their series.
#[derive(Clone, Debug, PartialEq)]
struct Cluster {
    first: usize,
    end: usize,
    /// Centre and radius of the disc holding the cluster's vertices (m).
    centre: DVec2,
    radius: f64,
    /// Direct evaluations beyond `FAR_RATIO` radii so far, until the series is built.
    far_direct: usize,
    multipole: Option<Multipole>,
}

impl Cluster {
    /// Panels `first..end` of `chain`, in the disc about their vertices' mean.
    fn of(chain: &Chain, first: usize, end: usize) -> Cluster {
        let vertices = first..=end;
        let n = (end + 1 - first) as f64;
        let centre = DVec2::new(
            chain.vx[vertices.clone()].iter().sum::<f64>() / n,
            chain.vy[vertices.clone()].iter().sum::<f64>() / n,
        );
        let radius = vertices
            .map(|k| DVec2::new(chain.vx[k], chain.vy[k]).distance(centre))
            .fold(0.0, f64::max);
        Cluster {
            first,
            end,
            centre,
            radius,
            far_direct: 0,
            multipole: None,
        }
    }

    /// Whether `p` is far enough for the series; counts the far evaluations made without one
    /// and builds the series once they reach [`BUILD_AFTER`].
    fn far(&mut self, chain: &Chain, p: DVec2) -> bool {
        let built = self.multipole.is_some();
        if !series_due(self.centre, self.radius, p, built, &mut self.far_direct) {
            return false;
        }
        self.build(chain);
        true
    }

    /// Build the series (if not built yet).
    fn build(&mut self, chain: &Chain) -> &Multipole {
        self.multipole
            .get_or_insert_with(|| chain.multipole(self.first, self.end, self.centre, self.radius))
    }

    /// The series' velocity at `p` (only where [`Cluster::far`] holds).
    fn series_velocity(&self, p: DVec2) -> DVec2 {
        self.multipole
            .as_ref()
            .map_or(DVec2::ZERO, |series| series.velocity(p))
    }
}

impl Chain {
    fn start(a: DVec2, linear: bool) -> Chain {
        Chain {
            vx: vec![a.x],
            vy: vec![a.y],
            tx: Vec::new(),
            ty: Vec::new(),
            len: Vec::new(),
            inv_len: Vec::new(),
            strengths: if linear {
                Strengths::Linear {
                    gamma_a: Vec::new(),
                    gamma_b: Vec::new(),
                }
            } else {
                Strengths::Constant {
                    sigma: Vec::new(),
                    gamma: Vec::new(),
                }
            },
        }
    }

    /// The complete chain cut into clusters, each in the disc about its vertices' mean.
    fn clusters(&self) -> Vec<Cluster> {
        let mut clusters = Vec::new();
        let m = self.len.len();
        let mut first = 0;
        while first < m {
            let end = if m - first < CLUSTER_PANELS * 3 / 2 {
                m
            } else {
                first + CLUSTER_PANELS
            };
            clusters.push(Cluster::of(self, first, end));
            first = end;
        }
        clusters
    }

    /// The series of panels `first..end` about `centre`, scaled by `radius` (that of a disc
    /// about `centre` holding them), from their moments.
    fn multipole(&self, first: usize, end: usize, centre: DVec2, radius: f64) -> Multipole {
        let mut series = Multipole::new(centre, radius);
        let vertex = |k: usize| DVec2::new(self.vx[k], self.vy[k]);
        series.add_panels(end - first, |j| {
            let k = first + j;
            // The complex density sigma - i gamma at the panel's ends.
            let (q_a, q_b) = match &self.strengths {
                Strengths::Constant { sigma, gamma } => {
                    let q = DVec2::new(sigma[k], -gamma[k]);
                    (q, q)
                }
                Strengths::Linear { gamma_a, gamma_b } => {
                    (DVec2::new(0.0, -gamma_a[k]), DVec2::new(0.0, -gamma_b[k]))
                }
            };
            (vertex(k), vertex(k + 1), q_a, q_b)
        });
        series
    }

    fn end(&self) -> DVec2 {
        let last = self.vx.len() - 1;
        DVec2::new(self.vx[last], self.vy[last])
    }

    fn is_linear(&self) -> bool {
        matches!(self.strengths, Strengths::Linear { .. })
    }

    /// Append the panel `a -> b` (`a` is this chain's end) with its two strengths.
    fn push(&mut self, b: DVec2, first: f64, second: f64) {
        let a = self.end();
        let e = b - a;
        let len = e.length();
        self.vx.push(b.x);
        self.vy.push(b.y);
        self.tx.push(e.x / len);
        self.ty.push(e.y / len);
        self.len.push(len);
        self.inv_len.push(1.0 / (TAU * len));
        match &mut self.strengths {
            Strengths::Constant { sigma, gamma } => {
                sigma.push(first);
                gamma.push(second);
            }
            Strengths::Linear { gamma_a, gamma_b } => {
                gamma_a.push(first);
                gamma_b.push(second);
            }
        }
    }
}

/// Per-vertex and per-panel buffers of one evaluation.
#[derive(Clone, Debug, Default, PartialEq)]
struct Scratch {
    ln_r2: Vec<f64>,
    theta: Vec<f64>,
    wx: Vec<f64>,
    wy: Vec<f64>,
    ux: Vec<f64>,
    uy: Vec<f64>,
}

/// The velocity field of a [`Flow`], prepared for fast repeated evaluation (see the module
/// docs). Build one per flow and per thread; [`VelocityField::velocity`] reuses its buffers.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityField {
    freestream: DVec2,
    sink: Option<Sink>,
    chains: Vec<Chain>,
    /// Each chain as one cluster, for points far from all of it.
    wholes: Vec<Cluster>,
    /// The chains grouped by place, for points far from a group.
    tree: ChainTree,
    /// The chains an evaluation sums itself (no far group covers them), kept between calls.
    near: Vec<usize>,
    /// Each chain's clusters.
    clusters: Vec<Vec<Cluster>>,
    /// Elements that are not panels (point vortices, point and flux sources): summed one by one.
    points: Vec<Element>,
    scratch: Scratch,
}

impl VelocityField {
    /// The field of `flow`.
    pub fn new(flow: &Flow) -> Self {
        let mut chains: Vec<Chain> = Vec::new();
        let mut points = Vec::new();
        for e in &flow.elements {
            let (a, b, first, second, linear) = match *e {
                Element::Panel { a, b, sigma, gamma } => (a, b, sigma, gamma, false),
                Element::LinearVortex {
                    a,
                    b,
                    gamma_a,
                    gamma_b,
                } => (a, b, gamma_a, gamma_b, true),
                other => {
                    points.push(other);
                    continue;
                }
            };
            let continues = chains
                .last()
                .is_some_and(|c| c.is_linear() == linear && c.end() == a);
            if !continues {
                chains.push(Chain::start(a, linear));
            }
            if let Some(chain) = chains.last_mut() {
                chain.push(b, first, second);
            }
        }
        let clusters = chains.iter().map(Chain::clusters).collect();
        let wholes: Vec<Cluster> = chains
            .iter()
            .map(|c| Cluster::of(c, 0, c.len.len()))
            .collect();
        let tree = ChainTree::new(&wholes);
        let longest = chains.iter().map(|c| c.vx.len()).max().unwrap_or(0);
        let mut scratch = Scratch::default();
        for v in [
            &mut scratch.ln_r2,
            &mut scratch.theta,
            &mut scratch.wx,
            &mut scratch.wy,
            &mut scratch.ux,
            &mut scratch.uy,
        ] {
            v.resize(longest, 0.0);
        }
        VelocityField {
            freestream: flow.freestream,
            sink: flow.sink,
            chains,
            wholes,
            tree,
            near: Vec::new(),
            clusters,
            points,
            scratch,
        }
    }

    /// Velocity at `p` (m/s): [`Flow::velocity`] of the flow this field was built from.
    pub fn velocity(&mut self, p: DVec2) -> DVec2 {
        let mut v = self.freestream;
        if let Some(s) = self.sink {
            v += elements::point_source(p, s.position, -s.strength).0;
        }
        for e in &self.points {
            v += match *e {
                Element::FluxSource { pos, q } | Element::PointSource { pos, q } => {
                    let d = p - pos;
                    let r2 = d.length_squared();
                    if r2 < CORE_RADIUS2 {
                        DVec2::ZERO
                    } else {
                        d * (q / (TAU * r2))
                    }
                }
                other => other.eval(p).0,
            };
        }
        let mut near = std::mem::take(&mut self.near);
        near.clear();
        v += self
            .tree
            .far_velocity(p, &self.chains, &mut self.wholes, &mut near);
        let scratch = &mut self.scratch;
        for &c in &near {
            let (chain, whole, clusters) =
                (&self.chains[c], &mut self.wholes[c], &mut self.clusters[c]);
            if whole.far(chain, p) {
                v += whole.series_velocity(p);
                continue;
            }
            // A run of neighbouring clusters summed panel by panel goes to the kernel as one.
            let mut run: Option<(usize, usize)> = None;
            for cluster in clusters.iter_mut() {
                if cluster.far(chain, p) {
                    v += cluster.series_velocity(p);
                    if let Some((first, end)) = run.take() {
                        v += direct(chain, first, end, p, scratch);
                    }
                } else {
                    run = Some((run.map_or(cluster.first, |r| r.0), cluster.end));
                }
            }
            if let Some((first, end)) = run {
                v += direct(chain, first, end, p, scratch);
            }
        }
        self.near = near;
        v
    }
}

/// Whether `p` is far enough from the disc at `centre` of `radius` for its series: beyond
/// [`FAR_RATIO`] radii, once the series is `built` or `far_direct` (the far evaluations made
/// without it, counted here) has passed [`BUILD_AFTER`]; the caller then builds it if need be.
/// Clusters and the tree's groups alike.
fn series_due(centre: DVec2, radius: f64, p: DVec2, built: bool, far_direct: &mut usize) -> bool {
    if p.distance_squared(centre) < (FAR_RATIO * radius).powi(2) {
        return false;
    }
    if !built {
        *far_direct += 1;
        if *far_direct <= BUILD_AFTER {
            return false;
        }
    }
    true
}

/// The velocity of panels `first..end` of `chain` at `p`, summed panel by panel.
fn direct(chain: &Chain, first: usize, end: usize, p: DVec2, scratch: &mut Scratch) -> DVec2 {
    fastmath::vectorized(
        #[inline(always)]
        || chain_velocity(chain, first, end, p, scratch),
    )
}

/// Sum of four-lane partial sums: a reduction the vectoriser keeps in registers (a plain
/// running sum of floats stays scalar, its order being part of the result).
#[inline(always)]
fn sum(values: &[f64]) -> f64 {
    let mut lanes = [0.0; 4];
    let mut chunks = values.chunks_exact(4);
    for c in &mut chunks {
        for k in 0..4 {
            lanes[k] += c[k];
        }
    }
    let tail: f64 = chunks.remainder().iter().sum();
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

// Indexed loops over slices cut to one length: the form the vectoriser handles best.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn chain_velocity(
    chain: &Chain,
    first: usize,
    end: usize,
    p: DVec2,
    scratch: &mut Scratch,
) -> DVec2 {
    let m = end - first;
    let v = m + 1;
    let (vx, vy) = (&chain.vx[first..=end], &chain.vy[first..=end]);
    let Scratch {
        ln_r2,
        theta,
        wx,
        wy,
        ux,
        uy,
    } = scratch;
    let (ln_r2, theta) = (&mut ln_r2[..v], &mut theta[..v]);
    let (wx, wy) = (&mut wx[..v], &mut wy[..v]);
    // Vertex pass: offset from each vertex, its log distance and its angle seen from `p`.
    for k in 0..v {
        let dx = p.x - vx[k];
        let dy = p.y - vy[k];
        wx[k] = dx;
        wy[k] = dy;
        ln_r2[k] = fastmath::ln((dx * dx + dy * dy).max(CORE_RADIUS2));
        theta[k] = fastmath::atan2(-dy, -dx);
    }
    let (ux, uy) = (&mut ux[..m], &mut uy[..m]);
    let (tx, ty) = (&chain.tx[first..end], &chain.ty[first..end]);
    let (ln0, ln1) = (&ln_r2[..m], &ln_r2[1..v]);
    let (th0, th1) = (&theta[..m], &theta[1..v]);
    // Panel pass: each panel's velocity in its own frame (along the tangent, along its left
    // perpendicular), then turned into the world frame.
    match &chain.strengths {
        Strengths::Constant { sigma, gamma } => {
            let (sigma, gamma) = (&sigma[first..end], &gamma[first..end]);
            for k in 0..m {
                let beta = angle_between(th0[k], th1[k]);
                let u_s = (ln0[k] - ln1[k]) * (1.0 / (4.0 * PI));
                let v_s = beta * (1.0 / TAU);
                // Unit source: (u_s, v_s); unit vortex: (-v_s, u_s).
                let along = sigma[k] * u_s - gamma[k] * v_s;
                let across = sigma[k] * v_s + gamma[k] * u_s;
                ux[k] = along * tx[k] - across * ty[k];
                uy[k] = along * ty[k] + across * tx[k];
            }
        }
        Strengths::Linear { gamma_a, gamma_b } => {
            let (gamma_a, gamma_b) = (&gamma_a[first..end], &gamma_b[first..end]);
            let (len, inv_len) = (&chain.len[first..end], &chain.inv_len[first..end]);
            let (wx, wy) = (&wx[..m], &wy[..m]);
            for k in 0..m {
                let beta = angle_between(th0[k], th1[k]);
                let xi = wx[k] * tx[k] + wy[k] * ty[k];
                let eta = tx[k] * wy[k] - ty[k] * wx[k];
                let j0 = 0.5 * (ln0[k] - ln1[k]);
                let (ua, va, ub, vb) = linear_vortex_local(beta, xi, eta, j0, len[k], inv_len[k]);
                let along = gamma_a[k] * ua + gamma_b[k] * ub;
                let across = gamma_a[k] * va + gamma_b[k] * vb;
                ux[k] = along * tx[k] - across * ty[k];
                uy[k] = along * ty[k] + across * tx[k];
            }
        }
    }
    DVec2::new(sum(ux), sum(uy))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Shape;
    use crate::panel::{FlowConditions, Method, PanelSystem, build_bodies};
    use crate::rng::Rng;

    /// Two bodies (a circle and a box) in a freestream with a sink, solved by `method`.
    fn solved(method: Method) -> Flow {
        let shapes = [
            (
                "disc".to_string(),
                Shape::Circle {
                    center: DVec2::ZERO,
                    radius: 0.4,
                },
            ),
            (
                "box".to_string(),
                Shape::Polygon(vec![
                    DVec2::new(1.0, -0.3),
                    DVec2::new(1.6, -0.3),
                    DVec2::new(1.6, 0.3),
                    DVec2::new(1.0, 0.3),
                ]),
            ),
        ];
        // 1 cm panels: several clusters a body.
        let bodies = build_bodies(&shapes, 0.0, 0.01).expect("the test bodies build");
        let conditions = FlowConditions {
            circulations: vec![0.1, -0.05],
            freestream: DVec2::new(0.3, 0.05),
            sink: Some(Sink {
                position: DVec2::new(2.5, 0.4),
                strength: 0.4,
            }),
            wall_motions: Vec::new(),
        };
        PanelSystem::new(method, bodies)
            .and_then(|s| s.solve(&conditions))
            .expect("the test scene solves")
    }

    /// `(seed, count)` random points in the box `(lo, hi)`, at least 1 mm off every contour
    /// (the field is singular on them): `field` of `flow` must give `Flow::velocity` at each
    /// to 1e-12 relative (a failure names `scene`); `after` sees the field after each point.
    fn check_points(
        scene: &str,
        flow: &Flow,
        field: &mut VelocityField,
        (seed, count): (u64, usize),
        (lo, hi): (DVec2, DVec2),
        mut after: impl FnMut(&VelocityField),
    ) {
        let mut rng = Rng::new(seed);
        let mut checked = 0;
        while checked < count {
            let p = DVec2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y));
            let near = flow.bodies.iter().any(|b| {
                crate::geometry::contains(&b.contour, p)
                    || crate::geometry::closest_on_boundary(&b.contour, p).1 < 1e-3
            });
            if near {
                continue;
            }
            let want = flow.velocity(p);
            let got = field.velocity(p);
            assert!(
                (got - want).length() <= 1e-12 * (1.0 + want.length()),
                "{scene} at {p}: {got} against {want}"
            );
            after(field);
            checked += 1;
        }
    }

    #[test]
    fn the_field_equals_the_flows_velocity_for_every_method() {
        for method in Method::ALL {
            let flow = solved(method);
            let mut field = VelocityField::new(&flow);
            // Enough points that both bodies' series get built and used (up to 5 m off).
            let (lo, hi) = (DVec2::new(-3.0, -3.0), DVec2::new(5.0, 3.0));
            let scene = format!("{method:?}");
            check_points(&scene, &flow, &mut field, (7, 1500), (lo, hi), |_| ());
            // Lumped vortices are point elements: no chains.
            assert_eq!(field.chains.is_empty(), method == Method::LumpedVortex);
            // Both levels of series were used: every chain's, and some of its clusters'.
            assert!(field.clusters.iter().all(|cs| cs.len() >= 3), "{method:?}");
            assert!(
                field.wholes.iter().all(|c| c.multipole.is_some()),
                "{method:?}"
            );
            assert!(
                field
                    .clusters
                    .iter()
                    .all(|cs| cs.iter().any(|c| c.multipole.is_some())),
                "{method:?}"
            );
        }
    }

    /// A grid of 36 small discs: the tree's groups stand for the far ones.
    #[test]
    fn the_tree_of_many_bodies_keeps_the_field_to_rounding() {
        let shapes: Vec<(String, Shape)> = (0..36)
            .map(|k| {
                let center = DVec2::new((k % 6) as f64, (k / 6) as f64) * 0.5;
                (
                    format!("disc {k}"),
                    Shape::Circle {
                        center,
                        radius: 0.1 + 0.01 * (k % 5) as f64,
                    },
                )
            })
            .collect();
        let bodies = build_bodies(&shapes, 0.0, 0.02).expect("the discs build");
        let conditions = FlowConditions {
            circulations: (0..36).map(|k| 0.01 * (k % 7) as f64 - 0.03).collect(),
            freestream: DVec2::new(0.2, 0.4),
            sink: Some(Sink {
                position: DVec2::new(1.3, 3.2),
                strength: 0.4,
            }),
            wall_motions: Vec::new(),
        };
        let flow = PanelSystem::new(Method::LinearVortex, bodies)
            .and_then(|s| s.solve(&conditions))
            .expect("the discs solve");
        let mut field = VelocityField::new(&flow);
        let mut fewest_near = usize::MAX;
        let (lo, hi) = (DVec2::splat(-1.0), DVec2::splat(3.5));
        check_points(
            "36 discs",
            &flow,
            &mut field,
            (11, 2000),
            (lo, hi),
            |field| {
                fewest_near = fewest_near.min(field.near.len());
            },
        );
        // Groups' series were built and stood for their discs: some points summed only a
        // few discs themselves.
        assert!(
            field.tree.built() >= 10,
            "{} groups built",
            field.tree.built()
        );
        assert!(
            fewest_near <= 6,
            "at best {fewest_near} of 36 discs summed one by one"
        );
    }

    #[test]
    fn a_flow_without_panels_is_its_freestream_sink_and_points() {
        let flow = Flow {
            freestream: DVec2::new(1.0, 0.0),
            sink: Some(Sink {
                position: DVec2::ZERO,
                strength: 0.5,
            }),
            elements: vec![
                Element::PointVortex {
                    pos: DVec2::new(0.0, 1.0),
                    gamma: 0.3,
                },
                Element::FluxSource {
                    pos: DVec2::new(-1.0, 0.0),
                    q: 0.2,
                },
            ],
            ..Default::default()
        };
        let mut field = VelocityField::new(&flow);
        for p in [
            DVec2::new(0.5, 0.5),
            DVec2::new(-2.0, 1.0),
            DVec2::new(3.0, -1.0),
        ] {
            assert!((field.velocity(p) - flow.velocity(p)).length() < 1e-15);
        }
    }
}

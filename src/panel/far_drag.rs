//! Drags that refill nothing: a body translated far from the others, solved through one
//! Woodbury identity on blocks factorised when the drag starts.
//!
//! The Schur path ([`schur`](super::schur)) still refills the moving body's rows and columns
//! and factorises its Schur complement at every step: at the page's paper-fig4 drag (the
//! dragged disc holds 37 % of the unknowns) that is most of a step. When every static body lies
//! beyond an expansion frame about the moving ones and they only translate, neither is needed:
//!
//! - the static block `A_FF` and the moving bodies' own block `A_mm` do not change under a
//!   translation; both are factorised once;
//! - the couplings pass through the frame's series: `A_Fm ~ E M(d)` and `A_mF ~ L(d) P`, where
//!   `E` (the multipole basis at the static rows) and `P` (the static unknowns' local
//!   coefficients) do not move, and a translation `d` of the moving bodies acts on their
//!   multipole coefficients and on their rows' local basis through two small triangular
//!   matrices, `M(d) = T_M(d) M_0` and `L(d) = L_0 T_L(d)` (binomial shifts of the series; exact
//!   for the kept terms);
//! - so the Schur complement is `S = A_mm - L_0 C M_0` with `C = T_L K T_M` and
//!   `K = P A_FF^-1 E` fixed, and `S^-1 = A_mm^-1 + Q C (I - H C)^-1 M_0 A_mm^-1` with
//!   `Q = A_mm^-1 L_0` and `H = M_0 Q` fixed.
//!
//! A step costs three products and one LU of the frame's width (`w x w`, about a hundred), a
//! solve with each factorised block and a few products of width `w`: no matrix entry is
//! computed. The solution is checked outright on the rows where the series are weakest (the
//! static rows nearest the frame, the moving rows farthest out, and a few spread over the
//! rest); the step is refused, and the planner refills and solves another way, when that check
//! misses [`RESIDUAL_BOUND`]. The frame is rebuilt (new series and products, no new
//! factorisation) when a moving body leaves its inner disc.

use super::assembly::{Layout, Scratch};
use super::body::Body;
use super::dense::DenseLu;
use super::expansion::{Frame, mul, spot_rows};
use super::gmres::norm;
use super::planner::RESIDUAL_BOUND;
use super::schur::SchurDrag;
use super::solver::Method;
use super::static_block::SolveCache;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use glam::DVec2;

/// Preferred `r_in / r_out`: fewer terms (a narrower step) against less room to drag.
const RATIO: f64 = 0.4;
/// Largest `r_in / r_out` taken when the moving bodies fill more of the free disc.
const MAX_RATIO: f64 = 0.6;
/// `r_out` as a share of the distance from the centre to the nearest static panel.
const REACH: f64 = 0.95;

/// Why the far drag did not solve a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// The method keeps per-body vortex columns, which the step does not update.
    Method,
    /// A static body lies too close for a frame, or the radii are too close.
    NoFrame,
    /// A static body changed, or the moving ones did not all translate by one offset.
    NotTranslated,
    /// The outright residual on the checked rows missed the bound.
    Residual,
    /// A value was not finite.
    NonFinite,
}

impl Refusal {
    /// Short name for read-outs.
    pub fn name(self) -> &'static str {
        match self {
            Refusal::Method => "far drag: method with vortex columns",
            Refusal::NoFrame => "far drag: a static body within the frame",
            Refusal::NotTranslated => "far drag: not a translation",
            Refusal::Residual => "far drag: residual check missed",
            Refusal::NonFinite => "far drag: non-finite value",
        }
    }
}

/// What a far-drag solve found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FarReport {
    /// Rows whose residual was computed outright.
    pub checked_rows: usize,
    /// `sqrt(N) max |r_i| / ||b||` over the checked rows: a bound on the relative residual
    /// when the checked rows are the worst, as the series' error says they are.
    pub relative_residual: f64,
}

/// A frame, where the moving bodies stood when it was built, and the products that depend on
/// it.
struct Framed {
    frame: Frame,
    /// Mean contour point of each moving body when the frame was built.
    anchors: Vec<DVec2>,
    /// The moving bodies' contours and interiors then (for the translation check).
    reference: Vec<(Vec<DVec2>, DVec2)>,
    /// `W = A_FF^-1 E` (`n_F x w`).
    w: Mat<f64>,
    /// `P` (`w x n_F`), `K = P W`, `M_0` (`w x n_m`), `L_0` (`n_m x w`), `Q = A_mm^-1 L_0`,
    /// `H = M_0 Q`.
    p: Mat<f64>,
    k: Mat<f64>,
    m0: Mat<f64>,
    l0: Mat<f64>,
    q: Mat<f64>,
    h: Mat<f64>,
    /// Static rows checked outright (layout indices).
    spot_static: Vec<usize>,
}

/// The step of the current geometry.
struct Step {
    /// `T_M`, `T_L` and `C = T_L K T_M` (each `w x w`).
    t_m: Mat<f64>,
    t_l: Mat<f64>,
    c: Mat<f64>,
    /// LU of `I - H C`.
    g: DenseLu,
    /// Moving rows checked outright (layout indices).
    spot_moving: Vec<usize>,
    /// The geometry it is for.
    bodies: Vec<Body>,
}

/// A drag of translated bodies far from the static ones.
pub(crate) struct FarDrag {
    moving: Vec<usize>,
    mask: Vec<bool>,
    m_idx: Vec<usize>,
    f_idx: Vec<usize>,
    /// The static bodies (checked unchanged at every step).
    statics: Vec<Body>,
    a_ff: DenseLu,
    a_mm: DenseLu,
    framed: Framed,
    step: Option<Step>,
    /// The last static right-hand side and `A_FF^-1 b_F`.
    static_cache: SolveCache,
}

fn mean(points: &[DVec2]) -> DVec2 {
    points.iter().copied().sum::<DVec2>() / points.len().max(1) as f64
}

fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    out
}

/// `out = a x` for a vector `x`.
fn apply(a: MatRef<'_, f64>, x: &[f64], out: &mut [f64]) {
    matmul(
        MatMut::from_column_major_slice_mut(out, a.nrows(), 1),
        Accum::Replace,
        a,
        MatRef::from_column_major_slice(x, a.ncols(), 1),
        1.0,
        Par::Seq,
    );
}

/// The real form (`2P x 2P`) of the complex matrix whose `(row, col)` entry `coefficient(row,
/// col)` gives, acting on coefficients stored as `Re`, `Im` pairs.
fn real_form(terms: usize, coefficient: impl Fn(usize, usize) -> Option<DVec2>) -> Mat<f64> {
    let mut t = Mat::<f64>::zeros(2 * terms, 2 * terms);
    for r in 0..terms {
        for c in 0..terms {
            if let Some(z) = coefficient(r, c) {
                t[(2 * r, 2 * c)] = z.x;
                t[(2 * r, 2 * c + 1)] = -z.y;
                t[(2 * r + 1, 2 * c)] = z.y;
                t[(2 * r + 1, 2 * c + 1)] = z.x;
            }
        }
    }
    t
}

/// `binom(n, j) delta^j` for `j = 0..=n`, for every `n < terms` (row `n`), complex.
fn shifted_binomials(terms: usize, delta: DVec2) -> Vec<Vec<DVec2>> {
    (0..terms)
        .map(|n| {
            let mut row = Vec::with_capacity(n + 1);
            let mut c = DVec2::X;
            for j in 0..=n {
                row.push(c);
                c = mul(c, delta) * ((n - j) as f64 / (j + 1) as f64);
            }
            row
        })
        .collect()
}

/// The multipole shift from [`shifted_binomials`] of `delta` (in units of the check radius):
/// the coefficients of bodies moved by `delta`, `a'_m = sum_{k<=m} binom(m, m-k)
/// delta^(m-k) a_k`.
fn multipole_shift(table: &[Vec<DVec2>]) -> Mat<f64> {
    real_form(table.len(), |m, k| (k <= m).then(|| table[m][m - k]))
}

/// The local shift from [`shifted_binomials`] of `delta`: rows at points moved by `delta` read
/// coefficients `b'_j = sum_{l>=j} binom(l, j) delta^(l-j) b_l` at the old points.
fn local_shift(table: &[Vec<DVec2>]) -> Mat<f64> {
    real_form(table.len(), |j, l| (j <= l).then(|| table[l][l - j]))
}

impl FarDrag {
    /// Start a drag of `moving` on the geometry of `layout` and `bodies`, with the row-major
    /// `matrix` of that geometry: both blocks factorised, the first frame built.
    pub(crate) fn new(
        layout: &Layout,
        bodies: &[Body],
        moving: &[usize],
        matrix: &[f64],
    ) -> Result<Self, Refusal> {
        if layout.method() == Method::SourceVortex {
            return Err(Refusal::Method);
        }
        if moving.is_empty() || moving.iter().any(|&b| b >= bodies.len()) {
            return Err(Refusal::NotTranslated);
        }
        let (m_idx, f_idx, _, mask) = SchurDrag::split(layout, moving);
        let size = layout.size();
        // Both blocks are factorised only once a frame exists: a refused drag costs nothing.
        let frame = Self::choose_frame(bodies, &mask, None).ok_or(Refusal::NoFrame)?;
        let a_ff = DenseLu::factor_block(matrix, size, &f_idx);
        let a_mm = DenseLu::factor_block(matrix, size, &m_idx);
        let framed = Self::build_frame(layout, bodies, &mask, &m_idx, &f_idx, &a_ff, &a_mm, frame)?;
        Ok(FarDrag {
            moving: moving.to_vec(),
            mask,
            m_idx,
            f_idx,
            statics: bodies.to_vec(),
            a_ff,
            a_mm,
            framed,
            step: None,
            static_cache: SolveCache::default(),
        })
    }

    /// The moving bodies.
    pub(crate) fn moving(&self) -> &[usize] {
        &self.moving
    }

    /// Whether the step prepared last is for exactly `bodies`.
    pub(crate) fn current(&self, bodies: &[Body]) -> bool {
        self.step.as_ref().is_some_and(|s| s.bodies == bodies)
    }

    /// A frame about the moving bodies (`mask`) of `bodies`, reaching as close to the nearest
    /// static panel as [`REACH`] allows and leaving the moving bodies room to move (up to their
    /// radius, within [`MAX_RATIO`]). With the drag's direction `ahead` (a unit vector, on a
    /// re-frame) the centre leads the bodies by half that room, so that a straight drag crosses
    /// the whole inner disc before the next frame.
    fn choose_frame(bodies: &[Body], mask: &[bool], ahead: Option<DVec2>) -> Option<Frame> {
        let points: Vec<DVec2> = (0..bodies.len())
            .filter(|&b| mask[b])
            .flat_map(|b| {
                bodies[b]
                    .contour
                    .iter()
                    .copied()
                    .chain([bodies[b].interior])
            })
            .collect();
        let (lo, hi) = points.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        let panel = (0..bodies.len())
            .filter(|&b| mask[b])
            .flat_map(|b| (0..bodies[b].panel_count()).map(move |k| bodies[b].panel(k)))
            .map(|(a, q)| a.distance(q))
            .fold(0.0, f64::max);
        let statics: Vec<(DVec2, DVec2)> = (0..bodies.len())
            .filter(|&b| !mask[b])
            .flat_map(|b| (0..bodies[b].panel_count()).map(move |k| bodies[b].panel(k)))
            .collect();
        // The frame about `centre` and the room it leaves (m), if any.
        let about = |centre: DVec2| -> Option<(Frame, f64)> {
            let radius = points
                .iter()
                .map(|p| p.distance(centre))
                .fold(0.0, f64::max);
            let clear = statics
                .iter()
                .map(|&(a, q)| crate::geometry::closest_on_segment(centre, a, q).distance(centre))
                .fold(f64::INFINITY, f64::min);
            let least_in = radius + 2.0 * panel;
            let r_out = if clear.is_finite() {
                REACH * clear
            } else {
                // No static body: any frame will do.
                (least_in + radius) / RATIO
            };
            let r_in = (least_in + radius)
                .max(RATIO * r_out)
                .min(MAX_RATIO * r_out);
            if r_in < least_in {
                return None;
            }
            Frame::new(centre, r_in, r_out).map(|f| (f, r_in - least_in))
        };
        let centre = 0.5 * (lo + hi);
        let (frame, room) = about(centre)?;
        let led = ahead
            .filter(|a| a.is_finite() && room > 0.0)
            .and_then(|a| about(centre + 0.5 * room * a))
            .filter(|(led, _)| led.r_in >= frame.r_in);
        Some(led.map_or(frame, |(f, _)| f))
    }

    /// The series and products of `frame` on the current geometry (the moving bodies in
    /// their place now).
    #[allow(clippy::too_many_arguments)]
    fn build_frame(
        layout: &Layout,
        bodies: &[Body],
        mask: &[bool],
        m_idx: &[usize],
        f_idx: &[usize],
        a_ff: &DenseLu,
        a_mm: &DenseLu,
        frame: Frame,
    ) -> Result<Framed, Refusal> {
        let width = frame.width();
        let (nm, nf) = (m_idx.len(), f_idx.len());
        let static_mask: Vec<bool> = mask.iter().map(|m| !m).collect();
        // E at the static rows (column-major, solved in place into W), P, M_0, L_0.
        let mut e = vec![0.0; nf * width];
        let mut basis = vec![0.0; width];
        let mut distance = Vec::with_capacity(nf);
        for (r, &i) in f_idx.iter().enumerate() {
            if let Some((z, n)) = layout.row_control(i) {
                frame.multipole_row(z, n, &mut basis);
                for (q, &v) in basis.iter().enumerate() {
                    e[q * nf + r] = v;
                }
                distance.push((-z.distance(frame.centre), i));
            }
        }
        a_ff.solve_columns(&mut e, width);
        let w = Mat::from_fn(nf, width, |r, q| e[q * nf + r]);
        let local = frame.local(layout, &static_mask, f_idx);
        let p = Mat::from_fn(width, nf, |q, j| local[q * nf + j]);
        let moments = frame.multipole(layout, mask, m_idx);
        let m0 = Mat::from_fn(width, nm, |q, j| moments[q * nm + j]);
        let mut l0 = Mat::<f64>::zeros(nm, width);
        for (r, &i) in m_idx.iter().enumerate() {
            if let Some((z, n)) = layout.row_control(i) {
                frame.local_row(z, n, &mut basis);
                for (q, &v) in basis.iter().enumerate() {
                    l0[(r, q)] = v;
                }
            }
        }
        let mut q = l0.clone();
        a_mm.solve_mat(q.as_mut());
        let k = product(p.as_ref(), w.as_ref());
        let h = product(m0.as_ref(), q.as_ref());
        let finite =
            |m: &Mat<f64>| (0..m.ncols()).all(|c| (0..m.nrows()).all(|r| m[(r, c)].is_finite()));
        if ![&w, &k, &h, &q].into_iter().all(finite) {
            return Err(Refusal::NonFinite);
        }
        // The static rows nearest the frame carry the multipole's largest error.
        let spot_static = spot_rows(&distance);
        let moving: Vec<usize> = (0..bodies.len()).filter(|&b| mask[b]).collect();
        Ok(Framed {
            anchors: moving.iter().map(|&b| mean(&bodies[b].contour)).collect(),
            reference: moving
                .iter()
                .map(|&b| (bodies[b].contour.clone(), bodies[b].interior))
                .collect(),
            frame,
            w,
            p,
            k,
            m0,
            l0,
            q,
            h,
            spot_static,
        })
    }

    /// The common offset of the moving bodies from where the frame was built, when `bodies`
    /// keeps every static one and translates every moving one by it (to rounding).
    fn offset(&self, bodies: &[Body]) -> Option<DVec2> {
        if bodies.len() != self.statics.len() {
            return None;
        }
        for (b, (new, old)) in bodies.iter().zip(&self.statics).enumerate() {
            if !self.mask[b] && new != old {
                return None;
            }
        }
        let mut common: Option<DVec2> = None;
        for (k, &b) in self.moving.iter().enumerate() {
            let (contour, interior) = &self.framed.reference[k];
            let body = &bodies[b];
            if body.contour.len() != contour.len() {
                return None;
            }
            let d = mean(&body.contour) - self.framed.anchors[k];
            let extent = contour
                .iter()
                .map(|p| p.distance(self.framed.anchors[k]))
                .fold(0.0, f64::max);
            let tol = 1e-13 * (1.0 + extent + d.length());
            let moved = |p: DVec2, q: DVec2| (p + d).distance(q) <= tol;
            let same = contour
                .iter()
                .zip(&body.contour)
                .all(|(&p, &q)| moved(p, q))
                && moved(*interior, body.interior);
            if !same || common.is_some_and(|c| c.distance(d) > tol) {
                return None;
            }
            common.get_or_insert(d);
        }
        common
    }

    /// Whether `bodies` is a geometry this drag can step to (before any frame change).
    pub(crate) fn covers(&self, bodies: &[Body]) -> bool {
        self.offset(bodies).is_some()
    }

    /// Prepare the step for `bodies` (on `layout`, their layout): the shifts, `C` and the LU
    /// of `I - H C`; a new frame first when a moving body left the inner disc.
    pub(crate) fn step(&mut self, layout: &Layout, bodies: &[Body]) -> Result<(), Refusal> {
        self.step = None;
        let mut d = self.offset(bodies).ok_or(Refusal::NotTranslated)?;
        let frame = &self.framed.frame;
        let inside = self.moving.iter().all(|&b| {
            bodies[b]
                .contour
                .iter()
                .chain([&bodies[b].interior])
                .all(|p| p.distance(frame.centre) <= frame.r_in)
        });
        if !inside {
            let ahead = d.try_normalize();
            let frame = Self::choose_frame(bodies, &self.mask, ahead).ok_or(Refusal::NoFrame)?;
            self.framed = Self::build_frame(
                layout,
                bodies,
                &self.mask,
                &self.m_idx,
                &self.f_idx,
                &self.a_ff,
                &self.a_mm,
                frame,
            )?;
            d = DVec2::ZERO;
        }
        let f = &self.framed;
        let terms = f.frame.terms;
        let delta = d / f.frame.r_check;
        let table = shifted_binomials(terms, delta);
        let (t_m, t_l) = (multipole_shift(&table), local_shift(&table));
        let c = product(product(t_l.as_ref(), f.k.as_ref()).as_ref(), t_m.as_ref());
        let hc = product(f.h.as_ref(), c.as_ref());
        let width = f.frame.width();
        let mut g_rows = Vec::with_capacity(width * width);
        for r in 0..width {
            for q in 0..width {
                g_rows.push(if r == q { 1.0 } else { 0.0 } - hc[(r, q)]);
            }
        }
        if g_rows.iter().any(|v| !v.is_finite()) {
            return Err(Refusal::NonFinite);
        }
        // The moving rows farthest out carry the local series' largest error.
        let distance: Vec<(f64, usize)> = self
            .m_idx
            .iter()
            .filter_map(|&i| {
                layout
                    .row_control(i)
                    .map(|(z, _)| (z.distance(f.frame.centre), i))
            })
            .collect();
        let spot_moving = spot_rows(&distance);
        self.step = Some(Step {
            t_m,
            t_l,
            c,
            g: DenseLu::factor_rows(g_rows, width),
            spot_moving,
            bodies: bodies.to_vec(),
        });
        Ok(())
    }

    /// Solve the prepared geometry (on `layout`) for `rhs` (layout order), checked outright on
    /// the weakest rows.
    pub(crate) fn solve(
        &self,
        layout: &Layout,
        rhs: &[f64],
    ) -> Result<(Vec<f64>, FarReport), Refusal> {
        let step = self.step.as_ref().ok_or(Refusal::NotTranslated)?;
        let f = &self.framed;
        let size = rhs.len();
        let width = f.frame.width();
        let (nm, nf) = (self.m_idx.len(), self.f_idx.len());
        let b_norm = norm(rhs);
        if b_norm == 0.0 {
            return Ok((vec![0.0; size], FarReport::default()));
        }
        let b_f: Vec<f64> = self.f_idx.iter().map(|&i| rhs[i]).collect();
        let y = self.static_cache.solve(&b_f, |y| self.a_ff.solve(y));
        // g = b_m - L_0 T_L P y.
        let mut py = vec![0.0; width];
        apply(f.p.as_ref(), &y, &mut py);
        let mut tpy = vec![0.0; width];
        apply(step.t_l.as_ref(), &py, &mut tpy);
        let mut g = vec![0.0; nm];
        apply(f.l0.as_ref(), &tpy, &mut g);
        for (gi, &i) in g.iter_mut().zip(&self.m_idx) {
            *gi = rhs[i] - *gi;
        }
        // x_m = u + Q C (I - H C)^-1 M_0 u, u = A_mm^-1 g.
        self.a_mm.solve(&mut g);
        let u = g;
        let mut s = vec![0.0; width];
        apply(f.m0.as_ref(), &u, &mut s);
        step.g.solve(&mut s);
        let mut cs = vec![0.0; width];
        apply(step.c.as_ref(), &s, &mut cs);
        let mut x_m = vec![0.0; nm];
        apply(f.q.as_ref(), &cs, &mut x_m);
        for (x, ui) in x_m.iter_mut().zip(&u) {
            *x += ui;
        }
        // x_F = y - W T_M M_0 x_m.
        apply(f.m0.as_ref(), &x_m, &mut s);
        apply(step.t_m.as_ref(), &s, &mut cs);
        let mut wt = vec![0.0; nf];
        apply(f.w.as_ref(), &cs, &mut wt);
        let mut x = vec![0.0; size];
        for (p, &i) in self.f_idx.iter().enumerate() {
            x[i] = y[p] - wt[p];
        }
        for (q, &i) in self.m_idx.iter().enumerate() {
            x[i] = x_m[q];
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Refusal::NonFinite);
        }
        // The outright residual on the weakest rows.
        let mut row = vec![0.0; size];
        let mut vortex = vec![0.0; layout.bodies()];
        let mut scratch = Scratch::default();
        let mut worst: f64 = 0.0;
        let checked = f.spot_static.iter().chain(&step.spot_moving);
        let mut rows = 0;
        for &i in checked {
            layout.fill_row(i, &mut row, &mut vortex, None, &mut scratch);
            let ax: f64 = row.iter().zip(&x).map(|(a, v)| a * v).sum();
            worst = worst.max((rhs[i] - ax).abs());
            rows += 1;
        }
        let relative_residual = (size as f64).sqrt() * worst / b_norm;
        if !relative_residual.is_finite() {
            return Err(Refusal::NonFinite);
        }
        if relative_residual > RESIDUAL_BOUND {
            return Err(Refusal::Residual);
        }
        Ok((
            x,
            FarReport {
                checked_rows: rows,
                relative_residual,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panel::expansion::SPOT_WORST;
    use crate::panel::expansion::tests::circle;
    use crate::panel::flow::Sink;
    use crate::panel::solver::{FlowConditions, right_hand_side};

    /// The outright check is what makes a step's answer trusted: solved on the geometry it was
    /// prepared for, it passes; checked against a geometry a millimetre off, it refuses.
    #[test]
    fn the_outright_residual_check_refuses_an_answer_for_another_geometry() {
        let at = |x: f64| {
            vec![
                circle(DVec2::ZERO, 0.3, 80),
                circle(DVec2::new(x, 0.2), 0.2, 60),
            ]
        };
        let start = at(2.0);
        let layout = Layout::new(Method::LinearVortex, &start);
        let (matrix, _) = crate::panel::assembly::assemble_rows(&layout);
        let mut drag = FarDrag::new(&layout, &start, &[1], &matrix).expect("a far drag");
        let conditions = FlowConditions {
            freestream: DVec2::new(1.0, 0.3),
            sink: Some(Sink {
                position: DVec2::new(3.0, 1.0),
                strength: 1.0,
            }),
            circulations: vec![0.1, -0.2],
            wall_motions: Vec::new(),
        };
        let moved = at(2.03);
        let moved_layout = Layout::new(Method::LinearVortex, &moved);
        drag.step(&moved_layout, &moved).expect("a translation");
        let rhs = right_hand_side(&moved_layout, &moved, &[], &conditions).expect("rhs");
        let (_, report) = drag.solve(&moved_layout, &rhs).expect("solved");
        assert!(report.relative_residual <= RESIDUAL_BOUND, "{report:?}");
        assert!(report.checked_rows >= 2 * SPOT_WORST, "{report:?}");
        let off = at(2.031);
        let off_layout = Layout::new(Method::LinearVortex, &off);
        assert_eq!(
            drag.solve(&off_layout, &rhs).map(|(_, r)| r),
            Err(Refusal::Residual)
        );
        // A turn is no translation.
        let mut turned = moved.clone();
        turned[1].contour.rotate_left(1);
        assert!(!drag.covers(&turned));
        assert_eq!(
            drag.step(&Layout::new(Method::LinearVortex, &turned), &turned),
            Err(Refusal::NotTranslated)
        );
    }

    /// The shifts reproduce the series of the moved body: its multipole coefficients and its
    /// rows' local basis at the new place, to rounding.
    #[test]
    fn shifted_series_equal_the_series_of_the_moved_body() {
        let frame = Frame::new(DVec2::new(0.1, 0.2), 0.5, 1.25).expect("frame");
        let d = DVec2::new(0.07, -0.05);
        let moved = |off: DVec2| vec![circle(DVec2::new(0.1, 0.2) + off, 0.3, 60)];
        let (before, after) = (moved(DVec2::ZERO), moved(d));
        let (la, lb) = (
            Layout::new(Method::LinearVortex, &before),
            Layout::new(Method::LinearVortex, &after),
        );
        let cols = la.body_indices(0);
        let n = cols.len();
        let delta = d / frame.r_check;
        let m0 = frame.multipole(&la, &[true], &cols);
        let m1 = frame.multipole(&lb, &[true], &cols);
        let table = shifted_binomials(frame.terms, delta);
        let t = multipole_shift(&table);
        let w = frame.width();
        let scale = m1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for j in 0..n {
            for r in 0..w {
                let shifted: f64 = (0..w).map(|c| t[(r, c)] * m0[c * n + j]).sum();
                assert!(
                    (shifted - m1[r * n + j]).abs() <= 1e-12 * scale,
                    "moment {r} of column {j}: {shifted} against {}",
                    m1[r * n + j]
                );
            }
        }
        let tl = local_shift(&table);
        let (mut b0, mut b1) = (vec![0.0; w], vec![0.0; w]);
        for i in 0..la.size() {
            let (Some((z0, n0)), Some((z1, n1))) = (la.row_control(i), lb.row_control(i)) else {
                continue;
            };
            frame.local_row(z0, n0, &mut b0);
            frame.local_row(z1, n1, &mut b1);
            for c in 0..w {
                let shifted: f64 = (0..w).map(|r| b0[r] * tl[(r, c)]).sum();
                assert!((shifted - b1[c]).abs() <= 1e-12, "row {i}, term {c}");
            }
        }
    }
}

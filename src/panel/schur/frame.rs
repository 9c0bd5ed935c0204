//! The drag's frame: the expansion about the moving bodies, its near set, `W = A_FF^-1 U` and
//! `K = V W`, with the near columns of `A_FF^-1` kept across frames; and the far rows a step
//! checks outright.

use super::{Refusal, SchurDrag};
use crate::panel::assembly::Layout;
use crate::panel::body::Body;
use crate::panel::dense::parallelism;
use crate::panel::expansion::{Frame, spot_rows};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat};
use glam::DVec2;

/// How far the frame's inner disc reaches beyond the moving bodies, relative to their radius
/// (at least two panel lengths): the least drag distance before the frame is re-centred.
const MARGIN: f64 = 0.3;
/// A new frame's room as a multiple of the drag's last step, so that a steady drag crosses
/// `1.5 STEP_ROOM` steps per frame (the centre leads the bodies by half the room): a frame
/// costs a static solve per column, a step only the couplings.
const STEP_ROOM: f64 = 2.0;
/// The room's cap, relative to the moving bodies' radius: a fling's long step must not pull
/// half the scene into the near set.
const MAX_ROOM: f64 = 2.0;
/// Entries (`f64`) of the static block's inverse columns kept across frames (16 MB).
const NEAR_CACHE_ENTRIES: usize = 1 << 21;
/// `r_in / r_out` of a frame: static bodies closer than `r_out` couple exactly.
const RATIO: f64 = 0.5;
/// The largest `r_in / r_out` a frame takes to leave a static body out of its near set, where
/// that costs less ([`SchurDrag::outer_radius`]): 39 terms at [`SERIES_TOLERANCE`].
const MAX_RATIO: f64 = 0.7;
/// Steps a steady drag makes per frame (the room for [`STEP_ROOM`] strides, crossed in 1.5
/// of them each way from the lead): a frame's cost is shared by this many steps.
const STEPS_PER_FRAME: f64 = 3.0;
/// Where a frame's series are cut: `(r_in / r_out)^P` below it, 20 terms at [`RATIO`] instead
/// of the 47 of [`expansion::TOLERANCE`](crate::panel::expansion::TOLERANCE). A step refines
/// what the series miss (a static solve per sweep) and checks the result against the residual
/// bound, and the bound is pessimistic here: the moving bodies lie well inside `r_in`, the rows
/// well beyond `r_out`. A frame costs a static solve per column, so fewer terms make it
/// cheaper, and a step may need a second sweep instead: in `forest`'s page-sized drag steps
/// (`examples/drag_steps.rs --forest`) a cut at 1e-8 (27 terms) met the bound in one sweep
/// every step; at 1e-6 one step in twelve took two, while the first frame cost 40 % less and
/// a later one 25 % less. At 1e-5 a third of the steps took two sweeps, which cost more than
/// the frames saved.
const SERIES_TOLERANCE: f64 = 1e-6;

/// A frame and what depends on it. Static unknowns are named by their position among the
/// static ones (in `f_idx`), which the moving bodies' unknowns changing in number or place do not
/// change.
pub(super) struct Expansion {
    pub(super) frame: Frame,
    /// Positions of the near static unknowns (their rows are the same).
    pub(super) near: Vec<usize>,
    /// Positions of the far static panel rows, and their multipole basis (row-major,
    /// `far_rows x width`).
    pub(super) far_rows: Vec<usize>,
    pub(super) far_basis: Vec<f64>,
    /// `W = A_FF^-1 U` (`n_F x c`) and `K = V W` (`c x c`), `c = near + width`.
    pub(super) w: Mat<f64>,
    pub(super) k: Mat<f64>,
}

impl Expansion {
    /// Columns of `U`, `W` and `K`: the near unknowns and the multipole's width.
    pub(super) fn columns(&self) -> usize {
        self.near.len() + self.frame.width()
    }
}

/// Columns of `A_FF^-1` by static position, kept across a drag's frames.
#[derive(Default)]
pub(super) struct NearColumns {
    pub(super) columns: Vec<Option<Vec<f64>>>,
    /// Columns held.
    pub(super) stored: usize,
}

impl NearColumns {
    pub(super) fn get(&self, p: usize) -> Option<&Vec<f64>> {
        self.columns.get(p).and_then(Option::as_ref)
    }

    /// Keep `column` for position `p` of `static_count`.
    pub(super) fn insert(&mut self, static_count: usize, p: usize, column: Vec<f64>) {
        self.columns
            .resize(static_count.max(self.columns.len()), None);
        if self.columns[p].replace(column).is_none() {
            self.stored += 1;
        }
    }

    /// Drop every column but those at `positions`.
    pub(super) fn keep_only(&mut self, positions: &[usize]) {
        for (p, column) in self.columns.iter_mut().enumerate() {
            if column.is_some() && !positions.contains(&p) {
                *column = None;
                self.stored -= 1;
            }
        }
    }
}

impl SchurDrag {
    /// A frame about the moving bodies' current place, its near set, `W` and `K`. The frame
    /// leaves room for [`STEP_ROOM`] drag steps of `stride` (the last one) and leads the bodies
    /// along it by half that room; `cache` holds the near columns of `W` of earlier frames.
    pub(super) fn reframe(
        &self,
        layout: &Layout,
        bodies: &[Body],
        stride: DVec2,
        cache: &mut NearColumns,
    ) -> Result<Expansion, Refusal> {
        let (lo, hi) = self.moving_points(bodies).fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p), hi.max(p)),
        );
        let centre = 0.5 * (lo + hi);
        let radius = self
            .moving_points(bodies)
            .map(|p| p.distance(centre))
            .fold(0.0, f64::max);
        let panel = self
            .moving
            .iter()
            .flat_map(|&b| (0..bodies[b].panel_count()).map(move |k| bodies[b].panel(k)))
            .map(|(a, b)| a.distance(b))
            .fold(0.0, f64::max);
        let step = if stride.is_finite() {
            stride.length()
        } else {
            0.0
        };
        let room = (MARGIN * radius)
            .max(2.0 * panel)
            .max((STEP_ROOM * step).min(MAX_ROOM * radius));
        // Led by half the room: the bodies lie within `radius + room / 2` of the centre and
        // go `1.5 room` ahead (half of it back) before the next frame.
        let centre = centre + 0.5 * room * stride.normalize_or_zero();
        let r_in = radius + room;
        // Each static body's nearest point to the centre (the moving ones: none).
        let closest: Vec<f64> = bodies
            .iter()
            .enumerate()
            .map(|(b, body)| {
                if self.mask[b] {
                    return f64::INFINITY;
                }
                (0..body.panel_count())
                    .map(|k| {
                        let (a, q) = body.panel(k);
                        crate::geometry::closest_on_segment(centre, a, q).distance(centre)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let (r_out, frame) = self.outer_radius(layout, &closest, centre, r_in, cache)?;
        let mut near_mask = vec![false; bodies.len()];
        let mut far_mask = vec![false; bodies.len()];
        for (b, &d) in closest.iter().enumerate() {
            if self.mask[b] {
                continue;
            }
            if d < r_out {
                near_mask[b] = true;
            } else {
                far_mask[b] = true;
            }
        }
        // Near unknowns and far rows by static position.
        let near: Vec<usize> = (0..bodies.len())
            .filter(|&b| near_mask[b])
            .flat_map(|b| layout.body_indices(b))
            .map(|i| self.f_pos[i])
            .collect();
        let far_unknowns: Vec<usize> = (0..bodies.len())
            .filter(|&b| far_mask[b])
            .flat_map(|b| layout.body_indices(b))
            .collect();
        let width = frame.width();
        let mut far_rows = Vec::new();
        let mut far_basis = Vec::new();
        let mut basis = vec![0.0; width];
        for &i in &far_unknowns {
            if let Some((p, n)) = layout.row_control(i) {
                frame.multipole_row(p, n, &mut basis);
                far_rows.push(self.f_pos[i]);
                far_basis.extend_from_slice(&basis);
            }
        }
        let nf = self.f_idx.len();
        let c = near.len() + width;
        // U: unit columns at the near unknowns, the multipole basis on the far rows. Solved
        // are the near columns no earlier frame solved, and the basis.
        let missing: Vec<usize> = near
            .iter()
            .copied()
            .filter(|&p| cache.get(p).is_none())
            .collect();
        let solved = missing.len() + width;
        let mut u = vec![0.0; nf * solved];
        for (k, &p) in missing.iter().enumerate() {
            u[k * nf + p] = 1.0;
        }
        for (r, &p) in far_rows.iter().enumerate() {
            for q in 0..width {
                u[(missing.len() + q) * nf + p] = far_basis[r * width + q];
            }
        }
        self.solver.solve_columns(&mut u, solved);
        if u.iter().any(|v| !v.is_finite()) {
            return Err(Refusal::NonFinite);
        }
        if (cache.stored + missing.len()) * nf > NEAR_CACHE_ENTRIES {
            cache.keep_only(&near);
        }
        for (k, &p) in missing.iter().enumerate() {
            cache.insert(nf, p, u[k * nf..(k + 1) * nf].to_vec());
        }
        let mut w = Mat::<f64>::zeros(nf, c);
        for (j, i) in near.iter().enumerate() {
            let column = cache.get(*i).ok_or(Refusal::NonFinite)?;
            for (r, &v) in column.iter().enumerate() {
                w[(r, j)] = v;
            }
        }
        for q in 0..width {
            let column = &u[(missing.len() + q) * nf..(missing.len() + q + 1) * nf];
            for (r, &v) in column.iter().enumerate() {
                w[(r, near.len() + q)] = v;
            }
        }
        // K = V W: the near rows of W, and the far unknowns' local series applied to theirs.
        let local = frame.local(layout, &far_mask, &far_unknowns);
        let nfar = far_unknowns.len();
        let lmat = Mat::from_fn(width, nfar, |r, j| local[r * nfar + j]);
        let wfar = Mat::from_fn(nfar, c, |r, j| w[(self.f_pos[far_unknowns[r]], j)]);
        let mut k = Mat::<f64>::zeros(c, c);
        for (r, &p) in near.iter().enumerate() {
            for j in 0..c {
                k[(r, j)] = w[(p, j)];
            }
        }
        matmul(
            k.as_mut().subrows_mut(near.len(), width),
            Accum::Replace,
            lmat.as_ref(),
            wfar.as_ref(),
            1.0,
            parallelism(nfar),
        );
        Ok(Expansion {
            frame,
            near,
            far_rows,
            far_basis,
            w,
            k,
        })
    }

    /// The frame's outer radius and the frame, for the moving bodies inside `r_in` of `centre`
    /// and the static bodies' nearest points at `closest`. Static bodies within `r_out` couple
    /// exactly (the near set), the others through the series, whose width grows with `r_in /
    /// r_out`. `r_in / RATIO` is the default; where a body lies beyond `r_in / MAX_RATIO` but
    /// within it, `r_out` at that body leaves it (and every body beyond) out of the near set at
    /// the cost of longer series. The radius taken is the one of least cost, counted in flops:
    /// a step's Schur products, `2 n_m c^2` for `c` near unknowns plus the width, over
    /// [`STEPS_PER_FRAME`] steps, and the frame's static solves, one per series column and per
    /// near unknown no earlier frame solved. A dragged body beside large neighbours (a ring of
    /// 600-unknown circles) trades its 1000 near unknowns for 80 series columns; a pillar among
    /// small ones keeps them.
    fn outer_radius(
        &self,
        layout: &Layout,
        closest: &[f64],
        centre: DVec2,
        r_in: f64,
        cache: &NearColumns,
    ) -> Result<(f64, Frame), Refusal> {
        let nm = self.m_idx.len() as f64;
        let per_solve = 2.0 * self.solver.numbers_per_solve() as f64;
        let cost = |r_out: f64, width: usize| {
            let (mut near, mut unsolved) = (0usize, 0usize);
            for (b, &d) in closest.iter().enumerate() {
                if d < r_out {
                    for i in layout.body_indices(b) {
                        near += 1;
                        if cache.get(self.f_pos[i]).is_none() {
                            unsolved += 1;
                        }
                    }
                }
            }
            let c = (near + width) as f64;
            STEPS_PER_FRAME * 2.0 * nm * c * c + per_solve * (width + unsolved) as f64
        };
        let default_r = r_in / RATIO;
        let mut best: Option<(f64, f64, Frame)> = None;
        let candidates = std::iter::once(default_r).chain(
            closest
                .iter()
                .copied()
                .filter(|&d| d < default_r && d * MAX_RATIO >= r_in),
        );
        for r_out in candidates {
            let Some(frame) = Frame::with_tolerance(centre, r_in, r_out, SERIES_TOLERANCE) else {
                continue;
            };
            let c = cost(r_out, frame.width());
            if best.as_ref().is_none_or(|b| c < b.0) {
                best = Some((c, r_out, frame));
            }
        }
        best.map(|(_, r_out, frame)| (r_out, frame))
            .ok_or(Refusal::NoFrame)
    }

    /// The far rows checked outright (positions in the frame's far rows): those nearest the
    /// frame, where the multipole's error is largest, and a few spread over the rest.
    pub(super) fn far_spots(&self, layout: &Layout) -> Option<Vec<usize>> {
        let e = self.expansion.as_ref()?;
        let scored: Vec<(f64, usize)> = e
            .far_rows
            .iter()
            .enumerate()
            .filter_map(|(r, &p)| {
                layout
                    .row_control(self.f_idx[p])
                    .map(|(z, _)| (-z.distance(e.frame.centre), r))
            })
            .collect();
        Some(spot_rows(&scored))
    }

    /// The rows whose moving columns a step computes, as a mask over rows: the near and the
    /// moving ones and the far ones at `spots`.
    pub(super) fn column_rows(&self, spots: &[usize]) -> Vec<bool> {
        let mut wanted = vec![false; self.f_pos.len()];
        for &i in &self.m_idx {
            wanted[i] = true;
        }
        if let Some(e) = &self.expansion {
            for &p in &e.near {
                wanted[self.f_idx[p]] = true;
            }
            for &r in spots {
                wanted[self.f_idx[e.far_rows[r]]] = true;
            }
        }
        wanted
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panel::dense::DenseLu;
    use crate::panel::hodlr::Hodlr;
    use crate::panel::solver::{self, FlowConditions, Method};
    use std::sync::Arc;

    fn circle(name: &str, centre: DVec2, panels: usize) -> Body {
        Body {
            name: name.into(),
            sources: Vec::new(),
            interior: centre,
            contour: crate::geometry::circle_polygon(centre, 0.5, panels, 0.0),
        }
    }

    /// A dragged circle of 240 panels between two of 600, 0.55 m off it on either side: at
    /// `r_in / RATIO` both neighbours would couple exactly (1202 near unknowns in every step's
    /// products); the frame takes `r_out` at their nearest points instead, leaves them to
    /// longer series, and the step still solves the system.
    #[test]
    fn large_neighbours_are_left_to_the_series_and_the_step_still_solves() {
        let mut bodies = vec![
            circle("moving", DVec2::ZERO, 240),
            circle("left", DVec2::new(-1.55, 0.0), 600),
            circle("right", DVec2::new(1.55, 0.0), 600),
        ];
        let method = Method::LinearVortex;
        let layout = Layout::new(method, &bodies);
        let full = Arc::new(Hodlr::new(&layout, &bodies));
        let mut drag = SchurDrag::hierarchical(&layout, &bodies, &[0], full);
        let delta = DVec2::new(0.01, 0.004);
        for p in &mut bodies[0].contour {
            *p += delta;
        }
        bodies[0].interior += delta;
        let layout = Layout::new(method, &bodies);
        drag.step_computed(&layout, &bodies, &mut [])
            .expect("a step");
        let e = drag.expansion.as_ref().expect("a frame");
        assert!(e.near.is_empty(), "{} near unknowns", e.near.len());
        let ratio = e.frame.r_in / e.frame.r_out;
        assert!(
            ratio > RATIO && ratio <= MAX_RATIO,
            "r_in / r_out = {ratio}"
        );
        let conditions = FlowConditions {
            freestream: DVec2::X,
            sink: None,
            circulations: vec![0.3, -0.2, 0.1],
            wall_motions: Vec::new(),
        };
        let rhs = solver::right_hand_side(&layout, &bodies, &[], &conditions).expect("rhs");
        let (x, report) = drag.solve(&rhs).expect("the step solves");
        assert!(report.relative_residual <= 1e-11, "{report:?}");
        let (matrix, _) = crate::panel::assembly::assemble_rows(&layout);
        let dense = DenseLu::factor_rows(matrix, layout.size());
        let mut exact = rhs.clone();
        dense.solve(&mut exact);
        let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = x
            .iter()
            .zip(&exact)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            err <= 1e-9 * scale,
            "off the dense solve by {err:e} of {scale:e}"
        );
    }
}

//! The drag's static set: which bodies stand still, where they are in a geometry, and the
//! drag narrowed to fewer of them (a merge) or widened back (the merged body parted).

use super::{NearColumns, Refusal, SchurDrag};
use crate::panel::assembly::Layout;
use crate::panel::body::Body;
use crate::panel::dense::{DenseLu, parallelism};
use crate::panel::solver::Method;
use crate::panel::static_block::StaticSolver;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef};

/// The bodies of `count` that are not at `statics` (ascending): the moving ones.
pub(super) fn moving_besides(count: usize, statics: &[usize]) -> Vec<usize> {
    let mut is_static = vec![false; count];
    for &b in statics {
        is_static[b] = true;
    }
    (0..count).filter(|&b| !is_static[b]).collect()
}

impl SchurDrag {
    /// Where each static body is in `bodies`: an ascending index, or `None` where it is gone
    /// (changed, or merged into another body).
    pub(super) fn placed(&self, bodies: &[Body]) -> Vec<Option<usize>> {
        let mut next = 0;
        self.fixed
            .iter()
            .map(|f| {
                let at = (next..bodies.len()).find(|&b| bodies[b] == *f);
                if let Some(b) = at {
                    next = b + 1;
                }
                at
            })
            .collect()
    }

    /// Split the geometry `bodies` (on `layout`) into the static bodies and the moving rest.
    pub(super) fn resplit(&mut self, layout: &Layout, bodies: &[Body]) -> Result<(), Refusal> {
        let placed = self.placed(bodies);
        if placed.iter().any(Option::is_none) || bodies.len() == self.fixed.len() {
            return Err(Refusal::StaticChanged);
        }
        let statics: Vec<usize> = placed.into_iter().flatten().collect();
        let moving = moving_besides(bodies.len(), &statics);
        // Recomputed every step: the moving bodies' panels may change in number (a merged
        // contour), which shifts the layout indices of the bodies after them.
        let (m_idx, f_idx, f_pos, mask) = Self::split(layout, &moving);
        if f_idx.len() != self.f_idx.len() {
            return Err(Refusal::StaticChanged);
        }
        self.moving = moving;
        self.mask = mask;
        self.m_idx = m_idx;
        self.f_idx = f_idx;
        self.f_pos = f_pos;
        Ok(())
    }

    /// This drag on the same whole-system factorisation with fewer static bodies: those gone
    /// from `bodies` (merged with a moving one, or changed) and those at `also_moving` (indices
    /// into `bodies`) move from now on. The static block's solver is rebuilt (a solve per
    /// unknown of the base's bodies that no longer stay still) and the frame starts again, with
    /// the kept columns carried over where they can be ([`SchurDrag::narrowed_columns`]).
    /// With `keep_wider` this drag is kept inside the new one, to be [taken
    /// back](SchurDrag::widest) when its static bodies are all there again (one level: a drag
    /// it kept itself is dropped). `None` where narrowing cannot be done: a dense drag, or
    /// nothing left static.
    pub(crate) fn narrowed(
        mut self,
        layout: &Layout,
        bodies: &[Body],
        also_moving: &[usize],
        keep_wider: bool,
    ) -> Option<SchurDrag> {
        let full = self.solver.base()?;
        let placed = self.placed(bodies);
        let keep: Vec<usize> = (0..self.fixed.len())
            .filter(|&k| placed[k].is_some_and(|b| !also_moving.contains(&b)))
            .collect();
        let base_layout = Layout::new(layout.method(), &self.base);
        if keep.is_empty() || base_layout.size() != full.size() {
            return None;
        }
        let mut still = vec![false; self.base.len()];
        for &k in &keep {
            still[self.fixed_in_base[k]] = true;
        }
        let base_moving: Vec<usize> = (0..self.base.len()).filter(|&b| !still[b]).collect();
        let (base_m, base_f, _, _) = Self::split(&base_layout, &base_moving);
        let solver = StaticSolver::hierarchical(full, base_m, base_f);
        let statics: Vec<usize> = keep.iter().filter_map(|&k| placed[k]).collect();
        let fixed_in_base = keep.iter().map(|&k| self.fixed_in_base[k]).collect();
        let base = self.base.clone();
        let near_columns = self.narrowed_columns(layout.method(), &keep);
        self.step = None;
        self.wider = None;
        let wider = keep_wider.then(|| Box::new(self));
        let mut drag =
            Self::from_parts(layout, bodies, &statics, solver, base, fixed_in_base, wider);
        drag.near_columns = near_columns;
        Some(drag)
    }

    /// The kept columns of this drag's `A_FF^-1`, carried to the static set of its fixed bodies
    /// at `keep` (by position there): with `B = A_FF^-1` and `K` the unknowns that leave the
    /// static set, `A_F'F'^-1 = B_F'F' - B_F'K B_KK^-1 B_KF'`, so every kept column outside `K`
    /// follows from the kept columns at `K` by dense products, where a new frame would solve
    /// each. Empty unless every column at `K` is kept (a merged neighbour is near the dragged
    /// body, so its columns usually are).
    fn narrowed_columns(&self, method: Method, keep: &[usize]) -> NearColumns {
        let nf = self.f_idx.len();
        let mut leaving = vec![false; nf];
        let layout = Layout::new(method, &self.geometry);
        for (k, at) in self.placed(&self.geometry).into_iter().enumerate() {
            if keep.contains(&k) {
                continue;
            }
            let Some(b) = at else {
                return NearColumns::default();
            };
            for i in layout.body_indices(b) {
                match self.f_pos.get(i) {
                    Some(&p) if p < nf => leaving[p] = true,
                    _ => return NearColumns::default(),
                }
            }
        }
        let k_pos: Vec<usize> = (0..nf).filter(|&p| leaving[p]).collect();
        let Some(b_k) = k_pos
            .iter()
            .map(|&p| self.near_columns.get(p))
            .collect::<Option<Vec<_>>>()
        else {
            return NearColumns::default();
        };
        let carried: Vec<usize> = (0..nf)
            .filter(|&p| !leaving[p] && self.near_columns.get(p).is_some())
            .collect();
        let (nk, nc) = (k_pos.len(), carried.len());
        if nk == 0 || nc == 0 {
            return NearColumns::default();
        }
        // T = B_KK^-1 B_K,carried.
        let b_kk: Vec<f64> = k_pos
            .iter()
            .flat_map(|&r| b_k.iter().map(move |column| column[r]))
            .collect();
        let mut t = Vec::with_capacity(nk * nc);
        for &p in &carried {
            let column = self.near_columns.get(p).map_or(&[][..], Vec::as_slice);
            t.extend(k_pos.iter().map(|&r| column[r]));
        }
        DenseLu::factor_rows(b_kk, nk).solve_columns(&mut t, nc);
        // C = B_F,carried - B_FK T, then the rows of F'.
        let mut c = Vec::with_capacity(nf * nc);
        for &p in &carried {
            c.extend_from_slice(self.near_columns.get(p).map_or(&[][..], Vec::as_slice));
        }
        let b_fk: Vec<f64> = b_k
            .iter()
            .flat_map(|column| column.iter().copied())
            .collect();
        matmul(
            MatMut::from_column_major_slice_mut(&mut c, nf, nc),
            Accum::Add,
            MatRef::from_column_major_slice(&b_fk, nf, nk),
            MatRef::from_column_major_slice(&t, nk, nc),
            -1.0,
            parallelism(nf),
        );
        if c.iter().any(|v| !v.is_finite()) {
            return NearColumns::default();
        }
        let mut new_pos = vec![usize::MAX; nf];
        let mut next = 0;
        for p in (0..nf).filter(|&p| !leaving[p]) {
            new_pos[p] = next;
            next += 1;
        }
        let mut columns = NearColumns::default();
        for (j, &p) in carried.iter().enumerate() {
            let column: Vec<f64> = (0..nf)
                .filter(|&r| !leaving[r])
                .map(|r| c[j * nf + r])
                .collect();
            columns.insert(next, new_pos[p], column);
        }
        columns
    }

    /// The widest drag, this one or one it narrowed, whose static bodies are all in `bodies`:
    /// where a merged body separated again, the static set (and its solver, frame and kept
    /// columns) from before the merge.
    pub(crate) fn widest(mut self, bodies: &[Body]) -> SchurDrag {
        match self.wider.take() {
            Some(wider) => {
                let wider = wider.widest(bodies);
                if wider.covers(bodies) {
                    wider
                } else {
                    self.wider = Some(Box::new(wider));
                    self
                }
            }
            None => self,
        }
    }

    /// Layout indices of the moving and of the static unknowns, each static one's position
    /// among them (`usize::MAX` for a moving one), and the moving bodies as a mask.
    pub(crate) fn split(
        layout: &Layout,
        moving: &[usize],
    ) -> (Vec<usize>, Vec<usize>, Vec<usize>, Vec<bool>) {
        let size = layout.size();
        let mut mask = vec![false; layout.bodies()];
        for &b in moving {
            mask[b] = true;
        }
        let mut is_m = vec![false; size];
        for &b in moving {
            for i in layout.body_indices(b) {
                is_m[i] = true;
            }
        }
        let m_idx: Vec<usize> = (0..size).filter(|&i| is_m[i]).collect();
        let f_idx: Vec<usize> = (0..size).filter(|&i| !is_m[i]).collect();
        let mut f_pos = vec![usize::MAX; size];
        for (p, &i) in f_idx.iter().enumerate() {
            f_pos[i] = p;
        }
        (m_idx, f_idx, f_pos, mask)
    }

    /// Whether this drag can solve `bodies`: every static body still there, in its order, and
    /// something else besides (the moving bodies, in any number and shape).
    pub(crate) fn covers(&self, bodies: &[Body]) -> bool {
        bodies.len() > self.fixed.len() && self.placed(bodies).iter().all(Option::is_some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panel::hodlr::{Hodlr, tests::grove};
    use std::sync::Arc;

    /// Columns carried to a narrowed static set are the columns its own solver gives.
    #[test]
    fn narrowed_columns_are_the_narrowed_solvers_columns() {
        let bodies = grove(48, 40);
        let method = Method::LinearVortex;
        let layout = Layout::new(method, &bodies);
        let full = Arc::new(Hodlr::new(&layout, &bodies));
        let mut drag = SchurDrag::hierarchical(&layout, &bodies, &[20], Arc::clone(&full));
        // Kept: the columns of the dragged pillar's neighbours 19, 21 and 28, as a frame keeps.
        let nf = drag.f_idx.len();
        let kept: Vec<usize> = [19, 21, 28]
            .iter()
            .flat_map(|&b| layout.body_indices(b))
            .map(|i| drag.f_pos[i])
            .collect();
        for &p in &kept {
            let mut column = vec![0.0; nf];
            column[p] = 1.0;
            drag.solver.solve_columns(&mut column, 1);
            drag.near_columns.insert(nf, p, column);
        }
        // Pillar 21 (fixed body 20: pillar 20 moves) leaves the static set.
        let keep: Vec<usize> = (0..drag.fixed.len()).filter(|&k| k != 20).collect();
        let carried = drag.narrowed_columns(method, &keep);
        let (m_idx, f_idx, f_pos, _) = SchurDrag::split(&layout, &[20, 21]);
        let narrow = StaticSolver::hierarchical(full, m_idx, f_idx.clone());
        let nf_narrow = f_idx.len();
        let mut compared = 0;
        for b in [19, 28] {
            for i in layout.body_indices(b) {
                let p = f_pos[i];
                let got = carried.get(p).expect("carried column");
                let mut exact = vec![0.0; nf_narrow];
                exact[p] = 1.0;
                narrow.solve_columns(&mut exact, 1);
                let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let err = got
                    .iter()
                    .zip(&exact)
                    .fold(0.0f64, |m, (a, e)| m.max((a - e).abs()));
                assert!(
                    err <= 1e-9 * scale,
                    "column {p}: off by {err:e} of {scale:e}"
                );
                compared += 1;
            }
        }
        assert_eq!(carried.stored, compared);
        // Without the leaving pillar's columns nothing is carried.
        for i in layout.body_indices(21) {
            drag.near_columns.columns[drag.f_pos[i]] = None;
        }
        assert_eq!(drag.narrowed_columns(method, &keep).stored, 0);
    }
}

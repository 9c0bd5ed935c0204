//! The drag's static set: which bodies stand still, where they are in a geometry, and the
//! drag narrowed to fewer of them (a merge) or widened back (the merged body parted).

use super::{Refusal, SchurDrag};
use crate::panel::assembly::Layout;
use crate::panel::body::Body;
use crate::panel::static_block::StaticSolver;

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
    /// unknown of the base's bodies that no longer stay still) and the frame starts again.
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
        self.step = None;
        self.wider = None;
        let wider = keep_wider.then(|| Box::new(self));
        Some(Self::from_parts(
            layout,
            bodies,
            &statics,
            solver,
            base,
            fixed_in_base,
            wider,
        ))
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

//! Re-plans that re-use what did not change: the incremental panel planner.
//!
//! A rigid move of one body leaves every self-influence block unchanged and changes only the
//! rows and columns that couple it to the others. The planner therefore keeps the assembled
//! matrix, refills just those rows and columns, keeps one LU per body block (re-used while the
//! body's shape is the same in its own frame: a translated or rotated body keeps its block),
//! and solves the coupled system by GMRES preconditioned with those blocks (block Jacobi),
//! warm-started from the last solution. It falls back to a full factorisation when the
//! iteration does not reach [`RESIDUAL_BOUND`], for small systems (where the direct solve is
//! cheaper), and after enough right-hand-side solves on one geometry that a factorisation pays
//! for itself. The path is the same for every method: it works on body blocks, whatever the
//! element type.
//!
//! A drag announced with [`Planner::prepare_motion`] takes a faster path where it can: on the
//! far drag (`panel/far_drag.rs`) when the moving bodies only translate and every
//! other body lies beyond an expansion frame about them (nothing refilled; the kept matrix is
//! brought up to date, `panel/refill.rs`, only when another path needs it), else on the
//! Schur complement of the moving bodies (`panel/schur/`).
//!
//! The matrix-vector product is in `matvec.rs`, the rigid-move test that keeps a
//! body's block in [`motion`](super::motion).

use super::assembly::{self, Layout};
use super::body::Body;
use super::dense::DenseLu;
use super::direct::{self, Direct};
use super::far_drag::{FarDrag, Refusal as FarRefusal};
use super::flow::Flow;
use super::gmres::{self, GmresReport};
use super::hodlr::Hodlr;
use super::matvec::product;
use super::motion::rigid_match;
use super::refill;
use super::schur::SchurDrag;
use super::solver::{self, FlowConditions, Method};
use crate::error::{Error, Result};
use glam::DVec2;
use std::borrow::Cow;
use std::sync::Arc;

/// Relative residual `||b - A x|| / ||b||` an iterative solve must reach: a decade inside the
/// 1e-10 to which its solution must agree with a fresh factorisation.
pub const RESIDUAL_BOUND: f64 = 1e-11;
/// Below this many unknowns a full factorisation is cheap enough to always use.
pub const INCREMENTAL_MIN_SIZE: usize = 300;
/// Above this many unknowns the planner keeps no assembled matrix (memory): it factorises
/// hierarchically (`panel/hodlr.rs`) and drags on that factorisation.
pub const INCREMENTAL_MAX_SIZE: usize = 3000;
pub use super::direct::MIXED_MIN_SIZE;
/// Matrix-vector products one iterative solve may spend before falling back.
const MAX_PRODUCTS: usize = 80;
/// Krylov basis length between restarts.
const RESTART: usize = 40;
/// A factorisation costs about `size / FACTOR_PAYBACK` products: after that many iterative
/// products on one unchanged geometry the planner factorises.
const FACTOR_PAYBACK: usize = 25;
/// An `f64` factorisation costs about `size / MIXED_PAYBACK` refined solves on a mixed one.
const MIXED_PAYBACK: usize = 75;

/// How a plan's strengths were found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SolvePath {
    /// No plan yet.
    #[default]
    None,
    /// Right-hand side on a factorisation of the same geometry.
    Reused,
    /// A fresh full factorisation.
    Factorised,
    /// GMRES on the updated matrix with the body-block preconditioner.
    Incremental,
    /// The Schur complement of the moving bodies on the static block's factorisation
    /// (`panel/schur/`).
    Schur,
    /// A far drag's step: the moving bodies translated, their couplings through expansions,
    /// nothing refilled (`panel/far_drag.rs`).
    FarDrag,
    /// The compressed hierarchical factorisation (`panel/hodlr.rs`), above
    /// [`INCREMENTAL_MAX_SIZE`] unknowns.
    Hierarchical,
}

impl SolvePath {
    /// Short name for read-outs and benchmarks.
    pub fn name(self) -> &'static str {
        match self {
            SolvePath::None => "none",
            SolvePath::Reused => "reused",
            SolvePath::Factorised => "factorised",
            SolvePath::Incremental => "incremental",
            SolvePath::Schur => "schur",
            SolvePath::FarDrag => "far-drag",
            SolvePath::Hierarchical => "hierarchical",
        }
    }
}

/// What the last call of [`Planner::plan`] did.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PlanStats {
    /// How the strengths were found.
    pub path: SolvePath,
    /// Matrix-vector products of the iterative solve, or the Schur drag's refinement sweeps
    /// (0 on the direct paths and on a far drag's step, which makes no product).
    pub products: usize,
    /// Relative residual of the iterative solve (0 on the dense direct paths): on the
    /// hierarchical path the compressed solve's, estimated on sampled rows; on the Schur path
    /// the step's checked residual with, on a hierarchical factorisation, that estimate added
    /// in quadrature.
    pub relative_residual: f64,
    /// Matrix entries computed (the whole matrix on a fresh assembly).
    pub entries_filled: usize,
    /// Body blocks factorised anew (the others were re-used).
    pub blocks_factorised: usize,
    /// Why a faster path was not taken or gave up (`None`: it was taken, or none applied).
    pub fallback: Option<&'static str>,
}

/// One body's self-influence block and its factorisation, with the shape it was built for.
struct Block {
    indices: Vec<usize>,
    contour: Vec<DVec2>,
    interior: DVec2,
    lu: DenseLu,
}

/// Everything kept between plans of one geometry.
struct State {
    method: Method,
    bodies: Vec<Body>,
    layout: Layout,
    /// Row-major matrix of the current geometry (empty above [`INCREMENTAL_MAX_SIZE`]).
    matrix: Vec<f64>,
    vortex: Vec<f64>,
    /// Factorisation of the current geometry, when there is one.
    direct: Option<Direct>,
    /// Right-hand sides solved by refinement on a mixed-precision factorisation of this
    /// geometry (after enough an `f64` factorisation pays for itself).
    mixed_solves: usize,
    /// Per-body block factorisations (empty until an iterative solve needs them).
    blocks: Vec<Block>,
    /// The last solution (the warm start of the next solve).
    solution: Vec<f64>,
    /// Iterative products spent on this geometry.
    products_on_geometry: usize,
    /// The drag in progress, when the geometry was last solved by it (or prepared for one).
    schur: Option<SchurDrag>,
    /// The bodies the last re-plan moved (a second re-plan moving the same ones starts a drag).
    last_moved: Vec<usize>,
    /// Above [`INCREMENTAL_MAX_SIZE`]: the hierarchical factorisation of this geometry (shared
    /// with a drag announced on it).
    hier: Option<Arc<Hodlr>>,
    /// The far drag in progress (`panel/far_drag.rs`), when one was announced and applies.
    far: Option<FarDrag>,
    /// The geometry `matrix` was filled for, when a far drag has moved on from it (its steps
    /// refill nothing): [`State::sync_matrix`] brings the matrix up to date. Only while `far`
    /// solves the current geometry.
    matrix_bodies: Option<Vec<Body>>,
}

/// Plans flows for a changing geometry, re-using factorisations where they still hold.
#[derive(Default)]
pub struct Planner {
    state: Option<State>,
    /// Full factorisations performed.
    pub factorizations: usize,
    /// Solves performed (one per call of [`Planner::plan`]).
    pub solves: usize,
    /// Geometry changes solved incrementally.
    pub incremental: usize,
    /// Geometry changes solved on the Schur path of a drag.
    pub schur: usize,
    /// Static blocks factorised for drags.
    pub static_factorizations: usize,
    /// What the last plan did.
    pub last: PlanStats,
    /// Bodies announced to move next ([`Planner::prepare_motion`]).
    motion_hint: Vec<usize>,
}

impl std::fmt::Debug for Planner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Planner")
            .field("factorizations", &self.factorizations)
            .field("solves", &self.solves)
            .field("incremental", &self.incremental)
            .field("schur", &self.schur)
            .field("last", &self.last)
            .finish()
    }
}

impl State {
    /// A geometry with no factorisation, blocks or solution yet.
    fn new(layout: Layout, bodies: &[Body], matrix: Vec<f64>, vortex: Vec<f64>) -> Self {
        State {
            method: layout.method(),
            bodies: bodies.to_vec(),
            layout,
            matrix,
            vortex,
            direct: None,
            mixed_solves: 0,
            blocks: Vec::new(),
            solution: Vec::new(),
            products_on_geometry: 0,
            schur: None,
            last_moved: Vec::new(),
            hier: None,
            far: None,
            matrix_bodies: None,
        }
    }

    /// The far drag's solve of `rhs` on the current geometry, when it has one.
    fn far_solve(&self, rhs: &[f64]) -> Option<Vec<f64>> {
        let drag = self.far.as_ref().filter(|d| d.current(&self.bodies))?;
        drag.solve(&self.layout, rhs).ok().map(|(x, _)| x)
    }

    /// Refill the couplings a far drag left stale, so the matrix is the current geometry's.
    fn sync_matrix(&mut self) {
        if let Some(filled_for) = self.matrix_bodies.take() {
            refill::refill(
                &self.layout,
                &mut self.matrix,
                &mut self.vortex,
                &filled_for,
                &self.bodies,
            );
        }
    }

    /// The Schur drag's solve of `rhs` on the current geometry, when it has one.
    fn schur_solve(&self, rhs: &[f64]) -> Option<Vec<f64>> {
        let drag = self.schur.as_ref().filter(|d| d.current(&self.bodies))?;
        drag.solve(rhs).ok().map(|(x, _)| x)
    }

    /// Block-Jacobi preconditioner: each body's unknowns through its own block's LU.
    fn precondition(&self, v: &mut [f64]) {
        let mut local = Vec::new();
        for block in &self.blocks {
            local.clear();
            local.extend(block.indices.iter().map(|&i| v[i]));
            block.lu.solve(&mut local);
            for (&i, &x) in block.indices.iter().zip(&local) {
                v[i] = x;
            }
        }
    }

    /// GMRES from `start` for the right-hand side `rhs`.
    fn iterate(&self, rhs: &[f64], start: &[f64]) -> (Vec<f64>, GmresReport) {
        self.iterate_on(&self.matrix, rhs, start)
    }

    /// GMRES on `matrix` (the current geometry's) from `start` for `rhs`.
    fn iterate_on(&self, matrix: &[f64], rhs: &[f64], start: &[f64]) -> (Vec<f64>, GmresReport) {
        let mut x = start.to_vec();
        let report = gmres::gmres(
            |v, out| product(matrix, v, out),
            |v| self.precondition(v),
            rhs,
            &mut x,
            RESIDUAL_BOUND,
            MAX_PRODUCTS,
            RESTART,
        );
        (x, report)
    }

    /// Factorise the current matrix (kept) and solve `rhs` with it; returns why the
    /// mixed-precision factorisation was not used, if it was not.
    fn factorise(&mut self, rhs: &mut [f64]) -> Result<Option<&'static str>> {
        let factored = direct::factor(Cow::Borrowed(&self.matrix), self.layout.size(), true)?;
        let (x, refined) = factored.direct.solve(&self.matrix, rhs)?;
        rhs.copy_from_slice(&x);
        self.direct = Some(factored.direct);
        self.mixed_solves = 0;
        Ok(factored.fallback.or(refined))
    }

    /// (Re)build the body blocks, keeping those whose body only moved rigidly.
    fn refresh_blocks(&mut self, mut old: Vec<Block>) -> usize {
        let size = self.layout.size();
        let mut factorised = 0;
        let mut blocks = Vec::with_capacity(self.bodies.len());
        for (b, body) in self.bodies.iter().enumerate() {
            let indices = self.layout.body_indices(b);
            let reuse = old.iter().position(|blk| {
                blk.indices.len() == indices.len()
                    && rigid_match(&blk.contour, blk.interior, &body.contour, body.interior)
            });
            let lu = match reuse {
                Some(k) => old.swap_remove(k).lu,
                None => {
                    factorised += 1;
                    DenseLu::factor_block(&self.matrix, size, &indices)
                }
            };
            blocks.push(Block {
                indices,
                contour: body.contour.clone(),
                interior: body.interior,
                lu,
            });
        }
        self.blocks = blocks;
        factorised
    }
}

impl Planner {
    /// An empty planner.
    pub fn new() -> Self {
        Self::default()
    }

    /// Announce that the bodies `moving` (indices into the current plan's bodies) are about
    /// to move, as when a drag starts: the static bodies' block is factorised now, so that
    /// each step of the move costs only the moving bodies' couplings and their small Schur
    /// complement (`panel/schur/`; above [`INCREMENTAL_MAX_SIZE`] unknowns on the
    /// hierarchical factorisation). Where every other body lies beyond an expansion frame about
    /// the moving ones (and the method keeps no vortex columns), the moving bodies' own block
    /// is factorised too, and each translation refills nothing (`panel/far_drag.rs`), whatever
    /// their share of the unknowns. Returns whether a drag was prepared; it is not for systems
    /// below [`INCREMENTAL_MIN_SIZE`] unknowns, nor, off the far drag, when the moving bodies
    /// hold more than a third of the unknowns (the next re-plan that moves just them starts
    /// one where it can).
    pub fn prepare_motion(&mut self, moving: &[usize]) -> bool {
        let mut moving = moving.to_vec();
        moving.sort_unstable();
        moving.dedup();
        self.motion_hint.clone_from(&moving);
        let Some(state) = self.state.as_mut() else {
            return false;
        };
        if moving.iter().any(|&b| b >= state.bodies.len()) {
            return false;
        }
        if state.layout.size() > INCREMENTAL_MAX_SIZE {
            return Self::prepare_large(state, &moving, &mut self.static_factorizations, true);
        }
        if state.matrix.is_empty() {
            return false;
        }
        if state
            .far
            .as_ref()
            .is_some_and(|d| d.moving() == moving.as_slice() && d.covers(&state.bodies))
        {
            return true;
        }
        // Bodies far from the others that will translate: a drag that refills nothing.
        state.sync_matrix();
        state.far = None;
        if let Ok(far) = FarDrag::new(&state.layout, &state.bodies, &moving, &state.matrix) {
            state.far = Some(far);
            state.schur = None;
            self.static_factorizations += 1;
            return true;
        }
        if state
            .schur
            .as_ref()
            .is_some_and(|d| d.moving() == moving.as_slice() && d.covers(&state.bodies))
        {
            return true;
        }
        let unknowns: usize = moving
            .iter()
            .map(|&b| state.layout.body_indices(b).len())
            .sum();
        if moving.is_empty() || unknowns * 3 > state.layout.size() {
            return false;
        }
        state.schur = Some(SchurDrag::dense(
            &state.layout,
            &state.bodies,
            &moving,
            &state.matrix,
        ));
        self.static_factorizations += 1;
        true
    }

    /// [`Planner::prepare_motion`] above [`INCREMENTAL_MAX_SIZE`]: a drag on the hierarchical
    /// factorisation of the current geometry (shared: it goes on solving this geometry, and the
    /// drag's first frame waits for its first step, which knows the stride), or the drag in
    /// progress narrowed to more moving bodies on its own base (no new factorisation either
    /// way), then stepped once on the current geometry so that it solves it.
    fn prepare_large(state: &mut State, moving: &[usize], count: &mut usize, step: bool) -> bool {
        if state
            .schur
            .as_ref()
            .is_some_and(|d| moving.iter().all(|b| d.moving().contains(b)))
        {
            return true;
        }
        let size = state.layout.size();
        let unknowns: usize = moving
            .iter()
            .map(|&b| state.layout.body_indices(b).len())
            .sum();
        // `hier` factorises the current geometry and stays; a drag's base is its start's,
        // which only a drag can use.
        let mut drag = match (state.hier.as_ref(), state.schur.take()) {
            (Some(h), _) if unknowns * 3 <= size => {
                let drag = SchurDrag::hierarchical(&state.layout, &state.bodies, moving, h.clone());
                *count += 1;
                state.schur = Some(drag);
                return true;
            }
            (Some(_), _) => return false,
            (None, Some(d)) => {
                // Too many moving unknowns for a drag: the one in progress stays, so the
                // current geometry keeps a solver.
                let extra: usize = moving
                    .iter()
                    .filter(|b| !d.moving().contains(b))
                    .map(|&b| state.layout.body_indices(b).len())
                    .sum();
                if (d.moving_unknowns() + extra) * 3 > size {
                    state.schur = Some(d);
                    return false;
                }
                match d.narrowed(&state.layout, &state.bodies, moving, false) {
                    Some(d) => d,
                    None => return false,
                }
            }
            (None, None) => return false,
        };
        *count += 1;
        if !step {
            state.schur = Some(drag);
            return true;
        }
        let stepped = drag
            .step_computed(&state.layout, &state.bodies, &mut state.vortex)
            .is_ok();
        if stepped {
            state.schur = Some(drag);
        }
        stepped
    }

    /// A re-plan above [`INCREMENTAL_MAX_SIZE`]: on the Schur path when only bodies of a drag
    /// moved (or a drag starts), else a new hierarchical factorisation (dense in place if its
    /// compression misses the tolerance).
    fn plan_large(
        &mut self,
        layout: Layout,
        bodies: &[Body],
        conditions: &FlowConditions,
    ) -> Result<Flow> {
        let mut old = self.state.take();
        let moved: Vec<usize> = match &old {
            Some(o) if o.method == layout.method() && o.layout.counts() == layout.counts() => (0
                ..bodies.len())
                .filter(|&b| o.bodies[b] != bodies[b])
                .collect(),
            _ => Vec::new(),
        };
        let mut fallback = None;
        if let Some(o) = old.as_mut().filter(|o| o.method == layout.method()) {
            // A drag whose static bodies are no longer all there (the dragged body merged with
            // one, or another changed): the rest stay static on the same base. Where they are
            // all back (the merged body separated), the drag from before.
            if let Some(d) = o.schur.take() {
                o.schur = Some(d.widest(bodies));
            }
            if o.schur.as_ref().is_some_and(|d| !d.covers(bodies))
                && let Some(d) = o.schur.take()
            {
                match d.narrowed(&layout, bodies, &[], true) {
                    Some(d) if d.moving_unknowns() * 3 <= layout.size() => {
                        o.schur = Some(d);
                        self.static_factorizations += 1;
                    }
                    _ => fallback = Some("static bodies gone from the drag"),
                }
            }
            let covered = o.schur.as_ref().is_some_and(|d| d.covers(bodies));
            if !covered && !moved.is_empty() && self.starts_drag(&moved, &o.last_moved, &layout) {
                // A new drag on the current factorisation, or on the base of the last drag
                // with its moving set grown by these bodies.
                Self::prepare_large(o, &moved, &mut self.static_factorizations, false);
            }
            let usable = o.schur.as_ref().is_some_and(|d| d.covers(bodies));
            if let (true, Some(mut drag)) = (usable, o.schur.take()) {
                // The vortex columns (source-vortex) follow the layout: new ones where the
                // bodies changed in number or panels.
                let mut vortex = if o.layout.counts() == layout.counts() {
                    std::mem::take(&mut o.vortex)
                } else if layout.method() == Method::SourceVortex {
                    assembly::vortex_columns(&layout)
                } else {
                    Vec::new()
                };
                let solved = drag
                    .step_computed(&layout, bodies, &mut vortex)
                    .and_then(|()| {
                        solver::right_hand_side(&layout, bodies, &vortex, conditions)
                            .map_err(|_| super::schur::Refusal::NonFinite)
                            .and_then(|rhs| drag.solve(&rhs))
                    });
                match solved {
                    Ok((x, report)) => {
                        let entries = drag.moving_unknowns() * layout.size() * 2;
                        // The step's check covers the expansions and the moving rows; the
                        // static solves through the compressed factorisation add its own.
                        let residual = report.relative_residual.hypot(drag.static_residual());
                        let mut state = State::new(layout, bodies, Vec::new(), vortex);
                        state.schur = Some(drag);
                        let stats = PlanStats {
                            path: SolvePath::Schur,
                            products: report.sweeps,
                            relative_residual: residual,
                            entries_filled: entries,
                            blocks_factorised: 0,
                            fallback: None,
                        };
                        return self.finish_drag_step(state, moved, x, stats, conditions);
                    }
                    Err(refusal) => fallback = Some(refusal.name()),
                }
            }
        }
        let last_moved = moved;
        drop(old);
        let mut hodlr = Hodlr::new(&layout, bodies);
        if hodlr.stats.unconverged > 0 {
            drop(hodlr);
            let flow = self.plan_direct(layout, bodies, conditions)?;
            self.last.fallback = Some("compressed blocks missed the tolerance");
            return Ok(flow);
        }
        let vortex = if layout.method() == Method::SourceVortex {
            assembly::vortex_columns(&layout)
        } else {
            Vec::new()
        };
        let mut state = State::new(layout, bodies, Vec::new(), vortex);
        let rhs = solver::right_hand_side(&state.layout, &state.bodies, &state.vortex, conditions)?;
        let mut x = rhs.clone();
        hodlr.solve(&mut x);
        let residual = hodlr.measure_residual(&state.layout, &x, &rhs);
        self.factorizations += 1;
        self.last = PlanStats {
            path: SolvePath::Hierarchical,
            relative_residual: residual,
            entries_filled: hodlr.stats.entries,
            fallback,
            ..PlanStats::default()
        };
        state.hier = Some(Arc::new(hodlr));
        state.last_moved = last_moved;
        state.solution.clone_from(&x);
        let flow = solver::flow_from_strengths(state.method, &state.bodies, &x, conditions);
        self.state = Some(state);
        flow
    }

    /// Keep `state` with the drag step's solution `x` of the move of `moved`, and its flow.
    fn finish_drag_step(
        &mut self,
        mut state: State,
        moved: Vec<usize>,
        x: Vec<f64>,
        stats: PlanStats,
        conditions: &FlowConditions,
    ) -> Result<Flow> {
        state.last_moved = moved;
        self.schur += 1;
        self.last = stats;
        let flow = solver::flow_from_strengths(state.method, &state.bodies, &x, conditions);
        state.solution = x;
        self.state = Some(state);
        flow
    }

    /// The announced motion is over ([`Planner::prepare_motion`]); a drag's factorisation is
    /// kept while it still solves the current geometry.
    pub fn end_motion(&mut self) {
        self.motion_hint.clear();
    }

    /// Whether a re-plan that moved `moved` should start a drag: announced, or the same bodies
    /// as the last re-plan, and at most a third of the unknowns.
    fn starts_drag(&self, moved: &[usize], last_moved: &[usize], layout: &Layout) -> bool {
        let unknowns: usize = moved.iter().map(|&b| layout.body_indices(b).len()).sum();
        unknowns * 3 <= layout.size()
            && (moved.iter().all(|b| self.motion_hint.contains(b)) || moved == last_moved)
    }

    /// Expansion frames the Schur drag in progress has built, its first included (0 without
    /// one): a steady drag builds one every few steps, each a static solve per column.
    pub fn drag_frames(&self) -> usize {
        self.state
            .as_ref()
            .and_then(|s| s.schur.as_ref())
            .map_or(0, |d| d.frames)
    }

    /// The bodies of the current plan.
    pub fn bodies(&self) -> Option<&[Body]> {
        self.state.as_ref().map(|s| s.bodies.as_slice())
    }

    /// Solve for `bodies` under `conditions`, re-using whatever still holds: the factorisation
    /// when the geometry is unchanged, the matrix and body blocks of the unchanged bodies when
    /// it changed. Returns the flow and whether the geometry changed (a re-plan).
    pub fn plan(
        &mut self,
        method: Method,
        bodies: &[Body],
        conditions: &FlowConditions,
    ) -> Result<(Flow, bool)> {
        self.solves += 1;
        let unchanged = self
            .state
            .as_ref()
            .is_some_and(|s| s.method == method && s.bodies == bodies);
        if unchanged {
            let flow = self.solve_unchanged(conditions)?;
            return Ok((flow, false));
        }
        let layout = Layout::new(method, bodies);
        let size = layout.size();
        let incremental = (INCREMENTAL_MIN_SIZE..=INCREMENTAL_MAX_SIZE).contains(&size)
            && self.state.as_ref().is_some_and(|s| s.method == method);
        let flow = if size > INCREMENTAL_MAX_SIZE {
            self.plan_large(layout, bodies, conditions)?
        } else if incremental {
            self.plan_incremental(layout, bodies, conditions)?
        } else {
            self.plan_direct(layout, bodies, conditions)?
        };
        Ok((flow, true))
    }

    /// Solve another right-hand side on the current geometry without changing the planner
    /// (the followers' own flows): on the factorisation when there is one, else iteratively
    /// from the last solution. `bodies` must be the current plan's.
    pub fn solve_rhs(&self, bodies: &[Body], conditions: &FlowConditions) -> Result<Flow> {
        let state = self
            .state
            .as_ref()
            .filter(|s| s.bodies == bodies)
            .ok_or_else(|| {
                Error::InvalidArgument("no panel system for the current bodies".into())
            })?;
        let rhs = solver::right_hand_side(&state.layout, &state.bodies, &state.vortex, conditions)?;
        let x = if let Some(direct) = &state.direct {
            direct.solve(&state.matrix, &rhs)?.0
        } else if let Some(h) = &state.hier {
            let mut x = rhs;
            h.solve(&mut x);
            x
        } else if let Some(x) = state.schur_solve(&rhs) {
            x
        } else if let Some(x) = state.far_solve(&rhs) {
            x
        } else {
            // A far drag that refused this right-hand side left the kept matrix stale: iterate
            // on a refilled copy.
            let synced = state.matrix_bodies.as_ref().map(|filled_for| {
                let (mut matrix, mut vortex) = (state.matrix.clone(), state.vortex.clone());
                refill::refill(
                    &state.layout,
                    &mut matrix,
                    &mut vortex,
                    filled_for,
                    &state.bodies,
                );
                matrix
            });
            let matrix = synced.as_deref().unwrap_or(&state.matrix);
            let (x, report) = state.iterate_on(matrix, &rhs, &state.solution);
            if !report.converged {
                return Err(Error::NotConverged {
                    unknowns: rhs.len(),
                    residual: report.relative_residual,
                    products: report.iterations,
                });
            }
            x
        };
        solver::flow_from_strengths(state.method, &state.bodies, &x, conditions)
    }

    fn solve_unchanged(&mut self, conditions: &FlowConditions) -> Result<Flow> {
        let state = self
            .state
            .as_mut()
            .ok_or_else(|| Error::InvalidArgument("no panel system".into()))?;
        let mut rhs =
            solver::right_hand_side(&state.layout, &state.bodies, &state.vortex, conditions)?;
        let mut stats = PlanStats {
            path: SolvePath::Reused,
            ..PlanStats::default()
        };
        // Refinement costs a few products a solve: once enough solves on this geometry would
        // pay for it, factorise in f64.
        let mixed = state.direct.as_ref().is_some_and(Direct::is_mixed);
        if mixed && state.mixed_solves * MIXED_PAYBACK > state.layout.size() {
            let size = state.layout.size();
            let factored = direct::factor(Cow::Borrowed(&state.matrix), size, false)?;
            state.direct = Some(factored.direct);
            self.factorizations += 1;
            stats.path = SolvePath::Factorised;
        }
        if let Some(direct) = &state.direct {
            if direct.is_mixed() {
                state.mixed_solves += 1;
            }
            let (x, refined) = direct.solve(&state.matrix, &rhs)?;
            rhs = x;
            stats.fallback = refined;
        } else if let Some(h) = &state.hier {
            h.solve(&mut rhs);
            stats.path = SolvePath::Hierarchical;
        } else if let Some(x) = state.schur_solve(&rhs) {
            rhs = x;
            stats.path = SolvePath::Schur;
        } else if let Some(x) = state.far_solve(&rhs) {
            rhs = x;
            stats.path = SolvePath::FarDrag;
        } else if state.matrix.is_empty() {
            return Err(Error::InvalidArgument(
                "no factorisation of the current geometry".into(),
            ));
        } else {
            state.sync_matrix();
            let (x, report) = state.iterate(&rhs, &state.solution);
            state.products_on_geometry += report.iterations;
            let pays = state.products_on_geometry * FACTOR_PAYBACK > state.layout.size();
            if report.converged && !pays {
                rhs = x;
                stats.products = report.iterations;
                stats.relative_residual = report.relative_residual;
            } else {
                stats.fallback = state.factorise(&mut rhs)?;
                self.factorizations += 1;
                stats.path = SolvePath::Factorised;
            }
        }
        state.solution.clone_from(&rhs);
        self.last = stats;
        solver::flow_from_strengths(state.method, &state.bodies, &rhs, conditions)
    }

    fn plan_direct(
        &mut self,
        layout: Layout,
        bodies: &[Body],
        conditions: &FlowConditions,
    ) -> Result<Flow> {
        self.state = None;
        let size = layout.size();
        let (matrix, vortex) = assembly::assemble_rows(&layout);
        // The matrix is kept (for later incremental re-plans and the mixed-precision
        // refinement) only in the range they run in.
        let keep = (INCREMENTAL_MIN_SIZE..=INCREMENTAL_MAX_SIZE).contains(&size);
        let (kept, factored) = if keep {
            let factored = direct::factor(Cow::Borrowed(&matrix), size, true)?;
            (matrix, factored)
        } else {
            (Vec::new(), direct::factor(Cow::Owned(matrix), size, false)?)
        };
        self.factorizations += 1;
        let mut state = State::new(layout, bodies, kept, vortex);
        let rhs = solver::right_hand_side(&state.layout, &state.bodies, &state.vortex, conditions)?;
        let (x, refined) = factored.direct.solve(&state.matrix, &rhs)?;
        state.direct = Some(factored.direct);
        state.solution.clone_from(&x);
        self.last = PlanStats {
            path: SolvePath::Factorised,
            entries_filled: size * size,
            fallback: factored.fallback.or(refined),
            ..PlanStats::default()
        };
        let flow = solver::flow_from_strengths(state.method, &state.bodies, &x, conditions);
        self.state = Some(state);
        flow
    }

    fn plan_incremental(
        &mut self,
        layout: Layout,
        bodies: &[Body],
        conditions: &FlowConditions,
    ) -> Result<Flow> {
        let Some(mut old) = self.state.take() else {
            return self.plan_direct(layout, bodies, conditions);
        };
        let size = layout.size();
        let same_layout = old.layout.counts() == layout.counts() && !old.matrix.is_empty();
        // The bodies this re-plan moved (none when the layout changed: all is new).
        let moved: Vec<usize> = if same_layout {
            (0..bodies.len())
                .filter(|&b| old.bodies[b] != bodies[b])
                .collect()
        } else {
            Vec::new()
        };
        let mut far_fallback = None;
        if let Some(mut far) = old.far.take().filter(|_| same_layout) {
            if !moved.is_empty() && moved.iter().all(|b| far.moving().contains(b)) {
                let solved = far.step(&layout, bodies).and_then(|()| {
                    solver::right_hand_side(&layout, bodies, &old.vortex, conditions)
                        .map_err(|_| FarRefusal::NonFinite)
                        .and_then(|rhs| far.solve(&layout, &rhs))
                });
                match solved {
                    Ok((x, report)) => {
                        // Nothing was refilled: the matrix keeps the geometry it was filled for.
                        let filled_for = match old.matrix_bodies.take() {
                            Some(b) => b,
                            None => std::mem::take(&mut old.bodies),
                        };
                        let (matrix, vortex) = (
                            std::mem::take(&mut old.matrix),
                            std::mem::take(&mut old.vortex),
                        );
                        let mut state = State::new(layout, bodies, matrix, vortex);
                        state.matrix_bodies = Some(filled_for);
                        state.blocks = std::mem::take(&mut old.blocks);
                        state.far = Some(far);
                        let stats = PlanStats {
                            path: SolvePath::FarDrag,
                            products: 0,
                            relative_residual: report.relative_residual,
                            entries_filled: report.checked_rows * size,
                            blocks_factorised: 0,
                            fallback: None,
                        };
                        return self.finish_drag_step(state, moved, x, stats, conditions);
                    }
                    Err(refusal) => far_fallback = Some(refusal.name()),
                }
            }
            // The drag is over or refused: the refill below brings the matrix up to date.
        }
        let mut entries_filled = size * size;
        let (matrix, vortex, start) = if same_layout {
            let (mut matrix, mut vortex) = (
                std::mem::take(&mut old.matrix),
                std::mem::take(&mut old.vortex),
            );
            // The matrix may still hold the geometry a far drag started from.
            let filled_for = old.matrix_bodies.take();
            let from = filled_for.as_deref().unwrap_or(&old.bodies);
            entries_filled = refill::refill(&layout, &mut matrix, &mut vortex, from, bodies);
            (matrix, vortex, std::mem::take(&mut old.solution))
        } else {
            let (matrix, vortex) = assembly::assemble_rows(&layout);
            // Warm start: bodies that kept their name and panel count keep their strengths.
            let mut start = vec![0.0; size];
            for (b, body) in bodies.iter().enumerate() {
                let found = old
                    .bodies
                    .iter()
                    .position(|o| o.name == body.name && o.contour.len() == body.contour.len());
                if let Some(ob) = found {
                    let (from, to) = (old.layout.body_indices(ob), layout.body_indices(b));
                    for (&f, &t) in from.iter().zip(&to) {
                        start[t] = old.solution.get(f).copied().unwrap_or(0.0);
                    }
                }
            }
            (matrix, vortex, start)
        };
        let mut state = State::new(layout, bodies, matrix, vortex);
        let old_blocks = std::mem::take(&mut old.blocks);
        let drag = old.schur.take();
        let last_moved = std::mem::take(&mut old.last_moved);
        drop(old);
        let mut rhs =
            solver::right_hand_side(&state.layout, &state.bodies, &state.vortex, conditions)?;
        let mut fallback = far_fallback;
        if !moved.is_empty() {
            // The drag in progress if it covers this move, else a new one for bodies announced
            // to move or moved twice in a row.
            let mut drag =
                drag.filter(|d| d.covers(bodies) && moved.iter().all(|b| d.moving().contains(b)));
            if drag.is_none() && self.starts_drag(&moved, &last_moved, &state.layout) {
                drag = Some(SchurDrag::dense(
                    &state.layout,
                    bodies,
                    &moved,
                    &state.matrix,
                ));
                self.static_factorizations += 1;
            }
            if let Some(mut d) = drag {
                let solved = d
                    .step(&state.layout, bodies, &state.matrix)
                    .and_then(|()| d.solve(&rhs));
                match solved {
                    Ok((x, report)) => {
                        // The body blocks stay for a later GMRES (refreshed there).
                        state.blocks = old_blocks;
                        state.schur = Some(d);
                        let stats = PlanStats {
                            path: SolvePath::Schur,
                            products: report.sweeps,
                            relative_residual: report.relative_residual,
                            entries_filled,
                            blocks_factorised: 0,
                            fallback: None,
                        };
                        return self.finish_drag_step(state, moved, x, stats, conditions);
                    }
                    Err(refusal) => fallback = Some(refusal.name()),
                }
            }
        }
        state.last_moved = moved;
        let blocks_factorised = state.refresh_blocks(old_blocks);
        let (x, report) = state.iterate(&rhs, &start);
        let mut stats = PlanStats {
            path: SolvePath::Incremental,
            products: report.iterations,
            relative_residual: report.relative_residual,
            entries_filled,
            blocks_factorised,
            fallback,
        };
        if report.converged {
            rhs = x;
            state.products_on_geometry = report.iterations;
            self.incremental += 1;
        } else {
            // The iteration missed the bound (strong coupling or a near-singular system):
            // factorise; an ill-conditioned system is refused here with its condition number.
            stats.fallback = state.factorise(&mut rhs)?.or(stats.fallback);
            self.factorizations += 1;
            stats.path = SolvePath::Factorised;
        }
        state.solution.clone_from(&rhs);
        self.last = stats;
        let flow = solver::flow_from_strengths(state.method, &state.bodies, &rhs, conditions);
        self.state = Some(state);
        flow
    }
}

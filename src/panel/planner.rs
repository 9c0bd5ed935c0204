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
//! The matrix-vector product is in `matvec.rs`, the rigid-move test that keeps a
//! body's block in [`motion`](super::motion).

use super::assembly::{self, Layout};
use super::body::Body;
use super::dense::DenseLu;
use super::flow::Flow;
use super::gmres::{self, GmresReport};
use super::matvec::product;
use super::motion::rigid_match;
use super::solver::{self, FlowConditions, Method};
use crate::error::{Error, Result};
use glam::DVec2;

/// Relative residual `||b - A x|| / ||b||` an iterative solve must reach: a decade inside the
/// 1e-10 to which its solution must agree with a fresh factorisation.
pub const RESIDUAL_BOUND: f64 = 1e-11;
/// Below this many unknowns a full factorisation is cheap enough to always use.
pub const INCREMENTAL_MIN_SIZE: usize = 300;
/// Above this many unknowns the planner keeps no assembled matrix (memory) and factorises.
pub const INCREMENTAL_MAX_SIZE: usize = 3000;
/// Matrix-vector products one iterative solve may spend before falling back.
const MAX_PRODUCTS: usize = 80;
/// Krylov basis length between restarts.
const RESTART: usize = 40;
/// A factorisation costs about `size / FACTOR_PAYBACK` products: after that many iterative
/// products on one unchanged geometry the planner factorises.
const FACTOR_PAYBACK: usize = 25;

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
}

impl SolvePath {
    /// Short name for read-outs and benchmarks.
    pub fn name(self) -> &'static str {
        match self {
            SolvePath::None => "none",
            SolvePath::Reused => "reused",
            SolvePath::Factorised => "factorised",
            SolvePath::Incremental => "incremental",
        }
    }
}

/// What the last call of [`Planner::plan`] did.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PlanStats {
    /// How the strengths were found.
    pub path: SolvePath,
    /// Matrix-vector products of the iterative solve (0 on the direct paths).
    pub products: usize,
    /// Relative residual of the iterative solve (0 on the direct paths).
    pub relative_residual: f64,
    /// Matrix entries computed (the whole matrix on a fresh assembly).
    pub entries_filled: usize,
    /// Body blocks factorised anew (the others were re-used).
    pub blocks_factorised: usize,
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
    direct: Option<DenseLu>,
    /// Per-body block factorisations (empty until an iterative solve needs them).
    blocks: Vec<Block>,
    /// The last solution (the warm start of the next solve).
    solution: Vec<f64>,
    /// Iterative products spent on this geometry.
    products_on_geometry: usize,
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
    /// What the last plan did.
    pub last: PlanStats,
}

impl std::fmt::Debug for Planner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Planner")
            .field("factorizations", &self.factorizations)
            .field("solves", &self.solves)
            .field("incremental", &self.incremental)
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
            blocks: Vec::new(),
            solution: Vec::new(),
            products_on_geometry: 0,
        }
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
        let mut x = start.to_vec();
        let report = gmres::gmres(
            |v, out| product(&self.matrix, v, out),
            |v| self.precondition(v),
            rhs,
            &mut x,
            RESIDUAL_BOUND,
            MAX_PRODUCTS,
            RESTART,
        );
        (x, report)
    }

    /// Factorise the current matrix (kept) and solve `rhs` with it.
    fn factorise(&mut self, rhs: &mut [f64]) -> Result<()> {
        let (lu, _) = solver::factor_checked(self.matrix.clone(), self.layout.size())?;
        lu.solve(rhs);
        self.direct = Some(lu);
        Ok(())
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
                    let k = indices.len();
                    let mut local = Vec::with_capacity(k * k);
                    for &r in &indices {
                        local.extend(indices.iter().map(|&c| self.matrix[r * size + c]));
                    }
                    DenseLu::factor_rows(local, k)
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
        let flow = if incremental {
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
        let x = match &state.direct {
            Some(lu) => {
                let mut x = rhs;
                lu.solve(&mut x);
                x
            }
            None => {
                let (x, report) = state.iterate(&rhs, &state.solution);
                if !report.converged {
                    return Err(Error::NotConverged {
                        unknowns: rhs.len(),
                        residual: report.relative_residual,
                        products: report.iterations,
                    });
                }
                x
            }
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
        if let Some(lu) = &state.direct {
            lu.solve(&mut rhs);
        } else {
            let (x, report) = state.iterate(&rhs, &state.solution);
            state.products_on_geometry += report.iterations;
            let pays = state.products_on_geometry * FACTOR_PAYBACK > state.layout.size();
            if report.converged && !pays {
                rhs = x;
                stats.products = report.iterations;
                stats.relative_residual = report.relative_residual;
            } else {
                state.factorise(&mut rhs)?;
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
        // The matrix is kept (for later incremental re-plans) only in the range they run in.
        let keep = (INCREMENTAL_MIN_SIZE..=INCREMENTAL_MAX_SIZE).contains(&size);
        let (kept, lu) = if keep {
            let (lu, _) = solver::factor_checked(matrix.clone(), size)?;
            (matrix, lu)
        } else {
            let (lu, _) = solver::factor_checked(matrix, size)?;
            (Vec::new(), lu)
        };
        self.factorizations += 1;
        let mut state = State::new(layout, bodies, kept, vortex);
        let mut x =
            solver::right_hand_side(&state.layout, &state.bodies, &state.vortex, conditions)?;
        lu.solve(&mut x);
        state.direct = Some(lu);
        state.solution.clone_from(&x);
        self.last = PlanStats {
            path: SolvePath::Factorised,
            entries_filled: size * size,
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
        let mut entries_filled = size * size;
        let (matrix, vortex, start) = if same_layout {
            let changed: Vec<bool> = old.bodies.iter().zip(bodies).map(|(a, b)| a != b).collect();
            let own_rows: Vec<bool> = (0..size).map(|i| changed[layout.row_body(i)]).collect();
            let other_rows: Vec<bool> = own_rows.iter().map(|r| !r).collect();
            let (mut matrix, mut vortex) = (
                std::mem::take(&mut old.matrix),
                std::mem::take(&mut old.vortex),
            );
            assembly::fill_rows(&layout, &mut matrix, &mut vortex, Some(&own_rows), None);
            assembly::fill_rows(
                &layout,
                &mut matrix,
                &mut vortex,
                Some(&other_rows),
                Some(&changed),
            );
            let changed_columns: usize = (0..layout.bodies())
                .filter(|&b| changed[b])
                .map(|b| layout.body_indices(b).len())
                .sum();
            let own = own_rows.iter().filter(|&&r| r).count();
            entries_filled = own * size + (size - own) * changed_columns;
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
        let blocks_factorised = state.refresh_blocks(std::mem::take(&mut old.blocks));
        drop(old);
        let mut rhs =
            solver::right_hand_side(&state.layout, &state.bodies, &state.vortex, conditions)?;
        let (x, report) = state.iterate(&rhs, &start);
        let mut stats = PlanStats {
            path: SolvePath::Incremental,
            products: report.iterations,
            relative_residual: report.relative_residual,
            entries_filled,
            blocks_factorised,
        };
        if report.converged {
            rhs = x;
            state.products_on_geometry = report.iterations;
            self.incremental += 1;
        } else {
            // The iteration missed the bound (strong coupling or a near-singular system):
            // factorise; an ill-conditioned system is refused here with its condition number.
            state.factorise(&mut rhs)?;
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

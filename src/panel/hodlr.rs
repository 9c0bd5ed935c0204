//! The hierarchical solver for large systems: the matrix as a HODLR matrix (hierarchically
//! off-diagonal low-rank), built, factorised and solved in about `N log N` time and memory.
//!
//! On the [`cluster`](super::cluster) tree, each node's two diagonal blocks are its children and
//! its two off-diagonal blocks are low-rank ([`lowrank`](super::lowrank): ACA on the kernel,
//! recompressed): `A = [A_11, U_1 V_2^T; U_2 V_1^T, A_22]`; leaves are dense. The factorisation
//! works bottom-up: with `D = diag(A_11, A_22)` and `Ũ_i = A_ii^-1 U_i` (solves on the children,
//! already factorised), `D^-1 A = I + diag(Ũ_1, Ũ_2) [0, V_2^T; V_1^T, 0]`, whose inverse is a
//! Woodbury correction through the small matrix `K = I + [0, V_2^T Ũ_2; V_1^T Ũ_1, 0]`. A solve
//! is a pass down the tree (children first, then the correction at each node).
//!
//! Accuracy: each off-diagonal block is kept to [`TOLERANCE`] relative to its own norm, or to
//! its entries' own rounding where that lies higher (linear-vortex far fields at thousands of
//! panels: [`lowrank::NOISE_FLOOR_MAX`]), which puts the solution within about `1e-10` of the
//! dense solve's on the systems the tests and the bench check (the compressed path's agreement
//! test, and the residual test on a ring of 4000 linear-vortex panels). Nothing of size `N^2`
//! is ever formed.

use super::assembly::{Layout, Scratch};
use super::body::Body;
use super::cluster::{Cluster, ClusterTree};
use super::dense::DenseLu;
use super::lowrank::{self, LowRank};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, Par};

/// Relative tolerance of each compressed block.
pub const TOLERANCE: f64 = 1e-12;

/// Right-hand sides from which a solve halves them over two threads (natively).
#[cfg(not(target_arch = "wasm32"))]
const PARALLEL_COLUMNS: usize = 16;

/// A node of the factorised tree.
#[allow(
    clippy::large_enum_variant,
    reason = "a tree of a few hundred nodes, each already boxed by its parent"
)]
enum Node {
    Leaf {
        lu: DenseLu,
    },
    Split {
        left: Box<Node>,
        right: Box<Node>,
        /// Unknowns in the left child.
        split: usize,
        /// `A_12 ~ a12.u a12.v^T` (left rows, right columns) and `A_21 ~ a21.u a21.v^T`.
        a12: LowRank,
        a21: LowRank,
        /// `Ũ_1 = A_11^-1 a12.u`, `Ũ_2 = A_22^-1 a21.u`.
        ut1: Mat<f64>,
        ut2: Mat<f64>,
        /// LU of `K`.
        k: DenseLu,
    },
}

/// What the build cost and kept.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HodlrStats {
    /// Largest off-diagonal rank.
    pub max_rank: usize,
    /// Numbers stored (dense leaves, factors and their solved copies).
    pub stored: usize,
    /// Tree depth.
    pub depth: usize,
    /// Kernel entries evaluated (dense leaves and the compressed blocks' samples).
    pub entries: usize,
    /// Off-diagonal blocks whose approximation missed the tolerance (then the solve is not to
    /// be trusted; the planner factorises densely instead).
    pub unconverged: usize,
    /// The compressed solve's relative residual `||b - A x|| / ||b||`, estimated on
    /// [`RESIDUAL_SAMPLES`] rows of its first solve ([`Hodlr::measure_residual`]; 0 before).
    pub sampled_residual: f64,
}

/// Rows on which [`Hodlr::measure_residual`] computes a solve's residual outright (their
/// kernel rows: `64 N` entries, about 1 % of the matrix at 6000 unknowns).
pub const RESIDUAL_SAMPLES: usize = 64;

/// A factorised HODLR matrix of one panel system.
pub struct Hodlr {
    n: usize,
    /// Layout index of each tree position.
    order: Vec<usize>,
    root: Node,
    /// What the build cost and kept.
    pub stats: HodlrStats,
}

impl std::fmt::Debug for Hodlr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Hodlr")
            .field("n", &self.n)
            .field("stats", &self.stats)
            .finish()
    }
}

/// The dense block of `rows x cols` (layout indices), row-major.
fn dense_block(layout: &Layout, rows: &[usize], cols: &[usize]) -> Vec<f64> {
    let mut mask = vec![false; layout.bodies()];
    for &j in cols {
        mask[layout.column_owner(j).0] = true;
    }
    let mut full = vec![0.0; layout.size()];
    let mut vortex = vec![0.0; layout.bodies()];
    let mut scratch = Scratch::default();
    let mut out = Vec::with_capacity(rows.len() * cols.len());
    for &i in rows {
        for &j in cols {
            full[j] = 0.0;
        }
        layout.fill_row(i, &mut full, &mut vortex, Some(&mask), &mut scratch);
        out.extend(cols.iter().map(|&j| full[j]));
    }
    out
}

/// Run `a` and `b`, on two threads natively for large work.
fn join<A: Send, B: Send>(
    big: bool,
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    #[cfg(not(target_arch = "wasm32"))]
    if big {
        return rayon::join(a, b);
    }
    let _ = big;
    (a(), b())
}

fn build(layout: &Layout, order: &[usize], c: &Cluster, stats: &mut HodlrStats) -> Node {
    let ids = &order[c.start..c.end];
    let Some(kids) = &c.children else {
        let block = dense_block(layout, ids, ids);
        stats.stored += block.len();
        stats.entries += block.len();
        return Node::Leaf {
            lu: DenseLu::factor_rows(block, ids.len()),
        };
    };
    let (lc, rc) = (&kids.0, &kids.1);
    let (lids, rids) = (&order[lc.start..lc.end], &order[rc.start..rc.end]);
    let big = c.len() >= 1024;
    let mut ls = HodlrStats::default();
    let mut rs = HodlrStats::default();
    let ((left, a12), (right, a21)) = join(
        big,
        || {
            (
                build(layout, order, lc, &mut ls),
                lowrank::aca(layout, lids, rids, TOLERANCE),
            )
        },
        || {
            (
                build(layout, order, rc, &mut rs),
                lowrank::aca(layout, rids, lids, TOLERANCE),
            )
        },
    );
    stats.stored += ls.stored + rs.stored;
    stats.unconverged += ls.unconverged + rs.unconverged;
    stats.entries += ls.entries + rs.entries + a12.entries + a21.entries;
    stats.unconverged += usize::from(!a12.converged) + usize::from(!a21.converged);
    stats.max_rank = stats.max_rank.max(ls.max_rank).max(rs.max_rank);
    stats.max_rank = stats.max_rank.max(a12.rank()).max(a21.rank());
    let (ut1, ut2) = join(
        big,
        || {
            let mut u = a12.u.clone();
            solve_node(&left, u.as_mut());
            u
        },
        || {
            let mut u = a21.u.clone();
            solve_node(&right, u.as_mut());
            u
        },
    );
    // K = I + [0, V_2^T Ũ_2; V_1^T Ũ_1, 0] with V_2 = a12.v (right columns), V_1 = a21.v.
    let (r1, r2) = (a12.rank(), a21.rank());
    let mut k = Mat::<f64>::identity(r1 + r2, r1 + r2);
    matmul(
        k.as_mut().submatrix_mut(0, r1, r1, r2),
        Accum::Add,
        a12.v.as_ref().transpose(),
        ut2.as_ref(),
        1.0,
        Par::Seq,
    );
    matmul(
        k.as_mut().submatrix_mut(r1, 0, r2, r1),
        Accum::Add,
        a21.v.as_ref().transpose(),
        ut1.as_ref(),
        1.0,
        Par::Seq,
    );
    let rk = r1 + r2;
    let k_rows: Vec<f64> = (0..rk * rk).map(|x| k[(x / rk, x % rk)]).collect();
    // Each block's two factors and the solved copy of its left one, and K.
    stats.stored += (2 * a12.u.nrows() + a12.v.nrows()) * r1
        + (2 * a21.u.nrows() + a21.v.nrows()) * r2
        + rk * rk;
    Node::Split {
        left: Box::new(left),
        right: Box::new(right),
        split: lc.len(),
        a12,
        a21,
        ut1,
        ut2,
        k: DenseLu::factor_rows(k_rows, rk),
    }
}

/// Overwrite the tree-ordered right-hand sides `b` (rows: the node's unknowns) with the node's
/// block solved against them.
/// [`solve_node`], natively with the right-hand sides halved over two threads where there
/// are enough of them (a drag's frame solves a hundred or more).
fn solve_split(node: &Node, b: MatMut<'_, f64>) {
    #[cfg(not(target_arch = "wasm32"))]
    if b.ncols() >= PARALLEL_COLUMNS {
        let half = b.ncols() / 2;
        let (left, right) = b.split_at_col_mut(half);
        rayon::join(|| solve_node(node, left), || solve_node(node, right));
        return;
    }
    solve_node(node, b);
}

fn solve_node(node: &Node, mut b: MatMut<'_, f64>) {
    match node {
        Node::Leaf { lu } => lu.solve_mat(b),
        Node::Split {
            left,
            right,
            split,
            a12,
            a21,
            ut1,
            ut2,
            k,
        } => {
            let cols = b.ncols();
            let n = b.nrows();
            {
                let (top, bottom) = b.as_mut().split_at_row_mut(*split);
                solve_node(left, top);
                solve_node(right, bottom);
            }
            let (r1, r2) = (a12.rank(), a21.rank());
            if r1 + r2 == 0 {
                return;
            }
            // s = K^-1 [V_2^T z_2; V_1^T z_1].
            let mut s = Mat::<f64>::zeros(r1 + r2, cols);
            matmul(
                s.as_mut().subrows_mut(0, r1),
                Accum::Replace,
                a12.v.as_ref().transpose(),
                b.as_ref().subrows(*split, n - split),
                1.0,
                Par::Seq,
            );
            matmul(
                s.as_mut().subrows_mut(r1, r2),
                Accum::Replace,
                a21.v.as_ref().transpose(),
                b.as_ref().subrows(0, *split),
                1.0,
                Par::Seq,
            );
            k.solve_mat(s.as_mut());
            // z_1 -= Ũ_1 s_1, z_2 -= Ũ_2 s_2.
            let (top, bottom) = b.split_at_row_mut(*split);
            matmul(
                top,
                Accum::Add,
                ut1.as_ref(),
                s.as_ref().subrows(0, r1),
                -1.0,
                Par::Seq,
            );
            matmul(
                bottom,
                Accum::Add,
                ut2.as_ref(),
                s.as_ref().subrows(r1, r2),
                -1.0,
                Par::Seq,
            );
        }
    }
}

impl Hodlr {
    /// Build and factorise the HODLR matrix of `layout` (the system of `bodies`).
    pub fn new(layout: &Layout, bodies: &[Body]) -> Self {
        let tree = ClusterTree::new(layout, bodies);
        let mut stats = HodlrStats {
            depth: tree.root.depth(),
            ..HodlrStats::default()
        };
        let root = build(layout, &tree.order, &tree.root, &mut stats);
        Hodlr {
            n: layout.size(),
            order: tree.order,
            root,
            stats,
        }
    }

    /// Order of the matrix.
    pub fn size(&self) -> usize {
        self.n
    }

    /// Estimate the compressed solve's relative residual from its solve `x` of `b`, the system
    /// of `layout`: the residual of [`RESIDUAL_SAMPLES`] rows spread evenly over the layout,
    /// scaled to all rows, `sqrt(N / S sum r_i^2) / ||b||`, kept in
    /// [`HodlrStats::sampled_residual`]. The compressed blocks' error is spread over every row
    /// block, so evenly spread rows see it; it is an estimate, not a bound.
    pub fn measure_residual(&mut self, layout: &Layout, x: &[f64], b: &[f64]) -> f64 {
        let n = self.n;
        let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        if n == 0 || b_norm == 0.0 {
            return 0.0;
        }
        let stride = n.div_ceil(RESIDUAL_SAMPLES).max(1);
        let rows: Vec<usize> = (stride / 2..n).step_by(stride).collect();
        // The sampled rows in full, through the leaves' own block fill (one kernel path in the
        // shipped wasm, where every copy of the row kernels costs its size).
        let all: Vec<usize> = (0..n).collect();
        let block = dense_block(layout, &rows, &all);
        let squares: f64 = rows
            .iter()
            .zip(block.chunks_exact(n))
            .map(|(&i, row)| (b[i] - row.iter().zip(x).map(|(a, v)| a * v).sum::<f64>()).powi(2))
            .sum();
        let estimate = (squares * n as f64 / rows.len() as f64).sqrt() / b_norm;
        self.stats.sampled_residual = estimate;
        estimate
    }

    /// Overwrite `b` (layout order) with `A^-1 b`.
    pub fn solve(&self, b: &mut [f64]) {
        self.solve_columns(b, 1);
    }

    /// Overwrite the `columns` right-hand sides in `b` (column-major, layout order) with
    /// `A^-1 b`.
    pub fn solve_columns(&self, b: &mut [f64], columns: usize) {
        let n = self.n;
        assert_eq!(b.len(), n * columns, "right-hand sides of the wrong size");
        let mut t = Mat::<f64>::from_fn(n, columns, |p, c| b[c * n + self.order[p]]);
        solve_split(&self.root, t.as_mut());
        for c in 0..columns {
            for (p, &i) in self.order.iter().enumerate() {
                b[c * n + i] = t[(p, c)];
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::geometry;
    use crate::panel::solver::Method;
    use glam::DVec2;

    /// A jittered grid of pillars.
    pub(crate) fn grove(count: usize, panels: usize) -> Vec<Body> {
        (0..count)
            .map(|k| {
                let (i, j) = ((k % 8) as f64, (k / 8) as f64);
                let c = DVec2::new(
                    0.9 * i + 0.1 * (j * 1.7).sin(),
                    0.8 * j + 0.1 * (i * 2.3).cos(),
                );
                Body {
                    name: format!("p{k}"),
                    sources: Vec::new(),
                    interior: c,
                    contour: geometry::circle_polygon(
                        c,
                        0.22 + 0.03 * (k % 3) as f64,
                        panels,
                        0.3 * k as f64,
                    ),
                }
            })
            .collect()
    }

    /// The compressed solve agrees with the dense one (every method), and a solve of several
    /// right-hand sides at once gives the same columns.
    #[test]
    fn the_compressed_solve_agrees_with_the_dense_one() {
        let bodies = grove(48, 40);
        for method in Method::ALL {
            let layout = Layout::new(method, &bodies);
            let n = layout.size();
            let h = Hodlr::new(&layout, &bodies);
            assert!(
                h.stats.depth >= 2 && h.stats.unconverged == 0,
                "{:?}",
                h.stats
            );
            assert!(h.stats.stored < n * n, "{:?} of {}", h.stats, n * n);
            let (matrix, _) = crate::panel::assembly::assemble_rows(&layout);
            let dense = DenseLu::factor_rows(matrix, n);
            let b: Vec<f64> = (0..2 * n)
                .map(|i| ((i * 7 % 13) as f64 - 6.0) / 6.0)
                .collect();
            let mut x = b.clone();
            h.solve_columns(&mut x, 2);
            for c in 0..2 {
                let mut exact = b[c * n..(c + 1) * n].to_vec();
                dense.solve(&mut exact);
                let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let err = x[c * n..(c + 1) * n]
                    .iter()
                    .zip(&exact)
                    .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
                println!(
                    "{}: {:?}, {:.1e} from dense",
                    method.name(),
                    h.stats,
                    err / scale
                );
                assert!(
                    err <= 1e-9 * scale,
                    "{}: off by {:e} (rel)",
                    method.name(),
                    err / scale
                );
            }
            let mut single = b[..n].to_vec();
            h.solve(&mut single);
            let gap = single
                .iter()
                .zip(&x[..n])
                .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            assert!(
                gap <= 1e-13,
                "{}: one column and two differ by {gap:e}",
                method.name()
            );
        }
    }

    #[test]
    fn the_sampled_residual_estimates_the_compressed_solves_own() {
        let bodies = grove(48, 40);
        for method in Method::ALL {
            let layout = Layout::new(method, &bodies);
            let n = layout.size();
            let mut h = Hodlr::new(&layout, &bodies);
            let b: Vec<f64> = (0..n).map(|i| ((i * 7 % 13) as f64 - 6.0) / 6.0).collect();
            let mut x = b.clone();
            h.solve(&mut x);
            let estimate = h.measure_residual(&layout, &x, &b);
            assert_eq!(h.stats.sampled_residual, estimate);
            let (matrix, _) = crate::panel::assembly::assemble_rows(&layout);
            let mut ax = vec![0.0; n];
            crate::panel::matvec::product(&matrix, &x, &mut ax);
            let norm = |v: &mut dyn Iterator<Item = f64>| v.map(|e| e * e).sum::<f64>().sqrt();
            let truth =
                norm(&mut b.iter().zip(&ax).map(|(p, q)| p - q)) / norm(&mut b.iter().copied());
            println!(
                "{}: sampled {estimate:.2e}, outright {truth:.2e}",
                method.name()
            );
            assert!(
                truth > 0.0 && estimate > truth / 2.0 && estimate < truth * 2.0,
                "{}: sampled {estimate:e} against {truth:e}",
                method.name()
            );
        }
    }

    /// A ring of twelve circles, 4000 linear-vortex panels: the far-field entries' rounding
    /// (cancellation in the kernel) sits above the floor the compression assumes, so the root
    /// block's crosses level off near `1e-11` of its norm and never reach the tolerance. It
    /// must still converge there, and the solve must satisfy the system.
    #[test]
    fn a_block_at_its_entries_rounding_floor_converges() {
        let bodies: Vec<Body> = (0..12)
            .map(|c| {
                let a = std::f64::consts::TAU * c as f64 / 12.0;
                let center = DVec2::new(3.0 * a.cos(), 3.0 * a.sin());
                let count = if c == 0 { 400 } else { 327 };
                Body {
                    name: format!("c{c}"),
                    sources: Vec::new(),
                    interior: center,
                    contour: geometry::circle_polygon(center, 0.5, count, 0.0),
                }
            })
            .collect();
        let layout = Layout::new(Method::LinearVortex, &bodies);
        let n = layout.size();
        let h = Hodlr::new(&layout, &bodies);
        assert_eq!(h.stats.unconverged, 0, "{:?}", h.stats);
        assert!(h.stats.max_rank < lowrank::MAX_RANK, "{:?}", h.stats);
        let (matrix, _) = crate::panel::assembly::assemble_rows(&layout);
        let b: Vec<f64> = (0..n).map(|i| ((i * 7 % 13) as f64 - 6.0) / 6.0).collect();
        let mut x = b.clone();
        h.solve(&mut x);
        let residual = (0..n)
            .map(|i| {
                let ax: f64 = matrix[i * n..(i + 1) * n]
                    .iter()
                    .zip(&x)
                    .map(|(a, v)| a * v)
                    .sum();
                (ax - b[i]).abs()
            })
            .fold(0.0f64, f64::max);
        let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(residual <= 1e-9 * scale, "residual {residual:e}");
    }
}

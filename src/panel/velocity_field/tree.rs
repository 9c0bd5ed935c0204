//! The chains grouped by place in a binary tree: each inner node holds one series for all the
//! chains below it, moved up from its children's ([`Multipole::add_translated`]), so a point
//! far from a group of bodies sums one series instead of one a body.

use super::series::Multipole;
use super::{Chain, Cluster, series_due};
use glam::DVec2;

/// A node: one chain (a leaf) or two subtrees, in a disc holding all their vertices.
#[derive(Clone, Debug, PartialEq)]
struct Node {
    centre: DVec2,
    radius: f64,
    /// The chain of a leaf; a leaf's series is its chain's whole cluster's.
    chain: Option<usize>,
    /// The subtrees of an inner node.
    children: Option<(usize, usize)>,
    /// Far evaluations that opened this node before its series was built.
    far_direct: usize,
    multipole: Option<Multipole>,
}

/// The tree over a field's chains (see the module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct ChainTree {
    nodes: Vec<Node>,
    root: Option<usize>,
    /// The traversal's stack, kept between evaluations.
    stack: Vec<usize>,
}

impl ChainTree {
    /// The tree over the chains whose whole clusters are `wholes`: split in two about the
    /// middle of the box holding their centres, across its wider side, down to one chain.
    pub(super) fn new(wholes: &[Cluster]) -> Self {
        let mut tree = ChainTree::default();
        let mut items: Vec<usize> = (0..wholes.len()).collect();
        if !items.is_empty() {
            tree.root = Some(tree.split(&mut items, wholes));
        }
        tree
    }

    fn split(&mut self, items: &mut [usize], wholes: &[Cluster]) -> usize {
        if let [chain] = *items {
            let w = &wholes[chain];
            self.nodes.push(Node {
                centre: w.centre,
                radius: w.radius,
                chain: Some(chain),
                children: None,
                far_direct: 0,
                multipole: None,
            });
            return self.nodes.len() - 1;
        }
        let (lo, hi) = items.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), &c| (lo.min(wholes[c].centre), hi.max(wholes[c].centre)),
        );
        let axis = usize::from(hi.y - lo.y > hi.x - lo.x);
        // Partitioned about the box's middle (no sort: a sort's code is 8 kB of gzipped wasm);
        // chains all on one side (one place) are halved as they come.
        let middle = 0.5 * (lo[axis] + hi[axis]);
        let mut mid = 0;
        for k in 0..items.len() {
            if wholes[items[k]].centre[axis] < middle {
                items.swap(k, mid);
                mid += 1;
            }
        }
        if mid == 0 || mid == items.len() {
            mid = items.len() / 2;
        }
        let (left_items, right_items) = items.split_at_mut(mid);
        let left = self.split(left_items, wholes);
        let right = self.split(right_items, wholes);
        // The disc about the middle of the children's discs' box, holding both.
        let (a, b) = (&self.nodes[left], &self.nodes[right]);
        let lo = (a.centre - a.radius).min(b.centre - b.radius);
        let hi = (a.centre + a.radius).max(b.centre + b.radius);
        let centre = 0.5 * (lo + hi);
        let radius =
            (a.centre.distance(centre) + a.radius).max(b.centre.distance(centre) + b.radius);
        self.nodes.push(Node {
            centre,
            radius,
            chain: None,
            children: Some((left, right)),
            far_direct: 0,
            multipole: None,
        });
        self.nodes.len() - 1
    }

    /// The velocity at `p` of every group of chains far enough from it for its series, with
    /// the chains left over (those no far group covers) pushed onto `near`.
    pub(super) fn far_velocity(
        &mut self,
        p: DVec2,
        chains: &[Chain],
        wholes: &mut [Cluster],
        near: &mut Vec<usize>,
    ) -> DVec2 {
        let mut v = DVec2::ZERO;
        let mut stack = std::mem::take(&mut self.stack);
        stack.clear();
        stack.extend(self.root);
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            if let Some(chain) = node.chain {
                near.push(chain);
                continue;
            }
            let Some((left, right)) = node.children else {
                continue;
            };
            if self.far(n, p, chains, wholes) {
                if let Some(series) = &self.nodes[n].multipole {
                    v += series.velocity(p);
                }
            } else {
                stack.push(right);
                stack.push(left);
            }
        }
        self.stack = stack;
        v
    }

    /// Whether inner node `n` is far enough from `p` for its series; counts the far
    /// evaluations made without one and builds it after [`super::BUILD_AFTER`].
    fn far(&mut self, n: usize, p: DVec2, chains: &[Chain], wholes: &mut [Cluster]) -> bool {
        let node = &mut self.nodes[n];
        let built = node.multipole.is_some();
        if !series_due(node.centre, node.radius, p, built, &mut node.far_direct) {
            return false;
        }
        self.build(n, chains, wholes);
        true
    }

    /// Build node `n`'s series from its children's (building theirs first where missing).
    fn build(&mut self, n: usize, chains: &[Chain], wholes: &mut [Cluster]) {
        let node = &self.nodes[n];
        if node.multipole.is_some() {
            return;
        }
        let Some((left, right)) = node.children else {
            return;
        };
        let mut series = Multipole::new(node.centre, node.radius);
        for child in [left, right] {
            match self.nodes[child].chain {
                Some(c) => series.add_translated(wholes[c].build(&chains[c])),
                None => {
                    self.build(child, chains, wholes);
                    if let Some(s) = &self.nodes[child].multipole {
                        series.add_translated(s);
                    }
                }
            }
        }
        self.nodes[n].multipole = Some(series);
    }

    /// Inner nodes whose series has been built (for the tests).
    #[cfg(test)]
    pub(super) fn built(&self) -> usize {
        self.nodes
            .iter()
            .filter(|n| n.chain.is_none() && n.multipole.is_some())
            .count()
    }
}

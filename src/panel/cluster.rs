//! The cluster tree of a panel system's unknowns: recursive bisection of the bodies in space,
//! for the hierarchical solver ([`hodlr`](super::hodlr)).
//!
//! A body's unknowns stay together (its extra unknown with its first panels), and a body larger
//! than a leaf is cut into runs of consecutive panels first, so every leaf is a few neighbouring
//! bodies or a stretch of one. Each split cuts the items along the longer side of their bounding
//! box at the median by unknowns: siblings are about equal in size and apart in space, which is
//! what keeps their coupling blocks of low rank.

use super::assembly::Layout;
use super::body::Body;
use glam::DVec2;

/// Most unknowns in a leaf (a dense block).
pub const LEAF_SIZE: usize = 256;

/// A run of consecutive unknowns of one body, placed at its vertices' mean.
#[derive(Clone, Debug)]
struct Item {
    unknowns: Vec<usize>,
    at: DVec2,
}

/// A node of the tree: the range `start..end` of [`ClusterTree::order`] it holds.
#[derive(Clone, Debug)]
pub struct Cluster {
    /// First position in the tree order.
    pub start: usize,
    /// One past the last position.
    pub end: usize,
    /// The two halves, or none for a leaf.
    pub children: Option<Box<(Cluster, Cluster)>>,
}

impl Cluster {
    /// Unknowns held.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// Depth of the tree below (0 for a leaf).
    pub fn depth(&self) -> usize {
        self.children
            .as_ref()
            .map_or(0, |c| 1 + c.0.depth().max(c.1.depth()))
    }
}

/// The unknowns in tree order and the tree over them.
#[derive(Clone, Debug)]
pub struct ClusterTree {
    /// Layout index of the unknown at each tree position.
    pub order: Vec<usize>,
    /// The root cluster (all of `order`).
    pub root: Cluster,
}

impl ClusterTree {
    /// The tree of `layout`'s unknowns for `bodies`.
    pub fn new(layout: &Layout, bodies: &[Body]) -> Self {
        let mut items = Vec::new();
        for (b, body) in bodies.iter().enumerate() {
            let unknowns = layout.body_indices(b);
            let m = body.panel_count();
            let pieces = unknowns.len().div_ceil(LEAF_SIZE / 2).max(1);
            let per = m.div_ceil(pieces);
            for p in 0..pieces {
                let (lo, hi) = (p * per, ((p + 1) * per).min(m));
                if lo >= hi {
                    continue;
                }
                let mut run: Vec<usize> = unknowns[lo..hi].to_vec();
                if p == 0 && unknowns.len() > m {
                    run.push(unknowns[m]);
                }
                let at = body.contour[lo..hi].iter().copied().sum::<DVec2>() / (hi - lo) as f64;
                items.push(Item { unknowns: run, at });
            }
        }
        let mut order = Vec::with_capacity(layout.size());
        let root = split(&mut items, 0, &mut order);
        ClusterTree { order, root }
    }
}

fn split(items: &mut [Item], start: usize, order: &mut Vec<usize>) -> Cluster {
    let count: usize = items.iter().map(|i| i.unknowns.len()).sum();
    if count <= LEAF_SIZE || items.len() < 2 {
        for item in items.iter() {
            order.extend_from_slice(&item.unknowns);
        }
        return Cluster {
            start,
            end: start + count,
            children: None,
        };
    }
    let (lo, hi) = items.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), i| (lo.min(i.at), hi.max(i.at)),
    );
    let along_x = hi.x - lo.x >= hi.y - lo.y;
    let key = |i: &Item| if along_x { i.at.x } else { i.at.y };
    // Sorted by position, ties by first unknown (deterministic).
    items.sort_by(|a, b| {
        key(a)
            .total_cmp(&key(b))
            .then(a.unknowns[0].cmp(&b.unknowns[0]))
    });
    // The median by unknowns, with at least one item each side.
    let mut acc = 0;
    let mut cut = 1;
    for (k, item) in items.iter().enumerate() {
        acc += item.unknowns.len();
        if 2 * acc >= count {
            cut = (k + 1).clamp(1, items.len() - 1);
            break;
        }
    }
    let (left_items, right_items) = items.split_at_mut(cut);
    let left = split(left_items, start, order);
    let right = split(right_items, left.end, order);
    Cluster {
        start,
        end: right.end,
        children: Some(Box::new((left, right))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry;
    use crate::panel::solver::Method;

    #[test]
    fn every_unknown_once_and_leaves_bounded() {
        let mut bodies: Vec<Body> = (0..30)
            .map(|k| {
                let c = DVec2::new((k % 6) as f64, (k / 6) as f64);
                Body {
                    name: format!("p{k}"),
                    sources: Vec::new(),
                    interior: c,
                    contour: geometry::circle_polygon(c, 0.2, 40, 0.0),
                }
            })
            .collect();
        // One body bigger than a leaf is cut into runs.
        let c = DVec2::new(10.0, 0.0);
        bodies.push(Body {
            name: "big".into(),
            sources: Vec::new(),
            interior: c,
            contour: geometry::circle_polygon(c, 2.0, 700, 0.0),
        });
        let layout = Layout::new(Method::LinearVortex, &bodies);
        let tree = ClusterTree::new(&layout, &bodies);
        let mut seen = tree.order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..layout.size()).collect::<Vec<_>>());
        fn check(c: &Cluster) {
            match &c.children {
                None => assert!(c.len() <= LEAF_SIZE, "leaf of {}", c.len()),
                Some(kids) => {
                    assert_eq!(kids.0.start, c.start);
                    assert_eq!(kids.0.end, kids.1.start);
                    assert_eq!(kids.1.end, c.end);
                    check(&kids.0);
                    check(&kids.1);
                }
            }
        }
        check(&tree.root);
        assert!(tree.root.depth() >= 3);
    }
}

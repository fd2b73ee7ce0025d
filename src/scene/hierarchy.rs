//! A bounding volume hierarchy over the pieces of a surface (a mesh's triangles, a
//! polygon's edges): the nearest piece to a point in O(log n) pieces visited.

use crate::scene::geometry::Aabb;
use crate::space::Vector;

/// A node: its box, and either two children (`first` is the left child, the right one
/// follows it in `right`) or a run of `count` pieces of `order` from `first`.
#[derive(Clone, Copy, Debug)]
struct Node<V: Vector> {
    min: V,
    max: V,
    first: u32,
    count: u32,
    right: u32,
}

/// The hierarchy: median splits along the longest axis of the pieces' centroids, down
/// to four pieces per leaf.
#[derive(Clone, Debug)]
pub(crate) struct Hierarchy<V: Vector> {
    nodes: Vec<Node<V>>,
    /// Piece indices in the order of the leaves.
    order: Vec<u32>,
}

impl<V: Vector> Hierarchy<V> {
    /// The hierarchy over pieces with the boxes `boxes` and the centroids `centroids`
    /// (at least one piece).
    pub(crate) fn new(boxes: &[Aabb<V>], centroids: &[V]) -> Self {
        let mut h = Self {
            nodes: Vec::new(),
            order: (0..boxes.len() as u32).collect(),
        };
        h.split(0, boxes.len(), boxes, centroids);
        h
    }

    /// Makes the node over `order[first..first + count]`; returns its index.
    fn split(&mut self, first: usize, count: usize, boxes: &[Aabb<V>], centroids: &[V]) -> u32 {
        let (mut min, mut max) = (V::splat(f64::INFINITY), V::splat(f64::NEG_INFINITY));
        let (mut cmin, mut cmax) = (min, max);
        for &t in &self.order[first..first + count] {
            min = min.min(boxes[t as usize].min);
            max = max.max(boxes[t as usize].max);
            cmin = cmin.min(centroids[t as usize]);
            cmax = cmax.max(centroids[t as usize]);
        }
        let index = self.nodes.len() as u32;
        self.nodes.push(Node {
            min,
            max,
            first: first as u32,
            count: count as u32,
            right: 0,
        });
        if count <= 4 {
            return index;
        }
        // The longest axis, the first of equally long ones.
        let extent = cmax - cmin;
        let axis = (1..V::DIM).fold(0, |best, k| {
            if extent.get(k) > extent.get(best) {
                k
            } else {
                best
            }
        });
        let half = count / 2;
        self.order[first..first + count].select_nth_unstable_by(half, |&a, &b| {
            centroids[a as usize]
                .get(axis)
                .total_cmp(&centroids[b as usize].get(axis))
        });
        let left = self.split(first, half, boxes, centroids);
        let right = self.split(first + half, count - half, boxes, centroids);
        let node = &mut self.nodes[index as usize];
        node.first = left;
        node.count = 0;
        node.right = right;
        index
    }

    /// The box around every piece.
    pub(crate) fn bounds(&self) -> Aabb<V> {
        Aabb::new(self.nodes[0].min, self.nodes[0].max)
    }

    /// The distance from `p` to the box around every piece (0 inside it): a lower bound
    /// of the distance to any piece.
    pub(crate) fn box_distance(&self, p: V) -> f64 {
        box_d2(&self.nodes[0], p).sqrt()
    }

    /// The piece nearest to `p`: `squared(i)` gives piece i's squared distance to `p`
    /// and what the caller keeps of it; the first of equally near pieces in the
    /// traversal wins. Returns the squared distance and the kept value.
    #[inline]
    pub(crate) fn nearest<T>(&self, p: V, mut squared: impl FnMut(usize) -> (f64, T)) -> (f64, T)
    where
        T: Default,
    {
        let mut best = (f64::INFINITY, T::default());
        let mut stack = Stack::root();
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            if box_d2(n, p) >= best.0 {
                continue;
            }
            if n.count > 0 {
                for &t in &self.order[n.first as usize..(n.first + n.count) as usize] {
                    let (d2, kept) = squared(t as usize);
                    if d2 < best.0 {
                        best = (d2, kept);
                    }
                }
            } else {
                self.push_children(n, p, &mut stack);
            }
        }
        best
    }
}

impl<V: Vector> Hierarchy<V> {
    /// The smallest `value(i, best)` over the pieces, `best` the smallest so far, where
    /// `value(i, best)` is no smaller than the distance from `p` to piece i's box when `p`
    /// lies outside that box (a signed distance of what the piece bounds), and may return
    /// any value not below `best` when it finds it cannot beat it. Nodes whose box is
    /// farther than `best` are skipped, and the nearer child is visited first.
    #[inline]
    pub(crate) fn smallest(&self, p: V, mut value: impl FnMut(usize, f64) -> f64) -> f64 {
        let mut best = f64::INFINITY;
        let mut stack = Stack::root();
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            let below = box_d2(n, p).sqrt();
            if below > 0.0 && below >= best {
                continue;
            }
            if n.count > 0 {
                for &t in &self.order[n.first as usize..(n.first + n.count) as usize] {
                    best = best.min(value(t as usize, best));
                }
            } else {
                self.push_children(n, p, &mut stack);
            }
        }
        best
    }

    /// Calls `visit` with every piece whose box overlaps `b` (touching counts), leaves in
    /// order.
    pub(crate) fn for_each_overlapping(
        &self,
        b: &Aabb<V>,
        boxes: &[Aabb<V>],
        mut visit: impl FnMut(usize),
    ) {
        let overlaps = |min: V, max: V| {
            (0..V::DIM).all(|k| min.get(k) <= b.max.get(k) && b.min.get(k) <= max.get(k))
        };
        let mut stack = Stack::root();
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i as usize];
            if !overlaps(n.min, n.max) {
                continue;
            }
            if n.count > 0 {
                for &t in &self.order[n.first as usize..(n.first + n.count) as usize] {
                    let piece = &boxes[t as usize];
                    if overlaps(piece.min, piece.max) {
                        visit(t as usize);
                    }
                }
            } else {
                stack.push(n.right);
                stack.push(n.first);
            }
        }
    }
}

impl<V: Vector> Hierarchy<V> {
    /// Pushes an inner node's children onto a traversal's stack, the nearer to `p` last
    /// (so that it is visited first).
    #[inline]
    fn push_children(&self, n: &Node<V>, p: V, stack: &mut Stack) {
        let (l, r) = (n.first, n.right);
        let nearer_left = box_d2(&self.nodes[l as usize], p) < box_d2(&self.nodes[r as usize], p);
        let (first, last) = if nearer_left { (r, l) } else { (l, r) };
        stack.push(first);
        stack.push(last);
    }
}

/// A traversal's stack of node indices, on the call's own stack: the searches run for
/// every point a filling or the no-penetration guard asks about, and a heap allocation
/// each would cost more than the search. Median splits halve a node's pieces, so a tree
/// over fewer than 2³² pieces is at most 32 levels deep, and a depth-first traversal
/// holds at most one node per level plus one.
struct Stack {
    nodes: [u32; 64],
    len: usize,
}

impl Stack {
    /// The stack holding the root.
    #[inline]
    fn root() -> Self {
        Self {
            nodes: [0; 64],
            len: 1,
        }
    }
    #[inline]
    fn push(&mut self, node: u32) {
        self.nodes[self.len] = node;
        self.len += 1;
    }
    #[inline]
    fn pop(&mut self) -> Option<u32> {
        self.len = self.len.checked_sub(1)?;
        Some(self.nodes[self.len])
    }
}

/// The squared distance from `p` to a node's box (0 inside it).
#[inline]
fn box_d2<V: Vector>(n: &Node<V>, p: V) -> f64 {
    (n.min - p).max(p - n.max).max(V::ZERO).length_squared()
}

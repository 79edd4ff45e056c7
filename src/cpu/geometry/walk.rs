//! The BVH as the CPU walks it: interior nodes as pairs of child boxes in
//! one cache line, their slab tests, and the one walk that the nearest,
//! any-hit and crossings searches of [`Geometry`] go through.

use glam::DVec3;

use super::Geometry;
use crate::accel::Node;
use crate::shape::{Ray, gamma};

/// Whether the ray meets the box anywhere in `(0, t_max)`.
pub(super) fn hits_box(lo: DVec3, hi: DVec3, ray: &Ray, inv: DVec3, t_max: f64) -> bool {
    let t1 = (lo - ray.origin) * inv;
    let t2 = (hi - ray.origin) * inv;
    // f64::min/max drop a NaN (0 * inf on a slab plane), keeping the other side.
    let near = t1.min(t2);
    let far = t1.max(t2);
    let t_near = near.x.max(near.y).max(near.z).max(0.0);
    let t_far = far.x.min(far.y).min(far.z).min(t_max);
    t_near <= t_far
}

/// An interior BVH node as the CPU walks it: the boxes of both children in
/// one 64-byte cache line, so that a child the ray misses is never fetched
/// and the nearer one is taken first. The boxes are rounded outward to f32:
/// they still hold everything under them, and the slab test, done in f64,
/// culls nothing the exact boxes would keep.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct Pair {
    lo: [[f32; 3]; 2],
    hi: [[f32; 3]; 2],
    /// Interior child: its pair. Leaf child: its first primitive.
    offset: [u32; 2],
    /// A leaf child's primitive count; 0 for an interior child.
    count: [u32; 2],
}

/// The CPU's form of a BVH: its interior nodes as [`Pair`]s (the root
/// first), or the single leaf a tree of a few primitives is.
#[derive(Clone, Debug)]
pub(super) enum Tree {
    Pairs(Vec<Pair>),
    Leaf { first: u32, count: u32 },
}

impl Tree {
    /// From the depth-first nodes of the build (first child next, second at
    /// `offset`).
    pub(super) fn new(nodes: &[Node]) -> Self {
        // No bounded primitive at all (every object an unbounded
        // hyperboloid): an empty leaf; `always` holds them.
        let Some(root) = nodes.first() else {
            return Tree::Leaf { first: 0, count: 0 };
        };
        if root.count > 0 {
            return Tree::Leaf {
                first: nodes[0].offset,
                count: nodes[0].count,
            };
        }
        let down = |x: f64| {
            let f = x as f32;
            if f64::from(f) > x { f.next_down() } else { f }
        };
        let up = |x: f64| {
            let f = x as f32;
            if f64::from(f) < x { f.next_up() } else { f }
        };
        let mut pair_of = vec![u32::MAX; nodes.len()];
        let mut next = 0;
        for (i, n) in nodes.iter().enumerate() {
            if n.count == 0 {
                pair_of[i] = next;
                next += 1;
            }
        }
        let pairs = nodes
            .iter()
            .enumerate()
            .filter(|(_, n)| n.count == 0)
            .map(|(i, n)| {
                let mut p = Pair {
                    lo: [[0.0; 3]; 2],
                    hi: [[0.0; 3]; 2],
                    offset: [0; 2],
                    count: [0; 2],
                };
                for (c, j) in [i + 1, n.offset as usize].into_iter().enumerate() {
                    let child = &nodes[j];
                    p.lo[c] = [down(child.lo.x), down(child.lo.y), down(child.lo.z)];
                    p.hi[c] = [up(child.hi.x), up(child.hi.y), up(child.hi.z)];
                    if child.count == 0 {
                        p.offset[c] = pair_of[j];
                    } else {
                        p.offset[c] = child.offset;
                        p.count[c] = child.count;
                    }
                }
                p
            })
            .collect();
        Tree::Pairs(pairs)
    }
}

impl Pair {
    /// Where the ray enters child `c`'s box, if it meets it in `[0, t_max]`:
    /// the slab test of [`hits_box`] with the far distance enlarged by
    /// `1 + 2 gamma(3)`, so that rounding in the six slab distances never
    /// culls a ray that meets the box (pbrt-v4's `Bounds3::IntersectP`).
    /// With `PAD` the box is first grown by `pad` on every side (an
    /// instance's tree, walked by a ray mapped into the mesh's frame: see
    /// `Instance::walk`).
    #[inline]
    fn hits_node<const PAD: bool>(
        &self,
        c: usize,
        ray: &Ray,
        inv: DVec3,
        pad: f64,
        t_max: f64,
    ) -> Option<f64> {
        let mut lo = DVec3::new(
            self.lo[c][0].into(),
            self.lo[c][1].into(),
            self.lo[c][2].into(),
        );
        let mut hi = DVec3::new(
            self.hi[c][0].into(),
            self.hi[c][1].into(),
            self.hi[c][2].into(),
        );
        if PAD {
            lo -= pad;
            hi += pad;
        }
        let t1 = (lo - ray.origin) * inv;
        let t2 = (hi - ray.origin) * inv;
        let near = t1.min(t2);
        let far = t1.max(t2);
        let t_near = near.x.max(near.y).max(near.z).max(0.0);
        let t_far = far.x.min(far.y).min(far.z) * (1.0 + 2.0 * gamma(3));
        (t_near <= t_far.min(t_max)).then_some(t_near)
    }
}

/// Calls `visit(k, t_max)` for every leaf slot `k` of `tree` whose box the
/// ray's test lets through, nearest child first. `visit` may shrink
/// `t_max`, and returns `false` to stop; so does this walk, returning
/// `false`. With `PAD` every box is grown by `pad` (see [`Pair::hits_node`]).
#[inline]
pub(super) fn walk_tree<const PAD: bool>(
    tree: &Tree,
    ray: &Ray,
    inv: DVec3,
    pad: f64,
    t_max: &mut f64,
    visit: &mut impl FnMut(usize, &mut f64) -> bool,
) -> bool {
    match tree {
        Tree::Leaf { first, count } => {
            for k in *first..first + count {
                if !visit(k as usize, t_max) {
                    return false;
                }
            }
        }
        Tree::Pairs(pairs) => {
            // A child waiting on the stack: (offset, count, entry t).
            let mut stack = [(0u32, 0u32, 0.0f64); crate::accel::MAX_DEPTH];
            let mut sp = 0;
            // The child in hand; the root pair is interior.
            let mut child = (0u32, 0u32);
            'walk: loop {
                let (offset, count) = child;
                if count > 0 {
                    for k in offset..offset + count {
                        if !visit(k as usize, t_max) {
                            return false;
                        }
                    }
                } else {
                    let p = &pairs[offset as usize];
                    let a = p.hits_node::<PAD>(0, ray, inv, pad, *t_max);
                    let b = p.hits_node::<PAD>(1, ray, inv, pad, *t_max);
                    let (near, far) = match (a, b) {
                        (Some(ta), Some(tb)) if tb < ta => ((1, tb), Some((0, ta))),
                        (Some(ta), Some(tb)) => ((0, ta), Some((1, tb))),
                        (Some(ta), None) => ((0, ta), None),
                        (None, Some(tb)) => ((1, tb), None),
                        (None, None) => ((2, 0.0), None),
                    };
                    if near.0 < 2 {
                        if let Some((c, t)) = far {
                            stack[sp] = (p.offset[c], p.count[c], t);
                            sp += 1;
                        }
                        child = (p.offset[near.0], p.count[near.0]);
                        continue;
                    }
                }
                // The next waiting child the ray may still meet before t_max.
                while sp > 0 {
                    sp -= 1;
                    let (offset, count, t) = stack[sp];
                    if t <= *t_max {
                        child = (offset, count);
                        continue 'walk;
                    }
                }
                break;
            }
        }
    }
    true
}

impl Geometry {
    /// Calls `visit(k, t_max)` for every surface `k` the ray may meet in
    /// `(0, t_max)`: the tree's leaves the ray's box test lets through,
    /// nearest child first, then the surfaces always tested. `visit` may
    /// shrink `t_max`, and returns `false` to stop.
    #[inline]
    pub(super) fn bvh_walk(
        &self,
        ray: &Ray,
        inv: DVec3,
        mut t_max: f64,
        visit: &mut impl FnMut(usize, &mut f64) -> bool,
    ) {
        if let Some(tree) = &self.tree
            && !walk_tree::<false>(tree, ray, inv, 0.0, &mut t_max, visit)
        {
            return;
        }
        for &k in &self.always {
            if !visit(k as usize, &mut t_max) {
                return;
            }
        }
    }
}

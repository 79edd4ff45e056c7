//! A binned-SAH BVH build (pbrt-v4's `BuildRecursive` with 16 buckets on each
//! axis), subtrees in parallel with rayon, flattened depth first: a node's
//! first child follows it, so an interior node stores only its second.

use glam::DVec3;

/// Leaves hold at most this many primitives, unless the depth limit or
/// coincident centroids force more.
pub const MAX_LEAF: usize = 4;

/// Deepest level of the tree (root = 0) is `MAX_DEPTH - 1`: a traversal
/// stack of `MAX_DEPTH` entries never overflows.
pub const MAX_DEPTH: usize = 32;

/// SAH buckets per axis.
const BUCKETS: usize = 16;

/// Cost of visiting a node, against 1 for testing one primitive.
const TRAVERSAL_COST: f64 = 1.0;

/// Subtrees with more primitives than this are built on two threads.
const PARALLEL_ABOVE: usize = 4096;

/// One node: its box, and either its second child (`count == 0`) or the
/// first of its `count` primitives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    pub lo: DVec3,
    pub hi: DVec3,
    /// Interior: index of the second child. Leaf: index of the first
    /// primitive in [`Bvh::order`].
    pub offset: u32,
    /// Primitives in a leaf; 0 for an interior node.
    pub count: u32,
    /// The axis an interior node was split on: a ray with a negative
    /// direction there visits the second child first.
    pub axis: u8,
}

/// A flattened tree over primitives `0..n`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    pub nodes: Vec<Node>,
    /// The primitives in leaf order: leaf `[offset, offset + count)` holds
    /// `order[offset..offset + count]`.
    pub order: Vec<u32>,
}

#[derive(Clone, Copy)]
struct Item {
    lo: DVec3,
    hi: DVec3,
    id: u32,
}

impl Item {
    fn centroid(&self) -> DVec3 {
        (self.lo + self.hi) * 0.5
    }
}

fn half_area(lo: DVec3, hi: DVec3) -> f64 {
    let d = (hi - lo).max(DVec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// A node with its second child relative to itself, as built; made
/// absolute once the tree is whole.
type Built = Vec<Node>;

/// Builds the tree over `boxes` (primitive `k` has box `boxes[k]`); calls
/// `progress(placed, total)` as leaves are made.
pub fn build(boxes: &[(DVec3, DVec3)], progress: &(dyn Fn(usize, usize) + Sync)) -> Bvh {
    let mut items: Vec<Item> = boxes
        .iter()
        .enumerate()
        .map(|(k, &(lo, hi))| Item {
            lo,
            hi,
            id: k as u32,
        })
        .collect();
    if items.is_empty() {
        return Bvh::default();
    }
    let placed = std::sync::atomic::AtomicUsize::new(0);
    let total = items.len();
    let report = |n: usize| {
        let done = placed.fetch_add(n, std::sync::atomic::Ordering::Relaxed) + n;
        progress(done, total);
    };
    let mut nodes = subtree(&mut items, 0, 0, &report);
    // Relative second-child offsets become absolute.
    for (k, n) in nodes.iter_mut().enumerate() {
        if n.count == 0 {
            n.offset += k as u32;
        }
    }
    Bvh {
        nodes,
        order: items.iter().map(|i| i.id).collect(),
    }
}

fn leaf(lo: DVec3, hi: DVec3, first: usize, n: usize, report: &(dyn Fn(usize) + Sync)) -> Built {
    report(n);
    vec![Node {
        lo,
        hi,
        offset: first as u32,
        count: n as u32,
        axis: 0,
    }]
}

/// The tree over `items`, which start at `first` in the final order.
fn subtree(
    items: &mut [Item],
    first: usize,
    depth: usize,
    report: &(dyn Fn(usize) + Sync),
) -> Built {
    let n = items.len();
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    let (mut clo, mut chi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for it in items.iter() {
        lo = lo.min(it.lo);
        hi = hi.max(it.hi);
        let c = it.centroid();
        clo = clo.min(c);
        chi = chi.max(c);
    }
    if n == 1 || depth + 1 >= MAX_DEPTH {
        return leaf(lo, hi, first, n, report);
    }
    let extent = chi - clo;
    let axis = extent.max_position();
    let mid = if extent[axis] > 0.0 {
        match sah_split(items, lo, hi, clo, extent) {
            Some((axis, cut)) => {
                let bucket = |it: &Item| bucket_of(it.centroid()[axis], clo[axis], extent[axis]);
                partition(items, |it| bucket(it) < cut)
            }
            None => return leaf(lo, hi, first, n, report),
        }
    } else if n <= MAX_LEAF {
        return leaf(lo, hi, first, n, report);
    } else {
        // Coincident centroids: split by count.
        n / 2
    };
    let mid = if mid == 0 || mid == n { n / 2 } else { mid };
    let (left, right) = items.split_at_mut(mid);
    let (l, r) = if n > PARALLEL_ABOVE {
        rayon::join(
            || subtree(left, first, depth + 1, report),
            || subtree(right, first + mid, depth + 1, report),
        )
    } else {
        (
            subtree(left, first, depth + 1, report),
            subtree(right, first + mid, depth + 1, report),
        )
    };
    let mut out = Vec::with_capacity(1 + l.len() + r.len());
    out.push(Node {
        lo,
        hi,
        offset: 1 + l.len() as u32,
        count: 0,
        axis: axis_of_split(&l, &r),
    });
    out.extend(l);
    out.extend(r);
    out
}

/// The axis along which the children's boxes are farthest apart: the one
/// ordered traversal reads the ray's sign on.
fn axis_of_split(l: &Built, r: &Built) -> u8 {
    let cl = (l[0].lo + l[0].hi) * 0.5;
    let cr = (r[0].lo + r[0].hi) * 0.5;
    (cr - cl).abs().max_position() as u8
}

fn bucket_of(c: f64, lo: f64, extent: f64) -> usize {
    (((c - lo) / extent * BUCKETS as f64) as usize).min(BUCKETS - 1)
}

/// The cheapest bucket boundary over all three axes: `(axis, cut)` puts
/// buckets `< cut` on the left; `None` when a leaf is cheaper.
fn sah_split(
    items: &[Item],
    lo: DVec3,
    hi: DVec3,
    clo: DVec3,
    extent: DVec3,
) -> Option<(usize, usize)> {
    let n = items.len();
    let mut best: Option<(f64, usize, usize)> = None;
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let mut count = [0usize; BUCKETS];
        let mut blo = [DVec3::INFINITY; BUCKETS];
        let mut bhi = [DVec3::NEG_INFINITY; BUCKETS];
        for it in items {
            let b = bucket_of(it.centroid()[axis], clo[axis], extent[axis]);
            count[b] += 1;
            blo[b] = blo[b].min(it.lo);
            bhi[b] = bhi[b].max(it.hi);
        }
        // Costs of the left sides, then sweep from the right.
        let mut left_cost = [0.0; BUCKETS];
        let (mut l_lo, mut l_hi, mut l_n) = (DVec3::INFINITY, DVec3::NEG_INFINITY, 0);
        for b in 0..BUCKETS - 1 {
            l_lo = l_lo.min(blo[b]);
            l_hi = l_hi.max(bhi[b]);
            l_n += count[b];
            left_cost[b] = l_n as f64 * half_area(l_lo, l_hi);
        }
        let (mut r_lo, mut r_hi, mut r_n) = (DVec3::INFINITY, DVec3::NEG_INFINITY, 0);
        for b in (1..BUCKETS).rev() {
            r_lo = r_lo.min(blo[b]);
            r_hi = r_hi.max(bhi[b]);
            r_n += count[b];
            if r_n == 0 || r_n == n {
                continue;
            }
            let cost = left_cost[b - 1] + r_n as f64 * half_area(r_lo, r_hi);
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, b));
            }
        }
    }
    let (cost, axis, cut) = best?;
    let area = half_area(lo, hi);
    let split_cost = TRAVERSAL_COST + if area > 0.0 { cost / area } else { 0.0 };
    if n <= MAX_LEAF && split_cost >= n as f64 {
        return None;
    }
    Some((axis, cut))
}

/// Moves the items for which `left` holds to the front; their count.
fn partition(items: &mut [Item], left: impl Fn(&Item) -> bool) -> usize {
    let mut k = 0;
    for j in 0..items.len() {
        if left(&items[j]) {
            items.swap(k, j);
            k += 1;
        }
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator for test boxes.
    fn boxes(n: usize, seed: u64) -> Vec<(DVec3, DVec3)> {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let c = DVec3::new(next(), next(), next()) * 100.0;
                let h = DVec3::new(next(), next(), next());
                (c - h, c + h)
            })
            .collect()
    }

    fn contains(outer: &Node, lo: DVec3, hi: DVec3) -> bool {
        outer.lo.cmple(lo).all() && outer.hi.cmpge(hi).all()
    }

    /// Walks the tree checking boxes nest; returns the leaves' primitive
    /// ranges and the deepest level.
    fn walk(
        b: &Bvh,
        boxes: &[(DVec3, DVec3)],
        k: usize,
        depth: usize,
        seen: &mut Vec<u32>,
    ) -> usize {
        let n = &b.nodes[k];
        if n.count > 0 {
            let range = n.offset as usize..(n.offset + n.count) as usize;
            for &p in &b.order[range] {
                let (lo, hi) = boxes[p as usize];
                assert!(contains(n, lo, hi), "leaf {k} does not hold primitive {p}");
                seen.push(p);
            }
            return depth;
        }
        let (a, c) = (k + 1, n.offset as usize);
        for child in [a, c] {
            assert!(
                child > k && child < b.nodes.len(),
                "node {k}: child {child}"
            );
            let ch = &b.nodes[child];
            assert!(contains(n, ch.lo, ch.hi), "node {child} sticks out of {k}");
        }
        walk(b, boxes, a, depth + 1, seen).max(walk(b, boxes, c, depth + 1, seen))
    }

    #[test]
    fn every_primitive_is_in_exactly_one_leaf_and_boxes_nest() {
        for n in [1, 2, 3, 5, 17, 1000, 20000] {
            let bx = boxes(n, n as u64);
            let b = build(&bx, &|_, _| {});
            let mut seen = Vec::new();
            let depth = walk(&b, &bx, 0, 0, &mut seen);
            seen.sort_unstable();
            assert_eq!(seen, (0..n as u32).collect::<Vec<_>>(), "n = {n}");
            assert!(depth < MAX_DEPTH, "depth {depth}");
            // A binary tree with n >= 1 leaves has 2 leaves - 1 nodes, and
            // no more leaves than primitives.
            let leaves = b.nodes.iter().filter(|x| x.count > 0).count();
            assert_eq!(b.nodes.len(), 2 * leaves - 1, "n = {n}");
            assert!(leaves <= n);
            if n >= 1000 {
                // Leaves are small: on average well under the maximum.
                assert!(leaves * MAX_LEAF >= n, "n = {n}: {leaves} leaves");
                assert!(b.nodes.iter().all(|x| x.count as usize <= MAX_LEAF));
            }
        }
    }

    #[test]
    fn coincident_boxes_still_make_a_bounded_tree() {
        let bx = vec![(DVec3::ZERO, DVec3::ONE); 10000];
        let b = build(&bx, &|_, _| {});
        let mut seen = Vec::new();
        let depth = walk(&b, &bx, 0, 0, &mut seen);
        assert_eq!(seen.len(), 10000);
        assert!(depth < MAX_DEPTH);
    }

    #[test]
    fn the_build_is_deterministic_across_thread_schedules() {
        let bx = boxes(50000, 7);
        let a = build(&bx, &|_, _| {});
        let b = build(&bx, &|_, _| {});
        assert_eq!(a, b);
    }
}

//! A binary BVH built with the binned surface-area heuristic and laid out depth first: a node's
//! left child follows it in the array, and an inner node stores the index of its right child.
//! Primitives are referred to through `order`, which the scene uses to store them leaf by leaf.

use crate::math::{Aabb, Vec3, Vec4};
use rayon::prelude::*;
use std::mem::MaybeUninit;

/// 32 bytes: two per cache line.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Node {
    /// Box minimum.
    pub min: [f32; 3],
    /// Inner node: index of the right child. Leaf: index of the first primitive.
    pub offset: u32,
    /// Box maximum.
    pub max: [f32; 3],
    /// Number of primitives; 0 for an inner node.
    pub count: u32,
}

impl Node {
    /// The node's box.
    pub fn aabb(&self) -> Aabb {
        Aabb::new(Vec3::from(self.min), Vec3::from(self.max))
    }

    /// Whether it is a leaf (`count > 0`).
    #[inline]
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// A binary BVH over primitive boxes.
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    /// The nodes, depth first; the root is node 0.
    pub nodes: Vec<Node>,
    /// `order[i]` is the index, among the boxes the BVH was built from, of the `i`-th primitive
    /// in leaf order.
    pub order: Vec<u32>,
}

/// Figures `--stats` prints about a BVH.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhStats {
    /// Nodes in all.
    pub nodes: usize,
    /// Leaves.
    pub leaves: usize,
    /// Levels below the root, the deepest leaf's.
    pub max_depth: usize,
    /// Mean primitives a leaf.
    pub mean_leaf_size: f64,
    /// Most primitives in a leaf.
    pub max_leaf_size: usize,
    /// The SAH cost of the tree relative to the root area, with the costs used to build it.
    pub sah_cost: f64,
}

impl BvhStats {
    pub(crate) fn new(
        nodes: usize,
        leaves: usize,
        prims: usize,
        max_leaf_size: usize,
        max_depth: usize,
        sah_cost: f64,
    ) -> Self {
        BvhStats {
            nodes,
            leaves,
            max_depth,
            mean_leaf_size: if leaves > 0 {
                prims as f64 / leaves as f64
            } else {
                0.0
            },
            max_leaf_size,
            sah_cost,
        }
    }
}

const BINS: usize = 16;
const MAX_LEAF: usize = 8;

/// How leaves are costed and bounded. Primitives intersected `width` at a time (SIMD) cost by
/// the group of `width`, so the SAH prefers leaves that fill whole groups.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LeafPolicy {
    /// Largest leaf the SAH may choose (a leaf can only be bigger when its primitives cannot be
    /// told apart).
    pub max: usize,
    /// How many primitives the SAH counts as one (4: a leaf of up to four costs one test).
    pub width: usize,
}

impl LeafPolicy {
    /// One primitive at a time, leaves of up to four.
    pub const SCALAR: LeafPolicy = LeafPolicy {
        max: MAX_LEAF,
        width: 1,
    };

    #[inline(always)]
    fn groups(&self, n: u32) -> f32 {
        let w = self.width.max(1) as u32;
        // A shift for the usual power-of-two widths: an integer division in the SAH sweep's
        // inner loop measured a fifth of the build.
        if w.is_power_of_two() {
            ((n + (w - 1)) >> w.trailing_zeros()) as f32
        } else {
            n.div_ceil(w) as f32
        }
    }
}
pub(crate) const TRAVERSAL_COST: f32 = 1.0;
pub(crate) const INTERSECT_COST: f32 = 1.0;
/// Below this many primitives a subtree is built on the current thread.
const PARALLEL_THRESHOLD: usize = 16 * 1024;
/// Deepest tree `validate` accepts (the 4-wide traversal's stack is sized from it).
const STACK_SIZE: usize = 64;
/// Past this depth, nodes are split at the object median, which bounds the depth of any tree
/// (even over pathological inputs) by this plus log2 of the primitive count, within the stack.
const MEDIAN_DEPTH: usize = 32;

/// A primitive's box during the build, 32 bytes: the primitive's index rides in the `w` lane of
/// `min`, so that the box stays two SIMD registers. The index is stored with bit 30 set, which
/// keeps that lane a normal float (a denormal would slow the SIMD arithmetic on it); indices
/// thus stay below 2^30, far more primitives than fit in memory.
#[derive(Clone, Copy)]
struct PrimRef {
    min: Vec4,
    max: Vec4,
}

impl PrimRef {
    fn new(b: &Aabb, index: u32) -> Self {
        // An empty box becomes a point at the origin: it is then a valid (if useless) leaf entry.
        let (lo, hi) = if b.is_empty() {
            (Vec3::ZERO, Vec3::ZERO)
        } else {
            (b.min, b.max)
        };
        PrimRef {
            min: lo.extend(f32::from_bits(index | INDEX_TAG)),
            max: hi.extend(0.0),
        }
    }

    #[inline(always)]
    fn index(&self) -> u32 {
        self.min.w.to_bits() & !INDEX_TAG
    }

    /// Its box.
    #[inline(always)]
    fn bounds(&self) -> Bounds4 {
        Bounds4 {
            min: self.min,
            max: self.max,
        }
    }

    /// Twice the centroid (the factor of 2 cancels in every use).
    #[inline(always)]
    fn center2(&self) -> Vec4 {
        (self.min + self.max) * Vec4::new(1.0, 1.0, 1.0, 0.0)
    }
}

const INDEX_TAG: u32 = 1 << 30;

/// Box bounds as SIMD vectors (`w` unused).
#[derive(Clone, Copy)]
struct Bounds4 {
    min: Vec4,
    max: Vec4,
}

impl Bounds4 {
    const EMPTY: Bounds4 = Bounds4 {
        min: Vec4::splat(f32::INFINITY),
        max: Vec4::splat(f32::NEG_INFINITY),
    };

    #[inline(always)]
    fn grow_box(&mut self, r: &PrimRef) {
        self.min = self.min.min(r.min);
        self.max = self.max.max(r.max);
    }

    #[inline(always)]
    fn grow_point(&mut self, p: Vec4) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    #[inline(always)]
    fn union(self, o: Bounds4) -> Bounds4 {
        Bounds4 {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    #[inline(always)]
    fn half_area(&self) -> f32 {
        let e = (self.max - self.min).truncate();
        if e.x < 0.0 {
            return 0.0;
        }
        e.x * e.y + e.y * e.z + e.z * e.x
    }

    fn aabb(&self) -> Aabb {
        Aabb::new(self.min.truncate(), self.max.truncate())
    }

    fn of(refs: &[PrimRef]) -> (Bounds4, Bounds4) {
        let mut b = Bounds4::EMPTY;
        let mut c = Bounds4::EMPTY;
        for r in refs {
            b.grow_box(r);
            c.grow_point(r.center2());
        }
        (b, c)
    }
}

impl Bvh {
    /// Builds the tree over the given primitive boxes. Empty boxes are allowed and never hit.
    pub fn build(boxes: &[Aabb]) -> Bvh {
        Self::build_with(boxes, LeafPolicy::SCALAR)
    }

    /// Builds the tree with a given leaf policy.
    pub fn build_with(boxes: &[Aabb], policy: LeafPolicy) -> Bvh {
        assert!(
            boxes.len() < INDEX_TAG as usize,
            "too many primitives for one BVH"
        );
        let mut refs: Vec<PrimRef> = boxes
            .iter()
            .enumerate()
            .map(|(i, b)| PrimRef::new(b, i as u32))
            .collect();
        if refs.is_empty() {
            return Bvh::default();
        }
        let (bounds, cbounds) = Bounds4::of(&refs);
        let nodes = build_nodes(&mut refs, bounds, cbounds, policy);
        Bvh {
            nodes,
            order: refs.iter().map(PrimRef::index).collect(),
        }
    }

    /// The box around every primitive.
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, Node::aabb)
    }

    /// Checks the tree's invariants: every primitive in exactly one leaf, children inside their
    /// parent's box, primitives inside their leaf's box, links in range. Returns what is wrong.
    pub fn validate(&self, boxes: &[Aabb]) -> Result<(), String> {
        if boxes.is_empty() {
            return if self.nodes.is_empty() {
                Ok(())
            } else {
                Err("nodes without primitives".into())
            };
        }
        if self.order.len() != boxes.len() {
            return Err(format!(
                "order has {} entries for {} boxes",
                self.order.len(),
                boxes.len()
            ));
        }
        let mut seen = vec![false; boxes.len()];
        for &o in &self.order {
            let o = o as usize;
            if o >= boxes.len() || seen[o] {
                return Err(format!("primitive {o} missing or repeated in order"));
            }
            seen[o] = true;
        }
        let mut covered = vec![false; boxes.len()];
        let mut visited = 0usize;
        let mut stack = vec![(0usize, 0usize)];
        while let Some((i, depth)) = stack.pop() {
            visited += 1;
            if visited > self.nodes.len() || depth > STACK_SIZE {
                return Err("cycle or depth beyond the traversal stack".into());
            }
            let node = self.nodes.get(i).ok_or(format!("node {i} out of range"))?;
            let b = node.aabb();
            if node.is_leaf() {
                let (first, count) = (node.offset as usize, node.count as usize);
                if first + count > self.order.len() {
                    return Err(format!("leaf {i} range out of bounds"));
                }
                for p in first..first + count {
                    if covered[p] {
                        return Err(format!("primitive slot {p} in two leaves"));
                    }
                    covered[p] = true;
                    let pb = boxes[self.order[p] as usize];
                    if !pb.is_empty() && !b.contains_box(&pb) {
                        return Err(format!("leaf {i} does not contain primitive {p}"));
                    }
                }
            } else {
                let (l, r) = (i + 1, node.offset as usize);
                for c in [l, r] {
                    let cb = self.nodes.get(c).ok_or(format!("child {c} out of range"))?;
                    if c <= i {
                        return Err(format!("child {c} of {i} does not come after it"));
                    }
                    if !cb.aabb().is_empty() && !b.contains_box(&cb.aabb()) {
                        return Err(format!("node {i} does not contain child {c}"));
                    }
                    stack.push((c, depth + 1));
                }
            }
        }
        if visited != self.nodes.len() {
            return Err(format!("{} nodes unreachable", self.nodes.len() - visited));
        }
        if let Some(p) = covered.iter().position(|c| !c) {
            return Err(format!("primitive slot {p} in no leaf"));
        }
        Ok(())
    }

    /// The tree's figures.
    pub fn stats(&self) -> BvhStats {
        let mut leaves = 0;
        let mut prims = 0;
        let mut max_leaf = 0;
        let mut max_depth = 0;
        let mut cost = 0.0f64;
        let root_area = f64::from(self.bounds().half_area()).max(f64::MIN_POSITIVE);
        let mut stack = vec![(0usize, 1usize)];
        if self.nodes.is_empty() {
            stack.clear();
        }
        while let Some((i, depth)) = stack.pop() {
            let n = &self.nodes[i];
            let area = f64::from(n.aabb().half_area()) / root_area;
            max_depth = max_depth.max(depth);
            if n.is_leaf() {
                leaves += 1;
                prims += n.count as usize;
                max_leaf = max_leaf.max(n.count as usize);
                cost += area * f64::from(n.count) * f64::from(INTERSECT_COST);
            } else {
                cost += area * f64::from(TRAVERSAL_COST);
                stack.push((i + 1, depth + 1));
                stack.push((n.offset as usize, depth + 1));
            }
        }
        BvhStats::new(self.nodes.len(), leaves, prims, max_leaf, max_depth, cost)
    }
}

fn leaf_node(bounds: Bounds4, first: usize, count: usize) -> Node {
    let b = bounds.aabb();
    Node {
        min: b.min.into(),
        offset: first as u32,
        max: b.max.into(),
        count: count as u32,
    }
}

/// Below this many primitives a node is binned on one thread.
const PARALLEL_BINNING: usize = 64 * 1024;

/// Per-axis bins: their boxes and primitive counts.
#[derive(Clone, Copy)]
struct Bins {
    bounds: [[Bounds4; BINS]; 3],
    count: [[u32; BINS]; 3],
}

impl Default for Bins {
    fn default() -> Self {
        Bins {
            bounds: [[Bounds4::EMPTY; BINS]; 3],
            count: [[0; BINS]; 3],
        }
    }
}

impl Bins {
    fn merge(mut self, o: Bins) -> Bins {
        self.add(&o);
        self
    }

    /// Adds the other bins' boxes and counts into these, in place.
    fn add(&mut self, o: &Bins) {
        for axis in 0..3 {
            for i in 0..BINS {
                self.bounds[axis][i] = self.bounds[axis][i].union(o.bounds[axis][i]);
                self.count[axis][i] += o.count[axis][i];
            }
        }
    }
}

/// A split of a node's primitives: `refs[..mid]` go left. The children's boxes and centroid
/// boxes come with it, so the children need not pass over their primitives again.
struct Split {
    mid: usize,
    left: (Bounds4, Bounds4),
    right: (Bounds4, Bounds4),
}

/// A subtree built on its own: either a run of nodes laid out depth first from index 0, or
/// (near the root, where subtrees are built in parallel) an inner node over two such pieces.
/// Pieces are laid out into the one node array once, at the end, so that no node is copied
/// more than once whatever the depth of the parallel part.
enum Piece {
    Flat(Vec<Node>),
    Split {
        node: Node,
        left: Box<Piece>,
        right: Box<Piece>,
        len: usize,
    },
}

impl Piece {
    fn len(&self) -> usize {
        match self {
            Piece::Flat(v) => v.len(),
            Piece::Split { len, .. } => *len,
        }
    }

    /// Writes the piece into `out` (exactly its length, every slot written), which starts at
    /// node index `base`.
    fn write(self, out: &mut [MaybeUninit<Node>], base: usize) {
        match self {
            Piece::Flat(v) => {
                for (o, mut n) in out.iter_mut().zip(v) {
                    if !n.is_leaf() {
                        n.offset += base as u32;
                    }
                    o.write(n);
                }
            }
            Piece::Split {
                mut node,
                left,
                right,
                ..
            } => {
                let (head, rest) = out.split_at_mut(1);
                let (l, r) = rest.split_at_mut(left.len());
                node.offset = (base + 1 + left.len()) as u32;
                head[0].write(node);
                let right_base = base + 1 + left.len();
                rayon::join(|| left.write(l, base + 1), || right.write(r, right_base));
            }
        }
    }
}

/// Builds the tree over `refs` (with box `bounds` and centroid box `cbounds`): the nodes,
/// depth first.
fn build_nodes(
    refs: &mut [PrimRef],
    bounds: Bounds4,
    cbounds: Bounds4,
    policy: LeafPolicy,
) -> Vec<Node> {
    let root = Subtree {
        refs,
        bounds,
        cbounds,
        first: 0,
        depth: 0,
    };
    let piece = build_piece(root, policy);
    if let Piece::Flat(v) = piece {
        return v;
    }
    // Fresh memory, first touched (and so paged in) by the parallel writes.
    let len = piece.len();
    let mut nodes = Vec::with_capacity(len);
    piece.write(&mut nodes.spare_capacity_mut()[..len], 0);
    // SAFETY: `write` wrote every one of the first `len` slots: a piece's length is the sum of
    // its parts', and each part writes exactly its own slots.
    unsafe { nodes.set_len(len) };
    nodes
}

/// The primitives of one subtree under construction: their references, which start at
/// primitive slot `first`, their box and their centroids' box, and the subtree's depth.
struct Subtree<'r> {
    refs: &'r mut [PrimRef],
    bounds: Bounds4,
    cbounds: Bounds4,
    first: usize,
    depth: usize,
}

impl<'r> Subtree<'r> {
    /// Splits it, or `None` when a leaf is better: the SAH's split, or past `MEDIAN_DEPTH` the
    /// object median's. The children's references are partitioned in place.
    fn split(self, policy: LeafPolicy) -> Result<[Subtree<'r>; 2], Subtree<'r>> {
        let split = if self.depth < MEDIAN_DEPTH {
            let lone = self.depth < LONE_DEPTH;
            sah_split(self.refs, &self.bounds, &self.cbounds, policy, lone)
        } else {
            median_split(self.refs, &self.cbounds)
        };
        let Some(split) = split else {
            return Err(self);
        };
        let (left, right) = self.refs.split_at_mut(split.mid);
        let child = |refs, (bounds, cbounds), first| Subtree {
            refs,
            bounds,
            cbounds,
            first,
            depth: self.depth + 1,
        };
        Ok([
            child(left, split.left, self.first),
            child(right, split.right, self.first + split.mid),
        ])
    }

    fn leaf(&self) -> Node {
        leaf_node(self.bounds, self.first, self.refs.len())
    }
}

/// The subtree as a piece: built in parallel halves while it is large.
fn build_piece(t: Subtree, policy: LeafPolicy) -> Piece {
    let n = t.refs.len();
    if n < PARALLEL_THRESHOLD {
        // At most 2n - 1 nodes: reserved once, so the run is never moved while it grows.
        let mut nodes = Vec::with_capacity(2 * n);
        build_into(t, policy, &mut nodes);
        return Piece::Flat(nodes);
    }
    let bounds = t.bounds;
    let [left, right] = match t.split(policy) {
        Ok(children) => children,
        Err(t) => return Piece::Flat(vec![t.leaf()]),
    };
    let (l, r) = rayon::join(|| build_piece(left, policy), || build_piece(right, policy));
    Piece::Split {
        node: leaf_node(bounds, 0, 0),
        len: 1 + l.len() + r.len(),
        left: Box::new(l),
        right: Box::new(r),
    }
}

/// Builds the subtree on this thread and appends its nodes, depth first, to `nodes`.
fn build_into(t: Subtree, policy: LeafPolicy, nodes: &mut Vec<Node>) {
    if t.refs.len() <= 1 {
        nodes.push(t.leaf());
        return;
    }
    let bounds = t.bounds;
    let [left, right] = match t.split(policy) {
        Ok(children) => children,
        Err(t) => return nodes.push(t.leaf()),
    };
    let me = nodes.len();
    nodes.push(leaf_node(bounds, 0, 0));
    build_into(left, policy, nodes);
    nodes[me].offset = nodes.len() as u32;
    build_into(right, policy, nodes);
}

/// Chooses a split with binned SAH over all three axes (one pass over the primitives fills the
/// bins of every axis) and partitions `refs` around it. `None` when a leaf is cheaper.
fn sah_split(
    refs: &mut [PrimRef],
    bounds: &Bounds4,
    cbounds: &Bounds4,
    policy: LeafPolicy,
    lone: bool,
) -> Option<Split> {
    let n = refs.len();
    // A leaf that costs no more than one traversal step is never split: a split costs that
    // step plus its children's (non-negative) share. With four triangles a test, that is every
    // node of four or fewer, nearly half the calls (the leaves) and each a full binning and
    // sweep; the lone split is only looked for in much bigger nodes.
    if n <= policy.max && INTERSECT_COST * policy.groups(n as u32) <= TRAVERSAL_COST {
        return None;
    }
    let extent = cbounds.max - cbounds.min;
    let lo = cbounds.min;
    // Small nodes get fewer bins: clearing and sweeping 3 x 16 bins would cost more than
    // binning their few primitives.
    let bins = (2 * n).clamp(4, BINS);
    let top = bins as f32 - 1.0;
    let safe = |e: f32| if e > 0.0 { bins as f32 / e } else { 0.0 };
    let scale = Vec4::new(safe(extent.x), safe(extent.y), safe(extent.z), 0.0);
    // A bin index by rounding (adding 2^23 leaves the rounded integer in the low mantissa bits),
    // which vectorises where a truncating float-to-int conversion per lane does not. Any
    // monotone mapping serves, as long as binning and partitioning use the same one.
    const MAGIC: f32 = 8_388_608.0;
    let bin_of = |r: &PrimRef| {
        let f =
            ((r.center2() - lo) * scale).clamp(Vec4::ZERO, Vec4::splat(top)) + Vec4::splat(MAGIC);
        let b = f.to_array().map(|x| (x.to_bits() & 0xFF) as usize);
        [b[0], b[1], b[2]]
    };
    let bin_on = |r: &PrimRef, axis: usize| {
        let f = ((r.center2()[axis] - lo[axis]) * scale[axis]).clamp(0.0, top) + MAGIC;
        (f.to_bits() & 0xFF) as usize
    };
    let fill_one = |refs: &[PrimRef], bins: &mut Bins| {
        for r in refs {
            for (axis, b) in bin_of(r).into_iter().enumerate() {
                bins.bounds[axis][b].grow_box(r);
                bins.count[axis][b] += 1;
            }
        }
    };
    // Two sets of bins filled alternately, merged at the end: consecutive primitives often
    // fall in the same bin, and one set would make each update wait for the last.
    let fill = |refs: &[PrimRef], bins: &mut Bins| {
        if refs.len() < 256 {
            return fill_one(refs, bins);
        }
        let mut other = Bins::default();
        let pairs = refs.chunks_exact(2);
        let rest = pairs.remainder();
        for p in pairs {
            let (a, b) = (bin_of(&p[0]), bin_of(&p[1]));
            for axis in 0..3 {
                bins.bounds[axis][a[axis]].grow_box(&p[0]);
                bins.count[axis][a[axis]] += 1;
                other.bounds[axis][b[axis]].grow_box(&p[1]);
                other.count[axis][b[axis]] += 1;
            }
        }
        fill_one(rest, bins);
        bins.add(&other);
    };
    // Near the root, nodes are big and the other threads idle: bin chunks in parallel. The bins
    // are filled in place (they are 1.7 KB: returning them by value showed in the profile).
    let mut all = Bins::default();
    if n >= PARALLEL_BINNING {
        all = refs
            .par_chunks(PARALLEL_BINNING / 4)
            .map(|c| {
                let mut b = Bins::default();
                fill(c, &mut b);
                b
            })
            .reduce(Bins::default, Bins::merge);
    } else {
        fill(refs, &mut all);
    }
    let bin_box = &all.bounds;
    let Some((cost, axis, bin)) = cheapest_split(&all, bins, n as u32, extent, policy) else {
        // All centroids coincide: split by count if the leaf would be too big.
        return (n > policy.max).then(|| split_at(refs, n / 2));
    };
    let area = bounds.half_area().max(f32::MIN_POSITIVE);
    if lone {
        if let Some(split) = lone_split(refs, area, cost, policy) {
            return Some(split);
        }
    }
    let split_cost = TRAVERSAL_COST + INTERSECT_COST * cost / area;
    if split_cost >= INTERSECT_COST * policy.groups(n as u32) && n <= policy.max {
        return None;
    }
    // Partition, growing the children's centroid boxes on the way; their boxes are the bins'.
    let (mut lc, mut rc) = (Bounds4::EMPTY, Bounds4::EMPTY);
    let mut i = 0;
    for j in 0..n {
        let c = refs[j].center2();
        if bin_on(&refs[j], axis) < bin {
            lc.grow_point(c);
            refs.swap(i, j);
            i += 1;
        } else {
            rc.grow_point(c);
        }
    }
    let lb = bin_box[axis][..bin]
        .iter()
        .fold(Bounds4::EMPTY, |a, b| a.union(*b));
    let rb = bin_box[axis][bin..]
        .iter()
        .fold(Bounds4::EMPTY, |a, b| a.union(*b));
    Some(Split {
        mid: i,
        left: (lb, lc),
        right: (rb, rc),
    })
}

/// The cheapest binned split of `n` primitives in the first `bins` bins of each axis along
/// which the centroids spread (`extent`): (cost, axis, bin), the split between bins `bin - 1`
/// and `bin`, the first of equal costs in axis order and then in bin order; `None` when no
/// split leaves both sides a primitive. Only the splits just past a bin that holds something
/// are costed: a split past an empty bin has the same two sides as the split before it, so the
/// same cost, and the earlier one wins the tie (or both have an empty side). So the choice is
/// the one costing every split gives (`tests::cheapest_split_is_every_splits_cheapest`), and
/// the sweeps visit only the full bins: most of a small node's bins are empty (the 1M-triangle
/// terrain's build ran 16% fewer instructions for it).
fn cheapest_split(
    all: &Bins,
    bins: usize,
    n: u32,
    extent: Vec4,
    policy: LeafPolicy,
) -> Option<(f32, usize, usize)> {
    let mut best: Option<(f32, usize, usize)> = None;
    for axis in 0..3 {
        if !(extent[axis] > 0.0) {
            continue;
        }
        let (boxes, counts) = (&all.bounds[axis], &all.count[axis]);
        let full = (0..bins).fold(0u32, |m, i| m | u32::from(counts[i] != 0) << i);
        // `right_area[k]` for a full bin k: the half area of bins k.. together.
        let mut right_area = [0.0f32; BINS];
        let mut acc = Bounds4::EMPTY;
        let mut above = full;
        while above != 0 {
            let k = 31 - above.leading_zeros() as usize;
            above &= !(1 << k);
            acc = acc.union(boxes[k]);
            right_area[k] = acc.half_area();
        }
        let mut left = Bounds4::EMPTY;
        let mut left_n = 0u32;
        let mut below = full;
        while below != 0 {
            let j = below.trailing_zeros() as usize;
            below &= below - 1;
            let i = j + 1;
            if i >= bins {
                break;
            }
            left = left.union(boxes[j]);
            left_n += counts[j];
            let right_n = n - left_n;
            if right_n == 0 {
                break;
            }
            // The right side's box is that of the first full bin from `i` on.
            let k = i + (full >> i).trailing_zeros() as usize;
            let cost =
                left.half_area() * policy.groups(left_n) + right_area[k] * policy.groups(right_n);
            if best.is_none_or(|(b, ..)| cost < b) {
                best = Some((cost, axis, i));
            }
        }
    }
    best
}

/// The split that sets the largest primitive apart from the rest, where it is cheaper by the
/// SAH than `best` (the binned split's cost, in the same units): a ground plane's huge face
/// under a detailed model, whose centroid lies among the model's, would otherwise inflate
/// one side of every binned split. Taken in nodes of more than `LONE_MIN` primitives whose
/// largest is at least a quarter of the node's area; it partitions `refs` with it first.
/// (hw3/dragon: 0.97–0.98x the time in three paired series, the same image.)
fn lone_split(refs: &mut [PrimRef], area: f32, best: f32, policy: LeafPolicy) -> Option<Split> {
    let n = refs.len();
    if n <= LONE_MIN {
        return None;
    }
    let (big, big_area) = refs
        .iter()
        .map(|r| r.bounds().half_area())
        .enumerate()
        .fold((0, 0.0f32), |a, (i, x)| if x > a.1 { (i, x) } else { a });
    if big_area < 0.25 * area {
        return None;
    }
    let mut rest = Bounds4::EMPTY;
    for (i, r) in refs.iter().enumerate() {
        if i != big {
            rest.grow_box(r);
        }
    }
    let cost = big_area * policy.groups(1) + rest.half_area() * policy.groups(n as u32 - 1);
    if cost >= best {
        return None;
    }
    refs.swap(0, big);
    Some(split_at(refs, 1))
}

/// Nodes this close to the root look for a primitive to set apart (`lone_split`): a huge one
/// is found at the top, and the scan stays a few passes over the primitives in all.
const LONE_DEPTH: usize = 4;
/// Nodes of at most this many primitives never set one apart: in a small scene (the Cornell
/// box's walls are each a third of the room's area) the binned split already serves.
const LONE_MIN: usize = 64;

/// Splits at `mid` as the primitives lie, working out both sides' boxes.
fn split_at(refs: &mut [PrimRef], mid: usize) -> Split {
    let (l, r) = refs.split_at(mid);
    Split {
        mid,
        left: Bounds4::of(l),
        right: Bounds4::of(r),
    }
}

/// Splits at the median centroid along the widest axis, or `None` for a small enough leaf.
fn median_split(refs: &mut [PrimRef], cbounds: &Bounds4) -> Option<Split> {
    let n = refs.len();
    if n <= 2 {
        return None;
    }
    let axis = (cbounds.max - cbounds.min).truncate().max_position();
    let mid = n / 2;
    refs.select_nth_unstable_by(mid, |a, b| a.center2()[axis].total_cmp(&b.center2()[axis]));
    Some(split_at(refs, mid))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// A small deterministic generator for test data.
    /// Boxes of random spheres.
    fn boxes(n: usize, seed: u64) -> Vec<Aabb> {
        let mut g = Rng::new(seed);
        (0..n)
            .map(|_| {
                let (c, r) = (g.vec3() * 20.0 - 10.0, 0.05 + g.uniform() * 0.5);
                Aabb::new(c - r, c + r)
            })
            .collect()
    }

    #[test]
    fn random_inputs_build_valid_trees() {
        for (n, seed) in [(1, 1), (2, 2), (7, 3), (100, 4), (3000, 5), (40_000, 6)] {
            let b = boxes(n, seed);
            for policy in [LeafPolicy::SCALAR, LeafPolicy { max: 4, width: 4 }] {
                let bvh = Bvh::build_with(&b, policy);
                bvh.validate(&b).unwrap();
                assert!(bvh.stats().max_leaf_size <= policy.max, "n={n}");
            }
        }
    }

    /// The cost of the split of `all` between bins `i - 1` and `i` of `axis`, as `sah_split`
    /// first costed every split; `None` where a side is empty.
    fn split_cost(
        all: &Bins,
        n: u32,
        (axis, i): (usize, usize),
        bins: usize,
        policy: LeafPolicy,
    ) -> Option<f32> {
        let (mut left, mut right) = (Bounds4::EMPTY, Bounds4::EMPTY);
        for k in 0..i {
            left = left.union(all.bounds[axis][k]);
        }
        for k in (i..bins).rev() {
            right = right.union(all.bounds[axis][k]);
        }
        let left_n: u32 = all.count[axis][..i].iter().sum();
        let right_n = n - left_n;
        (left_n != 0 && right_n != 0).then(|| {
            left.half_area() * policy.groups(left_n) + right.half_area() * policy.groups(right_n)
        })
    }

    #[test]
    fn cheapest_split_is_every_splits_cheapest() {
        // Bins as `sah_split` fills them, from primitives bunched into a few bins of each axis
        // (so that many bins are empty), some axes flat; boxes on a coarse grid, so that equal
        // costs come up and the tie rule (first in axis order, then bin order) is tested.
        let mut g = Rng::new(17);
        let (mut ties, mut cases) = (0, 0);
        for _ in 0..20_000 {
            let n = 1 + g.below(40) as u32;
            let bins = (2 * n as usize).clamp(4, BINS);
            let mut all = Bins::default();
            let spread = 1 + g.below(bins as u64) as usize;
            let first: [usize; 3] = std::array::from_fn(|_| g.below(bins as u64) as usize);
            for _ in 0..n {
                let lo = Vec3::new(g.below(4) as f32, g.below(4) as f32, g.below(4) as f32);
                let size = Vec3::new(1.0 + g.below(2) as f32, 1.0, 1.0 + g.below(3) as f32);
                let r = PrimRef::new(&Aabb::new(lo, lo + size), 0);
                for (axis, &start) in first.iter().enumerate() {
                    let b = (start + g.below(spread as u64) as usize) % bins;
                    all.bounds[axis][b].grow_box(&r);
                    all.count[axis][b] += 1;
                }
            }
            let extent = Vec4::new(
                g.below(5).min(1) as f32,
                g.below(5).min(1) as f32,
                g.below(5).min(1) as f32,
                0.0,
            );
            for policy in [LeafPolicy::SCALAR, LeafPolicy { max: 4, width: 4 }] {
                let splits = (0..3)
                    .filter(|&axis| extent[axis] > 0.0)
                    .flat_map(|axis| (1..bins).map(move |i| (axis, i)));
                // The first of the cheapest, every split costed.
                let mut want: Option<(f32, usize, usize)> = None;
                for at in splits.clone() {
                    if let Some(c) = split_cost(&all, n, at, bins, policy) {
                        if want.is_none_or(|(b, ..)| c < b) {
                            want = Some((c, at.0, at.1));
                        }
                    }
                }
                let got = cheapest_split(&all, bins, n, extent, policy);
                let bits = |x: Option<(f32, usize, usize)>| x.map(|(c, a, i)| (c.to_bits(), a, i));
                assert_eq!(bits(got), bits(want), "n {n}, bins {bins}, {policy:?}");
                cases += 1;
                if let Some((c, ..)) = want {
                    let equal = splits
                        .filter(|&at| split_cost(&all, n, at, bins, policy) == Some(c))
                        .count();
                    ties += usize::from(equal > 1);
                }
            }
        }
        // Most cases have ties: splits past empty bins, and equal costs on the coarse grid.
        assert!(ties > cases / 4, "{ties} cases with ties of {cases}");
    }

    #[test]
    fn identical_boxes_still_build_small_leaves() {
        let boxes = vec![Aabb::new(Vec3::ZERO, Vec3::ONE); 1000];
        let bvh = Bvh::build(&boxes);
        bvh.validate(&boxes).unwrap();
        assert!(bvh.stats().max_leaf_size <= MAX_LEAF);
    }

    #[test]
    fn empty_input_gives_empty_tree() {
        let bvh = Bvh::build(&[]);
        bvh.validate(&[]).unwrap();
        assert!(bvh.nodes.is_empty() && bvh.bounds().is_empty());
    }

    #[test]
    fn validate_catches_a_broken_tree() {
        let b = boxes(100, 9);
        let mut bvh = Bvh::build(&b);
        bvh.nodes[0].max = [0.0; 3];
        assert!(bvh.validate(&b).is_err());
    }

    #[test]
    fn a_huge_primitive_among_small_ones_is_set_apart_at_the_root() {
        // A ground-like flat box through the middle of 1,000 small ones: its centroid lies among
        // theirs, so only the lone split can give it a leaf of its own under the root.
        let mut boxes = boxes(1000, 9);
        let huge = boxes.len();
        boxes.push(Aabb::new(
            Vec3::new(-1e3, 0.5, -1e3),
            Vec3::new(1e3, 0.5, 1e3),
        ));
        let bvh = Bvh::build(&boxes);
        bvh.validate(&boxes).unwrap();
        let root = &bvh.nodes[0];
        let children = [&bvh.nodes[1], &bvh.nodes[root.offset as usize]];
        let alone = children
            .iter()
            .any(|c| c.count == 1 && bvh.order[c.offset as usize] as usize == huge);
        assert!(alone, "the huge box is not alone under the root");
        // Without one, the same small boxes build no such leaf.
        let small = Bvh::build(&boxes[..huge]);
        let root = &small.nodes[0];
        let kids = [&small.nodes[1], &small.nodes[root.offset as usize]];
        assert!(kids.iter().all(|c| c.count != 1));
    }

    #[test]
    fn sah_tree_is_better_than_one_leaf() {
        let s = Bvh::build(&boxes(5000, 11)).stats();
        assert!(s.sah_cost < 5000.0 / 10.0, "{s:?}");
        assert!(s.mean_leaf_size <= MAX_LEAF as f64);
    }
}

//! A 4-wide BVH for traversal, collapsed from the binary SAH tree: each node holds the boxes of
//! up to four children in SIMD-friendly layout, so one node visit tests four boxes at once and
//! touches two cache lines. Children are visited nearest first.

use super::bvh::{Bvh, BvhStats, INTERSECT_COST, TRAVERSAL_COST};
use crate::math::{Aabb, Interval, Ray, Vec3, Vec4};
use std::mem::MaybeUninit;

/// 128 bytes. Slot `i` of `bounds[2k]` / `bounds[2k+1]` is child i's min / max along axis k.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Node4 {
    /// Children's boxes: row `2k` the minima along axis `k`, row `2k + 1` the maxima, column `i` child `i`.
    pub bounds: [[f32; 4]; 6],
    /// Inner child: its node index. Leaf child: its first primitive.
    pub child: [u32; 4],
    /// Leaf child: its primitive count; inner child or empty slot: 0.
    pub count: [u32; 4],
}

/// Marks an unused child slot (its box is empty, so it is never entered).
const EMPTY: u32 = u32::MAX;

impl Node4 {
    const BLANK: Node4 = Node4 {
        bounds: [
            [f32::INFINITY; 4],
            [f32::NEG_INFINITY; 4],
            [f32::INFINITY; 4],
            [f32::NEG_INFINITY; 4],
            [f32::INFINITY; 4],
            [f32::NEG_INFINITY; 4],
        ],
        child: [EMPTY; 4],
        count: [0; 4],
    };

    fn set(&mut self, slot: usize, b: &Aabb, child: u32, count: u32) {
        for axis in 0..3 {
            self.bounds[2 * axis][slot] = b.min[axis];
            self.bounds[2 * axis + 1][slot] = b.max[axis];
        }
        self.child[slot] = child;
        self.count[slot] = count;
    }

    /// The box of child `slot`.
    pub fn child_bounds(&self, slot: usize) -> Aabb {
        let b = &self.bounds;
        Aabb::new(
            Vec3::new(b[0][slot], b[2][slot], b[4][slot]),
            Vec3::new(b[1][slot], b[3][slot], b[5][slot]),
        )
    }

    /// Whether child `slot` holds anything.
    pub fn is_used(&self, slot: usize) -> bool {
        self.child[slot] != EMPTY
    }
}

/// A 4-wide BVH: what the walks traverse.
#[derive(Clone, Debug, Default)]
pub struct Bvh4 {
    /// The nodes; the root is node 0, children come after their parent.
    pub nodes: Vec<Node4>,
    bounds: Aabb,
}

/// Entries in a traversal stack (kept on the machine stack, uninitialised).
pub(crate) const STACK: usize = 192;

/// The reciprocal of a direction with zero components replaced by tiny ones of the same sign,
/// so that the slab test's products stay finite (a zero would give `inf - inf = NaN`).
#[inline(always)]
pub(crate) fn safe_recip(d: Vec3) -> Vec3 {
    Vec3::new(safe_recip1(d.x), safe_recip1(d.y), safe_recip1(d.z))
}

/// One component of `safe_recip`.
#[inline(always)]
pub(crate) fn safe_recip1(x: f32) -> f32 {
    1.0 / x.abs().max(1e-20).copysign(x)
}

/// How far beyond its nearest hit so far a ray still enters boxes: a little, because a box's
/// entry distance and a triangle's hit distance come from different arithmetic, and a
/// triangle hit at exactly the current distance (a duplicate, say) may sit in a box whose
/// computed entry is an ulp later. With the slack such a box is still visited whatever the
/// walk's order, so the lowest-index rule for ties sees every equally near triangle, and
/// packets and single rays agree. Distances are never negative, so scaling is enough.
pub(crate) const CULL_SLACK: f32 = 1.0 + 1.0 / 1024.0;

/// Asks for node `i`'s two cache lines ahead of its visit (a hint; no effect on results).
#[inline(always)]
fn prefetch_node(nodes: &[Node4], i: u32) {
    #[cfg(target_arch = "x86_64")]
    if let Some(n) = nodes.get(i as usize) {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let p = (n as *const Node4).cast::<i8>();
        // SAFETY: a prefetch only hints; `p` and the line after it lie inside the node.
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(p);
            _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64));
        }
    }
}

/// One ray's precomputed slab-test terms.
pub(crate) struct RaySetup {
    /// Which bounds row is the near plane per axis (min or max, by the direction's sign).
    near: [usize; 3],
    inv: [Vec4; 3],
    oi: [Vec4; 3],
}

impl RaySetup {
    /// The terms of `ray`.
    #[inline(always)]
    pub(crate) fn new(ray: &Ray) -> Self {
        let inv = safe_recip(ray.dir);
        RaySetup::of_terms(inv, ray.origin * inv)
    }

    /// The terms from the ray's direction reciprocals (`safe_recip`) and origin times them.
    #[inline(always)]
    pub(crate) fn of_terms(inv: Vec3, oi: Vec3) -> Self {
        let near = |k: usize, d: f32| if d >= 0.0 { 2 * k } else { 2 * k + 1 };
        RaySetup {
            near: [near(0, inv.x), near(1, inv.y), near(2, inv.z)],
            inv: [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)],
            oi: [Vec4::splat(oi.x), Vec4::splat(oi.y), Vec4::splat(oi.z)],
        }
    }

    /// Entry distances of the four child boxes, and a bit mask of those entered within
    /// `(t_min, t_max)`.
    #[inline(always)]
    fn test(&self, n: &Node4, t_min: f32, t_max: f32) -> (Vec4, u32) {
        let mut tnear = Vec4::splat(t_min);
        let mut tfar = Vec4::splat(t_max);
        for k in 0..3 {
            let nr = self.near[k];
            let lo = Vec4::from_array(n.bounds[nr]) * self.inv[k] - self.oi[k];
            let hi = Vec4::from_array(n.bounds[nr ^ 1]) * self.inv[k] - self.oi[k];
            tnear = tnear.max(lo);
            tfar = tfar.min(hi);
        }
        (tnear, tnear.cmple(tfar).bitmask())
    }
}

impl Bvh4 {
    /// The low bits of a leaf's count: how many primitives it holds. A primitive group may keep
    /// bits of its own above them, from `TAG_SHIFT` on (the triangles: which lanes of the
    /// leaf's pack are parallelograms); the walks pass the whole field to the group's test.
    pub const COUNT_BITS: u32 = 0xFFFF;
    /// Where a group's own bits of a leaf's count start.
    pub const TAG_SHIFT: u32 = 16;

    /// Collapses a binary BVH: each node takes its children's children until it has four.
    pub fn from_binary(bvh: &Bvh) -> Bvh4 {
        let mut out = Bvh4 {
            nodes: Vec::with_capacity(bvh.nodes.len() / 2 + 1),
            bounds: bvh.bounds(),
        };
        if bvh.nodes.is_empty() {
            return out;
        }
        out.nodes.push(Node4::BLANK);
        let root = &bvh.nodes[0];
        if root.is_leaf() {
            out.nodes[0].set(0, &root.aabb(), root.offset, root.count);
        } else {
            collapse(bvh, 0, 0, &mut out.nodes);
        }
        // The walks keep their stacks on the machine stack, `STACK` entries deep, and a level
        // of the tree can leave at most three entries waiting. The binary build bounds its
        // depth (object-median splits past `MEDIAN_DEPTH`), so this holds for any input;
        // checked here, in every build, so that a change to the build cannot break it quietly.
        let depth = out.depth();
        assert!(
            3 * depth < STACK,
            "BVH depth {depth} exceeds what the traversal stack ({STACK} entries) allows"
        );
        out
    }

    /// The number of node levels (0 for an empty tree).
    pub fn depth(&self) -> usize {
        if self.nodes.is_empty() {
            return 0;
        }
        // Children come after their parent in the array, so one pass in order suffices.
        let mut level = vec![0usize; self.nodes.len()];
        level[0] = 1;
        let mut deepest = 1;
        for (i, n) in self.nodes.iter().enumerate() {
            for slot in 0..4 {
                if n.is_used(slot) && n.count[slot] == 0 {
                    let c = n.child[slot] as usize;
                    if c > i && c < level.len() {
                        level[c] = level[i] + 1;
                        deepest = deepest.max(level[c]);
                    }
                }
            }
        }
        deepest
    }

    /// The box around everything in the tree.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Bytes its nodes take.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node4>()
    }

    /// Visits every leaf as `(child, count)` in node order.
    pub fn for_each_leaf(&self, mut f: impl FnMut(u32, u32)) {
        for n in &self.nodes {
            for slot in 0..4 {
                if n.count[slot] > 0 {
                    f(n.child[slot], n.count[slot]);
                }
            }
        }
    }

    /// Visits every leaf as `(child, count)` in node order, letting `f` rewrite its child field
    /// (so a leaf can point at packed primitive data instead of its first primitive) and add
    /// its group's bits to the count (from `TAG_SHIFT` on).
    pub fn for_each_leaf_mut(&mut self, mut f: impl FnMut(&mut u32, &mut u32)) {
        for n in &mut self.nodes {
            for slot in 0..4 {
                if n.count[slot] > 0 {
                    f(&mut n.child[slot], &mut n.count[slot]);
                }
            }
        }
    }

    /// The nearest hit: `hit(prim, t_max)` tests a primitive and answers its distance when it is
    /// nearer than `t_max`.
    #[inline]
    pub fn closest_hit(
        &self,
        ray: &Ray,
        range: Interval,
        mut hit: impl FnMut(u32, f32) -> Option<f32>,
    ) -> Option<(u32, f32)> {
        self.closest_leaf(ray, range, |first, count, t_max| {
            let mut best = None;
            let mut t_max = t_max;
            for p in first..first + count {
                if let Some(t) = hit(p, t_max) {
                    t_max = t;
                    best = Some((p, t));
                }
            }
            best
        })
    }

    /// The nearest hit, a leaf at a time: `leaf(child, count, t_max)` tests a leaf's primitives
    /// and answers the nearest one hit before `t_max`, with its distance.
    #[inline]
    pub fn closest_leaf(
        &self,
        ray: &Ray,
        range: Interval,
        leaf: impl FnMut(u32, u32, f32) -> Option<(u32, f32)>,
    ) -> Option<(u32, f32)> {
        if self.nodes.is_empty() {
            return None;
        }
        self.closest_leaf_from(&RaySetup::new(ray), (0, 0), range, leaf)
    }

    /// `closest_leaf` of the subtree below one entry, `(child, count)` as a node holds it (an
    /// inner node with count 0, or a leaf): the packet walks hand a ray that is left alone in
    /// a subtree to it.
    #[inline(always)]
    pub(crate) fn closest_leaf_from(
        &self,
        setup: &RaySetup,
        (child, count): (u32, u32),
        range: Interval,
        mut leaf: impl FnMut(u32, u32, f32) -> Option<(u32, f32)>,
    ) -> Option<(u32, f32)> {
        let mut best = None;
        let mut t_max = range.max;
        // Strictly front to back: a node's hit children (inner nodes and leaves alike) are
        // sorted by entry distance; the nearest is taken next, the others wait on the stack, and
        // a leaf is only intersected when nothing nearer is left to look at.
        // Uninitialised: zeroing it would cost more than a short walk.
        let mut stack = [MaybeUninit::<Entry>::uninit(); STACK];
        let mut sp = 0usize;
        let mut cur = Entry {
            child,
            count,
            t: range.min,
        };
        loop {
            if cur.count > 0 {
                if let Some((p, t)) = leaf(cur.child, cur.count, t_max) {
                    t_max = t;
                    best = Some((p, t));
                }
            } else {
                let n = &self.nodes[cur.child as usize];
                let (tnear, mut mask) = setup.test(n, range.min, t_max * CULL_SLACK);
                if mask != 0 {
                    let near = tnear.to_array();
                    let mut hits = [Entry::default(); 4];
                    let mut k = 0;
                    while mask != 0 {
                        let i = mask.trailing_zeros() as usize;
                        mask &= mask - 1;
                        hits[k] = Entry {
                            child: n.child[i],
                            count: n.count[i],
                            t: near[i],
                        };
                        k += 1;
                    }
                    if k > 1 {
                        sort_entries(&mut hits[..k]);
                        for e in hits[1..k].iter().rev() {
                            // Never full: the depth is checked against `STACK` when built.
                            debug_assert!(sp < STACK, "traversal stack overflow");
                            if e.count == 0 {
                                prefetch_node(&self.nodes, e.child);
                            }
                            stack[sp] = MaybeUninit::new(*e);
                            sp += 1;
                        }
                    }
                    cur = hits[0];
                    continue;
                }
            }
            // Next: the nearest waiting entry that can still hold something nearer than t_max.
            loop {
                if sp == 0 {
                    return best;
                }
                sp -= 1;
                // SAFETY: the entries below `sp` were all written.
                let e = unsafe { stack[sp].assume_init() };
                if e.t <= t_max * CULL_SLACK {
                    cur = e;
                    break;
                }
            }
        }
    }

    /// Whether any primitive is hit inside `range`; stops at the first.
    #[inline]
    pub fn any_hit(
        &self,
        ray: &Ray,
        range: Interval,
        mut hit: impl FnMut(u32, f32) -> bool,
    ) -> bool {
        self.any_leaf(ray, range, |first, count| {
            (first..first + count).any(|p| hit(p, range.max))
        })
    }

    /// Whether any leaf reports a hit: `leaf(child, count)` tests a leaf's primitives.
    #[inline]
    pub fn any_leaf(&self, ray: &Ray, range: Interval, leaf: impl FnMut(u32, u32) -> bool) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        self.any_leaf_from(&RaySetup::new(ray), 0, range, leaf)
    }

    /// `any_leaf` of the subtree below inner node `node` (see `closest_leaf_from`).
    #[inline(always)]
    pub(crate) fn any_leaf_from(
        &self,
        setup: &RaySetup,
        node: u32,
        range: Interval,
        mut leaf: impl FnMut(u32, u32) -> bool,
    ) -> bool {
        let mut stack = [MaybeUninit::<u32>::uninit(); STACK];
        stack[0] = MaybeUninit::new(node);
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            // SAFETY: the entries below `sp` were all written.
            let n = &self.nodes[unsafe { stack[sp].assume_init() } as usize];
            let (_, mut mask) = setup.test(n, range.min, range.max);
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if n.count[i] > 0 {
                    if leaf(n.child[i], n.count[i]) {
                        return true;
                    }
                } else {
                    // Never full: the depth is checked against `STACK` when built.
                    debug_assert!(sp < STACK, "traversal stack overflow");
                    prefetch_node(&self.nodes, n.child[i]);
                    stack[sp] = MaybeUninit::new(n.child[i]);
                    sp += 1;
                }
            }
        }
        false
    }

    /// Checks the invariants: children inside their parent's slot box, primitives inside their
    /// leaf's box, every primitive slot in exactly one leaf, links in range.
    pub fn validate(&self, boxes: &[Aabb]) -> Result<(), String> {
        self.validate_strided(boxes, 1)
    }

    /// `validate` for leaves whose child field counts blocks of `stride` primitives: leaf
    /// `(child, count)` holds primitives `child * stride ..+ count`. Empty boxes in `boxes` mark
    /// padding, which no leaf need cover.
    pub fn validate_strided(&self, boxes: &[Aabb], stride: usize) -> Result<(), String> {
        if boxes.is_empty() {
            return if self.nodes.is_empty() {
                Ok(())
            } else {
                Err("nodes without primitives".into())
            };
        }
        let mut covered = vec![false; boxes.len()];
        let mut visited = 0usize;
        let mut stack = vec![(0usize, None::<Aabb>, 0usize)];
        while let Some((i, parent, depth)) = stack.pop() {
            visited += 1;
            if visited > self.nodes.len() || depth > STACK / 3 {
                return Err("cycle, or deeper than the traversal stack allows".into());
            }
            let n = self.nodes.get(i).ok_or(format!("node {i} out of range"))?;
            for slot in 0..4 {
                if !n.is_used(slot) {
                    continue;
                }
                let b = n.child_bounds(slot);
                if let Some(pb) = parent {
                    if !pb.contains_box(&b) {
                        return Err(format!(
                            "node {i} slot {slot} sticks out of its parent's box"
                        ));
                    }
                }
                if n.count[slot] > 0 {
                    let first = n.child[slot] as usize * stride;
                    let last = first + (n.count[slot] & Bvh4::COUNT_BITS) as usize;
                    if last > boxes.len() {
                        return Err(format!("leaf primitives {first}..{last} out of range"));
                    }
                    for (k, (pb, seen)) in boxes[first..last]
                        .iter()
                        .zip(&mut covered[first..last])
                        .enumerate()
                    {
                        let p = first + k;
                        if *seen {
                            return Err(format!("primitive {p} in two leaves"));
                        }
                        *seen = true;
                        if !pb.is_empty() && !b.contains_box(pb) {
                            return Err(format!(
                                "node {i} slot {slot} does not contain primitive {p}"
                            ));
                        }
                    }
                } else {
                    let c = n.child[slot] as usize;
                    if c <= i {
                        return Err(format!("child {c} of node {i} does not come after it"));
                    }
                    stack.push((c, Some(b), depth + 1));
                }
            }
        }
        if visited != self.nodes.len() {
            return Err(format!("{} nodes unreachable", self.nodes.len() - visited));
        }
        match covered
            .iter()
            .zip(boxes)
            .position(|(c, b)| !c && !b.is_empty())
        {
            Some(p) => Err(format!("primitive {p} in no leaf")),
            None => Ok(()),
        }
    }

    /// The tree's figures.
    pub fn stats(&self) -> BvhStats {
        let root_area = f64::from(self.bounds.half_area()).max(f64::MIN_POSITIVE);
        let (mut leaves, mut prims, mut max_leaf, mut max_depth) = (0usize, 0usize, 0usize, 0usize);
        let mut cost = if self.nodes.is_empty() {
            0.0
        } else {
            f64::from(TRAVERSAL_COST)
        };
        let mut stack = if self.nodes.is_empty() {
            vec![]
        } else {
            vec![(0usize, 1usize)]
        };
        while let Some((i, depth)) = stack.pop() {
            max_depth = max_depth.max(depth);
            let n = &self.nodes[i];
            for slot in (0..4).filter(|&s| n.is_used(s)) {
                let area = f64::from(n.child_bounds(slot).half_area()) / root_area;
                let count = n.count[slot] & Bvh4::COUNT_BITS;
                if count > 0 {
                    leaves += 1;
                    prims += count as usize;
                    max_leaf = max_leaf.max(count as usize);
                    cost += area * f64::from(count) * f64::from(INTERSECT_COST);
                } else {
                    cost += area * f64::from(TRAVERSAL_COST);
                    stack.push((n.child[slot] as usize, depth + 1));
                }
            }
        }
        BvhStats::new(self.nodes.len(), leaves, prims, max_leaf, max_depth, cost)
    }
}

/// A traversal stack entry: an inner node (`count` 0) or a leaf, and where the ray enters it.
#[derive(Clone, Copy, Default)]
struct Entry {
    child: u32,
    count: u32,
    t: f32,
}

#[inline(always)]
fn sort_entries(v: &mut [Entry]) {
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 && v[j - 1].t > v[j].t {
            v.swap(j - 1, j);
            j -= 1;
        }
    }
}

/// Fills node `out_index` with the (up to four) descendants of binary inner node `b`: its two
/// children, then repeatedly the children of the largest inner one among them.
fn collapse(bvh: &Bvh, b: usize, out_index: usize, out: &mut Vec<Node4>) {
    let mut kids = [b + 1, bvh.nodes[b].offset as usize, 0, 0];
    let mut len = 2;
    while len < 4 {
        let open = (0..len)
            .filter(|&i| !bvh.nodes[kids[i]].is_leaf())
            .max_by(|&i, &j| {
                bvh.nodes[kids[i]]
                    .aabb()
                    .half_area()
                    .total_cmp(&bvh.nodes[kids[j]].aabb().half_area())
            });
        let Some(i) = open else { break };
        let k = kids[i];
        kids[i] = k + 1;
        kids[len] = bvh.nodes[k].offset as usize;
        len += 1;
    }
    for (slot, &k) in kids[..len].iter().enumerate() {
        let kn = &bvh.nodes[k];
        if kn.is_leaf() {
            out[out_index].set(slot, &kn.aabb(), kn.offset, kn.count);
        } else {
            let ci = out.len();
            out.push(Node4::BLANK);
            out[out_index].set(slot, &kn.aabb(), ci as u32, 0);
            collapse(bvh, k, ci, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::brute;
    use crate::sampling::Rng;

    fn sphere_t(c: Vec3, r: f32, ray: &Ray, t_min: f32, t_max: f32) -> Option<f32> {
        let oc = ray.origin - c;
        let b = oc.dot(ray.dir);
        let disc = b * b - (oc.dot(oc) - r * r);
        if disc < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        [-b - s, -b + s]
            .into_iter()
            .find(|&t| t > t_min && t < t_max)
    }

    #[test]
    fn bvh4_agrees_with_brute_force_on_random_rays() {
        for (n, seed) in [
            (1usize, 1u64),
            (2, 2),
            (5, 3),
            (9, 4),
            (300, 5),
            (20_000, 6),
        ] {
            let mut g = Rng::new(seed);
            let spheres: Vec<(Vec3, f32)> = (0..n)
                .map(|_| (g.vec3() * 20.0 - 10.0, 0.05 + g.uniform() * 0.5))
                .collect();
            let boxes: Vec<Aabb> = spheres
                .iter()
                .map(|&(c, r)| Aabb::new(c - r, c + r))
                .collect();
            let bvh2 = Bvh::build(&boxes);
            let bvh = Bvh4::from_binary(&bvh2);
            let ordered: Vec<Aabb> = bvh2.order.iter().map(|&i| boxes[i as usize]).collect();
            bvh.validate(&ordered).unwrap();
            for _ in 0..400 {
                let o = g.vec3() * 30.0 - 15.0;
                let mut d = g.vec3() * 2.0 - 1.0;
                // Axis-parallel rays (zero direction components) are common in real scenes.
                let k = g.uniform();
                if k < 0.2 {
                    d.y = 0.0;
                } else if k < 0.3 {
                    d.x = 0.0;
                    d.z = 0.0;
                }
                let ray = Ray::new(o, d.normalize());
                let range = Interval::new(
                    0.0,
                    if g.uniform() < 0.3 {
                        6.0
                    } else {
                        f32::INFINITY
                    },
                );
                let test = |i: u32, t_max: f32| {
                    let (c, r) = spheres[i as usize];
                    sphere_t(c, r, &ray, range.min, t_max)
                };
                let expect = brute::closest(n, range, test);
                let got =
                    bvh.closest_hit(&ray, range, |p, t_max| test(bvh2.order[p as usize], t_max));
                assert_eq!(expect.map(|e| e.1), got.map(|g| g.1), "n={n} {ray:?}");
                let any = bvh.any_hit(&ray, range, |p, t_max| {
                    test(bvh2.order[p as usize], t_max).is_some()
                });
                assert_eq!(any, expect.is_some());
            }
        }
    }

    /// Boxes the SAH cannot separate (all equal, or nested in a long chain) still give a tree
    /// the fixed-size traversal stacks can walk.
    #[test]
    fn degenerate_inputs_stay_within_the_stack() {
        let same = vec![Aabb::new(Vec3::ZERO, Vec3::ONE); 100_000];
        let chain: Vec<Aabb> = (0..100_000)
            .map(|i| {
                let s = 1.0 + i as f32 * 1e-3;
                Aabb::new(Vec3::splat(-s), Vec3::splat(s))
            })
            .collect();
        for boxes in [same, chain] {
            let b4 = Bvh4::from_binary(&Bvh::build(&boxes));
            b4.validate(&boxes).unwrap();
            assert!(3 * b4.depth() < STACK, "depth {}", b4.depth());
            assert!(b4.depth() > 3, "a real tree: depth {}", b4.depth());
        }
    }

    #[test]
    fn validate_catches_a_shrunken_box() {
        let boxes: Vec<Aabb> = (0..100)
            .map(|i| Aabb::new(Vec3::splat(i as f32), Vec3::splat(i as f32 + 0.5)))
            .collect();
        let bvh2 = Bvh::build(&boxes);
        let ordered: Vec<Aabb> = bvh2.order.iter().map(|&i| boxes[i as usize]).collect();
        let mut bvh = Bvh4::from_binary(&bvh2);
        bvh.validate(&ordered).unwrap();
        bvh.nodes[0].bounds[1][0] = -1e9;
        assert!(bvh.validate(&ordered).is_err());
    }
}

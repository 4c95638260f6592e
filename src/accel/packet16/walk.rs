//! The packet walks of a 4-wide BVH: nearest hit (children nearest first, each ray dropping
//! boxes beyond its own nearest hit) and any hit (depth first, each ray dropping out once
//! blocked). Per lane, the box test is the single-ray walk's.

use super::lanes::Lanes;
use super::leaves::{Balls, Leaves, One, Tris};
use super::packet::{Best, NO_HIT, Packet, Rows};
use crate::accel::PrimHit;
use crate::accel::bvh4::{Bvh4, CULL_SLACK, Node4, RaySetup, STACK};
use crate::geometry::{Ray4, Sphere, Triangle4};
use crate::math::{Interval, Ray, Vec3};
use std::mem::MaybeUninit;

/// The nearest-hit walk with the packet's kind of near planes (shared or per lane).
#[inline(always)]
fn nearest<L: Lanes, P: Leaves<L>>(
    bvh: &Bvh4,
    prims: &P,
    p: &Packet<L>,
    lanes: u16,
    t_min: f32,
    best: &mut Best<L>,
) {
    // A walk of a small tree carries no hand-off code at all (see `goes_alone`): the check
    // in the loop, and the hand-off's code beside it, had cost the Cornell box's nearest-hit
    // walks 3% more instructions. (The any-hit walk keeps its check: compiled twice as well,
    // it measured slower, not faster.)
    match (p.mixed, goes_alone(bvh)) {
        (true, true) => walk::<L, P, true, true>(bvh, prims, p, lanes, t_min, best),
        (true, false) => walk::<L, P, true, false>(bvh, prims, p, lanes, t_min, best),
        (false, true) => walk::<L, P, false, true>(bvh, prims, p, lanes, t_min, best),
        (false, false) => walk::<L, P, false, false>(bvh, prims, p, lanes, t_min, best),
    }
}

/// The any-hit walk with the packet's kind of near planes.
#[inline(always)]
fn any<L: Lanes, P: Leaves<L>>(
    bvh: &Bvh4,
    prims: &P,
    p: &Packet<L>,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
) -> u16 {
    if p.mixed {
        walk_any::<L, P, true>(bvh, prims, p, lanes, t_min, t_max)
    } else {
        walk_any::<L, P, false>(bvh, prims, p, lanes, t_min, t_max)
    }
}

/// The nearest hits of the rays in `lanes` at distances in `(t_min, t_max[i])` among a scene's
/// triangles and spheres (either tree may be empty; `lanes` is not; the entry points in
/// `mod.rs` answer the rest): the triangles first, then the spheres where they are strictly
/// nearer, with one packet loaded for both. The spheres' lanes are in `SceneHits::sphere`.
#[inline(always)]
pub(super) fn closest_scene16<L: Lanes>(
    cpu: L::Cpu,
    tris: (&Bvh4, &[Triangle4]),
    balls: (&Bvh4, &[Sphere]),
    rows: &Rows<'_>,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
) -> SceneHits {
    let p = Packet::<L>::new(cpu, rows);
    let mut best = Best::<L>::none(cpu, t_max);
    if !tris.0.nodes.is_empty() {
        nearest(tris.0, &Tris(tris.1), &p, lanes, t_min, &mut best);
    }
    // Spheres only where nearer than the triangle hit: a fresh nearest hit whose bound is it.
    let zero = p.splat(0.0);
    let mut ball = Best::<L> {
        t: best.t,
        u: zero,
        v: zero,
        index: L::isplat(cpu, NO_HIT),
        hit: L::mask(cpu, 0),
    };
    if !balls.0.nodes.is_empty() {
        nearest(balls.0, &Balls(balls.1), &p, lanes, t_min, &mut ball);
    }
    let s = ball.hit;
    let mut out = SceneHits {
        hit: L::bits(L::or(best.hit, s)),
        sphere: L::bits(s),
        ..SceneHits::NONE
    };
    // Where no sphere is nearer, `ball.t` is still the triangle's distance.
    ball.t.store(&mut out.t);
    L::select(s, zero, best.u).store(&mut out.u);
    L::select(s, zero, best.v).store(&mut out.v);
    L::istore(L::iselect(s, ball.index, best.index), &mut out.index);
    out
}

/// Which of the rays in `lanes` a scene's triangles or spheres block at a distance in
/// `(t_min, t_max[i])` (either tree may be empty; `lanes` is not): the triangles first, then
/// the spheres for the rays still open, with one packet loaded for both.
#[inline(always)]
pub(super) fn occluded_scene16<L: Lanes>(
    cpu: L::Cpu,
    tris: (&Bvh4, &[Triangle4]),
    balls: (&Bvh4, &[Sphere]),
    rows: &Rows<'_>,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
) -> u16 {
    let p = Packet::<L>::new(cpu, rows);
    let mut blocked = 0;
    if !tris.0.nodes.is_empty() {
        blocked = any(tris.0, &Tris(tris.1), &p, lanes, t_min, t_max);
    }
    let open = lanes & !blocked;
    if open != 0 && !balls.0.nodes.is_empty() {
        blocked |= any(balls.0, &Balls(balls.1), &p, open, t_min, t_max);
    }
    blocked
}

/// What `closest_scene16` finds, lane by lane: in lanes of `hit`, the distance, barycentrics
/// (zero for spheres) and index of the nearest primitive, a sphere in lanes of `sphere`.
pub struct SceneHits {
    /// Hit distances.
    pub t: [f32; 16],
    /// Barycentric coordinates of a triangle's second vertex.
    pub u: [f32; 16],
    /// Barycentric coordinates of a triangle's third vertex.
    pub v: [f32; 16],
    /// The primitive's index in its set.
    pub index: [u32; 16],
    /// The lanes that hit something.
    pub hit: u16,
    /// The lanes whose nearest hit is a sphere.
    pub sphere: u16,
}

impl SceneHits {
    /// No lane hit anything.
    pub const NONE: SceneHits = SceneHits {
        t: [0.0; 16],
        u: [0.0; 16],
        v: [0.0; 16],
        index: [0; 16],
        hit: 0,
        sphere: 0,
    };

    /// The hits as one primitive set's answers (for a query on one set, the other empty).
    pub fn prim_hits(&self) -> [Option<PrimHit>; 16] {
        std::array::from_fn(|i| {
            (self.hit >> i & 1 == 1).then_some(PrimHit {
                index: self.index[i],
                t: self.t[i],
                u: self.u[i],
                v: self.v[i],
            })
        })
    }
}

/// Whether a ray left alone in a subtree of `bvh` finishes it alone (see `one`): only in a
/// tree of more than `ALONE_NODES` nodes. In a small one, whose subtrees are a leaf or two,
/// the hand-off costs more than it saves (measured on hw4/mis, 2 nodes: 1.05x the time with
/// it; the Cornell box, 1 node, 1.015x; scene5's 1000 spheres, 333 nodes, 1.01x, even; the
/// dragon, 12939 nodes, 0.93-0.96x).
#[inline(always)]
fn goes_alone(bvh: &Bvh4) -> bool {
    bvh.nodes.len() > ALONE_NODES
}

/// The size of tree (in 4-wide nodes) above which a ray left alone in a subtree finishes it
/// alone (see `goes_alone`).
pub const ALONE_NODES: usize = 64;

/// Whether `rays` is a single ray.
#[inline(always)]
fn is_one(rays: u16) -> bool {
    rays & rays.wrapping_sub(1) == 0
}

/// The packet's ray `rays` (a single bit) on its own. A ray left alone in a subtree (common
/// once a mesh's rays part: on the dragon nearly half the leaves a packet enters, a quarter
/// of its nodes, are entered by one ray) finishes it with the single ray's walk and tests,
/// which do for one ray in a few lanes what the packet's do in sixteen. Per lane the packet's
/// box and primitive tests are the single ray's, so the answers are the same bit for bit.
#[inline(always)]
fn one<L: Lanes>(p: &Packet<L>, rays: u16) -> (usize, One) {
    let i = rays.trailing_zeros() as usize;
    let ray = Ray {
        origin: lane3(&p.o, i),
        dir: lane3(&p.d, i),
    };
    (
        i,
        One {
            r4: Ray4::new(&ray),
            ray,
            setup: RaySetup::of_terms(lane3(&p.inv, i), lane3(&p.oi, i)),
        },
    )
}

/// Lane `i` of three rows. A function, not a closure: a closure here was compiled as a
/// function of its own, without the kernel's instruction set, which its lane reads need.
#[inline(always)]
fn lane3<L: Lanes>(r: &[L; 3], i: usize) -> Vec3 {
    Vec3::new(r[0].lane(i), r[1].lane(i), r[2].lane(i))
}

/// The nearest-hit walk of the subtree below `start` (`(child, count)` as a node holds it)
/// for the packet's ray `rays` (a single bit) alone, from its nearest hit so far in `best`.
#[inline(always)]
fn nearest_alone<L: Lanes, P: Leaves<L>>(
    bvh: &Bvh4,
    prims: &P,
    p: &Packet<L>,
    rays: u16,
    start: (u32, u32),
    t_min: f32,
    best: &mut Best<L>,
) {
    let (i, r) = one(p, rays);
    let mut index = [0u32; 16];
    L::istore(best.index, &mut index);
    let mut b = PrimHit {
        index: index[i],
        t: best.t.lane(i),
        u: best.u.lane(i),
        v: best.v.lane(i),
    };
    let improved = if start.1 > 0 {
        prims.nearest_one(start.0, start.1, &r, t_min, &mut b)
    } else {
        let range = Interval::new(t_min, b.t);
        bvh.closest_leaf_from(&r.setup, start, range, |c, k, _| {
            prims
                .nearest_one(c, k, &r, t_min, &mut b)
                .then_some((b.index, b.t))
        })
        .is_some()
    };
    if improved {
        let m = p.mask(rays);
        best.t = L::select(m, p.splat(b.t), best.t);
        best.u = L::select(m, p.splat(b.u), best.u);
        best.v = L::select(m, p.splat(b.v), best.v);
        best.index = L::iselect(m, L::isplat(p.cpu, b.index), best.index);
        best.hit = L::or(best.hit, m);
    }
}

/// A waiting child of the nearest-hit walk.
#[derive(Clone, Copy)]
struct Entry<L> {
    child: u32,
    count: u32,
    /// The rays that enter it.
    rays: u16,
    /// Where each ray enters it: at a pop, rays whose nearest hit has since come closer than
    /// that are dropped, lane by lane, as a single ray's walk drops the entry.
    tnear: L,
}

/// Entry and exit distances of the rays into child `slot` of `n`, clipped to `[tnear, tfar]`.
/// With one near plane per axis for all rays, per lane exactly the single-ray box test. With
/// `MIXED` each lane takes the nearer of the two planes itself: for a box with `min <= max`
/// that is the same plane the single ray takes (the products and differences keep their order
/// under rounding), so the same distances, up to the sign of a zero, which no comparison sees.
#[inline(always)]
fn slab<L: Lanes, const MIXED: bool>(
    p: &Packet<L>,
    n: &Node4,
    slot: usize,
    mut tnear: L,
    mut tfar: L,
) -> (L, L) {
    for axis in 0..3 {
        let nr = if MIXED { 2 * axis } else { p.near[axis] };
        let a = p.splat(n.bounds[nr][slot]).mul(p.inv[axis]).sub(p.oi[axis]);
        let b = p
            .splat(n.bounds[nr ^ 1][slot])
            .mul(p.inv[axis])
            .sub(p.oi[axis]);
        if MIXED {
            tnear = tnear.max(a.min(b));
            tfar = tfar.min(a.max(b));
        } else {
            tnear = tnear.max(a);
            tfar = tfar.min(b);
        }
    }
    (tnear, tfar)
}

/// Any hit: the tree depth first, no ordering, each ray dropping out as soon as it is blocked,
/// the walk ending when all are.
#[inline(always)]
fn walk_any<L: Lanes, P: Leaves<L>, const MIXED: bool>(
    bvh: &Bvh4,
    prims: &P,
    p: &Packet<L>,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
) -> u16 {
    let t_lo = p.splat(t_min);
    let t_hi = L::load(p.cpu, t_max);
    let mut blocked = 0u16;
    let alone = goes_alone(bvh);
    // Uninitialised: zeroing it would cost more than a short walk. The tree's depth is checked
    // against `STACK` when it is built, so a push never finds it full.
    let mut stack = [MaybeUninit::<(u32, u16)>::uninit(); STACK];
    stack[0] = MaybeUninit::new((0, lanes));
    let mut sp = 1usize;
    while sp > 0 {
        sp -= 1;
        // SAFETY: the entries below `sp` were all written.
        let (node, rays) = unsafe { stack[sp].assume_init() };
        let rays = rays & !blocked;
        if rays == 0 {
            continue;
        }
        if alone && is_one(rays) {
            // A ray alone below here goes on by itself (see `one`).
            let (i, r) = one(p, rays);
            let range = Interval::new(t_min, t_max[i]);
            if bvh.any_leaf_from(&r.setup, node, range, |c, k| prims.any_one(c, k, &r, range)) {
                blocked |= rays;
                if lanes & !blocked == 0 {
                    return blocked;
                }
            }
            continue;
        }
        let n = &bvh.nodes[node as usize];
        let mut live = p.mask(rays);
        for slot in 0..4 {
            if !n.is_used(slot) {
                continue;
            }
            let (tnear, tfar) = slab::<L, MIXED>(p, n, slot, t_lo, t_hi);
            let bits = L::bits(L::and(tnear.le(tfar), live));
            if bits == 0 {
                continue;
            }
            if n.count[slot] > 0 {
                blocked |= if alone && is_one(bits) {
                    let (i, r) = one(p, bits);
                    let range = Interval::new(t_min, t_max[i]);
                    if prims.any_one(n.child[slot], n.count[slot], &r, range) {
                        bits
                    } else {
                        0
                    }
                } else {
                    prims.any(n.child[slot], n.count[slot], bits, p, t_lo, t_hi)
                };
                if lanes & !blocked == 0 {
                    return blocked;
                }
                live = p.mask(rays & !blocked);
            } else {
                debug_assert!(sp < STACK, "traversal stack overflow");
                stack[sp] = MaybeUninit::new((n.child[slot], bits));
                sp += 1;
            }
        }
    }
    blocked
}

/// Nearest hit: nearest children first; a leaf is tested for exactly the rays that enter its
/// box before their current nearest hit (with the walks' common slack).
#[inline(always)]
fn walk<L: Lanes, P: Leaves<L>, const MIXED: bool, const ALONE: bool>(
    bvh: &Bvh4,
    prims: &P,
    p: &Packet<L>,
    lanes: u16,
    t_min: f32,
    best: &mut Best<L>,
) {
    let nodes = &bvh.nodes[..];
    let t_lo = p.splat(t_min);
    let slack = p.splat(CULL_SLACK);
    // Uninitialised, and never overflowing, as in `walk_any`.
    let mut stack = [MaybeUninit::<Entry<L>>::uninit(); STACK];
    let mut sp = 0usize;
    let mut cur = Entry {
        child: 0,
        count: 0,
        rays: lanes,
        tnear: t_lo,
    };
    loop {
        if ALONE && is_one(cur.rays) {
            // A ray alone below here goes on by itself (see `one`).
            nearest_alone(bvh, prims, p, cur.rays, (cur.child, cur.count), t_min, best);
        } else if cur.count > 0 {
            prims.nearest(cur.child, cur.count, cur.rays, p, t_lo, best);
        } else {
            let n = &nodes[cur.child as usize];
            // The entered children's entry rows, and a key per child (where its first ray
            // enters it, the slot, its rays) sorted nearest first: the rows stay put while the
            // keys move (sorting whole entries moved their rows).
            let mut near = [t_lo; 4];
            let mut keys = [(0.0f32, 0usize, 0u16); 4];
            let mut k = 0;
            let t_far = best.t.mul(slack);
            let active = p.mask(cur.rays);
            for (slot, near) in near.iter_mut().enumerate() {
                if !n.is_used(slot) {
                    continue;
                }
                let (tnear, tfar) = slab::<L, MIXED>(p, n, slot, t_lo, t_far);
                let bits = L::bits(L::and(tnear.le(tfar), active));
                if bits != 0 {
                    *near = tnear;
                    keys[k] = (tnear.lane(bits.trailing_zeros() as usize), slot, bits);
                    k += 1;
                }
            }
            if k > 0 {
                for i in 1..k {
                    let mut j = i;
                    while j > 0 && keys[j - 1].0 > keys[j].0 {
                        keys.swap(j - 1, j);
                        j -= 1;
                    }
                }
                let entry = |(_, slot, rays): (f32, usize, u16)| Entry {
                    child: n.child[slot],
                    count: n.count[slot],
                    rays,
                    tnear: near[slot],
                };
                for &key in keys[1..k].iter().rev() {
                    debug_assert!(sp < STACK, "traversal stack overflow");
                    stack[sp] = MaybeUninit::new(entry(key));
                    sp += 1;
                }
                cur = entry(keys[0]);
                continue;
            }
        }
        // Next: the nearest waiting entry some of whose rays may still find something nearer.
        loop {
            if sp == 0 {
                return;
            }
            sp -= 1;
            // SAFETY: the entries below `sp` were all written.
            let e = unsafe { stack[sp].assume_init() };
            let live = e.rays & L::bits(e.tnear.le(best.t.mul(slack)));
            if live != 0 {
                cur = Entry { rays: live, ..e };
                break;
            }
        }
    }
}

//! What the packet walks do at a leaf: the triangle and sphere tests of sixteen rays at once.
//! Lane by lane these are exactly the single ray's tests (`Triangle4::intersect`,
//! `Sphere::intersect`), operation for operation and in the same order.

use super::lanes::Lanes;
use super::packet::{Best, Packet};
use crate::accel::bvh4::RaySetup;
use crate::accel::{Bvh4, PrimHit};
use crate::geometry::{Ray4, Sphere, Triangle4};
use crate::math::{Interval, Ray};

/// One ray of a packet, taken out of it to finish a subtree alone (`walk.rs`), in the forms
/// the single-ray tests read.
pub(super) struct One {
    pub ray: Ray,
    pub r4: Ray4,
    /// Its slab-test terms, the packet's lane's (the single ray's, bit for bit).
    pub setup: RaySetup,
}

/// A kind of primitive the kernel traces: what it does at a leaf `(child, count)` for the
/// rays in `rays`. Both methods must be `#[inline(always)]` (see `Lanes`).
pub(super) trait Leaves<L: Lanes> {
    /// Improves `best` for the rays that hit one of the leaf's primitives nearer, with the
    /// lowest-index rule for ties.
    fn nearest(
        &self,
        child: u32,
        count: u32,
        rays: u16,
        p: &Packet<L>,
        t_lo: L,
        best: &mut Best<L>,
    );
    /// The rays that hit one of the leaf's primitives inside `(t_lo, t_hi)`.
    fn any(&self, child: u32, count: u32, rays: u16, p: &Packet<L>, t_lo: L, t_hi: L) -> u16;
    /// `nearest` for one ray, with the single ray's test (the scene's `closest`); whether
    /// `best` improved.
    fn nearest_one(&self, child: u32, count: u32, r: &One, t_min: f32, best: &mut PrimHit) -> bool;
    /// `any` for one ray, with the single ray's test (the scene's `any`).
    fn any_one(&self, child: u32, count: u32, r: &One, range: Interval) -> bool;
}

/// Triangle leaves: `child` is a pack of four, `count` its triangles.
pub(super) struct Tris<'a>(pub &'a [Triangle4]);

/// Sphere leaves: `child` is the first sphere, `count` how many.
pub(super) struct Balls<'a>(pub &'a [Sphere]);

impl<L: Lanes> Leaves<L> for Tris<'_> {
    #[inline(always)]
    fn nearest(
        &self,
        child: u32,
        count: u32,
        rays: u16,
        p: &Packet<L>,
        t_lo: L,
        best: &mut Best<L>,
    ) {
        let tri = &self.0[child as usize];
        let rays = p.mask(rays);
        let (count, quads) = leaf_parts(count);
        // Two copies of the loop: a leaf of triangles only (nearly every leaf of a mesh) pays
        // nothing for the parallelograms elsewhere.
        if quads == 0 {
            nearest_in::<L, false>(tri, child, count, 0, rays, p, t_lo, best)
        } else {
            nearest_in::<L, true>(tri, child, count, quads, rays, p, t_lo, best)
        }
    }

    #[inline(always)]
    fn any(&self, child: u32, count: u32, rays: u16, p: &Packet<L>, t_lo: L, t_hi: L) -> u16 {
        let tri = &self.0[child as usize];
        let mut left = rays;
        let (count, quads) = leaf_parts(count);
        for lane in 0..count.min(4) as usize {
            let quad = quads >> lane & 1 == 1;
            let (ok, t, _, _) = triangle_hit(tri, lane, quad, p.mask(left), p, t_lo);
            left &= !L::bits(L::and(ok, t.lt(t_hi)));
            if left == 0 {
                break;
            }
        }
        rays & !left
    }

    #[inline(always)]
    fn nearest_one(&self, child: u32, count: u32, r: &One, t_min: f32, best: &mut PrimHit) -> bool {
        best.offer_pack(self.0, child, count >> Bvh4::TAG_SHIFT, &r.r4, t_min)
    }

    #[inline(always)]
    fn any_one(&self, child: u32, count: u32, r: &One, range: Interval) -> bool {
        self.0[child as usize].any_hit(&r.r4, range.min, range.max, count >> Bvh4::TAG_SHIFT)
    }
}

impl<L: Lanes> Leaves<L> for Balls<'_> {
    #[inline(always)]
    fn nearest(
        &self,
        child: u32,
        count: u32,
        rays: u16,
        p: &Packet<L>,
        t_lo: L,
        best: &mut Best<L>,
    ) {
        let zero = p.splat(0.0);
        let rays = p.mask(rays);
        for index in child..child + count {
            // Upper bounds as the single-ray query sets them: inclusive of the best so far.
            let bound = best.t.next_up_where(best.hit);
            let (cand, t) = sphere_hit(&self.0[index as usize], rays, p, t_lo, bound);
            if L::bits(cand) != 0 {
                best.offer(p.cpu, cand, index, t, zero, zero);
            }
        }
    }

    #[inline(always)]
    fn any(&self, child: u32, count: u32, rays: u16, p: &Packet<L>, t_lo: L, t_hi: L) -> u16 {
        let mut left = rays;
        for k in 0..count {
            let (cand, _) = sphere_hit(&self.0[(child + k) as usize], p.mask(left), p, t_lo, t_hi);
            left &= !L::bits(cand);
            if left == 0 {
                break;
            }
        }
        rays & !left
    }

    #[inline(always)]
    fn nearest_one(&self, child: u32, count: u32, r: &One, t_min: f32, best: &mut PrimHit) -> bool {
        best.offer_spheres(self.0, child, count, &r.ray, t_min)
    }

    #[inline(always)]
    fn any_one(&self, child: u32, count: u32, r: &One, range: Interval) -> bool {
        (child..child + count).any(|k| self.0[k as usize].intersect(&r.ray, range).is_some())
    }
}

/// A sphere against the rays in `rays`: which of them hit it inside `(t_lo, t_hi)`, and where.
/// Lane by lane, exactly the operations of `Sphere::intersect` (glam's `Affine3A`,
/// `Vec3A::dot`), in their order.
#[inline(always)]
fn sphere_hit<L: Lanes>(s: &Sphere, rays: L::M, p: &Packet<L>, t_lo: L, t_hi: L) -> (L::M, L) {
    let m = &s.unit_from_world;
    let (x, y, z, tr) = (
        col(p, m.matrix3.x_axis),
        col(p, m.matrix3.y_axis),
        col(p, m.matrix3.z_axis),
        col(p, m.translation),
    );
    let mut o = [p.splat(0.0); 3];
    let mut d = [p.splat(0.0); 3];
    for k in 0..3 {
        o[k] = x[k]
            .mul(p.o[0])
            .add(y[k].mul(p.o[1]))
            .add(z[k].mul(p.o[2]))
            .add(tr[k]);
        d[k] = x[k].mul(p.d[0]).add(y[k].mul(p.d[1])).add(z[k].mul(p.d[2]));
    }
    let (zero, one) = (p.splat(0.0), p.splat(1.0));
    let a = dot(&d, &d);
    let half_b = dot(&o, &d);
    let c = dot(&o, &o).sub(one);
    let s = half_b.div(a);
    let perp = [
        o[0].sub(s.mul(d[0])),
        o[1].sub(s.mul(d[1])),
        o[2].sub(s.mul(d[2])),
    ];
    let disc = a.mul(one.sub(dot(&perp, &perp)));
    let valid = L::and(rays, disc.nlt(zero));
    let sq = disc.sqrt();
    let nb = half_b.neg();
    let q = L::select(half_b.gt(zero), nb.sub(sq), nb.add(sq));
    let (t0, t1) = (q.div(a), c.div(q));
    let swap = t0.gt(t1);
    let (near, far) = (L::select(swap, t1, t0), L::select(swap, t0, t1));
    let in_near = L::and(near.gt(t_lo), near.lt(t_hi));
    let in_far = L::and(far.gt(t_lo), far.lt(t_hi));
    (
        L::and(valid, L::or(in_near, in_far)),
        L::select(in_near, near, far),
    )
}

/// `Tris::nearest` for a leaf with parallelograms (`QUADS`, the lanes `quads`) or without.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn nearest_in<L: Lanes, const QUADS: bool>(
    tri: &Triangle4,
    child: u32,
    count: u32,
    quads: u32,
    rays: L::M,
    p: &Packet<L>,
    t_lo: L,
    best: &mut Best<L>,
) {
    for lane in 0..count.min(4) as usize {
        let quad = QUADS && quads >> lane & 1 == 1;
        let (ok, t, u, v) = triangle_hit(tri, lane, quad, rays, p, t_lo);
        if L::bits(ok) != 0 {
            best.offer(p.cpu, ok, 4 * child + lane as u32, t, u, v);
        }
    }
}

/// A triangle leaf's count field: its number of lanes and which of them are parallelograms
/// (`Triangles` keeps those bits above the count, `Bvh4::TAG_SHIFT`).
#[inline(always)]
fn leaf_parts(count: u32) -> (u32, u32) {
    (count & Bvh4::COUNT_BITS, count >> Bvh4::TAG_SHIFT)
}

/// Triangle `lane` of `tri` (with `quad`, the parallelogram its edges span) against the rays
/// in `rays`: which of them hit it beyond `t_lo` with barycentrics inside, and the distances
/// and barycentrics. Lane by lane, exactly the operations of `Triangle4::intersect`
/// (Möller–Trumbore with the normal stored), in its order.
#[inline(always)]
fn triangle_hit<L: Lanes>(
    tri: &Triangle4,
    lane: usize,
    quad: bool,
    rays: L::M,
    p: &Packet<L>,
    t_lo: L,
) -> (L::M, L, L, L) {
    let zero = p.splat(0.0);
    let one = p.splat(1.0);
    let (n, e1, ne2, p0) = (
        splat3(p, &tri.n, lane),
        splat3(p, &tri.e1, lane),
        splat3(p, &tri.ne2, lane),
        splat3(p, &tri.p0, lane),
    );
    let d = &p.d;
    let det = dot(d, &n);
    let inv_det = one.div(det);
    let w = [p0[0].sub(p.o[0]), p0[1].sub(p.o[1]), p0[2].sub(p.o[2])];
    let c = cross(&w, d);
    let u = dot(&ne2, &c).mul(inv_det);
    let v = dot(&e1, &c).mul(inv_det);
    let t = dot(&w, &n).mul(inv_det);
    // The scalar test's `det != 0` and `u <= 1` are implied here (see `Triangle4::intersect`).
    let mut ok = L::and(rays, L::and(u.ge(zero), v.ge(zero)));
    let inside = if quad {
        u.max(v).le(one)
    } else {
        u.add(v).le(one)
    };
    ok = L::and(ok, L::and(inside, t.gt(t_lo)));
    (ok, t, u, v)
}

/// `glam`'s `Vec3::cross`, lane by lane.
#[inline(always)]
fn cross<L: Lanes>(a: &[L; 3], b: &[L; 3]) -> [L; 3] {
    [
        a[1].mul(b[2]).sub(b[1].mul(a[2])),
        a[2].mul(b[0]).sub(b[2].mul(a[0])),
        a[0].mul(b[1]).sub(b[0].mul(a[1])),
    ]
}

#[inline(always)]
fn dot<L: Lanes>(a: &[L; 3], b: &[L; 3]) -> L {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}

/// Lane `lane` of a `Triangle4` row, in all sixteen lanes. Read through the rows as arrays:
/// `Vec4`'s own indexing is a `match`, which compiles to a jump through a table for each
/// triangle a leaf tests.
#[inline(always)]
fn splat3<L: Lanes>(p: &Packet<L>, c: &[crate::math::Vec4; 3], lane: usize) -> [L; 3] {
    // Written out: through `c.map` with a closure the AVX2 kernel ran 3% more instructions.
    let [x, y, z]: [&[f32; 4]; 3] = [c[0].as_ref(), c[1].as_ref(), c[2].as_ref()];
    [p.splat(x[lane]), p.splat(y[lane]), p.splat(z[lane])]
}

/// A column of a matrix, each component in all sixteen lanes.
#[inline(always)]
fn col<L: Lanes>(p: &Packet<L>, v: glam::Vec3A) -> [L; 3] {
    [p.splat(v.x), p.splat(v.y), p.splat(v.z)]
}

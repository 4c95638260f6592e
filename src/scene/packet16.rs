//! Sixteen camera rays through the triangle BVH at once, one ray per AVX-512 lane: each child
//! box is tested against all sixteen rays with one instruction per term, and each triangle of
//! a leaf against all the rays that enter the leaf. A 4x4 pixel block is one such packet.
//!
//! Per lane the arithmetic is exactly the single-ray walk's (`RaySetup::test`) and the single
//! ray's triangle test (`Triangle4::intersect`), and ties between equally near triangles go to
//! the lowest index as in `Mesh::leaf_hit`, so each ray gets bit for bit what it gets alone.
//! CPUs without AVX-512 (and other architectures) use the 4-wide quad packets instead.

use super::mesh::MeshHit;
use crate::accel::Bvh4;
use crate::geometry::Triangle4;
use crate::math::{Interval, Ray};

/// Whether this CPU runs the sixteen-lane kernel.
pub fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The nearest hits of sixteen rays; `None` when the CPU lacks AVX-512 or the rays' directions
/// differ in sign on some axis.
#[inline]
pub fn closest16(
    bvh: &Bvh4,
    blocks: &[Triangle4],
    rays: &[Ray; 16],
    range: Interval,
) -> Option<[Option<MeshHit>; 16]> {
    #[cfg(target_arch = "x86_64")]
    {
        if available() {
            // SAFETY: the CPU has AVX-512F, the only feature the kernel is compiled for.
            return unsafe { avx512::closest16(bvh, blocks, rays, range) };
        }
    }
    let _ = (bvh, blocks, rays, range);
    None
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::MeshHit;
    use crate::accel::bvh4::{safe_recip, Node4, CULL_SLACK, STACK};
    use crate::accel::Bvh4;
    use crate::geometry::Triangle4;
    use crate::math::{Interval, Ray};
    use std::arch::x86_64::*;
    use std::mem::MaybeUninit;

    const NO_HIT: u32 = u32::MAX;

    /// Sixteen values of one ray component, lane `i` for ray `i`.
    #[inline(always)]
    fn lanes(f: impl Fn(usize) -> f32) -> [f32; 16] {
        std::array::from_fn(f)
    }

    #[derive(Clone, Copy)]
    struct Entry {
        child: u32,
        count: u32,
        /// The rays that enter it.
        rays: __mmask16,
        /// The nearest of their entry distances.
        t: f32,
    }

    struct Packet {
        /// The bounds row of the near plane per axis, shared by all sixteen rays.
        near: [usize; 3],
        inv: [__m512; 3],
        oi: [__m512; 3],
        o: [__m512; 3],
        d: [__m512; 3],
    }

    /// The per-lane nearest hit so far; its distance is the walk's `t_max`.
    struct Best {
        t: __m512,
        u: __m512,
        v: __m512,
        index: __m512i,
        hit: __mmask16,
    }

    #[target_feature(enable = "avx512f")]
    pub(super) fn closest16(
        bvh: &Bvh4,
        blocks: &[Triangle4],
        rays: &[Ray; 16],
        range: Interval,
    ) -> Option<[Option<MeshHit>; 16]> {
        let inv = rays.map(|r| safe_recip(r.dir));
        let mut near = [0usize; 3];
        for (k, slot) in near.iter_mut().enumerate() {
            let positive = inv[0][k] >= 0.0;
            if inv.iter().any(|i| (i[k] >= 0.0) != positive) {
                return None;
            }
            *slot = if positive { 2 * k } else { 2 * k + 1 };
        }
        let load = |a: [f32; 16]| {
            // SAFETY: an unaligned load of sixteen floats from an array of sixteen.
            unsafe { _mm512_loadu_ps(a.as_ptr()) }
        };
        let p = Packet {
            near,
            inv: std::array::from_fn(|k| load(lanes(|i| inv[i][k]))),
            oi: std::array::from_fn(|k| load(lanes(|i| rays[i].origin[k] * inv[i][k]))),
            o: std::array::from_fn(|k| load(lanes(|i| rays[i].origin[k]))),
            d: std::array::from_fn(|k| load(lanes(|i| rays[i].dir[k]))),
        };
        let mut best = Best {
            t: _mm512_set1_ps(range.max),
            u: _mm512_setzero_ps(),
            v: _mm512_setzero_ps(),
            index: _mm512_set1_epi32(NO_HIT as i32),
            hit: 0,
        };
        if !bvh.nodes.is_empty() {
            walk(&bvh.nodes, blocks, &p, range.min, &mut best);
        }
        let mut t = [0.0f32; 16];
        let mut u = [0.0f32; 16];
        let mut v = [0.0f32; 16];
        let mut index = [0u32; 16];
        // SAFETY: unaligned stores of sixteen lanes into arrays of sixteen.
        unsafe {
            _mm512_storeu_ps(t.as_mut_ptr(), best.t);
            _mm512_storeu_ps(u.as_mut_ptr(), best.u);
            _mm512_storeu_ps(v.as_mut_ptr(), best.v);
            _mm512_storeu_si512(index.as_mut_ptr().cast(), best.index);
        }
        Some(std::array::from_fn(|i| {
            (best.hit >> i & 1 == 1).then_some((index[i], t[i], u[i], v[i]))
        }))
    }

    /// Nearest children first; a leaf is tested for exactly the rays that enter its box before
    /// their current nearest hit.
    #[target_feature(enable = "avx512f")]
    fn walk(nodes: &[Node4], blocks: &[Triangle4], p: &Packet, t_min: f32, best: &mut Best) {
        let mut stack = [MaybeUninit::<Entry>::uninit(); STACK];
        let mut sp = 0usize;
        let mut cur = Entry {
            child: 0,
            count: 0,
            rays: 0xFFFF,
            t: t_min,
        };
        let t_lo = _mm512_set1_ps(t_min);
        let slack = _mm512_set1_ps(CULL_SLACK);
        loop {
            if cur.count > 0 {
                leaf(&blocks[cur.child as usize], cur, p, t_lo, best);
            } else {
                let n = &nodes[cur.child as usize];
                let mut hits = [cur; 4];
                let mut k = 0;
                let t_far = _mm512_mul_ps(best.t, slack);
                for slot in 0..4 {
                    if !n.is_used(slot) {
                        continue;
                    }
                    let mut tnear = t_lo;
                    let mut tfar = t_far;
                    for axis in 0..3 {
                        let nr = p.near[axis];
                        let lo = _mm512_set1_ps(n.bounds[nr][slot]);
                        let hi = _mm512_set1_ps(n.bounds[nr ^ 1][slot]);
                        let lo = _mm512_sub_ps(_mm512_mul_ps(lo, p.inv[axis]), p.oi[axis]);
                        let hi = _mm512_sub_ps(_mm512_mul_ps(hi, p.inv[axis]), p.oi[axis]);
                        tnear = _mm512_max_ps(tnear, lo);
                        tfar = _mm512_min_ps(tfar, hi);
                    }
                    let m = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(cur.rays, tnear, tfar);
                    if m != 0 {
                        hits[k] = Entry {
                            child: n.child[slot],
                            count: n.count[slot],
                            rays: m,
                            t: _mm512_mask_reduce_min_ps(m, tnear),
                        };
                        k += 1;
                    }
                }
                if k > 0 {
                    for i in 1..k {
                        let mut j = i;
                        while j > 0 && hits[j - 1].t > hits[j].t {
                            hits.swap(j - 1, j);
                            j -= 1;
                        }
                    }
                    for e in hits[1..k].iter().rev() {
                        if sp < STACK {
                            stack[sp] = MaybeUninit::new(*e);
                            sp += 1;
                        }
                    }
                    cur = hits[0];
                    continue;
                }
            }
            // Next: the nearest waiting entry some of whose rays may still find something nearer.
            loop {
                if sp == 0 {
                    return;
                }
                sp -= 1;
                // SAFETY: entries below `sp` were all written.
                let e = unsafe { stack[sp].assume_init() };
                if e.t <= _mm512_mask_reduce_max_ps(e.rays, best.t) * CULL_SLACK {
                    cur = e;
                    break;
                }
            }
        }
    }

    /// The leaf's triangles against the rays in `e.rays`, in lane order.
    #[target_feature(enable = "avx512f")]
    fn leaf(tri: &Triangle4, e: Entry, p: &Packet, t_lo: __m512, best: &mut Best) {
        let zero = _mm512_setzero_ps();
        let one = _mm512_set1_ps(1.0);
        let (mul, sub, add) = (_mm512_mul_ps, _mm512_sub_ps, _mm512_add_ps);
        for lane in 0..e.count.min(4) as usize {
            let s = |c: &[crate::math::Vec4; 3], k: usize| _mm512_set1_ps(c[k][lane]);
            let e1 = [s(&tri.e1, 0), s(&tri.e1, 1), s(&tri.e1, 2)];
            let e2 = [s(&tri.e2, 0), s(&tri.e2, 1), s(&tri.e2, 2)];
            let d = &p.d;
            // Lane by lane, exactly the operations of `Triangle4::intersect`, in its order.
            let pvec = [
                sub(mul(d[1], e2[2]), mul(e2[1], d[2])),
                sub(mul(d[2], e2[0]), mul(e2[2], d[0])),
                sub(mul(d[0], e2[1]), mul(e2[0], d[1])),
            ];
            let det = add(
                add(mul(e1[0], pvec[0]), mul(e1[1], pvec[1])),
                mul(e1[2], pvec[2]),
            );
            let inv_det = _mm512_div_ps(one, det);
            let tvec = [
                sub(p.o[0], s(&tri.p0, 0)),
                sub(p.o[1], s(&tri.p0, 1)),
                sub(p.o[2], s(&tri.p0, 2)),
            ];
            let u = mul(
                add(
                    add(mul(tvec[0], pvec[0]), mul(tvec[1], pvec[1])),
                    mul(tvec[2], pvec[2]),
                ),
                inv_det,
            );
            let qvec = [
                sub(mul(tvec[1], e1[2]), mul(e1[1], tvec[2])),
                sub(mul(tvec[2], e1[0]), mul(e1[2], tvec[0])),
                sub(mul(tvec[0], e1[1]), mul(e1[0], tvec[1])),
            ];
            let v = mul(
                add(
                    add(mul(d[0], qvec[0]), mul(d[1], qvec[1])),
                    mul(d[2], qvec[2]),
                ),
                inv_det,
            );
            let t = mul(
                add(
                    add(mul(e2[0], qvec[0]), mul(e2[1], qvec[1])),
                    mul(e2[2], qvec[2]),
                ),
                inv_det,
            );
            let mut ok = _mm512_mask_cmp_ps_mask::<_CMP_NEQ_UQ>(e.rays, det, zero);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_GE_OQ>(ok, u, zero);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(ok, u, one);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_GE_OQ>(ok, v, zero);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(ok, add(u, v), one);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_GT_OQ>(ok, t, t_lo);
            if ok == 0 {
                continue;
            }
            // Nearer, or as near with a lower index (`Mesh::leaf_hit`'s rule).
            let index = 4 * e.child + lane as u32;
            let index_v = _mm512_set1_epi32(index as i32);
            let nearer = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(ok, t, best.t);
            let tie = _mm512_mask_cmp_ps_mask::<_CMP_EQ_OQ>(ok & best.hit, t, best.t);
            let tie = _mm512_mask_cmpgt_epu32_mask(tie, best.index, index_v);
            let take = nearer | tie;
            if take != 0 {
                best.t = _mm512_mask_mov_ps(best.t, take, t);
                best.u = _mm512_mask_mov_ps(best.u, take, u);
                best.v = _mm512_mask_mov_ps(best.v, take, v);
                best.index = _mm512_mask_mov_epi32(best.index, take, index_v);
                best.hit |= take;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Triangle;
    use crate::math::Vec3;
    use crate::scene::mesh::Mesh;
    use crate::scene::PrimInfo;
    use crate::test_rng::Lcg;

    fn key(h: Option<MeshHit>) -> Option<(u32, u32, u32, u32)> {
        h.map(|(i, t, u, v)| (i, t.to_bits(), u.to_bits(), v.to_bits()))
    }

    /// Small random triangles, a third of them given six times over (more than a leaf holds),
    /// and copies of one large triangle among them, so that rays meet equally near triangles
    /// in different leaves and the tie rule decides; and packets of sixteen rays of
    /// one direction octant from a common origin, as camera rays are.
    #[test]
    fn sixteen_lanes_give_the_single_ray_answers() {
        if !available() {
            eprintln!("skipped: this CPU has no AVX-512, the sixteen-lane kernel is not used");
            return;
        }
        let mut g = Lcg(11);
        let mut tris = Vec::new();
        for i in 0..3000 {
            let c = (g.vec() * 2.0 - Vec3::ONE) * 4.0;
            let t = Triangle::new(c, c + g.vec() * 0.6, c + g.vec() * 0.6);
            tris.push(t);
            if i % 3 == 0 {
                for _ in 0..5 {
                    tris.push(t);
                }
            }
            if i % 100 == 0 {
                // Copies of one large triangle, grouped with different small ones.
                tris.push(Triangle::new(
                    Vec3::new(-4.0, -4.0, 0.1),
                    Vec3::new(4.0, -4.0, 0.1),
                    Vec3::new(0.0, 4.0, 0.1),
                ));
            }
        }
        let info = PrimInfo {
            material: 0,
            normals: PrimInfo::FLAT,
        };
        let mesh = Mesh::new(tris.clone(), vec![info; tris.len()]);
        let mut hits = 0;
        for k in 0..400 {
            let origin = (g.vec() * 2.0 - Vec3::ONE) * 8.0;
            let toward = (g.vec() * 2.0 - Vec3::ONE) * 2.0;
            let spread = if k % 2 == 0 { 0.05 } else { 0.6 };
            let rays: [Ray; 16] = std::array::from_fn(|i| {
                let jitter = Vec3::new((i % 4) as f32, (i / 4) as f32, g.next()) * spread;
                Ray::new(origin, (toward + jitter - origin).normalize())
            });
            let range = match k % 3 {
                0 => Interval::POSITIVE,
                1 => Interval::new(0.5, f32::INFINITY),
                _ => Interval::new(0.0, 9.0),
            };
            let Some(got) = closest16(&mesh.bvh, &mesh.blocks, &rays, range) else {
                continue;
            };
            for (i, ray) in rays.iter().enumerate() {
                let one = mesh.closest(ray, range);
                hits += usize::from(one.is_some());
                assert_eq!(key(got[i]), key(one), "packet {k}, ray {i}");
            }
            // The 4-wide quads, for the same rays, agree too.
            for q in 0..4 {
                let quad = [0, 1, 2, 3].map(|i| rays[4 * q + i]);
                let four = mesh.closest_packet(&[quad], range);
                for i in 0..4 {
                    assert_eq!(key(four[0][i]), key(got[4 * q + i]), "packet {k}, quad {q}");
                }
            }
        }
        assert!(hits > 1000, "only {hits} hits: the test does not test much");
    }

    #[test]
    fn mixed_direction_signs_are_refused() {
        let mesh = Mesh::default();
        let rays: [Ray; 16] = std::array::from_fn(|i| {
            Ray::new(Vec3::ZERO, Vec3::new(i as f32 - 7.5, 1.0, 1.0).normalize())
        });
        assert!(closest16(&mesh.bvh, &mesh.blocks, &rays, Interval::POSITIVE).is_none());
    }
}

//! A packet's rays as the kernel reads them: prepared once per `RayPacket` as rows of sixteen
//! (`Rows`), loaded into lanes per query (`Packet`), and the per-lane nearest hit (`Best`).

use super::lanes::Lanes;

/// The packet's rays, a row of sixteen lanes per component, as they were handed over: what
/// lanes outside `lanes` hold does not matter (`Packet::new` fills them).
/// Borrowed, so that rays already laid out as rows (a shadow packet's) are read where they are.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rows<'a> {
    /// Origins.
    pub o: &'a [[f32; 16]; 3],
    /// Directions.
    pub d: &'a [[f32; 16]; 3],
    /// The lanes that hold a ray.
    pub lanes: u16,
}

/// The rows loaded into lanes, with the CPU token that made them.
pub(super) struct Packet<L: Lanes> {
    pub cpu: L::Cpu,
    /// The bounds row of the near plane per axis, shared by all sixteen rays, when their
    /// directions agree in sign on every axis (`mixed` false).
    pub near: [usize; 3],
    /// Whether some axis has directions of both signs.
    pub mixed: bool,
    /// Direction reciprocals, as `safe_recip` gives them.
    pub inv: [L; 3],
    /// Origin times reciprocal.
    pub oi: [L; 3],
    pub o: [L; 3],
    pub d: [L; 3],
}

impl<L: Lanes> Packet<L> {
    /// The rows in lanes, the lanes outside `rows.lanes` given a copy of the first ray inside
    /// (so that they do not spoil the packet's direction signs), and the slab test's terms:
    /// per lane exactly `safe_recip` and the single ray's products.
    #[inline(always)]
    pub fn new(cpu: L::Cpu, rows: &Rows<'_>) -> Packet<L> {
        let first = (rows.lanes.trailing_zeros() as usize).min(15);
        let inside = L::mask(cpu, rows.lanes);
        // A function, not a closure, so that it is inlined for every kernel (as a closure the
        // AVX2 kernel called it, and took its two registers back through memory).
        #[inline(always)]
        fn fill<L: Lanes>(cpu: L::Cpu, inside: L::M, first: usize, r: &[[f32; 16]; 3]) -> [L; 3] {
            let mut out = [L::splat(cpu, 0.0); 3];
            for (o, r) in out.iter_mut().zip(r) {
                *o = L::select(inside, L::load(cpu, r), L::splat(cpu, r[first]));
            }
            out
        }
        let o = fill::<L>(cpu, inside, first, rows.o);
        let d = fill::<L>(cpu, inside, first, rows.d);
        let (zero, one, tiny) = (L::splat(cpu, 0.0), L::splat(cpu, 1.0), L::splat(cpu, 1e-20));
        let mut inv = [zero; 3];
        let mut oi = [zero; 3];
        let mut near = [0; 3];
        let mut mixed = false;
        for k in 0..3 {
            // `safe_recip1`: 1 / (|x| max 1e-20, with x's sign). The SSE maximum answers its
            // second operand for NaN, as `f32::max` answers the number.
            inv[k] = one.div(d[k].copysign(zero).max(tiny).copysign(d[k]));
            oi[k] = o[k].mul(inv[k]);
            let positive = L::bits(inv[k].ge(zero));
            mixed |= positive != 0 && positive != 0xFFFF;
            near[k] = if positive & 1 == 1 { 2 * k } else { 2 * k + 1 };
        }
        Packet {
            cpu,
            near,
            mixed,
            inv,
            oi,
            o,
            d,
        }
    }

    /// `x` in every lane.
    #[inline(always)]
    pub fn splat(&self, x: f32) -> L {
        L::splat(self.cpu, x)
    }

    /// The mask of the lanes in `bits`.
    #[inline(always)]
    pub fn mask(&self, bits: u16) -> L::M {
        L::mask(self.cpu, bits)
    }
}

/// No primitive hit yet.
pub(super) const NO_HIT: u32 = u32::MAX;

/// The per-lane nearest hit so far; its distance is the walk's `t_max`.
pub(super) struct Best<L: Lanes> {
    pub t: L,
    pub u: L,
    pub v: L,
    pub index: L::I,
    pub hit: L::M,
}

impl<L: Lanes> Best<L> {
    /// No hit yet, lane `i` looking no further than `t_max[i]`.
    #[inline(always)]
    pub fn none(cpu: L::Cpu, t_max: &[f32; 16]) -> Best<L> {
        Best {
            t: L::load(cpu, t_max),
            u: L::splat(cpu, 0.0),
            v: L::splat(cpu, 0.0),
            index: L::isplat(cpu, NO_HIT),
            hit: L::mask(cpu, 0),
        }
    }

    /// Primitive `index` hit at `t` (barycentrics `u`, `v`) by the lanes in `cand`: taken
    /// where it is nearer, or as near with a lower index (the single-ray tie rule).
    #[inline(always)]
    pub fn offer(&mut self, cpu: L::Cpu, cand: L::M, index: u32, t: L, u: L, v: L) {
        let index = L::isplat(cpu, index);
        let nearer = L::and(cand, t.lt(self.t));
        let tie = L::and(L::and(cand, self.hit), t.eq(self.t));
        let take = L::or(nearer, L::igt(tie, self.index, index));
        if L::bits(take) != 0 {
            self.t = L::select(take, t, self.t);
            self.u = L::select(take, u, self.u);
            self.v = L::select(take, v, self.v);
            self.index = L::iselect(take, index, self.index);
            self.hit = L::or(self.hit, take);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh4::safe_recip1;
    use crate::accel::packet16::{Kernel, LaneFn, run_lanes};

    /// A packet's prepared lanes, as plain rows.
    struct Prepared<'a>(&'a Rows<'a>);

    type Out = ([[u32; 16]; 3], [[u32; 16]; 3], [usize; 3], bool);

    impl LaneFn for Prepared<'_> {
        type Out = Out;
        #[inline(always)]
        fn call<L: Lanes>(self, cpu: L::Cpu) -> Out {
            let p = Packet::<L>::new(cpu, self.0);
            let (mut inv, mut oi) = ([[0u32; 16]; 3], [[0u32; 16]; 3]);
            for k in 0..3 {
                for i in 0..16 {
                    inv[k][i] = p.inv[k].lane(i).to_bits();
                    oi[k][i] = p.oi[k].lane(i).to_bits();
                }
            }
            (inv, oi, p.near, p.mixed)
        }
    }

    /// Every kernel prepares the slab test's terms bit for bit as a single ray does
    /// (`safe_recip`), zeros of both signs, tiny, huge, infinite and NaN components included,
    /// and fills the lanes left out with the first ray inside.
    #[test]
    fn every_kernel_prepares_lanes_as_a_single_ray_does() {
        let odd = [
            0.0,
            -0.0,
            1e-30,
            -1e-30,
            1e-20,
            f32::MIN_POSITIVE,
            -3.5,
            2.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            1e30,
            -0.25,
            7.0,
            -1.0,
        ];
        for lanes in [0xFFFFu16, 0x0001, 0x8000, 0x0F0F, 0x1234] {
            for shift in 0..3 {
                let mut o = [[0.0f32; 16]; 3];
                let mut d = [[0.0f32; 16]; 3];
                for k in 0..3 {
                    for i in 0..16 {
                        d[k][i] = odd[(i + 5 * k + shift) % 16];
                        o[k][i] = (i as f32 - 7.5) * (k as f32 + 1.0);
                    }
                }
                let rows = Rows {
                    o: &o,
                    d: &d,
                    lanes,
                };
                let first = lanes.trailing_zeros() as usize;
                let lane_of = |i: usize| if lanes >> i & 1 == 1 { i } else { first };
                let mut want_inv = [[0u32; 16]; 3];
                let mut want_oi = [[0u32; 16]; 3];
                let mut want_near = [0; 3];
                let mut want_mixed = false;
                for k in 0..3 {
                    let inv: [f32; 16] = std::array::from_fn(|i| safe_recip1(d[k][lane_of(i)]));
                    for i in 0..16 {
                        want_inv[k][i] = inv[i].to_bits();
                        want_oi[k][i] = (o[k][lane_of(i)] * inv[i]).to_bits();
                    }
                    let positive = inv.iter().filter(|&&x| x >= 0.0).count();
                    want_mixed |= positive != 0 && positive != 16;
                    want_near[k] = if inv[0] >= 0.0 { 2 * k } else { 2 * k + 1 };
                }
                for kernel in Kernel::available() {
                    let (inv, oi, near, mixed) = run_lanes(kernel, Prepared(&rows));
                    let at = format!("{kernel:?}, lanes {lanes:#06x}, shift {shift}");
                    assert_eq!(inv, want_inv, "reciprocals, {at}");
                    assert_eq!(oi, want_oi, "origin terms, {at}");
                    assert_eq!(near, want_near, "near planes, {at}");
                    assert_eq!(mixed, want_mixed, "mixed signs, {at}");
                }
            }
        }
    }
}

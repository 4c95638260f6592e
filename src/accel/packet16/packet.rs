//! A packet's rays as the kernel reads them: prepared once per `RayPacket` as rows of sixteen
//! (`Rows`), loaded into lanes per query (`Packet`), and the per-lane nearest hit (`Best`).

use super::lanes::{Gather, Lanes, Squeeze};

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

    /// The packet's lanes that `g` gathers, as a packet of their own (the same near planes
    /// and mixed signs, which serve any of the lanes).
    #[inline(always)]
    pub fn squeeze<S: Squeeze<L>>(&self, g: &Gather) -> Packet<S> {
        let rows = |r: &[L; 3]| {
            [
                S::squeeze(r[0], g),
                S::squeeze(r[1], g),
                S::squeeze(r[2], g),
            ]
        };
        Packet {
            cpu: self.cpu,
            near: self.near,
            mixed: self.mixed,
            inv: rows(&self.inv),
            oi: rows(&self.oi),
            o: rows(&self.o),
            d: rows(&self.d),
        }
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

    /// The nearest hits of the lanes `g` gathers.
    #[inline(always)]
    pub fn squeeze<S: Squeeze<L>>(&self, g: &Gather) -> Best<S> {
        Best {
            t: S::squeeze(self.t, g),
            u: S::squeeze(self.u, g),
            v: S::squeeze(self.v, g),
            index: S::squeeze_i(self.index, g),
            hit: S::squeeze_m(self.hit, g),
        }
    }

    /// The gathered lanes' nearest hits set to `b`'s.
    #[inline(always)]
    pub fn spread<S: Squeeze<L>>(&mut self, b: Best<S>, g: &Gather) {
        self.t = S::spread(b.t, self.t, g);
        self.u = S::spread(b.u, self.u, g);
        self.v = S::spread(b.v, self.v, g);
        self.index = S::spread_i(b.index, self.index, g);
        self.hit = S::spread_m(b.hit, self.hit, g);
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

    /// Squeezes `rays` of a row of sixteen distinct values and of a packet's nearest hits,
    /// then spreads changed values back: the lanes of `(squeezed, spread)` as bits.
    struct SqueezeRound(u16);

    impl LaneFn for SqueezeRound {
        type Out = Option<([u32; 8], [u32; 16], [u32; 16], u16)>;
        #[inline(always)]
        fn call<L: Lanes>(self, cpu: L::Cpu) -> Self::Out {
            if !L::SQUEEZES {
                return None;
            }
            let row: [f32; 16] = std::array::from_fn(|i| 100.0 + i as f32);
            let g = Gather::new(self.0);
            let x = L::load(cpu, &row);
            let small = <L::Small as Squeeze<L>>::squeeze(x, &g);
            let got: [u32; 8] = std::array::from_fn(|j| small.lane(j).to_bits());
            // Each gathered lane's value negated, spread back over the row.
            let back = <L::Small as Squeeze<L>>::spread(small.neg(), x, &g);
            let spread: [u32; 16] = std::array::from_fn(|i| back.lane(i).to_bits());
            // A nearest hit through a squeeze: the gathered lanes' indices and hits replaced.
            let mut best = Best::<L>::none(cpu, &row);
            let mut b = best.squeeze::<L::Small>(&g);
            b.index = <L::Small as Lanes>::isplat(cpu, 7);
            b.hit = <L::Small as Lanes>::mask(cpu, g.small);
            best.spread(b, &g);
            let mut index = [0u32; 16];
            L::istore(best.index, &mut index);
            Some((got, spread, index, L::bits(best.hit)))
        }
    }

    /// Where a kernel squeezes (AVX2), up to eight of sixteen lanes go to the first lanes of
    /// eight in order, and back to where they were, the other lanes kept.
    #[test]
    fn squeezed_lanes_are_the_gathered_lanes_and_go_back() {
        let mut tested = 0;
        for rays in [
            0x0001u16, 0x8000, 0x00FF, 0xFF00, 0x8421, 0x1248, 0xA0C1, 0x0180,
        ] {
            let lanes: Vec<usize> = (0..16).filter(|i| rays >> i & 1 == 1).collect();
            for kernel in Kernel::available() {
                let Some((got, spread, index, hit)) = run_lanes(kernel, SqueezeRound(rays)) else {
                    continue;
                };
                tested += 1;
                for (j, &i) in lanes.iter().enumerate() {
                    assert_eq!(
                        got[j],
                        (100.0 + i as f32).to_bits(),
                        "{rays:#06x}: lane {j}"
                    );
                }
                for i in 0..16 {
                    let want = if rays >> i & 1 == 1 {
                        -(100.0 + i as f32)
                    } else {
                        100.0 + i as f32
                    };
                    assert_eq!(spread[i], want.to_bits(), "{rays:#06x}: spread lane {i}");
                    let want = if rays >> i & 1 == 1 { 7 } else { NO_HIT };
                    assert_eq!(index[i], want, "{rays:#06x}: index of lane {i}");
                }
                assert_eq!(hit, rays, "{rays:#06x}: hits");
            }
        }
        let avx2 = Kernel::available().contains(&Kernel::Avx2);
        assert!(!avx2 || tested == 8, "{tested} squeezes tested");
    }
}

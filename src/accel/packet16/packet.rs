//! A packet's rays as the kernel reads them: prepared once per `RayPacket` as rows of sixteen
//! (`Rows`), loaded into lanes per query (`Packet`), and the per-lane nearest hit (`Best`).

use super::lanes::Lanes;
use crate::accel::bvh4::safe_recip1;

/// The packet's rays, a row of sixteen lanes per component.
#[derive(Clone, Debug)]
pub(super) struct Rows {
    /// The bounds row of the near plane per axis, shared by all sixteen rays, when their
    /// directions agree in sign on every axis (`mixed` false).
    pub near: [usize; 3],
    /// Whether some axis has directions of both signs.
    pub mixed: bool,
    /// Direction reciprocals, as `safe_recip` gives them.
    pub inv: [[f32; 16]; 3],
    /// Origin times reciprocal.
    pub oi: [[f32; 16]; 3],
    /// Origins.
    pub o: [[f32; 16]; 3],
    /// Directions.
    pub d: [[f32; 16]; 3],
}

impl Rows {
    /// The rows of sixteen rays given as rows of origins and directions.
    #[inline]
    pub fn from_rows(o: [[f32; 16]; 3], d: [[f32; 16]; 3]) -> Rows {
        let mut s = Rows {
            near: [0; 3],
            mixed: false,
            inv: [[0.0; 16]; 3],
            oi: [[0.0; 16]; 3],
            o,
            d,
        };
        // Row by row, so that it vectorises; per lane exactly `safe_recip`.
        for k in 0..3 {
            for i in 0..16 {
                s.inv[k][i] = safe_recip1(s.d[k][i]);
                s.oi[k][i] = s.o[k][i] * s.inv[k][i];
            }
            let positive = s.inv[k].iter().filter(|&&x| x >= 0.0).count();
            s.mixed |= positive != 0 && positive != 16;
            s.near[k] = if s.inv[k][0] >= 0.0 { 2 * k } else { 2 * k + 1 };
        }
        s
    }
}

/// The rows loaded into lanes, with the CPU token that made them.
pub(super) struct Packet<L: Lanes> {
    pub cpu: L::Cpu,
    pub near: [usize; 3],
    pub inv: [L; 3],
    pub oi: [L; 3],
    pub o: [L; 3],
    pub d: [L; 3],
}

impl<L: Lanes> Packet<L> {
    #[inline(always)]
    pub fn new(cpu: L::Cpu, s: &Rows) -> Packet<L> {
        Packet {
            cpu,
            near: s.near,
            inv: load3(cpu, &s.inv),
            oi: load3(cpu, &s.oi),
            o: load3(cpu, &s.o),
            d: load3(cpu, &s.d),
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

/// Three rows as lanes. (A function, not a closure: a closure would be compiled on its own,
/// without the entry point's instruction set, and called rather than inlined.)
#[inline(always)]
fn load3<L: Lanes>(cpu: L::Cpu, r: &[[f32; 16]; 3]) -> [L; 3] {
    [
        L::load(cpu, &r[0]),
        L::load(cpu, &r[1]),
        L::load(cpu, &r[2]),
    ]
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

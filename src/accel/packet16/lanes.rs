//! `Lanes`: sixteen `f32` lanes, with a lane mask type and sixteen `u32` lanes, as the packet
//! kernel needs them. The kernel is written once over this trait; each instruction set has an
//! implementation (`x86.rs`: AVX-512, AVX2; `portable.rs`: plain arrays, for any CPU).
//!
//! Soundness by type: the instruction sets' values can only be made by the constructors that
//! take a `Cpu` token (`splat`, `load`, `mask`, `isplat`), and a token only by a check that the
//! CPU runs the instructions. So a lane value proves that its intrinsics may run, and every
//! method on values is safe to call from anywhere. Every method is `#[inline(always)]`, so that
//! it is compiled into the entry points, which enable the instruction set.

/// Sixteen `f32` lanes. Arithmetic and comparisons are IEEE single precision lane by lane,
/// exactly as scalar Rust computes them (no fused multiply-add), so a lane gives bit for bit
/// what a single ray's code gives.
pub(crate) trait Lanes: Copy {
    /// Proof that this CPU runs the lane type's instructions (zero-sized).
    type Cpu: Copy;
    /// A mask of lanes.
    type M: Copy;
    /// Sixteen `u32` lanes.
    type I: Copy;
    /// Whether subtrees that few rays enter are walked with those rays gathered into a
    /// smaller lane type (`Small`): where that costs fewer instructions (AVX2, whose sixteen
    /// lanes are two registers and eight are one).
    const SQUEEZES: bool;
    /// Where `SQUEEZES`: eight lanes in one register, into which up to eight rays of the
    /// sixteen are gathered (`Squeeze`) to walk a subtree alone; else `Self`.
    type Small: Squeeze<Self>;
    /// `x` in every lane.
    fn splat(cpu: Self::Cpu, x: f32) -> Self;
    /// The sixteen values of `a`.
    fn load(cpu: Self::Cpu, a: &[f32; 16]) -> Self;
    /// The mask with lane `i` set where bit `i` of `bits` is.
    fn mask(cpu: Self::Cpu, bits: u16) -> Self::M;
    /// `x` in every integer lane.
    fn isplat(cpu: Self::Cpu, x: u32) -> Self::I;
    /// Writes the lanes to `a`.
    fn store(self, a: &mut [f32; 16]);
    /// Lane-wise `+`.
    fn add(self, o: Self) -> Self;
    /// Lane-wise `-`.
    fn sub(self, o: Self) -> Self;
    /// Lane-wise `*`.
    fn mul(self, o: Self) -> Self;
    /// Lane-wise `/`.
    fn div(self, o: Self) -> Self;
    /// Lane-wise square root.
    fn sqrt(self) -> Self;
    /// The sign flipped (as `-x` does, zeros included).
    fn neg(self) -> Self;
    /// The magnitude of `self` with the sign bit of `s`, as `f32::copysign` gives it.
    fn copysign(self, s: Self) -> Self;
    /// The next float up in the lanes of `m`, which hold positive finite values.
    fn next_up_where(self, m: Self::M) -> Self;
    /// `self < o ? self : o`, the SSE minimum.
    fn min(self, o: Self) -> Self;
    /// `self > o ? self : o`, the SSE maximum.
    fn max(self, o: Self) -> Self;
    /// Lane-wise `<=` (false for NaN).
    fn le(self, o: Self) -> Self::M;
    /// Lane-wise `<` (false for NaN).
    fn lt(self, o: Self) -> Self::M;
    /// Lane-wise `>=` (false for NaN).
    fn ge(self, o: Self) -> Self::M;
    /// Lane-wise `>` (false for NaN).
    fn gt(self, o: Self) -> Self::M;
    /// Lane-wise `==` (false for NaN).
    fn eq(self, o: Self) -> Self::M;
    /// Unordered not-equal: true for NaN, as `!=` is.
    fn ne(self, o: Self) -> Self::M;
    /// Not less than: true for NaN, as `!(a < b)` is.
    fn nlt(self, o: Self) -> Self::M;
    /// Lanes in both masks.
    fn and(a: Self::M, b: Self::M) -> Self::M;
    /// Lanes in either mask.
    fn or(a: Self::M, b: Self::M) -> Self::M;
    /// The mask as bits, bit `i` for lane `i`.
    fn bits(m: Self::M) -> u16;
    /// Lanes of `a` where `m` is set, of `b` elsewhere.
    fn select(m: Self::M, a: Self, b: Self) -> Self;
    /// Lane `i`.
    fn lane(self, i: usize) -> f32;
    /// Integer lanes of `a` where `m` is set, of `b` elsewhere.
    fn iselect(m: Self::M, a: Self::I, b: Self::I) -> Self::I;
    /// Lanes in `m` where `a > b`; the lanes compared hold indices below 2^31.
    fn igt(m: Self::M, a: Self::I, b: Self::I) -> Self::M;
    /// Writes the integer lanes to `out`.
    fn istore(a: Self::I, out: &mut [u32; 16]);
    /// Per lane the exponent and the mantissa bits of a positive finite `x`: `e` (as a float)
    /// and `m` in [1, 2), with `x = m · 2^e` for normal `x`, as `fast::log2` takes them apart.
    fn split_exponent(self) -> (Self, Self);
    /// Per lane `x as i32 as f32` (toward zero), for |x| < 2^31.
    fn trunc(self) -> Self;
    /// Per lane 2^k for whole-numbered `k` in [-126, 127], made from the exponent bits.
    fn exp2i(self) -> Self;
}

/// Which lanes of sixteen a squeeze gathers (`Squeeze`): up to eight, lane `fwd[j]` into lane
/// `j`, and back.
pub(crate) struct Gather {
    /// The lane each small lane takes (the first one's for the small lanes left over).
    pub fwd: [i32; 8],
    /// The small lane each gathered lane went to (0 for the others).
    pub inv: [i32; 16],
    /// The lanes gathered.
    pub rays: u16,
    /// The small lanes they fill: the lowest `rays.count_ones()`.
    pub small: u16,
}

impl Gather {
    /// The gather of `rays`, which holds one to eight lanes.
    #[inline(always)]
    pub fn new(rays: u16) -> Gather {
        debug_assert!(rays != 0 && rays.count_ones() <= 8);
        let first = rays.trailing_zeros() as i32;
        let mut g = Gather {
            fwd: [first; 8],
            inv: [0; 16],
            rays,
            small: 0,
        };
        let mut n = 0;
        for (j, i) in ones(rays).enumerate() {
            g.fwd[j] = i as i32;
            g.inv[i] = j as i32;
            n = j + 1;
        }
        g.small = ((1u32 << n) - 1) as u16;
        g
    }

    /// The gathered lanes' bits for the small lanes' bits `small`.
    #[inline(always)]
    pub fn spread_bits(&self, small: u16) -> u16 {
        ones(small).fold(0, |out, j| out | 1 << self.fwd[j])
    }
}

/// Up to eight of the sixteen lanes of `L` gathered into a lane type of their own, and back:
/// per lane the same values, so the same operations give the same bits.
pub(crate) trait Squeeze<L: Lanes>: Lanes<Cpu = L::Cpu> {
    /// Lane `g.fwd[j]` of `x` in lane `j`.
    fn squeeze(x: L, g: &Gather) -> Self;
    /// `squeeze` of a mask.
    fn squeeze_m(m: L::M, g: &Gather) -> Self::M;
    /// `squeeze` of integer lanes.
    fn squeeze_i(i: L::I, g: &Gather) -> Self::I;
    /// `into` with each gathered lane `g.fwd[j]` set to lane `j` of `x`.
    fn spread(x: Self, into: L, g: &Gather) -> L;
    /// `spread` of a mask.
    fn spread_m(m: Self::M, into: L::M, g: &Gather) -> L::M;
    /// `spread` of integer lanes.
    fn spread_i(i: Self::I, into: L::I, g: &Gather) -> L::I;
}

/// No squeeze: the lanes as they are (for the lane types that never squeeze).
impl<L: Lanes> Squeeze<L> for L {
    #[inline(always)]
    fn squeeze(x: L, _: &Gather) -> Self {
        x
    }
    #[inline(always)]
    fn squeeze_m(m: L::M, _: &Gather) -> L::M {
        m
    }
    #[inline(always)]
    fn squeeze_i(i: L::I, _: &Gather) -> L::I {
        i
    }
    #[inline(always)]
    fn spread(x: Self, _: L, _: &Gather) -> L {
        x
    }
    #[inline(always)]
    fn spread_m(m: L::M, _: L::M, _: &Gather) -> L::M {
        m
    }
    #[inline(always)]
    fn spread_i(i: L::I, _: L::I, _: &Gather) -> L::I {
        i
    }
}

/// The lanes set in `mask`, lowest first. Loops over a block's live lanes go through these
/// rather than test each of the sixteen bits: one branch a live lane instead of one a bit,
/// whose outcome is random as paths end (cachegrind's simple model mispredicts many of them;
/// this machine's predictor was measured to cope with either form).
#[inline(always)]
pub(crate) fn ones(mask: u16) -> Ones {
    Ones(mask)
}

/// The iterator of `ones`.
pub(crate) struct Ones(u16);

impl Iterator for Ones {
    type Item = usize;

    #[inline(always)]
    fn next(&mut self) -> Option<usize> {
        if self.0 == 0 {
            return None;
        }
        let i = self.0.trailing_zeros() as usize;
        self.0 &= self.0 - 1;
        Some(i)
    }
}

#[cfg(test)]
mod tests {
    /// `ones` gives exactly the set bits, in order, for every mask.
    #[test]
    fn ones_lists_the_set_lanes_in_order() {
        for mask in 0..=u16::MAX {
            let want: Vec<usize> = (0..16).filter(|i| mask >> i & 1 == 1).collect();
            assert_eq!(super::ones(mask).collect::<Vec<_>>(), want, "{mask:#06x}");
        }
    }
}

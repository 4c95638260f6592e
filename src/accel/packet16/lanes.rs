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

//! The portable lanes: sixteen-element arrays and loops the compiler vectorises for whatever
//! the target has (SSE2 on any x86-64). It serves CPUs without AVX2 or AVX-512, and every
//! other architecture, with the same per-lane arithmetic as the wider kernels.

use super::lanes::Lanes;

/// The portable kernel's token: every CPU runs it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Anywhere;

/// Sixteen lanes in an array.
#[derive(Clone, Copy)]
pub(crate) struct Portable([f32; 16]);

#[inline(always)]
fn map2(a: [f32; 16], b: [f32; 16], f: impl Fn(f32, f32) -> f32) -> Portable {
    Portable(std::array::from_fn(|i| f(a[i], b[i])))
}

/// A lane mask: all ones (`-1`) in a lane that is set, zero elsewhere, as SIMD compares make
/// them, so that the loops over masks vectorise.
#[derive(Clone, Copy)]
pub(crate) struct Mask([i32; 16]);

#[inline(always)]
fn cmp(a: [f32; 16], b: [f32; 16], f: impl Fn(f32, f32) -> bool) -> Mask {
    Mask(std::array::from_fn(|i| -i32::from(f(a[i], b[i]))))
}

impl Lanes for Portable {
    type Cpu = Anywhere;
    type M = Mask;
    type I = [u32; 16];
    #[inline(always)]
    fn splat(_: Anywhere, x: f32) -> Self {
        Portable([x; 16])
    }
    #[inline(always)]
    fn load(_: Anywhere, a: &[f32; 16]) -> Self {
        Portable(*a)
    }
    #[inline(always)]
    fn mask(_: Anywhere, bits: u16) -> Mask {
        Mask(std::array::from_fn(|i| -i32::from(bits >> i & 1 == 1)))
    }
    #[inline(always)]
    fn isplat(_: Anywhere, x: u32) -> [u32; 16] {
        [x; 16]
    }
    #[inline(always)]
    fn store(self, a: &mut [f32; 16]) {
        *a = self.0;
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        map2(self.0, o.0, |a, b| a + b)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        map2(self.0, o.0, |a, b| a - b)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        map2(self.0, o.0, |a, b| a * b)
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        map2(self.0, o.0, |a, b| a / b)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Portable(self.0.map(f32::sqrt))
    }
    #[inline(always)]
    fn neg(self) -> Self {
        Portable(self.0.map(|x| -x))
    }
    #[inline(always)]
    fn copysign(self, s: Self) -> Self {
        map2(self.0, s.0, f32::copysign)
    }
    #[inline(always)]
    fn next_up_where(self, m: Mask) -> Self {
        Portable(std::array::from_fn(|i| {
            f32::from_bits(self.0[i].to_bits().wrapping_sub(m.0[i] as u32))
        }))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        map2(self.0, o.0, |a, b| if a < b { a } else { b })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        map2(self.0, o.0, |a, b| if a > b { a } else { b })
    }
    #[inline(always)]
    fn le(self, o: Self) -> Mask {
        cmp(self.0, o.0, |a, b| a <= b)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Mask {
        cmp(self.0, o.0, |a, b| a < b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> Mask {
        cmp(self.0, o.0, |a, b| a >= b)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Mask {
        cmp(self.0, o.0, |a, b| a > b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Mask {
        cmp(self.0, o.0, |a, b| a == b)
    }
    #[inline(always)]
    fn ne(self, o: Self) -> Mask {
        cmp(self.0, o.0, |a, b| a != b)
    }
    #[inline(always)]
    fn nlt(self, o: Self) -> Mask {
        cmp(self.0, o.0, |a, b| !(a < b))
    }
    #[inline(always)]
    fn and(a: Mask, b: Mask) -> Mask {
        Mask(std::array::from_fn(|i| a.0[i] & b.0[i]))
    }
    #[inline(always)]
    fn or(a: Mask, b: Mask) -> Mask {
        Mask(std::array::from_fn(|i| a.0[i] | b.0[i]))
    }
    #[inline(always)]
    fn bits(m: Mask) -> u16 {
        let mut out = 0u16;
        for i in 0..16 {
            out |= ((m.0[i] as u32 >> 31) as u16) << i;
        }
        out
    }
    #[inline(always)]
    fn select(m: Mask, a: Self, b: Self) -> Self {
        Portable(std::array::from_fn(|i| {
            let k = m.0[i] as u32;
            f32::from_bits((a.0[i].to_bits() & k) | (b.0[i].to_bits() & !k))
        }))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f32 {
        self.0[i]
    }
    #[inline(always)]
    fn iselect(m: Mask, a: [u32; 16], b: [u32; 16]) -> [u32; 16] {
        std::array::from_fn(|i| {
            let k = m.0[i] as u32;
            (a[i] & k) | (b[i] & !k)
        })
    }
    #[inline(always)]
    fn igt(m: Mask, a: [u32; 16], b: [u32; 16]) -> Mask {
        // Signed, as the AVX2 version: the lanes that matter hold indices below 2^31.
        Mask(std::array::from_fn(|i| {
            m.0[i] & -i32::from((a[i] as i32) > (b[i] as i32))
        }))
    }
    #[inline(always)]
    fn istore(a: [u32; 16], out: &mut [u32; 16]) {
        *out = a;
    }
    #[inline(always)]
    fn split_exponent(self) -> (Self, Self) {
        let bits = self.0.map(f32::to_bits);
        (
            Portable(bits.map(|b| (((b >> 23) & 0xFF) as i32 - 127) as f32)),
            Portable(bits.map(|b| f32::from_bits((b & 0x007F_FFFF) | 0x3F80_0000))),
        )
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        Portable(self.0.map(|x| x as i32 as f32))
    }
    #[inline(always)]
    fn exp2i(self) -> Self {
        Portable(
            self.0
                .map(|k| f32::from_bits(((k as i32 + 127) as u32) << 23)),
        )
    }
}

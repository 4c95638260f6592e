//! The portable lanes: sixteen-element arrays and loops the compiler vectorises for whatever
//! the target has (SSE2 on any x86-64). It serves CPUs without AVX2 or AVX-512, and every
//! other architecture, with the same per-lane arithmetic as the wider kernels.

use super::lanes::Lanes;

/// The portable kernel's token: every CPU runs it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Anywhere;

/// Sixteen lanes in an array.
#[derive(Clone, Copy)]
pub(super) struct Portable([f32; 16]);

#[inline(always)]
fn map2(a: [f32; 16], b: [f32; 16], f: impl Fn(f32, f32) -> f32) -> Portable {
    Portable(std::array::from_fn(|i| f(a[i], b[i])))
}

#[inline(always)]
fn cmp(a: [f32; 16], b: [f32; 16], f: impl Fn(f32, f32) -> bool) -> u16 {
    let mut m = 0u16;
    for i in 0..16 {
        m |= u16::from(f(a[i], b[i])) << i;
    }
    m
}

impl Lanes for Portable {
    type Cpu = Anywhere;
    type M = u16;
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
    fn mask(_: Anywhere, bits: u16) -> u16 {
        bits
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
    fn next_up_where(self, m: u16) -> Self {
        Portable(std::array::from_fn(|i| {
            let x = self.0[i];
            if m >> i & 1 == 1 {
                f32::from_bits(x.to_bits() + 1)
            } else {
                x
            }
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
    fn le(self, o: Self) -> u16 {
        cmp(self.0, o.0, |a, b| a <= b)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> u16 {
        cmp(self.0, o.0, |a, b| a < b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> u16 {
        cmp(self.0, o.0, |a, b| a >= b)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> u16 {
        cmp(self.0, o.0, |a, b| a > b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> u16 {
        cmp(self.0, o.0, |a, b| a == b)
    }
    #[inline(always)]
    fn ne(self, o: Self) -> u16 {
        cmp(self.0, o.0, |a, b| a != b)
    }
    #[inline(always)]
    fn nlt(self, o: Self) -> u16 {
        cmp(self.0, o.0, |a, b| !(a < b))
    }
    #[inline(always)]
    fn and(a: u16, b: u16) -> u16 {
        a & b
    }
    #[inline(always)]
    fn or(a: u16, b: u16) -> u16 {
        a | b
    }
    #[inline(always)]
    fn bits(m: u16) -> u16 {
        m
    }
    #[inline(always)]
    fn select(m: u16, a: Self, b: Self) -> Self {
        Portable(std::array::from_fn(|i| {
            if m >> i & 1 == 1 {
                a.0[i]
            } else {
                b.0[i]
            }
        }))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f32 {
        self.0[i]
    }
    #[inline(always)]
    fn iselect(m: u16, a: [u32; 16], b: [u32; 16]) -> [u32; 16] {
        std::array::from_fn(|i| if m >> i & 1 == 1 { a[i] } else { b[i] })
    }
    #[inline(always)]
    fn igt(m: u16, a: [u32; 16], b: [u32; 16]) -> u16 {
        let mut out = 0u16;
        for i in 0..16 {
            out |= u16::from(a[i] > b[i]) << i;
        }
        m & out
    }
    #[inline(always)]
    fn istore(a: [u32; 16], out: &mut [u32; 16]) {
        *out = a;
    }
}

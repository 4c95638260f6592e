//! The x86-64 lanes: AVX-512 (one register of sixteen lanes, masks in `k` registers) and AVX2
//! (two registers of eight, masks as vectors of all-ones or zero lanes). Each comes with its
//! CPU token, made only by a run-time check, so that a lane value proves its instructions run
//! here (see `lanes.rs`); each `unsafe` block below rests on that.

use super::lanes::Lanes;
use std::arch::x86_64::*;

/// Proof that this CPU runs AVX-512F.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx512Cpu(());

impl Avx512Cpu {
    /// The token, where the CPU has AVX-512F and AVX-512DQ (every AVX-512 CPU but the Xeon
    /// Phi has both; the lanes' code uses DQ's 64-bit multiply for the samplers' hashes).
    pub(super) fn detect() -> Option<Self> {
        (std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq"))
        .then_some(Avx512Cpu(()))
    }
}

/// Proof that this CPU runs AVX2.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx2Cpu(());

impl Avx2Cpu {
    /// The token, where the CPU has AVX2.
    pub(super) fn detect() -> Option<Self> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Avx2Cpu(()))
    }
}

/// Sixteen lanes in one AVX-512 register.
#[derive(Clone, Copy)]
pub(crate) struct Avx512(__m512);

/// Sixteen `u32` lanes in one AVX-512 register.
#[derive(Clone, Copy)]
pub(crate) struct Avx512Int(__m512i);

/// Lane-wise methods that are one intrinsic each.
macro_rules! lanewise {
    ($wrap:ident: $($name:ident => $f:ident),* $(,)?) => {
        $(
            #[inline(always)]
            fn $name(self, o: Self) -> Self {
                // SAFETY: `self` exists, so the CPU runs the instruction set (see `Lanes`).
                $wrap(unsafe { $f(self.0, o.0) })
            }
        )*
    };
}

/// The comparisons of `Lanes`, each one predicate of `f`. Ordered ones are false for NaN (as
/// Rust's `<` is); `ne` and `nlt` are true for it.
macro_rules! compares {
    ($f:ident) => {
        compares!($f: le => _CMP_LE_OQ, lt => _CMP_LT_OQ, ge => _CMP_GE_OQ,
            gt => _CMP_GT_OQ, eq => _CMP_EQ_OQ, ne => _CMP_NEQ_UQ, nlt => _CMP_NLT_UQ);
    };
    ($f:ident: $($name:ident => $p:ident),*) => {
        $(
            #[inline(always)]
            fn $name(self, o: Self) -> Self::M {
                $f::<$p>(self, o)
            }
        )*
    };
}

#[inline(always)]
fn cmp16<const P: i32>(a: Avx512, b: Avx512) -> __mmask16 {
    // SAFETY: `a` exists, so the CPU runs AVX-512F.
    unsafe { _mm512_cmp_ps_mask::<P>(a.0, b.0) }
}

impl Lanes for Avx512 {
    type Cpu = Avx512Cpu;
    type M = __mmask16;
    type I = Avx512Int;
    lanewise!(Avx512:
        add => _mm512_add_ps,
        sub => _mm512_sub_ps,
        mul => _mm512_mul_ps,
        div => _mm512_div_ps,
        min => _mm512_min_ps,
        max => _mm512_max_ps,
    );
    compares!(cmp16);
    #[inline(always)]
    fn splat(_: Avx512Cpu, x: f32) -> Self {
        // SAFETY: the token proves AVX-512F.
        Avx512(unsafe { _mm512_set1_ps(x) })
    }
    #[inline(always)]
    fn load(_: Avx512Cpu, a: &[f32; 16]) -> Self {
        // SAFETY: the token proves AVX-512F; `a` holds sixteen floats.
        Avx512(unsafe { _mm512_loadu_ps(a.as_ptr()) })
    }
    #[inline(always)]
    fn mask(_: Avx512Cpu, bits: u16) -> Self::M {
        bits
    }
    #[inline(always)]
    fn isplat(_: Avx512Cpu, x: u32) -> Self::I {
        // SAFETY: the token proves AVX-512F.
        Avx512Int(unsafe { _mm512_set1_epi32(x as i32) })
    }
    #[inline(always)]
    fn store(self, a: &mut [f32; 16]) {
        // SAFETY: `self` proves AVX-512F; `a` has room for sixteen floats.
        unsafe { _mm512_storeu_ps(a.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: `self` proves AVX-512F.
        Avx512(unsafe { _mm512_sqrt_ps(self.0) })
    }
    #[inline(always)]
    fn copysign(self, s: Self) -> Self {
        // SAFETY: `self` proves AVX-512F.
        unsafe {
            let sign = _mm512_set1_epi32(i32::MIN);
            let magnitude = _mm512_andnot_si512(sign, _mm512_castps_si512(self.0));
            let signs = _mm512_and_si512(sign, _mm512_castps_si512(s.0));
            Avx512(_mm512_castsi512_ps(_mm512_or_si512(magnitude, signs)))
        }
    }
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: `self` proves AVX-512F.
        unsafe {
            let sign = _mm512_set1_epi32(i32::MIN);
            Avx512(_mm512_castsi512_ps(_mm512_xor_si512(
                _mm512_castps_si512(self.0),
                sign,
            )))
        }
    }
    #[inline(always)]
    fn next_up_where(self, m: Self::M) -> Self {
        // SAFETY: `self` proves AVX-512F.
        unsafe {
            let bits = _mm512_castps_si512(self.0);
            let up = _mm512_mask_add_epi32(bits, m, bits, _mm512_set1_epi32(1));
            Avx512(_mm512_castsi512_ps(up))
        }
    }
    #[inline(always)]
    fn and(a: Self::M, b: Self::M) -> Self::M {
        a & b
    }
    #[inline(always)]
    fn or(a: Self::M, b: Self::M) -> Self::M {
        a | b
    }
    #[inline(always)]
    fn bits(m: Self::M) -> u16 {
        m
    }
    #[inline(always)]
    fn select(m: Self::M, a: Self, b: Self) -> Self {
        // SAFETY: `a` proves AVX-512F.
        Avx512(unsafe { _mm512_mask_blend_ps(m, b.0, a.0) })
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f32 {
        // SAFETY: `self` proves AVX-512F.
        unsafe {
            let v = _mm512_permutexvar_ps(_mm512_set1_epi32(i as i32), self.0);
            _mm512_cvtss_f32(v)
        }
    }
    #[inline(always)]
    fn iselect(m: Self::M, a: Self::I, b: Self::I) -> Self::I {
        // SAFETY: `a` proves AVX-512F.
        Avx512Int(unsafe { _mm512_mask_blend_epi32(m, b.0, a.0) })
    }
    #[inline(always)]
    fn igt(m: Self::M, a: Self::I, b: Self::I) -> Self::M {
        // SAFETY: `a` proves AVX-512F.
        unsafe { _mm512_mask_cmpgt_epu32_mask(m, a.0, b.0) }
    }
    #[inline(always)]
    fn istore(a: Self::I, out: &mut [u32; 16]) {
        // SAFETY: `a` proves AVX-512F; `out` has room for sixteen integers.
        unsafe { _mm512_storeu_si512(out.as_mut_ptr().cast(), a.0) }
    }
    #[inline(always)]
    fn split_exponent(self) -> (Self, Self) {
        // SAFETY: `self` proves AVX-512F.
        unsafe {
            let b = _mm512_castps_si512(self.0);
            let e = _mm512_sub_epi32(
                _mm512_and_si512(_mm512_srli_epi32::<23>(b), _mm512_set1_epi32(0xFF)),
                _mm512_set1_epi32(127),
            );
            let m = _mm512_or_si512(
                _mm512_and_si512(b, _mm512_set1_epi32(0x007F_FFFF)),
                _mm512_set1_epi32(0x3F80_0000),
            );
            (
                Avx512(_mm512_cvtepi32_ps(e)),
                Avx512(_mm512_castsi512_ps(m)),
            )
        }
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        // SAFETY: `self` proves AVX-512F.
        Avx512(unsafe { _mm512_cvtepi32_ps(_mm512_cvttps_epi32(self.0)) })
    }
    #[inline(always)]
    fn exp2i(self) -> Self {
        // SAFETY: `self` proves AVX-512F.
        unsafe {
            let k = _mm512_add_epi32(_mm512_cvttps_epi32(self.0), _mm512_set1_epi32(127));
            Avx512(_mm512_castsi512_ps(_mm512_slli_epi32::<23>(k)))
        }
    }
}

/// Sixteen lanes as two AVX registers.
#[derive(Clone, Copy)]
pub(crate) struct Avx2([__m256; 2]);

/// An AVX2 lane mask: all-ones or zero lanes, in two registers.
#[derive(Clone, Copy)]
pub(crate) struct Avx2Mask([__m256; 2]);

/// Sixteen `u32` lanes in two AVX registers.
#[derive(Clone, Copy)]
pub(crate) struct Avx2Int([__m256i; 2]);

/// One intrinsic applied to both halves. Used only where an operand proves AVX2.
macro_rules! halves {
    ($f:ident, $a:expr, $b:expr) => {
        // SAFETY: an operand exists, so the CPU runs AVX2.
        unsafe { [$f($a[0], $b[0]), $f($a[1], $b[1])] }
    };
}

#[inline(always)]
fn cmp2<const P: i32>(a: Avx2, b: Avx2) -> Avx2Mask {
    // SAFETY: `a` exists, so the CPU runs AVX2.
    unsafe {
        Avx2Mask([
            _mm256_cmp_ps::<P>(a.0[0], b.0[0]),
            _mm256_cmp_ps::<P>(a.0[1], b.0[1]),
        ])
    }
}

/// Lane-wise methods that are one intrinsic per half.
macro_rules! halfwise {
    ($($name:ident => $f:ident),* $(,)?) => {
        $(
            #[inline(always)]
            fn $name(self, o: Self) -> Self {
                Avx2(halves!($f, self.0, o.0))
            }
        )*
    };
}

impl Lanes for Avx2 {
    type Cpu = Avx2Cpu;
    type M = Avx2Mask;
    type I = Avx2Int;
    halfwise!(
        add => _mm256_add_ps,
        sub => _mm256_sub_ps,
        mul => _mm256_mul_ps,
        div => _mm256_div_ps,
        min => _mm256_min_ps,
        max => _mm256_max_ps,
    );
    compares!(cmp2);
    #[inline(always)]
    fn splat(_: Avx2Cpu, x: f32) -> Self {
        // SAFETY: the token proves AVX2.
        let v = unsafe { _mm256_set1_ps(x) };
        Avx2([v, v])
    }
    #[inline(always)]
    fn load(_: Avx2Cpu, a: &[f32; 16]) -> Self {
        // SAFETY: the token proves AVX2; `a` holds sixteen floats.
        unsafe {
            Avx2([
                _mm256_loadu_ps(a.as_ptr()),
                _mm256_loadu_ps(a.as_ptr().add(8)),
            ])
        }
    }
    #[inline(always)]
    fn mask(_: Avx2Cpu, bits: u16) -> Self::M {
        // SAFETY: the token proves AVX2.
        unsafe {
            let b = _mm256_set1_epi32(i32::from(bits));
            let lo = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
            let hi = _mm256_slli_epi32::<8>(lo);
            Avx2Mask([
                _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(b, lo), lo)),
                _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(b, hi), hi)),
            ])
        }
    }
    #[inline(always)]
    fn isplat(_: Avx2Cpu, x: u32) -> Self::I {
        // SAFETY: the token proves AVX2.
        let v = unsafe { _mm256_set1_epi32(x as i32) };
        Avx2Int([v, v])
    }
    #[inline(always)]
    fn store(self, a: &mut [f32; 16]) {
        // SAFETY: `self` proves AVX2; `a` has room for sixteen floats.
        unsafe {
            _mm256_storeu_ps(a.as_mut_ptr(), self.0[0]);
            _mm256_storeu_ps(a.as_mut_ptr().add(8), self.0[1]);
        }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: `self` proves AVX2.
        unsafe { Avx2([_mm256_sqrt_ps(self.0[0]), _mm256_sqrt_ps(self.0[1])]) }
    }
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: `self` proves AVX2.
        let sign = unsafe { _mm256_set1_ps(-0.0) };
        Avx2(halves!(_mm256_xor_ps, self.0, [sign, sign]))
    }
    #[inline(always)]
    fn copysign(self, s: Self) -> Self {
        // SAFETY: `self` proves AVX2.
        let sign = unsafe { _mm256_set1_ps(-0.0) };
        let magnitude = halves!(_mm256_andnot_ps, [sign, sign], self.0);
        let signs = halves!(_mm256_and_ps, [sign, sign], s.0);
        Avx2(halves!(_mm256_or_ps, magnitude, signs))
    }
    #[inline(always)]
    fn next_up_where(self, m: Self::M) -> Self {
        // No closure here: it would be compiled without AVX2 and called, not inlined.
        // SAFETY: `self` proves AVX2.
        unsafe {
            let one = _mm256_set1_epi32(1);
            let (v0, v1) = (self.0[0], self.0[1]);
            let n0 = _mm256_castsi256_ps(_mm256_add_epi32(_mm256_castps_si256(v0), one));
            let n1 = _mm256_castsi256_ps(_mm256_add_epi32(_mm256_castps_si256(v1), one));
            Avx2([
                _mm256_blendv_ps(v0, n0, m.0[0]),
                _mm256_blendv_ps(v1, n1, m.0[1]),
            ])
        }
    }
    #[inline(always)]
    fn and(a: Self::M, b: Self::M) -> Self::M {
        Avx2Mask(halves!(_mm256_and_ps, a.0, b.0))
    }
    #[inline(always)]
    fn or(a: Self::M, b: Self::M) -> Self::M {
        Avx2Mask(halves!(_mm256_or_ps, a.0, b.0))
    }
    #[inline(always)]
    fn bits(m: Self::M) -> u16 {
        // SAFETY: `m` proves AVX2.
        unsafe { (_mm256_movemask_ps(m.0[0]) | _mm256_movemask_ps(m.0[1]) << 8) as u16 }
    }
    #[inline(always)]
    fn select(m: Self::M, a: Self, b: Self) -> Self {
        // SAFETY: `m` proves AVX2.
        unsafe {
            Avx2([
                _mm256_blendv_ps(b.0[0], a.0[0], m.0[0]),
                _mm256_blendv_ps(b.0[1], a.0[1], m.0[1]),
            ])
        }
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f32 {
        // SAFETY: `self` proves AVX2.
        unsafe {
            let half = self.0[i / 8];
            let v = _mm256_permutevar8x32_ps(half, _mm256_set1_epi32((i % 8) as i32));
            _mm256_cvtss_f32(v)
        }
    }
    #[inline(always)]
    fn iselect(m: Self::M, a: Self::I, b: Self::I) -> Self::I {
        // SAFETY: `m` proves AVX2.
        unsafe {
            Avx2Int([
                _mm256_blendv_epi8(b.0[0], a.0[0], _mm256_castps_si256(m.0[0])),
                _mm256_blendv_epi8(b.0[1], a.0[1], _mm256_castps_si256(m.0[1])),
            ])
        }
    }
    #[inline(always)]
    fn igt(m: Self::M, a: Self::I, b: Self::I) -> Self::M {
        // Signed comparison: the lanes that matter hold indices below 2^31.
        // SAFETY: `m` proves AVX2.
        let gt = unsafe {
            Avx2Mask([
                _mm256_castsi256_ps(_mm256_cmpgt_epi32(a.0[0], b.0[0])),
                _mm256_castsi256_ps(_mm256_cmpgt_epi32(a.0[1], b.0[1])),
            ])
        };
        Avx2::and(m, gt)
    }
    #[inline(always)]
    fn istore(a: Self::I, out: &mut [u32; 16]) {
        // SAFETY: `a` proves AVX2; `out` has room for sixteen integers.
        unsafe {
            _mm256_storeu_si256(out.as_mut_ptr().cast(), a.0[0]);
            _mm256_storeu_si256(out.as_mut_ptr().add(8).cast(), a.0[1]);
        }
    }
    #[inline(always)]
    fn split_exponent(self) -> (Self, Self) {
        // SAFETY: `self` proves AVX2.
        unsafe {
            let (ff, bias) = (_mm256_set1_epi32(0xFF), _mm256_set1_epi32(127));
            let (mant, one) = (
                _mm256_set1_epi32(0x007F_FFFF),
                _mm256_set1_epi32(0x3F80_0000),
            );
            let b0 = _mm256_castps_si256(self.0[0]);
            let b1 = _mm256_castps_si256(self.0[1]);
            let e0 = _mm256_sub_epi32(_mm256_and_si256(_mm256_srli_epi32::<23>(b0), ff), bias);
            let e1 = _mm256_sub_epi32(_mm256_and_si256(_mm256_srli_epi32::<23>(b1), ff), bias);
            let m0 = _mm256_or_si256(_mm256_and_si256(b0, mant), one);
            let m1 = _mm256_or_si256(_mm256_and_si256(b1, mant), one);
            (
                Avx2([_mm256_cvtepi32_ps(e0), _mm256_cvtepi32_ps(e1)]),
                Avx2([_mm256_castsi256_ps(m0), _mm256_castsi256_ps(m1)]),
            )
        }
    }
    #[inline(always)]
    fn trunc(self) -> Self {
        // SAFETY: `self` proves AVX2.
        unsafe {
            Avx2([
                _mm256_cvtepi32_ps(_mm256_cvttps_epi32(self.0[0])),
                _mm256_cvtepi32_ps(_mm256_cvttps_epi32(self.0[1])),
            ])
        }
    }
    #[inline(always)]
    fn exp2i(self) -> Self {
        // SAFETY: `self` proves AVX2.
        unsafe {
            let bias = _mm256_set1_epi32(127);
            let k0 = _mm256_add_epi32(_mm256_cvttps_epi32(self.0[0]), bias);
            let k1 = _mm256_add_epi32(_mm256_cvttps_epi32(self.0[1]), bias);
            Avx2([
                _mm256_castsi256_ps(_mm256_slli_epi32::<23>(k0)),
                _mm256_castsi256_ps(_mm256_slli_epi32::<23>(k1)),
            ])
        }
    }
}

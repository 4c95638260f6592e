//! Sixteen rays through a BVH at once, one ray per SIMD lane: each child box is tested against
//! all sixteen rays with one instruction per term (two with AVX2), and each triangle or sphere
//! of a leaf against all the rays that enter the leaf. The camera rays of a 4x4 pixel block are
//! one such packet (a `Block`), and so are the block's shadow rays toward each light and its
//! mirror rays (nearest hit and any hit). When the rays' directions agree in sign on each axis
//! one near plane per axis serves all lanes; otherwise each lane picks its own.
//!
//! Per lane the arithmetic is exactly the single-ray walk's (`RaySetup::test`) and the single
//! ray's primitive test (`Triangle4::intersect`, `Sphere::intersect`), and ties between equally
//! near primitives go to the lowest index as in `Mesh::leaf_hit` and `Group::closest`, so each
//! ray gets bit for bit what it gets alone. The kernel is written once over a `Lanes` type and
//! compiled for AVX-512 and for AVX2, the widest the CPU has chosen at run time; other CPUs
//! trace camera blocks as 2x2 quads and the rest one ray at a time.

use super::mesh::MeshHit;
use crate::accel::Bvh4;
use crate::geometry::{Sphere, Triangle4};
use crate::math::Ray;
use std::sync::atomic::{AtomicU8, Ordering};

/// A compiled version of the sixteen-lane kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    Avx512,
    Avx2,
}

impl Kernel {
    /// The widest version this CPU runs, if any.
    pub fn detect() -> Option<Kernel> {
        Kernel::all().into_iter().find(|k| k.runs_here())
    }

    /// Every version, widest first.
    pub fn all() -> [Kernel; 2] {
        [Kernel::Avx512, Kernel::Avx2]
    }

    /// Whether this CPU has what the version is compiled for.
    pub fn runs_here(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            match self {
                Kernel::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
                Kernel::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Kernel::Avx512 => "AVX-512",
            Kernel::Avx2 => "AVX2",
        }
    }
}

/// Which kernel camera packets use: 0 the widest the CPU runs, 1 + `Kernel` index a chosen
/// one, `NONE` none (4-wide quads).
static CHOICE: AtomicU8 = AtomicU8::new(0);
const NONE: u8 = u8::MAX;

/// Makes this process trace camera packets with `kernel` (`None`: with the 4-wide quads), to
/// compare the versions; the choice is ignored where the CPU cannot run it. The answers are
/// the same whichever is used.
pub fn choose(kernel: Option<Kernel>) {
    let v = match kernel {
        None => NONE,
        Some(k) => 1 + Kernel::all().iter().position(|&x| x == k).unwrap_or(0) as u8,
    };
    CHOICE.store(v, Ordering::Relaxed);
}

/// The kernel camera packets use now: the chosen one, or the widest this CPU runs.
pub fn active() -> Option<Kernel> {
    match CHOICE.load(Ordering::Relaxed) {
        0 => Kernel::detect(),
        NONE => None,
        v => Kernel::all()
            .get(usize::from(v - 1))
            .copied()
            .filter(|k| k.runs_here()),
    }
}

/// What a packet is traced against: a mesh's triangle blocks or a group's spheres, each under
/// its own 4-wide BVH (whose leaves index them).
#[derive(Clone, Copy, Debug)]
pub enum Prims<'a> {
    Triangles(&'a [Triangle4]),
    Spheres(&'a [Sphere]),
}

/// Sixteen rays to trace together (a pixel block's camera, shadow or mirror rays), with what
/// the kernel needs of them prepared once for every query on them. Lanes outside `lanes` hold
/// a copy of a ray inside, so that they do not spoil the packet's direction signs.
pub struct Block {
    pub rays: [Ray; 16],
    pub lanes: u16,
    prepared: Option<(Kernel, Setup)>,
}

impl Block {
    /// Whether the block is prepared for a kernel (else queries on it answer `None`).
    pub fn has_kernel(&self) -> bool {
        self.prepared.is_some()
    }

    /// The rays in `lanes` (bit `i` for ray `i`), for the active kernel.
    pub fn new(rays: &[Ray; 16], lanes: u16) -> Block {
        Block::with_kernel(active(), rays, lanes)
    }

    /// As `new`, for the given kernel (`None`, or one this CPU cannot run: none).
    pub fn with_kernel(kernel: Option<Kernel>, rays: &[Ray; 16], lanes: u16) -> Block {
        let rays = fill_lanes(rays, lanes);
        let prepared = kernel
            .filter(|k| k.runs_here())
            .map(|k| (k, Setup::new(&rays)));
        Block {
            rays,
            lanes,
            prepared,
        }
    }
}

/// The nearest hits of the block's rays in `lanes` (a subset of the block's) at distances in
/// `(t_min, t_max[i])`; `None` when the block has no kernel. Lanes left out (and rays that hit
/// nothing) answer `None`. Sphere hits have `u = v = 0`.
#[inline]
pub fn closest16(
    bvh: &Bvh4,
    prims: Prims,
    block: &Block,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
) -> Option<[Option<MeshHit>; 16]> {
    let (kernel, setup) = block.prepared.as_ref()?;
    let lanes = lanes & block.lanes;
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: the CPU has the features the chosen version is compiled for (`Block` only
        // prepares for a kernel that runs here).
        Some(unsafe {
            match kernel {
                Kernel::Avx512 => x86::closest16_avx512(bvh, prims, setup, lanes, t_min, t_max),
                Kernel::Avx2 => x86::closest16_avx2(bvh, prims, setup, lanes, t_min, t_max),
            }
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (bvh, prims, kernel, setup, lanes, t_min, t_max);
        None
    }
}

/// Which of the block's rays in `lanes` hit something at a distance in `(t_min, t_max[i])`,
/// as the single-ray any-hit query answers for each; `None` when the block has no kernel.
#[inline]
pub fn occluded16(
    bvh: &Bvh4,
    prims: Prims,
    block: &Block,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
) -> Option<u16> {
    let (kernel, setup) = block.prepared.as_ref()?;
    let lanes = lanes & block.lanes;
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: as in `closest16`.
        Some(unsafe {
            match kernel {
                Kernel::Avx512 => x86::occluded16_avx512(bvh, prims, setup, lanes, t_min, t_max),
                Kernel::Avx2 => x86::occluded16_avx2(bvh, prims, setup, lanes, t_min, t_max),
            }
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (bvh, prims, kernel, setup, lanes, t_min, t_max);
        None
    }
}

/// `closest16`, or where the block has no kernel, `one(i)` for each ray `i` in `lanes`: what a
/// mesh or a sphere group answers for a block.
pub(crate) fn closest16_or(
    bvh: &Bvh4,
    prims: Prims,
    block: &Block,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
    mut one: impl FnMut(usize) -> Option<MeshHit>,
) -> [Option<MeshHit>; 16] {
    let lanes = lanes & block.lanes;
    if bvh.nodes.is_empty() || lanes == 0 {
        return [None; 16];
    }
    closest16(bvh, prims, block, lanes, t_min, t_max)
        .unwrap_or_else(|| std::array::from_fn(|i| if lanes >> i & 1 == 1 { one(i) } else { None }))
}

/// `occluded16`, or where the block has no kernel, `one(i)` for each ray `i` in `lanes`.
pub(crate) fn occluded16_or(
    bvh: &Bvh4,
    prims: Prims,
    block: &Block,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
    mut one: impl FnMut(usize) -> bool,
) -> u16 {
    let lanes = lanes & block.lanes;
    if bvh.nodes.is_empty() || lanes == 0 {
        return 0;
    }
    occluded16(bvh, prims, block, lanes, t_min, t_max).unwrap_or_else(|| {
        (0..16)
            .filter(|&i| lanes >> i & 1 == 1 && one(i))
            .fold(0, |m, i| m | 1 << i)
    })
}

/// The rays with those outside `lanes` replaced by the first one inside.
fn fill_lanes(rays: &[Ray; 16], lanes: u16) -> [Ray; 16] {
    if lanes == 0xFFFF || lanes == 0 {
        return *rays;
    }
    let first = rays[lanes.trailing_zeros() as usize];
    std::array::from_fn(|i| if lanes >> i & 1 == 1 { rays[i] } else { first })
}

/// The packet's rays, a row of sixteen lanes per component.
struct Setup {
    /// The bounds row of the near plane per axis, shared by all sixteen rays, when their
    /// directions agree in sign on every axis (`mixed` false).
    near: [usize; 3],
    mixed: bool,
    inv: [[f32; 16]; 3],
    oi: [[f32; 16]; 3],
    o: [[f32; 16]; 3],
    d: [[f32; 16]; 3],
}

impl Setup {
    fn new(rays: &[Ray; 16]) -> Setup {
        let mut s = Setup {
            near: [0; 3],
            mixed: false,
            inv: [[0.0; 16]; 3],
            oi: [[0.0; 16]; 3],
            o: [[0.0; 16]; 3],
            d: [[0.0; 16]; 3],
        };
        for (i, r) in rays.iter().enumerate() {
            for k in 0..3 {
                s.o[k][i] = r.origin[k];
                s.d[k][i] = r.dir[k];
            }
        }
        // Row by row, so that it vectorises; per lane exactly `safe_recip`.
        for k in 0..3 {
            for i in 0..16 {
                s.inv[k][i] = crate::accel::bvh4::safe_recip1(s.d[k][i]);
                s.oi[k][i] = s.o[k][i] * s.inv[k][i];
            }
            let positive = s.inv[k].iter().filter(|&&x| x >= 0.0).count();
            s.mixed |= positive != 0 && positive != 16;
            s.near[k] = if s.inv[k][0] >= 0.0 { 2 * k } else { 2 * k + 1 };
        }
        s
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{MeshHit, Prims, Setup};
    use crate::accel::bvh4::{Node4, CULL_SLACK, STACK};
    use crate::accel::Bvh4;
    use crate::geometry::{Sphere, Triangle4};
    use std::arch::x86_64::*;
    use std::mem::MaybeUninit;

    const NO_HIT: u32 = u32::MAX;

    /// Sixteen `f32` lanes with a lane mask type `M` and sixteen `u32` lanes `I`. Every method
    /// is `#[inline(always)]`: they are only meant to be inlined into the per-CPU entry points
    /// below, which are compiled with the features their intrinsics need.
    trait Lanes: Copy {
        type M: Copy;
        type I: Copy;
        fn splat(x: f32) -> Self;
        fn load(a: &[f32; 16]) -> Self;
        fn store(self, a: &mut [f32; 16]);
        fn add(self, o: Self) -> Self;
        fn sub(self, o: Self) -> Self;
        fn mul(self, o: Self) -> Self;
        fn div(self, o: Self) -> Self;
        fn sqrt(self) -> Self;
        /// The sign flipped (as `-x` does, zeros included).
        fn neg(self) -> Self;
        /// The next float up in the lanes of `m`, which hold positive finite values.
        fn next_up_where(self, m: Self::M) -> Self;
        /// `self < o ? self : o`, the SSE minimum.
        fn min(self, o: Self) -> Self;
        /// `self > o ? self : o`, the SSE maximum.
        fn max(self, o: Self) -> Self;
        fn le(self, o: Self) -> Self::M;
        fn lt(self, o: Self) -> Self::M;
        fn ge(self, o: Self) -> Self::M;
        fn gt(self, o: Self) -> Self::M;
        fn eq(self, o: Self) -> Self::M;
        /// Unordered not-equal: true for NaN, as `!=` is.
        fn ne(self, o: Self) -> Self::M;
        /// Not less than: true for NaN, as `!(a < b)` is.
        fn nlt(self, o: Self) -> Self::M;
        fn and(a: Self::M, b: Self::M) -> Self::M;
        fn or(a: Self::M, b: Self::M) -> Self::M;
        fn bits(m: Self::M) -> u16;
        fn mask(bits: u16) -> Self::M;
        /// Lanes of `a` where `m` is set, of `b` elsewhere.
        fn select(m: Self::M, a: Self, b: Self) -> Self;
        /// Lane `i`.
        fn lane(self, i: usize) -> f32;
        fn isplat(x: u32) -> Self::I;
        fn iselect(m: Self::M, a: Self::I, b: Self::I) -> Self::I;
        /// Lanes in `m` where `a > b`; the lanes compared hold indices below 2^31.
        fn igt(m: Self::M, a: Self::I, b: Self::I) -> Self::M;
        fn istore(a: Self::I, out: &mut [u32; 16]);
    }

    #[derive(Clone, Copy)]
    struct Avx512(__m512);

    // SAFETY (all methods): only called from code compiled with AVX-512F, see `Lanes`.
    /// Lane-wise methods that are one intrinsic each.
    macro_rules! lanewise {
        ($wrap:ident: $($name:ident => $f:ident),* $(,)?) => {
            $(
                #[inline(always)]
                fn $name(self, o: Self) -> Self {
                    $wrap(unsafe { $f(self.0, o.0) })
                }
            )*
        };
    }

    /// The comparisons of `Lanes`, each one predicate of `f`. Ordered ones are false for NaN
    /// (as Rust's `<` and glam's `cmplt` are); `ne` and `nlt` are true for it.
    macro_rules! compares {
        ($f:ident) => {
            compares!($f: le => _CMP_LE_OQ, lt => _CMP_LT_OQ, ge => _CMP_GE_OQ,
                gt => _CMP_GT_OQ, eq => _CMP_EQ_OQ, ne => _CMP_NEQ_UQ, nlt => _CMP_NLT_UQ);
        };
        ($f:ident: $($name:ident => $p:ident),*) => {
            $(
                #[inline(always)]
                fn $name(self, o: Self) -> Self::M {
                    $f::<$p>(self.0, o.0)
                }
            )*
        };
    }

    #[inline(always)]
    fn cmp16<const P: i32>(a: __m512, b: __m512) -> __mmask16 {
        unsafe { _mm512_cmp_ps_mask::<P>(a, b) }
    }

    impl Lanes for Avx512 {
        type M = __mmask16;
        type I = __m512i;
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
        fn splat(x: f32) -> Self {
            Avx512(unsafe { _mm512_set1_ps(x) })
        }
        #[inline(always)]
        fn load(a: &[f32; 16]) -> Self {
            Avx512(unsafe { _mm512_loadu_ps(a.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, a: &mut [f32; 16]) {
            unsafe { _mm512_storeu_ps(a.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Avx512(unsafe { _mm512_sqrt_ps(self.0) })
        }
        #[inline(always)]
        fn neg(self) -> Self {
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
        fn mask(bits: u16) -> Self::M {
            bits
        }
        #[inline(always)]
        fn select(m: Self::M, a: Self, b: Self) -> Self {
            Avx512(unsafe { _mm512_mask_blend_ps(m, b.0, a.0) })
        }
        #[inline(always)]
        fn lane(self, i: usize) -> f32 {
            unsafe {
                let v = _mm512_permutexvar_ps(_mm512_set1_epi32(i as i32), self.0);
                _mm512_cvtss_f32(v)
            }
        }
        #[inline(always)]
        fn isplat(x: u32) -> Self::I {
            unsafe { _mm512_set1_epi32(x as i32) }
        }
        #[inline(always)]
        fn iselect(m: Self::M, a: Self::I, b: Self::I) -> Self::I {
            unsafe { _mm512_mask_blend_epi32(m, b, a) }
        }
        #[inline(always)]
        fn igt(m: Self::M, a: Self::I, b: Self::I) -> Self::M {
            unsafe { _mm512_mask_cmpgt_epu32_mask(m, a, b) }
        }
        #[inline(always)]
        fn istore(a: Self::I, out: &mut [u32; 16]) {
            unsafe { _mm512_storeu_si512(out.as_mut_ptr().cast(), a) }
        }
    }

    /// Sixteen lanes as two AVX registers; masks are vectors of all-ones or zero lanes.
    #[derive(Clone, Copy)]
    struct Avx2([__m256; 2]);

    macro_rules! halves {
        ($f:ident, $a:expr, $b:expr) => {
            unsafe { [$f($a[0], $b[0]), $f($a[1], $b[1])] }
        };
    }

    #[inline(always)]
    fn cmp2<const P: i32>(a: [__m256; 2], b: [__m256; 2]) -> [__m256; 2] {
        unsafe {
            [
                _mm256_cmp_ps::<P>(a[0], b[0]),
                _mm256_cmp_ps::<P>(a[1], b[1]),
            ]
        }
    }

    // SAFETY (all methods): only called from code compiled with AVX2, see `Lanes`.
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
        type M = [__m256; 2];
        type I = [__m256i; 2];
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
        fn splat(x: f32) -> Self {
            let v = unsafe { _mm256_set1_ps(x) };
            Avx2([v, v])
        }
        #[inline(always)]
        fn load(a: &[f32; 16]) -> Self {
            unsafe {
                Avx2([
                    _mm256_loadu_ps(a.as_ptr()),
                    _mm256_loadu_ps(a.as_ptr().add(8)),
                ])
            }
        }
        #[inline(always)]
        fn store(self, a: &mut [f32; 16]) {
            unsafe {
                _mm256_storeu_ps(a.as_mut_ptr(), self.0[0]);
                _mm256_storeu_ps(a.as_mut_ptr().add(8), self.0[1]);
            }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe { Avx2([_mm256_sqrt_ps(self.0[0]), _mm256_sqrt_ps(self.0[1])]) }
        }
        #[inline(always)]
        fn neg(self) -> Self {
            let sign = unsafe { _mm256_set1_ps(-0.0) };
            Avx2(halves!(_mm256_xor_ps, self.0, [sign, sign]))
        }
        #[inline(always)]
        fn next_up_where(self, m: Self::M) -> Self {
            // No closure here: it would be compiled without AVX2 and called, not inlined.
            unsafe {
                let one = _mm256_set1_epi32(1);
                let (v0, v1) = (self.0[0], self.0[1]);
                let n0 = _mm256_castsi256_ps(_mm256_add_epi32(_mm256_castps_si256(v0), one));
                let n1 = _mm256_castsi256_ps(_mm256_add_epi32(_mm256_castps_si256(v1), one));
                Avx2([
                    _mm256_blendv_ps(v0, n0, m[0]),
                    _mm256_blendv_ps(v1, n1, m[1]),
                ])
            }
        }
        #[inline(always)]
        fn and(a: Self::M, b: Self::M) -> Self::M {
            halves!(_mm256_and_ps, a, b)
        }
        #[inline(always)]
        fn or(a: Self::M, b: Self::M) -> Self::M {
            halves!(_mm256_or_ps, a, b)
        }
        #[inline(always)]
        fn bits(m: Self::M) -> u16 {
            unsafe { (_mm256_movemask_ps(m[0]) | _mm256_movemask_ps(m[1]) << 8) as u16 }
        }
        #[inline(always)]
        fn mask(bits: u16) -> Self::M {
            unsafe {
                let b = _mm256_set1_epi32(i32::from(bits));
                let lo = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
                let hi = _mm256_slli_epi32::<8>(lo);
                [
                    _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(b, lo), lo)),
                    _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(b, hi), hi)),
                ]
            }
        }
        #[inline(always)]
        fn select(m: Self::M, a: Self, b: Self) -> Self {
            unsafe {
                Avx2([
                    _mm256_blendv_ps(b.0[0], a.0[0], m[0]),
                    _mm256_blendv_ps(b.0[1], a.0[1], m[1]),
                ])
            }
        }
        #[inline(always)]
        fn lane(self, i: usize) -> f32 {
            unsafe {
                let half = self.0[i / 8];
                let v = _mm256_permutevar8x32_ps(half, _mm256_set1_epi32((i % 8) as i32));
                _mm256_cvtss_f32(v)
            }
        }
        #[inline(always)]
        fn isplat(x: u32) -> Self::I {
            let v = unsafe { _mm256_set1_epi32(x as i32) };
            [v, v]
        }
        #[inline(always)]
        fn iselect(m: Self::M, a: Self::I, b: Self::I) -> Self::I {
            unsafe {
                [
                    _mm256_blendv_epi8(b[0], a[0], _mm256_castps_si256(m[0])),
                    _mm256_blendv_epi8(b[1], a[1], _mm256_castps_si256(m[1])),
                ]
            }
        }
        #[inline(always)]
        fn igt(m: Self::M, a: Self::I, b: Self::I) -> Self::M {
            // Signed comparison: the lanes that matter hold indices below 2^31.
            let gt = unsafe {
                [
                    _mm256_castsi256_ps(_mm256_cmpgt_epi32(a[0], b[0])),
                    _mm256_castsi256_ps(_mm256_cmpgt_epi32(a[1], b[1])),
                ]
            };
            Avx2::and(m, gt)
        }
        #[inline(always)]
        fn istore(a: Self::I, out: &mut [u32; 16]) {
            unsafe {
                _mm256_storeu_si256(out.as_mut_ptr().cast(), a[0]);
                _mm256_storeu_si256(out.as_mut_ptr().add(8).cast(), a[1]);
            }
        }
    }

    #[derive(Clone, Copy)]
    struct Entry<L> {
        child: u32,
        count: u32,
        /// The rays that enter it.
        rays: u16,
        /// Where the first of them enters it: the key children are visited in.
        t: f32,
        /// Where each ray enters it: at a pop, rays whose nearest hit has since come closer
        /// than that are dropped, lane by lane, as a single ray's walk drops the entry.
        tnear: L,
    }

    struct Packet<L> {
        near: [usize; 3],
        inv: [L; 3],
        oi: [L; 3],
        o: [L; 3],
        d: [L; 3],
    }

    /// The per-lane nearest hit so far; its distance is the walk's `t_max`.
    struct Best<L: Lanes> {
        t: L,
        u: L,
        v: L,
        index: L::I,
        hit: L::M,
    }

    impl<L: Lanes> Best<L> {
        /// Primitive `index` hit at `t` (barycentrics `u`, `v`) by the lanes in `cand`: taken
        /// where it is nearer, or as near with a lower index (`Mesh::leaf_hit`'s rule).
        #[inline(always)]
        fn offer(&mut self, cand: L::M, index: u32, t: L, u: L, v: L) {
            let index = L::isplat(index);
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

    #[target_feature(enable = "avx512f")]
    pub(super) fn closest16_avx512(
        bvh: &Bvh4,
        prims: Prims,
        setup: &Setup,
        lanes: u16,
        t_min: f32,
        t_max: &[f32; 16],
    ) -> [Option<MeshHit>; 16] {
        match prims {
            Prims::Triangles(b) => {
                closest16::<Avx512, _>(bvh, &Tris(b), setup, lanes, t_min, t_max)
            }
            Prims::Spheres(s) => closest16::<Avx512, _>(bvh, &Balls(s), setup, lanes, t_min, t_max),
        }
    }

    #[target_feature(enable = "avx2")]
    pub(super) fn closest16_avx2(
        bvh: &Bvh4,
        prims: Prims,
        setup: &Setup,
        lanes: u16,
        t_min: f32,
        t_max: &[f32; 16],
    ) -> [Option<MeshHit>; 16] {
        match prims {
            Prims::Triangles(b) => closest16::<Avx2, _>(bvh, &Tris(b), setup, lanes, t_min, t_max),
            Prims::Spheres(s) => closest16::<Avx2, _>(bvh, &Balls(s), setup, lanes, t_min, t_max),
        }
    }

    #[target_feature(enable = "avx512f")]
    pub(super) fn occluded16_avx512(
        bvh: &Bvh4,
        prims: Prims,
        setup: &Setup,
        lanes: u16,
        t_min: f32,
        t_max: &[f32; 16],
    ) -> u16 {
        match prims {
            Prims::Triangles(b) => {
                occluded16::<Avx512, _>(bvh, &Tris(b), setup, lanes, t_min, t_max)
            }
            Prims::Spheres(s) => {
                occluded16::<Avx512, _>(bvh, &Balls(s), setup, lanes, t_min, t_max)
            }
        }
    }

    #[target_feature(enable = "avx2")]
    pub(super) fn occluded16_avx2(
        bvh: &Bvh4,
        prims: Prims,
        setup: &Setup,
        lanes: u16,
        t_min: f32,
        t_max: &[f32; 16],
    ) -> u16 {
        match prims {
            Prims::Triangles(b) => occluded16::<Avx2, _>(bvh, &Tris(b), setup, lanes, t_min, t_max),
            Prims::Spheres(s) => occluded16::<Avx2, _>(bvh, &Balls(s), setup, lanes, t_min, t_max),
        }
    }

    /// A kind of primitive the kernel traces: what it does at a leaf `(child, count)` for the
    /// rays in `rays`. Both methods must be `#[inline(always)]` (see `Lanes`).
    trait Leaves<L: Lanes> {
        /// Improves `best` for the rays that hit one of the leaf's primitives nearer, with
        /// the lowest-index rule for ties.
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
    }

    /// Triangle leaves: `child` is a block, `count` its triangles.
    struct Tris<'a>(&'a [Triangle4]);

    /// Sphere leaves: `child` is the first sphere, `count` how many.
    struct Balls<'a>(&'a [Sphere]);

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
            leaf(&self.0[child as usize], child, count, rays, p, t_lo, best);
        }
        #[inline(always)]
        fn any(&self, child: u32, count: u32, rays: u16, p: &Packet<L>, t_lo: L, t_hi: L) -> u16 {
            leaf_any(&self.0[child as usize], count, rays, p, t_lo, t_hi)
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
            let zero = L::splat(0.0);
            let rays = L::mask(rays);
            for index in child..child + count {
                // Upper bounds as `Group::closest` sets them: inclusive of the best so far.
                let bound = best.t.next_up_where(best.hit);
                let (cand, t) = sphere_hit(&self.0[index as usize], rays, p, t_lo, bound);
                if L::bits(cand) != 0 {
                    best.offer(cand, index, t, zero, zero);
                }
            }
        }
        #[inline(always)]
        fn any(&self, child: u32, count: u32, rays: u16, p: &Packet<L>, t_lo: L, t_hi: L) -> u16 {
            let mut left = rays;
            for k in 0..count {
                let (cand, _) =
                    sphere_hit(&self.0[(child + k) as usize], L::mask(left), p, t_lo, t_hi);
                left &= !L::bits(cand);
                if left == 0 {
                    break;
                }
            }
            rays & !left
        }
    }

    /// A sphere against the rays in `rays`: which of them hit it inside `(t_lo, t_hi)`, and
    /// where. Lane by lane, exactly the operations of `Sphere::intersect` (glam's `Affine3A`,
    /// `Vec3A::dot`), in their order.
    #[inline(always)]
    fn sphere_hit<L: Lanes>(s: &Sphere, rays: L::M, p: &Packet<L>, t_lo: L, t_hi: L) -> (L::M, L) {
        let m = &s.unit_from_world;
        let col = |v: glam::Vec3A| [L::splat(v.x), L::splat(v.y), L::splat(v.z)];
        let (x, y, z, tr) = (
            col(m.matrix3.x_axis),
            col(m.matrix3.y_axis),
            col(m.matrix3.z_axis),
            col(m.translation),
        );
        let mut o = [L::splat(0.0); 3];
        let mut d = [L::splat(0.0); 3];
        for k in 0..3 {
            o[k] = x[k]
                .mul(p.o[0])
                .add(y[k].mul(p.o[1]))
                .add(z[k].mul(p.o[2]))
                .add(tr[k]);
            d[k] = x[k].mul(p.d[0]).add(y[k].mul(p.d[1])).add(z[k].mul(p.d[2]));
        }
        let (zero, one) = (L::splat(0.0), L::splat(1.0));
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

    #[inline(always)]
    fn packet<L: Lanes>(s: &Setup) -> Packet<L> {
        Packet {
            near: s.near,
            inv: load3(&s.inv),
            oi: load3(&s.oi),
            o: load3(&s.o),
            d: load3(&s.d),
        }
    }

    #[inline(always)]
    fn closest16<L: Lanes, P: Leaves<L>>(
        bvh: &Bvh4,
        prims: &P,
        s: &Setup,
        lanes: u16,
        t_min: f32,
        t_max: &[f32; 16],
    ) -> [Option<MeshHit>; 16] {
        let p = packet::<L>(s);
        let mut best = Best::<L> {
            t: L::load(t_max),
            u: L::splat(0.0),
            v: L::splat(0.0),
            index: L::isplat(NO_HIT),
            hit: L::mask(0),
        };
        if !bvh.nodes.is_empty() && lanes != 0 {
            if s.mixed {
                walk::<L, P, true>(&bvh.nodes, prims, &p, lanes, t_min, &mut best);
            } else {
                walk::<L, P, false>(&bvh.nodes, prims, &p, lanes, t_min, &mut best);
            }
        }
        let (mut t, mut u, mut v) = ([0.0f32; 16], [0.0f32; 16], [0.0f32; 16]);
        let mut index = [0u32; 16];
        best.t.store(&mut t);
        best.u.store(&mut u);
        best.v.store(&mut v);
        L::istore(best.index, &mut index);
        let hit = L::bits(best.hit);
        std::array::from_fn(|i| (hit >> i & 1 == 1).then_some((index[i], t[i], u[i], v[i])))
    }

    /// Entry and exit distances of the rays into child `slot` of `n`, clipped to
    /// `[tnear, tfar]`. With one near plane per axis for all rays, per lane exactly
    /// `RaySetup::test`. With `MIXED` each lane takes the nearer of the two planes itself: for a
    /// box with `min <= max` that is the same plane the single ray takes (the products and
    /// differences keep their order under rounding), so the same distances, up to the sign of
    /// a zero, which no comparison sees.
    #[inline(always)]
    fn slab<L: Lanes, const MIXED: bool>(
        p: &Packet<L>,
        n: &Node4,
        slot: usize,
        mut tnear: L,
        mut tfar: L,
    ) -> (L, L) {
        for axis in 0..3 {
            let nr = if MIXED { 2 * axis } else { p.near[axis] };
            let a = L::splat(n.bounds[nr][slot])
                .mul(p.inv[axis])
                .sub(p.oi[axis]);
            let b = L::splat(n.bounds[nr ^ 1][slot])
                .mul(p.inv[axis])
                .sub(p.oi[axis]);
            if MIXED {
                tnear = tnear.max(a.min(b));
                tfar = tfar.min(a.max(b));
            } else {
                tnear = tnear.max(a);
                tfar = tfar.min(b);
            }
        }
        (tnear, tfar)
    }

    /// Any hit for each ray in `lanes`: the tree depth first, no ordering, each ray dropping
    /// out as soon as it is blocked, the walk ending when all are.
    #[inline(always)]
    fn occluded16<L: Lanes, P: Leaves<L>>(
        bvh: &Bvh4,
        prims: &P,
        s: &Setup,
        lanes: u16,
        t_min: f32,
        t_max: &[f32; 16],
    ) -> u16 {
        if s.mixed {
            walk_any::<L, P, true>(bvh, prims, s, lanes, t_min, t_max)
        } else {
            walk_any::<L, P, false>(bvh, prims, s, lanes, t_min, t_max)
        }
    }

    #[inline(always)]
    fn walk_any<L: Lanes, P: Leaves<L>, const MIXED: bool>(
        bvh: &Bvh4,
        prims: &P,
        s: &Setup,
        lanes: u16,
        t_min: f32,
        t_max: &[f32; 16],
    ) -> u16 {
        if bvh.nodes.is_empty() || lanes == 0 {
            return 0;
        }
        let p = packet::<L>(s);
        let t_lo = L::splat(t_min);
        let t_hi = L::load(t_max);
        let mut blocked = 0u16;
        let mut stack = [MaybeUninit::<(u32, u16)>::uninit(); STACK];
        stack[0] = MaybeUninit::new((0, lanes));
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            // SAFETY: the entries below `sp` were all written.
            let (node, rays) = unsafe { stack[sp].assume_init() };
            let rays = rays & !blocked;
            if rays == 0 {
                continue;
            }
            let n = &bvh.nodes[node as usize];
            let mut live = L::mask(rays);
            for slot in 0..4 {
                if !n.is_used(slot) {
                    continue;
                }
                let (tnear, tfar) = slab::<L, MIXED>(&p, n, slot, t_lo, t_hi);
                let bits = L::bits(L::and(tnear.le(tfar), live));
                if bits == 0 {
                    continue;
                }
                if n.count[slot] > 0 {
                    blocked |= prims.any(n.child[slot], n.count[slot], bits, &p, t_lo, t_hi);
                    if lanes & !blocked == 0 {
                        return blocked;
                    }
                    live = L::mask(rays & !blocked);
                } else if sp < STACK {
                    stack[sp] = MaybeUninit::new((n.child[slot], bits));
                    sp += 1;
                }
            }
        }
        blocked
    }

    /// Nearest children first; a leaf is tested for exactly the rays that enter its box before
    /// their current nearest hit (with the walks' common slack).
    #[inline(always)]
    fn walk<L: Lanes, P: Leaves<L>, const MIXED: bool>(
        nodes: &[Node4],
        prims: &P,
        p: &Packet<L>,
        lanes: u16,
        t_min: f32,
        best: &mut Best<L>,
    ) {
        let t_lo = L::splat(t_min);
        let slack = L::splat(CULL_SLACK);
        let mut stack = [MaybeUninit::<Entry<L>>::uninit(); STACK];
        let mut sp = 0usize;
        let mut cur = Entry {
            child: 0,
            count: 0,
            rays: lanes,
            t: t_min,
            tnear: t_lo,
        };
        loop {
            if cur.count > 0 {
                prims.nearest(cur.child, cur.count, cur.rays, p, t_lo, best);
            } else {
                let n = &nodes[cur.child as usize];
                let mut hits = [cur; 4];
                let mut k = 0;
                let t_far = best.t.mul(slack);
                let active = L::mask(cur.rays);
                for slot in 0..4 {
                    if !n.is_used(slot) {
                        continue;
                    }
                    let (tnear, tfar) = slab::<L, MIXED>(p, n, slot, t_lo, t_far);
                    let m = L::and(tnear.le(tfar), active);
                    let bits = L::bits(m);
                    if bits != 0 {
                        hits[k] = Entry {
                            child: n.child[slot],
                            count: n.count[slot],
                            rays: bits,
                            t: tnear.lane(bits.trailing_zeros() as usize),
                            tnear,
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
                // SAFETY: the entries below `sp` were all written.
                let e = unsafe { stack[sp].assume_init() };
                let live = e.rays & L::bits(e.tnear.le(best.t.mul(slack)));
                if live != 0 {
                    cur = Entry { rays: live, ..e };
                    break;
                }
            }
        }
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

    /// Lane `lane` of a `Triangle4` row, in all sixteen lanes.
    #[inline(always)]
    fn splat3<L: Lanes>(c: &[crate::math::Vec4; 3], lane: usize) -> [L; 3] {
        [
            L::splat(c[0][lane]),
            L::splat(c[1][lane]),
            L::splat(c[2][lane]),
        ]
    }

    #[inline(always)]
    fn load3<L: Lanes>(r: &[[f32; 16]; 3]) -> [L; 3] {
        [L::load(&r[0]), L::load(&r[1]), L::load(&r[2])]
    }

    /// Triangle `lane` of `tri` against the rays in `rays`: which of them hit it beyond
    /// `t_lo` with barycentrics inside, and the distances and barycentrics. Lane by lane,
    /// exactly the operations of `Triangle4::intersect`, in its order.
    #[inline(always)]
    fn intersect<L: Lanes>(
        tri: &Triangle4,
        lane: usize,
        rays: L::M,
        p: &Packet<L>,
        t_lo: L,
    ) -> (L::M, L, L, L) {
        let zero = L::splat(0.0);
        let one = L::splat(1.0);
        let (e1, e2, p0) = (
            splat3::<L>(&tri.e1, lane),
            splat3::<L>(&tri.e2, lane),
            splat3::<L>(&tri.p0, lane),
        );
        let d = &p.d;
        let pvec = cross(d, &e2);
        let det = dot(&e1, &pvec);
        let inv_det = one.div(det);
        let tvec = [p.o[0].sub(p0[0]), p.o[1].sub(p0[1]), p.o[2].sub(p0[2])];
        let u = dot(&tvec, &pvec).mul(inv_det);
        let qvec = cross(&tvec, &e1);
        let v = dot(d, &qvec).mul(inv_det);
        let t = dot(&e2, &qvec).mul(inv_det);
        let mut ok = L::and(rays, det.ne(zero));
        ok = L::and(ok, L::and(u.ge(zero), u.le(one)));
        ok = L::and(ok, L::and(v.ge(zero), u.add(v).le(one)));
        ok = L::and(ok, t.gt(t_lo));
        (ok, t, u, v)
    }

    /// Block `block`'s triangles against the rays in `rays`, in lane order.
    #[inline(always)]
    fn leaf<L: Lanes>(
        tri: &Triangle4,
        block: u32,
        count: u32,
        rays: u16,
        p: &Packet<L>,
        t_lo: L,
        best: &mut Best<L>,
    ) {
        let rays = L::mask(rays);
        for lane in 0..count.min(4) as usize {
            let (ok, t, u, v) = intersect(tri, lane, rays, p, t_lo);
            if L::bits(ok) != 0 {
                best.offer(ok, 4 * block + lane as u32, t, u, v);
            }
        }
    }

    /// Which of the rays in `rays` hit one of the leaf's triangles inside `(t_lo, t_hi)`.
    #[inline(always)]
    fn leaf_any<L: Lanes>(
        tri: &Triangle4,
        count: u32,
        rays: u16,
        p: &Packet<L>,
        t_lo: L,
        t_hi: L,
    ) -> u16 {
        let mut left = rays;
        for lane in 0..count.min(4) as usize {
            let (ok, t, _, _) = intersect(tri, lane, L::mask(left), p, t_lo);
            left &= !L::bits(L::and(ok, t.lt(t_hi)));
            if left == 0 {
                break;
            }
        }
        rays & !left
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Triangle;
    use crate::math::{Interval, Mat4, Vec3};
    use crate::scene::mesh::Mesh;
    use crate::scene::Group;
    use crate::scene::PrimInfo;
    use crate::test_rng::Lcg;

    fn key(h: Option<MeshHit>) -> Option<(u32, u32, u32, u32)> {
        h.map(|(i, t, u, v)| (i, t.to_bits(), u.to_bits(), v.to_bits()))
    }

    fn kernels() -> Vec<Kernel> {
        let k: Vec<Kernel> = Kernel::all()
            .into_iter()
            .filter(|k| k.runs_here())
            .collect();
        if k.is_empty() {
            eprintln!("skipped: this CPU runs no sixteen-lane kernel (AVX2 or AVX-512)");
        }
        k
    }

    /// Small random triangles, a third of them given six times over (more than a leaf holds),
    /// and copies of one large triangle among them, so that rays meet equally near triangles
    /// in different leaves and the tie rule decides.
    fn mesh(g: &mut Lcg) -> Mesh {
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
        Mesh::new(tris.clone(), vec![info; tris.len()])
    }

    /// Packets of four kinds: camera-like (one origin, one direction octant, narrow or wide),
    /// directions of mixed signs from one origin, and rays from scattered origins every which
    /// way (as shadow and mirror rays of a pixel block can be); some lanes left out.
    fn packet(g: &mut Lcg, k: usize) -> ([Ray; 16], u16) {
        let origin = (g.vec() * 2.0 - Vec3::ONE) * 8.0;
        let toward = (g.vec() * 2.0 - Vec3::ONE) * 2.0;
        let rays: [Ray; 16] = std::array::from_fn(|i| match k % 4 {
            0 | 1 => {
                let spread = if k.is_multiple_of(4) { 0.05 } else { 0.6 };
                let jitter = Vec3::new((i % 4) as f32, (i / 4) as f32, g.next()) * spread;
                Ray::new(origin, (toward + jitter - origin).normalize())
            }
            2 => Ray::new(Vec3::ZERO, (g.vec() * 2.0 - Vec3::ONE).normalize()),
            _ => Ray::new(
                (g.vec() * 2.0 - Vec3::ONE) * 5.0,
                (g.vec() * 2.0 - Vec3::ONE).normalize(),
            ),
        });
        let lanes = if k % 5 == 4 {
            0b1011_0110_1101_0011
        } else {
            0xFFFF
        };
        (rays, lanes)
    }

    #[test]
    fn sixteen_lanes_give_the_single_ray_answers() {
        for kernel in kernels() {
            let mut g = Lcg(11);
            let mesh = mesh(&mut g);
            let mut hits = 0;
            for k in 0..600 {
                let (rays, lanes) = packet(&mut g, k);
                let range = match k % 3 {
                    0 => Interval::POSITIVE,
                    1 => Interval::new(0.5, f32::INFINITY),
                    _ => Interval::new(0.0, 9.0),
                };
                let prims = Prims::Triangles(&mesh.blocks);
                let t_max = [range.max; 16];
                let block = Block::with_kernel(Some(kernel), &rays, lanes);
                let got = closest16(&mesh.bvh, prims, &block, lanes, range.min, &t_max)
                    .expect("the kernel runs here");
                for (i, ray) in rays.iter().enumerate() {
                    let one = (lanes >> i & 1 == 1)
                        .then(|| mesh.closest(ray, range))
                        .flatten();
                    hits += usize::from(one.is_some());
                    assert_eq!(key(got[i]), key(one), "{kernel:?}, packet {k}, ray {i}");
                }
                // The 4-wide quads, for the same rays, agree too.
                if lanes == 0xFFFF {
                    for q in 0..4 {
                        let quad = [0, 1, 2, 3].map(|i| rays[4 * q + i]);
                        let four = mesh.closest_packet(&[quad], range);
                        for i in 0..4 {
                            assert_eq!(
                                key(four[0][i]),
                                key(got[4 * q + i]),
                                "packet {k}, quad {q}"
                            );
                        }
                    }
                }
            }
            assert!(
                hits > 2000,
                "{kernel:?}: only {hits} hits, the test does not test much"
            );
        }
    }

    #[test]
    fn sixteen_lanes_give_the_single_ray_any_hits() {
        for kernel in kernels() {
            let mut g = Lcg(12);
            let mesh = mesh(&mut g);
            let (mut blocked, mut open) = (0, 0);
            for k in 0..600 {
                let (rays, lanes) = packet(&mut g, k);
                let t_min = if k % 2 == 0 { 0.0 } else { 1e-4 };
                let t_max: [f32; 16] = std::array::from_fn(|i| match (k + i) % 3 {
                    0 => f32::INFINITY,
                    _ => g.next() * 12.0,
                });
                let prims = Prims::Triangles(&mesh.blocks);
                let block = Block::with_kernel(Some(kernel), &rays, lanes);
                let got = occluded16(&mesh.bvh, prims, &block, lanes, t_min, &t_max)
                    .expect("the kernel runs here");
                for (i, ray) in rays.iter().enumerate() {
                    let one = lanes >> i & 1 == 1 && mesh.any(ray, Interval::new(t_min, t_max[i]));
                    blocked += usize::from(one);
                    open += usize::from(!one);
                    assert_eq!(got >> i & 1 == 1, one, "{kernel:?}, packet {k}, ray {i}");
                }
            }
            assert!(
                blocked > 1000 && open > 1000,
                "{kernel:?}: {blocked} blocked, {open} open"
            );
        }
    }

    /// Spheres and ellipsoids under random transforms, some repeated (the big ones more times
    /// than a leaf holds), so that equally near spheres in different leaves meet the tie rule.
    fn balls(g: &mut Lcg) -> Group<Sphere> {
        let mut shapes = Vec::new();
        for i in 0..1500 {
            let c = (g.vec() * 2.0 - Vec3::ONE) * 6.0;
            let m = Mat4::from_scale_rotation_translation(
                Vec3::ONE + g.vec() * 2.0,
                glam::Quat::from_axis_angle((g.vec() - 0.5).normalize_or(Vec3::Y), g.next() * 3.0),
                Vec3::ZERO,
            );
            let r = if i % 50 == 0 {
                2.0
            } else {
                0.05 + g.next() * 0.3
            };
            let s = Sphere::new(m, c, r).expect("a valid sphere");
            shapes.push(s);
            // Copies: a few of each small one, more of each big one than a leaf holds.
            let copies = if i % 50 == 0 {
                11
            } else {
                usize::from(i % 5 == 0)
            };
            for _ in 0..copies {
                shapes.push(s);
            }
        }
        let info = PrimInfo {
            material: 0,
            normals: PrimInfo::FLAT,
        };
        Group::new(shapes.clone(), vec![info; shapes.len()])
    }

    #[test]
    fn sixteen_lanes_give_the_single_ray_sphere_answers() {
        for kernel in kernels() {
            let mut g = Lcg(13);
            let group = balls(&mut g);
            let (mut hits, mut blocked) = (0, 0);
            for k in 0..600 {
                let (rays, lanes) = packet(&mut g, k);
                let t_min = if k % 2 == 0 { 0.0 } else { 1e-4 };
                let t_max: [f32; 16] = std::array::from_fn(|i| match (k + i) % 3 {
                    0 => f32::INFINITY,
                    _ => g.next() * 12.0,
                });
                let prims = Prims::Spheres(&group.shapes);
                let block = Block::with_kernel(Some(kernel), &rays, lanes);
                let got = closest16(&group.bvh, prims, &block, lanes, t_min, &t_max)
                    .expect("the kernel runs here");
                let any = occluded16(&group.bvh, prims, &block, lanes, t_min, &t_max)
                    .expect("the kernel runs here");
                for (i, ray) in rays.iter().enumerate() {
                    let range = Interval::new(t_min, t_max[i]);
                    let on = lanes >> i & 1 == 1;
                    let one = on.then(|| group.closest(ray, range)).flatten();
                    hits += usize::from(one.is_some());
                    assert_eq!(key(got[i]), key(one), "{kernel:?}, packet {k}, ray {i}");
                    let b = on && group.any(ray, range);
                    blocked += usize::from(b);
                    assert_eq!(
                        any >> i & 1 == 1,
                        b,
                        "{kernel:?}, packet {k}, ray {i} (any)"
                    );
                }
            }
            assert!(
                hits > 1000 && blocked > 1000,
                "{kernel:?}: {hits} hits, {blocked} blocked"
            );
        }
    }
}

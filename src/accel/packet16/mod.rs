//! Sixteen rays through a 4-wide BVH at once, one ray per SIMD lane: each child box is tested
//! against all sixteen rays with one instruction per term (two with AVX2), and each triangle or
//! sphere of a leaf against all the rays that enter the leaf. The renderer traces a 4x4 pixel
//! block's camera rays as one such packet, and so the block's shadow rays toward each light and
//! its mirror rays (nearest hit and any hit). When the rays' directions agree in sign on each
//! axis one near plane per axis serves all lanes; otherwise each lane picks its own.
//!
//! Per lane the arithmetic is exactly the single ray's (the box test of `bvh4`, the primitive
//! tests of `geometry`), and ties between equally near primitives go to the lowest index as in
//! the single-ray queries, so each ray gets bit for bit what it gets alone, whichever kernel
//! traces it. The kernel is written once over the `Lanes` trait (`lanes.rs`) and compiled for
//! AVX-512 and AVX2 (`x86.rs`) and for plain arrays (`portable.rs`, any CPU); `packet.rs` holds
//! the rays as the kernel reads them, `walk.rs` the two tree walks, `leaves.rs` the primitive
//! tests.

mod lanes;
mod leaves;
mod packet;
mod portable;
mod walk;
#[cfg(target_arch = "x86_64")]
mod x86;

use crate::accel::Bvh4;
use crate::geometry::{Sphere, Triangle4};
use crate::math::Ray;
use packet::Rows;
use portable::{Anywhere, Portable};
pub use walk::{ALONE_NODES, SceneHits};

/// A compiled version of the sixteen-lane kernel. Every version gives the same answers; they
/// differ only in speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// One 512-bit register of sixteen lanes (x86-64 with AVX-512F).
    Avx512,
    /// Two 256-bit registers of eight lanes (x86-64 with AVX2).
    Avx2,
    /// Arrays of sixteen the compiler vectorises for the target's baseline (any CPU).
    Portable,
}

impl Default for Kernel {
    /// The fastest version this CPU runs.
    fn default() -> Kernel {
        Kernel::detect()
    }
}

impl Kernel {
    /// The fastest version this CPU runs.
    pub fn detect() -> Kernel {
        Kernel::all()
            .into_iter()
            .find(|k| k.runs_here())
            .unwrap_or(Kernel::Portable)
    }

    /// Every version, fastest first.
    pub fn all() -> [Kernel; 3] {
        [Kernel::Avx512, Kernel::Avx2, Kernel::Portable]
    }

    /// The versions this CPU runs, fastest first.
    pub fn available() -> Vec<Kernel> {
        Kernel::all()
            .into_iter()
            .filter(|k| k.runs_here())
            .collect()
    }

    /// Whether this CPU has what the version is compiled for.
    pub fn runs_here(self) -> bool {
        !matches!(Isa::of(self), Isa::Portable(_)) || self == Kernel::Portable
    }

    /// A name for messages: `AVX-512`, `AVX2` or `portable`.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Avx512 => "AVX-512",
            Kernel::Avx2 => "AVX2",
            Kernel::Portable => "portable",
        }
    }

    /// The version a name in any case names (`avx512`, `avx-512`, `avx2`, `portable`).
    pub fn from_name(name: &str) -> Option<Kernel> {
        let key: String = name
            .chars()
            .filter(|c| c.is_ascii_alphanumeric())
            .collect::<String>()
            .to_ascii_lowercase();
        match key.as_str() {
            "avx512" => Some(Kernel::Avx512),
            "avx2" => Some(Kernel::Avx2),
            "portable" => Some(Kernel::Portable),
            _ => None,
        }
    }
}

/// A kernel with the proof that this CPU runs it.
#[derive(Clone, Copy, Debug)]
enum Isa {
    #[cfg(target_arch = "x86_64")]
    Avx512(x86::Avx512Cpu),
    #[cfg(target_arch = "x86_64")]
    Avx2(x86::Avx2Cpu),
    Portable(Anywhere),
}

impl Isa {
    /// `kernel` where the CPU runs it, else the portable one.
    fn of(kernel: Kernel) -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            let isa = match kernel {
                Kernel::Avx512 => x86::Avx512Cpu::detect().map(Isa::Avx512),
                Kernel::Avx2 => x86::Avx2Cpu::detect().map(Isa::Avx2),
                Kernel::Portable => None,
            };
            if let Some(isa) = isa {
                return isa;
            }
        }
        let _ = kernel;
        Isa::Portable(Anywhere)
    }
}

/// Sixteen rays to trace together (a pixel block's camera, shadow or mirror rays), as rows,
/// with the kernel that traces them. Each query loads them into lanes and prepares the slab
/// test there (`packet::Packet::new`), giving the lanes outside `lanes` a copy of a ray inside.
pub struct RayPacket {
    isa: Isa,
    o: [[f32; 16]; 3],
    d: [[f32; 16]; 3],
    lanes: u16,
}

impl RayPacket {
    /// The rays in `lanes` (bit `i` for ray `i`), traced with `kernel` (or, where this CPU
    /// does not run it, with the portable one).
    pub fn new(kernel: Kernel, rays: &[Ray; 16], lanes: u16) -> RayPacket {
        // Each row made whole: zeroed rows set lane by lane cost a memset more (0.6% of the
        // Cornell box's instructions).
        RayPacket {
            isa: Isa::of(kernel),
            o: [
                std::array::from_fn(|i| rays[i].origin.x),
                std::array::from_fn(|i| rays[i].origin.y),
                std::array::from_fn(|i| rays[i].origin.z),
            ],
            d: [
                std::array::from_fn(|i| rays[i].dir.x),
                std::array::from_fn(|i| rays[i].dir.y),
                std::array::from_fn(|i| rays[i].dir.z),
            ],
            lanes,
        }
    }

    /// The origins' x, y and z rows (lanes outside the packet's hold anything).
    #[inline(always)]
    pub fn origins(&self) -> &[[f32; 16]; 3] {
        &self.o
    }

    /// The directions' x, y and z rows.
    #[inline(always)]
    pub fn dirs(&self) -> &[[f32; 16]; 3] {
        &self.d
    }

    /// The rows, borrowed, as the walks read them.
    fn rows(&self) -> Rows<'_> {
        Rows {
            o: &self.o,
            d: &self.d,
            lanes: self.lanes,
        }
    }

    /// The kernel that traces this packet.
    pub fn kernel(&self) -> Kernel {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512(_) => Kernel::Avx512,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2(_) => Kernel::Avx2,
            Isa::Portable(_) => Kernel::Portable,
        }
    }
}

/// Calls a walk with the packet's instruction set: `$avx512` or `$avx2` (entry points that
/// enable it) or the portable lanes' `$portable`, with the CPU token and `$args`.
macro_rules! dispatch {
    ($isa:expr, $avx512:ident, $avx2:ident, $portable:path, ($($arg:expr),*)) => {
        match $isa {
            // SAFETY: the token proves the CPU has AVX-512F, which the entry point enables.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512(cpu) => unsafe { $avx512(cpu, $($arg),*) },
            // SAFETY: the token proves the CPU has AVX2, which the entry point enables.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2(cpu) => unsafe { $avx2(cpu, $($arg),*) },
            Isa::Portable(cpu) => $portable(cpu, $($arg),*),
        }
    };
}

/// The nearest hits of the packet's rays in `lanes` (a subset of its lanes), ray `i` at a
/// distance in `(t_min, t_max[i])`, among a scene's triangles (packed four to a `Triangle4`)
/// and spheres, each set under its own 4-wide tree (either may be empty): per ray exactly
/// what the single-ray queries give it, triangles first, then spheres where strictly nearer.
#[inline]
pub fn closest_scene16(
    tris: (&Bvh4, &[Triangle4]),
    balls: (&Bvh4, &[Sphere]),
    packet: &RayPacket,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
) -> SceneHits {
    let lanes = lanes & packet.lanes;
    if lanes == 0 || (tris.0.nodes.is_empty() && balls.0.nodes.is_empty()) {
        return SceneHits::NONE;
    }
    dispatch!(
        packet.isa,
        closest_scene_avx512,
        closest_scene_avx2,
        walk::closest_scene16::<Portable>,
        (tris, balls, &packet.rows(), lanes, t_min, t_max)
    )
}

/// Which of the packet's rays in `lanes` a scene's triangles or spheres block at a distance in
/// `(t_min, t_max[i])` (bit `i` for ray `i`), as the single-ray any-hit query answers for each.
#[inline]
pub fn occluded_scene16(
    tris: (&Bvh4, &[Triangle4]),
    balls: (&Bvh4, &[Sphere]),
    packet: &RayPacket,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
) -> u16 {
    occluded_rows(tris, balls, packet.isa, &packet.rows(), lanes, t_min, t_max)
}

/// `occluded_scene16` for the rays in `lanes` given as rows where they lie (as
/// direct lighting's light terms hold them, without a copy into a packet), traced with `kernel`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn occluded_scene16_rows(
    tris: (&Bvh4, &[Triangle4]),
    balls: (&Bvh4, &[Sphere]),
    kernel: Kernel,
    o: &[[f32; 16]; 3],
    d: &[[f32; 16]; 3],
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
) -> u16 {
    let rows = Rows { o, d, lanes };
    occluded_rows(tris, balls, Isa::of(kernel), &rows, lanes, t_min, t_max)
}

/// The any-hit query of both trees for `rows`, with instruction set `isa`.
#[inline]
fn occluded_rows(
    tris: (&Bvh4, &[Triangle4]),
    balls: (&Bvh4, &[Sphere]),
    isa: Isa,
    rows: &Rows<'_>,
    lanes: u16,
    t_min: f32,
    t_max: &[f32; 16],
) -> u16 {
    let lanes = lanes & rows.lanes;
    if lanes == 0 || (tris.0.nodes.is_empty() && balls.0.nodes.is_empty()) {
        return 0;
    }
    dispatch!(
        isa,
        occluded_scene_avx512,
        occluded_scene_avx2,
        walk::occluded_scene16::<Portable>,
        (tris, balls, rows, lanes, t_min, t_max)
    )
}

/// The kernel's entry points for one instruction set: the generic walks compiled with it.
macro_rules! entry_points {
    ($feature:literal, $lanes:ty, $cpu:ty, $closest_scene:ident, $occluded_scene:ident) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $feature)]
        fn $closest_scene(
            cpu: $cpu,
            tris: (&Bvh4, &[Triangle4]),
            balls: (&Bvh4, &[Sphere]),
            rows: &Rows<'_>,
            lanes: u16,
            t_min: f32,
            t_max: &[f32; 16],
        ) -> SceneHits {
            walk::closest_scene16::<$lanes>(cpu, tris, balls, rows, lanes, t_min, t_max)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $feature)]
        fn $occluded_scene(
            cpu: $cpu,
            tris: (&Bvh4, &[Triangle4]),
            balls: (&Bvh4, &[Sphere]),
            rows: &Rows<'_>,
            lanes: u16,
            t_min: f32,
            t_max: &[f32; 16],
        ) -> u16 {
            walk::occluded_scene16::<$lanes>(cpu, tris, balls, rows, lanes, t_min, t_max)
        }
    };
}

entry_points!(
    "avx512f",
    x86::Avx512,
    x86::Avx512Cpu,
    closest_scene_avx512,
    occluded_scene_avx512
);
entry_points!(
    "avx2",
    x86::Avx2,
    x86::Avx2Cpu,
    closest_scene_avx2,
    occluded_scene_avx2
);

pub(crate) use lanes::Lanes;

/// Code written once over `Lanes` (the shading of sixteen path vertices, say), to be run with
/// a kernel's instruction set. `call` must be `#[inline(always)]`, and so everything it calls
/// on lanes, so that it is compiled into the entry point that enables the instructions.
pub(crate) trait LaneFn {
    /// What it gives.
    type Out;
    /// Runs it on lanes of type `L`, which `cpu` proves this CPU runs.
    fn call<L: Lanes>(self, cpu: L::Cpu) -> Self::Out;
}

/// Runs `f` with `kernel`'s lanes (or, where this CPU does not run it, the portable ones).
#[inline]
pub(crate) fn run_lanes<F: LaneFn>(kernel: Kernel, f: F) -> F::Out {
    match Isa::of(kernel) {
        // SAFETY: the token proves the CPU has AVX-512F, which the entry point enables.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512(cpu) => unsafe { run_avx512(cpu, f) },
        // SAFETY: the token proves the CPU has AVX2, which the entry point enables.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2(cpu) => unsafe { run_avx2(cpu, f) },
        Isa::Portable(cpu) => f.call::<Portable>(cpu),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq")]
fn run_avx512<F: LaneFn>(cpu: x86::Avx512Cpu, f: F) -> F::Out {
    f.call::<x86::Avx512>(cpu)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_avx2<F: LaneFn>(cpu: x86::Avx2Cpu, f: F) -> F::Out {
    f.call::<x86::Avx2>(cpu)
}

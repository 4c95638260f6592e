//! Integrators: what a camera ray is worth. The Whitted ray tracer (`whitted.rs`) is driven
//! through `Integrator`, which lets it shade a 4x4 pixel block at once; the Monte Carlo ones
//! (`analytic.rs`, `direct.rs`, `path.rs`, sharing `mc.rs` and the SIMD vertex code of
//! `wide.rs`) through `SampleIntegrator`: each sample is a camera ray and its own `Sampler`,
//! and its value depends on nothing else; the render loop hands them over a block's pass at a
//! time (`sample_many`), and they trace every other ray themselves.

mod analytic;
mod direct;
mod mc;
mod path;
mod whitted;
mod wide;

pub use analytic::AnalyticDirect;
pub use direct::Direct;
pub use mc::shadow_t_max;
pub use path::PathTracer;
pub use whitted::Whitted;

use crate::math::{Interval, Ray, Vec3};
use crate::sampling::Sampler;
use crate::scene::{Hit, Scene};

/// Counts of rays traced, by kind, for `--stats` and the summary line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounters {
    /// Camera rays.
    pub camera: u64,
    /// Shadow rays.
    pub shadow: u64,
    /// Mirror rays.
    pub reflection: u64,
    /// Bounce rays of Monte Carlo paths.
    pub bounce: u64,
}

impl RayCounters {
    /// All rays.
    pub fn total(&self) -> u64 {
        self.camera + self.shadow + self.reflection + self.bounce
    }

    /// Adds another set of counts.
    pub fn add(&mut self, o: &RayCounters) {
        self.camera += o.camera;
        self.shadow += o.shadow;
        self.reflection += o.reflection;
        self.bounce += o.bounce;
    }
}

/// What a camera ray is worth: the seam between the render loop and a shading model.
pub trait Integrator: Sync {
    /// The colour seen along camera ray `ray` (unit direction), whose nearest hit in front of the
    /// camera is `hit` (the render loop finds camera hits four at a time).
    fn radiance_from(
        &self,
        scene: &Scene,
        ray: &Ray,
        hit: Option<Hit>,
        counters: &mut RayCounters,
    ) -> Vec3;

    /// The colours seen along sixteen camera rays (a 4x4 pixel block) with their nearest hits:
    /// each exactly what `radiance_from` gives it. An integrator may trace the block's
    /// secondary rays together; by default each ray goes alone.
    fn radiance_from16(
        &self,
        scene: &Scene,
        rays: &[Ray; 16],
        hits: &[Option<Hit>; 16],
        counters: &mut RayCounters,
    ) -> [Vec3; 16] {
        std::array::from_fn(|i| self.radiance_from(scene, &rays[i], hits[i], counters))
    }

    /// The colour seen along camera ray `ray`.
    fn radiance(&self, scene: &Scene, ray: &Ray, counters: &mut RayCounters) -> Vec3 {
        let hit = scene.closest_hit(ray, Interval::POSITIVE);
        self.radiance_from(scene, ray, hit, counters)
    }
}

/// An integrator that estimates a pixel one sample at a time: given the sample's camera ray
/// and its random numbers, the colour it sees. Every call with the same ray and sampler gives
/// the same colour.
pub trait SampleIntegrator: Sync {
    /// The colour seen along camera ray `ray` (unit direction).
    fn sample(
        &self,
        scene: &Scene,
        ray: &Ray,
        sampler: &mut Sampler,
        counters: &mut RayCounters,
    ) -> Vec3;

    /// The colours seen along the camera rays in `lanes` (a 4x4 pixel block's, bit `i` for
    /// ray `i`), each exactly what `sample` gives it with its own sampler; lanes left out
    /// answer black. An integrator may trace the rays as packets; by default each goes alone.
    fn sample16(
        &self,
        scene: &Scene,
        rays: &[Ray; 16],
        lanes: u16,
        samplers: &mut [Sampler; 16],
        counters: &mut RayCounters,
    ) -> [Vec3; 16] {
        std::array::from_fn(|i| {
            if lanes >> i & 1 == 1 {
                self.sample(scene, &rays[i], &mut samplers[i], counters)
            } else {
                Vec3::ZERO
            }
        })
    }

    /// The colours seen along many camera rays, `rays[k]` with `samplers[k]` into `out[k]`,
    /// each exactly what `sample` gives it; runs of sixteen are best a pixel block's rays
    /// (they trace as one camera packet). By default sixteen at a time through `sample16`.
    fn sample_many(
        &self,
        scene: &Scene,
        rays: &[Ray],
        samplers: &mut [Sampler],
        out: &mut [Vec3],
        counters: &mut RayCounters,
    ) {
        for ((r, s), o) in rays
            .chunks(16)
            .zip(samplers.chunks_mut(16))
            .zip(out.chunks_mut(16))
        {
            let n = r.len();
            let rays16: [Ray; 16] = std::array::from_fn(|i| r[i.min(n - 1)]);
            let mut s16: [Sampler; 16] = std::array::from_fn(|i| s[i.min(n - 1)].clone());
            let lanes = if n >= 16 { 0xFFFF } else { (1u16 << n) - 1 };
            let v = self.sample16(scene, &rays16, lanes, &mut s16, counters);
            o.copy_from_slice(&v[..n]);
            for (a, b) in s.iter_mut().zip(s16) {
                *a = b;
            }
        }
    }
}

impl SampleIntegrator for Whitted {
    fn sample(
        &self,
        scene: &Scene,
        ray: &Ray,
        _: &mut Sampler,
        counters: &mut RayCounters,
    ) -> Vec3 {
        self.radiance(scene, ray, counters)
    }
}

/// `sample` as lane 0 of `sample16` (for integrators that compute blocks, so that a sample
/// alone gives what it gives in a block).
fn sample_as_one_lane<I: SampleIntegrator + ?Sized>(
    integrator: &I,
    scene: &Scene,
    ray: &Ray,
    sampler: &mut Sampler,
    counters: &mut RayCounters,
) -> Vec3 {
    let mut samplers: [Sampler; 16] = std::array::from_fn(|_| sampler.clone());
    let v = integrator.sample16(scene, &[*ray; 16], 1, &mut samplers, counters);
    *sampler = samplers[0].clone();
    v[0]
}

/// The integrator a scene's settings choose, for the sample loop.
pub fn for_scene(scene: &Scene, whitted: Whitted) -> Box<dyn SampleIntegrator> {
    use crate::settings::IntegratorKind as K;
    match scene.settings.integrator {
        K::Raytracer => Box::new(whitted),
        K::AnalyticDirect => Box::new(AnalyticDirect),
        K::Direct => Box::new(Direct),
        K::PathTracer => Box::new(PathTracer),
    }
}

/// The lanes set in `mask`, lowest first. Loops over a block's live lanes go through these
/// rather than test each of the sixteen bits: one branch a live lane instead of one a bit,
/// whose outcome is random as paths end (cachegrind's simple model mispredicts many of them;
/// this machine's predictor was measured to cope with either form).
#[inline(always)]
fn ones(mask: u16) -> Ones {
    Ones(mask)
}

/// The iterator of `ones`.
struct Ones(u16);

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
mod ones_tests {
    /// `ones` gives exactly the set bits, in order, for every mask.
    #[test]
    fn ones_lists_the_set_lanes_in_order() {
        for mask in 0..=u16::MAX {
            let want: Vec<usize> = (0..16).filter(|i| mask >> i & 1 == 1).collect();
            assert_eq!(super::ones(mask).collect::<Vec<_>>(), want, "{mask:#06x}");
        }
    }
}

//! `direct`: Monte Carlo direct lighting. At a camera ray's hit, `lightsamples` points on each
//! quad light (stratified with `lightstratify on`) and every point and directional light, each
//! with a shadow ray: L = Σ_lights (A/N) Σ_k L f V max(0, n·ω) max(0, n_l·(−ω)) / R², f the
//! material's BRDF; plus what the hit emits. No indirect light.

use super::mc::{Shading, direct_light16};
use super::wide::{Points, lane};
use super::{RayCounters, SampleIntegrator};
use crate::math::{Interval, Ray, Vec3};
use crate::sampling::Sampler;
use crate::scene::Scene;

/// The Monte Carlo direct-lighting integrator.
#[derive(Clone, Copy, Debug, Default)]
pub struct Direct;

impl SampleIntegrator for Direct {
    /// One lane of `sample16`, so that a sample is the same alone or in a block.
    fn sample(&self, scene: &Scene, ray: &Ray, sampler: &mut Sampler, c: &mut RayCounters) -> Vec3 {
        super::sample_as_one_lane(self, scene, ray, sampler, c)
    }

    fn sample16(
        &self,
        scene: &Scene,
        rays: &[Ray; 16],
        lanes: u16,
        samplers: &mut [Sampler; 16],
        c: &mut RayCounters,
    ) -> [Vec3; 16] {
        c.camera += u64::from(lanes.count_ones());
        let hits = scene.closest_hits16(rays, lanes, Interval::POSITIVE);
        let mut color = [Vec3::ZERO; 16];
        let mut shading = [Shading::NONE; 16];
        let mut lit = 0u16;
        // What the inside of an absorbing object keeps of the light (a camera inside one).
        let mut kept = [Vec3::ONE; 16];
        for i in 0..16 {
            let Some(hit) = &hits[i] else { continue };
            let s = Shading::new(scene, &rays[i], hit);
            color[i] = s.emitted;
            kept[i] = s.absorbed;
            if !s.bsdf.is_black() {
                shading[i] = s;
                lit |= 1 << i;
            }
        }
        let st = &scene.settings;
        let d = direct_light16(
            scene,
            &shading,
            &Points::new(&shading, false),
            lit,
            st.light_samples,
            st.light_stratify,
            None,
            samplers,
            true,
            c,
        );
        for i in 0..16 {
            if lit >> i & 1 == 1 {
                color[i] += lane(&d, i);
            }
            color[i] *= kept[i];
        }
        color
    }
}

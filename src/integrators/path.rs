//! `pathtracer`: paths of up to `maxdepth` bounces from the camera.
//!
//! - `nexteventestimation off`: emission counts wherever a path meets it.
//! - `on`: every light is sampled at every vertex (`lightsamples` points on each quad light);
//!   a quad light's emission then counts only on camera rays, and surfaces' own `emission`
//!   (which no light sample reaches) wherever they are met.
//! - `mis`: both, quad-light samples and BSDF samples weighted by the power heuristic.
//!
//! Bounce directions come from `importancesampling` (hemisphere, cosine or BRDF lobes).
//! `maxdepth N` is N bounces in every mode, so all of them converge to the same image; with
//! `russianroulette on` a path continues with probability min(1, max channel of its
//! throughput) and is divided by it, and `maxdepth -1` leaves the length to the roulette.

use super::mc::{direct_light16, Shading};
use super::{RayCounters, SampleIntegrator};
use crate::math::{Interval, Ray, Vec3, RAY_EPSILON};
use crate::sampling::{power_heuristic, Sampler};
use crate::scene::Scene;
use crate::settings::Nee;

/// Scenes of at most this many primitives trace even incoherent bounce and shadow rays as
/// packets: their BVHs are so shallow that the rays visit the same nodes anyway (measured on
/// the Cornell box, 40 primitives, and the dragon, 100k: packets are faster on the first,
/// single rays on the second).
const SMALL_SCENE: usize = 4096;

/// Whether a path's last bounce ray (from the vertex at depth `maxdepth - 1`) can add
/// anything. With `nexteventestimation on` the light it could reach has been counted by the
/// light sample and weighs zero, so it is not traced, unless some surface has an `emission`
/// of its own (which no light sample reaches) or the vertex is a delta one (glass, where no
/// light sample is taken). Leaving it out changes no pixel, bit for bit.
fn last_bounce_counts(scene: &Scene) -> bool {
    scene.settings.nee != Nee::On
        || scene
            .materials
            .iter()
            .any(|m| m.light.is_none() && m.emission != Vec3::ZERO)
}

/// The path tracer.
#[derive(Clone, Copy, Debug, Default)]
pub struct PathTracer;

impl SampleIntegrator for PathTracer {
    /// One lane of `sample16`, so that a sample is the same alone or in a block.
    fn sample(&self, scene: &Scene, ray: &Ray, sampler: &mut Sampler, c: &mut RayCounters) -> Vec3 {
        let mut samplers: [Sampler; 16] = std::array::from_fn(|_| sampler.clone());
        let v = self.sample16(scene, &[*ray; 16], 1, &mut samplers, c);
        *sampler = samplers[0].clone();
        v[0]
    }

    fn sample16(
        &self,
        scene: &Scene,
        rays: &[Ray; 16],
        lanes: u16,
        samplers: &mut [Sampler; 16],
        c: &mut RayCounters,
    ) -> [Vec3; 16] {
        let st = &scene.settings;
        let n_light = st.light_samples as f32;
        let mut radiance = [Vec3::ZERO; 16];
        let mut beta = [Vec3::ONE; 16];
        let mut rays = *rays;
        let mut range = Interval::POSITIVE;
        let mut prev_pdf = [0.0f32; 16];
        let mut prev_p: [Vec3; 16] = std::array::from_fn(|i| rays[i].origin);
        let mut prev_delta = [false; 16];
        let mut alive = lanes;
        let small = scene.primitive_count() <= SMALL_SCENE;
        let last_bounce_counts = last_bounce_counts(scene);
        let mut shading = [Shading::NONE; 16];
        for depth in 0..=scene.path_bounces {
            if alive == 0 {
                break;
            }
            let n = u64::from(alive.count_ones());
            if depth == 0 {
                c.camera += n;
            } else {
                c.bounce += n;
            }
            // Camera rays as one packet; bounce rays, which scatter, one by one unless the
            // scene is small enough for all of them to walk the same few nodes anyway.
            let coherent = depth == 0 || small;
            let hits: [Option<crate::scene::Hit>; 16] = if coherent {
                scene.closest_hits16(&rays, alive, range)
            } else {
                std::array::from_fn(|i| {
                    (alive >> i & 1 == 1)
                        .then(|| scene.closest_hit(&rays[i], range))
                        .flatten()
                })
            };
            // The lanes whose path goes on from a shading point in `shading`.
            let mut have = 0u16;
            for i in 0..16 {
                if alive >> i & 1 == 0 {
                    continue;
                }
                let Some(hit) = &hits[i] else {
                    alive &= !(1 << i);
                    continue;
                };
                let s = Shading::new(scene, &rays[i], hit);
                if s.emitted != Vec3::ZERO {
                    let weight = match (depth, st.nee, s.light, prev_delta[i]) {
                        (0, ..) | (_, Nee::Off, ..) | (_, _, None, _) | (.., true) => 1.0,
                        (_, Nee::On, Some(_), _) => 0.0,
                        (_, Nee::Mis, Some(l), _) => {
                            let pl = scene.quads[l as usize].pdf(prev_p[i], rays[i].dir, hit.t);
                            power_heuristic(1.0, prev_pdf[i], n_light, pl)
                        }
                    };
                    radiance[i] += beta[i] * s.emitted * weight;
                }
                if s.bsdf.is_black() {
                    alive &= !(1 << i);
                    continue;
                }
                shading[i] = s;
                have |= 1 << i;
            }
            if depth == scene.path_bounces {
                break;
            }
            if st.nee != Nee::Off {
                let mis = (st.nee == Nee::Mis).then_some(st.importance);
                // No light sample can pass through a delta (glass) vertex.
                let mut lit = have;
                for (i, s) in shading.iter().enumerate() {
                    if s.bsdf.is_delta() {
                        lit &= !(1 << i);
                    }
                }
                let d = direct_light16(
                    scene,
                    &shading,
                    lit,
                    st.light_samples,
                    st.light_stratify,
                    mis,
                    samplers,
                    coherent,
                    c,
                );
                for i in 0..16 {
                    if lit >> i & 1 == 1 {
                        radiance[i] += beta[i] * d[i];
                    }
                }
            }
            // Each lane's numbers for its bounce, then the Phong lanes' bounces together.
            let (mut u_lobe, mut u) = ([0.0f32; 16], [[0.0f32; 2]; 16]);
            let mut go = 0u16;
            for i in 0..16 {
                if have >> i & 1 == 0 {
                    continue;
                }
                if depth + 1 == scene.path_bounces
                    && !last_bounce_counts
                    && !shading[i].bsdf.is_delta()
                {
                    alive &= !(1 << i);
                    continue;
                }
                u_lobe[i] = samplers[i].next_1d();
                u[i] = samplers[i].next_2d();
                go |= 1 << i;
            }
            let wide = super::wide::phong_bounces(scene, &shading, go, &u_lobe, &u, st.importance);
            for i in 0..16 {
                if go >> i & 1 == 0 {
                    continue;
                }
                let s = &shading[i];
                let bsdf = s.bsdf();
                let (wi, pdf) = if bsdf.is_phong() {
                    if wide.ok >> i & 1 == 0 {
                        alive &= !(1 << i);
                        continue;
                    }
                    beta[i] *= wide.weight[i];
                    (wide.wi[i], wide.pdf[i])
                } else if bsdf.is_delta() {
                    let (wi, weight) = bsdf.sample_delta(s.wo, s.outside, u_lobe[i]);
                    beta[i] *= weight;
                    (wi, f32::INFINITY)
                } else {
                    let Some((wi, pdf)) = bsdf.sample(s.wo, st.importance, u_lobe[i], u[i]) else {
                        alive &= !(1 << i);
                        continue;
                    };
                    beta[i] *= bsdf.eval(s.wo, wi) * (s.n.dot(wi) / pdf);
                    (wi, pdf)
                };
                prev_delta[i] = bsdf.is_delta();
                if beta[i] == Vec3::ZERO || !beta[i].is_finite() {
                    alive &= !(1 << i);
                    continue;
                }
                if st.russian_roulette {
                    let q = beta[i].max_element().min(1.0);
                    if samplers[i].next_1d() >= q {
                        alive &= !(1 << i);
                        continue;
                    }
                    beta[i] /= q;
                }
                prev_pdf[i] = pdf;
                prev_p[i] = s.p;
                rays[i] = Ray::new(s.p, wi);
            }
            range = Interval::new(RAY_EPSILON, f32::INFINITY);
        }
        radiance
    }
}

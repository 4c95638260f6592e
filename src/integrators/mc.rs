//! What the Monte Carlo integrators share: the shading point as they see it (normal turned to
//! the viewer: surfaces reflect on both sides), emitted radiance, and next-event estimation
//! (every light sampled from a point, with shadow rays).

use super::RayCounters;
use crate::lights::Light;
use crate::materials::{Bsdf, Material};
use crate::math::{Interval, Ray, Vec3, RAY_EPSILON};
use crate::sampling::{power_heuristic, Sampler};
use crate::scene::{Hit, Scene};
use crate::settings::Importance;

/// A hit as the Monte Carlo integrators shade it.
pub(super) struct Shading<'a> {
    /// The point.
    pub p: Vec3,
    /// The unit shading normal, on the side the ray came from.
    pub n: Vec3,
    /// Toward where the ray came from.
    pub wo: Vec3,
    /// The material.
    pub m: &'a Material,
}

impl<'a> Shading<'a> {
    pub fn new(scene: &'a Scene, ray: &Ray, hit: &Hit) -> Shading<'a> {
        let sp = scene.surface(ray, hit);
        let wo = -ray.dir;
        let n = if sp.n.dot(wo) < 0.0 { -sp.n } else { sp.n };
        Shading {
            p: sp.p,
            n,
            wo,
            m: &scene.materials[sp.material as usize],
        }
    }

    pub fn bsdf(&self) -> Bsdf<'a> {
        Bsdf::new(self.m, self.n)
    }

    /// Radiance emitted toward `wo`: a quad light's from its front side only, a surface's
    /// `emission` from both.
    pub fn emitted(&self, scene: &Scene) -> Vec3 {
        match self.m.light {
            Some(i) => {
                let q = &scene.quads[i as usize];
                if q.normal.dot(self.wo) > 0.0 {
                    q.radiance
                } else {
                    Vec3::ZERO
                }
            }
            None => self.m.emission,
        }
    }
}

/// Whether anything blocks the segment from `p` along `dir` before `distance`.
#[inline]
pub(super) fn blocked(
    scene: &Scene,
    p: Vec3,
    dir: Vec3,
    distance: f32,
    c: &mut RayCounters,
) -> bool {
    c.shadow += 1;
    // Stop short of the far end: a point sampled on a light lies on the light's own triangles.
    let t_max = distance * (1.0 - 1e-5) - RAY_EPSILON;
    scene.occluded(&Ray::new(p, dir), Interval::new(RAY_EPSILON, t_max))
}

/// Where on the unit square light sample `k` of `n` falls: stratified over an m x m grid
/// (m = ⌊√n⌋) for the first m² samples when `stratify`, uniform otherwise.
#[inline]
pub(super) fn light_point(k: u32, n: u32, stratify: bool, sampler: &mut Sampler) -> [f32; 2] {
    let u = sampler.next_2d();
    if !stratify {
        return u;
    }
    let m = (f64::from(n).sqrt().floor() as u32).max(1);
    if k >= m * m {
        return u;
    }
    let (cx, cy) = ((k % m) as f32, (k / m) as f32);
    [(cx + u[0]) / m as f32, (cy + u[1]) / m as f32]
}

/// Direct light at a shading point: every point and directional light (delta lights, sampled
/// by next-event estimation only), and `samples` points on each quad light. With `mis`, each
/// quad-light sample is weighted by the power heuristic against the BSDF strategy `mis`
/// (taken once), which the caller counts when its bounce ray hits the light.
pub(super) fn direct_light(
    scene: &Scene,
    s: &Shading,
    samples: u32,
    stratify: bool,
    mis: Option<Importance>,
    sampler: &mut Sampler,
    c: &mut RayCounters,
) -> Vec3 {
    let bsdf = s.bsdf();
    let mut sum = Vec3::ZERO;
    for light in &scene.lights {
        let ls = light.sample(s.p);
        let cos = s.n.dot(ls.dir);
        if cos <= 0.0 || ls.intensity == Vec3::ZERO {
            continue;
        }
        let f = bsdf.eval(s.wo, ls.dir);
        if f == Vec3::ZERO {
            continue;
        }
        let distance = match light {
            Light::Point { .. } => ls.distance,
            Light::Directional { .. } => f32::INFINITY,
        };
        if !blocked(scene, s.p, ls.dir, distance, c) {
            sum += f * ls.intensity * cos;
        }
    }
    for q in &scene.quads {
        let mut light = Vec3::ZERO;
        for k in 0..samples {
            let u = light_point(k, samples, stratify, sampler);
            let ls = q.sample(s.p, u);
            let cos = s.n.dot(ls.dir);
            if cos <= 0.0 || ls.radiance == Vec3::ZERO || !ls.pdf.is_finite() {
                continue;
            }
            let f = bsdf.eval(s.wo, ls.dir);
            if f == Vec3::ZERO {
                continue;
            }
            if blocked(scene, s.p, ls.dir, ls.distance, c) {
                continue;
            }
            let w = match mis {
                Some(mode) => {
                    power_heuristic(samples as f32, ls.pdf, 1.0, bsdf.pdf(s.wo, ls.dir, mode))
                }
                None => 1.0,
            };
            light += f * ls.radiance * (cos * w / ls.pdf);
        }
        sum += light / samples as f32;
    }
    sum
}

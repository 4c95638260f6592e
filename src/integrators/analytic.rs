//! `analyticdirect`: the diffuse light a quad light gives a point, by the closed form of
//! polygon irradiance (Arvo 1995): colour = k_d/π · L · (Φ · n), Φ the light's irradiance
//! vector. Nothing blocks the light (no shadows), and there is no ambient and no specular term;
//! a camera ray that meets a light sees its radiance.

use super::mc::Shading;
use super::{RayCounters, SampleIntegrator};
use crate::math::{Interval, Ray, Vec3};
use crate::sampling::Sampler;
use crate::scene::Scene;
use std::f32::consts::PI;

/// The analytic direct-lighting integrator.
#[derive(Clone, Copy, Debug, Default)]
pub struct AnalyticDirect;

impl SampleIntegrator for AnalyticDirect {
    fn sample(&self, scene: &Scene, ray: &Ray, _: &mut Sampler, c: &mut RayCounters) -> Vec3 {
        c.camera += 1;
        let Some(hit) = scene.closest_hit(ray, Interval::POSITIVE) else {
            return Vec3::ZERO;
        };
        let s = Shading::new(scene, ray, &hit);
        let mut color = s.emitted;
        if s.light.is_some() {
            return color;
        }
        for q in &scene.quads {
            let e = q.irradiance_vector(s.p).dot(s.n).max(0.0);
            color += s.bsdf.diffuse() / PI * q.radiance * e;
        }
        color
    }
}

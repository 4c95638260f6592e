//! Whitted-style ray tracing with the Blinn-Phong model of the course format:
//!
//! `colour = ambient + emission + Σ_lights visible · intensity · (Kd max(n·l, 0) + Ks max(n·h, 0)^s)
//!           + Ks · colour(mirror ray)`
//!
//! where the mirror recursion stops after `maxdepth` bounces. Normals are not flipped towards the
//! viewer: a surface is lit by the lights on its front side (counter-clockwise for triangles),
//! from whichever side it is seen.
//!
//! In its default, reference-compatible mode the colour returned by a mirror ray is taken in
//! 8-bit levels (clamped and truncated), and its product with `Ks` is truncated again, before it
//! is added: the course's reference images were made that way. Measured on scene7, this takes the
//! share of pixels that differ from the reference from 4.1% to 0.8% (see the README's table).
//! `Whitted { float_reflections: true }` keeps everything in floating point instead.

use super::{Integrator, RayCounters};
use crate::math::{reflect, Interval, Ray, Vec3, RAY_EPSILON};
use crate::scene::{Hit, Scene};

#[derive(Clone, Copy, Debug, Default)]
pub struct Whitted {
    /// Add mirror reflections in floating point rather than in 8-bit levels.
    pub float_reflections: bool,
}

/// Clamps to [0, 1] and truncates to a multiple of 1/255, as an 8-bit colour would hold it.
#[inline]
fn levels(c: Vec3) -> Vec3 {
    (c.clamp(Vec3::ZERO, Vec3::ONE) * 255.0).floor() / 255.0
}

impl Whitted {
    fn trace(
        &self,
        scene: &Scene,
        ray: &Ray,
        range: Interval,
        bounce: u32,
        counters: &mut RayCounters,
    ) -> Vec3 {
        self.shade(scene, ray, scene.closest_hit(ray, range), bounce, counters)
    }

    /// The colour of `ray`'s nearest hit `hit`, found by the caller.
    fn shade(
        &self,
        scene: &Scene,
        ray: &Ray,
        hit: Option<Hit>,
        bounce: u32,
        counters: &mut RayCounters,
    ) -> Vec3 {
        let Some(hit) = hit else {
            return Vec3::ZERO;
        };
        let sp = scene.surface(ray, &hit);
        let m = &scene.materials[sp.material as usize];
        let n = sp.n;
        let mut color = m.ambient + m.emission;
        let view = -ray.dir;
        let has_specular = m.specular != Vec3::ZERO;
        for light in &scene.lights {
            let s = light.sample(sp.p);
            let diffuse = n.dot(s.dir).max(0.0);
            let h = (s.dir + view).normalize_or_zero();
            let spec = if has_specular {
                n.dot(h).max(0.0).powf(m.shininess)
            } else {
                0.0
            };
            let term = m.diffuse * diffuse + m.specular * spec;
            if term == Vec3::ZERO || s.intensity == Vec3::ZERO {
                continue;
            }
            counters.shadow += 1;
            let shadow = Ray::new(sp.p, s.dir);
            if scene.occluded(&shadow, Interval::new(RAY_EPSILON, s.distance)) {
                continue;
            }
            color += s.intensity * term;
        }
        if has_specular && bounce < scene.max_bounces {
            counters.reflection += 1;
            let r = Ray::new(sp.p, reflect(ray.dir, n).normalize());
            let seen = self.trace(
                scene,
                &r,
                Interval::new(RAY_EPSILON, f32::INFINITY),
                bounce + 1,
                counters,
            );
            color += if self.float_reflections {
                m.specular * seen
            } else {
                levels(m.specular * levels(seen))
            };
        }
        color
    }
}

impl Integrator for Whitted {
    fn radiance_from(
        &self,
        scene: &Scene,
        ray: &Ray,
        hit: Option<Hit>,
        counters: &mut RayCounters,
    ) -> Vec3 {
        counters.camera += 1;
        self.shade(scene, ray, hit, 0, counters)
    }
}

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
use crate::lights::LightSample;
use crate::materials::Material;
use crate::math::{Interval, RAY_EPSILON, Ray, Vec3, reflect};
use crate::scene::{Hit, Scene, SurfacePoint};

/// The course's renderer: Blinn-Phong shading, hard shadows and recursive mirror reflection weighted by `specular`.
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
        let material = scene.material_at(&hit, &sp);
        let m = &material;
        let mut color = m.ambient + m.emission;
        for light in &scene.lights {
            let s = light.sample(sp.p);
            let Some(lit) = light_term(m, &sp, ray, &s) else {
                continue;
            };
            counters.shadow += 1;
            let shadow = Ray::new(sp.p, s.dir);
            if scene.occluded(&shadow, Interval::new(RAY_EPSILON, s.distance)) {
                continue;
            }
            color += lit;
        }
        if m.mirror_weight() != Vec3::ZERO && bounce < scene.max_bounces {
            counters.reflection += 1;
            let r = mirror_ray(&sp, ray);
            let seen = self.trace(
                scene,
                &r,
                Interval::new(RAY_EPSILON, f32::INFINITY),
                bounce + 1,
                counters,
            );
            color += self.reflected(m.mirror_weight(), seen);
        }
        if m.transparency != Vec3::ZERO && bounce < scene.max_bounces {
            color += self.transmitted(scene, m, &sp, ray, bounce, counters);
        }
        if m.absorption != Vec3::ZERO {
            // Met from within: all of it crossed the inside, which keeps exp(−σ d).
            color *= m.transmittance(sp.n.dot(ray.dir) > 0.0, hit.t, ray.dir);
        }
        color
    }

    /// What a transparent surface adds: `transparency` times the light through it, split by
    /// the exact Fresnel reflectance between the mirror ray and the refracted one (all of it
    /// mirrored under total internal reflection). Entering and leaving are told apart by the
    /// side of the surface the ray meets; the outside is air.
    fn transmitted(
        &self,
        scene: &Scene,
        m: &Material,
        sp: &SurfacePoint,
        ray: &Ray,
        bounce: u32,
        counters: &mut RayCounters,
    ) -> Vec3 {
        use crate::materials::optics::{fresnel, refract};
        let outside = sp.n.dot(ray.dir) < 0.0;
        let n = if outside { sp.n } else { -sp.n };
        let (eta_i, eta_t) = if outside { (1.0, m.ior) } else { (m.ior, 1.0) };
        let range = Interval::new(RAY_EPSILON, f32::INFINITY);
        let mirror = Ray::new(sp.p, reflect(ray.dir, n).normalize());
        match refract(ray.dir, n, eta_i / eta_t) {
            Some(t) => {
                let f = fresnel(-ray.dir.dot(n), eta_i, eta_t);
                counters.reflection += 2;
                let through = self.trace(scene, &Ray::new(sp.p, t), range, bounce + 1, counters);
                let back = self.trace(scene, &mirror, range, bounce + 1, counters);
                m.transparency * (through * (1.0 - f) + back * f)
            }
            None => {
                counters.reflection += 1;
                m.transparency * self.trace(scene, &mirror, range, bounce + 1, counters)
            }
        }
    }

    /// `shade` for the rays in `lanes` at once, with their hits: the shadow rays toward each
    /// light go as one packet, and so do the mirror rays, level by level. Per ray the same
    /// arithmetic as `shade`, so the same colours bit for bit.
    fn shade16(
        &self,
        scene: &Scene,
        rays: &[Ray; 16],
        hits: &[Option<Hit>; 16],
        lanes: u16,
        bounce: u32,
        counters: &mut RayCounters,
    ) -> [Vec3; 16] {
        let mut color = [Vec3::ZERO; 16];
        let mut points: [Option<SurfacePoint>; 16] = [None; 16];
        let mut live = 0u16;
        for i in 0..16 {
            if lanes >> i & 1 == 1 {
                if let Some(hit) = &hits[i] {
                    let sp = scene.surface(&rays[i], hit);
                    let m = &scene.materials[sp.material as usize];
                    color[i] = m.ambient + m.emission;
                    points[i] = Some(sp);
                    live |= 1 << i;
                }
            }
        }
        if live == 0 {
            return color;
        }
        let material = |i: usize| points[i].map(|sp| &scene.materials[sp.material as usize]);
        let mut shadow = [Ray::new(Vec3::ZERO, Vec3::Z); 16];
        let mut distance = [0.0f32; 16];
        let mut lit = [Vec3::ZERO; 16];
        for light in &scene.lights {
            let mut need = 0u16;
            for i in 0..16 {
                let (Some(sp), Some(m)) = (&points[i], material(i)) else {
                    continue;
                };
                let s = light.sample(sp.p);
                if let Some(l) = light_term(m, sp, &rays[i], &s) {
                    counters.shadow += 1;
                    shadow[i] = Ray::new(sp.p, s.dir);
                    distance[i] = s.distance;
                    lit[i] = l;
                    need |= 1 << i;
                }
            }
            if need == 0 {
                continue;
            }
            let blocked = scene.occluded16(&shadow, need, RAY_EPSILON, &distance);
            for (i, c) in color.iter_mut().enumerate() {
                if (need & !blocked) >> i & 1 == 1 {
                    *c += lit[i];
                }
            }
        }
        if bounce < scene.max_bounces {
            let mut mirror = [Ray::new(Vec3::ZERO, Vec3::Z); 16];
            let mut shiny = 0u16;
            for i in 0..16 {
                if let (Some(sp), Some(m)) = (&points[i], material(i)) {
                    if m.mirror_weight() != Vec3::ZERO {
                        counters.reflection += 1;
                        mirror[i] = mirror_ray(sp, &rays[i]);
                        shiny |= 1 << i;
                    }
                }
            }
            if shiny != 0 {
                let range = Interval::new(RAY_EPSILON, f32::INFINITY);
                let next = scene.closest_hits16(&mirror, shiny, range);
                let seen = self.shade16(scene, &mirror, &next, shiny, bounce + 1, counters);
                for i in 0..16 {
                    if let (true, Some(m)) = (shiny >> i & 1 == 1, material(i)) {
                        color[i] += self.reflected(m.mirror_weight(), seen[i]);
                    }
                }
            }
        }
        color
    }

    /// What a mirror adds, given the colour `seen` along its reflected ray.
    #[inline]
    fn reflected(&self, specular: Vec3, seen: Vec3) -> Vec3 {
        if self.float_reflections {
            specular * seen
        } else {
            levels(specular * levels(seen))
        }
    }
}

/// A light's contribution at a surface point seen along `ray`, if it is lit (before asking
/// whether the light is visible): `intensity · (Kd max(n·l, 0) + Ks max(n·h, 0)^s)`. `None`
/// when that is zero, so no shadow ray is needed.
#[inline]
fn light_term(m: &Material, sp: &SurfacePoint, ray: &Ray, s: &LightSample) -> Option<Vec3> {
    let n = sp.n;
    let view = -ray.dir;
    let diffuse = n.dot(s.dir).max(0.0);
    let h = (s.dir + view).normalize_or_zero();
    let spec = if m.specular != Vec3::ZERO {
        n.dot(h).max(0.0).powf(m.shininess)
    } else {
        0.0
    };
    let term = m.diffuse * diffuse + m.specular * spec;
    if term == Vec3::ZERO || s.intensity == Vec3::ZERO {
        return None;
    }
    Some(s.intensity * term)
}

/// The mirror ray leaving a surface point hit by `ray`.
#[inline]
fn mirror_ray(sp: &SurfacePoint, ray: &Ray) -> Ray {
    Ray::new(sp.p, reflect(ray.dir, sp.n).normalize())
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

    fn radiance_from16(
        &self,
        scene: &Scene,
        rays: &[Ray; 16],
        hits: &[Option<Hit>; 16],
        counters: &mut RayCounters,
    ) -> [Vec3; 16] {
        // Textured and transparent surfaces are shaded one ray at a time.
        if scene.has_textures_or_glass() {
            return std::array::from_fn(|i| self.radiance_from(scene, &rays[i], hits[i], counters));
        }
        counters.camera += 16;
        self.shade16(scene, rays, hits, 0xFFFF, 0, counters)
    }
}

//! The BRDFs of the Monte Carlo integrators, each three functions that agree: `eval` (the BRDF
//! value), `sample` (a direction and its density) and `pdf` (the density of any direction).
//! Directions point away from the surface; `n` is the unit shading normal on the side `wo` is
//! on, and both are zero below that horizon.
//!
//! - Phong: f = k_d/π + k_s (s+2)/2π · max(0, r·ω_i)^s, r the mirror of ω_o about n.
//! - GGX: f = k_d/π + F G D / (4 (n·ω_i)(n·ω_o)), D the GGX distribution for α = `roughness`,
//!   Smith's G = G1(ω_i) G1(ω_o) with G1 = 2 / (1 + √(1 + α² tan²θ)), Schlick's
//!   F = k_s + (1 − k_s)(1 − ω_i·h)⁵.
//!
//! Sampling by `importancesampling`: uniform over the hemisphere, cosine-weighted, or by the
//! BRDF: the specular lobe with probability t (avg k_s over avg k_s + avg k_d; for GGX at least
//! 1/4), else the cosine lobe, the density always the mixture of both.

use super::{BrdfKind, Material};
use crate::math::fast::pow;
use crate::math::{reflect, Vec3};
use crate::sampling::warp;
use crate::settings::Importance;
use std::f32::consts::PI;

/// GGX roughness below this is taken as this: the distribution of a perfectly smooth surface
/// is a delta, which these densities cannot represent.
const MIN_ALPHA: f32 = 1e-3;

/// A material's BRDF at a shading point: the few parameters it reads, copied out of the
/// material (so that a shading point is small to keep and pass around), and the normal.
#[derive(Clone, Copy, Debug)]
pub struct Bsdf {
    diffuse: Vec3,
    specular: Vec3,
    shininess: f32,
    roughness: f32,
    ior: f32,
    brdf: BrdfKind,
    light: bool,
    n: Vec3,
}

fn avg(v: Vec3) -> f32 {
    (v.x + v.y + v.z) / 3.0
}

impl Bsdf {
    /// Reflects nothing (a placeholder).
    pub const BLACK: Bsdf = Bsdf {
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        shininess: 0.0,
        roughness: 0.0,
        ior: 1.0,
        brdf: BrdfKind::Phong,
        light: false,
        n: Vec3::Z,
    };

    /// The Lambertian colour k_d.
    #[inline]
    pub fn diffuse(&self) -> Vec3 {
        self.diffuse
    }

    /// The specular colour k_s.
    #[inline]
    pub fn specular(&self) -> Vec3 {
        self.specular
    }

    /// The Phong exponent s.
    #[inline]
    pub fn shininess(&self) -> f32 {
        self.shininess
    }

    /// The BRDF of `m` around unit normal `n`.
    #[inline]
    pub fn new(m: &Material, n: Vec3) -> Self {
        Bsdf {
            diffuse: m.diffuse,
            specular: m.specular,
            shininess: m.shininess,
            roughness: m.roughness,
            ior: m.ior,
            brdf: m.brdf,
            light: m.light.is_some(),
            n,
        }
    }

    /// The unit normal it is around.
    #[inline]
    pub fn normal(&self) -> Vec3 {
        self.n
    }

    /// The GGX α it uses (the roughness, at least `MIN_ALPHA`).
    #[inline]
    pub fn alpha(&self) -> f32 {
        self.roughness.max(MIN_ALPHA)
    }

    /// The probability of sampling the specular lobe under `Importance::Brdf`.
    #[inline(always)]
    pub fn specular_share(&self) -> f32 {
        let (s, d) = (avg(self.specular), avg(self.diffuse));
        let t = if s + d > 0.0 { s / (s + d) } else { 0.0 };
        match self.brdf {
            BrdfKind::Phong | BrdfKind::Dielectric => t,
            BrdfKind::Ggx => t.max(0.25),
        }
    }

    /// Whether the BRDF is zero everywhere (a light's surface, or a black material).
    pub fn is_black(&self) -> bool {
        self.light
            || (self.brdf != BrdfKind::Dielectric
                && self.diffuse == Vec3::ZERO
                && self.specular == Vec3::ZERO)
    }

    /// Whether the BSDF is a delta distribution (a smooth dielectric): it scatters into single
    /// directions that only `sample_delta` gives, and is zero for every other direction.
    pub fn is_delta(&self) -> bool {
        self.brdf == BrdfKind::Dielectric
    }

    /// A smooth dielectric's scattering of light arriving toward `wo`: the mirror direction
    /// with probability F (Fresnel), else the refracted one, and the path's weight for it (1
    /// for the mirror; (η_o/η_i)² for the refraction, radiance being compressed into the denser
    /// medium). `outside`: `wo` is on the surface's outward side.
    pub fn sample_delta(&self, wo: Vec3, outside: bool, u: f32) -> (Vec3, Vec3) {
        let n = self.n;
        let (eta_o, eta_i) = if outside {
            (1.0, self.ior)
        } else {
            (self.ior, 1.0)
        };
        let cos = n.dot(wo);
        let f = super::optics::fresnel(cos, eta_o, eta_i);
        if u < f {
            return (reflect(-wo, n), Vec3::ONE);
        }
        match super::optics::refract(-wo, n, eta_o / eta_i) {
            Some(t) => (t, Vec3::splat((eta_o / eta_i) * (eta_o / eta_i))),
            None => (reflect(-wo, n), Vec3::ONE),
        }
    }

    /// The BRDF value for light arriving from `wi` and leaving toward `wo`.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let n = self.n;
        let (co, ci) = (n.dot(wo), n.dot(wi));
        if co <= 0.0 || ci <= 0.0 || self.light || self.is_delta() {
            return Vec3::ZERO;
        }
        let diffuse = self.diffuse / PI;
        if self.specular == Vec3::ZERO {
            return diffuse;
        }
        match self.brdf {
            BrdfKind::Phong | BrdfKind::Dielectric => {
                let s = self.shininess;
                let r = reflect(-wo, n);
                let lobe = pow(r.dot(wi).max(0.0), s);
                diffuse + self.specular * ((s + 2.0) / (2.0 * PI) * lobe)
            }
            BrdfKind::Ggx => {
                let alpha = self.alpha();
                let h = (wi + wo).normalize_or_zero();
                let d = warp::ggx_d(n.dot(h), alpha);
                let g = smith_g1(ci, alpha) * smith_g1(co, alpha);
                let f = self.specular
                    + (Vec3::ONE - self.specular) * (1.0 - wi.dot(h).max(0.0)).powi(5);
                diffuse + f * (g * d / (4.0 * ci * co))
            }
        }
    }

    /// Whether this is the Phong BRDF.
    #[inline(always)]
    pub fn is_phong(&self) -> bool {
        self.brdf == BrdfKind::Phong && !self.light
    }

    /// Whether this is the GGX BRDF.
    #[inline(always)]
    pub fn is_ggx(&self) -> bool {
        self.brdf == BrdfKind::Ggx && !self.light
    }

    /// A direction `wi` for light arriving at the point seen from `wo`, and its density;
    /// `u_lobe` picks the lobe, `u` places the direction in it. `None` below the horizon.
    pub fn sample(
        &self,
        wo: Vec3,
        mode: Importance,
        u_lobe: f32,
        u: [f32; 2],
    ) -> Option<(Vec3, f32)> {
        let n = self.n;
        let wi = match mode {
            Importance::Hemisphere => warp::uniform_hemisphere(n, u),
            Importance::Cosine => warp::cosine_hemisphere(n, u),
            Importance::Brdf => {
                if u_lobe < self.specular_share() {
                    match self.brdf {
                        BrdfKind::Phong | BrdfKind::Dielectric => {
                            warp::phong_lobe(reflect(-wo, n), self.shininess, u)
                        }
                        BrdfKind::Ggx => {
                            let h = warp::ggx_half_vector(n, self.alpha(), u);
                            reflect(-wo, h)
                        }
                    }
                } else {
                    warp::cosine_hemisphere(n, u)
                }
            }
        };
        let pdf = self.pdf(wo, wi, mode);
        (n.dot(wi) > 0.0 && pdf > 0.0).then_some((wi, pdf))
    }

    /// The density (per unit solid angle) with which `sample` gives `wi`.
    pub fn pdf(&self, wo: Vec3, wi: Vec3, mode: Importance) -> f32 {
        let n = self.n;
        let ci = n.dot(wi);
        if ci <= 0.0 {
            return 0.0;
        }
        match mode {
            Importance::Hemisphere => warp::uniform_hemisphere_pdf(ci),
            Importance::Cosine => warp::cosine_hemisphere_pdf(ci),
            Importance::Brdf => {
                let t = self.specular_share();
                let spec = match self.brdf {
                    BrdfKind::Phong | BrdfKind::Dielectric => {
                        warp::phong_lobe_pdf(reflect(-wo, n).dot(wi), self.shininess)
                    }
                    BrdfKind::Ggx => {
                        let h = (wi + wo).normalize_or_zero();
                        let oh = wo.dot(h).abs();
                        if oh > 0.0 {
                            warp::ggx_d(n.dot(h), self.alpha()) * n.dot(h).max(0.0) / (4.0 * oh)
                        } else {
                            0.0
                        }
                    }
                };
                (1.0 - t) * warp::cosine_hemisphere_pdf(ci) + t * spec
            }
        }
    }
}

/// Smith's masking term for one direction at cos θ = `cos` from the normal.
fn smith_g1(cos: f32, alpha: f32) -> f32 {
    if cos <= 0.0 {
        return 0.0;
    }
    let tan2 = (1.0 - cos * cos).max(0.0) / (cos * cos);
    2.0 / (1.0 + (1.0 + alpha * alpha * tan2).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    fn materials() -> Vec<(&'static str, Material)> {
        let base = Material::default();
        vec![
            (
                "lambert",
                Material {
                    diffuse: Vec3::new(0.8, 0.5, 0.2),
                    ..base
                },
            ),
            (
                "phong 30",
                Material {
                    diffuse: Vec3::splat(0.3),
                    specular: Vec3::splat(0.5),
                    shininess: 30.0,
                    ..base
                },
            ),
            (
                "phong 1000",
                Material {
                    diffuse: Vec3::splat(0.2),
                    specular: Vec3::splat(0.8),
                    shininess: 1000.0,
                    ..base
                },
            ),
            (
                "ggx 0.5",
                Material {
                    diffuse: Vec3::splat(0.2),
                    specular: Vec3::splat(0.5),
                    roughness: 0.5,
                    brdf: BrdfKind::Ggx,
                    ..base
                },
            ),
            (
                "ggx 0.1",
                Material {
                    diffuse: Vec3::ZERO,
                    specular: Vec3::new(0.9, 0.2, 0.07),
                    roughness: 0.1,
                    brdf: BrdfKind::Ggx,
                    ..base
                },
            ),
        ]
    }

    /// ∫ g dω over the upper hemisphere around +z by a fine (θ, φ) midpoint rule, θ spaced by
    /// cos so that sharp lobes near the normal get resolved.
    fn quadrature(g: impl Fn(Vec3) -> f64) -> f64 {
        let (nc, np) = (2000, 600);
        let mut sum = 0.0;
        for i in 0..nc {
            let c = (i as f64 + 0.5) / nc as f64;
            let s = (1.0 - c * c).sqrt();
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * 2.0 * std::f64::consts::PI;
                sum += g(Vec3::new(
                    (s * phi.cos()) as f32,
                    (s * phi.sin()) as f32,
                    c as f32,
                ));
            }
        }
        sum * (1.0 / nc as f64) * (2.0 * std::f64::consts::PI / np as f64)
    }

    /// The density integrates to the probability that `sample` gives a direction at all: one,
    /// or less where a lobe sends some samples below the horizon (rough GGX). That probability
    /// is measured by sampling; the tolerance is five standard errors plus the quadrature's.
    #[test]
    fn every_pdf_integrates_to_the_sampling_probability() {
        let wo = Vec3::new(0.4, 0.1, 0.9).normalize();
        let mut g = Rng::new(4);
        for (name, m) in materials() {
            let b = Bsdf::new(&m, Vec3::Z);
            for mode in [Importance::Hemisphere, Importance::Cosine, Importance::Brdf] {
                let i = quadrature(|wi| f64::from(b.pdf(wo, wi, mode)));
                let k = 100_000;
                let hits = (0..k)
                    .filter(|_| {
                        b.sample(wo, mode, g.uniform(), [g.uniform(), g.uniform()])
                            .is_some()
                    })
                    .count();
                let p = hits as f64 / k as f64;
                let se = (p * (1.0 - p) / k as f64).sqrt();
                assert!(
                    (i - p).abs() < 5.0 * se + 3e-3,
                    "{name} {mode:?}: ∫pdf = {i:.4}, P(sample) = {p:.4}"
                );
                if mode != Importance::Brdf || m.brdf == BrdfKind::Phong && m.shininess < 100.0 {
                    assert!((i - 1.0).abs() < 3e-3, "{name} {mode:?}: ∫pdf = {i}");
                }
            }
        }
    }

    /// The estimator's mean reflectance ∫ f cos dω, from samples of each strategy, against the
    /// quadrature of the same integral; the tolerance is five standard errors of the mean.
    #[test]
    fn sampled_reflectance_matches_quadrature() {
        let wo = Vec3::new(0.4, 0.1, 0.9).normalize();
        let mut g = Rng::new(9);
        for (name, m) in materials() {
            let b = Bsdf::new(&m, Vec3::Z);
            let exact = quadrature(|wi| f64::from(b.eval(wo, wi).x * wi.z));
            for mode in [Importance::Hemisphere, Importance::Cosine, Importance::Brdf] {
                let k = 200_000;
                let v: Vec<f64> = (0..k)
                    .map(
                        |_| match b.sample(wo, mode, g.uniform(), [g.uniform(), g.uniform()]) {
                            Some((wi, pdf)) => f64::from(b.eval(wo, wi).x * wi.z / pdf),
                            None => 0.0,
                        },
                    )
                    .collect();
                let mean = v.iter().sum::<f64>() / k as f64;
                let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / k as f64).sqrt();
                let se = sd / (k as f64).sqrt();
                assert!(
                    (mean - exact).abs() < 5.0 * se + 2e-3 * exact,
                    "{name} {mode:?}: sampled {mean:.5} ± {se:.5}, quadrature {exact:.5}"
                );
            }
        }
    }

    #[test]
    fn lambertian_reflectance_is_the_albedo() {
        let m = Material {
            diffuse: Vec3::splat(0.6),
            ..Material::default()
        };
        let b = Bsdf::new(&m, Vec3::Z);
        let r = quadrature(|wi| f64::from(b.eval(Vec3::Z, wi).x * wi.z));
        assert!((r - 0.6).abs() < 1e-3, "{r}");
    }
}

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
//! - Rough dielectric (`brdf dielectric` with `roughness` α > 0): GGX microfacets between the
//!   indices η_o (the side of ω_o) and η_i (the other side), after Walter et al. 2007. It
//!   reflects f_r = F D G / (4 |n·ω_i| |n·ω_o|) around h = normalize(ω_o + ω_i) and transmits
//!   f_t = (1 − F) D G |ω_i·h| |ω_o·h| η_o² / (|n·ω_i| |n·ω_o| (η_o ω_o·h + η_i ω_i·h)²) around
//!   h ∝ η_o ω_o + η_i ω_i (radiance is compressed by (η_o/η_i)² into a denser medium, as the
//!   smooth dielectric's refraction is), F the exact Fresnel term at ω_o·h. A facet scatters
//!   only light that meets its front, toward the side of it `ω_i` is on.
//!
//! Sampling by `importancesampling`: uniform over the hemisphere, cosine-weighted, or by the
//! BRDF: the specular lobe with probability t (avg k_s over avg k_s + avg k_d; for GGX at least
//! 1/4), else the cosine lobe, the density always the mixture of both. A rough dielectric
//! always samples its own lobes (no other strategy reaches the far side): a facet normal h
//! among those ω_o sees (Heitz 2018), then reflection with probability F(ω_o·h), else
//! refraction.

use super::{BrdfKind, Material};
use crate::math::fast::pow;
use crate::math::{Vec3, reflect};
use crate::sampling::warp;
use crate::settings::Importance;
use std::f32::consts::PI;

/// GGX roughness below this is taken as this: the distribution of a perfectly smooth surface
/// is a delta, which these densities cannot represent.
const MIN_ALPHA: f32 = 1e-3;

/// GGX roughness above this is taken as this (beyond it every view sees the same: facets at
/// all angles), so that α² and its products stay finite.
const MAX_ALPHA: f32 = 1e4;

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
    /// Whether the side of `n` is the surface's outward side (air, index 1).
    outside: bool,
}

/// What a rough dielectric's value and density read of the facet between `wo` and `wi`:
/// cosines with the normal (`co`, |`ci`|, `nh`) and with the facet (`oh`, `ih`), the indices
/// on `wo`'s side and the other, and the Fresnel reflectance at `oh`.
struct RoughFacet {
    reflection: bool,
    co: f32,
    ci: f32,
    nh: f32,
    oh: f32,
    ih: f32,
    eta_o: f32,
    eta_i: f32,
    f: f32,
}

fn avg(v: Vec3) -> f32 {
    (v.x + v.y + v.z) / 3.0
}

/// A material's BRDF as the path tracer's SIMD lanes read it, made once per scene
/// (`Scene::lane_materials`): the values `Bsdf` gives for it, and whether the lanes shade its
/// hits whole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneMaterial {
    /// `Bsdf::diffuse`.
    pub diffuse: Vec3,
    /// `Bsdf::specular`.
    pub specular: Vec3,
    /// `Bsdf::shininess`.
    pub shininess: f32,
    /// `Bsdf::alpha`.
    pub alpha: f32,
    /// `Bsdf::specular_share`.
    pub share: f32,
    /// `Bsdf::is_ggx`.
    pub ggx: bool,
    /// A plain Phong or GGX surface: not black, no texture, no emission, not a light, no
    /// absorption.
    pub plain: bool,
}

impl LaneMaterial {
    /// `m` as the lanes read it.
    pub fn of(m: &Material) -> LaneMaterial {
        // The normal is not read: every field here is the material's alone.
        let b = Bsdf::new(m, Vec3::Z, true);
        LaneMaterial {
            diffuse: b.diffuse(),
            specular: b.specular(),
            shininess: b.shininess(),
            alpha: b.alpha(),
            share: b.specular_share(),
            ggx: b.is_ggx(),
            plain: matches!(m.brdf, BrdfKind::Phong | BrdfKind::Ggx)
                && m.texture.is_none()
                && m.light.is_none()
                && m.emission == Vec3::ZERO
                && m.absorption == Vec3::ZERO
                && !b.is_black(),
        }
    }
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
        outside: true,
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

    /// The BSDF of `m` around unit normal `n`; `outside`: `n` is on the surface's outward side
    /// (which only a dielectric reads, for its indices).
    #[inline]
    pub fn new(m: &Material, n: Vec3, outside: bool) -> Self {
        Bsdf {
            diffuse: m.diffuse,
            specular: m.specular,
            shininess: m.shininess,
            roughness: m.roughness,
            ior: m.ior,
            brdf: m.brdf,
            light: m.light.is_some(),
            n,
            outside,
        }
    }

    /// The unit normal it is around.
    #[inline]
    pub fn normal(&self) -> Vec3 {
        self.n
    }

    /// The GGX α it uses (the roughness, at least `MIN_ALPHA`, at most `MAX_ALPHA`).
    #[inline]
    pub fn alpha(&self) -> f32 {
        self.roughness.clamp(MIN_ALPHA, MAX_ALPHA)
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
        self.brdf == BrdfKind::Dielectric && self.roughness <= 0.0
    }

    /// Whether this is a rough dielectric, which scatters to both sides of the surface.
    #[inline]
    pub fn is_rough_dielectric(&self) -> bool {
        self.brdf == BrdfKind::Dielectric && self.roughness > 0.0 && !self.light
    }

    /// The indices of refraction on the side of `n` (where `wo` is) and on the other side.
    #[inline]
    fn etas(&self) -> (f32, f32) {
        if self.outside {
            (1.0, self.ior)
        } else {
            (self.ior, 1.0)
        }
    }

    /// The facet (normal on the side of `n`) that scatters light from `wi` toward `wo`, with
    /// the terms the value and the density both read; `None` where no facet does.
    fn facet(&self, wo: Vec3, wi: Vec3) -> Option<RoughFacet> {
        let n = self.n;
        let (co, ci) = (n.dot(wo), n.dot(wi));
        if co <= 0.0 || ci == 0.0 || !ci.is_finite() {
            return None;
        }
        let reflection = ci > 0.0;
        let (eta_o, eta_i) = self.etas();
        let h = if reflection {
            wo + wi
        } else {
            wo * eta_o + wi * eta_i
        }
        .normalize_or_zero();
        let h = if h.dot(n) < 0.0 { -h } else { h };
        let (oh, ih) = (wo.dot(h), wi.dot(h));
        if h == Vec3::ZERO || oh <= 0.0 || ih * ci <= 0.0 {
            return None;
        }
        Some(RoughFacet {
            reflection,
            co,
            ci: ci.abs(),
            nh: n.dot(h),
            oh,
            ih,
            eta_o,
            eta_i,
            f: super::optics::fresnel(oh, eta_o, eta_i),
        })
    }

    /// A rough dielectric's value (module docs).
    fn rough_eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        let Some(t) = self.facet(wo, wi) else {
            return Vec3::ZERO;
        };
        let alpha = self.alpha();
        let dg = warp::ggx_d(t.nh, alpha) * smith_g1(t.co, alpha) * smith_g1(t.ci, alpha);
        Vec3::splat(if t.reflection {
            t.f * dg / (4.0 * t.co * t.ci)
        } else {
            // (η_o / denom)² rather than η_o² / denom²: no overflow for any index.
            let r = t.eta_o / (t.eta_o * t.oh + t.eta_i * t.ih);
            (1.0 - t.f) * dg * t.oh * t.ih.abs() * (r * r) / (t.co * t.ci)
        })
    }

    /// The density with which `rough_sample` gives `wi`.
    fn rough_pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let Some(t) = self.facet(wo, wi) else {
            return 0.0;
        };
        let alpha = self.alpha();
        // The visible facets' density (`warp::ggx_visible_normal`).
        let facet = smith_g1(t.co, alpha) * t.oh * warp::ggx_d(t.nh, alpha) / t.co;
        if t.reflection {
            facet * t.f / (4.0 * t.oh)
        } else {
            let r = t.eta_i / (t.eta_o * t.oh + t.eta_i * t.ih);
            facet * (1.0 - t.f) * t.ih.abs() * (r * r)
        }
    }

    /// A rough dielectric's sample: a facet normal among those `wo` sees, then the mirror
    /// direction about it with probability F, else the refracted one.
    fn rough_sample(&self, wo: Vec3, u_lobe: f32, u: [f32; 2]) -> Option<(Vec3, f32)> {
        if self.n.dot(wo) <= 0.0 {
            return None;
        }
        let h = warp::ggx_visible_normal(self.n, wo, self.alpha(), u);
        let oh = wo.dot(h);
        if oh <= 0.0 {
            return None;
        }
        let (eta_o, eta_i) = self.etas();
        let reflection = u_lobe < super::optics::fresnel(oh, eta_o, eta_i);
        let wi = if reflection {
            reflect(-wo, h)
        } else {
            super::optics::refract(-wo, h, eta_o / eta_i)?
        };
        // A facet can send light to the wrong side of the surface (a reflection below it, a
        // refraction above): no sample then, as the density of such a direction counts only
        // the facet that sends it there properly.
        if (self.n.dot(wi) > 0.0) != reflection {
            return None;
        }
        let pdf = self.rough_pdf(wo, wi);
        (pdf > 0.0 && pdf.is_finite()).then_some((wi, pdf))
    }

    /// A smooth dielectric's scattering of light arriving toward `wo`: the mirror direction
    /// with probability F (Fresnel), else the refracted one, and the path's weight for it (1
    /// for the mirror; (η_o/η_i)² for the refraction, radiance being compressed into the denser
    /// medium).
    pub fn sample_delta(&self, wo: Vec3, u: f32) -> (Vec3, Vec3) {
        let n = self.n;
        let (eta_o, eta_i) = self.etas();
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
        if self.is_rough_dielectric() {
            return self.rough_eval(wo, wi);
        }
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
        if self.is_rough_dielectric() {
            return self.rough_sample(wo, u_lobe, u);
        }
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
        if self.is_rough_dielectric() {
            return self.rough_pdf(wo, wi);
        }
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

    /// ∫ g dω over the directions around +z with cos θ from `lo` to 1, by a midpoint rule in
    /// (cos θ, φ) with `nc` x `np` cells: θ spaced by cos, so that sharp lobes near the normal
    /// get resolved.
    fn quadrature_from(lo: f64, (nc, np): (usize, usize), g: impl Fn(Vec3) -> f64) -> f64 {
        let mut sum = 0.0;
        for i in 0..nc {
            let c = lo + (1.0 - lo) * (i as f64 + 0.5) / nc as f64;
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
        sum * ((1.0 - lo) / nc as f64) * (2.0 * std::f64::consts::PI / np as f64)
    }

    /// ∫ g dω over the upper hemisphere.
    fn quadrature(g: impl Fn(Vec3) -> f64) -> f64 {
        quadrature_from(0.0, (2000, 600), g)
    }

    /// The share of 100,000 tries of `mode` that give a sample, and its standard error.
    fn sampling_probability(b: &Bsdf, wo: Vec3, mode: Importance, g: &mut Rng) -> (f64, f64) {
        let k = 100_000;
        let hits = (0..k)
            .filter(|_| {
                b.sample(wo, mode, g.uniform(), [g.uniform(), g.uniform()])
                    .is_some()
            })
            .count();
        let p = hits as f64 / k as f64;
        (p, (p * (1.0 - p) / k as f64).sqrt())
    }

    /// The estimator's mean of f |cos| / pdf over 200,000 samples of `mode` (no sample counts
    /// as zero), and its standard error.
    fn sampled_value(b: &Bsdf, wo: Vec3, mode: Importance, g: &mut Rng) -> (f64, f64) {
        let k = 200_000;
        let v: Vec<f64> = (0..k)
            .map(
                |_| match b.sample(wo, mode, g.uniform(), [g.uniform(), g.uniform()]) {
                    Some((wi, pdf)) => f64::from(b.eval(wo, wi).x * wi.z.abs() / pdf),
                    None => 0.0,
                },
            )
            .collect();
        let mean = v.iter().sum::<f64>() / k as f64;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / k as f64).sqrt();
        (mean, sd / (k as f64).sqrt())
    }

    /// The density integrates to the probability that `sample` gives a direction at all: one,
    /// or less where a lobe sends some samples below the horizon (rough GGX). That probability
    /// is measured by sampling; the tolerance is five standard errors plus the quadrature's.
    #[test]
    fn every_pdf_integrates_to_the_sampling_probability() {
        let wo = Vec3::new(0.4, 0.1, 0.9).normalize();
        let mut g = Rng::new(4);
        for (name, m) in materials() {
            let b = Bsdf::new(&m, Vec3::Z, true);
            for mode in [Importance::Hemisphere, Importance::Cosine, Importance::Brdf] {
                let i = quadrature(|wi| f64::from(b.pdf(wo, wi, mode)));
                let (p, se) = sampling_probability(&b, wo, mode, &mut g);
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
            let b = Bsdf::new(&m, Vec3::Z, true);
            let exact = quadrature(|wi| f64::from(b.eval(wo, wi).x * wi.z));
            for mode in [Importance::Hemisphere, Importance::Cosine, Importance::Brdf] {
                let (mean, se) = sampled_value(&b, wo, mode, &mut g);
                assert!(
                    (mean - exact).abs() < 5.0 * se + 2e-3 * exact,
                    "{name} {mode:?}: sampled {mean:.5} ± {se:.5}, quadrature {exact:.5}"
                );
            }
        }
    }

    fn rough_glass(alpha: f32) -> Material {
        Material {
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            brdf: BrdfKind::Dielectric,
            roughness: alpha,
            ior: 1.5,
            ..Material::default()
        }
    }

    /// ∫ g dω over the whole sphere.
    fn sphere_quadrature(g: impl Fn(Vec3) -> f64) -> f64 {
        quadrature_from(-1.0, (4000, 720), g)
    }

    /// The rough dielectrics the tests take: (name, BSDF, view), from outside and from inside
    /// the glass (where total internal reflection sets in beyond 41.8°).
    fn rough_cases() -> Vec<(String, Bsdf, Vec3)> {
        let mut out = Vec::new();
        for alpha in [0.2, 0.5] {
            for outside in [true, false] {
                for wo in [Vec3::new(0.4, 0.1, 0.9), Vec3::new(0.8, 0.0, 0.35)] {
                    let b = Bsdf::new(&rough_glass(alpha), Vec3::Z, outside);
                    let name = format!("α {alpha}, outside {outside}, wo {wo}");
                    out.push((name, b, wo.normalize()));
                }
            }
        }
        out
    }

    /// The rough dielectric's density over the whole sphere integrates to the probability that
    /// `sample` gives a direction (facets facing away from `wo` give none); that probability
    /// is measured by sampling, the tolerance five standard errors plus the quadrature's.
    #[test]
    fn rough_dielectric_pdf_integrates_to_its_sampling_probability() {
        let mut g = Rng::new(21);
        for (name, b, wo) in rough_cases() {
            let i = sphere_quadrature(|wi| f64::from(b.pdf(wo, wi, Importance::Brdf)));
            let (p, se) = sampling_probability(&b, wo, Importance::Hemisphere, &mut g);
            assert!(
                (i - p).abs() < 5.0 * se + 3e-3,
                "{name}: ∫pdf = {i:.4}, P(sample) = {p:.4}"
            );
            // Only reflections that would go below the surface (or refractions above it) give
            // no sample: the light that would scatter again between facets, a few percent
            // from outside, up to a fifth from inside at α 0.5.
            assert!(p > 0.75, "{name}: {p}");
        }
    }

    /// The estimator's mean of f |cos| / pdf from the rough dielectric's own samples against
    /// the quadrature of ∫ f |cos| dω over the whole sphere; five standard errors.
    #[test]
    fn rough_dielectric_sampled_value_matches_quadrature() {
        let mut g = Rng::new(22);
        for (name, b, wo) in rough_cases() {
            let exact = sphere_quadrature(|wi| f64::from(b.eval(wo, wi).x * wi.z.abs()));
            let (mean, se) = sampled_value(&b, wo, Importance::Cosine, &mut g);
            assert!(
                (mean - exact).abs() < 5.0 * se + 2e-3 * exact,
                "{name}: sampled {mean:.5} ± {se:.5}, quadrature {exact:.5}"
            );
        }
    }

    /// Energy: the light reflected plus the light transmitted (its radiance taken back out of
    /// the (η_o/η_i)² compression) is never more than what arrives. A single-scattering
    /// microfacet model loses the light that would scatter between facets, a loss that
    /// vanishes as α → 0 (at most 2% at α = 0.05) and grows with α and grazing views (inside
    /// the glass, beyond the critical angle, it is largest). Either lobe lost, or the
    /// transmission off by the factor η², fails one of the bounds.
    #[test]
    fn rough_dielectric_keeps_energy() {
        for alpha in [0.05, 0.2, 0.5] {
            for outside in [true, false] {
                for wo in [Vec3::new(0.4, 0.1, 0.9), Vec3::new(0.8, 0.0, 0.35)] {
                    let (b, wo) = (
                        Bsdf::new(&rough_glass(alpha), Vec3::Z, outside),
                        wo.normalize(),
                    );
                    let (eta_o, eta_i) = b.etas();
                    let squeeze = f64::from(eta_i / eta_o).powi(2);
                    let e = sphere_quadrature(|wi| {
                        let v = f64::from(b.eval(wo, wi).x * wi.z.abs());
                        if wi.z > 0.0 { v } else { v * squeeze }
                    });
                    let floor = if alpha < 0.1 { 0.98 } else { 0.5 };
                    assert!(
                        e < 1.003 && e > floor,
                        "α {alpha}, outside {outside}, wo {wo}: {e:.4}"
                    );
                }
            }
        }
    }

    /// Toward the smooth limit (α = 0.001) the samples go to the mirror direction with the
    /// Fresnel probability and to the refracted direction otherwise, with the smooth
    /// dielectric's weights (1 and (η_o/η_i)²).
    #[test]
    fn rough_dielectric_tends_to_the_smooth_one() {
        let mut g = Rng::new(23);
        for outside in [true, false] {
            let b = Bsdf::new(&rough_glass(0.001), Vec3::Z, outside);
            let (eta_o, eta_i) = b.etas();
            let wo = Vec3::new(0.3, 0.0, 0.95).normalize();
            let f = super::super::optics::fresnel(wo.z, eta_o, eta_i);
            let mirror = reflect(-wo, Vec3::Z);
            let refracted = super::super::optics::refract(-wo, Vec3::Z, eta_o / eta_i).unwrap();
            let k = 20_000;
            let (mut reflected, mut astray) = (0, 0);
            for _ in 0..k {
                let u = [g.uniform(), g.uniform()];
                let Some((wi, pdf)) = b.sample(wo, Importance::Brdf, g.uniform(), u) else {
                    astray += 1;
                    continue;
                };
                let w = b.eval(wo, wi).x * wi.z.abs() / pdf;
                let (want, weight) = if wi.z > 0.0 {
                    reflected += 1;
                    (mirror, 1.0)
                } else {
                    (refracted, (eta_o / eta_i).powi(2))
                };
                if (wi - want).length() > 0.02 || (w / weight - 1.0).abs() > 0.02 {
                    astray += 1;
                }
            }
            // GGX has a long tail: a facet tilted by more than t comes with probability
            // α² / (α² + t²), 1% for the 0.01 that turns a mirror direction by 0.02; the
            // refraction turns by less than the tilt. So at most 2% go astray.
            assert!(astray < k / 50, "outside {outside}: {astray} of {k} astray");
            // The mirror's share: binomial, five standard errors.
            let p = f64::from(reflected) / f64::from(k);
            let se = (f64::from(f) * (1.0 - f64::from(f)) / f64::from(k)).sqrt();
            assert!(
                (p - f64::from(f)).abs() < 5.0 * se,
                "outside {outside}: {p} vs {f}"
            );
        }
    }

    /// Reciprocity with refraction (Veach): f(ω_o → ω_i) / η_o² = f(ω_i → ω_o) / η_i², the
    /// reversed BSDF seen from `wi`'s side; for reflection plain symmetry.
    #[test]
    fn rough_dielectric_is_reciprocal() {
        let mut g = Rng::new(24);
        let mut checked = 0;
        for _ in 0..4000 {
            let outside = g.uniform() < 0.5;
            let b = Bsdf::new(&rough_glass(0.3), Vec3::Z, outside);
            let wo = warp::uniform_hemisphere(Vec3::Z, [g.uniform(), g.uniform()]);
            let wi = warp::uniform_hemisphere(Vec3::Z, [g.uniform(), g.uniform()]);
            let wi = if g.uniform() < 0.5 { -wi } else { wi };
            let there = b.eval(wo, wi).x;
            let (back, scale) = if wi.z > 0.0 {
                (b, 1.0)
            } else {
                let (eta_o, eta_i) = b.etas();
                (
                    Bsdf::new(&rough_glass(0.3), -Vec3::Z, !outside),
                    (eta_i / eta_o).powi(2),
                )
            };
            let back = back.eval(wi, wo).x;
            if there > 1e-3 {
                checked += 1;
                assert!(
                    (back / (there * scale) - 1.0).abs() < 1e-3,
                    "{wo} -> {wi}, outside {outside}: {there} · {scale} vs {back}"
                );
            } else {
                assert!(back < 1e-3 * scale.max(1.0) + 1e-6, "{back} vs {there}");
            }
        }
        assert!(checked > 1000, "{checked}");
    }

    /// Any index the reader lets through (any positive one) and any roughness give finite,
    /// non-negative values and densities, and samples that are either finite or none, for
    /// rough glass and for the GGX BRDF.
    #[test]
    fn rough_dielectric_is_finite_for_any_index_and_roughness() {
        let mut g = Rng::new(25);
        for (ior, brdf) in [1e-30, 0.5, 1.0, 1.0001, 1.5, 1e30]
            .into_iter()
            .map(|i| (i, BrdfKind::Dielectric))
            .chain([(1.5, BrdfKind::Ggx)])
        {
            for alpha in [1e-30, 1e-3, 1.0, 100.0, 1e30, f32::INFINITY] {
                for outside in [true, false] {
                    let m = Material {
                        ior,
                        brdf,
                        diffuse: Vec3::splat(0.3),
                        specular: Vec3::splat(0.5),
                        ..rough_glass(alpha)
                    };
                    let b = Bsdf::new(&m, Vec3::Z, outside);
                    for _ in 0..200 {
                        let wo = warp::uniform_hemisphere(Vec3::Z, [g.uniform(), g.uniform()]);
                        let wi = warp::uniform_hemisphere(Vec3::Z, [g.uniform(), g.uniform()]);
                        let wi = if g.uniform() < 0.5 { -wi } else { wi };
                        let (f, pdf) = (b.eval(wo, wi), b.pdf(wo, wi, Importance::Brdf));
                        let at = format!("ior {ior}, α {alpha}, outside {outside}, {wo} -> {wi}");
                        assert!(f.is_finite() && f.min_element() >= 0.0, "{at}: f {f}");
                        assert!(pdf.is_finite() && pdf >= 0.0, "{at}: pdf {pdf}");
                        let u = [g.uniform(), g.uniform()];
                        if let Some((wi, pdf)) = b.sample(wo, Importance::Brdf, g.uniform(), u) {
                            assert!(wi.is_finite() && pdf.is_finite() && pdf > 0.0, "{at}");
                            assert!(b.eval(wo, wi).is_finite(), "{at}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn lambertian_reflectance_is_the_albedo() {
        let m = Material {
            diffuse: Vec3::splat(0.6),
            ..Material::default()
        };
        let b = Bsdf::new(&m, Vec3::Z, true);
        let r = quadrature(|wi| f64::from(b.eval(Vec3::Z, wi).x * wi.z));
        assert!((r - 0.6).abs() < 1e-3, "{r}");
    }
}

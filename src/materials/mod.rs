//! The material each object captures from the material state when it is created: the
//! Blinn-Phong terms of the Whitted renderer, and for the Monte Carlo integrators the BRDF they
//! define (`bsdf.rs`: normalised Phong or GGX, each with `eval`, `sample` and `pdf`).

mod bsdf;
pub mod optics;

pub use bsdf::{Bsdf, LaneMaterial};

use crate::math::Vec3;

/// Which BRDF the Monte Carlo integrators use for a material (`brdf`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BrdfKind {
    /// The energy-normalised ("modified") Phong BRDF.
    #[default]
    Phong,
    /// A GGX microfacet specular lobe over a Lambertian base.
    Ggx,
    /// A smooth dielectric (glass, water): delta reflection and transmission by Fresnel, with
    /// index `ior`.
    Dielectric,
}

/// The material state of the format, captured by each primitive when it is created.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Per-object ambient term (the format treats `ambient` as material state).
    pub ambient: Vec3,
    /// The Lambertian colour.
    pub diffuse: Vec3,
    /// Weights both the highlight and the mirror reflection.
    pub specular: Vec3,
    /// Light the surface gives off by itself.
    pub emission: Vec3,
    /// The Blinn-Phong exponent (and the normalised Phong lobe's).
    pub shininess: f32,
    /// The BRDF of the Monte Carlo integrators.
    pub brdf: BrdfKind,
    /// GGX roughness α.
    pub roughness: f32,
    /// Index of refraction (the outside is taken as air, 1).
    pub ior: f32,
    /// Weight of the refracted ray under the ray tracer (as `specular` weighs the mirror).
    pub transparency: Vec3,
    /// Absorption coefficient σ inside the object, per unit distance: a ray that crosses the
    /// inside for a distance d (from entering to meeting the surface again from within)
    /// keeps exp(−σ d) of what it carries (Beer–Lambert).
    pub absorption: Vec3,
    /// The ray tracer's mirror weight when given apart from `specular` (`reflection`).
    pub reflection: Option<Vec3>,
    /// The texture that multiplies `diffuse` (an index into `Scene::textures`).
    pub texture: Option<u32>,
    /// Set on the surfaces of quad light `i`: they emit its radiance from their front side
    /// only, and reflect nothing.
    pub light: Option<u32>,
}

impl Material {
    /// What weighs the ray tracer's mirror ray: `reflection` if given, else `specular`.
    pub fn mirror_weight(&self) -> Vec3 {
        self.reflection.unwrap_or(self.specular)
    }

    /// What a ray along `dir` keeps of its light after crossing the inside to this surface at
    /// parameter `t`, when it meets the surface from within (`inside`): exp(−σ d) per channel,
    /// d = t |dir|; exactly 1 otherwise (and then without computing d).
    #[inline]
    pub fn transmittance(&self, inside: bool, t: f32, dir: Vec3) -> Vec3 {
        if inside && self.absorption != Vec3::ZERO {
            let a = self.absorption * -(t * dir.length());
            Vec3::new(a.x.exp(), a.y.exp(), a.z.exp())
        } else {
            Vec3::ONE
        }
    }
}

impl Default for Material {
    /// The format's defaults: ambient 0.2, everything else black, shininess 0.
    fn default() -> Self {
        Material {
            ambient: Vec3::splat(0.2),
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            emission: Vec3::ZERO,
            shininess: 0.0,
            brdf: BrdfKind::Phong,
            roughness: 0.0,
            ior: 1.5,
            transparency: Vec3::ZERO,
            absorption: Vec3::ZERO,
            texture: None,
            reflection: None,
            light: None,
        }
    }
}

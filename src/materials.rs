//! The Blinn-Phong material each object captures from the material state when it is created.

use crate::math::Vec3;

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
    /// The Blinn-Phong exponent.
    pub shininess: f32,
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
        }
    }
}

//! Lights. The delta lights of the course format (`Light`: point lights falling off with
//! OpenGL's constant/linear/quadratic attenuation, directional lights that do not), which every
//! integrator uses, and the area lights of the CSE 168 extension (`QuadLight`, `quad.rs`), which
//! the Monte Carlo integrators sample.

mod quad;

pub use quad::{QuadLight, QuadSample};

use crate::math::Vec3;

/// A light of the Whitted model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A point light, dimmed by its attenuation.
    Point {
        /// Where, in world space.
        position: Vec3,
        /// Its colour.
        color: Vec3,
        /// Constant, linear and quadratic coefficients, as given by `attenuation`.
        attenuation: Vec3,
    },
    /// A light from a direction, at infinity.
    Directional {
        /// Unit vector pointing towards the light.
        direction: Vec3,
        /// Its colour.
        color: Vec3,
    },
}

/// What a shading point sees of one light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit vector from the point towards the light.
    pub dir: Vec3,
    /// Distance to the light along `dir`; infinite for directional lights.
    pub distance: f32,
    /// Incoming intensity after attenuation.
    pub intensity: Vec3,
}

impl Light {
    /// The light as seen from `p`: direction toward it, distance and incoming colour.
    #[inline]
    pub fn sample(&self, p: Vec3) -> LightSample {
        match *self {
            Light::Point {
                position,
                color,
                attenuation,
            } => {
                let to = position - p;
                let d = to.length();
                let falloff = attenuation.x + attenuation.y * d + attenuation.z * d * d;
                LightSample {
                    dir: to / d,
                    distance: d,
                    intensity: color / falloff,
                }
            }
            Light::Directional { direction, color } => LightSample {
                dir: direction,
                distance: f32::INFINITY,
                intensity: color,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_light_attenuates_with_distance() {
        let l = Light::Point {
            position: Vec3::new(0.0, 0.0, 2.0),
            color: Vec3::splat(1.0),
            attenuation: Vec3::new(1.0, 0.1, 0.05),
        };
        let s = l.sample(Vec3::ZERO);
        assert_eq!(s.dir, Vec3::Z);
        assert_eq!(s.distance, 2.0);
        assert!((s.intensity.x - 1.0 / (1.0 + 0.2 + 0.2)).abs() < 1e-6);
    }

    #[test]
    fn directional_light_is_constant() {
        let l = Light::Directional {
            direction: Vec3::Y,
            color: Vec3::new(0.5, 0.25, 1.0),
        };
        let s = l.sample(Vec3::new(100.0, -3.0, 7.0));
        assert_eq!(s.intensity, Vec3::new(0.5, 0.25, 1.0));
        assert!(s.distance.is_infinite());
    }
}

//! Textures: what modulates a material's diffuse colour across a surface. A solid checkerboard
//! (in the object space the primitive was created in, so it works on spheres and triangles
//! alike) and image textures (PNG or JPEG, bilinear, repeating), looked up by texture
//! coordinates: per vertex for triangles (`tritex`, OBJ `vt`), a spherical mapping for spheres.

use crate::math::Vec3;

/// A texture: its value at a surface point multiplies the material's `diffuse`.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    /// Cubes of side `scale` in object space, alternately `a` and `b`.
    Checker {
        /// The cubes' side.
        scale: f32,
        /// The colour of the cube at the origin's corner (even cells).
        a: Vec3,
        /// The other colour (odd cells).
        b: Vec3,
    },
    /// An image, `v` = 0 at its bottom row (as OBJ files count), repeating beyond [0, 1).
    Image {
        /// Texels across.
        width: u32,
        /// Texels down.
        height: u32,
        /// Colours in [0, 1], row-major from the top.
        texels: Vec<Vec3>,
    },
}

impl Texture {
    /// The value at a point: `object` its position in object space, `uv` its texture
    /// coordinates.
    pub fn value(&self, object: Vec3, uv: [f32; 2]) -> Vec3 {
        match self {
            Texture::Checker { scale, a, b } => {
                let c = (object / *scale).floor();
                let parity = (c.x as i64 + c.y as i64 + c.z as i64).rem_euclid(2);
                if parity == 0 { *a } else { *b }
            }
            Texture::Image {
                width,
                height,
                texels,
            } => {
                let (w, h) = (*width as i64, *height as i64);
                // Texel centres at half-integers; bilinear between the four around the point.
                let x = uv[0].rem_euclid(1.0) * *width as f32 - 0.5;
                let y = (1.0 - uv[1].rem_euclid(1.0)) * *height as f32 - 0.5;
                let (x0, y0) = (x.floor(), y.floor());
                let (fx, fy) = (x - x0, y - y0);
                let at = |i: i64, j: i64| texels[(j.rem_euclid(h) * w + i.rem_euclid(w)) as usize];
                let (i, j) = (x0 as i64, y0 as i64);
                let top = at(i, j) * (1.0 - fx) + at(i + 1, j) * fx;
                let bottom = at(i, j + 1) * (1.0 - fx) + at(i + 1, j + 1) * fx;
                top * (1.0 - fy) + bottom * fy
            }
        }
    }
}

/// The spherical mapping of a direction from a sphere's centre (unit, object space): u around
/// the y axis from −z, v from the south pole (0) to the north (1).
pub fn spherical_uv(d: Vec3) -> [f32; 2] {
    let u = 0.5 + d.x.atan2(-d.z) / (2.0 * std::f32::consts::PI);
    let v = 0.5 + d.y.clamp(-1.0, 1.0).asin() / std::f32::consts::PI;
    [u, v]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checker_colours_at_known_points() {
        let t = Texture::Checker {
            scale: 0.5,
            a: Vec3::X,
            b: Vec3::Y,
        };
        assert_eq!(t.value(Vec3::new(0.1, 0.1, 0.1), [0.0; 2]), Vec3::X);
        assert_eq!(t.value(Vec3::new(0.6, 0.1, 0.1), [0.0; 2]), Vec3::Y);
        assert_eq!(t.value(Vec3::new(0.6, 0.6, 0.1), [0.0; 2]), Vec3::X);
        assert_eq!(
            t.value(Vec3::new(-0.1, 0.1, 0.1), [0.0; 2]),
            Vec3::Y,
            "across zero too"
        );
        assert_eq!(t.value(Vec3::new(-0.6, -0.1, 0.1), [0.0; 2]), Vec3::Y);
    }

    #[test]
    fn image_lookups_are_bilinear_and_hit_texel_centres_exactly() {
        let t = Texture::Image {
            width: 2,
            height: 2,
            texels: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
        };
        // Texel (0, 0) is the top-left: u = 0.25, v = 0.75.
        assert_eq!(t.value(Vec3::ZERO, [0.25, 0.75]), Vec3::ZERO);
        assert_eq!(t.value(Vec3::ZERO, [0.75, 0.75]), Vec3::X);
        assert_eq!(t.value(Vec3::ZERO, [0.25, 0.25]), Vec3::Y);
        // Halfway between the top two.
        assert_eq!(t.value(Vec3::ZERO, [0.5, 0.75]), Vec3::X * 0.5);
    }

    #[test]
    fn spherical_mapping_covers_the_square() {
        assert_eq!(spherical_uv(Vec3::Y)[1], 1.0);
        assert_eq!(spherical_uv(-Vec3::Y)[1], 0.0);
        let [u, v] = spherical_uv(-Vec3::Z);
        assert!((u - 0.5).abs() < 1e-6 && (v - 0.5).abs() < 1e-6);
    }
}

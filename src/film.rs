//! The film: linear floating-point pixels, and their conversion to 8-bit colour.

use crate::math::Vec3;

/// The image as it renders: one linear RGB colour a pixel, row by row from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Row-major from the top-left corner, linear.
    pub pixels: Vec<Vec3>,
    /// The 8-bit image takes each channel to the power 1/gamma before clamping (1: as is).
    pub gamma: f32,
}

impl Film {
    /// A black film.
    pub fn new(width: u32, height: u32) -> Self {
        Film {
            width,
            height,
            pixels: vec![Vec3::ZERO; width as usize * height as usize],
            gamma: 1.0,
        }
    }

    /// Pixel `(x, y)`, `(0, 0)` at the top left.
    pub fn get(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// A black film, or `None` when the memory for it cannot be had (instead of aborting).
    pub fn try_new(width: u32, height: u32) -> Option<Self> {
        let n = width as usize * height as usize;
        let mut pixels = Vec::new();
        pixels.try_reserve_exact(n).ok()?;
        pixels.resize(n, Vec3::ZERO);
        Some(Film {
            width,
            height,
            pixels,
            gamma: 1.0,
        })
    }

    /// 8-bit RGB, row-major from the top-left.
    pub fn to_rgb8(&self) -> Vec<u8> {
        self.try_to_rgb8()
            .expect("memory for the 8-bit copy of the image")
    }

    /// `to_rgb8`, or `None` when the memory for it cannot be had.
    pub fn try_to_rgb8(&self) -> Option<Vec<u8>> {
        use rayon::prelude::*;
        let mut out = Vec::new();
        out.try_reserve_exact(self.pixels.len() * 3).ok()?;
        out.resize(self.pixels.len() * 3, 0u8);
        out.par_chunks_mut(3 * 4096)
            .zip(self.pixels.par_chunks(4096))
            .for_each(|(o, px)| {
                for (o, p) in o.chunks_exact_mut(3).zip(px) {
                    let p = if self.gamma == 1.0 {
                        *p
                    } else {
                        p.max(Vec3::ZERO).powf(1.0 / self.gamma)
                    };
                    o.copy_from_slice(&to_bytes(p));
                }
            });
        Some(out)
    }
}

/// Clamps to [0, 1] and scales to 0..=255, truncating. Truncation, not rounding, is what the
/// course's reference images use: with rounding, half of the pixels of a flat-shaded reference
/// come out one level brighter.
#[inline]
pub fn quantize(c: f32) -> u8 {
    // NaN fails the first test and becomes 0.
    let c = if c >= 0.0 { c.min(1.0) } else { 0.0 };
    // SAFETY: `c` is in [0, 1] (or -0), so `c * 255` is in [0, 255]: a u8, which is what the
    // unchecked conversion needs. Unlike a saturating `as`, it vectorises.
    unsafe { (c * 255.0).to_int_unchecked::<u8>() }
}

/// A colour in 8-bit levels, as the course's reference renderer quantizes: clamped to [0, 1], scaled by 255 and truncated.
#[inline]
pub fn to_bytes(c: Vec3) -> [u8; 3] {
    [quantize(c.x), quantize(c.y), quantize(c.z)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantize_is_the_clamped_truncation_for_every_kind_of_float() {
        let reference = |c: f32| {
            let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
            (c * 255.0) as u8
        };
        let special = [
            f32::INFINITY,
            f32::NEG_INFINITY,
            -0.0,
            0.0,
            f32::MIN_POSITIVE,
            1.0,
        ];
        for c in special {
            assert_eq!(quantize(c), reference(c), "{c}");
        }
        // Every 4099th bit pattern: all signs, exponents, NaNs and denormals.
        for bits in (0..=u32::MAX).step_by(4099) {
            let c = f32::from_bits(bits);
            assert_eq!(quantize(c), reference(c), "{c} ({bits:#x})");
        }
    }

    #[test]
    fn quantize_clamps_and_rounds() {
        assert_eq!(quantize(-1.0), 0);
        assert_eq!(quantize(0.0), 0);
        assert_eq!(quantize(1.0), 255);
        assert_eq!(quantize(7.0), 255);
        assert_eq!(quantize(f32::NAN), 0);
        assert_eq!(quantize(0.5), 127);
        assert_eq!(quantize(0.1), 25);
        assert_eq!(quantize(0.999), 254);
    }
}

//! The film: linear floating-point pixels, and their conversion to 8-bit colour.

use crate::math::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    /// Row-major from the top-left corner.
    pub pixels: Vec<Vec3>,
}

impl Film {
    pub fn new(width: u32, height: u32) -> Self {
        Film {
            width,
            height,
            pixels: vec![Vec3::ZERO; width as usize * height as usize],
        }
    }

    pub fn get(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// 8-bit RGB, row-major from the top-left.
    pub fn to_rgb8(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.pixels.len() * 3);
        for p in &self.pixels {
            out.extend_from_slice(&to_bytes(*p));
        }
        out
    }
}

/// Clamps to [0, 1] and scales to 0..=255, truncating. Truncation, not rounding, is what the
/// course's reference images use: with rounding, half of the pixels of a flat-shaded reference
/// come out one level brighter.
#[inline]
pub fn quantize(c: f32) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    (c * 255.0) as u8
}

#[inline]
pub fn to_bytes(c: Vec3) -> [u8; 3] {
    [quantize(c.x), quantize(c.y), quantize(c.z)]
}

#[cfg(test)]
mod tests {
    use super::*;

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

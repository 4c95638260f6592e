//! Image comparison as the course grader does it: for each pixel, the largest difference over
//! the three channels, in 8-bit levels; then the share of pixels above a threshold.

use image::RgbImage;

/// The per-pixel differences of two images of the same size, as a histogram.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Width of both images.
    pub width: u32,
    /// Height of both images.
    pub height: u32,
    /// `histogram[d]`: how many pixels have a largest channel difference of exactly `d`.
    pub histogram: [u64; 256],
}

impl Comparison {
    /// Pixels compared.
    pub fn pixels(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height)
    }

    /// How many pixels differ by more than `level`.
    pub fn count_over(&self, level: u8) -> u64 {
        self.histogram[level as usize + 1..].iter().sum()
    }

    /// The share of pixels, in percent, that differ by more than `level`.
    pub fn percent_over(&self, level: u8) -> f64 {
        100.0 * self.count_over(level) as f64 / self.pixels().max(1) as f64
    }

    /// The largest per-pixel difference, in levels.
    pub fn max_difference(&self) -> u8 {
        self.histogram.iter().rposition(|&c| c > 0).unwrap_or(0) as u8
    }
}

/// Compares two images of the same size.
pub fn compare(a: &RgbImage, b: &RgbImage) -> Result<Comparison, String> {
    if a.dimensions() != b.dimensions() {
        return Err(format!(
            "sizes differ: {}x{} against {}x{}",
            a.width(),
            a.height(),
            b.width(),
            b.height()
        ));
    }
    let mut histogram = [0u64; 256];
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
        histogram[d as usize] += 1;
    }
    Ok(Comparison {
        width: a.width(),
        height: a.height(),
        histogram,
    })
}

/// A picture of where two images differ: black where equal, grey for a difference up to
/// `tolerance` levels, and red (brighter for larger differences) beyond it.
pub fn difference_image(a: &RgbImage, b: &RgbImage, tolerance: u8) -> RgbImage {
    RgbImage::from_fn(a.width(), a.height(), |x, y| {
        let (p, q) = (a.get_pixel(x, y), b.get_pixel(x, y));
        let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
        if d == 0 {
            image::Rgb([0, 0, 0])
        } else if d <= tolerance {
            image::Rgb([60, 60, 60])
        } else {
            image::Rgb([128u8.saturating_add(d / 2).max(128), 0, 0])
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_takes_largest_channel_difference() {
        let a = RgbImage::from_raw(2, 1, vec![10, 10, 10, 0, 0, 0]).unwrap();
        let b = RgbImage::from_raw(2, 1, vec![12, 5, 10, 0, 0, 9]).unwrap();
        let c = compare(&a, &b).unwrap();
        assert_eq!(c.histogram[5], 1);
        assert_eq!(c.histogram[9], 1);
        assert_eq!(c.count_over(4), 2);
        assert_eq!(c.count_over(5), 1);
        assert_eq!(c.percent_over(8), 50.0);
        assert_eq!(c.max_difference(), 9);
    }

    #[test]
    fn size_mismatch_is_an_error() {
        let a = RgbImage::new(2, 2);
        let b = RgbImage::new(2, 3);
        assert!(compare(&a, &b).is_err());
    }
}

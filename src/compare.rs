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

/// A heat map of where two images differ, per pixel by the largest channel difference (see
/// `heat`), with a legend strip of `LEGEND_HEIGHT` rows under it.
pub fn difference_image(a: &RgbImage, b: &RgbImage, tolerance: u8) -> RgbImage {
    let (w, h) = (a.width(), a.height());
    let mut out = RgbImage::new(w, h + LEGEND_HEIGHT);
    for y in 0..h {
        for x in 0..w {
            let (p, q) = (a.get_pixel(x, y), b.get_pixel(x, y));
            let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
            out.put_pixel(x, y, heat(d, tolerance, q));
        }
    }
    draw_legend(&mut out, h, tolerance);
    out
}

/// Height of the legend strip under a heat map.
pub const LEGEND_HEIGHT: u32 = 14;

/// The heat-map colour of a pixel `d` levels off: the reference dimmed where they agree (so the
/// picture stays recognisable), blue for one or two levels, yellow up to `tolerance`, red
/// beyond it, brighter the further off.
pub fn heat(d: u8, tolerance: u8, reference: &image::Rgb<u8>) -> image::Rgb<u8> {
    match d {
        0 => {
            let l =
                (u16::from(reference[0]) + u16::from(reference[1]) + u16::from(reference[2])) / 12;
            image::Rgb([l as u8; 3])
        }
        1..=2 => image::Rgb([40, 90, 230]),
        _ if d <= tolerance => image::Rgb([235, 200, 40]),
        _ => image::Rgb([200u8.saturating_add(d / 5), 20, 20]),
    }
}

/// Four swatches with their labels ("0", "1-2", "3-8", ">8" for tolerance 8) along the bottom.
fn draw_legend(img: &mut RgbImage, top: u32, tolerance: u8) {
    let labels = [
        ("0".to_string(), 0u8),
        ("1-2".to_string(), 1),
        (format!("3-{tolerance}"), 3),
        (format!(">{tolerance}"), tolerance.saturating_add(1)),
    ];
    let grey = image::Rgb([128, 128, 128]);
    let mut x = 2u32;
    for (label, d) in labels {
        let c = heat(d, tolerance, &grey);
        for yy in top + 3..top + 11 {
            for xx in x..x + 8 {
                if xx < img.width() && yy < img.height() {
                    img.put_pixel(xx, yy, c);
                }
            }
        }
        x += 10;
        for ch in label.chars() {
            draw_glyph(img, x, top + 4, ch);
            x += 4;
        }
        x += 6;
    }
}

/// A 3x5 glyph of the legend's characters, white.
fn draw_glyph(img: &mut RgbImage, x: u32, y: u32, ch: char) {
    const GLYPHS: [(char, [u8; 5]); 13] = [
        ('0', [7, 5, 5, 5, 7]),
        ('1', [2, 6, 2, 2, 7]),
        ('2', [7, 1, 7, 4, 7]),
        ('3', [7, 1, 7, 1, 7]),
        ('4', [5, 5, 7, 1, 1]),
        ('5', [7, 4, 7, 1, 7]),
        ('6', [7, 4, 7, 5, 7]),
        ('7', [7, 1, 1, 1, 1]),
        ('8', [7, 5, 7, 5, 7]),
        ('9', [7, 5, 7, 1, 7]),
        ('-', [0, 0, 7, 0, 0]),
        ('>', [4, 2, 1, 2, 4]),
        (' ', [0, 0, 0, 0, 0]),
    ];
    let Some((_, rows)) = GLYPHS.iter().find(|(c, _)| *c == ch) else {
        return;
    };
    for (r, bits) in rows.iter().enumerate() {
        for col in 0..3 {
            if bits >> (2 - col) & 1 == 1 {
                let (px, py) = (x + col, y + r as u32);
                if px < img.width() && py < img.height() {
                    img.put_pixel(px, py, image::Rgb([255, 255, 255]));
                }
            }
        }
    }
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

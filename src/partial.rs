//! Partial renders: a rectangle of the image and a range of sample indices, rendered on their
//! own (in another process, on another machine) and written with their exact fixed-point sums,
//! so that `merge` can put any set of them together into exactly the image one process would
//! have made. Because every random number is keyed by (seed, pixel, sample index), the parts
//! need nothing from each other.
//!
//! The file (`.gpart`): the line `GLINT-PARTIAL 1`, a line `width height x0 y0 x1 y1 first end
//! seed gamma`, then for each pixel of the rectangle, row by row, three little-endian `i128`
//! channel sums (units of 2^-40) and a little-endian `u32` sample count.

use crate::film::Film;
use crate::render::Accumulator;
use std::path::Path;

/// What a partial render covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartInfo {
    /// The whole image's width.
    pub width: u32,
    /// The whole image's height.
    pub height: u32,
    /// The rectangle `x0, y0, x1, y1`.
    pub rect: [u32; 4],
    /// Sample indices `first..end`.
    pub samples: [u32; 2],
    /// The seed.
    pub seed: u64,
    /// The scene's gamma, for the 8-bit image of the merge.
    pub gamma: f32,
}

const MAGIC: &str = "GLINT-PARTIAL 1\n";
const RECORD: usize = 3 * 16 + 4;

/// The bytes of a partial file.
pub fn encode(info: &PartInfo, accum: &Accumulator) -> Vec<u8> {
    let [x0, y0, x1, y1] = info.rect;
    let mut b = format!(
        "{MAGIC}{} {} {x0} {y0} {x1} {y1} {} {} {} {}\n",
        info.width, info.height, info.samples[0], info.samples[1], info.seed, info.gamma
    )
    .into_bytes();
    b.reserve(accum.sums.len() * RECORD);
    for (s, &n) in accum.sums.iter().zip(&accum.counts) {
        for c in s {
            b.extend_from_slice(&c.to_le_bytes());
        }
        b.extend_from_slice(&n.to_le_bytes());
    }
    b
}

/// Reads a partial file: what it covers and its sums.
pub fn decode(bytes: &[u8]) -> Result<(PartInfo, Accumulator), String> {
    let rest = bytes
        .strip_prefix(MAGIC.as_bytes())
        .ok_or("not a Glint partial render (the first line is not 'GLINT-PARTIAL 1')")?;
    let nl = rest
        .iter()
        .position(|&b| b == b'\n')
        .ok_or("the header line is missing")?;
    let header = std::str::from_utf8(&rest[..nl]).map_err(|_| "the header is not text")?;
    let f: Vec<&str> = header.split_whitespace().collect();
    if f.len() != 10 {
        return Err(format!("the header has {} fields, expected 10", f.len()));
    }
    let num = |i: usize| -> Result<u64, String> {
        f[i].parse::<u64>()
            .map_err(|_| format!("header field {} is not a number: '{}'", i + 1, f[i]))
    };
    let u = |i: usize| -> Result<u32, String> {
        u32::try_from(num(i)?).map_err(|_| format!("header field {} is too large", i + 1))
    };
    let info = PartInfo {
        width: u(0)?,
        height: u(1)?,
        rect: [u(2)?, u(3)?, u(4)?, u(5)?],
        samples: [u(6)?, u(7)?],
        seed: num(8)?,
        gamma: f[9]
            .parse()
            .map_err(|_| format!("the gamma is not a number: '{}'", f[9]))?,
    };
    let [x0, y0, x1, y1] = info.rect;
    if x0 > x1 || y0 > y1 || x1 > info.width || y1 > info.height {
        return Err(format!(
            "the rectangle {x0},{y0},{x1},{y1} is not inside the {}x{} image",
            info.width, info.height
        ));
    }
    let (w, h) = (x1 - x0, y1 - y0);
    let data = &rest[nl + 1..];
    let n = w as usize * h as usize;
    if data.len() != n * RECORD {
        return Err(format!(
            "the file holds {} bytes of pixels, expected {} for a {w}x{h} rectangle (truncated?)",
            data.len(),
            n * RECORD
        ));
    }
    let mut accum = Accumulator::try_new(w, h).ok_or("not enough memory for the partial")?;
    for (k, r) in data.chunks_exact(RECORD).enumerate() {
        for c in 0..3 {
            let mut b = [0u8; 16];
            b.copy_from_slice(&r[16 * c..16 * c + 16]);
            accum.sums[k][c] = i128::from_le_bytes(b);
        }
        accum.counts[k] = u32::from_le_bytes([r[48], r[49], r[50], r[51]]);
    }
    Ok((info, accum))
}

/// The image a set of partial renders make together, with how many of its pixels no part
/// covers. They must be parts of one render (same size, seed and gamma), and no two may cover
/// the same samples of the same pixels.
pub fn merge(parts: &[(String, PartInfo, Accumulator)]) -> Result<(Film, usize), String> {
    let Some((_, first, _)) = parts.first() else {
        return Err("no partial renders to merge".into());
    };
    for (name, p, _) in parts {
        if (p.width, p.height, p.seed) != (first.width, first.height, first.seed)
            || p.gamma != first.gamma
        {
            return Err(format!(
                "{name} is part of another render ({}x{}, seed {}, gamma {}; the first part is {}x{}, seed {}, gamma {})",
                p.width,
                p.height,
                p.seed,
                p.gamma,
                first.width,
                first.height,
                first.seed,
                first.gamma
            ));
        }
    }
    for (i, (a, pa, _)) in parts.iter().enumerate() {
        for (b, pb, _) in &parts[i + 1..] {
            let overlap = |a: [u32; 2], b: [u32; 2]| a[0] < b[1] && b[0] < a[1];
            let (ra, rb) = (pa.rect, pb.rect);
            if overlap([ra[0], ra[2]], [rb[0], rb[2]])
                && overlap([ra[1], ra[3]], [rb[1], rb[3]])
                && overlap(pa.samples, pb.samples)
            {
                return Err(format!(
                    "{a} and {b} both hold samples {}..{} of some pixels: merging would count them twice",
                    pa.samples[0].max(pb.samples[0]),
                    pa.samples[1].min(pb.samples[1])
                ));
            }
        }
    }
    let (w, h) = (first.width, first.height);
    let mut whole = Accumulator::try_new(w, h).ok_or("not enough memory for the merged image")?;
    for (_, p, a) in parts {
        whole.add(a, p.rect[0], p.rect[1]);
    }
    let film = whole
        .to_film(first.gamma)
        .ok_or("not enough memory for the merged image")?;
    let uncovered = whole.counts.iter().filter(|&&n| n == 0).count();
    Ok((film, uncovered))
}

/// Writes a partial render to `path` atomically.
pub fn write(path: &Path, info: &PartInfo, accum: &Accumulator) -> Result<(), String> {
    crate::output::write_bytes_atomic(path, &encode(info, accum)).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partials_round_trip_and_refuse_garbage() {
        let mut a = Accumulator::try_new(2, 1).unwrap();
        a.sums[1] = [-5, 1 << 100, 7];
        a.counts[1] = 3;
        let info = PartInfo {
            width: 4,
            height: 2,
            rect: [1, 1, 3, 2],
            samples: [4, 8],
            seed: 9,
            gamma: 2.2,
        };
        let bytes = encode(&info, &a);
        assert_eq!(decode(&bytes).unwrap(), (info, a));
        assert!(decode(b"P6\n").is_err());
        assert!(
            decode(&bytes[..bytes.len() - 1])
                .unwrap_err()
                .contains("truncated")
        );
    }
}

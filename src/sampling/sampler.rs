//! The render's random numbers: each is a hash of (seed, pixel, sample index, dimension), so a
//! pixel's samples are the same whatever thread takes them and in whatever order, one pixel can
//! be rendered alone, and `--seed` changes the noise and nothing else.

/// The random numbers of one sample of one pixel, drawn dimension by dimension.
#[derive(Clone, Debug)]
pub struct Sampler {
    key: u64,
    dim: u64,
}

/// 24 random bits as a number in [0, 1). They are converted as an `i32`, which is exact below
/// 2^24 and one instruction, where a `u64` takes several on x86-64.
#[inline(always)]
fn unit24(bits: u64) -> f32 {
    debug_assert!(bits < 1 << 24);
    bits as i32 as f32 * (1.0 / (1u64 << 24) as f32)
}

/// The 64 hashed bits of dimension `dim` of the sampler keyed `key`.
#[inline(always)]
fn hash(key: u64, dim: u64) -> u64 {
    mix(key.wrapping_add(dim.wrapping_mul(0x9E37_79B9_7F4A_7C15)))
}

/// Two numbers in [0, 1) from one hash: its top 24 bits and the 24 below them.
#[inline(always)]
fn pair(bits: u64) -> [f32; 2] {
    [unit24(bits >> 40), unit24((bits >> 16) & 0xFF_FFFF)]
}

/// A strong 64-bit mix (the SplitMix64 finaliser).
#[inline(always)]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Sampler {
    /// The sampler of sample `index` of pixel `pixel` (its index in the image) under `seed`.
    #[inline]
    pub fn new(seed: u64, pixel: u64, index: u64) -> Sampler {
        PixelKey::new(seed, pixel).sampler(index)
    }

    /// The next number, uniform in [0, 1) with 24 random bits.
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        self.dim += 1;
        unit24(hash(self.key, self.dim) >> 40)
    }

    /// The next two numbers: one dimension's 64 hashed bits give both (the top 24 and the 24
    /// below them), so a pair costs one hash.
    #[inline]
    pub fn next_2d(&mut self) -> [f32; 2] {
        self.dim += 1;
        pair(hash(self.key, self.dim))
    }

    /// `next_1d` of each sampler in `lanes` (bit `i` for `s[i]`), the others left as they
    /// are (their slots get numbers of no use). Branch-free over whole arrays, so that it
    /// becomes SIMD code where the caller enables it (`integrators::wide::draw_1d`).
    #[inline(always)]
    pub fn next_1d_lanes(s: &mut [Sampler; 16], lanes: u16) -> [f32; 16] {
        let bits = Sampler::hash_lanes(s, lanes);
        // Plain loops: `array::from_fn` was not inlined into the caller's SIMD code.
        let mut out = [0.0; 16];
        for (o, b) in out.iter_mut().zip(bits) {
            *o = unit24(b >> 40);
        }
        out
    }

    /// `next_2d` of each sampler in `lanes`, as `next_1d_lanes`.
    #[inline(always)]
    pub fn next_2d_lanes(s: &mut [Sampler; 16], lanes: u16) -> [[f32; 2]; 16] {
        let bits = Sampler::hash_lanes(s, lanes);
        let mut out = [[0.0; 2]; 16];
        for (o, b) in out.iter_mut().zip(bits) {
            *o = pair(b);
        }
        out
    }

    /// The next dimension's hashed bits of every sampler, the samplers in `lanes` moved on
    /// to it.
    #[inline(always)]
    fn hash_lanes(s: &mut [Sampler; 16], lanes: u16) -> [u64; 16] {
        let (mut key, mut dim, mut out) = ([0u64; 16], [0u64; 16], [0u64; 16]);
        for (i, s) in s.iter().enumerate() {
            key[i] = s.key;
            dim[i] = s.dim + u64::from(lanes >> i & 1);
            out[i] = hash(key[i], dim[i]);
        }
        // Whole samplers written back, which the compiler interleaves and stores as vectors
        // (writing the dimensions alone became a scatter, the costliest part of a draw).
        for (s, (key, dim)) in s.iter_mut().zip(key.into_iter().zip(dim)) {
            *s = Sampler { key, dim };
        }
        out
    }
}

/// The part of a sampler's key that depends on the seed and the pixel only, drawn once for
/// all of a pixel's samples.
#[derive(Clone, Copy, Debug)]
pub struct PixelKey(u64);

impl PixelKey {
    /// The key of pixel `pixel` under `seed`.
    #[inline]
    pub fn new(seed: u64, pixel: u64) -> PixelKey {
        PixelKey(mix(mix(seed ^ 0x5851_F42D_4C95_7F2D).wrapping_add(pixel)))
    }

    /// `Sampler::new(seed, pixel, index)`.
    #[inline]
    pub fn sampler(self, index: u64) -> Sampler {
        Sampler {
            key: mix(self.0.wrapping_add(index)),
            dim: 0,
        }
    }
}

/// Where sample `index` of a pixel falls inside it, in [0, 1)²: the centre for the first
/// sample (so one sample per pixel gives the pinhole image), then the R2 sequence (Roberts'
/// generalised golden ratio, well spread for any count) rotated by a per-pixel offset.
pub fn pixel_offset(seed: u64, pixel: u64, index: u64) -> [f32; 2] {
    PixelOffsets::new(seed, pixel).at(index)
}

/// The R2 sequence's steps: 1/φ₂ and 1/φ₂², φ₂ the plastic number.
const R2: [f64; 2] = [0.754_877_666_246_692_7, 0.569_840_290_998_053_3];

/// `pixel_offset` for one pixel, its per-pixel rotation drawn once for all its samples.
#[derive(Clone, Copy, Debug)]
pub struct PixelOffsets([f64; 2]);

impl PixelOffsets {
    /// The offsets of pixel `pixel` under `seed`.
    #[inline]
    pub fn new(seed: u64, pixel: u64) -> PixelOffsets {
        let mut s = Sampler::new(seed ^ 0xA5A5_A5A5, pixel, u64::MAX);
        PixelOffsets([f64::from(s.next_1d()), f64::from(s.next_1d())])
    }

    /// Where sample `index` falls: `pixel_offset(seed, pixel, index)`.
    #[inline]
    pub fn at(&self, index: u64) -> [f32; 2] {
        if index == 0 {
            return [0.5, 0.5];
        }
        let [r1, r2] = self.0;
        let i = index as f64;
        // `fract` of a non-negative number below 2^53, without its library call: the
        // conversion to an integer truncates exactly there (as an `i64`, a single instruction
        // each way on x86-64, where a `u64` takes several).
        let fract = |x: f64| x - (x as i64) as f64;
        [fract(r1 + i * R2[0]) as f32, fract(r2 + i * R2[1]) as f32]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_key_gives_the_same_numbers() {
        let a: Vec<f32> = {
            let mut s = Sampler::new(7, 12345, 3);
            (0..10).map(|_| s.next_1d()).collect()
        };
        let mut s = Sampler::new(7, 12345, 3);
        let b: Vec<f32> = (0..10).map(|_| s.next_1d()).collect();
        assert_eq!(a, b);
        let mut other = Sampler::new(8, 12345, 3);
        assert_ne!(a[0], other.next_1d(), "the seed changes the numbers");
    }

    /// Pairs from one hash fill the unit square evenly and their halves are uncorrelated:
    /// a chi-square over 8x8 cells (63 degrees of freedom: mean 63, standard deviation
    /// √126 ≈ 11.2, so below 63 + 5·11.2 = 119 unless the pairs are uneven) and a correlation
    /// within five standard errors (1/√n) of zero.
    #[test]
    fn pairs_are_uniform_and_independent() {
        let n = 100_000usize;
        let mut cells = [0usize; 64];
        let (mut sx, mut sy, mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for k in 0..n {
            let [x, y] = Sampler::new(3, k as u64 / 7, k as u64 % 7).next_2d();
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            cells[(x * 8.0) as usize + 8 * (y * 8.0) as usize] += 1;
            let (x, y) = (f64::from(x), f64::from(y));
            (sx, sy, sxy, sxx, syy) = (sx + x, sy + y, sxy + x * y, sxx + x * x, syy + y * y);
        }
        let e = n as f64 / 64.0;
        let chi2: f64 = cells.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
        assert!(chi2 < 119.0, "chi-square {chi2}");
        let nf = n as f64;
        let cov = sxy / nf - (sx / nf) * (sy / nf);
        let r = cov / ((sxx / nf - (sx / nf).powi(2)) * (syy / nf - (sy / nf).powi(2))).sqrt();
        assert!(r.abs() < 5.0 / nf.sqrt(), "correlation {r}");
    }

    #[test]
    fn numbers_are_uniform() {
        // Mean and variance of 10^5 draws from many keys: U(0,1) has mean 1/2 and variance
        // 1/12; five standard errors of each.
        let n = 100_000usize;
        let v: Vec<f64> = (0..n)
            .map(|k| f64::from(Sampler::new(1, k as u64 / 10, k as u64 % 10).next_1d()))
            .collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            (mean - 0.5).abs() < 5.0 * (1.0f64 / 12.0 / n as f64).sqrt(),
            "{mean}"
        );
        // Var of (x - 1/2)^2 for U(0,1) is 1/180.
        assert!(
            (var - 1.0 / 12.0).abs() < 5.0 * (1.0f64 / 180.0 / n as f64).sqrt(),
            "{var}"
        );
    }

    #[test]
    fn pixel_offsets_start_at_the_centre_and_spread() {
        assert_eq!(pixel_offset(0, 5, 0), [0.5, 0.5]);
        // 64 samples over 16 cells of a 4x4 grid: each cell gets 2 to 6.
        let mut cells = [0; 16];
        for i in 1..65 {
            let [x, y] = pixel_offset(0, 5, i);
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            cells[(x * 4.0) as usize + 4 * (y * 4.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| (2..=6).contains(&c)), "{cells:?}");
    }

    /// The offsets' fractional part without the library call is `f64::fract`, bit for bit,
    /// for every sample index a render can ask for.
    #[test]
    fn pixel_offsets_are_the_fractional_parts() {
        let o = PixelOffsets::new(3, 77);
        let [r1, r2] = o.0;
        let mut indices: Vec<u64> = (1..5000).collect();
        indices.extend([
            1 << 20,
            1 << 31,
            u64::from(u32::MAX) - 1,
            u64::from(u32::MAX),
        ]);
        for i in indices {
            let x = i as f64;
            let want = [
                (r1 + x * R2[0]).fract() as f32,
                (r2 + x * R2[1]).fract() as f32,
            ];
            assert_eq!(o.at(i), want, "index {i}");
        }
    }
}

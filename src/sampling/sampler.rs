//! The render's random numbers: each is a function of (seed, pixel, sample index, dimension),
//! so a pixel's samples are the same whatever thread takes them and in whatever order, one
//! pixel can be rendered alone, and `--seed` changes the noise and nothing else.
//!
//! The dimensions that decide most of a pixel's noise are stratified over its samples: where
//! in the pixel a sample falls (dimension 0) and the first `SOBOL_DRAWS` draws of each sample
//! (a path's first vertex's light samples and bounce, and with one light the second's) are
//! points of Sobol's (0,2) sequence, Owen-scrambled and shuffled per pixel and dimension
//! (Burley's hash-based scheme, "Practical Hash-based Owen Scrambling", 2020), so the first
//! 4^k samples of a pixel put one point in each cell of a 2^k x 2^k grid (and of every grid
//! of 4^k cells whose sides are powers of two). Later draws are plain hashes: stratifying
//! them too cost more than it gave (see the README).

/// The random numbers of one sample of one pixel, drawn dimension by dimension.
#[derive(Clone, Debug)]
pub struct Sampler {
    /// The pixel's key (seed and pixel).
    key: u64,
    /// The last dimension drawn (high 32 bits) and the sample's index with its bits
    /// reversed (low 32 bits): two fields in one word, so that sixteen samplers load into
    /// SIMD lanes as cheaply as two words each can.
    at: u64,
}

/// One dimension in `Sampler::at`.
const DIM: u64 = 1 << 32;

/// How many draws of a sample, after its place in the pixel, are stratified.
pub const SOBOL_DRAWS: u32 = 4;

/// 24 random bits as a number in [0, 1). They are converted as an `i32`, which is exact below
/// 2^24 and one instruction, where a `u64` takes several on x86-64.
#[inline(always)]
fn unit24(bits: u32) -> f32 {
    debug_assert!(bits < 1 << 24);
    bits as i32 as f32 * (1.0 / (1u64 << 24) as f32)
}

/// A strong 64-bit mix (the SplitMix64 finaliser).
#[inline(always)]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A strong 32-bit mix (Wellons' `lowbias32`).
#[inline(always)]
fn mix32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846C_A68B);
    x ^ (x >> 16)
}

/// The Laine–Karras permutation with Burley's constants: each output bit depends only on the
/// input bits at and below it, so applied to bit-reversed numbers it is a nested uniform
/// (Owen) scramble of their binary digits.
#[inline(always)]
fn lk(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6C50_B47C);
    x ^= x.wrapping_mul(0xB82F_1E52);
    x ^= x.wrapping_mul(0xC7AF_E638);
    x ^= x.wrapping_mul(0x8D22_F6E6);
    x
}

/// Sobol's second dimension with index and result both bit-reversed: its generator matrix is
/// Pascal's triangle mod 2, so digit r is the XOR of the index bits c whose positions contain
/// r's as a subset (Lucas' theorem), a sum over supersets taken one position bit at a time.
#[inline(always)]
fn sobol1_rev(mut y: u32) -> u32 {
    y ^= (y >> 1) & 0x5555_5555;
    y ^= (y >> 2) & 0x3333_3333;
    y ^= (y >> 4) & 0x0F0F_0F0F;
    y ^= (y >> 8) & 0x00FF_00FF;
    y ^= (y >> 16) & 0x0000_FFFF;
    y
}

/// The scrambles of one dimension of one pixel: the index shuffle's and each coordinate's.
#[derive(Clone, Copy, Debug)]
struct Seeds([u32; 3]);

impl Seeds {
    /// The scrambles of dimension `dim` under the pixel's 32-bit key.
    #[inline(always)]
    fn new(pixel: u32, dim: u32) -> Seeds {
        let index = mix32(pixel.wrapping_add(dim.wrapping_mul(0x9E37_79B9)));
        let x = mix32(index ^ 0x85EB_CA6B);
        Seeds([index, x, mix32(x ^ 0x68BC_21EB)])
    }

    /// The scrambled point of the sample whose reversed index is `rev`, as 24-bit
    /// coordinates.
    #[inline(always)]
    fn point(self, rev: u32) -> [u32; 2] {
        let [s_index, s_x, s_y] = self.0;
        // The shuffled index (a nested scramble of the index's own bits keeps each aligned
        // block of 2^k indices together, so prefixes stay well spread); in the reversed
        // domain Sobol's first dimension is the index itself.
        let i = lk(rev, s_index).reverse_bits();
        let x = lk(i, s_x).reverse_bits();
        let y = lk(sobol1_rev(i), s_y).reverse_bits();
        [x >> 8, y >> 8]
    }

    /// `point` without the index shuffle, for sample `index`: dimension 0, the place in the
    /// pixel. (The shuffles decorrelate the dimensions from each other, so one of them may go
    /// without; every sample draws this one, so leaving it out saves the most.)
    #[inline(always)]
    fn point_unshuffled(self, index: u32) -> [u32; 2] {
        let [_, s_x, s_y] = self.0;
        let x = lk(index, s_x).reverse_bits();
        let y = lk(sobol1_rev(index), s_y).reverse_bits();
        [x >> 8, y >> 8]
    }

    /// The first coordinate of `point`.
    #[inline(always)]
    fn point1(self, rev: u32) -> u32 {
        let [s_index, s_x, _] = self.0;
        lk(lk(rev, s_index).reverse_bits(), s_x).reverse_bits() >> 8
    }
}

/// The 64 hashed bits of a draw past `SOBOL_DRAWS`, from the pixel's key and the sampler's
/// `at` (the dimension and the sample): `at` times an odd number is a bijection, so is the
/// sum, and so is the mix.
#[inline(always)]
fn hash(key: u64, at: u64) -> u64 {
    mix(key.wrapping_add(at.wrapping_mul(0x9E37_79B9_7F4A_7C15)))
}

/// The dimension and the reversed sample index in a sampler's `at`.
#[inline(always)]
fn parts(at: u64) -> (u32, u32) {
    ((at >> 32) as u32, at as u32)
}

/// The 32 bits of a pixel's key its scrambles start from.
#[inline(always)]
fn pixel32(key: u64) -> u32 {
    (key >> 32) as u32
}

/// Two 24-bit numbers from one hash: its top 24 bits and the 24 below them.
#[inline(always)]
fn pair(bits: u64) -> [u32; 2] {
    [(bits >> 40) as u32, ((bits >> 16) & 0xFF_FFFF) as u32]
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
        self.at = self.at.wrapping_add(DIM);
        let (dim, rev) = parts(self.at);
        unit24(if self.at < LAST_SOBOL {
            Seeds::new(pixel32(self.key), dim).point1(rev)
        } else {
            (hash(self.key, self.at) >> 40) as u32
        })
    }

    /// The next two numbers.
    #[inline]
    pub fn next_2d(&mut self) -> [f32; 2] {
        self.at = self.at.wrapping_add(DIM);
        let (dim, rev) = parts(self.at);
        if self.at < LAST_SOBOL {
            Seeds::new(pixel32(self.key), dim).point(rev)
        } else {
            pair(hash(self.key, self.at))
        }
        .map(unit24)
    }

    /// `next_1d` of each sampler in `lanes` (bit `i` for `s[i]`), the others left as they
    /// are (their slots get numbers of no use). Branch-free over whole arrays, so that it
    /// becomes SIMD code where the caller enables it (`integrators::wide::draw_1d`).
    #[inline(always)]
    pub fn next_1d_lanes(s: &mut [Sampler; 16], lanes: u16) -> [f32; 16] {
        let (key, at, kinds) = Sampler::step_lanes(s, lanes);
        let mut hashed = [0.0; 16];
        // Each kind only where some lane drawn needs it (at a path's first vertex, every
        // lane draws the same stratified dimension).
        if kinds.hashed {
            for i in 0..16 {
                hashed[i] = unit24((hash(key[i], at[i]) >> 40) as u32);
            }
        }
        if !kinds.sobol {
            return hashed;
        }
        let (x, _) = sobol_lanes::<false>(&key, &at);
        // Selected by comparisons, not by the bits of a mask, so that it stays SIMD code; into
        // a new array, where a blend into `hashed` in place became masked stores (see
        // `integrators::wide::Points::set_geometry`).
        std::array::from_fn(|i| {
            if !kinds.hashed || at[i] < LAST_SOBOL {
                unit24(x[i])
            } else {
                hashed[i]
            }
        })
    }

    /// `next_2d` of each sampler in `lanes`, as `next_1d_lanes`.
    #[inline(always)]
    pub fn next_2d_lanes(s: &mut [Sampler; 16], lanes: u16) -> [[f32; 2]; 16] {
        let (key, at, kinds) = Sampler::step_lanes(s, lanes);
        let mut out = [[0.0; 2]; 16];
        if kinds.hashed {
            for i in 0..16 {
                out[i] = pair(hash(key[i], at[i])).map(unit24);
            }
        }
        if kinds.sobol {
            let (x, y) = sobol_lanes::<true>(&key, &at);
            for i in 0..16 {
                // Every lane where none drawn is hashed (its slots of no use either way).
                if !kinds.hashed || at[i] < LAST_SOBOL {
                    out[i] = [unit24(x[i]), unit24(y[i])];
                }
            }
        }
        out
    }

    /// Every sampler's key and `at` for its next dimension, the samplers in `lanes` moved on
    /// to it, and which kinds of dimension those draw.
    #[inline(always)]
    fn step_lanes(s: &mut [Sampler; 16], lanes: u16) -> ([u64; 16], [u64; 16], Kinds) {
        let (mut key, mut at) = ([0u64; 16], [0u64; 16]);
        let (mut sobol, mut hashed) = (0u64, 0u64);
        for (i, s) in s.iter().enumerate() {
            let on = u64::from(lanes >> i & 1);
            key[i] = s.key;
            at[i] = s.at.wrapping_add(on << 32);
            sobol |= on & u64::from(at[i] < LAST_SOBOL);
            hashed |= on & u64::from(at[i] >= LAST_SOBOL);
        }
        // Whole samplers written back, which the compiler interleaves and stores as vectors
        // (writing the dimensions alone became a scatter).
        for (i, s) in s.iter_mut().enumerate() {
            *s = Sampler {
                key: key[i],
                at: at[i],
            };
        }
        (
            key,
            at,
            Kinds {
                sobol: sobol != 0,
                hashed: hashed != 0,
            },
        )
    }
}

/// Which kinds of dimension the lanes drawn draw.
struct Kinds {
    sobol: bool,
    hashed: bool,
}

/// `at` of the first dimension past the stratified ones (sample index 0): `at` is below it
/// exactly where the dimension is stratified (every test of that, scalar and in lanes).
const LAST_SOBOL: u64 = (SOBOL_DRAWS as u64 + 1) << 32;

/// `Seeds::point` (with `TWO`) or `point1` of sixteen samplers, as rows of 32-bit lanes
/// (which the compiler turns into SIMD code).
#[inline(always)]
fn sobol_lanes<const TWO: bool>(key: &[u64; 16], at: &[u64; 16]) -> ([u32; 16], [u32; 16]) {
    let (mut pixel, mut dim, mut rev) = ([0u32; 16], [0u32; 16], [0u32; 16]);
    for i in 0..16 {
        pixel[i] = pixel32(key[i]);
        (dim[i], rev[i]) = parts(at[i]);
    }
    let (mut x, mut y) = ([0u32; 16], [0u32; 16]);
    for i in 0..16 {
        let seeds = Seeds::new(pixel[i], dim[i]);
        if TWO {
            [x[i], y[i]] = seeds.point(rev[i]);
        } else {
            x[i] = seeds.point1(rev[i]);
        }
    }
    (x, y)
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
            // Sample counts are 32-bit; an index beyond (never asked for) gets other points.
            key: self.0 ^ mix(index >> 32),
            at: u64::from((index as u32).reverse_bits()),
        }
    }
}

/// Where sample `index` of a pixel falls inside it, in [0, 1)²: the centre for the first
/// sample (so one sample per pixel gives the pinhole image), then dimension 0 of the pixel's
/// scrambled Sobol points (the samplers' draws start at dimension 1).
pub fn pixel_offset(seed: u64, pixel: u64, index: u64) -> [f32; 2] {
    PixelOffsets::new(seed, pixel).at(index)
}

/// `pixel_offset` for one pixel, its scrambles drawn once for all its samples.
#[derive(Clone, Copy, Debug)]
pub struct PixelOffsets {
    key: PixelKey,
    seeds: Seeds,
}

impl PixelOffsets {
    /// The offsets of pixel `pixel` under `seed`.
    #[inline]
    pub fn new(seed: u64, pixel: u64) -> PixelOffsets {
        PixelOffsets::of_key(PixelKey::new(seed, pixel))
    }

    /// The offsets of the pixel whose key is `key`.
    #[inline]
    pub fn of_key(key: PixelKey) -> PixelOffsets {
        PixelOffsets {
            key,
            seeds: Seeds::new(pixel32(key.0), 0),
        }
    }

    /// Where sample `index` falls: `pixel_offset(seed, pixel, index)`.
    #[inline]
    pub fn at(&self, index: u64) -> [f32; 2] {
        if index == 0 {
            return [0.5, 0.5];
        }
        let seeds = if index >> 32 == 0 {
            self.seeds
        } else {
            Seeds::new(pixel32(self.key.sampler(index).key), 0)
        };
        seeds.point_unshuffled(index as u32).map(unit24)
    }

    /// `at` of the sixteen samples `first..first + 16` (indices past `u32::MAX` wrap to 0),
    /// branch-free over whole arrays, so that it becomes SIMD code where the caller enables
    /// it (`render::places16`).
    #[inline(always)]
    pub fn at16(&self, first: u32) -> [[f32; 2]; 16] {
        let (mut x, mut y) = ([0u32; 16], [0u32; 16]);
        for (l, (x, y)) in x.iter_mut().zip(&mut y).enumerate() {
            [*x, *y] = self.seeds.point_unshuffled(first.wrapping_add(l as u32));
        }
        let mut out = [[0.0; 2]; 16];
        for (l, o) in out.iter_mut().enumerate() {
            // Selected by a comparison, not a branch, so that it stays SIMD code.
            let centre = first.wrapping_add(l as u32) == 0;
            o[0] = if centre { 0.5 } else { unit24(x[l]) };
            o[1] = if centre { 0.5 } else { unit24(y[l]) };
        }
        out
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
        // 64 samples over 16 cells of a 4x4 grid: samples 0 to 63 would put 4 in each (a
        // net); sample 64 stands in for sample 0, so each cell gets 3 to 5.
        let mut cells = [0; 16];
        for i in 1..65 {
            let [x, y] = pixel_offset(0, 5, i);
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            cells[(x * 4.0) as usize + 4 * (y * 4.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| (3..=5).contains(&c)), "{cells:?}");
    }

    /// Sobol's second dimension as the textbook builds it from direction numbers (Bratley
    /// and Fox's recurrence for the primitive polynomial x + 1: v₁ = 1/2, vₖ = vₖ₋₁ XOR
    /// vₖ₋₁/2, index bit k − 1 adding vₖ), whose first points are the well-known 0, 1/2, 3/4,
    /// 1/4, 5/8, 1/8, 3/8, 7/8.
    #[test]
    fn sobols_second_dimension_is_the_textbook_one() {
        let mut v = [0u32; 32];
        v[0] = 1 << 31;
        for k in 1..32 {
            v[k] = v[k - 1] ^ (v[k - 1] >> 1);
        }
        let textbook = |i: u32| (0..32).filter(|k| i >> k & 1 == 1).fold(0, |a, k| a ^ v[k]);
        let first = [0.0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875];
        for (i, want) in first.into_iter().enumerate() {
            let y = f64::from(sobol1_rev(i as u32).reverse_bits()) / 2f64.powi(32);
            assert_eq!(y, want, "index {i}");
        }
        for k in 0..100_000u32 {
            let i = mix32(k);
            assert_eq!(sobol1_rev(i).reverse_bits(), textbook(i), "index {i:#x}");
        }
    }

    /// Whether `points` (2^m of them, 24-bit coordinates) are a (0, m, 2)-net: each of the 2^m
    /// boxes of size 2^-k x 2^-(m-k) holds exactly one point, for every k from 0 to m.
    fn is_net(points: &[[u32; 2]], m: u32) -> bool {
        (0..=m).all(|k| {
            let mut seen = vec![false; 1 << m];
            points.iter().all(|&[x, y]| {
                let cell = ((x >> (24 - k)) << (m - k) | y >> (24 - (m - k))) as usize;
                !std::mem::replace(&mut seen[cell], true)
            })
        })
    }

    /// The first 4, 16, 64 and 256 samples of a pixel are (0, m, 2)-nets in every stratified
    /// dimension (drawn as pairs or, the first coordinate, alone: then one in each of 2^m
    /// equal intervals), and so is the place in the pixel (dimension 0): the property of
    /// Sobol's points that Owen scrambling and the index shuffle keep. The first hashed
    /// dimension past them is no net (a check that the test can fail).
    #[test]
    fn the_first_power_of_two_samples_are_nets() {
        let to_bits = |v: f32| (v * (1 << 24) as f32) as u32;
        for m in [2, 4, 6, 8] {
            for pixel in [0, 5, 123_456] {
                let place: Vec<[u32; 2]> = (0..1u32 << m)
                    .map(|i| PixelOffsets::new(7, pixel).seeds.point_unshuffled(i))
                    .collect();
                assert!(is_net(&place, m), "place, m {m}, pixel {pixel}");
                for dim in 1..=SOBOL_DRAWS + 1 {
                    let draw = |i: u64, pairs: bool| {
                        let mut s = Sampler::new(7, pixel, i);
                        for _ in 1..dim {
                            s.next_1d();
                        }
                        if pairs {
                            s.next_2d().map(to_bits)
                        } else {
                            [to_bits(s.next_1d()), 0]
                        }
                    };
                    let pairs: Vec<[u32; 2]> = (0..1 << m).map(|i| draw(i, true)).collect();
                    let ones: Vec<[u32; 2]> = (0..1 << m).map(|i| draw(i, false)).collect();
                    let mut cells: Vec<u32> = ones.iter().map(|p| p[0] >> (24 - m)).collect();
                    cells.sort_unstable();
                    cells.dedup();
                    if dim <= SOBOL_DRAWS {
                        assert!(is_net(&pairs, m), "m {m}, pixel {pixel}, dim {dim}");
                        assert_eq!(cells.len(), 1 << m, "1d, m {m}, pixel {pixel}, dim {dim}");
                    } else if m == 8 {
                        assert!(!is_net(&pairs, m), "hashed, pixel {pixel}");
                    }
                }
            }
        }
    }
}

//! SplitMix64 (Steele, Lea and Flood, 2014): one 64-bit word of state, a full period, and
//! outputs that pass BigCrush; plenty for test data and generators, and cheap to seed.

use crate::math::Vec3;

/// A deterministic pseudo-random generator. The same seed gives the same sequence on every
/// machine.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`; the modulo bias is below 2^-40 for the sizes used here).
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n.max(1)
    }

    /// Uniform in [0, 1), with 24 random bits (every value exactly representable).
    pub fn uniform(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.uniform()
    }

    /// Each component uniform in [0, 1).
    pub fn vec3(&mut self) -> Vec3 {
        let x = self.uniform();
        let y = self.uniform();
        let z = self.uniform();
        Vec3::new(x, y, z)
    }

    /// Each component uniform in [-1, 1).
    pub fn signed_vec3(&mut self) -> Vec3 {
        self.vec3() * 2.0 - Vec3::ONE
    }

    /// A direction uniform on the unit sphere.
    pub fn direction(&mut self) -> Vec3 {
        loop {
            let v = self.signed_vec3();
            let l = v.length_squared();
            if l > 1e-4 && l <= 1.0 {
                return v / l.sqrt();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_known_values() {
        // The first outputs for seed 0, as the reference implementation gives them.
        let mut r = Rng::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn uniform_stays_in_range_and_fills_it() {
        let mut r = Rng::new(5);
        let v: Vec<f32> = (0..10_000).map(|_| r.uniform()).collect();
        assert!(v.iter().all(|&x| (0.0..1.0).contains(&x)));
        let mean = v.iter().sum::<f32>() / v.len() as f32;
        // Standard error of the mean of U(0,1) over 10^4 draws: 0.2887 / 100; 5 sigma.
        assert!((mean - 0.5).abs() < 5.0 * 0.002887, "mean {mean}");
    }
}

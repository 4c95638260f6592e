//! Random numbers and what is made of them. `Sampler` gives a render its numbers, each keyed by
//! (seed, pixel, sample, dimension); `warp` turns uniform numbers into directions with known
//! densities; `Rng` is the small sequential generator tests, benchmarks and scene generators
//! draw from, always from a fixed seed.

mod rng;
mod sampler;
pub mod warp;

pub use rng::Rng;
pub use sampler::{PixelKey, PixelOffsets, Sampler, pixel_offset};

/// The power heuristic (β = 2) weight of a strategy taken `n_a` times with density `pdf_a`
/// against one taken `n_b` times with density `pdf_b` (Veach 1997).
#[inline]
pub fn power_heuristic(n_a: f32, pdf_a: f32, n_b: f32, pdf_b: f32) -> f32 {
    let a = n_a * pdf_a;
    let b = n_b * pdf_b;
    if a == 0.0 {
        return 0.0;
    }
    (a * a) / (a * a + b * b)
}

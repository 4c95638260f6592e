//! Random numbers. `Rng` is the one small deterministic generator of the project: tests,
//! property tests, benchmarks and scene generators draw from it, always from a fixed seed, so
//! every case can be reproduced.

mod rng;

pub use rng::Rng;

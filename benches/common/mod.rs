//! What the benchmarks share: timing by median, finding the course scenes, thread pools.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::time::Instant;

pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median seconds of `runs` calls of `f`.
pub fn time(runs: usize, mut f: impl FnMut()) -> f64 {
    median(
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

/// The course scenes, as the tests find them (`GLINT_TESTSCENES`, default `../shared/testscenes`).
pub fn testscenes() -> Option<PathBuf> {
    let dir = std::env::var_os("GLINT_TESTSCENES")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/testscenes"));
    dir.join("scene7.test").is_file().then_some(dir)
}

pub fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// How many of `items` satisfy `f`, counted in parallel on the current pool.
pub fn count_parallel<T: Sync>(items: &[T], f: impl Fn(&T) -> bool + Sync) -> usize {
    use rayon::prelude::*;
    items
        .par_chunks(1024)
        .map(|c| c.iter().filter(|x| f(x)).count())
        .sum()
}

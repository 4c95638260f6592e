//! What the benchmarks share: timing by median, finding the course scenes, thread pools.

#![allow(dead_code)]

use glint::math::Ray;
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

/// The sum of `f` over `items`, in parallel on the current pool: in chunks of 1024 small items
/// (single rays) or 64 large ones (packets).
pub fn sum_parallel<T: Sync>(items: &[T], f: impl Fn(&T) -> usize + Sync) -> usize {
    use rayon::prelude::*;
    let chunk = if std::mem::size_of::<T>() >= 256 {
        64
    } else {
        1024
    };
    items
        .par_chunks(chunk)
        .map(|c| c.iter().map(&f).sum::<usize>())
        .sum()
}

/// How many of `items` satisfy `f`, counted in parallel on the current pool.
pub fn count_parallel<T: Sync>(items: &[T], f: impl Fn(&T) -> bool + Sync) -> usize {
    sum_parallel(items, |x| usize::from(f(x)))
}

/// Median seconds of `runs` passes over `items` on `pool`, each item worth `f(item)` (summed,
/// so that the work cannot be optimised away).
pub fn time_items<T: Sync>(
    pool: &rayon::ThreadPool,
    runs: usize,
    items: &[T],
    f: impl Fn(&T) -> usize + Sync,
) -> f64 {
    pool.install(|| {
        time(runs, || {
            std::hint::black_box(sum_parallel(items, &f));
        })
    })
}

/// The scene camera's primary rays through every pixel centre, row by row.
pub fn camera_rays(scene: &glint::Scene) -> Vec<Ray> {
    let (w, h) = (scene.width, scene.height);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, w, h))
        .collect()
}

/// Those rays as the render loop traces them: 4x4 pixel blocks, one packet of sixteen each,
/// lane `4q + i` for pixel `i` (row-major) of the block's 2x2 quad `q`.
pub fn camera_packets(rays: &[Ray], w: u32, h: u32) -> Vec<[Ray; 16]> {
    (0..h / 4)
        .flat_map(|by| (0..w / 4).map(move |bx| (bx, by)))
        .map(|(bx, by)| {
            std::array::from_fn(|r| {
                let (q, i) = (r as u32 / 4, r as u32 % 4);
                let (dx, dy) = (2 * (q % 2) + i % 2, 2 * (q / 2) + i / 2);
                rays[((4 * by + dy) * w + 4 * bx + dx) as usize]
            })
        })
        .collect()
}

/// A block's shadow rays: the rays, the lanes that have one, and each ray's distance to the
/// light.
pub type ShadowBlock = ([Ray; 16], u16, [f32; 16]);

/// The shadow rays toward `light` from the camera hits of each 4x4 block of `packets`, as the
/// renderer traces them: one packet per block, lanes that missed left out, blocks without a hit
/// dropped.
pub fn shadow_blocks(
    scene: &glint::Scene,
    packets: &[[Ray; 16]],
    light: &glint::lights::Light,
) -> Vec<ShadowBlock> {
    use glint::math::{Interval, Vec3};
    packets
        .iter()
        .map(|b| {
            let mut out = ([Ray::new(Vec3::ZERO, Vec3::Z); 16], 0u16, [0.0f32; 16]);
            for (i, r) in b.iter().enumerate() {
                if let Some(hit) = scene.closest_hit(r, Interval::POSITIVE) {
                    let p = r.at(hit.t);
                    let s = light.sample(p);
                    out.0[i] = Ray::new(p, s.dir);
                    out.1 |= 1 << i;
                    out.2[i] = s.distance;
                }
            }
            out
        })
        .filter(|b| b.1 != 0)
        .collect()
}

/// The rays a path tracer spends its time on (on the CSE 168 dragon, say): from each camera hit
/// (pixel centres), one ray in a direction uniform on the unit sphere, turned to the camera's
/// side (against the camera ray). A fixed seed, so every run traces the same rays.
pub fn scattered_rays(scene: &glint::Scene) -> Vec<Ray> {
    use glint::math::{Interval, Vec3};
    let mut g = glint::sampling::Rng::new(7);
    camera_rays(scene)
        .iter()
        .filter_map(|r| {
            let t = scene.closest_hit(r, Interval::POSITIVE)?.t;
            let mut d = loop {
                let v = Vec3::new(g.range(-1.0, 1.0), g.range(-1.0, 1.0), g.range(-1.0, 1.0));
                if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
                    break v.normalize();
                }
            };
            if d.dot(r.dir) > 0.0 {
                d = -d;
            }
            Some(Ray::new(r.at(t), d))
        })
        .collect()
}

/// `rays` parted by outcome in `scene`: those that hit something, then those that leave, each
/// with its label for the benchmarks' tables.
pub fn by_outcome(scene: &glint::Scene, rays: &[Ray]) -> [(&'static str, Vec<Ray>); 2] {
    use glint::math::{Interval, RAY_EPSILON};
    let range = Interval::new(RAY_EPSILON, f32::INFINITY);
    let (hit, leave): (Vec<Ray>, Vec<Ray>) = rays
        .iter()
        .partition(|r| scene.closest_hit(r, range).is_some());
    [("rays that hit", hit), ("rays that leave", leave)]
}

//! The render loop: the image is cut into bands of tile rows that rayon's workers take in any
//! order and fill in place, tile by tile; each pixel depends only on the scene and its position,
//! so the image is the same bytes whatever the thread count. A cancel flag stops the workers
//! between rows; what was not reached stays black.

use crate::film::Film;
use crate::integrators::{Integrator, RayCounters, SampleIntegrator};
use crate::math::{Interval, Ray, Vec3};
use crate::sampling::{pixel_offset, Sampler};
use crate::scene::Scene;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Tiles are this many pixels square (bands of this many rows go to the threads).
pub const TILE: u32 = 16;

/// Called as bands of rows finish, with how many are done and how many there are (from any
/// worker thread, in any order).
pub type ProgressFn<'a> = &'a (dyn Fn(u64, u64) + Sync);

/// What to render and how.
#[derive(Clone, Copy)]
pub struct RenderOptions<'a> {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Worker threads; 0 means the current rayon pool (by default one thread per core).
    pub threads: usize,
    /// Draw a progress bar with an ETA on stderr.
    pub progress: bool,
    /// When set by another thread (a signal handler), workers stop and the rest stays black.
    pub cancel: Option<&'a AtomicBool>,
    /// Told of progress as bands finish (the command line's `--verbose` prints it).
    pub report: Option<ProgressFn<'a>>,
}

/// What a render gives back.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// The image.
    pub film: Film,
    /// The rays traced, by kind.
    pub counters: RayCounters,
    /// True when the cancel flag stopped the render before every pixel was done.
    pub interrupted: bool,
}

/// Why a render could not start.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The worker threads could not be started.
    #[error("cannot start worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// The image does not fit in memory.
    #[error("not enough memory for a {0}x{1} image")]
    Memory(u32, u32),
}

/// Renders the whole image.
pub fn render(
    scene: &Scene,
    integrator: &dyn Integrator,
    opts: &RenderOptions,
) -> Result<RenderOutput, RenderError> {
    let film = Film::try_new(opts.width, opts.height)
        .ok_or(RenderError::Memory(opts.width, opts.height))?;
    if opts.threads == 0 {
        return Ok(render_in_pool(scene, integrator, opts, film));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()?;
    Ok(pool.install(|| render_in_pool(scene, integrator, opts, film)))
}

fn render_in_pool(
    scene: &Scene,
    integrator: &dyn Integrator,
    opts: &RenderOptions,
    mut film: Film,
) -> RenderOutput {
    let (width, height) = (opts.width, opts.height);
    let count = u64::from(height.div_ceil(TILE));
    let bar = if opts.progress {
        let bar = ProgressBar::with_draw_target(Some(count), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{bar:40} {percent:>3}%  {elapsed_precise} elapsed, ETA {eta}",
        ) {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let cancelled = || opts.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let finished = std::sync::atomic::AtomicU64::new(0);
    // Bands of TILE rows, written in place; inside a band, TILE x TILE tiles left to right, so
    // neighbouring rays (which touch the same BVH nodes) run together.
    let results: Vec<(RayCounters, bool)> = film
        .pixels
        .par_chunks_mut((width * TILE) as usize)
        .enumerate()
        .map(|(band, pixels)| {
            let y0 = band as u32 * TILE;
            let h = (pixels.len() / width as usize) as u32;
            let mut counters = RayCounters::default();
            let ray = |x: u32, y: u32| {
                scene
                    .camera
                    .ray(x as f32 + 0.5, y as f32 + 0.5, width, height)
            };
            for x0 in (0..width).step_by(TILE as usize) {
                let x1 = (x0 + TILE).min(width);
                // Camera rays go sixteen at a time, as 4x4 pixel blocks of four 2x2 quads (one
                // packet); what is left at the image's edges goes one ray at a time.
                for dy in (0..h).step_by(4) {
                    if cancelled() {
                        return (counters, false);
                    }
                    let mut x = x0;
                    while x < x1 {
                        if dy + 4 <= h && x + 4 <= x1 {
                            // Lane 4q + i: pixel i (row-major) of the block's 2x2 quad q,
                            // the layout the 2x2-quad fallback walks.
                            let pixel = |r: usize| {
                                let (q, i) = (r as u32 / 4, r as u32 % 4);
                                (x + 2 * (q % 2) + i % 2, dy + 2 * (q / 2) + i / 2)
                            };
                            let rays: [Ray; 16] = std::array::from_fn(|r| {
                                let (px, py) = pixel(r);
                                ray(px, y0 + py)
                            });
                            let hits = scene.closest_hits16(&rays, 0xFFFF, Interval::POSITIVE);
                            let colors =
                                integrator.radiance_from16(scene, &rays, &hits, &mut counters);
                            for (r, c) in colors.into_iter().enumerate() {
                                let (px, py) = pixel(r);
                                pixels[(py * width + px) as usize] = c;
                            }
                            x += 4;
                        } else {
                            for pdy in dy..(dy + 4).min(h) {
                                pixels[(pdy * width + x) as usize] =
                                    integrator.radiance(scene, &ray(x, y0 + pdy), &mut counters);
                            }
                            x += 1;
                        }
                    }
                }
            }
            bar.inc(1);
            if let Some(report) = opts.report {
                let done = finished.fetch_add(1, Ordering::Relaxed) + 1;
                report(done, count);
            }
            (counters, true)
        })
        .collect();
    bar.finish_and_clear();
    let mut counters = RayCounters::default();
    let mut interrupted = false;
    for (c, complete) in results {
        counters.add(&c);
        interrupted |= !complete;
    }
    RenderOutput {
        film,
        counters,
        interrupted,
    }
}

/// How a sampled render goes: which samples of each pixel, under which seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleRange {
    /// The first sample index taken.
    pub first: u32,
    /// One past the last.
    pub end: u32,
    /// The seed every random number is keyed with.
    pub seed: u64,
}

/// What a sampled render gives back: the mean image, and per pixel the sum and count it was
/// made from (for merging partial renders without loss).
pub struct SampledOutput {
    /// The image (each pixel the mean of its samples) and the counts, as `render` gives them.
    pub output: RenderOutput,
    /// Samples each pixel got.
    pub counts: Vec<u32>,
}

/// Renders samples `range.first..range.end` of every pixel with a sample integrator, in
/// progressive passes over the image (1, 1, 2, 4, … samples a pass), so that an interrupt after
/// any pass, or inside one, leaves every pixel the mean of the samples it got. Sample `i` of
/// pixel `p` draws its numbers from (seed, p, i) and the samples of a pixel are summed in
/// index order, so the image is the same bytes whatever the thread count.
pub fn render_samples(
    scene: &Scene,
    integrator: &dyn SampleIntegrator,
    opts: &RenderOptions,
    range: SampleRange,
) -> Result<SampledOutput, RenderError> {
    let (w, h) = (opts.width, opts.height);
    let mut film = Film::try_new(w, h).ok_or(RenderError::Memory(w, h))?;
    let mut counts = Vec::new();
    counts
        .try_reserve_exact(film.pixels.len())
        .map_err(|_| RenderError::Memory(w, h))?;
    counts.resize(film.pixels.len(), 0u32);
    let run = |film: &mut Film, counts: &mut Vec<u32>| {
        sample_passes(scene, integrator, opts, range, film, counts)
    };
    let (counters, interrupted) = if opts.threads == 0 {
        run(&mut film, &mut counts)
    } else {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(opts.threads)
            .build()?;
        pool.install(|| run(&mut film, &mut counts))
    };
    film.gamma = scene.settings.gamma;
    Ok(SampledOutput {
        output: RenderOutput {
            film,
            counters,
            interrupted,
        },
        counts,
    })
}

fn sample_passes(
    scene: &Scene,
    integrator: &dyn SampleIntegrator,
    opts: &RenderOptions,
    range: SampleRange,
    film: &mut Film,
    counts: &mut [u32],
) -> (RayCounters, bool) {
    let (width, height) = (opts.width, opts.height);
    let bands = u64::from(height.div_ceil(TILE));
    let total = u64::from(range.end.saturating_sub(range.first));
    let bar = if opts.progress {
        let bar = ProgressBar::with_draw_target(Some(bands * total), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{bar:40} {percent:>3}%  {msg}  {elapsed_precise} elapsed, ETA {eta}",
        ) {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let cancelled = || opts.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    // The running sums, kept apart from the film, which gets the means at the end.
    let mut sums = std::mem::take(&mut film.pixels);
    let mut counters = RayCounters::default();
    let mut interrupted = false;
    let mut first = range.first;
    let mut pass = 1u32;
    let done = std::sync::atomic::AtomicU64::new(0);
    while first < range.end {
        let end = range.end.min(first.saturating_add(pass));
        bar.set_message(format!("samples {}..{} of {}", first, end, range.end));
        let results: Vec<(RayCounters, bool)> = sums
            .par_chunks_mut((width * TILE) as usize)
            .zip(counts.par_chunks_mut((width * TILE) as usize))
            .enumerate()
            .map(|(band, (sum, count))| {
                let y0 = band as u32 * TILE;
                let mut c = RayCounters::default();
                if cancelled() {
                    return (c, false);
                }
                let rows = (sum.len() / width as usize) as u32;
                // 4x4 pixel blocks, each sample index traced for the sixteen pixels together
                // (lanes past the image's edge left out).
                for by in (0..rows).step_by(4) {
                    for bx in (0..width).step_by(4) {
                        let mut lanes = 0u16;
                        let mut at = [(0u32, 0u32); 16];
                        for (l, a) in at.iter_mut().enumerate() {
                            let (x, y) = (bx + l as u32 % 4, by + l as u32 / 4);
                            *a = (x, y);
                            if x < width && y < rows {
                                lanes |= 1 << l;
                            }
                        }
                        for i in first..end {
                            let mut rays = [Ray::new(Vec3::ZERO, Vec3::Z); 16];
                            let mut samplers: [Sampler; 16] =
                                std::array::from_fn(|_| Sampler::new(0, 0, 0));
                            for l in 0..16 {
                                if lanes >> l & 1 == 0 {
                                    continue;
                                }
                                let (x, y) = at[l];
                                let pixel = u64::from(y0 + y) * u64::from(width) + u64::from(x);
                                let [ox, oy] = pixel_offset(range.seed, pixel, u64::from(i));
                                rays[l] = scene.camera.ray(
                                    x as f32 + ox,
                                    (y0 + y) as f32 + oy,
                                    width,
                                    height,
                                );
                                samplers[l] = Sampler::new(range.seed, pixel, u64::from(i));
                            }
                            let v = integrator.sample16(scene, &rays, lanes, &mut samplers, &mut c);
                            for l in 0..16 {
                                if lanes >> l & 1 == 0 {
                                    continue;
                                }
                                let (x, y) = at[l];
                                let k = (y * width + x) as usize;
                                // A NaN or infinity from one sample would spoil the pixel.
                                sum[k] += if v[l].is_finite() { v[l] } else { Vec3::ZERO };
                                count[k] += 1;
                            }
                        }
                    }
                }
                bar.inc(u64::from(end - first));
                if let Some(report) = opts.report {
                    let d = done.fetch_add(u64::from(end - first), Ordering::Relaxed)
                        + u64::from(end - first);
                    report(d, bands * total);
                }
                (c, true)
            })
            .collect();
        for (c, complete) in results {
            counters.add(&c);
            interrupted |= !complete;
        }
        if interrupted {
            break;
        }
        first = end;
        pass = if first - range.first <= 1 {
            1
        } else {
            pass * 2
        };
    }
    bar.finish_and_clear();
    for (s, &n) in sums.iter_mut().zip(counts.iter()) {
        *s = if n > 0 { *s / n as f32 } else { Vec3::ZERO };
    }
    film.pixels = sums;
    (counters, interrupted)
}

/// Renders a scene as its settings say: the Whitted ray tracer at one sample a pixel through
/// its own loop (4x4 pixel blocks as packets), everything else through the sample loop, with
/// samples `0..spp` under the scene's seed.
pub fn render_scene(
    scene: &Scene,
    whitted: crate::integrators::Whitted,
    opts: &RenderOptions,
) -> Result<RenderOutput, RenderError> {
    let s = &scene.settings;
    if s.integrator == crate::settings::IntegratorKind::Raytracer && s.spp == 1 {
        return render(scene, &whitted, opts);
    }
    let integrator = crate::integrators::for_scene(scene, whitted);
    let range = SampleRange {
        first: 0,
        end: s.spp,
        seed: s.seed,
    };
    render_samples(scene, integrator.as_ref(), opts, range).map(|s| s.output)
}

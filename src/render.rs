//! The render loop: the image is cut into bands of tile rows that rayon's workers take in any
//! order and fill in place, tile by tile; each pixel depends only on the scene and its position,
//! so the image is the same bytes whatever the thread count. A cancel flag stops the workers
//! between rows; what was not reached stays black.

use crate::accel::packet16::{Kernel, LaneFn, Lanes, run_lanes};
use crate::film::Film;
use crate::integrators::{Integrator, RayCounters, SampleIntegrator};
use crate::math::{Interval, Ray, Vec3};
use crate::sampling::{PixelKey, PixelOffsets, Sampler};
use crate::scene::Scene;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Tiles are this many pixels square (bands of this many rows go to the threads).
pub const TILE: u32 = 16;

/// How many samples the render loop gathers, from the pixel blocks of a tile, before it
/// traces them together (`SampleIntegrator::sample_many`). The path tracer takes a batch's
/// paths depth by depth, sixteen to a packet: from more of them its packets stay full as paths
/// end, and its first bounces, sorted by direction, go more alike. One block's samples at a
/// time (768 at cornellNEE's biggest pass), against this: 0.968x the instructions on the
/// cornellNEE crop of `benches/instructions.py` (1.001x on the dragon's), and whole renders
/// 0.986x and 0.973x on cornellNEE in two series of 7 pairs (`benches/paired.py`,
/// 2026-12-24), hw3/dragon 0.949x and 1.003x (no change the noise lets through). A batch's
/// paths take about 100 bytes each.
const BATCH: usize = 4096;

/// Called as bands of rows finish, with how many are done and how many there are (from any
/// worker thread, in any order).
pub type ProgressFn<'a> = &'a (dyn Fn(u64, u64) + Sync);

/// Called as each band of `TILE` rows of the ray tracer's image is finished, with its first row
/// and its pixels (from any worker thread, in any order): the preview shows tiles as they land.
pub type BandFn<'a> = &'a (dyn Fn(u32, &[Vec3]) + Sync);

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
    /// Given each finished band of rows (`render` only; the sampled loop ignores it).
    pub bands: Option<BandFn<'a>>,
}

impl<'a> RenderOptions<'a> {
    /// A `width` x `height` render on `threads` workers (0: the current pool), with no progress
    /// bar, cancel flag or callbacks.
    pub fn new(width: u32, height: u32, threads: usize) -> Self {
        RenderOptions {
            width,
            height,
            threads,
            progress: false,
            cancel: None,
            report: None,
            bands: None,
        }
    }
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
            if let Some(band) = opts.bands {
                band(y0, pixels);
            }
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

/// Which part of a sampled render to do: a range of sample indices, under a seed, over the
/// whole image or a rectangle of it. Parts of one render done apart (other processes, other
/// machines) add up exactly to the whole (see `Accumulator`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleRange {
    /// The first sample index taken.
    pub first: u32,
    /// One past the last.
    pub end: u32,
    /// The seed every random number is keyed with.
    pub seed: u64,
    /// The pixels `x0..x1`, `y0..y1` only (`None`: the whole image).
    pub crop: Option<[u32; 4]>,
}

impl SampleRange {
    /// Samples `0..spp` of the whole image.
    pub fn all(spp: u32, seed: u64) -> Self {
        SampleRange {
            first: 0,
            end: spp,
            seed,
            crop: None,
        }
    }
}

/// Mixed into the seed for the lens's random numbers.
const LENS_STREAM: u64 = 0x1E45_0000_0000_0001;

/// Fixed-point sums of a pixel's samples: each sample's value is rounded to a multiple of
/// 2^-40 and added as an integer, so that sums are exact, the same whatever order or grouping
/// they are added in, and parts of a render merge into exactly the sums of the whole.
pub const FIXED_SCALE: f64 = (1u64 << 40) as f64;

/// Per pixel of a sampled render (or of the rectangle it covers): the fixed-point sums of its
/// samples and how many there were.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Accumulator {
    /// Width of the rectangle.
    pub width: u32,
    /// Height of the rectangle.
    pub height: u32,
    /// Channel sums, in units of 2^-40, row-major.
    pub sums: Vec<[i128; 3]>,
    /// Samples per pixel.
    pub counts: Vec<u32>,
}

impl Accumulator {
    /// Empty sums for a `width` x `height` rectangle, or `None` without the memory.
    pub fn try_new(width: u32, height: u32) -> Option<Self> {
        let n = width as usize * height as usize;
        let mut sums = Vec::new();
        sums.try_reserve_exact(n).ok()?;
        sums.resize(n, [0i128; 3]);
        let mut counts = Vec::new();
        counts.try_reserve_exact(n).ok()?;
        counts.resize(n, 0);
        Some(Accumulator {
            width,
            height,
            sums,
            counts,
        })
    }

    /// A sample's value as fixed point (non-finite values count as black).
    #[inline]
    pub fn fixed(v: Vec3) -> [i128; 3] {
        let v = if v.is_finite() { v } else { Vec3::ZERO };
        v.to_array().map(|c| {
            let x = f64::from(c) * FIXED_SCALE;
            if x.abs() < 9.0e18 {
                // `x.round()` (half away from zero) without its library call: the truncation
                // and the fraction it leaves are exact here. Branch-free: which way a
                // fraction falls is a coin toss for the branch predictor. (Integer shifts of
                // the mantissa instead, also exact, ran 1.05x slower at `maxdepth 0`.)
                let t = x as i64;
                let frac = x - t as f64;
                let r = t + i64::from(frac >= 0.5) - i64::from(frac <= -0.5);
                i128::from(r)
            } else {
                x.round().clamp(-1e36, 1e36) as i128
            }
        })
    }

    /// The sum of `fixed` over `values`, one sample at a time.
    #[inline(always)]
    pub fn fixed_sum_each(values: &[Vec3]) -> [i128; 3] {
        let mut total = [0i128; 3];
        for v in values {
            for (t, f) in total.iter_mut().zip(Accumulator::fixed(*v)) {
                *t += f;
            }
        }
        total
    }

    /// `fixed_sum_each`, the same integers added in another order. Where every
    /// channel is finite and below 2^11 in size (all but a few runs), four samples at a time
    /// in branch-free code, which becomes SIMD code where the caller enables it
    /// (`render::fixed_sums`): there `x = c · 2^40` is below 2^51, so adding 2^52 + 2^51
    /// rounds it to the nearest integer (ties to even) exactly and leaves that integer in the
    /// low bits, and the ties are then moved away from zero as `fixed` rounds them; runs of
    /// 1,024 samples keep the 64-bit sums below 2^61.
    #[inline(always)]
    pub fn fixed_sum(values: &[Vec3]) -> [i128; 3] {
        const MAGIC: f64 = 6_755_399_441_055_744.0;
        // (A comparison per channel, which a NaN fails; `max_element` would pass over it.)
        let small = values
            .iter()
            .all(|v| v.abs().cmplt(Vec3::splat(2048.0)).all());
        if !small {
            return Accumulator::fixed_sum_each(values);
        }
        let mut total = [0i128; 3];
        for block in values.chunks(1024) {
            let mut acc = [[0i64; 4]; 3];
            let mut quads = block.chunks_exact(4);
            for q in &mut quads {
                for (c, acc) in acc.iter_mut().enumerate() {
                    for (a, v) in acc.iter_mut().zip(q) {
                        let x = f64::from(v[c]) * FIXED_SCALE;
                        // The nearest integer, ties to even, and its 64 bits; then the ties
                        // moved away from zero (the remainder is exact: x is within ½ of it).
                        let y = x + MAGIC;
                        let near = y.to_bits() as i64 - MAGIC.to_bits() as i64;
                        let d = x - (y - MAGIC);
                        let up = i64::from(d == 0.5 && x > 0.0);
                        let down = i64::from(d == -0.5 && x < 0.0);
                        *a += near + up - down;
                    }
                }
            }
            let rest = Accumulator::fixed_sum_each(quads.remainder());
            for ((t, a), r) in total.iter_mut().zip(acc).zip(rest) {
                *t += i128::from(a.iter().sum::<i64>()) + r;
            }
        }
        total
    }

    /// Adds the sums of `part`, a rectangle whose top-left pixel is (`x0`, `y0`) here; it
    /// must lie inside.
    pub fn add(&mut self, part: &Accumulator, x0: u32, y0: u32) {
        let pw = part.width.max(1);
        for (k, (s, &n)) in part.sums.iter().zip(&part.counts).enumerate() {
            let (x, y) = (x0 + k as u32 % pw, y0 + k as u32 / pw);
            let i = (y * self.width + x) as usize;
            for (w, v) in self.sums[i].iter_mut().zip(s) {
                *w += v;
            }
            self.counts[i] += n;
        }
    }

    /// The image of the means, or `None` without the memory for it.
    pub fn to_film(&self, gamma: f32) -> Option<Film> {
        let mut film = Film::try_new(self.width, self.height)?;
        for (i, p) in film.pixels.iter_mut().enumerate() {
            *p = self.mean(i);
        }
        film.gamma = gamma;
        Some(film)
    }

    /// The mean of pixel `i`'s samples (black without any).
    #[inline]
    pub fn mean(&self, i: usize) -> Vec3 {
        let n = self.counts[i];
        if n == 0 {
            return Vec3::ZERO;
        }
        let d = FIXED_SCALE * f64::from(n);
        let s = self.sums[i];
        Vec3::new(
            (s[0] as f64 / d) as f32,
            (s[1] as f64 / d) as f32,
            (s[2] as f64 / d) as f32,
        )
    }
}

/// What a sampled render gives back.
pub struct SampledOutput {
    /// The image (each pixel the mean of its samples; outside a crop, black), the rays, and
    /// whether it was interrupted.
    pub output: RenderOutput,
    /// The sums the image was made from, over the rectangle rendered.
    pub accum: Accumulator,
}

/// Renders samples `range.first..range.end` of every pixel (of `range.crop`, if given) with a
/// sample integrator, in progressive passes over the image (1, 3, 12, 48, … samples a pass), so
/// that an interrupt after any pass, or inside one, leaves every pixel the mean of the samples
/// it got. Sample `i` of pixel `p` draws its numbers from (seed, p, i), `p` numbered over the
/// whole image, and sums are exact, so the image is the same bytes whatever the thread count
/// and however the render is split.
pub fn render_samples(
    scene: &Scene,
    integrator: &dyn SampleIntegrator,
    opts: &RenderOptions,
    range: SampleRange,
) -> Result<SampledOutput, RenderError> {
    let (w, h) = (opts.width, opts.height);
    let [x0, y0, x1, y1] = range.crop.unwrap_or([0, 0, w, h]);
    let (x1, y1) = (x1.min(w), y1.min(h));
    let (x0, y0) = (x0.min(x1), y0.min(y1));
    let mut film = Film::try_new(w, h).ok_or(RenderError::Memory(w, h))?;
    let mut accum = Accumulator::try_new(x1 - x0, y1 - y0).ok_or(RenderError::Memory(w, h))?;
    let rect = [x0, y0, x1, y1];
    let run = |accum: &mut Accumulator| sample_passes(scene, integrator, opts, range, rect, accum);
    let (counters, interrupted) = if opts.threads == 0 {
        run(&mut accum)
    } else {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(opts.threads)
            .build()?;
        pool.install(|| run(&mut accum))
    };
    for y in y0..y1 {
        for x in x0..x1 {
            let k = ((y - y0) * (x1 - x0) + (x - x0)) as usize;
            film.pixels[(y * w + x) as usize] = accum.mean(k);
        }
    }
    film.gamma = scene.settings.gamma;
    Ok(SampledOutput {
        output: RenderOutput {
            film,
            counters,
            interrupted,
        },
        accum,
    })
}

fn sample_passes(
    scene: &Scene,
    integrator: &dyn SampleIntegrator,
    opts: &RenderOptions,
    range: SampleRange,
    [x0, y0, x1, y1]: [u32; 4],
    accum: &mut Accumulator,
) -> (RayCounters, bool) {
    let (width, height) = (opts.width, opts.height);
    let cw = x1 - x0;
    if cw == 0 || y1 == y0 {
        return (RayCounters::default(), false);
    }
    let bands = u64::from((y1 - y0).div_ceil(TILE));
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
    let mut counters = RayCounters::default();
    let mut interrupted = false;
    let mut first = range.first;
    let mut pass = 1u32;
    let done = std::sync::atomic::AtomicU64::new(0);
    while first < range.end {
        let end = range.end.min(first.saturating_add(pass));
        bar.set_message(format!("samples {}..{} of {}", first, end, range.end));
        let results: Vec<(RayCounters, bool)> = accum
            .sums
            .par_chunks_mut((cw * TILE) as usize)
            .zip(accum.counts.par_chunks_mut((cw * TILE) as usize))
            .enumerate()
            .map(|(band, (sum, count))| {
                let by0 = y0 + band as u32 * TILE;
                let rows = (sum.len() / cw as usize) as u32;
                let mut c = RayCounters::default();
                if cancelled() {
                    return (c, false);
                }
                let (mut rays, mut samplers, mut target, mut values) =
                    (Vec::new(), Vec::new(), Vec::new(), Vec::new());
                // Where a pinhole camera's rays go through the image, made sixteen at a time.
                let pinhole = scene.camera.aperture <= 0.0;
                let mut at_xy: Vec<[f32; 2]> = Vec::new();
                // 4x4 pixel blocks, each sample index traced for the sixteen pixels together
                // (lanes past the rectangle's edge left out), taken tile by tile (16x16
                // pixels); their samples are traced in batches of `BATCH` or more, or what a
                // tile's end leaves (see `BATCH`).
                for &(bx, by, tile_end) in &tile_blocks(cw, rows) {
                    let mut lanes = 0u16;
                    let mut at = [(0u32, 0u32); 16];
                    for (l, a) in at.iter_mut().enumerate() {
                        let (x, y) = (bx + l as u32 % 4, by + l as u32 / 4);
                        *a = (x, y);
                        if x < cw && y < rows {
                            lanes |= 1 << l;
                        }
                    }
                    // Every sample of the pass for the block's pixels, pixel by pixel
                    // (so that once a pass has sixteen samples or more, a packet holds
                    // one pixel's, whose rays are the most alike), into the batch.
                    for (l, &(ax, ay)) in at.iter().enumerate() {
                        if lanes >> l & 1 == 0 {
                            continue;
                        }
                        let (x, y) = (x0 + ax, by0 + ay);
                        let pixel = u64::from(y) * u64::from(width) + u64::from(x);
                        let key = PixelKey::new(range.seed, pixel);
                        let offsets = PixelOffsets::of_key(key);
                        let mut places = [[0.0f32; 2]; 16];
                        // Sixteen samples' places at a time, in SIMD code, unless the pass
                        // has only a few (then one by one, the same numbers).
                        let few = end - first < FEW;
                        for i in first..end {
                            let lane = ((i - first) % 16) as usize;
                            let [ox, oy] = if few {
                                offsets.at(u64::from(i))
                            } else {
                                if lane == 0 {
                                    places = places16(scene.kernel, &offsets, i);
                                }
                                places[lane]
                            };
                            // The lens has its own numbers, apart from the integrator's.
                            let lens = if scene.camera.aperture > 0.0 {
                                Sampler::new(range.seed ^ LENS_STREAM, pixel, u64::from(i))
                                    .next_2d()
                            } else {
                                [0.0; 2]
                            };
                            if pinhole {
                                at_xy.push([x as f32 + ox, y as f32 + oy]);
                            } else {
                                rays.push(scene.camera.ray_lens(
                                    x as f32 + ox,
                                    y as f32 + oy,
                                    width,
                                    height,
                                    lens,
                                ));
                            }
                            samplers.push(key.sampler(u64::from(i)));
                            target.push((ay * cw + ax) as usize);
                        }
                    }
                    if pinhole {
                        scene
                            .camera
                            .pinhole_rays(scene.kernel, &at_xy, width, height, &mut rays);
                        at_xy.clear();
                    }
                    if rays.len() < BATCH && !tile_end {
                        continue;
                    }
                    values.clear();
                    values.resize(rays.len(), Vec3::ZERO);
                    integrator.sample_many(scene, &rays, &mut samplers, &mut values, &mut c);
                    // A pixel's samples come in a run: summed in registers, then added
                    // once (exact, integers; adding each into memory made every add wait
                    // on the one before through the store).
                    let mut i = 0;
                    while i < target.len() {
                        let k = target[i];
                        let n = target[i..].iter().take_while(|&&t| t == k).count();
                        let run = &values[i..i + n];
                        let acc = if n < FEW as usize {
                            Accumulator::fixed_sum_each(run)
                        } else {
                            fixed_sums(scene.kernel, run)
                        };
                        for (s, a) in sum[k].iter_mut().zip(acc) {
                            *s += a;
                        }
                        count[k] += n as u32;
                        i += n;
                    }
                    rays.clear();
                    samplers.clear();
                    target.clear();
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
        // Each pass takes three times the samples before it, so a pixel has 1, 4, 16, 64, …
        // after each: an interrupt inside a pass leaves bands at most four times apart, and
        // the big passes make big batches (doubling instead measured 1.03x slower on
        // cornellNEE, 1.04x on hw3/dragon).
        pass = (first - range.first).saturating_mul(3);
    }
    bar.finish_and_clear();
    (counters, interrupted)
}

/// The 4x4 pixel blocks of a `width` x `rows` rectangle, tile by tile (16x16 pixels, the
/// tiles row by row, a tile's blocks row by row): each block's top left corner, and whether
/// it is its tile's last.
fn tile_blocks(width: u32, rows: u32) -> Vec<(u32, u32, bool)> {
    let mut blocks = Vec::new();
    for ty in (0..rows).step_by(TILE as usize) {
        for tx in (0..width).step_by(TILE as usize) {
            for by in (ty..rows.min(ty + TILE)).step_by(4) {
                for bx in (tx..width.min(tx + TILE)).step_by(4) {
                    blocks.push((bx, by, false));
                }
            }
            if let Some(last) = blocks.last_mut() {
                last.2 = true;
            }
        }
    }
    blocks
}

/// Below this many samples of a pixel in a pass, its places and its sums are computed one
/// sample at a time, not in sixteen or four lanes (which the first passes, of 1 and 3, would
/// mostly leave empty).
const FEW: u32 = 4;

/// `Accumulator::fixed_sum(values)` in `kernel`'s SIMD instructions (the same integers).
fn fixed_sums(kernel: Kernel, values: &[Vec3]) -> [i128; 3] {
    run_lanes(kernel, FixedSums(values))
}

struct FixedSums<'a>(&'a [Vec3]);

impl LaneFn for FixedSums<'_> {
    type Out = [i128; 3];

    #[inline(always)]
    fn call<L: Lanes>(self, _: L::Cpu) -> [i128; 3] {
        Accumulator::fixed_sum(self.0)
    }
}

/// `offsets.at16(first)` in the scene's SIMD instructions (the same numbers).
fn places16(kernel: Kernel, offsets: &PixelOffsets, first: u32) -> [[f32; 2]; 16] {
    run_lanes(kernel, Places(offsets, first))
}

struct Places<'a>(&'a PixelOffsets, u32);

impl LaneFn for Places<'_> {
    type Out = [[f32; 2]; 16];

    #[inline(always)]
    fn call<L: Lanes>(self, _: L::Cpu) -> [[f32; 2]; 16] {
        self.0.at16(self.1)
    }
}

/// Whether `render_scene` renders `scene` in sample passes (a Monte Carlo integrator, more than
/// one sample a pixel, or a lens), rather than in tiles with the ray tracer: interrupted, a
/// sampled render gives each pixel the mean of the samples it got, a tiled one lacks the tiles
/// not yet finished.
pub fn is_sampled(scene: &Scene) -> bool {
    let s = &scene.settings;
    s.integrator != crate::settings::IntegratorKind::Raytracer
        || s.spp != 1
        || scene.camera.aperture != 0.0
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
    if !is_sampled(scene) {
        return render(scene, &whitted, opts);
    }
    let integrator = crate::integrators::for_scene(scene, whitted);
    render_samples(
        scene,
        integrator.as_ref(),
        opts,
        SampleRange::all(s.spp, s.seed),
    )
    .map(|s| s.output)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The places of sixteen samples at once are `PixelOffsets::at`'s bits, with every
    /// kernel: from sample 0 (the centre), across the first power-of-two blocks, at an odd
    /// start, and up to the last 32-bit index.
    #[test]
    fn places_in_lanes_are_the_offsets_bits() {
        for kernel in Kernel::available() {
            for (seed, pixel) in [(0, 0), (3, 12345), (u64::MAX, 7)] {
                let offsets = PixelOffsets::new(seed, pixel);
                for first in [0, 1, 16, 37, 1000, u32::MAX - 15] {
                    let got = places16(kernel, &offsets, first);
                    for (l, g) in got.iter().enumerate() {
                        let want = offsets.at(u64::from(first) + l as u64);
                        assert_eq!(
                            g.map(f32::to_bits),
                            want.map(f32::to_bits),
                            "{kernel:?} {first}+{l}"
                        );
                    }
                }
            }
        }
    }

    /// The sum of a run of samples in SIMD code is the sum of their `fixed` values, with every
    /// kernel: runs of every length to past a block of 1,024, of values near the 2^11 edge of
    /// the fast path and beyond it, exact halves of the fixed-point unit, and non-finite
    /// samples (black).
    #[test]
    fn fixed_sums_in_lanes_are_the_sums_of_fixed() {
        let mut rng = crate::sampling::Rng::new(11);
        let unit = 1.0 / FIXED_SCALE as f32;
        for kernel in Kernel::available() {
            for round in 0..400 {
                let n = match round % 5 {
                    0 => round % 9,
                    4 => 1020 + round % 13,
                    _ => round % 70,
                };
                let values: Vec<Vec3> = (0..n)
                    .map(|k| {
                        // Each channel its own kind of value (a NaN beside finite ones).
                        let c = |g: &mut crate::sampling::Rng| match (round
                            + k
                            + g.next_u64() as usize % 3)
                            % 11
                        {
                            0 => (g.uniform() - 0.5) * 4100.0,
                            1 => 2047.999 * if g.uniform() < 0.5 { -1.0 } else { 1.0 },
                            2 => {
                                let half = (g.next_u64() % 1000) as f32 * unit + unit * 0.5;
                                if g.uniform() < 0.5 { -half } else { half }
                            }
                            3 if round % 7 == 0 => f32::NAN,
                            4 if round % 13 == 0 => f32::INFINITY,
                            5 => f32::from_bits(g.next_u64() as u32 & 0x3FFF_FFFF),
                            _ => (g.uniform() - 0.2) * 30.0,
                        };
                        Vec3::new(c(&mut rng), c(&mut rng), c(&mut rng))
                    })
                    .collect();
                let mut want = [0i128; 3];
                for v in &values {
                    for (w, f) in want.iter_mut().zip(Accumulator::fixed(*v)) {
                        *w += f;
                    }
                }
                assert_eq!(
                    fixed_sums(kernel, &values),
                    want,
                    "{kernel:?} round {round}"
                );
            }
        }
    }

    /// `Accumulator::fixed` rounds exactly as `f64::round` (half away from zero), at exact
    /// halves, around zero, and at every scale up to the clamp.
    #[test]
    fn fixed_point_rounds_as_round_does() {
        let reference = |c: f32| (f64::from(c) * FIXED_SCALE).round().clamp(-1e36, 1e36) as i128;
        let mut values = vec![0.0f32, -0.0, 1.0, -1.0, 0.3, -0.3, 1e30, -1e30, 3e38];
        for k in 0..2000 {
            let half = (k as f32 + 0.5) / FIXED_SCALE as f32;
            values.extend([half, -half, half * 1.000_001, -half * 0.999_999]);
            values.push((k as f32 * 0.7319).exp() * if k % 2 == 0 { 1.0 } else { -1.0 });
        }
        // Every exponent, subnormals included, with random mantissas and signs.
        let mut rng = crate::sampling::Rng::new(7);
        for _ in 0..200_000 {
            values.push(f32::from_bits(rng.next_u64() as u32));
        }
        values.extend([
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            f32::from_bits(1),
            4194303.5,
            4194304.0,
            -4194304.0,
            8388607.0,
            2.0f32.powi(-41),
            2.0f32.powi(-40),
        ]);
        for c in values.into_iter().filter(|c| c.is_finite()) {
            let got = Accumulator::fixed(Vec3::splat(c))[0];
            assert_eq!(got, reference(c), "{c:e}");
        }
    }

    /// Every 4x4 block of a rectangle comes once, its tile's blocks together (row by row,
    /// then the next tile), and exactly the last block of each tile says so: rectangles whose
    /// sides are multiples of a tile, of a block, and neither (a crop's edges).
    #[test]
    fn tile_blocks_cover_each_block_once_tile_by_tile() {
        for (w, h) in [(32, 16), (40, 16), (7, 5), (1, 1), (37, 16), (16, 3)] {
            let blocks = tile_blocks(w, h);
            let mut seen: Vec<(u32, u32)> = blocks.iter().map(|&(x, y, _)| (x, y)).collect();
            seen.sort_unstable();
            let mut want: Vec<(u32, u32)> = (0..h.div_ceil(4))
                .flat_map(|y| (0..w.div_ceil(4)).map(move |x| (4 * x, 4 * y)))
                .collect();
            want.sort_unstable();
            assert_eq!(seen, want, "{w}x{h}");
            let tile = |&(x, y, _): &(u32, u32, bool)| (y / TILE, x / TILE);
            for pair in blocks.windows(2) {
                // Tiles in order, and a tile's end exactly where the next tile starts.
                assert!(tile(&pair[0]) <= tile(&pair[1]), "{w}x{h}: {pair:?}");
                assert_eq!(
                    pair[0].2,
                    tile(&pair[0]) != tile(&pair[1]),
                    "{w}x{h}: {pair:?}"
                );
                if tile(&pair[0]) == tile(&pair[1]) {
                    assert!((pair[0].1, pair[0].0) < (pair[1].1, pair[1].0), "{pair:?}");
                }
            }
            assert!(blocks.last().is_some_and(|b| b.2), "{w}x{h}");
        }
    }
}

//! The render loop: the image is cut into tiles that rayon's workers take in any order; each
//! tile's pixels depend only on the scene and the pixel position, so the image is the same
//! bytes whatever the thread count. A cancel flag stops the workers between rows.

use crate::film::Film;
use crate::integrators::{Integrator, RayCounters};
use crate::scene::Scene;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

pub const TILE: u32 = 16;

#[derive(Clone, Copy, Debug)]
pub struct RenderOptions<'a> {
    pub width: u32,
    pub height: u32,
    /// Worker threads; 0 means the current rayon pool (by default one thread per core).
    pub threads: usize,
    /// Draw a progress bar with an ETA on stderr.
    pub progress: bool,
    /// When set by another thread (a signal handler), workers stop and the rest stays black.
    pub cancel: Option<&'a AtomicBool>,
}

#[derive(Clone, Debug)]
pub struct RenderOutput {
    pub film: Film,
    pub counters: RayCounters,
    /// True when the cancel flag stopped the render before every pixel was done.
    pub interrupted: bool,
}

struct TileResult {
    x0: u32,
    y0: u32,
    w: u32,
    h: u32,
    pixels: Vec<crate::math::Vec3>,
    counters: RayCounters,
    complete: bool,
}

/// Renders the whole image.
pub fn render(
    scene: &Scene,
    integrator: &dyn Integrator,
    opts: &RenderOptions,
) -> Result<RenderOutput, rayon::ThreadPoolBuildError> {
    if opts.threads == 0 {
        return Ok(render_in_pool(scene, integrator, opts));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()?;
    Ok(pool.install(|| render_in_pool(scene, integrator, opts)))
}

fn render_in_pool(
    scene: &Scene,
    integrator: &dyn Integrator,
    opts: &RenderOptions,
) -> RenderOutput {
    let (width, height) = (opts.width, opts.height);
    let tiles_x = width.div_ceil(TILE);
    let tiles_y = height.div_ceil(TILE);
    let count = tiles_x as u64 * tiles_y as u64;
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
    let results: Vec<TileResult> = (0..count)
        .into_par_iter()
        .map(|t| {
            let x0 = (t % tiles_x as u64) as u32 * TILE;
            let y0 = (t / tiles_x as u64) as u32 * TILE;
            let w = TILE.min(width - x0);
            let h = TILE.min(height - y0);
            let mut pixels = vec![crate::math::Vec3::ZERO; (w * h) as usize];
            let mut counters = RayCounters::default();
            let mut complete = true;
            for dy in 0..h {
                if cancelled() {
                    complete = false;
                    break;
                }
                for dx in 0..w {
                    let (x, y) = (x0 + dx, y0 + dy);
                    let ray = scene
                        .camera
                        .ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
                    pixels[(dy * w + dx) as usize] =
                        integrator.radiance(scene, &ray, &mut counters);
                }
            }
            if complete {
                bar.inc(1);
            }
            TileResult {
                x0,
                y0,
                w,
                h,
                pixels,
                counters,
                complete,
            }
        })
        .collect();
    bar.finish_and_clear();
    let mut film = Film::new(width, height);
    let mut counters = RayCounters::default();
    let mut interrupted = false;
    for r in results {
        counters.add(&r.counters);
        interrupted |= !r.complete;
        for dy in 0..r.h {
            let row = ((r.y0 + dy) * width + r.x0) as usize;
            film.pixels[row..row + r.w as usize]
                .copy_from_slice(&r.pixels[(dy * r.w) as usize..((dy + 1) * r.w) as usize]);
        }
    }
    RenderOutput {
        film,
        counters,
        interrupted,
    }
}

//! The render loop: the image is cut into bands of tile rows that rayon's workers take in any
//! order and fill in place, tile by tile; each pixel depends only on the scene and its position,
//! so the image is the same bytes whatever the thread count. A cancel flag stops the workers
//! between rows; what was not reached stays black.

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
    let mut film = Film::new(width, height);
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
            for x0 in (0..width).step_by(TILE as usize) {
                for dy in 0..h {
                    if cancelled() {
                        return (counters, false);
                    }
                    let y = y0 + dy;
                    for x in x0..(x0 + TILE).min(width) {
                        let ray = scene
                            .camera
                            .ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
                        pixels[(dy * width + x) as usize] =
                            integrator.radiance(scene, &ray, &mut counters);
                    }
                }
            }
            bar.inc(1);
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

//! The live preview's logic, kept apart from any window so that it is tested headless: the
//! stages a view is refined in, rendering one stage into the running image, scaling frames to
//! the window, moving the camera with the mouse, and the `camera` line of the current view.
//!
//! A view is refined in stages. The Whitted ray tracer renders the whole image at an eighth, a
//! quarter, a half and then all of each dimension; the Monte Carlo integrators render one
//! sample a pixel at a quarter of each dimension, then the full image in passes of 1, 1, 2, 4,
//! … samples whose sums are added up exactly, so the last frame of a view the scene's own
//! camera shows is the same bytes as `glint render` writes.

use crate::camera::Camera;
use crate::film::Film;
use crate::integrators::{RayCounters, Whitted, for_scene};
use crate::math::Vec3;
use crate::render::{Accumulator, RenderError, RenderOptions, render_samples, render_scene};
use crate::render::{BandFn, SampleRange};
use crate::scene::Scene;
use crate::settings::IntegratorKind;
use std::sync::atomic::AtomicBool;

pub mod overlay;

/// One step of refining a view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The whole image at 1/`n` of each dimension, one sample a pixel (a coarse look).
    Coarse(u32),
    /// Samples `first..end` of every pixel at the full size, added to those before.
    Samples {
        /// The first sample index.
        first: u32,
        /// One past the last.
        end: u32,
    },
}

/// The stages that refine a view of `scene`, coarse to final; with `low_res`, only the coarse
/// ones (the preview's low-resolution mode, and what it shows while the camera moves).
pub fn stages(scene: &Scene, low_res: bool) -> Vec<Stage> {
    let mut out = Vec::new();
    let sampled = scene.settings.integrator.is_monte_carlo()
        || scene.settings.spp > 1
        || scene.camera.aperture > 0.0;
    let coarse: &[u32] = if sampled { &[4] } else { &[8, 4, 2] };
    for &n in coarse {
        if scene.width / n >= 1 && scene.height / n >= 1 {
            out.push(Stage::Coarse(n));
        }
    }
    if low_res {
        if out.is_empty() {
            out.push(Stage::Coarse(1));
        }
        return out;
    }
    if !sampled {
        out.push(Stage::Coarse(1));
        return out;
    }
    let spp = scene.settings.spp.max(1);
    let (mut first, mut pass) = (0u32, 1u32);
    while first < spp {
        let end = first.saturating_add(pass).min(spp);
        out.push(Stage::Samples { first, end });
        if end > 1 {
            pass = pass.saturating_mul(2);
        }
        first = end;
    }
    out
}

/// A frame of the preview: an image (at the stage's size, not the window's) and what it took.
pub struct Frame {
    /// The image so far.
    pub film: Film,
    /// Samples a pixel in it (1 for the ray tracer and for coarse stages).
    pub spp: u32,
    /// Rays traced for this stage.
    pub counters: RayCounters,
    /// Whether this is the view's last stage.
    pub last: bool,
    /// Whether the cancel flag stopped the stage (the frame is then incomplete).
    pub interrupted: bool,
}

/// Renders the stages of a view one after another, keeping the sums of the sampled ones.
pub struct Refiner {
    stages: Vec<Stage>,
    next: usize,
    accum: Option<Accumulator>,
}

impl Refiner {
    /// Stages of a view of `scene` (see `stages`).
    pub fn new(scene: &Scene, low_res: bool) -> Self {
        Refiner {
            stages: stages(scene, low_res),
            next: 0,
            accum: None,
        }
    }

    /// Whether every stage is done.
    pub fn done(&self) -> bool {
        self.next >= self.stages.len()
    }

    /// Renders the next stage and returns the frame it gives (`None` when every stage is done).
    /// A stage stopped by `cancel` is not counted as done. The ray tracer's full-size stage
    /// hands each band of rows to `bands` as it finishes, so a window can show tiles landing.
    pub fn step(
        &mut self,
        scene: &Scene,
        threads: usize,
        cancel: Option<&AtomicBool>,
        bands: Option<BandFn>,
    ) -> Option<Result<Frame, RenderError>> {
        let stage = *self.stages.get(self.next)?;
        let last = self.next + 1 == self.stages.len();
        Some(
            self.render_stage(scene, stage, threads, cancel, bands)
                .map(|mut f| {
                    if !f.interrupted {
                        self.next += 1;
                    }
                    f.last = last && !f.interrupted;
                    f
                }),
        )
    }

    fn render_stage(
        &mut self,
        scene: &Scene,
        stage: Stage,
        threads: usize,
        cancel: Option<&AtomicBool>,
        bands: Option<BandFn>,
    ) -> Result<Frame, RenderError> {
        let mut opts = RenderOptions {
            cancel,
            ..RenderOptions::new(scene.width, scene.height, threads)
        };
        match stage {
            Stage::Coarse(n) => {
                opts.width = (scene.width / n).max(1);
                opts.height = (scene.height / n).max(1);
                let out = if n == 1 {
                    opts.bands = bands;
                    render_scene(scene, Whitted::default(), &opts)?
                } else {
                    // One sample a pixel, through the pixel's centre where the integrator is
                    // the ray tracer.
                    let integrator = for_scene(scene, Whitted::default());
                    let range = SampleRange::all(1, scene.settings.seed);
                    render_samples(scene, integrator.as_ref(), &opts, range)?.output
                };
                Ok(Frame {
                    film: out.film,
                    spp: 1,
                    counters: out.counters,
                    last: false,
                    interrupted: out.interrupted,
                })
            }
            Stage::Samples { first, end } => {
                let integrator = for_scene(scene, Whitted::default());
                let range = SampleRange {
                    first,
                    end,
                    seed: scene.settings.seed,
                    crop: None,
                };
                let part = render_samples(scene, integrator.as_ref(), &opts, range)?;
                if part.output.interrupted {
                    // Keep the sums of complete passes only.
                    return Ok(Frame {
                        film: part.output.film,
                        spp: end,
                        counters: part.output.counters,
                        last: false,
                        interrupted: true,
                    });
                }
                let accum = match self.accum.take() {
                    None => part.accum,
                    Some(mut a) => {
                        a.add(&part.accum, 0, 0);
                        a
                    }
                };
                let film = accum
                    .to_film(scene.settings.gamma)
                    .ok_or(RenderError::Memory(scene.width, scene.height))?;
                self.accum = Some(accum);
                Ok(Frame {
                    film,
                    spp: end,
                    counters: part.output.counters,
                    last: false,
                    interrupted: false,
                })
            }
        }
    }
}

/// The image scaled to `width` x `height` (nearest pixel, keeping its aspect, centred on
/// black) as 0RGB words, the layout windows take.
pub fn to_window(film: &Film, width: usize, height: usize) -> Vec<u32> {
    let mut out = vec![0u32; width * height];
    if film.width == 0 || film.height == 0 || width == 0 || height == 0 {
        return out;
    }
    let rgb = film.try_to_rgb8().unwrap_or_default();
    let (fw, fh) = (film.width as usize, film.height as usize);
    // The largest size of the image's aspect that fits.
    let (dw, dh) = if width * fh <= height * fw {
        (width, (width * fh / fw).max(1))
    } else {
        ((height * fw / fh).max(1), height)
    };
    let (ox, oy) = ((width - dw) / 2, (height - dh) / 2);
    for y in 0..dh {
        let sy = y * fh / dh;
        for x in 0..dw {
            let sx = x * fw / dw;
            let k = (sy * fw + sx) * 3;
            if let Some(p) = rgb.get(k..k + 3) {
                out[(oy + y) * width + ox + x] =
                    (u32::from(p[0]) << 16) | (u32::from(p[1]) << 8) | u32::from(p[2]);
            }
        }
    }
    out
}

/// Where the camera orbits about and how far it is (the scene's `camera` line's target, kept
/// by the preview as the camera moves).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The camera.
    pub camera: Camera,
    /// The point orbited about and looked at.
    pub target: Vec3,
}

impl View {
    /// The view of a camera looking at a point `distance` ahead.
    pub fn new(camera: Camera, distance: f32) -> Self {
        let d = if distance.is_finite() && distance > 0.0 {
            distance
        } else {
            1.0
        };
        View {
            camera,
            target: camera.eye - camera.w * d,
        }
    }

    fn rebuild(&self, eye: Vec3, target: Vec3, up: Vec3) -> Option<View> {
        let fovy = 2.0 * self.camera.tan_half_fovy.atan().to_degrees();
        let mut camera = Camera::look_at(eye, target, up, fovy).ok()?;
        camera.aperture = self.camera.aperture;
        camera.focus = self.camera.focus;
        Some(View { camera, target })
    }

    /// Turned about the target by `yaw` radians around the camera's up and `pitch` around its
    /// right (a mouse drag); unchanged where that would look straight along up.
    pub fn orbit(&self, yaw: f32, pitch: f32) -> View {
        let c = &self.camera;
        let arm = c.eye - self.target;
        let rot = glam::Quat::from_axis_angle(c.v, -yaw) * glam::Quat::from_axis_angle(c.u, -pitch);
        let eye = self.target + rot * arm;
        let up = rot * c.v;
        self.rebuild(eye, self.target, up).unwrap_or(*self)
    }

    /// Moved sideways and up by fractions of the distance to the target (a right drag).
    pub fn pan(&self, right: f32, up: f32) -> View {
        let c = &self.camera;
        let d = (c.eye - self.target).length();
        let shift = (c.u * right + c.v * up) * d;
        self.rebuild(c.eye + shift, self.target + shift, c.v)
            .unwrap_or(*self)
    }

    /// Moved toward the target by `factor` of the distance (the wheel); never onto it.
    pub fn zoom(&self, factor: f32) -> View {
        let c = &self.camera;
        let f = factor.clamp(-4.0, 0.9);
        let eye = self.target + (c.eye - self.target) * (1.0 - f);
        self.rebuild(eye, self.target, c.v).unwrap_or(*self)
    }

    /// The scene file's `camera` line for this view.
    pub fn camera_line(&self) -> String {
        let c = &self.camera;
        let fovy = 2.0 * c.tan_half_fovy.atan().to_degrees();
        let (e, t, u) = (c.eye, self.target, c.v);
        format!(
            "camera {} {} {} {} {} {} {} {} {} {}",
            e.x, e.y, e.z, t.x, t.y, t.z, u.x, u.y, u.z, fovy
        )
    }
}

/// The window's title for a frame: the scene, the samples a pixel (of the scene's), rays a
/// second and the time left.
pub fn title(name: &str, frame: &Frame, target_spp: u32, seconds: f64, eta: Option<f64>) -> String {
    let mrays = frame.counters.total() as f64 / seconds.max(1e-9) / 1e6;
    let state = if frame.last {
        "done".to_string()
    } else {
        match eta {
            Some(s) => format!("ETA {s:.1} s"),
            None => "refining".to_string(),
        }
    };
    format!(
        "glint: {name} · {}x{} · {}/{} spp · {mrays:.1} Mrays/s · {state}",
        frame.film.width, frame.film.height, frame.spp, target_spp
    )
}

/// The preview's overlay (`overlay::draw`) for a window whose title is `title` (as `title`
/// makes it, or the tiles' progress): the scene's name, the title's figures, the integrator
/// and the keys.
pub fn overlay_lines(title: &str, integrator: IntegratorKind, low_res: bool) -> Vec<String> {
    let title = title.strip_prefix("glint: ").unwrap_or(title);
    let mut parts = title.split(" \u{b7} ");
    let name = parts.next().unwrap_or_default().to_string();
    let figures: Vec<&str> = parts.collect();
    let mode = if low_res { "  (low resolution)" } else { "" };
    vec![
        name,
        figures.join("  "),
        format!("integrator {}{mode}", integrator.name()),
        "drag: orbit  right drag: pan  wheel: zoom".to_string(),
        "S save  C camera  L low res  I integrator  R reset  H overlay  Q quit".to_string(),
    ]
}

/// The files a view's scene was loaded from (the scene file and `Loaded::inputs`), each with
/// its modification time when it was loaded (`None` where it could not be read): the preview
/// reloads when any of them has another, so that an edited texture or mesh shows as an
/// edited scene does, and a missing one that appears is read.
#[derive(Clone, Debug, PartialEq)]
pub struct Watched(Vec<(std::path::PathBuf, Option<std::time::SystemTime>)>);

impl Watched {
    /// `files` as they are now.
    pub fn new(files: impl IntoIterator<Item = std::path::PathBuf>) -> Watched {
        Watched(
            files
                .into_iter()
                .map(|f| {
                    let t = modified(&f);
                    (f, t)
                })
                .collect(),
        )
    }

    /// The first of the files that has been changed, removed or made since `new`, if any.
    pub fn changed(&self) -> Option<&std::path::Path> {
        self.0
            .iter()
            .find(|(f, t)| modified(f) != *t)
            .map(|(f, _)| f.as_path())
    }

    /// The files watched.
    pub fn files(&self) -> impl Iterator<Item = &std::path::Path> {
        self.0.iter().map(|(f, _)| f.as_path())
    }
}

/// A file's modification time, where it can be read.
fn modified(path: &std::path::Path) -> Option<std::time::SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// An integrator's next one in the order the preview's key cycles through.
pub fn next_integrator(kind: IntegratorKind) -> IntegratorKind {
    match kind {
        IntegratorKind::Raytracer => IntegratorKind::Direct,
        IntegratorKind::Direct => IntegratorKind::PathTracer,
        IntegratorKind::PathTracer => IntegratorKind::AnalyticDirect,
        IntegratorKind::AnalyticDirect => IntegratorKind::Raytracer,
    }
}

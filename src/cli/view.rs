//! `glint view SCENE`: a live preview window. The image refines while it renders (coarse
//! frames, then the ray tracer's tiles as they finish, or more samples a pixel for the Monte
//! Carlo integrators), with the samples a pixel, rays a second and the time left in the title.
//!
//! Mouse: left drag orbits about the point looked at, right drag pans, the wheel zooms; while
//! the camera moves only coarse frames are rendered, and the view refines once it is still.
//! Keys: `S` saves the current image (the scene's `output`, or SCENE.png), `C` prints the
//! `camera` line of the current view, `L` toggles the low-resolution mode, `I` cycles the
//! integrator, `R` returns to the scene's camera, `H` shows or hides the overlay (the title's
//! figures, the integrator and the keys, drawn over the image), `Q` or Escape closes. The
//! scene is reloaded when its file changes, or a texture or OBJ file it reads (`Watched`); a
//! scene with errors prints them and the last good image stays.
//!
//! The rendering runs on a worker thread that owns the scene; the window's thread only draws
//! frames and turns input into views. The logic is in `glint::preview`, tested without a window.

use super::SceneArgs;
use super::console::{errln, outln};
use super::render::load_tracking;
use glint::Scene;
use glint::film::Film;
use glint::preview::{Frame, Refiner, View, next_integrator, overlay, overlay_lines, title};
use glint::preview::{Watched, to_window};
use minifb::{Key, KeyRepeat, MouseButton, MouseMode, Window, WindowOptions};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

/// `view`'s arguments.
#[derive(clap::Args, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Worker threads for rendering (default: all cores but one, so the window stays smooth).
    #[arg(short, long)]
    pub threads: Option<std::num::NonZeroUsize>,
}

/// What the window asks of the worker.
enum Job {
    /// Render this view (coarse only when `low_res`).
    View(View, bool),
    /// A new scene (reloaded from disk), from its own camera.
    Scene(Box<Scene>, bool),
    /// Render with another integrator.
    Integrator(glint::settings::IntegratorKind, bool),
    /// Stop.
    Quit,
}

/// What the worker sends back, in order: finished bands of rows of the ray tracer's full-size
/// stage, and whole frames.
enum Update {
    /// The first row of a band and its pixels (the image's full width).
    Band(u32, Vec<glint::math::Vec3>),
    /// A stage's frame.
    Frame(Shown),
}

/// A frame and the seconds its stage took.
struct Shown {
    frame: Frame,
    seconds: f64,
    target_spp: u32,
    stage_eta: Option<f64>,
}

fn worker(
    mut scene: Scene,
    threads: usize,
    jobs: mpsc::Receiver<Job>,
    frames: mpsc::Sender<Update>,
    cancel: Arc<AtomicBool>,
) {
    let mut refiner = Refiner::new(&scene, false);
    // What the load let go (the file's text, its commands, the build's scratch) is not kept
    // mapped while the window is open (`huge_pages::release_kept`).
    glint::huge_pages::release_kept();
    let mut view_started = Instant::now();
    loop {
        // Take every waiting job (the newest view wins); wait for one when there is nothing to do.
        let mut next = if refiner.done() {
            match jobs.recv() {
                Ok(j) => Some(j),
                Err(_) => return,
            }
        } else {
            None
        };
        loop {
            if let Some(job) = next.take() {
                match job {
                    Job::Quit => return,
                    Job::View(v, low) => {
                        scene.camera = v.camera;
                        refiner = Refiner::new(&scene, low);
                    }
                    Job::Scene(s, low) => {
                        scene = *s;
                        refiner = Refiner::new(&scene, low);
                        // The scene replaced is gone: its big blocks go back to the system
                        // rather than staying mapped, kept for a load that may never come.
                        glint::huge_pages::release_kept();
                    }
                    Job::Integrator(k, low) => {
                        scene.settings.integrator = k;
                        refiner = Refiner::new(&scene, low);
                    }
                }
                view_started = Instant::now();
            }
            match jobs.try_recv() {
                Ok(j) => next = Some(j),
                Err(mpsc::TryRecvError::Empty) => break,
                Err(mpsc::TryRecvError::Disconnected) => return,
            }
        }
        cancel.store(false, Ordering::SeqCst);
        let t = Instant::now();
        let band_tx = frames.clone();
        let band = move |y0: u32, px: &[glint::math::Vec3]| {
            let _ = band_tx.send(Update::Band(y0, px.to_vec()));
        };
        let Some(result) = refiner.step(&scene, threads, Some(&cancel), Some(&band)) else {
            continue;
        };
        match result {
            Ok(frame) if !frame.interrupted => {
                let seconds = t.elapsed().as_secs_f64();
                // Passes double, so what is left takes about as long as what was done.
                let stage_eta =
                    (!frame.last && frame.spp > 1).then(|| view_started.elapsed().as_secs_f64());
                let shown = Shown {
                    frame,
                    seconds,
                    target_spp: scene.settings.spp.max(1),
                    stage_eta,
                };
                if frames.send(Update::Frame(shown)).is_err() {
                    return;
                }
            }
            Ok(_) => {}
            Err(e) => {
                errln!("glint: error: {e}");
                return;
            }
        }
    }
}

/// Runs the preview; exits 2 when no window can be opened.
pub fn view(args: &ViewArgs) -> ExitCode {
    let threads = args.threads.map_or_else(
        || {
            std::thread::available_parallelism()
                .map_or(1, |n| n.get().saturating_sub(1))
                .max(1)
        },
        |n| n.get(),
    );
    if glint::is_stdin(&args.scene.scene) {
        errln!(
            "glint: error: the preview reads its scene from a file, which it reloads when it changes: it cannot take the standard input ('-')"
        );
        return ExitCode::from(2);
    }
    let mut inputs = Vec::new();
    let l = match load_tracking(&args.scene, None, false, false, &mut inputs) {
        Ok(l) => l,
        Err(code) => return code,
    };
    let scene = l.scene;
    let path = args.scene.scene.clone();
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let out_path = match &scene.output {
        Some(o) => PathBuf::from(o),
        None => PathBuf::from(format!(
            "{}.png",
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "glint".into())
        )),
    };
    // The window: the image's size, shrunk to fit a laptop screen or grown by a whole factor
    // to at least 480 pixels on its longer side (a tiny image is shown in big pixels).
    let (w, h) = (scene.width as usize, scene.height as usize);
    let shrink = (w.div_ceil(1600)).max(h.div_ceil(1000)).max(1);
    let grow = if shrink == 1 {
        (480 / w.max(h)).max(1)
    } else {
        1
    };
    let (ww, wh) = ((w * grow / shrink).max(1), (h * grow / shrink).max(1));
    let options = WindowOptions {
        resize: true,
        ..WindowOptions::default()
    };
    let mut window = match std::panic::catch_unwind(|| {
        Window::new(&format!("glint: {name}"), ww, wh, options)
    }) {
        Ok(Ok(win)) => win,
        Ok(Err(e)) => {
            errln!(
                "glint: error: cannot open a window ({e}); is there a display? (DISPLAY or WAYLAND_DISPLAY). `glint render` needs none"
            );
            return ExitCode::from(2);
        }
        Err(_) => {
            errln!(
                "glint: error: cannot open a window: there is no display. `glint render` needs none"
            );
            return ExitCode::from(2);
        }
    };
    window.set_target_fps(60);
    if !args.scene.quiet {
        outln!("glint view: H shows the figures and the keys over the image");
    }

    let home = View::new(scene.camera, scene.camera.focus.max(1.0));
    let home = guess_target(&scene, home);
    let mut view = home;
    let mut integrator = scene.settings.integrator;
    let mut low_res = false;
    let cancel = Arc::new(AtomicBool::new(false));
    let (job_tx, job_rx) = mpsc::channel::<Job>();
    let (frame_tx, frame_rx) = mpsc::channel::<Update>();
    let worker_cancel = cancel.clone();
    let handle =
        std::thread::spawn(move || worker(scene, threads, job_rx, frame_tx, worker_cancel));
    let send = |job: Job| {
        cancel.store(true, Ordering::SeqCst);
        let _ = job_tx.send(job);
    };

    let mut buffer = vec![0u32; ww * wh];
    let mut current: Option<Frame> = None;
    let mut tiles: Option<Film> = None;
    let mut band_clock: Option<Instant> = None;
    let mut rows_done = 0usize;
    let full = (w as u32, h as u32);
    let mut last_drag: Option<(f32, f32, MouseButton)> = None;
    let mut moved = false;
    // The scene's files as they were loaded: a change to any reloads it.
    let watch = |inputs: &mut Vec<PathBuf>| {
        Watched::new(std::iter::once(path.clone()).chain(inputs.drain(..)))
    };
    let mut watched = watch(&mut inputs);
    let mut last_poll = Instant::now();
    let mut size = (ww, wh);
    // The overlay (`H`), and the title it shows.
    let mut show_overlay = false;
    let mut status = format!("glint: {name}");
    // The overlay changed: the buffer is drawn again.
    let mut redraw = false;
    while window.is_open() && !window.is_key_down(Key::Escape) && !window.is_key_down(Key::Q) {
        // Frames from the worker: the newest is shown.
        let mut fresh = std::mem::take(&mut redraw);
        while let Ok(update) = frame_rx.try_recv() {
            let shown = match update {
                Update::Frame(shown) => shown,
                Update::Band(y0, pixels) => {
                    // Tiles land on the coarse frame, scaled up to the full size.
                    let tiles = tiles.get_or_insert_with(|| upscaled(current.as_ref(), full));
                    let start = (y0 as usize * full.0 as usize).min(tiles.pixels.len());
                    let end = (start + pixels.len()).min(tiles.pixels.len());
                    tiles.pixels[start..end].copy_from_slice(&pixels[..end - start]);
                    fresh = true;
                    // Progress of the tiles, and the time left at their pace so far.
                    let since = *band_clock.get_or_insert_with(Instant::now);
                    rows_done += pixels.len() / full.0.max(1) as usize;
                    let frac = rows_done as f64 / f64::from(full.1.max(1));
                    let eta = since.elapsed().as_secs_f64() * (1.0 - frac) / frac.max(1e-9);
                    status = format!(
                        "glint: {name} · {}x{} · tiles {:.0}% · ETA {eta:.1} s",
                        full.0,
                        full.1,
                        100.0 * frac
                    );
                    window.set_title(&status);
                    continue;
                }
            };
            tiles = None;
            band_clock = None;
            rows_done = 0;
            status = title(
                &name,
                &shown.frame,
                shown.target_spp,
                shown.seconds,
                shown.stage_eta,
            );
            window.set_title(&status);
            if shown.frame.last {
                outln!(
                    "view complete: {}x{}, {} samples a pixel",
                    shown.frame.film.width,
                    shown.frame.film.height,
                    shown.frame.spp
                );
            }
            current = Some(shown.frame);
            fresh = true;
        }
        let now_size = window.get_size();
        if now_size != size && now_size.0 > 0 && now_size.1 > 0 {
            size = now_size;
            fresh = true;
        }
        if fresh {
            if let Some(t) = &tiles {
                buffer = to_window(t, size.0, size.1);
            } else if let Some(f) = &current {
                buffer = to_window(&f.film, size.0, size.1);
            } else {
                buffer = vec![0; size.0 * size.1];
            }
            if show_overlay {
                let lines = overlay_lines(&status, integrator, low_res);
                overlay::draw(&mut buffer, size.0, size.1, &lines);
            }
        }
        if window.update_with_buffer(&buffer, size.0, size.1).is_err() {
            break;
        }

        // The mouse moves the camera; coarse frames while it moves.
        let pos = window.get_mouse_pos(MouseMode::Pass);
        let button = if window.get_mouse_down(MouseButton::Left) {
            Some(MouseButton::Left)
        } else if window.get_mouse_down(MouseButton::Right) {
            Some(MouseButton::Right)
        } else {
            None
        };
        match (pos, button, last_drag) {
            (Some((x, y)), Some(b), Some((px, py, pb))) if b == pb => {
                let (dx, dy) = ((x - px) / size.0 as f32, (y - py) / size.1 as f32);
                if dx != 0.0 || dy != 0.0 {
                    view = if b == MouseButton::Left {
                        view.orbit(dx * std::f32::consts::PI, dy * std::f32::consts::PI)
                    } else {
                        view.pan(-dx, dy)
                    };
                    send(Job::View(view, true));
                    moved = true;
                }
                last_drag = Some((x, y, b));
            }
            (Some((x, y)), Some(b), _) => last_drag = Some((x, y, b)),
            _ => {
                last_drag = None;
                if moved {
                    moved = false;
                    send(Job::View(view, low_res));
                }
            }
        }
        if let Some((_, wheel)) = window.get_scroll_wheel() {
            if wheel != 0.0 {
                view = view.zoom((wheel * 0.05).clamp(-0.5, 0.5));
                send(Job::View(view, true));
                moved = true;
            }
        }

        // Keys.
        for key in window.get_keys_pressed(KeyRepeat::No) {
            match key {
                Key::S => {
                    if let Some(f) = &current {
                        match glint::output::write_image(&f.film, &out_path) {
                            Ok(()) => outln!("saved {}", out_path.display()),
                            Err(e) => errln!("glint: error: {e}"),
                        }
                    }
                }
                Key::C => outln!("{}", view.camera_line()),
                Key::H => {
                    show_overlay = !show_overlay;
                    redraw = true;
                }
                Key::L => {
                    low_res = !low_res;
                    redraw = true;
                    send(Job::View(view, low_res));
                }
                Key::I => {
                    integrator = next_integrator(integrator);
                    redraw = true;
                    outln!("integrator: {}", integrator.name());
                    send(Job::Integrator(integrator, low_res));
                }
                Key::R => {
                    view = home;
                    send(Job::View(view, low_res));
                }
                _ => {}
            }
        }

        // Reload when the file changes.
        if last_poll.elapsed() > Duration::from_millis(500) {
            last_poll = Instant::now();
            if let Some(changed) = watched.changed().map(std::path::Path::to_path_buf) {
                let loaded = load_tracking(&args.scene, None, false, false, &mut inputs);
                // The files this attempt read, also where it failed (a texture still missing).
                watched = watch(&mut inputs);
                if let Ok(l) = loaded {
                    // Which file it was, where not the scene's own.
                    let why = if changed == path {
                        String::new()
                    } else {
                        format!(" ({} changed)", changed.display())
                    };
                    outln!("reloaded {}{why}", path.display());
                    let s = l.scene;
                    view = guess_target(&s, View::new(s.camera, s.camera.focus.max(1.0)));
                    integrator = s.settings.integrator;
                    redraw = true;
                    send(Job::Scene(Box::new(s), low_res));
                } else {
                    errln!("glint: keeping the last good image");
                }
            }
        }
    }
    send(Job::Quit);
    drop(job_tx);
    let _ = handle.join();
    ExitCode::SUCCESS
}

/// The point to orbit about: what the centre pixel sees, else the camera's own distance.
fn guess_target(scene: &Scene, view: View) -> View {
    let ray = scene.camera.ray(
        scene.width as f32 / 2.0,
        scene.height as f32 / 2.0,
        scene.width,
        scene.height,
    );
    match scene.closest_hit(&ray, glint::math::Interval::POSITIVE) {
        // The ray's direction is a unit vector, so t is the distance.
        Some(hit) if hit.t.is_finite() && hit.t > 0.0 => View::new(scene.camera, hit.t),
        _ => view,
    }
}

/// A full-size film showing `frame` (a coarse one scaled up by nearest pixel), black without one.
fn upscaled(frame: Option<&Frame>, (w, h): (u32, u32)) -> Film {
    let mut film = Film::new(w, h);
    if let Some(f) = frame {
        let (fw, fh) = (f.film.width.max(1), f.film.height.max(1));
        film.gamma = f.film.gamma;
        for y in 0..h {
            for x in 0..w {
                film.pixels[(y * w + x) as usize] =
                    f.film.get(x * fw / w.max(1), y * fh / h.max(1));
            }
        }
    }
    film
}

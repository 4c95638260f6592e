//! `glint render` and `glint check`: the scene loaded through the library's pipeline with every
//! diagnostic printed as soon as it is known, then (for `render`) rendered and written.
//!
//! Interrupts: a first Ctrl-C (or SIGTERM) while rendering stops the workers after the rows in
//! flight and writes what is done to `NAME.partial.EXT` beside the output, leaving an existing
//! image untouched; one while loading stops at once. A second one stops at once, whatever is
//! under way. Each says what it did; the exit status is 130.

use super::console::{self, errln, outln};
use super::{RenderArgs, SceneArgs};
use glint::integrators::Whitted;
use glint::output::{check_writable, partial_path, write_image};
use glint::partial::PartInfo;
use glint::render::{
    RenderOptions, RenderOutput, SampleRange, is_sampled, render_samples, render_scene,
};
use glint::{BuildOptions, Scene};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::time::{Duration, Instant};

/// Set by the first interrupt while rendering; the render loop polls it.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// What is under way, for the interrupt handler: `LOADING`, `RENDERING` or `WRITING`.
static STAGE: AtomicU8 = AtomicU8::new(LOADING);
const LOADING: u8 = 0;
const RENDERING: u8 = 1;
const WRITING: u8 = 2;

fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| {
        let again = INTERRUPTED.swap(true, Ordering::SeqCst);
        match STAGE.load(Ordering::SeqCst) {
            _ if again => {
                console::err(
                    "\nglint: interrupted again: stopping at once; no image written (an existing one is untouched)\n",
                );
                std::process::exit(130);
            }
            LOADING => {
                console::err("\nglint: interrupted while loading the scene; nothing rendered\n");
                std::process::exit(130);
            }
            RENDERING => {
                console::err(
                    "\nglint: interrupted: finishing the rows in flight (interrupt again to stop at once)\n",
                );
            }
            // A write finishes (it is atomic).
            _ => {}
        }
    });
}

fn secs(d: Duration) -> f64 {
    d.as_secs_f64()
}

/// A loaded scene with what the summary and `--stats` want to know.
pub(crate) struct Loaded {
    pub(crate) scene: Scene,
    file_name: String,
    bytes: usize,
    skipped: usize,
    times: [Duration; 3],
}

/// Reads, parses and builds, printing every diagnostic; `Err` with the exit status when the
/// scene cannot be rendered.
pub(crate) fn load(
    args: &SceneArgs,
    kernel: Option<glint::accel::packet16::Kernel>,
    verbose: bool,
    check_output: bool,
) -> Result<Loaded, ExitCode> {
    load_tracking(args, kernel, verbose, check_output, &mut Vec::new())
}

/// `load`, also setting `inputs` to the other files the scene reads (`glint::Loaded::inputs`),
/// also where it has errors (a missing texture is one of them), so that a preview can watch
/// them.
pub(crate) fn load_tracking(
    args: &SceneArgs,
    kernel: Option<glint::accel::packet16::Kernel>,
    verbose: bool,
    check_output: bool,
    inputs: &mut Vec<std::path::PathBuf>,
) -> Result<Loaded, ExitCode> {
    inputs.clear();
    let t_start = Instant::now();
    let file_name = if glint::is_stdin(&args.scene) {
        glint::STDIN_NAME.to_string()
    } else {
        args.scene.display().to_string()
    };
    if verbose {
        errln!("glint: reading {file_name}");
    }
    let source = glint::read_scene_file(&args.scene).map_err(|msg| {
        errln!("glint: error: {msg}");
        ExitCode::from(1)
    })?;
    let t_read = t_start.elapsed();
    let bytes = source.len();
    let options = BuildOptions {
        kernel: kernel.unwrap_or_default(),
        strict: args.strict,
        size: args.size,
        check_output,
        ..BuildOptions::default()
    };
    if verbose {
        errln!("glint: parsing and building");
    }
    let color = console::color();
    let loaded = glint::load(&file_name, source, options, |d, src| {
        console::err(&d.render(src, color))
    });
    let diags = loaded.diagnostics;
    *inputs = loaded.inputs;
    let Some(scene) = loaded.scene else {
        let n = diags.error_count();
        errln!(
            "glint: {n} error{} in {file_name}; nothing rendered",
            if n == 1 { "" } else { "s" }
        );
        return Err(ExitCode::from(1));
    };
    Ok(Loaded {
        scene,
        file_name,
        bytes,
        skipped: diags.skipped_lines,
        times: [t_read, loaded.parse_time, loaded.build_time],
    })
}

fn skipped_note(n: usize) -> String {
    match n {
        0 => String::new(),
        1 => "; 1 line skipped (see the warning)".into(),
        n => format!("; {n} lines skipped (see the warnings)"),
    }
}

/// A scene's lights for `check` and `--stats`: how many, and of which kinds (quad lights
/// included: they are lights of the Monte Carlo integrators).
fn lights_text(s: &Scene) -> String {
    let point = s
        .lights
        .iter()
        .filter(|l| matches!(l, glint::lights::Light::Point { .. }))
        .count();
    let kinds = [
        (point, "point"),
        (s.lights.len() - point, "directional"),
        (s.quads.len(), "quad"),
    ];
    let total: usize = kinds.iter().map(|k| k.0).sum();
    let plural = |n: usize| if n == 1 { "light" } else { "lights" };
    let named: Vec<String> = kinds
        .iter()
        .filter(|k| k.0 > 0)
        .map(|&(n, kind)| format!("{n} {kind}"))
        .collect();
    match named.len() {
        0 => "no lights".to_string(),
        1 => format!("{} {}", named[0], plural(total)),
        _ => format!("{total} lights ({})", named.join(", ")),
    }
}

/// How deep the scene's rays go, in its integrator's terms, for `check`.
fn depth_text(s: &Scene) -> String {
    use glint::settings::IntegratorKind;
    let st = &s.settings;
    match st.integrator {
        IntegratorKind::Raytracer => format!("up to {} mirror bounces", s.max_bounces),
        IntegratorKind::PathTracer if s.path_bounces >= glint::build::UNLIMITED_BOUNCES => {
            "pathtracer, paths ended by Russian roulette".to_string()
        }
        IntegratorKind::PathTracer => format!(
            "pathtracer, up to {} bounce{} a path",
            s.path_bounces,
            if s.path_bounces == 1 { "" } else { "s" }
        ),
        k => k.name().to_string(),
    }
}

/// How the scene samples, in its integrator's terms, for `check`: samples a pixel (where
/// there are several, or a Monte Carlo integrator), light samples where they are taken, and
/// the path tracer's estimators; each part after a comma.
fn sampling_text(s: &Scene) -> String {
    use glint::settings::{Importance, IntegratorKind as I, Nee};
    let st = &s.settings;
    let mut parts = Vec::new();
    if st.spp > 1 || st.integrator != I::Raytracer {
        parts.push(format!("{} spp", st.spp));
    }
    if st.integrator == I::PathTracer {
        parts.push(
            match st.nee {
                Nee::Off => "no next-event estimation",
                Nee::On => "next-event estimation",
                Nee::Mis => "next-event estimation with MIS",
            }
            .to_string(),
        );
    }
    if st.takes_light_samples() && !s.quads.is_empty() {
        let n = st.light_samples;
        let stratified = if st.light_stratify { "stratified " } else { "" };
        let plural = if n == 1 { "" } else { "s" };
        parts.push(format!("{n} {stratified}light sample{plural} a quad light"));
    }
    if st.integrator == I::PathTracer {
        parts.push(
            match st.importance {
                Importance::Hemisphere => "hemisphere sampling",
                Importance::Cosine => "cosine sampling",
                Importance::Brdf => "BRDF sampling",
            }
            .to_string(),
        );
        if st.russian_roulette {
            parts.push("Russian roulette".to_string());
        }
    }
    parts.iter().map(|p| format!(", {p}")).collect()
}

/// `glint check`.
pub fn check(args: &SceneArgs) -> ExitCode {
    install_interrupt_handler();
    let l = match load(args, None, false, true) {
        Ok(l) => l,
        Err(code) => return code,
    };
    if !args.quiet {
        let s = &l.scene;
        outln!(
            "{}: ok: {}x{}, {} primitives, {}, {} materials, {}{}{}",
            l.file_name,
            s.width,
            s.height,
            s.primitive_count(),
            lights_text(s),
            s.materials.len(),
            depth_text(s),
            sampling_text(s),
            skipped_note(l.skipped)
        );
    }
    ExitCode::SUCCESS
}

/// `glint render`.
pub fn render_command(args: &RenderArgs) -> ExitCode {
    // One pool for everything (parsing, building, rendering), so `--threads` bounds it all.
    let threads = args.threads.map_or(0, usize::from);
    if let Err(e) = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
    {
        errln!("glint: error: cannot start worker threads: {e}");
        return ExitCode::from(1);
    }
    install_interrupt_handler();
    let t_start = Instant::now();
    let mut l = match load(
        &args.scene,
        args.kernel,
        args.verbose,
        args.output.is_none(),
    ) {
        Ok(l) => l,
        Err(code) => return code,
    };
    if args.quick {
        l.scene.width = (l.scene.width / 4).max(1);
        l.scene.height = (l.scene.height / 4).max(1);
    }
    let (width, height) = (l.scene.width, l.scene.height);
    let out_path = match (&args.output, &l.scene.output) {
        (Some(p), _) => p.clone(),
        (None, Some(name)) => PathBuf::from(name),
        (None, None) if glint::is_stdin(&args.scene.scene) => {
            errln!(
                "glint: error: the scene comes from the standard input and has no 'output' line: name the image with -o FILE"
            );
            return ExitCode::from(2);
        }
        (None, None) => {
            let stem = args
                .scene
                .scene
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "glint".into());
            PathBuf::from(format!("{stem}.png"))
        }
    };
    let partial = out_path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gpart"));
    if (args.crop.is_some() || args.samples.is_some()) && !partial {
        errln!(
            "glint: error: --crop and --samples make a partial render: write it to a .gpart file (-o NAME.gpart) and put the parts together with 'glint merge'"
        );
        return ExitCode::from(2);
    }
    if let Some([x0, y0, x1, y1]) = args.crop {
        if x1 > width || y1 > height {
            errln!(
                "glint: error: --crop {x0},{y0},{x1},{y1} is not inside the {width}x{height} image"
            );
            return ExitCode::from(2);
        }
    }
    let checked = if partial {
        if glint::output::same_file(&args.scene.scene, &out_path) {
            Err(glint::output::OutputError::IsInput(out_path.clone()))
        } else {
            Ok(())
        }
    } else if args.output.is_none() && l.scene.output.is_some() {
        // The scene's own `output`: checked by the build, at its line (`check_output`).
        Ok(())
    } else {
        check_writable(&out_path, width, height, Some(&args.scene.scene)).map(drop)
    };
    if let Err(e) = checked {
        errln!("glint: error: {e}");
        return ExitCode::from(1);
    }
    // `--verbose` says how far the render is at every tenth (for logs, where no bar is drawn).
    let tenths = std::sync::atomic::AtomicU64::new(0);
    let tell = |done: u64, total: u64| {
        let t = done * 10 / total.max(1);
        if tenths.fetch_max(t, Ordering::Relaxed) < t {
            errln!("glint: {}% rendered", t * 10);
        }
    };
    let opts = RenderOptions {
        width,
        height,
        threads: 0,
        progress: !args.scene.quiet && console::progress_bar(),
        cancel: Some(&INTERRUPTED),
        report: args.verbose.then_some(&tell as _),
        bands: None,
    };
    if args.verbose {
        errln!(
            "glint: rendering {width}x{height} on {} threads",
            rayon::current_num_threads()
        );
    }
    if let Some(spp) = args.spp {
        l.scene.settings.spp = spp;
    }
    l.scene.settings.seed = args.seed;
    STAGE.store(RENDERING, Ordering::SeqCst);
    let t0 = Instant::now();
    let whitted = Whitted {
        float_reflections: args.float_reflections,
    };
    let settings = l.scene.settings;
    if partial {
        return render_partial(args, &l, whitted, &opts, &out_path);
    }
    let result = render_scene(&l.scene, whitted, &opts);
    let out = match result {
        Ok(out) => out,
        Err(e) => {
            errln!("glint: error: {e}");
            return ExitCode::from(1);
        }
    };
    let t_render = t0.elapsed();
    STAGE.store(WRITING, Ordering::SeqCst);
    let target = if out.interrupted {
        partial_path(&out_path)
    } else {
        out_path.clone()
    };
    if args.verbose {
        errln!("glint: writing {}", target.display());
    }
    let t0 = Instant::now();
    if let Err(e) = write_image(&out.film, &target) {
        errln!("glint: error: {e}");
        return ExitCode::from(1);
    }
    let t_write = t0.elapsed();
    if out.interrupted {
        let (what, black) = if is_sampled(&l.scene) {
            (
                "the samples taken so far",
                "each pixel the mean of its own samples; a pixel without any yet is black",
            )
        } else {
            ("the part rendered so far", "unrendered tiles are black")
        };
        errln!(
            "glint: interrupted: wrote {what} to {} ({black}); {} is untouched",
            target.display(),
            out_path.display()
        );
        return ExitCode::from(130);
    }
    let total = t_start.elapsed();
    if !args.scene.quiet {
        errln!(
            "{}: {width}x{height} in {:.3} s, {} rays ({:.1} Mrays/s) -> {}{}",
            l.file_name,
            secs(total),
            out.counters.total(),
            out.counters.total() as f64 / secs(t_render).max(1e-9) / 1e6,
            out_path.display(),
            skipped_note(l.skipped)
        );
    }
    if args.stats {
        let [read, parse, build] = l.times;
        print_stats(
            &l.scene,
            &out,
            l.bytes,
            [read, parse, build, t_render, t_write],
        );
        let samples = u64::from(width) * u64::from(height) * u64::from(settings.spp);
        errln!(
            "samples:     {} ({} a pixel, {}), {:.2} M samples/s",
            samples,
            settings.spp,
            settings.integrator.name(),
            samples as f64 / secs(t_render).max(1e-9) / 1e6
        );
    }
    ExitCode::SUCCESS
}

/// A partial render (`--crop`, `--samples`, or a `.gpart` output): the sums of the pixels and
/// samples asked for, written for `glint merge`.
fn render_partial(
    args: &RenderArgs,
    l: &Loaded,
    whitted: Whitted,
    opts: &RenderOptions,
    out_path: &std::path::Path,
) -> ExitCode {
    let s = &l.scene.settings;
    let [first, end] = args.samples.unwrap_or([0, s.spp]);
    let range = SampleRange {
        first,
        end,
        seed: s.seed,
        crop: args.crop,
    };
    let integrator = glint::integrators::for_scene(&l.scene, whitted);
    let out = match render_samples(&l.scene, integrator.as_ref(), opts, range) {
        Ok(o) => o,
        Err(e) => {
            errln!("glint: error: {e}");
            return ExitCode::from(1);
        }
    };
    let rect = args.crop.unwrap_or([0, 0, opts.width, opts.height]);
    let info = PartInfo {
        width: opts.width,
        height: opts.height,
        rect,
        samples: [first, end],
        seed: s.seed,
        gamma: s.gamma,
    };
    STAGE.store(WRITING, Ordering::SeqCst);
    let target = if out.output.interrupted {
        partial_path(out_path)
    } else {
        out_path.to_path_buf()
    };
    if let Err(e) = glint::partial::write(&target, &info, &out.accum) {
        errln!("glint: error: {e}");
        return ExitCode::from(1);
    }
    if out.output.interrupted {
        errln!(
            "glint: interrupted: wrote the samples taken so far to {}",
            target.display()
        );
        return ExitCode::from(130);
    }
    if !args.scene.quiet {
        errln!(
            "{}: pixels {},{}..{},{}, samples {first}..{end} -> {}",
            l.file_name,
            rect[0],
            rect[1],
            rect[2],
            rect[3],
            out_path.display()
        );
    }
    ExitCode::SUCCESS
}

/// `glint merge`.
pub fn merge(args: &super::MergeArgs) -> ExitCode {
    let mut parts = Vec::new();
    for p in &args.parts {
        let name = p.display().to_string();
        let bytes = match std::fs::read(p) {
            Ok(b) => b,
            Err(e) => {
                errln!("glint: error: cannot read '{name}': {e}");
                return ExitCode::from(1);
            }
        };
        match glint::partial::decode(&bytes) {
            Ok((info, accum)) => parts.push((name, info, accum)),
            Err(e) => {
                errln!("glint: error: {name}: {e}");
                return ExitCode::from(1);
            }
        }
    }
    let (film, uncovered) = match glint::partial::merge(&parts) {
        Ok(m) => m,
        Err(e) => {
            errln!("glint: error: {e}");
            return ExitCode::from(1);
        }
    };
    if uncovered > 0 {
        errln!("glint: warning: {uncovered} pixels are in no part; they are black");
    }
    if let Err(e) = check_writable(&args.output, film.width, film.height, None)
        .and_then(|_| write_image(&film, &args.output))
    {
        errln!("glint: error: {e}");
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}

fn print_stats(scene: &Scene, out: &RenderOutput, bytes: usize, t: [Duration; 5]) {
    let [read, parse, build, render, write] = t;
    let ms = |d: Duration| secs(d) * 1e3;
    let c = out.counters;
    errln!(
        "phases:      read {:.1} ms, parse {:.1} ms ({:.0} MB/s), build {:.1} ms, render {:.1} ms, write {:.1} ms",
        ms(read),
        ms(parse),
        bytes as f64 / secs(parse).max(1e-9) / 1e6,
        ms(build),
        ms(render),
        ms(write)
    );
    let faces = scene.triangles.face_count();
    let paired = if faces < scene.triangles.len() {
        format!(
            " tested as {faces} face{}",
            if faces == 1 { "" } else { "s" }
        )
    } else {
        String::new()
    };
    errln!(
        "primitives:  {} ({} triangles{paired}, {} spheres), {}, {} materials",
        scene.primitive_count(),
        scene.triangles.len(),
        scene.spheres.len(),
        lights_text(scene),
        scene.materials.len()
    );
    let bytes_scene = scene.memory_bytes();
    errln!(
        "memory:      {:.1} MB of geometry and BVH ({:.0} bytes a primitive)",
        bytes_scene as f64 / 1e6,
        bytes_scene as f64 / scene.primitive_count().max(1) as f64
    );
    for (name, s) in scene.bvh_stats() {
        errln!(
            "bvh ({name}): {} nodes, {} leaves, mean leaf size {:.2}, max leaf {}, depth {}, SAH cost {:.2}",
            s.nodes,
            s.leaves,
            s.mean_leaf_size,
            s.max_leaf_size,
            s.max_depth,
            s.sah_cost
        );
    }
    // Each kind's count and its rate over the render phase, and all of them together.
    let per_s = |n: u64| n as f64 / secs(render).max(1e-9) / 1e6;
    let kinds = [
        ("camera", c.camera),
        ("shadow", c.shadow),
        ("reflection", c.reflection),
        ("bounce", c.bounce),
    ]
    .map(|(name, n)| format!("{n} {name} ({:.2} M/s)", per_s(n)))
    .join(", ");
    errln!(
        "rays:        {kinds}; {:.2} Mrays/s in all",
        per_s(c.total())
    );
    errln!("threads:     {}", rayon::current_num_threads());
    errln!(
        "packets:     4x4 pixel blocks as 16-ray packets, {} kernel",
        scene.kernel.name()
    );
}

//! The `glint` command line: flags → settings, the library's pipeline, diagnostics → exit code.
//! Exit codes: 0 success, 1 scene or I/O error, 2 usage error, 130 interrupted.

// `!(x > 0.0)` is how this code rejects NaN along with the out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use clap::Parser;
use glint::accel::packet16::Kernel;
use glint::integrators::Whitted;
use glint::output::{check_writable, write_image};
use glint::render::{render, RenderOptions};
use glint::BuildOptions;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(Parser, Debug)]
#[command(
    name = "glint",
    version,
    about = "Render a scene file of the course ray-tracer format"
)]
struct Args {
    /// The scene file to render.
    scene: PathBuf,
    /// Write the image here (overrides the scene's `output`); the extension picks the format:
    /// .png, .ppm or .tga.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(short, long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Render at this size instead of the scene's, e.g. 320x240.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Render a quarter of the width and height, for a fast look.
    #[arg(long)]
    quick: bool,
    /// Print nothing but errors and warnings.
    #[arg(short, long)]
    quiet: bool,
    /// Parse and build the scene, print diagnostics and a summary, render nothing.
    #[arg(long)]
    check: bool,
    /// Print per-phase times, BVH figures and ray counts.
    #[arg(long)]
    stats: bool,
    /// Add mirror reflections in floating point, rather than in 8-bit levels as the course's
    /// reference renderer does (smoother, but further from the reference images).
    #[arg(long)]
    float_reflections: bool,
    /// The packet kernel: avx512, avx2 or portable (default: the fastest this CPU runs). Every
    /// kernel gives the same image; this is for comparing their speed.
    #[arg(long, value_name = "NAME", value_parser = parse_kernel)]
    kernel: Option<Kernel>,
}

fn parse_kernel(s: &str) -> Result<Kernel, String> {
    let k = Kernel::from_name(s).ok_or("expected avx512, avx2 or portable")?;
    if !k.runs_here() {
        return Err(format!("this CPU cannot run the {} kernel", k.name()));
    }
    Ok(k)
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or("expected WIDTHxHEIGHT, e.g. 640x480")?;
    let w: u32 = w.trim().parse().map_err(|_| format!("bad width '{w}'"))?;
    let h: u32 = h.trim().parse().map_err(|_| format!("bad height '{h}'"))?;
    if w == 0 || h == 0 {
        return Err("width and height must be positive".into());
    }
    if u64::from(w) * u64::from(h) * glint::build::BYTES_PER_PIXEL > glint::build::MAX_IMAGE_BYTES {
        return Err(format!("{w}x{h} is too large to render in memory"));
    }
    Ok((w, h))
}

fn secs(d: Duration) -> f64 {
    d.as_secs_f64()
}

/// Set by the SIGINT/SIGTERM handler; the render loop polls it.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// `glint check SCENE` is another spelling of `glint --check SCENE`.
fn arguments() -> Vec<std::ffi::OsString> {
    let mut args: Vec<_> = std::env::args_os().collect();
    if args.len() >= 3 && args[1] == "check" {
        args[1] = "--check".into();
    }
    args
}

/// `glint compare A B`: the course grader's comparison of two images.
#[derive(Parser, Debug)]
#[command(
    name = "glint compare",
    bin_name = "glint compare",
    about = "Compare two images as the course grader does: per pixel, the largest channel difference in 8-bit levels"
)]
struct CompareArgs {
    /// Your render.
    image: PathBuf,
    /// The reference.
    reference: PathBuf,
    /// Also write a picture of where they differ (grey: within 8 levels, red: beyond).
    #[arg(long, value_name = "FILE")]
    diff: Option<PathBuf>,
}

fn compare(args: &CompareArgs) -> Result<ExitCode, String> {
    let load = |p: &Path| {
        image::open(p)
            .map(|i| i.to_rgb8())
            .map_err(|e| format!("cannot read '{}': {e}", p.display()))
    };
    let (a, b) = (load(&args.image)?, load(&args.reference)?);
    let c = glint::compare::compare(&a, &b)?;
    println!(
        "{} pixels; share differing by more than 0 / 1 / 2 / 8 levels: {:.3}% / {:.3}% / {:.3}% / {:.3}%; largest difference {}",
        c.pixels(),
        c.percent_over(0),
        c.percent_over(1),
        c.percent_over(2),
        c.percent_over(8),
        c.max_difference()
    );
    println!(
        "course grader's bar (at most 0.5% of pixels more than 8 levels off): {}",
        if c.percent_over(8) <= 0.5 {
            "passed"
        } else {
            "failed"
        }
    );
    if let Some(path) = &args.diff {
        let picture = glint::compare::difference_image(&a, &b, 8);
        glint::output::write_rgb8(picture.as_raw(), picture.width(), picture.height(), path)
            .map_err(|e| e.to_string())?;
    }
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    if argv.get(1).is_some_and(|a| a == "compare") {
        let args = CompareArgs::parse_from(argv.iter().skip(1));
        return compare(&args).unwrap_or_else(|msg| {
            eprintln!("glint: error: {msg}");
            ExitCode::from(1)
        });
    }
    let args = Args::parse_from(arguments());
    match run(&args) {
        Ok(code) => code,
        Err(msg) => {
            eprintln!("glint: error: {msg}");
            ExitCode::from(1)
        }
    }
}

fn run(args: &Args) -> Result<ExitCode, String> {
    let t_start = Instant::now();
    // One pool for everything (parsing, building, rendering), so `--threads` bounds it all; it
    // starts its threads while the file is read.
    let threads = args.threads.map_or(0, usize::from);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .map_err(|e| format!("cannot start worker threads: {e}"))?;
    let source = glint::read_scene_file(&args.scene)?;
    let t_read = t_start.elapsed();
    let file_name = args.scene.display().to_string();
    let bytes = source.len();
    let options = BuildOptions {
        kernel: args.kernel.unwrap_or_default(),
        ..BuildOptions::default()
    };
    // Messages are printed as soon as they are known, before the BVHs are built.
    let color = std::io::stderr().is_terminal();
    let loaded = glint::load(&file_name, source, options, |d, src| {
        eprint!("{}", d.render(src, color))
    });
    let (t_parse, t_build) = (loaded.parse_time, loaded.build_time);
    let diags = loaded.diagnostics;
    let scene = loaded.scene;
    let Some(scene) = scene else {
        let n = diags.error_count();
        eprintln!(
            "glint: {n} error{} in {file_name}; nothing rendered",
            if n == 1 { "" } else { "s" }
        );
        return Ok(ExitCode::from(1));
    };
    if args.check {
        if !args.quiet {
            println!(
                "{file_name}: ok: {}x{}, {} primitives, {} lights, {} materials, up to {} mirror bounces",
                scene.width,
                scene.height,
                scene.primitive_count(),
                scene.lights.len(),
                scene.materials.len(),
                scene.max_bounces
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let out_path = match (&args.output, &scene.output) {
        (Some(p), _) => p.clone(),
        (None, Some(name)) => PathBuf::from(name),
        (None, None) => {
            let stem = args
                .scene
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "glint".into());
            PathBuf::from(format!("{stem}.png"))
        }
    };
    check_writable(&out_path).map_err(|e| e.to_string())?;
    let (mut width, mut height) = args.size.unwrap_or((scene.width, scene.height));
    if args.quick {
        width = (width / 4).max(1);
        height = (height / 4).max(1);
    }
    let opts = RenderOptions {
        width,
        height,
        threads: 0,
        progress: !args.quiet && std::io::stderr().is_terminal(),
        cancel: Some(&INTERRUPTED),
    };
    // First Ctrl-C: finish the rows in flight, write what is done, exit 130. A second one
    // exits at once (the output file is still untouched then).
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
    let t0 = Instant::now();
    let out = render(
        &scene,
        &Whitted {
            float_reflections: args.float_reflections,
        },
        &opts,
    )
    .map_err(|e| format!("cannot start worker threads: {e}"))?;
    let t_render = t0.elapsed();
    let t0 = Instant::now();
    write_image(&out.film, &out_path).map_err(|e| e.to_string())?;
    let t_write = t0.elapsed();
    if out.interrupted {
        eprintln!(
            "glint: interrupted: wrote the part rendered so far to {} (unrendered tiles are black)",
            out_path.display()
        );
        return Ok(ExitCode::from(130));
    }
    let total = t_start.elapsed();
    if !args.quiet {
        eprintln!(
            "{}: {width}x{height} in {:.3} s, {} rays ({:.1} Mrays/s) -> {}",
            file_name,
            secs(total),
            out.counters.total(),
            out.counters.total() as f64 / secs(t_render).max(1e-9) / 1e6,
            out_path.display()
        );
    }
    if args.stats {
        print_stats(
            &scene,
            &out,
            bytes,
            [t_read, t_parse, t_build, t_render, t_write],
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn print_stats(
    scene: &glint::Scene,
    out: &glint::render::RenderOutput,
    bytes: usize,
    t: [Duration; 5],
) {
    let [read, parse, build, render, write] = t;
    let ms = |d: Duration| secs(d) * 1e3;
    let c = out.counters;
    eprintln!(
        "phases:      read {:.1} ms, parse {:.1} ms ({:.0} MB/s), build {:.1} ms, render {:.1} ms, write {:.1} ms",
        ms(read),
        ms(parse),
        bytes as f64 / secs(parse).max(1e-9) / 1e6,
        ms(build),
        ms(render),
        ms(write)
    );
    eprintln!(
        "primitives:  {} ({} triangles, {} spheres), {} lights, {} materials",
        scene.primitive_count(),
        scene.triangles.len(),
        scene.spheres.len(),
        scene.lights.len(),
        scene.materials.len()
    );
    let bytes_scene = scene.memory_bytes();
    eprintln!(
        "memory:      {:.1} MB of geometry and BVH ({:.0} bytes a primitive)",
        bytes_scene as f64 / 1e6,
        bytes_scene as f64 / scene.primitive_count().max(1) as f64
    );
    for (name, s) in scene.bvh_stats() {
        eprintln!(
            "bvh ({name}): {} nodes, {} leaves, mean leaf size {:.2}, max leaf {}, depth {}, SAH cost {:.2}",
            s.nodes, s.leaves, s.mean_leaf_size, s.max_leaf_size, s.max_depth, s.sah_cost
        );
    }
    eprintln!(
        "rays:        {} camera, {} shadow, {} reflection; {:.2} Mrays/s",
        c.camera,
        c.shadow,
        c.reflection,
        c.total() as f64 / secs(render).max(1e-9) / 1e6
    );
    eprintln!(
        "packets:     4x4 pixel blocks as 16-ray packets, {} kernel",
        scene.kernel.name()
    );
}

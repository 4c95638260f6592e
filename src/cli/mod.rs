//! The command line's grammar: `glint render` (the default: `glint SCENE` renders), `glint
//! check` and `glint compare`, each with its own help.

pub mod compare;
pub mod console;
pub mod render;
pub mod site;
pub mod view;

use clap::{Args, Parser, Subcommand};
use glint::accel::packet16::Kernel;
use std::ffi::OsString;
use std::path::PathBuf;

/// Render scene files of the classic ray-tracer course format.
#[derive(Parser, Debug)]
#[command(
    name = "glint",
    version,
    about = "Render scene files of the classic ray-tracer course format",
    after_help = "`glint SCENE [OPTIONS]` is short for `glint render SCENE [OPTIONS]`.\n\
                  Exit status: 0 success, 1 an error in the scene or a file, 2 a usage error, 130 interrupted."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// What to do.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a scene to an image (the default).
    Render(RenderArgs),
    /// Parse and build a scene, print every problem and a summary; render nothing.
    Check(SceneArgs),
    /// Compare two images as the course grader does. Exit status: 0 within the grader's bar,
    /// 1 not, 2 trouble (unreadable image, different sizes).
    Compare(compare::CompareArgs),
    /// Put partial renders (`--crop`, `--samples`, written as .gpart) together into one image,
    /// exactly the image one process would have rendered.
    Merge(MergeArgs),
    /// Write the write-up website: every scene of `scenes/` and the official course scenes,
    /// rendered, with the course's references, heat maps, figures, timings and downloads.
    Site(site::SiteArgs),
    /// A live preview window: the image refines as it renders; orbit, pan and zoom with the
    /// mouse; S saves, C prints the camera line, L low resolution, I the integrator, R the
    /// scene's camera, H the overlay of figures and keys, Q closes.
    View(view::ViewArgs),
}

/// `merge`'s arguments.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The partial renders (.gpart files).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The image to write; the extension picks the format.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
}

/// What `render` and `check` share: the scene and how to read it.
#[derive(Args, Debug)]
pub struct SceneArgs {
    /// The scene file (`-`: read it from the standard input).
    pub scene: PathBuf,
    /// Render at this size instead of the scene's, e.g. 320x240.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Refuse what the course's own reader lets pass (unknown commands, extra values, an
    /// unmatched popTransform): those warnings become errors.
    #[arg(long)]
    pub strict: bool,
    /// Print nothing but errors and warnings.
    #[arg(short, long)]
    pub quiet: bool,
}

/// `render`'s flags.
#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Write the image here (overrides the scene's `output`); the extension picks the format:
    /// .png, .ppm, .tga, .bmp, .jpg, or the linear .exr, .hdr, .pfm.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(short, long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub threads: Option<u16>,
    /// Render a quarter of the width and height, for a fast look.
    #[arg(long)]
    pub quick: bool,
    /// Print per-phase times, BVH figures, ray counts and rates by kind, and samples a second.
    #[arg(long)]
    pub stats: bool,
    /// Say what is being done as each phase starts (reading, parsing, building, rendering,
    /// writing).
    #[arg(short, long)]
    pub verbose: bool,
    /// Add mirror reflections in floating point, rather than in 8-bit levels as the course's
    /// reference renderer does (smoother, but further from the reference images).
    #[arg(long)]
    pub float_reflections: bool,
    /// The packet kernel: avx512, avx2 or portable (default: the fastest this CPU runs). Every
    /// kernel gives the same image; this is for comparing their speed.
    #[arg(long, value_name = "NAME", value_parser = parse_kernel)]
    pub kernel: Option<Kernel>,
    /// Samples per pixel, instead of the scene's `spp`.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub spp: Option<u32>,
    /// The seed of every random number (the same seed gives the same image; another seed
    /// changes the noise and nothing else).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub seed: u64,
    /// Render only the pixels x0..x1, y0..y1 (a partial render: give `-o NAME.gpart`, then
    /// `glint merge`).
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_crop)]
    pub crop: Option<[u32; 4]>,
    /// Take only samples FIRST..LAST of each pixel (a partial render: give `-o NAME.gpart`,
    /// then `glint merge`).
    #[arg(long, value_name = "FIRST..LAST", value_parser = parse_samples)]
    pub samples: Option<[u32; 2]>,
    /// The old spelling of `glint check SCENE`.
    #[arg(long, hide = true)]
    pub check: bool,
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
    glint::build::check_image_size(w, h)?;
    Ok((w, h))
}

fn parse_crop(s: &str) -> Result<[u32; 4], String> {
    let v: Vec<u32> = s
        .split(',')
        .map(|p| p.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|_| "expected four whole numbers X0,Y0,X1,Y1, e.g. 0,0,320,240")?;
    match v[..] {
        [x0, y0, x1, y1] if x0 < x1 && y0 < y1 => Ok([x0, y0, x1, y1]),
        [_, _, _, _] => Err("the rectangle is empty: X0 < X1 and Y0 < Y1 are needed".into()),
        _ => Err("expected four whole numbers X0,Y0,X1,Y1, e.g. 0,0,320,240".into()),
    }
}

fn parse_samples(s: &str) -> Result<[u32; 2], String> {
    let (a, b) = s
        .split_once("..")
        .ok_or("expected FIRST..LAST, e.g. 0..32")?;
    let a: u32 = a
        .trim()
        .parse()
        .map_err(|_| format!("bad first sample '{a}'"))?;
    let b: u32 = b
        .trim()
        .parse()
        .map_err(|_| format!("bad last sample '{b}'"))?;
    if a >= b {
        return Err("the range is empty: FIRST < LAST is needed".into());
    }
    Ok([a, b])
}

fn parse_kernel(s: &str) -> Result<Kernel, String> {
    let k = Kernel::from_name(s).ok_or("expected avx512, avx2 or portable")?;
    if !k.runs_here() {
        return Err(format!("this CPU cannot run the {} kernel", k.name()));
    }
    Ok(k)
}

/// The arguments with `render` put in when no subcommand is named, so that `glint SCENE`
/// keeps working (a scene file called `check` is `glint render check`).
pub fn with_default_command(mut args: Vec<OsString>) -> Vec<OsString> {
    const WORDS: &[&str] = &[
        "render",
        "check",
        "compare",
        "merge",
        "site",
        "view",
        "help",
        "-h",
        "--help",
        "-V",
        "--version",
    ];
    match args.get(1) {
        None => {}
        Some(first) if WORDS.iter().any(|w| first == *w) => {}
        Some(_) => args.insert(1, "render".into()),
    }
    args
}

//! Glint renders scenes written in the line-based format of the classic "simple ray tracer"
//! course assignment.
//!
//! Data flows one way, and [`load`] runs the first half of it: [`scene_file`] parses the file's
//! bytes into a [`SceneDesc`] (plain data, one command per line with its location, and every
//! diagnostic found); [`build`] replays it (transform stack, material state, vertex piles),
//! reports problems at the line that caused them, and assembles a [`Scene`]: world-space shapes
//! under BVHs ([`accel`]), lights and camera. [`render::render`] then runs an
//! [`integrators::Integrator`] over the image in tiles on all cores and fills a [`film::Film`],
//! which [`output`] quantises and writes as PNG, PPM or TGA.

// `!(x > 0.0)` is how this code rejects NaN along with the out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![warn(missing_docs)]

pub mod accel;
pub mod build;
pub mod camera;
pub mod compare;
pub mod film;
pub mod generate;
pub mod geometry;
pub mod huge_pages;
pub mod import;
pub mod integrators;
pub mod lights;
pub mod materials;
pub mod math;
pub mod output;
pub mod partial;
pub mod preview;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod scene_file;
pub mod settings;
pub mod system;
pub mod textures;

pub use build::BuildOptions;
pub use scene::Scene;
pub use scene_file::SceneDesc;

use scene_file::{Diagnostic, Diagnostics, Sources};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The largest scene file Glint reads (2 GiB: about 50 million triangles).
pub const MAX_SCENE_BYTES: u64 = 2 << 30;
/// The longest line a scene file may have (1 MiB; real lines are shorter than a hundred bytes).
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// Reads a scene file. Directories, missing and unreadable files are errors that name it; so is
/// anything that cannot be a scene file, found as early as it shows: a file over
/// `MAX_SCENE_BYTES`, a line over `MAX_LINE_BYTES`, a NUL byte (binary data). A stream that
/// never ends (`/dev/zero`, `/dev/urandom`) is therefore refused after at most a megabyte or
/// two, never read whole.
///
/// The path `-` is the standard input, read to its end under the same bounds.
pub fn read_scene_file(path: &Path) -> Result<Vec<u8>, String> {
    if is_stdin(path) {
        return read_stream(std::io::stdin().lock(), STDIN_NAME, None, "a scene");
    }
    read_bounded(path, "a scene file")
}

/// The name diagnostics give a scene read from the standard input (`-`).
pub const STDIN_NAME: &str = "<stdin>";

/// Whether `path` names the standard input (`-`).
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// `read_scene_file` for any kind of text file (`what`, for messages).
fn read_bounded(path: &Path, what: &str) -> Result<Vec<u8>, String> {
    let name = path.display().to_string();
    if path.is_dir() {
        return Err(format!("'{name}' is a directory, not {what}"));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read '{name}': {e}"))?;
    let len = file
        .metadata()
        .ok()
        .filter(std::fs::Metadata::is_file)
        .map(|m| m.len());
    read_stream(file, &name, len, what)
}

/// Reads `file` (named `name` in messages) to its end within the bounds of `read_scene_file`;
/// `len` is its length where it is a regular file.
fn read_stream(
    mut file: impl std::io::Read,
    name: &str,
    len: Option<u64>,
    what: &str,
) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let too_big = || {
        format!(
            "'{name}' is larger than {} GiB, the most {what} may be",
            MAX_SCENE_BYTES >> 30
        )
    };
    let mut data = Vec::new();
    if let Some(len) = len {
        if len > MAX_SCENE_BYTES {
            return Err(too_big());
        }
        data.try_reserve_exact(len as usize)
            .map_err(|_| format!("not enough memory to read '{name}' ({len} bytes)"))?;
        prefault(&mut data);
    }
    let (mut line, mut line_len) = (1u64, 0usize);
    let too_long = |line: u64| {
        format!(
            "line {line} of '{name}' is longer than {} MiB, the most a line may be: is it {what}?",
            MAX_LINE_BYTES >> 20
        )
    };
    loop {
        // At most a line's worth a read, straight into the buffer, so that an endless stream
        // is refused after a read or two.
        let start = data.len();
        let n = match (&mut file)
            .take(MAX_LINE_BYTES as u64)
            .read_to_end(&mut data)
        {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) if e.kind() == std::io::ErrorKind::OutOfMemory => {
                return Err(format!("not enough memory to read '{name}'"));
            }
            Err(e) => return Err(format!("cannot read '{name}': {e}")),
        };
        let part = &data[start..];
        // `contains` looks a word at a time; the position only once there is one.
        if part.contains(&0) {
            let at = part.iter().position(|&b| b == 0).unwrap_or(0);
            return Err(format!(
                "'{name}' holds a NUL byte (at byte {}): it is binary data, not {what}",
                start + at
            ));
        }
        // A read is at most MAX_LINE_BYTES long, so only the line it continues (or one it
        // does not end) can be too long.
        match part.iter().position(|&b| b == b'\n') {
            None => {
                line_len += n;
                if line_len > MAX_LINE_BYTES {
                    return Err(too_long(line));
                }
            }
            Some(first) => {
                if line_len + first + 1 > MAX_LINE_BYTES {
                    return Err(too_long(line));
                }
                line += scene_file::parser::count_newlines(part) as u64;
                let last = part.iter().rposition(|&b| b == b'\n').unwrap_or(first);
                line_len = n - last - 1;
            }
        }
        if data.len() as u64 > MAX_SCENE_BYTES {
            return Err(too_big());
        }
    }
    Ok(data)
}

/// Below this many bytes a buffer is not faulted in ahead of its read.
const PREFAULT_BYTES: usize = 8 << 20;

/// Brings in the pages of `data`'s spare capacity from all threads at once, a byte written on
/// each page: a big file's buffer is fresh memory, and the kernel zeroing its pages was most of
/// the time a read into it took, on one thread.
fn prefault(data: &mut Vec<u8>) {
    use rayon::prelude::*;
    let spare = data.spare_capacity_mut();
    if spare.len() < PREFAULT_BYTES {
        return;
    }
    // 2 MiB a task: a huge page each where the allocator gives them.
    spare.par_chunks_mut(2 << 20).for_each(|chunk| {
        for page in chunk.chunks_mut(4096) {
            page[0].write(0);
        }
    });
}

/// What [`load`] gives back.
pub struct Loaded {
    /// The scene, when no error was found.
    pub scene: Option<Scene>,
    /// Every diagnostic, in the order found (the ones already given to the callback).
    pub diagnostics: Diagnostics,
    /// Time spent parsing.
    pub parse_time: Duration,
    /// Time spent building (replaying, checking, building the BVHs).
    pub build_time: Duration,
    /// The other files the scene reads (its `texture` images and `obj` meshes), as their paths
    /// were tried, whether or not they could be read, each once, in the order of the scene's
    /// lines: what a preview watches besides the scene file.
    pub inputs: Vec<std::path::PathBuf>,
}

/// The pipeline from a file's bytes to a scene: parse, replay and check, assemble. Every line
/// that parsed is checked even when others did not, so one run reports every error.
///
/// `report(diagnostics, sources)` is called as soon as a batch of diagnostics is known, with the
/// files they point into: once after the commands have been checked, and once more (with the
/// files' names but not their texts; these point at no line) after the acceleration structures
/// are built. The texts and the commands are freed in between, which bounds the peak memory of
/// large scenes.
pub fn load(
    file_name: &str,
    source: Vec<u8>,
    options: BuildOptions,
    mut report: impl FnMut(&Diagnostics, &Sources),
) -> Loaded {
    let t0 = Instant::now();
    let (mut desc, mut diags) = scene_file::parse(file_name, source);
    let inputs = load_meshes(&mut desc, file_name, &mut diags);
    if options.strict {
        diags.make_strict();
    }
    let parse_time = t0.elapsed();
    let t0 = Instant::now();
    let options = BuildOptions {
        incomplete: diags.has_errors(),
        ..options
    };
    let (mut interpreted, mut more) = build::interpret(&desc, options);
    if options.strict {
        more.make_strict();
        if more.has_errors() {
            interpreted = None;
        }
    }
    diags.extend(more);
    diags.sort_by_place();
    report(&diags, &desc.sources());
    drop(desc);
    let scene = interpreted.and_then(|i| {
        let (scene, more) = i.assemble(options);
        report(&more, &Sources::one(file_name, &[]));
        diags.extend(more);
        scene
    });
    Loaded {
        scene,
        diagnostics: diags,
        parse_time,
        build_time: t0.elapsed(),
        inputs,
    }
}

/// Reads and parses the OBJ files the scene's `obj` lines name (relative to the scene file's
/// folder), each as a source file of its own, so that its problems are reported with its own
/// `file:line:col`. Returns the paths tried (`Loaded::inputs`).
fn load_meshes(desc: &mut SceneDesc, file_name: &str, diags: &mut Diagnostics) -> Vec<PathBuf> {
    let folder = Path::new(file_name).parent().unwrap_or(Path::new(""));
    // The meshes and images the scene names, and every path tried, once, in the order of the
    // scene's lines (one pass over the commands, which a big scene has millions of).
    let (mut wanted, mut images) = (Vec::new(), Vec::new());
    let mut inputs: Vec<PathBuf> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for c in &desc.commands {
        let (path, list) = match &c.kind {
            scene_file::CommandKind::Obj(p) => (p, &mut wanted),
            scene_file::CommandKind::Texture(p) if p != "none" => (p, &mut images),
            _ => continue,
        };
        list.push((path.clone(), c.loc));
        let full = folder.join(path);
        if seen.insert(full.clone()) {
            inputs.push(full);
        }
    }
    for (path, loc) in images {
        let full = folder.join(&path);
        match image::open(&full) {
            Ok(img) => {
                let rgb = img.to_rgb8();
                let texels = rgb
                    .pixels()
                    .map(|p| math::Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) / 255.0)
                    .collect();
                desc.images.push(Some(textures::Texture::Image {
                    width: rgb.width(),
                    height: rgb.height(),
                    texels,
                }));
            }
            Err(e) => {
                let msg = format!("cannot read the texture '{}': {e}", full.display());
                diags.push(Diagnostic::error(desc.token_span(loc, 1), msg));
                desc.images.push(None);
            }
        }
    }
    for (path, loc) in wanted {
        let full = folder.join(&path);
        match read_bounded(&full, "an OBJ file") {
            Ok(bytes) => {
                let id = scene_file::FileId(desc.files.len().min(u16::MAX as usize) as u16);
                let (mesh, more) = import::obj::parse(id, &bytes);
                desc.files.push(scene_file::SourceFile {
                    name: full.display().to_string(),
                    text: bytes,
                });
                diags.extend(more);
                desc.meshes.push(Some(mesh));
            }
            Err(msg) => {
                diags.push(Diagnostic::error(desc.token_span(loc, 1), msg));
                desc.meshes.push(None);
            }
        }
    }
    inputs
}

/// `load` for text in memory, collecting the rendered diagnostics (without colour) instead of
/// printing them: the scene, or every diagnostic as text.
pub fn load_text(file_name: &str, text: &[u8], options: BuildOptions) -> (Option<Scene>, String) {
    let mut messages = String::new();
    let loaded = load(file_name, text.to_vec(), options, |d, src| {
        messages.push_str(&d.render(src, false))
    });
    (loaded.scene, messages)
}

/// Renders a scene's text at its own size with the Whitted integrator, on all cores, with the
/// BVHs validated: the shortest path from text to pixels, for tests and examples.
pub fn render_str(text: &str) -> Result<film::Film, String> {
    let options = BuildOptions {
        validate_bvh: true,
        ..Default::default()
    };
    let (scene, messages) = load_text("<string>", text.as_bytes(), options);
    let scene = scene.ok_or(messages)?;
    let opts = render::RenderOptions::new(scene.width, scene.height, 0);
    let out = render::render_scene(&scene, integrators::Whitted::default(), &opts)
        .map_err(|e| Diagnostic::file_error(e.to_string()).message)?;
    Ok(out.film)
}

/// What the fuzz target runs on arbitrary bytes, and the tests that replay its corpus: the
/// pipeline with BVH validation, every diagnostic rendered, and when the scene builds a 5x4
/// image (one 4x4 packet block and an edge column of single rays) rendered twice, by the Whitted
/// loop and by the scene's own integrator at up to two samples a pixel, once with each packet
/// kernel this CPU runs, every kernel giving the same bits. Nothing in it may panic or hang.
/// Returns whether the scene built.
pub fn exercise(data: &[u8]) -> bool {
    let options = BuildOptions {
        validate_bvh: true,
        ..Default::default()
    };
    let loaded = load("fuzz.test", data.to_vec(), options, |d, src| {
        let _ = d.render(src, true);
    });
    let Some(mut scene) = loaded.scene else {
        return false;
    };
    assert!(
        !loaded.diagnostics.has_errors(),
        "a scene with errors was built"
    );
    let opts = render::RenderOptions::new(5, 4, 1);
    // The Whitted loop, and the scene's own integrator through the sample loop (two samples a
    // pixel, so that the Monte Carlo integrators' code is reached too), with every kernel.
    let integrator = integrators::for_scene(&scene, integrators::Whitted::default());
    let range = render::SampleRange::all(scene.settings.spp.min(2), 0);
    // A scene may rightly ask for billions of light samples a pixel; the fuzzer cannot wait.
    scene.settings.light_samples = scene.settings.light_samples.min(16);
    let mut first: Option<Vec<u32>> = None;
    for kernel in accel::packet16::Kernel::available() {
        scene.kernel = kernel;
        let whitted = render::render(&scene, &integrators::Whitted::default(), &opts)
            .expect("a one-thread pool");
        let sampled = render::render_samples(&scene, integrator.as_ref(), &opts, range)
            .expect("a one-thread pool and a 5x4 image");
        // Both images' bits, one after the other.
        let bits: Vec<u32> = whitted
            .film
            .pixels
            .iter()
            .chain(&sampled.output.film.pixels)
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect();
        match &first {
            None => first = Some(bits),
            Some(f) => assert!(
                *f == bits,
                "the {} kernel renders differently",
                kernel.name()
            ),
        }
    }
    true
}

/// What the OBJ fuzz target runs on arbitrary bytes (and the corpus replay with it): the OBJ
/// parser, every diagnostic rendered, and every face corner checked to lie inside the mesh.
/// Nothing in it may panic. Returns how many triangles the mesh has.
pub fn exercise_obj(data: &[u8]) -> usize {
    let (mesh, diags) = import::obj::parse(scene_file::FileId(1), data);
    let mut sources = Sources::one("fuzz.test", b"obj fuzz.obj\n");
    sources.add("fuzz.obj", data);
    let _ = diags.render(&sources, false);
    for t in &mesh.triangles {
        for c in t {
            assert!(
                (c.position as usize) < mesh.positions.len(),
                "a corner outside the mesh"
            );
            assert!(c.normal.is_none_or(|n| (n as usize) < mesh.normals.len()));
        }
    }
    mesh.triangles.len()
}

#[cfg(test)]
mod tests {
    use super::{MAX_LINE_BYTES, read_scene_file};

    /// `text` as a scene file of its own, read back.
    fn read(name: &str, text: &[u8]) -> Result<Vec<u8>, String> {
        let dir = std::env::temp_dir().join(format!("glint-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let got = read_scene_file(&path);
        let _ = std::fs::remove_file(&path);
        got
    }

    #[test]
    fn a_file_comes_back_whole_across_reads() {
        // Lines of every length up to the longest allowed (its newline included), across the
        // reads' boundaries.
        let mut text = Vec::new();
        for len in [
            1,
            5,
            MAX_LINE_BYTES - 1,
            3,
            MAX_LINE_BYTES,
            7,
            MAX_LINE_BYTES / 2,
        ] {
            text.extend(std::iter::repeat_n(b'#', len - 1));
            text.push(b'\n');
        }
        text.extend_from_slice(b"no newline at the end");
        assert!(read("whole.test", &text) == Ok(text.clone()));
    }

    #[test]
    fn a_file_big_enough_to_be_faulted_in_first_comes_back_whole() {
        // Over PREFAULT_BYTES, with no two lines alike, so that a page left as the prefault
        // wrote it (a zero) or read into the wrong place shows.
        let mut text = Vec::new();
        let mut k = 0u64;
        while text.len() < super::PREFAULT_BYTES + (3 << 20) {
            text.extend_from_slice(format!("vertex {k} {} {}\n", k * 7, k % 13).as_bytes());
            k += 1;
        }
        assert!(read("big.test", &text) == Ok(text.clone()));
        // The prefault writes only the spare capacity, and leaves the length as it was.
        let mut data = Vec::with_capacity(super::PREFAULT_BYTES + 5000);
        data.extend_from_slice(b"kept");
        let cap = data.capacity();
        super::prefault(&mut data);
        assert_eq!((data.as_slice(), data.capacity()), (&b"kept"[..], cap));
    }

    #[test]
    fn the_line_that_is_too_long_is_named_wherever_the_reads_cut_it() {
        for (before, long) in [
            (0, MAX_LINE_BYTES + 1),
            (10, MAX_LINE_BYTES + 1),
            (MAX_LINE_BYTES - 1, MAX_LINE_BYTES + 1),
            (3 * MAX_LINE_BYTES / 2, 2 * MAX_LINE_BYTES),
        ] {
            // Short lines filling `before` bytes, then the long one (newline included).
            let mut text = Vec::new();
            let mut lines = 0;
            while text.len() + 4 <= before {
                text.extend_from_slice(b"ab\n");
                lines += 1;
            }
            text.extend(std::iter::repeat_n(b'x', long - 1));
            text.extend_from_slice(b"\nsphere 0 0 0 1\n");
            let err = read("long.test", &text).unwrap_err();
            assert!(
                err.starts_with(&format!("line {} of ", lines + 1))
                    && err.contains("longer than 1 MiB"),
                "{before} then {long}: {err}"
            );
        }
    }

    #[test]
    fn a_nul_byte_is_found_where_it_is() {
        let mut text = vec![b'#'; 3 * MAX_LINE_BYTES / 2];
        text[MAX_LINE_BYTES + 17] = 0;
        let err = read("nul.test", &text).unwrap_err();
        assert!(
            err.contains(&format!("NUL byte (at byte {})", MAX_LINE_BYTES + 17)),
            "{err}"
        );
    }
}

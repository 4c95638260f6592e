//! Glint renders scenes written in the line-based format of the classic "simple ray tracer"
//! course assignment.
//!
//! Data flows one way. [`scene_file::parse`] turns the file's bytes into a [`SceneDesc`]: plain
//! data, one command per line with its location, and every diagnostic found. [`scene::build`]
//! interprets it (transform stack, material state, vertex piles), reports problems at the line
//! that caused them, and produces a [`Scene`]: world-space shapes in a BVH, lights and camera.
//! [`render::render`] runs an [`integrators::Integrator`] over the image in tiles on all cores
//! and fills a [`film::Film`], which [`output`] quantises and writes as PNG, PPM or TGA.

// `!(x > 0.0)` is how this code rejects NaN along with the out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accel;
pub mod camera;
pub mod compare;
pub mod film;
pub mod generate;
pub mod geometry;
pub mod integrators;
pub mod lights;
pub mod materials;
pub mod math;
pub mod output;
pub mod render;
pub mod scene;
pub mod scene_file;
#[cfg(test)]
mod test_rng;

pub use scene::Scene;
pub use scene_file::SceneDesc;

use scene_file::{Diagnostic, Diagnostics};
use std::path::Path;

/// Reads a scene file. Directories, missing files and unreadable files are errors that name it.
pub fn read_scene_file(path: &Path) -> Result<Vec<u8>, String> {
    if path.is_dir() {
        return Err(format!(
            "'{}' is a directory, not a scene file",
            path.display()
        ));
    }
    std::fs::read(path).map_err(|e| format!("cannot read '{}': {e}", path.display()))
}

/// Parses and builds scene text: the scene when there was no error, and all diagnostics (those
/// of the lines that parsed are checked even when others did not).
pub fn load_str(
    file_name: &str,
    source: Vec<u8>,
    options: scene::BuildOptions,
) -> (SceneDesc, Option<Scene>, Diagnostics) {
    let (desc, mut diags) = scene_file::parse(file_name, source);
    let options = scene::BuildOptions {
        incomplete: diags.has_errors(),
        ..options
    };
    let (scene, build_diags) = scene::build(&desc, options);
    diags.extend(build_diags);
    (desc, scene, diags)
}

/// Renders a scene's text at its own size with the Whitted integrator, on all cores: the
/// shortest path from text to pixels, for tests and examples.
pub fn render_str(text: &str) -> Result<film::Film, Vec<Diagnostic>> {
    let (_, scene, diags) = load_str(
        "<string>",
        text.as_bytes().to_vec(),
        scene::BuildOptions {
            validate_bvh: true,
            ..Default::default()
        },
    );
    let scene = scene.ok_or(diags.items)?;
    let opts = render::RenderOptions {
        width: scene.width,
        height: scene.height,
        threads: 0,
        progress: false,
        cancel: None,
    };
    let out = render::render(&scene, &integrators::Whitted::default(), &opts)
        .map_err(|e| vec![Diagnostic::file_error(e.to_string())])?;
    Ok(out.film)
}

/// What the fuzz target runs on arbitrary bytes, and the tests that replay its corpus: parse,
/// build with BVH validation, render every diagnostic, and render a 5x4 image when the scene
/// builds. Nothing in it may panic or hang. Returns whether the scene built.
pub fn exercise(data: &[u8]) -> bool {
    let (desc, scene, diags) = load_str(
        "fuzz.test",
        data.to_vec(),
        scene::BuildOptions {
            validate_bvh: true,
            ..Default::default()
        },
    );
    let _ = diags.render("fuzz.test", &desc.source, true);
    let Some(scene) = scene else { return false };
    assert!(!diags.has_errors(), "a scene with errors was built");
    // One 4x4 block (the packet path) and an edge column (the single-ray path).
    let opts = render::RenderOptions {
        width: 5,
        height: 4,
        threads: 1,
        progress: false,
        cancel: None,
    };
    render::render(&scene, &integrators::Whitted::default(), &opts).expect("a one-thread pool");
    true
}

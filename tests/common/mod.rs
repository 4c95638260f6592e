//! Shared test helpers: finding the course's scenes, rendering through the library, comparing.

#![allow(dead_code)]

use glint::film::Film;
use glint::integrators::Whitted;
use glint::render::{RenderOptions, render_scene};
use glint::{BuildOptions, Scene};
use std::path::{Path, PathBuf};

#[allow(unused_imports)]
pub use glint::sampling::Rng;

/// Build options for tests: the BVHs validated after every build.
pub fn validating() -> BuildOptions {
    BuildOptions {
        validate_bvh: true,
        ..Default::default()
    }
}

/// Builds a scene from its text (BVHs validated), or panics with its diagnostics.
pub fn scene(text: &str) -> Scene {
    scene_named("test.test", text.as_bytes())
}

/// `scene`, for the bytes of a file called `name`.
pub fn scene_named(name: &str, bytes: &[u8]) -> Scene {
    let (scene, messages) = glint::load_text(name, bytes, validating());
    scene.unwrap_or_else(|| panic!("{name} did not build:\n{messages}"))
}

/// Every diagnostic for `text`, rendered as the command line prints them (without colour), and
/// whether the scene built.
pub fn diagnostics(name: &str, text: &[u8]) -> (String, bool) {
    let (scene, messages) = glint::load_text(name, text, validating());
    (messages, scene.is_some())
}

/// The folder of the course's official scenes, or `None` (after saying so loudly) when it is
/// absent. With `GLINT_REQUIRE_TESTSCENES=1` an absent folder fails the test instead.
pub fn testscenes() -> Option<PathBuf> {
    let dir = std::env::var_os("GLINT_TESTSCENES")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/testscenes"));
    if dir.join("scene7.test").is_file() {
        return Some(dir);
    }
    assert!(
        !required("GLINT_REQUIRE_TESTSCENES"),
        "GLINT_REQUIRE_TESTSCENES is set but the course test scenes are not at {}",
        dir.display()
    );
    skipped(&format!(
        "the course test scenes are not at {} (set GLINT_TESTSCENES)",
        dir.display()
    ));
    None
}

/// Whether an environment variable asks for something to be required: `1`, `true`, `yes` or
/// `on`, in any case.
pub fn required(var: &str) -> bool {
    std::env::var(var).is_ok_and(|v| {
        matches!(
            v.trim().to_ascii_lowercase().as_str(),
            "1" | "true" | "yes" | "on"
        )
    })
}

/// Says loudly that a test skipped: straight to the process's stderr, past libtest's capture
/// (which swallows `eprintln!` of a passing test), so that the run shows it.
pub fn skipped(why: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "\n*** SKIPPED: {why} ***\n");
}

/// Parses, builds (validating the BVH) and renders a scene file at its own size.
pub fn render_file(path: &Path, threads: usize) -> Film {
    let source = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let scene = scene_named(&path.display().to_string(), &source);
    let opts = RenderOptions::new(scene.width, scene.height, threads);
    render_scene(&scene, Whitted::default(), &opts)
        .expect("thread pool")
        .film
}

pub fn film_to_image(film: &Film) -> image::RgbImage {
    image::RgbImage::from_raw(film.width, film.height, film.to_rgb8()).expect("size matches")
}

/// Where failing tests leave images for a person to look at.
pub fn failure_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/test-failures");
    let _ = std::fs::create_dir_all(&dir);
    dir
}

/// A fresh, empty scratch directory under target/ for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target/cli-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The walls of the cube [-1, 1]³ as scene text: eight vertices and twelve triangles wound to
/// face inward (a closed room, for furnace tests). Material commands go before it.
pub fn inward_cube() -> String {
    let mut walls = String::from("maxverts 8\n");
    for z in [-1, 1] {
        for y in [-1, 1] {
            for x in [-1, 1] {
                walls.push_str(&format!("vertex {x} {y} {z}\n"));
            }
        }
    }
    // The cube's six faces, two triangles each, wound to face inward.
    for [a, b, c, d] in [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ] {
        walls.push_str(&format!("tri {a} {b} {c}\ntri {a} {c} {d}\n"));
    }
    walls
}

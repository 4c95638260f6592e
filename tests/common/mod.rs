//! Shared test helpers: finding the course's scenes, rendering through the library, comparing.

#![allow(dead_code)]

use glint::film::Film;
use glint::integrators::Whitted;
use glint::render::{render, RenderOptions};
use glint::scene::BuildOptions;
use std::path::{Path, PathBuf};

/// The folder of the course's official scenes, or `None` (after saying so loudly) when it is
/// absent. With `GLINT_REQUIRE_TESTSCENES=1` an absent folder fails the test instead.
pub fn testscenes() -> Option<PathBuf> {
    let dir = std::env::var_os("GLINT_TESTSCENES")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/testscenes"));
    if dir.join("scene7.test").is_file() {
        return Some(dir);
    }
    let require = std::env::var("GLINT_REQUIRE_TESTSCENES").is_ok_and(|v| v == "1");
    assert!(
        !require,
        "GLINT_REQUIRE_TESTSCENES=1 but the course test scenes are not at {}",
        dir.display()
    );
    eprintln!(
        "\n*** SKIPPED: the course test scenes are not at {} (set GLINT_TESTSCENES) ***\n",
        dir.display()
    );
    None
}

/// Parses, builds (validating the BVH) and renders a scene file at its own size.
pub fn render_file(path: &Path, threads: usize) -> Film {
    let source = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let name = path.display().to_string();
    let (desc, scene, diags) = glint::load_str(
        &name,
        source,
        BuildOptions {
            validate_bvh: true,
            ..Default::default()
        },
    );
    let scene = scene.unwrap_or_else(|| {
        let text: String = diags
            .items
            .iter()
            .map(|d| d.render(&name, &desc.source, false))
            .collect();
        panic!("{name} did not build:\n{text}")
    });
    let opts = RenderOptions {
        width: scene.width,
        height: scene.height,
        threads,
        progress: false,
        cancel: None,
    };
    render(&scene, &Whitted::default(), &opts)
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

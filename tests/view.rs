//! The live preview (`glint view`): its logic headless (the stages a view refines in end in
//! exactly the file render; the camera moves; the camera line reads back as the same camera),
//! and the window itself under Xvfb: it opens, shows the scene pixel for pixel as the file
//! render, draws its overlay on `H`, prints the camera line on `C`, keeps its image through an
//! edit with an error and reloads after a good one, and closes on Escape with status 0. The
//! window test is skipped loudly without Xvfb, xdotool and xwd, and required where the course
//! scenes are (`.ci/run` installs them).

mod common;

use glint::integrators::Whitted;
use glint::math::Vec3;
use glint::preview::overlay;
use glint::preview::{Refiner, Stage, View, stages, to_window};
use glint::render::{RenderOptions, render_scene};
use glint::settings::IntegratorKind;
use std::path::Path;
use std::process::Command;

const WHITTED: &str = "size 40 30\ncamera 0 0 4 0 0 0 0 1 0 40\npoint 2 3 4 1 1 1\n\
    diffuse 0.7 0.3 0.2\nspecular 0.3 0.3 0.3\nshininess 20\nsphere 0 0 0 1\n\
    maxverts 4\nvertex -3 -1 -3\nvertex 3 -1 -3\nvertex 3 -1 3\nvertex -3 -1 3\n\
    diffuse 0.4 0.4 0.4\ntri 0 2 1\ntri 0 3 2\n";

fn file_render(scene: &glint::Scene) -> Vec<u8> {
    let opts = RenderOptions::new(scene.width, scene.height, 2);
    render_scene(scene, Whitted::default(), &opts)
        .unwrap()
        .film
        .to_rgb8()
}

fn refine(scene: &glint::Scene) -> Vec<glint::preview::Frame> {
    let mut r = Refiner::new(scene, false);
    let mut frames = Vec::new();
    while let Some(f) = r.step(scene, 2, None, None) {
        frames.push(f.unwrap());
    }
    frames
}

#[test]
fn a_ray_traced_view_refines_coarse_to_the_exact_file_render() {
    let scene = common::scene(WHITTED);
    assert_eq!(
        stages(&scene, false),
        [
            Stage::Coarse(8),
            Stage::Coarse(4),
            Stage::Coarse(2),
            Stage::Coarse(1)
        ]
    );
    let frames = refine(&scene);
    let sizes: Vec<_> = frames
        .iter()
        .map(|f| (f.film.width, f.film.height))
        .collect();
    assert_eq!(sizes, [(5, 3), (10, 7), (20, 15), (40, 30)]);
    assert!(frames.iter().rev().skip(1).all(|f| !f.last));
    let last = frames.last().unwrap();
    assert!(last.last);
    assert_eq!(last.film.to_rgb8(), file_render(&scene));
    // Low-resolution mode stops at the coarse frames.
    assert!(
        stages(&scene, true)
            .iter()
            .all(|s| matches!(s, Stage::Coarse(n) if *n > 1))
    );
}

#[test]
fn a_monte_carlo_view_adds_passes_up_to_the_exact_file_render() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(root.join("scenes/cornell-small.test")).unwrap();
    let scene = common::scene_named("cornell-small.test", &bytes);
    let spp = scene.settings.spp;
    assert!(spp >= 4, "the scene takes several samples a pixel");
    let st = stages(&scene, false);
    assert_eq!(st[0], Stage::Coarse(4));
    // The sampled stages cover 0..spp once each, in order.
    let mut next = 0;
    for s in &st[1..] {
        let Stage::Samples { first, end } = *s else {
            panic!("{s:?}")
        };
        assert_eq!(first, next);
        assert!(end > first);
        next = end;
    }
    assert_eq!(next, spp);
    let frames = refine(&scene);
    let spps: Vec<u32> = frames[1..].iter().map(|f| f.spp).collect();
    assert!(spps.windows(2).all(|w| w[0] < w[1]), "{spps:?}");
    let last = frames.last().unwrap();
    assert_eq!(last.spp, spp);
    // Exact sums: the preview's last frame is the file render, byte for byte.
    assert_eq!(last.film.to_rgb8(), file_render(&scene));
}

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

#[test]
fn the_camera_orbits_pans_zooms_and_its_line_reads_back() {
    let scene = common::scene(WHITTED);
    let home = View::new(scene.camera, 4.0);
    assert!(close(home.target, Vec3::ZERO, 1e-5));
    let d = |v: &View| (v.camera.eye - v.target).length();
    // Orbiting keeps the distance and the target, and turning back returns.
    let o = home.orbit(0.7, 0.3);
    assert!((d(&o) - 4.0).abs() < 1e-4);
    assert!(close(o.target, home.target, 1e-6));
    assert!(!close(o.camera.eye, home.camera.eye, 0.1));
    assert!(close(
        o.camera.w,
        (o.camera.eye - o.target).normalize(),
        1e-5
    ));
    let back = o.orbit(0.0, -0.3).orbit(-0.7, 0.0);
    assert!(
        close(back.camera.eye, home.camera.eye, 1e-3),
        "{:?}",
        back.camera.eye
    );
    // Zooming halves the distance and never reaches the target.
    assert!((d(&home.zoom(0.5)) - 2.0).abs() < 1e-4);
    assert!(d(&home.zoom(5.0)) > 0.0);
    // Panning moves eye and target together, sideways.
    let p = home.pan(0.25, 0.0);
    assert!(close(p.target, Vec3::new(1.0, 0.0, 0.0), 1e-5));
    assert!(close(p.camera.w, home.camera.w, 1e-6));
    // The printed camera line, put in the scene, is the same camera.
    let line = o.camera_line();
    let text = WHITTED.replace("camera 0 0 4 0 0 0 0 1 0 40", &line);
    let again = common::scene(&text).camera;
    assert!(close(again.eye, o.camera.eye, 1e-5), "{line}");
    assert!(close(again.w, o.camera.w, 1e-5), "{line}");
    assert!(close(again.v, o.camera.v, 1e-5), "{line}");
    assert!((again.tan_half_fovy - o.camera.tan_half_fovy).abs() < 1e-6);
}

#[test]
fn frames_fill_the_window_keeping_their_aspect() {
    let mut film = glint::film::Film::new(4, 2);
    film.pixels[1] = Vec3::new(1.0, 0.0, 0.0);
    // A window three times the size: each pixel a 3x3 block.
    let w = to_window(&film, 12, 6);
    assert_eq!(w[3], 0xFF0000);
    assert_eq!(w[5 + 2 * 12], 0xFF0000);
    assert_eq!(w[6], 0);
    // A taller window: centred, black bars above and below.
    let w = to_window(&film, 4, 4);
    assert_eq!(w[1], 0);
    assert_eq!(w[4 + 1], 0xFF0000);
    assert_eq!(w.len(), 16);
    // Degenerate sizes never panic.
    assert!(to_window(&film, 0, 0).is_empty());
}

#[test]
fn the_overlay_shows_the_title_s_figures_the_integrator_and_the_keys() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(root.join("scenes/cornell-small.test")).unwrap();
    let scene = common::scene_named("cornell-small.test", &bytes);
    let frame = refine(&scene).pop().unwrap();
    let t = glint::preview::title("cornell-small.test", &frame, 8, 0.5, None);
    let lines = glint::preview::overlay_lines(&t, IntegratorKind::PathTracer, false);
    assert_eq!(lines[0], "cornell-small.test");
    let mrays = frame.counters.total() as f64 / 0.5 / 1e6;
    assert_eq!(
        lines[1],
        format!("48x32  8/8 spp  {mrays:.1} Mrays/s  done")
    );
    assert_eq!(lines[2], "integrator pathtracer");
    assert!(lines[4].contains("H overlay") && lines[4].contains("Q quit"));
    let low = glint::preview::overlay_lines(&t, IntegratorKind::Direct, true);
    assert_eq!(low[2], "integrator direct  (low resolution)");
    // Every character it shows is in the font (none drawn as the box).
    for line in &lines {
        for c in line.chars() {
            assert_ne!(
                overlay::glyph(c),
                overlay::glyph('\u{fffd}'),
                "{c:?} in {line:?}"
            );
        }
    }
}

#[test]
fn a_view_watches_the_scene_and_the_textures_and_meshes_it_reads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = common::scratch("view-watch");
    let assets = root.join("scenes/assets");
    std::fs::copy(assets.join("grid.png"), dir.join("grid.png")).unwrap();
    std::fs::copy(assets.join("cube.obj"), dir.join("cube.obj")).unwrap();
    let scene = dir.join("watched.test");
    // A texture named twice, "none", a mesh, and a mesh that is not there (an error).
    let text = "size 8 8\ncamera 0 0 5 0 0 0 0 1 0 45\npoint 0 0 5 1 1 1\n\
                texture grid.png\nobj cube.obj\ntexture none\ntexture grid.png\nobj gone.obj\n";
    std::fs::write(&scene, text).unwrap();
    let loaded = glint::load(
        &scene.display().to_string(),
        text.as_bytes().to_vec(),
        glint::build::BuildOptions::default(),
        |_, _| {},
    );
    assert!(loaded.scene.is_none(), "gone.obj is an error");
    let (grid, cube, gone) = (
        dir.join("grid.png"),
        dir.join("cube.obj"),
        dir.join("gone.obj"),
    );
    assert_eq!(loaded.inputs, [grid.clone(), cube.clone(), gone.clone()]);

    let files = std::iter::once(scene.clone()).chain(loaded.inputs);
    let watched = glint::preview::Watched::new(files);
    assert_eq!(watched.changed(), None);
    let later = |f: &Path| {
        let t = std::fs::metadata(f).unwrap().modified().unwrap();
        let file = std::fs::File::options().write(true).open(f).unwrap();
        file.set_modified(t + std::time::Duration::from_secs(2))
            .unwrap();
    };
    // An edited texture or mesh is a change, as an edited scene is.
    for f in [&grid, &cube, &scene] {
        let w = glint::preview::Watched::new(watched.files().map(Path::to_path_buf));
        later(f);
        assert_eq!(w.changed(), Some(f.as_path()));
        let again = glint::preview::Watched::new(w.files().map(Path::to_path_buf));
        assert_eq!(again.changed(), None);
    }
    // So are a file that goes and the missing one that comes.
    let w = glint::preview::Watched::new(watched.files().map(Path::to_path_buf));
    std::fs::copy(&cube, &gone).unwrap();
    assert_eq!(w.changed(), Some(gone.as_path()));
    let w = glint::preview::Watched::new(w.files().map(Path::to_path_buf));
    std::fs::remove_file(&grid).unwrap();
    assert_eq!(w.changed(), Some(grid.as_path()));
}

fn have(tool: &str) -> bool {
    Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {tool}"))
        .output()
        .is_ok_and(|o| o.status.success())
}

/// A 32-bit ZPixmap XWD file (what `xwd` writes of a 24-bit display) as RGB rows.
fn read_xwd(bytes: &[u8]) -> (usize, usize, Vec<[u8; 3]>) {
    let field = |i: usize| u32::from_be_bytes(bytes[i * 4..i * 4 + 4].try_into().unwrap());
    let (header, format, width, height) = (field(0), field(2), field(4), field(5));
    let (byte_order, bpp, line) = (field(7), field(11), field(12));
    let (masks, ncolors) = ([field(14), field(15), field(16)], field(19));
    assert_eq!(format, 2, "ZPixmap");
    assert_eq!(bpp, 32, "32 bits a pixel");
    let start = header as usize + ncolors as usize * 12;
    let mut px = Vec::new();
    for y in 0..height as usize {
        for x in 0..width as usize {
            let k = start + y * line as usize + x * 4;
            let b: [u8; 4] = bytes[k..k + 4].try_into().unwrap();
            let v = if byte_order == 0 {
                u32::from_le_bytes(b)
            } else {
                u32::from_be_bytes(b)
            };
            px.push(masks.map(|m| ((v & m) >> m.trailing_zeros()) as u8));
        }
    }
    (width as usize, height as usize, px)
}

#[test]
fn the_window_shows_the_scene_and_closes_on_escape() {
    let tools = ["xvfb-run", "Xvfb", "xdotool", "xwd"];
    if let Some(missing) = tools.iter().find(|t| !have(t)) {
        assert!(
            !common::required("GLINT_REQUIRE_TESTSCENES"),
            "{missing} is required here (apt-get install xvfb xdotool x11-apps)"
        );
        common::skipped(&format!(
            "{missing} is not installed; the preview window was not tested"
        ));
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = common::scratch("view");
    let (shot, log) = (dir.join("window.xwd"), dir.join("view.log"));
    let overlay_shot = dir.join("overlay.xwd");
    // A copy, which the script edits to check reloading.
    let copy = dir.join("cornell-small.test");
    std::fs::copy(root.join("scenes/cornell-small.test"), &copy).unwrap();
    let o = Command::new("timeout")
        .arg("120")
        .arg("xvfb-run")
        .args(["-a", "-s", "-screen 0 1024x768x24"])
        .arg(root.join("tests/scripts/view_under_xvfb.sh"))
        .arg(env!("CARGO_BIN_EXE_glint"))
        .arg(&copy)
        .arg(&shot)
        .arg(&overlay_shot)
        .arg(&log)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&o.stdout).to_string();
    let printed = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(
        said.contains("exit 0"),
        "{said}\n{printed}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(printed.contains("view complete: 48x32, 8 samples a pixel"));
    assert!(
        printed.starts_with("glint view: H shows the figures and the keys"),
        "{printed}"
    );
    // The broken edit was reported with its line and the image kept; the good one reloaded.
    assert!(
        printed.contains("keeping the last good image") && printed.contains(":16:"),
        "{printed}"
    );
    assert!(
        printed.lines().any(|l| l.starts_with("reloaded ")),
        "{printed}"
    );
    assert!(
        printed.lines().any(|l| l.starts_with("camera 0 1 3 ")),
        "{printed}"
    );
    // The window is the 48x32 image in 10x10 blocks, each the file render's pixel.
    let (w, h, px) = read_xwd(&std::fs::read(&shot).unwrap());
    assert_eq!((w, h), (480, 320));
    let bytes = std::fs::read(root.join("scenes/cornell-small.test")).unwrap();
    let scene = common::scene_named("cornell-small.test", &bytes);
    let reference = file_render(&scene);
    let mut differing = 0;
    for y in 0..32 {
        for x in 0..48 {
            let k = (y * 48 + x) * 3;
            if px[(y * 10 + 5) * w + x * 10 + 5] != reference[k..k + 3] {
                differing += 1;
            }
        }
    }
    assert_eq!(differing, 0, "pixels of the window unlike the file render");
    // With the overlay (H): the pixels that changed are the text, white, and the box behind
    // it, the image darkened, all in the box's rows; its first line is the scene's name, pixel
    // for pixel as the overlay draws it.
    let (ow, oh, over) = read_xwd(&std::fs::read(&overlay_shot).unwrap());
    assert_eq!((ow, oh), (w, h));
    let lines = vec!["x".to_string(); 5];
    let (_, _, _, box_bottom) = overlay::text_box(&lines, overlay::scale_for(w));
    let rgb = |p: [u8; 3]| u32::from(p[0]) << 16 | u32::from(p[1]) << 8 | u32::from(p[2]);
    let mut name = vec![0u32; w * h];
    overlay::draw(&mut name, w, h, &["cornell-small.test".to_string()]);
    let top = overlay::MARGIN + overlay::PADDING;
    let name_rows = top..top + overlay::GLYPH_H;
    let (mut text, mut dark) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let (before, after) = (rgb(px[y * w + x]), rgb(over[y * w + x]));
            if name_rows.contains(&y) {
                assert_eq!(
                    after == overlay::TEXT,
                    name[y * w + x] == overlay::TEXT,
                    "the name's pixel ({x}, {y})"
                );
            }
            if after == before {
                continue;
            }
            assert!(y < box_bottom, "pixel ({x}, {y}) changed below the overlay");
            if after == overlay::TEXT {
                text += 1;
            } else {
                assert_eq!(after, overlay::darkened(before), "pixel ({x}, {y})");
                dark += 1;
            }
        }
    }
    // Five lines of text; the box shows where it lies over the light (the rest of that corner
    // is black, which darkening leaves as it is).
    assert!(
        text > 1000 && dark > 1000,
        "{text} text and {dark} box pixels"
    );
}

#[test]
fn without_a_display_it_says_so_and_exits_with_a_usage_error() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .arg("view")
        .arg(root.join("scenes/cornell-small.test"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cannot open a window") && err.contains("display"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn the_ray_tracers_full_stage_hands_over_every_band_of_tiles_once() {
    let scene = common::scene(WHITTED);
    let got = std::sync::Mutex::new(Vec::new());
    let collect = |y0: u32, px: &[Vec3]| got.lock().unwrap().push((y0, px.to_vec()));
    let mut r = Refiner::new(&scene, false);
    let mut last = None;
    while let Some(f) = r.step(&scene, 2, None, Some(&collect)) {
        last = Some(f.unwrap());
    }
    let last = last.unwrap();
    let mut bands = got.into_inner().unwrap();
    bands.sort_by_key(|b| b.0);
    // Only the full-size stage reports bands: rows 0-15 and 16-29 of the 40x30 image.
    let starts: Vec<u32> = bands.iter().map(|b| b.0).collect();
    assert_eq!(starts, [0, 16]);
    let joined: Vec<Vec3> = bands.into_iter().flat_map(|b| b.1).collect();
    assert_eq!(
        joined, last.film.pixels,
        "the bands make up the final frame"
    );
}

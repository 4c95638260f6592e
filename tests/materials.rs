//! Glass, quads, planes and the thin lens: known answers and conservation.

mod common;

use glint::integrators::{Whitted, for_scene};
use glint::render::{RenderOptions, SampleRange, render_samples};

fn film(text: &str) -> Vec<[f32; 3]> {
    let film = glint::render_str(text).unwrap_or_else(|e| panic!("{e}"));
    film.pixels.iter().map(|p| p.to_array()).collect()
}

const BACKDROP: &str = "size 32 24\ncamera 0 0 5 0 0 0 0 1 0 40\nmaxdepth 8\n\
    ambient 0.3 0.6 0.9\nquad -20 -20 -3 40 0 0 0 40 0\n";

/// A transparent sphere of index 1 bends nothing and reflects nothing: the ray tracer sees
/// straight through it.
#[test]
fn glass_of_index_one_is_invisible_to_the_ray_tracer() {
    let without = film(BACKDROP);
    let with = film(&format!(
        "{BACKDROP}ambient 0 0 0\ntransparency 1 1 1\nior 1\nsphere 0 0 0 1.5\n"
    ));
    assert_eq!(with, without);
    // Real glass bends the backdrop it shows (here: a uniform one, so it looks the same but
    // the rays split); a coloured transparency tints it.
    let tinted = film(&format!(
        "{BACKDROP}ambient 0 0 0\ntransparency 0.5 1 1\nior 1\nsphere 0 0 0 1.5\n"
    ));
    let centre = 12 * 32 + 16;
    assert_eq!(
        tinted[centre],
        [0.3 * 0.5 * 0.5, 0.6, 0.9],
        "two passes at 0.5: a quarter"
    );
}

/// The length of the chord the ray through pixel (x, y) cuts in the sphere of radius `r` at
/// the origin, in f64 (zero where it misses).
fn chord(scene: &glint::scene::Scene, x: u32, y: u32, r: f64) -> f64 {
    let ray = scene
        .camera
        .ray(x as f32 + 0.5, y as f32 + 0.5, scene.width, scene.height);
    let o = ray.origin.as_dvec3();
    let d = ray.dir.as_dvec3().normalize();
    let b = o.dot(d);
    let disc = b * b - (o.dot(o) - r * r);
    if disc > 0.0 { 2.0 * disc.sqrt() } else { 0.0 }
}

/// Beer–Lambert, a known answer: through a sphere of index 1 (nothing bends, nothing
/// reflects) whose inside absorbs σ per unit, each pixel is the backdrop times exp(−σ d), d
/// the chord its ray cuts, computed here in f64; pixels beside the sphere are the backdrop.
/// The ray tracer (the backdrop's ambient seen through `transparency 1`) and the path tracer
/// (an emitting backdrop seen through `brdf dielectric`; one sample a pixel goes through its
/// centre, and a dielectric of index 1 always refracts, so the render has no noise) alike.
#[test]
fn absorption_inside_glass_is_beer_lambert() {
    let sigma = [0.5f64, 0.2, 1.0];
    let glass = "absorption 0.5 0.2 1\nior 1\nsphere 0 0 0 1.5\n";
    let raytraced = format!("{BACKDROP}ambient 0 0 0\ntransparency 1 1 1\n{glass}");
    let path = "size 32 24\ncamera 0 0 5 0 0 0 0 1 0 40\nmaxdepth 8\nintegrator pathtracer\n\
        spp 1\nnexteventestimation off\nemission 0.3 0.6 0.9\nquad -20 -20 -3 40 0 0 0 40 0\n\
        emission 0 0 0\nbrdf dielectric\n";
    let traced = format!("{path}{glass}");
    for (name, text) in [("ray tracer", raytraced), ("path tracer", traced)] {
        let scene = common::scene(&text);
        let f = film(&text);
        let mut inside = 0;
        for y in 0..24 {
            for x in 0..32 {
                let d = chord(&scene, x, y, 1.5);
                let got = f[(y * 32 + x) as usize];
                for k in 0..3 {
                    let want = [0.3, 0.6, 0.9][k] * (-sigma[k] * d).exp();
                    assert!(
                        (f64::from(got[k]) - want).abs() <= 1e-4 * want + 1e-6,
                        "{name}, pixel ({x}, {y}) channel {k}: {} vs {want} (chord {d})",
                        got[k]
                    );
                }
                inside += usize::from(d > 0.5);
            }
        }
        assert!(
            inside > 100,
            "{name}: {inside} pixels see through the sphere"
        );
    }
}

#[test]
fn glass_reflects_the_fresnel_share_at_normal_incidence() {
    // A glass slab (a quad facing the camera, index 1.5, transparency 1) in front of a black
    // backdrop, with an emitter behind the camera: the camera sees the emitter reflected at
    // normal incidence, F = ((n−1)/(n+1))² = 0.04.
    let text = "size 9 9\ncamera 0 0 1 0 0 0 0 1 0 20\nmaxdepth 2\nambient 0 0 0\n\
        transparency 1 1 1\nior 1.5\nquad -5 -5 0 10 0 0 0 10 0\n\
        transparency 0 0 0\nemission 1 1 1\nquad -50 -50 3 0 100 0 100 0 0\n";
    let f = film(text);
    let c = f[4 * 9 + 4];
    assert!((c[0] - 0.04).abs() < 1e-4, "{c:?}");
}

fn render_mean(text: &str, spp: u32, seed: u64) -> (f64, f64) {
    let scene = common::scene(text);
    let integrator = for_scene(&scene, Whitted::default());
    let opts = RenderOptions::new(scene.width, scene.height, 0);
    let out = render_samples(
        &scene,
        integrator.as_ref(),
        &opts,
        SampleRange::all(spp, seed),
    )
    .unwrap();
    let v: Vec<f64> = out
        .output
        .film
        .pixels
        .iter()
        .map(|p| f64::from(p.x))
        .collect();
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, var / n)
}

/// A glass sphere inside a closed box that emits E everywhere and reflects nothing: every path,
/// however it is reflected and refracted, ends on a wall, so every pixel sees E. Glass neither
/// creates nor loses energy (the (η_o/η_i)² of entering and leaving cancel).
#[test]
fn glass_in_a_furnace_neither_creates_nor_loses_energy() {
    let walls = common::inward_cube();
    for nee in ["off", "on"] {
        let text = format!(
            "size 16 16\ncamera 0 0 0.9 0 0 0 0 1 0 70\nintegrator pathtracer\nmaxdepth 64\nnexteventestimation {nee}\n\
             ambient 0 0 0\ndiffuse 0 0 0\nemission 0.5 0.5 0.5\n{walls}\
             emission 0 0 0\nbrdf dielectric\nior 1.5\nsphere 0 0 0 0.5\n"
        );
        let (m, se2) = render_mean(&text, 16, 1);
        let z = (m - 0.5).abs() / se2.sqrt().max(1e-9);
        eprintln!(
            "glass furnace, nee {nee}: {m:.7} ({:e} off), {z:.2} SE",
            m - 0.5
        );
        // Every path returns E times the (η_o/η_i)² factors of its crossings, which cancel up to
        // single-precision rounding (about 1e-7 a crossing), so the noise is nearly nil and the
        // tolerance is the rounding's: 1e-5, or five standard errors if those are larger.
        // Gaining or losing even 0.1% of the energy fails.
        assert!(
            (m - 0.5).abs() < (5.0 * se2.sqrt()).max(1e-5),
            "nee {nee}: {m}"
        );
    }
}

/// The glass furnace with rough glass. Nearly smooth (α 0.001), it keeps the energy as smooth
/// glass does: its single-scattering loss is far below 0.1% a crossing (the unit tests bound it
/// by 2% at α 0.05, and it vanishes with α), so the mean is within 0.5% plus five standard
/// errors. Rough (α 0.3), it may lose light between its facets, but never makes any.
#[test]
fn rough_glass_in_a_furnace_never_creates_energy() {
    let walls = common::inward_cube();
    for alpha in [0.001, 0.3] {
        for nee in ["off", "mis"] {
            let text = format!(
                "size 16 16\ncamera 0 0 0.9 0 0 0 0 1 0 70\nintegrator pathtracer\nmaxdepth 64\n\
                 nexteventestimation {nee}\nimportancesampling brdf\nambient 0 0 0\ndiffuse 0 0 0\n\
                 emission 0.5 0.5 0.5\n{walls}emission 0 0 0\nbrdf dielectric\nroughness {alpha}\n\
                 ior 1.5\nsphere 0 0 0 0.5\n"
            );
            let (m, se2) = render_mean(&text, 16, 1);
            let se = se2.sqrt();
            eprintln!("rough glass furnace, α {alpha}, nee {nee}: {m:.6} ± {se:.6}");
            assert!(m < 0.5 + 5.0 * se, "α {alpha}, nee {nee}: {m} ± {se}");
            if alpha < 0.01 {
                assert!(
                    m > 0.5 * (1.0 - 0.005) - 5.0 * se,
                    "α {alpha}, nee {nee}: {m} ± {se}"
                );
            }
        }
    }
}

#[test]
fn a_quad_is_its_two_triangles_and_a_plane_is_a_floor() {
    let head = "size 24 16\ncamera 0 2 6 0 0 0 0 1 0 50\npoint 2 4 3 1 1 1\ndiffuse 0.7 0.3 0.2\n";
    let quad = film(&format!("{head}quad -1 0 -1 2 0 0 0 0 2\n"));
    let tris = film(&format!(
        "{head}maxverts 4\nvertex -1 0 -1\nvertex 1 0 -1\nvertex 1 0 1\nvertex -1 0 1\ntri 0 1 2\ntri 0 2 3\n"
    ));
    assert_eq!(quad, tris);
    // `plane 0 1 0 0` is the floor y = 0, seen to the horizon.
    let floor = film(&format!("{head}plane 0 1 0 0\n"));
    let big = film(&format!("{head}quad -1e5 0 -1e5 0 0 2e5 2e5 0 0\n"));
    let lit = floor.iter().filter(|p| p[0] > 0.1).count();
    assert!(lit > 24 * 6, "{lit} floor pixels");
    // The same floor up to the rounding of where each ray meets it (a different triangle).
    let close = |a: &[f32; 3], b: &[f32; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-4);
    let same = floor.iter().zip(&big).filter(|(a, b)| close(a, b)).count();
    assert!(same >= floor.len() - 2, "{same} of {}", floor.len());
}

/// A plane has no cracks: seen from above around the point nearest the origin (where the
/// diagonal of a plane made of two triangles would run, 10⁵ units long, its barycentrics
/// rounding to a miss on both sides now and then), every pixel meets it, at grazing views too.
#[test]
fn a_plane_has_no_seams() {
    // (camera, plane, the first row that must all be plane: below the horizon)
    for (camera, plane, first_row) in [
        ("camera 0.3 40 0.2 0 0 0 0 0 1 60", "plane 0 1 0 0", 0),
        ("camera 20 20 20 0 0 0 0 1 0 60", "plane 1 1 1 0", 0),
        (
            "camera 7 -20 4 7.2 -19 4.1 0 0 1 60",
            "plane 0.2 1 0.1 -1.5",
            0,
        ),
        ("camera 0 3 9 0 0 0 0 1 0 60", "plane 0 1 0 0", 130),
    ] {
        let film = film(&format!(
            "size 240 240\n{camera}\nambient 0.5 0.5 0.5\n{plane}\n"
        ));
        let holes = film[first_row * 240..]
            .iter()
            .filter(|p| p[0] < 0.25)
            .count();
        assert_eq!(holes, 0, "{camera} {plane}: {holes} pixels miss the plane");
    }
}

/// The thin lens: what lies on the plane in focus is as sharp as under a pinhole; what lies
/// off it is blurred.
#[test]
fn the_lens_focuses_on_its_focal_plane() {
    let scene = |focus: f32| {
        format!(
            "size 32 16\ncamera 0 0 4 0 0 0 0 1 0 30\nspp 16\nlens {focus} 0.3\nambient 0 0 0\n\
             emission 1 1 1\nquad -10 -10 0 10 0 0 0 20 0\n"
        )
    };
    let pinhole = film(&scene(4.0).replace("lens 4 0.3\n", ""));
    let sharp = film(&scene(4.0));
    let blurred = film(&scene(2.0));
    let grey = |f: &[[f32; 3]]| f.iter().filter(|p| p[0] > 0.02 && p[0] < 0.98).count();
    assert!(grey(&pinhole) <= 16, "the pinhole's edge is a pixel wide");
    assert!(
        grey(&sharp) <= grey(&pinhole) + 4,
        "in focus: {} grey pixels",
        grey(&sharp)
    );
    assert!(
        grey(&blurred) > 3 * 16,
        "out of focus: {} grey pixels",
        grey(&blurred)
    );
}

/// A textured quad that fills the view: each pixel's centre maps to a texel's centre, so each
/// pixel is exactly its texel (times the diffuse colour and the light, both 1 here).
#[test]
fn a_textured_quad_shows_its_texels() {
    let dir = common::scratch("texture-quad");
    let mut img = image::RgbImage::new(4, 4);
    for (x, y, p) in img.enumerate_pixels_mut() {
        *p = image::Rgb([
            (x * 60 + 10) as u8,
            (y * 50 + 20) as u8,
            ((x + y) * 30) as u8,
        ]);
    }
    img.save(dir.join("t.png")).unwrap();
    let text = format!(
        "size 4 4\ncamera 0 0 1 0 0 0 0 1 0 90\nambient 0 0 0\ndirectional 0 0 1 1 1 1\n\
         diffuse 1 1 1\ntexture {}\n\
         vertextex -1 -1 0 0 0\nvertextex 1 -1 0 1 0\nvertextex 1 1 0 1 1\nvertextex -1 1 0 0 1\n\
         tritex 0 1 2\ntritex 0 2 3\n",
        dir.join("t.png").display()
    );
    let film = glint::render_str(&text).unwrap_or_else(|e| panic!("{e}"));
    for y in 0..4u32 {
        for x in 0..4u32 {
            let t = img.get_pixel(x, y).0.map(|c| f32::from(c) / 255.0);
            let p = film.get(x, y).to_array();
            for c in 0..3 {
                assert!(
                    (p[c] - t[c]).abs() < 1e-5,
                    "pixel ({x}, {y}): {p:?} vs texel {t:?}"
                );
            }
        }
    }
}

/// The checkerboard is solid, in object space: on a floor it alternates with the scale, and
/// moving the object moves the pattern with it.
#[test]
fn checkerboard_cells_follow_the_object() {
    let head = "size 16 16\ncamera 0 4 0.0001 0 0 0 0 1 0 90\nambient 0 0 0\ndirectional 0 1 0 1 1 1\ndiffuse 1 1 1\n\
                checker 1 1 0 0 0 0 1\n";
    let a = film(&format!("{head}quad -2 0 -2 0 0 4 4 0 0\n"));
    let b = film(&format!(
        "{head}translate 1 0 0\nquad -3 0 -2 0 0 4 4 0 0\n"
    ));
    let reds = a.iter().filter(|p| p[0] > 0.5 && p[2] < 0.5).count();
    let blues = a.iter().filter(|p| p[2] > 0.5 && p[0] < 0.5).count();
    // The quad covers the middle 8x8 pixels: four cells of 4x4, two of each colour.
    assert!(reds == 32 && blues == 32, "{reds} red, {blues} blue");
    // The translated quad covers the same world area with its pattern shifted by one cell:
    // the colours swap.
    let swapped = a
        .iter()
        .zip(&b)
        .filter(|(x, y)| x[0] > 0.5 && y[2] > 0.5)
        .count();
    assert!(swapped * 10 > reds * 9, "{swapped} of {reds} cells swapped");
}

/// The spellings scenes in the wild use: `reflection` (and `mirror`) weigh the mirror ray apart
/// from `specular`; `refraction` with one value is an index of refraction, with three a
/// transmission colour; `area` is a quad light.
#[test]
fn other_dialects_spellings_mean_what_is_documented() {
    let base = "size 24 16\ncamera 0 0 4 0 0 0 0 1 0 40\nambient 0.2 0.5 0.7\nquad -9 -9 -3 18 0 0 0 18 0\n";
    let a = film(&format!(
        "{base}ambient 0 0 0\nspecular 0.5 0.5 0.5\nsphere 0 0 0 1\n"
    ));
    let b = film(&format!(
        "{base}ambient 0 0 0\nreflection 0.5 0.5 0.5\nsphere 0 0 0 1\n"
    ));
    let c = film(&format!(
        "{base}ambient 0 0 0\nmirror 0.5 0.5 0.5\nsphere 0 0 0 1\n"
    ));
    assert_eq!(a, b, "without lights, a specular sphere only mirrors");
    assert_eq!(b, c);
    let ior = film(&format!(
        "{base}ambient 0 0 0\ntransparency 1 1 1\nior 1.33\nsphere 0 0 0 1\n"
    ));
    let refraction = film(&format!(
        "{base}ambient 0 0 0\ntransparency 1 1 1\nrefraction 1.33\nsphere 0 0 0 1\n"
    ));
    assert_eq!(ior, refraction);
    let colour = common::diagnostics(
        "r.test",
        format!("{base}refraction 0.5 0.5 0.5\nsphere 0 0 0 1\n").as_bytes(),
    );
    assert!(
        colour
            .0
            .contains("warning: 'refraction' with three values is read as a transmission colour"),
        "{}",
        colour.0
    );
    let area = film(&format!(
        "{base}integrator direct\narea -1 1 -1 0 0 2 2 0 0 5 5 5\nsphere 0 0 0 1\n"
    ));
    let quad = film(&format!(
        "{base}integrator direct\nquadLight -1 1 -1 0 0 2 2 0 0 5 5 5\nsphere 0 0 0 1\n"
    ));
    assert_eq!(area, quad);
}

//! Every official scene, rendered at its full 640x480 and compared with the course's reference
//! image, pixel by pixel, by the largest per-channel difference in 8-bit levels.
//!
//! Each scene is held to its own measured figures (the README's table: the share of pixels more
//! than 0, 1, 2 and 8 levels off), with a margin of a tenth of the figure plus 0.005 points (15
//! pixels), so that a regression anywhere shows: scene4-ambient's 0.001% could not grow
//! 500-fold, and rounding instead of truncation (21.7% of its pixels one level off) would fail.
//! Beyond that, every PNG-referenced scene must meet the course grader's bar (at most 0.5% of
//! pixels more than 8 levels off), and the JPG-referenced ones the bar their JPEG noise allows
//! (at most 7% more than 8 levels off and 2% more than 32: the course's own PNG and JPG of the
//! same flat-shaded table differ by 5.7% over 8, checked below).
//!
//! A failing comparison writes the render and a difference image to `target/test-failures/`.

mod common;

use common::{failure_dir, film_to_image, render_file, testscenes};
use glint::compare::{compare, difference_image};
use std::path::Path;

/// (level, largest share of pixels in percent allowed to differ by more than it)
type Limits = &'static [(u8, f64)];

const PNG_BAR: Limits = &[(8, 0.5)];
const JPG_BAR: Limits = &[(8, 7.0), (32, 2.0)];

/// The margin over a measured share, in percent.
fn margin(measured: f64) -> f64 {
    measured * 1.1 + 0.005
}

fn check(scene: &str, reference: &str, bar: Limits, measured: [f64; 4]) {
    let Some(dir) = testscenes() else { return };
    let film = render_file(&dir.join(scene), 0);
    let ours = film_to_image(&film);
    let reference = image::open(dir.join(reference))
        .unwrap_or_else(|e| panic!("{reference}: {e}"))
        .to_rgb8();
    let c = compare(&ours, &reference).unwrap();
    let name = Path::new(scene)
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let figures: Vec<String> = [0u8, 1, 2, 8, 32]
        .iter()
        .map(|&l| format!(">{l}: {:.3}%", c.percent_over(l)))
        .collect();
    eprintln!("{name}: {}", figures.join("  "));
    let own: Vec<(u8, f64)> = [0u8, 1, 2, 8]
        .iter()
        .zip(measured)
        .map(|(&l, m)| (l, margin(m)))
        .collect();
    let failed: Vec<String> = bar
        .iter()
        .chain(&own)
        .filter(|&&(level, max)| c.percent_over(level) > max)
        .map(|&(level, max)| {
            format!(
                "{:.3}% of pixels differ by more than {level} levels (at most {max:.3}% allowed)",
                c.percent_over(level)
            )
        })
        .collect();
    if !failed.is_empty() {
        let out = failure_dir();
        let _ = ours.save(out.join(format!("{name}.png")));
        let _ = difference_image(&ours, &reference, 8).save(out.join(format!("{name}-diff.png")));
        panic!(
            "{name}: {}; render and difference image in {}",
            failed.join("; "),
            out.display()
        );
    }
}

macro_rules! reference_test {
    ($name:ident, $scene:expr, $reference:expr, $bar:expr, $measured:expr) => {
        #[test]
        fn $name() {
            check($scene, $reference, $bar, $measured);
        }
    };
}

reference_test!(
    scene1_camera1,
    "derived/scene1-camera1.test",
    "reference/png-from-jpg/scene1-camera1.png",
    JPG_BAR,
    [55.603, 7.227, 2.425, 1.166]
);
reference_test!(
    scene1_camera2,
    "derived/scene1-camera2.test",
    "reference/png-from-jpg/scene1-camera2.png",
    JPG_BAR,
    [41.249, 9.558, 5.099, 1.927]
);
reference_test!(
    scene1_camera3,
    "derived/scene1-camera3.test",
    "reference/png-from-jpg/scene1-camera3.png",
    JPG_BAR,
    [9.587, 4.043, 2.491, 1.018]
);
reference_test!(
    scene1_camera4,
    "derived/scene1-camera4.test",
    "reference/png-from-jpg/scene1-camera4.png",
    JPG_BAR,
    [13.939, 5.286, 3.549, 1.322]
);
reference_test!(
    scene1_as_shipped,
    "scene1.test",
    "reference/png-from-jpg/scene1-camera4.png",
    JPG_BAR,
    [13.939, 5.286, 3.549, 1.322]
);
reference_test!(
    scene2_camera1,
    "derived/scene2-camera1.test",
    "reference/png-from-jpg/scene2-camera1.png",
    JPG_BAR,
    [36.257, 27.463, 13.114, 5.054]
);
reference_test!(
    scene2_camera2,
    "derived/scene2-camera2.test",
    "reference/png-from-jpg/scene2-camera2.png",
    JPG_BAR,
    [36.53, 28.296, 10.634, 4.242]
);
reference_test!(
    scene2_camera3,
    "derived/scene2-camera3.test",
    "reference/png-from-jpg/scene2-camera3.png",
    JPG_BAR,
    [36.162, 28.789, 14.199, 5.549]
);
reference_test!(
    scene3,
    "scene3.test",
    "reference/png-from-jpg/scene3.png",
    JPG_BAR,
    [35.773, 29.825, 14.435, 5.662]
);
reference_test!(
    scene4_ambient,
    "scene4-ambient.test",
    "reference/scene4-ambient.png",
    PNG_BAR,
    [0.001, 0.001, 0.001, 0.001]
);
reference_test!(
    scene4_diffuse,
    "scene4-diffuse.test",
    "reference/scene4-diffuse.png",
    PNG_BAR,
    [0.009, 0.001, 0.001, 0.001]
);
reference_test!(
    scene4_emission,
    "scene4-emission.test",
    "reference/scene4-emission.png",
    PNG_BAR,
    [0.001, 0.001, 0.001, 0.001]
);
reference_test!(
    scene4_specular,
    "scene4-specular.test",
    "reference/scene4-specular.png",
    PNG_BAR,
    [0.485, 0.14, 0.115, 0.047]
);
reference_test!(
    scene5,
    "scene5.test",
    "reference/scene5.png",
    PNG_BAR,
    [2.264, 0.283, 0.084, 0.022]
);
reference_test!(
    scene6,
    "scene6.test",
    "reference/scene6.png",
    PNG_BAR,
    [1.327, 0.578, 0.487, 0.279]
);
reference_test!(
    scene7,
    "scene7.test",
    "reference/scene7.png",
    PNG_BAR,
    [0.771, 0.052, 0.003, 0.001]
);

/// The JPG tolerance above rests on how far JPEG moves a known image: the course's PNG of the
/// flat-shaded table against its JPG of the same picture.
#[test]
fn jpeg_noise_floor_fits_the_jpg_bar() {
    let Some(dir) = testscenes() else { return };
    let png = image::open(dir.join("reference/scene4-ambient.png"))
        .unwrap()
        .to_rgb8();
    let jpg = image::open(dir.join("reference/png-from-jpg/scene3.png"))
        .unwrap()
        .to_rgb8();
    let c = compare(&png, &jpg).unwrap();
    eprintln!(
        "JPEG noise floor: >8: {:.3}%  >32: {:.3}%",
        c.percent_over(8),
        c.percent_over(32)
    );
    for &(level, max) in JPG_BAR {
        assert!(
            c.percent_over(level) <= max,
            "the references themselves differ by {:.3}% over {level}",
            c.percent_over(level)
        );
    }
    assert!(
        c.percent_over(8) > 4.0,
        "the JPEG floor is what the JPG bar's margin is set from"
    );
}

/// The same image, byte for byte, on one thread and on many.
#[test]
fn renders_are_identical_whatever_the_thread_count() {
    let Some(dir) = testscenes() else { return };
    let one = render_file(&dir.join("scene6.test"), 1);
    let many = render_file(&dir.join("scene6.test"), 7);
    assert!(
        one.to_rgb8() == many.to_rgb8(),
        "1-thread and 7-thread renders differ"
    );
}

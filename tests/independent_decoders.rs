//! Every output format, for every official scene, read back by an independent decoder (Pillow,
//! in `tests/scripts/decode_with_pillow.py`), not by the `image` crate that wrote some of them:
//! our own reader accepted TGA files that other programs refuse. Lossless formats must give
//! back the film's 8-bit values exactly, JPEG within its compression noise.
//!
//! Needs Python 3 with Pillow (`pip install pillow`); skipped loudly without it, and required
//! where the course scenes are required (`.ci/run` installs it).

mod common;

use std::path::Path;
use std::process::Command;

fn pillow() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import PIL"])
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            !common::required("GLINT_REQUIRE_TESTSCENES"),
            "Pillow is required here (pip install pillow)"
        );
        common::skipped("Python 3 with Pillow is not installed");
    }
    ok
}

#[test]
fn pillow_reads_every_format_of_every_official_scene() {
    let Some(dir) = common::testscenes() else {
        return;
    };
    if !pillow() {
        return;
    }
    let out = common::scratch("independent-decoders");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scripts/decode_with_pillow.py");
    let scenes = [
        "scene1",
        "scene2",
        "scene3",
        "scene4-ambient",
        "scene4-diffuse",
        "scene4-emission",
        "scene4-specular",
        "scene5",
        "scene6",
        "scene7",
    ];
    for name in scenes {
        let scene = dir.join(format!("{name}.test"));
        let film = common::render_file(&scene, 0);
        let raw = out.join(format!("{name}.rgb"));
        std::fs::write(&raw, film.to_rgb8()).unwrap();
        let mut images = Vec::new();
        for ext in ["png", "ppm", "tga", "bmp", "jpg"] {
            let img = out.join(format!("{name}.{ext}"));
            let ok = Command::new(env!("CARGO_BIN_EXE_glint"))
                .arg(&scene)
                .args(["-q", "-o"])
                .arg(&img)
                .status()
                .unwrap();
            assert!(ok.success(), "{name}.{ext}");
            images.push(img);
        }
        let o = Command::new("python3")
            .arg(&script)
            .arg(&raw)
            .args([film.width.to_string(), film.height.to_string()])
            .args(&images)
            .output()
            .expect("python3 runs");
        let report = String::from_utf8_lossy(&o.stdout);
        eprint!("{report}");
        assert!(
            o.status.success(),
            "{name}: {report}{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

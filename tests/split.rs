//! Renders split into parts (pixel rectangles with `--crop`, sample ranges with `--samples`),
//! done as separate processes and put together with `glint merge`, give the very bytes of the
//! same render done in one process: every random number is keyed by (seed, pixel, sample) and
//! sums are exact, so the split can be anything.

mod common;

use common::scratch;
use std::path::Path;
use std::process::Command;

fn glint(dir: &Path, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "glint {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

const SCENE: &str = "size 37 23\ncamera 0.0001 0 -4 0 0 0 0 1 0 45\nspp 6\n\
    maxverts 4\nvertex -10 -1 -10\nvertex -10 -1 10\nvertex 10 -1 -10\nvertex 10 -1 10\n\
    diffuse 0.5 0.4 0.3\ntri 0 1 2\ntri 1 3 2\nspecular 0.4 0.4 0.4\nsphere 0 -0.3 0 0.6\n\
    point 1 2 -3 0.6 0.6 0.6\nquadLight -1 1 -1 0 0 2 2 0 0 5 5 5\n";

/// `glint::generate::terrain`'s mesh of 4,608 triangles (its other lines left out), shrunk
/// onto the floor, its vertices numbered after `SCENE`'s four: with it the scene is past the
/// path tracer's small-scene size (4,096 primitives), so a batch's first bounces are sorted by
/// direction and its deeper bounces go one at a time. (Every split changes which pixel
/// blocks share a batch: a tile's samples of a pass go as one here.)
fn big_mesh() -> String {
    const BEFORE: usize = 4;
    let terrain = glint::generate::terrain(4500);
    let vertices: Vec<&str> = terrain
        .lines()
        .filter(|l| l.starts_with("vertex "))
        .collect();
    let mut s = format!(
        "maxverts {}\npushTransform\ntranslate 0 -0.9 0\nscale 0.3 0.08 0.3\n",
        BEFORE + vertices.len()
    );
    for v in vertices {
        s += v;
        s.push('\n');
    }
    for t in terrain.lines().filter_map(|l| l.strip_prefix("tri ")) {
        let k: Vec<usize> = t
            .split(' ')
            .map(|k| k.parse::<usize>().unwrap() + BEFORE)
            .collect();
        s += &format!("tri {} {} {}\n", k[0], k[1], k[2]);
    }
    s + "popTransform\n"
}

fn check(name: &str, header: &str, tail: &str) {
    let dir = scratch(name);
    std::fs::write(dir.join("s.test"), format!("{header}\n{SCENE}{tail}")).unwrap();
    glint(&dir, &["s.test", "-q", "-o", "whole.png"]);
    glint(&dir, &["s.test", "-q", "-o", "whole.exr"]);
    // Four tiles of unequal size.
    for (i, crop) in ["0,0,20,9", "20,0,37,9", "0,9,11,23", "11,9,37,23"]
        .iter()
        .enumerate()
    {
        glint(
            &dir,
            &[
                "s.test",
                "-q",
                "--crop",
                crop,
                "-o",
                &format!("tile{i}.gpart"),
            ],
        );
    }
    glint(
        &dir,
        &[
            "merge",
            "tile0.gpart",
            "tile1.gpart",
            "tile2.gpart",
            "tile3.gpart",
            "-o",
            "tiles.png",
        ],
    );
    // Sample ranges of unequal length.
    for (i, r) in ["0..1", "1..4", "4..6"].iter().enumerate() {
        glint(
            &dir,
            &[
                "s.test",
                "-q",
                "--samples",
                r,
                "-o",
                &format!("samples{i}.gpart"),
            ],
        );
    }
    for out in ["samples.png", "samples.exr"] {
        let parts = ["samples0.gpart", "samples1.gpart", "samples2.gpart"];
        glint(&dir, &["merge", parts[0], parts[1], parts[2], "-o", out]);
    }
    let read = |f: &str| std::fs::read(dir.join(f)).unwrap();
    assert_eq!(
        read("whole.png"),
        read("tiles.png"),
        "{name}: tiles merged differ"
    );
    assert_eq!(
        read("whole.png"),
        read("samples.png"),
        "{name}: sample ranges merged differ"
    );
    assert_eq!(
        read("whole.exr"),
        read("samples.exr"),
        "{name}: the linear images differ"
    );
}

#[test]
fn merged_parts_are_the_whole_render_byte_for_byte() {
    check(
        "split-path",
        "integrator pathtracer\nnexteventestimation mis\nimportancesampling brdf\nrussianroulette on\nmaxdepth -1",
        "",
    );
    check(
        "split-path-big",
        "integrator pathtracer\nnexteventestimation on\nrussianroulette on",
        &big_mesh(),
    );
    check(
        "split-direct",
        "integrator direct\nlightsamples 4\nlightstratify on",
        "",
    );
    check("split-raytracer", "integrator raytracer", "");
}

#[test]
fn merge_refuses_parts_that_do_not_fit_together() {
    let dir = scratch("split-refuse");
    std::fs::write(dir.join("s.test"), format!("integrator direct\n{SCENE}")).unwrap();
    glint(
        &dir,
        &["s.test", "-q", "--samples", "0..3", "-o", "a.gpart"],
    );
    glint(
        &dir,
        &["s.test", "-q", "--samples", "2..6", "-o", "b.gpart"],
    );
    glint(
        &dir,
        &[
            "s.test",
            "-q",
            "--seed",
            "7",
            "--samples",
            "3..6",
            "-o",
            "c.gpart",
        ],
    );
    let merge = |parts: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_glint"))
            .current_dir(&dir)
            .arg("merge")
            .args(parts)
            .args(["-o", "m.png"])
            .output()
            .unwrap()
    };
    let o = merge(&["a.gpart", "b.gpart"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("count them twice"));
    let o = merge(&["a.gpart", "c.gpart"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("part of another render"));
    std::fs::write(
        dir.join("bad.gpart"),
        b"GLINT-PARTIAL 1\n1 1 0 0 1 1 0 1 0 1\n",
    )
    .unwrap();
    let o = merge(&["bad.gpart"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("truncated"));
    // --crop without a .gpart output is a usage error.
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .current_dir(&dir)
        .args(["s.test", "--crop", "0,0,4,4", "-o", "x.png"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

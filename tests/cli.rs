//! The command line, run as a user would: output naming and formats, flags, exit codes.

mod common;

use common::scratch;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn glint() -> Command {
    Command::new(env!("CARGO_BIN_EXE_glint"))
}

const SMALL: &str = "size 32 24\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 2 2 4 1 1 1\ndiffuse 0.8 0.2 0.2\nsphere 0 0 0 1\n";

fn write_scene(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn run_in(dir: &Path, args: &[&str]) -> Output {
    glint()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("glint runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn default_output_is_scene_stem_png_in_current_directory() {
    let dir = scratch("default-output");
    write_scene(&dir, "ball.test", SMALL);
    let o = run_in(&dir, &["ball.test"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(dir.join("ball.png")).unwrap();
    assert_eq!((img.width(), img.height()), (32, 24));
    // One summary line: size, time, rays.
    let err = stderr(&o);
    assert!(err.contains("32x24") && err.contains("rays"), "{err}");
}

#[test]
fn scene_output_and_flag_override() {
    let dir = scratch("output-names");
    write_scene(&dir, "s.test", &format!("output named.tga\n{SMALL}"));
    let o = run_in(&dir, &["s.test"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("named.tga").is_file());
    let o = run_in(&dir, &["s.test", "-o", "other.ppm", "--quiet"]);
    assert!(o.status.success());
    assert!(
        o.stderr.is_empty(),
        "--quiet prints nothing: {}",
        stderr(&o)
    );
    let bytes = std::fs::read(dir.join("other.ppm")).unwrap();
    // Binary P6: magic, width, height, maxval separated by whitespace, one more whitespace byte,
    // then 3 bytes a pixel.
    let header = b"P6\n32 24 255\n";
    assert!(bytes.starts_with(header), "{:?}", &bytes[..16]);
    assert_eq!(bytes.len(), header.len() + 32 * 24 * 3);
}

#[test]
fn size_and_quick_flags() {
    let dir = scratch("size-flags");
    write_scene(&dir, "s.test", SMALL);
    assert!(run_in(&dir, &["s.test", "--size", "20x10", "-o", "a.png"])
        .status
        .success());
    assert_eq!(image::open(dir.join("a.png")).unwrap().width(), 20);
    assert!(run_in(&dir, &["s.test", "--quick", "-o", "b.png"])
        .status
        .success());
    let b = image::open(dir.join("b.png")).unwrap();
    assert_eq!((b.width(), b.height()), (8, 6));
    let o = run_in(&dir, &["s.test", "--size", "0x10"]);
    assert_eq!(o.status.code(), Some(2), "a bad flag is a usage error");
}

#[test]
fn unknown_extension_fails_before_rendering() {
    let dir = scratch("bad-extension");
    write_scene(&dir, "s.test", SMALL);
    let o = run_in(&dir, &["s.test", "-o", "out.gif"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains(".png, .ppm, .tga, .bmp or .jpg"), "{err}");
    assert!(!err.contains("rays"), "nothing was rendered: {err}");
    assert!(!dir.join("out.gif").exists());
}

#[test]
fn scene_errors_exit_1_and_write_nothing() {
    let dir = scratch("scene-error");
    write_scene(
        &dir,
        "bad.test",
        "size 10 10\ncamera 0 0 4 0 0 0 0 1 0 45\nsphere 0 0 0 -1\n",
    );
    let o = run_in(&dir, &["bad.test"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("bad.test:3:14: error: sphere radius must be positive, found -1"),
        "{err}"
    );
    assert!(!dir.join("bad.png").exists());
}

#[test]
fn missing_file_and_directory_are_errors() {
    let dir = scratch("missing");
    let o = run_in(&dir, &["nope.test"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("nope.test"), "{}", stderr(&o));
    let o = run_in(&dir, &["."]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("is a directory"), "{}", stderr(&o));
}

#[test]
fn usage_errors_exit_2() {
    let o = glint().output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let o = glint().args(["a.test", "--threads", "0"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn same_bytes_whatever_the_thread_count() {
    let dir = scratch("threads");
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo.test");
    let demo = demo.to_str().unwrap();
    assert!(run_in(&dir, &[demo, "--quick", "-t", "1", "-o", "one.png"])
        .status
        .success());
    assert!(
        run_in(&dir, &[demo, "--quick", "-t", "3", "-o", "three.png"])
            .status
            .success()
    );
    assert_eq!(
        std::fs::read(dir.join("one.png")).unwrap(),
        std::fs::read(dir.join("three.png")).unwrap()
    );
}

#[test]
fn check_flag_renders_nothing() {
    let dir = scratch("check");
    write_scene(&dir, "s.test", SMALL);
    let o = run_in(&dir, &["check", "s.test"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("s.test: ok: 32x24, 1 primitives, 1 lights"),
        "{out}"
    );
    assert!(!dir.join("s.png").exists());
}

#[test]
fn unwritable_output_fails_before_rendering() {
    let dir = scratch("unwritable");
    write_scene(&dir, "s.test", SMALL);
    let o = run_in(&dir, &["s.test", "-o", "no/such/dir/out.png"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("cannot write 'no/such/dir/out.png'"), "{err}");
    assert!(!err.contains("rays"), "nothing was rendered: {err}");
}

#[test]
fn check_subcommand_spelling() {
    let dir = scratch("check-sub");
    write_scene(&dir, "s.test", SMALL);
    let o = run_in(&dir, &["check", "s.test"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("ok"));
    assert!(!dir.join("s.png").exists());
}

#[test]
fn compare_subcommand_reports_grader_figures() {
    let dir = scratch("compare");
    let a = image::RgbImage::from_raw(2, 1, vec![10, 10, 10, 0, 0, 0]).unwrap();
    let b = image::RgbImage::from_raw(2, 1, vec![12, 5, 10, 0, 0, 9]).unwrap();
    a.save(dir.join("a.png")).unwrap();
    b.save(dir.join("b.png")).unwrap();
    let o = run_in(&dir, &["compare", "a.png", "b.png", "--diff", "d.png"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "the bar is not met: {}",
        stderr(&o)
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("2 pixels; share differing by more than 0 / 1 / 2 / 8 levels: 100.000% / 100.000% / 100.000% / 50.000%; largest difference 9"),
        "{out}"
    );
    assert!(out.contains("failed"), "{out}");
    let d = image::open(dir.join("d.png")).unwrap().to_rgb8();
    assert_eq!(d.get_pixel(0, 0).0, [60, 60, 60], "within 8 levels: grey");
    assert_eq!(d.get_pixel(1, 0)[0], 132, "beyond 8 levels: red");
    let o = run_in(&dir, &["compare", "a.png", "a.png"]);
    assert_eq!(o.status.code(), Some(0), "identical images meet the bar");
    let o = run_in(&dir, &["compare", "a.png", "missing.png"]);
    assert_eq!(o.status.code(), Some(2), "trouble is 2");
}

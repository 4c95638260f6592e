//! Interrupting a render: SIGINT writes a valid partial image and exits 130; SIGKILL leaves the
//! previous image untouched.

#![cfg(unix)]

mod common;

use common::scratch;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// Starts a render of the demo scene at a size that takes seconds, writing to `out`.
fn start_long_render(dir: &Path, out: &str) -> Child {
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo.test");
    Command::new(env!("CARGO_BIN_EXE_glint"))
        .current_dir(dir)
        .arg(demo)
        .args(["--size", "4000x3000", "-o", out])
        .stderr(Stdio::piped())
        .spawn()
        .expect("glint starts")
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

#[test]
fn sigint_writes_the_part_rendered_so_far_and_exits_130() {
    let dir = scratch("sigint");
    let child = start_long_render(&dir, "partial.png");
    std::thread::sleep(Duration::from_millis(400));
    signal(&child, "-INT");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let img = image::open(dir.join("partial.png"))
        .expect("a complete, readable PNG")
        .to_rgb8();
    assert_eq!(img.dimensions(), (4000, 3000));
    // Some of it was rendered (the demo's floor is bright), some left black.
    let lit = img.pixels().filter(|p| p[0] > 40).count();
    let black = img.pixels().filter(|p| p.0 == [0, 0, 0]).count();
    assert!(lit > 0, "nothing rendered before the interrupt");
    assert!(
        black > img.pixels().len() / 4,
        "the unrendered part is black"
    );
}

#[test]
fn a_killed_render_leaves_the_previous_image_intact() {
    let dir = scratch("sigkill");
    let previous = b"not really a png, but the user's file".to_vec();
    std::fs::write(dir.join("keep.png"), &previous).unwrap();
    let mut child = start_long_render(&dir, "keep.png");
    std::thread::sleep(Duration::from_millis(400));
    signal(&child, "-KILL");
    let _ = child.wait();
    assert_eq!(std::fs::read(dir.join("keep.png")).unwrap(), previous);
}

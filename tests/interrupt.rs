//! Interrupting glint, at each stage, as a user would: each test waits for glint to say (with
//! `--verbose`) that the stage it means to interrupt has begun, instead of sleeping and hoping.
//! A first SIGINT or SIGTERM while rendering writes the part done to `NAME.partial.EXT` and
//! exits 130, leaving an existing image untouched; a second one, or one while loading, stops at
//! once with a message; SIGKILL in the middle of writing leaves the previous image as it was,
//! and the next write removes the dead process's temporary file.

#![cfg(unix)]

mod common;

use common::scratch;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

/// A running glint and the lines it prints on stderr.
struct Run {
    child: Child,
    lines: Receiver<String>,
    seen: Vec<String>,
}

impl Run {
    fn start(dir: &Path, scene: &Path, args: &[&str]) -> Run {
        let mut child = Command::new(env!("CARGO_BIN_EXE_glint"))
            .current_dir(dir)
            .arg(scene)
            .arg("--verbose")
            .args(args)
            .stderr(Stdio::piped())
            .spawn()
            .expect("glint starts");
        let (tx, rx) = channel();
        let err = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Run {
            child,
            lines: rx,
            seen: Vec::new(),
        }
    }

    /// Waits (at most a minute) for a line that contains `what`.
    fn wait_for(&mut self, what: &str) {
        loop {
            match self.lines.recv_timeout(Duration::from_secs(60)) {
                Ok(line) => {
                    let found = line.contains(what);
                    self.seen.push(line);
                    if found {
                        return;
                    }
                }
                Err(_) => panic!("glint never said '{what}'; it said {:?}", self.seen),
            }
        }
    }

    fn signal(&self, sig: &str) {
        let ok = Command::new("kill")
            .args([sig, &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(ok.success());
    }

    /// The exit code and everything printed on stderr.
    fn finish(mut self) -> (Option<i32>, String) {
        let status = self.child.wait().unwrap();
        while let Ok(line) = self.lines.recv_timeout(Duration::from_secs(5)) {
            self.seen.push(line);
        }
        (status.code(), self.seen.join("\n"))
    }
}

fn demo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo.test")
}

/// A size that takes many seconds here: the signal always lands while rendering.
const LONG: &str = "6000x4500";

const PREVIOUS: &[u8] = b"not really a png, but the user's file";

fn interrupted_render_keeps_the_image_and_writes_a_partial(sig: &str, dir_name: &str) {
    let dir = scratch(dir_name);
    std::fs::write(dir.join("good.png"), PREVIOUS).unwrap();
    let mut run = Run::start(&dir, &demo(), &["--size", LONG, "-o", "good.png"]);
    // Once a tenth is done, the partial image has something in it.
    run.wait_for("% rendered");
    run.signal(sig);
    let (code, err) = run.finish();
    assert_eq!(code, Some(130), "{err}");
    assert!(
        err.contains("interrupted: wrote the part rendered so far to good.partial.png")
            && err.contains("good.png is untouched"),
        "{err}"
    );
    assert_eq!(std::fs::read(dir.join("good.png")).unwrap(), PREVIOUS);
    let img = image::open(dir.join("good.partial.png"))
        .expect("a complete, readable PNG")
        .to_rgb8();
    assert_eq!(img.dimensions(), (6000, 4500));
    let lit = img.pixels().filter(|p| p[0] > 40).count();
    let black = img.pixels().filter(|p| p.0 == [0, 0, 0]).count();
    assert!(lit > 0, "nothing rendered before the interrupt");
    assert!(
        black > img.pixels().len() / 4,
        "the unrendered part is black"
    );
}

#[test]
fn sigint_writes_a_partial_image_beside_the_output() {
    interrupted_render_keeps_the_image_and_writes_a_partial("-INT", "sigint");
}

#[test]
fn sigterm_does_the_same() {
    interrupted_render_keeps_the_image_and_writes_a_partial("-TERM", "sigterm");
}

#[test]
fn a_second_interrupt_stops_at_once_and_says_so() {
    let dir = scratch("second-sigint");
    std::fs::write(dir.join("keep.png"), PREVIOUS).unwrap();
    let mut run = Run::start(&dir, &demo(), &["--size", LONG, "-o", "keep.png"]);
    run.wait_for("glint: rendering");
    run.signal("-INT");
    // Two signals sent at once may arrive as one: send the second once the first is seen.
    run.wait_for("interrupt again to stop at once");
    run.signal("-INT");
    let (code, err) = run.finish();
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted again: stopping at once"), "{err}");
    assert_eq!(std::fs::read(dir.join("keep.png")).unwrap(), PREVIOUS);
}

#[test]
fn an_interrupt_while_loading_says_so() {
    let dir = scratch("sigint-loading");
    // Large enough to take a while to parse and build.
    let scene = dir.join("big.test");
    std::fs::write(&scene, glint::generate::terrain(2_000_000)).unwrap();
    let mut run = Run::start(&dir, &scene, &["-o", "big.png"]);
    run.wait_for("glint: parsing");
    run.signal("-INT");
    let (code, err) = run.finish();
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted while loading the scene"), "{err}");
    assert!(!dir.join("big.png").exists());
    let _ = std::fs::remove_file(&scene);
}

#[test]
fn a_kill_while_writing_leaves_the_previous_image_and_its_debris_is_cleaned_up() {
    let dir = scratch("sigkill");
    std::fs::write(dir.join("keep.png"), PREVIOUS).unwrap();
    // Large, so that encoding the PNG takes a while after "writing" is printed.
    let mut run = Run::start(&dir, &demo(), &["--size", LONG, "-o", "keep.png"]);
    run.wait_for("glint: writing");
    run.signal("-KILL");
    let _ = run.finish();
    assert_eq!(std::fs::read(dir.join("keep.png")).unwrap(), PREVIOUS);
    let temps = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with(".glint-"))
            .count()
    };
    // The next render into the same folder removes what the killed one left.
    let left = temps();
    let ok = Command::new(env!("CARGO_BIN_EXE_glint"))
        .current_dir(&dir)
        .arg(demo())
        .args(["--quick", "-q", "-o", "other.png"])
        .status()
        .unwrap();
    assert!(ok.success());
    assert_eq!(
        temps(),
        0,
        "{left} temporary file(s) of the killed process, not removed"
    );
}

/// A Monte Carlo render goes in passes over the whole image, so an interrupt leaves every
/// pixel the mean of the samples it got: a complete, noisier image, not a half-black one.
#[test]
fn an_interrupted_path_tracer_image_is_complete_and_noisier() {
    let dir = scratch("sigint-samples");
    let scene = dir.join("box.test");
    std::fs::write(
        &scene,
        "size 64 64\nintegrator pathtracer\nspp 20000\nnexteventestimation on\n\
         camera 0 3 3 0 0 0 0 1 0 45\nmaxverts 4\nvertex -9 0 -9\nvertex 9 0 -9\nvertex 9 0 9\nvertex -9 0 9\n\
         diffuse 0.8 0.8 0.8\ntri 0 2 1\ntri 0 3 2\nsphere 0 0.5 0 0.5\n\
         quadLight -1 4 -1 0 0 2 2 0 0 30 26 21\n",
    )
    .unwrap();
    let mut run = Run::start(&dir, &scene, &["-o", "box.png"]);
    run.wait_for("% rendered");
    run.signal("-INT");
    let (code, err) = run.finish();
    assert_eq!(code, Some(130), "{err}");
    assert!(
        err.contains("interrupted: wrote the samples taken so far to box.partial.png"),
        "{err}"
    );
    let img = image::open(dir.join("box.partial.png"))
        .expect("the partial image")
        .to_rgb8();
    // The floor fills the view: every band of rows got samples (an unrendered band would be
    // black throughout).
    for band in 0..4 {
        let lit = (0..64)
            .flat_map(|x| (band * 16..band * 16 + 16).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0 != [0, 0, 0])
            .count();
        assert!(lit > 16 * 64 * 9 / 10, "band {band}: {lit} lit pixels");
    }
}

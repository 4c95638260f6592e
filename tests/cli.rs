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
    assert!(
        run_in(&dir, &["s.test", "--size", "20x10", "-o", "a.png"])
            .status
            .success()
    );
    assert_eq!(image::open(dir.join("a.png")).unwrap().width(), 20);
    assert!(
        run_in(&dir, &["s.test", "--quick", "-o", "b.png"])
            .status
            .success()
    );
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
    assert!(
        err.contains(".png, .ppm, .tga, .bmp, .jpg, .exr, .hdr or .pfm"),
        "{err}"
    );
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
    assert!(
        run_in(&dir, &[demo, "--quick", "-t", "1", "-o", "one.png"])
            .status
            .success()
    );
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
        out.contains(
            "s.test: ok: 32x24, 1 primitives, 1 point light, 1 materials, up to 4 mirror bounces"
        ),
        "{out}"
    );
    assert!(!dir.join("s.png").exists());
}

/// `check` counts quad lights among the lights and says how deep a path tracer's paths go.
#[test]
fn check_names_the_kinds_of_light_and_the_integrators_depth() {
    let dir = scratch("check_kinds");
    let scene = "size 32 24\nintegrator pathtracer\nmaxdepth 3\ncamera 0 0 4 0 0 0 0 1 0 45\npoint 2 2 4 1 1 1\nquadLight -1 2 -1 0 0 2 2 0 0 5 5 5\nsphere 0 0 0 1\n";
    write_scene(&dir, "s.test", scene);
    let o = run_in(&dir, &["check", "s.test"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("2 lights (1 point, 1 quad)")
            && out.contains("pathtracer, up to 3 bounces a path"),
        "{out}"
    );
}

/// `check` says how the scene samples: samples a pixel, light samples where they are taken,
/// and the path tracer's estimators, so that a setting that took effect shows.
#[test]
fn check_names_how_the_scene_samples() {
    let dir = scratch("check_sampling");
    let base = "size 32 24\ncamera 0 0 4 0 0 0 0 1 0 45\nquadLight -1 2 -1 0 0 2 2 0 0 5 5 5\nsphere 0 0 0 1\n";
    for (settings, says) in [
        ("", "up to 4 mirror bounces\n"),
        ("spp 4\n", "up to 4 mirror bounces, 4 spp\n"),
        ("integrator analyticdirect\n", "analyticdirect, 1 spp\n"),
        (
            "integrator direct\nlightsamples 9\nlightstratify on\n",
            "direct, 1 spp, 9 stratified light samples a quad light\n",
        ),
        (
            "integrator pathtracer\nspp 8\n",
            "pathtracer, up to 5 bounces a path, 8 spp, no next-event estimation, hemisphere sampling\n",
        ),
        (
            "integrator pathtracer\nnexteventestimation mis\nlightsamples 4\nimportancesampling brdf\nrussianroulette on\nmaxdepth 2\n",
            "pathtracer, up to 2 bounces a path, 1 spp, next-event estimation with MIS, 4 light samples a quad light, BRDF sampling, Russian roulette\n",
        ),
        (
            "integrator pathtracer\nnexteventestimation on\nimportancesampling cosine\n",
            "pathtracer, up to 5 bounces a path, 1 spp, next-event estimation, 1 light sample a quad light, cosine sampling\n",
        ),
    ] {
        write_scene(&dir, "s.test", &format!("{base}{settings}"));
        let o = run_in(&dir, &["check", "s.test"]);
        assert!(o.status.success());
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            out.ends_with(&format!("1 quad light, 2 materials, {says}")),
            "{settings:?}: {out}"
        );
    }
}

#[test]
fn unwritable_output_fails_before_rendering() {
    let dir = scratch("unwritable");
    write_scene(&dir, "s.test", SMALL);
    let o = run_in(&dir, &["s.test", "-o", "no/such/dir/out.png"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("cannot write 'no/such/dir/out.png': its folder 'no/such/dir' does not exist"),
        "{err}"
    );
    assert!(!err.contains("rays"), "nothing was rendered: {err}");
}

#[test]
fn an_unwritable_scene_output_points_at_its_line() {
    let dir = scratch("unwritable-scene-output");
    write_scene(&dir, "s.test", &format!("{SMALL}output gone/out.png\n"));
    let line = SMALL.lines().count() + 1;
    let expected = format!(
        "s.test:{line}:8: error: cannot write 'gone/out.png': its folder 'gone' does not exist\n \
         {line} | output gone/out.png\n   |        ^^^^^^^^^^^^\nglint: 1 error in s.test; nothing rendered\n"
    );
    for args in [&["s.test"][..], &["check", "s.test"][..]] {
        let o = run_in(&dir, args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert_eq!(stderr(&o), expected, "{args:?}");
    }
    // A name on the command line replaces the scene's, which is then not checked.
    let o = run_in(&dir, &["s.test", "-o", "here.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("here.png").is_file());
    // The scene file itself as its output is refused at its line too.
    write_scene(&dir, "self.png", &format!("{SMALL}output self.png\n"));
    let o = run_in(&dir, &["self.png"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).starts_with(&format!(
            "self.png:{line}:8: error: 'self.png' is the scene file itself"
        )),
        "{}",
        stderr(&o)
    );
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
    assert_eq!(
        d.height(),
        1 + glint::compare::LEGEND_HEIGHT,
        "with a legend strip"
    );
    assert_eq!(
        d.get_pixel(0, 0).0,
        [235, 200, 40],
        "within 8 levels: yellow"
    );
    assert_eq!(d.get_pixel(1, 0).0, [201, 20, 20], "beyond 8 levels: red");
    let o = run_in(&dir, &["compare", "a.png", "a.png"]);
    assert_eq!(o.status.code(), Some(0), "identical images meet the bar");
    let o = run_in(&dir, &["compare", "a.png", "missing.png"]);
    assert_eq!(o.status.code(), Some(2), "trouble is 2");
}

#[test]
fn help_names_every_subcommand_and_usage_errors_are_usage_errors() {
    let o = glint().arg("--help").output().unwrap();
    assert!(o.status.success());
    let help = String::from_utf8_lossy(&o.stdout);
    for word in ["render", "check", "compare", "glint SCENE"] {
        assert!(
            help.contains(word),
            "--help does not mention {word}: {help}"
        );
    }
    let o = glint().arg("help").output().unwrap();
    assert!(
        o.status.success(),
        "glint help is help, not a scene called 'help'"
    );
    let o = glint().args(["help", "compare"]).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stdout).contains("--diff"));
    let o = glint().arg("check").output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "check without a file is a usage error"
    );
    assert!(stderr(&o).contains("<SCENE>"), "{}", stderr(&o));
    // Absurd thread counts are refused at once, before any thread is started.
    let o = glint().args(["a.test", "-t", "65535"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("1..=1024"), "{}", stderr(&o));
}

#[test]
fn check_honours_size_and_the_old_flag_still_works() {
    let dir = scratch("check-size");
    write_scene(
        &dir,
        "huge.test",
        &SMALL.replace("size 32 24", "size 100000 100000"),
    );
    let o = run_in(&dir, &["check", "huge.test"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("huge.test:1:1: error: image size 100000x100000 is too large"),
        "{}",
        stderr(&o)
    );
    let o = run_in(&dir, &["check", "huge.test", "--size", "64x48"]);
    assert!(
        o.status.success(),
        "--size replaces the scene's size: {}",
        stderr(&o)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("ok: 64x48"));
    let o = run_in(&dir, &["huge.test", "--check", "--size", "64x48"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn the_image_size_check_knows_the_address_space_limit() {
    let dir = scratch("ulimit");
    write_scene(
        &dir,
        "big.test",
        &SMALL.replace("size 32 24", "size 20000 20000"),
    );
    let exe = env!("CARGO_BIN_EXE_glint");
    let o = Command::new("sh")
        .current_dir(&dir)
        .args(["-c", &format!("ulimit -v 2000000 && exec '{exe}' big.test")])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("address-space limit"), "{err}");
    assert!(
        !err.contains("panicked") && !err.contains("memory allocation"),
        "{err}"
    );
}

#[test]
fn endless_input_is_refused_early() {
    for (dev, what) in [("/dev/zero", "NUL byte"), ("/dev/urandom", "NUL byte")] {
        if !Path::new(dev).exists() {
            continue;
        }
        let t = std::time::Instant::now();
        let o = glint().args(["check", dev]).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{dev}");
        assert!(stderr(&o).contains(what), "{dev}: {}", stderr(&o));
        assert!(t.elapsed().as_secs() < 20, "{dev} took {:?}", t.elapsed());
    }
    // A text line that never ends.
    let dir = scratch("long-line");
    std::fs::write(dir.join("l.test"), "#".repeat(3 << 20)).unwrap();
    let o = run_in(&dir, &["check", "l.test"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("line 1 of 'l.test' is longer than 1 MiB"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_output_never_replaces_the_scene_itself() {
    let dir = scratch("self-overwrite");
    write_scene(&dir, "s.png", SMALL);
    let o = run_in(&dir, &["s.png", "-o", "s.png"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("is the scene file itself"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_to_string(dir.join("s.png")).unwrap(), SMALL);
    // Through another name for the same file too.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(dir.join("s.png"), dir.join("alias.png")).unwrap();
        let o = run_in(&dir, &["s.png", "-o", "alias.png"]);
        assert_eq!(o.status.code(), Some(1));
        assert_eq!(std::fs::read_to_string(dir.join("s.png")).unwrap(), SMALL);
    }
}

#[test]
fn long_output_names_work() {
    let dir = scratch("long-name");
    write_scene(&dir, "s.test", SMALL);
    let name = format!("{}.png", "n".repeat(250));
    let o = run_in(&dir, &["s.test", "-o", &name]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join(&name).is_file());
}

#[cfg(unix)]
#[test]
fn a_replaced_image_keeps_its_mode_and_symlinks_are_followed() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("mode-symlink");
    write_scene(&dir, "s.test", SMALL);
    std::fs::write(dir.join("out.png"), b"old").unwrap();
    std::fs::set_permissions(dir.join("out.png"), std::fs::Permissions::from_mode(0o640)).unwrap();
    assert!(run_in(&dir, &["s.test", "-o", "out.png"]).status.success());
    let mode = std::fs::metadata(dir.join("out.png"))
        .unwrap()
        .permissions()
        .mode()
        & 0o777;
    assert_eq!(mode, 0o640);
    std::fs::create_dir(dir.join("real")).unwrap();
    std::os::unix::fs::symlink("real/target.png", dir.join("link.png")).unwrap();
    assert!(run_in(&dir, &["s.test", "-o", "link.png"]).status.success());
    assert!(
        std::fs::symlink_metadata(dir.join("link.png"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(
        image::open(dir.join("real/target.png")).unwrap().width(),
        32
    );
}

#[cfg(target_os = "linux")]
#[test]
fn stale_temporary_files_of_dead_processes_are_removed() {
    let dir = scratch("stale");
    write_scene(&dir, "s.test", SMALL);
    // A process that has certainly ended, and this one, which runs.
    let mut dead = Command::new("true").spawn().unwrap();
    let dead_pid = dead.id();
    dead.wait().unwrap();
    let stale = dir.join(format!(".glint-{dead_pid}-0.tmp"));
    let live = dir.join(format!(".glint-{}-0.tmp", std::process::id()));
    std::fs::write(&stale, b"").unwrap();
    std::fs::write(&live, b"").unwrap();
    assert!(run_in(&dir, &["s.test", "-o", "out.png"]).status.success());
    assert!(!stale.exists(), "the dead process's file is removed");
    assert!(live.exists(), "a running process's file is left alone");
}

#[cfg(unix)]
#[test]
fn a_closed_pipe_or_a_full_disk_never_panics() {
    use std::process::Stdio;
    let dir = scratch("pipes");
    // Many warnings, so that the first write to the closed pipe fails.
    let text = format!("{SMALL}{}", "bogus 1\n".repeat(200));
    write_scene(&dir, "w.test", &text);
    let mut child = glint()
        .current_dir(&dir)
        .args(["check", "w.test"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stderr.take());
    drop(child.stdout.take());
    let status = child.wait().unwrap();
    assert_ne!(status.code(), Some(101), "a panic");
    assert_eq!(status.code(), Some(141), "a closed pipe ends glint quietly");
    if Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = glint()
            .current_dir(&dir)
            .args(["check", "w.test"])
            .stderr(full)
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(1),
            "a failed write is an error, not a panic"
        );
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let a = dir.join("a.png");
        image::RgbImage::new(2, 2).save(&a).unwrap();
        let o = glint()
            .args(["compare"])
            .arg(&a)
            .arg(&a)
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("cannot write to standard output"),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn quiet_still_prints_warnings_and_errors() {
    let dir = scratch("quiet");
    write_scene(&dir, "w.test", &format!("{SMALL}bogus 1\n"));
    let o = run_in(&dir, &["w.test", "-q"]);
    assert!(o.status.success());
    let err = stderr(&o);
    assert!(err.contains("warning: unknown command 'bogus'"), "{err}");
    assert!(!err.contains("rays"), "no summary under -q: {err}");
    let o = run_in(&dir, &["w.test"]);
    assert!(stderr(&o).contains("1 line skipped"), "{}", stderr(&o));
}

#[test]
fn relative_output_is_resolved_from_the_current_directory() {
    let dir = scratch("relative");
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    write_scene(
        &dir.join("scenes"),
        "s.test",
        &format!("output rel.png\n{SMALL}"),
    );
    assert!(run_in(&dir, &["scenes/s.test"]).status.success());
    assert!(dir.join("rel.png").is_file());
    assert!(!dir.join("scenes/rel.png").exists());
}

#[test]
fn stats_name_the_phases_threads_and_kernel() {
    let dir = scratch("stats");
    write_scene(&dir, "s.test", SMALL);
    let o = run_in(&dir, &["s.test", "--stats"]);
    assert!(o.status.success());
    let err = stderr(&o);
    for what in [
        "phases:",
        "primitives:",
        "memory:",
        "bvh (spheres):",
        "rays:",
        "packets:",
    ] {
        assert!(err.contains(what), "--stats lacks {what}: {err}");
    }
    // A parallelogram's two triangles (a `quad`) are one face; a lone triangle stays one.
    let quad = "size 8 8\ncamera 0 0 4 0 0 0 0 1 0 45\nquad -1 -1 0 2 0 0 0 2 0\n\
                maxverts 3\nvertex 0 0 1\nvertex 1 0 1\nvertex 0 1 1\ntri 0 1 2\n";
    write_scene(&dir, "q.test", quad);
    let q = stderr(&run_in(&dir, &["q.test", "--stats", "-o", "q.png"]));
    assert!(
        q.contains("primitives:  3 (3 triangles tested as 2 faces, 0 spheres)"),
        "{q}"
    );
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert!(
        err.contains(&format!("threads:     {cores}\n")),
        "all cores by default: {err}"
    );
    let o = run_in(&dir, &["s.test", "--stats", "-t", "3"]);
    assert!(stderr(&o).contains("threads:     3\n"), "{}", stderr(&o));
}

#[test]
fn stats_give_each_kind_of_ray_its_count_and_rate() {
    let dir = scratch("stats-kinds");
    let scene = "size 32 32\ncamera 0 0 4 0 0 0 0 1 0 45\nintegrator pathtracer\nspp 16\n\
                 nexteventestimation on\nquadLight -1 3 -1 0 0 2 2 0 0 5 5 5\n\
                 diffuse 0.8 0.8 0.8\nsphere 0 0 0 1\nquad -4 -1 4 8 0 0 0 0 -8\n";
    write_scene(&dir, "mc.test", scene);
    let err = stderr(&run_in(&dir, &["mc.test", "--stats", "-o", "mc.png"]));
    let line = err
        .lines()
        .find(|l| l.starts_with("rays:"))
        .unwrap_or_else(|| panic!("no rays line: {err}"));
    // "N kind (R M/s), ...; T Mrays/s in all"
    let (kinds, all) = line["rays:".len()..].split_once(';').expect(line);
    let total_rate: f64 = all.split_whitespace().next().unwrap().parse().expect(line);
    let mut counts = std::collections::HashMap::new();
    let mut rates = Vec::new();
    for part in kinds.split(',') {
        let w: Vec<&str> = part.split_whitespace().collect();
        assert_eq!(w.len(), 4, "{line}");
        let n: u64 = w[0].parse().expect(line);
        let rate: f64 = w[2].trim_start_matches('(').parse().expect(line);
        counts.insert(w[1], n);
        rates.push((n, rate));
    }
    // One camera ray a sample; the light is sampled at the hits, and paths bounce.
    assert_eq!(counts["camera"], 32 * 32 * 16, "{line}");
    assert!(counts["shadow"] > 0 && counts["bounce"] > 0, "{line}");
    assert_eq!(counts["reflection"], 0, "{line}");
    // Every rate is over the same render time as the total: n / time, each figure rounded to
    // two decimals (so within 0.005 + 0.005 n / total of the total's share).
    let total: u64 = rates.iter().map(|r| r.0).sum();
    for (n, rate) in rates {
        let share = total_rate * n as f64 / total as f64;
        let tol = 0.005 + 0.005 * n as f64 / total as f64 + 1e-9;
        assert!((rate - share).abs() <= tol, "{rate} vs {share}: {line}");
    }
    assert!(
        err.contains("samples:     16384 (16 a pixel, pathtracer)"),
        "{err}"
    );
}

#[test]
fn float_reflections_change_only_mirrored_pixels() {
    let dir = scratch("float-reflections");
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo.test");
    let demo = demo.to_str().unwrap();
    assert!(
        run_in(&dir, &[demo, "--quick", "-o", "a.png"])
            .status
            .success()
    );
    assert!(
        run_in(
            &dir,
            &[demo, "--quick", "-o", "b.png", "--float-reflections"]
        )
        .status
        .success()
    );
    let (a, b) = (
        image::open(dir.join("a.png")).unwrap().to_rgb8(),
        image::open(dir.join("b.png")).unwrap().to_rgb8(),
    );
    let differ = a.pixels().zip(b.pixels()).filter(|(x, y)| x != y).count();
    assert!(differ > 0, "--float-reflections changes reflected pixels");
    // Only by the truncation of the mirror term: a level or two.
    let most = a
        .pixels()
        .zip(b.pixels())
        .map(|(x, y)| (0..3).map(|c| x[c].abs_diff(y[c])).max().unwrap())
        .max()
        .unwrap();
    assert!(most <= 3, "{most}");
}

#[test]
fn colour_only_on_a_terminal_that_wants_it() {
    let dir = scratch("colour");
    write_scene(&dir, "w.test", &format!("{SMALL}bogus 1\n"));
    // Not a terminal: no escapes.
    let o = run_in(&dir, &["check", "w.test"]);
    assert!(!stderr(&o).contains('\x1b'));
    // A terminal, through script(1), which gives the program a pseudo-terminal.
    if Command::new("script").arg("--version").output().is_err() {
        common::skipped("script(1) is not installed; the terminal cases are not checked");
        return;
    }
    let exe = env!("CARGO_BIN_EXE_glint");
    let on_tty = |env: &[(&str, &str)]| {
        let mut c = Command::new("script");
        c.current_dir(&dir)
            .args(["-qec", &format!("'{exe}' check w.test"), "/dev/null"])
            .env_remove("NO_COLOR")
            .env("TERM", "xterm");
        for (k, v) in env {
            c.env(k, v);
        }
        String::from_utf8_lossy(&c.output().unwrap().stdout).into_owned()
    };
    assert!(on_tty(&[]).contains("\x1b[1;33m"), "colour on a terminal");
    assert!(!on_tty(&[("NO_COLOR", "1")]).contains('\x1b'), "NO_COLOR");
    assert!(!on_tty(&[("TERM", "dumb")]).contains('\x1b'), "TERM=dumb");
}

#[test]
fn compare_reads_jpeg_and_never_overwrites_an_input() {
    let Some(dir) = common::testscenes() else {
        return;
    };
    let jpg = dir.join("reference/scene1-camera4.jpg");
    let png = dir.join("reference/png-from-jpg/scene1-camera4.png");
    let o = glint().arg("compare").arg(&jpg).arg(&png).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = scratch("compare-inputs");
    let a = out.join("a.png");
    image::RgbImage::new(4, 4).save(&a).unwrap();
    let before = std::fs::read(&a).unwrap();
    let o = glint()
        .arg("compare")
        .arg(&a)
        .arg(&a)
        .arg("--diff")
        .arg(&a)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("would overwrite the input"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(&a).unwrap(), before);
}

#[test]
fn every_output_format_is_written() {
    let dir = scratch("formats");
    write_scene(&dir, "s.test", SMALL);
    for ext in ["png", "ppm", "tga", "bmp", "jpg", "jpeg"] {
        let name = format!("out.{ext}");
        let o = run_in(&dir, &["s.test", "-o", &name]);
        assert!(o.status.success(), "{ext}: {}", stderr(&o));
        let img = image::open(dir.join(&name)).unwrap_or_else(|e| panic!("{ext}: {e}"));
        assert_eq!((img.width(), img.height()), (32, 24), "{ext}");
    }
    // Format limits before rendering: a TGA wider than 65535.
    let o = run_in(&dir, &["s.test", "-o", "wide.tga", "--size", "70000x2"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("too large for TGA"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("rays"));
}

/// A write that fails half-way (here: the file-size limit, as a full disk would) is an error
/// that names the file, leaves the previous image as it was, and leaves no temporary file.
#[cfg(unix)]
#[test]
fn a_failed_write_leaves_the_previous_image_and_no_debris() {
    let dir = scratch("full-disk");
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo.test");
    std::fs::write(dir.join("keep.png"), b"the user's image").unwrap();
    let exe = env!("CARGO_BIN_EXE_glint");
    // SIGXFSZ ignored, so that writing past the limit fails with EFBIG instead of killing.
    let o = Command::new("sh")
        .current_dir(&dir)
        .args([
            "-c",
            &format!(
                "trap '' XFSZ; ulimit -f 64 && exec '{exe}' '{}' --size 1600x1000 -o keep.png",
                demo.display()
            ),
        ])
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot write 'keep.png'"), "{err}");
    assert_eq!(
        std::fs::read(dir.join("keep.png")).unwrap(),
        b"the user's image"
    );
    let debris: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(".glint-"))
        .collect();
    assert!(debris.is_empty(), "{debris:?}");
}

/// On a terminal a progress bar with an ETA is drawn while rendering; elsewhere nothing is.
#[test]
fn the_progress_bar_is_drawn_on_a_terminal_only() {
    if Command::new("script").arg("--version").output().is_err() {
        common::skipped("script(1) is not installed; the progress bar is not checked");
        return;
    }
    let dir = scratch("progress");
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/demo.test");
    let exe = env!("CARGO_BIN_EXE_glint");
    let o = Command::new("script")
        .current_dir(&dir)
        .args([
            "-qec",
            &format!("'{exe}' '{}' --size 3000x2000 -o p.png", demo.display()),
            "/dev/null",
        ])
        .env("TERM", "xterm")
        .output()
        .unwrap();
    let tty = String::from_utf8_lossy(&o.stdout);
    assert!(
        tty.contains("ETA"),
        "no progress bar on a terminal: {tty:?}"
    );
    let o = run_in(
        &dir,
        &[demo.to_str().unwrap(), "--size", "3000x2000", "-o", "q.png"],
    );
    assert!(
        !stderr(&o).contains("ETA"),
        "a progress bar on a pipe: {}",
        stderr(&o)
    );
}

/// Runs glint in `dir` with `input` on its standard input. A glint that exits without reading
/// it (`view -` refuses the standard input at once) closes the pipe first: the write then
/// fails with a broken pipe, which is not the test's failure.
fn run_with_stdin(dir: &Path, args: &[&str], input: &str) -> Output {
    use std::io::Write;
    let mut child = glint()
        .current_dir(dir)
        .args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("glint runs");
    let written = child.stdin.take().unwrap().write_all(input.as_bytes());
    if let Err(e) = written {
        assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "{e}");
    }
    child.wait_with_output().unwrap()
}

#[test]
fn a_scene_piped_on_the_standard_input_renders_as_its_file_does() {
    let dir = scratch("stdin-scene");
    write_scene(&dir, "ball.test", SMALL);
    let o = run_in(&dir, &["ball.test", "-o", "from-file.png", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run_with_stdin(&dir, &["-", "-o", "from-stdin.png"], SMALL);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("<stdin>: 32x24"), "{}", stderr(&o));
    let (a, b) = (
        std::fs::read(dir.join("from-file.png")).unwrap(),
        std::fs::read(dir.join("from-stdin.png")).unwrap(),
    );
    assert_eq!(a, b, "the same bytes from the file and from the pipe");
    // The scene's own output line names the image as from a file; `check -` reads it too.
    let o = run_with_stdin(&dir, &["-", "-q"], &format!("output named.png\n{SMALL}"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("named.png").is_file());
    let o = run_with_stdin(&dir, &["check", "-"], SMALL);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn the_standard_input_gets_located_errors_and_needs_an_output_name() {
    let dir = scratch("stdin-errors");
    let o = run_with_stdin(
        &dir,
        &["-", "-o", "x.png"],
        &SMALL.replace("sphere 0 0 0 1", "sphere 0 0 0 -1"),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("<stdin>:5:14: error: sphere radius must be positive, found -1")
            && err.contains(" 5 | sphere 0 0 0 -1"),
        "{err}"
    );
    assert!(!dir.join("x.png").exists());
    // No output line and no -o: a usage error that says what to add, and no file.
    let o = run_with_stdin(&dir, &["-"], SMALL);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("name the image with -o FILE"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing written"
    );
    // The preview, which reloads its file, refuses it.
    let o = run_with_stdin(&dir, &["view", "-"], SMALL);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cannot take the standard input"),
        "{}",
        stderr(&o)
    );
}
